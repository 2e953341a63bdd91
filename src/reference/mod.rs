//! reference: an independent f64 ray caster that measures the rasterizer — exact coverage at any point, and a brute-force supersampled image of the same shading model.
//!
//! It shares only the scene with the renderer: the mesh, the camera
//! ([`crate::camera::resolve`]), the surface attributes ([`Surface`]) and the
//! lighting model ([`Lighting::light`]). What the rasterizer does on its own
//! — f32 vertex transform, fixed-point snapping, clipping, edge functions
//! and the fill rule, f32 barycentrics, tiles, the resolve pass — is redone
//! here in f64 by other means: one ray per sample through a [`Bvh`], the
//! watertight ray–triangle test of Woop, Benthin and Wald (JCGT 2013),
//! barycentrics from the hit. Slow and small on purpose; built with the
//! `cli` feature only (the benchmark and the tests use it).
//!
//! `mode: "x-ray"` is modelled from its rule, not from the transparency
//! pass: per ray every surface is found; the nearest one whose outside faces
//! away is the opaque layer (or the background), and every front face nearer
//! than it a translucent layer at `xray_opacity`, each lit with its normal
//! facing the viewer and composited back to front in the lighting space.
//! (Not modelled: `highlight`'s group `opacity`, strokes, tone mapping.)

pub mod bvh;

use glam::{DMat4, DVec3, DVec4};
use rayon::prelude::*;
use smallvec::SmallVec;

use crate::camera::{self, Camera};
use crate::config::{Config, RenderMode};
use crate::geometry::Mesh;
use crate::shading::lighting::ColorSpace;
use crate::shading::{Lighting, Surface};
use crate::Result;
use bvh::Bvh;

/// The scene as the reference sees it.
pub struct Reference<'a> {
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    /// Clip → local, to turn a pixel into a ray.
    inv_view_proj: DMat4,
    /// Triangle corners in f64 (the mesh's f32 positions, exactly).
    tris: Vec<[DVec3; 3]>,
    bvh: Bvh,
    surface: Surface<'a>,
    /// The config's lighting; [`Reference::render`] takes others as well.
    pub lighting: Lighting,
    cull_backface: bool,
    flip_winding: bool,
    /// `xray_opacity` in x-ray mode: the opacity of front faces.
    xray: Option<f64>,
    /// In the lighting space, as the resolve pass has it.
    background: Option<[f64; 3]>,
    opacity: f64,
    srgb: bool,
    /// Scene diagonal: scales the box padding of edge queries.
    diagonal: f64,
    /// Per triangle and edge k (corner k → k+1): the triangle across it when
    /// the shading inputs are continuous there, else [`NO_NEIGHBOUR`].
    neighbours: Vec<[u32; 3]>,
    /// Each triangle's corners in pixel space.
    screen: Vec<[[f64; 2]; 3]>,
}

/// No continuous neighbour across an edge (a boundary, a crease, a colour seam).
const NO_NEIGHBOUR: u32 = u32::MAX;

/// Where a ray meets the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub tri: u32,
    /// Ray parameter: 0 on the near plane, 1 on the far plane.
    pub t: f64,
    /// Barycentric coordinates (weights of the triangle's corners 0, 1, 2).
    pub bary: [f64; 3],
    /// The triangle's wound normal faces away from the viewer.
    pub back: bool,
    /// The point hit, local frame.
    pub point: DVec3,
}

/// What a pixel's footprint holds, by the reference's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footprint {
    /// No sample hits the model.
    Empty,
    /// Every sample hits one continuous surface: triangles joined by edges
    /// across which normals and base colours are continuous.
    Full,
    /// Anything else: a silhouette, an occlusion edge or a crease.
    Edge,
}

/// The supersampled reference image(s) of one scene.
pub struct Supersampled {
    /// One RGBA8 image per lighting asked for (straight alpha, as ours).
    pub images: Vec<Vec<u8>>,
    pub footprint: Vec<Footprint>,
    /// Samples per pixel.
    pub samples: u32,
}

/// A ray prepared for the watertight test: the permutation that makes the
/// largest direction component z, and the shear that maps the ray onto +z.
struct Ray {
    org: DVec3,
    dir: DVec3,
    inv: DVec3,
    k: [usize; 3],
    shear: [f64; 3],
}

impl Ray {
    fn new(org: DVec3, dir: DVec3) -> Ray {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        // Keep the winding of the sheared triangle (Woop et al., §3).
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Ray {
            org,
            dir,
            inv: DVec3::ONE / dir,
            k: [kx, ky, kz],
            shear: [dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]],
        }
    }

    /// Entry parameter of the ray into box [lo, hi] within [0, far].
    fn enter(&self, lo: DVec3, hi: DVec3, far: f64) -> Option<f64> {
        let t0 = (lo - self.org) * self.inv;
        let t1 = (hi - self.org) * self.inv;
        // f64::min/max skip a NaN operand (0 · ∞ on a slab plane): that axis then does not cut.
        let near = t0.min(t1);
        let far_v = t0.max(t1);
        let t_in = near.x.max(near.y).max(near.z).max(0.0);
        let t_out = far_v.x.min(far_v.y).min(far_v.z).min(far);
        (t_in <= t_out).then_some(t_in)
    }

    /// Watertight ray–triangle intersection: (t, barycentrics) or `None`.
    /// The edge functions of a shared edge are exact negatives of each
    /// other, so a ray through an edge hits at least one of its triangles.
    fn intersect(&self, v: &[DVec3; 3], far: f64) -> Option<(f64, [f64; 3])> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.shear;
        let (a, b, c) = (v[0] - self.org, v[1] - self.org, v[2] - self.org);
        let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
        let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
        let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
        // Scaled barycentrics: u weighs corner 0 (the edge b→c), v corner 1, w corner 2.
        let u = cx * by - cy * bx;
        let v_ = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v_ < 0.0 || w < 0.0) && (u > 0.0 || v_ > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v_ + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = u * (sz * a[kz]) + v_ * (sz * b[kz]) + w * (sz * c[kz]);
        let t = t_scaled / det;
        if !(t >= 0.0 && t <= far) {
            return None;
        }
        Some((t, [u / det, v_ / det, w / det]))
    }
}

/// SplitMix64: the jitter of the stratified samples, a pure function of
/// the pixel and the stratum (so the reference image is deterministic).
fn hash(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

fn unit_f64(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// Linear → sRGB-encoded, f64 (IEC 61966-2-1).
fn linear_to_srgb(l: f64) -> f64 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// Distance from `p` to the segment a–b (2-D).
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((px - s * dx).powi(2) + (py - s * dy).powi(2)).sqrt()
}

impl<'a> Reference<'a> {
    /// The scene `config` renders of `mesh`.
    pub fn new(mesh: &'a Mesh, config: &Config) -> Result<Reference<'a>> {
        let (w, h) = (config.width, config.height);
        let camera = camera::resolve(config, mesh, w as f64 / h as f64)?;
        let p = |i: u32| DVec3::from_array(mesh.positions[i as usize].map(f64::from));
        let tris: Vec<[DVec3; 3]> = mesh.indices.iter().map(|t| t.map(p)).collect();
        let bvh = Bvh::new(&tris);
        let (lo, hi) = camera::local_bounds(mesh);
        let space = ColorSpace::of(config);
        let surface = Surface::new(mesh, config)?;
        let neighbours = continuous_neighbours(&surface);
        let xray = (config.mode == RenderMode::XRay).then_some(config.xray_opacity as f64);
        let screen_of = |p: DVec3| {
            let c = camera.view_proj * p.extend(1.0);
            [
                (c.x / c.w * 0.5 + 0.5) * w as f64,
                (0.5 - c.y / c.w * 0.5) * h as f64,
            ]
        };
        let screen = tris.iter().map(|t| t.map(screen_of)).collect();
        Ok(Reference {
            width: w,
            height: h,
            inv_view_proj: camera.view_proj.inverse(),
            lighting: Lighting::new(config, &camera, mesh),
            camera,
            tris,
            bvh,
            surface,
            neighbours,
            screen,
            // X-ray culls nothing, as the PNG does.
            cull_backface: config.cull_backface && xray.is_none(),
            flip_winding: mesh.is_inside_out(),
            xray,
            background: config.background.map(|c| space.color(c).map(f64::from)),
            opacity: config.opacity as f64,
            srgb: config.gamma_correction,
            diagonal: (hi - lo).length(),
        })
    }

    /// The ray through pixel-space point (`x`, `y`) (pixels, y down; pixel
    /// (i, j) spans [i, i+1] × [j, j+1]): from the near plane (t = 0) to the far one (t = 1).
    fn ray(&self, x: f64, y: f64) -> Ray {
        let nx = 2.0 * x / self.width as f64 - 1.0;
        let ny = 1.0 - 2.0 * y / self.height as f64;
        let at = |z: f64| {
            let p = self.inv_view_proj * DVec4::new(nx, ny, z, 1.0);
            p.truncate() / p.w
        };
        let (near, far) = (at(0.0), at(1.0));
        Ray::new(near, far - near)
    }

    /// The wound normal of triangle `t` faces away from the viewer along `dir`.
    fn is_back(&self, t: usize, dir: DVec3) -> bool {
        let [a, b, c] = self.tris[t];
        (b - a).cross(c - a).dot(dir) > 0.0
    }

    /// The closest surface along the ray through (`x`, `y`), culling as the config asks.
    pub fn hit(&self, x: f64, y: f64) -> Option<Hit> {
        let ray = self.ray(x, y);
        let mut best: Option<(u32, f64, [f64; 3])> = None;
        self.bvh.closest(
            |lo, hi, far| ray.enter(lo, hi, far),
            |j| {
                let far = best.map_or(1.0, |b| b.1);
                let id = self.bvh.order()[j as usize];
                let Some((t, bary)) = ray.intersect(&self.tris[id as usize], far) else {
                    return far;
                };
                if self.cull_backface && self.is_back(id as usize, ray.dir) != self.flip_winding {
                    return far;
                }
                // Equal distances (a shared edge): the lower id, whatever the visiting order.
                if best.is_some_and(|b| t == b.1 && id > b.0) {
                    return far;
                }
                best = Some((id, t, bary));
                t
            },
            1.0,
        );
        best.map(|(tri, t, bary)| Hit {
            tri,
            t,
            bary,
            back: self.is_back(tri as usize, ray.dir),
            point: ray.org + ray.dir * t,
        })
    }

    /// What a sample composites through (`x`, `y`): the translucent layers
    /// near to far, and the opaque one (`None`: the background). Without
    /// x-ray: none translucent, the nearest hit opaque. In x-ray: the
    /// opaque layer is the nearest surface whose outside faces away, and
    /// every front face nearer than it is translucent (none when
    /// `xray_opacity` is 0, as the PNG drops them).
    pub fn layers(&self, x: f64, y: f64) -> (SmallVec<[Hit; 8]>, Option<Hit>) {
        let Some(alpha) = self.xray else {
            return (SmallVec::new(), self.hit(x, y));
        };
        let ray = self.ray(x, y);
        let mut all: SmallVec<[Hit; 8]> = SmallVec::new();
        // Beyond the nearest back face nothing shows: prune there.
        let mut opaque_t = 1.0f64;
        self.bvh.closest(
            |lo, hi, far| ray.enter(lo, hi, far),
            |j| {
                let id = self.bvh.order()[j as usize];
                if let Some((t, bary)) = ray.intersect(&self.tris[id as usize], opaque_t) {
                    let back = self.is_back(id as usize, ray.dir);
                    if back != self.flip_winding {
                        opaque_t = opaque_t.min(t);
                    }
                    all.push(Hit {
                        tri: id,
                        t,
                        bary,
                        back,
                        point: ray.org + ray.dir * t,
                    });
                }
                opaque_t
            },
            1.0,
        );
        // Near to far; at equal distance the lower id first.
        all.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.tri.cmp(&b.tri)));
        // A ray through a shared edge may hit both its triangles: one surface, one layer.
        let mut layers: SmallVec<[Hit; 8]> = SmallVec::new();
        for h in all {
            if layers
                .last()
                .is_some_and(|l: &Hit| l.back == h.back && h.t - l.t <= 1e-12)
            {
                continue;
            }
            if h.back != self.flip_winding {
                return (layers, Some(h));
            }
            if alpha > 0.0 {
                layers.push(h);
            }
        }
        (layers, None)
    }

    /// Whether the sample at (`x`, `y`) is covered as the raster's
    /// `raster.tri` has it: by the opaque layer.
    fn covered(&self, x: f64, y: f64) -> bool {
        match self.xray {
            Some(_) => self.layers(x, y).1.is_some(),
            None => self.hit(x, y).is_some(),
        }
    }

    /// The colour (premultiplied, lighting space) and alpha of one sample's
    /// `layers` under `lighting`: the translucent ones over the opaque one, back to front.
    fn composite(
        &self,
        front: &[Hit],
        opaque: Option<&Hit>,
        lighting: &Lighting,
    ) -> ([f64; 3], f64) {
        let (mut c, mut a) = match opaque {
            Some(h) => (self.shade(h, lighting), 1.0),
            None => ([0.0; 3], 0.0),
        };
        let alpha = self.xray.unwrap_or(1.0);
        for h in front.iter().rev() {
            let f = self.shade(h, lighting);
            for ch in 0..3 {
                c[ch] = f[ch] * alpha + c[ch] * (1.0 - alpha);
            }
            a = alpha + a * (1.0 - alpha);
        }
        (c, a)
    }

    /// NDC depth (0 near … 1 far) of a local point, as the raster's depth plane holds it.
    pub fn depth(&self, p: DVec3) -> f64 {
        let c = self.camera.view_proj * p.extend(1.0);
        c.z / c.w
    }

    /// Pixel-space position of a local point.
    fn to_screen(&self, p: DVec3) -> [f64; 2] {
        let c = self.camera.view_proj * p.extend(1.0);
        let (nx, ny) = (c.x / c.w, c.y / c.w);
        [
            (nx * 0.5 + 0.5) * self.width as f64,
            (0.5 - ny * 0.5) * self.height as f64,
        ]
    }

    /// Distance in pixels from (`x`, `y`) to the nearest projected edge of
    /// a triangle the render can show (culled ones excluded), or `limit` if
    /// none is nearer than `limit`. Boxes are culled by the screen
    /// rectangle of their projected corners: with every corner in front of
    /// the eye (the depth range encloses the model) it contains the box's projection.
    pub fn edge_distance(&self, x: f64, y: f64, limit: f64) -> f64 {
        let p = [x, y];
        let dir = self.ray(x, y).dir;
        let pad = self.diagonal * 1e-9;
        let mut best = limit;
        self.bvh.each(
            |lo, hi| {
                let (lo, hi) = (lo - pad, hi + pad);
                let (mut x0, mut y0, mut x1, mut y1) = (
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                );
                for i in 0..8 {
                    let c = DVec3::new(
                        if i & 1 == 0 { lo.x } else { hi.x },
                        if i & 2 == 0 { lo.y } else { hi.y },
                        if i & 4 == 0 { lo.z } else { hi.z },
                    );
                    let [sx, sy] = self.to_screen(c);
                    (x0, y0, x1, y1) = (x0.min(sx), y0.min(sy), x1.max(sx), y1.max(sy));
                }
                x >= x0 - limit && x <= x1 + limit && y >= y0 - limit && y <= y1 + limit
            },
            |id| {
                let t = id as usize;
                if self.cull_backface && self.is_back(t, dir) != self.flip_winding {
                    return;
                }
                let s = self.screen[t];
                for k in 0..3 {
                    best = best.min(segment_distance(p, s[k], s[(k + 1) % 3]));
                }
            },
        );
        best
    }

    /// Coverage at the sample centres of a `factor` × `factor` grid per
    /// pixel (the raster's sample positions), row-major over
    /// (`width`·factor) × (`height`·factor).
    pub fn coverage(&self, factor: u32) -> Vec<bool> {
        let (sw, sh) = (self.width * factor, self.height * factor);
        let f = factor as f64;
        let mut out = vec![false; (sw * sh) as usize];
        out.par_chunks_mut(sw as usize)
            .enumerate()
            .for_each(|(sy, row)| {
                for (sx, c) in row.iter_mut().enumerate() {
                    *c = self.covered((sx as f64 + 0.5) / f, (sy as f64 + 0.5) / f);
                }
            });
        out
    }

    /// The lit colour of a hit under `lighting`, in the lighting space,
    /// clamped to 0..=1 as the resolve pass clamps each sample.
    pub fn shade(&self, hit: &Hit, lighting: &Lighting) -> [f64; 3] {
        let t = hit.tri as usize;
        let s = &self.surface;
        let b = hit.bary;
        let sign = if hit.back { -1.0 } else { 1.0 };
        let mix = |v: [[f64; 3]; 3]| {
            let mut c = [0.0; 3];
            for (j, x) in c.iter_mut().enumerate() {
                *x = v[0][j] * b[0] + v[1][j] * b[1] + v[2][j] * b[2];
            }
            c
        };
        let f64s = |a: [f32; 3]| a.map(f64::from);
        let normal = match &s.smooth {
            Some(cn) => DVec3::from_array(mix(cn.corners[t].map(|c| f64s(cn.normals[c as usize])))),
            None => s.face_normals[t].as_dvec3(),
        };
        let n = (normal * sign).normalize_or_zero();
        let base = match s.corner_colors(t) {
            Some((corners, _)) => mix(corners.map(f64s)),
            None => f64s(lighting.base),
        };
        let v = match lighting.view_dir {
            Some(v) => DVec3::from_array(f64s(v)),
            None => (self.camera.eye - hit.point).normalize_or_zero(),
        };
        // Positions in the lighting's frame are scaled by its `view_scale`.
        let p = (hit.point * lighting.view_scale as f64).as_vec3();
        let material = s.material(t, &lighting.material);
        let c = lighting.light(
            base.map(|x| x as f32),
            p,
            n.as_vec3(),
            v.as_vec3(),
            &material,
        );
        c.map(|x| (x as f64).clamp(0.0, 1.0))
    }

    fn encode(&self, x: f64) -> u8 {
        let x = x.clamp(0.0, 1.0);
        let e = if self.srgb { linear_to_srgb(x) } else { x };
        (e * 255.0).round() as u8
    }

    /// Samples per pixel side `n` (n × n strata, each jittered): the images
    /// under each of `lightings` (one ray per sample serves them all) and
    /// each pixel's footprint. Averages in the lighting space, then applies
    /// opacity and background and encodes, as the resolve pass does.
    pub fn render(&self, lightings: &[&Lighting], n: u32) -> Supersampled {
        let (w, h) = (self.width as usize, self.height as usize);
        let count = lightings.len();
        let mut images = vec![vec![0u8; w * h * 4]; count];
        let mut footprint = vec![Footprint::Empty; w * h];
        // One row of every image and of the footprint at a time.
        let rows: Vec<(Vec<Vec<u8>>, Vec<Footprint>)> = (0..h)
            .into_par_iter()
            .map(|py| {
                let mut pixels = vec![vec![0u8; w * 4]; count];
                let mut prints = vec![Footprint::Empty; w];
                let mut sum = vec![[0.0f64; 3]; count];
                for px in 0..w {
                    sum.iter_mut().for_each(|s| *s = [0.0; 3]);
                    let mut alpha = 0.0f64;
                    let mut covered = 0u32;
                    // Per layer (nearest first, the opaque one last) the
                    // triangles seen, and the samples' layer counts
                    // (translucent, opaque or not) while they all agree.
                    let mut seen: SmallVec<[SmallVec<[u32; 8]>; 2]> = SmallVec::new();
                    let mut shape: Option<(usize, bool)> = None;
                    let mut same_shape = true;
                    for j in 0..n {
                        for i in 0..n {
                            let key = ((py as u64 * w as u64 + px as u64) * n as u64 + j as u64)
                                * n as u64
                                + i as u64;
                            let r = hash(key);
                            let (jx, jy) = (unit_f64(r), unit_f64(hash(r)));
                            let x = px as f64 + (i as f64 + jx) / n as f64;
                            let y = py as f64 + (j as f64 + jy) / n as f64;
                            let (front, opaque) = self.layers(x, y);
                            if front.is_empty() && opaque.is_none() {
                                continue;
                            }
                            covered += 1;
                            let this = (front.len(), opaque.is_some());
                            same_shape &= *shape.get_or_insert(this) == this;
                            for (i, h) in front.iter().chain(opaque.iter()).enumerate() {
                                if seen.len() <= i {
                                    seen.push(SmallVec::new());
                                }
                                if !seen[i].contains(&h.tri) {
                                    seen[i].push(h.tri);
                                }
                            }
                            for (k, l) in lightings.iter().enumerate() {
                                let (c, a) = self.composite(&front, opaque.as_ref(), l);
                                for ch in 0..3 {
                                    sum[k][ch] += c[ch];
                                }
                                if k == 0 {
                                    alpha += a;
                                }
                            }
                        }
                    }
                    prints[px] = if covered == 0 {
                        Footprint::Empty
                    } else if covered < n * n
                        || !same_shape
                        || !seen.iter().all(|s| self.one_surface(s, px, py))
                    {
                        Footprint::Edge
                    } else {
                        Footprint::Full
                    };
                    for k in 0..count {
                        let rgba = self.resolve(sum[k], alpha, n * n);
                        pixels[k][px * 4..px * 4 + 4].copy_from_slice(&rgba);
                    }
                }
                (pixels, prints)
            })
            .collect();
        for (py, (pixels, prints)) in rows.into_iter().enumerate() {
            for k in 0..count {
                images[k][py * w * 4..(py + 1) * w * 4].copy_from_slice(&pixels[k]);
            }
            footprint[py * w..(py + 1) * w].copy_from_slice(&prints);
        }
        Supersampled {
            images,
            footprint,
            samples: n * n,
        }
    }

    /// Box filter, opacity, background and encoding of one pixel: `sum` of
    /// the samples' premultiplied colours and `covered` of their alphas
    /// (without translucent layers: the number of covered samples) out of `total`.
    fn resolve(&self, sum: [f64; 3], covered: f64, total: u32) -> [u8; 4] {
        let k = self.opacity / total as f64;
        let alpha = covered * k;
        match self.background {
            Some(bg) => {
                let mut out = [255u8; 4];
                for ch in 0..3 {
                    out[ch] = self.encode(sum[ch] * k + bg[ch] * (1.0 - alpha));
                }
                out
            }
            None if covered <= 0.0 => [0; 4],
            None => {
                let mut out = [0u8; 4];
                for ch in 0..3 {
                    out[ch] = self.encode(sum[ch] * k / alpha);
                }
                out[3] = (alpha.clamp(0.0, 1.0) * 255.0).round() as u8;
                out
            }
        }
    }

    /// Whether the triangles `seen` in pixel (`px`, `py`) are one
    /// continuous surface: all reached from the first by crossing edges
    /// where the shading inputs are continuous, through triangles that face
    /// the same way, are not culled and overlap the pixel (so the slivers
    /// between two samples count, even when no sample hit them).
    fn one_surface(&self, seen: &[u32], px: usize, py: usize) -> bool {
        if seen.len() <= 1 {
            return true;
        }
        let dir = self.ray(px as f64 + 0.5, py as f64 + 0.5).dir;
        let facing = self.is_back(seen[0] as usize, dir);
        let (x0, y0) = (px as f64, py as f64);
        let overlaps = |t: usize| {
            let s = &self.screen[t];
            let (lo_x, hi_x) = (
                s[0][0].min(s[1][0]).min(s[2][0]),
                s[0][0].max(s[1][0]).max(s[2][0]),
            );
            let (lo_y, hi_y) = (
                s[0][1].min(s[1][1]).min(s[2][1]),
                s[0][1].max(s[1][1]).max(s[2][1]),
            );
            hi_x >= x0 && lo_x <= x0 + 1.0 && hi_y >= y0 && lo_y <= y0 + 1.0
        };
        let mut reached: SmallVec<[u32; 16]> = SmallVec::new();
        reached.push(seen[0]);
        let mut next = 0;
        while next < reached.len() {
            let t = reached[next] as usize;
            next += 1;
            for &nb in &self.neighbours[t] {
                if nb == NO_NEIGHBOUR || reached.contains(&nb) {
                    continue;
                }
                let u = nb as usize;
                let back = self.is_back(u, dir);
                if back != facing
                    || (self.cull_backface && back != self.flip_winding)
                    || !overlaps(u)
                {
                    continue;
                }
                reached.push(nb);
            }
        }
        seen.iter().all(|t| reached.contains(t))
    }
}

/// For each triangle and edge, the triangle across it if the shading inputs
/// (normals, base colours) agree at both ends. Edges are matched by the
/// positions of their ends, so unwelded meshes (one vertex per corner) join too.
fn continuous_neighbours(s: &Surface) -> Vec<[u32; 3]> {
    let key = |t: usize, k: usize| {
        let p = |v: u32| s.positions[v as usize].map(f32::to_bits);
        let (a, b) = (p(s.indices[t][k]), p(s.indices[t][(k + 1) % 3]));
        if a <= b {
            (a, b)
        } else {
            (b, a)
        }
    };
    let mut edges: std::collections::HashMap<([u32; 3], [u32; 3]), SmallVec<[(u32, u8); 2]>> =
        std::collections::HashMap::with_capacity(s.indices.len() * 2);
    for t in 0..s.indices.len() {
        for k in 0..3 {
            edges
                .entry(key(t, k))
                .or_default()
                .push((t as u32, k as u8));
        }
    }
    let mut out = vec![[NO_NEIGHBOUR; 3]; s.indices.len()];
    for list in edges.values() {
        // A manifold edge: exactly two triangles.
        if let [(a, ka), (b, kb)] = list[..] {
            if continuous(s, (a as usize, ka as usize), (b as usize, kb as usize)) {
                out[a as usize][ka as usize] = b;
                out[b as usize][kb as usize] = a;
            }
        }
    }
    out
}

/// Whether shading is continuous across the edge `ka` of triangle `a`,
/// which is edge `kb` of triangle `b` (its ends in the opposite order).
fn continuous(s: &Surface, (a, ka): (usize, usize), (b, kb): (usize, usize)) -> bool {
    let close = |p: [f32; 3], q: [f32; 3]| (0..3).all(|j| (p[j] - q[j]).abs() <= 1e-6);
    // Corner pairs at the two ends: a's corner ka meets b's corner kb + 1 and
    // a's ka + 1 meets b's kb when the windings agree; else the same corners.
    let pos = |t: usize, k: usize| s.positions[s.indices[t][k % 3] as usize];
    let pairs = if pos(a, ka) == pos(b, kb + 1) {
        [(ka, (kb + 1) % 3), ((ka + 1) % 3, kb)]
    } else {
        [(ka, kb), ((ka + 1) % 3, (kb + 1) % 3)]
    };
    let normals = match &s.smooth {
        Some(cn) => pairs.iter().all(|&(i, j)| {
            close(
                cn.normals[cn.corners[a][i] as usize],
                cn.normals[cn.corners[b][j] as usize],
            )
        }),
        None => close(s.face_normals[a].to_array(), s.face_normals[b].to_array()),
    };
    let colours = match (s.corner_colors(a), s.corner_colors(b)) {
        (Some((ca, _)), Some((cb, _))) => pairs.iter().all(|&(i, j)| close(ca[i], cb[j])),
        (None, None) => true,
        _ => false,
    };
    normals && colours
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intersect_returns_the_point_it_hits() {
        let tri = [
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(2.0, 0.0, 1.5),
            DVec3::new(0.0, 3.0, 2.0),
        ];
        let org = DVec3::new(-0.3, 0.2, -1.0);
        let target = tri[0] * 0.2 + tri[1] * 0.3 + tri[2] * 0.5;
        let ray = Ray::new(org, (target - org) * 0.5);
        let (t, b) = ray.intersect(&tri, f64::INFINITY).expect("hits");
        assert!((t - 2.0).abs() < 1e-12, "{t}");
        assert!(
            (b[0] - 0.2).abs() < 1e-12 && (b[1] - 0.3).abs() < 1e-12,
            "{b:?}"
        );
        // Just outside the edge 0–1 (the corner-2 weight slightly negative): a miss.
        let outside = tri[0] * 0.5 + tri[1] * 0.5 - (tri[2] - tri[0]) * 1e-9;
        assert!(Ray::new(org, outside - org)
            .intersect(&tri, f64::INFINITY)
            .is_none());
    }

    /// Two quads facing +z, seen from +z, orthographic: a wide red one in
    /// front, wound towards the viewer, and a tall green one behind, wound
    /// away (its outside faces away: x-ray's opaque layer).
    fn two_quads(xray_opacity: f32) -> (Mesh, Config) {
        let mut b = crate::geometry::MeshBuilder::default();
        b.positions.extend([
            [-1.0, -0.5, 0.5],
            [1.0, -0.5, 0.5],
            [1.0, 0.5, 0.5],
            [-1.0, 0.5, 0.5],
            [-0.5, -1.0, -0.5],
            [0.5, -1.0, -0.5],
            [0.5, 1.0, -0.5],
            [-0.5, 1.0, -0.5],
        ]);
        b.indices
            .extend([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]]);
        b.face_colors = vec![
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut c = Config::default();
        (c.width, c.height) = (32, 32);
        c.camera = [0.0, 0.0, 10.0];
        c.up = [0.0, 1.0, 0.0];
        c.projection = crate::config::Projection::Orthographic;
        c.mode = RenderMode::XRay;
        c.xray_opacity = xray_opacity;
        (b.finish(), c)
    }

    #[test]
    fn xray_composites_the_front_quad_over_the_back_one_in_closed_form() {
        let alpha = 0.3;
        let (mesh, config) = two_quads(alpha as f32);
        let r = Reference::new(&mesh, &config).expect("reference");
        let l = &r.lighting;
        // Both lit with the normal facing the viewer (+z): the back quad's flipped.
        let v = l.view_dir.expect("orthographic");
        let lit = |base: [f32; 3]| {
            l.light(
                base,
                glam::Vec3::ZERO,
                glam::Vec3::Z,
                glam::Vec3::from_array(v),
                &l.material,
            )
            .map(|x| (x as f64).clamp(0.0, 1.0))
        };
        let (red, green) = (lit([1.0, 0.0, 0.0]), lit([0.0, 1.0, 0.0]));
        let bg = r.background.expect("default background");
        let mix = |top: [f64; 3], under: [f64; 3]| {
            [0, 1, 2].map(|k| top[k] * alpha + under[k] * (1.0 - alpha))
        };
        let sup = r.render(&[l], 16);
        let pixel_at = |x: f64, y: f64| {
            let mid = mesh.positions.iter().fold([0.0f64; 3], |a, p| {
                [
                    a[0] + p[0] as f64 / 8.0,
                    a[1] + p[1] as f64 / 8.0,
                    a[2] + p[2] as f64 / 8.0,
                ]
            });
            let [sx, sy] = r.to_screen(DVec3::new(mid[0] + x, mid[1] + y, mid[2]));
            let i = (sy.floor() as usize * 32 + sx.floor() as usize) * 4;
            [sup.images[0][i], sup.images[0][i + 1], sup.images[0][i + 2]]
        };
        let cases = [
            ("both", (0.1, 0.1), mix(red, green)),
            ("front only", (0.8, 0.1), mix(red, bg)),
            ("back only", (0.1, 0.8), green),
        ];
        for (name, (x, y), want) in cases {
            let got = pixel_at(x, y);
            let want = want.map(|c| r.encode(c));
            for k in 0..3 {
                assert!(
                    got[k].abs_diff(want[k]) <= 1,
                    "{name}: got {got:?}, want {want:?}"
                );
            }
        }
        // Where both quads are: red at 30 % over green, not red alone.
        let both = pixel_at(0.1, 0.1);
        assert!(both[1] as i32 - r.encode(red[1]) as i32 > 50, "{both:?}");

        // The layers of the centre ray: the red quad translucent, the green one opaque.
        let [cx, cy] = [16.2, 15.7];
        let (front, opaque) = r.layers(cx, cy);
        assert_eq!(front.iter().map(|h| h.tri / 2).collect::<Vec<_>>(), [0]);
        assert!(!front[0].back);
        let opaque = opaque.expect("opaque layer");
        assert!(opaque.back && opaque.tri / 2 == 1 && opaque.t > front[0].t);
        // Coverage is the opaque layer's, as `raster.tri` has it.
        assert!(r.covered(cx, cy));
        // Beside the green quad: the red one alone, over the background.
        let [fx, fy] = r.to_screen(DVec3::new(0.8, 0.1, 0.5));
        let (front, opaque) = r.layers(fx, fy);
        assert!(front.len() == 1 && opaque.is_none() && !r.covered(fx, fy));

        // xray_opacity 0: the front quad is gone.
        let (mesh0, config0) = two_quads(0.0);
        let r0 = Reference::new(&mesh0, &config0).expect("reference");
        let (front, opaque) = r0.layers(cx, cy);
        assert!(front.is_empty() && opaque.is_some());
    }

    #[test]
    fn a_shared_edge_leaks_no_ray() {
        // Rays aimed exactly at points of the diagonal of a quad, through the
        // quad's two triangles: every one hits at least one of them.
        let q = [
            DVec3::new(-1.0, -1.0, 0.3),
            DVec3::new(1.0, -1.1, 0.1),
            DVec3::new(1.2, 1.0, -0.2),
            DVec3::new(-0.9, 1.0, 0.0),
        ];
        let (t0, t1) = ([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
        let org = DVec3::new(0.1, 0.2, 5.0);
        // Interior points of the edge (its ends are corners of the quad,
        // where a rounded aim may fall outside it).
        for i in 1..1000 {
            let s = i as f64 / 1000.0;
            let p = q[0] + (q[2] - q[0]) * s;
            let ray = Ray::new(org, p - org);
            assert!(
                ray.intersect(&t0, f64::INFINITY).is_some()
                    || ray.intersect(&t1, f64::INFINITY).is_some(),
                "leak at {s}"
            );
        }
    }
}
