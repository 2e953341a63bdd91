//! Write: the SVG text — integer coordinates on the output grid, relative
//! path commands, one `<path>` per fill colour, one per line style.

use super::merge::Point;

/// An SVG document under construction.
pub struct Doc {
    /// UTF-8 (ASCII only) text; bytes, not a `String`: `String::push` of
    /// each digit was 4% of the bunny SVG's instructions.
    text: Vec<u8>,
    /// Grid units per pixel.
    scale: i64,
}

impl Doc {
    /// The root element: `width` × `height` pixels, a view box in grid units.
    pub fn new(width: u32, height: u32, scale: i64) -> Doc {
        let mut text = Vec::with_capacity(64 * 1024);
        text.extend_from_slice(b"<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"");
        push_int(&mut text, width as i64);
        text.extend_from_slice(b"\" height=\"");
        push_int(&mut text, height as i64);
        text.extend_from_slice(b"\" viewBox=\"0 0 ");
        push_int(&mut text, width as i64 * scale);
        text.push(b' ');
        push_int(&mut text, height as i64 * scale);
        text.extend_from_slice(b"\">\n");
        Doc { text, scale }
    }

    pub fn background(&mut self, rgb: [u8; 3]) {
        self.text
            .extend_from_slice(b"<rect width=\"100%\" height=\"100%\" fill=\"");
        push_hex(&mut self.text, rgb);
        self.text.extend_from_slice(b"\"/>\n");
    }

    /// Open a group; `attrs` is written as given (e.g. ` opacity="0.5"`).
    pub fn open_group(&mut self, attrs: &str) {
        self.text.extend_from_slice(b"<g");
        self.text.extend_from_slice(attrs.as_bytes());
        self.text.extend_from_slice(b">\n");
    }

    pub fn close_group(&mut self) {
        self.text.extend_from_slice(b"</g>\n");
    }

    /// One filled path of closed loops (nonzero rule); nothing without loops.
    pub fn fill<'a>(&mut self, rgb: [u8; 3], loops: impl IntoIterator<Item = &'a [Point]>) {
        // After `z` the current point is the subpath's start: each next
        // subpath moves relative to it.
        let mut cur: Option<Point> = None;
        for lp in loops {
            let s = lp[0];
            match cur {
                None => {
                    self.text.extend_from_slice(b"<path fill=\"");
                    push_hex(&mut self.text, rgb);
                    self.text.extend_from_slice(b"\" d=\"M");
                    push_pair(&mut self.text, s, false);
                }
                Some(c) => {
                    self.text.push(b'm');
                    push_pair(&mut self.text, [s[0] - c[0], s[1] - c[1]], false);
                }
            }
            self.text.push(b'l');
            let mut prev = s;
            for (k, p) in lp[1..].iter().enumerate() {
                push_pair(&mut self.text, [p[0] - prev[0], p[1] - prev[1]], k > 0);
                prev = *p;
            }
            self.text.push(b'z');
            cur = Some(s);
        }
        if cur.is_some() {
            self.text.extend_from_slice(b"\"/>\n");
        }
    }

    /// One stroked path of line segments (grid units), chained into polylines.
    pub fn lines(&mut self, rgb: [u8; 3], width_px: f32, segments: &[[Point; 2]]) {
        let lines = polylines(segments);
        if lines.is_empty() {
            return;
        }
        self.text.extend_from_slice(
            b"<path fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\" stroke=\"",
        );
        push_hex(&mut self.text, rgb);
        self.text.extend_from_slice(b"\" stroke-width=\"");
        let w = (width_px as f64 * self.scale as f64 * 100.0).round() / 100.0;
        self.text.extend_from_slice(format!("{w}").as_bytes());
        self.text.extend_from_slice(b"\" d=\"");
        // After an open subpath the current point is its last point.
        let mut cur = [0i64, 0i64];
        for (i, line) in lines.iter().enumerate() {
            let s = line[0];
            if i == 0 {
                self.text.push(b'M');
                push_pair(&mut self.text, s, false);
            } else {
                self.text.push(b'm');
                push_pair(&mut self.text, [s[0] - cur[0], s[1] - cur[1]], false);
            }
            self.text.push(b'l');
            let mut prev = s;
            for (k, p) in line[1..].iter().enumerate() {
                push_pair(&mut self.text, [p[0] - prev[0], p[1] - prev[1]], k > 0);
                prev = *p;
            }
            cur = prev;
        }
        self.text.extend_from_slice(b"\"/>\n");
    }

    pub fn finish(mut self) -> String {
        self.text.extend_from_slice(b"</svg>\n");
        // Only ASCII was written.
        String::from_utf8(self.text).unwrap_or_default()
    }
}

/// Chain segments sharing endpoints into polylines (each segment once).
fn polylines(segments: &[[Point; 2]]) -> Vec<Vec<Point>> {
    let mut segs: Vec<[Point; 2]> = segments
        .iter()
        .filter(|s| s[0] != s[1])
        .map(|s| if s[0] <= s[1] { *s } else { [s[1], s[0]] })
        .collect();
    segs.sort_unstable();
    segs.dedup();
    // Endpoint → segment, sorted by point.
    let mut ends: Vec<(Point, u32)> = Vec::with_capacity(segs.len() * 2);
    for (i, s) in segs.iter().enumerate() {
        ends.push((s[0], i as u32));
        ends.push((s[1], i as u32));
    }
    ends.sort_unstable();
    let mut used = vec![false; segs.len()];
    let next_from = |p: Point, used: &[bool]| -> Option<usize> {
        let first = ends.partition_point(|e| e.0 < p);
        ends[first..]
            .iter()
            .take_while(|e| e.0 == p)
            .map(|e| e.1 as usize)
            .find(|&i| !used[i])
    };
    let other = |i: usize, p: Point| {
        if segs[i][0] == p {
            segs[i][1]
        } else {
            segs[i][0]
        }
    };
    let mut out = Vec::new();
    for s in 0..segs.len() {
        if used[s] {
            continue;
        }
        used[s] = true;
        let mut fwd = vec![segs[s][0], segs[s][1]];
        while let Some(i) = next_from(*fwd.last().unwrap_or(&segs[s][1]), &used) {
            used[i] = true;
            let p = other(i, *fwd.last().unwrap_or(&segs[s][1]));
            fwd.push(p);
        }
        let mut back = Vec::new();
        let mut at = segs[s][0];
        while let Some(i) = next_from(at, &used) {
            used[i] = true;
            at = other(i, at);
            back.push(at);
        }
        back.reverse();
        back.extend(fwd);
        out.push(back);
    }
    out
}

/// Append an integer in decimal.
pub fn push_int(s: &mut Vec<u8>, v: i64) {
    if v < 0 {
        s.push(b'-');
    }
    let mut buf = [0u8; 20];
    let mut n = v.unsigned_abs();
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    s.extend_from_slice(&buf[i..]);
}

/// Append `x y`; a separator before x unless x is negative (its `-` separates)
/// or this is the first pair after a command letter. Written into a small
/// buffer and appended once: two appends per number (digits, then the
/// copy) made writing the bunny SVG cost 1.9 M fuel, this 1.7 M.
fn push_pair(s: &mut Vec<u8>, p: Point, sep: bool) {
    let mut buf = [0u8; 48];
    let mut n = 0;
    if sep && p[0] >= 0 {
        buf[0] = b' ';
        n = 1;
    }
    n = put_int(&mut buf, n, p[0]);
    if p[1] >= 0 {
        buf[n] = b' ';
        n += 1;
    }
    n = put_int(&mut buf, n, p[1]);
    s.extend_from_slice(&buf[..n]);
}

/// Write `v` in decimal into `buf` at `at` (room for 21 bytes); the end.
#[inline(always)]
fn put_int(buf: &mut [u8; 48], mut at: usize, v: i64) -> usize {
    if v < 0 {
        buf[at] = b'-';
        at += 1;
    }
    let mut u = v.unsigned_abs();
    let mut digits = 1;
    let mut t = u;
    while t >= 10 {
        t /= 10;
        digits += 1;
    }
    let end = at + digits;
    let mut i = end;
    while i > at {
        i -= 1;
        buf[i] = b'0' + (u % 10) as u8;
        u /= 10;
    }
    end
}

pub fn push_hex(s: &mut Vec<u8>, rgb: [u8; 3]) {
    const HEX: &[u8; 16] = b"0123456789abcdef";
    s.push(b'#');
    for c in rgb {
        s.push(HEX[(c >> 4) as usize]);
        s.push(HEX[(c & 15) as usize]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_and_pairs_are_compact() {
        let mut s = Vec::new();
        push_int(&mut s, -1203);
        push_pair(&mut s, [4, -5], true);
        push_pair(&mut s, [-6, 7], true);
        assert_eq!(s, b"-1203 4-5-6 7");
    }

    #[test]
    fn segments_chain_into_one_polyline() {
        let segs = [[[0, 0], [1, 0]], [[2, 0], [1, 0]], [[2, 0], [2, 2]]];
        let lines = polylines(&segs);
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert_eq!(lines[0].len(), 4);
    }
}
