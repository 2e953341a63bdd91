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
pub use tiles::{FrameSize, TileRect, TILE};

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
    pub inputs: Vec<PlaneRef<'a>>,
    pub outputs: Vec<PlaneMut<'a>>,
}

/// The function that runs a pass on one tile.
pub type RunFn = Box<dyn Fn(&mut PassCtx) -> Result<()> + Send + Sync>;

pub(crate) struct PassNode {
    pub name: String,
    pub reads: Vec<(PlaneId, Access)>,
    pub writes: Vec<PlaneId>,
    pub run: RunFn,
}

/// The graph being set up for one frame.
pub struct Graph {
    pub frame: FrameSize,
    pub(crate) planes: Vec<PlaneDesc>,
    pub(crate) passes: Vec<PassNode>,
    pub(crate) presented: Option<PlaneId>,
}

impl Graph {
    pub fn new(frame: FrameSize) -> Graph {
        Graph { frame, planes: Vec::new(), passes: Vec::new(), presented: None }
    }

    /// Start declaring a pass named `name` (planes it creates are `"<name>.<output>"`).
    pub fn pass(&mut self, name: &str) -> PassBuilder<'_> {
        PassBuilder { graph: self, name: name.to_string(), reads: Vec::new(), writes: Vec::new() }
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
pub struct PassBuilder<'g> {
    graph: &'g mut Graph,
    name: String,
    reads: Vec<(PlaneId, Access)>,
    writes: Vec<PlaneId>,
}

impl PassBuilder<'_> {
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
    pub fn write(&mut self, output: &str, format: Format, channels: usize, scope: Scope) -> PlaneId {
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
    pub fn run(&mut self, run: impl Fn(&mut PassCtx) -> Result<()> + Send + Sync + 'static) {
        self.graph.passes.push(PassNode {
            name: std::mem::take(&mut self.name),
            reads: std::mem::take(&mut self.reads),
            writes: std::mem::take(&mut self.writes),
            run: Box::new(run),
        });
    }
}
