//! Intermediate planes as viewable pictures: depth as grey, ids as hashed colours, normals as colour.

use maquette::graph::{Buffer, PlaneView};

/// The id a `u32` plane holds where nothing was drawn (`raster.tri`'s NONE).
const NONE: u32 = u32::MAX;

/// Whether `name` matches `pattern`, where `*` is any run of characters and
/// `?` any one character.
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // Iterative matcher with one backtrack point (the last `*`): linear in
    // practice, never exponential.
    let (mut pi, mut ni) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ni));
            pi += 1;
        } else if let Some((sp, sn)) = star {
            pi = sp + 1;
            ni = sn + 1;
            star = Some((sp, sn + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

/// The file name a plane is written to: `<plane>.png`, with anything that is
/// not a letter, digit, `.`, `-` or `_` replaced.
pub fn file_name(plane: &str) -> String {
    let safe: String = plane
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{safe}.png")
}

/// How to see the plane, for the message that lists what was written.
pub fn legend(view: &PlaneView) -> &'static str {
    match (view.channels.first(), view.channels.len()) {
        (Some(Buffer::Rgba8(_)), _) => "RGBA8 as is",
        (Some(Buffer::U32(_)), _) => "ids as hashed colours, none black",
        (Some(Buffer::F32(_)), 1) => "grey, near white, empty black",
        (Some(Buffer::F32(_)), 2 | 3) => "[-1, 1] as colour",
        (Some(Buffer::F32(_)), _) => "colour, clamped",
        (None, _) => "empty",
    }
}

/// The plane as RGBA8 pixels (`width × height`, opaque unless the plane is
/// an image with alpha). `srgb`: encode 4-channel f32 colour with the sRGB
/// curve (it is linear when `gamma_correction` is on).
pub fn picture(view: &PlaneView, srgb: bool) -> Result<Vec<u8>, String> {
    let n = view.width as usize * view.height as usize;
    let name = &view.desc.name;
    let short = |got: usize, per: usize| {
        format!(
            "plane {name}: {got} values, expected {} for {}×{}",
            n * per,
            view.width,
            view.height
        )
    };
    let mut out = vec![0u8; n * 4];
    match view.channels {
        [] => return Err(format!("plane {name} has no channels")),
        [Buffer::Rgba8(rgba), ..] => {
            let src = rgba.get(..n * 4).ok_or_else(|| short(rgba.len(), 4))?;
            out.copy_from_slice(src);
        }
        [Buffer::U32(ids), ..] => {
            let ids = ids.get(..n).ok_or_else(|| short(ids.len(), 1))?;
            for (px, &id) in out.chunks_exact_mut(4).zip(ids) {
                px.copy_from_slice(&hashed_color(id));
            }
        }
        [Buffer::F32(first), rest @ ..] => {
            let mut chans: Vec<&[f32]> =
                vec![first.get(..n).ok_or_else(|| short(first.len(), 1))?];
            for ch in rest {
                match ch {
                    Buffer::F32(v) => chans.push(v.get(..n).ok_or_else(|| short(v.len(), 1))?),
                    _ => return Err(format!("plane {name} mixes channel formats")),
                }
            }
            match chans.len() {
                1 => grey(chans[0], &mut out),
                2 | 3 => signed(&chans, &mut out),
                _ => color(&chans, srgb, &mut out),
            }
        }
    }
    Ok(out)
}

/// A bright colour that differs between neighbouring ids; NONE is black.
fn hashed_color(id: u32) -> [u8; 4] {
    if id == NONE {
        return [0, 0, 0, 255];
    }
    // splitmix64 finaliser: consecutive ids land far apart in colour.
    let mut h = (id as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^= h >> 31;
    let ch = |shift: u32| 64 + ((h >> shift) & 0xff) as u8 % 192;
    [ch(0), ch(8), ch(16), 255]
}

/// Normalise over the finite values: nearest (smallest) white, farthest a
/// dark grey, infinity and NaN black.
fn grey(values: &[f32], out: &mut [u8]) {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f32::INFINITY, f32::min);
    let hi = finite.fold(f32::NEG_INFINITY, f32::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    for (px, &v) in out.chunks_exact_mut(4).zip(values) {
        let g = if v.is_finite() {
            (255.0 - 191.0 * (v - lo) / span).round() as u8
        } else {
            0
        };
        px.copy_from_slice(&[g, g, g, 255]);
    }
}

/// Two or three channels in [-1, 1] (normals, offsets) mapped to [0, 255].
fn signed(chans: &[&[f32]], out: &mut [u8]) {
    for (i, px) in out.chunks_exact_mut(4).enumerate() {
        for (c, ch) in chans.iter().enumerate() {
            px[c] = to_byte(0.5 * ch[i] + 0.5);
        }
        px[3] = 255;
    }
}

/// RGB of four (or more) channels of colour, clamped; opaque.
fn color(chans: &[&[f32]], srgb: bool, out: &mut [u8]) {
    for (i, px) in out.chunks_exact_mut(4).enumerate() {
        for c in 0..3 {
            let v = chans[c][i];
            px[c] = to_byte(if srgb {
                maquette::color::linear_to_srgb(v.clamp(0.0, 1.0))
            } else {
                v
            });
        }
        px[3] = 255;
    }
}

fn to_byte(v: f32) -> u8 {
    if v.is_nan() {
        0
    } else {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("*", "raster.tri"));
        assert!(glob_match("raster.*", "raster.depth"));
        assert!(!glob_match("raster.*", "shade.color"));
        assert!(glob_match("*.rgba", "fxaa.rgba"));
        assert!(glob_match("r?ster.t*i", "raster.tri"));
        assert!(!glob_match("raster.tri?", "raster.tri"));
        assert!(glob_match("*a*a*", "banana"));
        assert!(!glob_match("", "x"));
    }

    #[test]
    fn ids_are_distinct_colours_and_none_is_black() {
        assert_eq!(hashed_color(NONE), [0, 0, 0, 255]);
        assert_ne!(hashed_color(0), hashed_color(1));
        assert_ne!(hashed_color(0), [0, 0, 0, 255]);
    }

    #[test]
    fn depth_grey_scale() {
        let mut out = vec![0; 12];
        grey(&[1.0, 3.0, f32::INFINITY], &mut out);
        assert_eq!(out, [255, 255, 255, 255, 64, 64, 64, 255, 0, 0, 0, 255]);
    }
}
