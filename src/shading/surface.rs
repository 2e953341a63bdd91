//! Surface: what the shading model lights — positions, normals and base
//! colours per triangle and vertex, resolved once from the mesh and config.

use std::sync::Arc;

use glam::Vec3;

use super::colors::BaseColors;
use super::lighting::Material;
use crate::config::Config;
use crate::geometry::normals::CornerNormals;
use crate::geometry::Mesh;

/// The per-triangle and per-vertex attributes the shader interpolates.
///
/// The positions and indices are the mesh's own, borrowed for the frame:
/// copied per render, they were 18 MB of a 1M-triangle mesh written and
/// read again (memmove 5.5% of its native render, perf).
#[derive(Debug, Default)]
pub struct Surface<'a> {
    pub positions: &'a [[f32; 3]],
    pub indices: &'a [[u32; 3]],
    pub face_normals: Arc<Vec<Vec3>>,
    /// Smooth shading: the corner normals; `None` for flat shading.
    pub smooth: Option<Arc<CornerNormals>>,
    /// Per-face and per-vertex base colours in the lighting space, as
    /// [`super::colors::resolve`] gives them (shared with the mesh's memo,
    /// not copied per render).
    pub colors: Arc<BaseColors>,
    /// Per-face index into `materials`, when `highlight` overrides the
    /// specular, shininess or ambient of some OBJ group; `None`: every face
    /// has the global material.
    pub face_material: Option<Vec<u16>>,
    /// The materials `face_material` points to; entry 0 is the global one.
    pub materials: Vec<Material>,
}

impl<'a> Surface<'a> {
    /// The surface of `mesh` as `config` asks: corner normals when smooth,
    /// the base colours of [`super::colors::resolve`] (file, materials,
    /// colour map, highlight) in the lighting space, and the per-group
    /// materials of `highlight`.
    pub fn new(mesh: &'a Mesh, config: &Config) -> crate::Result<Surface<'a>> {
        let space = super::lighting::ColorSpace::of(config);
        let base = super::colors::resolve(mesh, config, space)?;
        let (face_material, materials) = group_materials(mesh, config);
        Ok(Surface {
            positions: &mesh.positions,
            indices: &mesh.indices,
            face_normals: mesh.face_normals(),
            smooth: config.smooth.then(|| mesh.corner_normals()),
            colors: base,
            face_material,
            materials,
        })
    }

    /// Triangle `t`'s corner base colours, and whether they differ (to be
    /// interpolated); `None` when the surface has no colours of its own
    /// (the lighting's uniform `color` applies).
    #[inline(always)]
    pub fn corner_colors(&self, t: usize) -> Option<([[f32; 3]; 3], bool)> {
        let c = &*self.colors;
        let face_wins = c.face_wins.as_ref().is_some_and(|w| w[t]);
        match (&c.vertex, &c.face) {
            (Some(vc), _) if !face_wins => Some((self.indices[t].map(|v| vc[v as usize]), true)),
            (_, Some(fc)) => Some(([fc[t]; 3], false)),
            _ => None,
        }
    }

    /// The material of triangle `t`; `global` when no group overrides it.
    #[inline]
    pub fn material(&self, t: usize, global: &Material) -> Material {
        match &self.face_material {
            Some(fm) => self.materials[fm[t] as usize],
            None => *global,
        }
    }
}

/// The per-face material index and the table of materials, from
/// `highlight`'s `specular`/`shininess`/`ambient` over the mesh's groups.
/// Nothing (`None`, empty) when no group the mesh has overrides them.
fn group_materials(mesh: &Mesh, config: &Config) -> (Option<Vec<u16>>, Vec<Material>) {
    let Some(face_groups) = &mesh.face_groups else {
        return (None, Vec::new());
    };
    let global = Material::of(config);
    let mut table = vec![global];
    let mut of_group = vec![0u16; mesh.group_names.len()];
    for (g, name) in mesh.group_names.iter().enumerate() {
        // `highlight` is sorted by name.
        let Ok(i) = config
            .highlight
            .binary_search_by(|(n, _)| n.as_str().cmp(name))
        else {
            continue;
        };
        let s = &config.highlight[i].1;
        if s.specular.is_none() && s.shininess.is_none() && s.ambient.is_none() {
            continue;
        }
        let m = Material::new(
            s.specular.unwrap_or(config.specular),
            s.shininess.unwrap_or(config.shininess),
            s.ambient.unwrap_or(config.ambient.intensity),
        );
        let k = match table.iter().position(|t| *t == m) {
            Some(k) => k,
            None => {
                table.push(m);
                table.len() - 1
            }
        };
        // Group ids are u16, so at most 65536 groups and as many distinct
        // materials plus the global one; past u16 a group keeps the global.
        of_group[g] = u16::try_from(k).unwrap_or(0);
    }
    if table.len() == 1 {
        return (None, Vec::new());
    }
    let faces = face_groups
        .iter()
        .map(|&g| of_group.get(g as usize).copied().unwrap_or(0))
        .collect();
    (Some(faces), table)
}
