//! Measurements of a mesh: bounding box, surface area, volume, centroid.
//!
//! All in world coordinates (the file's own units), computed in f64 with
//! fixed-order sums, so every target gives the same numbers.

use crate::geometry::Mesh;

/// The geometric part of the `get-*-info` dictionary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measurements {
    pub triangles: usize,
    pub vertices: usize,
    pub bbox_min: [f64; 3],
    pub bbox_max: [f64; 3],
    pub bbox_center: [f64; 3],
    /// Half the bounding box's diagonal.
    pub bbox_radius: f64,
    /// Bounding-box dimensions (dx, dy, dz).
    pub size: [f64; 3],
    /// Total triangle area.
    pub surface_area: f64,
    /// |Σ signed tetrahedron volumes|: exact for a closed, consistently wound
    /// mesh, approximate otherwise.
    pub volume: f64,
    /// Centre of mass of the enclosed volume; the area-weighted centre of the
    /// surface when the volume is (nearly) zero, e.g. for an open sheet.
    pub centroid: [f64; 3],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn measure(mesh: &Mesh) -> Measurements {
    let o = mesh.origin;
    // Local (origin-relative) coordinates keep precision; add `o` at the end.
    let local: Vec<[f64; 3]> = mesh.positions.iter().map(|p| p.map(|c| c as f64)).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &local {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if local.is_empty() {
        lo = [0.0; 3];
        hi = [0.0; 3];
    }
    let size = sub(hi, lo);
    let center_local = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];

    let mut area = 0.0;
    let mut area_moment = [0.0f64; 3];
    let mut volume6 = 0.0;
    let mut volume_moment = [0.0f64; 3];
    for t in &mesh.indices {
        let [a, b, c] = t.map(|i| local[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let twice_area = dot(n, n).sqrt();
        area += 0.5 * twice_area;
        // Tetrahedron (0, a, b, c): six times its signed volume; its centroid
        // is (a + b + c) / 4.
        let v6 = dot(a, cross(b, c));
        volume6 += v6;
        for k in 0..3 {
            let s = a[k] + b[k] + c[k];
            area_moment[k] += 0.5 * twice_area * s / 3.0;
            volume_moment[k] += v6 * s / 4.0;
        }
    }
    let volume = volume6 / 6.0;
    let diagonal = dot(size, size).sqrt();
    // "Nearly zero": under a millionth of the bounding box's volume scale.
    let centroid_local = if volume6.abs() > 1e-6 * diagonal * diagonal * diagonal && volume6 != 0.0
    {
        volume_moment.map(|m| m / volume6)
    } else if area > 0.0 {
        area_moment.map(|m| m / area)
    } else {
        center_local
    };
    let world = |p: [f64; 3]| [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
    Measurements {
        triangles: mesh.indices.len(),
        vertices: mesh.positions.len(),
        bbox_min: world(lo),
        bbox_max: world(hi),
        bbox_center: world(center_local),
        bbox_radius: 0.5 * diagonal,
        size,
        surface_area: area,
        volume: volume.abs(),
        centroid: world(centroid_local),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    /// The unit cube [0,1]³ shifted by `at`, 12 outward-facing triangles.
    fn cube(at: [f64; 3]) -> Mesh {
        MeshBuilder::cuboid(at, [at[0] + 1.0, at[1] + 1.0, at[2] + 1.0]).finish()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn unit_cube() {
        let m = measure(&cube([0.0; 3]));
        assert_eq!((m.triangles, m.vertices), (12, 8));
        assert!(close(m.surface_area, 6.0, 1e-12));
        assert!(close(m.volume, 1.0, 1e-12));
        assert_eq!(m.centroid, [0.5; 3]);
        assert_eq!(
            (m.bbox_min, m.bbox_max, m.size),
            ([0.0; 3], [1.0; 3], [1.0; 3])
        );
        assert!(close(m.bbox_radius, 0.75f64.sqrt(), 1e-12));
    }

    #[test]
    fn far_cube_measures_like_a_near_one() {
        let m = measure(&cube([1e7, -3e6, 2e5]));
        assert!(close(m.volume, 1.0, 1e-9));
        assert!(close(m.surface_area, 6.0, 1e-9));
        assert_eq!(m.centroid, [1e7 + 0.5, -3e6 + 0.5, 2e5 + 0.5]);
    }

    #[test]
    fn open_sheet_falls_back_to_area_centroid() {
        let b = MeshBuilder {
            positions: vec![
                [0.0, 0.0, 5.0],
                [2.0, 0.0, 5.0],
                [2.0, 2.0, 5.0],
                [0.0, 2.0, 5.0],
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        };
        let m = measure(&b.finish());
        assert!(close(m.volume, 0.0, 1e-12));
        assert!(close(m.surface_area, 4.0, 1e-12));
        assert_eq!(m.centroid, [1.0, 1.0, 5.0]);
        assert_eq!(measure(&Mesh::default()), Measurements::default());
    }

    #[test]
    fn bunny_matches_the_reference() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/bunny.obj");
        let Ok(bytes) = std::fs::read(path) else {
            return;
        };
        let m =
            measure(&crate::io::load(crate::io::ModelFormat::Obj, &bytes).expect("bunny loads"));
        let r4 = |x: f64| (x * 1e4).round() / 1e4;
        // The reference's bunny is another export (6598 triangles): its
        // centre and radius agree with ours to the printed precision, its
        // box corners differ by up to 3e-4 (min -0.0945/0.0332/-0.0614,
        // max 0.0609/0.1871/0.0584, size 0.1555/0.1539/0.1199).
        assert_eq!(m.triangles, 4968);
        assert_eq!(m.vertices, 2503);
        assert_eq!(m.bbox_center.map(r4), [-0.0168, 0.1102, -0.0015]);
        assert_eq!(r4(m.bbox_radius), 0.1247);
        assert_eq!(m.bbox_min.map(r4), [-0.0944, 0.0333, -0.0617]);
        assert_eq!(m.bbox_max.map(r4), [0.0608, 0.187, 0.0587]);
        assert_eq!(m.size.map(r4), [0.1552, 0.1537, 0.1204]);
        let reference = ([-0.0945, 0.0332, -0.0614], [0.0609, 0.1871, 0.0584]);
        for k in 0..3 {
            assert!(
                (m.bbox_min[k] - reference.0[k]).abs() < 4e-4
                    && (m.bbox_max[k] - reference.1[k]).abs() < 4e-4
            );
        }
        eprintln!("bunny: {m:?}");
    }
}
