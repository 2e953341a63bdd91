//! transparency: the translucent triangles (x-ray's front faces, `highlight`'s group `opacity`) blended in depth order per sample over the opaque surface.
//!
//! Reads `raster.tri` and `raster.depth` (the nearest opaque surface) and the
//! opaque colour (`shade.color` or `stroke.color`). Writes
//! `transparency.color` (tile, f32 ×4: premultiplied r, g, b, a in the
//! lighting space, every sample; a = 0 where nothing is) in the tiles with
//! translucent triangles ([`Setup::translucent_bin_of`]), and zero in the
//! others: there its readers (the resolve, the wireframe) take the opaque
//! layer itself ([`OpaqueLayer`]), the values it would have held. Present
//! only when the frame has translucent triangles.
//!
//! Exact order-independent transparency, an A-buffer per tile: the tile's
//! translucent sub-triangles are rasterized with the same watertight spans
//! as the opaque pass, and every fragment in front of the opaque depth is
//! kept (sample, depth) with its colour, lit a span at a time and finished
//! (tone map, stroke) with its alpha. Each sample keeps a list of its
//! fragments, sorts its own few by depth (ties: the later triangle in
//! front, as painter's order would), and they are composited back to
//! front over the opaque colour. There is no layer cap: a tile keeps all its
//! fragments, 28 bytes each with their colour and list link, in scratch lists that
//! grow with the depth complexity and are freed with the tile (and 4 bytes
//! a sample for the lists' heads). (Depth
//! peeling would have bounded memory but capped the layers and rasterized
//! the translucent triangles once per layer; a fixed k-list per sample
//! would cost k × 8 bytes for every sample, translucent or not.)

use std::sync::Arc;

use super::raster::{for_each_span, RasterOutputs, Setup, NONE, ONE};
use super::shade::RunShader;
use super::stroke::{line_coverage, StrokeParams};
use super::tonemap::TonemapParams;
use crate::graph::{Format, Graph, PlaneId, Scope};
use crate::shading::{Lighting, Surface};
use crate::simd::{F4, U4};

/// Declare the transparency pass over the opaque `raster` result and its colour.
pub fn add<'a>(
    graph: &mut Graph<'a>,
    raster: RasterOutputs,
    color: PlaneId,
    setup: Arc<Setup>,
    surface: Arc<Surface<'a>>,
    lighting: Lighting,
    strokes: StrokeParams,
    tonemap: Option<TonemapParams>,
) -> PlaneId {
    let mut pass = graph.pass("transparency");
    pass.read(raster.tri).read(raster.depth).read(color);
    let out = pass.write("color", Format::F32, 4, Scope::Tile);
    pass.run(move |ctx| {
        let t = ctx.tile;
        if setup.tile_is_empty(t.index) {
            return Ok(());
        }
        let (tw, th) = t.sample_size();
        let (ox, oy) = t.sample_origin();
        let ids = ctx.inputs[0].u32(0);
        let depth = ctx.inputs[1].f32(0);
        let under = [
            ctx.inputs[2].f32(0),
            ctx.inputs[2].f32(1),
            ctx.inputs[2].f32(2),
        ];
        let mut out = ctx.outputs[0].f32_channels_mut();
        let [r, g, b, a] = &mut out[..] else {
            crate::bail!("transparency: expected 4 channels")
        };
        if setup.translucent_bin_of(t.index).is_empty() {
            // Nothing translucent here: the readers take the opaque layer
            // (`OpaqueLayer`) instead of a copy of it, and the plane holds
            // zero, for dumps. (Copied, four samples at a time, it cost the
            // crankshaft example 27.8 M of its 234.4 M wasm fuel; read where
            // it is, 214.9 M in all.)
            let n = (tw * th) as usize;
            for p in [r, g, b, a] {
                p[..n].fill(0.0);
            }
            return Ok(());
        }
        let mut shader = RunShader::new(&setup, &surface, &lighting, (ox, oy));
        composite_tile(
            &setup,
            &mut shader,
            &strokes,
            tonemap.as_ref(),
            t.index,
            (ox, oy, tw, th),
            t.factor,
            (ids, depth, under),
            [r, g, b, a],
        );
        Ok(())
    });
    out
}

/// The opaque layer of a tile: `raster.tri`, `raster.depth` and its colour.
pub type Opaque<'a> = (&'a [u32], &'a [f32], [&'a [f32]; 3]);

/// Composite tile `tile` (`rect` = x, y, w, h in samples, `factor` samples
/// per pixel): the translucent fragments in front of `opaque`, over it, into
/// premultiplied RGBA `out`.
#[allow(clippy::too_many_arguments)]
pub fn composite_tile(
    setup: &Setup,
    shader: &mut RunShader,
    strokes: &StrokeParams,
    tonemap: Option<&TonemapParams>,
    tile: usize,
    rect: (u32, u32, u32, u32),
    factor: u32,
    opaque: Opaque,
    out: [&mut [f32]; 4],
) {
    let (ox, oy, tw, th) = rect;
    let n = (tw * th) as usize;
    let (ids, depth, under) = opaque;
    let [r, g, b, a] = out;
    let under = under.map(|p| &p[..n]);
    store_layer(
        &OpaqueLayer(&ids[..n], under),
        [&mut r[..n], &mut g[..n], &mut b[..n], &mut a[..n]],
    );
    let bin = setup.translucent_bin_of(tile);
    if bin.is_empty() {
        return;
    }

    // The fragments in front of the opaque surface (sample, depth), in
    // submission order, and what each adds over what is behind it: its
    // colour, finished as the opaque layer's is (tone mapped, clamped,
    // its triangle's stroke drawn), and its alpha. Each span is lit from
    // its first fragment to its last as one run ([`RunShader::run`]) into
    // a row of scratch, and finished there, its triangle's alpha, line and
    // the tone map's presence decided once a span, not once a fragment
    // (crankshaft example 273.8 → 251.5 M wasm fuel, x-ray skull 52.1 → 48.6 M).
    let mut frags: Vec<(u32, f32)> = Vec::new();
    let mut lit: Vec<[f32; 4]> = Vec::new();
    // Each sample's fragments as a list, latest first: `head[s]` the
    // latest fragment's index (NONE: none), `next[k]` the one before
    // fragment k. (A counting sort by sample, three passes over the
    // fragments and one over the samples, cost more: the crankshaft
    // example 242.6 → 234.4 M wasm fuel, the x-ray skull 20.84 → 20.12 M.)
    let mut head = vec![NONE; n];
    let mut next: Vec<u32> = Vec::new();
    let row_len = tw as usize + 4;
    let mut row = vec![0.0f32; 3 * row_len];
    let scale = 0.5 * factor as f32;
    let sx0 = ox as i64 * ONE + ONE / 2;
    // The first and the last sample holding a fragment: the sort and the
    // compositing walk only the samples between.
    let mut seen = (usize::MAX, 0usize);
    for &i in bin {
        let alpha = setup.alpha[i as usize];
        let line = strokes.line_of(setup, i);
        for_each_span(setup, i as usize, rect, |span| {
            let first = frags.len();
            for c in span.lo..=span.hi {
                let s = span.base + c;
                let z = span.z0 + span.dzdx * c as f32;
                if ids[s] == NONE || z < depth[s] {
                    next.push(head[s]);
                    head[s] = frags.len() as u32;
                    frags.push((s as u32, z));
                }
            }
            let Some(&(last, _)) = frags.get(first..).and_then(<[_]>::last) else {
                return;
            };
            // The span's row, and its first sample there (`base` is not
            // the row's start: the span's columns count from the box's).
            let y = span.base / tw as usize;
            let row_start = y * tw as usize;
            seen = (
                seen.0.min(frags[first].0 as usize),
                seen.1.max(last as usize),
            );
            let cols = frags[first].0 as usize - row_start..last as usize - row_start + 1;
            let (r, rest) = row.split_at_mut(row_len);
            let (g, b) = rest.split_at_mut(row_len);
            shader.run(i, y, cols.clone(), [&mut *r, &mut *g, &mut *b]);
            let at = lit.len();
            let new = &frags[first..];
            let rgb = [&*r, &*g, &*b];
            // Tone mapped like the opaque layer (the tonemap pass's operator).
            match tonemap {
                None => finish(&mut lit, new, row_start, rgb, alpha, |v| v),
                Some(t) => finish(&mut lit, new, row_start, rgb, alpha, |v| t.map(v)),
            }
            if let Some(line) = line {
                let half = line.width * scale;
                let sy = (oy as i64 + y as i64) * ONE + ONE / 2;
                let bands = setup.edge_bands(i as usize, sx0, sy, cols, half + 0.5);
                for (f, c) in frags[first..].iter().zip(&mut lit[at..]) {
                    let col = f.0 as usize - row_start;
                    if !bands.ranges.iter().any(|b| b.contains(&col)) {
                        continue;
                    }
                    let cover = line_coverage(bands.distance(col), half);
                    for k in 0..3 {
                        c[k] += (line.color[k] - c[k]) * cover;
                    }
                }
            }
        });
    }
    if frags.is_empty() {
        return;
    }
    /// `c` (alpha `c[3]`) over `under`, premultiplied.
    #[inline(always)]
    fn over([r, g, b, alpha]: [f32; 4], [cr, cg, cb, ca]: [f32; 4]) -> [f32; 4] {
        let rest = 1.0 - alpha;
        [
            r * alpha + cr * rest,
            g * alpha + cg * rest,
            b * alpha + cb * rest,
            alpha + ca * rest,
        ]
    }
    let mut layer: Vec<(f32, u32)> = Vec::new();
    for s in seen.0..=seen.1 {
        let latest = head[s];
        if latest == NONE {
            continue;
        }
        let mut c = [r[s], g[s], b[s], a[s]];
        let before = next[latest as usize];
        if before == NONE {
            // One fragment (most samples): nothing to sort.
            c = over(lit[latest as usize], c);
        } else {
            // The sample's fragments in submission order.
            layer.clear();
            let mut k = latest;
            while k != NONE {
                layer.push((frags[k as usize].1, k));
                k = next[k as usize];
            }
            layer.reverse();
            // Far to near; at equal depth the earlier triangle first, so the
            // later one ends on top. Insertion sort: a sample holds a few.
            for j in 1..layer.len() {
                let mut k = j;
                while k > 0 && layer[k - 1].0 < layer[k].0 {
                    layer.swap(k - 1, k);
                    k -= 1;
                }
            }
            for &(_, k) in &layer {
                c = over(lit[k as usize], c);
            }
        }
        [r[s], g[s], b[s], a[s]] = c;
    }
}

/// The colours of fragments `frags` (lit in `rgb` at their columns from
/// `row_start`) mapped by `map` and clamped, with `alpha`, onto `lit`.
#[inline(always)]
fn finish(
    lit: &mut Vec<[f32; 4]>,
    frags: &[(u32, f32)],
    row_start: usize,
    [r, g, b]: [&[f32]; 3],
    alpha: f32,
    map: impl Fn(f32) -> f32,
) {
    lit.extend(frags.iter().map(|f| {
        let c = f.0 as usize - row_start;
        let c = [r[c], g[c], b[c]].map(|v| map(v).clamp(0.0, 1.0));
        [c[0], c[1], c[2], alpha]
    }));
}

/// Premultiplied RGBA samples something is drawn over: the opaque solid,
/// a premultiplied plane, or nothing. Lanes = samples.
pub trait Layer {
    /// Samples `s..s + 4`, lanes = samples.
    fn four(&self, s: usize) -> [F4; 4];
    /// The alpha of samples `s..s + 4` alone.
    #[inline(always)]
    fn alpha4(&self, s: usize) -> F4 {
        self.four(s)[3]
    }
    /// The colour of samples `s..s + 4` alone.
    #[inline(always)]
    fn rgb4(&self, s: usize) -> [F4; 3] {
        let [r, g, b, _] = self.four(s);
        [r, g, b]
    }
    /// Sample `s`.
    fn one(&self, s: usize) -> [f32; 4];
    /// Samples `at..at + len` as a layer of their own (their `s` from 0).
    fn slice(&self, at: usize, len: usize) -> Self
    where
        Self: Sized;
}

/// Nothing: lines alone (`mode: "wireframe"`).
pub struct NoLayer;

/// The opaque solid: `raster.tri` and the shaded colour, clamped.
pub struct OpaqueLayer<'a>(pub &'a [u32], pub [&'a [f32]; 3]);

/// A premultiplied colour (`transparency.color`).
pub struct PremultipliedLayer<'a>(pub [&'a [f32]; 4]);

/// Samples `s..s + 4` of a plane (`s + 4` within it).
#[inline(always)]
pub fn four_of<T: Copy>(plane: &[T], s: usize) -> [T; 4] {
    let q = &plane[s..s + 4];
    [q[0], q[1], q[2], q[3]]
}

impl Layer for NoLayer {
    #[inline(always)]
    fn four(&self, _: usize) -> [F4; 4] {
        [F4::splat(0.0); 4]
    }
    #[inline(always)]
    fn one(&self, _: usize) -> [f32; 4] {
        [0.0; 4]
    }
    #[inline(always)]
    fn slice(&self, _: usize, _: usize) -> NoLayer {
        NoLayer
    }
}

impl OpaqueLayer<'_> {
    /// Which of samples `s..s + 4` the surface covers.
    #[inline(always)]
    fn covered(&self, s: usize) -> U4 {
        U4::load(&four_of(self.0, s)).eq(U4::splat(NONE)).not()
    }
}

impl Layer for OpaqueLayer<'_> {
    #[inline(always)]
    fn four(&self, s: usize) -> [F4; 4] {
        let covered = self.covered(s);
        let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
        let chan = |p: &[f32]| covered.select_f(F4::load(&four_of(p, s)).max(zero).min(one), zero);
        [
            chan(self.1[0]),
            chan(self.1[1]),
            chan(self.1[2]),
            covered.select_f(one, zero),
        ]
    }
    #[inline(always)]
    fn alpha4(&self, s: usize) -> F4 {
        self.covered(s).select_f(F4::splat(1.0), F4::splat(0.0))
    }
    #[inline(always)]
    fn one(&self, s: usize) -> [f32; 4] {
        if self.0[s] == NONE {
            return [0.0; 4];
        }
        let [r, g, b] = self.1.map(|p| p[s].clamp(0.0, 1.0));
        [r, g, b, 1.0]
    }
    #[inline(always)]
    fn slice(&self, at: usize, len: usize) -> Self {
        OpaqueLayer(&self.0[at..at + len], self.1.map(|p| &p[at..at + len]))
    }
}

impl Layer for PremultipliedLayer<'_> {
    #[inline(always)]
    fn four(&self, s: usize) -> [F4; 4] {
        self.0.map(|p| F4::load(&four_of(p, s)))
    }
    #[inline(always)]
    fn one(&self, s: usize) -> [f32; 4] {
        self.0.map(|p| p[s])
    }
    #[inline(always)]
    fn slice(&self, at: usize, len: usize) -> Self {
        PremultipliedLayer(self.0.map(|p| &p[at..at + len]))
    }
}

/// `layer`'s samples into `out` (as many as its planes hold), four at a time.
#[inline(always)]
pub fn store_layer(layer: &impl Layer, out: [&mut [f32]; 4]) {
    let n = out[0].len();
    let lanes = n / 4 * 4;
    let [r, g, b, a] = out;
    for s in (0..lanes).step_by(4) {
        for (plane, v) in [&mut *r, &mut *g, &mut *b, &mut *a]
            .into_iter()
            .zip(layer.four(s))
        {
            if let Ok(d) = <&mut [f32; 4]>::try_from(&mut plane[s..s + 4]) {
                v.store(d);
            }
        }
    }
    for s in lanes..n {
        [r[s], g[s], b[s], a[s]] = layer.one(s);
    }
}

#[cfg(test)]
mod tests {
    use glam::Mat4;

    use super::*;
    use crate::geometry::{Mesh, MeshBuilder};
    use crate::graph::FrameSize;
    use crate::passes::raster::{rasterize_tile, Layers, RasterParams};
    use crate::passes::shade::shade_tile;
    use crate::shading::Exponent;

    /// Three axis-aligned squares in NDC (identity view-projection), the
    /// first nearest; `ccw[k]` winds square k counter-clockwise (front-facing).
    /// Each square is its own group, with its own face colour.
    fn squares(z: [f32; 3], ccw: [bool; 3]) -> Mesh {
        let mut b = MeshBuilder::default();
        for k in 0..3 {
            let (x0, x1, y0, y1) = [
                (-0.8, 0.4, -0.8, 0.4),
                (-0.4, 0.8, -0.4, 0.8),
                (-0.9, 0.9, -0.9, 0.9),
            ][k];
            let v = b.positions.len() as u32;
            let zk = z[k] as f64;
            b.positions
                .extend([[x0, y0, zk], [x1, y0, zk], [x1, y1, zk], [x0, y1, zk]]);
            let (q0, q1) = if ccw[k] {
                ([v, v + 1, v + 2], [v, v + 2, v + 3])
            } else {
                ([v, v + 2, v + 1], [v, v + 3, v + 2])
            };
            b.indices.extend([q0, q1]);
            b.face_groups.extend([k as u16, k as u16]);
        }
        b.group_names = vec!["a".into(), "b".into(), "c".into()];
        let ndc: Vec<[f32; 3]> = b.positions.iter().map(|p| p.map(|c| c as f32)).collect();
        let mut m = b.finish();
        // Undo the recentring: the positions are the NDC ones above.
        m.positions = ndc;
        m
    }

    const COLORS: [[f32; 3]; 3] = [[0.9, 0.1, 0.1], [0.1, 0.8, 0.2], [0.2, 0.3, 0.7]];

    /// Lighting that gives every sample its base colour (ambient 1, no specular).
    fn flat_light() -> Lighting {
        use crate::shading::lighting::{ColorSpace, Emitter, Material, Model, Source};
        Lighting {
            base: [0.5; 3],
            material: Material::new(0.0, 8.0, 1.0),
            lights: vec![Source {
                emitter: Emitter::Directional {
                    towards: [0.0, 0.0, 1.0],
                },
                radiance: [1.0; 3],
            }],
            hemisphere: None,
            up: [0.0, 1.0, 0.0],
            view_dir: Some([0.0, 0.0, 1.0]),
            eye: [0.0; 3],
            view_scale: 1.0,
            fresnel: (0.0, Exponent::new(5.0)),
            model: Model::BlinnPhong,
            sss: None,
            space: ColorSpace { linear: true },
        }
    }

    /// Render the squares through raster → shade → transparency in one
    /// 48×48 tile; returns the premultiplied RGBA of sample (x, y).
    fn render(mesh: &Mesh, layers: Layers, cull: bool) -> impl Fn(u32, u32) -> [f32; 4] {
        render_lit(mesh, layers, cull, flat_light(), &StrokeParams::default()).0
    }

    /// [`render`] under `light`, and each sample's colour as
    /// [`SampleShader`] lights it, one sample at a time, on the nearest
    /// translucent triangle covering it (black where none does).
    fn render_lit(
        mesh: &Mesh,
        layers: Layers,
        cull: bool,
        light: Lighting,
        strokes: &StrokeParams,
    ) -> (impl Fn(u32, u32) -> [f32; 4], impl Fn(u32, u32) -> [f32; 3]) {
        let frame = FrameSize {
            width: 48,
            height: 48,
            factor: 1,
        };
        let setup = Setup::layered(
            mesh,
            Mat4::IDENTITY,
            frame,
            RasterParams {
                cull_backface: cull,
                flip_winding: false,
            },
            layers,
        );
        let faces = mesh.face_groups.clone().unwrap_or_default();
        let surface = Surface {
            positions: &mesh.positions,
            indices: &mesh.indices,
            face_normals: mesh.face_normals(),
            smooth: None,
            colors: Arc::new(crate::shading::colors::BaseColors {
                face: Some(faces.iter().map(|&g| COLORS[g as usize]).collect()),
                ..Default::default()
            }),
            face_material: None,
            materials: Vec::new(),
        };
        let rect = (0, 0, 48, 48);
        let n = 48 * 48;
        let (mut ids, mut depth) = (vec![0u32; n], vec![0f32; n]);
        rasterize_tile(&setup, 0, rect, &mut ids, &mut depth);
        let (mut cr, mut cg, mut cb) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        shade_tile(
            &setup,
            &surface,
            &light,
            rect,
            &ids,
            [&mut &mut cr[..], &mut &mut cg[..], &mut &mut cb[..]],
        );
        let mut out = [vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]];
        let [r, g, b, a] = &mut out;
        let mut shader = RunShader::new(&setup, &surface, &light, (rect.0, rect.1));
        composite_tile(
            &setup,
            &mut shader,
            strokes,
            None,
            0,
            rect,
            1,
            (&ids, &depth, [&cr, &cg, &cb]),
            [r, g, b, a],
        );
        let mut nearest = vec![(f32::INFINITY, NONE); n];
        for &i in setup.translucent_bin_of(0) {
            for_each_span(&setup, i as usize, rect, |span| {
                for c in span.lo..=span.hi {
                    let z = span.z0 + span.dzdx * c as f32;
                    if z < nearest[span.base + c].0 {
                        nearest[span.base + c] = (z, i);
                    }
                }
            });
        }
        let mut one = crate::passes::shade::SampleShader::new(&setup, &surface, &light);
        let lit: Vec<[f32; 3]> = (0..n)
            .map(|s| match nearest[s].1 {
                NONE => [0.0; 3],
                id => one.color(id, (s % 48) as i64 * 256 + 128, (s / 48) as i64 * 256 + 128),
            })
            .collect();
        (
            move |x, y| {
                let s = (y * 48 + x) as usize;
                [out[0][s], out[1][s], out[2][s], out[3][s]]
            },
            move |x, y| lit[(y * 48 + x) as usize],
        )
    }

    #[test]
    fn translucent_samples_are_lit_where_they_are() {
        // A point light and a perspective view: the colour changes across
        // each square, so a fragment lit at another sample's place (a run
        // shifted along its row) shows. Only the nearest square, over
        // nothing, and in the tile's middle: its spans do not start at the
        // tile's left edge.
        let mut mesh = squares([0.2, 0.4, 0.6], [true; 3]);
        mesh.indices.truncate(2);
        let faces = mesh.face_groups.clone().unwrap_or_default();
        for p in &mut mesh.positions {
            p[0] = 0.25 + 0.5 * p[0];
        }
        let alpha = [0.5, 1.0, 1.0];
        let layers = Layers {
            group_alpha: Some((&faces, &alpha)),
            ..Layers::default()
        };
        let mut light = flat_light();
        light.material = crate::shading::lighting::Material::new(0.6, 16.0, 0.1);
        light.lights[0].emitter = crate::shading::lighting::Emitter::Point {
            position: [0.6, 0.5, 1.0],
            reach2: 1.6,
        };
        light.view_dir = None;
        light.eye = [0.0, 0.0, 2.0];
        let (px, lit) = render_lit(&mesh, layers, false, light, &StrokeParams::default());
        let mut checked = 0;
        let mut spread = (f32::INFINITY, 0f32);
        for y in 0..48 {
            for x in 0..48 {
                let got = px(x, y);
                if got[3] == 0.0 {
                    continue;
                }
                let c = lit(x, y).map(|v| v.clamp(0.0, 1.0));
                close(got, over(c, 0.5, [0.0; 4]));
                spread = (spread.0.min(c[0]), spread.1.max(c[0]));
                checked += 1;
            }
        }
        assert!(checked > 200, "{checked} samples");
        assert!(
            spread.1 - spread.0 > 0.05,
            "the light varies across the square: {spread:?}"
        );
    }

    #[test]
    fn a_translucent_triangle_draws_its_stroke() {
        // The nearest square alone, translucent, with a white 3-pixel line
        // on its edges: samples on its left edge are the line's colour
        // blended in, those inside the square's own colour, both at its
        // opacity over nothing.
        let mut mesh = squares([0.2, 0.4, 0.6], [true; 3]);
        mesh.indices.truncate(2);
        let faces = mesh.face_groups.clone().unwrap_or_default();
        let alpha = [0.5, 1.0, 1.0];
        let layers = Layers {
            group_alpha: Some((&faces, &alpha)),
            ..Layers::default()
        };
        let strokes = StrokeParams {
            global: Some(super::super::stroke::Line {
                color: [1.0; 3],
                width: 3.0,
            }),
            groups: None,
        };
        let (px, _) = render_lit(&mesh, layers, false, flat_light(), &strokes);
        // Square 0 spans x from -0.8 to 0.4 of NDC: columns 4.8 to 33.6.
        let (edge, inside) = (px(5, 20), px(15, 20));
        close(inside, over(COLORS[0], 0.5, [0.0; 4]));
        assert_eq!(edge[3], 0.5);
        assert!(
            edge[1] > inside[1] + 0.2,
            "edge {edge:?}, inside {inside:?}"
        );
        // The square's diagonal, shared by its two triangles, is drawn too.
        assert!(px(24, 23)[1] > inside[1] + 0.2, "{:?}", px(24, 23));
    }

    fn close(got: [f32; 4], want: [f32; 4]) {
        for k in 0..4 {
            assert!(
                (got[k] - want[k]).abs() < 1e-5,
                "got {got:?}, want {want:?}"
            );
        }
    }

    /// `over(c, α, under)`, premultiplied.
    fn over(c: [f32; 3], alpha: f32, under: [f32; 4]) -> [f32; 4] {
        let mut o = [0.0; 4];
        for k in 0..3 {
            o[k] = c[k] * alpha + under[k] * (1.0 - alpha);
        }
        o[3] = alpha + under[3] * (1.0 - alpha);
        o
    }

    #[test]
    fn group_opacity_composites_in_depth_order_not_submission_order() {
        // Depth order c (far, opaque) < b < a (near) is submission order;
        // then the reverse. Both give the closed form at every overlap.
        let alpha = [0.3, 0.6, 1.0];
        for z in [[0.2, 0.4, 0.6], [0.6, 0.4, 0.2]] {
            let mesh = squares(z, [true; 3]);
            let faces = mesh.face_groups.clone().unwrap_or_default();
            let layers = Layers {
                group_alpha: Some((&faces, &alpha)),
                ..Layers::default()
            };
            let px = render(&mesh, layers, true);
            // Sort the squares near to far as the pass must.
            let mut by_depth = [0usize, 1, 2];
            by_depth.sort_by(|&i, &j| z[i].total_cmp(&z[j]));
            let [near, mid, far] = by_depth;
            let under_far = if alpha[far] == 1.0 {
                [COLORS[far][0], COLORS[far][1], COLORS[far][2], 1.0]
            } else {
                over(COLORS[far], alpha[far], [0.0; 4])
            };
            let want = over(
                COLORS[near],
                alpha[near],
                over(COLORS[mid], alpha[mid], under_far),
            );
            // (24, 24) is inside all three squares.
            close(px(24, 24), want);
            // Outside every square: nothing.
            close(px(0, 0), [0.0; 4]);
        }
    }

    #[test]
    fn xray_front_faces_are_translucent_back_faces_opaque() {
        // Two front-facing squares (a nearest) over a back-facing one.
        let mesh = squares([0.2, 0.4, 0.6], [true, true, false]);
        let layers = Layers {
            front_alpha: Some(0.25),
            ..Layers::default()
        };
        let px = render(&mesh, layers, false);
        let c = COLORS[2];
        let back = [c[0], c[1], c[2], 1.0];
        let want = over(COLORS[0], 0.25, over(COLORS[1], 0.25, back));
        close(px(24, 24), want);
        // Only b over c: (42, 8) in y-down samples is x ≈ 0.77, y ≈ 0.65.
        close(px(42, 8), over(COLORS[1], 0.25, back));
        // Only c: opaque.
        close(px(2, 2), back);
    }

    #[test]
    fn the_opaque_layer_reads_as_its_copy_in_a_plane_does() {
        // Where a tile has no translucent triangle the plane is left zero
        // and the resolve and the wireframe read the opaque layer itself:
        // every read must give what the copy `store_layer` made would, to
        // the bit (clamped colours, alpha 1 or 0, NaN and -0 kept).
        let n = 64 + 3;
        let mut words = crate::testing::xorshift(0x9e37_79b9_7f4a_7c15);
        let ids: Vec<u32> = (0..n)
            .map(|_| if words() % 3 == 0 { NONE } else { 7 })
            .collect();
        let special = [f32::NAN, -0.0, 0.0, 1.0, -3.0, 7.5, f32::INFINITY];
        let mut value = |s: usize| match words() % 4 {
            0 => special[s % special.len()],
            _ => (words() >> 40) as f32 / (1u64 << 22) as f32 - 1.0,
        };
        let rgb: [Vec<f32>; 3] = std::array::from_fn(|_| (0..n).map(&mut value).collect());
        let opaque = OpaqueLayer(&ids, [&rgb[0][..], &rgb[1][..], &rgb[2][..]]);
        let mut copy = [vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]];
        {
            let [r, g, b, a] = &mut copy;
            store_layer(&opaque, [&mut r[..], &mut g[..], &mut b[..], &mut a[..]]);
        }
        let planes = PremultipliedLayer([&copy[0][..], &copy[1][..], &copy[2][..], &copy[3][..]]);
        let bits = |v: [F4; 4]| v.map(|c| c.lanes().map(f32::to_bits));
        for s in 0..n - 4 {
            assert_eq!(bits(opaque.four(s)), bits(planes.four(s)), "four({s})");
            assert_eq!(
                opaque.alpha4(s).lanes().map(f32::to_bits),
                planes.alpha4(s).lanes().map(f32::to_bits),
                "alpha4({s})"
            );
            let rgb4 = |l: &dyn Fn(usize) -> [F4; 3]| l(s).map(|c| c.lanes().map(f32::to_bits));
            assert_eq!(
                rgb4(&|s| opaque.rgb4(s)),
                rgb4(&|s| planes.rgb4(s)),
                "rgb4({s})"
            );
        }
        for s in 0..n {
            assert_eq!(
                opaque.one(s).map(f32::to_bits),
                planes.one(s).map(f32::to_bits),
                "one({s})"
            );
        }
        let (a, b) = (opaque.slice(5, 20), planes.slice(5, 20));
        for s in 0..20 {
            assert_eq!(
                a.one(s).map(f32::to_bits),
                b.one(s).map(f32::to_bits),
                "slice one({s})"
            );
        }
    }

    #[test]
    fn a_translucent_face_behind_the_opaque_one_is_hidden() {
        // a is opaque and nearest; b, translucent, is behind it.
        let mesh = squares([0.2, 0.4, 0.6], [true; 3]);
        let faces = mesh.face_groups.clone().unwrap_or_default();
        let alpha = [1.0, 0.5, 1.0];
        let layers = Layers {
            group_alpha: Some((&faces, &alpha)),
            ..Layers::default()
        };
        let px = render(&mesh, layers, true);
        let a = COLORS[0];
        close(px(24, 24), [a[0], a[1], a[2], 1.0]);
    }
}
