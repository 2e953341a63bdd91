//! The mesh: structure-of-arrays vertex and face attributes, recentred in f64.

use std::sync::{Arc, Mutex, OnceLock};

use glam::Vec3;

use super::curvature::{mean_curvature, Curvature};
use super::normals::{corner_normals, face_normals_and_volume, CornerNormals, CREASE_DEGREES};
use super::orient::encloses_negative;

/// A triangle mesh (or a point set, when `indices` is empty) with one `Vec`
/// per attribute.
///
/// Positions are stored relative to `origin` (the bounding-box centre of the
/// file's coordinates, computed in f64), so a model far from the origin keeps
/// its f32 precision. World position = `origin + positions[i]`.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions relative to `origin`.
    pub positions: Vec<[f32; 3]>,
    /// The f64 offset removed from every position before the f32 conversion.
    pub origin: [f64; 3],
    /// Per-vertex normals given by the file (unit length), if any.
    pub normals: Option<Vec<[f32; 3]>>,
    /// Per-vertex colours from the file, sRGB-encoded in 0..=1.
    pub vertex_colors: Option<Vec<[f32; 3]>>,
    /// Triangles as indices into the vertex attributes.
    pub indices: Vec<[u32; 3]>,
    /// Per-face colours from the file (STL RGB565), sRGB-encoded in 0..=1.
    pub face_colors: Option<Vec<[f32; 3]>>,
    /// Per-face group id into `group_names` (OBJ `g`/`o`), if the file has groups.
    pub face_groups: Option<Vec<u16>>,
    pub group_names: Vec<String>,
    /// Per-face material id into `material_names` (OBJ `usemtl`), if any.
    pub face_materials: Option<Vec<u16>>,
    pub material_names: Vec<String>,
    /// Vertices with a NaN, infinite or huge (|c| > f32::MAX / 4 ≈ 8.5e37)
    /// coordinate (kept as unused placeholders at the local origin, so
    /// indices stay valid).
    pub invalid_vertices: usize,
    /// Faces of the file dropped because they use an invalid vertex (a
    /// polygon counts once, however many triangles it would have made).
    pub skipped_faces: usize,
    /// Smooth normals, computed on first use and kept with the mesh, so a
    /// model the plugin has cached is not re-analysed for every render
    /// (5 M native instructions of each bunny render).
    pub(crate) corner_normals: OnceLock<Arc<CornerNormals>>,
    /// Unit face normals and the inside-out test, likewise kept.
    pub(crate) face_normals: OnceLock<Arc<Vec<Vec3>>>,
    pub(crate) inside_out: OnceLock<bool>,
    /// Mean curvature per vertex (`color_map: "curvature"`), likewise kept.
    pub(crate) curvature: OnceLock<Arc<Curvature>>,
    /// The base colours of the last render that asked for colours (a
    /// colour map, `highlight`, `materials` or the file's own), kept with
    /// the options they depend on: renders of a cached model that differ
    /// only in camera or light do not resolve them again (see
    /// `shading::colors::resolve`).
    pub(crate) base_colors:
        Memo<crate::shading::colors::ColorKey, crate::shading::colors::BaseColors>,
}

/// One value derived from a mesh under some options (the key), kept for
/// the next call with the same key. Cloned with its content.
#[derive(Debug)]
pub struct Memo<K, V>(Mutex<Option<(K, Arc<V>)>>);

impl<K, V> Default for Memo<K, V> {
    fn default() -> Self {
        Memo(Mutex::new(None))
    }
}

impl<K: Clone, V> Clone for Memo<K, V> {
    fn clone(&self) -> Self {
        let kept = self.0.lock().ok().and_then(|kept| kept.clone());
        Memo(Mutex::new(kept))
    }
}

impl<K: PartialEq, V> Memo<K, V> {
    /// The value kept for `key`, or `make`'s, which is then kept instead
    /// (an error is returned and nothing kept).
    pub fn get_or_try_make<E>(
        &self,
        key: K,
        make: impl FnOnce() -> Result<V, E>,
    ) -> Result<Arc<V>, E> {
        let kept = self.0.lock().ok().and_then(|slot| {
            slot.as_ref()
                .filter(|(k, _)| *k == key)
                .map(|(_, v)| v.clone())
        });
        if let Some(v) = kept {
            return Ok(v);
        }
        let v = Arc::new(make()?);
        if let Ok(mut slot) = self.0.lock() {
            *slot = Some((key, v.clone()));
        }
        Ok(v)
    }
}

/// Meshes are equal by their data; the derived-data cache does not count.
impl PartialEq for Mesh {
    fn eq(&self, other: &Mesh) -> bool {
        self.positions == other.positions
            && self.origin == other.origin
            && self.normals == other.normals
            && self.vertex_colors == other.vertex_colors
            && self.indices == other.indices
            && self.face_colors == other.face_colors
            && self.face_groups == other.face_groups
            && self.group_names == other.group_names
            && self.face_materials == other.face_materials
            && self.material_names == other.material_names
            && self.invalid_vertices == other.invalid_vertices
            && self.skipped_faces == other.skipped_faces
    }
}

impl Mesh {
    /// Unit face normals, computed once (with [`Mesh::is_inside_out`]).
    pub fn face_normals(&self) -> Arc<Vec<Vec3>> {
        self.face_normals
            .get_or_init(|| {
                let (normals, volume) = self.oriented_normals();
                let _ = self.inside_out.set(encloses_negative(self, volume));
                Arc::new(normals)
            })
            .clone()
    }

    /// Whether the closed surface is wound clockwise seen from outside,
    /// computed once (with [`Mesh::face_normals`]).
    pub fn is_inside_out(&self) -> bool {
        *self.inside_out.get_or_init(|| {
            let (normals, volume) = self.oriented_normals();
            let _ = self.face_normals.set(Arc::new(normals));
            encloses_negative(self, volume)
        })
    }

    fn oriented_normals(&self) -> (Vec<Vec3>, f64) {
        crate::probe::within("face normals", || face_normals_and_volume(self))
    }

    /// Mean curvature per vertex, computed once.
    pub fn curvature(&self) -> Arc<Curvature> {
        self.curvature
            .get_or_init(|| Arc::new(mean_curvature(self)))
            .clone()
    }

    /// Smooth normals split at the default crease angle, computed once.
    pub fn corner_normals(&self) -> Arc<CornerNormals> {
        self.corner_normals
            .get_or_init(|| {
                Arc::new(crate::probe::within("corner normals", || {
                    corner_normals(self, CREASE_DEGREES)
                }))
            })
            .clone()
    }

    /// The mesh with none of its derived data computed yet (tests compare
    /// what the caches give with what a fresh mesh computes).
    #[cfg(test)]
    pub(crate) fn clone_without_memos(&self) -> Mesh {
        Mesh {
            corner_normals: OnceLock::new(),
            face_normals: OnceLock::new(),
            inside_out: OnceLock::new(),
            curvature: OnceLock::new(),
            base_colors: Memo::default(),
            ..self.clone()
        }
    }

    /// Whether [`Mesh::corner_normals`] has been computed (it is cached on
    /// first use): lets tests show that flat shading never computes them.
    pub fn has_corner_normals(&self) -> bool {
        self.corner_normals.get().is_some()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// A file with vertices and no faces (a PLY point cloud); not a file
    /// whose faces were all skipped for non-finite coordinates.
    pub fn is_point_set(&self) -> bool {
        self.indices.is_empty() && !self.positions.is_empty() && self.skipped_faces == 0
    }

    /// The world-space position of vertex `i` in f64.
    pub fn world_position(&self, i: usize) -> [f64; 3] {
        let p = self.positions[i];
        [
            self.origin[0] + p[0] as f64,
            self.origin[1] + p[1] as f64,
            self.origin[2] + p[2] as f64,
        ]
    }
}

/// Collects a mesh in f64 as a parser reads it, then recentres and converts.
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    pub positions: Vec<[f64; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub vertex_colors: Vec<[f32; 3]>,
    pub indices: Vec<[u32; 3]>,
    pub face_colors: Vec<[f32; 3]>,
    pub face_groups: Vec<u16>,
    pub group_names: Vec<String>,
    pub face_materials: Vec<u16>,
    pub material_names: Vec<String>,
    /// Polygons a parser dropped before triangulating them, because they use
    /// a non-finite vertex ([`crate::io::push_polygon`]).
    pub skipped_faces: usize,
}

impl MeshBuilder {
    /// An axis-aligned box from `lo` to `hi`: 8 vertices, 12 triangles wound
    /// counter-clockwise seen from outside (for tests and `maquette plan`).
    pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> MeshBuilder {
        let mut b = MeshBuilder::default();
        // Corner k takes hi on axis j where bit j of k is set.
        for k in 0..8u32 {
            let c = |j: usize| if k >> j & 1 == 1 { hi[j] } else { lo[j] };
            b.positions.push([c(0), c(1), c(2)]);
        }
        // Each face's corners counter-clockwise from outside: -z, +z, -y, +y, -x, +x.
        let faces: [[u32; 4]; 6] = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        for [a, b1, c, d] in faces {
            b.indices.push([a, b1, c]);
            b.indices.push([a, c, d]);
        }
        b
    }

    /// Recentre on the bounding-box centre of the finite positions (in f64),
    /// drop triangles that touch a non-finite vertex (each counts as a
    /// skipped face: an STL facet or a PLY strip triangle), and convert to f32.
    ///
    /// Attribute vectors that are empty, or whose length does not match the
    /// vertex or face count, become `None`.
    pub fn finish(self) -> Mesh {
        crate::probe::within("mesh finish", || self.recentre())
    }

    fn recentre(self) -> Mesh {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        // Valid: finite and within a quarter of f32's range (a file's 1e172
        // is finite in f64 but infinite in the f32 the renderer works in).
        // Recentred, every local position is then under f32::MAX / 4 too,
        // so differences of positions, and `eye - p` for an eye as far
        // (`Lighting::new`), stay finite.
        let finite: Vec<bool> = self
            .positions
            .iter()
            .map(|p| p.iter().all(|c| c.abs() <= f32::MAX as f64 / 4.0))
            .collect();
        for (p, _) in self.positions.iter().zip(&finite).filter(|(_, f)| **f) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let origin = if lo[0] <= hi[0] {
            [
                0.5 * (lo[0] + hi[0]),
                0.5 * (lo[1] + hi[1]),
                0.5 * (lo[2] + hi[2]),
            ]
        } else {
            [0.0; 3]
        };
        let nv = self.positions.len();
        let positions = self
            .positions
            .iter()
            .zip(&finite)
            .map(|(p, &f)| {
                if f {
                    [
                        (p[0] - origin[0]) as f32,
                        (p[1] - origin[1]) as f32,
                        (p[2] - origin[2]) as f32,
                    ]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        let nonfinite_vertices = finite.iter().filter(|f| !**f).count();

        // Keep faces whose three vertices exist and are finite.
        let nf = self.indices.len();
        let keep: Vec<bool> = self
            .indices
            .iter()
            .map(|t| t.iter().all(|&i| (i as usize) < nv && finite[i as usize]))
            .collect();
        let dropped_faces = keep.iter().filter(|k| !**k).count();
        // Every face kept (the usual case): the per-face arrays as they are
        // (bunny first call 26.88 → 26.78 M wasm fuel).
        let all = dropped_faces == 0;
        fn keep_faces<T: Copy>(v: Vec<T>, keep: &[bool], n: usize, all: bool) -> Option<Vec<T>> {
            if v.len() != n || n == 0 {
                return None;
            }
            if all {
                return Some(v);
            }
            Some(
                v.into_iter()
                    .zip(keep)
                    .filter(|(_, k)| **k)
                    .map(|(x, _)| x)
                    .collect(),
            )
        }
        let by_vertex = |v: Vec<[f32; 3]>| {
            if v.len() == nv && nv > 0 {
                Some(v)
            } else {
                None
            }
        };
        let indices = keep_faces(self.indices, &keep, nf, all).unwrap_or_default();
        Mesh {
            positions,
            origin,
            normals: by_vertex(self.normals),
            vertex_colors: by_vertex(self.vertex_colors),
            face_colors: keep_faces(self.face_colors, &keep, nf, all),
            face_groups: keep_faces(self.face_groups, &keep, nf, all),
            group_names: self.group_names,
            face_materials: keep_faces(self.face_materials, &keep, nf, all),
            material_names: self.material_names,
            indices,
            invalid_vertices: nonfinite_vertices,
            skipped_faces: self.skipped_faces + dropped_faces,
            corner_normals: OnceLock::new(),
            face_normals: OnceLock::new(),
            inside_out: OnceLock::new(),
            curvature: OnceLock::new(),
            base_colors: Memo::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recentres_far_coordinates_in_f64() {
        let mut b = MeshBuilder::default();
        let far = 1.0e7;
        b.positions = vec![
            [far, far, far],
            [far + 1.0, far, far],
            [far, far + 0.001, far],
        ];
        b.indices = vec![[0, 1, 2]];
        let m = b.finish();
        let want = [far + 0.5, far + 0.0005, far];
        assert!(
            (0..3).all(|k| (m.origin[k] - want[k]).abs() < 1e-8),
            "{:?}",
            m.origin
        );
        // 1 mm of detail survives: without recentring f32 spacing at 1e7 is 1.0.
        assert!((m.positions[2][1] - m.positions[0][1] - 0.001).abs() < 1e-7);
    }

    #[test]
    fn drops_faces_touching_non_finite_vertices() {
        let mut b = MeshBuilder::default();
        b.positions = vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [f64::NAN, 0.0, 0.0],
        ];
        b.indices = vec![[0, 1, 2], [0, 1, 3]];
        b.face_colors = vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let m = b.finish();
        assert_eq!(m.indices, vec![[0, 1, 2]]);
        assert_eq!(m.face_colors, Some(vec![[1.0, 0.0, 0.0]]));
        assert_eq!((m.invalid_vertices, m.skipped_faces), (1, 1));
    }
}
