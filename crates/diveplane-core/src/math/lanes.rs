//! Arithmetic over several runs at once: [`F64x4`] holds one `f64` of each of four runs, so
//! that the Eq. (1) plant and the Eq. (56) law evaluate four plants in one pass (packed SIMD
//! where the target has it). Every operation is the lane-wise IEEE operation, in the order the
//! scalar code writes it, so each lane gets exactly the bits of a scalar evaluation.
//!
//! [`Arith`] is the arithmetic the plant's rows need (`f64`, the dual numbers and `F64x4`);
//! [`Lanes`] adds what a law needs to look at each lane (`f64` as one lane, and `F64x4`).

use core::ops::{Add, Div, Mul, Neg, Sub};

/// The operations the plant's rows are written in (`f64`, the duals of [`super::dual`], `F64x4`).
pub trait Arith:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// The constant `v` in every lane (zero derivative part for duals).
    fn splat(v: f64) -> Self;
}

/// Values of several runs side by side: `f64` (one run) and [`F64x4`].
pub trait Lanes: Arith + Sub<f64, Output = Self> {
    /// How many runs.
    const COUNT: usize;
    /// Lane `i` (`i < COUNT`).
    fn lane(&self, i: usize) -> f64;
    /// The lanes `f(0), f(1), ...`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// `f` applied to each lane (a scalar function such as `sat`).
    #[inline(always)]
    fn map(self, mut f: impl FnMut(f64) -> f64) -> Self {
        Self::from_fn(|i| f(self.lane(i)))
    }
    /// `libm::sincos` of each lane, to its bits (packed for `F64x4`: [`super::libm_lanes`]).
    fn libm_sin_cos(self) -> (Self, Self);
    /// `libm::exp` of each lane, to its bits (packed for `F64x4`: [`super::libm_lanes`]).
    fn libm_exp(self) -> Self;
}

impl Lanes for f64 {
    const COUNT: usize = 1;
    #[inline(always)]
    fn lane(&self, _: usize) -> f64 {
        *self
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn libm_sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn libm_exp(self) -> Self {
        libm::exp(self)
    }
}

/// The lane count of [`F64x4`].
pub const LANES: usize = 4;

/// Four `f64` lanes (32-byte aligned, one AVX register, two SSE2 ones).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

/// The lane-wise operations: one AVX register where the build targets AVX
/// (`RUSTFLAGS="-C target-cpu=native"` on a CPU that has it), else two SSE2 registers on
/// x86_64 (where SSE2 is always there; LLVM does not pack the array form by itself), the
/// array elsewhere. The same IEEE operation per lane in every case, so the same bits.
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
mod packed {
    use super::F64x4;
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_div_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd,
        _mm256_sub_pd,
    };

    #[inline(always)]
    fn load(v: &F64x4) -> __m256d {
        // SAFETY: the build enables AVX; the load reads the array's four f64.
        unsafe { _mm256_loadu_pd(v.0.as_ptr()) }
    }

    #[inline(always)]
    fn store(v: __m256d) -> F64x4 {
        let mut out = F64x4([0.0; 4]);
        // SAFETY: as in `load`; the store writes the four f64 of `out`.
        unsafe { _mm256_storeu_pd(out.0.as_mut_ptr(), v) };
        out
    }

    macro_rules! packed_op {
        ($name:ident, $intr:ident) => {
            #[inline(always)]
            pub(super) fn $name(a: F64x4, b: F64x4) -> F64x4 {
                // SAFETY: the build enables AVX.
                store(unsafe { $intr(load(&a), load(&b)) })
            }
        };
    }
    packed_op!(add, _mm256_add_pd);
    packed_op!(sub, _mm256_sub_pd);
    packed_op!(mul, _mm256_mul_pd);
    packed_op!(div, _mm256_div_pd);

    #[inline(always)]
    pub(super) fn broadcast(v: f64) -> F64x4 {
        // SAFETY: the build enables AVX.
        store(unsafe { _mm256_set1_pd(v) })
    }
}

#[cfg(all(target_arch = "x86_64", not(target_feature = "avx")))]
mod packed {
    use super::F64x4;
    use core::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_div_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd,
    };

    #[inline(always)]
    fn halves(v: &F64x4) -> (__m128d, __m128d) {
        // SAFETY: SSE2 is part of x86_64; the loads read the array's four f64 in two pairs.
        unsafe { (_mm_loadu_pd(v.0.as_ptr()), _mm_loadu_pd(v.0.as_ptr().add(2))) }
    }

    #[inline(always)]
    fn join((lo, hi): (__m128d, __m128d)) -> F64x4 {
        let mut out = F64x4([0.0; 4]);
        // SAFETY: as in `halves`; the stores write the four f64 of `out`.
        unsafe {
            _mm_storeu_pd(out.0.as_mut_ptr(), lo);
            _mm_storeu_pd(out.0.as_mut_ptr().add(2), hi);
        }
        out
    }

    #[inline(always)]
    fn splat(v: f64) -> (__m128d, __m128d) {
        // SAFETY: SSE2 is part of x86_64.
        let s = unsafe { _mm_set1_pd(v) };
        (s, s)
    }

    macro_rules! packed_op {
        ($name:ident, $intr:ident) => {
            #[inline(always)]
            pub(super) fn $name(a: F64x4, b: F64x4) -> F64x4 {
                let ((a0, a1), (b0, b1)) = (halves(&a), halves(&b));
                // SAFETY: SSE2 is part of x86_64.
                join(unsafe { ($intr(a0, b0), $intr(a1, b1)) })
            }
        };
    }
    packed_op!(add, _mm_add_pd);
    packed_op!(sub, _mm_sub_pd);
    packed_op!(mul, _mm_mul_pd);
    packed_op!(div, _mm_div_pd);

    #[inline(always)]
    pub(super) fn broadcast(v: f64) -> F64x4 {
        join(splat(v))
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod packed {
    use super::F64x4;
    macro_rules! array_op {
        ($name:ident, $op:tt) => {
            #[inline(always)]
            pub(super) fn $name(a: F64x4, b: F64x4) -> F64x4 {
                let (a, b) = (a.0, b.0);
                F64x4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        };
    }
    array_op!(add, +);
    array_op!(sub, -);
    array_op!(mul, *);
    array_op!(div, /);

    #[inline(always)]
    pub(super) fn broadcast(v: f64) -> F64x4 {
        F64x4([v; 4])
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident) => {
        impl $trait for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, o: F64x4) -> F64x4 {
                packed::$method(self, o)
            }
        }
        impl $trait<f64> for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, o: f64) -> F64x4 {
                packed::$method(self, packed::broadcast(o))
            }
        }
        impl $trait<F64x4> for f64 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, o: F64x4) -> F64x4 {
                packed::$method(packed::broadcast(self), o)
            }
        }
    };
}

lane_op!(Add, add);
lane_op!(Sub, sub);
lane_op!(Mul, mul);
lane_op!(Div, div);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        let a = self.0;
        F64x4([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl Arith for F64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        packed::broadcast(v)
    }
}

impl Lanes for F64x4 {
    const COUNT: usize = LANES;
    #[inline(always)]
    fn lane(&self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x4(core::array::from_fn(f))
    }
    #[inline(always)]
    fn libm_sin_cos(self) -> (Self, Self) {
        super::libm_lanes::sin_cos(self)
    }
    #[inline(always)]
    fn libm_exp(self) -> Self {
        super::libm_lanes::exp(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_scalar_operations() {
        let a = F64x4([1.5, -2.25, 1e-300, 3.0]);
        let b = F64x4([0.1, 7.0, 1e300, -0.0]);
        let s = 0.3;
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            assert_eq!((a + b).0[i].to_bits(), (x + y).to_bits());
            assert_eq!((a - b).0[i].to_bits(), (x - y).to_bits());
            assert_eq!((a * b).0[i].to_bits(), (x * y).to_bits());
            assert_eq!((a / b).0[i].to_bits(), (x / y).to_bits());
            assert_eq!((-a).0[i].to_bits(), (-x).to_bits());
            assert_eq!((a * s).0[i].to_bits(), (x * s).to_bits());
            assert_eq!((s - a).0[i].to_bits(), (s - x).to_bits());
            assert_eq!(a.map(|v| v.clamp(-1.0, 1.0)).lane(i).to_bits(), x.clamp(-1.0, 1.0).to_bits());
        }
    }
}
