//! Vector output: `format: "svg"`, the visible surface as merged flat-colour polygons.
//!
//! Stages, one file each: [`project`] (triangles → clipped screen polygons
//! with depth planes), [`visibility`] (exact hidden-surface removal: each
//! face minus what nearer faces cover, as convex pieces), [`merge`] (pieces
//! of one colour snapped to the output grid and merged into boundary loops,
//! then outset against seams), [`edges`] (wireframe, stroke and outline
//! lines) and [`write`] (the SVG text). No pixel plane is allocated: the
//! pass graph is not involved.
//!
//! Colours come from the same [`Lighting`] and [`Surface`] as the PNG, one
//! colour per face (see [`face_color`]), encoded to 8-bit sRGB as the PNG's
//! resolve does, which is also what makes equal colours (and merging) common.

pub mod edges;
pub mod merge;
pub mod project;
pub mod visibility;
pub mod write;

use glam::Vec3;

use crate::camera;
use crate::color::{quantize, srgb_encoder};
use crate::config::{Config, RenderMode, Rgb};
use crate::geometry::Mesh;
use crate::shading::lighting::{unit, ColorSpace};
use crate::shading::{GroupStyles, Lighting, Material, Surface};
use crate::{bail, Result};

use edges::{EdgeSet, Segment};
use merge::{Loops, Point};
use project::Faces;
use visibility::{by_face, Piece};

/// Output grid units per pixel: coordinates are integers in 1/8 pixel
/// (the view box is 8× the pixel size), which is finer than any pixel
/// the image is shown at below 8× zoom and keeps most coordinates to 3
/// or 4 digits (relative moves to 1 or 2).
pub const GRID: i64 = 8;

/// How far each opaque fill region grows, in grid units (1/8 pixel): an
/// overlap under neighbouring regions so that anti-aliased renderers
/// show no background through the seam between two colours.
const OUTSET: f64 = 1.0;

/// The largest SVG side, in pixels (as the config's own limit).
const MAX_SIDE: u32 = 16384;

/// `f64::min`/`max` are calls to `fmin`/`fmax` in wasm (their NaN and
/// signed-zero rules differ from `f64.min`); a compare-and-select is one
/// instruction. Equal for the finite values the SVG stages use.
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// Render `mesh` with `config` as an SVG document.
pub fn render(mesh: &Mesh, config: &Config) -> Result<String> {
    if mesh.is_point_set() {
        bail!(
            "the model is a point cloud ({} points, no faces); point clouds are not supported yet",
            mesh.vertex_count()
        );
    }
    if mesh.triangle_count() == 0 {
        bail!("the model has no triangles to render");
    }
    let (w, h) = (config.width, config.height);
    if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
        bail!(
            "width × height: {w} × {h} pixels is outside 1 × 1 ..= {MAX_SIDE} × {MAX_SIDE} pixels"
        );
    }
    let camera = camera::resolve(config, mesh, w as f64 / h as f64)?;
    let flip = mesh.is_inside_out();
    let space = ColorSpace::of(config);
    let lighting = Lighting::new(config, &camera, mesh);
    let view_proj = camera.view_proj;
    let encode = |c: [f32; 3]| -> [u8; 3] {
        if config.gamma_correction {
            let e = srgb_encoder();
            c.map(|x| e.encode(x))
        } else {
            c.map(quantize)
        }
    };

    let mut doc = write::Doc::new(w, h, GRID);
    let background = config.background.map(|c| space.color(c));
    if let Some(bg) = background {
        doc.background(encode(bg));
    }
    // Opacity over a background is mixed into the colours in the lighting
    // space, as the PNG's resolve does; over transparency it is the group's.
    let premix = background.filter(|_| config.opacity < 1.0 && config.mode != RenderMode::XRay);
    let group_opacity = config.opacity < 1.0 && premix.is_none();
    if group_opacity {
        doc.open_group(&format!(" opacity=\"{}\"", round3(config.opacity)));
    }
    let fill_color = |c: [f32; 3]| -> [u8; 3] {
        match premix {
            Some(bg) => {
                let a = config.opacity;
                let mut m = [0.0; 3];
                for k in 0..3 {
                    m[k] = c[k].clamp(0.0, 1.0) * a + bg[k] * (1.0 - a);
                }
                encode(m)
            }
            None => encode(c),
        }
    };
    let line_color = |c: Rgb| fill_color(space.color(c));

    let surface = crate::probe::within("svg surface", || Surface::new(mesh, config))?;
    // Tone mapped as the PNG's tonemap pass does, per face here.
    let tone = (config.tone_mapping.method != crate::config::ToneMethod::None).then(|| {
        crate::passes::tonemap::TonemapParams {
            method: config.tone_mapping.method,
            exposure: config.tone_mapping.exposure,
        }
    });
    let shade = |faces: &Faces, f: usize| {
        let c = face_color(&surface, &lighting, faces, f);
        tone.map_or(c, |t| c.map(|x| t.map(x)))
    };
    let (w32, h32) = (w, h);
    let groups = GroupStyles::of(mesh, config);
    // The pieces lines are cut from (stroke, outline, solid+wireframe).
    let mut lit: Option<(Faces, Vec<Piece>)> = None;
    match config.mode {
        RenderMode::Solid | RenderMode::SolidWireframe => {
            let cull = config.cull_backface;
            let faces = crate::probe::within("svg project", || {
                project::project(mesh, view_proj, w32, h32, flip, |away| !(cull && away))
            });
            let alpha: Vec<f32> = faces
                .source
                .iter()
                .map(|&t| groups.alpha_of(t as usize))
                .collect();
            let opaque = |f: usize| alpha[f] >= 1.0;
            let mut pieces = crate::probe::within("svg visibility", || {
                visibility::visible_pieces(&faces, opaque, opaque, w32, h32)
            });
            emit_fills(&mut doc, &pieces, |f| fill_color(shade(&faces, f)), None);
            if groups.alpha.is_some() {
                // Translucent groups: each face minus the opaque surface in
                // front of it, drawn back to front over the opaque layer.
                let clear = visibility::visible_pieces(&faces, |f| !opaque(f), opaque, w32, h32);
                emit_translucent(&mut doc, &faces, &clear, &alpha, |f| {
                    fill_color(shade(&faces, f))
                });
                pieces.extend(clear);
                // Stable: a face's pieces stay together and in order.
                pieces.sort_by_key(|(f, _)| *f);
            }
            lit = Some((faces, pieces));
        }
        RenderMode::XRay => {
            // Back faces opaque (the nearest one), then every front face in
            // front of them, translucent.
            let faces = crate::probe::within("svg project", || {
                project::project(mesh, view_proj, w32, h32, flip, |_| true)
            });
            let away = faces.facing_away.clone();
            let back = crate::probe::within("svg visibility", || {
                visibility::visible_pieces(&faces, |f| away[f], |f| away[f], w32, h32)
            });
            emit_fills(&mut doc, &back, |f| fill_color(shade(&faces, f)), None);
            let front = crate::probe::within("svg visibility", || {
                visibility::visible_pieces(&faces, |f| !away[f], |f| away[f], w32, h32)
            });
            emit_fills(
                &mut doc,
                &front,
                |f| fill_color(shade(&faces, f)),
                Some(config.xray_opacity),
            );
            lit = Some((faces, front));
        }
        RenderMode::Wireframe => {
            let segs =
                crate::probe::within("svg edges", || edges::all_edges(mesh, view_proj, w32, h32));
            let color = config.wireframe.color.unwrap_or(config.color);
            doc.lines(
                line_color(color),
                config.wireframe.width,
                &snap_segments(&segs),
            );
        }
    }
    if let Some((faces, pieces)) = &lit {
        let mut visible_all: Option<Vec<Segment>> = None;
        let mut all = || {
            visible_all
                .get_or_insert_with(|| edges::visible_edges(mesh, faces, pieces, &[], EdgeSet::All))
                .clone()
        };
        if config.mode == RenderMode::SolidWireframe {
            let color = config
                .wireframe
                .color
                .unwrap_or(Rgb(config.color.0.map(|c| c * AUTO_EDGE_DARKEN)));
            doc.lines(
                line_color(color),
                config.wireframe.width,
                &snap_segments(&all()),
            );
        }
        if let Some(c) = config.stroke.color.filter(|_| config.stroke.width > 0.0) {
            // A group's own stroke replaces the global one on its faces.
            let segs = if groups.strokes.is_some() {
                let own: Vec<_> = pieces
                    .iter()
                    .filter(|(f, _)| groups.stroke_of(faces.source[*f] as usize).is_none())
                    .cloned()
                    .collect();
                edges::visible_edges(mesh, faces, &own, &[], EdgeSet::All)
            } else {
                all()
            };
            doc.lines(line_color(c), config.stroke.width, &snap_segments(&segs));
        }
        // Per-group strokes: the visible edges of the group's faces, in the
        // group's colour and width, over the global stroke.
        if let Some((_, lines)) = &groups.strokes {
            for (g, line) in lines.iter().enumerate() {
                let Some((c, width)) = *line else { continue };
                let own: Vec<_> = pieces
                    .iter()
                    .filter(|(f, _)| groups.group_of(faces.source[*f] as usize) == Some(g))
                    .cloned()
                    .collect();
                let segs = edges::visible_edges(mesh, faces, &own, &[], EdgeSet::All);
                doc.lines(line_color(c), width, &snap_segments(&segs));
            }
        }
        if let Some(o) = &config.outline {
            let away = edges::facing_away_all(
                mesh,
                camera.perspective.then(|| camera.eye.to_array()),
                camera.to_eye(camera.target).to_array(),
                flip,
            );
            let segs = edges::visible_edges(mesh, faces, pieces, &away, EdgeSet::Silhouette);
            doc.lines(line_color(o.color), o.width, &snap_segments(&segs));
        }
    }
    if group_opacity {
        doc.close_group();
    }
    Ok(doc.finish())
}

/// The automatic wireframe colour over a solid: the model colour at this
/// fraction of its sRGB value (dark edges that keep the hue).
pub const AUTO_EDGE_DARKEN: f32 = 0.4;

fn round3(x: f32) -> f32 {
    (x * 1000.0).round() / 1000.0
}

/// Fill the visible pieces, one path per colour; `translucent`: the
/// fill-opacity of the layer (no outset then: overlaps would show).
fn emit_fills(
    doc: &mut write::Doc,
    pieces: &[Piece],
    color: impl Fn(usize) -> [u8; 3],
    translucent: Option<f32>,
) {
    let scale = GRID as f64;
    // Each stage over all faces at once: a probe mark per face cost more
    // fuel than the stage it measured.
    let keys: Vec<u32> = crate::probe::within("svg colour", || {
        by_face(pieces)
            .map(|(f, _)| {
                let c = color(f);
                (c[0] as u32) << 16 | (c[1] as u32) << 8 | c[2] as u32
            })
            .collect()
    });
    // The snapped pieces, and (colour, piece) to group them by colour in
    // a deterministic order: pieces of one colour keep the faces' order.
    let mut snapped = Loops::default();
    let mut items: Vec<(u32, u32)> = Vec::new();
    crate::probe::within("svg snap", || {
        for ((_, run), &key) in by_face(pieces).zip(&keys) {
            for (_, poly) in run {
                if merge::snap_into(poly, scale, &mut snapped) {
                    items.push((key, snapped.len() as u32 - 1));
                }
            }
        }
        items.sort_unstable();
    });
    if let Some(a) = translucent {
        doc.open_group(&format!(" fill-opacity=\"{}\"", round3(a)));
    }
    // Merged colour by colour, then outset, then written: one probe span
    // per stage, not per colour. `groups`: (colour, its merged loops' end).
    let mut merged = Loops::default();
    let mut groups: Vec<(u32, u32)> = Vec::new();
    crate::probe::within("svg merge", || {
        let mut merger = merge::Merger::default();
        let mut i = 0;
        while i < items.len() {
            let key = items[i].0;
            let mut j = i;
            while j < items.len() && items[j].0 == key {
                j += 1;
            }
            let group = &items[i..j];
            merger.merge(
                group.iter().map(|&(_, k)| snapped.get(k as usize)),
                &mut merged,
            );
            groups.push((key, merged.len() as u32));
            i = j;
        }
    });
    let loops = if translucent.is_none() {
        crate::probe::within("svg outset", || {
            let mut grown = Loops::default();
            let mut at = 0;
            for g in groups.iter_mut() {
                for k in at..g.1 as usize {
                    merge::outset_into(merged.get(k), OUTSET, &mut grown);
                }
                at = g.1 as usize;
                g.1 = grown.len() as u32;
            }
            grown
        })
    } else {
        merged
    };
    crate::probe::within("svg write", || {
        let mut at = 0;
        for &(key, end) in &groups {
            let rgb = [(key >> 16) as u8, (key >> 8) as u8, key as u8];
            doc.fill(rgb, (at..end as usize).map(|k| loops.get(k)));
            at = end as usize;
        }
    });
    if translucent.is_some() {
        doc.close_group();
    }
}

/// The translucent faces' visible `pieces` (in front of the opaque layer),
/// one path per face in back-to-front order of the faces' mean depth (ties:
/// the later face in front, as the PNG's A-buffer), each at its group's
/// `alpha` as `fill-opacity`. Exact against the opaque surface; between
/// translucent faces the order is per face (painter's), which is exact
/// unless two translucent faces interpenetrate or overlap cyclically. No
/// merge across faces: overlapping translucent layers must each blend.
fn emit_translucent(
    doc: &mut write::Doc,
    faces: &Faces,
    pieces: &[Piece],
    alpha: &[f32],
    color: impl Fn(usize) -> [u8; 3],
) {
    let scale = GRID as f64;
    let runs: Vec<(usize, &[Piece])> = by_face(pieces).collect();
    let mut order: Vec<(f64, usize)> = runs
        .iter()
        .enumerate()
        .map(|(i, (f, _))| {
            let poly = faces.polygon(*f);
            let n = poly.len() as f64;
            let c = poly
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
            (faces.depth(*f, c), i)
        })
        .collect();
    // Farthest first (NDC depth grows away from the eye).
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut open: Option<f32> = None;
    let (mut snapped, mut loops) = (Loops::default(), Loops::default());
    let mut merger = merge::Merger::default();
    for (_, i) in order {
        let (f, run) = &runs[i];
        snapped.clear();
        for (_, p) in run.iter() {
            merge::snap_into(p, scale, &mut snapped);
        }
        loops.clear();
        if snapped.is_empty() {
            continue;
        }
        merger.merge(snapped.iter(), &mut loops);
        if loops.is_empty() {
            continue;
        }
        let a = round3(alpha[*f]);
        if open != Some(a) {
            if open.is_some() {
                doc.close_group();
            }
            doc.open_group(&format!(" fill-opacity=\"{a}\""));
            open = Some(a);
        }
        doc.fill(color(*f), loops.iter());
    }
    if open.is_some() {
        doc.close_group();
    }
}

fn snap_segments(segs: &[Segment]) -> Vec<[Point; 2]> {
    let s = GRID as f64;
    segs.iter()
        .map(|seg| seg.map(|p| [merge::nearest(p[0] * s), merge::nearest(p[1] * s)]))
        .collect()
}

/// The colour of face `f` in the lighting space: the PNG's lighting
/// evaluated once, at the face's centroid. Flat: with the face normal.
/// Smooth: with the normalised mean of its three corner normals — the
/// normal the PNG interpolates at the centroid (exact there for a parallel
/// view). Vertex colours are averaged likewise. Normals are turned towards
/// the viewer as the PNG's shade pass does.
pub fn face_color(surface: &Surface, lighting: &Lighting, faces: &Faces, f: usize) -> [f32; 3] {
    let t = faces.source[f] as usize;
    let sign = if faces.back[f] { -1.0 } else { 1.0 };
    let tri = surface.indices[t];
    let n = match &surface.smooth {
        Some(cn) => unit(
            cn.corners[t]
                .iter()
                .map(|&c| Vec3::from_array(cn.normals[c as usize]))
                .sum::<Vec3>(),
        ),
        None => surface.face_normals[t],
    } * sign;
    let base = match surface.corner_colors(t) {
        Some((corners, _)) => {
            let mut c = [0.0; 3];
            for corner in corners {
                for k in 0..3 {
                    c[k] += corner[k] / 3.0;
                }
            }
            c
        }
        None => lighting.base,
    };
    // The centroid, scaled like the lighting's eye and lights (`view_scale`).
    let p = tri
        .iter()
        .map(|&i| Vec3::from_array(surface.positions[i as usize]))
        .sum::<Vec3>()
        / 3.0
        * lighting.view_scale;
    let v = match lighting.view_dir {
        Some(v) => Vec3::from_array(v),
        None => unit(Vec3::from_array(lighting.eye) - p),
    };
    let material = surface.material(t, &lighting.material);
    light(lighting, base, p, n, v, &material)
}

/// The one call into the lighting model (kept to one place so the SVG
/// follows whatever the model becomes).
#[inline]
fn light(lighting: &Lighting, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
    lighting.light(base, p, n, v, m)
}
