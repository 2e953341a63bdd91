//! Lanes: four `f32` values side by side (`F4`) and a mask over them (`M4`),
//! for the shade pass's four-samples-at-once loop. In the plugin each
//! operation is one v128 instruction (one unit of wasmi fuel for four
//! lanes); natively a `[f32; 4]` worked lane by lane. Both do the same IEEE
//! operations in the same order (no fused multiply-add), so native and
//! wasm give the same bits.

#[cfg(target_arch = "wasm32")]
mod imp {
    use core::arch::wasm32::*;

    /// Four `f32` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F4(v128);

    /// Four lane masks (all bits set or clear).
    #[derive(Clone, Copy, Debug)]
    pub struct M4(v128);

    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4(f32x4_splat(x))
        }
        #[inline(always)]
        pub fn new(a: [f32; 4]) -> F4 {
            F4(f32x4(a[0], a[1], a[2], a[3]))
        }
        /// The four values at `s[i..i + 4]`.
        #[inline(always)]
        pub fn load(s: &[f32], i: usize) -> F4 {
            let a: &[f32; 4] = s[i..i + 4].try_into().unwrap_or(&[0.0; 4]);
            // SAFETY: `a` is 16 readable bytes; v128.load has no alignment
            // requirement (align=1). One load for four lanes instead of four
            // loads and three lane inserts.
            #[allow(unsafe_code)]
            F4(unsafe { v128_load(a.as_ptr() as *const v128) })
        }
        /// Writes the lanes where `m` is set into `s[i..i + 4]`.
        #[inline(always)]
        pub fn store_where(self, m: M4, s: &mut [f32], i: usize) {
            if let Ok(a) = <&mut [f32; 4]>::try_from(&mut s[i..i + 4]) {
                let p = a.as_mut_ptr() as *mut v128;
                // SAFETY: `a` is 16 readable and writable bytes; v128
                // loads and stores need no alignment.
                #[allow(unsafe_code)]
                unsafe {
                    v128_store(p, v128_bitselect(self.0, v128_load(p), m.0))
                }
            }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            [
                f32x4_extract_lane::<0>(self.0),
                f32x4_extract_lane::<1>(self.0),
                f32x4_extract_lane::<2>(self.0),
                f32x4_extract_lane::<3>(self.0),
            ]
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
        /// `self > o` per lane (false for NaN).
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            M4(f32x4_gt(self.0, o.0))
        }
        /// `self < o` per lane (false for NaN).
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            M4(f32x4_lt(self.0, o.0))
        }
        /// `self` where `m` is set, `other` elsewhere.
        #[inline(always)]
        pub fn select(m: M4, a: F4, b: F4) -> F4 {
            F4(v128_bitselect(a.0, b.0, m.0))
        }
    }

    impl M4 {
        /// The lanes of `ids[i..i + 4]` that are not `none`.
        #[inline(always)]
        pub fn ne(ids: &[u32], i: usize, none: u32) -> M4 {
            let a: &[u32; 4] = ids[i..i + 4].try_into().unwrap_or(&[0; 4]);
            // SAFETY: as `F4::load`.
            #[allow(unsafe_code)]
            let v = unsafe { v128_load(a.as_ptr() as *const v128) };
            M4(i32x4_ne(v, u32x4_splat(none)))
        }
        #[inline(always)]
        pub fn from_bools(b: [bool; 4]) -> M4 {
            let m = |x: bool| if x { -1 } else { 0 };
            M4(i32x4(m(b[0]), m(b[1]), m(b[2]), m(b[3])))
        }
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            M4(v128_and(self.0, o.0))
        }
        #[inline(always)]
        pub fn to_bools(self) -> [bool; 4] {
            [
                i32x4_extract_lane::<0>(self.0) != 0,
                i32x4_extract_lane::<1>(self.0) != 0,
                i32x4_extract_lane::<2>(self.0) != 0,
                i32x4_extract_lane::<3>(self.0) != 0,
            ]
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod imp {
    /// Four `f32` lanes.
    #[derive(Clone, Copy, Debug)]
    pub struct F4([f32; 4]);

    /// Four lane masks.
    #[derive(Clone, Copy, Debug)]
    pub struct M4([bool; 4]);

    #[inline(always)]
    fn lanes<U>(f: impl Fn(usize) -> U) -> [U; 4] {
        [f(0), f(1), f(2), f(3)]
    }

    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn new(a: [f32; 4]) -> F4 {
            F4(a)
        }
        /// The four values at `s[i..i + 4]`.
        #[inline(always)]
        pub fn load(s: &[f32], i: usize) -> F4 {
            F4(s[i..i + 4].try_into().unwrap_or([0.0; 4]))
        }
        /// Writes the lanes where `m` is set into `s[i..i + 4]`.
        #[inline(always)]
        pub fn store_where(self, m: M4, s: &mut [f32], i: usize) {
            for (k, o) in s[i..i + 4].iter_mut().enumerate() {
                if m.0[k] {
                    *o = self.0[k];
                }
            }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f32; 4] {
            self.0
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            F4(lanes(|i| self.0[i] + o.0[i]))
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            F4(lanes(|i| self.0[i] - o.0[i]))
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            F4(lanes(|i| self.0[i] * o.0[i]))
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            F4(lanes(|i| self.0[i] / o.0[i]))
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(lanes(|i| self.0[i].sqrt()))
        }
        /// `self > o` per lane (false for NaN).
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            M4(lanes(|i| self.0[i] > o.0[i]))
        }
        /// `self < o` per lane (false for NaN).
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            M4(lanes(|i| self.0[i] < o.0[i]))
        }
        /// `a` where `m` is set, `b` elsewhere.
        #[inline(always)]
        pub fn select(m: M4, a: F4, b: F4) -> F4 {
            F4(lanes(|i| if m.0[i] { a.0[i] } else { b.0[i] }))
        }
    }

    impl M4 {
        /// The lanes of `ids[i..i + 4]` that are not `none`.
        #[inline(always)]
        pub fn ne(ids: &[u32], i: usize, none: u32) -> M4 {
            let a = &ids[i..i + 4];
            M4(lanes(|k| a[k] != none))
        }
        #[inline(always)]
        pub fn from_bools(b: [bool; 4]) -> M4 {
            M4(b)
        }
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            M4(lanes(|i| self.0[i] && o.0[i]))
        }
        #[inline(always)]
        pub fn to_bools(self) -> [bool; 4] {
            self.0
        }
    }
}

pub use imp::{F4, M4};

impl M4 {
    /// The first `n` lanes (all four from 4 on).
    #[inline(always)]
    pub fn first(n: usize) -> M4 {
        F4::new([0.0, 1.0, 2.0, 3.0]).lt(F4::splat(n as f32))
    }
}

impl F4 {
    #[inline(always)]
    pub fn zero() -> F4 {
        F4::splat(0.0)
    }

    /// `self` where it is positive, else 0 (0 for NaN, like `max(0.0)`).
    #[inline(always)]
    pub fn pos(self) -> F4 {
        F4::select(self.gt(F4::zero()), self, F4::zero())
    }

    /// `1 / sqrt(self)` where `self` is positive, else 0.
    #[inline(always)]
    pub fn rsqrt_or_zero(self) -> F4 {
        F4::select(
            self.gt(F4::zero()),
            F4::splat(1.0).div(self.sqrt()),
            F4::zero(),
        )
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

/// A vector in every lane.
#[inline(always)]
pub fn splat3(v: [f32; 3]) -> [F4; 3] {
    [F4::splat(v[0]), F4::splat(v[1]), F4::splat(v[2])]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_what_scalars_do() {
        let a = F4::new([1.0, -2.0, 0.0, 9.0]);
        let b = F4::new([3.0, 0.5, -1.0, 2.0]);
        assert_eq!(a.add(b).to_array(), [4.0, -1.5, -1.0, 11.0]);
        assert_eq!(a.mul(b).to_array(), [3.0, -1.0, -0.0, 18.0]);
        assert_eq!(a.div(b).to_array(), [1.0 / 3.0, -4.0, -0.0, 4.5]);
        assert_eq!(a.pos().to_array(), [1.0, 0.0, 0.0, 9.0]);
        assert_eq!(a.rsqrt_or_zero().to_array(), [1.0, 0.0, 0.0, 1.0 / 3.0]);
        assert_eq!(F4::select(a.gt(b), a, b).to_array(), [3.0, 0.5, 0.0, 9.0]);
        let ids = [7, u32::MAX, 0, u32::MAX, 5];
        assert_eq!(
            M4::ne(&ids, 1, u32::MAX).to_bools(),
            [false, true, false, true]
        );
        let mut out = [0.0f32; 6];
        a.store_where(M4::from_bools([true, false, true, true]), &mut out, 1);
        assert_eq!(out, [0.0, 1.0, 0.0, 0.0, 9.0, 0.0]);
        let u = unit([
            F4::splat(3.0),
            F4::splat(0.0),
            F4::new([4.0, 0.0, 4.0, 4.0]),
        ]);
        assert_eq!(u[0].to_array(), [0.6, 1.0, 0.6, 0.6]);
        assert_eq!(u[2].to_array(), [0.8, 0.0, 0.8, 0.8]);
    }
}
