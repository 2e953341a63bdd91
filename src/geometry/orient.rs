//! Orientation: whether a closed mesh is wound inside out (faces pointing inwards).
//!
//! Many files (the reference's own `cube.stl` among them) list every facet
//! clockwise seen from outside. With back-face culling such a model would
//! show its inside, so the renderer reads the winding from the sign of the
//! enclosed volume and flips its notion of "front" for the whole mesh.

use super::Mesh;

/// Σ signed tetrahedron volumes (origin-relative, f64): positive when the
/// faces are counter-clockwise seen from outside.
pub fn signed_volume(mesh: &Mesh) -> f64 {
    let p = |i: u32| mesh.positions[i as usize].map(|c| c as f64);
    mesh.indices
        .iter()
        .map(|t| {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let cross = [
                b[1] * c[2] - b[2] * c[1],
                b[2] * c[0] - b[0] * c[2],
                b[0] * c[1] - b[1] * c[0],
            ];
            (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0
        })
        .sum()
}

/// Whether the mesh encloses a clearly negative volume: inside out. An open
/// sheet (volume near zero next to its bounding box) is never flipped.
pub fn is_inside_out(mesh: &Mesh) -> bool {
    encloses_negative(mesh, signed_volume(mesh))
}

/// Whether `volume`, the signed volume `mesh` encloses, is clearly
/// negative next to its bounding box: [`is_inside_out`].
pub fn encloses_negative(mesh: &Mesh, volume: f64) -> bool {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] as f64);
            hi[k] = hi[k].max(p[k] as f64);
        }
    }
    let diag2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
    let scale = diag2.sqrt().powi(3);
    scale > 0.0 && volume < -1e-3 * scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    fn tetra(flip: bool) -> Mesh {
        let mut b = MeshBuilder::default();
        b.positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        b.indices = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        if flip {
            for t in &mut b.indices {
                t.swap(1, 2);
            }
        }
        b.finish()
    }

    #[test]
    fn outward_tetrahedron_has_positive_volume() {
        assert!((signed_volume(&tetra(false)) - 1.0 / 6.0).abs() < 1e-7);
        assert!(!is_inside_out(&tetra(false)));
        assert!(is_inside_out(&tetra(true)));
    }

    #[test]
    fn the_mesh_caches_both_answers_in_either_order() {
        for flip in [false, true] {
            let first_normals = tetra(flip);
            let normals = first_normals.face_normals();
            assert_eq!(
                *normals,
                crate::geometry::normals::face_normals(&first_normals)
            );
            assert_eq!(first_normals.is_inside_out(), flip);
            let first_orientation = tetra(flip);
            assert_eq!(first_orientation.is_inside_out(), flip);
            assert_eq!(first_orientation.face_normals(), normals);
        }
        let (_, volume) = crate::geometry::normals::face_normals_and_volume(&tetra(true));
        assert!((volume + 1.0 / 6.0).abs() < 1e-12, "{volume}");
    }

    #[test]
    fn open_sheets_are_left_alone() {
        let mut b = MeshBuilder::default();
        b.positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        b.indices = vec![[0, 2, 1]];
        assert!(!is_inside_out(&b.finish()));
    }
}
