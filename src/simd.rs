//! Four lanes at once: `core::arch::wasm32` v128 in the plugin, plain arrays
//! natively (which LLVM turns into SSE), with the same results bit for bit.
//!
//! wasmi charges one unit of fuel for a v128 instruction as for a scalar
//! one, so the per-pixel loops after shading (resolve, FXAA's edge test) run
//! four pixels per instruction where the compiler does not vectorize them
//! itself; the shade pass lights four samples at once in them. Only
//! operations that IEEE 754 defines exactly are offered (add, mul, div,
//! sqrt, compares, selects, u32 → f32 conversion; no fused multiply-add), so
//! a native build, which computes lane by lane, gives the plugin's bytes
//! (tests/wasm.rs).

#[cfg(target_arch = "wasm32")]
use core::arch::wasm32::*;

/// Four f32 lanes.
#[derive(Clone, Copy, Debug)]
pub struct F4(
    #[cfg(target_arch = "wasm32")] v128,
    #[cfg(not(target_arch = "wasm32"))] [f32; 4],
);

/// Four u32 lanes (also the masks of comparisons: all ones or zero).
#[derive(Clone, Copy, Debug)]
pub struct U4(
    #[cfg(target_arch = "wasm32")] v128,
    #[cfg(not(target_arch = "wasm32"))] [u32; 4],
);

#[cfg(target_arch = "wasm32")]
mod imp {
    use super::*;

    impl F4 {
        /// Four consecutive values: one `v128.load`, always. (Built from
        /// the four reads, LLVM merged overlapping windows into fewer loads
        /// and `i8x16.shuffle`s, one unit of wasmi fuel but about 150 host
        /// instructions each: FXAA's 3 × 6 windows.)
        #[inline(always)]
        pub fn load(s: &[f32; 4]) -> F4 {
            // SAFETY: `s` is 16 readable bytes; v128.load needs no alignment.
            #[allow(unsafe_code)]
            unsafe {
                F4(v128_load(s.as_ptr() as *const v128))
            }
        }
        #[inline(always)]
        pub fn new(a: f32, b: f32, c: f32, d: f32) -> F4 {
            F4(f32x4(a, b, c, d))
        }
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4(f32x4_splat(x))
        }
        #[inline(always)]
        pub fn store(self, d: &mut [f32; 4]) {
            *d = self.lanes();
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            F4(f32x4_add(self.0, o.0))
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            F4(f32x4_sub(self.0, o.0))
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            F4(f32x4_mul(self.0, o.0))
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            F4(f32x4_div(self.0, o.0))
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(f32x4_sqrt(self.0))
        }
        /// `c[k]` into `planes[k][i..i + 4]`, the one bound of the three
        /// checked once (nothing written if a plane is too short), with no
        /// panic path: the shade pass's chunks (see `shade_lanes_run`).
        #[inline(always)]
        pub fn store3(c: [F4; 3], planes: [&mut [f32]; 3], i: usize) {
            let n = planes[0].len().min(planes[1].len()).min(planes[2].len());
            if i < n && n - i >= 4 {
                for (c, plane) in c.into_iter().zip(planes) {
                    // SAFETY: i + 4 ≤ n, the plane's length at most; v128
                    // stores need no alignment.
                    #[allow(unsafe_code)]
                    unsafe {
                        v128_store(plane.as_mut_ptr().add(i) as *mut v128, c.0)
                    }
                }
            }
        }
        /// `if o < self { o } else { self }` per lane (NaN in `self` kept).
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            F4(f32x4_pmin(self.0, o.0))
        }
        /// `if self < o { o } else { self }` per lane (NaN in `self` kept).
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            F4(f32x4_pmax(self.0, o.0))
        }
        #[inline(always)]
        pub fn ge(self, o: F4) -> U4 {
            U4(f32x4_ge(self.0, o.0))
        }
        #[inline(always)]
        pub fn le(self, o: F4) -> U4 {
            U4(f32x4_le(self.0, o.0))
        }
        /// `self > o` per lane (false for NaN).
        #[inline(always)]
        pub fn gt(self, o: F4) -> U4 {
            U4(f32x4_gt(self.0, o.0))
        }
        /// `self < o` per lane (false for NaN).
        #[inline(always)]
        pub fn lt(self, o: F4) -> U4 {
            U4(f32x4_lt(self.0, o.0))
        }
        /// The lanes' bit patterns.
        #[inline(always)]
        pub fn bits(self) -> U4 {
            U4(self.0)
        }
        #[inline(always)]
        pub fn lanes(self) -> [f32; 4] {
            [
                f32x4_extract_lane::<0>(self.0),
                f32x4_extract_lane::<1>(self.0),
                f32x4_extract_lane::<2>(self.0),
                f32x4_extract_lane::<3>(self.0),
            ]
        }
        /// The four bytes as lanes (0..=255).
        #[inline(always)]
        pub fn from_bytes(p: [u8; 4]) -> F4 {
            let v = u32x4_splat(u32::from_le_bytes(p));
            F4(f32x4_convert_u32x4(u32x4_extend_low_u16x8(
                u16x8_extend_low_u8x16(v),
            )))
        }
        /// Each lane `as u8` (truncated, NaN and negatives 0), for lanes
        /// below 32768: the two saturating narrows read signed halves.
        #[inline(always)]
        pub fn to_bytes(self) -> [u8; 4] {
            let i = u32x4_trunc_sat_f32x4(self.0);
            let h = u16x8_narrow_i32x4(i, i);
            u32x4_extract_lane::<0>(u8x16_narrow_i16x8(h, h)).to_le_bytes()
        }
        /// Lanes picked from `self` (0..4) and `o` (4..8).
        #[inline(always)]
        pub fn shuffle<const A: usize, const B: usize, const C: usize, const D: usize>(
            self,
            o: F4,
        ) -> F4 {
            F4(i32x4_shuffle::<A, B, C, D>(self.0, o.0))
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            F4(f32x4_abs(self.0))
        }
        /// The least integer ≥ each lane (exact, as `libm::ceilf`).
        #[inline(always)]
        pub fn ceil(self) -> F4 {
            F4(f32x4_ceil(self.0))
        }
    }

    impl U4 {
        #[inline(always)]
        pub fn load(s: &[u32; 4]) -> U4 {
            U4(u32x4(s[0], s[1], s[2], s[3]))
        }
        #[inline(always)]
        pub fn new(a: u32, b: u32, c: u32, d: u32) -> U4 {
            U4(u32x4(a, b, c, d))
        }
        #[inline(always)]
        pub fn splat(x: u32) -> U4 {
            U4(u32x4_splat(x))
        }
        /// All ones in the lanes where `b` is true.
        #[inline(always)]
        pub fn from_bools(b: [bool; 4]) -> U4 {
            let m = |x: bool| if x { -1 } else { 0 };
            U4(i32x4(m(b[0]), m(b[1]), m(b[2]), m(b[3])))
        }
        #[inline(always)]
        pub fn store(self, d: &mut [u32; 4]) {
            *d = self.lanes();
        }
        #[inline(always)]
        pub fn lanes(self) -> [u32; 4] {
            [
                u32x4_extract_lane::<0>(self.0),
                u32x4_extract_lane::<1>(self.0),
                u32x4_extract_lane::<2>(self.0),
                u32x4_extract_lane::<3>(self.0),
            ]
        }
        #[inline(always)]
        pub fn eq(self, o: U4) -> U4 {
            U4(u32x4_eq(self.0, o.0))
        }
        #[inline(always)]
        pub fn and(self, o: U4) -> U4 {
            U4(v128_and(self.0, o.0))
        }
        #[inline(always)]
        pub fn or(self, o: U4) -> U4 {
            U4(v128_or(self.0, o.0))
        }
        #[inline(always)]
        pub fn not(self) -> U4 {
            U4(v128_not(self.0))
        }
        #[inline(always)]
        pub fn sub(self, o: U4) -> U4 {
            U4(u32x4_sub(self.0, o.0))
        }
        /// Lane-wise unsigned `≥`.
        #[inline(always)]
        pub fn ge(self, o: U4) -> U4 {
            U4(u32x4_ge(self.0, o.0))
        }
        /// `table[lane >> 16]` per lane. The lanes become the entries'
        /// addresses in lanes (shift, mask, add the table's: three
        /// instructions for four), so each lane is an extract and a lane
        /// load, not an extract, a shift, an add and a lane load.
        #[inline(always)]
        pub fn lookup_high16(self, table: &[u32; 1 << 16]) -> U4 {
            let at = u32x4_add(
                v128_and(u32x4_shr(self.0, 14), u32x4_splat(0x3_fffc)),
                u32x4_splat(table.as_ptr() as u32),
            );
            let p = |a: u32| a as usize as *const u32;
            // SAFETY: each address is the table's start plus 4 × (an index
            // below 1 << 16): an entry of `table`, 4 readable bytes (lane
            // loads need no alignment).
            #[allow(unsafe_code)]
            unsafe {
                let v = v128_load32_zero(p(u32x4_extract_lane::<0>(at)));
                let v = v128_load32_lane::<1>(v, p(u32x4_extract_lane::<1>(at)));
                let v = v128_load32_lane::<2>(v, p(u32x4_extract_lane::<2>(at)));
                U4(v128_load32_lane::<3>(v, p(u32x4_extract_lane::<3>(at))))
            }
        }
        /// The lanes as 16 little-endian bytes: one `v128.store` instead of
        /// four lane extracts and four stores.
        #[inline(always)]
        pub fn store_bytes(self, d: &mut [u8; 16]) {
            // SAFETY: `d` is 16 writable bytes; v128.store has no alignment
            // requirement (align=1).
            #[allow(unsafe_code)]
            unsafe {
                v128_store(d.as_mut_ptr() as *mut v128, self.0)
            }
        }
        #[inline(always)]
        pub fn shl(self, n: u32) -> U4 {
            U4(u32x4_shl(self.0, n))
        }
        #[inline(always)]
        pub fn shr(self, n: u32) -> U4 {
            U4(u32x4_shr(self.0, n))
        }
        /// Lane-wise `mask ? a : b` (mask lanes all ones or zero).
        #[inline(always)]
        pub fn select(self, a: U4, b: U4) -> U4 {
            U4(v128_bitselect(a.0, b.0, self.0))
        }
        #[inline(always)]
        pub fn select_f(self, a: F4, b: F4) -> F4 {
            F4(v128_bitselect(a.0, b.0, self.0))
        }
        /// Whether any lane is non-zero.
        #[inline(always)]
        pub fn any(self) -> bool {
            v128_any_true(self.0)
        }
        /// Bit k set when lane k's top bit is (the lanes of a mask).
        #[inline(always)]
        pub fn bitmask(self) -> u32 {
            u32x4_bitmask(self.0) as u32
        }
        /// The lanes as f32 (round to nearest).
        #[inline(always)]
        pub fn to_f32(self) -> F4 {
            F4(f32x4_convert_u32x4(self.0))
        }
        /// The lanes' bits as f32.
        #[inline(always)]
        pub fn as_f32(self) -> F4 {
            F4(self.0)
        }
        /// The 4 × 4 matrix of rows `m` transposed.
        #[inline(always)]
        pub fn transpose([a, b, c, d]: [U4; 4]) -> [U4; 4] {
            let t0 = i32x4_shuffle::<0, 4, 1, 5>(a.0, b.0);
            let t1 = i32x4_shuffle::<2, 6, 3, 7>(a.0, b.0);
            let t2 = i32x4_shuffle::<0, 4, 1, 5>(c.0, d.0);
            let t3 = i32x4_shuffle::<2, 6, 3, 7>(c.0, d.0);
            [
                U4(i32x4_shuffle::<0, 1, 4, 5>(t0, t2)),
                U4(i32x4_shuffle::<2, 3, 6, 7>(t0, t2)),
                U4(i32x4_shuffle::<0, 1, 4, 5>(t1, t3)),
                U4(i32x4_shuffle::<2, 3, 6, 7>(t1, t3)),
            ]
        }
        /// The even and the odd lanes of `a` then `b`.
        #[inline(always)]
        pub fn deinterleave(a: U4, b: U4) -> [U4; 2] {
            [
                U4(i32x4_shuffle::<0, 2, 4, 6>(a.0, b.0)),
                U4(i32x4_shuffle::<1, 3, 5, 7>(a.0, b.0)),
            ]
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod imp {
    use super::*;

    #[inline(always)]
    fn map<T: Copy, U>(a: [T; 4], f: impl Fn(T) -> U) -> [U; 4] {
        [f(a[0]), f(a[1]), f(a[2]), f(a[3])]
    }

    /// `[f(0), …, f(3)]` (std's `array::map` can stay a call: see [`each3`]).
    #[inline(always)]
    fn each<U>(f: impl Fn(usize) -> U) -> [U; 4] {
        [f(0), f(1), f(2), f(3)]
    }

    #[inline(always)]
    fn zip<T: Copy, U>(a: [T; 4], b: [T; 4], f: impl Fn(T, T) -> U) -> [U; 4] {
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }

    #[inline(always)]
    fn mask(b: bool) -> u32 {
        if b {
            u32::MAX
        } else {
            0
        }
    }

    impl F4 {
        #[inline(always)]
        pub fn load(s: &[f32; 4]) -> F4 {
            F4(*s)
        }
        #[inline(always)]
        pub fn new(a: f32, b: f32, c: f32, d: f32) -> F4 {
            F4([a, b, c, d])
        }
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn store(self, d: &mut [f32; 4]) {
            *d = self.0;
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| a + b))
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| a - b))
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| a * b))
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| a / b))
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(map(self.0, f32::sqrt))
        }
        #[inline(always)]
        pub fn store3(c: [F4; 3], planes: [&mut [f32]; 3], i: usize) {
            let n = planes[0].len().min(planes[1].len()).min(planes[2].len());
            if i < n && n - i >= 4 {
                for (c, plane) in c.into_iter().zip(planes) {
                    plane[i..i + 4].copy_from_slice(&c.0);
                }
            }
        }
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| if b < a { b } else { a }))
        }
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            F4(zip(self.0, o.0, |a, b| if a < b { b } else { a }))
        }
        #[inline(always)]
        pub fn ge(self, o: F4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a >= b)))
        }
        #[inline(always)]
        pub fn le(self, o: F4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a <= b)))
        }
        #[inline(always)]
        pub fn gt(self, o: F4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a > b)))
        }
        #[inline(always)]
        pub fn lt(self, o: F4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a < b)))
        }
        #[inline(always)]
        pub fn bits(self) -> U4 {
            U4(map(self.0, f32::to_bits))
        }
        #[inline(always)]
        pub fn lanes(self) -> [f32; 4] {
            self.0
        }
        #[inline(always)]
        pub fn from_bytes(p: [u8; 4]) -> F4 {
            F4(map(p, |b| b as f32))
        }
        #[inline(always)]
        pub fn to_bytes(self) -> [u8; 4] {
            map(self.0, |x| x as u8)
        }
        #[inline(always)]
        pub fn shuffle<const A: usize, const B: usize, const C: usize, const D: usize>(
            self,
            o: F4,
        ) -> F4 {
            let l = |k: usize| if k < 4 { self.0[k] } else { o.0[k - 4] };
            F4([l(A), l(B), l(C), l(D)])
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            F4(map(self.0, f32::abs))
        }
        #[inline(always)]
        pub fn ceil(self) -> F4 {
            F4(map(self.0, libm::ceilf))
        }
    }

    impl U4 {
        #[inline(always)]
        pub fn load(s: &[u32; 4]) -> U4 {
            U4(*s)
        }
        #[inline(always)]
        pub fn new(a: u32, b: u32, c: u32, d: u32) -> U4 {
            U4([a, b, c, d])
        }
        #[inline(always)]
        pub fn splat(x: u32) -> U4 {
            U4([x; 4])
        }
        #[inline(always)]
        pub fn from_bools(b: [bool; 4]) -> U4 {
            U4(map(b, mask))
        }
        #[inline(always)]
        pub fn store(self, d: &mut [u32; 4]) {
            *d = self.0;
        }
        #[inline(always)]
        pub fn lanes(self) -> [u32; 4] {
            self.0
        }
        #[inline(always)]
        pub fn eq(self, o: U4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a == b)))
        }
        #[inline(always)]
        pub fn and(self, o: U4) -> U4 {
            U4(zip(self.0, o.0, |a, b| a & b))
        }
        #[inline(always)]
        pub fn or(self, o: U4) -> U4 {
            U4(zip(self.0, o.0, |a, b| a | b))
        }
        #[inline(always)]
        pub fn not(self) -> U4 {
            U4(map(self.0, |a| !a))
        }
        #[inline(always)]
        pub fn sub(self, o: U4) -> U4 {
            U4(zip(self.0, o.0, u32::wrapping_sub))
        }
        #[inline(always)]
        pub fn ge(self, o: U4) -> U4 {
            U4(zip(self.0, o.0, |a, b| mask(a >= b)))
        }
        #[inline(always)]
        pub fn lookup_high16(self, table: &[u32; 1 << 16]) -> U4 {
            U4(map(self.0, |x| table[(x >> 16) as usize]))
        }
        #[inline(always)]
        pub fn store_bytes(self, d: &mut [u8; 16]) {
            for (d, v) in d.chunks_exact_mut(4).zip(self.0) {
                d.copy_from_slice(&v.to_le_bytes());
            }
        }
        #[inline(always)]
        pub fn shl(self, n: u32) -> U4 {
            U4(map(self.0, |a| a << n))
        }
        #[inline(always)]
        pub fn shr(self, n: u32) -> U4 {
            U4(map(self.0, |a| a >> n))
        }
        #[inline(always)]
        pub fn select(self, a: U4, b: U4) -> U4 {
            U4(each(|k| (a.0[k] & self.0[k]) | (b.0[k] & !self.0[k])))
        }
        #[inline(always)]
        pub fn select_f(self, a: F4, b: F4) -> F4 {
            self.select(a.bits(), b.bits()).as_f32()
        }
        #[inline(always)]
        pub fn any(self) -> bool {
            self.0.iter().any(|&a| a != 0)
        }
        #[inline(always)]
        pub fn bitmask(self) -> u32 {
            (0..4).map(|k| (self.0[k] >> 31) << k).sum()
        }
        #[inline(always)]
        pub fn to_f32(self) -> F4 {
            F4(map(self.0, |a| a as f32))
        }
        #[inline(always)]
        pub fn as_f32(self) -> F4 {
            F4(map(self.0, f32::from_bits))
        }
        #[inline(always)]
        pub fn transpose(m: [U4; 4]) -> [U4; 4] {
            each(|c| U4(each(|r| m[r].0[c])))
        }
        #[inline(always)]
        pub fn deinterleave(a: U4, b: U4) -> [U4; 2] {
            let (a, b) = (a.0, b.0);
            [U4([a[0], a[2], b[0], b[2]]), U4([a[1], a[3], b[1], b[3]])]
        }
    }
}

impl F4 {
    /// Lane `l` (0–3, a constant where it is used) in all four lanes:
    /// one shuffle.
    #[inline(always)]
    pub fn broadcast(self, l: usize) -> F4 {
        match l {
            0 => self.shuffle::<0, 0, 0, 0>(self),
            1 => self.shuffle::<1, 1, 1, 1>(self),
            2 => self.shuffle::<2, 2, 2, 2>(self),
            _ => self.shuffle::<3, 3, 3, 3>(self),
        }
    }

    #[inline(always)]
    pub fn zero() -> F4 {
        F4::splat(0.0)
    }

    /// `self` where it is positive, else −0 (−0 for NaN too: `max(0.0)`
    /// but for the sign of a zero). One `pmax` against −0: against +0,
    /// LLVM makes `0 < self ? self : 0` a compare and an `and` (+0 being
    /// all zero bits), two operations (bunny render of a cached model 500²
    /// 12.51 → 12.50 M wasm fuel, 2000² 104.87 → 104.40 M: two a chunk).
    #[inline(always)]
    pub fn pos(self) -> F4 {
        F4::splat(-0.0).max(self)
    }

    /// `1 / sqrt(self)` where `self` is positive, else 0.
    #[inline(always)]
    pub fn rsqrt_or_zero(self) -> F4 {
        self.gt(F4::zero())
            .select_f(F4::splat(1.0).div(self.sqrt()), F4::zero())
    }
}

/// The dot product of two lane vectors, `x·x + y·y + z·z` in glam's order.
#[inline(always)]
pub fn dot(a: [F4; 3], b: [F4; 3]) -> F4 {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// Lane vectors scaled to unit length (zero stays zero), like `lighting::unit`.
#[inline(always)]
pub fn unit(v: [F4; 3]) -> [F4; 3] {
    let inv = dot(v, v).rsqrt_or_zero();
    [v[0].mul(inv), v[1].mul(inv), v[2].mul(inv)]
}

/// `[f(0), f(1), f(2)]`: the three components of a lane vector. std's
/// `array::map` is a call natively where the closure is large (the
/// lighting's sums, two a chunk: 3.99 M of the default bunny's 49.3 M
/// native instructions went to it, with `U4::select`'s).
#[inline(always)]
pub fn each3<T>(f: impl Fn(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// A vector in every lane.
#[inline(always)]
pub fn splat3(v: [f32; 3]) -> [F4; 3] {
    [F4::splat(v[0]), F4::splat(v[1]), F4::splat(v[2])]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_keep_the_first_operand_on_nan_and_ties() {
        let a = F4::load(&[f32::NAN, 2.0, -0.0, 5.0]);
        let b = F4::splat(0.0);
        let lo = a.min(b).lanes();
        let hi = a.max(b).lanes();
        assert!(lo[0].is_nan() && hi[0].is_nan());
        assert_eq!((lo[1], hi[1]), (0.0, 2.0));
        assert_eq!(lo[2].to_bits(), (-0.0f32).to_bits());
        assert_eq!((lo[3], hi[3]), (0.0, 5.0));
    }

    #[test]
    fn masks_select_and_count() {
        let m = F4::load(&[1.0, 5.0, 3.0, 0.0]).ge(F4::splat(3.0));
        assert_eq!(m.bitmask(), 0b0110);
        assert!(m.any() && !m.and(m.not()).any());
        let s = m.select(U4::splat(7), U4::new(1, 2, 3, 4)).lanes();
        assert_eq!(s, [1, 7, 7, 4]);
        assert_eq!(U4::splat(3).sub(m).lanes(), [3, 4, 4, 3]);
        assert_eq!(
            U4::new(1, 2, 3, u32::MAX).to_f32().lanes(),
            [1.0, 2.0, 3.0, 4294967296.0]
        );
    }

    #[test]
    fn bytes_convert_both_ways_as_scalars_do() {
        assert_eq!(
            F4::from_bytes([0, 7, 128, 255]).lanes(),
            [0.0, 7.0, 128.0, 255.0]
        );
        let xs = [
            -3.0, -0.5, 0.0, 0.49, 0.5, 1.99, 127.5, 254.9, 255.0, 255.5, 256.0, 300.0, 32767.0,
        ];
        for x in xs.into_iter().chain([f32::NAN, f32::NEG_INFINITY]) {
            let got = F4::new(x, 1.0, x, 2.0).to_bytes();
            assert_eq!(got, [x as u8, 1, x as u8, 2], "{x}");
        }
        let a = F4::new(1.0, 2.0, 3.0, 4.0);
        let b = F4::new(5.0, 6.0, 7.0, 8.0);
        assert_eq!(a.shuffle::<3, 3, 0, 4>(b).lanes(), [4.0, 4.0, 1.0, 5.0]);
        assert_eq!(a.shuffle::<7, 6, 5, 1>(b).lanes(), [8.0, 7.0, 6.0, 2.0]);
        assert_eq!(
            F4::new(-1.0, 0.0, -0.0, 2.0).abs().bits().lanes(),
            [1f32, 0.0, 0.0, 2.0].map(f32::to_bits)
        );
    }

    #[test]
    fn lanes_compute_what_scalars_do() {
        let a = F4::new(1.0, -2.0, 0.0, 9.0);
        let b = F4::new(3.0, 0.5, -1.0, 2.0);
        assert_eq!(a.add(b).lanes(), [4.0, -1.5, -1.0, 11.0]);
        assert_eq!(a.mul(b).lanes(), [3.0, -1.0, -0.0, 18.0]);
        assert_eq!(a.div(b).lanes(), [1.0 / 3.0, -4.0, -0.0, 4.5]);
        assert_eq!(a.pos().lanes(), [1.0, 0.0, 0.0, 9.0]);
        let c = F4::new(0.25, -0.75, 2.0, 3.0000002).ceil().lanes();
        assert_eq!(c.map(f32::to_bits), [1.0, -0.0, 2.0, 4.0].map(f32::to_bits));
        // NaN, zeros and negatives give −0 (`max(0.0)` gives +0).
        let odd = F4::new(f32::NAN, 0.0, f32::INFINITY, f32::NEG_INFINITY).pos();
        assert_eq!(
            odd.lanes().map(f32::to_bits),
            [-0.0, -0.0, f32::INFINITY, -0.0].map(f32::to_bits)
        );
        assert_eq!(a.rsqrt_or_zero().lanes(), [1.0, 0.0, 0.0, 1.0 / 3.0]);
        assert_eq!(a.gt(b).select_f(a, b).lanes(), [3.0, 0.5, 0.0, 9.0]);
        let none = U4::new(u32::MAX, 0, u32::MAX, 5).eq(U4::splat(u32::MAX));
        assert_eq!(none.not().bitmask(), 0b1010);
        let (mut x, mut y, mut z) = ([0.0f32; 6], [0.0f32; 6], [0.0f32; 7]);
        let five = F4::new(5.0, 6.0, 7.0, 8.0);
        F4::store3([five, a, b], [&mut x, &mut y, &mut z], 1);
        assert_eq!(x, [0.0, 5.0, 6.0, 7.0, 8.0, 0.0]);
        assert_eq!(y, [0.0, 1.0, -2.0, 0.0, 9.0, 0.0]);
        assert_eq!(z, [0.0, 3.0, 0.5, -1.0, 2.0, 0.0, 0.0]);
        // Past the shortest plane's end: nothing is written anywhere.
        let before = (x, y, z);
        F4::store3([b; 3], [&mut x, &mut y, &mut z], 3);
        F4::store3([b; 3], [&mut x, &mut y, &mut z], usize::MAX - 1);
        assert_eq!((x, y, z), before);
        let u = unit([F4::splat(3.0), F4::splat(0.0), F4::new(4.0, 0.0, 4.0, 4.0)]);
        assert_eq!(u[0].lanes(), [0.6, 1.0, 0.6, 0.6]);
        assert_eq!(u[2].lanes(), [0.8, 0.0, 0.8, 0.8]);
    }
}
