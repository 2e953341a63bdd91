//! Lighting: the shading model evaluated at one surface point, shared by
//! every output (the PNG shade pass, the SVG writer, the reference renderer).

use glam::{DVec3, Vec3};

use crate::simd::{self, F4, U4};

use crate::camera::{local_bounds, Camera};
use crate::color::{decode_rgb, srgb_decoder, SrgbDecoder};
use crate::config::{Config, LightKind, Rgb, Shading};
use crate::geometry::Mesh;

/// The space lighting is computed in: linear when `gamma_correction` is on
/// (colours decoded from sRGB), sRGB values as they are otherwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColorSpace {
    pub linear: bool,
}

impl ColorSpace {
    pub fn of(config: &Config) -> ColorSpace {
        ColorSpace {
            linear: config.gamma_correction,
        }
    }

    /// An sRGB colour (0–1 channels) in this space.
    pub fn rgb(self, c: [f32; 3]) -> [f32; 3] {
        if self.linear {
            decode_rgb(c)
        } else {
            c
        }
    }

    pub fn color(self, c: Rgb) -> [f32; 3] {
        self.rgb(c.0)
    }
}

/// An exponent decided once per render: `x^n` by repeated squaring when
/// `n` is a small integer (the default shininess 32 is 5 multiplies, not a
/// `powf`), `powf` otherwise. Deciding per pixel cost 2 floor calls a pixel.
/// Powers of two skip the bit tests: `shade` on the default bunny, 27.1 M
/// wasm fuel with the general loop, 26.6 M with `Squarings`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exponent {
    /// `x^(2^k)`: k squarings (the default shininess 32, fresnel 5 is `Int`).
    Squarings(u32),
    Int(u32),
    /// `x^(k + ½)` as `x^k · √x` (√ is exact in IEEE arithmetic): the
    /// reference's `sss` power 3.5 took four `powf` a chunk (its example,
    /// render of a cached model 36.20 → 19.24 M wasm fuel).
    HalfInt(u32),
    Real(f32),
}

impl Exponent {
    pub fn new(n: f32) -> Exponent {
        if n == n.floor() && (1.0..=1024.0).contains(&n) && (n as u32).is_power_of_two() {
            Exponent::Squarings((n as u32).trailing_zeros())
        } else if n == n.floor() && (0.0..=1024.0).contains(&n) {
            Exponent::Int(n as u32)
        } else if n - 0.5 == (n - 0.5).floor() && (0.0..=1024.0).contains(&(n - 0.5)) {
            Exponent::HalfInt((n - 0.5) as u32)
        } else {
            Exponent::Real(n)
        }
    }

    #[inline(always)]
    pub fn pow(self, x: f32) -> f32 {
        match self {
            Exponent::Squarings(k) => {
                let mut y = x;
                for _ in 0..k {
                    y *= y;
                }
                y
            }
            Exponent::Int(e) => int_pow(x, e),
            Exponent::HalfInt(e) => int_pow(x, e) * x.sqrt(),
            Exponent::Real(n) => libm::powf(x, n),
        }
    }

    /// [`Exponent::pow`] of four lanes in v128 lanes (the shade pass's
    /// lanes path): the same multiplies in the same order, lane by lane.
    /// The defaults, shininess 32 and fresnel power 5, take straight-line
    /// multiplies instead of the loops, whose bit tests and branches wasmi
    /// runs per chunk: bunny 500² `shade` 9.2 → 8.7 M wasm fuel. (More arms
    /// cost more than they save: with 16, 32, 64, 3 and 5, 9.3 M; with every
    /// power of two to 512 and every exponent to 16, 13.3 M.)
    #[inline(always)]
    pub fn pow_lanes(self, x: F4) -> F4 {
        match self {
            Exponent::Squarings(5) => pow_const::<32>(x),
            Exponent::Squarings(k) => {
                let mut y = x;
                for _ in 0..k {
                    y = y.mul(y);
                }
                y
            }
            Exponent::Int(5) => pow_const::<5>(x),
            Exponent::Int(e) => pow_loop(x, e),
            Exponent::HalfInt(e) => pow_loop(x, e).mul(x.sqrt()),
            // Through an opaque function pointer, which no optimiser
            // inlines: inlined, this arm's four `powf` calls sat in a block
            // of the loop body that wasmi charged every chunk whatever the
            // exponent (bunny 500² render of a cached model 17.84 → 17.65 M fuel).
            Exponent::Real(n) => std::hint::black_box(powf_lanes as fn(F4, f32) -> F4)(x, n),
        }
    }

    /// [`Exponent::pow`] of four lanes, one match for all four.
    #[inline(always)]
    pub fn pow4(self, x: [f32; 4]) -> [f32; 4] {
        match self {
            Exponent::Squarings(k) => {
                let mut y = x;
                for _ in 0..k {
                    for v in &mut y {
                        *v *= *v;
                    }
                }
                y
            }
            _ => x.map(|v| self.pow(v)),
        }
    }
}

/// `x^e` by the binary method (square and multiply).
#[inline(always)]
fn int_pow(x: f32, mut e: u32) -> f32 {
    let (mut base, mut acc) = (x, 1.0f32);
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    acc
}

/// `x^E` by [`Exponent::pow`]'s binary method, unrolled for a constant
/// `E`: the same products in the same order (`1 · x` is `x` exactly, so
/// the first factor is taken as it is; `x^(2^k)` is `k` squarings either way).
#[inline(always)]
fn pow_const<const E: u32>(x: F4) -> F4 {
    let (mut base, mut acc, mut e) = (x, None::<F4>, E);
    while e > 0 {
        if e & 1 == 1 {
            acc = Some(match acc {
                Some(a) => a.mul(base),
                None => base,
            });
        }
        e >>= 1;
        if e > 0 {
            base = base.mul(base);
        }
    }
    acc.unwrap_or(F4::splat(1.0))
}

/// `powf` lane by lane (a real exponent in [`Exponent::pow_lanes`]).
fn powf_lanes(x: F4, n: f32) -> F4 {
    F4::load(&x.lanes().map(|v| libm::powf(v, n)))
}

/// `x^e` by [`Exponent::pow`]'s binary method, lane by lane, for any `e`.
#[inline(always)]
fn pow_loop(x: F4, mut e: u32) -> F4 {
    let (mut base, mut acc) = (x, F4::splat(1.0));
    while e > 0 {
        if e & 1 == 1 {
            acc = acc.mul(base);
        }
        base = base.mul(base);
        e >>= 1;
    }
    acc
}

/// `v / |v|`, or zero for a zero vector. glam's `normalize_or_zero` tests
/// the reciprocal for finiteness: 3.1 M of the bunny's 22 M shade
/// instructions (three normalisations a sample).
#[inline(always)]
pub fn unit(v: Vec3) -> Vec3 {
    let l2 = v.dot(v);
    if l2 > 0.0 {
        v * (1.0 / l2.sqrt())
    } else {
        Vec3::ZERO
    }
}

/// `x.max(0.0)` as a compare and select (0 for NaN, like `max`): the
/// wasm build calls `fmaxf` / `fminf` (11 instructions and a call) for
/// `max` / `min`. In `light_many` (3 lights on the default bunny, 500²)
/// `shade` went from 65.7 M to 65.1 M wasm fuel with these; in
/// `light_key` and the rim they cost more (27.6 → 28.7 M with both, 27.8 M
/// with the rim's alone), so
/// those keep `max` / `clamp`.
#[inline(always)]
fn pos(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// `a.min(b)` for non-NaN `b` as a compare and select.
#[inline(always)]
fn lesser(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// A surface's response to light: what `highlight` may override per OBJ group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Specular intensity (0–1).
    pub specular: f32,
    /// The Blinn-Phong exponent.
    pub shininess: Exponent,
    /// The exponent as a roughness, α = √(2 / (n + 2)) (the usual match of
    /// Blinn-Phong to a microfacet lobe): area lights widen it.
    pub alpha: f32,
    /// Ambient intensity (0–1); direct light is scaled by 1 − ambient.
    pub ambient: f32,
}

/// The placeholder of empty cache slots: no specular, no ambient.
impl Default for Material {
    fn default() -> Self {
        Material {
            specular: 0.0,
            shininess: Exponent::Int(1),
            alpha: 1.0,
            ambient: 0.0,
        }
    }
}

impl Material {
    pub fn new(specular: f32, shininess: f32, ambient: f32) -> Material {
        Material {
            specular,
            shininess: Exponent::new(shininess),
            alpha: libm::sqrtf(2.0 / (shininess + 2.0)),
            ambient,
        }
    }

    /// The global material of `config` (`specular`, `shininess`, `ambient`).
    pub fn of(config: &Config) -> Material {
        Material::new(config.specular, config.shininess, config.ambient.intensity)
    }
}

/// The shading model (`shading`). "flat" is Blinn-Phong on face normals
/// (the surface decides the normals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Model {
    BlinnPhong,
    /// Gooch et al. 1998: the cool tone where a light does not reach, the
    /// warm tone where it faces the surface, t = (1 + n·l) / 2; each tone is
    /// mixed a quarter with the base colour (RTR4's form, kept convex so
    /// the user's colours stay in range). No ambient term.
    Gooch {
        warm: [f32; 3],
        cool: [f32; 3],
    },
    /// Toon bands: each light's n·l rounded up to a multiple of 1/bands
    /// (0 when it faces away), the highlight a hard spot where the lobe
    /// passes one half.
    Cel {
        bands: f32,
    },
    /// The unit normal (local frame, facing the viewer) as RGB: (n + 1) / 2,
    /// unlit, written so that the output pixel is exactly that value.
    Normal,
}

/// Subsurface translucency (Barré-Brisebois & Bouchard, "Approximating
/// Translucency", GDC 2011): light seen through the surface,
/// intensity · saturate(v · −(l + n·distortion))^power, per light, tinted
/// by the base colour and the light. No thickness term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Translucency {
    pub intensity: f32,
    pub power: Exponent,
    pub distortion: f32,
}

/// Where a light is, in the mesh's local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Emitter {
    /// Parallel rays; the unit vector towards the light.
    Directional { towards: [f32; 3] },
    /// A point. `reach2` is its squared distance to the model's centre:
    /// the falloff is 2·reach² / (reach² + d²) (see [`falloff`]).
    Point { position: [f32; 3], reach2: f32 },
    /// A disk of `radius` facing the shaded point, lit like a point for
    /// diffuse; its highlight is Karis' representative point with energy
    /// normalisation (see [`Lighting::light_all`]).
    Disk {
        position: [f32; 3],
        radius: f32,
        reach2: f32,
    },
}

/// One light, resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    pub emitter: Emitter,
    /// Colour × intensity, in the lighting space.
    pub radiance: [f32; 3],
}

/// A positional light's attenuation at squared distance `d2` when its
/// squared distance to the model's centre is `reach2`: 1 at the centre's
/// distance, inverse-square far from the light, bounded by 2 near it.
/// `intensity` therefore means the same at any model scale (the
/// reference's lights sit 0.1 from a 0.15 bunny, or 4 away), and a light
/// touching the surface does not blow it out to infinity.
#[inline(always)]
pub fn falloff(reach2: f32, d2: f32) -> f32 {
    2.0 * reach2 / (reach2 + d2)
}

/// Up to four directional or point lights side by side, one per lane of
/// `[f32; 4]` arrays that the optimiser partly turns into SIMD (v128 in the
/// plugin, where one instruction is one fuel whatever its width: the adds
/// and multiplies become f32x4, the guarded sqrt/div and selects stay
/// scalar): the shade pass's Blinn-Phong loop for 2–4 such lights when
/// `highlight` gives groups their own materials (else `LaneLights`). Unused
/// lanes have no radiance. The reference's 3 lights (2 points, 1
/// directional) on the default bunny, 500²: `shade` 64.4 M wasm fuel
/// through `light_many`, 50.5 M with a per-lane loop, 45.3 M stage by
/// stage with `Exponent::pow4`; the render 89.5 → 69.1 M (+37% over one
/// light, was +78%); natively 119.9 → 111.5 M instructions (callgrind).
/// The same pixels as `light_many` on that render (ulp-level differences
/// are possible: n·l is (n·to)/|to| here).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightPack {
    /// Direction towards the light (w = 0) or its position (w = 1).
    x: [f32; 4],
    y: [f32; 4],
    z: [f32; 4],
    w: [f32; 4],
    reach2: [f32; 4],
    radiance: [[f32; 4]; 3],
}

impl LightPack {
    /// The pack of `lights`, when there are 2–4 and none is a disk.
    pub fn new(lights: &[Source]) -> Option<LightPack> {
        if !(2..=4).contains(&lights.len()) {
            return None;
        }
        let mut pack = LightPack {
            x: [0.0; 4],
            y: [0.0; 4],
            z: [0.0; 4],
            w: [0.0; 4],
            reach2: [1.0; 4],
            radiance: [[0.0; 4]; 3],
        };
        for (i, s) in lights.iter().enumerate() {
            let (v, w, reach2) = match s.emitter {
                Emitter::Directional { towards } => (towards, 0.0, 1.0),
                Emitter::Point { position, reach2 } => (position, 1.0, reach2),
                Emitter::Disk { .. } => return None,
            };
            (pack.x[i], pack.y[i], pack.z[i], pack.w[i]) = (v[0], v[1], v[2], w);
            pack.reach2[i] = reach2;
            for k in 0..3 {
                pack.radiance[k][i] = s.radiance[k];
            }
        }
        Some(pack)
    }
}

/// One light of [`LaneLights`]: a direction (`point` false: `v` is the unit
/// vector towards it) or a point (`v` its position, `reach2` as in
/// [`Emitter::Point`]), its radiance scaled by the material's factors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LaneLight {
    pub point: bool,
    pub v: [f32; 3],
    pub reach2: f32,
    /// Radiance × (1 − ambient): the factor of n·l.
    pub diffuse: [f32; 3],
    /// Radiance × specular: the factor of the highlight's power.
    pub glossy: [f32; 3],
    /// Radiance: the factor of `sss`'s glow (times the base colour when
    /// folded in, as `diffuse`).
    pub glow: [f32; 3],
}

/// [`LaneLights::light`]'s sum of one light's term, diffuse or
/// specular: `acc += factor · x · atten` where `lit`, lane by lane.
#[inline(always)]
fn add_lit(acc: &mut [F4; 3], factor: [f32; 3], x: F4, atten: Option<F4>, lit: U4) {
    let x = match atten {
        Some(a) => x.mul(a),
        None => x,
    };
    let x = lit.select_f(x, F4::zero());
    for k in 0..3 {
        acc[k] = acc[k].add(F4::splat(factor[k]).mul(x));
    }
}

/// No translucency: [`LaneLights::sss`] outside `SSS_BLINN_PHONG`.
const NO_SSS: Translucency = Translucency {
    intensity: 0.0,
    power: Exponent::Int(1),
    distortion: 0.0,
};

/// Every model the lanes path has, with a Gooch palette and an `sss` of
/// their own: what the tests of both paths compare them in.
#[cfg(test)]
pub(crate) fn lane_models() -> [(Model, Option<Translucency>); 5] {
    let sss = Translucency {
        intensity: 2.0,
        power: Exponent::new(3.5),
        distortion: 0.2,
    };
    let gooch = Model::Gooch {
        warm: [0.9, 0.6, 0.1],
        cool: [0.1, 0.2, 0.7],
    };
    [
        (Model::BlinnPhong, None),
        (Model::BlinnPhong, Some(sss)),
        (Model::Cel { bands: 3.0 }, None),
        (gooch, None),
        (Model::Normal, None),
    ]
}

/// A model of the lanes path and its 1–4 directional or point lights (none
/// for normals), for [`LaneLights::light`]: four samples at once, a lane each.
/// (Kept scalar and splatted per chunk: splatted once per tile into v128
/// values, bunny 500² `shade` went from 14.7 to 16.5 M wasm fuel.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneLights {
    /// [`BLINN_PHONG`], [`SSS_BLINN_PHONG`], [`CEL`], [`GOOCH`] or
    /// [`NORMAL`]: the `MODEL` that [`light`](Self::light) must be called
    /// with.
    pub model: u8,
    /// `SSS_BLINN_PHONG`'s translucency (`sss`).
    pub sss: Translucency,
    /// Cel's bands (1 in the other models).
    pub bands: f32,
    /// `NORMAL` in the linear space: the normal's colour decoded by table.
    pub decoder: Option<&'static SrgbDecoder>,
    pub lights: [LaneLight; 4],
    pub count: usize,
    /// Some light has a position: the shaded point matters.
    pub points: bool,
    /// The ambient term a + b·(n·up), channel by channel: `ambient` is a,
    /// `ambient_up` b (`None` for flat ambient, where n·up is not
    /// computed). The hemisphere's i·(ground + (sky − ground)·(½ + ½ n·up))
    /// regrouped so, as is [`with_base`](Self::with_base)'s base colour.
    /// Gooch has no ambient: its constant term, ¾ of the cool tone (and
    /// ¼ of the base colour when folded in), is `ambient` instead.
    pub ambient: [f32; 3],
    pub ambient_up: Option<[f32; 3]>,
    /// The lighting's up direction and rim term ([`Lighting`]'s fields),
    /// so that everything a chunk reads is in one value the tile loop
    /// holds in locals.
    pub up: [f32; 3],
    pub fresnel: (f32, Exponent),
    /// The lighting's material (the lanes path has no per-face ones).
    pub material: Material,
}

impl LaneLights {
    /// The lanes' lights of `lighting`, when it is Blinn-Phong (with or
    /// without translucency), cel or Gooch (without) under 1–4
    /// directional or point lights.
    /// Cel is Blinn-Phong with n·l rounded up to a band and the highlight
    /// all or nothing. `shading: "normal"` (unlit: any lights) is
    /// [`NORMAL`].
    ///
    /// Gooch's colour, kc + Σ atten·rad·(½ + ½ n·l)·(kw − kc) + specular +
    /// rim with kc = ¾ cool + ¼ base and kw = ¾ warm + ¼ base, regrouped
    /// as ¾ cool + ¼ base + Σ atten·(1 + n·l)·(⅜ rad·(warm − cool)) + …:
    /// kw − kc does not depend on the base colour, so colours from the
    /// file add to the sum instead of multiplying it.
    pub fn of(lighting: &Lighting) -> Option<LaneLights> {
        let (model, gooch, bands) = match lighting.model {
            Model::BlinnPhong if lighting.sss.is_some() => (SSS_BLINN_PHONG, None, 1.0),
            Model::BlinnPhong => (BLINN_PHONG, None, 1.0),
            Model::Cel { bands } => (CEL, None, bands),
            Model::Gooch { warm, cool } => (GOOCH, Some((warm, cool)), 1.0),
            Model::Normal => {
                return Some(LaneLights {
                    model: NORMAL,
                    sss: NO_SSS,
                    bands: 1.0,
                    decoder: lighting.space.linear.then(srgb_decoder),
                    lights: [LaneLight::default(); 4],
                    count: 0,
                    points: false,
                    ambient: [0.0; 3],
                    ambient_up: None,
                    up: lighting.up,
                    fresnel: lighting.fresnel,
                    material: lighting.material,
                })
            }
        };
        if (lighting.sss.is_some() && model != SSS_BLINN_PHONG)
            || !(1..=4).contains(&lighting.lights.len())
        {
            return None;
        }
        let mut out = LaneLights {
            model,
            sss: lighting.sss.unwrap_or(NO_SSS),
            bands,
            decoder: None,
            lights: [LaneLight::default(); 4],
            count: lighting.lights.len(),
            points: false,
            ambient: [lighting.material.ambient; 3],
            ambient_up: None,
            up: lighting.up,
            fresnel: lighting.fresnel,
            material: lighting.material,
        };
        let m = lighting.material;
        if let Some((_, cool)) = gooch {
            out.ambient = cool.map(|c| 0.75 * c);
        } else if let Some((sky, ground)) = lighting.hemisphere {
            let i = m.ambient;
            out.ambient = [0, 1, 2].map(|k| i * (ground[k] + 0.5 * (sky[k] - ground[k])));
            out.ambient_up = Some([0, 1, 2].map(|k| i * 0.5 * (sky[k] - ground[k])));
        }
        for (o, s) in out.lights.iter_mut().zip(&lighting.lights) {
            let (point, v, reach2) = match s.emitter {
                Emitter::Directional { towards } => (false, towards, 1.0),
                Emitter::Point { position, reach2 } => (true, position, reach2),
                Emitter::Disk { .. } => return None,
            };
            *o = LaneLight {
                point,
                v,
                reach2,
                diffuse: match gooch {
                    Some((warm, cool)) => {
                        [0, 1, 2].map(|k| s.radiance[k] * 0.375 * (warm[k] - cool[k]))
                    }
                    None => s.radiance.map(|c| c * (1.0 - m.ambient)),
                },
                glossy: s.radiance.map(|c| c * m.specular),
                glow: s.radiance,
            };
            out.points |= o.point;
        }
        Some(out)
    }

    /// These lights with one base colour for every sample folded into the
    /// ambient and diffuse factors, for [`light`](Self::light) without a
    /// base: base·(a + b·(n·up) + d·n·l) is (base·a) + (base·b)·(n·up) +
    /// (base·d)·n·l, three multiplies a chunk fewer, and the hemisphere's
    /// mix one fewer a channel (bunny render of a cached model 500²
    /// 14.35 → 14.27 M wasm fuel, 2000² 115.13 → 114.20 M, three lights
    /// 22.24 → 22.18 M). Folded per tile in `shade_lanes`: in the tile's
    /// own copy, the exponents were reloaded per light (three lights 22.68 M).
    /// Gooch's base colour is a term of its own: ¼ of it joins the
    /// constant.
    pub fn with_base(&self, base: [f32; 3]) -> LaneLights {
        let mut out = *self;
        if self.model == GOOCH {
            out.ambient = [0, 1, 2].map(|k| self.ambient[k] + 0.25 * base[k]);
            return out;
        }
        let times = |c: [f32; 3]| [0, 1, 2].map(|k| c[k] * base[k]);
        out.ambient = times(self.ambient);
        out.ambient_up = self.ambient_up.map(times);
        for l in &mut out.lights {
            l.diffuse = times(l.diffuse);
            l.glow = times(l.glow);
        }
        out
    }

    /// [`Lighting::light_many`] for Blinn-Phong under these lights (the
    /// lighting's own) on four samples at once, one per lane: unit normals
    /// `n`, unit view directions `v`, points `p` (read only by point
    /// lights), base colours `base` (`None`: the one of
    /// [`with_base`](Self::with_base), folded in). The same formula as `light_key` and
    /// `light_many` up to rounding (n·l, the sums, in another order); the
    /// shade pass's loop for every light list it packs (see `shade.rs`).
    /// `POINTS`: some light has a position (`self.points`); without,
    /// the point-light code is not in the loop at all. `COUNT`: there are
    /// exactly that many lights (1–4), their terms written out one after
    /// the other; 0: `self.count` of them, in a loop. `DEFAULT_POWERS`: the shininess is
    /// 32 (`Squarings(5)`) and the fresnel power 5 (`Int(5)`), computed
    /// without a dispatch on them. `MODEL`: `self.model`; Gooch's diffuse
    /// term is atten·(1 + n·l) times its factor, lit or not, and its base
    /// colour adds to the sum (see [`of`](Self::of)); cel's n·l is
    /// ⌈n·l · bands⌉ / bands and its highlight 1 where the power reaches ½,
    /// 0 elsewhere, as in `light_many`; `SSS_BLINN_PHONG` adds each
    /// light's glow, atten · intensity · saturate(v · −(l + n·distortion))^power
    /// times its factor, lit or not, to the ambient and diffuse terms that
    /// the base colour multiplies; `NORMAL`'s is (n + 1) / 2 in the
    /// lighting space ([`Lighting::normal_rgb`], decoded by
    /// [`SrgbDecoder`]).
    ///
    /// Regrouped against `light_many`, to fewer operations a chunk (bunny
    /// render of a cached model 500² 14.50 → 14.35 M wasm fuel, 2000²
    /// 117.00 → 115.13 M): the material's factors are in each light's
    /// radiance (`LaneLight::diffuse`, `glossy`), and n·h is n·l + n·v
    /// (n·v being the rim's too) over |l + v|.
    #[inline(always)]
    pub fn light<
        const POINTS: bool,
        const COUNT: usize,
        const DEFAULT_POWERS: bool,
        const MODEL: u8,
    >(
        &self,
        base: Option<[F4; 3]>,
        p: [F4; 3],
        n: [F4; 3],
        v: [F4; 3],
    ) -> [F4; 3] {
        if MODEL == NORMAL {
            let half = F4::splat(0.5);
            let c = simd::each3(|k| half.add(half.mul(n[k])));
            return match self.decoder {
                Some(d) => c.map(|c| d.decode4(c)),
                None => c,
            };
        }
        let zero = F4::zero();
        let m = &self.material;
        let lit_spec = m.specular > 0.0;
        let ndv = simd::dot(n, v);
        // The sums start at −0, the identity of addition (−0 + x is x for
        // every x, +0 too), so the first light's term is not added to a
        // zero: six adds fewer a chunk under one light (bunny 500² render
        // of a cached model 15.39 → 15.21 M fuel). Only a zero's sign can differ
        // from starting at +0, which no later step distinguishes.
        let (mut diffuse, mut spec) = ([F4::splat(-0.0); 3], [F4::splat(-0.0); 3]);
        let mut glow = [F4::splat(-0.0); 3];
        let mut term = |s: &LaneLight| {
            let (l, atten) = if POINTS && s.point {
                let t = [
                    F4::splat(s.v[0]).sub(p[0]),
                    F4::splat(s.v[1]).sub(p[1]),
                    F4::splat(s.v[2]).sub(p[2]),
                ];
                let d2 = simd::dot(t, t);
                let inv = d2.rsqrt_or_zero();
                let l = [t[0].mul(inv), t[1].mul(inv), t[2].mul(inv)];
                // `falloff`, lane by lane.
                let atten = F4::splat(2.0 * s.reach2).div(F4::splat(s.reach2).add(d2));
                (l, Some(atten))
            } else {
                (simd::splat3(s.v), None)
            };
            let ndl = simd::dot(n, l);
            let lit = ndl.gt(zero);
            if MODEL == SSS_BLINN_PHONG {
                // v · −(l + n·d) = −(l·v + d·(n·v))
                let t = &self.sss;
                let back = simd::dot(l, v).add(F4::splat(t.distortion).mul(ndv));
                let x = zero.sub(back).max(zero).min(F4::splat(1.0));
                let x = F4::splat(t.intensity).mul(t.power.pow_lanes(x));
                let x = atten.map_or(x, |a| x.mul(a));
                for k in 0..3 {
                    glow[k] = glow[k].add(F4::splat(s.glow[k]).mul(x));
                }
            }
            if MODEL == GOOCH {
                let x = F4::splat(1.0).add(ndl);
                let x = atten.map_or(x, |a| x.mul(a));
                for k in 0..3 {
                    diffuse[k] = diffuse[k].add(F4::splat(s.diffuse[k]).mul(x));
                }
            } else if MODEL == CEL {
                let bands = F4::splat(self.bands);
                let x = ndl.mul(bands).ceil().div(bands);
                add_lit(&mut diffuse, s.diffuse, x, atten, lit);
            } else {
                add_lit(&mut diffuse, s.diffuse, ndl, atten, lit);
            }
            if lit_spec {
                let h = [l[0].add(v[0]), l[1].add(v[1]), l[2].add(v[2])];
                let hinv = simd::dot(h, h).rsqrt_or_zero();
                let ndh = ndl.add(ndv).mul(hinv).pos();
                let power = if DEFAULT_POWERS {
                    pow_const::<32>(ndh)
                } else {
                    m.shininess.pow_lanes(ndh)
                };
                let power = if MODEL == CEL {
                    power.ge(F4::splat(0.5)).select_f(F4::splat(1.0), zero)
                } else {
                    power
                };
                add_lit(&mut spec, s.glossy, power, atten, lit);
            }
        };
        // A known count written out: no loop over the lights, whose
        // constants then stay in locals across the tile's chunks instead
        // of being loaded by each light's turn (render of a cached model,
        // the reference's three lights 17.71 → 15.66 M wasm fuel; the one
        // light of the default 11.973 → 11.954 M, 2000² 94.17 → 93.94 M).
        // (`for s in &self.lights[..COUNT]`: LLVM kept the loop, 17.71 M.)
        if COUNT == 0 {
            for s in &self.lights[..self.count] {
                term(s);
            }
        } else {
            let l = &self.lights;
            term(&l[0]);
            if COUNT > 1 {
                term(&l[1]);
            }
            if COUNT > 2 {
                term(&l[2]);
            }
            if COUNT > 3 {
                term(&l[3]);
            }
        }
        let amb = match self.ambient_up {
            None => simd::splat3(self.ambient),
            Some(up) => {
                let nu = simd::dot(n, simd::splat3(self.up));
                simd::each3(|k| F4::splat(self.ambient[k]).add(F4::splat(up[k]).mul(nu)))
            }
        };
        let rim = if self.fresnel.0 > 0.0 {
            // 1 − clamp(n·v, 0, 1)
            let one = F4::splat(1.0);
            let c = one.min(ndv.pos());
            let power = if DEFAULT_POWERS {
                pow_const::<5>(one.sub(c))
            } else {
                self.fresnel.1.pow_lanes(one.sub(c))
            };
            F4::splat(self.fresnel.0).mul(power)
        } else {
            zero
        };
        let lit = simd::each3(|k| amb[k].add(diffuse[k]));
        let lit = if MODEL == SSS_BLINN_PHONG {
            simd::each3(|k| lit[k].add(glow[k]))
        } else {
            lit
        };
        let lit = match (base, MODEL) {
            (Some(base), GOOCH) => simd::each3(|k| lit[k].add(F4::splat(0.25).mul(base[k]))),
            (Some(base), _) => simd::each3(|k| base[k].mul(lit[k])),
            (None, _) => lit,
        };
        simd::each3(|k| lit[k].add(spec[k]).add(rim))
    }
}

/// The models of [`Lighting::light_many`]'s copies.
pub const BLINN_PHONG: u8 = 0;
pub const CEL: u8 = 1;
pub const GOOCH: u8 = 2;
/// `shading: "normal"` on the lanes path ([`LaneLights::light`] only).
pub const NORMAL: u8 = 3;
/// Blinn-Phong with `sss`'s glow, on the lanes path ([`LaneLights::light`]
/// only).
pub const SSS_BLINN_PHONG: u8 = 4;

/// The key light of the fast path: one directional light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyLight {
    pub towards: Vec3,
    pub radiance: [f32; 3],
}

/// Lighting parameters, in the lighting space (colours already linear when
/// `gamma_correction` is on) and the mesh's local frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// The model's base colour (`color`).
    pub base: [f32; 3],
    /// The global material; `highlight` groups have their own (see `Surface`).
    pub material: Material,
    /// At least one: `lights`, or the white directional light of `light_dir`.
    pub lights: Vec<Source>,
    /// Hemisphere ambient colours (sky, ground), or flat white ambient.
    pub hemisphere: Option<([f32; 3], [f32; 3])>,
    pub up: [f32; 3],
    /// Parallel projection: the unit vector towards the viewer; `None` for perspective.
    pub view_dir: Option<[f32; 3]>,
    /// Eye position in the mesh's local frame (perspective), times `view_scale`.
    pub eye: [f32; 3],
    /// The power of two near 1 / (|eye| + radius) that every position is
    /// multiplied by — the eye, the lights' positions (their reaches and
    /// radii alike) and, per triangle, the shaded points — so that squared
    /// lengths like |eye − p|² stay inside f32 at any model size (they
    /// underflowed below about 1e-19 units — a model 1e-30 across was lit as
    /// if seen edge-on — and overflow above 1e19). Directions and the
    /// falloff's distance ratios are scale-free, and a power of two changes
    /// no bit otherwise. Applied per triangle, not per sample: 0.1 M of the
    /// bunny's 24.5 M shade fuel (500², aa 0), where a guarded normalisation
    /// per sample cost 1.1–2.0 M.
    pub view_scale: f32,
    /// Fresnel rim: intensity·(1 − n·v)^power added to every channel.
    pub fresnel: (f32, Exponent),
    pub model: Model,
    pub sss: Option<Translucency>,
    pub space: ColorSpace,
}

impl Lighting {
    /// The lighting `config` asks for, seen by `camera`, in `mesh`'s local frame.
    pub fn new(config: &Config, camera: &Camera, mesh: &Mesh) -> Lighting {
        let space = ColorSpace::of(config);
        // The farthest a visible point can be from the local origin, and
        // the power of two at or just above its reciprocal.
        let reach = camera.eye.length() + camera.radius;
        let view_scale = if reach > 0.0 && reach.is_finite() {
            libm::ldexp(1.0, -libm::frexp(reach).1)
        } else {
            1.0
        };
        let f32s = |v: DVec3| (v * view_scale).as_vec3().to_array();
        let lights = if config.lights.is_empty() {
            let towards = unit(DVec3::from_array(config.light_dir).as_vec3());
            vec![Source {
                emitter: Emitter::Directional {
                    towards: towards.to_array(),
                },
                radiance: [1.0; 3],
            }]
        } else {
            // World positions → the local frame; the model's centre, for
            // the falloff, only when a light has a position.
            let origin = DVec3::from_array(mesh.origin);
            let placed = config
                .lights
                .iter()
                .any(|l| l.kind != LightKind::Directional);
            let (lo, hi) = if placed {
                local_bounds(mesh)
            } else {
                (DVec3::ZERO, DVec3::ZERO)
            };
            let (centre, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
            // A light at the very centre keeps a reach of a thousandth of the model.
            let min_reach2 = (radius * 1e-3).powi(2).max(1e-30);
            config
                .lights
                .iter()
                .map(|l| {
                    let c = space.color(l.color);
                    let radiance = c.map(|x| x * l.intensity);
                    let position = DVec3::from_array(l.vector) - origin;
                    let reach2 = ((position - centre).length_squared().max(min_reach2)
                        * view_scale
                        * view_scale) as f32;
                    let emitter = match l.kind {
                        LightKind::Directional => Emitter::Directional {
                            towards: unit(DVec3::from_array(l.vector).as_vec3()).to_array(),
                        },
                        LightKind::Area if l.size > 0.0 => Emitter::Disk {
                            position: f32s(position),
                            radius: (l.size * view_scale) as f32,
                            reach2,
                        },
                        // A disk of size 0 is a point: the same pixels.
                        LightKind::Positional | LightKind::Area => Emitter::Point {
                            position: f32s(position),
                            reach2,
                        },
                    };
                    Source { emitter, radiance }
                })
                .collect()
        };
        let model = match config.shading {
            Shading::BlinnPhong | Shading::Flat => Model::BlinnPhong,
            Shading::Gooch => Model::Gooch {
                warm: space.color(config.gooch_warm),
                cool: space.color(config.gooch_cool),
            },
            Shading::Cel => Model::Cel {
                bands: config.cel_bands.max(1) as f32,
            },
            Shading::Normal => Model::Normal,
        };
        Lighting {
            base: space.color(config.color),
            material: Material::of(config),
            lights,
            hemisphere: config
                .ambient
                .hemisphere
                .map(|(s, g)| (space.color(s), space.color(g))),
            up: camera.up.as_vec3().to_array(),
            // An eye too far for f32 (a tiny fov, a huge `distance`) would
            // leave no `view_scale` in f32's range; from there the view is
            // parallel anyway.
            view_dir: (!camera.perspective
                || reach > f32::MAX as f64 / 4.0
                || !(view_scale as f32).is_finite())
            .then(|| camera.to_eye(camera.target).as_vec3().to_array()),
            eye: (camera.eye * view_scale).as_vec3().to_array(),
            view_scale: view_scale as f32,
            fresnel: (
                config.fresnel.intensity,
                Exponent::new(config.fresnel.power),
            ),
            model,
            sss: config.sss.map(|s| Translucency {
                intensity: s.intensity,
                power: Exponent::new(s.power),
                distortion: s.distortion,
            }),
            space,
        }
    }

    /// The single directional Blinn-Phong light of the fast path, when
    /// that is all this lighting is (the default, or `lights` with one
    /// directional light, and no translucency).
    pub fn key_light(&self) -> Option<KeyLight> {
        match (&self.lights[..], self.model, self.sss) {
            (
                [Source {
                    emitter: Emitter::Directional { towards },
                    radiance,
                }],
                Model::BlinnPhong,
                None,
            ) => Some(KeyLight {
                towards: Vec3::from_array(*towards),
                radiance: *radiance,
            }),
            _ => None,
        }
    }

    /// Whether the lit colour depends on the surface position (a light
    /// with a position): otherwise a flat face under a parallel view is
    /// one colour.
    pub fn varies_with_position(&self) -> bool {
        self.lights
            .iter()
            .any(|s| !matches!(s.emitter, Emitter::Directional { .. }))
    }

    /// The lit colour of the surface point `p` (local frame) with base
    /// colour `base`, unit normal `n` and material `m`, seen from unit
    /// direction `v`. The one lighting function: the fast path when it
    /// applies, every light and model otherwise.
    #[inline(always)]
    pub fn light(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        match self.key_light() {
            Some(key) => self.light_key(&key, base, n, v, m),
            None => self.light_all(base, p, n, v, m),
        }
    }

    /// Ambient light reaching normal `n` at ambient intensity `intensity`.
    #[inline(always)]
    fn ambient(&self, n: Vec3, intensity: f32) -> [f32; 3] {
        match self.hemisphere {
            None => [intensity; 3],
            Some((sky, ground)) => {
                let t = 0.5 + 0.5 * n.dot(Vec3::from_array(self.up));
                let mut a = [0.0; 3];
                for k in 0..3 {
                    a[k] = intensity * (ground[k] + (sky[k] - ground[k]) * t);
                }
                a
            }
        }
    }

    /// The Fresnel rim (Schlick-like): intensity·(1 − n·v)^power.
    #[inline(always)]
    fn rim(&self, n: Vec3, v: Vec3) -> f32 {
        if self.fresnel.0 > 0.0 {
            self.fresnel.0 * self.fresnel.1.pow(1.0 - n.dot(v).clamp(0.0, 1.0))
        } else {
            0.0
        }
    }

    /// Blinn-Phong under the one directional light `key`: what the default
    /// render runs per sample.
    #[inline(always)]
    pub fn light_key(
        &self,
        key: &KeyLight,
        base: [f32; 3],
        n: Vec3,
        v: Vec3,
        m: &Material,
    ) -> [f32; 3] {
        let l = key.towards;
        let ndl = n.dot(l);
        let diffuse = ndl.max(0.0) * (1.0 - m.ambient);
        let amb = self.ambient(n, m.ambient);
        let spec = if ndl > 0.0 && m.specular > 0.0 {
            let h = unit(l + v);
            m.specular * m.shininess.pow(n.dot(h).max(0.0))
        } else {
            0.0
        };
        let rim = self.rim(n, v);
        let rad = key.radiance;
        let mut out = [0.0; 3];
        for k in 0..3 {
            out[k] = base[k] * (amb[k] + diffuse * rad[k]) + spec * rad[k] + rim;
        }
        out
    }

    /// Every light, every model. Per light: the direction `l` and the
    /// radiance reaching `p` (attenuated), then the model's diffuse factor,
    /// the Blinn-Phong highlight and the translucency; the ambient, rim and
    /// model's composition once.
    ///
    /// Area (disk) lights: the highlight is lit from Karis' representative
    /// point ("Real Shading in Unreal Engine 4", 2013) — the point of a
    /// sphere of the disk's radius nearest the mirror ray — and its lobe is
    /// widened to α' = min(1, α + ½·min(1, radius / d)) with the energy
    /// normalisation (α / α')², as UE4 does for sphere lights: the glint
    /// broadens and dims as the light grows or comes closer.
    pub fn light_all(&self, base: [f32; 3], p: Vec3, n: Vec3, v: Vec3, m: &Material) -> [f32; 3] {
        // One monomorphic copy per model and translucency: no per-light
        // test of either.
        match (self.model, self.sss.is_some()) {
            (Model::Normal, _) => self.normal_rgb(n),
            (Model::BlinnPhong, false) => self.light_many::<BLINN_PHONG, false>(base, p, n, v, m),
            (Model::BlinnPhong, true) => self.light_many::<BLINN_PHONG, true>(base, p, n, v, m),
            (Model::Cel { .. }, false) => self.light_many::<CEL, false>(base, p, n, v, m),
            (Model::Cel { .. }, true) => self.light_many::<CEL, true>(base, p, n, v, m),
            (Model::Gooch { .. }, false) => self.light_many::<GOOCH, false>(base, p, n, v, m),
            (Model::Gooch { .. }, true) => self.light_many::<GOOCH, true>(base, p, n, v, m),
        }
    }

    /// [`Lighting::light_many`] for Blinn-Phong without translucency over
    /// the lights of `pack` (this lighting's own), all four lanes at once.
    #[inline(always)]
    pub fn light_pack(
        &self,
        pack: &LightPack,
        base: [f32; 3],
        p: Vec3,
        n: Vec3,
        v: Vec3,
        m: &Material,
    ) -> [f32; 3] {
        // Stage by stage over the four lanes, each a loop the optimiser
        // makes one SIMD instruction.
        let lanes = |f: &dyn Fn(usize) -> f32| -> [f32; 4] { [f(0), f(1), f(2), f(3)] };
        let tx = lanes(&|i| pack.x[i] - p.x * pack.w[i]);
        let ty = lanes(&|i| pack.y[i] - p.y * pack.w[i]);
        let tz = lanes(&|i| pack.z[i] - p.z * pack.w[i]);
        let d2 = lanes(&|i| tx[i] * tx[i] + ty[i] * ty[i] + tz[i] * tz[i]);
        let inv = lanes(&|i| if d2[i] > 0.0 { 1.0 / d2[i].sqrt() } else { 0.0 });
        let lx = lanes(&|i| tx[i] * inv[i]);
        let ly = lanes(&|i| ty[i] * inv[i]);
        let lz = lanes(&|i| tz[i] * inv[i]);
        let ndl = lanes(&|i| n.x * lx[i] + n.y * ly[i] + n.z * lz[i]);
        let atten = lanes(&|i| {
            if pack.w[i] > 0.0 {
                falloff(pack.reach2[i], d2[i])
            } else {
                1.0
            }
        });
        let hx = lanes(&|i| lx[i] + v.x);
        let hy = lanes(&|i| ly[i] + v.y);
        let hz = lanes(&|i| lz[i] + v.z);
        let h2 = lanes(&|i| hx[i] * hx[i] + hy[i] * hy[i] + hz[i] * hz[i]);
        let hinv = lanes(&|i| if h2[i] > 0.0 { 1.0 / h2[i].sqrt() } else { 0.0 });
        let ndh = lanes(&|i| pos((n.x * hx[i] + n.y * hy[i] + n.z * hz[i]) * hinv[i]));
        let x = m.shininess.pow4(ndh);
        let lit_spec = m.specular > 0.0;
        let d = lanes(&|i| if ndl[i] > 0.0 { ndl[i] * atten[i] } else { 0.0 });
        let sp = lanes(&|i| {
            if ndl[i] > 0.0 && lit_spec {
                m.specular * x[i] * atten[i]
            } else {
                0.0
            }
        });
        let (mut diffuse, mut spec) = ([0.0f32; 3], [0.0f32; 3]);
        for k in 0..3 {
            let rad = pack.radiance[k];
            for i in 0..4 {
                diffuse[k] += rad[i] * d[i];
                spec[k] += rad[i] * sp[i];
            }
        }
        let rim = self.rim(n, v);
        let amb = self.ambient(n, m.ambient);
        let direct = 1.0 - m.ambient;
        let mut out = [0.0; 3];
        for k in 0..3 {
            out[k] = base[k] * (amb[k] + direct * diffuse[k]) + spec[k] + rim;
        }
        out
    }

    /// The colour of the `normal` model: (n + 1) / 2, in the lighting space.
    #[inline(always)]
    pub fn normal_rgb(&self, n: Vec3) -> [f32; 3] {
        self.space
            .rgb([0.5 + 0.5 * n.x, 0.5 + 0.5 * n.y, 0.5 + 0.5 * n.z])
    }

    /// [`Lighting::light_all`] for one model (`BLINN_PHONG`, `CEL`,
    /// `GOOCH`, which must be `self.model`), with or without translucency.
    /// One copy per combination, and the shade pass runs a loop of its
    /// own for each: 3 lights on the default bunny went from 103 M to
    /// 65 M wasm fuel in `shade` when the per-sample dispatch went out.
    #[inline(always)]
    pub fn light_many<const MODEL: u8, const SSS: bool>(
        &self,
        base: [f32; 3],
        p: Vec3,
        n: Vec3,
        v: Vec3,
        m: &Material,
    ) -> [f32; 3] {
        let bands = match self.model {
            Model::Cel { bands } => bands,
            _ => 1.0,
        };
        let sss = self.sss.unwrap_or(NO_SSS);
        let (mut diffuse, mut spec, mut glow) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 3]);
        for s in &self.lights {
            // Towards the light, and what reaches `p` of it.
            let (l, to, d2) = match s.emitter {
                Emitter::Directional { towards } => (Vec3::from_array(towards), Vec3::ZERO, 0.0),
                Emitter::Point { position, .. } | Emitter::Disk { position, .. } => {
                    let to = Vec3::from_array(position) - p;
                    let d2 = to.dot(to);
                    (unit(to), to, d2)
                }
            };
            let ndl = n.dot(l);
            if ndl <= 0.0 && !SSS && MODEL != GOOCH {
                // Facing away: no diffuse, no highlight, no glow. Halves
                // the cost of a light on the side it does not reach.
                continue;
            }
            // (radiance factor, towards the highlight's point, the
            // highlight's exponent and energy when widened)
            let (atten, spec_l, lobe) = match s.emitter {
                Emitter::Directional { .. } => (1.0, l, None),
                Emitter::Point { reach2, .. } => (falloff(reach2, d2), l, None),
                Emitter::Disk { radius, reach2, .. } => {
                    // The mirror direction of the view, and the point of
                    // the light's sphere nearest that ray.
                    let r = n * (2.0 * n.dot(v)) - v;
                    let c = r * to.dot(r) - to;
                    let cl = c.length();
                    let rep = if cl > 0.0 {
                        to + c * lesser(radius / cl, 1.0)
                    } else {
                        to
                    };
                    let d = d2.sqrt();
                    let widened = if d > 0.0 {
                        lesser(m.alpha + 0.5 * lesser(radius / d, 1.0), 1.0)
                    } else {
                        1.0
                    };
                    let energy = (m.alpha / widened) * (m.alpha / widened);
                    let exponent = Exponent::Real(2.0 / (widened * widened) - 2.0);
                    (falloff(reach2, d2), unit(rep), Some((exponent, energy)))
                }
            };
            let d = if MODEL == CEL {
                if ndl > 0.0 {
                    libm::ceilf(ndl * bands) / bands
                } else {
                    0.0
                }
            } else if MODEL == GOOCH {
                0.5 + 0.5 * ndl
            } else {
                pos(ndl)
            };
            let mut sp = 0.0;
            if m.specular > 0.0 && n.dot(spec_l) > 0.0 {
                let h = unit(spec_l + v);
                let ndh = pos(n.dot(h));
                let x = match lobe {
                    None => m.shininess.pow(ndh),
                    Some((e, energy)) => e.pow(ndh) * energy,
                };
                sp = if MODEL == CEL {
                    if x >= 0.5 {
                        m.specular
                    } else {
                        0.0
                    }
                } else {
                    m.specular * x
                };
            }
            let mut t = 0.0;
            if SSS {
                let back = -(l + n * sss.distortion);
                t = sss.intensity * sss.power.pow(back.dot(v).clamp(0.0, 1.0));
            }
            for k in 0..3 {
                let rad = s.radiance[k] * atten;
                diffuse[k] += rad * d;
                spec[k] += rad * sp;
                if SSS {
                    glow[k] += rad * t;
                }
            }
        }
        let rim = self.rim(n, v);
        let mut out = [0.0; 3];
        if let (GOOCH, Model::Gooch { warm, cool }) = (MODEL, self.model) {
            for k in 0..3 {
                let kc = 0.75 * cool[k] + 0.25 * base[k];
                let kw = 0.75 * warm[k] + 0.25 * base[k];
                out[k] = kc + diffuse[k] * (kw - kc) + spec[k] + rim + base[k] * glow[k];
            }
        } else {
            let amb = self.ambient(n, m.ambient);
            let direct = 1.0 - m.ambient;
            for k in 0..3 {
                out[k] = base[k] * (amb[k] + direct * diffuse[k] + glow[k]) + spec[k] + rim;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A white disk light of radius 1 at z = 4.
    fn unit_disk() -> Source {
        Source {
            emitter: Emitter::Disk {
                position: [0.0, 0.0, 4.0],
                radius: 1.0,
                reach2: 16.0,
            },
            radiance: [1.0; 3],
        }
    }

    const BASE: [f32; 3] = [0.5, 0.25, 1.0];

    fn directional(towards: [f32; 3], radiance: [f32; 3]) -> Source {
        Source {
            emitter: Emitter::Directional {
                towards: unit(Vec3::from_array(towards)).to_array(),
            },
            radiance,
        }
    }

    /// One white light along +z, ambient 0.2, specular 0.5 at exponent 8, no rim.
    fn params() -> Lighting {
        Lighting {
            base: BASE,
            material: Material::new(0.5, 8.0, 0.2),
            lights: vec![directional([0.0, 0.0, 1.0], [1.0; 3])],
            hemisphere: None,
            up: [0.0, 0.0, 1.0],
            view_dir: Some([0.0, 0.0, 1.0]),
            eye: [0.0; 3],
            view_scale: 1.0,
            fresnel: (0.0, Exponent::new(5.0)),
            model: Model::BlinnPhong,
            sss: None,
            space: ColorSpace { linear: true },
        }
    }

    fn at_angle(a: f32) -> Vec3 {
        Vec3::new(libm::sinf(a), 0.0, libm::cosf(a))
    }

    fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
    }

    #[test]
    fn blinn_phong_matches_the_closed_form() {
        let p = params();
        let m = p.material;
        // Normal at 60° from the light, viewer along the light.
        let n = at_angle(1.0472);
        let v = Vec3::Z;
        let c = p.light(p.base, Vec3::ZERO, n, v, &m);
        let ndl = n.z;
        let ndh = n.dot(Vec3::Z);
        for k in 0..3 {
            let want = p.base[k] * (0.2 + 0.8 * ndl) + 0.5 * ndh.powf(8.0);
            assert!((c[k] - want).abs() < 1e-5, "{k}: {} vs {want}", c[k]);
        }
    }

    #[test]
    fn the_key_light_path_is_the_general_path() {
        // The fast path must give the same colours as every-light code.
        let mut p = params();
        p.lights = vec![directional([1.0, 2.0, 3.0], [0.9, 0.5, 0.2])];
        p.fresnel = (0.3, Exponent::new(5.0));
        p.hemisphere = Some(([0.8, 0.8, 1.0], [0.4, 0.3, 0.2]));
        let key = p
            .key_light()
            .expect("one directional light is the fast path");
        let m = p.material;
        for i in 0..50 {
            let n = unit(Vec3::new(
                libm::sinf(i as f32),
                libm::cosf(i as f32 * 1.3),
                0.7,
            ));
            let v = unit(Vec3::new(0.2, -0.3, 1.0));
            let fast = p.light_key(&key, BASE, n, v, &m);
            let all = p.light_all(BASE, Vec3::ZERO, n, v, &m);
            assert!(close(fast, all, 1e-6), "{fast:?} vs {all:?}");
        }
        p.sss = Some(Translucency {
            intensity: 1.0,
            power: Exponent::new(2.0),
            distortion: 0.2,
        });
        assert_eq!(p.key_light(), None);
    }

    #[test]
    fn the_light_pack_is_the_general_path() {
        // 2 points and a directional light, hemisphere and rim on: the lanes
        // give what `light_many` gives, lit, unlit and grazing.
        let mut p = params();
        let point = |position: [f32; 3], reach2: f32, radiance: [f32; 3]| Source {
            emitter: Emitter::Point { position, reach2 },
            radiance,
        };
        p.lights = vec![
            point([3.0, 3.0, 0.0], 18.0, [1.2, 0.3, 0.3]),
            point([-3.0, 2.0, 2.0], 17.0, [0.3, 1.0, 0.3]),
            directional([0.0, 1.0, 0.0], [0.1, 0.1, 0.5]),
        ];
        p.fresnel = (0.3, Exponent::new(5.0));
        p.hemisphere = Some(([0.8, 0.8, 1.0], [0.4, 0.3, 0.2]));
        let pack = LightPack::new(&p.lights).expect("3 point/directional lights pack");
        let m = p.material;
        let mut lit = 0;
        for i in 0..200 {
            let f = i as f32;
            let n = unit(Vec3::new(
                libm::sinf(f),
                libm::cosf(f * 1.3),
                libm::sinf(f * 0.7),
            ));
            let at = Vec3::new(libm::sinf(f * 0.3), libm::cosf(f * 0.9), 0.5);
            let v = unit(Vec3::new(0.2, -0.3, 1.0));
            let lanes = p.light_pack(&pack, BASE, at, n, v, &m);
            let all = p.light_many::<BLINN_PHONG, false>(BASE, at, n, v, &m);
            assert!(close(lanes, all, 1e-5), "{i}: {lanes:?} vs {all:?}");
            // The directional light (towards +y) reaches about half of them.
            lit += (n.y > 0.0) as u32;
        }
        assert!(lit > 20, "too few lit samples: {lit}");
        // What does not pack: one light, five, a disk.
        assert_eq!(LightPack::new(&p.lights[..1]), None);
        assert_eq!(LightPack::new(&[p.lights[0]; 5]), None);
        let disk = unit_disk();
        assert_eq!(LightPack::new(&[p.lights[0], disk]), None);
    }

    #[test]
    fn the_lanes_are_the_general_path() {
        // One directional light, then 2 points and a directional light,
        // hemisphere and rim on: every lane gives what `light_many` gives
        // for its own sample, lit, unlit and grazing, in every model of
        // the lanes path.
        let point = |position: [f32; 3], reach2: f32, radiance: [f32; 3]| Source {
            emitter: Emitter::Point { position, reach2 },
            radiance,
        };
        let mut p = params();
        p.fresnel = (0.3, Exponent::new(5.0));
        p.hemisphere = Some(([0.8, 0.8, 1.0], [0.4, 0.3, 0.2]));
        let sets = [
            vec![directional([1.0, 2.0, 3.0], [0.9, 0.5, 0.2])],
            vec![
                point([3.0, 3.0, 0.0], 18.0, [1.2, 0.3, 0.3]),
                point([-3.0, 2.0, 2.0], 17.0, [0.3, 1.0, 0.3]),
                directional([0.0, 1.0, 0.0], [0.1, 0.1, 0.5]),
            ],
        ];
        for (set, lights, (model, sss)) in sets
            .iter()
            .enumerate()
            .flat_map(|(i, l)| lane_models().map(|m| (i, l.clone(), m)))
        {
            p.lights = lights;
            p.model = model;
            p.sss = sss;
            let sss = sss.is_some();
            let lanes_of = LaneLights::of(&p).expect("points and directions go in lanes");
            // (Normals are unlit: no light is packed.)
            assert_eq!(lanes_of.points, set == 1 && model != Model::Normal);
            let m = p.material;
            for i in 0..50 {
                let sample = |j: usize| {
                    let f = (4 * i + j) as f32;
                    let n = unit(Vec3::new(
                        libm::sinf(f),
                        libm::cosf(f * 1.3),
                        libm::sinf(f * 0.7),
                    ));
                    let at = Vec3::new(libm::sinf(f * 0.3), libm::cosf(f * 0.9), 0.5);
                    let v = unit(Vec3::new(0.2, -0.3, 1.0) + at * 0.1);
                    let base = [0.5, 0.25 + 0.01 * j as f32, 1.0];
                    (n, at, v, base)
                };
                let s: [_; 4] = std::array::from_fn(sample);
                let f4 = |g: &dyn Fn(usize) -> f32| F4::new(g(0), g(1), g(2), g(3));
                let vec4 =
                    |g: &dyn Fn(usize) -> Vec3| [f4(&|j| g(j).x), f4(&|j| g(j).y), f4(&|j| g(j).z)];
                let (at, n, v) = (vec4(&|j| s[j].1), vec4(&|j| s[j].0), vec4(&|j| s[j].2));
                let base = Some([0, 1, 2].map(|k| f4(&|j| s[j].3[k])));
                let light = |l: &LaneLights, base| match model {
                    Model::Gooch { .. } => l.light::<true, 0, false, GOOCH>(base, at, n, v),
                    Model::Cel { .. } => l.light::<true, 0, false, CEL>(base, at, n, v),
                    Model::Normal => l.light::<true, 0, false, NORMAL>(base, at, n, v),
                    _ if sss => l.light::<true, 0, false, SSS_BLINN_PHONG>(base, at, n, v),
                    _ => l.light::<true, 0, false, BLINN_PHONG>(base, at, n, v),
                };
                let c = light(&lanes_of, base).map(F4::lanes);
                // One base for all four, folded into the factors.
                let one = [0.3, 0.6, 0.9];
                let f = light(&lanes_of.with_base(one), None).map(F4::lanes);
                let general = |base, at, n, v| match model {
                    Model::Gooch { .. } => p.light_many::<GOOCH, false>(base, at, n, v, &m),
                    Model::Cel { .. } => p.light_many::<CEL, false>(base, at, n, v, &m),
                    Model::Normal => p.normal_rgb(n),
                    _ if sss => p.light_many::<BLINN_PHONG, true>(base, at, n, v, &m),
                    _ => p.light_many::<BLINN_PHONG, false>(base, at, n, v, &m),
                };
                for (j, &(n, at, v, base)) in s.iter().enumerate() {
                    let want = general(base, at, n, v);
                    let got = [c[0][j], c[1][j], c[2][j]];
                    assert!(
                        close(got, want, 1e-5),
                        "{set} {model:?} {i} {j}: {got:?} vs {want:?}"
                    );
                    let want = general(one, at, n, v);
                    let got = [f[0][j], f[1][j], f[2][j]];
                    assert!(
                        close(got, want, 1e-5),
                        "{set} {model:?} {sss} {i} {j}: {got:?} vs {want:?}"
                    );
                }
            }
        }
        // What does not go in lanes: a disk, five lights, `sss` but in
        // Blinn-Phong; normals do, whatever the lights (unlit).
        p.model = Model::Cel { bands: 2.0 };
        p.sss = Some(Translucency {
            intensity: 1.0,
            power: Exponent::new(2.0),
            distortion: 0.0,
        });
        assert!(LaneLights::of(&p).is_none(), "cel with sss");
        p.sss = None;
        p.model = Model::BlinnPhong;
        let disk = unit_disk();
        p.lights = vec![disk];
        assert!(LaneLights::of(&p).is_none());
        p.lights = vec![directional([0.0, 0.0, 1.0], [1.0; 3]); 5];
        assert!(LaneLights::of(&p).is_none());
        p.lights.truncate(1);
        assert!(LaneLights::of(&p).is_some());
        p.model = Model::Normal;
        p.lights = vec![disk];
        assert_eq!(LaneLights::of(&p).map(|l| l.model), Some(NORMAL));
    }

    #[test]
    fn light_colour_and_intensity_scale_diffuse_and_specular() {
        let mut p = params();
        let m = p.material;
        let n = at_angle(0.5);
        let white = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        p.lights = vec![directional([0.0, 0.0, 1.0], [2.0, 1.0, 0.0])];
        let tinted = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        for k in 0..3 {
            let amb = BASE[k] * 0.2;
            let scale = [2.0, 1.0, 0.0][k];
            assert!(
                ((tinted[k] - amb) - scale * (white[k] - amb)).abs() < 1e-5,
                "{k}"
            );
        }
    }

    #[test]
    fn lights_add_up() {
        let mut p = params();
        let m = p.material;
        let n = at_angle(0.3);
        let a = directional([1.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let b = directional([-1.0, 0.0, 2.0], [0.0, 0.5, 1.0]);
        let amb = BASE.map(|x| x * 0.2);
        let mut one = |s: Source| {
            p.lights = vec![s];
            let c = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
            [c[0] - amb[0], c[1] - amb[1], c[2] - amb[2]]
        };
        let (ca, cb) = (one(a), one(b));
        p.lights = vec![a, b];
        let both = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        assert!(close(both, [0, 1, 2].map(|k| amb[k] + ca[k] + cb[k]), 1e-5));
    }

    #[test]
    fn positional_light_falls_off_from_the_models_centre() {
        // Light at (0, 0, 2), the model's centre at the origin: reach 2.
        let mut p = params();
        p.material = Material::new(0.0, 8.0, 0.0);
        let m = p.material;
        p.lights = vec![Source {
            emitter: Emitter::Point {
                position: [0.0, 0.0, 2.0],
                reach2: 4.0,
            },
            radiance: [1.0; 3],
        }];
        assert!(p.varies_with_position());
        // Facing the light at the centre: full intensity, the diffuse of a directional light.
        let c = p.light(BASE, Vec3::ZERO, Vec3::Z, Vec3::Z, &m);
        assert!(close(c, BASE, 1e-6), "{c:?}");
        // Twice as far: about a quarter (2·4 / (4 + 16) = 0.4, tending to 4/d²·2).
        let c = p.light(BASE, Vec3::new(0.0, 0.0, -2.0), Vec3::Z, Vec3::Z, &m);
        assert!(close(c, BASE.map(|x| x * 0.4), 1e-6), "{c:?}");
        // Touching the light: bounded by 2.
        let c = p.light(BASE, Vec3::new(0.0, 0.0, 1.999), Vec3::Z, Vec3::Z, &m);
        assert!(
            c[0] <= 2.0 * BASE[0] + 1e-4 && c[0] > 1.9 * BASE[0],
            "{c:?}"
        );
        // The direction is towards the position: a point beside the light sees it at 90°.
        let c = p.light(BASE, Vec3::new(3.0, 0.0, 2.0), Vec3::Z, Vec3::Z, &m);
        assert!(close(c, [0.0; 3], 1e-6), "{c:?}");
        // 45°: cos 45° × falloff at d² = 8.
        let c = p.light(BASE, Vec3::new(2.0, 0.0, 0.0), Vec3::Z, Vec3::Z, &m);
        let want = std::f32::consts::FRAC_1_SQRT_2 * falloff(4.0, 8.0);
        assert!(close(c, BASE.map(|x| x * want), 1e-6), "{c:?}");
    }

    /// The highlight of a light above the origin seen from straight above,
    /// on normals tilted by `a` (specular only).
    fn highlight(size: f32, a: f32) -> f32 {
        let mut p = params();
        p.material = Material::new(1.0, 64.0, 0.0);
        let m = p.material;
        let position = [0.0, 0.0, 4.0];
        p.lights = vec![Source {
            emitter: if size > 0.0 {
                Emitter::Disk {
                    position,
                    radius: size,
                    reach2: 16.0,
                }
            } else {
                Emitter::Point {
                    position,
                    reach2: 16.0,
                }
            },
            radiance: [1.0; 3],
        }];
        let n = at_angle(a);
        let c = p.light([0.0; 3], Vec3::ZERO, n, Vec3::Z, &m);
        c[0]
    }

    #[test]
    fn area_lights_broaden_and_dim_the_highlight() {
        // A tiny disk is the point light.
        assert!((highlight(1e-6, 0.1) - highlight(0.0, 0.1)).abs() < 1e-4);
        // The peak (normal towards light and eye) dims as the disk grows…
        let peaks: Vec<f32> = [0.0, 0.5, 1.5, 4.0]
            .iter()
            .map(|&s| highlight(s, 0.0))
            .collect();
        assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
        // … with Karis' normalisation: (α / α')², α' = α + ½·r/d.
        let alpha = libm::sqrtf(2.0 / 66.0);
        let widened = alpha + 0.5 * 1.5 / 4.0;
        assert!(
            (peaks[2] - (alpha / widened).powi(2)).abs() < 1e-4,
            "{peaks:?}"
        );
        // … and spreads: on a normal tilted 25° (the mirror ray 50° off the
        // light), the point light's glint is gone, a large disk still shines.
        let off = 25f32.to_radians();
        assert!(highlight(0.0, off) < 0.01);
        assert!(highlight(4.0, off) > 10.0 * highlight(0.0, off).max(1e-4));
        // The width at half maximum grows with the size.
        let width = |s: f32| {
            let peak = highlight(s, 0.0);
            (0..400)
                .map(|i| i as f32 * 0.002)
                .find(|&a| highlight(s, a) < peak / 2.0)
                .unwrap_or(1.0)
        };
        assert!(
            width(1.5) > width(0.0) * 1.5,
            "{} vs {}",
            width(1.5),
            width(0.0)
        );
        assert!(width(4.0) > width(1.5));
    }

    #[test]
    fn translucency_lights_the_back_seen_through_the_surface() {
        let mut p = params();
        p.material = Material::new(0.0, 8.0, 0.0);
        let m = p.material;
        p.sss = Some(Translucency {
            intensity: 2.0,
            power: Exponent::new(3.0),
            distortion: 0.2,
        });
        // The light is behind the surface, straight towards the viewer's back.
        p.lights = vec![directional([0.0, 0.0, -1.0], [1.0, 0.5, 0.5])];
        let n = at_angle(0.4);
        let c = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        // Closed form: 2 · saturate(v · −(l + 0.2 n))³ · base · light.
        let back = (-(Vec3::new(0.0, 0.0, -1.0) + n * 0.2))
            .dot(Vec3::Z)
            .clamp(0.0, 1.0);
        let t = 2.0 * back.powi(3);
        let want = [BASE[0] * t, BASE[1] * t * 0.5, BASE[2] * t * 0.5];
        assert!(close(c, want, 1e-5), "{c:?} vs {want:?}");
        // A front light gives no glow: the same as without sss.
        p.lights = vec![directional([0.0, 0.0, 1.0], [1.0; 3])];
        let with = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        p.sss = None;
        assert!(close(with, p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m), 1e-6));
    }

    #[test]
    fn gooch_goes_from_cool_to_warm() {
        let mut p = params();
        let (warm, cool) = ([1.0, 0.6, 0.0], [0.0, 0.1, 0.6]);
        p.model = Model::Gooch { warm, cool };
        p.material = Material::new(0.0, 8.0, 0.3);
        let m = p.material;
        let mix = |c: [f32; 3], t: f32| [0, 1, 2].map(|k| (0.75 * c[k] + 0.25 * BASE[k]) * t);
        let facing = p.light(BASE, Vec3::ZERO, Vec3::Z, Vec3::Z, &m);
        assert!(close(facing, mix(warm, 1.0), 1e-6), "{facing:?}");
        let away = p.light(BASE, Vec3::ZERO, -Vec3::Z, Vec3::Z, &m);
        assert!(close(away, mix(cool, 1.0), 1e-6), "{away:?}");
        let side = p.light(BASE, Vec3::ZERO, Vec3::X, Vec3::Z, &m);
        let (w, c) = (mix(warm, 0.5), mix(cool, 0.5));
        assert!(
            close(side, [0, 1, 2].map(|k| w[k] + c[k]), 1e-6),
            "{side:?}"
        );
    }

    #[test]
    fn cel_shading_has_the_asked_number_of_bands() {
        let mut p = params();
        p.model = Model::Cel { bands: 4.0 };
        let m = Material::new(0.0, 8.0, 0.2);
        let mut levels: Vec<u32> = (0..=180)
            .map(|i| {
                let c = p.light(
                    BASE,
                    Vec3::ZERO,
                    at_angle((i as f32).to_radians()),
                    Vec3::X,
                    &m,
                );
                (c[2] * 1e4).round() as u32
            })
            .collect();
        levels.dedup();
        // Four lit bands and the unlit side (ambient only), in order.
        assert_eq!(levels.len(), 5, "{levels:?}");
        let want: Vec<u32> = [1.0, 0.75, 0.5, 0.25, 0.0]
            .iter()
            .map(|d| ((BASE[2] * (0.2 + 0.8 * d)) * 1e4).round() as u32)
            .collect();
        assert_eq!(levels, want);
        // The highlight is a hard spot: specular or nothing.
        let m = p.material;
        for i in 0..90 {
            let c = p.light(
                [0.0; 3],
                Vec3::ZERO,
                at_angle((i as f32).to_radians() * 0.5),
                Vec3::Z,
                &m,
            );
            assert!(c[0] == 0.0 || c[0] == 0.5, "{c:?}");
        }
    }

    #[test]
    fn normal_shading_shows_the_normal() {
        let mut p = params();
        p.model = Model::Normal;
        p.space = ColorSpace { linear: false };
        let m = p.material;
        let n = unit(Vec3::new(1.0, -2.0, 2.0));
        let c = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        assert!(close(
            c,
            [0.5 + n.x / 2.0, 0.5 + n.y / 2.0, 0.5 + n.z / 2.0],
            1e-6
        ));
        // Linear space: decoded, so that the encoded pixel is the same value.
        p.space = ColorSpace { linear: true };
        let c = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        let back = c.map(crate::color::linear_to_srgb);
        assert!(close(
            back,
            [0.5 + n.x / 2.0, 0.5 + n.y / 2.0, 0.5 + n.z / 2.0],
            1e-5
        ));
    }

    #[test]
    fn materials_override_specular_and_ambient() {
        let p = params();
        let n = at_angle(0.2);
        let shiny = Material::new(1.0, 64.0, 0.0);
        let dull = Material::new(0.0, 8.0, 0.5);
        let a = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &shiny);
        let b = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &dull);
        let ndh = n.z;
        for k in 0..3 {
            assert!((a[k] - (BASE[k] * n.z + ndh.powf(64.0))).abs() < 1e-5);
            assert!((b[k] - BASE[k] * (0.5 + 0.5 * n.z)).abs() < 1e-5);
        }
    }

    #[test]
    fn fresnel_brightens_grazing_angles_only() {
        let mut p = params();
        let m = p.material;
        p.fresnel = (0.3, Exponent::new(5.0));
        let facing = p.light(BASE, Vec3::ZERO, Vec3::Z, Vec3::Z, &m);
        p.fresnel = (0.0, Exponent::new(5.0));
        assert_eq!(facing, p.light(BASE, Vec3::ZERO, Vec3::Z, Vec3::Z, &m));
        p.fresnel = (0.3, Exponent::new(5.0));
        let n = at_angle(1.2);
        let with = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        p.fresnel = (0.0, Exponent::new(5.0));
        let without = p.light(BASE, Vec3::ZERO, n, Vec3::Z, &m);
        let want = 0.3 * (1.0 - libm::cosf(1.2)).powf(5.0);
        assert!((with[0] - without[0] - want).abs() < 1e-6);
    }

    #[test]
    fn unlit_side_gets_ambient_only() {
        let p = params();
        let c = p.light(BASE, Vec3::ZERO, -Vec3::Z, Vec3::Z, &p.material);
        for k in 0..3 {
            assert!((c[k] - BASE[k] * 0.2).abs() < 1e-6);
        }
    }

    #[test]
    fn lane_powers_are_the_scalar_powers_bit_for_bit() {
        // Every straight-line arm, the loops past them, and a real exponent.
        let mut exponents: Vec<f32> = (0..=40).map(|n| n as f32).collect();
        exponents.extend((0..=10).map(|k| (1u32 << k) as f32));
        exponents.extend([100.0, 1000.0, 2.5]);
        let xs = [0.0f32, 1e-3, 0.3, 0.5, 0.7071, 0.999, 1.0, 1.7];
        for &n in &exponents {
            let e = Exponent::new(n);
            for x in xs.chunks(4) {
                let got = e.pow_lanes(F4::load(&[x[0], x[1], x[2], x[3]])).lanes();
                for j in 0..4 {
                    assert_eq!(got[j].to_bits(), e.pow(x[j]).to_bits(), "{n}: {}", x[j]);
                }
            }
        }
    }

    #[test]
    fn integer_powers_agree_with_powf() {
        assert_eq!(Exponent::new(32.0), Exponent::Squarings(5));
        assert_eq!(Exponent::new(1.0), Exponent::Squarings(0));
        assert_eq!(Exponent::new(0.0), Exponent::Int(0));
        assert_eq!(Exponent::new(5.0), Exponent::Int(5));
        assert_eq!(Exponent::new(3.5), Exponent::HalfInt(3));
        assert_eq!(Exponent::new(0.5), Exponent::HalfInt(0));
        assert_eq!(Exponent::new(3.25), Exponent::Real(3.25));
        assert_eq!(Exponent::new(-1.5), Exponent::Real(-1.5));
        for &n in &[0.5f32, 1.5, 3.5, 20.5] {
            for i in 0..=20 {
                let x = i as f32 / 20.0;
                let (got, want) = (Exponent::new(n).pow(x), x.powf(n));
                // A few roundings of the multiplies: 20.5 takes eight.
                assert!(
                    (got - want).abs() <= 1.5e-6 * want,
                    "{x}^{n}: {got} vs {want}"
                );
                let lanes = Exponent::new(n).pow_lanes(F4::splat(x)).lanes()[0];
                assert_eq!(lanes.to_bits(), got.to_bits(), "{x}^{n} in lanes");
            }
        }
        for &n in &[1.0f32, 2.0, 5.0, 32.0, 64.0, 100.0] {
            for i in 0..=20 {
                let x = i as f32 / 20.0;
                assert!((Exponent::new(n).pow(x) - x.powf(n)).abs() < 1e-5);
                assert!((Exponent::Real(n).pow(x) - x.powf(n)).abs() < 1e-5);
                assert!((Exponent::Int(n as u32).pow(x) - x.powf(n)).abs() < 1e-5);
            }
        }
    }
}
