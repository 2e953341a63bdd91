//! raster: the visibility pass — which triangle covers each sample, and how deep.
//!
//! Reads: nothing (the triangles binned by [`Setup::new`]). Writes, per tile:
//! `raster.tri` (u32: the opaque sub-triangle covering each sample, or [`NONE`])
//! and `raster.depth` (f32, NDC depth in 0..=1). Present in every PNG render
//! but the wireframe mode's. Translucent sub-triangles ([`Layers`]) are
//! binned apart and left to the transparency pass.
//!
//! Setup transforms the vertices to clip space, clips in homogeneous space
//! against the near plane and a guard band (so a camera inside the model
//! works), snaps vertices to 1/256 sample, culls back faces when asked and
//! bins the sub-triangles per tile in submission order. Rasterization is
//! watertight: integer edge functions with the top-left fill rule, so a
//! sample on an edge shared by two triangles is covered exactly once.

use std::sync::Arc;

use glam::{Mat4, Vec4};

use crate::geometry::Mesh;
use crate::graph::{Format, FrameSize, Graph, PlaneId, Scope};
use crate::simd::U4;

/// No triangle covers the sample.
pub const NONE: u32 = u32::MAX;

/// Whether the sixteen ids `ids[at..at + 16]` are all [`NONE`] (false if
/// there are fewer): their AND is all ones only then, one test for sixteen.
/// How shade and resolve skip the background inside tiles the model touches.
#[inline(always)]
pub fn sixteen_uncovered(ids: &[u32], at: usize) -> bool {
    let Some(ids) = ids.get(at..at + 16) else {
        return false;
    };
    let q = |j: usize| <&[u32; 4]>::try_from(&ids[j..j + 4]).map(U4::load);
    match (q(0), q(4), q(8), q(12)) {
        (Ok(a), Ok(b), Ok(c), Ok(d)) => !a.and(b).and(c).and(d).not().any(),
        _ => false,
    }
}
/// Where the run of background samples (`NONE`) starting at `x` ends, in
/// one row of the id plane: sixteen ids a test (their AND is all ones only
/// if all are `NONE`), then [`run_end`]'s four. The long runs are the
/// background inside tiles the model touches (four ids a test in
/// `run_end` before: bunny render of a cached model 500² 12.216 → 12.187 M
/// wasm fuel, 2000² 95.43 → 95.36 M).
#[inline(always)]
pub fn background_end(row: &[u32], x: usize) -> usize {
    let mut end = x + 1;
    while sixteen_uncovered(row, end) {
        end += 16;
    }
    run_end(row, end - 1)
}

/// Where the run of samples starting at `x` that show the same
/// sub-triangle ends (exclusive), in one row of the id plane. Four ids a
/// test in lanes, the rest one at a time (all one at a time: bunny `shade`
/// 500² 9.4 M fuel against 9.2, aa 4 80.4 against 75.2, 2000² 82.5
/// against 79.4; the long runs are the background inside tiles the model
/// touches).
#[inline(always)]
pub fn run_end(row: &[u32], x: usize) -> usize {
    let id = row[x];
    let want = U4::splat(id);
    let mut end = x + 1;
    while let Some(Ok(four)) = row.get(end..end + 4).map(<&[u32; 4]>::try_from) {
        let same = U4::load(four).eq(want).bitmask();
        if same != 0b1111 {
            return end + same.trailing_ones() as usize;
        }
        end += 4;
    }
    while end < row.len() && row[end] == id {
        end += 1;
    }
    end
}

/// A sub-triangle's original edges along one row ([`Setup::edge_bands`]).
#[derive(Debug, Default)]
pub struct EdgeBands {
    /// The edges near some column: e at column 0, its step a column, and
    /// the divisor that makes it a distance in samples.
    edges: [(i64, i64, f32); 3],
    count: usize,
    /// The columns near an edge, in order, not overlapping.
    pub ranges: smallvec::SmallVec<[std::ops::Range<usize>; 3]>,
}

impl EdgeBands {
    /// [`Setup::edge_distance`] at column `c`, bit for bit, where it is
    /// below the bands' reach; otherwise no nearer than the reach.
    #[inline(always)]
    pub fn distance(&self, c: usize) -> f32 {
        let mut best = f32::INFINITY;
        for &(e0, step, den) in &self.edges[..self.count] {
            let e = (e0 + step * c as i64) as f32;
            best = best.min(e.abs() / den);
        }
        best
    }
}

/// Set in a sub-triangle's `source` when the original triangle's wound
/// normal faces away from the viewer (the shader flips it).
pub const BACK_FACING: u32 = 1 << 31;

/// `clip_ref` of a sub-triangle that is its original triangle.
pub const IDENTITY: u32 = u32::MAX;
/// `clip_ref` of a sub-triangle that is its original with vertices 1, 2 swapped.
pub const SWAPPED: u32 = u32::MAX - 1;

/// Sub-sample precision: 8 bits (1/256 sample).
const SUBPIXEL_BITS: u32 = 8;
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
/// The guard band: geometry is clipped to |x|, |y| ≤ GUARD·w, which keeps
/// fixed-point coordinates (and edge-function products) far inside i64.
const GUARD: f32 = 2.0;

/// What splits a frame's triangles into opaque and translucent ones, and
/// how far lines drawn along their edges reach. The default: all opaque, no margin.
#[derive(Clone, Copy, Debug, Default)]
pub struct Layers<'a> {
    /// Per-face group ids and the opacity of each group (`highlight`'s `opacity`).
    pub group_alpha: Option<(&'a [u16], &'a [f32])>,
    /// The opacity of front faces (x-ray's `xray_opacity`); `None`: as the rest.
    pub front_alpha: Option<f32>,
    /// Widen every triangle's bin box by this many samples: the reach of a
    /// line drawn centred on its edges (the wireframe modes).
    pub bin_margin: f32,
}

impl Layers<'_> {
    fn is_active(&self) -> bool {
        self.group_alpha.is_some() || self.front_alpha.is_some()
    }

    /// The opacity of original triangle `t`; `front`: its outside faces the viewer.
    #[inline]
    fn alpha(&self, t: u32, front: bool) -> f32 {
        let group = match self.group_alpha {
            Some((faces, alpha)) => faces
                .get(t as usize)
                .and_then(|&g| alpha.get(g as usize))
                .copied()
                .unwrap_or(1.0),
            None => 1.0,
        };
        match self.front_alpha {
            Some(a) if front => group * a,
            _ => group,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterParams {
    /// Drop triangles that face away from the camera.
    pub cull_backface: bool,
    /// The mesh is wound clockwise seen from outside: swap front and back.
    pub flip_winding: bool,
}

/// The screen-space triangles of a frame, binned per tile. Structure of
/// arrays: one `Vec` per attribute, indexed by sub-triangle id.
#[derive(Debug, Default)]
pub struct Setup {
    /// Fixed-point sample-space vertex coordinates (1/256 sample), wound so
    /// that covered samples have non-negative edge functions.
    pub xs: Vec<[i32; 3]>,
    pub ys: Vec<[i32; 3]>,
    /// Depth plane: z = d[0]·x + d[1]·y + d[2] at sample-space (x, y).
    pub depth: Vec<[f32; 3]>,
    /// 1/w of each vertex (perspective-correct interpolation).
    pub inv_w: Vec<[f32; 3]>,
    /// The original triangle (| [`BACK_FACING`]).
    pub source: Vec<u32>,
    /// For sub-triangles made by clipping: the barycentric coordinates of
    /// their vertices in the original triangle (index into `clip_bary`);
    /// [`IDENTITY`] when the vertices are the original ones in order,
    /// [`SWAPPED`] when they are the original ones with 1 and 2 swapped.
    pub clip_ref: Vec<u32>,
    pub clip_bary: Vec<[[f32; 3]; 3]>,
    /// Bit k set when edge k (vertex k → k+1) lies on an edge of the
    /// original triangle (not on a clipping plane): the edges a stroke draws.
    pub edge_mask: Vec<u8>,
    /// Opacity per sub-triangle when the frame has translucent layers
    /// (empty: every sub-triangle is opaque). Below 1: translucent, binned
    /// apart from the opaque ones.
    pub alpha: Vec<f32>,
    /// Per tile, the opaque sub-triangles overlapping it (CSR: `bin_start[t]..bin_start[t+1]`).
    pub bin_start: Vec<u32>,
    pub bins: Vec<u32>,
    /// Per tile, the translucent sub-triangles overlapping it (CSR; empty
    /// when there are none).
    pub translucent_start: Vec<u32>,
    pub translucent: Vec<u32>,
    /// The sub-triangles being set up (see [`Setup::split`]).
    pending: Vec<Pending>,
    /// The sum of their boxes' widths (fixed point).
    box_widths: i64,
    /// Their mean box is at most [`SMALL_MEAN`] samples wide: the wasm
    /// raster tries [`rasterize_small`] first.
    small: bool,
}

/// See [`Setup::small`]: wide boxes cost the box test more than their
/// spans, and the span path's call more than inlined spans: bunny raster
/// 2000² (mean box 33 samples wide) 18.69 → 17.91 M wasm fuel (spans
/// only: 17.87 M); at 500² (mean 8.4) it stays 2.22 M.
const SMALL_MEAN: i64 = 16;

/// One sub-triangle's columns of [`Setup`] while the frame is set up, and
/// the tiles it overlaps as [x0, x1, y0, y1] (see [`Setup::push`]).
#[derive(Clone, Copy, Debug)]
struct Pending {
    xs: [i32; 3],
    ys: [i32; 3],
    depth: [f32; 3],
    inv_w: [f32; 3],
    source: u32,
    clip_ref: u32,
    rect: [u16; 4],
    edge_mask: u8,
}

/// What the setup of every sub-triangle of a frame reads.
struct Frame<'a> {
    /// The frame in samples.
    sw: u32,
    sh: u32,
    params: RasterParams,
    layers: &'a Layers<'a>,
    /// A tile's side in fixed point.
    tile: i64,
    /// Tiles across and down.
    tiles: (usize, usize),
    /// The bins' margin in fixed point.
    pad: i64,
}

#[derive(Clone, Copy)]
struct ClipVert {
    p: Vec4,
    /// Barycentric coordinates in the original triangle.
    b: [f32; 3],
}

/// A vertex in sample space: snapped position (1/256 sample), NDC depth
/// and 1/w, with its clip-space outcode (one load a corner for a triangle).
#[derive(Clone, Copy, Debug, Default)]
struct Snapped {
    x: i32,
    y: i32,
    z: f32,
    iw: f32,
    code: u8,
}

/// Outcode bits of a clip-space vertex: outside one frustum plane each
/// (a triangle with all three vertices outside one plane is dropped) …
const FRUSTUM: u8 = 0b11_1111;
/// … and outside the depth range or the guard band: a triangle with such a
/// vertex goes through the clipper.
const NEEDS_CLIP: u8 = 1 << 6;

#[inline(always)]
fn outcode(p: Vec4) -> u8 {
    let frustum = (p.z < 0.0) as u8
        | ((p.z > p.w) as u8) << 1
        | ((p.x > p.w) as u8) << 2
        | ((p.x < -p.w) as u8) << 3
        | ((p.y > p.w) as u8) << 4
        | ((p.y < -p.w) as u8) << 5;
    let inside = p.z >= 0.0 && p.w > 0.0 && p.x.abs() <= GUARD * p.w && p.y.abs() <= GUARD * p.w;
    frustum | if inside { 0 } else { NEEDS_CLIP }
}

/// Clip space → sample space (y down), snapped to 1/256 sample.
#[inline(always)]
fn snap(p: Vec4, sw: f32, sh: f32) -> Snapped {
    let iw = 1.0 / p.w;
    let nx = p.x * iw;
    let ny = p.y * iw;
    let sx = (nx * 0.5 + 0.5) * sw;
    let sy = (0.5 - ny * 0.5) * sh;
    Snapped {
        x: round(sx * ONE as f32),
        y: round(sy * ONE as f32),
        z: p.z * iw,
        iw,
        code: 0,
    }
}

impl Setup {
    /// Transform, clip, snap, cull and bin the mesh's triangles, all opaque.
    pub fn new(mesh: &Mesh, view_proj: Mat4, frame: FrameSize, params: RasterParams) -> Setup {
        Setup::layered(mesh, view_proj, frame, params, Layers::default())
    }

    /// [`Setup::new`] with `layers` deciding each triangle's opacity (those
    /// of opacity 0 are dropped) and the bins' margin.
    pub fn layered(
        mesh: &Mesh,
        view_proj: Mat4,
        frame: FrameSize,
        params: RasterParams,
        layers: Layers,
    ) -> Setup {
        let (sw, sh) = frame.samples();
        // Per vertex, once: the clip-space position, its outcode and, for
        // vertices inside the guard band, the snapped sample-space position
        // that a triangle's setup reads (the 1M-triangle torus shares 500k
        // vertices): torus 1M setup 499 → 241 M native instructions a render
        // (callgrind), bunny 500² build 3.6 → 2.4 M wasm fuel.
        // (The clipper recomputes the clip-space positions it needs: same
        // product, same result.)
        let snapped: Vec<Snapped> = mesh
            .positions
            .iter()
            .map(|p| {
                let c = view_proj * Vec4::new(p[0], p[1], p[2], 1.0);
                let code = outcode(c);
                let s = if code & NEEDS_CLIP == 0 {
                    snap(c, sw as f32, sh as f32)
                } else {
                    Snapped::default()
                };
                Snapped { code, ..s }
            })
            .collect();
        let (tx, ty) = (frame.tiles_x() as usize, frame.tiles_y() as usize);
        let f = Frame {
            sw,
            sh,
            params,
            layers: &layers,
            tile: (frame.tile_edge() * frame.factor) as i64 * ONE,
            tiles: (tx, ty),
            pad: (layers.bin_margin.max(0.0) * ONE as f32).ceil() as i64,
        };
        let mut s = Setup::default();
        let mut scratch = (Vec::with_capacity(9), Vec::with_capacity(9));
        // Culled without a call: the back faces of an opaque frame.
        let cull_now = params.cull_backface && !layers.is_active();
        // A kept triangle's setup called through a pointer wasm-opt cannot
        // see through: inlined back (its one caller), `push`'s straight-line
        // code up to its first `if` shared the loop body's fuel block, so the
        // bunny's 2708 culled triangles paid for it too (≈195 fuel each).
        // Bunny 500² setup 1.90 → 1.42 M wasm fuel (render of a cached
        // model 17.84 → 17.36 M).
        // A frame without layers keeps a triangle without asking again
        // what the loop asked (its area, its facing) nor its opacity:
        // bunny 500² setup 1.42 → 1.32 M wasm fuel.
        let layered = layers.is_active();
        #[cfg(target_arch = "wasm32")]
        let keep: fn(&mut Setup, u32, [&Snapped; 3], i64, &Frame) =
            std::hint::black_box(if layered {
                Setup::keep::<true>
            } else {
                Setup::keep::<false>
            });
        #[cfg(not(target_arch = "wasm32"))]
        let keep = |s: &mut Setup, t: u32, v: [&Snapped; 3], area: i64, f: &Frame| {
            if layered {
                s.keep::<true>(t, v, area, f)
            } else {
                s.keep::<false>(t, v, area, f)
            }
        };
        // The loop keeps to what every triangle needs (its outcodes, area
        // and facing); a kept one's setup and a clipped one's clipping are
        // calls. wasmi charges a loop body's straight-line code on entry
        // whichever way it branches, and the clipper's three clip-space
        // products and polygon stores sat in it, so each of the bunny's
        // 4968 triangles paid for them; its 2708 culled ones now stop
        // after the area (but see `keep` below). With the
        // tile ranges taken from `push`'s box instead of again in `bin`:
        // bunny 500² setup 2.18 → 2.09 M wasm fuel.
        for (t, tri) in mesh.indices.iter().enumerate() {
            let [a, b, c] = tri.map(|i| &snapped[i as usize]);
            let (ka, kb, kc) = (a.code, b.code, c.code);
            // Trivial reject: all three vertices outside one plane.
            if ka & kb & kc & FRUSTUM != 0 {
                continue;
            }
            if (ka | kb | kc) & NEEDS_CLIP != 0 {
                s.clip(mesh, view_proj, t as u32, &f, &mut scratch);
                continue;
            }
            let area = (b.x as i64 - a.x as i64) * (c.y as i64 - a.y as i64)
                - (b.y as i64 - a.y as i64) * (c.x as i64 - a.x as i64);
            // The back-face test of `push` (area > 0: the wound normal
            // faces away), ahead of the call.
            if area == 0 || (cull_now && (area > 0) != params.flip_winding) {
                continue;
            }
            keep(&mut s, t as u32, [a, b, c], area, &f);
        }
        s.bin(tx, ty);
        s.small = s.box_widths <= SMALL_MEAN * ONE * s.xs.len() as i64;
        s
    }

    /// [`Setup::push`] of a triangle inside the guard band (out of line:
    /// see the loop in [`Setup::layered`]). Its vertices by reference: the
    /// loop body copied them for the call, each triangle culled or not
    /// (bunny 500² setup 1.32 → 1.29 M wasm fuel).
    #[inline(never)]
    fn keep<const LAYERED: bool>(&mut self, source: u32, v: [&Snapped; 3], area: i64, f: &Frame) {
        self.push(source, v.map(|v| *v), area, None, f, !LAYERED);
    }

    /// Clip original triangle `t` against the near plane and the guard
    /// band, then push the fan of sub-triangles that remains (out of line:
    /// few triangles need it).
    #[inline(never)]
    fn clip(
        &mut self,
        mesh: &Mesh,
        view_proj: Mat4,
        t: u32,
        f: &Frame,
        (poly, tmp): &mut (Vec<ClipVert>, Vec<ClipVert>),
    ) {
        let tri = mesh.indices[t as usize];
        let to_clip = |i: u32| {
            let p = mesh.positions[i as usize];
            view_proj * Vec4::new(p[0], p[1], p[2], 1.0)
        };
        poly.clear();
        poly.extend((0..3).map(|k| {
            let mut b = [0.0; 3];
            b[k] = 1.0;
            ClipVert {
                p: to_clip(tri[k]),
                b,
            }
        }));
        // Sutherland–Hodgman against z ≥ 0 and the guard band.
        let planes: [fn(Vec4) -> f32; 5] = [
            |p| p.z,
            |p| GUARD * p.w - p.x,
            |p| GUARD * p.w + p.x,
            |p| GUARD * p.w - p.y,
            |p| GUARD * p.w + p.y,
        ];
        for plane in planes {
            clip_polygon(poly, tmp, plane);
            std::mem::swap(poly, tmp);
            if poly.len() < 3 {
                return;
            }
        }
        let at = |v: ClipVert| snap(v.p, f.sw as f32, f.sh as f32);
        for k in 1..poly.len() - 1 {
            let v = [poly[0], poly[k], poly[k + 1]].map(|v| (at(v), v.b));
            let [a, b, c] = v.map(|(s, _)| s);
            let area = (b.x as i64 - a.x as i64) * (c.y as i64 - a.y as i64)
                - (b.y as i64 - a.y as i64) * (c.x as i64 - a.x as i64);
            self.push(t, [a, b, c], area, Some(v.map(|(_, b)| b)), f, false);
        }
    }

    /// Add one sub-triangle of original triangle `source`, unless it covers
    /// nothing, faces away when culled or is fully transparent. `area`:
    /// twice its signed area ([`Setup::layered`]). `bary`: its vertices'
    /// barycentric coordinates in the original triangle when it was made
    /// by clipping (`None`: the original's vertices in order). `checked`:
    /// the frame has no layers and the caller dropped the triangle if its
    /// area is 0 or if it is culled.
    #[inline(always)]
    fn push(
        &mut self,
        source: u32,
        v: [Snapped; 3],
        area: i64,
        bary: Option<[[f32; 3]; 3]>,
        f: &Frame,
        checked: bool,
    ) {
        let (sw, sh, params, layers) = (f.sw, f.sh, f.params, f.layers);
        let [v0, v1, v2] = v;
        let (x0, x1) = (v0.x.min(v1.x).min(v2.x), v0.x.max(v1.x).max(v2.x));
        let (y0, y1) = (v0.y.min(v1.y).min(v2.y), v0.y.max(v1.y).max(v2.y));
        // A triangle whose bounding box holds no sample centre of the
        // frame covers nothing: dropped before its depth plane and bins.
        // Most of a 1M-triangle mesh at 500² is such slivers and specks:
        // this cut its setup + raster from 900 M to 713 M instructions a
        // render (callgrind, native).
        // (Lines drawn along the edges reach beyond the triangle: then keep it.)
        let half = ONE / 2;
        let mut single = None;
        if layers.bin_margin == 0.0 {
            let first = |v: i32| ((v as i64 - half + ONE - 1) >> SUBPIXEL_BITS).max(0);
            let last = |v: i32, n: u32| ((v as i64 - half) >> SUBPIXEL_BITS).min(n as i64 - 1);
            let (fx, lx, fy, ly) = (first(x0), last(x1, sw), first(y0), last(y1, sh));
            if fx > lx || fy > ly {
                return;
            }
            // (Not in wasm: the bunny's few specks did not pay for the
            // test there, build 2.5 → 2.8 M fuel at 500².)
            if cfg!(not(target_arch = "wasm32")) && fx == lx && fy == ly {
                single = Some((fx, fy));
            }
        }
        // Twice the signed area in y-down sample space. Screen y points
        // down, so a triangle counter-clockwise in NDC (front-facing) has a
        // negative area here.
        if !checked && area == 0 {
            return;
        }
        // `back`: the wound normal faces away from the viewer (the shader
        // flips it); culling asks whether the *outside* faces away.
        let back = area > 0;
        let outside_away = back != params.flip_winding;
        let alpha = if !checked && layers.is_active() {
            let a = layers.alpha(source, !outside_away);
            if a <= 0.0 {
                return;
            }
            Some(a)
        } else {
            None
        };
        // A translucent triangle is kept facing away too: a translucent
        // part shows its far side.
        if !checked && outside_away && params.cull_backface && alpha.is_none_or(|a| a >= 1.0) {
            return;
        }
        // Rasterization wants positive area: swap two vertices otherwise.
        let swapped = area < 0;
        let order = if swapped { [0usize, 2, 1] } else { [0, 1, 2] };
        let vs = order.map(|k| v[k]);
        // Depth plane through the three snapped vertices (in f64, stored f32).
        let p = |k: usize| {
            (
                vs[k].x as f64 / ONE as f64,
                vs[k].y as f64 / ONE as f64,
                vs[k].z as f64,
            )
        };
        let (p0, p1, p2) = (p(0), p(1), p(2));
        let (ux, uy, uz) = (p1.0 - p0.0, p1.1 - p0.1, p1.2 - p0.2);
        let (vx, vy, vz) = (p2.0 - p0.0, p2.1 - p0.1, p2.2 - p0.2);
        let det = ux * vy - uy * vx;
        let dzdx = (uz * vy - vz * uy) / det;
        let dzdy = (vz * ux - uz * vx) / det;
        let c = p0.2 - dzdx * p0.0 - dzdy * p0.1;
        // The tiles its box (widened by the bins' margin) overlaps, as
        // [x0, x1, y0, y1] (inclusive; x0 > x1 when none): 8 bytes a
        // sub-triangle instead of an Option of four usizes. From the box
        // above rather than again from `xs` and `ys` in `bin`.
        let range = |lo: i32, hi: i32, n: usize, max: u32| {
            let lo = (lo as i64 - f.pad).max(0);
            let hi = (hi as i64 + f.pad).min(max as i64 * ONE - 1);
            if hi < lo {
                return None;
            }
            Some((
                (lo / f.tile) as u16,
                ((hi / f.tile) as usize).min(n - 1) as u16,
            ))
        };
        let mut rect = match range(x0, x1, f.tiles.0, sw).zip(range(y0, y1, f.tiles.1, sh)) {
            Some(((x0, x1), (y0, y1))) => [x0, x1, y0, y1],
            None => [1, 0, 1, 0],
        };
        if let Some((cx, cy)) = single {
            // The box holds one sample centre of the frame: when the
            // triangle misses it (the top-left rule as the raster's), the
            // sub-triangle keeps its id but is binned nowhere (torus 1M:
            // 86,458 of its 142,794 sub-triangles; with the raster's
            // one-sample path, setup+raster 270 → 244 M instructions).
            let (px, py) = (cx * ONE + half, cy * ONE + half);
            let covered = (0..3).all(|k| {
                let (vx, vy) = (vs[k].x as i64, vs[k].y as i64);
                let (dx, dy) = (vs[(k + 1) % 3].x as i64 - vx, vs[(k + 1) % 3].y as i64 - vy);
                let bias = if (dy == 0 && dx > 0) || dy < 0 { 0 } else { -1 };
                dx * (py - vy) - dy * (px - vx) + bias >= 0
            });
            if !covered {
                rect = [1, 0, 1, 0];
            }
        }
        if let Some(a) = alpha {
            self.alpha.push(a.min(1.0));
        }
        let (edge_mask, clip_ref) = match bary {
            Some(b) => {
                let mut mask = 0u8;
                for k in 0..3 {
                    let (p, q) = (&b[order[k]], &b[order[(k + 1) % 3]]);
                    if (0..3).any(|j| p[j] == 0.0 && q[j] == 0.0) {
                        mask |= 1 << k;
                    }
                }
                self.clip_bary.push(order.map(|k| b[k]));
                (mask, self.clip_bary.len() as u32 - 1)
            }
            // The original's three edges.
            None => (0b111, if swapped { SWAPPED } else { IDENTITY }),
        };
        self.box_widths += (x1 - x0) as i64;
        self.pending.push(Pending {
            xs: vs.map(|v| v.x),
            ys: vs.map(|v| v.y),
            depth: [dzdx as f32, dzdy as f32, c as f32],
            inv_w: vs.map(|v| v.iw),
            source: source | if back { BACK_FACING } else { 0 },
            clip_ref,
            rect,
            edge_mask,
        });
    }

    /// The columns of the sub-triangles pushed so far, and their tile
    /// ranges. One push a sub-triangle, then one pass a column: the
    /// bunny's 2260 kept triangles at 500² paid 262 fuel each for nine
    /// pushes (each with its capacity check), now one push and 46 fuel
    /// of passes: bunny 500² setup 2.09 → 1.89 M wasm fuel.
    fn split(&mut self) -> Vec<[u16; 4]> {
        let p = std::mem::take(&mut self.pending);
        self.xs = p.iter().map(|t| t.xs).collect();
        self.ys = p.iter().map(|t| t.ys).collect();
        self.depth = p.iter().map(|t| t.depth).collect();
        self.inv_w = p.iter().map(|t| t.inv_w).collect();
        self.source = p.iter().map(|t| t.source).collect();
        self.clip_ref = p.iter().map(|t| t.clip_ref).collect();
        self.edge_mask = p.iter().map(|t| t.edge_mask).collect();
        p.iter().map(|t| t.rect).collect()
    }

    /// Bin the sub-triangles by their tile ranges into the `tx` × `ty`
    /// tiles, in submission order: the opaque ones, then the translucent
    /// ones apart.
    fn bin(&mut self, tx: usize, ty: usize) {
        let rects = self.split();
        let alpha = &self.alpha;
        let opaque = |i: usize| alpha.get(i).is_none_or(|&a| a >= 1.0);
        (self.bin_start, self.bins) = csr(&rects, tx, ty, opaque);
        if self.alpha.iter().any(|&a| a < 1.0) {
            (self.translucent_start, self.translucent) = csr(&rects, tx, ty, |i| !opaque(i));
        }
    }

    /// The opaque sub-triangles binned into tile `t`.
    pub fn bin_of(&self, t: usize) -> &[u32] {
        &self.bins[self.bin_start[t] as usize..self.bin_start[t + 1] as usize]
    }

    /// The translucent sub-triangles binned into tile `t`.
    pub fn translucent_bin_of(&self, t: usize) -> &[u32] {
        match self.translucent_start.get(t..t + 2) {
            Some(&[a, b]) => &self.translucent[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Whether tile `t` has no geometry at all, opaque or translucent.
    pub fn tile_is_empty(&self, t: usize) -> bool {
        self.bin_start[t] == self.bin_start[t + 1] && self.translucent_bin_of(t).is_empty()
    }

    /// Distance in samples from sample-space point (`sx`, `sy`) (fixed point)
    /// to the nearest original edge of sub-triangle `i`; infinity if none.
    /// The definition [`Setup::edge_bands`]' distances are tested against,
    /// bit for bit (the passes use the bands).
    #[cfg(test)]
    pub fn edge_distance(&self, i: usize, sx: i64, sy: i64) -> f32 {
        let (x, y) = (self.xs[i], self.ys[i]);
        let mask = self.edge_mask[i];
        let mut best = f32::INFINITY;
        for k in 0..3 {
            if mask & (1 << k) == 0 {
                continue;
            }
            let (ax, ay) = (x[k] as i64, y[k] as i64);
            let (dx, dy) = (x[(k + 1) % 3] as i64 - ax, y[(k + 1) % 3] as i64 - ay);
            let e = (dx * (sy - ay) - dy * (sx - ax)) as f32;
            let len = ((dx * dx + dy * dy) as f32).sqrt();
            if len > 0.0 {
                best = best.min(e.abs() / (len * ONE as f32));
            }
        }
        best
    }

    /// The original edges of sub-triangle `i` along the columns `cols` of
    /// one row, and the columns whose sample centres may lie within `reach`
    /// samples of one of them: a superset of those where
    /// [`Setup::edge_distance`] is below `reach`. `sx0`, `sy`: the
    /// fixed-point centre of column 0 and the row. Each edge function is
    /// linear along the row, so its band is one range solved for, not
    /// tested sample by sample: a stroke costs its line's samples, not its
    /// triangle's.
    pub fn edge_bands(
        &self,
        i: usize,
        sx0: i64,
        sy: i64,
        cols: std::ops::Range<usize>,
        reach: f32,
    ) -> EdgeBands {
        let mut bands = EdgeBands::default();
        if cols.is_empty() {
            return bands;
        }
        let (x, y) = (self.xs[i], self.ys[i]);
        let mask = self.edge_mask[i];
        let (first, last) = (cols.start as f64, (cols.end - 1) as f64);
        let mut spans = [(0usize, 0usize); 3];
        let mut n = 0;
        for k in 0..3 {
            if mask & (1 << k) == 0 {
                continue;
            }
            let (ax, ay) = (x[k] as i64, y[k] as i64);
            let (dx, dy) = (x[(k + 1) % 3] as i64 - ax, y[(k + 1) % 3] as i64 - ay);
            // As edge_distance: e(c) = e0 − dy·ONE·c, distance |e| / (len·ONE).
            let len = ((dx * dx + dy * dy) as f32).sqrt();
            if !(len > 0.0) {
                continue;
            }
            let e0 = dx * (sy - ay) - dy * (sx0 - ax);
            let den = len * ONE as f32;
            // |e| < reach·den, with room for the f32 rounding of e and den.
            let limit = (reach as f64 * den as f64) * (1.0 + 1e-5) + 1.0;
            let (lo, hi) = if dy == 0 {
                if (e0 as f64).abs() >= limit {
                    continue;
                }
                (first, last)
            } else {
                let step = (dy * ONE) as f64;
                let (a, b) = ((e0 as f64 - limit) / step, (e0 as f64 + limit) / step);
                (a.min(b).floor().max(first), a.max(b).ceil().min(last))
            };
            if lo <= hi {
                bands.edges[bands.count] = (e0, -dy * ONE, den);
                bands.count += 1;
                spans[n] = (lo as usize, hi as usize + 1);
                n += 1;
            }
        }
        let spans = &mut spans[..n];
        spans.sort_unstable();
        for &(lo, hi) in spans.iter() {
            match bands.ranges.last_mut() {
                Some(r) if lo <= r.end => r.end = r.end.max(hi),
                _ => bands.ranges.push(lo..hi),
            }
        }
        bands
    }

    /// Perspective-correct barycentric coordinates of sample-space point
    /// (`sx`, `sy`) (a sample centre) in the *original* triangle of sub-triangle `i`.
    #[inline]
    pub fn barycentric(&self, i: usize, sx: i64, sy: i64) -> [f32; 3] {
        self.barycentric_run(i, sx, sy).get()
    }

    /// Barycentrics along a row starting at sample centre (`sx`, `sy`):
    /// [`BaryRun::get`] then [`BaryRun::step`] one sample right. The edge
    /// functions advance by integer steps, so every sample gets exactly what
    /// [`Setup::barycentric`] gives it, for three adds instead of six
    /// multiplies.
    #[inline(always)]
    pub fn barycentric_run(&self, i: usize, sx: i64, sy: i64) -> BaryRun<'_> {
        let (x, y) = (self.xs[i], self.ys[i]);
        // λ_k is proportional to the edge function of the opposite edge.
        let mut e = [0i64; 3];
        let mut step = [0i64; 3];
        for (k, (a, b)) in [(1usize, 2usize), (2, 0), (0, 1)].into_iter().enumerate() {
            let (ax, ay) = (x[a] as i64, y[a] as i64);
            let (dx, dy) = (x[b] as i64 - ax, y[b] as i64 - ay);
            e[k] = dx * (sy - ay) - dy * (sx - ax);
            step[k] = -dy * ONE;
        }
        let map = match self.clip_ref[i] {
            IDENTITY => BaryMap::Identity,
            SWAPPED => BaryMap::Swapped,
            r => BaryMap::Clipped(&self.clip_bary[r as usize]),
        };
        BaryRun {
            e,
            step,
            inv_w: self.inv_w[i],
            map,
        }
    }
}

/// How a sub-triangle's barycentrics map to its original triangle's.
#[derive(Clone, Copy, Debug)]
pub enum BaryMap<'a> {
    Identity,
    Swapped,
    Clipped(&'a [[f32; 3]; 3]),
}

/// Barycentric coordinates walking right along a row (see [`Setup::barycentric_run`]).
#[derive(Clone, Copy, Debug)]
pub struct BaryRun<'a> {
    e: [i64; 3],
    step: [i64; 3],
    inv_w: [f32; 3],
    map: BaryMap<'a>,
}

impl BaryRun<'_> {
    /// The coordinates at the current sample.
    #[inline(always)]
    pub fn get(&self) -> [f32; 3] {
        // Dividing λ_k by w_k makes the interpolation perspective-correct.
        let iw = self.inv_w;
        let q = [
            self.e[0] as f32 * iw[0],
            self.e[1] as f32 * iw[1],
            self.e[2] as f32 * iw[2],
        ];
        let s = q[0] + q[1] + q[2];
        let inv = if s != 0.0 { 1.0 / s } else { 0.0 };
        let l = [q[0] * inv, q[1] * inv, q[2] * inv];
        match self.map {
            BaryMap::Identity => l,
            BaryMap::Swapped => [l[0], l[2], l[1]],
            BaryMap::Clipped(b) => [
                l[0] * b[0][0] + l[1] * b[1][0] + l[2] * b[2][0],
                l[0] * b[0][1] + l[1] * b[1][1] + l[2] * b[2][1],
                l[0] * b[0][2] + l[1] * b[1][2] + l[2] * b[2][2],
            ],
        }
    }

    /// Move one sample right.
    #[inline(always)]
    pub fn step(&mut self) {
        for k in 0..3 {
            self.e[k] += self.step[k];
        }
    }
}

/// A tile binning (CSR: per tile a start, then the sub-triangle ids in
/// submission order) of the sub-triangles `keep` selects, from their tile
/// ranges `[x0, x1, y0, y1]`.
fn csr(
    rects: &[[u16; 4]],
    tx: usize,
    ty: usize,
    keep: impl Fn(usize) -> bool,
) -> (Vec<u32>, Vec<u32>) {
    let mut count = vec![0u32; tx * ty + 1];
    for (i, &[x0, x1, y0, y1]) in rects.iter().enumerate() {
        if keep(i) {
            for j in y0 as usize..=y1 as usize {
                for k in x0 as usize..=x1 as usize {
                    count[j * tx + k + 1] += 1;
                }
            }
        }
    }
    for t in 0..tx * ty {
        count[t + 1] += count[t];
    }
    let mut fill = count.clone();
    let mut bins = vec![0; count[tx * ty] as usize];
    for (i, &[x0, x1, y0, y1]) in rects.iter().enumerate() {
        if keep(i) {
            for j in y0 as usize..=y1 as usize {
                for k in x0 as usize..=x1 as usize {
                    let t = j * tx + k;
                    bins[fill[t] as usize] = i as u32;
                    fill[t] += 1;
                }
            }
        }
    }
    (count, bins)
}

/// Round half away from zero, as `f32::round`, without its libm call
/// (3% of a 1M-triangle render natively).
#[inline]
fn round(v: f32) -> i32 {
    // copysign instead of a branch: the same sums (−0 and NaN round to 0
    // either way), branch-free (torus 1M: 14.5 → 6.0 M instructions).
    (v + 0.5f32.copysign(v)) as i32
}

/// One Sutherland–Hodgman step: keep the part of `src` where `dist ≥ 0`.
fn clip_polygon(src: &[ClipVert], dst: &mut Vec<ClipVert>, dist: fn(Vec4) -> f32) {
    dst.clear();
    for i in 0..src.len() {
        let a = src[i];
        let b = src[(i + 1) % src.len()];
        let (da, db) = (dist(a.p), dist(b.p));
        if da >= 0.0 {
            dst.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            let lerp = |u: f32, v: f32| u + (v - u) * t;
            dst.push(ClipVert {
                p: a.p + (b.p - a.p) * t,
                b: [
                    lerp(a.b[0], b.b[0]),
                    lerp(a.b[1], b.b[1]),
                    lerp(a.b[2], b.b[2]),
                ],
            });
        }
    }
}

/// The planes the raster pass creates.
#[derive(Clone, Copy, Debug)]
pub struct RasterOutputs {
    pub tri: PlaneId,
    pub depth: PlaneId,
}

/// Declare the raster pass over `setup`.
pub fn add(graph: &mut Graph, setup: Arc<Setup>) -> RasterOutputs {
    let mut pass = graph.pass("raster");
    let tri = pass.write("tri", Format::U32, 1, Scope::Tile);
    let depth = pass.write("depth", Format::F32, 1, Scope::Tile);
    pass.run(move |ctx| {
        let (tw, th) = ctx.tile.sample_size();
        let (ox, oy) = ctx.tile.sample_origin();
        let [ids, depths] = &mut ctx.outputs[..] else {
            crate::bail!("raster: expected two outputs")
        };
        rasterize_tile(
            &setup,
            ctx.tile.index,
            (ox, oy, tw, th),
            ids.u32_mut(0),
            depths.f32_mut(0),
        );
        Ok(())
    });
    RasterOutputs { tri, depth }
}

/// Rasterize the opaque sub-triangles binned into one tile.
/// `rect` = (x, y, w, h) of the tile in samples; planes are `w` samples wide.
pub fn rasterize_tile(
    setup: &Setup,
    tile: usize,
    rect: (u32, u32, u32, u32),
    ids: &mut [u32],
    depths: &mut [f32],
) {
    let (_, _, tw, th) = rect;
    let n = (tw * th) as usize;
    ids[..n].fill(NONE);
    if setup.tile_is_empty(tile) {
        // Nothing reads depth where no triangle is.
        return;
    }
    depths[..n].fill(f32::INFINITY);
    let (ids, depths) = (&mut ids[..n], &mut depths[..n]);
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    if !setup.small {
        for &i in setup.bin_of(tile) {
            rasterize_spans(setup, i, rect, ids, depths);
        }
        return;
    }
    for &i in setup.bin_of(tile) {
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        if !rasterize_small(setup, i as usize, rect, ids, depths) {
            // Called through a pointer wasm-opt cannot see through (it
            // inlines a function of one caller): inlined, the span path's
            // setup shared the wasm block charged for every sub-triangle,
            // small or not (bunny raster 500² 2.81 → 2.24 M fuel with
            // boxes to 16 samples wide). (Runs of small ones in an inner
            // loop of their own instead: 2.82 M.)
            let spans: fn(&Setup, u32, (u32, u32, u32, u32), &mut [u32], &mut [f32]) =
                std::hint::black_box(rasterize_spans);
            spans(setup, i, rect, ids, depths);
        }
        #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
        rasterize_spans(setup, i, rect, ids, depths);
    }
}

/// Rasterize sub-triangle `i` into the tile by its row spans.
#[inline(always)]
fn rasterize_spans(
    setup: &Setup,
    i: u32,
    rect: (u32, u32, u32, u32),
    ids: &mut [u32],
    depths: &mut [f32],
) {
    for_each_span(setup, i as usize, rect, |span| {
        depth_test_span(ids, depths, span, i);
    });
}

/// The depth test and write of one span: where `span`'s depth is nearer
/// than `depths`, it and `id` replace what is there.
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
#[inline(always)]
fn depth_test_span(ids: &mut [u32], depths: &mut [f32], span: Span, id: u32) {
    // The span's slices zipped: no bounds check per sample (the
    // default bunny render went from 62.6 to 59.8 M wasm fuel).
    let ids_row = &mut ids[span.base + span.lo..=span.base + span.hi];
    let dep_row = &mut depths[span.base + span.lo..=span.base + span.hi];
    for (c, (d, t)) in dep_row.iter_mut().zip(ids_row.iter_mut()).enumerate() {
        let z = span.z0 + span.dzdx * (span.lo + c) as i32 as f32;
        if z < *d {
            *d = z;
            *t = id;
        }
    }
}

/// [`depth_test_span`] four samples at a time in v128 lanes. Each lane
/// computes exactly the scalar `z0 + dzdx · c` (IEEE f32 multiply, then
/// add), so the result is bit-identical to the native build. The last
/// group's lanes past the span are masked off: they read and write back
/// what is there. (Bunny raster 500² 4.2 → 3.8 M wasm fuel, 2000² 28.7 → 23.0 M.)
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
#[allow(unsafe_code)]
#[inline(always)]
fn depth_test_span(ids: &mut [u32], depths: &mut [f32], span: Span, id: u32) {
    use core::arch::wasm32::*;
    let n = ids.len().min(depths.len());
    let (start, end) = (span.base + span.lo, span.base + span.hi + 1);
    let lane = i32x4(0, 1, 2, 3);
    let (z0, dzdx, idv) = (
        f32x4_splat(span.z0),
        f32x4_splat(span.dzdx),
        u32x4_splat(id),
    );
    // The lanes' columns as f32 and the samples left in the span as
    // i32 lanes, stepped by four a group instead of made from `s` (the
    // columns are small integers, exact in f32 either way): bunny raster
    // 2000² 16.34 → 15.69 M wasm fuel (500²: 2.18 → 2.20 M, a register
    // copy more in `rasterize_small`'s rows; the span path called through
    // a pointer there instead: 500² 2.18 M but 2000² 16.11 M).
    let mut cf = f32x4_convert_i32x4(i32x4_add(i32x4_splat(span.lo as i32), lane));
    let mut left = i32x4_splat((end - start) as i32);
    let (four_f, four_i) = (f32x4_splat(4.0), i32x4_splat(4));
    let mut s = start;
    while s < end {
        if s + 4 > n {
            // The plane's last samples: one at a time.
            for k in s..end {
                let z = span.z0 + span.dzdx * (span.lo + k - start) as i32 as f32;
                if z < depths[k] {
                    depths[k] = z;
                    ids[k] = id;
                }
            }
            return;
        }
        let z = f32x4_add(z0, f32x4_mul(dzdx, cf));
        let inside = i32x4_lt(lane, left);
        cf = f32x4_add(cf, four_f);
        left = i32x4_sub(left, four_i);
        // SAFETY: s + 4 ≤ n ≤ the length of both slices; v128 loads and
        // stores need no alignment.
        let (dp, tp) = unsafe {
            (
                depths.as_mut_ptr().add(s) as *mut v128,
                ids.as_mut_ptr().add(s) as *mut v128,
            )
        };
        let (d, t) = unsafe { (v128_load(dp), v128_load(tp)) };
        let nearer = v128_and(f32x4_lt(z, d), inside);
        unsafe {
            v128_store(dp, v128_bitselect(z, d, nearer));
            v128_store(tp, v128_bitselect(idv, t, nearer));
        }
        s += 4;
    }
}

/// Sub-triangles whose box is at most this many samples wide (and
/// [`SMALL_HEIGHT`] tall) take [`rasterize_small`]: bunny raster 500²
/// 2.86 / 2.24 / 2.22 M fuel with 8 / 16 / 32, 2000² 19.15 / 18.90 / 18.69 M
/// (all three above the 17.87 M of spans only there: its boxes are wider
/// and more of them take the span path's call).
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
const SMALL_WIDTH: i32 = 32;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
const SMALL_HEIGHT: i32 = 256;

/// Rasterize sub-triangle `i` into the tile by testing every sample of its
/// box, four at a time: the three edge functions in i32 lanes (the top-left
/// rule's bias included), covered where all three are ≥ 0, which is the
/// per-sample test that [`for_each_span`]'s spans solve for, so the same
/// samples; then [`depth_test_span`]'s depth test, the same z for the same
/// sample. `false`, having done nothing, for a box too large for i32 edge
/// functions or the cheap path ([`SMALL_WIDTH`]), cut by the tile's right
/// edge (lanes past the box are then not outside the triangle) or whose
/// last four lanes would reach past the tile's planes.
///
/// Small triangles' rows are short (the bunny at 500²: 5.6 rows of 1.3
/// four-sample groups a sub-triangle and tile): solving each row's span
/// from three edges cost more than testing the box (bunny raster 500²
/// 3.00 → 2.22 M wasm fuel).
///
/// The edge functions fit i32: a box at most 32 × 256 samples holds
/// |dx| ≤ 2¹³, |dy| ≤ 2¹⁶ (1/256 sample), and a sample of its rows at most
/// 37 samples from a vertex, so |E| ≤ 2¹³·(2¹⁶ + 2⁸) + 2¹⁶·37·2⁸ < 2³¹.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
#[allow(unsafe_code)]
#[inline(always)]
fn rasterize_small(
    setup: &Setup,
    i: usize,
    rect: (u32, u32, u32, u32),
    ids: &mut [u32],
    depths: &mut [f32],
) -> bool {
    use core::arch::wasm32::*;
    let (ox, oy, tw, th) = rect;
    let (ox, oy, tw, th) = (ox as i32, oy as i32, tw as i32, th as i32);
    let (x, y) = (setup.xs[i], setup.ys[i]);
    let (x0, x1) = (x[0].min(x[1]).min(x[2]), x[0].max(x[1]).max(x[2]));
    let (y0, y1) = (y[0].min(y[1]).min(y[2]), y[0].max(y[1]).max(y[2]));
    let one = ONE as i32;
    // The box in tile-local samples, as `for_each_span`'s (fixed-point
    // coordinates are far inside i32: the guard band).
    let half = one / 2;
    let bx0 = (((x0 - half + one - 1) >> SUBPIXEL_BITS) - ox).max(0);
    let bx1 = ((x1 - half) >> SUBPIXEL_BITS) - ox;
    let by0 = (((y0 - half + one - 1) >> SUBPIXEL_BITS) - oy).max(0);
    let by1 = (((y1 - half) >> SUBPIXEL_BITS) - oy).min(th - 1);
    let groups = (bx1 - bx0).max(0) / 4 + 1;
    let n = ids.len().min(depths.len()) as i32;
    // One branch to the span path (conditions joined without
    // short-circuits): several made its setup code share the wasm
    // block this path is charged by. A box empty in the tile also goes
    // there (it returns at once).
    let small = (x1 - x0 <= SMALL_WIDTH * one)
        & (y1 - y0 <= SMALL_HEIGHT * one)
        & (bx1 <= tw - 1)
        & (bx0 <= bx1)
        & (by0 <= by1)
        & (by1 * tw + bx0 + 4 * groups <= n);
    if !small {
        return false;
    }
    let groups = groups as usize;
    let first = (by0 * tw + bx0) as usize;
    let px = (ox + bx0) * one + half;
    let py = (oy + by0) * one + half;
    let lane = i32x4(0, 1, 2, 3);
    let mut e_row = [i32x4_splat(0); 3];
    let mut step = [i32x4_splat(0); 3];
    let mut down = [i32x4_splat(0); 3];
    for k in 0..3 {
        let (vx, vy) = (x[k], y[k]);
        let (dx, dy) = (x[(k + 1) % 3] - vx, y[(k + 1) % 3] - vy);
        let bias = if (dy == 0 && dx > 0) || dy < 0 { 0 } else { -1 };
        let e = dx * (py - vy) - dy * (px - vx) + bias;
        let a = -dy * one;
        e_row[k] = i32x4_add(i32x4_splat(e), i32x4_mul(i32x4_splat(a), lane));
        step[k] = i32x4_splat(4 * a);
        down[k] = i32x4_splat(dx * one);
    }
    let [dzdx, dzdy, dz0] = setup.depth[i];
    let z_row0 = dzdx * ((ox + bx0) as f32 + 0.5) + dzdy * ((oy + by0) as f32 + 0.5) + dz0;
    let (dzdx_v, idv, zero) = (f32x4_splat(dzdx), u32x4_splat(i as u32), i32x4_splat(0));
    let (lane_f, four) = (f32x4(0.0, 1.0, 2.0, 3.0), f32x4_splat(4.0));
    let mut row_start = first;
    for row in 0..=(by1 - by0) as usize {
        let z0 = f32x4_splat(z_row0 + dzdy * row as f32);
        let mut e = e_row;
        let mut c = lane_f;
        // SAFETY: the last group of the last row ends at most at `n`
        // (checked above), and v128 loads and stores need no alignment.
        let (mut dp, mut tp) = unsafe {
            (
                depths.as_mut_ptr().add(row_start) as *mut v128,
                ids.as_mut_ptr().add(row_start) as *mut v128,
            )
        };
        for _ in 0..groups {
            let covered = i32x4_ge(v128_or(v128_or(e[0], e[1]), e[2]), zero);
            let z = f32x4_add(z0, f32x4_mul(dzdx_v, c));
            unsafe {
                let (d, t) = (v128_load(dp), v128_load(tp));
                let nearer = v128_and(f32x4_lt(z, d), covered);
                v128_store(dp, v128_bitselect(z, d, nearer));
                v128_store(tp, v128_bitselect(idv, t, nearer));
                dp = (dp as *mut f32).add(4) as *mut v128;
                tp = (tp as *mut u32).add(4) as *mut v128;
            }
            for k in 0..3 {
                e[k] = i32x4_add(e[k], step[k]);
            }
            c = f32x4_add(c, four);
        }
        for k in 0..3 {
            e_row[k] = i32x4_add(e_row[k], down[k]);
        }
        row_start += tw as usize;
    }
    true
}

/// One row of the samples a sub-triangle covers in a tile: samples
/// `base + lo ..= base + hi` of the tile plane (`base` is the row's first
/// sample of the triangle's box), at depth `z0 + dzdx · c` for sample `base + c`.
#[derive(Clone, Copy, Debug)]
pub struct Span {
    pub base: usize,
    pub lo: usize,
    pub hi: usize,
    pub z0: f32,
    pub dzdx: f32,
}

/// Call `visit` with each row span of the tile's samples that sub-triangle
/// `i` covers (watertight, top-left rule). `rect` = (x, y, w, h) of the tile
/// in samples; planes are `w` samples wide.
#[inline(always)]
pub fn for_each_span(
    setup: &Setup,
    i: usize,
    rect: (u32, u32, u32, u32),
    mut visit: impl FnMut(Span),
) {
    let (ox, oy, tw, th) = rect;
    let stride = tw as usize;
    // Sample centres of the tile's corners, in fixed point.
    let half = ONE / 2;
    let x_lo = ox as i64 * ONE + half;
    let y_lo = oy as i64 * ONE + half;
    let (x, y) = (setup.xs[i], setup.ys[i]);
    // Bounding box in tile-local samples.
    let bx0 =
        ((*x.iter().min().unwrap_or(&0) as i64 - half + ONE - 1) >> SUBPIXEL_BITS) - ox as i64;
    let bx1 = ((*x.iter().max().unwrap_or(&0) as i64 - half) >> SUBPIXEL_BITS) - ox as i64;
    let by0 =
        ((*y.iter().min().unwrap_or(&0) as i64 - half + ONE - 1) >> SUBPIXEL_BITS) - oy as i64;
    let by1 = ((*y.iter().max().unwrap_or(&0) as i64 - half) >> SUBPIXEL_BITS) - oy as i64;
    // A triangle covers at most half of its own box, so a box the tile
    // did not cut is hardly ever fully covered (and the row solve below
    // finds the same spans anyway): the twelve corner tests only when the
    // tile cut the box.
    let cut = bx0 < 0 || by0 < 0 || bx1 > tw as i64 - 1 || by1 > th as i64 - 1;
    let (bx0, by0) = (bx0.max(0), by0.max(0));
    let (bx1, by1) = (bx1.min(tw as i64 - 1), by1.min(th as i64 - 1));
    if bx0 > bx1 || by0 > by1 {
        return;
    }
    // Edge k runs from vertex k to vertex k+1; E_k(p) = d × (p − v_k).
    let mut a = [0i64; 3]; // ∂E/∂x per sample
    let mut b = [0i64; 3]; // ∂E/∂y per sample
    let mut e_row = [0i64; 3]; // E at (bx0, by0)
    let px = x_lo + bx0 * ONE;
    let py = y_lo + by0 * ONE;
    for k in 0..3 {
        let (vx, vy) = (x[k] as i64, y[k] as i64);
        let (dx, dy) = (x[(k + 1) % 3] as i64 - vx, y[(k + 1) % 3] as i64 - vy);
        // Top-left rule: top (dy = 0, dx > 0) and left (dy < 0) edges own
        // the samples on them; the others don't (bias −1).
        let top_left = (dy == 0 && dx > 0) || dy < 0;
        let bias = if top_left { 0 } else { -1 };
        a[k] = -dy * ONE;
        b[k] = dx * ONE;
        e_row[k] = dx * (py - vy) - dy * (px - vx) + bias;
    }
    let [dzdx, dzdy, dz0] = setup.depth[i];
    let z_row0 =
        dzdx * ((ox as i64 + bx0) as f32 + 0.5) + dzdy * ((oy as i64 + by0) as f32 + 0.5) + dz0;
    if cfg!(not(target_arch = "wasm32")) && bx0 == bx1 && by0 == by1 {
        // One sample of the tile (most of the 1M torus's sub-triangles):
        // its edge functions are `e_row`. (Natively: the wasm bunny's
        // raster went 3.1 → 3.2 M fuel with it.)
        if e_row.iter().all(|&e| e >= 0) {
            visit(Span {
                base: by0 as usize * stride + bx0 as usize,
                lo: 0,
                hi: 0,
                z0: z_row0 + dzdy * 0usize as f32,
                dzdx,
            });
        }
        return;
    }
    let w = (bx1 - bx0 + 1) as usize;
    // A sub-triangle covering the whole box needs no edge tests: E is
    // linear, so non-negative at the four corners means inside everywhere.
    let corner = |k: usize, cx: i64, cy: i64| e_row[k] + a[k] * cx + b[k] * cy;
    let (cw, ch) = (bx1 - bx0, by1 - by0);
    let full = cut
        && (0..3).all(|k| {
            corner(k, 0, 0) >= 0
                && corner(k, cw, 0) >= 0
                && corner(k, 0, ch) >= 0
                && corner(k, cw, ch) >= 0
        });
    // The covered span of a row, solved from the three edge functions
    // (E + a·c ≥ 0 for integer c) instead of testing every sample of the
    // bounding box: exactly the samples the per-sample test would take,
    // at a cost that follows the area, not the box (thin slanted
    // triangles, the Rubik's cube's bevels, had boxes many times their
    // area). Edge k bounds the span by ⌊E/|a|⌋ (below: c ≥ −⌊E/a⌋ when
    // a > 0; above: c ≤ ⌊E/−a⌋ when a < 0; a = 0: |a| taken as 1, the row
    // is empty when E < 0). That floor is kept as quotient and remainder
    // and stepped row to row by b's (E grows by b a row): two divisions an
    // edge a triangle instead of one an edge a row (bunny raster 500²
    // 3.8 → 3.0 M wasm fuel, 2000² 23.0 → 18.3 M).
    let mut q = [0i64; 3];
    let mut rem = [0i64; 3];
    let mut d = [1i64; 3];
    let mut bq = [0i64; 3];
    let mut br = [0i64; 3];
    if !full {
        for k in 0..3 {
            d[k] = a[k].abs().max(1);
            q[k] = e_row[k].div_euclid(d[k]);
            rem[k] = e_row[k] - q[k] * d[k];
            // One row (most triangles of the 1M torus): no step.
            if by1 > by0 {
                bq[k] = b[k].div_euclid(d[k]);
                br[k] = b[k] - bq[k] * d[k];
            }
        }
    }
    let (pos, neg) = (a.map(|a| a > 0), a.map(|a| a < 0));
    for row in 0..=(by1 - by0) as usize {
        let y = by0 as usize + row;
        let base = y * stride + bx0 as usize;
        let z0 = z_row0 + dzdy * row as f32;
        let (lo, hi) = if full {
            (0, w as i64 - 1)
        } else {
            let (mut lo, mut hi) = (0i64, w as i64 - 1);
            for k in 0..3 {
                // As selects, not a branch on a's sign an edge a row
                // (a = 0: E < 0 makes hi negative, the row empty as
                // before): bunny raster 2000² 17.66 → 16.34 M wasm fuel,
                // 500² spans 0.324 → 0.300 M.
                lo = lo.max(if pos[k] { -q[k] } else { 0 });
                let bounds_hi = neg[k] | (!pos[k] & (q[k] < 0));
                hi = hi.min(if bounds_hi { q[k] } else { i64::MAX });
                // The next row's ⌊E/d⌋.
                q[k] += bq[k];
                rem[k] += br[k];
                if rem[k] >= d[k] {
                    rem[k] -= d[k];
                    q[k] += 1;
                }
            }
            (lo, hi)
        };
        // 0 ≤ lo ≤ hi ≤ w − 1 when the row has samples: both bounds only
        // ever tighten. An `if` around the visit, not a `continue` past it:
        // with the `continue`, the visit's setup was charged to every row
        // in the wasm build, empty or not (bunny raster 2000² 16.56 →
        // 16.05 M fuel, the render of a cached model 104.40 → 103.89 M).
        if lo <= hi {
            visit(Span {
                base,
                lo: lo as usize,
                hi: hi as usize,
                z0,
                dzdx,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    /// Two triangles sharing a diagonal, in NDC-sized local coordinates,
    /// with an identity view-projection.
    fn quad(offset: [f64; 2]) -> Mesh {
        let mut b = MeshBuilder::default();
        let o = offset;
        b.positions = vec![
            [-0.7 + o[0], -0.6 + o[1], 0.5],
            [0.8 + o[0], -0.7 + o[1], 0.5],
            [0.6 + o[0], 0.9 + o[1], 0.5],
            [-0.9 + o[0], 0.7 + o[1], 0.5],
        ];
        b.indices = vec![[0, 1, 2], [0, 2, 3]];
        let mut m = b.finish();
        m.origin = [0.0; 3];
        // Undo the recentring so positions are the NDC ones above.
        let c = [0.5 * (-0.9 + 0.8) + o[0], 0.5 * (-0.7 + 0.9) + o[1]];
        for p in &mut m.positions {
            p[0] += c[0] as f32;
            p[1] += c[1] as f32;
        }
        m
    }

    fn raster(mesh: &Mesh, frame: FrameSize, cull: bool) -> (Setup, Vec<u32>) {
        let setup = Setup::new(
            mesh,
            Mat4::IDENTITY,
            frame,
            RasterParams {
                cull_backface: cull,
                flip_winding: false,
            },
        );
        let (sw, sh) = frame.samples();
        let mut img = vec![NONE; (sw * sh) as usize];
        for ty in 0..frame.tiles_y() {
            for tx in 0..frame.tiles_x() {
                let t = frame.tile(tx, ty);
                let (w, h) = t.sample_size();
                let (x0, y0) = t.sample_origin();
                let mut ids = vec![0; (w * h) as usize];
                let mut dep = vec![0.0; (w * h) as usize];
                rasterize_tile(&setup, t.index, (x0, y0, w, h), &mut ids, &mut dep);
                for y in 0..h {
                    for x in 0..w {
                        img[((y0 + y) * sw + x0 + x) as usize] = ids[(y * w + x) as usize];
                    }
                }
            }
        }
        (setup, img)
    }

    #[test]
    fn edge_bands_hold_every_sample_near_an_edge_and_its_distance() {
        // Random triangles (some with a horizontal or a degenerate edge,
        // some edges not original) against edge_distance, column by column.
        let mut seed = 0x2545_f491_u64;
        let mut next = |m: i64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as i64).rem_euclid(m)
        };
        let mut setup = Setup::default();
        for t in 0..300 {
            let mut xs = [0i32; 3].map(|_| next(64 * 256) as i32);
            let mut ys = [0i32; 3].map(|_| next(64 * 256) as i32);
            match t % 5 {
                0 => ys[1] = ys[0],
                1 => (xs[2], ys[2]) = (xs[1], ys[1]),
                _ => {}
            }
            setup.xs.push(xs);
            setup.ys.push(ys);
            setup.edge_mask.push(if t % 4 == 3 { 0b101 } else { 0b111 });
        }
        let mut inside = 0;
        for i in 0..setup.xs.len() {
            for &reach in &[0.55f32, 1.0, 1.5, 3.25] {
                let y = next(64) as i64;
                let sy = y * ONE + ONE / 2;
                let (a, b) = (next(64) as usize, next(64) as usize);
                let cols = a.min(b)..a.max(b) + 1;
                let sx0 = ONE / 2;
                let bands = setup.edge_bands(i, sx0, sy, cols.clone(), reach);
                let r = &bands.ranges;
                for w in r.windows(2) {
                    assert!(w[0].end < w[1].start, "{r:?}");
                }
                assert!(r
                    .iter()
                    .all(|b| b.start >= cols.start && b.end <= cols.end && !b.is_empty()));
                for c in cols.clone() {
                    let d = setup.edge_distance(i, sx0 + c as i64 * ONE, sy);
                    let listed = r.iter().any(|b| b.contains(&c));
                    if d < reach {
                        inside += 1;
                        assert!(
                            listed,
                            "triangle {i} column {c}: {d} < {reach} but not in {r:?}"
                        );
                        assert_eq!(bands.distance(c).to_bits(), d.to_bits());
                    } else if listed {
                        assert!(bands.distance(c) >= reach);
                    }
                }
            }
        }
        assert!(inside > 1000, "{inside}");
        // Far from the edges, nothing: a wide triangle's row through its
        // middle lists only the samples by its two slanted edges.
        let wide = Setup {
            xs: vec![[0, 200 * 256, 100 * 256]],
            ys: vec![[0, 0, 200 * 256]],
            edge_mask: vec![0b111],
            ..Setup::default()
        };
        let bands = wide.edge_bands(0, ONE / 2, 100 * ONE + ONE / 2, 0..200, 1.5);
        let listed: usize = bands.ranges.iter().map(|b| b.len()).sum();
        assert_eq!(bands.ranges.len(), 2, "{:?}", bands.ranges);
        assert!(listed <= 10, "{:?}", bands.ranges);
    }

    #[test]
    fn shared_edges_have_no_cracks_and_no_double_coverage() {
        // Brute force: every sample centre inside the quad (by exact
        // point-in-polygon on the snapped vertices) is covered exactly once;
        // the visibility buffer can hold only one id, so check coverage of
        // each triangle separately against the union.
        for (k, off) in [[0.0, 0.0], [0.0013, 0.0007], [0.31, -0.17]]
            .iter()
            .enumerate()
        {
            let frame = FrameSize {
                width: 97 + k as u32,
                height: 83,
                factor: 1,
            };
            let mesh = quad(*off);
            let (setup, both) = raster(&mesh, frame, true);
            let mut once = vec![0u8; both.len()];
            for keep in 0..2 {
                let mut m = mesh.clone();
                m.indices = vec![mesh.indices[keep]];
                let (_, img) = raster(&m, frame, true);
                for (i, v) in img.iter().enumerate() {
                    if *v != NONE {
                        once[i] += 1;
                    }
                }
            }
            assert!(once.iter().all(|&c| c <= 1), "a sample covered twice");
            for (i, v) in both.iter().enumerate() {
                assert_eq!(*v != NONE, once[i] == 1, "sample {i}");
            }
            assert!(setup.xs.len() == 2);
            assert!(once.iter().filter(|&&c| c == 1).count() > 3000);
        }
    }

    #[test]
    fn row_spans_are_exactly_the_samples_the_edge_functions_cover() {
        // Random sub-triangles (tiny to larger than a tile, clipped by the
        // tile or not) against a per-sample test of the three edge
        // functions with the top-left rule.
        let mut words = crate::testing::xorshift(0x2545_f491_4f6c_dd1d);
        let mut next = |n: i32| (words() % n as u64) as i32;
        let rect = (64, 32, 64, 48);
        for case in 0..3000 {
            let scale = [3, 40, 700, 9000][case % 4];
            let (cx, cy) = (64 * ONE as i32 + next(64 * 256), 32 * 256 + next(48 * 256));
            let mut x = [0; 3];
            let mut y = [0; 3];
            for k in 0..3 {
                x[k] = cx + next(2 * scale * 256 + 1) - scale * 256;
                y[k] = cy + next(2 * scale * 256 + 1) - scale * 256;
            }
            let area = (x[1] - x[0]) as i64 * (y[2] - y[0]) as i64
                - (y[1] - y[0]) as i64 * (x[2] - x[0]) as i64;
            if area == 0 {
                continue;
            }
            if area < 0 {
                x.swap(1, 2);
                y.swap(1, 2);
            }
            let mut setup = Setup::default();
            setup.xs.push(x);
            setup.ys.push(y);
            setup.depth.push([0.0; 3]);
            let mut got = vec![false; 64 * 48];
            for_each_span(&setup, 0, rect, |s| {
                for c in s.lo..=s.hi {
                    assert!(!got[s.base + c], "case {case}: a sample twice");
                    got[s.base + c] = true;
                }
            });
            for sy in 0..48 {
                for sx in 0..64 {
                    let px = (64 + sx) as i64 * ONE + ONE / 2;
                    let py = (32 + sy) as i64 * ONE + ONE / 2;
                    let inside = (0..3).all(|k| {
                        let (vx, vy) = (x[k] as i64, y[k] as i64);
                        let (dx, dy) = (x[(k + 1) % 3] as i64 - vx, y[(k + 1) % 3] as i64 - vy);
                        let e = dx * (py - vy) - dy * (px - vx);
                        if (dy == 0 && dx > 0) || dy < 0 {
                            e >= 0
                        } else {
                            e > 0
                        }
                    });
                    assert_eq!(got[sy * 64 + sx], inside, "case {case}: sample {sx}, {sy}");
                }
            }
        }
    }

    #[test]
    fn back_faces_are_culled_only_when_asked() {
        let mut mesh = quad([0.0, 0.0]);
        mesh.indices = vec![[0, 2, 1]];
        let frame = FrameSize {
            width: 32,
            height: 32,
            factor: 1,
        };
        let (_, culled) = raster(&mesh, frame, true);
        assert!(culled.iter().all(|&v| v == NONE));
        let (setup, kept) = raster(&mesh, frame, false);
        assert!(kept.iter().any(|&v| v != NONE));
        assert_eq!(setup.source[0] & BACK_FACING, BACK_FACING);
    }

    #[test]
    fn near_plane_crossing_triangles_are_clipped_not_dropped() {
        let mut b = MeshBuilder::default();
        b.positions = vec![[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.5, -0.5]];
        b.indices = vec![[0, 1, 2]];
        let mut m = b.finish();
        m.positions = vec![[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.5, -0.5]];
        let frame = FrameSize {
            width: 40,
            height: 40,
            factor: 1,
        };
        let (setup, img) = raster(&m, frame, true);
        assert!(setup.clip_ref[0] < SWAPPED);
        // The part with z ≥ 0 is the lower half: covered; the upper part is not.
        let covered = |x: u32, y: u32| img[(y * 40 + x) as usize] != NONE;
        assert!(covered(20, 27));
        assert!(!covered(20, 13));
        // Barycentrics at a covered sample lie in the original triangle.
        let i = img[(27 * 40 + 20) as usize] as usize;
        let b = setup.barycentric(i, 20 * ONE + ONE / 2, 27 * ONE + ONE / 2);
        assert!(b.iter().all(|v| *v >= -1e-4) && (b.iter().sum::<f32>() - 1.0).abs() < 1e-4);
    }
}
