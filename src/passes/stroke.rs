//! stroke: draws the visible triangle edges (`stroke: (color, width)`, and per group `highlight`'s `stroke`, `stroke_width`) over the shaded samples.
//!
//! Reads `raster.tri` and `shade.color` (tile). Writes `stroke.color` (tile,
//! f32 ×3, covered samples only, like `shade.color`). Present only when the
//! global stroke or a group's stroke has a colour and a width. Each sample
//! measures its screen distance to the nearest edge of its own triangle, so
//! only visible edges are drawn (hidden lines removed by the depth test) and
//! an edge shared by two triangles gets half its width from each side; an
//! edge between a stroked and an unstroked group gets only the stroked
//! half. Coverage is the box-filtered width (see [`line_coverage`]), so
//! supersampling smooths the lines. Only the samples in the bands around a
//! run's edges are measured ([`Setup::edge_bands`]), the rest copied in
//! bulk: the cube of the reference's stroke example 55.7 → 17.2 M wasm fuel
//! (13.0 M without the stroke), its crankshaft example 661 → 485 M.

use std::sync::Arc;

use super::raster::{background_end, run_end, Setup, BACK_FACING, NONE, ONE};
use crate::graph::{Format, Graph, PlaneId, Scope};

/// An edge line: colour in the lighting space, width in output pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub color: [f32; 3],
    pub width: f32,
}

/// The lines drawn along each triangle's edges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StrokeParams {
    /// The global `stroke`; `None`: no line on the triangles of unstroked groups.
    pub global: Option<Line>,
    /// Per-face group ids and the line of each group (`None`: the global one).
    pub groups: Option<(Arc<Vec<u16>>, Vec<Option<Line>>)>,
}

impl StrokeParams {
    /// Whether no triangle gets a line.
    pub fn is_empty(&self) -> bool {
        self.global.is_none()
            && self
                .groups
                .as_ref()
                .is_none_or(|(_, lines)| lines.iter().all(Option::is_none))
    }

    /// The line drawn on sub-triangle `id`'s edges.
    #[inline]
    pub fn line_of(&self, setup: &Setup, id: u32) -> Option<Line> {
        match &self.groups {
            None => self.global,
            Some((faces, lines)) => {
                let t = (setup.source[id as usize] & !BACK_FACING) as usize;
                faces
                    .get(t)
                    .and_then(|&g| lines.get(g as usize).copied().flatten())
                    .or(self.global)
            }
        }
    }
}

/// The share of a one-sample-wide box at distance `d` (samples) from a
/// line's centre that a line `2·half` samples wide covers: the box filter of
/// the line's profile. Integrates to the line's width for any width, so a
/// 0.3-pixel line is a faint line, not a 1-pixel one.
#[inline(always)]
pub fn line_coverage(d: f32, half: f32) -> f32 {
    ((d + 0.5).min(half) - (d - 0.5).max(-half)).clamp(0.0, 1.0)
}

pub fn add(
    graph: &mut Graph,
    tri: PlaneId,
    color: PlaneId,
    setup: Arc<Setup>,
    params: StrokeParams,
) -> PlaneId {
    let mut pass = graph.pass("stroke");
    pass.read(tri).read(color);
    let out = pass.write("color", Format::F32, 3, Scope::Tile);
    pass.run(move |ctx| {
        let t = ctx.tile;
        if setup.tile_is_empty(t.index) {
            return Ok(());
        }
        let (tw, th) = t.sample_size();
        let (ox, oy) = t.sample_origin();
        let n = (tw * th) as usize;
        let ids = ctx.inputs[0].u32(0);
        let src = &ctx.inputs[1];
        let mut out = ctx.outputs[0].f32_channels_mut();
        // The surface as it is, in bulk (wasmi charges a unit per 64 bytes
        // copied); then only the samples near a stroked edge are blended.
        for (k, o) in out.iter_mut().enumerate() {
            o[..n].copy_from_slice(&src.f32(k)[..n]);
        }
        let scale = 0.5 * t.factor as f32;
        let sx0 = ox as i64 * ONE + ONE / 2;
        for y in 0..th as usize {
            let row = &ids[y * tw as usize..(y + 1) * tw as usize];
            let sy = (oy as i64 + y as i64) * ONE + ONE / 2;
            let mut x = 0;
            while x < row.len() {
                if row[x] == NONE {
                    x = background_end(row, x);
                    continue;
                }
                let id = row[x];
                let end = run_end(row, x);
                if let Some(line) = params.line_of(&setup, id) {
                    let half = line.width * scale;
                    let bands = setup.edge_bands(id as usize, sx0, sy, x..end, half + 0.5);
                    for c in bands.ranges.iter().cloned().flatten() {
                        let cover = line_coverage(bands.distance(c), half);
                        if cover > 0.0 {
                            let i = y * tw as usize + c;
                            for (k, o) in out.iter_mut().enumerate() {
                                o[i] += (line.color[k] - o[i]) * cover;
                            }
                        }
                    }
                }
                x = end;
            }
        }
        Ok(())
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_coverage_integrates_to_the_width() {
        for &w in &[0.1f32, 0.3, 0.5, 1.0, 1.7, 3.0] {
            // Sum over sample centres at every offset of the line in the
            // sample grid: the line's width in samples, whatever its phase.
            for phase in 0..10 {
                let p = phase as f32 / 10.0;
                let sum: f32 = (-10..=10)
                    .map(|k| line_coverage((k as f32 + p).abs(), 0.5 * w))
                    .sum();
                assert!((sum - w).abs() < 1e-5, "width {w} phase {p}: {sum}");
            }
        }
        // A wide line covers its centre fully; nothing beyond its reach.
        assert_eq!(line_coverage(0.0, 1.0), 1.0);
        assert_eq!(line_coverage(1.5, 1.0), 0.0);
    }
}
