//! Vertex normals: angle-weighted averages of face normals, split at a crease angle.
//!
//! Each triangle corner gets the angle-weighted mean of the normals of the
//! faces around its vertex that lie within the crease angle of the corner's
//! own face, so a cube stays crisp while a scanned surface becomes smooth.
//! Corners that end up with the same normal share one entry.

use glam::Vec3;

use super::Mesh;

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
    mesh.indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3::from_array(mesh.positions[i as usize]).as_dvec3());
            (b - a).cross(c - a).normalize_or_zero().as_vec3()
        })
        .collect()
}

/// acos to within 7e-5 rad (Abramowitz & Stegun 4.4.45), plain arithmetic:
/// a corner's weight needs no more, and `libm::acosf` made up most of
/// the normals' cost on a 1M-triangle mesh (perf, native).
#[inline]
fn acos_approx(x: f32) -> f32 {
    let a = x.abs();
    let r =
        (1.0 - a).sqrt() * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261 - a * 0.018_729_3)));
    if x >= 0.0 {
        r
    } else {
        std::f32::consts::PI - r
    }
}

/// Smooth normals split at `crease_degrees`.
pub fn corner_normals(mesh: &Mesh, crease_degrees: f32) -> CornerNormals {
    let nv = mesh.positions.len();
    let faces = &mesh.indices;
    let fnorm = face_normals(mesh);

    // Vertex → incident (face, corner) lists in CSR form.
    let mut start = vec![0u32; nv + 1];
    for t in faces {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut incident = vec![0u32; faces.len() * 3];
    for (f, t) in faces.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            incident[fill[v as usize] as usize] = (f * 3 + k) as u32;
            fill[v as usize] += 1;
        }
    }

    // Corner angle weights, from each face's three unit edge vectors (three
    // square roots a face instead of six).
    let mut weight = vec![0f32; faces.len() * 3];
    for (f, t) in faces.iter().enumerate() {
        let [a, b, c] = t.map(|i| Vec3::from_array(mesh.positions[i as usize]));
        let (ab, bc, ca) = (
            (b - a).normalize_or_zero(),
            (c - b).normalize_or_zero(),
            (a - c).normalize_or_zero(),
        );
        // The angle at a corner is between the two edges leaving it.
        weight[f * 3] = acos_approx((-ca).dot(ab).clamp(-1.0, 1.0));
        weight[f * 3 + 1] = acos_approx((-ab).dot(bc).clamp(-1.0, 1.0));
        weight[f * 3 + 2] = acos_approx((-bc).dot(ca).clamp(-1.0, 1.0));
    }

    let cos_crease = libm::cosf(crease_degrees.to_radians());
    // If every face around a vertex is within half the crease angle of one
    // of them, any two are within the crease angle of each other (angles
    // obey the triangle inequality), so all its corners share one normal:
    // O(degree) instead of O(degree²). Took corner normals on the bunny from
    // 7.7 M to 2.5 M native instructions (callgrind).
    let cos_half = libm::cosf(crease_degrees.to_radians() * 0.5);
    let mut out = CornerNormals {
        normals: Vec::with_capacity(nv),
        corners: vec![[0; 3]; faces.len()],
    };
    // Per vertex, the normals emitted so far (dedupe within the vertex).
    let mut local: Vec<(Vec3, u32)> = Vec::new();
    for v in 0..nv {
        local.clear();
        let around = &incident[start[v] as usize..start[v + 1] as usize];
        if let Some(&c0) = around.first() {
            let n0 = fnorm[(c0 / 3) as usize];
            if around
                .iter()
                .all(|&c| n0.dot(fnorm[(c / 3) as usize]) >= cos_half)
            {
                let sum: Vec3 = around
                    .iter()
                    .map(|&c| fnorm[(c / 3) as usize] * weight[c as usize])
                    .sum();
                let id = out.normals.len() as u32;
                out.normals
                    .push(sum.try_normalize().unwrap_or(n0).to_array());
                for &c in around {
                    out.corners[(c / 3) as usize][(c % 3) as usize] = id;
                }
                continue;
            }
        }
        for &c in around {
            let f = (c / 3) as usize;
            let nf = fnorm[f];
            let mut sum = Vec3::ZERO;
            for &d in around {
                let g = (d / 3) as usize;
                if nf.dot(fnorm[g]) >= cos_crease {
                    sum += fnorm[g] * weight[d as usize];
                }
            }
            let n = sum.try_normalize().unwrap_or(nf);
            let id = match local
                .iter()
                .find(|(m, _)| (*m - n).length_squared() < 1e-12)
            {
                Some(&(_, id)) => id,
                None => {
                    let id = out.normals.len() as u32;
                    out.normals.push(n.to_array());
                    local.push((n, id));
                    id
                }
            };
            out.corners[f][(c % 3) as usize] = id;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    /// A closed unit cube, 12 triangles, counter-clockwise seen from outside.
    pub(crate) fn cube() -> Mesh {
        MeshBuilder::cuboid([0.0; 3], [1.0; 3]).finish()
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
