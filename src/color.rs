//! sRGB transfer curves, exact: decode to linear, encode back with correct rounding.

use crate::simd::{F4, U4};

/// sRGB-encoded 0..=1 → linear 0..=1 (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        libm::powf((c + 0.055) / 1.055, 2.4)
    }
}

/// Knot intervals of [`SrgbDecoder`]'s table over 0..=1.
const DECODE_STEPS: usize = 4096;

/// [`srgb_to_linear`] four values at a time without a `powf`: the linear
/// segment as it is, the power segment's formula at 4097 knots, i/4096,
/// and straight lines between them (the formula continued below the
/// segment's start, 0.04045, where it is smooth, so that no chord spans
/// the curve's kink). Its second derivative is at most 3.1, so a chord
/// strays at most (1/4096)² / 8 · 3.1 = 2.3·10⁻⁸ from it, a third of an
/// f32 step at 1; the knots are the curve rounded to f32 once (computed
/// in f64: `srgb_to_linear`'s f32 steps before its `powf` cost it up to
/// 6 f32 steps). For
/// `shading: "normal"`, whose colour is decoded every sample: three
/// `powf` a sample were 32.5 M of the bunny's 49.6 M wasm fuel.
#[derive(Debug, PartialEq)]
pub struct SrgbDecoder {
    /// ((c + 0.055) / 1.055)^2.4 at the knots, and the last once more
    /// (the chord from 1 has length 0).
    knots: Vec<f32>,
}

/// The decoder's table, built once per process (4097 `powf`s).
pub fn srgb_decoder() -> &'static SrgbDecoder {
    static DECODER: std::sync::OnceLock<SrgbDecoder> = std::sync::OnceLock::new();
    DECODER.get_or_init(SrgbDecoder::new)
}

impl SrgbDecoder {
    fn new() -> Self {
        let mut knots: Vec<f32> = (0..=DECODE_STEPS)
            .map(|i| libm::pow((i as f64 / DECODE_STEPS as f64 + 0.055) / 1.055, 2.4) as f32)
            .collect();
        knots.push(knots[DECODE_STEPS]);
        SrgbDecoder { knots }
    }

    /// Each lane decoded; lanes outside 0..=1 as their nearest end.
    #[inline(always)]
    pub fn decode4(&self, c: F4) -> F4 {
        let c = c.max(F4::splat(0.0)).min(F4::splat(1.0));
        let at = c.mul(F4::splat(DECODE_STEPS as f32)).lanes();
        let lane = |x: f32| {
            // 0..=4096, so `i + 1` is in the table.
            let i = (x as usize).min(DECODE_STEPS);
            let (a, b) = (self.knots[i], self.knots[i + 1]);
            a + (b - a) * (x - i as f32)
        };
        let power = F4::new(lane(at[0]), lane(at[1]), lane(at[2]), lane(at[3]));
        c.le(F4::splat(0.04045))
            .select_f(c.div(F4::splat(12.92)), power)
    }
}

/// Linear 0..=1 → sRGB-encoded 0..=1.
pub fn linear_to_srgb(l: f32) -> f32 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * libm::powf(l, 1.0 / 2.4) - 0.055
    }
}

pub fn decode_rgb(c: [f32; 3]) -> [f32; 3] {
    c.map(srgb_to_linear)
}

/// The encoder's buckets are the f32 bit patterns shifted right by this
/// much: 65536 buckets, 128 per octave of linear values, every bit pattern
/// (negative, infinite, NaN) in one of them, so the lookup needs no clamp.
const BUCKET_SHIFT: u32 = 16;
const BUCKETS: usize = 1 << (32 - BUCKET_SHIFT);

/// Encodes linear values to 8-bit sRGB exactly as `round(linear_to_srgb(x)·255)`
/// against the 255 decision thresholds, without a `powf` per channel: a
/// table indexed by the value's top 16 bits (sign, exponent, 7 bits of
/// mantissa) gives the code at the bucket's start, and one threshold compare
/// finishes it. Buckets are log-spaced like the curve: no bucket holds two
/// thresholds (the closest, at the top octave, are 0.009 apart, the
/// buckets there 0.004 wide). Cut the resolve pass from 23 M to 9 M
/// instructions on the default bunny (callgrind, native) with 4096 linear
/// buckets and a compare loop; the branch-free compare took it from 7.1 M to
/// 5.6 M fuel (wasm); indexing by the bits instead of `x · 65536` clamped
/// (no multiply, convert or clamp) took 12 wasm instructions per channel to 8.
pub struct SrgbEncoder {
    /// `thresholds[k]`: the linear value where the code changes from k to
    /// k+1 (what `entries` is built from; the tests check it against them).
    #[cfg_attr(not(test), allow(dead_code))]
    thresholds: [f32; 256],
    /// Per bucket, the code of its lower end in the top byte, and the low
    /// 16 bits of the next threshold when it lies in the bucket (else
    /// [`NEVER`]): one table read a value instead of the code's, then the
    /// threshold's (with resolve's one v128 store of four pixels: bunny
    /// resolve 500² 3.7 → 3.0 M fuel, 2000² 40.4 → 33.4 M; the scalar
    /// encode of `antialias` 2 and 4 is an instruction longer: 25.8 → 26.2 M,
    /// 41.2 → 41.6 M).
    entries: Box<[u32; BUCKETS]>,
}

/// The low bits of no value reach it: the bucket holds no threshold.
const NEVER: u32 = 1 << BUCKET_SHIFT;

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

/// The encoder's tables, built once per process (255 `pow`s and a
/// 4096-bucket walk were redone for every render).
pub fn srgb_encoder() -> &'static SrgbEncoder {
    static ENCODER: std::sync::OnceLock<SrgbEncoder> = std::sync::OnceLock::new();
    ENCODER.get_or_init(|| crate::probe::within("srgb tables", SrgbEncoder::new))
}

impl SrgbEncoder {
    pub fn new() -> Self {
        // The sentinel after the 255 thresholds is NaN: no value (not even +∞)
        // compares ≥ to it, so the search stops at 255.
        let mut thresholds = [f32::NAN; 256];
        for (k, t) in thresholds.iter_mut().take(255).enumerate() {
            // The code is k+1 from encoded value (k + 0.5)/255 on; find the
            // linear value of that boundary and nudge it onto the f32 grid so
            // the comparison agrees with rounding the exact curve.
            let boundary = (k as f64 + 0.5) / 255.0;
            let lin = if boundary <= 0.04045 {
                boundary / 12.92
            } else {
                libm::pow((boundary + 0.055) / 1.055, 2.4)
            };
            *t = lin as f32;
        }
        // Negative values and NaNs (`x ≥ threshold` false) stay code 0 with
        // no threshold: the table starts so. Over the non-negative finite
        // values and +∞ (whose bucket the signalling NaNs share: the last
        // code), a bucket's start x is ≥ a threshold t > 0 exactly when its
        // bits are, so code k fills the buckets from the first one at or
        // above threshold k−1 to the first one at or above threshold k; then
        // each threshold inside a bucket (not at its start) is that bucket's
        // next one. 256 fills and 255 writes instead of a compare per bucket
        // (bunny 500² first call: the tables 0.9 → 0.1 M fuel).
        // (On the heap directly, not a 256 KiB array on the stack first.)
        let mut entries: Box<[u32; BUCKETS]> = vec![NEVER; BUCKETS]
            .into_boxed_slice()
            .try_into()
            .unwrap_or_else(|_| unreachable!("the vector has BUCKETS entries"));
        let end = (f32::INFINITY.to_bits() >> BUCKET_SHIFT) as usize + 1;
        let start = |t: f32| (t.to_bits() as usize).div_ceil(1 << BUCKET_SHIFT).min(end);
        let mut lo = 0;
        // The NaN sentinel's bucket is past +∞'s: code 255 runs to the end.
        for (code, &t) in (0..=255u32).zip(&thresholds) {
            let hi = start(t);
            entries[lo..hi].fill(code << 24 | NEVER);
            lo = hi;
        }
        for (code, &t) in (0..255u32).zip(&thresholds) {
            let (bucket, low) = (
                (t.to_bits() >> BUCKET_SHIFT) as usize,
                t.to_bits() & (NEVER - 1),
            );
            if low != 0 {
                entries[bucket] = code << 24 | low;
            }
        }
        SrgbEncoder {
            thresholds,
            entries,
        }
    }

    /// The number of thresholds ≤ `x`: its 8-bit code. Negative values and
    /// NaN give 0, values ≥ 1 give 255 (their bucket's code, and the NaN
    /// sentinel stops the compare).
    #[inline]
    pub fn encode(&self, x: f32) -> u8 {
        let bits = x.to_bits();
        let e = self.entries[(bits >> BUCKET_SHIFT) as usize];
        (e >> 24) as u8 + ((bits & (NEVER - 1)) >= (e & (2 * NEVER - 1))) as u8
    }

    /// [`encode`](Self::encode) of four values, each code in the low byte
    /// of its lane: the bucket shift and the threshold compare in lanes, the
    /// table read per lane (wasm has no gather). For resolve's
    /// four-pixel groups; encoding is 2.2 M of the default bunny's 3.8 M
    /// resolve fuel. The entries' addresses computed in lanes
    /// ([`U4::lookup_high16`]): bunny resolve 500² 2.260 → 2.053 M fuel,
    /// 2000² 33.65 → 30.40 M.
    #[inline(always)]
    pub fn encode4(&self, x: F4) -> U4 {
        let bits = x.bits();
        let e = bits.lookup_high16(&self.entries);
        let low = bits.and(U4::splat(NEVER - 1));
        // A true compare is all ones, −1: subtracting adds the one.
        e.shr(24).sub(low.ge(e.and(U4::splat(2 * NEVER - 1))))
    }
}

/// Linear or sRGB-space value 0..=1 → 8-bit without the transfer curve.
#[inline]
pub fn quantize(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_round_trip() {
        for i in 0..=1000 {
            let c = i as f32 / 1000.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
    }

    #[test]
    fn the_decoder_stays_on_the_curve() {
        // 1.2 M values across 0..=1 (every knot among them): within the
        // chords' 2.3e-8 and the chord's roundings (1.5 f32 steps) of the
        // curve (in f64), the knots the curve rounded once, and the 8-bit
        // code of the decoded value that of the curve's as often as
        // `srgb_to_linear`'s is (6 of 1.2 M values are a code off with
        // either, values a hair from a code's threshold).
        let dec = srgb_decoder();
        let enc = srgb_encoder();
        let steps = 300 * DECODE_STEPS;
        let (mut worst, mut codes, mut powf_codes) = (0f64, 0, 0);
        for i in (0..=steps).step_by(4) {
            let c = F4::new(0.0, 1.0, 2.0, 3.0)
                .add(F4::splat(i as f32))
                .mul(F4::splat(1.0 / steps as f32))
                .min(F4::splat(1.0));
            let got = dec.decode4(c).lanes();
            for (c, got) in c.lanes().into_iter().zip(got) {
                let want = srgb_to_linear(c);
                let exact = libm::pow((c as f64 + 0.055) / 1.055, 2.4);
                let exact = if c <= 0.04045 {
                    c as f64 / 12.92
                } else {
                    exact
                };
                worst = worst.max((got as f64 - exact).abs() / (2.3e-8 + 1.8e-7 * exact));
                let code = enc.encode(exact as f32);
                codes += (enc.encode(got) != code) as usize;
                powf_codes += (enc.encode(want) != code) as usize;
            }
        }
        assert!(worst <= 1.0, "{worst} of the bound");
        assert!(
            codes <= powf_codes.max(2) && codes < 10,
            "{codes} codes off the curve's ({powf_codes} with srgb_to_linear)"
        );
        for i in (0..=DECODE_STEPS).step_by(7) {
            let c = i as f32 / DECODE_STEPS as f32;
            let exact = libm::pow((c as f64 + 0.055) / 1.055, 2.4) as f32;
            let exact = if c <= 0.04045 { c / 12.92 } else { exact };
            assert_eq!(dec.decode4(F4::splat(c)).lanes()[0], exact, "{c}");
        }
        let ends = dec.decode4(F4::new(-0.5, 1.5, -0.0, 1.0)).lanes();
        assert_eq!(ends, [0.0, 1.0, 0.0, 1.0]);
    }

    #[test]
    fn no_bucket_holds_two_thresholds() {
        // What lets `encode` finish with one compare.
        let enc = SrgbEncoder::new();
        let bucket = |x: f32| (x.to_bits() >> BUCKET_SHIFT) as usize;
        for k in 0..254 {
            let (a, b) = (enc.thresholds[k], enc.thresholds[k + 1]);
            assert!(
                bucket(a) < bucket(b),
                "thresholds {k} and {} share bucket {}",
                k + 1,
                bucket(a)
            );
            // Just below and at each threshold, the code changes by one.
            let below = f32::from_bits(a.to_bits() - 1);
            assert_eq!(enc.encode(below) as usize, k, "below threshold {k}");
            assert_eq!(enc.encode(a) as usize, k + 1, "at threshold {k}");
        }
    }

    #[test]
    fn each_bucket_holds_its_start_code_and_next_threshold() {
        // The fills against the definition, bucket by bucket: non-negative
        // finite values and +∞ count the thresholds at or below the bucket's
        // start, and name the next one if it lies in the bucket; everything
        // else (negatives, NaNs) is code 0 with none.
        let enc = SrgbEncoder::new();
        let inf = (f32::INFINITY.to_bits() >> BUCKET_SHIFT) as usize;
        for b in 0..BUCKETS {
            let x = f32::from_bits((b as u32) << BUCKET_SHIFT);
            let want = if b <= inf {
                let code = enc.thresholds[..255].iter().filter(|&&t| x >= t).count();
                let next = enc.thresholds[code].to_bits();
                let low = if code < 255 && (next >> BUCKET_SHIFT) as usize == b {
                    next & (NEVER - 1)
                } else {
                    NEVER
                };
                (code as u32) << 24 | low
            } else {
                NEVER
            };
            assert_eq!(enc.entries[b], want, "bucket {b:#x} ({x})");
        }
    }

    #[test]
    fn encode_counts_the_thresholds_below_any_bit_pattern() {
        // The definition, by binary search, over a sweep of all 2³² bit
        // patterns (negatives, denormals, > 1, infinities, NaNs included).
        let enc = SrgbEncoder::new();
        let count = |x: f32| enc.thresholds[..255].partition_point(|&t| t <= x) as u8;
        let mut bits = 0u64;
        while bits < 1 << 32 {
            let x = f32::from_bits(bits as u32);
            let want = if x.is_nan() { 0 } else { count(x) };
            // The signalling NaNs sharing +∞'s bucket are the exception.
            if !(x.is_nan() && bits as u32 >> BUCKET_SHIFT == 0x7f80) {
                assert_eq!(enc.encode(x), want, "{x} ({bits:#x})");
            }
            bits += 997;
        }
        assert_eq!(enc.encode(-f32::NAN), 0);
        // Four at a time, the same codes.
        for i in 0..10_000u32 {
            let x = [0, 1, 2, 3].map(|k| f32::from_bits((i * 4 + k).wrapping_mul(0x9E37_79B9)));
            let four = enc.encode4(F4::new(x[0], x[1], x[2], x[3])).lanes();
            assert_eq!(four, x.map(|x| enc.encode(x) as u32), "{x:?}");
        }
    }

    #[test]
    fn encoder_matches_the_exact_curve() {
        let enc = SrgbEncoder::new();
        let mut mismatches = 0;
        for i in 0..=100_000 {
            let x = i as f32 / 100_000.0;
            let exact = (linear_to_srgb(x as f64 as f32) as f64 * 255.0 + 0.5).floor() as u8;
            if enc.encode(x) != exact {
                mismatches += 1;
                // Only on a threshold's own f32 rounding, never by more than one code.
                assert!((enc.encode(x) as i32 - exact as i32).abs() <= 1);
            }
        }
        assert!(mismatches < 10, "{mismatches}");
        assert_eq!(enc.encode(0.0), 0);
        assert_eq!(enc.encode(1.0), 255);
        assert_eq!(enc.encode(2.0), 255);
        assert_eq!(enc.encode(-1.0), 0);
        assert_eq!(enc.encode(f32::INFINITY), 255);
        assert_eq!(enc.encode(f32::NEG_INFINITY), 0);
        assert_eq!(enc.encode(f32::NAN), 0);
    }
}
