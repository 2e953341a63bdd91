//! Model loading: STL, OBJ and PLY bytes to a [`Mesh`](crate::geometry::Mesh).
//!
//! Every error names the format and where: the line for text files, the byte
//! offset for binary ones. No count read from a file sizes an allocation
//! before the bytes that could hold it have been seen.

pub mod obj;
pub mod ply;
pub mod stl;
pub mod triangulate;

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use crate::geometry::{Mesh, MeshBuilder};
use crate::Result;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelFormat {
    Stl,
    Obj,
    Ply,
}

impl ModelFormat {
    pub fn from_name(name: &str) -> Option<ModelFormat> {
        match name.to_ascii_lowercase().as_str() {
            "stl" => Some(ModelFormat::Stl),
            "obj" => Some(ModelFormat::Obj),
            "ply" => Some(ModelFormat::Ply),
            _ => None,
        }
    }

    /// From a file name's extension (`.stl`, `.STL`, `.le_stlb`, ...).
    pub fn from_path(path: &str) -> Option<ModelFormat> {
        let ext = path.rsplit('.').next()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" | "stla" | "le_stlb" | "be_stlb" => Some(ModelFormat::Stl),
            "obj" => Some(ModelFormat::Obj),
            "ply" => Some(ModelFormat::Ply),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ModelFormat::Stl => "STL",
            ModelFormat::Obj => "OBJ",
            ModelFormat::Ply => "PLY",
        }
    }
}

/// Parse a model file. Errors name the format and the line or byte offset.
pub fn load(format: ModelFormat, bytes: &[u8]) -> Result<Mesh> {
    crate::probe::within("parse", || match format {
        ModelFormat::Stl => stl::parse(bytes),
        ModelFormat::Obj => obj::parse(bytes),
        ModelFormat::Ply => ply::parse(bytes),
    })
}

/// Merges vertices whose coordinates are bitwise equal (after turning -0.0
/// into 0.0). New vertices get indices in order of first appearance and the
/// map is only looked up, never iterated, so the output is deterministic.
#[derive(Default)]
pub(crate) struct Welder {
    map: HashMap<WeldKey, u32, BuildHasherDefault<WeldHasher>>,
}

impl Welder {
    pub fn with_capacity(n: usize) -> Welder {
        Welder {
            map: HashMap::with_capacity_and_hasher(n, BuildHasherDefault::default()),
        }
    }

    /// The index of `p` in `b.positions`, appending it if it is new.
    pub fn index(&mut self, b: &mut MeshBuilder, p: [f64; 3]) -> u32 {
        let key = WeldKey(p.map(|c| (c + 0.0).to_bits()));
        let next = b.positions.len() as u32;
        let i = *self.map.entry(key).or_insert(next);
        if i == next {
            b.positions.push(p);
        }
        i
    }
}

/// A vertex's coordinate bits, hashed as three words.
#[derive(Clone, Copy, PartialEq, Eq)]
struct WeldKey([u64; 3]);

impl Hash for WeldKey {
    fn hash<H: Hasher>(&self, state: &mut H) {
        for w in self.0 {
            state.write_u64(w);
        }
    }
}

/// The welder's hash: each word folded in by a multiply, then the
/// finaliser of MurmurHash3 (`fmix64`), so that the low bits (the table's
/// bucket) and the top seven (its control bytes) depend on every bit of
/// all three coordinates. The standard SipHash cost 233 wasm fuel a corner:
/// a 100k-triangle binary STL's first call 261.8 → 196.3 M fuel; natively
/// it was 741 M of the 2.37 G instructions reading and rendering a
/// 1M-triangle one. Unkeyed, as SipHash is in the plugin (wasm32 has no
/// randomness), so a file built to collide could slow its own welding; a
/// file cannot reach another one's.
#[derive(Default, Clone, Copy)]
pub(crate) struct WeldHasher(u64);

impl Hasher for WeldHasher {
    #[inline]
    fn write_u64(&mut self, w: u64) {
        self.0 = (self.0 ^ w)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29);
    }

    /// Other writes (none from [`WeldKey`]) eight bytes at a time.
    fn write(&mut self, bytes: &[u8]) {
        for c in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..c.len()].copy_from_slice(c);
            self.write_u64(u64::from_le_bytes(w));
        }
    }

    #[inline]
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

/// Normals as given by a file, made unit length; `None` when any of them is
/// zero or not finite (the renderer then computes its own).
pub(crate) fn unit_normals(normals: &[[f64; 3]]) -> Option<Vec<[f32; 3]>> {
    normals
        .iter()
        .map(|n| {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len > 0.0 && len.is_finite() {
                Some([
                    (n[0] / len) as f32,
                    (n[1] / len) as f32,
                    (n[2] / len) as f32,
                ])
            } else {
                None
            }
        })
        .collect()
}

/// A colour channel in 0..=1: clamped, and 0 when it is not a number.
pub(crate) fn channel(c: f64) -> f32 {
    if c.is_nan() {
        0.0
    } else {
        c.clamp(0.0, 1.0) as f32
    }
}

/// Triangulate polygon `poly` into `b.indices`, repeating its per-face
/// attributes (`color`, `group`, `material`) once per triangle.
///
/// A polygon that uses a vertex with a NaN or infinite coordinate is
/// dropped whole and counted in `b.skipped_faces`, as STL facets are by
/// [`MeshBuilder::finish`]: one skipped face per face of the file.
pub(crate) fn push_polygon(
    b: &mut MeshBuilder,
    poly: &[u32],
    color: Option<[f32; 3]>,
    group: Option<u16>,
    material: Option<u16>,
) {
    let invalid = |&i: &u32| {
        b.positions
            .get(i as usize)
            .is_some_and(|p| !p.iter().all(|c| c.is_finite()))
    };
    if poly.iter().any(invalid) {
        b.skipped_faces += 1;
        return;
    }
    let added = if poly.len() == 3 {
        b.indices.push([poly[0], poly[1], poly[2]]);
        1
    } else {
        triangulate::triangulate(poly, &b.positions, &mut b.indices)
    };
    for _ in 0..added {
        if let Some(c) = color {
            b.face_colors.push(c);
        }
        if let Some(g) = group {
            b.face_groups.push(g);
        }
        if let Some(m) = material {
            b.face_materials.push(m);
        }
    }
}

/// The 1-based line number of byte `offset` in `text`.
pub(crate) fn line_at(text: &[u8], offset: usize) -> usize {
    1 + text[..offset.min(text.len())]
        .iter()
        .filter(|&&c| c == b'\n')
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welder_merges_bitwise_equal_positions_in_first_appearance_order() {
        let mut b = MeshBuilder::default();
        let mut w = Welder::default();
        let ids: Vec<u32> = [
            [1.0, 2.0, 3.0],
            [0.0, 0.0, 0.0],
            [1.0, 2.0, 3.0],
            [-0.0, 0.0, 0.0],
        ]
        .into_iter()
        .map(|p| w.index(&mut b, p))
        .collect();
        assert_eq!(ids, vec![0, 1, 0, 1]);
        assert_eq!(b.positions.len(), 2);
    }

    /// The welder's hash spreads the vertices of real meshes over a table's
    /// buckets (low bits) and control bytes (top seven bits) as evenly as
    /// random values would: a grid of f32 coordinates (few bits differ
    /// between neighbours) and small integers.
    #[test]
    fn the_weld_hash_spreads_mesh_coordinates() {
        let hash = |p: [f64; 3]| {
            let mut h = WeldHasher::default();
            WeldKey(p.map(f64::to_bits)).hash(&mut h);
            h.finish()
        };
        let torus = (0..400).flat_map(|i| {
            (0..250).map(move |j| {
                let (u, v) = (i as f32 * 0.0157, j as f32 * 0.0251);
                let r = 1.0 + 0.3 * v.cos();
                [r * u.cos(), r * u.sin(), 0.3 * v.sin()].map(f64::from)
            })
        });
        let cubes = (0..46).flat_map(|x| {
            (0..46).flat_map(move |y| (0..46).map(move |z| [x, y, z].map(f64::from)))
        });
        for (name, keys) in [
            ("torus", torus.collect::<Vec<_>>()),
            ("integer grid", cubes.collect()),
        ] {
            let n = keys.len();
            let buckets = (n * 4 / 3).next_power_of_two();
            let mut used = vec![false; buckets];
            let mut top = [0usize; 128];
            for &p in &keys {
                let h = hash(p);
                used[h as usize & (buckets - 1)] = true;
                top[(h >> 57) as usize] += 1;
            }
            // Random hashes fill 1 − e^(−n/buckets) of the buckets.
            let expected = buckets as f64 * (1.0 - (-(n as f64) / buckets as f64).exp());
            let filled = used.iter().filter(|&&u| u).count() as f64;
            assert!(
                filled > 0.97 * expected,
                "{name}: {filled} buckets of {expected:.0} expected"
            );
            let (lo, hi) = (top.iter().min().copied(), top.iter().max().copied());
            let mean = n as f64 / 128.0;
            assert!(
                lo.is_some_and(|l| l as f64 > 0.8 * mean)
                    && hi.is_some_and(|h| (h as f64) < 1.2 * mean),
                "{name}: top bits from {lo:?} to {hi:?}, mean {mean:.0}"
            );
        }
    }

    #[test]
    fn normals_and_channels() {
        assert_eq!(
            unit_normals(&[[0.0, 0.0, 2.0]]),
            Some(vec![[0.0, 0.0, 1.0]])
        );
        assert_eq!(unit_normals(&[[0.0, 0.0, 2.0], [0.0; 3]]), None);
        assert_eq!(channel(f64::NAN), 0.0);
        assert_eq!(channel(1.5), 1.0);
    }

    #[test]
    fn formats_by_name_and_path() {
        assert_eq!(ModelFormat::from_path("a/b.STL"), Some(ModelFormat::Stl));
        assert_eq!(ModelFormat::from_path("x.le_stlb"), Some(ModelFormat::Stl));
        assert_eq!(ModelFormat::from_name("Ply"), Some(ModelFormat::Ply));
        assert_eq!(ModelFormat::from_path("noext"), None);
    }
}
