//! Vertex normals: angle-weighted averages of face normals, split at a crease angle.
//!
//! Each triangle corner gets the angle-weighted mean of the normals of the
//! faces around its vertex that lie within the crease angle of the corner's
//! own face, so a cube stays crisp while a scanned surface becomes smooth.
//! Corners that end up with the same normal share one entry.

use glam::Vec3;

use super::Mesh;
use crate::simd::{self, F4};

/// The default crease angle: faces meeting at a sharper angle keep a hard edge.
pub const CREASE_DEGREES: f32 = 60.0;

/// Normals and, per triangle, the index of each corner's normal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CornerNormals {
    pub normals: Vec<[f32; 3]>,
    pub corners: Vec<[u32; 3]>,
}

/// Unit face normals (counter-clockwise winding); zero for degenerate faces.
///
/// The cross product is taken in f64: its squared length goes as the
/// fourth power of the triangle's size, which leaves f32's range (and the
/// normal becomes zero, the face unlit) for edges under about 1e-11 or over
/// about 4e9 units.
pub fn face_normals(mesh: &Mesh) -> Vec<Vec3> {
    face_normals_and_volume(mesh).0
}

/// [`face_normals`] and the signed volume the faces enclose (the sum of
/// a·((b − a) × (c − a)) / 6, equal to [`super::orient::signed_volume`]'s
/// a·(b × c) / 6 up to rounding) from the same cross products: the
/// orientation test costs 6 more operations a face instead of a pass of
/// its own (bunny first call 25.66 → 25.46 M wasm fuel).
pub fn face_normals_and_volume(mesh: &Mesh) -> (Vec<Vec3>, f64) {
    let mut six_volume = 0.0;
    let normals = mesh
        .indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3::from_array(mesh.positions[i as usize]).as_dvec3());
            let cross = (b - a).cross(c - a);
            six_volume += a.dot(cross);
            cross.normalize_or_zero().as_vec3()
        })
        .collect();
    (normals, six_volume / 6.0)
}

/// The angles at the three corners of four triangles at once, a triangle
/// a lane: `p[k]` is corner k's position (x, y, z), the result's `[k]` its
/// angle. Per corner: the unit edges leaving and arriving (glam's
/// `normalize_or_zero`: zero for a zero edge), the cosine between them, and
/// acos to within 7e-5 rad (Abramowitz & Stegun 4.4.45) in plain arithmetic
/// (`libm::acosf` made up most of the normals' cost on a 1M-triangle mesh,
/// perf, native). A corner's weight needs no more. The same bits as the
/// scalar formulas (tested against them). The corner weights cost 225 wasm
/// fuel a face in scalars, 142 with a corner a lane (one triangle at a
/// time, its corners rotated by `i8x16.shuffle`, one fuel but about 150
/// host instructions in wasmi); a triangle a lane, with the sums:
/// bunny first call 20.49 → 20.43 M wasm fuel, 464 → 457 M host
/// instructions (valgrind), same normals.
#[inline(always)]
fn corner_angles4(p: [[F4; 3]; 3]) -> [F4; 3] {
    // The edge leaving corner k (ab, bc, ca); the one arriving there is the
    // edge leaving the corner before.
    let leave = simd::each3(|k| simd::unit(simd::each3(|a| p[(k + 1) % 3][a].sub(p[k][a]))));
    simd::each3(|k| {
        // The angle's cosine is −(arrive · leave), clamped to [−1, 1].
        let d = simd::dot(leave[(k + 2) % 3], leave[k]);
        let x = d.abs().min(F4::splat(1.0));
        let poly = F4::splat(1.570_728_8).add(
            x.mul(
                F4::splat(-0.212_114_4)
                    .add(x.mul(F4::splat(0.074_261).sub(x.mul(F4::splat(0.018_729_3))))),
            ),
        );
        let r = F4::splat(1.0).sub(x).sqrt().mul(poly);
        d.le(F4::zero())
            .select_f(r, F4::splat(std::f32::consts::PI).sub(r))
    })
}

/// Each face's three corner angles ([`corner_angles4`], four faces at a
/// time; the last lanes of a short last group repeat its last face), in
/// groups of four faces, corner by corner (read them with [`weight_of`]),
/// and each vertex's sum of its faces' normals so weighted, added in face
/// order. (Face by face, corner after corner, the angles' lanes cost 44
/// fuel a face to lay out.)
fn corner_weights(mesh: &Mesh, fnorm: &[Vec3]) -> (Vec<f32>, Vec<Vec3>) {
    let faces = &mesh.indices;
    let pos = &mesh.positions;
    let mut weight = vec![0f32; faces.len().div_ceil(4) * 12];
    let mut whole = vec![Vec3::ZERO; pos.len()];
    for ((group, w), normals) in faces
        .chunks(4)
        .zip(weight.chunks_exact_mut(12))
        .zip(fnorm.chunks(4))
    {
        let face = |j: usize| group[j.min(group.len() - 1)];
        let (t0, t1, t2, t3) = (face(0), face(1), face(2), face(3));
        let at = |k: usize, a: usize| {
            let c = |t: [u32; 3]| pos[t[k] as usize][a];
            F4::new(c(t0), c(t1), c(t2), c(t3))
        };
        let angles = corner_angles4(simd::each3(|k| simd::each3(|a| at(k, a))));
        for (k, w) in w.chunks_exact_mut(4).enumerate() {
            if let Ok(w) = <&mut [f32; 4]>::try_from(w) {
                angles[k].store(w);
            }
        }
        let lanes = angles.map(F4::lanes);
        for (j, (t, &n)) in group.iter().zip(normals).enumerate() {
            for (k, &v) in t.iter().enumerate() {
                whole[v as usize] += n * lanes[k][j];
            }
        }
    }
    (weight, whole)
}

/// Corner `c`'s weight (face `c / 3`, corner `c % 3`) in [`corner_weights`]'s layout.
#[inline(always)]
fn weight_of(weight: &[f32], c: usize) -> f32 {
    let (f, k) = (c / 3, c % 3);
    weight[f / 4 * 12 + k * 4 + f % 4]
}

/// Smooth normals split at `crease_degrees`.
///
/// A corner's normal is the sum of `weight · normal` over the faces around
/// its vertex within the crease angle of the corner's own face, in face
/// order, normalised (the face's own normal if the sum is zero), one entry
/// per distinct normal of a vertex, in vertex order.
pub fn corner_normals(mesh: &Mesh, crease_degrees: f32) -> CornerNormals {
    let nv = mesh.positions.len();
    let faces = &mesh.indices;
    let fnorm = mesh.face_normals();
    let cos_crease = libm::cosf(crease_degrees.to_radians());
    let cos_half = libm::cosf(crease_degrees.to_radians() * 0.5);

    // Corner angle weights, from each face's three unit edge vectors (three
    // square roots a face instead of six), and each vertex's sum of
    // weighted face normals over all its faces, added in face order.
    let (weight, whole) = corner_weights(mesh, &fnorm);

    // If every face around a vertex is within half the crease angle of its
    // mean normal, any two are within the crease angle of each other
    // (angles obey the triangle inequality), so every corner's sum is the
    // whole one and all share its normal: O(degree), one pass over the
    // faces, no incidence lists. The mean rather than the first face's
    // normal as the centre, and the scatter over faces rather than a walk
    // of each vertex's faces: bunny 500² corner normals 3.9 → 2.9 M fuel
    // (weights 1.1, this test 0.4, the other vertices' lists 0.3 and
    // normals 0.8 — 11% of the bunny's vertices —, the ids 0.2),
    // output identical.
    let mean: Vec<Option<Vec3>> = whole.iter().map(|s| s.try_normalize()).collect();
    let mut shared: Vec<bool> = mean.iter().map(Option::is_some).collect();
    for (t, &n) in faces.iter().zip(fnorm.iter()) {
        for &v in t {
            let v = v as usize;
            if let Some(m) = mean[v] {
                shared[v] &= m.dot(n) >= cos_half;
            }
        }
    }

    // The other vertices: their incident (face, corner) lists in CSR form.
    let mut start = vec![0u32; nv + 1];
    for t in faces {
        for &v in t {
            if !shared[v as usize] {
                start[v as usize + 1] += 1;
            }
        }
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut incident = vec![0u32; start[nv] as usize];
    for (f, t) in faces.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            if !shared[v as usize] {
                incident[fill[v as usize] as usize] = (f * 3 + k) as u32;
                fill[v as usize] += 1;
            }
        }
    }

    let mut out = CornerNormals {
        normals: Vec::with_capacity(nv),
        corners: vec![[0; 3]; faces.len()],
    };
    // The id of a shared vertex's normal.
    let mut id_of = vec![0u32; nv];
    let mut ring = Ring {
        incident: &incident,
        start: &start,
        fnorm: &fnorm,
        weight: &weight,
        whole: &whole,
        cos_half,
        cos_crease,
        faces: Vec::new(),
        local: Vec::new(),
    };
    // The other vertices through an opaque call: inlined, their code sat
    // in a block of this loop that wasmi charged every vertex for (bunny
    // `Surface::new` 2.43 → 2.21 M fuel).
    let split = std::hint::black_box(Ring::split as fn(&mut _, _, &mut _));
    for v in 0..nv {
        if let (true, Some(m)) = (shared[v], mean[v]) {
            id_of[v] = out.normals.len() as u32;
            out.normals.push(m.to_array());
        } else {
            split(&mut ring, v, &mut out);
        }
    }
    for (t, ids) in faces.iter().zip(out.corners.iter_mut()) {
        for (&v, id) in t.iter().zip(ids) {
            if shared[v as usize] {
                *id = id_of[v as usize];
            }
        }
    }
    out
}

/// What [`corner_normals`] knows of the vertices whose faces are not all
/// within half the crease angle of their mean normal.
struct Ring<'a> {
    /// Per vertex, its (face, corner) entries `incident[start[v]..start[v + 1]]`.
    incident: &'a [u32],
    start: &'a [u32],
    fnorm: &'a [Vec3],
    weight: &'a [f32],
    whole: &'a [Vec3],
    cos_half: f32,
    cos_crease: f32,
    /// The vertex's faces' normals and angle-weighted normals in the order
    /// of `incident`, gathered once for the tests and sums below.
    faces: Vec<(Vec3, Vec3)>,
    /// The normals the vertex has emitted so far (dedupe within the vertex).
    local: Vec<(Vec3, u32)>,
}

impl Ring<'_> {
    /// Vertex `v`'s corner normals, appended to `out.normals` and set in
    /// `out.corners`.
    fn split(&mut self, v: usize, out: &mut CornerNormals) {
        let around = &self.incident[self.start[v] as usize..self.start[v + 1] as usize];
        self.faces.clear();
        self.faces.extend(around.iter().map(|&c| {
            let n = self.fnorm[(c / 3) as usize];
            (n, n * weight_of(self.weight, c as usize))
        }));
        let Some(&(n0, _)) = self.faces.first() else {
            return;
        };
        let one_normal = if self.faces.iter().all(|&(n, _)| n0.dot(n) >= self.cos_half) {
            // As above with the first face as the centre; `whole[v]` does
            // not normalise (zero weights), and its normal is that face's.
            Some(self.whole[v].try_normalize().unwrap_or(n0))
        } else if self.faces.iter().enumerate().all(|(i, &(n, _))| {
            self.faces[i..]
                .iter()
                .all(|&(m, _)| n.dot(m) >= self.cos_crease)
        }) {
            // Every pair of faces within the crease angle (each face with
            // itself too: a degenerate one has a zero normal): each
            // corner's sum below would be the whole one, so one normal.
            self.whole[v].try_normalize()
        } else {
            None
        };
        if let Some(n) = one_normal {
            let id = out.normals.len() as u32;
            out.normals.push(n.to_array());
            for &c in around {
                out.corners[(c / 3) as usize][(c % 3) as usize] = id;
            }
            return;
        }
        self.local.clear();
        for (&c, &(nf, _)) in around.iter().zip(&self.faces) {
            let mut sum = Vec3::ZERO;
            for &(m, w) in &self.faces {
                if nf.dot(m) >= self.cos_crease {
                    sum += w;
                }
            }
            let n = sum.try_normalize().unwrap_or(nf);
            let id = match self
                .local
                .iter()
                .find(|(m, _)| (*m - n).length_squared() < 1e-12)
            {
                Some(&(_, id)) => id,
                None => {
                    let id = out.normals.len() as u32;
                    out.normals.push(n.to_array());
                    self.local.push((n, id));
                    id
                }
            };
            out.corners[(c / 3) as usize][(c % 3) as usize] = id;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    /// A closed unit cube, 12 triangles, counter-clockwise seen from outside.
    pub(crate) fn cube() -> Mesh {
        MeshBuilder::cuboid([0.0; 3], [1.0; 3]).finish()
    }

    /// The corner angles as scalars, one corner at a time: what
    /// [`corner_angles`] computes in lanes.
    /// The scalar acos of [`corner_angles`].
    fn acos_approx(x: f32) -> f32 {
        let a = x.abs();
        let r = (1.0 - a).sqrt()
            * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261 - a * 0.018_729_3)));
        if x >= 0.0 {
            r
        } else {
            std::f32::consts::PI - r
        }
    }

    fn corner_angles_scalar(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [f32; 3] {
        let acos = acos_approx;
        let [a, b, c] = [a, b, c].map(Vec3::from_array);
        let (ab, bc, ca) = (
            (b - a).normalize_or_zero(),
            (c - b).normalize_or_zero(),
            (a - c).normalize_or_zero(),
        );
        [
            acos((-ca).dot(ab).clamp(-1.0, 1.0)),
            acos((-ab).dot(bc).clamp(-1.0, 1.0)),
            acos((-bc).dot(ca).clamp(-1.0, 1.0)),
        ]
    }

    #[test]
    fn corner_angles_in_lanes_are_the_scalar_bits() {
        let mut words = crate::testing::xorshift(0x2545_f491_4f6c_dd1d);
        let mut next = || (words() >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0;
        let mut cases = vec![
            // Degenerate: a repeated corner, all three equal, collinear.
            [[0.0; 3], [0.0; 3], [1.0, 2.0, 3.0]],
            [[1.0; 3], [1.0; 3], [1.0; 3]],
            [[0.0; 3], [1.0, 1.0, 0.0], [2.0, 2.0, 0.0]],
            // Right, obtuse, tiny and huge triangles.
            [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[0.0; 3], [1.0, 0.0, 0.0], [-5.0, 0.1, 0.0]],
            [[0.0; 3], [1e-20, 0.0, 0.0], [0.0, 1e-20, 0.0]],
            [[-1e37, 0.0, 0.0], [1e37, 0.0, 0.0], [0.0, 1e37, 3e36]],
        ];
        for _ in 0..20_000 {
            let scale = 10f32.powi((next() * 8.0) as i32);
            cases.push([0, 1, 2].map(|_| [next() * scale, next() * scale, next() * scale]));
        }
        // As a mesh of separate triangles (an odd count: a short last
        // group of four), their weights against the scalar formulas.
        cases.pop();
        let mut b = MeshBuilder::default();
        for (i, t) in cases.iter().enumerate() {
            b.positions.extend(t.map(|p| p.map(f64::from)));
            let v = 3 * i as u32;
            b.indices.push([v, v + 1, v + 2]);
        }
        let mut mesh = b.finish();
        // Undo the recentring: the positions are the cases' own.
        mesh.positions = cases.iter().flatten().copied().collect();
        assert_eq!(mesh.indices.len() % 4, 2);
        let (weights, _) = corner_weights(&mesh, &mesh.face_normals());
        for (i, [a, b, c]) in cases.iter().enumerate() {
            let lanes = [0, 1, 2].map(|k| weight_of(&weights, 3 * i + k));
            let scalar = corner_angles_scalar(*a, *b, *c);
            assert_eq!(
                lanes.map(f32::to_bits),
                scalar.map(f32::to_bits),
                "{a:?} {b:?} {c:?}: {lanes:?} against {scalar:?}"
            );
        }
    }

    #[test]
    fn face_normals_of_tiny_and_huge_triangles_are_unit() {
        // Edges of 1e-13 and 1e13 units: in f32 the cross product's squared
        // length underflows to 0 or overflows to infinity.
        for size in [1e-13, 1.0, 1e13] {
            let mut b = MeshBuilder::default();
            b.positions = vec![[0.0; 3], [size, 0.0, 0.0], [0.0, size, 0.0]];
            b.indices = vec![[0, 1, 2]];
            let n = face_normals(&b.finish());
            assert!((n[0] - Vec3::Z).length() < 1e-6, "size {size}: {}", n[0]);
        }
    }

    #[test]
    fn the_angle_weights_follow_acos() {
        for i in -100..=100 {
            let x = i as f32 / 100.0;
            assert!((acos_approx(x) - x.acos()).abs() < 1e-4, "{x}");
        }
    }

    /// The definition, corner by corner over each vertex's faces in face
    /// order, with no shortcut.
    fn by_definition(mesh: &Mesh, crease_degrees: f32) -> CornerNormals {
        let fnorm = face_normals(mesh);
        let cos_crease = libm::cosf(crease_degrees.to_radians());
        let w = |f: usize, k: usize| {
            let p = |k: usize| Vec3::from_array(mesh.positions[mesh.indices[f][k % 3] as usize]);
            let (to_next, to_prev) = (
                (p(k + 1) - p(k)).normalize_or_zero(),
                (p(k) - p(k + 2)).normalize_or_zero(),
            );
            acos_approx((-to_prev).dot(to_next).clamp(-1.0, 1.0))
        };
        let mut out = CornerNormals {
            normals: Vec::new(),
            corners: vec![[0; 3]; mesh.indices.len()],
        };
        for v in 0..mesh.positions.len() as u32 {
            let around: Vec<(usize, usize)> = (0..mesh.indices.len())
                .flat_map(|f| (0..3).map(move |k| (f, k)))
                .filter(|&(f, k)| mesh.indices[f][k] == v)
                .collect();
            let mut local: Vec<(Vec3, u32)> = Vec::new();
            for &(f, k) in &around {
                let mut sum = Vec3::ZERO;
                for &(g, j) in &around {
                    if fnorm[f].dot(fnorm[g]) >= cos_crease {
                        sum += fnorm[g] * w(g, j);
                    }
                }
                let n = sum.try_normalize().unwrap_or(fnorm[f]);
                out.corners[f][k] = match local
                    .iter()
                    .find(|(m, _)| (*m - n).length_squared() < 1e-12)
                {
                    Some(&(_, id)) => id,
                    None => {
                        out.normals.push(n.to_array());
                        local.push((n, out.normals.len() as u32 - 1));
                        out.normals.len() as u32 - 1
                    }
                };
            }
        }
        out
    }

    #[test]
    fn the_shortcuts_give_the_definitions_normals_bit_for_bit() {
        let bunny = format!("{}/../shared/models/bunny.obj", env!("CARGO_MANIFEST_DIR"));
        let bunny =
            crate::io::load(crate::ModelFormat::Obj, &std::fs::read(bunny).unwrap()).unwrap();
        // A bumpy grid: vertices of every kind (shared, creased, degenerate
        // faces from repeated indices).
        let mut b = MeshBuilder::default();
        let n = 12;
        for i in 0..n {
            for j in 0..n {
                let h = ((i * 7 + j * 13) % 5) as f64 * 0.3 * ((i + j) % 3) as f64;
                b.positions.push([i as f64, j as f64, h]);
            }
        }
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                let v = (i * n + j) as u32;
                b.indices.push([v, v + 1, v + n as u32 + 1]);
                b.indices.push([v, v + n as u32 + 1, v + n as u32]);
            }
        }
        b.indices.push([0, 0, 1]);
        let grid = b.finish();
        for (name, mesh) in [("cube", cube()), ("bunny", bunny), ("grid", grid)] {
            for crease in [10.0, 30.0, CREASE_DEGREES, 90.0, 180.0] {
                let (got, want) = (corner_normals(&mesh, crease), by_definition(&mesh, crease));
                assert_eq!(got.corners, want.corners, "{name}, {crease}°");
                let bits = |n: &CornerNormals| -> Vec<[u32; 3]> {
                    n.normals.iter().map(|v| v.map(f32::to_bits)).collect()
                };
                assert_eq!(bits(&got), bits(&want), "{name}, {crease}°");
            }
        }
    }

    #[test]
    fn a_cube_keeps_its_faces_flat() {
        let m = cube();
        let n = corner_normals(&m, CREASE_DEGREES);
        assert_eq!(n.normals.len(), 24, "each of 8 vertices has 3 face normals");
        let fnorm = face_normals(&m);
        for (f, c) in n.corners.iter().enumerate() {
            for &i in c {
                assert!((Vec3::from_array(n.normals[i as usize]) - fnorm[f]).length() < 1e-6);
            }
        }
    }

    #[test]
    fn a_large_crease_angle_smooths_the_cube_corners() {
        let m = cube();
        let n = corner_normals(&m, 180.0);
        assert_eq!(n.normals.len(), 8);
        for v in &n.normals {
            let v = Vec3::from_array(*v);
            assert!((v.abs() - Vec3::splat(1.0 / 3f32.sqrt())).length() < 1e-4);
        }
    }
}
