//! Base colours: the colour each face or vertex has before lighting, from
//! the file, `materials`, `color_map` and `highlight`, resolved in one order.
//!
//! Per face, the first that applies wins:
//! 1. `highlight`: the colour of the face's group, when that entry sets one;
//! 2. `color_map`: curvature and scalar per vertex, overhang per face;
//! 3. `materials`: the colour of the face's `usemtl` material, if listed;
//! 4. the file's colours: PLY/OBJ vertex colours, STL RGB565 face colours;
//! 5. `color` (left to the lighting: no per-face entry).
//!
//! A name in `materials` or `highlight` that the model lacks is an error
//! that lists the model's names, so a typo does not pass silently.
//! Colours come out in the lighting space: each named colour is converted
//! once, palettes through a table, so a map costs no `powf` per vertex
//! (the bunny's 7.5 k of them were 1.1 Mfuel of a 5.5 Mfuel frame build in wasm).

use std::sync::Arc;

use super::lighting::ColorSpace;

use crate::config::suggest::did_you_mean;
use crate::config::{ColorMap, Config, Rgb};
use crate::geometry::Mesh;
use crate::{bail, Result};

/// The base colours of a mesh, in the lighting space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaseColors {
    pub face: Option<Vec<[f32; 3]>>,
    pub vertex: Option<Vec<[f32; 3]>>,
    /// When both are set: per face, whether its face colour applies (else
    /// it interpolates the vertex colours). `None`: vertex colours win
    /// wherever they are set.
    pub face_wins: Option<Vec<bool>>,
}

/// `color_map_palette`'s default: blue → cyan → green → yellow → red.
pub const DEFAULT_PALETTE: [[f32; 3]; 5] = [
    [0.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
    [1.0, 0.0, 0.0],
];

/// Overhang map: faces needing support (#e53935) and supported faces (#43a047).
pub const OVERHANG_RED: [f32; 3] = [
    0xe5 as f32 / 255.0,
    0x39 as f32 / 255.0,
    0x35 as f32 / 255.0,
];
pub const OVERHANG_GREEN: [f32; 3] = [
    0x43 as f32 / 255.0,
    0xa0 as f32 / 255.0,
    0x47 as f32 / 255.0,
];

/// Curvature map: |H| at or above this percentile of the model's values
/// takes the palette's last colour.
pub const CURVATURE_PERCENTILE: f64 = 0.95;

/// One face's source of colour.
#[derive(Clone, Copy, PartialEq)]
enum Source {
    Default,
    Vertex,
    Face([f32; 3]),
}

/// What [`resolve`] reads of a config: two renders of a model that agree
/// on it have the same base colours.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorKey {
    space: ColorSpace,
    color: Rgb,
    color_map: ColorMap,
    color_map_palette: Vec<Rgb>,
    scalar_function: String,
    vertex_smoothing: u32,
    overhang_angle: f64,
    up: [f64; 3],
    highlight: Vec<(String, Option<Rgb>)>,
    materials: Vec<(String, Rgb)>,
}

impl ColorKey {
    fn of(config: &Config, space: ColorSpace) -> ColorKey {
        ColorKey {
            space,
            color: config.color,
            color_map: config.color_map,
            color_map_palette: config.color_map_palette.clone(),
            scalar_function: config.scalar_function.clone(),
            vertex_smoothing: config.vertex_smoothing,
            overhang_angle: config.overhang_angle,
            up: config.up,
            highlight: config
                .highlight
                .iter()
                .map(|(n, s)| (n.clone(), s.color))
                .collect(),
            materials: config.materials.clone(),
        }
    }
}

/// Resolve the base colours of `mesh` for `config`, in `space`: none when
/// neither the file nor the config gives any; else those of the mesh's
/// last such render if it had the same [`ColorKey`] (`Mesh::base_colors`).
/// A document renders a model from several views, or in several lights,
/// with the same colours: the bunny's curvature map, render of a cached
/// model, 15.37 → 15.0 M wasm fuel; `overhang` 13.73 → 12.8 M.
pub fn resolve(mesh: &Mesh, config: &Config, space: ColorSpace) -> Result<Arc<BaseColors>> {
    let asked = !config.highlight.is_empty()
        || !config.materials.is_empty()
        || config.color_map != ColorMap::Off;
    if !asked && mesh.vertex_colors.is_none() && mesh.face_colors.is_none() {
        return Ok(Arc::new(BaseColors::default()));
    }
    mesh.base_colors
        .get_or_try_make(ColorKey::of(config, space), || compute(mesh, config, space))
}

/// [`resolve`] without the memo.
fn compute(mesh: &Mesh, config: &Config, space: ColorSpace) -> Result<BaseColors> {
    let by_group = lookup(
        "highlight",
        "groups (OBJ `g`/`o`)",
        &mesh.group_names,
        mesh.face_groups.is_some(),
        config.highlight.iter().map(|(n, s)| (n.as_str(), s.color)),
        space,
    )?;
    let by_material = lookup(
        "materials",
        "materials (OBJ `usemtl`)",
        &mesh.material_names,
        mesh.face_materials.is_some(),
        config.materials.iter().map(|(n, c)| (n.as_str(), Some(*c))),
        space,
    )?;
    let highlighted = by_group.iter().any(Option::is_some);
    let with_materials = by_material.iter().any(Option::is_some);
    let file = |v: &Option<Vec<[f32; 3]>>| {
        v.as_ref()
            .map(|v| v.iter().map(|c| space.rgb(*c)).collect::<Vec<_>>())
    };
    if !highlighted && !with_materials && config.color_map == ColorMap::Off {
        // The file's colours as they are.
        return Ok(BaseColors {
            face: file(&mesh.face_colors),
            vertex: file(&mesh.vertex_colors),
            face_wins: None,
        });
    }
    // Through a pointer wasm-opt cannot see through (it inlines a function
    // of one caller): inlined, this function was 19 KB that wasmi
    // translated on every first call (7 fuel a byte), colours mixed or not
    // (bunny first call 29.07 → 28.96 M fuel).
    type Mixed = fn(
        &Mesh,
        &Config,
        ColorSpace,
        Vec<Option<[f32; 3]>>,
        Vec<Option<[f32; 3]>>,
    ) -> Result<BaseColors>;
    std::hint::black_box(mixed as Mixed)(mesh, config, space, by_group, by_material)
}

/// [`resolve`] when a colour map, `highlight` or `materials` applies.
fn mixed(
    mesh: &Mesh,
    config: &Config,
    space: ColorSpace,
    by_group: Vec<Option<[f32; 3]>>,
    by_material: Vec<Option<[f32; 3]>>,
) -> Result<BaseColors> {
    let file = |v: &Option<Vec<[f32; 3]>>| {
        v.as_ref()
            .map(|v| v.iter().map(|c| space.rgb(*c)).collect::<Vec<_>>())
    };
    let (map_vertex, map_face) = match config.color_map {
        ColorMap::Off => (None, None),
        ColorMap::Curvature => (Some(curvature_colors(mesh, config, space)), None),
        ColorMap::Scalar => (Some(scalar_colors(mesh, config, space)?), None),
        ColorMap::Overhang => (None, Some(overhang_colors(mesh, config, space))),
    };
    let vertex = map_vertex.or_else(|| file(&mesh.vertex_colors));
    // A per-vertex map with no `highlight` colour over it: every face
    // interpolates the map, which the per-face sources below would only
    // find out face by face (bunny curvature, render of a cached model:
    // 15.67 → 15.3 M wasm fuel).
    let per_vertex_map = matches!(config.color_map, ColorMap::Curvature | ColorMap::Scalar);
    if per_vertex_map && by_group.iter().all(Option::is_none) {
        return Ok(BaseColors {
            face: None,
            vertex,
            face_wins: None,
        });
    }
    let nf = mesh.indices.len();
    let group = |f: usize| mesh.face_groups.as_ref().map(|g| g[f] as usize);
    let material = |f: usize| mesh.face_materials.as_ref().map(|m| m[f] as usize);
    let sources: Vec<Source> = (0..nf)
        .map(|f| {
            if let Some(c) = group(f).and_then(|g| by_group.get(g).copied().flatten()) {
                return Source::Face(c);
            }
            match (config.color_map, &map_face) {
                (ColorMap::Curvature | ColorMap::Scalar, _) => return Source::Vertex,
                (ColorMap::Overhang, Some(fc)) => return Source::Face(fc[f]),
                _ => {}
            }
            if let Some(c) = material(f).and_then(|m| by_material.get(m).copied().flatten()) {
                return Source::Face(c);
            }
            if mesh.vertex_colors.is_some() {
                return Source::Vertex;
            }
            match &mesh.face_colors {
                Some(fc) => Source::Face(space.rgb(fc[f])),
                None => Source::Default,
            }
        })
        .collect();

    let uniform = space.color(config.color);
    let any_vertex = sources.contains(&Source::Vertex);
    let all_vertex = sources.iter().all(|s| *s == Source::Vertex);
    let face_color = |s: &Source| match s {
        Source::Face(c) => *c,
        Source::Default | Source::Vertex => uniform,
    };
    Ok(if all_vertex {
        BaseColors {
            face: None,
            vertex,
            face_wins: None,
        }
    } else if !any_vertex {
        let default_only = sources.iter().all(|s| *s == Source::Default);
        BaseColors {
            face: (!default_only).then(|| sources.iter().map(face_color).collect()),
            vertex: None,
            face_wins: None,
        }
    } else {
        BaseColors {
            face: Some(sources.iter().map(face_color).collect()),
            vertex,
            face_wins: Some(sources.iter().map(|s| *s != Source::Vertex).collect()),
        }
    })
}

/// The colour of each of the model's names (`None`: not listed, or listed
/// without a colour), checking every listed name exists.
fn lookup<'a>(
    key: &str,
    what: &str,
    names: &[String],
    present: bool,
    entries: impl Iterator<Item = (&'a str, Option<Rgb>)>,
    space: ColorSpace,
) -> Result<Vec<Option<[f32; 3]>>> {
    let mut table = vec![None; names.len()];
    // The names a user can write: not the "" of faces before any `usemtl`.
    let known: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| !n.is_empty())
        .collect();
    for (name, color) in entries {
        let found = present
            .then(|| names.iter().position(|n| n == name))
            .flatten();
        let Some(id) = found else {
            if known.is_empty() || !present {
                bail!("{key}.{name}: the model has no {what}");
            }
            let hint = match did_you_mean(name, &known) {
                Some(s) => format!("did you mean `{s}`? "),
                None => String::new(),
            };
            const SHOWN: usize = 24;
            let mut list = known[..known.len().min(SHOWN)].join(", ");
            if known.len() > SHOWN {
                list.push_str(&format!(", … ({} in all)", known.len()));
            }
            bail!("{key}.{name}: the model has no such name; {hint}(its {what}: {list})");
        };
        table[id] = color.map(|c| space.color(c));
    }
    Ok(table)
}

/// `t` in 0..=1 through the palette's stops (sRGB, linear between stops).
pub fn palette_color(stops: &[[f32; 3]], t: f32) -> [f32; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (stops.len() - 1) as f32;
    let k = (x as usize).min(stops.len() - 2);
    let u = x - k as f32;
    let (a, b) = (stops[k], stops[k + 1]);
    [0, 1, 2].map(|j| a[j] + (b[j] - a[j]) * u)
}

/// `color_map_palette` (or the default) sampled 64 times per gradient
/// segment in the lighting space, linear between samples: the stops fall
/// on samples, and a lerp over 1/64 of a segment differs from the exact
/// decoded colour by under 1/2000.
pub struct Palette {
    table: Vec<[f32; 3]>,
}

impl Palette {
    pub const PER_SEGMENT: usize = 64;

    pub fn new(config: &Config, space: ColorSpace) -> Palette {
        let stops: Vec<[f32; 3]> = if config.color_map_palette.len() >= 2 {
            config.color_map_palette.iter().map(|c| c.0).collect()
        } else {
            DEFAULT_PALETTE.to_vec()
        };
        let steps = Self::PER_SEGMENT * (stops.len() - 1);
        Palette {
            table: (0..=steps)
                .map(|k| space.rgb(palette_color(&stops, k as f32 / steps as f32)))
                .collect(),
        }
    }

    /// The colour at `t` (clamped to 0..=1; NaN is 0).
    #[inline]
    pub fn at(&self, t: f32) -> [f32; 3] {
        let steps = self.table.len() - 1;
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let x = t * steps as f32;
        let k = (x as usize).min(steps - 1);
        let u = x - k as f32;
        let (a, b) = (self.table[k], self.table[k + 1]);
        [0, 1, 2].map(|j| a[j] + (b[j] - a[j]) * u)
    }
}

/// Curvature map: |H| (smoothed `vertex_smoothing` times) over its 95th
/// percentile through the palette: 0 (flat) the first colour, the model's
/// most curved 5 % the last. A model whose 95th percentile is under
/// 1/(10⁴ × its size) is flat: all the first colour.
fn curvature_colors(mesh: &Mesh, config: &Config, space: ColorSpace) -> Vec<[f32; 3]> {
    let curvature = mesh.curvature();
    let h = curvature.smoothed(mesh, config.vertex_smoothing);
    let mut magnitudes: Vec<f32> = h
        .iter()
        .zip(&curvature.weld)
        .enumerate()
        .filter(|(i, (_, &w))| w as usize == *i)
        .map(|(_, (v, _))| v.abs())
        .collect();
    let scale = if magnitudes.is_empty() {
        0.0
    } else {
        let k = ((magnitudes.len() - 1) as f64 * CURVATURE_PERCENTILE) as usize;
        *magnitudes.select_nth_unstable_by(k, f32::total_cmp).1
    };
    let size = diagonal(mesh);
    let palette = Palette::new(config, space);
    let flat = !(scale as f64 * size > 1e-4);
    h.iter()
        .map(|v| palette.at(if flat { 0.0 } else { v.abs() / scale }))
        .collect()
}

/// The length of the bounding box's diagonal.
fn diagonal(mesh: &Mesh) -> f64 {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let d: f64 = (0..3).map(|k| f64::from(hi[k] - lo[k]).powi(2)).sum();
    if d.is_finite() {
        d.sqrt()
    } else {
        0.0
    }
}

/// Scalar map: `scalar_function` at each vertex's original (file)
/// coordinates, min → 0, max → 1 over the finite values, through the
/// palette. +∞ takes the last colour; −∞ and NaN the first; a constant
/// function the first everywhere.
fn scalar_colors(mesh: &Mesh, config: &Config, space: ColorSpace) -> Result<Vec<[f32; 3]>> {
    let program =
        crate::expr::compile(&config.scalar_function).map_err(|e| e.context("scalar_function"))?;
    let values = program.eval_all((0..mesh.positions.len()).map(|i| mesh.world_position(i)));
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let range = hi - lo;
    let palette = Palette::new(config, space);
    Ok(values
        .iter()
        .map(|&v| {
            let t = if v == f64::INFINITY {
                1.0
            } else if !v.is_finite() {
                0.0
            } else if range > 0.0 {
                (v - lo) / range
            } else {
                0.0
            };
            palette.at(t as f32)
        })
        .collect())
}

/// Overhang map (per face): a face needs support — red — when it faces
/// downwards (against `up`) and its surface leans more than
/// `overhang_angle` from vertical, i.e. the angle between its normal and
/// straight down is under 90° − `overhang_angle`: 0° marks every
/// downward-facing face, 90° none. Faces lying on the build plate (all
/// three vertices within 0.1 % of the model's height of its lowest
/// point) are supported: green, like every other face.
fn overhang_colors(mesh: &Mesh, config: &Config, space: ColorSpace) -> Vec<[f32; 3]> {
    let up = glam::DVec3::from_array(config.up)
        .normalize_or_zero()
        .as_vec3();
    let normals = mesh.face_normals();
    let outward = if mesh.is_inside_out() { -1.0 } else { 1.0 };
    let height = |i: u32| glam::Vec3::from_array(mesh.positions[i as usize]).dot(up);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &i in mesh.indices.iter().flatten() {
        let h = height(i);
        lo = lo.min(h);
        hi = hi.max(h);
    }
    let bed = lo + 1e-3 * (hi - lo);
    let threshold = libm::sin(config.overhang_angle.to_radians()) as f32 + 1e-5;
    let (red, green) = (space.rgb(OVERHANG_RED), space.rgb(OVERHANG_GREEN));
    mesh.indices
        .iter()
        .zip(normals.iter())
        .map(|(t, n)| {
            let down = -n.dot(up) * outward;
            let on_bed = t.iter().all(|&i| height(i) <= bed);
            if down > threshold && !on_bed {
                red
            } else {
                green
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
