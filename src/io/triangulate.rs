//! Polygon triangulation: ear clipping in the polygon's best-fit (Newell) plane.
//!
//! Used by every loader for faces with more than three corners. Handles
//! concave polygons, "keyhole" polygons whose outline visits a vertex twice to
//! reach a hole, repeated indices and degenerate outlines, and never takes
//! more than a bounded amount of work, whatever the input.

use smallvec::SmallVec;

/// Point-in-triangle tests allowed per polygon before the clipper gives up on
/// containment tests and fans the rest (only reached by pathological
/// polygons: an ordinary 1000-gon needs well under a million).
const WORK_BUDGET: usize = 4_000_000;

/// Triangulate polygon `poly` (indices into `positions`) and append the
/// triangles to `out`, wound like the polygon. Returns how many were added.
///
/// Consecutive repeated indices are merged; an outline that is the same cycle
/// listed k times is that cycle once. Polygons with no area (all corners on a
/// line) add nothing; polygons touching a non-finite or out-of-range position
/// are fanned, so that [`MeshBuilder::finish`](crate::geometry::MeshBuilder::finish)
/// can count and drop them.
pub fn triangulate(poly: &[u32], positions: &[[f64; 3]], out: &mut Vec<[u32; 3]>) -> usize {
    let ring = clean_ring(poly);
    let n = ring.len();
    if n < 3 {
        return 0;
    }
    if n == 3 {
        out.push([ring[0], ring[1], ring[2]]);
        return 1;
    }
    let fetch = |i: u32| positions.get(i as usize).copied();
    let mut pts: Vec<[f64; 3]> = Vec::with_capacity(n);
    for &i in &ring {
        match fetch(i) {
            Some(p) if p.iter().all(|c| c.is_finite()) => pts.push(p),
            _ => return fan(&ring, out),
        }
    }
    // Newell's normal, on coordinates relative to the first corner so that a
    // polygon far from the origin keeps its precision.
    let o = pts[0];
    let rel: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| [p[0] - o[0], p[1] - o[1], p[2] - o[2]])
        .collect();
    let mut normal = [0.0f64; 3];
    for k in 0..n {
        let a = rel[k];
        let b = rel[(k + 1) % n];
        normal[0] += (a[1] - b[1]) * (a[2] + b[2]);
        normal[1] += (a[2] - b[2]) * (a[0] + b[0]);
        normal[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    // Project on the plane of the two axes the normal is least aligned with,
    // ordered so that the polygon runs counter-clockwise in 2D.
    let axis = (0..3)
        .max_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs()))
        .unwrap_or(2);
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let (u, v) = if normal[axis] < 0.0 { (v, u) } else { (u, v) };
    let flat: Vec<[f64; 2]> = rel.iter().map(|p| [p[u], p[v]]).collect();
    let extent = flat
        .iter()
        .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
    if normal[axis] == 0.0 || extent == 0.0 {
        return 0; // no area at all
    }
    let eps = extent * extent * 1e-12;
    let before = out.len();
    clip_ears(&ring, &flat, &rel, eps, out);
    out.len() - before
}

/// Merge consecutive repeats (cyclically) and collapse a cycle listed k times.
fn clean_ring(poly: &[u32]) -> SmallVec<[u32; 8]> {
    let mut ring: SmallVec<[u32; 8]> = SmallVec::new();
    for &i in poly {
        if ring.last() != Some(&i) {
            ring.push(i);
        }
    }
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    let n = ring.len();
    for period in 3..n {
        if n.is_multiple_of(period) && (period..n).all(|k| ring[k] == ring[k - period]) {
            ring.truncate(period);
            break;
        }
    }
    ring
}

fn fan(ring: &[u32], out: &mut Vec<[u32; 3]>) -> usize {
    for k in 1..ring.len() - 1 {
        out.push([ring[0], ring[k], ring[k + 1]]);
    }
    ring.len() - 2
}

/// Twice the signed area of triangle abc (positive when counter-clockwise).
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Twice the area of the 3D triangle abc, squared.
fn area3_sq(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
}

fn clip_ears(ring: &[u32], p: &[[f64; 2]], p3: &[[f64; 3]], eps: f64, out: &mut Vec<[u32; 3]>) {
    let n = ring.len();
    // Keep a triangle that has area in the plane, or out of it (a corner of
    // a non-planar polygon can project onto an edge).
    let keep = |a: usize, b: usize, c: usize| {
        cross(p[a], p[b], p[c]) > eps || area3_sq(p3[a], p3[b], p3[c]) > eps * eps
    };
    let mut next: Vec<usize> = (0..n).map(|k| (k + 1) % n).collect();
    let mut prev: Vec<usize> = (0..n).map(|k| (k + n - 1) % n).collect();
    let convex_at =
        |prev: &[usize], next: &[usize], k: usize| cross(p[prev[k]], p[k], p[next[k]]) > eps;
    let mut convex: Vec<bool> = (0..n).map(|k| convex_at(&prev, &next, k)).collect();
    let mut remaining = n;
    let mut k = 0;
    let mut misses = 0;
    let mut work = 0usize;
    while remaining > 3 {
        if work > WORK_BUDGET {
            break;
        }
        let (a, c) = (prev[k], next[k]);
        let mut ear = convex[k];
        if ear {
            // Only a reflex (or flat) corner can lie inside an ear. Corners at
            // the same place as the ear's own (a keyhole's bridge) do not count.
            let (pa, pk, pc) = (p[a], p[k], p[c]);
            let mut j = next[c];
            while j != a {
                work += 1;
                let q = p[j];
                if !convex[j]
                    && q != pa
                    && q != pk
                    && q != pc
                    && cross(pa, pk, q) >= -eps
                    && cross(pk, pc, q) >= -eps
                    && cross(pc, pa, q) >= -eps
                {
                    ear = false;
                    break;
                }
                j = next[j];
            }
        }
        if !ear {
            misses += 1;
            if misses < remaining {
                k = next[k];
                continue;
            }
            // A full turn without an ear: the outline crosses itself or is
            // numerically flat. Clip the most convex corner anyway.
            let mut best = k;
            let mut best_area = f64::NEG_INFINITY;
            let mut j = k;
            for _ in 0..remaining {
                let area = cross(p[prev[j]], p[j], p[next[j]]);
                if area > best_area {
                    best_area = area;
                    best = j;
                }
                j = next[j];
            }
            k = best;
        }
        let (a, c) = (prev[k], next[k]);
        if keep(a, k, c) {
            out.push([ring[a], ring[k], ring[c]]);
        }
        next[a] = c;
        prev[c] = a;
        remaining -= 1;
        convex[a] = convex_at(&prev, &next, a);
        convex[c] = convex_at(&prev, &next, c);
        misses = 0;
        k = c;
    }
    // The last triangle, or a fan of what is left when the budget ran out.
    let start = k;
    let mut j = next[start];
    while next[j] != start {
        if keep(start, j, next[j]) {
            out.push([ring[start], ring[j], ring[next[j]]]);
        }
        j = next[j];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(tris: &[[u32; 3]], pos: &[[f64; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| pos[i as usize]);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let n = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
            })
            .sum()
    }

    #[test]
    fn concave_arrow_is_not_a_fan() {
        // An arrow-head: a fan from corner 0 would cover area outside it.
        let pos = [
            [0.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [4.0, 0.0, 0.0],
            [2.0, 4.0, 0.0],
        ];
        let pos = [pos[0], pos[1], pos[2], pos[3]];
        let mut out = Vec::new();
        assert_eq!(triangulate(&[0, 1, 2, 3], &pos, &mut out), 2);
        assert!((area(&out, &pos) - 6.0).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn tilted_l_shape_keeps_its_area_and_winding() {
        // An L (area 3) in the plane x = z, wound clockwise seen from +z.
        let flat = [
            [0.0, 0.0],
            [0.0, 2.0],
            [1.0, 2.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 0.0],
        ];
        let pos: Vec<[f64; 3]> = flat.iter().map(|p| [p[0], p[1], p[0]]).collect();
        let mut out = Vec::new();
        assert_eq!(triangulate(&[0, 1, 2, 3, 4, 5], &pos, &mut out), 4);
        assert!((area(&out, &pos) - 3.0 * 2f64.sqrt()).abs() < 1e-12);
        for t in &out {
            let [a, b, c] = t.map(|i| flat[i as usize]);
            assert!(cross(a, b, c) < 0.0, "winding flipped: {t:?}");
        }
    }

    #[test]
    fn repeated_and_degenerate_outlines() {
        let pos = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut out = Vec::new();
        // The same quad listed three times, with a doubled corner.
        assert_eq!(
            triangulate(&[0, 1, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3], &pos, &mut out),
            2
        );
        assert!((area(&out, &pos) - 1.0).abs() < 1e-12);
        out.clear();
        assert_eq!(triangulate(&[0, 0, 1], &pos, &mut out), 0);
        assert_eq!(triangulate(&[0, 1, 0, 1], &pos, &mut out), 0);
        let line = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ];
        assert_eq!(triangulate(&[0, 1, 2, 3], &line, &mut out), 0);
        // Out-of-range indices are fanned for the mesh builder to drop.
        assert_eq!(triangulate(&[0, 1, 2, 9], &pos, &mut out), 2);
    }

    #[test]
    fn keyhole_polygon_covers_the_ring() {
        // A 4x4 square with a 2x2 hole, joined by a bridge 0-4 walked twice.
        let pos = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [4.0, 4.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 3.0, 0.0],
            [3.0, 3.0, 0.0],
            [3.0, 1.0, 0.0],
        ];
        let mut out = Vec::new();
        let n = triangulate(&[0, 1, 2, 3, 0, 4, 5, 6, 7, 4], &pos, &mut out);
        assert_eq!(n, 8);
        assert!((area(&out, &pos) - 12.0).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn self_intersecting_outline_terminates() {
        let pos: Vec<[f64; 3]> = (0..200)
            .map(|k| {
                let t = k as f64 * 2.4;
                [
                    t.cos() * (1.0 + (k % 7) as f64),
                    t.sin() * (1.0 + (k % 5) as f64),
                    0.0,
                ]
            })
            .collect();
        let ring: Vec<u32> = (0..200).collect();
        let mut out = Vec::new();
        triangulate(&ring, &pos, &mut out);
        assert!(out.len() <= 198);
    }
}
