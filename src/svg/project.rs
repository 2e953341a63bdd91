//! Projection: mesh triangles to screen-space convex polygons with depth planes.
//!
//! Each triangle goes to clip space with the camera's f64 matrix, is clipped
//! in homogeneous space against the near plane and the four sides of the
//! viewport (Sutherland–Hodgman, like the raster's setup, but tight: nothing
//! outside the image can be visible), then divided by w. The result is a
//! convex polygon in pixels (y down), wound so its `area2` is positive, with
//! the plane `z = a·x + b·y + c` of its NDC depth: a planar face's NDC depth
//! is affine in screen space, for perspective too, which is what makes the
//! visibility of `visibility.rs` exact.

use glam::{DMat4, DVec4};

use super::{max, min};
use crate::geometry::Mesh;

/// Label of a polygon edge made by a clipping plane (not a mesh edge).
pub const CLIP_EDGE: u8 = 3;

/// The projected faces, structure of arrays, indexed by face (not by mesh triangle).
#[derive(Debug, Default)]
pub struct Faces {
    /// Polygon vertices of face `f`: `points[start[f]..start[f + 1]]`.
    pub points: Vec<[f64; 2]>,
    /// Per polygon vertex: which triangle edge (0, 1, 2: vertex k → k+1 of
    /// the mesh triangle) the polygon edge starting there lies on, or [`CLIP_EDGE`].
    pub labels: Vec<u8>,
    pub start: Vec<u32>,
    /// NDC depth plane [a, b, c]: z = a·x + b·y + c at pixel (x, y).
    pub plane: Vec<[f64; 3]>,
    /// Depth range over the polygon's vertices.
    pub zrange: Vec<[f64; 2]>,
    /// Bounding box [x0, y0, x1, y1] in pixels.
    pub bbox: Vec<[f64; 4]>,
    /// The mesh triangle.
    pub source: Vec<u32>,
    /// The wound normal points away from the viewer (shading flips it).
    pub back: Vec<bool>,
    /// The outside of the surface faces away from the viewer (`back`,
    /// swapped for an inside-out mesh): what back-face culling drops.
    pub facing_away: Vec<bool>,
}

impl Faces {
    pub fn len(&self) -> usize {
        self.source.len()
    }

    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }

    pub fn polygon(&self, f: usize) -> &[[f64; 2]] {
        &self.points[self.start[f] as usize..self.start[f + 1] as usize]
    }

    pub fn labels_of(&self, f: usize) -> &[u8] {
        &self.labels[self.start[f] as usize..self.start[f + 1] as usize]
    }

    /// NDC depth of face `f` at pixel `p`.
    #[inline]
    pub fn depth(&self, f: usize, p: [f64; 2]) -> f64 {
        let [a, b, c] = self.plane[f];
        a * p[0] + b * p[1] + c
    }
}

#[derive(Clone, Copy)]
struct ClipVert {
    p: DVec4,
    label: u8,
}

/// Twice the signed area of a polygon (positive: the winding faces use).
#[inline]
pub fn area2(poly: &[[f64; 2]]) -> f64 {
    let Some(&last) = poly.last() else { return 0.0 };
    let mut a = last;
    let mut s = 0.0;
    for &b in poly {
        s += a[0] * b[1] - b[0] * a[1];
        a = b;
    }
    s
}

/// Project every triangle of `mesh` through `view_proj` onto a `width` ×
/// `height` pixel image; `keep(facing_away)` decides which faces are kept.
pub fn project(
    mesh: &Mesh,
    view_proj: DMat4,
    width: u32,
    height: u32,
    flip_winding: bool,
    keep: impl Fn(bool) -> bool,
) -> Faces {
    let (w, h) = (width as f64, height as f64);
    // Per vertex: clip position, outcode and, inside the view volume, the
    // screen point and depth. A triangle whose three vertices are inside
    // (nearly all of them) takes these as they are instead of going through
    // the clipper and dividing per corner (bunny SVG: project 5.7 → 1.6 M fuel).
    let verts: Vec<Vert> = mesh
        .positions
        .iter()
        .map(|p| {
            let c = view_proj * DVec4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
            let code = (c.z < 0.0) as u8
                | ((c.x > c.w) as u8) << 1
                | ((c.x < -c.w) as u8) << 2
                | ((c.y > c.w) as u8) << 3
                | ((c.y < -c.w) as u8) << 4;
            let finite = c.is_finite();
            let (screen, z) = to_screen(c, w, h);
            // `inside`: usable as is (no clipping, a finite screen point).
            let inside = code == 0 && finite && screen[0].is_finite() && screen[1].is_finite();
            Vert {
                clip: c,
                code: code | ((!finite) as u8) << 5,
                inside,
                screen,
                z,
            }
        })
        .collect();
    let mut faces = Faces {
        start: vec![0],
        ..Faces::default()
    };
    let n_tri = mesh.indices.len();
    faces.points.reserve(n_tri * 3);
    faces.labels.reserve(n_tri * 3);
    let mut clipper = Clipper::default();
    for (t, tri) in mesh.indices.iter().enumerate() {
        let v = tri.map(|i| &verts[i as usize]);
        if !(v[0].inside & v[1].inside & v[2].inside) {
            // All outside one plane (bits 0–4), or a vertex not finite (bit 5).
            let (c0, c1, c2) = (v[0].code, v[1].code, v[2].code);
            if (c0 & c1 & c2) & 31 == 0 && (c0 | c1 | c2) & 32 == 0 {
                clipper.clip(&mut faces, v.map(|v| v.clip), t, w, h, flip_winding, &keep);
            }
            continue;
        }
        let mut sc = [v[0].screen, v[1].screen, v[2].screen];
        // Culled here, before the call: wasmi charges a block's fuel on
        // entry, so a test that returns early from a long function pays
        // for the whole function (measured: an empty early-out loop over
        // the bunny's triangles cost 480 fuel a triangle with the clipper
        // inlined into it).
        let a = area2(&sc);
        if !(a.abs() > 1e-9) || !keep((a > 0.0) != flip_winding) {
            continue;
        }
        let mut dp = [v[0].z, v[1].z, v[2].z];
        push_face(&mut faces, &mut sc, &mut dp, &[0, 1, 2], a, t, flip_winding);
    }
    faces
}

/// Scratch of the near- and side-plane clipper, for the triangles that
/// cross the view volume's boundary.
#[derive(Default)]
struct Clipper {
    poly: Vec<ClipVert>,
    tmp: Vec<ClipVert>,
    screen: Vec<[f64; 2]>,
    depth: Vec<f64>,
    labels: Vec<u8>,
}

impl Clipper {
    /// Clip triangle `t` (clip-space corners `v`) to the view volume and
    /// add what is left to `faces`. Out of line: rare, and long.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn clip(
        &mut self,
        faces: &mut Faces,
        v: [DVec4; 3],
        t: usize,
        w: f64,
        h: f64,
        flip_winding: bool,
        keep: &impl Fn(bool) -> bool,
    ) {
        let (poly, tmp) = (&mut self.poly, &mut self.tmp);
        poly.clear();
        poly.extend((0..3).map(|k| ClipVert {
            p: v[k],
            label: k as u8,
        }));
        for plane in CLIP_PLANES {
            clip_polygon(poly, tmp, plane);
            std::mem::swap(poly, tmp);
            if poly.len() < 3 {
                return;
            }
        }
        self.screen.clear();
        self.depth.clear();
        for c in poly.iter() {
            // z ≥ 0 and |x|, |y| ≤ w after clipping: w > 0 unless the
            // vertex is the eye itself, which the finite check drops.
            let (p, z) = to_screen(c.p, w, h);
            self.screen.push(p);
            self.depth.push(z);
        }
        if !self
            .screen
            .iter()
            .all(|p| p[0].is_finite() && p[1].is_finite())
        {
            return;
        }
        let a = area2(&self.screen);
        if !(a.abs() > 1e-9) || !keep((a > 0.0) != flip_winding) {
            return;
        }
        self.labels.clear();
        self.labels.extend(poly.iter().map(|c| c.label));
        push_face(
            faces,
            &mut self.screen,
            &mut self.depth,
            &self.labels,
            a,
            t,
            flip_winding,
        );
    }
}

/// The view volume in clip space, one signed distance per bounding plane
/// (inside where all are ≥ 0): in front of the near plane (z ≥ 0), then
/// |x| ≤ w and |y| ≤ w. Faces are clipped against them here, edges in
/// [`super::edges`].
pub(super) const CLIP_PLANES: [fn(DVec4) -> f64; 5] = [
    |p| p.z,
    |p| p.w - p.x,
    |p| p.w + p.x,
    |p| p.w - p.y,
    |p| p.w + p.y,
];

/// A mesh vertex in clip space (see [`project`]).
struct Vert {
    clip: DVec4,
    /// Outcode: bit 0 behind the near plane, 1–4 outside a side, 5 not finite.
    code: u8,
    inside: bool,
    screen: [f64; 2],
    z: f64,
}

/// Pixel position (y down) and NDC depth of a clip-space point.
#[inline(always)]
fn to_screen(c: DVec4, w: f64, h: f64) -> ([f64; 2], f64) {
    let iw = 1.0 / c.w;
    (
        [(c.x * iw * 0.5 + 0.5) * w, (0.5 - c.y * iw * 0.5) * h],
        c.z * iw,
    )
}

/// Add the screen polygon of triangle `t` (its points, depths, edge
/// labels and `area2` `a`, not degenerate, not culled) to `faces`, wound to
/// positive area.
fn push_face(
    faces: &mut Faces,
    screen: &mut [[f64; 2]],
    depth: &mut [f64],
    labels: &[u8],
    a: f64,
    t: usize,
    flip_winding: bool,
) {
    // Screen y points down: a triangle counter-clockwise in NDC (its
    // wound normal towards the viewer) has a negative area here.
    let back = a > 0.0;
    let facing_away = back != flip_winding;
    let n = screen.len();
    if a < 0.0 {
        // Reverse to positive area; the edge starting at new vertex j
        // is the old edge starting at old vertex n − 2 − j.
        screen.reverse();
        depth.reverse();
        faces
            .labels
            .extend((0..n).map(|j| labels[(2 * n - 2 - j) % n]));
    } else {
        faces.labels.extend_from_slice(labels);
    }
    // The depth plane through the fan triangle of largest area (all
    // vertices lie on the face's plane; the largest triangle is the
    // best conditioned).
    let (mut best, mut best_area) = (1, 0.0);
    for k in 1..n - 1 {
        let ar = area2(&[screen[0], screen[k], screen[k + 1]]).abs();
        if ar > best_area {
            (best, best_area) = (k, ar);
        }
    }
    let (p0, p1, p2) = (screen[0], screen[best], screen[best + 1]);
    let (z0, z1, z2) = (depth[0], depth[best], depth[best + 1]);
    let (ux, uy, uz) = (p1[0] - p0[0], p1[1] - p0[1], z1 - z0);
    let (vx, vy, vz) = (p2[0] - p0[0], p2[1] - p0[1], z2 - z0);
    let det = ux * vy - uy * vx;
    let dzdx = (uz * vy - vz * uy) / det;
    let dzdy = (vz * ux - uz * vx) / det;
    let c = z0 - dzdx * p0[0] - dzdy * p0[1];
    let mut bb = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut zr = [f64::INFINITY, f64::NEG_INFINITY];
    for (p, &z) in screen.iter().zip(depth.iter()) {
        bb = [
            min(bb[0], p[0]),
            min(bb[1], p[1]),
            max(bb[2], p[0]),
            max(bb[3], p[1]),
        ];
        zr = [min(zr[0], z), max(zr[1], z)];
    }
    faces.points.extend_from_slice(screen);
    faces.start.push(faces.points.len() as u32);
    faces.plane.push([dzdx, dzdy, c]);
    faces.zrange.push(zr);
    faces.bbox.push(bb);
    faces.source.push(t as u32);
    faces.back.push(back);
    faces.facing_away.push(facing_away);
}

/// One Sutherland–Hodgman step: keep the part of `src` where `dist ≥ 0`.
fn clip_polygon(src: &[ClipVert], dst: &mut Vec<ClipVert>, dist: fn(DVec4) -> f64) {
    dst.clear();
    for i in 0..src.len() {
        let a = src[i];
        let b = src[(i + 1) % src.len()];
        let (da, db) = (dist(a.p), dist(b.p));
        if da >= 0.0 {
            dst.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            dst.push(ClipVert {
                p: a.p + (b.p - a.p) * t,
                // Leaving: the new edge runs along the plane. Entering: it
                // continues the original edge a → b.
                label: if da >= 0.0 { CLIP_EDGE } else { a.label },
            });
        }
    }
}

/// The mesh edges of a projected face that survived clipping: the mesh
/// vertices (a, b) and the screen segment, which runs from a's side to b's.
pub fn face_edges<'a>(
    faces: &'a Faces,
    mesh: &'a Mesh,
    f: usize,
) -> impl Iterator<Item = ([u32; 2], [[f64; 2]; 2])> + 'a {
    let poly = faces.polygon(f);
    let labels = faces.labels_of(f);
    let tri = mesh.indices[faces.source[f] as usize];
    let n = poly.len();
    // Front-facing polygons were reversed to positive area: their edges
    // run against the triangle's.
    let reversed = !faces.back[f];
    (0..n).filter_map(move |i| {
        let k = labels[i];
        (k != CLIP_EDGE).then(|| {
            let (a, b) = (tri[k as usize], tri[(k as usize + 1) % 3]);
            let ends = if reversed { [b, a] } else { [a, b] };
            (ends, [poly[i], poly[(i + 1) % n]])
        })
    })
}
