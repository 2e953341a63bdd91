//! Compile: cull passes nobody reads, group the rest into stages, assign buffers by lifetime.

use std::fmt;

use super::{Access, Format, FrameSize, Graph, PassNode, PlaneDesc, PlaneId, Scope};
use crate::{bail, Result};

/// A run of passes executed tile by tile without a barrier.
#[derive(Clone, Debug)]
pub struct Stage {
    /// Indices into [`Plan::passes`].
    pub passes: Vec<usize>,
}

/// The compiled graph: what runs, in which stages, in which buffers.
pub struct Plan<'a> {
    pub frame: FrameSize,
    pub planes: Vec<PlaneDesc>,
    pub(crate) passes: Vec<PassNode<'a>>,
    pub stages: Vec<Stage>,
    /// Names of the passes culled because nothing reads their outputs.
    pub culled: Vec<String>,
    pub presented: PlaneId,
    /// Per plane: the first physical slot of its channels (tile or frame pool).
    pub(crate) slot: Vec<usize>,
    /// Per stage: the formats of its tile-scratch slots.
    pub(crate) tile_slots: Vec<Vec<Format>>,
    /// The formats of the frame slots.
    pub(crate) frame_slots: Vec<Format>,
}

impl<'a> Graph<'a> {
    /// Cull, stage and allocate. Fails on a graph that is wired wrong
    /// (nothing presented, a tile plane read across a stage barrier).
    pub fn compile(self) -> Result<Plan<'a>> {
        let Some(presented) = self.presented else {
            bail!("graph: nothing presented")
        };
        let writer = |id: PlaneId| self.passes.iter().position(|p| p.writes.contains(&id));

        // Reference counting from the presented plane backwards.
        let mut live = vec![false; self.passes.len()];
        if let Some(w) = writer(presented) {
            live[w] = true;
        }
        for i in (0..self.passes.len()).rev() {
            if live[i] {
                for &(r, _) in &self.passes[i].reads {
                    if let Some(w) = writer(r) {
                        live[w] = true;
                    }
                }
            }
        }
        let mut culled = Vec::new();
        let mut passes = Vec::new();
        for (p, keep) in self.passes.into_iter().zip(&live) {
            if *keep {
                passes.push(p);
            } else {
                culled.push(p.name);
            }
        }

        // Stages: a neighbourhood read of a plane written in the current stage
        // needs that plane complete, so it opens a new stage.
        let mut stage_of_pass = Vec::with_capacity(passes.len());
        let mut stages: Vec<Stage> = Vec::new();
        let mut written_here: Vec<PlaneId> = Vec::new();
        for (i, p) in passes.iter().enumerate() {
            let barrier = p
                .reads
                .iter()
                .any(|&(r, a)| a == Access::Neighbourhood && written_here.contains(&r));
            if stages.is_empty() || barrier {
                stages.push(Stage { passes: Vec::new() });
                written_here.clear();
            }
            if let Some(s) = stages.last_mut() {
                s.passes.push(i);
            }
            stage_of_pass.push(stages.len() - 1);
            written_here.extend(&p.writes);
        }

        // Lifetimes in pass indices: (writer, last reader).
        let n = self.planes.len();
        let mut first = vec![usize::MAX; n];
        let mut last = vec![0usize; n];
        for (i, p) in passes.iter().enumerate() {
            for &w in &p.writes {
                first[w.0] = i;
                last[w.0] = last[w.0].max(i);
            }
            for &(r, _) in &p.reads {
                last[r.0] = last[r.0].max(i);
            }
        }
        if first[presented.0] == usize::MAX {
            bail!(
                "graph: presented plane {} has no writer",
                self.planes[presented.0].name
            );
        }
        last[presented.0] = usize::MAX;
        for (id, desc) in self.planes.iter().enumerate() {
            if first[id] == usize::MAX || desc.scope != Scope::Tile {
                continue;
            }
            let s = stage_of_pass[first[id]];
            if last[id] != usize::MAX && stage_of_pass[last[id]] != s {
                bail!(
                    "graph: tile plane {} is read after a stage barrier",
                    desc.name
                );
            }
        }

        // Greedy slot assignment: a slot is free again after its plane's last
        // use. Frame slots are freed at stage granularity (a stage runs its
        // passes interleaved tile by tile).
        let mut slot = vec![usize::MAX; n];
        let mut frame_slots: Vec<Format> = Vec::new();
        let mut frame_free_after: Vec<usize> = Vec::new(); // stage index
        let mut tile_slots: Vec<Vec<Format>> = vec![Vec::new(); stages.len()];
        let mut tile_free_after: Vec<Vec<usize>> = vec![Vec::new(); stages.len()]; // pass index
        for (i, p) in passes.iter().enumerate() {
            let s = stage_of_pass[i];
            for &w in &p.writes {
                let d = &self.planes[w.0];
                let (formats, free_after, now, end) = match d.scope {
                    Scope::Frame => {
                        let end = if last[w.0] == usize::MAX {
                            usize::MAX
                        } else {
                            stage_of_pass[last[w.0]]
                        };
                        (&mut frame_slots, &mut frame_free_after, s, end)
                    }
                    Scope::Tile => (&mut tile_slots[s], &mut tile_free_after[s], i, last[w.0]),
                };
                // Find `channels` consecutive free slots of the format, or append.
                let c = d.channels;
                let fits = |k: usize| {
                    (k..k + c)
                        .all(|j| j < formats.len() && formats[j] == d.format && free_after[j] < now)
                };
                let start = (0..formats.len()).find(|&k| fits(k)).unwrap_or_else(|| {
                    let k = formats.len();
                    formats.extend(std::iter::repeat_n(d.format, c));
                    free_after.extend(std::iter::repeat_n(0, c));
                    k
                });
                // Busy until the plane's last use.
                free_after[start..start + c].fill(end);
                slot[w.0] = start;
            }
        }

        Ok(Plan {
            frame: self.frame,
            planes: self.planes,
            passes,
            stages,
            culled,
            presented,
            slot,
            tile_slots,
            frame_slots,
        })
    }
}

impl Plan<'_> {
    /// The names of the passes that run, in order.
    pub fn pass_names(&self) -> Vec<&str> {
        self.passes.iter().map(|p| p.name.as_str()).collect()
    }

    /// The names of the planes that are allocated (written by a live pass).
    pub fn plane_names(&self) -> Vec<&str> {
        self.passes
            .iter()
            .flat_map(|p| p.writes.iter().map(|w| self.planes[w.0].name.as_str()))
            .collect()
    }

    /// Bytes of frame buffers plus one worker's tile scratch.
    pub fn memory(&self) -> (usize, usize) {
        let frame_px = self.frame.width as usize * self.frame.height as usize;
        let frame = self.frame_slots.iter().map(|f| f.bytes() * frame_px).sum();
        let tile_px = (self.frame.tile_edge() * self.frame.factor).pow(2) as usize;
        let tile = self
            .tile_slots
            .iter()
            .map(|s| s.iter().map(|f| f.bytes() * tile_px).sum::<usize>())
            .max()
            .unwrap_or(0);
        (frame, tile)
    }
}

impl fmt::Display for Plan<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let fr = self.frame;
        writeln!(
            f,
            "plan {}x{} px, {}x{} samples/px, {}x{} tiles of {}x{}",
            fr.width,
            fr.height,
            fr.factor,
            fr.factor,
            fr.tiles_x(),
            fr.tiles_y(),
            fr.tile_edge(),
            fr.tile_edge()
        )?;
        let plane = |id: &PlaneId| {
            let d = &self.planes[id.0];
            let scope = if d.scope == Scope::Tile {
                "tile"
            } else {
                "frame"
            };
            format!(
                "{} ({}x{}, {scope}, slot {})",
                d.name,
                d.format.name(),
                d.channels,
                self.slot[id.0]
            )
        };
        for (s, stage) in self.stages.iter().enumerate() {
            writeln!(f, "stage {s}")?;
            for &i in &stage.passes {
                let p = &self.passes[i];
                writeln!(f, "  pass {}", p.name)?;
                for (r, a) in &p.reads {
                    let how = if *a == Access::Neighbourhood {
                        " [neighbourhood]"
                    } else {
                        ""
                    };
                    writeln!(f, "    reads  {}{how}", self.planes[r.0].name)?;
                }
                for w in &p.writes {
                    writeln!(f, "    writes {}", plane(w))?;
                }
            }
        }
        writeln!(f, "present {}", self.planes[self.presented.0].name)?;
        if !self.culled.is_empty() {
            writeln!(f, "culled {}", self.culled.join(", "))?;
        }
        let (frame, tile) = self.memory();
        write!(
            f,
            "memory {} frame slots ({:.1} KiB), tile scratch {:.1} KiB per worker",
            self.frame_slots.len(),
            frame as f64 / 1024.0,
            tile as f64 / 1024.0
        )
    }
}
