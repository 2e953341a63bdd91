//! wireframe: antialiased lines along the triangle edges — all of them (`mode: "wireframe"`) or the visible ones over the solid (`"solid+wireframe"`).
//!
//! Alone it reads nothing but the setup's edges. Over the solid it reads
//! `raster.tri`, `raster.depth` and the surface colour (`shade.color` /
//! `stroke.color`, 3 channels, or `transparency.color`, premultiplied 4).
//! Writes `wireframe.color` (tile, f32 ×4, premultiplied r, g, b, a in the
//! lighting space) and `wireframe.coverage` (tile, f32: the lines' coverage
//! of each sample). Present only in the two wireframe modes.
//!
//! Each original edge of a binned sub-triangle is a segment in sample
//! space; the samples within reach of it, found row by row from the strip
//! around the segment (work follows the line's length × width, not its
//! box), take the box-filtered coverage of their distance to the segment
//! ([`line_coverage`]). Overlapping lines (the two triangles of a shared
//! edge, crossings) take the larger coverage, so a shared edge drawn twice
//! is drawn once. Over the solid, a line sample is kept where the edge's own
//! triangle is the visible one, where no surface is, or where the line's
//! depth (interpolated along the segment, exact for NDC depth) is no deeper
//! than the visible surface plus that surface's depth change over the line's
//! reach: hidden edges vanish, visible ones do not speckle.
//! Bins must be widened by the reach ([`Layers::bin_margin`](super::raster::Layers)),
//! as lines spill past their triangles.

use std::sync::Arc;

use super::raster::{Setup, NONE};
use super::stroke::{line_coverage, Line};
use super::transparency::{four_of, Layer, NoLayer, OpaqueLayer, PremultipliedLayer};
use crate::graph::{Format, Graph, PlaneId, Scope};
use crate::simd::F4;

/// What the lines are drawn over: the solid render.
#[derive(Clone, Copy, Debug)]
pub struct Under {
    pub tri: PlaneId,
    pub depth: PlaneId,
    /// 3 channels (opaque where `tri` is covered) or 4 (premultiplied).
    pub color: PlaneId,
    /// With a premultiplied `color` (`transparency.color`): the opaque
    /// colour, what `color` holds in the tiles without translucent
    /// triangles (where the transparency pass leaves it zero).
    pub opaque: Option<PlaneId>,
}

/// How far (samples) from an edge a line of `width` pixels at `factor`
/// samples per pixel reaches: the bin margin the setup needs.
pub fn reach(width: f32, factor: u32) -> f32 {
    0.5 * width * factor as f32 + 0.5
}

/// Declare the wireframe pass: `line` along the edges of `setup`, over `under` if given.
pub fn add(graph: &mut Graph, setup: Arc<Setup>, under: Option<Under>, line: Line) -> PlaneId {
    let four = under.is_some_and(|u| graph.desc(u.color).channels == 4);
    let mut pass = graph.pass("wireframe");
    if let Some(u) = under {
        pass.read(u.tri).read(u.depth).read(u.color);
        if let (true, Some(opaque)) = (four, u.opaque) {
            pass.read(opaque);
        }
    }
    let out = pass.write("color", Format::F32, 4, Scope::Tile);
    pass.write("coverage", Format::F32, 1, Scope::Tile);
    pass.run(move |ctx| {
        let t = ctx.tile;
        if setup.tile_is_empty(t.index) {
            return Ok(());
        }
        let (tw, th) = t.sample_size();
        let (ox, oy) = t.sample_origin();
        let n = (tw * th) as usize;
        let depth_test = under.map(|_| (ctx.inputs[0].u32(0), ctx.inputs[1].f32(0)));
        let [color, coverage] = &mut ctx.outputs[..] else {
            crate::bail!("wireframe: expected two outputs")
        };
        let cov = &mut coverage.f32_mut(0)[..n];
        cover_tile(
            &setup,
            t.index,
            (ox, oy, tw, th),
            t.factor,
            line.width,
            depth_test,
            cov,
        );
        let mut out = color.f32_channels_mut();
        let [r, g, b, a] = &mut out[..] else {
            crate::bail!("wireframe: expected 4 channels")
        };
        let out = [&mut r[..n], &mut g[..n], &mut b[..n], &mut a[..n]];
        // The opaque colour where the premultiplied one is left zero.
        let opaque = (four && setup.translucent_bin_of(t.index).is_empty())
            .then(|| ctx.inputs.get(3))
            .flatten();
        let c = under.map(|_| opaque.unwrap_or(&ctx.inputs[2]));
        match (depth_test, c) {
            (Some((ids, _)), Some(c)) if !four || opaque.is_some() => {
                let rgb = [0, 1, 2].map(|k| &c.f32(k)[..n]);
                over(line.color, cov, out, &OpaqueLayer(&ids[..n], rgb));
            }
            (_, Some(c)) => {
                let rgba = [0, 1, 2, 3].map(|k| &c.f32(k)[..n]);
                over(line.color, cov, out, &PremultipliedLayer(rgba));
            }
            _ => over(line.color, cov, out, &NoLayer),
        }
        Ok(())
    });
    out
}

/// The lines (`color`, coverage `cov`) over `under`, premultiplied, into
/// `out`, four samples at a time: the same operations as one at a time, so
/// the same bits. The one-at-a-time loop, with the surface's kind tested
/// per sample, was 100 fuel a sample: the teapot of the reference's
/// solid+wireframe example 311.7 → 165.9 M wasm fuel.
#[inline(always)]
fn over(color: [f32; 3], cov: &[f32], out: [&mut [f32]; 4], under: &impl Layer) {
    let n = cov.len();
    let lanes = n / 4 * 4;
    let [r, g, b, a] = out;
    let (one, line) = (F4::splat(1.0), color.map(F4::splat));
    for s in (0..lanes).step_by(4) {
        let k = F4::load(&four_of(cov, s));
        let rest = one.sub(k);
        let [ur, ug, ub, ua] = under.four(s);
        let mix = |l: F4, u: F4| l.mul(k).add(u.mul(rest));
        let planes = [&mut *r, &mut *g, &mut *b, &mut *a];
        let values = [
            mix(line[0], ur),
            mix(line[1], ug),
            mix(line[2], ub),
            k.add(ua.mul(rest)),
        ];
        for (plane, v) in planes.into_iter().zip(values) {
            if let Ok(d) = <&mut [f32; 4]>::try_from(&mut plane[s..s + 4]) {
                v.store(d);
            }
        }
    }
    for s in lanes..n {
        let (k, [ur, ug, ub, ua]) = (cov[s], under.one(s));
        let rest = 1.0 - k;
        r[s] = color[0] * k + ur * rest;
        g[s] = color[1] * k + ug * rest;
        b[s] = color[2] * k + ub * rest;
        a[s] = k + ua * rest;
    }
}

/// The lines' coverage of each sample of tile `tile` (`rect` = x, y, w, h in
/// samples), into `cov`; `depth_test`: the solid's `raster.tri` and
/// `raster.depth` to hide edges behind it.
pub fn cover_tile(
    setup: &Setup,
    tile: usize,
    rect: (u32, u32, u32, u32),
    factor: u32,
    width: f32,
    depth_test: Option<(&[u32], &[f32])>,
    cov: &mut [f32],
) {
    let (ox, oy, tw, th) = rect;
    cov.fill(0.0);
    let half = 0.5 * width * factor as f32;
    let reach = reach(width, factor);
    let fix = 1.0 / 256.0;
    for &i in setup
        .bin_of(tile)
        .iter()
        .chain(setup.translucent_bin_of(tile))
    {
        let (xs, ys) = (setup.xs[i as usize], setup.ys[i as usize]);
        let [dzdx, dzdy, dz0] = setup.depth[i as usize];
        let mask = setup.edge_mask[i as usize];
        for k in 0..3 {
            if mask & (1 << k) == 0 {
                continue;
            }
            let j = (k + 1) % 3;
            // Endpoints in sample space; depth from the triangle's plane.
            let (ax, ay) = (xs[k] as f32 * fix, ys[k] as f32 * fix);
            let (bx, by) = (xs[j] as f32 * fix, ys[j] as f32 * fix);
            let za = dzdx * ax + dzdy * ay + dz0;
            let zb = dzdx * bx + dzdy * by + dz0;
            let seg = Segment {
                a: (ax - ox as f32, ay - oy as f32),
                b: (bx - ox as f32, by - oy as f32),
                z: (za, zb),
                id: i,
            };
            seg.cover(setup, (tw, th), half, reach, depth_test, cov);
        }
    }
}

/// One edge, in tile-local sample coordinates, with its end depths.
struct Segment {
    a: (f32, f32),
    b: (f32, f32),
    z: (f32, f32),
    id: u32,
}

impl Segment {
    fn cover(
        &self,
        setup: &Setup,
        (tw, th): (u32, u32),
        half: f32,
        reach: f32,
        depth_test: Option<(&[u32], &[f32])>,
        cov: &mut [f32],
    ) {
        let ((ax, ay), (bx, by)) = (self.a, self.b);
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        let len = len2.sqrt();
        // Rows whose sample centres (row + 0.5) are within reach.
        let row_lo = (ay.min(by) - reach - 0.5).ceil().max(0.0);
        let row_hi = (ay.max(by) + reach - 0.5).floor().min(th as f32 - 1.0);
        if row_lo > row_hi {
            return;
        }
        let (box_lo, box_hi) = (ax.min(bx) - reach, ax.max(bx) + reach);
        for row in row_lo as usize..=row_hi as usize {
            let yc = row as f32 + 0.5;
            // The strip |n·(p − a)| ≤ reach around the segment's line, cut by
            // the row, within the segment's box: a superset of the capsule.
            let (mut lo, mut hi) = (box_lo, box_hi);
            if dy.abs() > 1e-6 * len {
                let mid = ax + dx * (yc - ay) / dy;
                let w = (reach * len / dy).abs();
                lo = lo.max(mid - w);
                hi = hi.min(mid + w);
            } else if (yc - ay).abs() > reach {
                continue;
            }
            let c_lo = (lo - 0.5).ceil().max(0.0);
            let c_hi = (hi - 0.5).floor().min(tw as f32 - 1.0);
            if c_lo > c_hi {
                continue;
            }
            for c in c_lo as usize..=c_hi as usize {
                let (px, py) = (c as f32 + 0.5 - ax, yc - ay);
                // The nearest point of the segment: parameter t along it.
                let t = if len2 > 0.0 {
                    ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (px - t * dx, py - t * dy);
                let d = (ex * ex + ey * ey).sqrt();
                let k = line_coverage(d, half);
                if k <= 0.0 {
                    continue;
                }
                let s = row * tw as usize + c;
                if let Some((ids, depth)) = depth_test {
                    let id = ids[s];
                    if id != NONE && id != self.id {
                        let z = self.z.0 + (self.z.1 - self.z.0) * t;
                        let [gx, gy, _] = setup.depth[id as usize];
                        let tolerance = (gx.abs() + gy.abs()) * (reach + 1.0) + 1e-6;
                        if z > depth[s] + tolerance {
                            continue;
                        }
                    }
                }
                if k > cov[s] {
                    cov[s] = k;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Mat4;

    use super::*;
    use crate::geometry::MeshBuilder;
    use crate::graph::FrameSize;
    use crate::passes::raster::{rasterize_tile, Layers, RasterParams};

    /// Distance from sample centre (x + 0.5, y + 0.5) to segment a–b.
    fn distance(x: u32, y: u32, a: (f32, f32), b: (f32, f32)) -> f32 {
        let (px, py) = (x as f32 + 0.5 - a.0, y as f32 + 0.5 - a.1);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = ((px * dx + py * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        ((px - t * dx).powi(2) + (py - t * dy).powi(2)).sqrt()
    }

    #[test]
    fn lines_cover_the_edges_and_nothing_else() {
        // One triangle in a 64×64 tile (identity view-projection).
        let mut b = MeshBuilder::default();
        let ndc = [[-0.7f32, -0.6, 0.5], [0.8, -0.2, 0.5], [-0.1, 0.75, 0.5]];
        b.positions = ndc.iter().map(|p| p.map(|c| c as f64)).collect();
        b.indices = vec![[0, 1, 2]];
        let mut mesh = b.finish();
        mesh.positions = ndc.to_vec();
        let frame = FrameSize {
            width: 64,
            height: 64,
            factor: 1,
        };
        let width = 1.5;
        let setup = Setup::layered(
            &mesh,
            Mat4::IDENTITY,
            frame,
            RasterParams {
                cull_backface: false,
                flip_winding: false,
            },
            Layers {
                bin_margin: reach(width, 1),
                ..Layers::default()
            },
        );
        let mut cov = vec![0.0; 64 * 64];
        cover_tile(&setup, 0, (0, 0, 64, 64), 1, width, None, &mut cov);
        let v: Vec<(f32, f32)> = ndc
            .iter()
            .map(|p| ((p[0] * 0.5 + 0.5) * 64.0, (0.5 - p[1] * 0.5) * 64.0))
            .collect();
        let mut on = 0;
        for y in 0..64 {
            for x in 0..64 {
                let d = (0..3)
                    .map(|k| distance(x, y, v[k], v[(k + 1) % 3]))
                    .fold(f32::INFINITY, f32::min);
                let want = line_coverage(d, 0.5 * width);
                let got = cov[(y * 64 + x) as usize];
                // Vertices are snapped to 1/256 sample: a hair of slack.
                assert!((got - want).abs() < 0.01, "({x}, {y}): {got} vs {want}");
                on += (got > 0.0) as usize;
            }
        }
        // The lines are there: about perimeter × width samples.
        assert!(on > 150, "{on} samples on the lines");
    }

    #[test]
    fn hidden_edges_are_not_drawn_over_the_solid() {
        // A small square behind a big one: its edges are hidden; the big
        // one's are drawn, including the outer half beyond its silhouette.
        let mut b = MeshBuilder::default();
        let ndc: Vec<[f32; 3]> = vec![
            [-0.5, -0.5, 0.3],
            [0.5, -0.5, 0.3],
            [0.5, 0.5, 0.3],
            [-0.5, 0.5, 0.3],
            [-0.25, -0.25, 0.6],
            [0.25, -0.25, 0.6],
            [0.25, 0.25, 0.6],
            [-0.25, 0.25, 0.6],
        ];
        b.positions = ndc.iter().map(|p| p.map(|c| c as f64)).collect();
        b.indices = vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
        let mut mesh = b.finish();
        mesh.positions = ndc;
        let frame = FrameSize {
            width: 64,
            height: 64,
            factor: 1,
        };
        let width = 1.0;
        let setup = Setup::layered(
            &mesh,
            Mat4::IDENTITY,
            frame,
            RasterParams {
                cull_backface: true,
                flip_winding: false,
            },
            Layers {
                bin_margin: reach(width, 1),
                ..Layers::default()
            },
        );
        let (mut ids, mut depth) = (vec![0u32; 64 * 64], vec![0f32; 64 * 64]);
        rasterize_tile(&setup, 0, (0, 0, 64, 64), &mut ids, &mut depth);
        let mut cov = vec![0.0; 64 * 64];
        let test = Some((&ids[..], &depth[..]));
        cover_tile(&setup, 0, (0, 0, 64, 64), 1, width, test, &mut cov);
        let at = |x: usize, y: usize| cov[y * 64 + x];
        // The small square's left and top edges (column 24, row 24) are
        // hidden; checked away from the big square's diagonal (x + y = 64).
        for k in 24..38 {
            assert_eq!(at(23, k) + at(24, k), 0.0, "hidden left edge at row {k}");
            assert_eq!(at(k, 23) + at(k, 24), 0.0, "hidden top edge at column {k}");
        }
        // Without the solid in front, they are drawn.
        let mut alone = vec![0.0; 64 * 64];
        cover_tile(&setup, 0, (0, 0, 64, 64), 1, width, None, &mut alone);
        assert!(alone[30 * 64 + 24] > 0.4 && alone[24 * 64 + 30] > 0.4);
        // The big square's edges (16 and 48): both sides, all along.
        for k in 18..46 {
            assert!(at(15, k) > 0.4 && at(16, k) > 0.4, "left edge at row {k}");
            assert!(at(k, 47) > 0.4 && at(k, 48) > 0.4, "bottom edge at {k}");
        }
        // The diagonal shared by the big square's triangles is an edge too.
        assert!(at(32, 31) > 0.4 || at(31, 32) > 0.4 || at(32, 32) > 0.4);
        // Inside the faces, away from edges: nothing.
        assert_eq!(at(20, 40), 0.0);
        assert_eq!(at(40, 20), 0.0);
    }
}
