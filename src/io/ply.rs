//! PLY parsing: ASCII, binary little- and big-endian; any scalar and list
//! types; vertex positions, normals and colours, faces of any size (ear
//! clipped), triangle strips, per-face colours; other elements and
//! properties are read past. A file with vertices and no faces is a point set.

use crate::geometry::{Mesh, MeshBuilder};
use crate::io::{channel, push_polygon, unit_normals};
use crate::{bail, Result};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value that means "full intensity" for a colour of this type.
    fn full(self) -> f64 {
        match self {
            Scalar::I8 => 127.0,
            Scalar::U8 => 255.0,
            Scalar::I16 => 32767.0,
            Scalar::U16 => 65535.0,
            Scalar::I32 => 2147483647.0,
            Scalar::U32 => 4294967295.0,
            Scalar::F32 | Scalar::F64 => 1.0,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

struct Property {
    name: String,
    kind: Kind,
}

struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
    line: usize,
}

impl Element {
    /// The fewest bytes (binary) or characters (ASCII) one instance can take.
    fn min_size(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum::<usize>()
            .max(1)
    }

    fn find(&self, names: &[&str]) -> Option<usize> {
        names
            .iter()
            .find_map(|n| self.props.iter().position(|p| p.name == *n))
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Where the body starts, and its first line number (for ASCII).
    body: usize,
    body_line: usize,
}

/// The next header line: its text and where the line after it starts. Lines
/// end at `\n`, `\r\n` or a lone `\r` (classic Mac).
fn header_line(b: &[u8], at: usize) -> (&[u8], usize) {
    let end = b[at..]
        .iter()
        .position(|&c| c == b'\n' || c == b'\r')
        .map_or(b.len(), |k| at + k);
    let next = match b.get(end) {
        Some(b'\r') if b.get(end + 1) == Some(&b'\n') => end + 2,
        Some(_) => end + 1,
        None => end,
    };
    (&b[end.min(at)..end], next)
}

fn parse_header(b: &[u8]) -> Result<Header> {
    if b.is_empty() {
        bail!("PLY: byte 0: the file is empty");
    }
    let (first, mut at) = header_line(b, 0);
    if first.trim_ascii() != b"ply" {
        bail!(
            "PLY: line 1: expected `ply`, found `{}`",
            String::from_utf8_lossy(&first[..first.len().min(20)])
        );
    }
    // A header whose first line ends in a lone CR ends `end_header` the same
    // way, even if the first body byte happens to be a LF.
    let cr_only = b.get(first.len()) == Some(&b'\r') && b.get(first.len() + 1) != Some(&b'\n');
    let mut line = 1;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if at >= b.len() {
            bail!("PLY: line {line}: the header ends without `end_header`");
        }
        line += 1;
        let (text, next) = header_line(b, at);
        let text = String::from_utf8_lossy(text);
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        match words.first().copied() {
            Some("end_header") => {
                let mut body = next;
                if cr_only
                    && b.get(next.wrapping_sub(1)) == Some(&b'\n')
                    && b.get(next.wrapping_sub(2)) == Some(&b'\r')
                {
                    body = next - 1;
                }
                let Some(encoding) = encoding else {
                    bail!("PLY: line {line}: the header has no `format` line");
                };
                return Ok(Header {
                    encoding,
                    elements,
                    body,
                    body_line: line + 1,
                });
            }
            Some("format") => {
                encoding = Some(match words.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => bail!(
                        "PLY: line {line}: unknown format {:?} (expected ascii, binary_little_endian or binary_big_endian)",
                        other.unwrap_or("")
                    ),
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (words.get(1), words.get(2)) else {
                    bail!("PLY: line {line}: expected `element NAME COUNT`");
                };
                let Ok(count) = count.parse::<u64>() else {
                    bail!("PLY: line {line}: element `{name}` has an invalid count {count:?}");
                };
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                    line,
                });
            }
            Some("property") => {
                let Some(element) = elements.last_mut() else {
                    bail!("PLY: line {line}: `property` before any `element`");
                };
                let scalar = |w: Option<&&str>| -> Result<Scalar> {
                    let w = w.copied().unwrap_or("");
                    match Scalar::from_name(w) {
                        Some(s) => Ok(s),
                        None => bail!("PLY: line {line}: unknown property type {w:?}"),
                    }
                };
                let (kind, name) = if words.get(1) == Some(&"list") {
                    let count = scalar(words.get(2))?;
                    let item = scalar(words.get(3))?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        bail!("PLY: line {line}: a list count must have an integer type");
                    }
                    (Kind::List { count, item }, words.get(4))
                } else {
                    (Kind::Scalar(scalar(words.get(1))?), words.get(2))
                };
                let Some(name) = name else {
                    bail!("PLY: line {line}: the property has no name");
                };
                element.props.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            // `comment`, `obj_info`, blank lines, and the bare text lines some
            // old exporters (Blender 2.4) wrote: not data, skipped.
            _ => {}
        }
        at = next;
    }
}

/// Why a value could not be read.
enum Miss {
    End,
    /// ASCII: the line has no more values.
    LineEnds,
    /// ASCII: not a number.
    Bad(String),
}

/// A body being read: binary bytes or ASCII lines, with its position.
enum Body<'a> {
    Binary {
        b: &'a [u8],
        at: usize,
        big: bool,
    },
    Ascii {
        b: &'a [u8],
        at: usize,
        line: usize,
        words: std::str::SplitAsciiWhitespace<'a>,
    },
}

impl<'a> Body<'a> {
    fn location(&self) -> String {
        match self {
            Body::Binary { at, .. } => format!("byte {at}"),
            Body::Ascii { line, .. } => format!("line {line}"),
        }
    }

    fn remaining(&self) -> usize {
        match self {
            Body::Binary { b, at, .. } | Body::Ascii { b, at, .. } => b.len() - *at,
        }
    }

    /// Start an element instance (ASCII: the next non-blank line).
    fn begin(&mut self) -> Result<(), Miss> {
        if let Body::Ascii { b, at, line, words } = self {
            loop {
                if *at >= b.len() {
                    return Err(Miss::End);
                }
                let (text, next) = header_line(b, *at);
                if *at > 0 {
                    *line += 1;
                }
                *at = next;
                if !text.trim_ascii().is_empty() {
                    let text: &'a [u8] = text;
                    let Ok(s) = std::str::from_utf8(text) else {
                        return Err(Miss::Bad("non-UTF-8 bytes".into()));
                    };
                    *words = s.split_ascii_whitespace();
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// ASCII: the line must hold nothing more.
    fn end(&mut self) -> Option<String> {
        if let Body::Ascii { words, .. } = self {
            return words.next().map(str::to_string);
        }
        None
    }

    fn scalar(&mut self, s: Scalar) -> Result<f64, Miss> {
        match self {
            Body::Binary { b, at, big } => {
                let n = s.size();
                let Some(w) = b.get(*at..*at + n) else {
                    *at = b.len();
                    return Err(Miss::End);
                };
                *at += n;
                let mut a = [0u8; 8];
                a[..n].copy_from_slice(w);
                if *big {
                    a[..n].reverse();
                }
                Ok(match s {
                    Scalar::I8 => a[0] as i8 as f64,
                    Scalar::U8 => a[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(a),
                })
            }
            Body::Ascii { words, .. } => {
                let w = words.next().ok_or(Miss::LineEnds)?;
                w.parse::<f64>().map_err(|_| Miss::Bad(w.to_string()))
            }
        }
    }

    /// Skip `n` instances of an all-scalar element of `size` bytes (binary).
    fn skip_binary(&mut self, n: u64, size: usize) -> Result<(), u64> {
        if let Body::Binary { b, at, .. } = self {
            let fits = ((b.len() - *at) / size) as u64;
            if n > fits {
                *at = b.len();
                return Err(fits);
            }
            *at += n as usize * size;
        }
        Ok(())
    }
}

/// What a property of a vertex or face means to us.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Skip,
    Position(usize),
    Normal(usize),
    Color(usize),
    Indices,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Target {
    Vertex,
    Face,
    Strips,
    Other,
}

pub fn parse(bytes: &[u8]) -> Result<Mesh> {
    let header = parse_header(bytes)?;
    let body = &bytes[header.body..];
    let mut src = match header.encoding {
        Encoding::Ascii => Body::Ascii {
            b: body,
            at: 0,
            line: header.body_line,
            words: "".split_ascii_whitespace(),
        },
        Encoding::Little | Encoding::Big => Body::Binary {
            b: body,
            at: 0,
            big: header.encoding == Encoding::Big,
        },
    };
    let binary = header.encoding != Encoding::Ascii;
    let vertex_el = header.elements.iter().position(|e| e.name == "vertex");
    let face_el = header.elements.iter().position(|e| e.name == "face");
    let strips_el = header.elements.iter().position(|e| e.name == "tristrips");
    let nv = vertex_el.map_or(0, |k| header.elements[k].count);

    let mut b = MeshBuilder::default();
    let mut normals: Vec<[f64; 3]> = Vec::new();
    let mut colors: Vec<[f32; 3]> = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    let mut arity: Vec<u32> = Vec::new();
    let mut face_colors: Vec<[f32; 3]> = Vec::new();
    let mut strips: Vec<u32> = Vec::new();
    let (mut has_normals, mut has_colors, mut has_face_colors) = (false, false, false);

    for (k, el) in header.elements.iter().enumerate() {
        let target = match Some(k) {
            t if t == vertex_el => Target::Vertex,
            t if t == face_el => Target::Face,
            t if t == strips_el => Target::Strips,
            _ => Target::Other,
        };
        let mut roles = vec![Role::Skip; el.props.len()];
        let colour_names = [
            ["red", "diffuse_red", "r"],
            ["green", "diffuse_green", "g"],
            ["blue", "diffuse_blue", "b"],
        ];
        let scalar_at = |names: &[&str]| {
            el.find(names)
                .filter(|&i| matches!(el.props[i].kind, Kind::Scalar(_)))
        };
        let triple = |sets: [&[&str]; 3]| -> Option<[usize; 3]> {
            Some([
                scalar_at(sets[0])?,
                scalar_at(sets[1])?,
                scalar_at(sets[2])?,
            ])
        };
        let colour = triple([&colour_names[0], &colour_names[1], &colour_names[2]]);
        match target {
            Target::Vertex => {
                let Some(xyz) = triple([&["x"], &["y"], &["z"]]) else {
                    let names: Vec<&str> = el.props.iter().map(|p| p.name.as_str()).collect();
                    bail!(
                        "PLY: line {}: element `vertex` has no scalar `x`, `y`, `z` properties (it has: {})",
                        el.line,
                        names.join(", ")
                    );
                };
                for (c, &i) in xyz.iter().enumerate() {
                    roles[i] = Role::Position(c);
                }
                if let Some(n) = triple([&["nx"], &["ny"], &["nz"]]) {
                    has_normals = true;
                    for (c, &i) in n.iter().enumerate() {
                        roles[i] = Role::Normal(c);
                    }
                }
                if let Some(rgb) = colour {
                    has_colors = true;
                    for (c, &i) in rgb.iter().enumerate() {
                        roles[i] = Role::Color(c);
                    }
                }
            }
            Target::Face | Target::Strips => {
                let Some(i) = el
                    .find(&["vertex_indices", "vertex_index"])
                    .filter(|&i| matches!(el.props[i].kind, Kind::List { .. }))
                else {
                    bail!(
                        "PLY: line {}: element `{}` has no list property `vertex_indices`",
                        el.line,
                        el.name
                    );
                };
                roles[i] = Role::Indices;
                if let (Some(rgb), Target::Face) = (colour, target) {
                    has_face_colors = true;
                    for (c, &i) in rgb.iter().enumerate() {
                        roles[i] = Role::Color(c);
                    }
                }
            }
            Target::Other => {}
        }
        if el.props.is_empty() {
            continue; // nothing to read, however many there are
        }
        let all_scalar = el.props.iter().all(|p| matches!(p.kind, Kind::Scalar(_)));
        if binary && target == Target::Other && all_scalar {
            if let Err(fits) = src.skip_binary(el.count, el.min_size()) {
                bail!(
                    "PLY: byte {}: the file ends inside {} {} of {}",
                    bytes.len(),
                    el.name,
                    fits + 1,
                    el.count
                );
            }
            continue;
        }
        // Reserve no more than the remaining bytes could hold.
        let cap = (el.count as usize).min(src.remaining() / el.min_size());
        match target {
            Target::Vertex => {
                b.positions.reserve(cap);
                if has_normals {
                    normals.reserve(cap);
                }
                if has_colors {
                    colors.reserve(cap);
                }
            }
            Target::Face => {
                arity.reserve(cap);
                poly.reserve(cap.saturating_mul(3));
            }
            _ => {}
        }
        for n in 0..el.count {
            let what = |src: &Body, miss: Miss, prop: Option<&Property>| -> crate::Error {
                let prop = prop.map_or(String::new(), |p| format!(", property `{}`", p.name));
                let end = if binary {
                    format!("byte {}", bytes.len())
                } else {
                    src.location()
                };
                crate::Error::new(match miss {
                    Miss::End => format!(
                        "PLY: {end}: the file ends inside {} {} of {}",
                        el.name,
                        n + 1,
                        el.count
                    ),
                    Miss::LineEnds => format!(
                        "PLY: {}: {} {} of {} ends early{prop}",
                        src.location(),
                        el.name,
                        n + 1,
                        el.count
                    ),
                    Miss::Bad(w) => format!(
                        "PLY: {}: {} {} of {}{prop}: {w:?} is not a number",
                        src.location(),
                        el.name,
                        n + 1,
                        el.count
                    ),
                })
            };
            src.begin().map_err(|m| what(&src, m, None))?;
            let start = src.location();
            let mut p = [0.0f64; 3];
            let mut nrm = [0.0f64; 3];
            let mut rgb = [0.0f64; 3];
            let first = poly.len();
            for (prop, role) in el.props.iter().zip(&roles) {
                match prop.kind {
                    Kind::Scalar(s) => {
                        let v = src.scalar(s).map_err(|m| what(&src, m, Some(prop)))?;
                        match *role {
                            Role::Position(c) => p[c] = v,
                            Role::Normal(c) => nrm[c] = v,
                            Role::Color(c) => rgb[c] = v / s.full(),
                            _ => {}
                        }
                    }
                    Kind::List { count, item } => {
                        let len = src.scalar(count).map_err(|m| what(&src, m, Some(prop)))?;
                        if !(len >= 0.0 && len.fract() == 0.0) {
                            bail!(
                                "PLY: {start}: {} {} of {}: list `{}` has an invalid length {len}",
                                el.name,
                                n + 1,
                                el.count,
                                prop.name
                            );
                        }
                        for _ in 0..len as u64 {
                            let v = src.scalar(item).map_err(|m| what(&src, m, Some(prop)))?;
                            if *role != Role::Indices {
                                continue;
                            }
                            let restart = target == Target::Strips && v == -1.0;
                            let valid = v >= 0.0 && v < nv as f64 && v.fract() == 0.0;
                            if !restart && !valid {
                                bail!(
                                    "PLY: {start}: {} {} of {} refers to vertex {v}, but the file has {nv} vertices",
                                    el.name,
                                    n + 1,
                                    el.count
                                );
                            }
                            let v = if restart { u32::MAX } else { v as u32 };
                            if target == Target::Face {
                                poly.push(v);
                            } else {
                                strips.push(v);
                            }
                        }
                        if target == Target::Strips {
                            strips.push(u32::MAX);
                        }
                    }
                }
            }
            if let Some(extra) = src.end() {
                bail!(
                    "PLY: {}: {} {} of {} has more values than the header declares (`{extra}`)",
                    src.location(),
                    el.name,
                    n + 1,
                    el.count
                );
            }
            match target {
                Target::Vertex => {
                    b.positions.push(p);
                    if has_normals {
                        normals.push(nrm);
                    }
                    if has_colors {
                        colors.push(rgb.map(channel));
                    }
                }
                Target::Face => {
                    arity.push((poly.len() - first) as u32);
                    if has_face_colors {
                        face_colors.push(rgb.map(channel));
                    }
                }
                _ => {}
            }
        }
    }

    let mut at = 0;
    for (f, &n) in arity.iter().enumerate() {
        let face = &poly[at..at + n as usize];
        at += n as usize;
        push_polygon(
            &mut b,
            face,
            has_face_colors.then(|| face_colors[f]),
            None,
            None,
        );
    }
    for strip in strips.split(|&v| v == u32::MAX) {
        for j in 0..strip.len().saturating_sub(2) {
            let (a, c, d) = (strip[j], strip[j + 1], strip[j + 2]);
            if a == c || c == d || a == d {
                continue; // the zero-area joints between strips
            }
            b.indices
                .push(if j % 2 == 0 { [a, c, d] } else { [c, a, d] });
        }
    }
    if has_normals {
        b.normals = unit_normals(&normals).unwrap_or_default();
    }
    b.vertex_colors = colors;
    Ok(b.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CUBE_HEAD: &str = "ply\nformat ascii 1.0\ncomment c\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
    const CUBE_BODY: &str = "0 0 0 255 0 0\n1 0 0 255 0 0\n1 1 0 0 255 0\n0 1 0 0 255 0\n0 0 1 0 0 255\n1 0 1 0 0 255\n1 1 1 255 255 255\n0 1 1 255 255 255\n4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";

    fn cube() -> String {
        format!("{CUBE_HEAD}{CUBE_BODY}")
    }

    /// The cube in binary, little- or big-endian.
    fn binary_cube(big: bool, crlf: bool) -> Vec<u8> {
        let enc = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let head = CUBE_HEAD.replace("ascii", enc);
        let head = if crlf {
            head.replace('\n', "\r\n")
        } else {
            head
        };
        let mut v = head.into_bytes();
        let mut lines = CUBE_BODY.lines();
        for _ in 0..8 {
            let w: Vec<f64> = lines
                .next()
                .unwrap_or("")
                .split(' ')
                .map(|t| t.parse().unwrap_or(0.0))
                .collect();
            for x in &w[..3] {
                let f = *x as f32;
                v.extend(if big {
                    f.to_be_bytes()
                } else {
                    f.to_le_bytes()
                });
            }
            v.extend(w[3..].iter().map(|c| *c as u8));
        }
        for line in lines {
            let w: Vec<i32> = line.split(' ').map(|t| t.parse().unwrap_or(0)).collect();
            v.push(w[0] as u8);
            for i in &w[1..] {
                v.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
        }
        v
    }

    #[test]
    fn ascii_cube_with_colours() {
        let m = parse(cube().as_bytes()).unwrap();
        assert_eq!((m.vertex_count(), m.triangle_count()), (8, 12));
        assert_eq!(
            m.vertex_colors.as_ref().map(|c| c[0]),
            Some([1.0, 0.0, 0.0])
        );
    }

    #[test]
    fn binary_endians_and_crlf_header_match_ascii() {
        let a = parse(cube().as_bytes()).unwrap();
        assert_eq!(parse(&binary_cube(false, false)).unwrap(), a);
        assert_eq!(parse(&binary_cube(true, false)).unwrap(), a);
        assert_eq!(parse(&binary_cube(false, true)).unwrap(), a);
    }

    #[test]
    fn point_set_and_extra_elements() {
        let text = "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\nproperty list uchar int junk\r\nelement other 1\r\nproperty list uint uchar l\r\nend_header\r\n1 2 3 2 7 7\r\n0.1234567890123 0 0 0\r\n3 1 2 3\r\n";
        let m = parse(text.as_bytes()).unwrap();
        assert!(m.is_point_set());
        assert!((m.world_position(1)[0] - 0.1234567890123).abs() < 1e-7);
    }

    #[test]
    fn concave_face_is_ear_clipped() {
        let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_index\nend_header\n0 0 0\n2 1 0\n4 0 0\n2 4 0\n4 0 1 2 3\n";
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(
            !m.indices.contains(&[0, 1, 2]),
            "the fan's first triangle lies outside: {:?}",
            m.indices
        );
    }

    #[test]
    fn errors_name_line_or_byte() {
        let e = |s: &[u8]| parse(s).unwrap_err().0;
        assert_eq!(e(b""), "PLY: byte 0: the file is empty");
        assert_eq!(e(b"plx\n"), "PLY: line 1: expected `ply`, found `plx`");
        assert_eq!(
            e(CUBE_HEAD.as_bytes()),
            "PLY: line 14: the file ends inside vertex 1 of 8"
        );
        let at = CUBE_HEAD.len() - 5 + 15 + 8 * 15 + 3 * 17 + 5; // "ascii" became "binary_little_endian"
        let cut = &binary_cube(false, false)[..at];
        assert_eq!(
            e(cut),
            format!("PLY: byte {at}: the file ends inside face 4 of 6")
        );
        let bad = cube().replace("4 1 2 6 5", "4 1 2 6 9");
        assert_eq!(
            e(bad.as_bytes()),
            "PLY: line 27: face 6 of 6 refers to vertex 9, but the file has 8 vertices"
        );
        let bad = cube().replace("1 1 1 255", "1 x 1 255");
        assert_eq!(
            e(bad.as_bytes()),
            "PLY: line 20: vertex 7 of 8, property `y`: \"x\" is not a number"
        );
        let bad = cube().replace("0 1 1 255 255 255", "0 1 1 255 255");
        assert_eq!(
            e(bad.as_bytes()),
            "PLY: line 21: vertex 8 of 8 ends early, property `blue`"
        );
        let big = "ply\nformat ascii 1.0\nelement vertex 99999999999999999999999999\n";
        assert!(e(big.as_bytes()).starts_with("PLY: line 3: element `vertex` has an invalid count"));
        assert!(
            e(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n")
                .starts_with("PLY: line 3: element `vertex` has no scalar")
        );
        assert!(e(b"ply\nformat ascii 1.0\nproperty \0\0 x\n").starts_with("PLY: line 3: "));
    }

    #[test]
    fn huge_counts_do_not_allocate_or_hang() {
        let head = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 4000000000\nproperty list uint uint vertex_indices\nend_header\n";
        assert_eq!(
            parse(head.as_bytes()).unwrap_err().0,
            format!(
                "PLY: byte {}: the file ends inside vertex 1 of 4000000000",
                head.len()
            )
        );
        let empty_el = "ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\nend_header\n";
        assert_eq!(parse(empty_el.as_bytes()).unwrap().vertex_count(), 0);
        let mut long_list = head.replace("4000000000", "1").into_bytes();
        long_list.extend([0u8; 12]);
        long_list.extend(u32::MAX.to_le_bytes());
        assert!(parse(&long_list)
            .unwrap_err()
            .0
            .contains("ends inside face 1 of 1"));
    }

    #[test]
    fn triangle_strips() {
        let text = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 1 0\n6 0 1 2 3 -1 2\n";
        let m = parse(text.as_bytes()).unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2], [2, 1, 3]]);
    }

    #[test]
    fn garbage_never_panics() {
        let good = binary_cube(false, false);
        let mut seed = 99u64;
        for cut in 0..good.len() {
            let _ = parse(&good[..cut]);
            let mut v = good.clone();
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let k = (seed >> 33) as usize % v.len();
            v[k] = (seed >> 20) as u8;
            if let Err(e) = parse(&v) {
                assert!(
                    e.0.starts_with("PLY: byte ") || e.0.starts_with("PLY: line "),
                    "{e}"
                );
            }
        }
        let text = cube();
        for cut in 0..text.len() {
            if let Err(e) = parse(&text.as_bytes()[..cut]) {
                assert!(
                    e.0.starts_with("PLY: byte ") || e.0.starts_with("PLY: line "),
                    "{e}"
                );
            }
        }
    }
}
