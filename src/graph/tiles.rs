//! The tile grid: 64×64-pixel tiles in bands of rows; one body, two drivers (rayon or a loop).

/// Tile edge in output pixels.
pub const TILE: u32 = 64;

/// The output image and its sampling: `factor`×`factor` samples per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
    pub factor: u32,
}

impl FrameSize {
    pub fn tiles_x(&self) -> u32 {
        self.width.div_ceil(TILE)
    }

    pub fn tiles_y(&self) -> u32 {
        self.height.div_ceil(TILE)
    }

    /// Sample-space size (output size × factor).
    pub fn samples(&self) -> (u32, u32) {
        (self.width * self.factor, self.height * self.factor)
    }

    pub fn tile(&self, tx: u32, ty: u32) -> TileRect {
        let x = tx * TILE;
        let y = ty * TILE;
        TileRect {
            index: (ty * self.tiles_x() + tx) as usize,
            x,
            y,
            w: TILE.min(self.width - x),
            h: TILE.min(self.height - y),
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

/// Run `body` for every item, in parallel where the `parallel` feature is on.
/// The order of side effects must not matter (each item owns its outputs).
pub fn for_each<T: Send>(items: Vec<T>, body: impl Fn(T) + Send + Sync) {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.into_par_iter().for_each(body);
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.into_iter().for_each(body);
    }
}
