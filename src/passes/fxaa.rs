//! fxaa: fast approximate antialiasing of the encoded image (`antialias: 1`).
//!
//! Reads `resolve.rgba` and `resolve.luma` (frame, a neighbourhood around
//! each tile). Writes `fxaa.rgba` (frame, RGBA8). Present only at `antialias: 1`.
//!
//! The method of Lottes' FXAA: find pixels whose luma contrast with their
//! four neighbours is high, decide whether the edge through them is
//! horizontal or vertical, walk along it to both ends, and blend each pixel
//! with its neighbour across the edge by how far it sits from the edge's
//! midpoint (plus a sub-pixel term for isolated specks). Blending is done on
//! premultiplied values so edges against a transparent background stay clean.
//! Tiles with no geometry are uniform inside: only their border is filtered.

use std::sync::Arc;

use super::raster::Setup;
use crate::graph::{Format, Graph, PlaneId, Scope};
use crate::simd::{F4, U4};

/// The perceptual brightness FXAA compares: Rec. 601 weights on sRGB
/// values, scaled by alpha so edges against a transparent background are
/// found too. `resolve` computes it once per pixel (computing it for every
/// neighbour FXAA visits cost 50 M instead of 15 M instructions on the
/// default bunny, callgrind, native).
#[inline]
pub fn luma(p: &[u8]) -> f32 {
    (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32)
        * p[3] as f32
        * (1.0 / (255.0 * 255.0))
}

/// Skip pixels whose local contrast is below max(EDGE_MIN, EDGE_REL·max luma).
const EDGE_MIN: f32 = 0.0312;
const EDGE_REL: f32 = 0.125;
/// Steps walked along an edge in each direction, and their lengths in pixels.
/// Whole pixels, so each probe is two lumas rather than four interpolated
/// ones (FXAA's 1.5 step put later probes between pixels): a third of the
/// pass on the Rubik's cube, whose stickers are all edges.
const STEPS: [i32; 10] = [1, 1, 1, 2, 2, 2, 2, 2, 4, 8];
const SUBPIXEL: f32 = 0.75;

/// Declare the pass over `input` and its `luma` plane, whose pixels no
/// sample covers have luma `background` (resolve's background).
pub fn add(
    graph: &mut Graph,
    input: PlaneId,
    luma: PlaneId,
    background: f32,
    setup: Arc<Setup>,
) -> PlaneId {
    let mut pass = graph.pass("fxaa");
    pass.read_neighbourhood(input).read_neighbourhood(luma);
    let out = pass.write("rgba", Format::Rgba8, 1, Scope::Frame);
    pass.run(move |ctx| {
        let t = ctx.tile;
        let (w, h) = (ctx.frame.width as i32, ctx.frame.height as i32);
        let src = ctx.inputs[0].rgba8();
        let luma = ctx.inputs[1].f32(0);
        let y0 = ctx.outputs[0].y0 as i32;
        let dst = ctx.outputs[0].rgba8_mut();
        let img = Image {
            px: src,
            luma,
            w,
            h,
        };
        let empty_tile = setup.tile_is_empty(t.index);
        let (x0, x1, ty0, ty1) = (
            t.x as i32,
            (t.x + t.w) as i32,
            t.y as i32,
            (t.y + t.h) as i32,
        );
        // Where each row of the tile (and the rows above and below it)
        // differs from the background, over the tile's columns and one more
        // each side: a pixel whose own and four neighbours' lumas are the
        // background's has no contrast, so only pixels within a span of the
        // rows y − 1 ..= y + 1, widened by one, are tested. A tile with no
        // geometry needs the spans of its first and last two rows and the
        // rows beyond.
        let mut spans = [NO_SPAN; TILE_W + 2];
        let (cx0, cx1) = ((x0 - 1).max(0), (x1 + 1).min(w));
        for y in (ty0 - 1).max(0)..(ty1 + 1).min(h) {
            if !empty_tile || y <= ty0 + 1 || y >= ty1 - 2 {
                spans[(y - ty0 + 1) as usize] = img.span_unlike(cx0, cx1, y, background);
            }
        }
        if empty_tile && ty1 - ty0 > 2 {
            img.empty_rows(dst, x0, x1, ty0 + 1, ty1 - 1, y0);
        }
        // An empty tile's first and last rows, every row of the others.
        let step = if empty_tile {
            (ty1 - 1 - ty0).max(1)
        } else {
            1
        };
        for py in (ty0..ty1).step_by(step as usize) {
            let o = ((py - y0) * w + x0) as usize * 4;
            let i = (py * w + x0) as usize * 4;
            let row = &mut dst[o..o + t.w as usize * 4];
            row.copy_from_slice(&src[i..i + t.w as usize * 4]);
            // The pixels that may be on an edge, x0 + lo ..= x0 + hi.
            let k = (py - ty0) as usize;
            let (lo, hi) = spans[k..k + 3]
                .iter()
                .fold(NO_SPAN, |(lo, hi), &(l, h)| (lo.min(l), hi.max(h)));
            let (lo, hi) = (
                lo.saturating_sub(1).max(x0),
                hi.saturating_add(1).min(x1 - 1),
            );
            if lo > hi {
                continue;
            }
            // The frame's border pixels lack a neighbour: tested apart, with
            // clamped reads, and filtered only on an edge. Filtering all
            // of them cost 1.4 M of the default bunny's 6.0 M FXAA fuel.
            if py == 0 || py == h - 1 {
                img.filter_border(row, x0, lo..hi + 1, py);
                continue;
            }
            let (a, b) = (lo.max(1), (hi + 1).min(w - 1));
            if lo < a || hi >= b {
                img.filter_border(row, x0, (lo..a).chain(b.max(a)..hi + 1), py);
            }
            if a >= b {
                continue;
            }
            // Most pixels are not on an edge: visit the set bits only.
            // Testing byte flags eight at a time cost 1.9 M of the default
            // bunny's 6.8 M FXAA fuel.
            // The edge pixels go by the four-pixel groups of the edge test,
            // each group's edge decisions made in lanes (2.4 edge pixels a
            // group on the default bunny at 500² and 2000², 2.7 with the
            // curvature colours: FXAA 3.541 → 3.263 M fuel, 2000² 29.61 →
            // 28.58 M, curvature 6.743 → 5.845 M).
            // One 64-bit word of edge bits at a time (a tile row is wider).
            let mut word = a;
            while word < b {
                let end = (word + EDGE_WORD as i32).min(b);
                let mut edges = img.find_edges(word, end, py);
                while edges != 0 {
                    let k = edges.trailing_zeros() & !3;
                    let lanes = (edges >> k) as u32 & 15;
                    edges &= !(15u64 << k);
                    img.filter_group(row, x0, word + k as i32, py, lanes);
                }
                word = end;
            }
        }
        Ok(())
    });
    out
}

/// Plain comparisons: lumas are never NaN, and `f32::max` pays for NaN
/// handling (5.7 M of FXAA's 19.7 M native instructions on the bunny; in
/// wasm a call to `fmaxf`, three per filtered pixel: 5.2 → 5.1 M fuel on the default bunny).
#[inline]
fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline]
fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

struct Image<'a> {
    px: &'a [u8],
    luma: &'a [f32],
    w: i32,
    h: i32,
}

/// The widest tile row FXAA scans at once.
const TILE_W: usize = crate::graph::MAX_TILE as usize;

/// Pixels whose edge bits [`Image::find_edges`] gives at once (a `u64`).
const EDGE_WORD: usize = 64;

/// The span (first, last pixel) of a row with no pixel in it.
const NO_SPAN: (i32, i32) = (i32::MAX, i32::MIN);

impl Image<'_> {
    /// The first and last pixel of `a..b` in row `y` whose luma is not
    /// `background` (to the bit), or [`NO_SPAN`]. Four lumas a step from
    /// each end.
    fn span_unlike(&self, a: i32, b: i32, y: i32, background: f32) -> (i32, i32) {
        let row = &self.luma[(y * self.w + a) as usize..(y * self.w + b) as usize];
        let bg = background.to_bits();
        let n = row.len();
        if n < 4 {
            let unlike = |l: &f32| l.to_bits() != bg;
            return match (row.iter().position(unlike), row.iter().rposition(unlike)) {
                (Some(lo), Some(hi)) => (a + lo as i32, a + hi as i32),
                _ => NO_SPAN,
            };
        }
        let splat = U4::splat(bg);
        // Bit k of the mask: pixel s + k unlike the background (s ≤ n − 4).
        let unlike = |s: usize| {
            <&[f32; 4]>::try_from(&row[s..s + 4])
                .map_or(0, |q| F4::load(q).bits().eq(splat).not().bitmask())
        };
        // Groups from the left, the last one flush with the end.
        let mut s = 0;
        let lo = loop {
            let m = unlike(s);
            if m != 0 {
                break s + m.trailing_zeros() as usize;
            }
            if s == n - 4 {
                return NO_SPAN;
            }
            s = (s + 4).min(n - 4);
        };
        // From the right, down to the group holding `lo` at worst.
        let mut s = n - 4;
        let hi = loop {
            let m = unlike(s);
            if m != 0 {
                break s + 31 - m.leading_zeros() as usize;
            }
            s = s.saturating_sub(4);
        };
        (a + lo as i32, a + hi as i32)
    }

    /// The rows `ya..yb` of a tile (columns `x0..x1`, none of its rows
    /// first or last) with no geometry, into `dst` (the band from row `y0`):
    /// uniform, so only a pixel whose left or right neighbour lies in
    /// another tile can be an edge, and only where that neighbour's luma
    /// differs from its own (all five lumas equal have no contrast). Testing
    /// every such row's two end pixels in the scan, frame border pixels with
    /// clamped reads, cost the default bunny's FXAA 500² 3.233 M fuel
    /// instead of 2.471 M (2000² 28.02 M instead of 19.72 M, curvature
    /// 5.814 M instead of 5.053 M).
    fn empty_rows(&self, dst: &mut [u8], x0: i32, x1: i32, ya: i32, yb: i32, y0: i32) {
        let (w, l) = (self.w, self.luma);
        let n = (x1 - x0) as usize * 4;
        // The rare pixels through a pointer wasm-opt cannot inline: inlined,
        // their test was charged on every row (FXAA 500² 2.662 → 2.471 M fuel).
        let pixel: fn(&Self, &mut [u8], i32, i32, i32) =
            std::hint::black_box(Self::empty_tile_pixel);
        for py in ya..yb {
            let o = ((py - y0) * w + x0) as usize * 4;
            let i = (py * w + x0) as usize;
            let row = &mut dst[o..o + n];
            row.copy_from_slice(&self.px[i * 4..i * 4 + n]);
            // The first column's left neighbour, the last's right one.
            let j = i + (x1 - x0) as usize - 1;
            if x0 > 0 && l[i].to_bits() != l[i - 1].to_bits() {
                pixel(self, row, x0, x0, py);
            }
            if x1 < w && l[j].to_bits() != l[j + 1].to_bits() {
                pixel(self, row, x0, x1 - 1, py);
            }
        }
    }

    /// Filter pixel `x` of row `y` (`row` its tile part, from `x0`) in a
    /// tile with no geometry, if on an edge.
    fn empty_tile_pixel(&self, row: &mut [u8], x0: i32, x: i32, y: i32) {
        let p = if x >= 1 && x + 1 < self.w {
            if !self.is_edge(x, y) {
                return;
            }
            self.filter_inside(x, y)
        } else {
            self.filter(x, y)
        };
        let k = (x - x0) as usize * 4;
        row[k..k + 4].copy_from_slice(&p);
    }

    /// Filter the pixels `xs` of row `y` (`row` its tile part, from `x0`),
    /// frame border pixels among them, where they are on an edge.
    #[inline(never)]
    fn filter_border(&self, row: &mut [u8], x0: i32, xs: impl Iterator<Item = i32>, y: i32) {
        for x in xs {
            if self.is_edge_clamped(x, y) {
                let o = (x - x0) as usize * 4;
                row[o..o + 4].copy_from_slice(&self.filter(x, y));
            }
        }
    }

    /// [`is_edge`](Self::is_edge) of any pixel, neighbours clamped to the
    /// frame as [`filter`](Self::filter) clamps them.
    fn is_edge_clamped(&self, x: i32, y: i32) -> bool {
        let (m, n, s, e, wl) = (
            self.luma(x, y),
            self.luma(x, y - 1),
            self.luma(x, y + 1),
            self.luma(x + 1, y),
            self.luma(x - 1, y),
        );
        contrast(m, n, s, e, wl).0
    }

    /// Whether the pixel (x, y), with four neighbours in the frame, has the
    /// luma contrast that calls for filtering.
    #[inline]
    fn is_edge(&self, x: i32, y: i32) -> bool {
        let (i, w, l) = ((y * self.w + x) as usize, self.w as usize, self.luma);
        let (m, n, s, e, wl) = (l[i], l[i - w], l[i + w], l[i + 1], l[i - 1]);
        contrast(m, n, s, e, wl).0
    }

    /// Bit k set when pixel `a + k` of row `y` (`a..b`, at most [`EDGE_WORD`] pixels,
    /// all with four neighbours in the frame) has the luma contrast that calls
    /// for filtering. Four pixels a step in lanes (explicit v128 in the
    /// plugin): the per-pixel early-out took FXAA on the default bunny from
    /// 15.1 M to 10.9 M fuel; the lanes take it from 6.1 M (the same test
    /// pixel by pixel into the mask) to 5.2 M.
    #[inline]
    fn find_edges(&self, a: i32, b: i32, y: i32) -> u64 {
        let n = ((b - a).max(0) as usize).min(EDGE_WORD);
        let w = self.w as usize;
        let c = (y * self.w + a) as usize;
        let l = self.luma;
        let (mid, left, right) = (&l[c..c + n], &l[c - 1..c - 1 + n], &l[c + 1..c + 1 + n]);
        let (up, down) = (&l[c - w..c - w + n], &l[c + w..c + w + n]);
        let quad = |s: &[f32]| <&[f32; 4]>::try_from(s).map(F4::load);
        let (edge_min, edge_rel) = (F4::splat(EDGE_MIN), F4::splat(EDGE_REL));
        let mut edges = 0u64;
        let groups = n / 4;
        // The five rows' groups zipped: one bound a group, not five
        // (FXAA 500² 3.263 → 3.249 M fuel, 2000² 28.58 → 28.27 M).
        let rows = mid
            .chunks_exact(4)
            .zip(up.chunks_exact(4))
            .zip(down.chunks_exact(4))
            .zip(right.chunks_exact(4))
            .zip(left.chunks_exact(4));
        for (g, ((((m, nn), s), e), wl)) in rows.enumerate() {
            let k = g * 4;
            let (Ok(m), Ok(nn), Ok(s), Ok(e), Ok(wl)) =
                (quad(m), quad(nn), quad(s), quad(e), quad(wl))
            else {
                continue;
            };
            let hi = m.max(nn).max(s.max(e)).max(wl);
            let lo = m.min(nn).min(s.min(e)).min(wl);
            let threshold = edge_min.max(hi.mul(edge_rel));
            edges |= (hi.sub(lo).ge(threshold).bitmask() as u64) << k;
        }
        for k in groups * 4..n {
            let (m, nn, s, e, wl) = (mid[k], up[k], down[k], right[k], left[k]);
            edges |= (contrast(m, nn, s, e, wl).0 as u64) << k;
        }
        edges
    }

    #[inline]
    fn get(&self, x: i32, y: i32) -> [u8; 4] {
        let x = x.clamp(0, self.w - 1);
        let y = y.clamp(0, self.h - 1);
        self.pixel((y * self.w + x) as usize)
    }

    /// The pixel at index `i` of the frame.
    #[inline]
    fn pixel(&self, i: usize) -> [u8; 4] {
        let p = &self.px[i * 4..i * 4 + 4];
        [p[0], p[1], p[2], p[3]]
    }

    /// Luma at (x, y), clamped to the image.
    #[inline]
    fn luma(&self, x: i32, y: i32) -> f32 {
        let x = x.clamp(0, self.w - 1);
        let y = y.clamp(0, self.h - 1);
        self.luma[(y * self.w + x) as usize]
    }

    /// The filtered pixel (x, y), anywhere in the frame: neighbours clamped
    /// to it. The definition of the filter, pixel by pixel in plain scalars
    /// (the frame's border pixels take this path; the tests hold every
    /// other path to it).
    fn filter(&self, x: i32, y: i32) -> [u8; 4] {
        let l = |dx: i32, dy: i32| self.luma(x + dx, y + dy);
        let nb = [
            [l(-1, -1), l(0, -1), l(1, -1)],
            [l(-1, 0), l(0, 0), l(1, 0)],
            [l(-1, 1), l(0, 1), l(1, 1)],
        ];
        let Some(edge) = Edge::new(nb) else {
            return self.get(x, y);
        };
        let (dx, dy, ox, oy) = edge.directions();
        let ends = walk(edge.luma, edge.gradient, |k| {
            let (px, py) = (x + dx * k, y + dy * k);
            0.5 * (self.luma(px, py) + self.luma(px + ox, py + oy))
        });
        match edge.offset(ends) {
            Some(t) => blend_premultiplied(self.get(x, y), self.get(x + ox, y + oy), t),
            None => self.get(x, y),
        }
    }

    /// Filter the pixels `gx + j` of row `y` (`row` its tile part, from
    /// `x0`) for the set bits j of `lanes`, edge pixels with eight
    /// neighbours in the frame: the group's [`Edge`]s from [`edges4`](Self::edges4)
    /// when it has two edge pixels or more, a lone one's by itself (all in
    /// lanes: default bunny 500² FXAA 3.328 vs 3.263 M fuel, 2000² 28.83
    /// vs 28.58 M, curvature 6.023 vs 5.845 M). Not inlined into the scan:
    /// inlined, it cost the 2000² render's FXAA 31.93 M fuel instead of 28.58 M
    /// (500² 3.430 M instead of 3.263 M, curvature 5.997 M instead of 5.845 M).
    #[inline(never)]
    fn filter_group(&self, row: &mut [u8], x0: i32, gx: i32, y: i32, mut lanes: u32) {
        let c = (y * self.w + gx) as usize;
        let put = |row: &mut [u8], j: u32, p: [u8; 4]| {
            let o = (gx + j as i32 - x0) as usize * 4;
            if let Some(d) = row.get_mut(o..o + 4) {
                d.copy_from_slice(&p);
            }
        };
        let e = if lanes & (lanes - 1) != 0 {
            self.edges4(c)
        } else {
            None
        };
        let Some(e) = e else {
            // One edge pixel, or the group's window leaves the luma plane
            // (its last pixels).
            while lanes != 0 {
                let j = lanes.trailing_zeros();
                lanes &= lanes - 1;
                put(row, j, self.filter_inside(gx + j as i32, y));
            }
            return;
        };
        while lanes != 0 {
            let j = lanes.trailing_zeros();
            lanes &= lanes - 1;
            let bit = |m: u32| m >> j & 1 != 0;
            let k = j as usize & 3;
            let edge = Edge {
                horizontal: bit(e.horizontal),
                step: if bit(e.back) { -1 } else { 1 },
                luma: e.luma[k],
                gradient: e.gradient[k],
                below: bit(e.below),
                sub: e.sub[k],
            };
            put(row, j, self.finish(gx + j as i32, y, c + k, &edge));
        }
    }

    /// [`Edge::new`] of the four pixels from index `c` in lanes (the
    /// decisions of those without the contrast are meaningless), or None
    /// when their 3 × 6 window is not all in the plane.
    #[inline(always)]
    fn edges4(&self, c: usize) -> Option<Edges4> {
        let (w, l) = (self.w as usize, self.luma);
        let win =
            |i: usize| -> Option<&[f32; 6]> { l.get(i.checked_sub(1)?..i + 5)?.try_into().ok() };
        // Three loads of four, overlapping (built from the six values,
        // the windows came out as loads and `i8x16.shuffle`s: see
        // [`F4::load`]). Bunny 500² FXAA 2.13 → 2.06 M fuel, the first
        // call 471 → 464 M host instructions (valgrind).
        let three = |r: &[f32; 6]| -> Option<[F4; 3]> {
            let at = |k: usize| r.get(k..k + 4)?.first_chunk::<4>().map(F4::load);
            Some([at(0)?, at(1)?, at(2)?])
        };
        let [nw, n, ne] = three(win(c.checked_sub(w)?)?)?;
        let [wl, m, e] = three(win(c)?)?;
        let [sw, s, se] = three(win(c + w)?)?;
        // Scalar max(a, b) is `b.max(a)` in lanes, min likewise, to the bit.
        let mx = |a: F4, b: F4| b.max(a);
        let mn = |a: F4, b: F4| b.min(a);
        let hi = mx(mx(mx(m, n), mx(s, e)), wl);
        let lo = mn(mn(mn(m, n), mn(s, e)), wl);
        let range = hi.sub(lo);
        let two = F4::splat(2.0);
        let avg = two
            .mul(n.add(s).add(e).add(wl))
            .add(nw)
            .add(ne)
            .add(sw)
            .add(se)
            .div(F4::splat(12.0));
        let sub = avg
            .sub(m)
            .abs()
            .div(range)
            .max(F4::zero())
            .min(F4::splat(1.0));
        let sub = F4::splat(-2.0)
            .mul(sub)
            .add(F4::splat(3.0))
            .mul(sub)
            .mul(sub);
        let sub = sub.mul(sub).mul(F4::splat(SUBPIXEL));
        let d2 = |a: F4, b: F4, c: F4| a.add(b).sub(two.mul(c)).abs();
        let horiz = d2(nw, sw, wl).add(two.mul(d2(n, s, m))).add(d2(ne, se, e));
        let vert = d2(nw, ne, n).add(two.mul(d2(wl, e, m))).add(d2(sw, se, s));
        let horizontal = horiz.ge(vert);
        let l1 = horizontal.select_f(n, wl);
        let l2 = horizontal.select_f(s, e);
        let (g1, g2) = (l1.sub(m).abs(), l2.sub(m).abs());
        let back = g1.ge(g2);
        let luma = F4::splat(0.5).mul(m.add(back.select_f(l1, l2)));
        Some(Edges4 {
            horizontal: horizontal.bitmask(),
            back: back.bitmask(),
            below: m.lt(luma).bitmask(),
            luma: luma.lanes(),
            gradient: mx(g1, g2).mul(F4::splat(0.25)).lanes(),
            sub: sub.lanes(),
        })
    }

    /// [`filter`](Self::filter) of an edge pixel with its eight neighbours in
    /// the frame: no clamping, each neighbour row one bounds check, and walks
    /// that stay inside the frame index the luma plane directly (clamping
    /// every probe cost 1.5 M of the bunny's 10.9 M FXAA fuel), a
    /// horizontal one through two fixed windows without bounds checks. With
    /// the pixel's contrast not tested again: 4.9 → 4.3 M FXAA fuel on the
    /// default bunny.
    #[inline]
    fn filter_inside(&self, x: i32, y: i32) -> [u8; 4] {
        let (w, l) = (self.w as usize, self.luma);
        let c = (y * self.w + x) as usize;
        let row = |i: usize| {
            let r = &l[i - 1..i + 2];
            [r[0], r[1], r[2]]
        };
        match Edge::new([row(c - w), row(c), row(c + w)]) {
            Some(edge) => self.finish(x, y, c, &edge),
            None => self.pixel(c),
        }
    }

    /// The filtered pixel (x, y) (index `c`), with eight neighbours in the
    /// frame, given its edge: the walk and the blend.
    #[inline(always)]
    fn finish(&self, x: i32, y: i32, c: usize, edge: &Edge) -> [u8; 4] {
        let (w, l) = (self.w as usize, self.luma);
        let (_, _, ox, oy) = edge.directions();
        let across = (c as isize + (oy * self.w + ox) as isize) as usize;
        const R: usize = REACH as usize;
        let ends = if edge.horizontal && x >= REACH && x + REACH < self.w {
            // Both rows of the walk as fixed windows: no bounds check a probe.
            match (
                <&[f32; 2 * R + 1]>::try_from(&l[c - R..c + R + 1]),
                <&[f32; 2 * R + 1]>::try_from(&l[across - R..across + R + 1]),
            ) {
                (Ok(a), Ok(b)) => walk(edge.luma, edge.gradient, |k| {
                    let i = (R as i32 + k) as usize;
                    0.5 * (a[i] + b[i])
                }),
                _ => return self.pixel(c),
            }
        } else if !edge.horizontal && y >= REACH && y + REACH < self.h {
            let (c, across, w) = (c as isize, across as isize, w as isize);
            walk(edge.luma, edge.gradient, |k| {
                let o = k as isize * w;
                0.5 * (l[(c + o) as usize] + l[(across + o) as usize])
            })
        } else {
            // Near the frame's border, out of line through a pointer
            // wasm-opt cannot inline: its walk's setup was charged with
            // every edge pixel's (FXAA 500² 2.471 → 2.399 M fuel, 2000²
            // 19.72 → 19.46 M, curvature 5.053 → 4.839 M).
            let near_border: fn(&Self, i32, i32, usize, &Edge) -> [u8; 4] =
                std::hint::black_box(Self::finish_clamped);
            return near_border(self, x, y, c, edge);
        };
        match edge.offset(ends) {
            Some(t) => blend4(self.pixel(c), self.pixel(across), t),
            None => self.pixel(c),
        }
    }

    /// [`finish`](Self::finish) with the walk's probes clamped to the frame.
    fn finish_clamped(&self, x: i32, y: i32, c: usize, edge: &Edge) -> [u8; 4] {
        let (dx, dy, ox, oy) = edge.directions();
        let ends = walk(edge.luma, edge.gradient, |k| {
            let (px, py) = (x + dx * k, y + dy * k);
            0.5 * (self.luma(px, py) + self.luma(px + ox, py + oy))
        });
        let across = (c as isize + (oy * self.w + ox) as isize) as usize;
        match edge.offset(ends) {
            Some(t) => blend4(self.pixel(c), self.pixel(across), t),
            None => self.pixel(c),
        }
    }
}

/// The sum of [`STEPS`]: how far a walk reaches each way.
const REACH: i32 = {
    let (mut s, mut k) = (0, 0);
    while k < STEPS.len() {
        s += STEPS[k];
        k += 1;
    }
    s
};

/// Whether a pixel of luma `m` with neighbours `n`, `s`, `e`, `w` has the
/// contrast that calls for filtering, and its highest and lowest luma.
#[inline(always)]
fn contrast(m: f32, n: f32, s: f32, e: f32, w: f32) -> (bool, f32, f32) {
    let hi = max(max(max(m, n), max(s, e)), w);
    let lo = min(min(min(m, n), min(s, e)), w);
    (hi - lo >= max(EDGE_MIN, hi * EDGE_REL), hi, lo)
}

/// [`Edge`]'s fields of four neighbouring pixels, the flags as bits.
struct Edges4 {
    horizontal: u32,
    /// Step −1 (the neighbour across is above or left).
    back: u32,
    below: u32,
    luma: [f32; 4],
    gradient: [f32; 4],
    sub: [f32; 4],
}

/// What FXAA decides about an edge pixel from its 3×3 neighbourhood before
/// walking along the edge.
struct Edge {
    horizontal: bool,
    /// -1 when the neighbour across the edge is above (or left), else 1.
    step: i32,
    /// The luma half-way across the edge, and how far a probe's luma must
    /// leave it to mark the edge's end.
    luma: f32,
    gradient: f32,
    below: bool,
    sub: f32,
}

impl Edge {
    /// None when the pixel's contrast is too low to filter.
    #[inline(always)]
    fn new([[nw, n, ne], [wl, m, e], [sw, s, se]]: [[f32; 3]; 3]) -> Option<Edge> {
        let (is_edge, hi, lo) = contrast(m, n, s, e, wl);
        if !is_edge {
            return None;
        }
        let range = hi - lo;

        // Sub-pixel aliasing: how much the centre differs from its neighbourhood.
        let avg = (2.0 * (n + s + e + wl) + nw + ne + sw + se) / 12.0;
        let sub = ((avg - m).abs() / range).clamp(0.0, 1.0);
        let sub = (-2.0 * sub + 3.0) * sub * sub;
        let sub = sub * sub * SUBPIXEL;

        // Edge orientation from the 3×3 second derivatives: a horizontal
        // edge changes fast vertically (columns), a vertical one along rows.
        let horiz =
            (nw + sw - 2.0 * wl).abs() + 2.0 * (n + s - 2.0 * m).abs() + (ne + se - 2.0 * e).abs();
        let vert =
            (nw + ne - 2.0 * n).abs() + 2.0 * (wl + e - 2.0 * m).abs() + (sw + se - 2.0 * s).abs();
        let horizontal = horiz >= vert;

        // The side of the edge with the larger gradient.
        let (l1, l2) = if horizontal { (n, s) } else { (wl, e) };
        let (g1, g2) = ((l1 - m).abs(), (l2 - m).abs());
        let (step, l_side) = if g1 >= g2 { (-1i32, l1) } else { (1i32, l2) };
        let luma = 0.5 * (m + l_side);
        Some(Edge {
            horizontal,
            step,
            luma,
            gradient: max(g1, g2) * 0.25,
            below: m < luma,
            sub,
        })
    }

    /// The walk's direction along the edge (dx, dy) and the offset to the
    /// neighbour across it (ox, oy).
    #[inline(always)]
    fn directions(&self) -> (i32, i32, i32, i32) {
        if self.horizontal {
            (1, 0, 0, self.step)
        } else {
            (0, 1, self.step, 0)
        }
    }

    /// The blend towards the neighbour across the edge given the walk's
    /// ends, None when there is none.
    #[inline(always)]
    fn offset(
        &self,
        ((dist_neg, d_neg), (dist_pos, d_pos)): ((i32, f32), (i32, f32)),
    ) -> Option<f32> {
        let (dist, d_end) = if dist_neg < dist_pos {
            (dist_neg, d_neg)
        } else {
            (dist_pos, d_pos)
        };
        let (dist, span) = (dist as f32, (dist_neg + dist_pos) as f32);
        // Blend only when the end we stop at is the one where the edge turns
        // towards this pixel's side.
        let edge_offset = if (d_end < 0.0) != self.below {
            0.5 - dist / span
        } else {
            0.0
        };
        let offset = max(edge_offset, self.sub).clamp(0.0, 1.0);
        (offset > 0.0).then_some(offset)
    }
}

/// Walk along an edge both ways from its pixel, sampling the luma half-way
/// across it (`sample(k)`, k pixels along), until the luma leaves the edge's
/// by `gradient` or the steps run out: each end's distance and last luma
/// difference. One loop alternating both ways: a loop for each way cost
/// 5.3 M instead of 4.3 M FXAA fuel on the default bunny.
#[inline(always)]
fn walk(edge_luma: f32, gradient: f32, sample: impl Fn(i32) -> f32) -> ((i32, f32), (i32, f32)) {
    let mut dist_neg = 0;
    let mut dist_pos = 0;
    let (mut end_neg, mut end_pos) = (false, false);
    let (mut d_neg, mut d_pos) = (0.0, 0.0);
    for &st in &STEPS {
        if !end_neg {
            dist_neg += st;
            d_neg = sample(-dist_neg) - edge_luma;
            end_neg = d_neg.abs() >= gradient;
        }
        if !end_pos {
            dist_pos += st;
            d_pos = sample(dist_pos) - edge_luma;
            end_pos = d_pos.abs() >= gradient;
        }
        if end_neg && end_pos {
            break;
        }
    }
    ((dist_neg, d_neg), (dist_pos, d_pos))
}

/// Mix two straight-alpha pixels by `t` (0 → `a`) in premultiplied space.
fn blend_premultiplied(a: [u8; 4], b: [u8; 4], t: f32) -> [u8; 4] {
    let (aa, ba) = (a[3] as f32, b[3] as f32);
    let alpha = aa + (ba - aa) * t;
    if alpha <= 0.0 {
        return [0, 0, 0, 0];
    }
    let mut out = [0u8; 4];
    for k in 0..3 {
        let pa = a[k] as f32 * aa;
        let pb = b[k] as f32 * ba;
        out[k] = ((pa + (pb - pa) * t) / alpha + 0.5).clamp(0.0, 255.0) as u8;
    }
    out[3] = (alpha + 0.5).clamp(0.0, 255.0) as u8;
    out
}

/// [`blend_premultiplied`] in lanes, the alpha lane computed like the
/// colours' (`aa + (ba − aa)·t` is `pa + (pb − pa)·t` with the alpha lane
/// weighted by 1): the same bytes, from about a third of the instructions
/// (FXAA on the default bunny 500² 3.735 → 3.541 M fuel, with
/// `color_map: "curvature"` 7.315 → 6.743 M).
#[inline(always)]
fn blend4(a: [u8; 4], b: [u8; 4], t: f32) -> [u8; 4] {
    let one = F4::splat(1.0);
    let (a, b) = (F4::from_bytes(a), F4::from_bytes(b));
    let pa = a.mul(a.shuffle::<3, 3, 3, 4>(one));
    let pb = b.mul(b.shuffle::<3, 3, 3, 4>(one));
    let mix = pa.add(pb.sub(pa).mul(F4::splat(t)));
    if mix.lanes()[3] <= 0.0 {
        return [0, 0, 0, 0];
    }
    mix.div(mix.shuffle::<3, 3, 3, 4>(one))
        .add(F4::splat(0.5))
        .max(F4::zero())
        .min(F4::splat(255.0))
        .to_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: i32, h: i32, f: impl Fn(i32, i32) -> u8) -> (Vec<u8>, Vec<f32>) {
        let mut v = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let c = f(x, y);
                v.extend([c, c, c, 255]);
            }
        }
        let l = v.chunks(4).map(luma).collect();
        (v, l)
    }

    #[test]
    fn flat_regions_are_untouched() {
        let (px, luma) = image(16, 16, |_, _| 120);
        let img = Image {
            px: &px,
            luma: &luma,
            w: 16,
            h: 16,
        };
        for y in 0..16 {
            for x in 0..16 {
                assert_eq!(img.filter(x, y), [120, 120, 120, 255]);
            }
        }
    }

    #[test]
    fn a_stair_stepped_edge_is_softened() {
        // A shallow dark/light edge: y < x/4 is white.
        let (px, luma) = image(32, 16, |x, y| if 4 * y < x { 255 } else { 0 });
        let img = Image {
            px: &px,
            luma: &luma,
            w: 32,
            h: 16,
        };
        let mut changed = 0;
        for y in 1..15 {
            for x in 1..31 {
                let f = img.filter(x, y)[0];
                let o = img.get(x, y)[0];
                if f != o {
                    changed += 1;
                    assert!(f > 0 && f < 255, "blends are intermediate");
                }
            }
        }
        assert!(changed > 10, "{changed}");
    }

    /// The pass's output against the definition, [`Image::filter`] at
    /// every pixel of the resolved image: the tiles with no geometry, the
    /// rows and columns outside the background spans and the frame's border
    /// skip only pixels the filter leaves as they are.
    #[test]
    fn the_pass_filters_every_pixel_as_the_filter_does() {
        use crate::graph::{Buffer, PlaneView};
        use serde_json::json;
        let model = |name: &str| {
            let path = format!("{}/../shared/models/{name}", env!("CARGO_MANIFEST_DIR"));
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let format = crate::io::ModelFormat::from_path(name).expect("known extension");
            crate::io::load(format, &bytes).unwrap_or_else(|e| panic!("{name}: {e}"))
        };
        let cases = [
            ("bunny.obj", json!({"width": 203, "height": 150})),
            // The model past the frame's border and over many tile borders.
            (
                "bunny.obj",
                json!({"width": 161, "height": 130, "zoom": 2.5}),
            ),
            (
                "bunny.obj",
                json!({"width": 150, "height": 131, "background": null}),
            ),
            (
                "teapot.obj",
                json!({"width": 190, "height": 67, "background": "#202020"}),
            ),
            (
                "cube.obj",
                json!({"width": 129, "height": 129, "mode": "wireframe"}),
            ),
            (
                "cube.obj",
                json!({"width": 100, "height": 70, "mode": "solid+wireframe", "background": null}),
            ),
            (
                "rubi_blender.ply",
                json!({"width": 140, "height": 140, "opacity": 0.6}),
            ),
        ];
        for (name, mut options) in cases {
            options["antialias"] = json!(1);
            let config = crate::config::Config::from_json(&options.to_string())
                .unwrap_or_else(|e| panic!("{options}: {e}"));
            let (mut px, mut luma) = (Vec::new(), Vec::new());
            let out = crate::render::render_observed(
                &model(name),
                &config,
                &mut |v: &PlaneView| match (v.desc.name.as_str(), &v.channels[0]) {
                    ("resolve.rgba", Buffer::Rgba8(b)) => px = b.clone(),
                    ("resolve.luma", Buffer::F32(b)) => luma = b.clone(),
                    _ => {}
                },
            )
            .expect("renders")
            .into_image()
            .expect("an image");
            let (w, h) = (out.width as i32, out.height as i32);
            let img = Image {
                px: &px,
                luma: &luma,
                w,
                h,
            };
            let mut edges = 0;
            for y in 0..h {
                for x in 0..w {
                    let want = img.filter(x, y);
                    edges += (want != img.get(x, y)) as usize;
                    let i = (y * w + x) as usize * 4;
                    assert_eq!(out.rgba[i..i + 4], want, "{name} {options}: pixel {x}, {y}");
                }
            }
            assert!(edges > 100, "{name} {options}: {edges} pixels filtered");
        }
    }

    #[test]
    fn a_span_is_the_first_and_last_pixel_unlike_the_background() {
        let (w, h) = (70, 1);
        let mut luma = vec![0.25f32; 70];
        let px = vec![0u8; 70 * 4];
        let img = |l: &[f32]| -> Vec<(i32, i32)> {
            let img = Image {
                px: &px,
                luma: l,
                w,
                h,
            };
            // Every window of the row, brute force against the lane scan.
            let mut got = Vec::new();
            for a in 0..w {
                for b in a + 1..=w {
                    let unlike: Vec<i32> = (a..b).filter(|&x| l[x as usize] != 0.25).collect();
                    let want = match (unlike.first(), unlike.last()) {
                        (Some(&lo), Some(&hi)) => (lo, hi),
                        _ => NO_SPAN,
                    };
                    assert_eq!(img.span_unlike(a, b, 0, 0.25), want, "{a}..{b}");
                    got.push(want);
                }
            }
            got
        };
        assert!(img(&luma).iter().all(|&s| s == NO_SPAN));
        for (k, x) in [3usize, 4, 31, 64, 65, 69].into_iter().enumerate() {
            luma[x] = k as f32;
            img(&luma);
        }
    }

    #[test]
    fn blending_in_lanes_gives_the_scalar_bytes() {
        // Every alpha pair on a grid of colours and blend factors.
        let mut seed = 1u32;
        let mut byte = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 24) as u8
        };
        for aa in 0..=255u8 {
            for ba in (0..=255u8).step_by(3) {
                let a = [byte(), byte(), byte(), aa];
                let b = [byte(), byte(), byte(), ba];
                for k in 0..=20 {
                    let t = k as f32 / 20.0 * byte() as f32 / 255.0;
                    assert_eq!(
                        blend4(a, b, t),
                        blend_premultiplied(a, b, t),
                        "{a:?} {b:?} {t}"
                    );
                }
            }
        }
    }

    #[test]
    fn blending_against_transparency_keeps_colour() {
        let p = blend_premultiplied([200, 100, 50, 255], [0, 0, 0, 0], 0.5);
        assert_eq!(p, [200, 100, 50, 128]);
    }
}
