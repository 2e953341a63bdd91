//! Model loading: STL, OBJ and PLY bytes to a [`Mesh`](crate::geometry::Mesh).
//!
//! Every error names the format and where: the line for text files, the byte
//! offset for binary ones. No count read from a file sizes an allocation
//! before the bytes that could hold it have been seen.

pub mod obj;
pub mod ply;
pub mod stl;
pub mod triangulate;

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
/// into 0.0). New vertices get indices in order of first appearance, which
/// are the builder's positions (all of them come from here), and the table
/// is only looked up, never iterated, so the output is deterministic.
///
/// An open-addressing table of the vertices' indices, probed linearly and
/// kept at most half full, with the keys beside it in vertex order: in
/// wasm, a std `HashMap` lookup cost about 120 fuel a corner beside the
/// hash (a 100k-triangle binary STL's first call 159.0 → 154.9 M fuel).
#[derive(Default)]
pub(crate) struct Welder {
    /// Per slot, 1 + the index of the vertex there, 0 if empty; a power of
    /// two long (or empty before the first vertex).
    slots: Vec<u32>,
    /// Per vertex, its coordinate bits.
    keys: Vec<[u64; 3]>,
}

impl Welder {
    /// A welder for about `n` vertices (it grows past them).
    pub fn with_capacity(n: usize) -> Welder {
        Welder {
            slots: vec![0; (2 * n).max(8).next_power_of_two()],
            keys: Vec::with_capacity(n),
        }
    }

    /// The index of `p` in `b.positions`, appending it if it is new.
    pub fn index(&mut self, b: &mut MeshBuilder, p: [f64; 3]) -> u32 {
        let key = p.map(|c| (c + 0.0).to_bits());
        if 2 * (self.keys.len() + 1) > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut at = weld_hash(key) as usize & mask;
        loop {
            match self.slots[at] {
                0 => break,
                s if self.keys[s as usize - 1] == key => return s - 1,
                _ => at = (at + 1) & mask,
            }
        }
        // A new vertex (one corner in six on a closed mesh) through an
        // opaque call: inlined, its pushes' code was charged to every
        // corner (a 100k-triangle binary STL's welding 26.8 M fuel against
        // 31.9 M, its first call 154.9 → 149.8 M).
        let insert: fn(&mut Welder, usize, [u64; 3], &mut MeshBuilder, [f64; 3]) -> u32 =
            std::hint::black_box(Welder::insert);
        insert(self, at, key, b, p)
    }

    /// Vertex `p` (bits `key`) into the empty slot `at`, its index out.
    fn insert(&mut self, at: usize, key: [u64; 3], b: &mut MeshBuilder, p: [f64; 3]) -> u32 {
        let i = self.keys.len() as u32;
        self.slots[at] = i + 1;
        self.keys.push(key);
        b.positions.push(p);
        i
    }

    /// Twice the slots, every vertex placed again.
    #[cold]
    fn grow(&mut self) {
        let mut slots = vec![0u32; (2 * self.slots.len()).max(8)];
        let mask = slots.len() - 1;
        for (i, &key) in self.keys.iter().enumerate() {
            let mut at = weld_hash(key) as usize & mask;
            while slots[at] != 0 {
                at = (at + 1) & mask;
            }
            slots[at] = i as u32 + 1;
        }
        self.slots = slots;
    }
}

/// The welder's hash: each word folded in by a multiply, then the
/// finaliser of MurmurHash3 (`fmix64`), so that the low bits (the table's
/// slot) depend on every bit of all three coordinates. The standard
/// SipHash cost 233 wasm fuel a corner: a 100k-triangle binary STL's first
/// call 261.8 → 196.3 M fuel; natively it was 741 M of the 2.37 G
/// instructions reading and rendering a 1M-triangle one. Unkeyed, as
/// SipHash is in the plugin (wasm32 has no randomness), so a file built to
/// collide could slow its own welding; a file cannot reach another one's.
fn weld_hash(key: [u64; 3]) -> u64 {
    let mut h = 0u64;
    for w in key {
        h = (h ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(29);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^ (h >> 33)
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
    /// slots (its low bits) as evenly as random values would: a grid of f32
    /// coordinates (few bits differ between neighbours) and small integers.
    #[test]
    fn the_weld_hash_spreads_mesh_coordinates() {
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
            let slots = (2 * n).next_power_of_two();
            let mut used = vec![false; slots];
            for &p in &keys {
                used[weld_hash(p.map(f64::to_bits)) as usize & (slots - 1)] = true;
            }
            // Random hashes fill 1 − e^(−n/slots) of the slots.
            let expected = slots as f64 * (1.0 - (-(n as f64) / slots as f64).exp());
            let filled = used.iter().filter(|&&u| u).count() as f64;
            assert!(
                filled > 0.97 * expected,
                "{name}: {filled} slots of {expected:.0} expected"
            );
        }
    }

    /// The table against a plain map, on many vertices with repeats, through
    /// its growth from empty and from a capacity.
    #[test]
    fn the_welder_numbers_vertices_as_a_map_does() {
        let mut next = crate::testing::xorshift(0x9e37_79b9);
        let points: Vec<[f64; 3]> = (0..60_000)
            .map(|_| [0, 1, 2].map(|_| (next() % 40) as f64 * 0.25 - 5.0))
            .collect();
        for mut w in [Welder::default(), Welder::with_capacity(1000)] {
            let mut b = MeshBuilder::default();
            let mut seen = std::collections::HashMap::new();
            for &p in &points {
                let want = seen.len() as u32;
                let want = *seen.entry(p.map(|c| (c + 0.0).to_bits())).or_insert(want);
                assert_eq!(w.index(&mut b, p), want);
            }
            assert_eq!(b.positions.len(), seen.len());
            assert!(seen.len() > 30_000, "repeats and new vertices both");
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
