//! Merge: the visible pieces of one colour become one set of boundary loops on the output grid.
//!
//! Pieces are snapped to the output grid (1/[`super::GRID`] pixel), pieces
//! that snapping collapses or flips are dropped, and the directed edges of
//! all pieces of a colour are pooled: an edge and its reverse (the shared
//! edge of two adjacent pieces) cancel, the rest is chained into loops.
//! Winding numbers add over edges, so with the nonzero fill rule the loops
//! fill exactly the union of the pieces, even where pieces meet at
//! T-junctions and their edges do not cancel. Shared edges that cancel are
//! interior to the path: no seam can appear there.
//!
//! Where two colours meet, [`outset`] grows each loop by a fraction of a
//! pixel so neighbours overlap instead of leaving an anti-aliasing seam.

pub type Point = [i64; 2];

/// Nearest integer (halves up) with `floor`, a single wasm instruction:
/// `f64::round` is a software routine on wasm32.
#[inline(always)]
pub fn nearest(x: f64) -> i64 {
    (x + 0.5).floor() as i64
}

/// Twice the signed area of an integer loop. In i64: points lie within a
/// few pixels of a 16384-pixel image on the 1/8 grid (|v| < 2^18), so
/// products stay below 2^37 (i128 products are a software routine in wasm).
pub fn area2(poly: &[Point]) -> i64 {
    let Some(&last) = poly.last() else { return 0 };
    let mut a = last;
    let mut s = 0i64;
    for &b in poly {
        s += a[0] * b[1] - b[0] * a[1];
        a = b;
    }
    s
}

/// Loops of grid points stored end to end: one buffer for all of them
/// instead of a `Vec` each (an allocation per piece and per loop was a
/// good part of the bunny SVG's merge).
#[derive(Clone, Debug, Default)]
pub struct Loops {
    pub points: Vec<Point>,
    /// Loop k is `points[ends[k − 1]..ends[k]]` (from 0 for the first).
    pub ends: Vec<u32>,
}

impl Loops {
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    pub fn clear(&mut self) {
        self.points.clear();
        self.ends.clear();
    }

    pub fn get(&self, k: usize) -> &[Point] {
        let start = if k == 0 { 0 } else { self.ends[k - 1] as usize };
        &self.points[start..self.ends[k] as usize]
    }

    pub fn iter(&self) -> impl Iterator<Item = &[Point]> + Clone + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    /// Add one loop.
    pub fn push(&mut self, lp: &[Point]) {
        self.points.extend_from_slice(lp);
        self.close();
    }

    /// End the loop of the points added since the last one ended.
    fn close(&mut self) {
        self.ends.push(self.points.len() as u32);
    }

    /// The points added since the last loop ended.
    fn open(&self) -> usize {
        self.ends.last().map_or(0, |&e| e as usize)
    }

    /// Drop the points added since the last loop ended.
    fn discard(&mut self) {
        let open = self.open();
        self.points.truncate(open);
    }

    pub fn to_vecs(&self) -> Vec<Vec<Point>> {
        self.iter().map(|l| l.to_vec()).collect()
    }
}

/// Snap a piece to the grid (`scale` grid units per pixel), dropping
/// repeated points; `None` if nothing of positive area is left.
pub fn snap(piece: &[[f64; 2]], scale: f64) -> Option<Vec<Point>> {
    let mut out = Loops::default();
    snap_into(piece, scale, &mut out).then(|| out.get(0).to_vec())
}

/// [`snap`] into `out` as one more loop; false (and nothing added) if
/// nothing of positive area is left.
pub fn snap_into(piece: &[[f64; 2]], scale: f64, out: &mut Loops) -> bool {
    let open = out.open();
    for p in piece {
        let q = [nearest(p[0] * scale), nearest(p[1] * scale)];
        if out.points.len() == open || out.points[out.points.len() - 1] != q {
            out.points.push(q);
        }
    }
    while out.points.len() > open + 1 && out.points[open] == out.points[out.points.len() - 1] {
        out.points.pop();
    }
    let lp = &out.points[open..];
    if lp.len() >= 3 && area2(lp) > 0 {
        out.close();
        true
    } else {
        out.discard();
        false
    }
}

/// The boundary loops of the union of `polys` (all positive area).
pub fn merge(polys: &[Vec<Point>]) -> Vec<Vec<Point>> {
    let mut out = Loops::default();
    Merger::default().merge(polys.iter().map(|p| p.as_slice()), &mut out);
    out.to_vecs()
}

/// Scratch of [`Merger::merge`], kept from one colour to the next.
#[derive(Default)]
pub struct Merger {
    /// Undirected keys: (smaller point, larger point << 1 | reversed).
    keys: Vec<(u64, u64)>,
    /// Directed edges left after cancelling, (from, to).
    kept: Vec<(u64, u64)>,
    used: Vec<bool>,
    cursor: Vec<u32>,
    lp: Vec<Point>,
}

impl Merger {
    /// The boundary loops of the union of `polys` (all positive area),
    /// added to `out`.
    pub fn merge<'a>(&mut self, polys: impl Iterator<Item = &'a [Point]> + Clone, out: &mut Loops) {
        let mut it = polys.clone();
        if let (Some(one), None) = (it.next(), it.next()) {
            // Nothing to merge with (most colours of a smooth model).
            out.push(one);
            return;
        }
        // Directed edges, keyed undirected so an edge meets its reverse,
        // forward edges (from the smaller point) first. Points packed in
        // one u64 each (see [`pack`]), the direction in the low bit of the
        // second: the sort compares two integers per edge. Scratch kept
        // between colours, loops in one buffer and one simplification
        // pass instead of a pass until nothing changes: bunny SVG merge
        // 7.6 → 2.0 M fuel in wasmi, snap 1.9 → 1.1, outset 2.6 → 1.1.
        self.keys.clear();
        for poly in polys {
            let n = poly.len();
            let mut a = pack(poly[n - 1]);
            for &q in poly {
                let b = pack(q);
                self.keys
                    .push(if a <= b { (a, b << 1) } else { (b, a << 1 | 1) });
                a = b;
            }
        }
        self.keys.sort_unstable();
        self.kept.clear();
        let keys = &self.keys;
        let mut i = 0;
        while i < keys.len() {
            let (lo, hi) = (keys[i].0, keys[i].1 >> 1);
            let mut j = i;
            let mut forward = 0;
            while j < keys.len() && keys[j].0 == lo && keys[j].1 >> 1 == hi {
                forward += (keys[j].1 & 1 == 0) as usize;
                j += 1;
            }
            let backward = (j - i) - forward;
            let cancel = forward.min(backward);
            for _ in cancel..forward {
                self.kept.push((lo, hi));
            }
            for _ in cancel..backward {
                self.kept.push((hi, lo));
            }
            i = j;
        }
        self.chain(out);
    }

    /// Chain the kept directed edges (in-degree = out-degree at every
    /// point) into loops.
    fn chain(&mut self, out: &mut Loops) {
        let edges = &mut self.kept;
        edges.sort_unstable();
        let n = edges.len();
        self.used.clear();
        self.used.resize(n, false);
        // First unused outgoing edge per start point: a cursor into the sorted run.
        self.cursor.clear();
        self.cursor.extend(0..n as u32);
        let (used, cursor) = (&mut self.used, &mut self.cursor);
        for s in 0..n {
            if used[s] {
                continue;
            }
            used[s] = true;
            let start = edges[s].0;
            self.lp.clear();
            self.lp.push(unpack(start));
            let mut at = edges[s].1;
            // Every edge is used once: the walk ends within n steps.
            for _ in 0..n {
                if at == start {
                    break;
                }
                self.lp.push(unpack(at));
                let first = edges.partition_point(|e| e.0 < at);
                if first >= n || edges[first].0 != at {
                    break;
                }
                let mut k = (cursor[first] as usize).max(first);
                while k < n && edges[k].0 == at && used[k] {
                    k += 1;
                }
                cursor[first] = k as u32;
                if k < n && edges[k].0 == at {
                    used[k] = true;
                    at = edges[k].1;
                } else {
                    break;
                }
            }
            simplify_into(&self.lp, out);
        }
    }
}

/// Offset that makes grid coordinates (|v| < 2^30) non-negative and
/// leaves the top bit of a packed point free.
const BIAS: i64 = 1 << 30;

/// A point as one integer ordered as `Point`s are (x, then y), below 2^63.
#[inline(always)]
fn pack(p: Point) -> u64 {
    (((p[0] + BIAS) as u64) << 32 | ((p[1] + BIAS) as u64 & 0xffff_ffff)) & (u64::MAX >> 1)
}

#[inline(always)]
fn unpack(k: u64) -> Point {
    [(k >> 32) as i64 - BIAS, (k & 0xffff_ffff) as i64 - BIAS]
}

/// Add `lp` to `out` without the points where it goes straight on
/// (exact, on integers), if 3 or more are left. One pass is enough:
/// dropping a point between two on its line leaves each neighbour's
/// incoming and outgoing directions as they were.
fn simplify_into(lp: &[Point], out: &mut Loops) {
    let n = lp.len();
    if n < 3 {
        return;
    }
    let open = out.open();
    for i in 0..n {
        let a = lp[if i == 0 { n - 1 } else { i - 1 }];
        let b = lp[i];
        let c = lp[if i + 1 == n { 0 } else { i + 1 }];
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        let dot = (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]);
        if !(cross == 0 && dot > 0) {
            out.points.push(b);
        }
    }
    if out.points.len() - open >= 3 {
        out.close();
    } else {
        out.discard();
    }
}

/// Grow a loop by `d` grid units to its outside (the right of each edge:
/// loops wind with positive [`area2`], holes the other way, so the same
/// rule grows shapes and shrinks holes). Each vertex moves along its
/// miter; where the miter would exceed 2·`d` (a sharp corner) the corner
/// is bevelled with two points instead of a spike.
pub fn outset(lp: &[Point], d: f64) -> Vec<Point> {
    let mut out = Loops::default();
    outset_into(lp, d, &mut out);
    out.points
}

/// [`outset`] into `out` as one more loop, if it keeps 3 points or more.
pub fn outset_into(lp: &[Point], d: f64, out: &mut Loops) {
    let n = lp.len();
    let open = out.open();
    let normal = |p: Point, q: Point| {
        // Outward normal of edge p → q for a positive-area loop (the
        // inside is where cross(q − p, r − p) ≥ 0): (dy, −dx) normalised.
        let (dx, dy) = ((q[0] - p[0]) as f64, (q[1] - p[1]) as f64);
        let l = (dx * dx + dy * dy).sqrt();
        [dy / l, -dx / l]
    };
    // Each edge's normal once, carried to the next vertex (it was computed
    // twice before).
    let Some(&last) = lp.last() else { return };
    let pts = &mut out.points;
    let mut push = |b: Point, dx: f64, dy: f64| {
        let p = [b[0] + nearest(dx), b[1] + nearest(dy)];
        if pts.len() == open || pts[pts.len() - 1] != p {
            pts.push(p);
        }
    };
    let mut n1 = normal(last, lp[0]);
    for i in 0..n {
        let (b, c) = (lp[i], lp[if i + 1 == n { 0 } else { i + 1 }]);
        let n2 = normal(b, c);
        let (sx, sy) = (n1[0] + n2[0], n1[1] + n2[1]);
        let s2 = sx * sx + sy * sy;
        // Miter vector m = (n1 + n2) / (1 + n1·n2); its length is 1/cos(θ/2).
        let cos1 = 1.0 + n1[0] * n2[0] + n1[1] * n2[1];
        if cos1 > 0.5 && s2 > 0.0 {
            let k = d / cos1;
            push(b, sx * k, sy * k);
        } else {
            push(b, n1[0] * d, n1[1] * d);
            push(b, n2[0] * d, n2[1] * d);
        }
        n1 = n2;
    }
    while out.points.len() > open + 1 && out.points[open] == out.points[out.points.len() - 1] {
        out.points.pop();
    }
    if out.points.len() - open >= 3 {
        out.close();
    } else {
        out.discard();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_squares_sharing_an_edge_merge_into_one_loop() {
        let a = vec![[0, 0], [0, 10], [10, 10], [10, 0]];
        let b = vec![[10, 0], [10, 10], [20, 10], [20, 0]];
        // Positive area in this frame: check, then merge.
        assert!(area2(&a) < 0);
        let (a, b): (Vec<Point>, Vec<Point>) =
            (a.into_iter().rev().collect(), b.into_iter().rev().collect());
        let loops = merge(&[a, b]);
        assert_eq!(loops.len(), 1, "{loops:?}");
        assert_eq!(loops[0].len(), 4, "straight points dropped: {loops:?}");
        assert_eq!(area2(&loops[0]), 2 * 200);
    }

    #[test]
    fn a_ring_keeps_its_hole() {
        // Eight 10 × 10 squares around a hole, each positive.
        let sq = |x: i64, y: i64| vec![[x, y], [x + 10, y], [x + 10, y + 10], [x, y + 10]];
        let mut parts = Vec::new();
        for (x, y) in [
            (0, 0),
            (10, 0),
            (20, 0),
            (0, 10),
            (20, 10),
            (0, 20),
            (10, 20),
            (20, 20),
        ] {
            parts.push(sq(x, y));
        }
        let loops = merge(&parts);
        let total: i64 = loops.iter().map(|l| area2(l)).sum();
        assert_eq!(total, 2 * (900 - 100));
        // The outer square and the hole, each with only its 4 corners.
        assert_eq!(loops.len(), 2, "{loops:?}");
        assert!(loops.iter().all(|l| l.len() == 4), "{loops:?}");
        assert_eq!(loops.iter().filter(|l| area2(l) < 0).count(), 1);
    }

    #[test]
    fn t_junctions_keep_the_winding_of_the_union() {
        // A wide square over two half-width ones: the shared edge does not
        // cancel (different endpoints), but winding numbers still add up
        // to the union: nonzero fill shows exactly the three squares.
        let parts = vec![
            vec![[0, 0], [20, 0], [20, 10], [0, 10]],
            vec![[0, 10], [10, 10], [10, 20], [0, 20]],
            vec![[10, 10], [20, 10], [20, 20], [10, 20]],
        ];
        let loops = merge(&parts);
        let total: i64 = loops.iter().map(|l| area2(l)).sum();
        assert_eq!(total, 2 * 400);
        assert!(loops.iter().all(|l| area2(l) > 0), "{loops:?}");
    }

    #[test]
    fn outset_grows_a_square_by_d_on_every_side() {
        let sq = vec![[0, 0], [100, 0], [100, 100], [0, 100]];
        assert!(area2(&sq) > 0);
        let o = outset(&sq, 2.0);
        assert_eq!(area2(&o), 2 * 104 * 104, "{o:?}");
    }

    #[test]
    fn snapping_drops_collapsed_pieces() {
        assert!(snap(&[[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]], 8.0).is_none());
        assert!(snap(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], 8.0).is_some());
    }
}
