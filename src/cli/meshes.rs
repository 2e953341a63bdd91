//! Meshes made in code: the unit cube `plan` uses without a model, and the benchmark's million-triangle torus.

use maquette::geometry::{Mesh, MeshBuilder};

/// A unit cube centred on the origin, faces wound counter-clockwise from outside.
pub fn cube() -> Mesh {
    MeshBuilder::cuboid([-0.5; 3], [0.5; 3]).finish()
}

/// A binary STL of a torus around z (major radius 1, minor 0.35) with
/// `around × across × 2` triangles, wound outwards.
pub fn torus_stl(around: u32, across: u32) -> Vec<u8> {
    let (major, minor) = (1.0f64, 0.35f64);
    let point = |i: u32, j: u32| {
        let u = std::f64::consts::TAU * (i % around) as f64 / around as f64;
        let v = std::f64::consts::TAU * (j % across) as f64 / across as f64;
        let ring = major + minor * v.cos();
        [
            (ring * u.cos()) as f32,
            (ring * u.sin()) as f32,
            (minor * v.sin()) as f32,
        ]
    };
    let count = around * across * 2;
    let mut out = Vec::with_capacity(84 + 50 * count as usize);
    // The header must not start with "solid" (some readers take it for ASCII).
    let mut header = [b' '; 80];
    header[..22].copy_from_slice(b"maquette bench torus  ");
    out.extend_from_slice(&header);
    out.extend_from_slice(&count.to_le_bytes());
    let mut triangle = |p: [[f32; 3]; 3]| {
        out.extend_from_slice(&[0u8; 12]); // normal: left to the reader to compute
        for v in p {
            for c in v {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    };
    for i in 0..around {
        for j in 0..across {
            // ∂p/∂u × ∂p/∂v points outwards, so (i,j) → (i+1,j) → (i+1,j+1) is counter-clockwise.
            let (a, b, c, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            triangle([a, b, c]);
            triangle([a, c, d]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_is_closed_with_unit_volume() {
        let m = cube();
        assert_eq!((m.vertex_count(), m.triangle_count()), (8, 12));
        let volume = maquette::geometry::measure::measure(&m).volume;
        assert!((volume - 1.0).abs() < 1e-9, "{volume}");
    }

    #[test]
    fn torus_loads_as_a_closed_outward_mesh() {
        let Ok(m) = maquette::io::load(maquette::ModelFormat::Stl, &torus_stl(40, 20)) else {
            panic!("torus STL does not load");
        };
        assert_eq!(m.triangle_count(), 1600);
        assert_eq!(m.vertex_count(), 800);
        let volume = maquette::geometry::measure::measure(&m).volume;
        let exact = 2.0 * std::f64::consts::PI.powi(2) * 1.0 * 0.35f64.powi(2);
        assert!(
            volume > 0.95 * exact && volume < exact,
            "{volume} vs {exact}"
        );
    }
}
