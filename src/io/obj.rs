//! OBJ parsing: one pass over the bytes that builds the mesh directly.
//!
//! The text is UTF-8 (BOM optional; bytes that are not UTF-8 only matter
//! inside names and numbers, where they read as U+FFFD) or UTF-16 with or
//! without BOM. `\` at the end of a line continues it on the next one; `#`
//! at the start of a word starts a comment. Indices may be relative
//! (negative) and positive ones may point forward (checked at the end).
//! `v x y z` takes an optional `w` (a curve weight, ignored) or a colour
//! `r g b` (vertices without one are white when others have one); `vt` is
//! ignored; `g`/`o` name the faces' groups and `usemtl` their materials
//! (kept by name: the MTL file is not available inside Typst). Quads and
//! n-gons are ear clipped in their best-fit plane (`push_polygon`).
//!
//! Vertices are the distinct (position, normal) pairs of the face
//! corners, in order of first use (positions no face uses are dropped), as
//! tobj's `single_index` made them; file normals are used only when every
//! corner has one and every normal reference is valid. A file without
//! faces is a point set of all its positions.
//!
//! Why our own reader: the bunny (206 KB) cost 101 M wasmi fuel through a
//! line-numbered pre-scan and tobj (tobj alone more than the whole 25 M
//! parse-and-render target: a `String` per line, a hash map per corner);
//! this reader cost 7.3 M (brain_skull: 202.6 → 26.4 M), 5.1 M since its
//! line readers are called through tables (brain_skull 20.5 M). tobj stays as a
//! dev-dependency: tests/obj_oracle.rs loads every model and corpus file
//! through both and compares.
//!
//! Fuel in wasmi 0.51 is charged when a function, loop iteration or `if`
//! starts, for every instruction of it outside nested loops and `if`s,
//! taken or not: hot loops here keep their bodies to a dispatch and calls,
//! rare paths live in `#[inline(never)]` functions (figures where they are).
//! wasm-opt (as `scripts/build.sh` runs it) inlines any function called
//! from one place whatever its size or attributes, so the line readers are
//! called through tables indexed by a byte of the text ([`LINE_READERS`],
//! [`SLOW_READERS`]), which neither optimiser can see through.

use std::borrow::Cow;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use smallvec::SmallVec;

use crate::geometry::{Mesh, MeshBuilder};
use crate::io::{channel, push_polygon, unit_normals};
use crate::{bail, Result};

/// No normal on a corner.
const NONE: u32 = u32::MAX;

/// What a [`LineReader`] returns when the line is wrong: the error is in
/// `Scan::error`.
const FAILED: usize = usize::MAX;

/// The reader of a line kind: given the text, where the line starts, its
/// first byte that is not a blank, its number and the lines continued so
/// far, it reads the line and says where the next one starts (or
/// [`FAILED`]). Called through [`LINE_READERS`], so neither LLVM nor
/// wasm-opt inlines any of them into the line loop.
type LineReader = fn(&mut Scan, &[u8], usize, usize, usize, &mut Joined) -> usize;

/// The reader of a line by its first byte that is not a blank.
static LINE_READERS: [LineReader; 256] = {
    // A line whose first word does not start with one of these is ignored
    // (`vt`, `s`, `l`, `mtllib`, ...) unless a `\\` continues it: it is
    // skipped as a comment is. `\x0c` is whitespace to the general reader.
    let mut t: [LineReader; 256] = [Scan::comment_line; 256];
    t[b'g' as usize] = Scan::other_line;
    t[b'o' as usize] = Scan::other_line;
    t[b'u' as usize] = Scan::other_line;
    t[0x0c] = Scan::other_line;
    t[b'v' as usize] = Scan::v_line;
    t[b'f' as usize] = Scan::f_line;
    t[b'#' as usize] = Scan::comment_line;
    t[b'\n' as usize] = Scan::empty_line;
    t[b'\r' as usize] = Scan::empty_line;
    t
};

/// The readers a fast reader leaves a line to, by its first byte: through
/// a table indexed by a byte read at run time, so that wasm-opt cannot
/// inline them into the fast reader.
static SLOW_READERS: [LineReader; 256] = {
    let mut t: [LineReader; 256] = [Scan::other_line; 256];
    t[b'f' as usize] = Scan::slow_face_line;
    t[b'v' as usize] = Scan::slow_v_line;
    t
};

pub fn parse(bytes: &[u8]) -> Result<Mesh> {
    if bytes.is_empty() {
        bail!("OBJ: byte 0: the file is empty");
    }
    let text = decode(bytes)?;
    let mut scan = Scan::new(text.len());
    crate::probe::within("obj lines", || scan.run(&text))?;
    crate::probe::within("obj faces", || scan.finish())
}

/// The bytes of the text: UTF-8 as it is (BOM removed) or UTF-16 (told by
/// its BOM, or by NULs in every other byte of the first line) re-encoded.
fn decode(bytes: &[u8]) -> Result<Cow<'_, [u8]>> {
    let utf16 = match bytes {
        [0xFE, 0xFF, ..] => Some((true, 2)),
        [0xFF, 0xFE, ..] => Some((false, 2)),
        [0, a, ..] if *a != 0 => Some((true, 0)),
        [a, 0, ..] if *a != 0 => Some((false, 0)),
        _ => None,
    };
    if let Some((big, skip)) = utf16 {
        let body = &bytes[skip..];
        if !body.len().is_multiple_of(2) {
            bail!(
                "OBJ: byte {}: UTF-16 text with an odd number of bytes",
                bytes.len()
            );
        }
        let units = body.chunks_exact(2).map(|w| {
            if big {
                u16::from_be_bytes([w[0], w[1]])
            } else {
                u16::from_le_bytes([w[0], w[1]])
            }
        });
        let text: String = char::decode_utf16(units)
            .map(|c| c.unwrap_or(char::REPLACEMENT_CHARACTER))
            .collect();
        return Ok(Cow::Owned(text.into_bytes()));
    }
    Ok(Cow::Borrowed(
        bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes),
    ))
}

/// Ids by name in order of first use by a face (the map is only looked
/// up, never iterated, so ids are deterministic).
#[derive(Default)]
struct Names {
    ids: HashMap<String, u16>,
    names: Vec<String>,
    /// Some face had a name (not only the default one).
    named: bool,
    /// The name set by the last `g`/`o` (or `usemtl`) line.
    current: Option<String>,
    /// The id of `current`, once a face used it.
    id: Option<u16>,
}

impl Names {
    fn set(&mut self, name: Option<String>) {
        self.current = name;
        self.id = None;
    }

    /// The id of the current name (`default` when there is none), the
    /// first time a face uses it after a `g`/`o` (`usemtl`) line.
    fn resolve(&mut self, default: &str, what: &str, line: usize) -> Result<u16> {
        self.named |= self.current.is_some();
        let name = self.current.as_deref().unwrap_or(default);
        let id = match self.ids.get(name) {
            Some(&id) => id,
            None => {
                if self.names.len() > u16::MAX as usize {
                    bail!("OBJ: line {line}: more than 65536 {what}");
                }
                let id = self.names.len() as u16;
                self.names.push(name.to_string());
                self.ids.insert(name.to_string(), id);
                id
            }
        };
        self.id = Some(id);
        Ok(id)
    }
}

/// Lines continued with `\` so far, and the line they started on.
#[derive(Default)]
struct Joined {
    text: Vec<u8>,
    first_line: usize,
}

/// Everything one pass over the lines gathers.
struct Scan {
    positions: Vec<[f64; 3]>,
    /// One per position once a `v` line had a colour (white before).
    colors: Option<Vec<[f32; 3]>>,
    colored: usize,
    normals: Vec<[f64; 3]>,
    /// The position of every face corner (maybe forward, checked at the end).
    corners: Vec<u32>,
    /// The normal of every corner (`NONE` without), once one had a normal.
    corner_normals: Vec<u32>,
    /// Corners per face.
    arities: Vec<u32>,
    /// (first face, group, material) of each run of faces that share them.
    tags: Vec<(usize, u16, u16)>,
    groups: Names,
    materials: Names,
    /// Corners, and corners with a normal.
    refs: usize,
    normal_refs: usize,
    /// A normal reference that is not an index of a `vn` line.
    bad_normal: bool,
    max_normal_ref: u64,
    /// Positive position indices beyond the count so far, and their line.
    forward: Vec<(u64, usize)>,
    /// The first `f` line that is wrong.
    face_error: Option<(usize, crate::Error)>,
    /// The first word of a `v` (x y z) or a `vn` line that is not a number.
    bad_position: Option<(usize, String)>,
    bad_normal_number: Option<(usize, String)>,
    last_line: usize,
    /// Why the line a [`LineReader`] returned [`FAILED`] for is wrong.
    error: Option<crate::Error>,
    /// The last face's group and material are resolved and end `tags`,
    /// and no `g`, `o` or `usemtl` line came since: the next face's are
    /// the same.
    tagged: bool,
}

impl Scan {
    fn new(len: usize) -> Scan {
        // Reserved from the byte length (capped), so no count read from the
        // file sizes them: the bunny's 206 KB hold 2503 `v` lines and 14904
        // corners, the estimates 5148 and 17160.
        let cap = 1 << 20;
        Scan {
            positions: Vec::with_capacity((len / 40).min(cap)),
            colors: None,
            colored: 0,
            normals: Vec::new(),
            corners: Vec::with_capacity((len / 12).min(4 * cap)),
            corner_normals: Vec::new(),
            arities: Vec::with_capacity((len / 36).min(cap)),
            tags: Vec::new(),
            groups: Names::default(),
            materials: Names::default(),
            refs: 0,
            normal_refs: 0,
            bad_normal: false,
            max_normal_ref: 0,
            forward: Vec::new(),
            face_error: None,
            bad_position: None,
            bad_normal_number: None,
            last_line: 0,
            error: None,
            tagged: false,
        }
    }

    // Not inlined into `parse` (nor `finish`): inlined, the bunny's parse
    // cost 8.2 M fuel, 7.3 M without.
    #[inline(never)]
    fn run(&mut self, text: &[u8]) -> Result<()> {
        // Lines as `split('\n')` gives them: a last one after the last `\n`.
        // The loop body is a table look-up and one indirect call: wasm-opt
        // inlines a function called from one place whatever its size, and
        // wasmi charges a loop iteration for every instruction of its body
        // outside nested `if`s and loops, so with the line kinds called
        // directly every line paid for all of them (an empty line 285 fuel).
        let mut at = 0;
        let mut line_no = 0;
        let mut joined = Joined::default();
        while at <= text.len() {
            line_no += 1;
            let next = if joined.text.is_empty() {
                let i = skip_blanks(text, at);
                let read = match text.get(i) {
                    Some(&c) => LINE_READERS[c as usize],
                    None => Scan::empty_line,
                };
                read(self, text, at, i, line_no, &mut joined)
            } else {
                Scan::other_line(self, text, at, at, line_no, &mut joined)
            };
            if next == FAILED {
                return Err(self.failed());
            }
            at = next;
        }
        // A `\` on the last line continues nothing: that line is dropped.
        self.last_line = line_no;
        Ok(())
    }

    /// The error a line reader returned [`FAILED`] for.
    #[inline(never)]
    fn failed(&mut self) -> crate::Error {
        self.error
            .take()
            .unwrap_or_else(|| crate::Error::new("OBJ: a line failed without a message"))
    }

    /// Any line through the general reader ([`LineReader`]).
    fn other_line(
        &mut self,
        text: &[u8],
        at: usize,
        _i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        match self.general_line(text, at, line_no, joined) {
            Ok(next) => next,
            Err(e) => {
                self.error = Some(e);
                FAILED
            }
        }
    }

    /// A line whose first word starts with `v`: `v x y z` and `vn x y z`
    /// read straight from the bytes, anything else by the general reader.
    fn v_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        let fast = match text.get(i + 1) {
            Some(b' ' | b'\t') => self.fast_vertex(text, i + 2),
            Some(b'n') => self.fast_normal(text, i + 2),
            _ => None,
        };
        if let Some(next) = fast {
            return next;
        }
        let slow = match text.get(i) {
            Some(&c) => SLOW_READERS[c as usize],
            None => Scan::other_line,
        };
        slow(self, text, at, i, line_no, joined)
    }

    /// A line whose first word starts with `v` but is not plain `v` or `vn`:
    /// `vt` and `vp` lines are ignored (skipped as comments: brain_skull's
    /// 3800 `vt` lines, obj lines 14.3 → 12.6 M fuel; out of [`Scan::v_line`],
    /// where the test cost every `v` line 10 fuel), the rest goes to the
    /// general reader.
    fn slow_v_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        let skipped = match text.get(i + 1) {
            Some(b't' | b'p') => comment(text, i),
            _ => None,
        };
        match skipped {
            Some(next) => next,
            None => self.other_line(text, at, i, line_no, joined),
        }
    }

    /// A line whose first word starts with `f`: faces of plain position
    /// indices read straight from the bytes ([`Scan::plain_face`]), any
    /// other through [`SLOW_READERS`] (where wasm-opt cannot inline
    /// [`Scan::fast_face`], whose code wasmi would charge every `f` line).
    fn f_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        if let Some(b' ' | b'\t') = text.get(i + 1) {
            match self.plain_face(text, i + 2, line_no) {
                0 => {}
                next => return next,
            }
        }
        let slow = match text.get(i) {
            Some(&c) => SLOW_READERS[c as usize],
            None => Scan::other_line,
        };
        slow(self, text, at, i, line_no, joined)
    }

    /// An `f` line that is not plain position indices: [`Scan::fast_face`],
    /// else the general reader.
    fn slow_face_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        let fast = match text.get(i + 1) {
            Some(b' ' | b'\t') => self.fast_face(text, i + 2, line_no),
            _ => Ok(None),
        };
        match fast {
            Ok(Some(next)) => next,
            Ok(None) => self.other_line(text, at, i, line_no, joined),
            Err(e) => {
                self.error = Some(e);
                FAILED
            }
        }
    }

    /// A comment line, unless a `\` continues it.
    fn comment_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        match comment(text, i) {
            Some(next) => next,
            None => self.other_line(text, at, i, line_no, joined),
        }
    }

    /// A line of blanks (or one that only looks so: a lone `\r`).
    fn empty_line(
        &mut self,
        text: &[u8],
        at: usize,
        i: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> usize {
        match line_break(text, i) {
            Some(next) => next,
            None => self.other_line(text, at, i, line_no, joined),
        }
    }

    /// A line through the general reader, joined with the next ones while it
    /// ends with `\`; where the next line starts.
    #[inline(never)]
    fn general_line(
        &mut self,
        text: &[u8],
        at: usize,
        line_no: usize,
        joined: &mut Joined,
    ) -> Result<usize> {
        let end = line_end(text, at);
        let mut raw = &text[at..end];
        if let [head @ .., b'\r'] = raw {
            raw = head;
        }
        // `\` at the end of a line continues it on the next one.
        if let [head @ .., b'\\'] = raw {
            if joined.text.is_empty() {
                joined.first_line = line_no;
            }
            joined.text.extend_from_slice(head);
            joined.text.push(b' ');
        } else if joined.text.is_empty() {
            self.line(raw, line_no)?;
        } else {
            joined.text.extend_from_slice(raw);
            let logical = std::mem::take(&mut joined.text);
            self.line(&logical, joined.first_line)?;
            joined.text = logical;
            joined.text.clear();
        }
        Ok(end + 1)
    }

    #[inline(never)]
    fn fast_vertex(&mut self, s: &[u8], i: usize) -> Option<usize> {
        // Read in place: no copy of the three values.
        self.positions.push([0.0; 3]);
        let next = match self.positions.last_mut() {
            Some(p) => fast_values(s, i, p),
            None => 0,
        };
        if next == 0 {
            self.positions.pop();
            return None;
        }
        if let Some(colors) = &mut self.colors {
            colors.push([1.0; 3]);
        }
        Some(next)
    }

    #[inline(never)]
    fn fast_normal(&mut self, s: &[u8], i: usize) -> Option<usize> {
        if !matches!(s.get(i), Some(b' ' | b'\t')) {
            return None;
        }
        let mut n = [0.0; 3];
        match fast_values(s, i + 1, &mut n) {
            0 => None,
            next => {
                self.normals.push(n);
                Some(next)
            }
        }
    }

    /// An `f` line of position indices only (`f 1 2 3`), already read and
    /// distinct, from `i` (after the blank that follows `f`): where the next
    /// line starts, 0 to leave the line to [`Scan::fast_face`] (nothing
    /// recorded), or [`FAILED`]. [`Scan::fast_face`] without its `/` and
    /// relative cases, whose code in the loop body wasmi charges every
    /// corner for (4968 `f 1 2 3` lines: 5.3 → 3.3 M fuel; bunny parse 9.5 →
    /// 7.4 M). The byte after a corner's digits is the blank before the next
    /// or the line break, so no blank skipping or line-break test runs
    /// between corners in the common case (`f 1 2 3` lines: 542 → 473 fuel
    /// each), and the digits are read eight bytes at a time (473 → 415,
    /// `f 1111 2222 3333` 580 → 414, with [`Scan::tag_face`] out of line).
    fn plain_face(&mut self, s: &[u8], mut i: usize, line_no: usize) -> usize {
        let start = self.corners.len();
        let count = self.positions.len() as u64;
        let next = loop {
            // A corner's digits eight bytes at a time (as in [`digits`]):
            // the eight bytes from `i`, or the line is left to `fast_face`
            // (only the text's last line can be that short).
            let Some(w) = s.get(i..i + 8) else {
                break None;
            };
            let mut word = [0u8; 8];
            word.copy_from_slice(w);
            let raw = u64::from_le_bytes(word);
            let d = raw ^ 0x3030_3030_3030_3030;
            let other = ((d & 0x7F7F_7F7F_7F7F_7F7F).wrapping_add(0x7676_7676_7676_7676) | d)
                & 0x8080_8080_8080_8080;
            let n = other.trailing_zeros() / 8;
            if n.wrapping_sub(1) >= 7 {
                // No digit (more blanks, the line's end, not plain) or 8 or
                // more of them (left to `fast_face`).
                match s[i] {
                    b' ' | b'\t' if n == 0 => {
                        i = skip_blanks(s, i);
                        continue;
                    }
                    _ if n == 0 => break line_break(s, i),
                    _ => break None,
                }
            }
            // The n digits at the top, the first most significant.
            let v = d << (8 * (8 - n));
            let v = ((v & 0x0F0F_0F0F_0F0F_0F0F).wrapping_mul(2561)) >> 8;
            let v = ((v & 0x00FF_00FF_00FF_00FF).wrapping_mul(6_553_601)) >> 16;
            let x = ((v & 0x0000_FFFF_0000_FFFF).wrapping_mul(42_949_672_960_001)) >> 32;
            // 1-based, of a position read already.
            if x == 0 || x > count {
                break None;
            }
            self.corners.push((x - 1) as u32);
            i += n as usize;
            match (raw >> (8 * n)) as u8 {
                b' ' | b'\t' => i += 1,
                b'\n' => break Some(i + 1),
                _ => break line_break(s, i),
            }
        };
        let c = &self.corners[start..];
        // A triangle's three tests without the windows loop (bunny obj lines
        // 3.95 → 3.89 M fuel, teapot 4.84 → 4.77 M).
        let plain = match *c {
            [p, q, r] => p != q && q != r && r != p,
            _ => c.len() >= 3 && c[0] != c[c.len() - 1] && c.windows(2).all(|w| w[0] != w[1]),
        };
        let Some(next) = next.filter(|_| plain) else {
            self.corners.truncate(start);
            return 0;
        };
        let n = c.len();
        if !self.corner_normals.is_empty() {
            self.corner_normals.resize(start + n, NONE);
        }
        if let Err(e) = self.commit_face(n, line_no) {
            self.error = Some(e);
            return FAILED;
        }
        next
    }

    /// An `f` line of plain `v`, `v/vt`, `v//vn` or `v/vt/vn` references to
    /// positions and normals already read, written straight to `corners`
    /// (and taken back on anything else: a forward or wrong index, a
    /// repeated corner, which the general reader handles).
    #[inline(never)]
    fn fast_face(&mut self, s: &[u8], mut i: usize, line_no: usize) -> Result<Option<usize>> {
        let start = self.corners.len();
        let count = self.positions.len();
        let normals = self.normals.len();
        let was_tracking = !self.corner_normals.is_empty();
        let mut tracking = was_tracking;
        let mut with_normals = 0;
        let mut max_normal_ref = self.max_normal_ref;
        let next = loop {
            i = skip_blanks(s, i);
            if let Some(next) = line_break(s, i) {
                break Some(next);
            }
            let Some((v, j)) = fast_int(s, i) else {
                break None;
            };
            i = j;
            let mut n = NONE;
            if s.get(i) == Some(&b'/') {
                i += 1;
                if let Some((_, j)) = fast_int(s, i) {
                    i = j; // texture coordinates are not used
                }
                if s.get(i) == Some(&b'/') {
                    i += 1;
                    if let Some((x, j)) = fast_int(s, i) {
                        i = j;
                        match index(x, normals) {
                            Ok(x) if x < normals as u64 => {
                                max_normal_ref = max_normal_ref.max(x + 1);
                                n = x as u32;
                            }
                            _ => break None,
                        }
                    }
                }
            }
            if !matches!(s.get(i), None | Some(b' ' | b'\t' | b'\r' | b'\n')) {
                break None;
            }
            match index(v, count) {
                Ok(v) if v < count as u64 => self.corners.push(v as u32),
                _ => break None,
            }
            if n != NONE {
                with_normals += 1;
                if !tracking {
                    self.corner_normals.resize(self.corners.len() - 1, NONE);
                    tracking = true;
                }
            }
            if tracking {
                self.corner_normals.push(n);
            }
        };
        let c = &self.corners[start..];
        let plain = c.len() >= 3 && c[0] != c[c.len() - 1] && c.windows(2).all(|w| w[0] != w[1]);
        let Some(next) = next.filter(|_| plain) else {
            self.corners.truncate(start);
            self.corner_normals
                .truncate(if was_tracking { start } else { 0 });
            return Ok(None);
        };
        self.max_normal_ref = max_normal_ref;
        self.normal_refs += with_normals;
        self.commit_face(c.len(), line_no)?;
        Ok(Some(next))
    }

    fn line(&mut self, line: &[u8], line_no: usize) -> Result<()> {
        let mut words = Words { s: line, i: 0 };
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        match keyword {
            b"v" => self.vertex(words, line_no),
            b"vn" => self.normal(words, line_no),
            b"f" | b"fo" => self.face(words, line_no),
            b"g" | b"o" => {
                self.tagged = false;
                self.groups.set(name(line, words.i));
                Ok(())
            }
            b"usemtl" => {
                self.tagged = false;
                self.materials.set(name(line, words.i));
                Ok(())
            }
            // vt, l, p, s, mtllib, curves, `t crease` tags, ...: not needed.
            _ => Ok(()),
        }
    }

    fn vertex(&mut self, words: Words, line_no: usize) -> Result<()> {
        let mut vals: [&[u8]; 6] = [&[]; 6];
        let mut n = 0;
        for w in words {
            if n < 6 {
                vals[n] = w;
            }
            n += 1;
        }
        if !matches!(n, 3 | 4 | 6) {
            bail!("OBJ: line {line_no}: `v` takes x y z, with w or r g b, not {n} values");
        }
        let mut p = [0.0; 3];
        for (c, w) in p.iter_mut().zip(&vals) {
            *c = number_or_nan(w, line_no, &mut self.bad_position);
        }
        self.positions.push(p);
        if n == 6 {
            let mut rgb = [0.0; 3];
            for (c, w) in rgb.iter_mut().zip(&vals[3..]) {
                match number(w) {
                    Some(x) => *c = channel(x),
                    None => bail!("OBJ: line {line_no}: `{}` is not a number", lossy(w)),
                }
            }
            let before = self.positions.len() - 1;
            self.colors
                .get_or_insert_with(|| vec![[1.0; 3]; before])
                .push(rgb);
            self.colored += 1;
        } else if let Some(colors) = &mut self.colors {
            colors.push([1.0; 3]);
        }
        Ok(())
    }

    fn normal(&mut self, mut words: Words, line_no: usize) -> Result<()> {
        let mut n = [0.0; 3];
        for c in &mut n {
            let Some(w) = words.next() else {
                bail!("OBJ: line {line_no}: `vn` takes x y z");
            };
            *c = number_or_nan(w, line_no, &mut self.bad_normal_number);
        }
        self.normals.push(n);
        Ok(())
    }

    fn face(&mut self, words: Words, line_no: usize) -> Result<()> {
        // (position, normal or u64::MAX) of each corner.
        let mut refs: SmallVec<[(u64, u64); 8]> = SmallVec::new();
        for w in words {
            match self.corner(w, line_no) {
                Ok(r) => refs.push(r),
                Err(e) => {
                    // Reported at the end unless an earlier line is also wrong.
                    self.face_error.get_or_insert((line_no, e));
                    return Ok(());
                }
            }
        }
        self.add_face(&mut refs, line_no)
    }

    /// A face's corners, once they are all valid references.
    fn add_face(&mut self, refs: &mut SmallVec<[(u64, u64); 8]>, line_no: usize) -> Result<()> {
        if refs.windows(2).any(|w| w[0].0 == w[1].0) {
            refs.dedup_by_key(|r| r.0);
        }
        while refs.len() > 1 && refs.first().map(|r| r.0) == refs.last().map(|r| r.0) {
            refs.pop();
        }
        if refs.len() < 3 {
            return Ok(()); // a point or a line, not a surface
        }
        let with_normals = refs.iter().filter(|r| r.1 != u64::MAX).count();
        self.normal_refs += with_normals;
        // Forward references past u32 are out of range: the end says so.
        self.corners
            .extend(refs.iter().map(|r| r.0.min(u32::MAX as u64) as u32));
        if with_normals > 0 || !self.corner_normals.is_empty() {
            // Kept for every corner from the first one with a normal on.
            let before = self.corners.len() - refs.len();
            self.corner_normals.resize(before, NONE);
            self.corner_normals
                .extend(refs.iter().map(|r| r.1.min(NONE as u64) as u32));
        }
        self.commit_face(refs.len(), line_no)
    }

    /// Count the face whose `n` corners were just added, with its group
    /// and material.
    #[inline]
    fn commit_face(&mut self, n: usize, line_no: usize) -> Result<()> {
        self.refs += n;
        self.arities.push(n as u32);
        if self.tagged {
            return Ok(());
        }
        self.tag_face(line_no)
    }

    /// The group and material of the face just counted, the first one
    /// after a `g`, `o` or `usemtl` line (or the first face): out of line,
    /// as a face of the same run costs only a flag test (bunny obj lines
    /// 4.90 → 4.16 M fuel with the eight-byte corners of `plain_face`).
    #[inline(never)]
    fn tag_face(&mut self, line_no: usize) -> Result<()> {
        let g = match self.groups.id {
            Some(id) => id,
            None => self.groups.resolve("default", "groups", line_no)?,
        };
        let m = match self.materials.id {
            Some(id) => id,
            None => self.materials.resolve("", "materials", line_no)?,
        };
        if self.tags.last().map(|t| (t.1, t.2)) != Some((g, m)) {
            self.tags.push((self.arities.len() - 1, g, m));
        }
        self.tagged = true;
        Ok(())
    }

    /// One corner of a face: `v`, `v/vt`, `v//vn` or `v/vt/vn`; the position
    /// index (0-based) and the normal's (`u64::MAX` without one; a bad one
    /// only marks the normals unusable).
    fn corner(&mut self, w: &[u8], line_no: usize) -> Result<(u64, u64)> {
        let mut parts = w.split(|&c| c == b'/');
        let v = parts.next().unwrap_or(b"");
        let _vt = parts.next();
        let vn = parts.next().filter(|s| !s.is_empty());
        if parts.next().is_some() {
            bail!(
                "OBJ: line {line_no}: `{}` is not a vertex reference (v, v/vt, v//vn or v/vt/vn)",
                lossy(w)
            );
        }
        let count = self.positions.len();
        let v = match resolve(v, count) {
            Some(Ok(v)) => v,
            Some(Err(why)) => bail!("OBJ: line {line_no}: vertex index `{}`: {why}", lossy(v)),
            None => bail!(
                "OBJ: line {line_no}: `{}` is not a vertex reference",
                lossy(w)
            ),
        };
        if v >= count as u64 {
            self.forward.push((v, line_no));
        }
        let n = match vn.map(|n| resolve(n, self.normals.len())) {
            None => u64::MAX,
            Some(Some(Ok(n))) => {
                self.max_normal_ref = self.max_normal_ref.max(n + 1);
                n
            }
            Some(_) => {
                self.bad_normal = true;
                u64::MAX
            }
        };
        Ok((v, n))
    }

    #[inline(never)]
    fn finish(mut self) -> Result<Mesh> {
        let count = self.positions.len();
        let out_of_range = self
            .forward
            .iter()
            .find(|(v, _)| *v >= count as u64)
            .map(|&(v, line)| {
                let msg = format!(
                    "OBJ: line {line}: vertex index {} is out of range: the file has {count} vertices",
                    v + 1
                );
                (line, crate::Error::new(msg))
            });
        let first = earlier(self.face_error.take(), out_of_range);
        if let Some((_, e)) = first {
            return Err(e);
        }
        if count > u32::MAX as usize {
            bail!("OBJ: line {}: more than 2^32 vertices", self.last_line);
        }
        let bad_normal = self.bad_normal || self.max_normal_ref > self.normals.len() as u64;
        // Normals missing on some corners or out of range somewhere: none
        // are used (the renderer computes its own), and a `vn` line that is
        // not numbers is then no error either.
        let partial_normals = self.normal_refs > 0 && (self.normal_refs < self.refs || bad_normal);
        let use_normals = !partial_normals;

        if self.arities.is_empty() {
            // No faces: the vertices are a point set (or nothing).
            if let Some((line, w)) = self.bad_position {
                bail!("OBJ: line {line}: `{w}` is not a number");
            }
            let b = MeshBuilder {
                positions: self.positions,
                ..Default::default()
            };
            return Ok(b.finish());
        }
        let bad_number = earlier(
            self.bad_position.take(),
            self.bad_normal_number.take().filter(|_| use_normals),
        );
        if let Some((line, w)) = bad_number {
            bail!("OBJ: line {line}: `{w}` is not a number");
        }

        // Every corner has a normal, or none has.
        let with_normals = use_normals && self.normal_refs > 0;
        let named_groups = self.groups.named;
        let any_material = self.materials.named;
        let mut m = Build {
            b: MeshBuilder::default(),
            vertex: vec![NONE; count],
            first_normal: vec![NONE; if with_normals { count } else { 0 }],
            pairs: HashMap::default(),
            vertex_normals: Vec::new(),
            colors: Vec::new(),
            with_normals,
        };
        m.b.positions.reserve(count);
        m.b.indices
            .reserve(self.refs.saturating_sub(2 * self.arities.len()));
        // Triangles of finite positions without normals, the common case,
        // take the short way; the rest is out of line (wasmi charges each
        // iteration for the whole loop body: bunny 3.7 → 0.9 M fuel).
        let simple = !with_normals
            && self
                .positions
                .iter()
                .all(|p| p.iter().all(|c| c.is_finite()));
        let mut at = 0;
        let (mut tag, mut group, mut material) = (0, 0, 0);
        for (f, &n) in self.arities.iter().enumerate() {
            while let Some(&(first, g, m)) = self.tags.get(tag) {
                if first > f {
                    break;
                }
                (group, material) = (g, m);
                tag += 1;
            }
            let group = named_groups.then_some(group);
            let material = any_material.then_some(material);
            let end = at + n as usize;
            match self.corners.get(at..end) {
                Some(&[p0, p1, p2]) if simple => {
                    let t = [
                        m.vertex(&self, p0),
                        m.vertex(&self, p1),
                        m.vertex(&self, p2),
                    ];
                    m.b.indices.push(t);
                    if let Some(g) = group {
                        m.b.face_groups.push(g);
                    }
                    if let Some(mat) = material {
                        m.b.face_materials.push(mat);
                    }
                }
                _ => m.face(&self, at..end, group, material),
            }
            at = end;
        }
        let mut b = m.b;
        if with_normals {
            b.normals = unit_normals(&m.vertex_normals).unwrap_or_default();
        }
        if self.colored > 0 {
            b.vertex_colors = m.colors;
        }
        if named_groups {
            b.group_names = self.groups.names;
        }
        if any_material {
            b.material_names = self.materials.names;
        }
        Ok(b.finish())
    }
}

/// The mesh being built from the faces, and the vertex of each
/// (position, normal) pair.
struct Build {
    b: MeshBuilder,
    /// The vertex of each position: the one with its first normal.
    vertex: Vec<u32>,
    first_normal: Vec<u32>,
    /// (position, normal) pairs that are not a position's first.
    pairs: HashMap<(u32, u32), u32, BuildHasherDefault<PairHasher>>,
    vertex_normals: Vec<[f64; 3]>,
    colors: Vec<[f32; 3]>,
    with_normals: bool,
}

impl Build {
    /// The vertex of position `p` (no normals).
    #[inline(always)]
    fn vertex(&mut self, scan: &Scan, p: u32) -> u32 {
        match self.vertex[p as usize] {
            NONE => self.new_vertex(scan, p, NONE),
            v => v,
        }
    }

    #[inline(never)]
    fn new_vertex(&mut self, scan: &Scan, p: u32, normal: u32) -> u32 {
        let next = self.b.positions.len() as u32;
        if self.vertex[p as usize] == NONE {
            self.vertex[p as usize] = next;
            if self.with_normals {
                self.first_normal[p as usize] = normal;
            }
        }
        self.b.positions.push(scan.positions[p as usize]);
        if let Some(c) = &scan.colors {
            self.colors.push(c[p as usize]);
        }
        if self.with_normals {
            self.vertex_normals.push(scan.normals[normal as usize]);
        }
        next
    }

    /// Any face: its vertices, then ear clipped by `push_polygon` (which
    /// also drops faces with non-finite positions).
    #[inline(never)]
    fn face(
        &mut self,
        scan: &Scan,
        corners: std::ops::Range<usize>,
        group: Option<u16>,
        material: Option<u16>,
    ) {
        let mut poly: SmallVec<[u32; 8]> = SmallVec::new();
        for k in corners {
            let p = scan.corners[k];
            let normal = if self.with_normals {
                scan.corner_normals[k]
            } else {
                NONE
            };
            let known = self.vertex[p as usize];
            let id = if known == NONE {
                self.new_vertex(scan, p, normal)
            } else if !self.with_normals || self.first_normal[p as usize] == normal {
                known
            } else {
                let next = self.b.positions.len() as u32;
                let id = *self.pairs.entry((p, normal)).or_insert(next);
                if id == next {
                    self.new_vertex(scan, p, normal);
                }
                id
            };
            poly.push(id);
        }
        push_polygon(&mut self.b, &poly, None, group, material);
    }
}

/// A multiplicative hash of (position, normal) pairs: with SipHash the
/// brain_skull's vertices cost 14.2 M fuel, with this 6.3 M. The map is
/// only looked up, never iterated, so the order stays deterministic.
#[derive(Default)]
struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u32(b as u32);
        }
    }

    fn write_u32(&mut self, x: u32) {
        self.0 = (self.0.rotate_left(5) ^ x as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// A comment line from `i`: where the next line starts, unless a `\`
/// continues it on the next line.
#[inline(never)]
fn comment(s: &[u8], i: usize) -> Option<usize> {
    let end = line_end(s, i);
    let line = &s[i..end];
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    (!line.ends_with(b"\\")).then_some(end + 1)
}

/// The end of the line starting at `from`: the next `\n`, or the end.
fn line_end(s: &[u8], from: usize) -> usize {
    match s
        .get(from..)
        .and_then(|r| r.iter().position(|&c| c == b'\n'))
    {
        Some(k) => from + k,
        None => s.len(),
    }
}

/// The words of a line, split at ASCII whitespace, up to a word that
/// starts with `#` (a comment; `1.#IND` is a number).
struct Words<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Iterator for Words<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let s = self.s;
        let mut i = self.i;
        while i < s.len() && s[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == s.len() || s[i] == b'#' {
            self.i = s.len();
            return None;
        }
        let start = i;
        while i < s.len() && !s[i].is_ascii_whitespace() {
            i += 1;
        }
        self.i = i;
        Some(&s[start..i])
    }
}

/// The name after a `g`, `o` or `usemtl` keyword that ends at `from`, up to
/// a comment, trimmed; `None` when it is empty.
fn name(line: &[u8], from: usize) -> Option<String> {
    let rest = &line[from..];
    let cut = rest
        .iter()
        .enumerate()
        .find(|&(i, &c)| c == b'#' && (i == 0 || rest[i - 1].is_ascii_whitespace()))
        .map_or(rest.len(), |(i, _)| i);
    let name = String::from_utf8_lossy(&rest[..cut]);
    let name = name.trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// The value of a coordinate word, or NaN when it is not a number, the
/// first such word (and its line) kept in `first_bad` for the end to
/// report if the value turns out to be used (out of line: rare).
#[inline(always)]
fn number_or_nan(w: &[u8], line_no: usize, first_bad: &mut Option<(usize, String)>) -> f64 {
    match number(w) {
        Some(x) => x,
        None => not_a_number(w, line_no, first_bad),
    }
}

#[inline(never)]
fn not_a_number(w: &[u8], line_no: usize, first_bad: &mut Option<(usize, String)>) -> f64 {
    if first_bad.is_none() {
        *first_bad = Some((line_no, lossy(w)));
    }
    f64::NAN
}

/// Of two problems found by line, the one on the earlier line (`a` on a tie).
fn earlier<T>(a: Option<(usize, T)>, b: Option<(usize, T)>) -> Option<(usize, T)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// A word for a message: control characters (a vertical tab, ...) escaped.
fn lossy(w: &[u8]) -> String {
    let mut out = String::new();
    for c in String::from_utf8_lossy(w).chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Resolve a 1-based or negative (relative) OBJ index against `count`
/// elements seen so far. Positive indices may point forward; the caller
/// checks them against the final count. `None`: not an integer.
fn resolve(tok: &[u8], count: usize) -> Option<Result<u64, &'static str>> {
    integer(tok).map(|i| index(i, count))
}

fn index(i: i64, count: usize) -> Result<u64, &'static str> {
    match i {
        0 => Err("0 is not an OBJ index (they start at 1)"),
        i if i > 0 => Ok(i as u64 - 1),
        i if i.unsigned_abs() <= count as u64 => Ok(count as u64 - i.unsigned_abs()),
        _ => Err("the relative index reaches before the first element"),
    }
}

/// Spaces and tabs from `i` on: where the next word (or the line's end) is.
#[inline]
fn skip_blanks(s: &[u8], mut i: usize) -> usize {
    while let Some(b' ' | b'\t') = s.get(i) {
        i += 1;
    }
    i
}

/// Where the next line starts when the line ends at `i` (`\n`, `\r\n` or
/// the end of the text).
#[inline]
fn line_break(s: &[u8], i: usize) -> Option<usize> {
    match (s.get(i), s.get(i + 1)) {
        (None, _) => Some(s.len() + 1),
        (Some(b'\n'), _) => Some(i + 1),
        (Some(b'\r'), Some(b'\n')) => Some(i + 2),
        _ => None,
    }
}

/// Exactly three numbers from `i` to the end of the line, stored in `p`,
/// and where the next line starts; 0 when the line is anything else (left
/// to the general reader).
#[inline(never)]
fn fast_values(s: &[u8], i: usize, p: &mut [f64; 3]) -> usize {
    // Three copies of `value`, not a loop: as a loop, with a call to the
    // slow word reader in it that wasm-opt inlined, `v 0 0 0` lines cost
    // 780 fuel each, 518 so.
    let Some(i) = value(s, i, &mut p[0]) else {
        return 0;
    };
    let Some(i) = value(s, i, &mut p[1]) else {
        return 0;
    };
    let Some(i) = value(s, i, &mut p[2]) else {
        return 0;
    };
    line_break(s, skip_blanks(s, i)).unwrap_or(0)
}

/// The number in the word at `i` (after blanks), in `out`, and the index
/// after it, or after the one blank that follows it; `None` when it is not
/// a number [`scan_number`] reads exactly followed by whitespace or the
/// text's end (the general reader then reads the line: `inf`, 17 digits,
/// `1e400`, a comment, a `\\`, ...).
///
/// With a single blank skipped without a loop, and the rest left to the
/// general reader instead of a slow word reader here: bunny obj lines 4.16
/// → 3.92 M fuel, `v 0 0 0` lines 582 → 488 each.
#[inline(always)]
fn value(s: &[u8], mut i: usize, out: &mut f64) -> Option<usize> {
    if let Some(b' ' | b'\t') = s.get(i) {
        i = skip_blanks(s, i);
    }
    let (x, j) = scan_number(s, i);
    let (x, j) = match (x?, s.get(j)) {
        (x, Some(b' ')) => (x, j + 1),
        (x, Some(b'\t' | b'\n') | None) => (x, j),
        (x, Some(c)) if c.is_ascii_whitespace() => (x, j),
        _ => return None,
    };
    *out = x;
    Some(j)
}

/// A small integer (at most 18 digits, an optional `-`) at `i`, and the
/// index after it; larger ones and a `+` are left to [`integer`].
#[inline]
fn fast_int(s: &[u8], mut i: usize) -> Option<(i64, usize)> {
    let neg = s.get(i) == Some(&b'-');
    i += neg as usize;
    let start = i;
    let mut x: u64 = 0;
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        x = x.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    if i == start || i - start > 18 {
        return None;
    }
    Some((if neg { -(x as i64) } else { x as i64 }, i))
}

const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// The decimal digits from `i` on appended to `x` (wrapping past u64: the
/// callers count digits), and the index after them.
///
/// Eight bytes at a time while eight are left: which of them are digits
/// and their value by SWAR arithmetic on one u64 (bunny parse 8.6 → 7.4 M
/// fuel, brain_skull 29.1 → 26.6 M; in [`Scan::fast_face`]'s loop the byte
/// loop of [`fast_int`] was cheaper for face indices: 6.3 against 7.8 M on
/// 4968 `f 1 2 3` lines; [`Scan::plain_face`] has its own eight-byte step).
#[inline]
fn digits(s: &[u8], mut i: usize, mut x: u64) -> (u64, usize) {
    while let Some(w) = s.get(i..i + 8) {
        let mut word = [0u8; 8];
        word.copy_from_slice(w);
        let d = u64::from_le_bytes(word) ^ 0x3030_3030_3030_3030;
        // Bit 7 of a byte set when it is not 0..=9 (the digits now), with no
        // carry between bytes.
        let other = ((d & 0x7F7F_7F7F_7F7F_7F7F).wrapping_add(0x7676_7676_7676_7676) | d)
            & 0x8080_8080_8080_8080;
        let n = (other.trailing_zeros() / 8) as usize;
        if n == 0 {
            return (x, i);
        }
        // The n digits at the top, the first most significant; zeros below.
        let v = d << (8 * (8 - n));
        let v = ((v & 0x0F0F_0F0F_0F0F_0F0F).wrapping_mul(2561)) >> 8;
        let v = ((v & 0x00FF_00FF_00FF_00FF).wrapping_mul(6_553_601)) >> 16;
        let v = ((v & 0x0000_FFFF_0000_FFFF).wrapping_mul(42_949_672_960_001)) >> 32;
        x = x.wrapping_mul(POW10_U64[n]).wrapping_add(v);
        i += n;
        if n < 8 {
            return (x, i);
        }
    }
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        x = x.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    (x, i)
}

/// [`digits`] one byte at a time: for the integer part of a coordinate,
/// mostly one or two digits, cheaper than a first eight-byte step (bunny
/// `v 0 0 0` lines 615 → 582 fuel each).
#[inline]
fn byte_digits(s: &[u8], mut i: usize, mut x: u64) -> (u64, usize) {
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        x = x.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    (x, i)
}

/// An `i64` as `str::parse` reads it: an optional sign and decimal digits.
fn integer(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    // Accumulated negative, so i64::MIN fits.
    let mut x: i64 = 0;
    for &c in digits {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        x = x.checked_mul(10)?.checked_sub(d as i64)?;
    }
    if neg {
        Some(x)
    } else {
        x.checked_neg()
    }
}

/// Exact powers of ten: every one up to 1e22 is an f64 without rounding.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A number as `str::parse::<f64>` reads it (correctly rounded), also in
/// MSVC's spellings of non-finite numbers; `None` when it is not one.
///
/// The fast path is Clinger's exact case: up to 19
/// significant digits gathered in a u64; when that is below 2^53 and the
/// decimal exponent within ±22, both it and the power of ten are exact
/// f64s and one IEEE multiplication or division rounds correctly.
/// Everything else goes to the standard library.
pub(crate) fn number(tok: &[u8]) -> Option<f64> {
    if let Some(x) = fast_number(tok) {
        return Some(x);
    }
    // Lossy: `1.#IND` followed by bytes that are not UTF-8 is still NaN.
    msvc_number(&String::from_utf8_lossy(tok)).parse().ok()
}

fn fast_number(tok: &[u8]) -> Option<f64> {
    match scan_number(tok, 0) {
        (Some(x), j) if j == tok.len() => Some(x),
        _ => None,
    }
}

/// Clinger's fast path on the number that starts at `i`: its value when it
/// is exact that way, and the index where the number's syntax stopped.
#[inline(always)]
fn scan_number(s: &[u8], mut i: usize) -> (Option<f64>, usize) {
    let neg = s.get(i) == Some(&b'-');
    if neg || s.get(i) == Some(&b'+') {
        i += 1;
    }
    // All digits, leading zeros too: 19 of them always fit in a u64.
    let start = i;
    let (mut mantissa, j) = byte_digits(s, i, 0);
    i = j;
    let mut count = i - start;
    let mut exp: i64 = 0;
    if s.get(i) == Some(&b'.') {
        let start = i + 1;
        (mantissa, i) = digits(s, start, mantissa);
        count += i - start;
        exp = -((i - start) as i64);
    }
    if count == 0 {
        return (None, i);
    }
    if let Some(b'e' | b'E') = s.get(i) {
        i += 1;
        let eneg = s.get(i) == Some(&b'-');
        if eneg || s.get(i) == Some(&b'+') {
            i += 1;
        }
        let start = i;
        let mut e: i64 = 0;
        while let Some(&c) = s.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            // Past ±10⁶ the value is 0 or infinite: the slow path says which.
            e = (e * 10 + d as i64).min(1_000_000);
            i += 1;
        }
        if i == start {
            return (None, i);
        }
        exp += if eneg { -e } else { e };
    }
    if count > 19 || mantissa >= 1 << 53 {
        return (None, i);
    }
    let m = mantissa as f64;
    let x = if mantissa == 0 {
        0.0
    } else if (0..=22).contains(&exp) {
        m * POW10[exp as usize]
    } else if (-22..0).contains(&exp) {
        m / POW10[(-exp) as usize]
    } else {
        return (None, i);
    };
    (Some(if neg { -x } else { x }), i)
}

/// MSVC's spellings of non-finite numbers (`1.#IND`, `-1.#INF`, `1.#QNAN`).
fn msvc_number(tok: &str) -> &str {
    if !tok.contains('#') {
        return tok;
    }
    let upper = tok.to_ascii_uppercase();
    if upper.contains("#INF") {
        if tok.starts_with('-') {
            "-inf"
        } else {
            "inf"
        }
    } else if upper.contains("#IND")
        || upper.contains("#QNAN")
        || upper.contains("#SNAN")
        || upper.contains("#NAN")
    {
        "NaN"
    } else {
        tok
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    /// `number` must read what `str::parse::<f64>` reads, bit for bit, and
    /// refuse what it refuses (MSVC's `1.#IND` aside).
    fn check_number(tok: &str) {
        let want = tok.parse::<f64>().ok();
        let got = number(tok.as_bytes());
        assert_eq!(
            got.map(f64::to_bits),
            want.map(f64::to_bits),
            "{tok:?}: {got:?} against {want:?}"
        );
        // In a line too, where the word ends at a space or a line break:
        // the fast path reads it so or leaves it to the general reader.
        for tail in [" ", "\n", "\r\n", ""] {
            let s = format!("{tok}{tail}");
            let mut x = 0.0;
            if value(s.as_bytes(), 0, &mut x).is_some() {
                assert_eq!(Some(x.to_bits()), want.map(f64::to_bits), "{s:?}");
            }
        }
    }

    #[test]
    fn numbers_are_read_as_the_standard_library_reads_them() {
        for tok in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.0",
            ".5",
            "5.",
            "-.5",
            "+.5e+2",
            "1e5",
            "1E5",
            "1.e5",
            "1e",
            "1e+",
            "e5",
            ".",
            "-",
            "+",
            "",
            "1e308",
            "1e309",
            "-1e309",
            "2e-308",
            "4.9e-324",
            "5e-324",
            "2e-324",
            "2.2250738585072014e-308",
            "1.7976931348623157e308",
            "9007199254740992",
            "9007199254740993",
            "9007199254740993.0",
            "123456789012345678",
            "1234567890123456789",
            "12345678901234567890",
            "0.1",
            "0.2",
            "0.3",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "3.4101800e-003",
            "-8.1719160e-002",
            "00000000000000000000001",
            "0.000000000000000000000000000001",
            "inf",
            "-inf",
            "+inf",
            "infinity",
            "INF",
            "nan",
            "NaN",
            "-nan",
            "1_000",
            "0x10",
            "1,5",
            "1.5.5",
            "--1",
            "1e1000000000",
            "1e-99999999",
            "3.1+e2",
            "0.5a",
            "1e+5",
            "1e-5",
            "1.0000000000000000000000000001",
        ] {
            check_number(tok);
        }
        // Every digit count, point position and exponent: generated.
        let mut next = crate::testing::xorshift(0x000b_1ec7);
        for _ in 0..200_000 {
            let r = next();
            let ndigits = 1 + (r % 24) as usize;
            let mut t = String::new();
            match (r >> 8) % 4 {
                0 => t.push('-'),
                1 => t.push('+'),
                _ => {}
            }
            let point = ((r >> 12) % (ndigits as u64 + 2)) as usize;
            let zeros = ((r >> 20) % 4) as usize;
            for _ in 0..zeros {
                t.push('0');
            }
            for k in 0..ndigits {
                if k == point {
                    t.push('.');
                }
                t.push((b'0' + (next() % 10) as u8) as char);
            }
            if (r >> 24) % 3 > 0 {
                t.push(if (r >> 26) % 2 == 0 { 'e' } else { 'E' });
                match (r >> 27) % 3 {
                    0 => t.push('-'),
                    1 => t.push('+'),
                    _ => {}
                }
                let e = (r >> 30) % if (r >> 40) % 4 == 0 { 400 } else { 30 };
                t.push_str(&format!("{:0width$}", e, width = ((r >> 50) % 4) as usize));
            }
            check_number(&t);
        }
    }

    #[test]
    fn msvc_numbers_and_the_digit_reader() {
        assert!(number(b"1.#IND").is_some_and(f64::is_nan));
        assert!(number(b"-1.#IND00").is_some_and(f64::is_nan));
        assert_eq!(number(b"1.#INF"), Some(f64::INFINITY));
        assert_eq!(number(b"-1.#INF"), Some(f64::NEG_INFINITY));
        assert!(number(b"1.#QNAN\xff").is_some_and(f64::is_nan));
        assert_eq!(number(b"1.#ABC"), None);
        // The models' spellings take the fast path, in a line too.
        for tok in ["-3.4101800e-003", "78.850388", "-2.991600", "-68.0000", "1"] {
            assert!(fast_number(tok.as_bytes()).is_some(), "{tok}");
            for tail in [" ", "\n", "\r\n", "", "\t"] {
                let line = format!("{tok}{tail}");
                assert!(value(line.as_bytes(), 0, &mut 0.0).is_some(), "{line:?}");
            }
        }
        // Eight at a time and one at a time agree, at every length and offset.
        let text = b"0123456789876543210x12345678 9";
        for i in 0..text.len() {
            let want = text[i..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .fold(0u64, |x, &c| {
                    x.wrapping_mul(10).wrapping_add((c - b'0') as u64)
                });
            let n = text[i..].iter().take_while(|c| c.is_ascii_digit()).count();
            assert_eq!(digits(text, i, 0), (want, i + n), "at {i}");
        }
    }

    #[test]
    fn integers_are_read_as_the_standard_library_reads_them() {
        for tok in [
            "0",
            "1",
            "-1",
            "+1",
            "007",
            "-0",
            "",
            "-",
            "+",
            "1a",
            "9223372036854775807",
            "9223372036854775808",
            "-9223372036854775808",
            "-9223372036854775809",
            "1.0",
            " 1",
        ] {
            assert_eq!(integer(tok.as_bytes()), tok.parse::<i64>().ok(), "{tok:?}");
            let fast = fast_int(tok.as_bytes(), 0).filter(|&(_, j)| j == tok.len());
            if let Some((x, _)) = fast {
                assert_eq!(Some(x), tok.parse::<i64>().ok(), "{tok:?}");
            }
        }
        // The most negative index is "before the first element", not a panic.
        assert_eq!(
            resolve(b"-9223372036854775808", 3),
            Some(Err("the relative index reaches before the first element"))
        );
    }

    /// The line loop with its fast readers records what the general reader
    /// alone records, line by line: on generated texts of every line kind
    /// (ignored keywords, odd first bytes, continuations, comments).
    #[test]
    fn the_line_loop_reads_as_the_general_reader() {
        let lines = [
            "v 0 0 0",
            "v 1 0 0",
            "v 0 1 0",
            "v 1.5 -2e-3 7",
            "vn 0 0 1",
            "vt 0.5 0.5",
            "vt 1 \\",
            "vp 1 2",
            "vtx 1",
            "s 1",
            "s off",
            "l 1 2",
            "p 1",
            "mtllib a.mtl",
            "usemtl red",
            "o thing",
            "g a b",
            "f 1 2 3",
            "f 1//1 2//1 3//1",
            "f 3 2 1 \\",
            "f -1 -2 -3",
            "# comment \\",
            "# c",
            "",
            "  ",
            "\x0bv 1 2 3",
            "\x0cv 1 2 3",
            "\x0cf 1 2 3",
            "\u{e9}v 1 2 3",
            "v\x0c1 2 3",
            "vn\t1 1 1",
            "\tv 2 2 2",
            "fo 1 2 3",
            "f\t1 2 3",
            "\r",
            "x y z",
        ];
        let mut next = crate::testing::xorshift(0x11e5);
        for _ in 0..5_000 {
            let mut text = String::new();
            for _ in 0..next() % 12 {
                text.push_str(lines[(next() % lines.len() as u64) as usize]);
                text.push_str(if next() % 5 == 0 { "\r\n" } else { "\n" });
            }
            let bytes = text.as_bytes();
            let mut fast = Scan::new(bytes.len());
            let got = fast.run(bytes);
            let mut general = Scan::new(bytes.len());
            let mut joined = Joined::default();
            let (mut at, mut line_no) = (0, 0);
            let want = loop {
                if at > bytes.len() {
                    break Ok(());
                }
                line_no += 1;
                match general.general_line(bytes, at, line_no, &mut joined) {
                    Ok(next) => at = next,
                    Err(e) => break Err(e),
                }
            };
            assert_eq!(got, want, "{text:?}");
            let bits = |p: &Vec<[f64; 3]>| -> Vec<u64> {
                p.iter().flatten().map(|x| x.to_bits()).collect()
            };
            assert_eq!(bits(&fast.positions), bits(&general.positions), "{text:?}");
            assert_eq!(bits(&fast.normals), bits(&general.normals), "{text:?}");
            assert_eq!(
                (&fast.corners, &fast.arities, &fast.tags, fast.refs),
                (
                    &general.corners,
                    &general.arities,
                    &general.tags,
                    general.refs
                ),
                "{text:?}"
            );
            assert_eq!(
                (&fast.corner_normals, fast.normal_refs, &fast.forward),
                (
                    &general.corner_normals,
                    general.normal_refs,
                    &general.forward
                ),
                "{text:?}"
            );
            assert_eq!(
                (&fast.groups.names, &fast.materials.names),
                (&general.groups.names, &general.materials.names),
                "{text:?}"
            );
            assert_eq!(
                (
                    &fast.face_error,
                    &fast.bad_position,
                    &fast.bad_normal_number
                ),
                (
                    &general.face_error,
                    &general.bad_position,
                    &general.bad_normal_number
                ),
                "{text:?}"
            );
        }
    }

    /// `fast_vertex` reads a line as the general reader does, or leaves it
    /// to it having recorded nothing: on generated `v` lines of numbers in
    /// every spelling (signs, exponents, many digits, leading zeros, `.5`,
    /// `5.`, inf and NaN, not numbers), blanks and line ends.
    #[test]
    fn fast_vertices_are_read_as_the_general_reader_reads_them() {
        let tokens = [
            "0",
            "-0",
            "1",
            "-3.4101800e-003",
            "1.3031957e-001",
            ".5",
            "5.",
            "-.5",
            "+1.5",
            "1e5",
            "1E-5",
            "007.25",
            "-00.000",
            "123456789012345678",
            "1234567890123456789",
            "0.12345678901234567",
            "9007199254740993",
            "2.2250738585072014e-308",
            "1e-22",
            "1e23",
            "1e400",
            "-1e-400",
            "inf",
            "-inf",
            "nan",
            "1.#IND",
            "x",
            "1e",
            "-",
            ".",
            "1.5.5",
            "0x10",
            "1,5",
            "1#",
            "3.1+e2",
        ];
        let mut next = crate::testing::xorshift(0x7e57_0001);
        let blanks = [" ", " ", " ", "  ", "\t", " \t"];
        let mut fast_lines = 0;
        for _ in 0..100_000 {
            let mut text = String::from(if next() % 8 == 0 { "v\t" } else { "v " });
            let n = [3, 3, 3, 3, 2, 4, 6][(next() % 7) as usize];
            for k in 0..n {
                if k > 0 {
                    text.push_str(blanks[(next() % blanks.len() as u64) as usize]);
                }
                // Mostly numbers the fast path takes; generated digits too.
                let r = next();
                if r % 3 == 0 {
                    text.push_str(tokens[(r / 4 % tokens.len() as u64) as usize]);
                } else {
                    let neg = if r & 16 == 0 { "-" } else { "" };
                    let e = if r & 32 == 0 {
                        format!("e-{:03}", r / 64 % 30)
                    } else {
                        String::new()
                    };
                    text.push_str(&format!(
                        "{neg}{}.{:07}{e}",
                        r / 4096 % 100,
                        r / 8 % 10_000_000
                    ));
                }
            }
            let ends = [
                "\n", "\r\n", "", " \n", " # c\n", "\r", "\x0b\n", "\n", "\n",
            ];
            text.push_str(ends[(next() % ends.len() as u64) as usize]);
            text.push_str(["", "v 1 2 3\n", "\n"][(next() % 3) as usize]);
            let bytes = text.as_bytes();
            let mut fast = Scan::new(bytes.len());
            let Some(got) = fast.fast_vertex(bytes, 2) else {
                assert!(fast.positions.is_empty(), "{text:?}");
                continue;
            };
            fast_lines += 1;
            let mut general = Scan::new(bytes.len());
            let want = general.general_line(bytes, 0, 1, &mut Joined::default());
            assert_eq!(Ok(got), want, "{text:?}");
            let bits = |p: &Vec<[f64; 3]>| -> Vec<u64> {
                p.iter().flatten().map(|x| x.to_bits()).collect()
            };
            assert_eq!(bits(&fast.positions), bits(&general.positions), "{text:?}");
            assert_eq!(general.bad_position, None, "{text:?}");
        }
        assert!(fast_lines > 5_000, "{fast_lines}");
    }

    /// `plain_face` reads a line as the general reader does, or leaves it
    /// to the others having recorded nothing: on generated `f` lines with
    /// every blank, index and line end spelling around the fast path's
    /// limits (eight-byte windows at the text's end, eight digits, zero,
    /// forward, relative and signed indices, repeated corners).
    #[test]
    fn plain_faces_are_read_as_the_general_reader_reads_them() {
        let count = 40;
        let mut next = crate::testing::xorshift(0x5eed_f00d);
        let mut fast_lines = 0;
        for _ in 0..100_000 {
            let mut text = String::from("f");
            text.push(if next() % 8 == 0 { '\t' } else { ' ' });
            let corners = 1 + next() % 6;
            // Half the lines plain (indices in range, maybe zero-padded).
            let clean = next() % 2 == 0;
            for k in 0..corners {
                if k > 0 {
                    for _ in 0..1 + (next() % 8 == 0) as u64 {
                        text.push(if next() % 8 == 0 { '\t' } else { ' ' });
                    }
                }
                let r = next();
                let index = match if clean { 10 + r % 8 } else { r % 24 } {
                    0 => "0".to_string(),
                    1 => format!("-{}", 1 + r / 32 % 50),
                    2 => format!("+{}", 1 + r / 32 % 40),
                    3 => format!("{:08}", 1 + r / 32 % 40),
                    4 => format!("{:07}", 1 + r / 32 % 40),
                    5 => format!("{}", 12_345_678 + r / 32 % 10),
                    6 => format!("{}", count + 1 + (r / 32 % 3) as usize),
                    7 => format!("{}/1", 1 + r / 32 % 40),
                    8 => "x".to_string(),
                    9 => "1.5".to_string(),
                    10 => "1".to_string(),
                    11 => format!("{:04}", 1 + r / 32 % 40),
                    _ => format!("{}", 1 + r / 32 % 40),
                };
                text.push_str(&index);
            }
            if next() % 6 == 0 {
                text.push(' ');
            }
            text.push_str(["\n", "\r\n", "", "\r", " #c\n", "\n", "\n"][(next() % 7) as usize]);
            text.push_str(["", "f 1 2 3\n", "v 0 0 0", "\n"][(next() % 4) as usize]);
            let bytes = text.as_bytes();
            let fresh = || {
                let mut scan = Scan::new(bytes.len());
                scan.positions = vec![[0.0; 3]; count];
                scan
            };
            let mut fast = fresh();
            let got = fast.plain_face(bytes, 2, 1);
            if got == 0 {
                assert!(
                    fast.corners.is_empty() && fast.arities.is_empty(),
                    "{text:?}"
                );
                continue;
            }
            fast_lines += 1;
            let mut general = fresh();
            let want = general.general_line(bytes, 0, 1, &mut Joined::default());
            assert_eq!(Ok(got), want, "{text:?}");
            assert_eq!(fast.corners, general.corners, "{text:?}");
            assert_eq!(fast.arities, general.arities, "{text:?}");
            assert_eq!(
                (fast.refs, fast.tags.clone(), fast.forward.len()),
                (general.refs, general.tags.clone(), 0),
                "{text:?}"
            );
        }
        assert!(fast_lines > 5_000, "{fast_lines}");
    }

    #[test]
    fn quads_negative_indices_and_normals() {
        let m = parse(format!("{SQUARE}vn 0 0 2\nf -4//1 -3//1 -2//1 -1//1\n").as_bytes()).unwrap();
        assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2));
        assert_eq!(m.normals.as_ref().map(|n| n[0]), Some([0.0, 0.0, 1.0]));
        // v/vt/vn with out-of-range texcoords and normals: positions still load.
        let m = parse(format!("{SQUARE}vt 0 0\nf 1/5/3 2/1/3 3/1/3\n").as_bytes()).unwrap();
        assert_eq!((m.triangle_count(), m.normals), (1, None));
    }

    #[test]
    fn concave_polygon_is_ear_clipped() {
        let arrow = "v 0 0 0\nv 2 1 0\nv 4 0 0\nv 2 4 0\nf 1 2 3 4\n";
        let m = parse(arrow.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(!m.indices.contains(&[0, 1, 2]), "{:?}", m.indices);
    }

    #[test]
    fn groups_and_materials_keep_their_names() {
        let text = format!("{SQUARE}o first\nusemtl red\nf 1 2 3\ng An f Three\nusemtl blue\nf 1 3 4\nusemtl red\nf 2 3 4\n");
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.group_names, vec!["first", "An f Three"]);
        assert_eq!(m.face_groups, Some(vec![0, 1, 1]));
        assert_eq!(m.material_names, vec!["red", "blue"]);
        assert_eq!(m.face_materials, Some(vec![0, 1, 0]));
        // Without g/o/usemtl there are none.
        let m = parse(format!("{SQUARE}f 1 2 3\n").as_bytes()).unwrap();
        assert_eq!((m.face_groups, m.face_materials), (None, None));
    }

    #[test]
    fn vertex_colours_comments_continuations_and_w() {
        let text = "v 0 0 0 1 0 0 # red\nv 1 0 0 0 1 0\nv 0 1 0 1.5\nf 1 2 \\\n 3\n";
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 1);
        // w is a curve weight, not a divisor: the third vertex stays at y = 1.
        assert!((m.world_position(2)[1] - 1.0).abs() < 1e-6);
        assert_eq!(
            m.vertex_colors,
            Some(vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]])
        );
    }

    #[test]
    fn utf16_with_bom() {
        let text = format!("{SQUARE}f 1 2 3 4\n");
        let mut be = vec![0xFE, 0xFF];
        be.extend(text.encode_utf16().flat_map(|u| u.to_be_bytes()));
        assert_eq!(parse(&be).unwrap().triangle_count(), 2);
        let mut le = vec![0xFF, 0xFE];
        le.extend(text.encode_utf16().flat_map(|u| u.to_le_bytes()));
        assert_eq!(parse(&le).unwrap().triangle_count(), 2);
        assert!(parse(&be[..be.len() - 1])
            .unwrap_err()
            .0
            .starts_with("OBJ: byte "));
    }

    #[test]
    fn non_finite_vertices_are_skipped() {
        let text = format!("v nan 0 0\nv 1.#IND 0 0\n{SQUARE}f 1 2 3\nf 3 4 5\nf 3 4 5 6\n");
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 3);
        assert_eq!((m.invalid_vertices, m.skipped_faces), (2, 1));
    }

    #[test]
    fn errors_name_the_line() {
        let e = |s: &str| parse(s.as_bytes()).unwrap_err().0;
        assert_eq!(
            e(&format!("{SQUARE}f 1 2 9\n")),
            "OBJ: line 5: vertex index 9 is out of range: the file has 4 vertices"
        );
        assert_eq!(
            e(&format!("{SQUARE}f 0 1 2\n")),
            "OBJ: line 5: vertex index `0`: 0 is not an OBJ index (they start at 1)"
        );
        assert_eq!(
            e("f -4 -3 -2"),
            "OBJ: line 1: vertex index `-4`: the relative index reaches before the first element"
        );
        assert_eq!(
            e(&format!("{SQUARE}v 1 2 3.1+e2\nf 1 2 3\n")),
            "OBJ: line 5: `3.1+e2` is not a number"
        );
        assert_eq!(e("v 0.5a 0 0\n"), "OBJ: line 1: `0.5a` is not a number");
        assert_eq!(
            e("v 1 2\n"),
            "OBJ: line 1: `v` takes x y z, with w or r g b, not 2 values"
        );
        assert_eq!(
            e(&format!("{SQUARE}f 1 2 x\n")),
            "OBJ: line 5: `x` is not a vertex reference"
        );
        assert_eq!(e(""), "OBJ: byte 0: the file is empty");
        // Only ASCII whitespace separates words; a control character is
        // shown escaped.
        assert_eq!(
            e("v 0.5\x0b 0 0\n"),
            "OBJ: line 1: `0.5\\u{b}` is not a number"
        );
    }

    #[test]
    fn first_bad_line_is_reported_and_continuations_end() {
        let e = parse(format!("{SQUARE}f 1 9 2\nf 0 1 2\n").as_bytes())
            .unwrap_err()
            .0;
        assert_eq!(
            e,
            "OBJ: line 5: vertex index 9 is out of range: the file has 4 vertices"
        );
        // Forward references are fine when the vertex comes later.
        assert_eq!(
            parse(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")
                .unwrap()
                .triangle_count(),
            1
        );
        let m = parse(format!("{SQUARE}f 1 \\\n 1\nf 1 2 3\n").as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 1);
    }

    #[test]
    fn points_lines_and_degenerate_faces() {
        let m =
            parse(format!("{SQUARE}p 1\nl 1 2\nf 1 2\nf 3 3 3\nf 1 2 2 3 1\n").as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 1);
        let m = parse(SQUARE.as_bytes()).unwrap();
        assert!(m.is_point_set());
        let m = parse(b"# nothing\n").unwrap();
        assert_eq!(m.vertex_count(), 0);
    }

    #[test]
    fn garbage_never_panics() {
        let text = format!("{SQUARE}vn 0 0 1\no a\nusemtl m\nf 1//1 2//1 3//1 4//1\nf -1 -2 -3\n");
        for cut in 0..text.len() {
            if let Err(e) = parse(&text.as_bytes()[..cut]) {
                assert!(
                    e.0.starts_with("OBJ: line ") || e.0.starts_with("OBJ: byte "),
                    "{e}"
                );
            }
        }
        let mut seed = 7u64;
        for _ in 0..300 {
            let mut v = text.clone().into_bytes();
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let k = (seed >> 33) as usize % v.len();
            v[k] = b"/-#\\ 0f\n\r9"[(seed >> 20) as usize % 10];
            if let Err(e) = parse(&v) {
                assert!(
                    e.0.starts_with("OBJ: line ") || e.0.starts_with("OBJ: byte "),
                    "{e}"
                );
            }
        }
    }
}
