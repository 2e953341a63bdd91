//! The frame graph: passes declare the planes they read and write; setup → compile → execute.
//!
//! *Setup*: `passes::<name>::add` calls [`Graph::pass`] to declare a pass, the
//! planes it reads (by [`PlaneId`]) and the planes it creates, and gives the
//! function that runs it on one tile. *Compile* ([`Graph::compile`]) keeps only
//! the passes the presented plane depends on, groups them into stages (a stage
//! ends where a pass reads a neighbourhood of a plane written in the same stage)
//! and assigns physical buffers by lifetime. *Execute* ([`Plan::execute`]) runs
//! each stage tile by tile, bands of tiles in parallel natively.
//!
//! Declarations are the only way a pass reaches a buffer, so the same
//! declarations drive culling, allocation, the printed plan and debug dumps.

mod compile;
mod execute;
mod plane;
pub mod tiles;

pub use compile::{Plan, Stage};
pub use execute::{Observer, PlaneView};
pub use plane::{Buffer, Format, PlaneDesc, PlaneMut, PlaneRef, Scope};
pub use tiles::{FrameSize, TileRect, MAX_TILE};

use crate::Result;

/// A handle to a plane declared on the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlaneId(pub(crate) usize);

/// How a pass reads a plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Only the samples of the tile being processed.
    Tile,
    /// Samples outside the tile too (a filter kernel): the plane must be
    /// complete before the pass starts, so it starts a new stage.
    Neighbourhood,
}

/// What one invocation of a pass sees: the tile, its inputs and its outputs,
/// in the order the pass declared them.
pub struct PassCtx<'a> {
    pub tile: TileRect,
    pub frame: FrameSize,
    /// First output row held by frame-scope output slices (the band's top row).
    pub band_y0: u32,
    /// Inline up to three planes, not on the heap (see `run_pass`).
    pub inputs: smallvec::SmallVec<[PlaneRef<'a>; 3]>,
    pub outputs: smallvec::SmallVec<[PlaneMut<'a>; 2]>,
}

/// The function that runs a pass on one tile. It may borrow what the frame
/// is built from (`'a`: the mesh), which outlives the graph's one run.
pub type RunFn<'a> = Box<dyn Fn(&mut PassCtx) -> Result<()> + Send + Sync + 'a>;

pub(crate) struct PassNode<'a> {
    pub name: String,
    pub reads: Vec<(PlaneId, Access)>,
    pub writes: Vec<PlaneId>,
    pub run: RunFn<'a>,
}

/// The graph being set up for one frame.
pub struct Graph<'a> {
    pub frame: FrameSize,
    pub(crate) planes: Vec<PlaneDesc>,
    pub(crate) passes: Vec<PassNode<'a>>,
    pub(crate) presented: Option<PlaneId>,
}

impl<'a> Graph<'a> {
    pub fn new(frame: FrameSize) -> Graph<'a> {
        Graph {
            frame,
            planes: Vec::new(),
            passes: Vec::new(),
            presented: None,
        }
    }

    /// Start declaring a pass named `name` (planes it creates are `"<name>.<output>"`).
    pub fn pass(&mut self, name: &str) -> PassBuilder<'_, 'a> {
        PassBuilder {
            graph: self,
            name: name.to_string(),
            reads: Vec::new(),
            writes: Vec::new(),
        }
    }

    /// Keep `plane` alive to the end: it is the frame's result.
    pub fn present(&mut self, plane: PlaneId) {
        self.presented = Some(plane);
    }

    pub fn desc(&self, plane: PlaneId) -> &PlaneDesc {
        &self.planes[plane.0]
    }
}

/// Declares one pass: its reads, its outputs, then its function.
pub struct PassBuilder<'g, 'a> {
    graph: &'g mut Graph<'a>,
    name: String,
    reads: Vec<(PlaneId, Access)>,
    writes: Vec<PlaneId>,
}

impl<'a> PassBuilder<'_, 'a> {
    /// Read `plane` within the tile only.
    pub fn read(&mut self, plane: PlaneId) -> &mut Self {
        self.reads.push((plane, Access::Tile));
        self
    }

    /// Read `plane` around the tile too (a filter kernel).
    pub fn read_neighbourhood(&mut self, plane: PlaneId) -> &mut Self {
        self.reads.push((plane, Access::Neighbourhood));
        self
    }

    /// Create the output `"<pass>.<output>"`.
    pub fn write(
        &mut self,
        output: &str,
        format: Format,
        channels: usize,
        scope: Scope,
    ) -> PlaneId {
        let id = PlaneId(self.graph.planes.len());
        self.graph.planes.push(PlaneDesc {
            name: format!("{}.{}", self.name, output),
            format,
            channels,
            scope,
        });
        self.writes.push(id);
        id
    }

    /// Finish the declaration with the function that runs the pass on a tile.
    pub fn run(&mut self, run: impl Fn(&mut PassCtx) -> Result<()> + Send + Sync + 'a) {
        self.graph.passes.push(PassNode {
            name: std::mem::take(&mut self.name),
            reads: std::mem::take(&mut self.reads),
            writes: std::mem::take(&mut self.writes),
            run: Box::new(run),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> FrameSize {
        FrameSize {
            width: 130,
            height: 70,
            factor: 2,
        }
    }

    /// A pass writing a tile plane of its sample x coordinates.
    fn source(g: &mut Graph, name: &str) -> PlaneId {
        let mut p = g.pass(name);
        let out = p.write("x", Format::F32, 1, Scope::Tile);
        p.run(move |ctx| {
            let (w, h) = ctx.tile.sample_size();
            let (ox, _) = ctx.tile.sample_origin();
            let dst = ctx.outputs[0].f32_mut(0);
            for y in 0..h as usize {
                for x in 0..w as usize {
                    dst[y * w as usize + x] = (ox as usize + x) as f32;
                }
            }
            Ok(())
        });
        out
    }

    /// A pass averaging each pixel's samples of `input` into a frame plane.
    fn reduce(g: &mut Graph, input: PlaneId) -> PlaneId {
        let mut p = g.pass("reduce");
        p.read(input);
        let out = p.write("mean", Format::F32, 1, Scope::Frame);
        p.run(move |ctx| {
            let t = ctx.tile;
            let f = t.factor as usize;
            let (sw, _) = t.sample_size();
            let src = ctx.inputs[0].f32(0);
            let (stride, y0) = (ctx.outputs[0].stride, ctx.outputs[0].y0);
            let dst = ctx.outputs[0].f32_mut(0);
            for py in 0..t.h as usize {
                for px in 0..t.w as usize {
                    let mut s = 0.0;
                    for sy in 0..f {
                        for sx in 0..f {
                            s += src[(py * f + sy) * sw as usize + px * f + sx];
                        }
                    }
                    dst[(t.y as usize + py - y0 as usize) * stride + t.x as usize + px] =
                        s / (f * f) as f32;
                }
            }
            Ok(())
        });
        out
    }

    /// A 3-tap horizontal box filter over a frame plane (reads neighbours).
    fn blur(g: &mut Graph, input: PlaneId) -> PlaneId {
        let mut p = g.pass("blur");
        p.read_neighbourhood(input);
        let out = p.write("value", Format::F32, 1, Scope::Frame);
        p.run(move |ctx| {
            let t = ctx.tile;
            let w = ctx.frame.width as usize;
            let src = ctx.inputs[0].f32(0);
            let y0 = ctx.outputs[0].y0 as usize;
            let dst = ctx.outputs[0].f32_mut(0);
            for y in t.y as usize..(t.y + t.h) as usize {
                for x in t.x as usize..(t.x + t.w) as usize {
                    let at = |x: usize| src[y * w + x.min(w - 1)];
                    dst[(y - y0) * w + x] = (at(x.saturating_sub(1)) + at(x) + at(x + 1)) / 3.0;
                }
            }
            Ok(())
        });
        out
    }

    #[test]
    fn passes_nobody_reads_are_culled() {
        let mut g = Graph::new(frame());
        let used = source(&mut g, "used");
        let _unused = source(&mut g, "unused");
        let mean = reduce(&mut g, used);
        g.present(mean);
        let plan = g.compile().unwrap();
        assert_eq!(plan.pass_names(), ["used", "reduce"]);
        assert_eq!(plan.culled, ["unused"]);
        assert!(!plan.plane_names().contains(&"unused.x"));
    }

    #[test]
    fn a_neighbourhood_read_starts_a_stage_and_results_match_brute_force() {
        let mut g = Graph::new(frame());
        let x = source(&mut g, "source");
        let mean = reduce(&mut g, x);
        let blurred = blur(&mut g, mean);
        g.present(blurred);
        let plan = g.compile().unwrap();
        assert_eq!(plan.stages.len(), 2, "{plan}");
        let out = plan.execute().unwrap();
        let Buffer::F32(v) = &out[0] else {
            panic!("f32 plane")
        };
        // Brute force: pixel x's samples are 2x and 2x+1, mean 2x + 0.5; blurred over x±1.
        let w = 130usize;
        for y in [0usize, 33, 69] {
            for x in 0..w {
                let m = |x: usize| 2.0 * x.min(w - 1) as f32 + 0.5;
                let want = (m(x.saturating_sub(1)) + m(x) + m(x + 1)) / 3.0;
                assert!(
                    (v[y * w + x] - want).abs() < 1e-4,
                    "({x}, {y}): {} vs {want}",
                    v[y * w + x]
                );
            }
        }
    }

    #[test]
    fn frame_buffers_are_reused_once_their_last_reader_is_done() {
        let mut g = Graph::new(frame());
        let x = source(&mut g, "source");
        let a = reduce(&mut g, x);
        let b = blur(&mut g, a);
        let c = blur(&mut g, b);
        g.present(c);
        let plan = g.compile().unwrap();
        // a (stage 0) is dead after b's stage: c reuses a's slot.
        assert_eq!(plan.stages.len(), 3);
        assert_eq!(plan.memory().0, 2 * 130 * 70 * 4, "{plan}");
    }

    #[test]
    fn the_observer_sees_every_plane_and_changes_nothing() {
        let build = || {
            let mut g = Graph::new(frame());
            let x = source(&mut g, "source");
            let m = reduce(&mut g, x);
            let b = blur(&mut g, m);
            g.present(b);
            g.compile().unwrap()
        };
        let plain = build().execute().unwrap();
        let mut seen = Vec::new();
        let observed = build()
            .execute_observed(&mut |v: &PlaneView| {
                seen.push((v.desc.name.clone(), v.width, v.height))
            })
            .unwrap();
        assert_eq!(plain, observed);
        assert_eq!(
            seen,
            [
                ("source.x".to_string(), 260, 140),
                ("reduce.mean".to_string(), 130, 70),
                ("blur.value".to_string(), 130, 70)
            ]
        );
    }

    #[test]
    fn a_tile_plane_read_across_a_barrier_is_a_wiring_error() {
        let mut g = Graph::new(frame());
        let x = source(&mut g, "source");
        let m = reduce(&mut g, x);
        let b = blur(&mut g, m);
        // A pass in the blur's stage reading the source's tile plane.
        let mut p = g.pass("late");
        p.read(b).read(x);
        let out = p.write("v", Format::F32, 1, Scope::Frame);
        p.run(|_| Ok(()));
        g.present(out);
        let err = g.compile().err().expect("rejected");
        assert!(err.0.contains("source.x"), "{err}");
    }
}
