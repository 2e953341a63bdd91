//! Discrete mean curvature per vertex (cotangent Laplacian over the mixed
//! Voronoi area of Meyer, Desbrun, Schröder & Barr 2003), and Laplacian
//! smoothing of per-vertex values over the one-ring.
//!
//! At vertex i, with A_i its mixed area and α_ij, β_ij the angles facing
//! edge ij, the mean-curvature normal is
//! K_i = 1/(2 A_i) Σ_j (cot α_ij + cot β_ij)(x_i − x_j) = 2 H_i n_i,
//! and H_i = ½ K_i·n_i with n_i the area-weighted outward normal: a sphere
//! of radius r gives H = 1/r, a plane 0; convex is positive.
//!
//! Robustness: the computation runs on the mesh welded by position (files
//! that split vertices along normal or group seams keep one topology);
//! faces with no area (after welding or by rounding) are skipped, so no
//! cotangent is infinite; a vertex with no area gets 0; boundary vertices,
//! where the cotangent formula measures the boundary's bending rather than
//! the surface's, take the mean of their interior neighbours (0 if none).
//! The result is always finite.

use std::sync::{Arc, OnceLock};

use glam::DVec3;

use super::Mesh;

/// Per-vertex mean curvature and the welded topology it was computed on.
#[derive(Clone, Debug, PartialEq)]
pub struct Curvature {
    /// Signed mean curvature per vertex, in 1/(model unit); convex positive.
    pub mean: Vec<f32>,
    /// Per vertex: the lowest-numbered vertex at bitwise the same position.
    pub weld: Vec<u32>,
    /// `mean` after 0–4 rounds of [`smooth`] (the `vertex_smoothing`
    /// range), each computed once per model like the curvature itself:
    /// four rounds cost the bunny 2.2 M wasm fuel a render otherwise.
    smoothed: [OnceLock<Arc<Vec<f32>>>; 5],
}

impl Curvature {
    /// The mean curvature after `passes` rounds of [`smooth`].
    pub fn smoothed(&self, mesh: &Mesh, passes: u32) -> Arc<Vec<f32>> {
        let compute = || {
            let mut h = self.mean.clone();
            smooth(&mut h, mesh, &self.weld, passes);
            Arc::new(h)
        };
        match self.smoothed.get(passes as usize) {
            Some(cell) => cell.get_or_init(compute).clone(),
            None => compute(),
        }
    }
}

/// Per vertex, the lowest-numbered vertex with the same position (−0 = +0).
/// A sort, not a hash map: deterministic and allocation-light.
pub fn weld(positions: &[[f32; 3]]) -> Vec<u32> {
    let key = |p: &[f32; 3]| p.map(|c| (c + 0.0).to_bits());
    let mut order: Vec<([u32; 3], u32)> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p), i as u32))
        .collect();
    order.sort_unstable();
    let mut weld = vec![0u32; positions.len()];
    let mut first = 0u32;
    for (k, &(p, i)) in order.iter().enumerate() {
        if k == 0 || order[k - 1].0 != p {
            first = i;
        }
        weld[i as usize] = first;
    }
    weld
}

/// The mean curvature of `mesh` (see the module doc).
pub fn mean_curvature(mesh: &Mesh) -> Curvature {
    let n = mesh.positions.len();
    let weld = weld(&mesh.positions);
    let pos = |i: u32| DVec3::from_array(mesh.positions[i as usize].map(f64::from));
    // Σ ½ cot(opposite angle)·(x_j − x_i) over incident edges: −A·K.
    let mut lap = vec![DVec3::ZERO; n];
    let mut area = vec![0.0f64; n];
    let mut normal = vec![DVec3::ZERO; n];
    // Boundary test: Σ id(next) − Σ id(previous) over the corners at a
    // vertex is 0 when its ring of faces closes (each neighbour once
    // before it, once after), non-zero on a boundary. Two independent
    // sums (ids and their squares, wrapping) so no open fan cancels by chance.
    let mut ring = vec![(0u64, 0u64); n];
    for t in &mesh.indices {
        let v = t.map(|i| weld[i as usize]);
        if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
            continue; // collapsed by the weld: no area, no edges
        }
        for k in 0..3 {
            let (a, b) = (v[k] as usize, v[(k + 1) % 3] as usize);
            let (ib, ia) = (b as u64 + 1, a as u64 + 1);
            ring[a].0 = ring[a].0.wrapping_add(ib);
            ring[a].1 = ring[a].1.wrapping_add(ib.wrapping_mul(ib));
            ring[b].0 = ring[b].0.wrapping_sub(ia);
            ring[b].1 = ring[b].1.wrapping_sub(ia.wrapping_mul(ia));
        }
        let q = v.map(pos);
        let cross = (q[1] - q[0]).cross(q[2] - q[0]);
        let twice_area = cross.length();
        // Squared length of the edge facing corner k.
        let l2 = [0, 1, 2].map(|k| (q[(k + 2) % 3] - q[(k + 1) % 3]).length_squared());
        // Skip slivers: an angle under ~1e-9 rad has a cotangent beyond 1e9
        // and would dominate its vertices. `!(a > b)` also drops NaN.
        if !(twice_area > 1e-9 * (l2[0] + l2[1] + l2[2])) {
            continue;
        }
        let cot = [0, 1, 2].map(|k| {
            let (a, b) = (q[(k + 1) % 3] - q[k], q[(k + 2) % 3] - q[k]);
            a.dot(b) / twice_area
        });
        for k in 0..3 {
            let (i, j) = (v[(k + 1) % 3] as usize, v[(k + 2) % 3] as usize);
            let d = (q[(k + 2) % 3] - q[(k + 1) % 3]) * (0.5 * cot[k]);
            lap[i] += d;
            lap[j] -= d;
            normal[v[k] as usize] += cross;
        }
        // Mixed area: the Voronoi region inside a non-obtuse triangle;
        // half the triangle to an obtuse corner and a quarter to the others.
        let a = 0.5 * twice_area;
        match (0..3).find(|&k| cot[k] < 0.0) {
            Some(obtuse) => {
                for k in 0..3 {
                    area[v[k] as usize] += if k == obtuse { 0.5 * a } else { 0.25 * a };
                }
            }
            None => {
                for k in 0..3 {
                    let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
                    area[v[k] as usize] += (l2[k2] * cot[k2] + l2[k1] * cot[k1]) / 8.0;
                }
            }
        }
    }
    let outward = if mesh.is_inside_out() { -1.0 } else { 1.0 };
    let mut mean = vec![0.0f64; n];
    let mut boundary = vec![false; n];
    for i in 0..n {
        if weld[i] as usize != i {
            continue;
        }
        boundary[i] = ring[i] != (0, 0);
        let nl = normal[i].length();
        if area[i] > 0.0 && nl > 0.0 {
            // H = ½ K·n with K = −lap / A.
            let h = -0.5 * lap[i].dot(normal[i]) / (area[i] * nl) * outward;
            mean[i] = if h.is_finite() { h } else { 0.0 };
        }
    }
    // Boundary vertices: the mean of their interior neighbours.
    let mut sum = vec![(0.0f64, 0u32); n];
    for t in &mesh.indices {
        let v = t.map(|i| weld[i as usize] as usize);
        for k in 0..3 {
            for (a, b) in [(v[k], v[(k + 1) % 3]), (v[(k + 1) % 3], v[k])] {
                if boundary[a] && !boundary[b] && a != b {
                    sum[a].0 += mean[b];
                    sum[a].1 += 1;
                }
            }
        }
    }
    for i in 0..n {
        if boundary[i] {
            mean[i] = if sum[i].1 > 0 {
                sum[i].0 / sum[i].1 as f64
            } else {
                0.0
            };
        }
    }
    Curvature {
        mean: (0..n).map(|i| mean[weld[i] as usize] as f32).collect(),
        weld,
        smoothed: Default::default(),
    }
}

/// `passes` rounds of Laplacian smoothing of per-vertex `values` over the
/// welded one-ring: each vertex moves halfway to the mean of its
/// neighbours (weighted by the faces sharing each edge: 2 inside, 1 on a
/// boundary). Vertices at the same position keep equal values.
pub fn smooth(values: &mut [f32], mesh: &Mesh, weld: &[u32], passes: u32) {
    if passes == 0 {
        return;
    }
    let n = values.len();
    // The welded edges in triangle order and the neighbour counts, found
    // once for all passes; each pass then sums in the same order as a walk
    // over the triangles would (identical bits). Four passes over the bunny
    // took 2.4 → 2.2 M wasm fuel, recomputing them per pass.
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(mesh.indices.len() * 3);
    let mut count = vec![0u32; n];
    for t in &mesh.indices {
        let v = t.map(|i| weld.get(i as usize).copied().unwrap_or(i));
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            if a != b && (a as usize) < n && (b as usize) < n {
                edges.push((a, b));
                count[a as usize] += 1;
                count[b as usize] += 1;
            }
        }
    }
    let mut sum = vec![0.0f32; n];
    for _ in 0..passes {
        sum.fill(0.0);
        for &(a, b) in &edges {
            let (a, b) = (a as usize, b as usize);
            sum[a] += values[b];
            sum[b] += values[a];
        }
        for i in 0..n {
            let c = count[i];
            if weld[i] as usize == i && c > 0 {
                values[i] = 0.5 * values[i] + 0.5 * (sum[i] / c as f32);
            }
        }
        for i in 0..n {
            values[i] = values[weld[i] as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::MeshBuilder;

    /// A UV sphere of radius `r`: `rings` latitude bands, `segments` around.
    fn sphere(r: f64, rings: u32, segments: u32) -> Mesh {
        let mut b = MeshBuilder::default();
        b.positions.push([0.0, 0.0, r]);
        for i in 1..rings {
            let th = std::f64::consts::PI * i as f64 / rings as f64;
            for j in 0..segments {
                let ph = std::f64::consts::TAU * j as f64 / segments as f64;
                b.positions.push([
                    r * th.sin() * ph.cos(),
                    r * th.sin() * ph.sin(),
                    r * th.cos(),
                ]);
            }
        }
        b.positions.push([0.0, 0.0, -r]);
        let south = b.positions.len() as u32 - 1;
        let at = |i: u32, j: u32| 1 + (i - 1) * segments + j % segments;
        for j in 0..segments {
            b.indices.push([0, at(1, j), at(1, j + 1)]);
            b.indices
                .push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
        }
        for i in 1..rings - 1 {
            for j in 0..segments {
                let (a, bb, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                b.indices.push([a, bb, c]);
                b.indices.push([a, c, d]);
            }
        }
        b.finish()
    }

    #[test]
    fn a_sphere_has_mean_curvature_one_over_r() {
        for r in [0.01, 1.0, 250.0] {
            let m = sphere(r, 40, 80);
            assert!(!m.is_inside_out());
            let c = mean_curvature(&m);
            for (i, &h) in c.mean.iter().enumerate() {
                let rel = h as f64 * r;
                assert!((rel - 1.0).abs() < 0.03, "r {r}, vertex {i}: H·r = {rel}");
            }
        }
    }

    #[test]
    fn inside_out_winding_keeps_convex_positive() {
        let mut m = sphere(2.0, 20, 40);
        for t in &mut m.indices {
            t.swap(1, 2);
        }
        let m = MeshBuilder {
            positions: m.positions.iter().map(|p| p.map(f64::from)).collect(),
            indices: m.indices.clone(),
            ..Default::default()
        }
        .finish();
        assert!(m.is_inside_out());
        let c = mean_curvature(&m);
        assert!(c.mean.iter().all(|&h| (h * 2.0 - 1.0).abs() < 0.05));
    }

    /// A `k`×`k` grid of squares, each split in two, in the plane z = 0,
    /// with the vertices jittered in the plane.
    fn plane(k: u32) -> Mesh {
        let mut b = MeshBuilder::default();
        for i in 0..=k {
            for j in 0..=k {
                let jitter = ((i * 7 + j * 13) % 5) as f64 * 0.05;
                b.positions
                    .push([i as f64 + jitter, j as f64 - jitter, 0.0]);
            }
        }
        let at = |i: u32, j: u32| i * (k + 1) + j;
        for i in 0..k {
            for j in 0..k {
                b.indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                b.indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        b.finish()
    }

    #[test]
    fn a_plane_has_zero_curvature_boundary_included() {
        let c = mean_curvature(&plane(12));
        assert!(c.mean.iter().all(|&h| h.abs() < 1e-6), "{:?}", c.mean);
    }

    #[test]
    fn an_open_hemisphere_rim_takes_its_neighbours_value() {
        // The sphere's northern half: its rim is a boundary, where the raw
        // cotangent formula would report the rim's own bending.
        let full = sphere(1.0, 40, 80);
        let keep: Vec<[u32; 3]> = full
            .indices
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| full.positions[i as usize][2] >= -1e-6))
            .collect();
        let m = MeshBuilder {
            positions: full.positions.iter().map(|p| p.map(f64::from)).collect(),
            indices: keep,
            ..Default::default()
        }
        .finish();
        let c = mean_curvature(&m);
        let used: std::collections::BTreeSet<u32> = m.indices.iter().flatten().copied().collect();
        for i in used {
            let h = c.mean[i as usize];
            assert!((h - 1.0).abs() < 0.05, "vertex {i}: {h}");
        }
    }

    #[test]
    fn split_vertices_are_welded_and_degenerate_faces_are_finite() {
        // A cube whose faces have their own vertices (as an OBJ with
        // normals gives), plus a zero-area face and a repeated-index face.
        let c = MeshBuilder::cuboid([0.0; 3], [1.0; 3]);
        let mut b = MeshBuilder::default();
        for t in &c.indices {
            let base = b.positions.len() as u32;
            for &i in t {
                b.positions.push(c.positions[i as usize]);
            }
            b.indices.push([base, base + 1, base + 2]);
        }
        b.positions.push([0.5, 0.5, 0.5]);
        let centre = b.positions.len() as u32 - 1;
        b.indices.push([centre, centre, 0]);
        b.positions.push([2.0, 2.0, 2.0]);
        b.indices.push([0, 0, b.positions.len() as u32 - 1]);
        let m = b.finish();
        let cv = mean_curvature(&m);
        assert!(cv.mean.iter().all(|h| h.is_finite()));
        // Every corner of the cube is convex and the same by symmetry of
        // the welded corners (the splitting did not make them boundaries).
        let corners = &cv.mean[..36];
        assert!(corners.iter().all(|&h| h > 0.1), "{corners:?}");
        assert_eq!(
            cv.weld[..36]
                .iter()
                .collect::<std::collections::BTreeSet<_>>()
                .len(),
            8
        );
    }

    #[test]
    fn smoothed_curvature_is_cached_per_round_count_and_equals_smoothing() {
        let m = sphere(1.0, 12, 24);
        let c = mean_curvature(&m);
        for passes in [0, 1, 4, 9] {
            let mut direct = c.mean.clone();
            smooth(&mut direct, &m, &c.weld, passes);
            let cached = c.smoothed(&m, passes);
            assert_eq!(*cached, direct, "{passes} rounds");
            // 0–4 rounds come from the cache the second time (the same Arc).
            assert_eq!(Arc::ptr_eq(&cached, &c.smoothed(&m, passes)), passes <= 4);
        }
    }

    #[test]
    fn smoothing_moves_towards_the_neighbours_and_keeps_a_constant() {
        let m = plane(4);
        let w = weld(&m.positions);
        let mut v = vec![1.0f32; m.positions.len()];
        smooth(&mut v, &m, &w, 4);
        assert!(v.iter().all(|&x| (x - 1.0).abs() < 1e-6));
        let mut spike = vec![0.0f32; m.positions.len()];
        let centre = 2 * 5 + 2;
        spike[centre] = 1.0;
        smooth(&mut spike, &m, &w, 1);
        assert_eq!(spike[centre], 0.5);
        let total: f32 = spike.iter().sum();
        assert!(spike.iter().filter(|&&x| x > 0.0).count() == 7, "{spike:?}"); // the centre and its 6 neighbours
        assert!(total > 0.9 && total < 1.1);
    }
}
