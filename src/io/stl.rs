//! STL parsing: ASCII and binary, told apart by the binary size rule, with
//! RGB565 face colours (VisCAM/SolidView and Materialise conventions).
//!
//! Decision order: a file of exactly 84 + 50·n bytes (n = the u32 at byte 80)
//! is binary, whatever its header says. Otherwise a file starting with
//! `solid` is read as ASCII; if that fails and the file is plainly text, the
//! ASCII error stands. Otherwise the binary readings are tried: several binary
//! STLs concatenated, a big-endian count, a count with trailing bytes after
//! the triangles (ignored) — and a count that claims more than the file holds
//! is an error at the byte where the file ends.

use crate::geometry::{Mesh, MeshBuilder};
use crate::io::{line_at, Welder};
use crate::{bail, Result};

pub fn parse(bytes: &[u8]) -> Result<Mesh> {
    if bytes.is_empty() {
        bail!("STL: byte 0: the file is empty");
    }
    let len = bytes.len();
    if len >= 84 && 84 + 50 * count_le(bytes, 80) as u64 == len as u64 {
        return Ok(binary(
            &[Part {
                start: 0,
                count: count_le(bytes, 80),
                big_endian: false,
            }],
            bytes,
        ));
    }
    let mut ascii_error = None;
    if starts_with_solid(bytes) {
        match ascii(bytes) {
            Ok(mesh) => return Ok(mesh),
            Err(e) if is_text(bytes) || len < 84 => return Err(e),
            Err(e) => ascii_error = Some(e),
        }
    }
    if ascii_error.is_none() && is_text(bytes) {
        let head = String::from_utf8_lossy(&bytes[..bytes.len().min(20)]);
        let first = head.lines().next().unwrap_or("").trim().to_string();
        bail!("STL: line 1: expected `solid` (ASCII STL), found `{first}`, and the file is not binary STL either");
    }
    if len < 84 {
        bail!("STL: byte {len}: the file ends inside the 84-byte binary STL header");
    }
    if let Some(parts) = concatenated(bytes) {
        return Ok(binary(&parts, bytes));
    }
    let be = u32::from_be_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
    if 84 + 50 * be as u64 == len as u64 {
        return Ok(binary(
            &[Part {
                start: 0,
                count: be,
                big_endian: true,
            }],
            bytes,
        ));
    }
    let n = count_le(bytes, 80) as u64;
    let held = (len as u64 - 84) / 50;
    if n > held {
        if let Some(e) = ascii_error {
            return Err(e);
        }
        bail!(
            "STL: byte {len}: the file ends inside triangle {} of {n} (binary STL: the count at byte 80 \
             claims {n} triangles, {len} bytes hold {held})",
            held + 1
        );
    }
    // More bytes than the count needs: read the counted triangles.
    Ok(binary(
        &[Part {
            start: 0,
            count: n as u32,
            big_endian: false,
        }],
        bytes,
    ))
}

fn count_le(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn starts_with_solid(b: &[u8]) -> bool {
    let b = b.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(b);
    let start = b
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(b.len());
    b[start..].len() >= 5 && b[start..start + 5].eq_ignore_ascii_case(b"solid")
}

/// No control bytes other than tab, CR and LF in the first KiB.
fn is_text(b: &[u8]) -> bool {
    b.iter()
        .take(1024)
        .all(|&c| (c >= 0x20 && c != 0x7F) || matches!(c, b'\t' | b'\n' | b'\r'))
}

/// One binary STL inside the file: header at `start`, `count` triangles.
struct Part {
    start: usize,
    count: u32,
    big_endian: bool,
}

/// Several binary STLs back to back, each exactly as long as its count says.
fn concatenated(b: &[u8]) -> Option<Vec<Part>> {
    let mut parts = Vec::new();
    let mut at = 0usize;
    while at + 84 <= b.len() {
        let count = count_le(b, at + 80);
        parts.push(Part {
            start: at,
            count,
            big_endian: false,
        });
        at = at.checked_add(84 + 50 * count as usize)?;
    }
    (at == b.len() && parts.len() > 1).then_some(parts)
}

/// The colour convention of a binary STL's attribute words.
enum Colors {
    None,
    /// Materialise Magics: `COLOR=` in the header gives the default; bit 15
    /// clear means the face has its own colour, red in bits 0-4.
    Materialise([f32; 3]),
    /// VisCAM/SolidView: bit 15 set means valid, red in bits 10-14.
    VisCam,
}

fn five(v: u16, shift: u16) -> f32 {
    ((v >> shift) & 31) as f32 / 31.0
}

/// Read already size-checked binary parts; the caller guarantees that
/// `start + 84 + 50 * count <= bytes.len()` for every part.
/// The facet wound so its vertices turn counter-clockwise around the
/// facet's stored normal. The format asks for both; many writers get the
/// order wrong and the normal right (the reference's own `cube.stl`), or mix
/// the two, so where they disagree the stored normal wins. A zero or
/// non-finite normal leaves the order as written.
fn wind_along(tri: [u32; 3], positions: &[[f64; 3]], normal: [f64; 3]) -> [u32; 3] {
    let p = |i: u32| positions[i as usize];
    let (a, b, c) = (p(tri[0]), p(tri[1]), p(tri[2]));
    let (u, v) = (
        [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
        [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
    );
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let d = n[0] * normal[0] + n[1] * normal[1] + n[2] * normal[2];
    if d < 0.0 {
        [tri[0], tri[2], tri[1]]
    } else {
        tri
    }
}

fn binary(parts: &[Part], bytes: &[u8]) -> Mesh {
    let total: usize = parts.iter().map(|p| p.count as usize).sum();
    let mut b = MeshBuilder::default();
    b.indices.reserve(total);
    let mut welder = Welder::with_capacity(total / 2 + 3);
    let mut attrs = Vec::with_capacity(total);
    for (k, part) in parts.iter().enumerate() {
        let group = (parts.len() > 1).then_some(k as u16);
        if part.big_endian {
            records::<true>(part, bytes, group, &mut b, &mut welder, &mut attrs);
        } else {
            records::<false>(part, bytes, group, &mut b, &mut welder, &mut attrs);
        }
    }
    if parts.len() > 1 {
        b.group_names = parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                header_name(&bytes[p.start..p.start + 80])
                    .unwrap_or_else(|| format!("solid {}", k + 1))
            })
            .collect();
    }
    let header = &bytes[..80];
    let colors = match materialise_default(header) {
        Some(default) if attrs.iter().any(|a| a & 0x8000 == 0 && *a != 0) => {
            Colors::Materialise(default)
        }
        _ if attrs.iter().any(|a| a & 0x8000 != 0) => Colors::VisCam,
        _ => Colors::None,
    };
    match colors {
        Colors::None => {}
        Colors::Materialise(default) => {
            b.face_colors = attrs
                .iter()
                .map(|&a| {
                    if a & 0x8000 == 0 {
                        [five(a, 0), five(a, 5), five(a, 10)]
                    } else {
                        default
                    }
                })
                .collect()
        }
        Colors::VisCam => {
            b.face_colors = attrs
                .iter()
                .map(|&a| {
                    if a & 0x8000 != 0 {
                        [five(a, 10), five(a, 5), five(a, 0)]
                    } else {
                        [1.0; 3]
                    }
                })
                .collect()
        }
    }
    b.finish()
}

/// The triangle records of one binary part, in its byte order (`BE`):
/// welded corners, wound along the stored normal, and the attribute words;
/// `group` for each face when the file has several parts. Each 50-byte
/// record is taken whole, so its twelve floats are read at fixed offsets
/// without a bounds check each (byte by byte, with the byte order tested
/// per float: 495 wasm fuel a triangle, a 100k-triangle file's first call
/// 196.3 M; now 159.0 M, 12.2 M of it these records).
fn records<const BE: bool>(
    part: &Part,
    bytes: &[u8],
    group: Option<u16>,
    b: &mut MeshBuilder,
    welder: &mut Welder,
    attrs: &mut Vec<u16>,
) {
    let first = part.start + 84;
    let end = first + 50 * part.count as usize;
    // `concatenated` and the size rule checked that the part's records are there.
    let Some(records) = bytes.get(first..end) else {
        return;
    };
    for rec in records.chunks_exact(50) {
        let Ok(rec) = <&[u8; 50]>::try_from(rec) else {
            continue;
        };
        let f = |o: usize| {
            let w = [rec[o], rec[o + 1], rec[o + 2], rec[o + 3]];
            f64::from(if BE {
                f32::from_be_bytes(w)
            } else {
                f32::from_le_bytes(w)
            })
        };
        let mut tri = [0u32; 3];
        for (c, corner) in tri.iter_mut().enumerate() {
            let v = 12 + 12 * c;
            *corner = welder.index(b, [f(v), f(v + 4), f(v + 8)]);
        }
        let normal = [f(0), f(4), f(8)];
        b.indices.push(wind_along(tri, &b.positions, normal));
        let a = [rec[48], rec[49]];
        attrs.push(if BE {
            u16::from_be_bytes(a)
        } else {
            u16::from_le_bytes(a)
        });
        if let Some(g) = group {
            b.face_groups.push(g);
        }
    }
}

/// The RGB after `COLOR=` in a Materialise header.
fn materialise_default(header: &[u8]) -> Option<[f32; 3]> {
    let at = header.windows(6).position(|w| w == b"COLOR=")? + 6;
    let c = header.get(at..at + 3)?;
    Some([
        c[0] as f32 / 255.0,
        c[1] as f32 / 255.0,
        c[2] as f32 / 255.0,
    ])
}

/// A readable name in a binary header (`solid NAME`, or the text before NULs).
fn header_name(header: &[u8]) -> Option<String> {
    let end = header.iter().position(|&c| c == 0).unwrap_or(header.len());
    let text = String::from_utf8_lossy(&header[..end]);
    let text = text.trim();
    let text = text.strip_prefix("solid").map(str::trim).unwrap_or(text);
    (!text.is_empty()).then(|| text.to_string())
}

/// Whitespace-separated tokens with their line numbers.
struct Tokens<'a> {
    b: &'a [u8],
    at: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn skip_space(&mut self) {
        while let Some(&c) = self.b.get(self.at) {
            if c == b'\n' {
                self.line += 1;
            } else if !c.is_ascii_whitespace() {
                break;
            }
            self.at += 1;
        }
    }

    fn next(&mut self) -> Option<&'a [u8]> {
        self.skip_space();
        let start = self.at;
        while self.at < self.b.len() && !self.b[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        (self.at > start).then(|| &self.b[start..self.at])
    }

    /// The rest of the current line, trimmed (a solid's name). Binary bytes
    /// there mean this is no ASCII STL (a binary header starting `solid`).
    fn rest_of_line(&mut self) -> Result<String> {
        let start = self.at;
        while self.at < self.b.len() && self.b[self.at] != b'\n' {
            self.at += 1;
        }
        let rest = &self.b[start..self.at];
        if rest.iter().any(|&c| c < 0x09) {
            bail!("STL: line {}: binary bytes after `solid`", self.line);
        }
        Ok(String::from_utf8_lossy(rest).trim().to_string())
    }

    fn show(tok: Option<&[u8]>) -> String {
        match tok {
            Some(t) => format!("`{}`", String::from_utf8_lossy(&t[..t.len().min(40)])),
            None => "the end of the file".to_string(),
        }
    }

    fn expect(&mut self, word: &str) -> Result<()> {
        let tok = self.next();
        match tok {
            Some(t) if t.eq_ignore_ascii_case(word.as_bytes()) => Ok(()),
            _ => bail!(
                "STL: line {}: expected `{word}`, found {}",
                self.line,
                Self::show(tok)
            ),
        }
    }

    fn number(&mut self) -> Result<f64> {
        let tok = self.next();
        match tok
            .and_then(|t| std::str::from_utf8(t).ok())
            .and_then(|s| s.parse::<f64>().ok())
        {
            Some(x) => Ok(x),
            None => bail!(
                "STL: line {}: expected a number, found {}",
                self.line,
                Self::show(tok)
            ),
        }
    }

    fn point(&mut self) -> Result<[f64; 3]> {
        Ok([self.number()?, self.number()?, self.number()?])
    }
}

/// ASCII STL: one or more `solid … endsolid` blocks. A file may end after
/// any complete facet (a missing `endsolid` is forgiven).
fn ascii(bytes: &[u8]) -> Result<Mesh> {
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut t = Tokens {
        b: text,
        at: 0,
        line: 1,
    };
    let mut b = MeshBuilder::default();
    let mut welder = Welder::default();
    // (name, faces) per solid, in file order.
    let mut solids: Vec<(String, usize)> = Vec::new();
    'file: loop {
        let tok = t.next();
        match tok {
            None => break,
            Some(w) if w.eq_ignore_ascii_case(b"solid") => {}
            _ => bail!(
                "STL: line {}: expected `solid`, found {}",
                t.line,
                Tokens::show(tok)
            ),
        }
        solids.push((t.rest_of_line()?, 0));
        loop {
            let tok = t.next();
            match tok {
                None => break 'file,
                Some(w) if w.eq_ignore_ascii_case(b"endsolid") => {
                    t.rest_of_line()?;
                    break;
                }
                // A new `solid` ends one that lacks its `endsolid`.
                Some(w) if w.eq_ignore_ascii_case(b"solid") => {
                    solids.push((t.rest_of_line()?, 0));
                    continue;
                }
                Some(w) if w.eq_ignore_ascii_case(b"facet") => {}
                _ => bail!(
                    "STL: line {}: expected `facet` or `endsolid`, found {}",
                    t.line,
                    Tokens::show(tok)
                ),
            }
            t.expect("normal")?;
            let normal = t.point()?;
            t.expect("outer")?;
            t.expect("loop")?;
            let mut tri = [0u32; 3];
            for corner in &mut tri {
                t.expect("vertex")?;
                let p = t.point()?;
                *corner = welder.index(&mut b, p);
            }
            t.expect("endloop")?;
            t.expect("endfacet")?;
            b.indices.push(wind_along(tri, &b.positions, normal));
            if let Some(s) = solids.last_mut() {
                s.1 += 1;
            }
        }
    }
    // Solids with facets become groups when there is more than one; solids of
    // the same name share a group.
    let used: Vec<&(String, usize)> = solids.iter().filter(|s| s.1 > 0).collect();
    if used.len() > 1 {
        for (k, (name, faces)) in used.iter().enumerate() {
            let name = if name.is_empty() {
                format!("solid {}", k + 1)
            } else {
                name.clone()
            };
            let id = match b.group_names.iter().position(|n| *n == name) {
                Some(id) => id,
                None => {
                    b.group_names.push(name);
                    b.group_names.len() - 1
                }
            };
            if id > u16::MAX as usize {
                bail!(
                    "STL: line {}: more than 65536 solids",
                    line_at(text, text.len())
                );
            }
            b.face_groups.extend(std::iter::repeat_n(id as u16, *faces));
        }
    }
    Ok(b.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: &str = "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";

    fn binary_stl(header: &[u8], tris: &[([[f32; 3]; 3], u16)]) -> Vec<u8> {
        let mut v = vec![0u8; 80];
        v[..header.len()].copy_from_slice(header);
        v.extend((tris.len() as u32).to_le_bytes());
        for (corners, attr) in tris {
            v.extend([0u8; 12]);
            for c in corners {
                for x in c {
                    v.extend(x.to_le_bytes());
                }
            }
            v.extend(attr.to_le_bytes());
        }
        v
    }

    const A: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    const B: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn facets_are_wound_along_their_stored_normals() {
        // Counter-clockwise about +z as written; the normal says -z.
        let text = "solid t\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.indices, vec![[0, 2, 1]]);
        // A zero normal keeps the written order.
        let m = parse(text.replace("0 0 -1", "0 0 0").as_bytes()).unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2]]);
    }

    #[test]
    fn ascii_triangle_and_uppercase() {
        let m = parse(TRI.as_bytes()).unwrap();
        assert_eq!((m.triangle_count(), m.vertex_count()), (1, 3));
        let m = parse(TRI.to_uppercase().as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 1);
    }

    #[test]
    fn ascii_solids_become_groups_and_vertices_merge() {
        let two = format!(
            "{TRI}{}",
            TRI.replace("solid t", "solid u")
                .replace("vertex 0 0 0", "vertex 1 1 0")
        );
        let m = parse(two.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.vertex_count(), 4);
        assert_eq!(m.group_names, vec!["t", "u"]);
        assert_eq!(m.face_groups, Some(vec![0, 1]));
        // Without `endsolid` the file still loads; an empty solid is no group.
        let m =
            parse(format!("{}solid empty\nendsolid", &TRI[..TRI.len() - 11]).as_bytes()).unwrap();
        assert_eq!((m.triangle_count(), m.face_groups), (1, None));
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let four = TRI.replace("  endloop", "   vertex 1 1 1\n  endloop");
        assert_eq!(
            parse(four.as_bytes()).unwrap_err().0,
            "STL: line 7: expected `endloop`, found `vertex`"
        );
        let lack = TRI.replace("vertex 1 0 0", "vertex 1 0");
        assert_eq!(
            parse(lack.as_bytes()).unwrap_err().0,
            "STL: line 6: expected a number, found `vertex`"
        );
        let cut = &TRI[..60];
        assert!(
            parse(cut.as_bytes())
                .unwrap_err()
                .0
                .starts_with("STL: line 5: "),
            "{}",
            parse(cut.as_bytes()).unwrap_err()
        );
        assert!(parse(b"hello")
            .unwrap_err()
            .0
            .starts_with("STL: line 1: expected `solid`"));
        assert_eq!(parse(b"").unwrap_err().0, "STL: byte 0: the file is empty");
    }

    #[test]
    fn binary_starting_with_solid_is_binary() {
        let v = binary_stl(b"solid looks like text\nendsolid", &[(A, 0), (B, 0)]);
        let m = parse(&v).unwrap();
        assert_eq!((m.triangle_count(), m.vertex_count()), (2, 4));
        assert_eq!(m.face_colors, None);
    }

    #[test]
    fn binary_truncated_and_trailing() {
        let mut v = binary_stl(b"", &[(A, 0), (B, 0)]);
        v[80] = 3;
        assert_eq!(
            parse(&v).unwrap_err().0,
            "STL: byte 184: the file ends inside triangle 3 of 3 (binary STL: the count at byte 80 claims 3 \
             triangles, 184 bytes hold 2)"
        );
        let mut v = binary_stl(b"solid x", &[(A, 0), (B, 0)]);
        v.push(0);
        assert_eq!(parse(&v).unwrap().triangle_count(), 2);
        assert!(parse(&[0u8; 50])
            .unwrap_err()
            .0
            .starts_with("STL: byte 50: "));
    }

    #[test]
    fn binary_concatenated_and_big_endian() {
        let mut v = binary_stl(b"one", &[(A, 0)]);
        v.extend(binary_stl(b"two", &[(B, 0), (A, 0)]));
        let m = parse(&v).unwrap();
        assert_eq!(m.triangle_count(), 3);
        assert_eq!(m.group_names, vec!["one", "two"]);
        let mut be = vec![0u8; 80];
        be.extend(1u32.to_be_bytes());
        be.extend([0u8; 12]);
        for c in A {
            for x in c {
                be.extend(x.to_be_bytes());
            }
        }
        be.extend([0, 0]);
        let m = parse(&be).unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.positions.len(), 3);
    }

    #[test]
    fn face_colours_both_conventions_and_garbage() {
        // VisCAM: bit 15 set, red in bits 10-14.
        let m = parse(&binary_stl(b"", &[(A, 0xFC00), (B, 0x801F)])).unwrap();
        assert_eq!(m.face_colors, Some(vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]));
        // Materialise: COLOR= default, bit 15 clear = own colour, red in bits 0-4.
        let m = parse(&binary_stl(
            b"COLOR=\xFF\x00\x00\xFF",
            &[(A, 0x001F), (B, 0x8000)],
        ))
        .unwrap();
        assert_eq!(m.face_colors, Some(vec![[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]));
        let m = parse(&binary_stl(
            b"COLOR=\x00\x00\x00\xFF",
            &[(A, 0x7C00), (B, 0x8000)],
        ))
        .unwrap();
        assert_eq!(m.face_colors, Some(vec![[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]));
        // Spaces in the attribute bytes are not colours.
        let m = parse(&binary_stl(b"", &[(A, 0x2020), (B, 0x2020)])).unwrap();
        assert_eq!(m.face_colors, None);
    }

    #[test]
    fn garbage_never_panics() {
        let mut seed = 12345u64;
        for len in 0..400 {
            let v: Vec<u8> = (0..len)
                .map(|_| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (seed >> 56) as u8
                })
                .collect();
            if let Err(e) = parse(&v) {
                assert!(
                    e.0.starts_with("STL: byte ") || e.0.starts_with("STL: line "),
                    "{e}"
                );
            }
            let mut text = TRI.as_bytes()[..len.min(TRI.len())].to_vec();
            text.extend(&v[..len.min(8)]);
            let _ = parse(&text);
        }
    }
}
