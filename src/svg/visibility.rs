//! Visibility: the exact visible region of each face, as disjoint convex pieces.
//!
//! No depth order is needed (so cyclic overlaps are no special case): the
//! part of face T hidden by face U is U ∩ T ∩ {z_U < z_T}, and since both
//! depths are affine in screen space (see `project.rs`) their difference is
//! too, so that part is a convex polygon — the two triangles clipped by one
//! half-plane, whose edge is the projection of the line where the two faces
//! interpenetrate. T's visible region is T minus the union of those convex
//! occluders: each is subtracted from each current piece by splitting the
//! piece along the occluder's edge lines (the parts outside are kept, the
//! part inside dropped). Pieces stay convex and disjoint, so nothing is
//! drawn twice and nothing hidden is emitted.
//!
//! A uniform grid over the image limits the occluders tried: a face meets
//! only the faces binned in the cells its bounding box covers. Degenerate
//! overlaps (faces that only share an edge or a vertex) have zero area and
//! are skipped by an area threshold, which also keeps f64 round-off from
//! producing slivers; every loop is bounded by the number of faces, so a
//! degenerate input cannot hang it.

use smallvec::SmallVec;

use super::project::{area2, Faces};
use super::{max, min};

/// Overlaps below this area (pixels², twice the area) are no overlap.
/// 1e-6 px² is far below what the 1/8-pixel output grid can show.
const AREA_EPS: f64 = 2e-6;
/// Depth differences below this count as coplanar (NDC depth is 0..1; f64
/// round-off on it is ~1e-16).
const DEPTH_EPS: f64 = 1e-12;
/// Distances (pixels) within which a vertex counts as on an edge's line.
const EDGE_EPS: f64 = 1e-9;

/// A convex polygon, positive `area2`. Inline up to 12 vertices: a clipped
/// triangle has at most 9 and each cut adds at most one, so pieces rarely
/// reach the heap (heap polygons cost 40% of the bunny's visibility fuel).
pub type Poly = SmallVec<[[f64; 2]; 12]>;

/// A visible piece: (face, convex polygon). [`visible_pieces`] lists a
/// face's pieces together, faces in ascending order.
pub type Piece = (usize, Poly);

/// The runs of `pieces` that belong to one face: (face, its pieces).
pub fn by_face(pieces: &[Piece]) -> impl Iterator<Item = (usize, &[Piece])> + '_ {
    pieces
        .chunk_by(|a, b| a.0 == b.0)
        .map(|run| (run[0].0, run))
}

/// The visible convex pieces of face `f`, for every face `drawn` says: the
/// face minus what the faces for which `occludes` holds hide of it.
/// Faces that are exactly coplanar and overlap hide by index (the lower
/// one wins), so a duplicated face is drawn once.
pub fn visible_pieces(
    faces: &Faces,
    drawn: impl Fn(usize) -> bool,
    occludes: impl Fn(usize) -> bool,
    width: u32,
    height: u32,
) -> Vec<Piece> {
    let n = faces.len();
    // Bit 0: drawn, bit 1: occludes.
    let role: Vec<u8> = (0..n)
        .map(|f| drawn(f) as u8 | (occludes(f) as u8) << 1)
        .collect();
    let lines = EdgeLines::new(faces);
    let grid = Grid::new(faces, &|f| role[f] != 0, width, height);
    // Every pair of faces whose boxes overlap, once (in the cell where the
    // overlap of their boxes begins), tested both ways at once with the
    // cheap tests (depth range, depth planes, a separating edge): the
    // survivors, as (hidden face, occluder). Per face, the grid scan with
    // a stamp per face cost 6.1 M fuel for the bunny and the cheap tests
    // inside `occluder` 7.7 M; pair by pair they cost 5.1 M.
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for cy in 0..grid.ny {
        for cx in 0..grid.nx {
            let items = grid.cell(cx, cy);
            for (k, &i) in items.iter().enumerate() {
                let i = i as usize;
                let bi = faces.bbox[i];
                let ci = grid.lo[i];
                for &j in &items[k + 1..] {
                    let j = j as usize;
                    let bj = faces.bbox[j];
                    // Sorted by left edge: the rest lie right of i's box.
                    if bj[0] >= bi[2] {
                        break;
                    }
                    if bj[1] >= bi[3] || bj[3] <= bi[1] || bj[2] <= bi[0] {
                        continue;
                    }
                    let cj = grid.lo[j];
                    if ci[0].max(cj[0]) != cx as u32 || ci[1].max(cj[1]) != cy as u32 {
                        continue;
                    }
                    pair(faces, &lines, &role, i, j, &mut pairs);
                }
            }
        }
    }
    // Grouped by hidden face, nearest occluder first (the depth range's
    // near end, then the index): a face hidden early stops early.
    let mut start = vec![0u32; n + 1];
    for &(t, _) in &pairs {
        start[t as usize + 1] += 1;
    }
    for f in 0..n {
        start[f + 1] += start[f];
    }
    let mut fill = start.clone();
    let mut occ = vec![0u32; pairs.len()];
    for &(t, u) in &pairs {
        occ[fill[t as usize] as usize] = u;
        fill[t as usize] += 1;
    }
    // One list of pieces, not a `Vec` per face: an allocation for each
    // face cost 1.6 M fuel for the bunny (visibility 11.6 → 10.0 M).
    let mut out: Vec<Piece> = Vec::with_capacity(n);
    let mut scratch = Scratch::default();
    let mut pieces: Vec<Poly> = Vec::new();
    for t in 0..n {
        if role[t] & 1 == 0 {
            continue;
        }
        let cand = &mut occ[start[t] as usize..start[t + 1] as usize];
        if cand.is_empty() {
            out.push((t, Poly::from_slice(faces.polygon(t))));
            continue;
        }
        cand.sort_unstable_by(|&a, &b| {
            faces.zrange[a as usize][0]
                .total_cmp(&faces.zrange[b as usize][0])
                .then(a.cmp(&b))
        });
        hide(faces, t, cand, &mut pieces, &mut scratch);
        out.extend(pieces.drain(..).map(|p| (t, p)));
    }
    out
}

/// Faces `i` and `j` overlap in their boxes: record which may hide which,
/// as (hidden, occluder), by the cheap tests (depth ranges, [`hides`], a
/// separating edge).
#[inline(never)]
fn pair(
    faces: &Faces,
    lines: &EdgeLines,
    role: &[u8],
    i: usize,
    j: usize,
    pairs: &mut Vec<(u32, u32)>,
) {
    let (ri, rj) = (role[i], role[j]);
    let (zi, zj) = (faces.zrange[i], faces.zrange[j]);
    // Not entirely behind the other's depth range.
    let ji = ri & 1 != 0 && rj & 2 != 0 && !(zj[0] > zi[1]);
    let ij = rj & 1 != 0 && ri & 2 != 0 && !(zi[0] > zj[1]);
    if !(ji || ij) {
        return;
    }
    // d = z_J − z_I, affine: J hides I where d < 0, I hides J where d > 0
    // (−d, the same values negated exactly, is what `occluder` evaluates
    // for the other order). Its range over each face's vertices.
    let (pi, pj) = (faces.polygon(i), faces.polygon(j));
    let (a, b) = (faces.plane[i], faces.plane[j]);
    let (da, db, dc) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let range = |poly: &[[f64; 2]]| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in poly {
            let v = da * p[0] + db * p[1] + dc;
            lo = min(lo, v);
            hi = max(hi, v);
        }
        (lo, hi)
    };
    let j_hides_i = ji && {
        let (lo, hi) = range(pj);
        hides(lo, hi, j < i)
    };
    let i_hides_j = ij && {
        let (lo, hi) = range(pi);
        hides(-hi, -lo, i < j)
    };
    if !(j_hides_i || i_hides_j) {
        return;
    }
    // Interiors that a separating axis keeps apart (faces sharing an edge
    // or a vertex) do not overlap.
    let (pi, pj) = (faces.polygon(i), faces.polygon(j));
    if lines.separated(faces, i, pj) || lines.separated(faces, j, pi) {
        return;
    }
    if j_hides_i {
        pairs.push((i as u32, j as u32));
    }
    if i_hides_j {
        pairs.push((j as u32, i as u32));
    }
}

/// Whether U may hide part of T by depth, from the range `lo..=hi` of
/// d = z_U − z_T over U's vertices: somewhere on U nearer than T's plane;
/// where the two are coplanar, U hides if `lower` (its index is lower).
/// Most neighbours of a face (curving away behind its plane) fail here.
#[inline(always)]
fn hides(lo: f64, hi: f64, lower: bool) -> bool {
    let coplanar = hi.abs() < DEPTH_EPS && lo.abs() < DEPTH_EPS;
    if coplanar {
        return lower;
    }
    // d ≥ 0 at every vertex of U: so on all of U.
    !(lo >= -DEPTH_EPS)
}

/// The range of d = z_U − z_T over U's vertices (d is affine: U hides T
/// where d < 0).
#[inline(always)]
fn depth_gap(faces: &Faces, t: usize, u: usize) -> (f64, f64) {
    let (pu, pt) = (faces.plane[u], faces.plane[t]);
    let (da, db, dc) = (pu[0] - pt[0], pu[1] - pt[1], pu[2] - pt[2]);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in faces.polygon(u) {
        let v = da * p[0] + db * p[1] + dc;
        lo = min(lo, v);
        hi = max(hi, v);
    }
    (lo, hi)
}

/// Face `t` minus what its occluder candidates `cand` (in order) hide of
/// it, into `pieces` (empty if nothing is left).
#[inline(never)]
fn hide(faces: &Faces, t: usize, cand: &[u32], pieces: &mut Vec<Poly>, scratch: &mut Scratch) {
    pieces.clear();
    pieces.push(Poly::from_slice(faces.polygon(t)));
    for &u in cand {
        if !occluder(faces, t, u as usize, scratch) {
            continue;
        }
        subtract(pieces, scratch);
        if pieces.is_empty() {
            return;
        }
    }
}

/// Per polygon vertex k of every face, the line of the edge from vertex
/// k − 1 to vertex k (the order the clips and tests walk the edges in) as
/// [a, b, c, tolerance], see [`edge_line`].
struct EdgeLines {
    lines: Vec<[f64; 4]>,
}

impl EdgeLines {
    fn new(faces: &Faces) -> EdgeLines {
        let mut lines = Vec::with_capacity(faces.points.len());
        for f in 0..faces.len() {
            let poly = faces.polygon(f);
            let mut p = poly[poly.len() - 1];
            for &q in poly {
                let (a, b, c) = edge_line(p, q);
                lines.push([a, b, c, EDGE_EPS * (a.abs() + b.abs())]);
                p = q;
            }
        }
        EdgeLines { lines }
    }

    fn of<'a>(&'a self, faces: &Faces, f: usize) -> &'a [[f64; 4]] {
        &self.lines[faces.start[f] as usize..faces.start[f + 1] as usize]
    }

    /// Whether `poly` lies on the outside of some edge line of face `f`
    /// (a separating axis of the two).
    #[inline]
    fn separated(&self, faces: &Faces, f: usize, poly: &[[f64; 2]]) -> bool {
        self.of(faces, f)
            .iter()
            .any(|&[a, b, c, tol]| poly.iter().all(|r| a * r[0] + b * r[1] + c <= tol))
    }
}

#[derive(Default)]
struct Scratch {
    /// The occluder found by [`occluder`].
    occ: Poly,
    a: Poly,
    split_in: Poly,
    split_out: Poly,
    next: Vec<Poly>,
}

/// What face `u` hides of the plane of face `t` — U where it is nearer,
/// U ∩ {z_U < z_T} — into `s.occ`; false if it has no area. Not clipped
/// to T: the pieces it is subtracted from lie in T, so the result is the
/// same, and an occluder clipped to T had edges along T's that split each
/// piece into slivers (bunny SVG: occluders and subtraction 11.2 → 5.1 M
/// fuel). [`pair`] has made the cheap tests.
fn occluder(faces: &Faces, t: usize, u: usize, s: &mut Scratch) -> bool {
    let up = faces.polygon(u);
    let (lo, hi) = depth_gap(faces, t, u);
    let coplanar = hi.abs() < DEPTH_EPS && lo.abs() < DEPTH_EPS;
    s.occ.clear();
    if coplanar || hi <= 0.0 {
        s.occ.extend_from_slice(up);
        return true;
    }
    let (pu, pt) = (faces.plane[u], faces.plane[t]);
    let (da, db, dc) = (pu[0] - pt[0], pu[1] - pt[1], pu[2] - pt[2]);
    // Keep −d ≥ 0.
    clip_keep(up, &mut s.occ, -da, -db, -dc);
    s.occ.len() >= 3 && area2(&s.occ) >= AREA_EPS
}

/// The line through p → q as (a, b, c): a·x + b·y + c ≥ 0 on the inside of
/// a positive-area polygon (`area2` > 0) with that edge.
#[inline]
fn edge_line(p: [f64; 2], q: [f64; 2]) -> (f64, f64, f64) {
    // cross(q − p, r − p) = (qx − px)(ry − py) − (qy − py)(rx − px) ≥ 0 inside.
    let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
    (-ey, ex, ey * p[0] - ex * p[1])
}

/// Clip convex `src` to a·x + b·y + c ≥ 0 into `dst`.
fn clip_keep(src: &[[f64; 2]], dst: &mut Poly, a: f64, b: f64, c: f64) {
    dst.clear();
    let Some(&last) = src.last() else { return };
    let mut p = last;
    let mut dp = a * p[0] + b * p[1] + c;
    for &q in src {
        let dq = a * q[0] + b * q[1] + c;
        if (dp >= 0.0) != (dq >= 0.0) {
            let t = dp / (dp - dq);
            dst.push([p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t]);
        }
        if dq >= 0.0 {
            dst.push(q);
        }
        (p, dp) = (q, dq);
    }
}

/// Split convex `src` by the line a·x + b·y + c = 0 into the part ≥ 0
/// (`inside`) and the part < 0 (`outside`), sharing the cut exactly.
#[inline(never)]
fn split(src: &[[f64; 2]], inside: &mut Poly, outside: &mut Poly, a: f64, b: f64, c: f64) {
    inside.clear();
    outside.clear();
    let Some(&last) = src.last() else { return };
    let mut p = last;
    let mut dp = a * p[0] + b * p[1] + c;
    for &q in src {
        let dq = a * q[0] + b * q[1] + c;
        if (dp >= 0.0) != (dq >= 0.0) {
            let t = dp / (dp - dq);
            let x = [p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t];
            inside.push(x);
            outside.push(x);
        }
        if dq >= 0.0 {
            inside.push(q);
        } else {
            outside.push(q);
        }
        (p, dp) = (q, dq);
    }
}

/// `pieces` minus the convex occluder `s.occ`, in place.
fn subtract(pieces: &mut Vec<Poly>, s: &mut Scratch) {
    let occ = std::mem::take(&mut s.occ);
    let (mut ol, mut oh) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &occ {
        ol = [min(ol[0], p[0]), min(ol[1], p[1])];
        oh = [max(oh[0], p[0]), max(oh[1], p[1])];
    }
    s.next.clear();
    for piece in pieces.drain(..) {
        // Quick reject: the piece's box misses the occluder's.
        let (mut pl, mut ph) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &piece {
            pl = [min(pl[0], p[0]), min(pl[1], p[1])];
            ph = [max(ph[0], p[0]), max(ph[1], p[1])];
        }
        if pl[0] >= oh[0] || ph[0] <= ol[0] || pl[1] >= oh[1] || ph[1] <= ol[1] {
            s.next.push(piece);
            continue;
        }
        let mark = s.next.len();
        if !cut(&piece, &occ, s) {
            // The occluder does not overlap the piece: keep it whole
            // rather than as fragments.
            s.next.truncate(mark);
            s.next.push(piece);
        }
    }
    std::mem::swap(pieces, &mut s.next);
    s.occ = occ;
}

/// Cut convex `piece` along the edge lines of convex `occ`: the parts
/// outside go to `s.next`, the part inside is dropped. False if the two
/// do not overlap (with area). An edge line that leaves every vertex on
/// its inside (or within [`EDGE_EPS`] of it) cuts nothing and is skipped
/// without copying: most of an occluder's edges miss a given piece.
#[inline(never)]
fn cut(piece: &[[f64; 2]], occ: &[[f64; 2]], s: &mut Scratch) -> bool {
    // The part still inside: `piece` itself until the first cut, then `s.a`.
    let mut cut_yet = false;
    let mut p = occ[occ.len() - 1];
    for &q in occ {
        let (a, b, c) = edge_line(p, q);
        p = q;
        let tol = EDGE_EPS * (a.abs() + b.abs());
        let cur: &[[f64; 2]] = if cut_yet { &s.a } else { piece };
        let (mut inside, mut outside) = (false, false);
        for r in cur {
            let d = a * r[0] + b * r[1] + c;
            inside |= d > tol;
            outside |= d < -tol;
        }
        if !outside {
            continue;
        }
        if !inside {
            return false;
        }
        split(cur, &mut s.split_in, &mut s.split_out, a, b, c);
        if s.split_out.len() >= 3 && area2(&s.split_out) >= AREA_EPS {
            s.next.push(std::mem::take(&mut s.split_out));
        }
        std::mem::swap(&mut s.a, &mut s.split_in);
        cut_yet = true;
        if s.a.len() < 3 || area2(&s.a) < AREA_EPS {
            return false;
        }
    }
    true
}

/// `x` as an integer ordered as `f64::total_cmp` orders floats.
#[inline]
fn total_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// Faces binned by bounding box into square cells.
struct Grid {
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
    /// Per face, the cell (x, y) of its box's low corner.
    lo: Vec<[u32; 2]>,
}

impl Grid {
    fn new(faces: &Faces, include: &dyn Fn(usize) -> bool, width: u32, height: u32) -> Grid {
        // Cells about the size of a face's box: a face then covers about
        // 2 × 2 cells holding a few faces each. Sized from the image area
        // instead (cells of 4 mean faces), the cell scan was a third of
        // the bunny's visibility cost.
        let (mut n, mut side) = (0usize, 0.0f64);
        for f in (0..faces.len()).filter(|&f| include(f)) {
            let b = faces.bbox[f];
            side += (b[2] - b[0]).max(b[3] - b[1]);
            n += 1;
        }
        let cell = (side / n.max(1) as f64).clamp(2.0, 256.0);
        let nx = ((width as f64 / cell).ceil() as usize).max(1);
        let ny = ((height as f64 / cell).ceil() as usize).max(1);
        let range = |f: usize| {
            let b = faces.bbox[f];
            let c = |v: f64, n: usize| ((v / cell).floor() as usize).min(n - 1);
            (c(b[0], nx), c(b[1], ny), c(b[2], nx), c(b[3], ny))
        };
        let mut count = vec![0u32; nx * ny + 1];
        for f in 0..faces.len() {
            if include(f) {
                let (x0, y0, x1, y1) = range(f);
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        count[y * nx + x + 1] += 1;
                    }
                }
            }
        }
        for i in 0..nx * ny {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[nx * ny] as usize];
        // Filled in order of the boxes' left edges, so that each cell's
        // faces are sorted by it: the pair scan stops at the first face
        // right of the current one's box.
        // As integers (the IEEE total order of the left edge, then the
        // face): sorting by a closure over the boxes cost 0.8 M fuel for
        // the bunny, this 0.1 M.
        let mut order: Vec<(u64, u32)> = (0..faces.len())
            .filter(|&f| include(f))
            .map(|f| (total_key(faces.bbox[f][0]), f as u32))
            .collect();
        order.sort_unstable();
        for &(_, f) in &order {
            let (x0, y0, x1, y1) = range(f as usize);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = y * nx + x;
                    items[fill[c] as usize] = f;
                    fill[c] += 1;
                }
            }
        }
        let lo = (0..faces.len())
            .map(|f| {
                let (x0, y0, _, _) = range(f);
                [x0 as u32, y0 as u32]
            })
            .collect();
        Grid {
            nx,
            ny,
            start: count,
            items,
            lo,
        }
    }

    fn cell(&self, x: usize, y: usize) -> &[u32] {
        let i = y * self.nx + x;
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}
