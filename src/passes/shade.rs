//! shade: the lighting model (`shading::Lighting`) at each visible sample, once (deferred on the visibility buffer).
//!
//! Reads `raster.tri`. Writes `shade.color` (tile, f32 ×3: r, g, b in the
//! lighting space — linear when `gamma_correction` is on) for the covered
//! samples only; coverage is `raster.tri` itself, so uncovered samples and
//! tiles with no geometry cost nothing. What an uncovered sample holds is
//! undefined (a tile's scratch is not cleared, and a run's last chunk may
//! store over the background after it): every reader masks by `raster.tri`.
//! Never culled in a PNG render. Normals are interpolated per sample from
//! the corner normals (smooth) or taken per face (flat); nothing is stored
//! per sample but the triangle id, so flat shading allocates no normal plane.
//! Blinn-Phong under 1–4 directional or point lights without translucency
//! (the default and the reference's multi-light example) takes the lanes
//! path: four samples at once, one per v128 lane (`LaneLights::light`,
//! see `shade_lanes`). With per-group materials the default light runs
//! its own scalar loop (`Lighting::light_key`) and 2–4 lights side by side
//! in lanes (`Lighting::light_pack`); any other light list or model the
//! general one (`Lighting::light_many`).

use std::cell::RefCell;
use std::sync::Arc;

use glam::Vec3;

use super::raster::{background_end, run_end, Setup, BACK_FACING, IDENTITY, NONE, ONE, SWAPPED};
use crate::graph::{Format, Graph, PlaneId, Scope};
use crate::shading::lighting::{
    unit, Exponent, KeyLight, LaneLights, LightPack, Model, BLINN_PHONG, CEL, GOOCH, NORMAL,
    SSS_BLINN_PHONG,
};
use crate::shading::{Lighting, Material, Surface};
use crate::simd::{self, F4};

/// Declare the shade pass: lights the samples of `tri`.
pub fn add<'a>(
    graph: &mut Graph<'a>,
    tri: PlaneId,
    setup: Arc<Setup>,
    surface: Arc<Surface<'a>>,
    params: Lighting,
) -> PlaneId {
    let mut pass = graph.pass("shade");
    pass.read(tri);
    let color = pass.write("color", Format::F32, 3, Scope::Tile);
    pass.run(move |ctx| {
        if setup.tile_is_empty(ctx.tile.index) {
            return Ok(());
        }
        let (tw, th) = ctx.tile.sample_size();
        let (ox, oy) = ctx.tile.sample_origin();
        let ids = ctx.inputs[0].u32(0);
        let mut out = ctx.outputs[0].f32_channels_mut();
        let [r, g, b] = &mut out[..] else {
            crate::bail!("shade: expected 3 channels")
        };
        // Through an opaque pointer: inlined here, the lanes path's code
        // came out slower (bunny 500² render of a cached model 15.21 →
        // 15.94 M fuel).
        std::hint::black_box(shade_tile as fn(_, _, _, _, _, _))(
            &*setup,
            &*surface,
            &params,
            (ox, oy, tw, th),
            ids,
            [r, g, b],
        );
        Ok(())
    });
    color
}

/// Shade one tile of samples (`rect` = x, y, w, h in samples).
pub fn shade_tile(
    setup: &Setup,
    surface: &Surface,
    params: &Lighting,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
) {
    if surface.face_material.is_none() {
        if let Some(lights) = LaneLights::of(params) {
            shade_lanes(setup, surface, params, &lights, rect, ids, out);
            return;
        }
    }
    // The scalar paths in a function of their own, called through an
    // opaque pointer so that no optimiser merges it back: wasmi translates
    // a function when it is first called, and in this one the scalar
    // paths' 74 KB of code cost every first call 0.6 M fuel (bunny 25.46
    // → 24.86 M) whether they ran or not.
    std::hint::black_box(shade_scalar as fn(_, _, _, _, _, _))(
        setup, surface, params, rect, ids, out,
    );
}

/// Meshes from this many triangles up have their tile's triangles loaded
/// ahead ([`load_ahead`]); smaller ones stay in the caches anyway.
#[cfg(not(target_arch = "wasm32"))]
const LOAD_AHEAD_TRIANGLES: usize = 1 << 16;

/// The rows of a band whose triangles are loaded ahead together (a whole
/// tile's overflowed the core's cache before its shading reached them).
#[cfg(not(target_arch = "wasm32"))]
const LOAD_AHEAD_ROWS: usize = 8;

/// At the first row `y` of each band of a `tw` × `th` tile: on a large
/// mesh, [`load_ahead`] the band's sub-triangles.
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn load_band_ahead(setup: &Setup, surface: &Surface, ids: &[u32], tw: usize, th: usize, y: usize) {
    if y % LOAD_AHEAD_ROWS == 0 && surface.indices.len() >= LOAD_AHEAD_TRIANGLES {
        let rows = y * tw..(y + LOAD_AHEAD_ROWS).min(th) * tw;
        load_ahead(setup, surface, &ids[rows]);
    }
}

/// Load the attributes of the sub-triangles the tile shows, a stage at a
/// time for all of them, before the shading asks for them one at a time.
/// A sub-triangle's setup reads its columns, then its triangle's vertex
/// and normal ids, then their positions and normals: on a mesh larger
/// than the caches, three cache misses in a row, each waiting for the
/// last (about 250 ns a sub-triangle, 21% of a 1M-triangle render at
/// 500², perf). Here each stage's loads are independent of one another,
/// so the core has many in flight at once: `LaneTri::new` and this 18%
/// together, the torus render's median 60.0 → 57.0 ms over ten
/// alternating runs of 30 (one thread; tile-wide instead of by bands of
/// rows, the loads came too early and no time was saved). Native only: the
/// plugin's memory has no such latency to hide, and wasmi would charge
/// every load. It only reads: the output is the same (tested against the
/// plugin on a large mesh in `tests/wasm.rs`).
#[cfg(not(target_arch = "wasm32"))]
fn load_ahead(setup: &Setup, surface: &Surface, ids: &[u32]) {
    // What is read is folded into one value and kept, so the loads stay.
    let mut seen = 0u32;
    // The sub-triangles' columns, in order of first sight along the rows
    // (repeats within a run dropped, not across rows: the later stages
    // read those again, cached), and their triangles.
    let mut tris = Vec::new();
    let mut last = NONE;
    for &id in ids {
        if id != last && id != NONE {
            let s = id as usize;
            seen ^= setup.xs[s][0] as u32 ^ setup.ys[s][0] as u32;
            seen ^= setup.inv_w[s][0].to_bits() ^ setup.clip_ref[s];
            tris.push((setup.source[s] & !BACK_FACING) as usize);
        }
        last = id;
    }
    for &t in &tris {
        seen ^= surface.indices[t][0];
        if let Some(cn) = &surface.smooth {
            seen ^= cn.corners[t][0];
        }
    }
    for &t in &tris {
        for v in surface.indices[t] {
            seen ^= surface.positions[v as usize][0].to_bits();
        }
        match &surface.smooth {
            Some(cn) => {
                for c in cn.corners[t] {
                    seen ^= cn.normals[c as usize][0].to_bits();
                }
            }
            None => seen ^= surface.face_normals[t].x.to_bits(),
        }
    }
    std::hint::black_box(seen);
}

/// [`shade_tile`] on the per-sample path: every lighting the lanes path
/// does not take.
fn shade_scalar(
    setup: &Setup,
    surface: &Surface,
    params: &Lighting,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
) {
    // One copy of the loop per lighting function, so the default light's
    // is straight-line code.
    macro_rules! run {
        ($shader:expr) => {
            shade_run(setup, surface, params, rect, ids, out, &$shader)
        };
    }
    match (params.key_light(), params.model, params.sss.is_some()) {
        (Some(key), _, _) => run!(Key(params, key)),
        (None, Model::Normal, _) => run!(Normals(params)),
        (None, Model::BlinnPhong, false) => match LightPack::new(&params.lights) {
            Some(pack) => run!(Packed(params, pack)),
            None => run!(Many::<BLINN_PHONG, false>(params)),
        },
        (None, Model::BlinnPhong, true) => run!(Many::<BLINN_PHONG, true>(params)),
        (None, Model::Cel { .. }, false) => run!(Many::<CEL, false>(params)),
        (None, Model::Cel { .. }, true) => run!(Many::<CEL, true>(params)),
        (None, Model::Gooch { .. }, false) => run!(Many::<GOOCH, false>(params)),
        (None, Model::Gooch { .. }, true) => run!(Many::<GOOCH, true>(params)),
    }
}

/// A lighting function, `light(base, p, n, v, material)`, inlined into
/// the loop. (Closures were not: a call per sample with its arrays
/// through memory; the default bunny's wasm render took 67.1 M fuel with
/// them, 64.6 M with this trait.)
trait Shader {
    fn light(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3];
}

/// Any lighting through [`Lighting::light`]'s own dispatch: for single
/// fragments (the transparency pass), where a loop per model does not pay.
struct Any<'a>(&'a Lighting);

impl Shader for Any<'_> {
    #[inline]
    fn light(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        self.0.light(base, p, n, v, m)
    }
}

/// The fast path: one directional light.
struct Key<'a>(&'a Lighting, KeyLight);

impl Shader for Key<'_> {
    #[inline(always)]
    fn light(&self, base: [f32; 3], _: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        self.0.light_key(&self.1, base, n, v, m)
    }
}

/// Every light, one model, with or without translucency: a loop of its
/// own per combination. (One loop for all of them, dispatching per
/// sample: `shade` took 103 M wasm fuel for the default bunny under 3
/// lights; a loop per combination, 65 M.)
struct Many<'a, const MODEL: u8, const SSS: bool>(&'a Lighting);

impl<const MODEL: u8, const SSS: bool> Shader for Many<'_, MODEL, SSS> {
    #[inline(always)]
    fn light(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        self.0.light_many::<MODEL, SSS>(base, p, n, v, m)
    }
}

/// Blinn-Phong under 2–4 directional or point lights, in lanes.
struct Packed<'a>(&'a Lighting, LightPack);

impl Shader for Packed<'_> {
    #[inline(always)]
    fn light(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        self.0.light_pack(&self.1, base, p, n, v, m)
    }
}

/// The `normal` model.
struct Normals<'a>(&'a Lighting);

impl Shader for Normals<'_> {
    #[inline(always)]
    fn light(&self, _: [f32; 3], _: Vec3, n: Vec3, _: Vec3, _: &Material) -> [f32; 3] {
        self.0.normal_rgb(n)
    }
}

/// [`shade_tile`] with the lighting function `light(base, p, n, v, material)`.
#[inline(always)]
fn shade_run<F: Shader>(
    setup: &Setup,
    surface: &Surface,
    params: &Lighting,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
    light: &F,
) {
    let (ox, oy, tw, th) = rect;
    let [r, g, b] = out;
    let one = 256i64;
    let tw = tw as usize;
    let mut cache: Vec<(u32, TriangleData)> = Vec::new();
    cache.resize_with(CACHE, || (NONE, TriangleData::default()));
    for y in 0..th as usize {
        #[cfg(not(target_arch = "wasm32"))]
        load_band_ahead(setup, surface, ids, tw, th as usize, y);
        let row = y * tw;
        let sy = (oy as i64 + y as i64) * one + one / 2;
        let mut x = 0;
        while x < tw {
            let id = ids[row + x];
            let end = run_end(&ids[row..row + tw], x);
            if id != NONE {
                // Everything the run needs from its triangle, fetched once
                // per tile: a triangle's runs on later rows find it here.
                let slot = &mut cache[id as usize % CACHE];
                if slot.0 != id {
                    *slot = (
                        id,
                        TriangleData::new(setup, surface, params, light, id as usize),
                    );
                }
                let tri = &slot.1;
                if let Some(c) = tri.constant {
                    r[row + x..row + end].fill(c[0]);
                    g[row + x..row + end].fill(c[1]);
                    b[row + x..row + end].fill(c[2]);
                } else {
                    let mut bary = setup.barycentric_run(
                        id as usize,
                        (ox as i64 + x as i64) * one + one / 2,
                        sy,
                    );
                    let (span_r, span_g, span_b) = (
                        &mut r[row + x..row + end],
                        &mut g[row + x..row + end],
                        &mut b[row + x..row + end],
                    );
                    for ((pr, pg), pb) in span_r
                        .iter_mut()
                        .zip(span_g.iter_mut())
                        .zip(span_b.iter_mut())
                    {
                        let c = tri.shade(params, light, bary.get());
                        (*pr, *pg, *pb) = (c[0], c[1], c[2]);
                        bary.step();
                    }
                }
            }
            x = end;
        }
    }
}

/// Lights single samples of any sub-triangles, in any order (the fragments
/// of the transparency pass), with the same per-triangle cache as the shade pass.
pub struct SampleShader<'a> {
    setup: &'a Setup,
    surface: &'a Surface<'a>,
    params: &'a Lighting,
    cache: Vec<(u32, TriangleData)>,
}

impl<'a> SampleShader<'a> {
    pub fn new(setup: &'a Setup, surface: &'a Surface, params: &'a Lighting) -> SampleShader<'a> {
        let mut cache = Vec::new();
        cache.resize_with(CACHE, || (NONE, TriangleData::default()));
        SampleShader {
            setup,
            surface,
            params,
            cache,
        }
    }

    /// The lit colour of sub-triangle `id` at sample-space point (`sx`, `sy`)
    /// (fixed point, 1/256 sample): what the shade pass gives that sample.
    #[inline]
    pub fn color(&mut self, id: u32, sx: i64, sy: i64) -> [f32; 3] {
        let slot = &mut self.cache[id as usize % CACHE];
        if slot.0 != id {
            *slot = (
                id,
                TriangleData::new(
                    self.setup,
                    self.surface,
                    self.params,
                    &Any(self.params),
                    id as usize,
                ),
            );
        }
        match slot.1.constant {
            Some(c) => c,
            None => slot.1.shade(
                self.params,
                &Any(self.params),
                self.setup.barycentric(id as usize, sx, sy),
            ),
        }
    }
}

/// Lights runs of one sub-triangle along a row of a tile, for a pass that
/// has them as spans, not in an id plane (the transparency pass's
/// translucent fragments): on the lanes path when the lighting takes it,
/// four samples at a time as the shade pass lights opaque ones, else
/// sample by sample ([`SampleShader`]). The reference's crankshaft example
/// (its pistons translucent, 317k fragments at 4 × 4 samples): render of
/// a cached model 369.5 → 280.4 M wasm fuel, the x-ray skull 69.6 → 52.4 M
/// (the 8-bit images as the per-sample path's but for a pixel or so a
/// render, one code apart).
pub struct RunShader<'a> {
    setup: &'a Setup,
    surface: &'a Surface<'a>,
    /// The lanes path's inputs, when it applies.
    lanes: Option<RunLanes>,
    scalar: SampleShader<'a>,
    /// The tile's first sample, and the last sub-triangle's quantities.
    origin: (u32, u32),
    tri: (u32, LaneTri),
}

/// What [`RunShader::run`] passes every run on the lanes path, made once.
struct RunLanes {
    /// The base colour folded in without the file's colours.
    lights: LaneLights,
    case: RunFn,
    eye: [F4; 3],
    view: [F4; 3],
}

/// A lanes case of [`RunShader::run`] (see [`run_case`]).
type RunFn = fn(
    &Setup,
    &Surface,
    &LaneRun,
    (u32, u32),
    &mut (u32, LaneTri),
    u32,
    usize,
    std::ops::Range<usize>,
    [&mut [f32]; 3],
);

impl<'a> RunShader<'a> {
    /// For the tile whose first sample is `origin`.
    pub fn new(
        setup: &'a Setup,
        surface: &'a Surface,
        params: &'a Lighting,
        origin: (u32, u32),
    ) -> RunShader<'a> {
        let colors = surface.colors.vertex.is_some() || surface.colors.face.is_some();
        // Blinn-Phong only: other models' fragments take the scalar path.
        let lanes = LaneLights::of(params)
            .filter(|l| l.model == BLINN_PHONG && surface.face_material.is_none())
            .map(|lights| {
                let lights = if colors {
                    lights
                } else {
                    lights.with_base(params.base)
                };
                // Any light count and exponents: copies enough for fragments.
                let case: RunFn = match (params.view_dir.is_none(), lights.points, colors) {
                    (true, true, true) => run_case::<true, true, true>,
                    (true, true, false) => run_case::<true, true, false>,
                    (true, false, true) => run_case::<true, false, true>,
                    (true, false, false) => run_case::<true, false, false>,
                    (false, true, true) => run_case::<false, true, true>,
                    (false, true, false) => run_case::<false, true, false>,
                    (false, false, true) => run_case::<false, false, true>,
                    (false, false, false) => run_case::<false, false, false>,
                };
                RunLanes {
                    lights,
                    case,
                    eye: simd::splat3(params.eye),
                    view: simd::splat3(params.view_dir.unwrap_or([0.0; 3])),
                }
            });
        RunShader {
            setup,
            surface,
            lanes,
            scalar: SampleShader::new(setup, surface, params),
            origin,
            tri: (NONE, LaneTri::default()),
        }
    }

    /// The lit colours of sub-triangle `id` at the tile's samples `xs` of
    /// row `y` into `out[.][xs]`; the planes must reach four samples past
    /// `xs.end` (the last chunk stores whole).
    pub fn run(&mut self, id: u32, y: usize, xs: std::ops::Range<usize>, out: [&mut [f32]; 3]) {
        if xs.is_empty() {
            return;
        }
        match &self.lanes {
            Some(lanes) => {
                let ctx = LaneRun {
                    params: self.scalar.params,
                    lights: &lanes.lights,
                    eye: lanes.eye,
                    view: lanes.view,
                };
                (lanes.case)(
                    self.setup,
                    self.surface,
                    &ctx,
                    self.origin,
                    &mut self.tri,
                    id,
                    y,
                    xs,
                    out,
                );
            }
            None => {
                let sy = (self.origin.1 as i64 + y as i64) * ONE + ONE / 2;
                let [r, g, b] = out;
                for x in xs {
                    let sx = (self.origin.0 as i64 + x as i64) * ONE + ONE / 2;
                    [r[x], g[x], b[x]] = self.scalar.color(id, sx, sy);
                }
            }
        }
    }
}

/// [`RunShader::run`] on the lanes path for a perspective view or a
/// parallel one, some point light or none, colours from the file or not.
#[allow(clippy::too_many_arguments)]
fn run_case<const PERSPECTIVE: bool, const POINTS: bool, const COLORS: bool>(
    setup: &Setup,
    surface: &Surface,
    ctx: &LaneRun,
    origin: (u32, u32),
    tri: &mut (u32, LaneTri),
    id: u32,
    y: usize,
    xs: std::ops::Range<usize>,
    [r, g, b]: [&mut [f32]; 3],
) {
    if tri.0 != id {
        *tri = (
            id,
            LaneTri::new::<PERSPECTIVE, COLORS, POINTS>(
                setup,
                surface,
                ctx.params,
                id as usize,
                origin,
            ),
        );
    }
    let start = tri.1.at(xs.start, F4::splat(y as f32));
    let reach = r.len().min(g.len()).min(b.len());
    shade_lanes_run::<PERSPECTIVE, POINTS, COLORS, 0, false, BLINN_PHONG>(
        ctx,
        &start,
        &tri.1.step_each,
        [r, g, b],
        xs.start,
        xs.end,
        reach,
    );
}

/// Slots of shade's per-tile cache of triangle data (direct-mapped by id).
/// 64 slots: a 64-sample tile row meets few more triangles than that.
const CACHE: usize = 64;

/// One triangle's shading inputs, gathered once per tile.
#[derive(Default)]
struct TriangleData {
    /// Corner normals, facing the viewer (all three the face normal when flat).
    normal: [Vec3; 3],
    /// Corner positions times `Lighting::view_scale`.
    position: [Vec3; 3],
    /// Corner base colours (all three equal unless the file has vertex colours).
    base: [[f32; 3]; 3],
    interpolate_base: bool,
    material: Material,
    /// All three corner normals are the same (a flat face of a CAD model):
    /// no per-sample interpolation and normalisation.
    flat: bool,
    /// The lit colour when nothing varies across the triangle (flat
    /// normal, no vertex colours, parallel view, no light with a
    /// position), lit once per tile.
    constant: Option<[f32; 3]>,
}

/// Sub-triangle `sub`'s mesh triangle, its corner normals (turned round
/// on a back face) and its corner positions, scaled like the eye
/// (`Lighting::view_scale`: only `eye - p` uses them). Shared by both paths.
#[inline(always)]
fn corners(
    setup: &Setup,
    surface: &Surface,
    params: &Lighting,
    sub: usize,
) -> (usize, [Vec3; 3], [Vec3; 3]) {
    let src = setup.source[sub];
    let t = (src & !BACK_FACING) as usize;
    let sign = if src & BACK_FACING != 0 { -1.0 } else { 1.0 };
    let tri = surface.indices[t];
    let normal = match &surface.smooth {
        Some(cn) => cn.corners[t].map(|c| Vec3::from_array(cn.normals[c as usize]) * sign),
        None => [surface.face_normals[t] * sign; 3],
    };
    let position = tri.map(|v| Vec3::from_array(surface.positions[v as usize]) * params.view_scale);
    (t, normal, position)
}

impl TriangleData {
    #[inline]
    fn new<F: Shader>(
        setup: &Setup,
        surface: &Surface,
        params: &Lighting,
        light: &F,
        sub: usize,
    ) -> TriangleData {
        let (t, normal, position) = corners(setup, surface, params, sub);
        let (base, interpolate_base) = surface
            .corner_colors(t)
            .unwrap_or(([params.base; 3], false));
        // Equal up to rounding: corners summing a face's two triangles or one
        // differ in the last bits.
        let flat = (normal[0] - normal[1]).length_squared() < 1e-12
            && (normal[1] - normal[2]).length_squared() < 1e-12;
        let mut tri = TriangleData {
            normal,
            position,
            base,
            interpolate_base,
            material: surface.material(t, &params.material),
            flat,
            constant: None,
        };
        if flat && !interpolate_base && !params.varies_with_position() {
            if let Some(v) = params.view_dir {
                let p = (position[0] + position[1] + position[2]) / 3.0;
                let c = light.light(
                    tri.base[0],
                    p,
                    tri.normal[0],
                    Vec3::from_array(v),
                    &tri.material,
                );
                tri.constant = Some(c);
            }
        }
        tri
    }

    /// The lit colour at barycentric coordinates `bc`.
    #[inline(always)]
    fn shade<F: Shader>(&self, params: &Lighting, light: &F, bc: [f32; 3]) -> [f32; 3] {
        let n = if self.flat {
            self.normal[0]
        } else {
            unit(self.normal[0] * bc[0] + self.normal[1] * bc[1] + self.normal[2] * bc[2])
        };
        let base = if self.interpolate_base {
            let mut c = [0.0; 3];
            for j in 0..3 {
                c[j] = self.base[0][j] * bc[0] + self.base[1][j] * bc[1] + self.base[2][j] * bc[2];
            }
            c
        } else {
            self.base[0]
        };
        // Unused by directional lights under a parallel view: the
        // optimiser drops it from the key light's loop.
        let p = self.position[0] * bc[0] + self.position[1] * bc[1] + self.position[2] * bc[2];
        let v = match params.view_dir {
            Some(v) => Vec3::from_array(v),
            None => unit(Vec3::from_array(params.eye) - p),
        };
        light.light(base, p, n, v, &self.material)
    }
}

/// Slots of the lanes path's per-tile cache of [`LaneTri`] (direct-mapped
/// by id). 512: a 64 × 64 tile of the bunny at 500² meets about 150
/// sub-triangles, and with 64 slots their collisions refetched about 6,600
/// times in the render against 3,700 (`shade` 20.2 → 18.3 M fuel then).
/// 1024 since a tile is 128 × 128 at one sample per pixel (four times the
/// sub-triangles): bunny render of a cached model 500² 12.34 → 12.25 M
/// wasm fuel, 2000² 96.01 → 95.92 M, aa 4 77.24 → 77.03 M (2048: 12.24 M).
const LANE_CACHE: usize = 1024;

thread_local! {
    /// The data of the lane cache's slots, kept from tile to tile (and
    /// render to render) on each thread: a tile resets only the slots'
    /// ids, and reads a slot's data only after writing it. Allocated and
    /// cleared per tile, its 82 KB (at 512 slots) cost the bunny's render of a cached
    /// model 14.58 → 14.50 M wasm fuel at 500², 117.81 → 117.00 M at
    /// 2000² (memory.fill), and a memset per tile natively. Lent to the
    /// loop as an array: borrowed inside the tile loop, it came out at
    /// 14.79 and 123.5 M.
    static LANE_TRIS: RefCell<Box<[LaneTri; LANE_CACHE]>> =
        RefCell::new(Box::new([LaneTri::default(); LANE_CACHE]));
}

/// Run `f` on this thread's [`LANE_TRIS`] (a fresh array if it is in use,
/// which nothing in the tile loop makes it).
fn with_lane_tris<R>(f: impl FnOnce(&mut [LaneTri; LANE_CACHE]) -> R) -> R {
    LANE_TRIS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut data) => f(&mut data),
        Err(_) => f(&mut Box::new([LaneTri::default(); LANE_CACHE])),
    })
}

/// The lanes path's quantities, each Σ_k e_k·W_k over a sub-triangle's
/// edge functions e_k (see [`LaneTri`]): the normal, the view vector
/// (perspective) or the point (parallel view), the perspective weight, the
/// colour. Kept four to a v128 group (quantity q is lane q % 4 of group
/// q / 4), so a run's start is three multiply-adds a group.
const QN: usize = 0;
const QV: usize = 3;
const QS: usize = 6;
const QC: usize = 7;
const QUANTITIES: usize = 10;
const GROUPS: usize = QUANTITIES.div_ceil(4);

/// One sub-triangle's shading inputs as functions of the sample position.
/// With λ_k ∝ e_k / w_k the perspective-correct barycentrics, every
/// attribute a sample needs is a ratio of two such sums, and the lighting
/// needs only the numerators' directions: the normal Σ λ_k n_k is
/// normalised anyway, so its numerator Σ e_k (n_k / w_k) serves; the view
/// vector eye − p likewise; only points (for point lights) and colours are
/// divided by Σ e_k / w_k. Each sum is linear in the sample position, so
/// it is kept as its value at the centre of the tile's first sample and
/// its changes one sample right and one down: a run's start is two
/// multiply-adds a group (with the three edge functions evaluated in i64
/// and weighted, a run of the bunny cost 91 wasm fuel, so 63: its render of
/// a cached model 15.17 → 14.87 M fuel at 500², 127.1 → 125.0 M at 2000²;
/// the colours moved by rounding only, the reference configs' 8-bit images
/// not at all). (Kept at vertex 0, a run's offset from it cost seven
/// instructions more in i64: 14.15 → 14.05 M fuel, 2000² 113.64 → 112.92 M.)
#[derive(Clone, Copy)]
struct LaneTri {
    /// Each quantity at the tile's first sample, by group.
    origin: [F4; GROUPS],
    /// Each quantity's change one sample right, by group.
    step: [F4; GROUPS],
    /// Each quantity's change one sample down, by group.
    down: [F4; GROUPS],
    /// `step` as scalars, quantity by quantity: a run splats each of its
    /// quantities' steps from memory (`v128.load32_splat`) instead of
    /// broadcasting a lane of `step` (`i8x16.shuffle`). Both are one unit
    /// of wasmi fuel, but a shuffle costs wasmi a loop over 16 bytes:
    /// about 150 host instructions against 10, 22 ns against 10. Bunny
    /// 500² first call 482 → 471 M host instructions (valgrind, wasmi
    /// without metering, as Typst runs it), at 4 × 4 samples 681 → 663 M;
    /// the same wasm code in the chunk loop, yet wasmi's translation
    /// charges a run and a chunk one more fuel: render of a cached model
    /// 11.94 → 11.98 M fuel, at 4 × 4 +0.4%.
    step_each: [f32; 4 * GROUPS],
}

impl Default for LaneTri {
    fn default() -> LaneTri {
        LaneTri {
            origin: [F4::zero(); GROUPS],
            step: [F4::zero(); GROUPS],
            down: [F4::zero(); GROUPS],
            step_each: [0.0; 4 * GROUPS],
        }
    }
}

/// Quantity `q` of `groups` in all four lanes.
#[inline(always)]
fn quantity(groups: &[F4; GROUPS], q: usize) -> F4 {
    groups[q / 4].broadcast(q % 4)
}

/// `step`'s lanes, quantity by quantity ([`LaneTri::step_each`]).
fn each(step: &[F4; GROUPS]) -> [f32; 4 * GROUPS] {
    let mut out = [0.0; 4 * GROUPS];
    for (g, v) in step.iter().enumerate() {
        if let Ok(d) = <&mut [f32; 4]>::try_from(&mut out[4 * g..4 * g + 4]) {
            v.store(d);
        }
    }
    out
}

/// Scalars by quantity, packed four to a group.
fn groups(v: [f32; QUANTITIES]) -> [F4; GROUPS] {
    let at = |q: usize| v.get(q).copied().unwrap_or(0.0);
    [0, 1, 2].map(|g| F4::new(at(4 * g), at(4 * g + 1), at(4 * g + 2), at(4 * g + 3)))
}

impl LaneTri {
    /// Not inlined into the tile loop: in the plugin that one big function
    /// cost far more than the two apart (wasmi copies between its many live
    /// values): bunny 500² `shade` 20.1 → 14.4 M fuel.
    /// Without colours from the file and point lights (`COLORS`, `POINTS`)
    /// no quantity divided by the perspective weight is read: the weight
    /// and the colours are left at zero and the file's colours not looked up
    /// (bunny 500²: 2,550 of these a render; its render of a cached model
    /// 20.04 → 19.70 M fuel).
    /// A sub-triangle the near plane clipped takes a copy of its own,
    /// through an opaque pointer so that no optimiser inlines it: the
    /// mixing of its corners' attributes was charged to every
    /// sub-triangle's setup, clipped or not (bunny render of a cached model
    /// 500² 13.31 → 13.13 M wasm fuel, 2000² 107.06 → 106.75 M).
    #[inline(never)]
    fn new<const PERSPECTIVE: bool, const COLORS: bool, const POINTS: bool>(
        setup: &Setup,
        surface: &Surface,
        params: &Lighting,
        sub: usize,
        tile: (u32, u32),
    ) -> LaneTri {
        if setup.clip_ref[sub] < SWAPPED {
            let clipped = LaneTri::build::<PERSPECTIVE, COLORS, POINTS, true>;
            return std::hint::black_box(clipped as fn(_, _, _, _, _) -> _)(
                setup, surface, params, sub, tile,
            );
        }
        LaneTri::build::<PERSPECTIVE, COLORS, POINTS, false>(setup, surface, params, sub, tile)
    }

    /// [`new`](Self::new) for a sub-triangle that is its original triangle
    /// (`CLIPPED` false: its vertices in order or with 1 and 2 swapped) or
    /// one the near plane cut from it.
    #[inline(always)]
    fn build<
        const PERSPECTIVE: bool,
        const COLORS: bool,
        const POINTS: bool,
        const CLIPPED: bool,
    >(
        setup: &Setup,
        surface: &Surface,
        params: &Lighting,
        sub: usize,
        tile: (u32, u32),
    ) -> LaneTri {
        let (t, normal, position) = corners(setup, surface, params, sub);
        let weighted = COLORS || POINTS;
        let base = match weighted.then(|| surface.corner_colors(t)).flatten() {
            Some((c, _)) => c.map(Vec3::from_array),
            None => [Vec3::from_array(params.base); 3],
        };
        let (x, y) = (setup.xs[sub], setup.ys[sub]);
        // Edge function k, of the edge from vertex i to vertex j, is
        // e_k = dx·(sy − y_i) − dy·(sx − x_i) with (dx, dy) = v_j − v_i.
        let dir = [(1usize, 2usize), (2, 0), (0, 1)]
            .map(|(i, j)| [x[j] as i64 - x[i] as i64, y[j] as i64 - y[i] as i64]);
        // Twice the signed area: e_0 at vertex 0 (where e_1 = e_2 = 0), the
        // sum of the three anywhere. Dividing by it and by the largest 1/w
        // keeps every sum near 1 at any scale of model and frame.
        let [dx, dy] = dir[0];
        let area2 = dx * (y[0] as i64 - y[1] as i64) - dy * (x[0] as i64 - x[1] as i64);
        let iw = setup.inv_w[sub];
        let iw_max = if iw[0] > iw[1] { iw[0] } else { iw[1] };
        let iw_max = if iw_max > iw[2] { iw_max } else { iw[2] };
        let scale = if area2 != 0 && iw_max > 0.0 {
            1.0 / (area2 as f32 * iw_max)
        } else {
            0.0
        };
        // Sub-corner k's attributes: an original corner's, or a mix of
        // them where the near plane clipped the triangle.
        let (normal, position, base) = match setup.clip_ref[sub] {
            IDENTITY => (normal, position, base),
            SWAPPED => (
                [normal[0], normal[2], normal[1]],
                [position[0], position[2], position[1]],
                [base[0], base[2], base[1]],
            ),
            r if CLIPPED => {
                let b = setup.clip_bary[r as usize];
                let mix = |a: [Vec3; 3]| {
                    [0, 1, 2].map(|k| a[0] * b[k][0] + a[1] * b[k][1] + a[2] * b[k][2])
                };
                (mix(normal), mix(position), mix(base))
            }
            _ => (normal, position, base),
        };
        let eye = Vec3::from_array(params.eye);
        // `weight[k][q]`: W_k of quantity q.
        let mut weight = [[0.0f32; QUANTITIES]; 3];
        for k in 0..3 {
            let f = iw[k] * scale;
            let n = normal[k] * f;
            let p = position[k];
            let q = if PERSPECTIVE { (eye - p) * f } else { p * f };
            weight[k][QN..QN + 3].copy_from_slice(&n.to_array());
            weight[k][QV..QV + 3].copy_from_slice(&q.to_array());
            if weighted {
                weight[k][QS] = f;
                weight[k][QC..QC + 3].copy_from_slice(&(base[k] * f).to_array());
            }
        }
        // Σ_k W_k·c_k for the edge functions' coefficients c_k, in lanes
        // (as scalars, quantity by quantity and then packed: the bunny's
        // render of a cached model 14.87 → 14.71 M wasm fuel).
        // Without the weight, the last group holds nothing but zeros; the
        // origin's sum is only its first term, its coefficients being twice
        // the area, 0 and 0 (bunny render of a cached model 500² 12.57 →
        // 12.51 M wasm fuel, 2000² 104.98 → 104.87 M).
        let weight = weight.map(groups);
        let live = |g: usize| weighted || g < (QV + 3).div_ceil(4);
        let sum = |c: [f32; 3]| -> [F4; GROUPS] {
            std::array::from_fn(|g| {
                if !live(g) {
                    return F4::zero();
                }
                F4::splat(c[0])
                    .mul(weight[0][g])
                    .add(F4::splat(c[1]).mul(weight[1][g]))
                    .add(F4::splat(c[2]).mul(weight[2][g]))
            })
        };
        let one = 256i64;
        let step = sum(dir.map(|[_, dy]| (-dy * one) as f32));
        let down = sum(dir.map(|[dx, _]| (dx * one) as f32));
        // The tile's first sample centre from vertex 0, in samples (a
        // multiple of 1/256, exact in f32 below 2^16 samples; the guard
        // band keeps a vertex within about 2.5 frame widths of any sample
        // it covers).
        let centre = |o: u32, v: i32| ((o as i64 * one + one / 2 - v as i64) as f32) / one as f32;
        let (right, below) = (
            F4::splat(centre(tile.0, x[0])),
            F4::splat(centre(tile.1, y[0])),
        );
        LaneTri {
            origin: std::array::from_fn(|g| {
                if !live(g) {
                    return F4::zero();
                }
                let origin = weight[0][g].mul(F4::splat(area2 as f32));
                origin.add(step[g].mul(right)).add(down[g].mul(below))
            }),
            step_each: each(&step),
            step,
            down,
        }
    }

    /// Every quantity at the centre of the tile's sample (`x`, `y`), by
    /// group, three groups at a time.
    #[inline(always)]
    fn at(&self, x: usize, y: F4) -> [F4; GROUPS] {
        let right = F4::splat(x as f32);
        std::array::from_fn(|g| {
            self.origin[g]
                .add(self.step[g].mul(right))
                .add(self.down[g].mul(y))
        })
    }
}

/// What every run of a tile's lanes path shares.
#[derive(Clone, Copy)]
struct LaneRun<'a> {
    params: &'a Lighting,
    lights: &'a LaneLights,
    eye: [F4; 3],
    view: [F4; 3],
}

/// [`shade_tile`] on the lanes path: Blinn-Phong under 1–4 directional or
/// point lights, one material. Each run of a sub-triangle along a row is
/// lit four samples at a time ([`LaneLights::light`]), one sample a
/// lane, its quantities ([`LaneTri`]) the run's start plus the lane's
/// offset times their step.
///
/// The default bunny, 500²: `shade` 27.6 M wasm fuel on the scalar
/// per-sample path (about 545 a covered sample), 13.9 M here (about 270);
/// the reference's 3 lights 45.3 → 20.1 M. (A first version wrote each
/// run's quantities into per-row scratch columns and lit whole rows four
/// at a time, no lane idle: the scratch writes and reads cost more than
/// the idle lanes of short runs do.)
///
/// One copy of the tile loop per (perspective, point lights, colours, light
/// count, default exponents), so a chunk runs its own case's code: decided per
/// chunk, the default bunny's 19.6k chunks cost about 380 fuel each
/// (`shade` 12.6 → 10.5 M fuel at 500²). (A one-light copy for the
/// colour path too measured the default at 10.4 M against 9.4: wasm-opt
/// laid the copies out otherwise. Each case called through an opaque
/// pointer, so that wasmi translates only the one a render uses, saved
/// 0.9 M of the first call's translation and cost as much in the render:
/// apart, the chunk's code came out at 213 fuel against 187.)
/// The default exponents have copies of their own for the colour path
/// under one light and for two to four lights with a point among them, so
/// a colour map or the reference's three lights skip the two per-chunk
/// dispatches on the exponents: render of a cached model, curvature
/// 17.05 → 15.67 M fuel, three lights 19.06 → 17.80 M; the default
/// 11.972913 → 11.972953 M, its first call +92k (translating the copies).
/// Those of two, three and four lights have the count as a constant
/// (`COUNT`, see [`LaneLights::light`]): three lights 17.71 → 15.66 M, the
/// first call 20.91 → 21.08 M. With 20 copies, each is now called
/// through an opaque pointer after all: the first call translates one
/// copy, not the 85 KB function they made inlined together (first call
/// 21.08 → 20.53 M; render of a cached model 11.9536 → 11.9533 M, three
/// lights 15.66 → 15.68 M, curvature 14.910 → 14.922 M).
fn shade_lanes(
    setup: &Setup,
    surface: &Surface,
    params: &Lighting,
    lights: &LaneLights,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
) {
    let perspective = params.view_dir.is_none();
    let colors = surface.colors.vertex.is_some() || surface.colors.face.is_some();
    // Without colours from the file, the one base colour folded into the
    // lights' factors (see `LaneLights::with_base`).
    let folded;
    let lights = if colors {
        lights
    } else {
        folded = lights.with_base(params.base);
        &folded
    };
    let ctx = LaneRun {
        params,
        lights,
        eye: simd::splat3(params.eye),
        view: simd::splat3(params.view_dir.unwrap_or([0.0; 3])),
    };
    // The default look's exponents (shininess 32, fresnel power 5) as
    // straight-line code, without the two per-chunk dispatches on them
    // (bunny 500² render of a cached model 15.47 → 15.39 M fuel).
    let default_powers =
        params.material.shininess == Exponent::Squarings(5) && params.fresnel.1 == Exponent::Int(5);
    macro_rules! tile {
        ($cache:ident: $($p:literal, $l:literal, $c:literal, $n:pat, $d:pat => $o:literal, $od:literal);*) => {
            match (perspective, lights.points, colors, lights.count, default_powers) {
                $(($p, $l, $c, $n, $d) => std::hint::black_box(shade_lanes_tile::<$p, $l, $c, $o, $od, BLINN_PHONG> as TileFn)(setup, surface, &ctx, rect, ids, out, $cache),)*
            }
        };
    }
    if lights.model != BLINN_PHONG {
        // Out of line: the default's first call does not translate it.
        std::hint::black_box(shade_lanes_other as fn(_, _, _, _, _, _, _))(
            setup,
            surface,
            &ctx,
            rect,
            ids,
            out,
            (perspective, colors),
        );
        return;
    }
    with_lane_tris(|cache| {
        tile!(cache:
          true, false, false, 1, true => 1, true; false, false, false, 1, true => 1, true;
          true, false, false, 1, false => 1, false; false, false, false, 1, false => 1, false;
          true, false, false, _, _ => 0, false; false, false, false, _, _ => 0, false;
          true, false, true, 1, true => 1, true; false, false, true, 1, true => 1, true;
          true, true, false, 2, true => 2, true; false, true, false, 2, true => 2, true;
          true, true, false, 3, true => 3, true; false, true, false, 3, true => 3, true;
          true, true, false, 4, true => 4, true; false, true, false, 4, true => 4, true;
          true, false, true, _, _ => 0, false; true, true, false, _, _ => 0, false;
          true, true, true, _, _ => 0, false; false, false, true, _, _ => 0, false;
          false, true, false, _, _ => 0, false; false, true, true, _, _ => 0, false)
    });
}

/// [`shade_lanes`] in the cel, the Gooch and the normal models and
/// Blinn-Phong with `sss`: any light count and exponents, the generic
/// copies only (bunny 500² close up as in the reference, render of a
/// cached model against the per-sample path: the reference's `sss`
/// example 46.20 → 36.20 M wasm fuel (19.24 M with its power 3.5 as
/// `Exponent::HalfInt`), `shading: "gooch"` 29.90 → 13.02 M, `"cel"`
/// 40.71 → 14.92 M, `"normal"` 52.10 → 14.74 M; the plugin 120 KB larger,
/// the default's render 13k fuel cheaper by the code's new layout).
type TileFn = fn(
    &Setup,
    &Surface,
    &LaneRun,
    (u32, u32, u32, u32),
    &[u32],
    [&mut &mut [f32]; 3],
    &mut [LaneTri; LANE_CACHE],
);

fn shade_lanes_other(
    setup: &Setup,
    surface: &Surface,
    ctx: &LaneRun,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
    (perspective, colors): (bool, bool),
) {
    macro_rules! cases {
        ($model:ident) => {
            match (perspective, ctx.lights.points, colors) {
                (true, true, true) => shade_lanes_tile::<true, true, true, 0, false, $model>,
                (true, true, false) => shade_lanes_tile::<true, true, false, 0, false, $model>,
                (true, false, true) => shade_lanes_tile::<true, false, true, 0, false, $model>,
                (true, false, false) => shade_lanes_tile::<true, false, false, 0, false, $model>,
                (false, true, true) => shade_lanes_tile::<false, true, true, 0, false, $model>,
                (false, true, false) => shade_lanes_tile::<false, true, false, 0, false, $model>,
                (false, false, true) => shade_lanes_tile::<false, false, true, 0, false, $model>,
                (false, false, false) => shade_lanes_tile::<false, false, false, 0, false, $model>,
            }
        };
    }
    let case: TileFn = match ctx.lights.model {
        CEL => cases!(CEL),
        GOOCH => cases!(GOOCH),
        SSS_BLINN_PHONG => cases!(SSS_BLINN_PHONG),
        // Unlit, uncoloured: no point or colour quantities to step.
        _ if perspective => shade_lanes_tile::<true, false, false, 0, false, NORMAL>,
        _ => shade_lanes_tile::<false, false, false, 0, false, NORMAL>,
    };
    with_lane_tris(|cache| std::hint::black_box(case)(setup, surface, ctx, rect, ids, out, cache));
}

/// [`shade_lanes`] for one case: a perspective view or a parallel one,
/// some point light or none, colours from the file or not, a known count
/// of lights or any (`COUNT`), the default exponents or any
/// (`DEFAULT_POWERS`), the lighting model (`MODEL`, `LaneLights::model`;
/// all three see [`LaneLights::light`]).
#[inline(never)]
fn shade_lanes_tile<
    const PERSPECTIVE: bool,
    const POINTS: bool,
    const COLORS: bool,
    const COUNT: usize,
    const DEFAULT_POWERS: bool,
    const MODEL: u8,
>(
    setup: &Setup,
    surface: &Surface,
    ctx: &LaneRun,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
    cache: &mut [LaneTri; LANE_CACHE],
) {
    let (ox, oy, tw, th) = rect;
    // The output slices and the run context in locals: read
    // through memory, each run reloaded them after the call to
    // `LaneTri::new`, which might have written there (bunny 500² render of
    // a cached model 15.75 → 15.47 M fuel, a run 102 → 83).
    let [r, g, b] = out;
    let (r, g, b): (&mut [f32], &mut [f32], &mut [f32]) = (r, g, b);
    // The lights (with the hemisphere, the rim and the material) in a
    // local likewise: read through the pointer, every chunk reloaded the
    // light's direction and colour and tested the hemisphere and the rim
    // anew (bunny render of a cached model 500² 14.77 → 14.60 M fuel,
    // 2000² 120.09 → 118.04 M, three lights 22.41 → 22.36 M).
    let lights = *ctx.lights;
    let ctx = LaneRun {
        lights: &lights,
        ..*ctx
    };
    let tw = tw as usize;
    // The ids apart from the data, so a slot's check reads one u32 array
    // (with (id, data) pairs: bunny 500² `shade` 8.7 M fuel; apart: 8.6).
    let mut cached = vec![NONE; LANE_CACHE];
    for y in 0..th as usize {
        #[cfg(not(target_arch = "wasm32"))]
        load_band_ahead(setup, surface, ids, tw, th as usize, y);
        let row = y * tw;
        let down = F4::splat(y as f32);
        let mut x = 0;
        while x < tw {
            let id = ids[row + x];
            if id == NONE {
                x = background_end(&ids[row..row + tw], x);
                continue;
            }
            let end = run_end(&ids[row..row + tw], x);
            let slot = id as usize % LANE_CACHE;
            if cached[slot] != id {
                cached[slot] = id;
                cache[slot] = LaneTri::new::<PERSPECTIVE, COLORS, POINTS>(
                    setup,
                    surface,
                    ctx.params,
                    id as usize,
                    (ox, oy),
                );
            }
            let tri = &cache[slot];
            let start = tri.at(x, down);
            // The run's samples; its last chunk may load and store as far
            // as the row's end. (Bounded by the run's own chunks too, a
            // bound they never pass, the reach cost 10 instructions a run:
            // bunny render of a cached model 500² 14.27 → 14.15 M wasm
            // fuel, 2000² 114.20 → 113.64 M.)
            let (lo, hi) = (row + x, row + end);
            shade_lanes_run::<PERSPECTIVE, POINTS, COLORS, COUNT, DEFAULT_POWERS, MODEL>(
                &ctx,
                &start,
                &tri.step_each,
                [&mut *r, &mut *g, &mut *b],
                lo,
                hi,
                row + tw,
            );
            x = end;
        }
    }
}

/// Lights samples `lo..hi` of the output planes, one run of one
/// sub-triangle whose quantities at `lo` are `start` and whose steps are `step` ([`LaneTri::step_each`]), four at a time;
/// chunks may load and store as far as `reach` (the lanes past `hi` keep
/// their values). Inlined: apart, 14.7 M fuel against 14.4.
#[inline(always)]
fn shade_lanes_run<
    const PERSPECTIVE: bool,
    const POINTS: bool,
    const COLORS: bool,
    const COUNT: usize,
    const DEFAULT_POWERS: bool,
    const MODEL: u8,
>(
    ctx: &LaneRun,
    start: &[F4; GROUPS],
    step: &[f32; 4 * GROUPS],
    out: [&mut [f32]; 3],
    lo: usize,
    hi: usize,
    reach: usize,
) {
    let [r, g, b] = out;
    let lights = ctx.lights;
    let line = |q: usize, i: F4| quantity(start, q).add(F4::splat(step[q]).mul(i));
    // The lanes' offsets from `lo`, stepped by four a chunk (small
    // integers, exact in f32; made from `at` each chunk: bunny 500² render
    // of a cached model 14.78 → 14.77 M fuel, 2000² 120.7 → 120.1 M).
    let mut k = F4::new(0.0, 1.0, 2.0, 3.0);
    // A run has a sample at least (lo < hi): tested at the end.
    let mut at = lo;
    loop {
        let n = simd::unit([line(QN, k), line(QN + 1, k), line(QN + 2, k)]);
        let q = [line(QV, k), line(QV + 1, k), line(QV + 2, k)];
        let v = if PERSPECTIVE { simd::unit(q) } else { ctx.view };
        let inv_w = if COLORS || POINTS {
            F4::splat(1.0).div(line(QS, k))
        } else {
            F4::splat(1.0)
        };
        let p = match (POINTS, PERSPECTIVE) {
            (false, _) => q,
            (true, true) => simd::each3(|a| ctx.eye[a].sub(q[a].mul(inv_w))),
            (true, false) => simd::each3(|a| q[a].mul(inv_w)),
        };
        let base = COLORS.then(|| simd::each3(|a| line(QC + a, k).mul(inv_w)));
        let c = lights.light::<POINTS, COUNT, DEFAULT_POWERS, MODEL>(base, p, n, v);
        if at + 4 < hi {
            // A whole chunk with more of the run after it: no mask. (The
            // last chunk's stores were charged to every chunk: in the same
            // branch as an exactly full last chunk's, bunny render of a
            // cached model 500² 13.34 → 13.31 M wasm fuel, 2000² 107.89 →
            // 107.06 M; the chunks but the last in a loop of their own,
            // the last one's code after it, 14.03 and 116.2 M.)
            // One bound for the three planes, no panic path (a bound and a
            // panic path a plane, charged to every chunk, the last too:
            // bunny render of a cached model 500² 13.13 → 13.06 M wasm fuel,
            // 2000² 106.75 → 105.46 M; the last chunk's likewise, 12.92 and
            // 105.27 M).
            F4::store3(c, [&mut *r, &mut *g, &mut *b], at);
            at += 4;
            k = k.add(F4::splat(4.0));
            continue;
        }
        // The run's last chunk, 1 to 4 samples, stored whole within the
        // row: the lanes past the run are samples of the row's later runs,
        // which store over them, or uncovered ones, which hold anything
        // (see the module's doc). Under a mask, as before: bunny render of a
        // cached model 500² 12.187 → 12.012 M wasm fuel, 2000² 95.36 →
        // 94.53 M. (One store3 for both kinds of chunk, the row's-end test
        // first: 12.106 M, wasmi charging the merged block to every chunk.)
        if at + 4 <= reach {
            F4::store3(c, [&mut *r, &mut *g, &mut *b], at);
        } else {
            store_first(c, &mut *r, &mut *g, &mut *b, at, hi - at);
        }
        break;
    }
}

/// The first `left` (≤ 4) lanes of `c` into the planes at `at`, one
/// sample at a time: a run's last chunk at the very end of a row. Out of
/// line: inlined, its code sat in the wasm block charged for every run's
/// last partial chunk (wasmi charges a block's code on entry, branches
/// past it or not: bunny render of a cached model 500² 14.05 → 13.48 M
/// fuel, 2000² 112.92 → 109.58 M, three lights 21.98 → 21.13 M). Its
/// planes apart, not an array in memory: 13.34 M, 2000² 107.89 M.
#[inline(never)]
#[cold]
fn store_first(c: [F4; 3], r: &mut [f32], g: &mut [f32], b: &mut [f32], at: usize, left: usize) {
    for (c, plane) in c.into_iter().zip([r, g, b]) {
        for (o, v) in plane[at..].iter_mut().zip(&c.lanes()[..left.min(4)]) {
            *o = *v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Mesh, MeshBuilder};
    use crate::graph::FrameSize;
    use crate::passes::raster::{rasterize_tile, RasterParams};
    use crate::shading::lighting::{lane_models, Emitter, Source, Translucency};
    use crate::shading::Exponent;

    /// A bumpy 12 × 12-quad sheet facing +z, about 2 across, with vertex colours.
    fn sheet() -> Mesh {
        let mut b = MeshBuilder::default();
        let n = 12;
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (
                    i as f64 / n as f64 * 2.0 - 1.0,
                    j as f64 / n as f64 * 2.0 - 1.0,
                );
                b.positions
                    .push([x, y, 0.3 * (3.0 * x).sin() * (2.0 * y).cos()]);
                b.vertex_colors.push([
                    0.2 + 0.6 * (i as f32 / n as f32),
                    0.5,
                    0.9 - 0.5 * (j as f32 / n as f32),
                ]);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let v = (j * (n + 1) + i) as u32;
                let w = v + n as u32 + 1;
                b.indices.extend([[v, v + 1, w + 1], [v, w + 1, w]]);
            }
        }
        b.finish()
    }

    /// Shades the sheet under the default camera (`near`: from just above
    /// it, so that the near plane cuts the triangles under the eye) through
    /// the lanes path and through the scalar every-light path, in `model`
    /// (Blinn-Phong, with `sss` or not, cel, Gooch or normal); returns the
    /// largest difference.
    fn lanes_against_scalar(
        (model, sss): (Model, Option<Translucency>),
        lights: Vec<Source>,
        colors: bool,
        perspective: bool,
        (shininess, fresnel): (f32, f32),
        near: bool,
    ) -> f32 {
        let mesh = sheet();
        // Near, the clipped sub-triangles are at the frame's bottom: the
        // one tile shaded below covers the whole frame.
        let side = if near { 64 } else { 80 };
        let frame = FrameSize {
            width: side,
            height: side,
            factor: 1,
        };
        let config = if near {
            crate::config::Config::from_json(
                r#"{"camera": [0.05, -0.2, 0.2], "center": [0, 1, -0.3],
                    "auto_center": false, "auto_fit": false}"#,
            )
            .expect("a config")
        } else {
            crate::config::Config::default()
        };
        let camera = crate::camera::resolve(&config, &mesh, 1.0).expect("a camera");
        let setup = Setup::new(
            &mesh,
            camera.view_proj_f32(),
            frame,
            RasterParams {
                cull_backface: true,
                flip_winding: false,
            },
        );
        let mut surface = Surface::new(&mesh, &config).expect("a surface");
        assert!(surface.colors.vertex.is_some(), "the file's vertex colours");
        if !colors {
            surface.colors = Arc::default();
        }
        let mut params = Lighting::new(&config, &camera, &mesh);
        params.model = model;
        params.sss = sss;
        params.lights = lights;
        params.material = Material::new(0.5, shininess, 0.15);
        params.hemisphere = Some(([0.8, 0.8, 1.0], [0.4, 0.3, 0.2]));
        params.fresnel = (0.3, Exponent::new(fresnel));
        if !perspective {
            params.view_dir = Some([0.1, -0.2, 1.0]);
        }
        let lanes = LaneLights::of(&params).expect("the lanes path applies");
        let rect = (0, 0, 64, 64);
        let n = 64 * 64;
        let (mut ids, mut depth) = (vec![0u32; n], vec![0f32; n]);
        rasterize_tile(&setup, 0, rect, &mut ids, &mut depth);
        let covered = ids.iter().filter(|&&id| id != NONE).count();
        assert!(covered > 1000, "the sheet covers {covered} samples");
        let clipped = ids
            .iter()
            .filter(|&&id| id != NONE && setup.clip_ref[id as usize] < SWAPPED)
            .count();
        assert_eq!(
            clipped > 100,
            near,
            "{clipped} samples of clipped sub-triangles"
        );
        let mut a = [vec![-1f32; n], vec![-1f32; n], vec![-1f32; n]];
        let mut b = a.clone();
        {
            let [r, g, bl] = &mut a;
            let out = [&mut &mut r[..], &mut &mut g[..], &mut &mut bl[..]];
            shade_lanes(&setup, &surface, &params, &lanes, rect, &ids, out);
        }
        {
            let [r, g, bl] = &mut b;
            let out = [&mut &mut r[..], &mut &mut g[..], &mut &mut bl[..]];
            if model == Model::BlinnPhong && sss.is_none() {
                // The every-light loop, not the key light's or the packed
                // lights' copies the per-sample path would take.
                let many = Many::<BLINN_PHONG, false>(&params);
                shade_run(&setup, &surface, &params, rect, &ids, out, &many);
            } else {
                // The other models: the per-sample path's own choice.
                shade_scalar(&setup, &surface, &params, rect, &ids, out);
            }
        }
        // Uncovered samples may hold anything (a run's last chunk stores
        // whole): only the covered ones are compared.
        let mut worst = 0f32;
        for s in (0..n).filter(|&s| ids[s] != NONE) {
            for k in 0..3 {
                worst = worst.max((a[k][s] - b[k][s]).abs());
            }
        }
        worst
    }

    #[test]
    fn the_lane_cache_is_lent_once_at_a_time() {
        let mark = |t: &LaneTri| t.origin[0].lanes()[0];
        with_lane_tris(|outer| {
            outer[7].origin[0] = F4::splat(12345.0);
            // Borrowed already: the inner call gets an array of its own.
            with_lane_tris(|inner| {
                assert_eq!(mark(&inner[7]), 0.0);
                inner[7].origin[0] = F4::splat(1.0);
            });
            assert_eq!(mark(&outer[7]), 12345.0);
        });
        // The thread's array is kept, slots and all, for the next tile.
        with_lane_tris(|again| assert_eq!(mark(&again[7]), 12345.0));
    }

    #[test]
    fn the_lanes_path_shades_what_the_scalar_path_does() {
        let directional = |v: [f32; 3], radiance: [f32; 3]| Source {
            emitter: Emitter::Directional {
                towards: unit(Vec3::from_array(v)).to_array(),
            },
            radiance,
        };
        let point = |position: [f32; 3], radiance: [f32; 3]| Source {
            emitter: Emitter::Point {
                position,
                reach2: 9.0,
            },
            radiance,
        };
        let key = vec![directional([1.0, 2.0, 3.0], [1.0; 3])];
        let three = vec![
            point([2.0, 2.0, 1.0], [1.2, 0.3, 0.3]),
            point([-2.0, 1.0, 2.0], [0.3, 1.0, 0.3]),
            directional([0.0, 1.0, 0.2], [0.1, 0.1, 0.5]),
        ];
        // Each count of lights its copies are written out for (one to
        // four, with a point), and lights in a loop (two directional).
        let two = three[..2].to_vec();
        let four = [
            three.clone(),
            vec![directional([-1.0, 0.5, 0.0], [0.4, 0.2, 0.1])],
        ]
        .concat();
        let two_directional = vec![key[0], three[2]];
        // The default exponents (their own code) and others; the models
        // but Blinn-Phong have the generic copies only.
        for model in lane_models() {
            for powers in [(32.0, 5.0), (20.0, 3.0), (7.5, 2.5)] {
                for lights in [&key, &two, &three, &four, &two_directional] {
                    for colors in [false, true] {
                        for (perspective, near) in [(true, false), (false, false), (true, true)] {
                            let worst = lanes_against_scalar(
                                model,
                                lights.clone(),
                                colors,
                                perspective,
                                powers,
                                near,
                            );
                            // Rounding only: far below one 8-bit step.
                            assert!(
                                worst < 2e-5,
                                "{model:?}, {} lights, colours {colors}, perspective \
                                 {perspective}, near {near}, powers {powers:?}: {worst}",
                                lights.len()
                            );
                        }
                    }
                }
            }
        }
    }
}
