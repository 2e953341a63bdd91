//! shade: Blinn-Phong lighting of each visible sample, once (deferred on the visibility buffer).
//!
//! Reads `raster.tri`. Writes `shade.color` (tile, f32 ×3: r, g, b in the
//! lighting space — linear when `gamma_correction` is on) for the covered
//! samples only; coverage is `raster.tri` itself, so uncovered samples and
//! tiles with no geometry cost nothing.
//! Never culled in a PNG render. Normals are interpolated per sample from
//! the corner normals (smooth) or taken per face (flat); nothing is stored
//! per sample but the triangle id, so flat shading allocates no normal plane.

use std::sync::Arc;

use glam::Vec3;

use super::raster::{Setup, BACK_FACING, NONE};
use crate::geometry::normals::CornerNormals;
use crate::graph::{Format, Graph, PlaneId, Scope};

/// Lighting parameters, in the lighting space (colours already linear when
/// `gamma_correction` is on).
#[derive(Clone, Debug, PartialEq)]
pub struct ShadeParams {
    pub base: [f32; 3],
    /// Unit vector towards the light.
    pub light: [f32; 3],
    pub ambient: f32,
    /// Hemisphere ambient colours (sky, ground), or flat white ambient.
    pub hemisphere: Option<([f32; 3], [f32; 3])>,
    pub up: [f32; 3],
    pub specular: f32,
    pub shininess: Exponent,
    /// Parallel projection: the unit vector towards the viewer; `None` for perspective.
    pub view_dir: Option<[f32; 3]>,
    /// Eye position in the mesh's local frame (perspective).
    pub eye: [f32; 3],
    /// Fresnel rim: intensity·(1 − n·v)^power added to every channel.
    pub fresnel: (f32, Exponent),
}

/// The per-triangle and per-vertex attributes the shader interpolates.
#[derive(Debug, Default)]
pub struct Surface {
    pub positions: Vec<[f32; 3]>,
    pub indices: Vec<[u32; 3]>,
    pub face_normals: Arc<Vec<Vec3>>,
    /// Smooth shading: the corner normals; `None` for flat shading.
    pub smooth: Option<Arc<CornerNormals>>,
    /// Per-face base colours in the lighting space.
    pub face_colors: Option<Vec<[f32; 3]>>,
    /// Per-vertex base colours in the lighting space.
    pub vertex_colors: Option<Vec<[f32; 3]>>,
}

/// An exponent decided once per render: `x^n` by repeated squaring when
/// `n` is a small integer (the default shininess 32 is 5 multiplies, not a
/// `powf`), `powf` otherwise. Deciding per pixel cost 2 floor calls a pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exponent {
    Int(u32),
    Real(f32),
}

impl Exponent {
    pub fn new(n: f32) -> Exponent {
        if n == n.floor() && (0.0..=1024.0).contains(&n) {
            Exponent::Int(n as u32)
        } else {
            Exponent::Real(n)
        }
    }

    #[inline(always)]
    pub fn pow(self, x: f32) -> f32 {
        match self {
            Exponent::Int(mut e) => {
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
            Exponent::Real(n) => libm::powf(x, n),
        }
    }
}

/// `v / |v|`, or zero for a zero vector. glam's `normalize_or_zero` tests
/// the reciprocal for finiteness: 3.1 M of the bunny's 22 M shade
/// instructions (three normalisations a sample).
#[inline(always)]
fn unit(v: Vec3) -> Vec3 {
    let l2 = v.dot(v);
    if l2 > 0.0 {
        v * (1.0 / l2.sqrt())
    } else {
        Vec3::ZERO
    }
}

impl ShadeParams {
    /// The lit colour of a surface point with unit normal `n` seen from unit direction `v`.
    #[inline(always)]
    pub fn light(&self, base: [f32; 3], n: Vec3, v: Vec3) -> [f32; 3] {
        let l = Vec3::from_array(self.light);
        let ndl = n.dot(l);
        let diffuse = ndl.max(0.0);
        let direct = 1.0 - self.ambient;
        let amb = match self.hemisphere {
            None => [self.ambient; 3],
            Some((sky, ground)) => {
                let t = 0.5 + 0.5 * n.dot(Vec3::from_array(self.up));
                let mut a = [0.0; 3];
                for k in 0..3 {
                    a[k] = self.ambient * (ground[k] + (sky[k] - ground[k]) * t);
                }
                a
            }
        };
        let spec = if ndl > 0.0 && self.specular > 0.0 {
            let h = unit(l + v);
            self.specular * self.shininess.pow(n.dot(h).max(0.0))
        } else {
            0.0
        };
        let rim = if self.fresnel.0 > 0.0 {
            self.fresnel.0 * self.fresnel.1.pow(1.0 - n.dot(v).clamp(0.0, 1.0))
        } else {
            0.0
        };
        let mut out = [0.0; 3];
        for k in 0..3 {
            out[k] = base[k] * (amb[k] + direct * diffuse) + spec + rim;
        }
        out
    }
}

/// Declare the shade pass: lights the samples of `tri`.
pub fn add(graph: &mut Graph, tri: PlaneId, setup: Arc<Setup>, surface: Arc<Surface>, params: ShadeParams) -> PlaneId {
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
        let [r, g, b] = &mut out[..] else { crate::bail!("shade: expected 3 channels") };
        shade_tile(&setup, &surface, &params, (ox, oy, tw, th), ids, [r, g, b]);
        Ok(())
    });
    color
}

/// Shade one tile of samples (`rect` = x, y, w, h in samples).
pub fn shade_tile(
    setup: &Setup,
    surface: &Surface,
    params: &ShadeParams,
    rect: (u32, u32, u32, u32),
    ids: &[u32],
    out: [&mut &mut [f32]; 3],
) {
    let (ox, oy, tw, th) = rect;
    let [r, g, b] = out;
    let one = 256i64;
    let tw = tw as usize;
    let mut cache: Vec<(u32, TriangleData)> = Vec::new();
    cache.resize_with(CACHE, || (NONE, TriangleData::default()));
    for y in 0..th as usize {
        let row = y * tw;
        let sy = (oy as i64 + y as i64) * one + one / 2;
        let mut x = 0;
        while x < tw {
            let id = ids[row + x];
            // The run of samples covered by the same sub-triangle.
            let mut end = x + 1;
            while end < tw && ids[row + end] == id {
                end += 1;
            }
            if id != NONE {
                // Everything the run needs from its triangle, fetched once
                // per tile: a triangle's runs on later rows find it here.
                let slot = &mut cache[id as usize % CACHE];
                if slot.0 != id {
                    *slot = (id, TriangleData::new(setup, surface, params, id as usize));
                }
                let tri = &slot.1;
                if let Some(c) = tri.constant {
                    r[row + x..row + end].fill(c[0]);
                    g[row + x..row + end].fill(c[1]);
                    b[row + x..row + end].fill(c[2]);
                } else {
                    let mut bary = setup.barycentric_run(id as usize, (ox as i64 + x as i64) * one + one / 2, sy);
                    let (span_r, span_g, span_b) = (&mut r[row + x..row + end], &mut g[row + x..row + end], &mut b[row + x..row + end]);
                    for ((pr, pg), pb) in span_r.iter_mut().zip(span_g.iter_mut()).zip(span_b.iter_mut()) {
                        let c = tri.shade(params, bary.get());
                        (*pr, *pg, *pb) = (c[0], c[1], c[2]);
                        bary.step();
                    }
                }
            }
            x = end;
        }
    }
}

/// Slots of shade's per-tile cache of triangle data (direct-mapped by id).
/// 64 slots: a 64-sample tile row meets few more triangles than that.
const CACHE: usize = 64;

/// One triangle's shading inputs, gathered once per tile.
#[derive(Default)]
struct TriangleData {
    /// Corner normals, facing the viewer (all three the face normal when flat).
    normal: [Vec3; 3],
    position: [Vec3; 3],
    /// Corner base colours (all three equal unless the file has vertex colours).
    base: [[f32; 3]; 3],
    interpolate_base: bool,
    /// All three corner normals are the same (a flat face of a CAD model):
    /// no per-sample interpolation and normalisation.
    flat: bool,
    /// The lit colour when nothing varies across the triangle (flat
    /// normal, no vertex colours, parallel view), lit once per tile.
    constant: Option<[f32; 3]>,
}

impl TriangleData {
    #[inline]
    fn new(setup: &Setup, surface: &Surface, params: &ShadeParams, sub: usize) -> TriangleData {
        let src = setup.source[sub];
        let t = (src & !BACK_FACING) as usize;
        let sign = if src & BACK_FACING != 0 { -1.0 } else { 1.0 };
        let tri = surface.indices[t];
        let normal = match &surface.smooth {
            Some(cn) => cn.corners[t].map(|c| Vec3::from_array(cn.normals[c as usize]) * sign),
            None => [surface.face_normals[t] * sign; 3],
        };
        let position = tri.map(|v| Vec3::from_array(surface.positions[v as usize]));
        let (base, interpolate_base) = match (&surface.vertex_colors, &surface.face_colors) {
            (Some(vc), _) => (tri.map(|v| vc[v as usize]), true),
            (None, Some(fc)) => ([fc[t]; 3], false),
            (None, None) => ([params.base; 3], false),
        };
        // Equal up to rounding: corners summing a face's two triangles or one
        // differ in the last bits.
        let flat = (normal[0] - normal[1]).length_squared() < 1e-12 && (normal[1] - normal[2]).length_squared() < 1e-12;
        let mut tri = TriangleData { normal, position, base, interpolate_base, flat, constant: None };
        if flat && !interpolate_base {
            if let Some(v) = params.view_dir {
                tri.constant = Some(params.light(tri.base[0], tri.normal[0], Vec3::from_array(v)));
            }
        }
        tri
    }

    /// The lit colour at barycentric coordinates `bc`.
    #[inline(always)]
    fn shade(&self, params: &ShadeParams, bc: [f32; 3]) -> [f32; 3] {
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
        let v = match params.view_dir {
            Some(v) => Vec3::from_array(v),
            None => {
                let p = self.position[0] * bc[0] + self.position[1] * bc[1] + self.position[2] * bc[2];
                unit(Vec3::from_array(params.eye) - p)
            }
        };
        params.light(base, n, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ShadeParams {
        ShadeParams {
            base: [0.5, 0.25, 1.0],
            light: [0.0, 0.0, 1.0],
            ambient: 0.2,
            hemisphere: None,
            up: [0.0, 0.0, 1.0],
            specular: 0.5,
            shininess: Exponent::new(8.0),
            view_dir: Some([0.0, 0.0, 1.0]),
            eye: [0.0; 3],
            fresnel: (0.0, Exponent::new(5.0)),
        }
    }

    #[test]
    fn blinn_phong_matches_the_closed_form() {
        let p = params();
        // Normal at 60° from the light, viewer along the light.
        let n = Vec3::new(libm::sinf(1.0472), 0.0, libm::cosf(1.0472));
        let v = Vec3::Z;
        let c = p.light(p.base, n, v);
        let ndl = n.z;
        let ndh = n.dot(Vec3::Z);
        for k in 0..3 {
            let want = p.base[k] * (0.2 + 0.8 * ndl) + 0.5 * ndh.powf(8.0);
            assert!((c[k] - want).abs() < 1e-5, "{k}: {} vs {want}", c[k]);
        }
    }

    #[test]
    fn fresnel_brightens_grazing_angles_only() {
        let mut p = params();
        p.fresnel = (0.3, Exponent::new(5.0));
        let facing = p.light(p.base, Vec3::Z, Vec3::Z);
        p.fresnel = (0.0, Exponent::new(5.0));
        assert_eq!(facing, p.light(p.base, Vec3::Z, Vec3::Z));
        p.fresnel = (0.3, Exponent::new(5.0));
        let n = Vec3::new(libm::sinf(1.2), 0.0, libm::cosf(1.2));
        let with = p.light(p.base, n, Vec3::Z);
        p.fresnel = (0.0, Exponent::new(5.0));
        let without = p.light(p.base, n, Vec3::Z);
        let want = 0.3 * (1.0 - libm::cosf(1.2)).powf(5.0);
        assert!((with[0] - without[0] - want).abs() < 1e-6);
    }

    #[test]
    fn unlit_side_gets_ambient_only() {
        let p = params();
        let c = p.light(p.base, -Vec3::Z, Vec3::Z);
        for k in 0..3 {
            assert!((c[k] - p.base[k] * 0.2).abs() < 1e-6);
        }
    }

    #[test]
    fn integer_powers_agree_with_powf() {
        for &n in &[1.0f32, 2.0, 5.0, 32.0, 100.0] {
            for i in 0..=20 {
                let x = i as f32 / 20.0;
                assert!((Exponent::new(n).pow(x) - x.powf(n)).abs() < 1e-5);
                assert!((Exponent::Real(n).pow(x) - x.powf(n)).abs() < 1e-5);
            }
        }
    }
}
