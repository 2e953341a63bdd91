//! Execute: run each stage tile by tile, bands of tiles in parallel natively, in a loop in wasm.

use std::sync::Mutex;

use smallvec::SmallVec;

use super::plane::{Buffer, ChanMut, PlaneMut, PlaneRef};
use super::{tiles, PassCtx, Plan, PlaneDesc, PlaneId, Scope};
use crate::{Error, Result};

/// A complete plane handed to an [`Observer`]: tile planes are assembled over
/// the whole frame at sample resolution, frame planes at output resolution.
pub struct PlaneView<'a> {
    pub desc: &'a PlaneDesc,
    pub width: u32,
    pub height: u32,
    pub channels: &'a [Buffer],
}

/// Sees every intermediate plane of a run (for dumps and snapshot digests).
pub type Observer<'o> = dyn FnMut(&PlaneView) + 'o;

impl Plan<'_> {
    /// Run the plan and return the presented plane's channels.
    pub fn execute(&self) -> Result<Vec<Buffer>> {
        self.run(None)
    }

    /// Run the plan serially, showing every plane to `observer` once complete.
    pub fn execute_observed(&self, observer: &mut Observer) -> Result<Vec<Buffer>> {
        self.run(Some(observer))
    }

    fn run(&self, mut observer: Option<&mut Observer>) -> Result<Vec<Buffer>> {
        let frame = self.frame;
        let frame_px = frame.width as usize * frame.height as usize;
        let mut pool: Vec<Buffer> = vec![Buffer::default(); self.frame_slots.len()];
        let band_count = frame.tiles_y() as usize;

        for (s, stage) in self.stages.iter().enumerate() {
            // Frame planes this stage writes: take their slots out of the pool.
            let outputs: Vec<PlaneId> = stage
                .passes
                .iter()
                .flat_map(|&i| self.passes[i].writes.iter().copied())
                .filter(|w| self.planes[w.0].scope == Scope::Frame)
                .collect();
            let mut taken: Vec<(usize, Buffer)> = Vec::new();
            for w in &outputs {
                let d = &self.planes[w.0];
                for c in 0..d.channels {
                    let k = self.slot[w.0] + c;
                    let mut b = std::mem::take(&mut pool[k]);
                    b.ensure(d.format, frame_px);
                    taken.push((k, b));
                }
            }

            let slots: Vec<usize> = taken.iter().map(|(k, _)| *k).collect();
            // Cut every taken buffer into bands of a tile's rows; band b gets one
            // chunk of each, in `taken` order.
            let mut bands: Vec<(usize, Vec<ChanMut>)> =
                (0..band_count).map(|b| (b, Vec::new())).collect();
            for (_, buf) in taken.iter_mut() {
                for (b, chunk) in buf
                    .bands_mut(frame.width as usize, frame.tile_edge() as usize)
                    .into_iter()
                    .enumerate()
                {
                    if let Some(band) = bands.get_mut(b) {
                        band.1.push(chunk);
                    }
                }
            }

            let pool_ref = &pool;
            let scratch_formats = &self.tile_slots[s];
            let mut captures = self.capture_buffers(s, observer.is_some());
            let error: Mutex<Option<Error>> = Mutex::new(None);

            let new_scratch = || -> Vec<Buffer> {
                scratch_formats
                    .iter()
                    .map(|f| {
                        let mut buf = Buffer::default();
                        buf.ensure(*f, (frame.tile_edge() * frame.factor).pow(2) as usize);
                        buf
                    })
                    .collect()
            };
            let run_band =
                |scratch: &mut Vec<Buffer>,
                 (b, mut chans): (usize, Vec<ChanMut>),
                 captures: Option<&mut Vec<(PlaneId, Vec<Buffer>)>>| {
                    let mut captures = captures;
                    for tx in 0..frame.tiles_x() {
                        let tile = frame.tile(tx, b as u32);
                        for &pi in &stage.passes {
                            if let Err(e) = self.run_pass(
                                pi,
                                tile,
                                b as u32,
                                pool_ref,
                                &slots,
                                &mut chans,
                                scratch,
                                captures.as_deref_mut(),
                            ) {
                                let mut slot = error.lock().unwrap_or_else(|p| p.into_inner());
                                slot.get_or_insert(e);
                                return;
                            }
                        }
                    }
                };
            match captures.as_mut() {
                Some(caps) => {
                    let mut scratch = new_scratch();
                    for band in bands {
                        run_band(&mut scratch, band, Some(caps));
                    }
                }
                None => tiles::for_each_init(bands, new_scratch, |scratch, band| {
                    run_band(scratch, band, None)
                }),
            }
            if let Some(e) = error.into_inner().unwrap_or_else(|p| p.into_inner()) {
                return Err(e);
            }
            for (k, b) in taken {
                pool[k] = b;
            }

            if let Some(obs) = observer.as_deref_mut() {
                for (id, bufs) in captures.iter().flatten() {
                    let (w, h) = frame.samples();
                    obs(&PlaneView {
                        desc: &self.planes[id.0],
                        width: w,
                        height: h,
                        channels: bufs,
                    });
                }
                for w in &outputs {
                    let d = &self.planes[w.0];
                    let k = self.slot[w.0];
                    obs(&PlaneView {
                        desc: d,
                        width: frame.width,
                        height: frame.height,
                        channels: &pool[k..k + d.channels],
                    });
                }
            }
        }

        let d = &self.planes[self.presented.0];
        let k = self.slot[self.presented.0];
        Ok(pool.drain(k..k + d.channels).collect())
    }

    /// Full-frame buffers (sample resolution) for the tile planes of stage `s`.
    fn capture_buffers(&self, s: usize, observing: bool) -> Option<Vec<(PlaneId, Vec<Buffer>)>> {
        if !observing {
            return None;
        }
        let (w, h) = self.frame.samples();
        let mut caps = Vec::new();
        for &i in &self.stages[s].passes {
            for &id in &self.passes[i].writes {
                let d = &self.planes[id.0];
                if d.scope == Scope::Tile {
                    let bufs = (0..d.channels)
                        .map(|_| {
                            let mut b = Buffer::default();
                            b.ensure(d.format, w as usize * h as usize);
                            b
                        })
                        .collect();
                    caps.push((id, bufs));
                }
            }
        }
        Some(caps)
    }

    /// Run pass `pi` on one tile: lend it views of its declared inputs and outputs.
    #[allow(clippy::too_many_arguments)]
    fn run_pass(
        &self,
        pi: usize,
        tile: tiles::TileRect,
        band: u32,
        pool: &[Buffer],
        frame_slots_taken: &[usize],
        band_chans: &mut [ChanMut],
        scratch: &mut [Buffer],
        captures: Option<&mut Vec<(PlaneId, Vec<Buffer>)>>,
    ) -> Result<()> {
        let pass = &self.passes[pi];
        let (tw, _) = tile.sample_size();
        // Take the tile-scope outputs out of the scratch so inputs can be
        // borrowed from it at the same time. The views live in `SmallVec`s,
        // not `Vec`s: four heap allocations per pass and tile cost 0.8 M of
        // the default bunny's 1.5 M "other" fuel (now 0.2 M).
        let mut tile_out: SmallVec<[(usize, Buffer); 4]> = SmallVec::new();
        for &w in &pass.writes {
            let d = &self.planes[w.0];
            if d.scope == Scope::Tile {
                for c in 0..d.channels {
                    let k = self.slot[w.0] + c;
                    tile_out.push((k, std::mem::take(&mut scratch[k])));
                }
            }
        }
        {
            // Band chunks of the frame planes this stage writes, lent by
            // position of their slot in `frame_slots_taken`: as outputs to
            // their writer, read-only to later passes of the stage.
            let mut band_refs: SmallVec<[Option<ChanMut>; 8]> =
                band_chans.iter_mut().map(|c| Some(c.reborrow())).collect();
            let band_y0 = band * self.frame.tile_edge();
            let mut inputs = SmallVec::new();
            for &(r, _) in &pass.reads {
                let d = &self.planes[r.0];
                let k = self.slot[r.0];
                let view = match d.scope {
                    Scope::Tile => PlaneRef {
                        stride: tw as usize,
                        y0: 0,
                        chans: scratch[k..k + d.channels]
                            .iter()
                            .map(Buffer::as_ref)
                            .collect(),
                    },
                    Scope::Frame if frame_slots_taken.contains(&k) => {
                        let mut chans = SmallVec::new();
                        for c in 0..d.channels {
                            if let Some(pos) = frame_slots_taken.iter().position(|&t| t == k + c) {
                                if let Some(ch) = band_refs[pos].take() {
                                    chans.push(ch.into_ref());
                                }
                            }
                        }
                        PlaneRef {
                            stride: self.frame.width as usize,
                            y0: band_y0,
                            chans,
                        }
                    }
                    Scope::Frame => PlaneRef {
                        stride: self.frame.width as usize,
                        y0: 0,
                        chans: pool[k..k + d.channels].iter().map(Buffer::as_ref).collect(),
                    },
                };
                inputs.push(view);
            }
            let mut tile_iter = tile_out.iter_mut();
            let mut outputs = SmallVec::new();
            for &w in &pass.writes {
                let d = &self.planes[w.0];
                let mut chans: SmallVec<[ChanMut; 4]> = SmallVec::new();
                let (stride, y0) = match d.scope {
                    Scope::Tile => {
                        for _ in 0..d.channels {
                            if let Some((_, b)) = tile_iter.next() {
                                chans.push(b.as_mut());
                            }
                        }
                        (tw as usize, 0)
                    }
                    Scope::Frame => {
                        for c in 0..d.channels {
                            let k = self.slot[w.0] + c;
                            if let Some(pos) = frame_slots_taken.iter().position(|&t| t == k) {
                                if let Some(ch) = band_refs[pos].take() {
                                    chans.push(ch);
                                }
                            }
                        }
                        (self.frame.width as usize, band_y0)
                    }
                };
                outputs.push(PlaneMut { stride, y0, chans });
            }
            let mut ctx = PassCtx {
                tile,
                frame: self.frame,
                band_y0,
                inputs,
                outputs,
            };
            crate::probe::within(&pass.name, || (pass.run)(&mut ctx))
                .map_err(|e| e.context(&pass.name))?;
        }
        if let Some(caps) = captures {
            let mut it = tile_out.iter();
            for &w in &pass.writes {
                let d = &self.planes[w.0];
                if d.scope != Scope::Tile {
                    continue;
                }
                let Some((_, bufs)) = caps.iter_mut().find(|(id, _)| *id == w) else {
                    continue;
                };
                for dst in bufs.iter_mut() {
                    if let Some((_, src)) = it.next() {
                        copy_tile(src, dst, tile, self.frame.samples().0 as usize);
                    }
                }
            }
        }
        for (k, b) in tile_out {
            scratch[k] = b;
        }
        Ok(())
    }
}

/// Copy one tile's samples into a frame-sized capture buffer.
fn copy_tile(src: &Buffer, dst: &mut Buffer, tile: tiles::TileRect, frame_w: usize) {
    let (tw, th) = tile.sample_size();
    let (ox, oy) = tile.sample_origin();
    let (tw, th, ox, oy) = (tw as usize, th as usize, ox as usize, oy as usize);
    fn rows<T: Copy>(
        s: &[T],
        d: &mut [T],
        tw: usize,
        th: usize,
        ox: usize,
        oy: usize,
        fw: usize,
        e: usize,
    ) {
        for y in 0..th {
            let so = y * tw * e;
            let dof = ((oy + y) * fw + ox) * e;
            d[dof..dof + tw * e].copy_from_slice(&s[so..so + tw * e]);
        }
    }
    match (src, dst) {
        (Buffer::F32(s), Buffer::F32(d)) => rows(s, d, tw, th, ox, oy, frame_w, 1),
        (Buffer::U32(s), Buffer::U32(d)) => rows(s, d, tw, th, ox, oy, frame_w, 1),
        (Buffer::Rgba8(s), Buffer::Rgba8(d)) => rows(s, d, tw, th, ox, oy, frame_w, 4),
        _ => {}
    }
}
