//! Edges: the mesh edges an SVG draws as lines — all of them (wireframe), or
//! the visible parts of every edge or of the silhouette edges, cut from the
//! visible pieces of the faces they bound.

use glam::{DMat4, DVec4};

use super::project::{face_edges, Faces, CLIP_PLANES};
use super::visibility::{by_face, Piece};
use crate::geometry::Mesh;

pub type Segment = [[f64; 2]; 2];

/// Which mesh edges [`visible_edges`] keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeSet {
    /// Every edge (solid+wireframe, stroke).
    All,
    /// Edges between a face turned towards the viewer and one turned away,
    /// and boundary edges of open surfaces (outline).
    Silhouette,
}

/// Every mesh edge once, clipped to the near plane and the viewport, in pixels.
pub fn all_edges(mesh: &Mesh, view_proj: DMat4, width: u32, height: u32) -> Vec<Segment> {
    let clip: Vec<DVec4> = mesh
        .positions
        .iter()
        .map(|p| view_proj * DVec4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0))
        .collect();
    let mut keys: Vec<(u32, u32)> = mesh
        .indices
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    let (w, h) = (width as f64, height as f64);
    let mut out = Vec::with_capacity(keys.len());
    for (a, b) in keys {
        let (p, q) = (clip[a as usize], clip[b as usize]);
        if !p.is_finite() || !q.is_finite() {
            continue;
        }
        // Liang–Barsky in homogeneous space: keep dist(t) ≥ 0 for each plane.
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for d in CLIP_PLANES {
            let (dp, dq) = (d(p), d(q));
            if dp < 0.0 && dq < 0.0 {
                t0 = 2.0;
                break;
            }
            if dp < 0.0 {
                t0 = t0.max(dp / (dp - dq));
            } else if dq < 0.0 {
                t1 = t1.min(dp / (dp - dq));
            }
        }
        if t0 >= t1 {
            continue;
        }
        let at = |t: f64| {
            let c = p + (q - p) * t;
            [(c.x / c.w * 0.5 + 0.5) * w, (0.5 - c.y / c.w * 0.5) * h]
        };
        let s = [at(t0), at(t1)];
        if s.iter().all(|v| v[0].is_finite() && v[1].is_finite()) {
            out.push(s);
        }
    }
    out
}

/// The visible parts of the mesh edges of `set`, from the visible pieces
/// of the faces (`pieces`: face → its pieces). An edge shared by two
/// visible faces is drawn once, the union of what either face shows of it.
pub fn visible_edges(
    mesh: &Mesh,
    faces: &Faces,
    pieces: &[Piece],
    facing_away: &[bool],
    set: EdgeSet,
) -> Vec<Segment> {
    let silhouette = (set == EdgeSet::Silhouette).then(|| silhouette_keys(mesh, facing_away));
    // (key, segment oriented from key.0's side, visible interval on it).
    let mut runs: Vec<((u32, u32), Segment, [f64; 2])> = Vec::new();
    for (f, run) in by_face(pieces) {
        for (ends, seg) in face_edges(faces, mesh, f) {
            let (key, seg) = if ends[0] <= ends[1] {
                ((ends[0], ends[1]), seg)
            } else {
                ((ends[1], ends[0]), [seg[1], seg[0]])
            };
            if let Some(s) = &silhouette {
                if s.binary_search(&key).is_err() {
                    continue;
                }
            }
            for (_, poly) in run {
                if let Some(iv) = clip_segment(seg, poly) {
                    runs.push((key, seg, iv));
                }
            }
        }
    }
    runs.sort_by(|a, b| a.0.cmp(&b.0).then(a.2[0].total_cmp(&b.2[0])));
    let mut out = Vec::new();
    let mut i = 0;
    while i < runs.len() {
        let key = runs[i].0;
        let base = runs[i].1;
        let mut j = i;
        // Intervals of this edge as parameters on the first face's segment.
        let mut ivs: Vec<[f64; 2]> = Vec::new();
        while j < runs.len() && runs[j].0 == key {
            let (seg, iv) = (runs[j].1, runs[j].2);
            let at = |t: f64| lerp(seg, t);
            let (t0, t1) = (param(base, at(iv[0])), param(base, at(iv[1])));
            ivs.push([t0.min(t1), t0.max(t1)]);
            j += 1;
        }
        ivs.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut cur = ivs[0];
        for iv in &ivs[1..] {
            if iv[0] <= cur[1] + 1e-9 {
                cur[1] = cur[1].max(iv[1]);
            } else {
                out.push([lerp(base, cur[0]), lerp(base, cur[1])]);
                cur = *iv;
            }
        }
        out.push([lerp(base, cur[0]), lerp(base, cur[1])]);
        i = j;
    }
    out
}

fn lerp(s: Segment, t: f64) -> [f64; 2] {
    [
        s[0][0] + (s[1][0] - s[0][0]) * t,
        s[0][1] + (s[1][1] - s[0][1]) * t,
    ]
}

/// Parameter of the projection of `p` on segment `s`.
fn param(s: Segment, p: [f64; 2]) -> f64 {
    let (dx, dy) = (s[1][0] - s[0][0], s[1][1] - s[0][1]);
    let l2 = dx * dx + dy * dy;
    if l2 > 0.0 {
        ((p[0] - s[0][0]) * dx + (p[1] - s[0][1]) * dy) / l2
    } else {
        0.0
    }
}

/// The parameter interval of `seg` inside convex `poly` (positive area),
/// with a tolerance of 1e-6 px: the segment usually lies on the polygon's
/// own boundary.
fn clip_segment(seg: Segment, poly: &[[f64; 2]]) -> Option<[f64; 2]> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let n = poly.len();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
        let l = (ex * ex + ey * ey).sqrt();
        if l == 0.0 {
            continue;
        }
        // Signed distance inside, in pixels, plus the tolerance.
        let d = |r: [f64; 2]| (ex * (r[1] - p[1]) - ey * (r[0] - p[0])) / l + 1e-6;
        let (da, db) = (d(seg[0]), d(seg[1]));
        if da < 0.0 && db < 0.0 {
            return None;
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
    }
    (t1 - t0 > 1e-9).then_some([t0, t1])
}

/// The sorted keys (lower vertex, higher vertex) of the silhouette edges:
/// edges whose faces do not all turn the same way, and boundary edges.
fn silhouette_keys(mesh: &Mesh, facing_away: &[bool]) -> Vec<(u32, u32)> {
    let mut all: Vec<((u32, u32), bool)> = mesh
        .indices
        .iter()
        .zip(facing_away)
        .flat_map(|(t, &away)| {
            (0..3).map(move |k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                ((a.min(b), a.max(b)), away)
            })
        })
        .filter(|((a, b), _)| a != b)
        .collect();
    all.sort_unstable();
    let mut keys = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let mut j = i;
        while j < all.len() && all[j].0 == all[i].0 {
            j += 1;
        }
        let mixed = all[i].1 != all[j - 1].1;
        if j - i == 1 || mixed {
            keys.push(all[i].0);
        }
        i = j;
    }
    keys
}

/// Whether each mesh triangle's outside faces away from the viewer, seen
/// from `eye` (perspective) or along `to_eye` (parallel).
pub fn facing_away_all(
    mesh: &Mesh,
    eye: Option<[f64; 3]>,
    to_eye: [f64; 3],
    flip_winding: bool,
) -> Vec<bool> {
    mesh.indices
        .iter()
        .map(|t| {
            let p = t.map(|i| {
                let v = mesh.positions[i as usize];
                [v[0] as f64, v[1] as f64, v[2] as f64]
            });
            let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let v = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let e = match eye {
                Some(e) => [e[0] - p[0][0], e[1] - p[0][1], e[2] - p[0][2]],
                None => to_eye,
            };
            let back = n[0] * e[0] + n[1] * e[1] + n[2] * e[2] < 0.0;
            back != flip_winding
        })
        .collect()
}
