//! Planes: one `Vec` per channel, and the views a pass gets of them.

use smallvec::SmallVec;

/// The element type of a plane's channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Format {
    F32,
    U32,
    /// Interleaved 8-bit RGBA in one channel: the encoded image.
    Rgba8,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::F32 => "f32",
            Format::U32 => "u32",
            Format::Rgba8 => "rgba8",
        }
    }

    /// Bytes per sample and channel.
    pub fn bytes(self) -> usize {
        4
    }

    /// Elements per sample in the channel's `Vec` (4 bytes for RGBA8).
    fn elems(self) -> usize {
        match self {
            Format::Rgba8 => 4,
            _ => 1,
        }
    }
}

/// Where a plane lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// One tile's samples (tile × factor²), scratch reused tile after tile.
    Tile,
    /// The whole output image, at output resolution.
    Frame,
}

/// A declared plane: `"<pass>.<output>"`, its format, channels and scope.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlaneDesc {
    pub name: String,
    pub format: Format,
    pub channels: usize,
    pub scope: Scope,
}

/// The storage of one channel.
#[derive(Clone, Debug, PartialEq)]
pub enum Buffer {
    F32(Vec<f32>),
    U32(Vec<u32>),
    Rgba8(Vec<u8>),
}

impl Default for Buffer {
    fn default() -> Self {
        Buffer::F32(Vec::new())
    }
}

impl Buffer {
    /// Make `self` a `format` buffer of `samples` samples, reusing its allocation.
    pub fn ensure(&mut self, format: Format, samples: usize) {
        let len = samples * format.elems();
        match (format, &mut *self) {
            (Format::F32, Buffer::F32(v)) => v.resize(len, 0.0),
            (Format::U32, Buffer::U32(v)) => v.resize(len, 0),
            (Format::Rgba8, Buffer::Rgba8(v)) => v.resize(len, 0),
            (Format::F32, _) => *self = Buffer::F32(vec![0.0; len]),
            (Format::U32, _) => *self = Buffer::U32(vec![0; len]),
            (Format::Rgba8, _) => *self = Buffer::Rgba8(vec![0; len]),
        }
    }

    pub fn format(&self) -> Format {
        match self {
            Buffer::F32(_) => Format::F32,
            Buffer::U32(_) => Format::U32,
            Buffer::Rgba8(_) => Format::Rgba8,
        }
    }

    pub fn as_ref(&self) -> Chan<'_> {
        match self {
            Buffer::F32(v) => Chan::F32(v),
            Buffer::U32(v) => Chan::U32(v),
            Buffer::Rgba8(v) => Chan::Rgba8(v),
        }
    }

    pub fn as_mut(&mut self) -> ChanMut<'_> {
        match self {
            Buffer::F32(v) => ChanMut::F32(v),
            Buffer::U32(v) => ChanMut::U32(v),
            Buffer::Rgba8(v) => ChanMut::Rgba8(v),
        }
    }

    /// Split into consecutive chunks of `rows` rows of `width` samples.
    pub fn bands_mut(&mut self, width: usize, rows: usize) -> Vec<ChanMut<'_>> {
        let step = width * rows * self.format().elems();
        match self {
            Buffer::F32(v) => v.chunks_mut(step.max(1)).map(ChanMut::F32).collect(),
            Buffer::U32(v) => v.chunks_mut(step.max(1)).map(ChanMut::U32).collect(),
            Buffer::Rgba8(v) => v.chunks_mut(step.max(1)).map(ChanMut::Rgba8).collect(),
        }
    }
}

/// A borrowed channel.
#[derive(Clone, Copy, Debug)]
pub enum Chan<'a> {
    F32(&'a [f32]),
    U32(&'a [u32]),
    Rgba8(&'a [u8]),
}

/// A mutably borrowed channel.
#[derive(Debug)]
pub enum ChanMut<'a> {
    F32(&'a mut [f32]),
    U32(&'a mut [u32]),
    Rgba8(&'a mut [u8]),
}

impl<'a> ChanMut<'a> {
    /// Give up write access.
    pub fn into_ref(self) -> Chan<'a> {
        match self {
            ChanMut::F32(v) => Chan::F32(v),
            ChanMut::U32(v) => Chan::U32(v),
            ChanMut::Rgba8(v) => Chan::Rgba8(v),
        }
    }

    pub fn reborrow(&mut self) -> ChanMut<'_> {
        match self {
            ChanMut::F32(v) => ChanMut::F32(v),
            ChanMut::U32(v) => ChanMut::U32(v),
            ChanMut::Rgba8(v) => ChanMut::Rgba8(v),
        }
    }
}

/// A pass's view of an input plane. Samples are row-major with `stride`
/// samples per row; the first row held is `y0` (0 for tile planes and for
/// frame planes read whole).
pub struct PlaneRef<'a> {
    pub stride: usize,
    pub y0: u32,
    pub(crate) chans: SmallVec<[Chan<'a>; 4]>,
}

// The accessors below panic only on a declaration mismatch (a pass reading a
// plane as another format than it declared), which is a programming error
// caught by every test that runs the pass.
impl<'a> PlaneRef<'a> {
    pub fn f32(&self, ch: usize) -> &'a [f32] {
        match self.chans[ch] {
            Chan::F32(v) => v,
            other => panic!("plane channel {ch} is {other:?}, not f32"),
        }
    }

    pub fn u32(&self, ch: usize) -> &'a [u32] {
        match self.chans[ch] {
            Chan::U32(v) => v,
            other => panic!("plane channel {ch} is {other:?}, not u32"),
        }
    }

    pub fn rgba8(&self) -> &'a [u8] {
        match self.chans[0] {
            Chan::Rgba8(v) => v,
            other => panic!("plane is {other:?}, not rgba8"),
        }
    }
}

/// A pass's view of an output plane (see [`PlaneRef`] for the layout).
pub struct PlaneMut<'a> {
    pub stride: usize,
    pub y0: u32,
    pub(crate) chans: SmallVec<[ChanMut<'a>; 4]>,
}

impl<'a> PlaneMut<'a> {
    pub fn f32_mut(&mut self, ch: usize) -> &mut [f32] {
        match &mut self.chans[ch] {
            ChanMut::F32(v) => v,
            other => panic!("plane channel {ch} is {other:?}, not f32"),
        }
    }

    pub fn u32_mut(&mut self, ch: usize) -> &mut [u32] {
        match &mut self.chans[ch] {
            ChanMut::U32(v) => v,
            other => panic!("plane channel {ch} is {other:?}, not u32"),
        }
    }

    pub fn rgba8_mut(&mut self) -> &mut [u8] {
        match &mut self.chans[0] {
            ChanMut::Rgba8(v) => v,
            other => panic!("plane is {other:?}, not rgba8"),
        }
    }

    /// All channels of an f32 plane at once (e.g. r, g, b, a).
    pub fn f32_channels_mut(&mut self) -> SmallVec<[&mut [f32]; 4]> {
        self.chans
            .iter_mut()
            .map(|c| match c {
                ChanMut::F32(v) => &mut **v,
                other => panic!("plane channel is {other:?}, not f32"),
            })
            .collect()
    }
}
