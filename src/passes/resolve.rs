//! resolve: samples to pixels — box filter, opacity, background, sRGB encoding to 8 bits.
//!
//! Reads `raster.tri` (which samples are covered) and the lit colour
//! (`shade.color` or `stroke.color`, tile, `factor`² samples per pixel) —
//! or, with [`add_premultiplied`], one premultiplied RGBA plane whose alpha
//! is the coverage (`transparency.color`, `wireframe.color`).
//! Writes `resolve.rgba` (frame, RGBA8, straight alpha) and, for FXAA,
//! `resolve.luma` (frame, f32: [`fxaa::luma`] of each pixel). Never culled in
//! a PNG render. Averaging happens in the lighting space (linear with
//! `gamma_correction`), so supersampled edges have the right brightness.
//!
//! The luma was a pass of its own that read every encoded pixel back (1.0 M
//! fuel on the default bunny); here it comes with the pixel, and the
//! background's (most of the image) is filled in bulk.

use std::sync::Arc;

use super::fxaa::luma;
use super::raster::{sixteen_uncovered, Setup, NONE};
use super::transparency::{Layer, OpaqueLayer, PremultipliedLayer};
use crate::color::{quantize, srgb_encoder, SrgbEncoder};
use crate::graph::{Format, Graph, PassCtx, PlaneId, Scope};
use crate::simd::{F4, U4};

#[derive(Clone, Debug, PartialEq)]
pub struct ResolveParams {
    /// Background in the lighting space; `None` = transparent.
    pub background: Option<[f32; 3]>,
    /// Global model opacity, 0..=1.
    pub opacity: f32,
    /// Encode with the sRGB curve (the lighting space is linear).
    pub srgb: bool,
}

impl ResolveParams {
    /// A premultiplied colour of coverage `c[3]` (> 0) over the background
    /// (opaque result), or kept translucent over none (straight alpha).
    #[inline(always)]
    fn over_background(&self, c: [f32; 4], encode: impl Fn(f32) -> u8) -> [u8; 4] {
        let a = c[3];
        match self.background {
            Some(bg) => {
                let rest = 1.0 - a;
                [
                    encode(c[0] + bg[0] * rest),
                    encode(c[1] + bg[1] * rest),
                    encode(c[2] + bg[2] * rest),
                    255,
                ]
            }
            None => {
                let inv = 1.0 / a;
                [
                    encode(c[0] * inv),
                    encode(c[1] * inv),
                    encode(c[2] * inv),
                    quantize(a),
                ]
            }
        }
    }
}

/// The planes resolve writes.
#[derive(Clone, Copy, Debug)]
pub struct Resolved {
    pub rgba: PlaneId,
    /// `resolve.luma`, when asked for (FXAA reads it).
    pub luma: Option<PlaneId>,
    /// The luma of the pixels no sample covers (the background's, 0 when
    /// transparent): FXAA skips the runs of them.
    pub background_luma: f32,
}

/// The luma of the background pixel `params` give.
fn background_luma(params: &ResolveParams) -> f32 {
    let encoder = srgb_encoder();
    background(params, |x| {
        if params.srgb {
            encoder.encode(x)
        } else {
            quantize(x)
        }
    })
    .1
}

/// The background pixel and its luma.
fn background(params: &ResolveParams, encode: impl Fn(f32) -> u8) -> ([u8; 4], f32) {
    let px = match params.background {
        Some(bg) => [encode(bg[0]), encode(bg[1]), encode(bg[2]), 255],
        None => [0, 0, 0, 0],
    };
    (px, luma(&px))
}

/// One tile's rows of the output planes: the RGBA8 image and the optional luma.
struct Rows<'a> {
    px: &'a mut [u8],
    luma: Option<&'a mut [f32]>,
    /// Index of the tile's top-left pixel in the band's planes, and the row stride.
    origin: usize,
    stride: usize,
    width: usize,
    /// A tile row of background, pixels and lumas, copied onto each row
    /// (one bulk copy a row: filling each row by doubling copies cost 0.6 M
    /// fuel on the default bunny, the template 0.1 M).
    empty_px: [u8; TILE_W * 4],
    empty_luma: [f32; TILE_W],
}

const TILE_W: usize = crate::graph::MAX_TILE as usize;

impl<'a> Rows<'a> {
    fn of(ctx: &'a mut PassCtx, empty: ([u8; 4], f32)) -> Rows<'a> {
        let t = ctx.tile;
        let stride = ctx.outputs[0].stride;
        let y0 = ctx.outputs[0].y0 as usize;
        let (rgba, rest) = ctx.outputs.split_at_mut(1);
        let mut empty_px = [0u8; TILE_W * 4];
        fill_rgba(&mut empty_px, empty.0);
        Rows {
            px: rgba[0].rgba8_mut(),
            luma: rest.first_mut().map(|p| p.f32_mut(0)),
            origin: (t.y as usize - y0) * stride + t.x as usize,
            stride,
            width: (t.w as usize).min(TILE_W),
            empty_px,
            empty_luma: [empty.1; TILE_W],
        }
    }

    /// Every row of a tile no triangle touches: the background, without a
    /// call a row (bunny resolve 500² 1.772 → 1.570 M fuel, 2000² 25.39 →
    /// 23.16 M).
    fn blank(&mut self, h: usize) {
        let w = self.width;
        let (px, luma) = (&self.empty_px[..w * 4], &self.empty_luma[..w]);
        for py in 0..h {
            let o = self.origin + py * self.stride;
            self.px[o * 4..(o + w) * 4].copy_from_slice(px);
            if let Some(l) = self.luma.as_deref_mut() {
                l[o..o + w].copy_from_slice(luma);
            }
        }
    }

    /// Row `py` of the tile: its pixels (RGBA8) and lumas, both filled with the background.
    fn row(&mut self, py: usize) -> (&mut [u8], Option<&mut [f32]>) {
        let (o, w) = (self.origin + py * self.stride, self.width);
        let px = &mut self.px[o * 4..(o + w) * 4];
        px.copy_from_slice(&self.empty_px[..w * 4]);
        let empty_luma = &self.empty_luma;
        let luma = self.luma.as_deref_mut().map(|l| {
            let l = &mut l[o..o + w];
            l.copy_from_slice(&empty_luma[..w]);
            l
        });
        (px, luma)
    }
}

/// Store pixel `x` of a row and its luma.
#[inline(always)]
fn put(px: &mut [u8], luma_row: &mut Option<&mut [f32]>, x: usize, p: [u8; 4]) {
    px[x * 4..x * 4 + 4].copy_from_slice(&p);
    if let Some(l) = luma_row {
        l[x] = luma(&p);
    }
}

pub fn add(
    graph: &mut Graph,
    tri: PlaneId,
    color: PlaneId,
    setup: Arc<Setup>,
    params: ResolveParams,
    with_luma: bool,
) -> Resolved {
    let mut pass = graph.pass("resolve");
    pass.read(tri).read(color);
    let rgba = pass.write("rgba", Format::Rgba8, 1, Scope::Frame);
    let luma_plane = with_luma.then(|| pass.write("luma", Format::F32, 1, Scope::Frame));
    let encoder = srgb_encoder();
    let resolved = Resolved {
        rgba,
        luma: luma_plane,
        background_luma: background_luma(&params),
    };
    pass.run(move |ctx| {
        let t = ctx.tile;
        let f = t.factor as usize;
        let (sw, _) = t.sample_size();
        let sw = sw as usize;
        let ids = ctx.inputs[0].u32(0);
        let input = &ctx.inputs[1];
        let (r, g, b) = (input.f32(0), input.f32(1), input.f32(2));
        let encode = |x: f32| {
            if params.srgb {
                encoder.encode(x)
            } else {
                quantize(x)
            }
        };
        // Pixels no triangle touches are the background: encode it once,
        // and each row starts as the background, in bulk.
        let empty = background(&params, encode);
        let blank = setup.tile_is_empty(t.index);
        let mut rows = Rows::of(ctx, empty);
        if blank {
            rows.blank(t.h as usize);
            return Ok(());
        }
        let w = t.w as usize;
        if f == 1 {
            // One sample per pixel: row slices zipped, no bounds checks in
            // the loop. Took the pass from 160 to about 40 native
            // instructions per pixel on the default cube.
            let alpha = params.opacity;
            for py in 0..t.h as usize {
                let (px, mut lum) = rows.row(py);
                let i = py * sw;
                let (ids, r, g, b) = (&ids[i..i + w], &r[i..i + w], &g[i..i + w], &b[i..i + w]);
                if alpha == 1.0 && params.srgb {
                    opaque_row(encoder, empty, ids, [r, g, b], px, &mut lum);
                    continue;
                }
                let src = ids.iter().zip(r).zip(g).zip(b);
                for (x, (((&id, &r), &g), &b)) in src.enumerate() {
                    if id == NONE {
                        continue;
                    }
                    let (r, g, b) = (
                        r.clamp(0.0, 1.0) * alpha,
                        g.clamp(0.0, 1.0) * alpha,
                        b.clamp(0.0, 1.0) * alpha,
                    );
                    put(
                        px,
                        &mut lum,
                        x,
                        params.over_background([r, g, b, alpha], encode),
                    );
                }
            }
            return Ok(());
        }
        // Premultiplied by coverage × opacity.
        let k = 1.0 / (f * f) as f32 * params.opacity;
        // 4×4 samples: four pixels summed at once, in lanes (at 2×2 the
        // lanes cost more than they save: 32.8 → 37.0 M on the bunny).
        let in_lanes = if f == 4 { w / 4 * 4 } else { 0 };
        for py in 0..t.h as usize {
            let (px_row, mut lum) = rows.row(py);
            let mut finish = |px: usize, (cr, cg, cb, n): (f32, f32, f32, u32)| {
                if n > 0 {
                    let (cr, cg, cb, ca) = (cr * k, cg * k, cb * k, n as f32 * k);
                    put(
                        px_row,
                        &mut lum,
                        px,
                        params.over_background([cr, cg, cb, ca], encode),
                    );
                }
            };
            // Four pixels no sample of which is covered are left as the
            // background with one test: bunny resolve 500² aa 2 24.8 → 17.6 M
            // fuel, aa 4 41.2 → 27.8 M; 2000² aa 4 446 → 408 M.
            for p0 in (0..in_lanes).step_by(4) {
                let base = (py * f) * sw + p0 * f;
                if all_uncovered(ids, base, 4 * f, f, sw) {
                    continue;
                }
                let sums = sum_four(f, ids, [r, g, b], base, sw);
                for (p, s) in sums.into_iter().enumerate() {
                    finish(p0 + p, s);
                }
            }
            for p0 in (in_lanes..w).step_by(4) {
                if p0 + 4 <= w && all_uncovered(ids, py * f * sw + p0 * f, 4 * f, f, sw) {
                    continue;
                }
                for px in p0..(p0 + 4).min(w) {
                    let base = py * f * sw + px * f;
                    // 2×2 with the factor a constant (the loops unrolled).
                    let sum = if f == 2 {
                        sum_one(2, ids, [r, g, b], base, sw)
                    } else {
                        sum_one(f, ids, [r, g, b], base, sw)
                    };
                    finish(px, sum);
                }
            }
        }
        Ok(())
    });
    resolved
}

/// Whether none of the `rows` × `n` samples from `at` (rows `stride`
/// apart, `n` a multiple of 4) is covered: the AND of their ids is NONE
/// (all ones), four lanes at a time.
#[inline(always)]
fn all_uncovered(ids: &[u32], at: usize, n: usize, rows: usize, stride: usize) -> bool {
    let mut all = U4::splat(NONE);
    for sy in 0..rows {
        let a = at + sy * stride;
        let Some(row) = ids.get(a..a + n) else {
            return false;
        };
        for q in row.chunks_exact(4) {
            if let Ok(q) = <&[u32; 4]>::try_from(q) {
                all = all.and(U4::load(q));
            }
        }
    }
    !all.not().any()
}

/// The sums of the covered samples' clamped colours, and their count, of
/// four neighbouring pixels of `f` × `f` samples (`f` 2 or 4), the first
/// sample at `base`, rows `stride` apart: a lane per pixel, each summed in
/// the order of the one-pixel loop (row by row, left to right), so the sums
/// are the same to the bit. The samples of a row come as `f` vectors, one
/// per pixel, turned into one per sample column (a transpose). Took the
/// default bunny's resolve at `antialias: 4` from 68.0 M to 52.3 M fuel.
#[inline(always)]
fn sum_four(
    f: usize,
    ids: &[u32],
    chans: [&[f32]; 3],
    base: usize,
    stride: usize,
) -> [(f32, f32, f32, u32); 4] {
    let none = U4::splat(NONE);
    let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
    let mut acc = [zero; 3];
    let mut n = U4::splat(0);
    let id_at = |i: usize| {
        ids.get(i..i + 4)
            .and_then(|s| s.try_into().ok())
            .map(U4::load)
    };
    for sy in 0..f {
        let at = base + sy * stride;
        let Some(id) = columns(f, id_at, at) else {
            continue;
        };
        let mut cols = [[zero; 4]; 3];
        for (c, chan) in chans.iter().enumerate() {
            let load = |i: usize| {
                chan.get(i..i + 4)
                    .and_then(|s| <&[f32; 4]>::try_from(s).ok())
                    .map(|s| F4::load(s).bits())
            };
            if let Some(col) = columns(f, load, at) {
                cols[c] = col.map(U4::as_f32);
            }
        }
        for sx in 0..f {
            let covered = id[sx].eq(none).not();
            n = n.sub(covered);
            for c in 0..3 {
                let v = cols[c][sx].max(zero).min(one);
                acc[c] = acc[c].add(covered.select_f(v, zero));
            }
        }
    }
    let ([r, g, b], n) = (acc.map(F4::lanes), n.lanes());
    [0, 1, 2, 3].map(|p| (r[p], g[p], b[p], n[p]))
}

/// The sums of the covered samples' clamped colours, and their count, of
/// one pixel of `f` × `f` samples from `base`, rows `stride` apart.
#[inline(always)]
fn sum_one(
    f: usize,
    ids: &[u32],
    [r, g, b]: [&[f32]; 3],
    base: usize,
    stride: usize,
) -> (f32, f32, f32, u32) {
    // Uncovered samples hold no colour.
    let (mut cr, mut cg, mut cb, mut n) = (0.0f32, 0.0f32, 0.0f32, 0u32);
    for sy in 0..f {
        let at = base + sy * stride;
        for i in at..at + f {
            if ids[i] != NONE {
                // Each sample is clamped before averaging: an HDR
                // highlight is white, not a blown-out smear.
                cr += r[i].clamp(0.0, 1.0);
                cg += g[i].clamp(0.0, 1.0);
                cb += b[i].clamp(0.0, 1.0);
                n += 1;
            }
        }
    }
    (cr, cg, cb, n)
}

/// One row's samples of four pixels (`f` = 2 or 4 each, from `at`) as
/// sample columns: lanes = pixels.
#[inline(always)]
fn columns(f: usize, load: impl Fn(usize) -> Option<U4>, at: usize) -> Option<[U4; 4]> {
    Some(if f == 4 {
        U4::transpose([load(at)?, load(at + 4)?, load(at + 8)?, load(at + 12)?])
    } else {
        let [even, odd] = U4::deinterleave(load(at)?, load(at + 4)?);
        [even, odd, even, odd]
    })
}

/// One row of an opaque model at one sample per pixel, sRGB-encoded, over a
/// row already holding the background: four pixels at a time, a group the
/// model misses skipped with one test, the luma computed in lanes too. With
/// the row templates, took the default bunny from 6.0 M fuel (resolve 5.0 M,
/// the luma pass 1.0 M) to 3.8 M.
#[inline(always)]
fn opaque_row(
    encoder: &SrgbEncoder,
    empty: ([u8; 4], f32),
    ids: &[u32],
    [r, g, b]: [&[f32]; 3],
    px: &mut [u8],
    lum: &mut Option<&mut [f32]>,
) {
    let w = ids.len();
    let groups = w / 4;
    let none = U4::splat(NONE);
    let opaque = U4::splat(0xff00_0000);
    let bg = U4::splat(u32::from_le_bytes(empty.0));
    let mut k = 0;
    'row: while k < groups {
        // Outside the model, sixteen pixels it misses skipped with one test
        // (NONE is all ones: so is their ids' AND). Bunny resolve 500²
        // 3.0 → 2.3 M fuel, 2000² 33.4 → 33.6 M (more of its rows are model).
        // A loop of its own, so the groups in the model do not pay for it
        // (bunny resolve 500² 2.010 → 1.772 M fuel, 2000² 29.70 → 25.39 M).
        while sixteen_uncovered(ids, k * 4) {
            k += 4;
        }
        // In the model, group by group until one it misses.
        while k < groups {
            let s = k * 4..k * 4 + 4;
            k += 1;
            let Ok(id) = <&[u32; 4]>::try_from(&ids[s.clone()]) else {
                continue;
            };
            let covered = U4::load(id).eq(none).not();
            if !covered.any() {
                continue 'row;
            }
            let lanes = |c: &[f32]| <&[f32; 4]>::try_from(&c[s.clone()]).map(F4::load);
            let k = k - 1;
            let (Ok(cr), Ok(cg), Ok(cb)) = (lanes(r), lanes(g), lanes(b)) else {
                continue;
            };
            let (er, eg, eb) = (
                encoder.encode4(cr),
                encoder.encode4(cg),
                encoder.encode4(cb),
            );
            let p = covered.select(er.or(eg.shl(8)).or(eb.shl(16)).or(opaque), bg);
            if let Ok(d) = <&mut [u8; 16]>::try_from(&mut px[k * 16..k * 16 + 16]) {
                p.store_bytes(d);
            }
            if let Some(l) = lum {
                if let Ok(l) = <&mut [f32; 4]>::try_from(&mut l[s]) {
                    let y = luma4(er, eg, eb, F4::splat(255.0));
                    covered.select_f(y, F4::splat(empty.1)).store(l);
                }
            }
        }
    }
    for x in groups * 4..w {
        if ids[x] != NONE {
            let p = [
                encoder.encode(r[x]),
                encoder.encode(g[x]),
                encoder.encode(b[x]),
                255,
            ];
            put(px, lum, x, p);
        }
    }
}

/// [`luma`] of four pixels from their codes (the low byte of each lane) and alpha.
#[inline(always)]
fn luma4(r: U4, g: U4, b: U4, a: F4) -> F4 {
    let (r, g, b) = (r.to_f32(), g.to_f32(), b.to_f32());
    F4::splat(0.299)
        .mul(r)
        .add(F4::splat(0.587).mul(g))
        .add(F4::splat(0.114).mul(b))
        .mul(a)
        .mul(F4::splat(1.0 / (255.0 * 255.0)))
}

/// Declare the resolve pass over a premultiplied RGBA plane (f32 ×4, tile):
/// the samples' alpha is their coverage, so translucent layers and lines
/// beyond the model's silhouette resolve like the model's own edges.
/// `opaque` (`raster.tri` and the opaque colour) is what the plane holds in
/// the tiles without translucent triangles, where the transparency pass
/// leaves it zero: there the samples are read from it, as
/// [`OpaqueLayer`] gives them, the values the plane would have held.
pub fn add_premultiplied(
    graph: &mut Graph,
    rgba_in: PlaneId,
    opaque: Option<(PlaneId, PlaneId)>,
    setup: Arc<Setup>,
    params: ResolveParams,
    with_luma: bool,
) -> Resolved {
    let mut pass = graph.pass("resolve");
    pass.read(rgba_in);
    if let Some((tri, color)) = opaque {
        pass.read(tri).read(color);
    }
    let rgba = pass.write("rgba", Format::Rgba8, 1, Scope::Frame);
    let luma_plane = with_luma.then(|| pass.write("luma", Format::F32, 1, Scope::Frame));
    let encoder = srgb_encoder();
    let resolved = Resolved {
        rgba,
        luma: luma_plane,
        background_luma: background_luma(&params),
    };
    pass.run(move |ctx| {
        let t = ctx.tile;
        let f = t.factor as usize;
        let (sw, _) = t.sample_size();
        let sw = sw as usize;
        let n = sw * t.sample_size().1 as usize;
        let input = &ctx.inputs[0];
        let rgba_in = [0, 1, 2, 3].map(|c| &input.f32(c)[..n]);
        let opaque = match opaque {
            Some(_) if setup.translucent_bin_of(t.index).is_empty() => {
                let color = &ctx.inputs[2];
                Some(OpaqueLayer(
                    &ctx.inputs[1].u32(0)[..n],
                    [0, 1, 2].map(|c| &color.f32(c)[..n]),
                ))
            }
            _ => None,
        };
        let encode = |x: f32| {
            if params.srgb {
                encoder.encode(x)
            } else {
                quantize(x)
            }
        };
        let empty = background(&params, encode);
        let blank = setup.tile_is_empty(t.index);
        let k = params.opacity / (f * f) as f32;
        let mut rows = Rows::of(ctx, empty);
        if blank {
            rows.blank(t.h as usize);
            return Ok(());
        }
        let tile = (f, t.w as usize, t.h as usize, sw);
        let finish = (&params, k, encode);
        // The opaque layer read where it is (no translucent triangle in the
        // tile) instead of a copy of it in the plane: the crankshaft
        // example 234.4 → 214.9 M wasm fuel, same bytes. (The solid+wireframe
        // teapot, which reads the wireframe's plane, 132.8 → 133.4 M: its
        // wireframe pass came out 0.6 M dearer in layout, not found why; the
        // generic loop's pixel finished through an `Option`, 134.8 M.)
        match opaque {
            Some(layer) => resolve_layer(&layer, &mut rows, tile, finish),
            None => resolve_layer(&PremultipliedLayer(rgba_in), &mut rows, tile, finish),
        }
        Ok(())
    });
    resolved
}

/// One tile's pixels (`tile` = factor, width and height in pixels, row
/// stride in samples) from the premultiplied samples of `layer`, each
/// pixel's sums scaled by `k` (opacity over the samples a pixel) and
/// encoded by `encode` over the background of `params`.
#[inline(always)]
fn resolve_layer(
    layer: &impl Layer,
    rows: &mut Rows,
    (f, w, h, sw): (usize, usize, usize, usize),
    (params, k, encode): (&ResolveParams, f32, impl Fn(f32) -> u8 + Copy),
) {
    for py in 0..h {
        let (px_row, mut lum) = rows.row(py);
        let mut put_sum = |px: usize, [cr, cg, cb, ca]: [f32; 4]| {
            let (cr, cg, cb, ca) = (cr * k, cg * k, cb * k, (ca * k).min(1.0));
            if !(ca <= 0.0) {
                let p = params.over_background([cr, cg, cb, ca], encode);
                put(px_row, &mut lum, px, p);
            }
        };
        // A loop for each factor, so none tests it a pixel.
        match f {
            1 => {
                // The row's samples as a layer of their own: no bounds
                // checks in the loop.
                let row = layer.slice(py * sw, w);
                for p0 in (0..w).step_by(4) {
                    // Four pixels nothing covers (alpha +0) left as the background with one test.
                    if p0 + 4 <= w && !row.alpha4(p0).bits().eq(U4::splat(0)).not().any() {
                        continue;
                    }
                    for px in p0..(p0 + 4).min(w) {
                        put_sum(px, row.one(px));
                    }
                }
            }
            4 => {
                for px in 0..w {
                    let at = py * 4 * sw + px * 4;
                    // Alpha first: a pixel nothing covers (every alpha
                    // +0, the sum too) stays the background, its colour
                    // not summed (crankshaft example 251.5 → 241.8 M wasm
                    // fuel, the solid+wireframe teapot 136.7 → 132.8 M).
                    let ca = sum4([0, 1, 2, 3].map(|sy| layer.alpha4(at + sy * sw)));
                    if ca == 0.0 {
                        continue;
                    }
                    let rows = [0, 1, 2, 3].map(|sy| layer.rgb4(at + sy * sw));
                    let [cr, cg, cb] = [0, 1, 2].map(|c| sum4(rows.map(|row| row[c])));
                    put_sum(px, [cr, cg, cb, ca]);
                }
            }
            _ => {
                for px in 0..w {
                    put_sum(px, premultiplied_sum(f, layer, py * f * sw + px * f, sw));
                }
            }
        }
    }
}

/// The sums of one pixel's `f` × `f` premultiplied samples of `layer` from
/// `base`, rows `stride` apart, row by row.
#[inline(always)]
fn premultiplied_sum(f: usize, layer: &impl Layer, base: usize, stride: usize) -> [f32; 4] {
    let (mut cr, mut cg, mut cb, mut ca) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for sy in 0..f {
        let at = base + sy * stride;
        for i in at..at + f {
            let [r, g, b, a] = layer.one(i);
            cr += r;
            cg += g;
            cb += b;
            ca += a;
        }
    }
    [cr, cg, cb, ca]
}

/// [`premultiplied_sum`] of 4 × 4 samples of one channel, its four `rows`
/// of four (a sample column in each lane): the rows added, then the
/// columns. Another order of the same sixteen additions, so a last bit may
/// differ from the one-by-one sum; no lane shuffle (`i8x16.shuffle` is a
/// byte loop in wasmi). The reference's crankshaft example: resolve 83.5 →
/// 27.3 M wasm fuel (one pixel of its 250,000 one code apart).
#[inline(always)]
fn sum4([r0, r1, r2, r3]: [F4; 4]) -> f32 {
    let [a, b, c, d] = r0.add(r1).add(r2.add(r3)).lanes();
    (a + b) + (c + d)
}

/// Fill `row` (whole RGBA8 pixels) with `px`: one pixel written, then the
/// filled part copied onto the rest, doubling, so a 64-pixel row is seven
/// bulk copies (wasmi charges one fuel per 64 bytes copied) instead of 64
/// pixel stores.
pub fn fill_rgba(row: &mut [u8], px: [u8; 4]) {
    if row.len() < 4 {
        return;
    }
    row[..4].copy_from_slice(&px);
    double(row, 4);
}

/// Copy the first `filled` elements of `row` over the rest, doubling.
fn double(row: &mut [u8], mut filled: usize) {
    while filled < row.len() {
        let n = filled.min(row.len() - filled);
        row.copy_within(..n, filled);
        filled += n;
    }
}

#[cfg(test)]
mod tests {
    use super::fill_rgba;

    #[test]
    fn fill_rgba_repeats_the_pixel_over_any_length() {
        for n in [0usize, 1, 2, 3, 5, 64, 100] {
            let mut row = vec![0u8; n * 4];
            fill_rgba(&mut row, [1, 2, 3, 4]);
            assert!(row.chunks_exact(4).all(|p| p == [1, 2, 3, 4]), "{n} pixels");
        }
    }
}
