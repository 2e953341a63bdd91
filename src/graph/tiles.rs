//! The tile grid: square tiles in bands of rows; one body, two drivers (rayon or a loop).

/// The largest tile edge in output pixels (what fixed-size row buffers hold):
/// see [`FrameSize::tile_edge`].
pub const MAX_TILE: u32 = 128;

/// The output image and its sampling: `factor`×`factor` samples per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
    pub factor: u32,
}

impl FrameSize {
    /// Tile edge in output pixels: 128 at one sample per pixel, 64 when
    /// supersampled (128 × 128 or 256 × 256 samples). Each tile and each
    /// of its rows has a fixed cost in every pass (bins, row setup, the
    /// graph's views); wider tiles share it among more samples until the
    /// tile outgrows what its passes keep at hand. Bunny render of a cached
    /// model in wasm fuel, tiles of 64 / 96 / 128 / 192 / 256 pixels at one
    /// sample: 500² 12.48 / 12.39 / 12.24 / 12.34 / 12.74 M, 2000² 103.9 /
    /// 97.9 / 95.6 / 94.6 / 94.1 M (shade's lane cache at 512 slots; the
    /// slower 2000² of 128 is the 500²'s gain); at 2 × 2 samples 64 /
    /// 128: 33.96 / 35.77 M, at 4 × 4, 77.0 / 83.2 M.
    pub fn tile_edge(&self) -> u32 {
        if self.factor == 1 {
            MAX_TILE
        } else {
            64
        }
    }

    pub fn tiles_x(&self) -> u32 {
        self.width.div_ceil(self.tile_edge())
    }

    pub fn tiles_y(&self) -> u32 {
        self.height.div_ceil(self.tile_edge())
    }

    /// Sample-space size (output size × factor).
    pub fn samples(&self) -> (u32, u32) {
        (self.width * self.factor, self.height * self.factor)
    }

    pub fn tile(&self, tx: u32, ty: u32) -> TileRect {
        let edge = self.tile_edge();
        let (x, y) = (tx * edge, ty * edge);
        TileRect {
            index: (ty * self.tiles_x() + tx) as usize,
            x,
            y,
            w: edge.min(self.width - x),
            h: edge.min(self.height - y),
            factor: self.factor,
        }
    }
}

/// One tile, in output pixels; its samples are `x*factor ..` in sample space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileRect {
    pub index: usize,
    pub x: u32,
    pub y: u32,
    pub w: u32,
    pub h: u32,
    pub factor: u32,
}

impl TileRect {
    /// Width and height of the tile in samples (the size of tile-scope planes).
    pub fn sample_size(&self) -> (u32, u32) {
        (self.w * self.factor, self.h * self.factor)
    }

    /// Top-left of the tile in sample space.
    pub fn sample_origin(&self) -> (u32, u32) {
        (self.x * self.factor, self.y * self.factor)
    }
}

/// Run `body` for every item, in parallel where the `parallel` feature is on,
/// with a state made by `init` and lent to each item in turn: once per
/// rayon job natively, once in all in a loop (the tile scratch, made for
/// every band before: bunny render of a cached model 500² 11.997 → 11.973 M
/// wasm fuel, 2000² 94.28 → 94.17 M).
/// The order of side effects must not matter (each item owns its outputs;
/// what an item leaves in the state is the next one's to overwrite).
pub fn for_each_init<T: Send, S>(
    items: Vec<T>,
    init: impl Fn() -> S + Send + Sync,
    body: impl Fn(&mut S, T) + Send + Sync,
) {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.into_par_iter().for_each_init(init, body);
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut state = init();
        items.into_iter().for_each(|item| body(&mut state, item));
    }
}
