//! libm's `sincos` and `exp` for four lanes at once, with libm's bits in every lane: the sine
//! and cosine of theta in the plant of Eq. (1/5) and the Section C wave of Eq. (2) (its
//! `sin(omega t)` and depth decay `e^{-k z}`) in the sweep lanes.
//!
//! These are the FreeBSD msun algorithms that the `libm` crate ports, written again on
//! [`F64x4`] so that the polynomials and the argument reduction run packed. Each lane's
//! argument class is checked first; a lane outside the classes written here is handed to
//! `libm` itself: tiny, huge or not finite; just past one of libm's high-word thresholds
//! below 9 pi/4; a remainder after the first reduction round below 2^-16 of the argument
//! (where libm may take a second round); and a lane at or below pi/4 in a batch that needs
//! the reduction. The tests hold each lane to libm's bits.

use super::lanes::{Arith, F64x4, LANES};

// k_sin and k_cos: fdlibm's minimax polynomials on [-pi/4, pi/4]. Every constant is given
// by its bits, as fdlibm gives it.
const S1: f64 = f64::from_bits(0xbfc55555_55555549); // -1.666667e-01
const S2: f64 = f64::from_bits(0x3f811111_1110f8a6); // 8.333333e-03
const S3: f64 = f64::from_bits(0xbf2a01a0_19c161d5); // -1.984127e-04
const S4: f64 = f64::from_bits(0x3ec71de3_57b1fe7d); // 2.755731e-06
const S5: f64 = f64::from_bits(0xbe5ae5e6_8a2b9ceb); // -2.505076e-08
const S6: f64 = f64::from_bits(0x3de5d93a_5acfd57c); // 1.589691e-10
const C1: f64 = f64::from_bits(0x3fa55555_5555554c); // 4.166667e-02
const C2: f64 = f64::from_bits(0xbf56c16c_16c15177); // -1.388889e-03
const C3: f64 = f64::from_bits(0x3efa01a0_19cb1590); // 2.480159e-05
const C4: f64 = f64::from_bits(0xbe927e4f_809c52ad); // -2.755731e-07
const C5: f64 = f64::from_bits(0x3e21ee9e_bdb4b1c4); // 2.087572e-09
const C6: f64 = f64::from_bits(0xbda8fae9_be8838d4); // -1.135965e-11

// rem_pio2: pi/2 in two parts (the first with 33 bits, so that n * PIO2_1 is exact).
const TO_INT: f64 = 1.5 / f64::EPSILON;
const INV_PIO2: f64 = f64::from_bits(0x3fe45f30_6dc9c883); // 6.366198e-01
const PIO2_1: f64 = f64::from_bits(0x3ff921fb_54400000); // 1.570796e+00
const PIO2_1T: f64 = f64::from_bits(0x3dd0b461_1a626331); // 6.077101e-11

// exp: ln 2 in two parts and the rational approximation's coefficients.
const LN2HI: f64 = f64::from_bits(0x3fe62e42_fee00000); // 6.931472e-01
const LN2LO: f64 = f64::from_bits(0x3dea39ef_35793c76); // 1.908215e-10
const INVLN2: f64 = f64::from_bits(0x3ff71547_652b82fe); // 1.442695e+00
const P1: f64 = f64::from_bits(0x3fc55555_5555553e); // 1.666667e-01
const P2: f64 = f64::from_bits(0xbf66c16c_16bebd93); // -2.777778e-03
const P3: f64 = f64::from_bits(0x3f11566a_af25de2c); // 6.613756e-05
const P4: f64 = f64::from_bits(0xbebbbd41_c5d26bf1); // -1.653390e-06
const P5: f64 = f64::from_bits(0x3e663769_72bea4d0); // 4.138137e-08

/// The high word of `|x|`, which libm's branches compare.
#[inline(always)]
fn high_word(x: f64) -> u32 {
    (x.to_bits() >> 32) as u32 & 0x7fff_ffff
}

/// libm's `k_sin(x, y, iy)`: `iy` false for an unreduced argument (`y` is 0).
#[inline(always)]
fn k_sin(x: F64x4, y: F64x4, reduced: bool) -> F64x4 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    if reduced {
        x - ((z * (0.5 * y - v * r) - y) - v * S1)
    } else {
        x + v * (S1 + z * r)
    }
}

/// libm's `k_cos(x, y)`.
#[inline(always)]
fn k_cos(x: F64x4, y: F64x4) -> F64x4 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Whether libm reduces `x` (high word `ix`) by exactly the first round of its medium case,
/// to `n` quarter turns with a remainder `y0`.
#[inline(always)]
fn first_round_is_libms(x: f64, ix: u32, n: i32, y0: f64) -> bool {
    // Not reduced at all, or libm's large case (which also takes inf and NaN).
    if ix <= 0x3fe9_21fb || ix >= 0x4139_21fb {
        return false;
    }
    // A remainder 2^16 times smaller than x: libm goes on to a second round.
    let ex = (ix >> 20) as i32;
    let ey = ((y0.to_bits() >> 52) & 0x7ff) as i32;
    if ex - ey > 16 {
        return false;
    }
    // Below 9 pi/4 libm subtracts the multiple of pi/2 its high-word thresholds pick, which
    // can differ from the rounded one just past each threshold.
    if ix <= 0x401c_463b {
        let k = [0x4002_d97c, 0x400f_6a7a, 0x4015_fdbc].iter().take_while(|&&edge| ix > edge).count() as i32 + 1;
        return n == if x < 0.0 { -k } else { k };
    }
    true
}

/// The first round of rem_pio2's medium case in every lane: `x = n pi/2 + y0 + y1`.
#[inline(always)]
fn first_round(x: F64x4) -> (F64x4, F64x4, F64x4) {
    let f_n = (x * INV_PIO2 + TO_INT) - TO_INT;
    let r = x - f_n * PIO2_1;
    let w = f_n * PIO2_1T;
    let y0 = r - w;
    (f_n, y0, (r - y0) - w)
}

/// `libm::sincos` of every lane.
#[inline]
pub fn sin_cos(x: F64x4) -> (F64x4, F64x4) {
    let ix = x.0.map(high_word);
    // |x| <= pi/4 and not tiny in every lane (theta): no reduction.
    if ix.iter().all(|i| (0x3e46_a09e..=0x3fe9_21fb).contains(i)) {
        let zero = F64x4::splat(0.0);
        return (k_sin(x, zero, false), k_cos(x, zero));
    }
    let (f_n, y0, y1) = first_round(x);
    let (s, c) = (k_sin(y0, y1, true), k_cos(y0, y1));
    let (mut sin, mut cos) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..LANES {
        let n = f_n.0[i] as i32;
        (sin[i], cos[i]) = if first_round_is_libms(x.0[i], ix[i], n, y0.0[i]) {
            let (s, c) = (s.0[i], c.0[i]);
            match n & 3 {
                0 => (s, c),
                1 => (c, -s),
                2 => (-s, -c),
                _ => (-c, s),
            }
        } else {
            libm::sincos(x.0[i])
        };
    }
    (F64x4(sin), F64x4(cos))
}

/// The reduction's multiple of ln 2 for `exp(x)`, as libm chooses it; `None` where libm
/// takes another branch (|x| >= 708.39, where exp over- or underflows, |x| <= 2^-28, NaN).
#[inline(always)]
fn exp_multiple(x: f64) -> Option<i32> {
    let hx = high_word(x);
    if !(0x3e30_0001..0x4086_232b).contains(&hx) {
        return None;
    }
    let negative = x.is_sign_negative();
    Some(if hx >= 0x3ff0_a2b2 {
        (INVLN2 * x + if negative { -0.5 } else { 0.5 }) as i32
    } else if hx > 0x3fd6_2e42 {
        if negative {
            -1
        } else {
            1
        }
    } else {
        0
    })
}

/// `libm::exp` of every lane.
#[inline]
pub fn exp(x: F64x4) -> F64x4 {
    let k = x.0.map(exp_multiple);
    let kf = F64x4(k.map(|k| k.unwrap_or(0) as f64));
    // With k = 0 these are libm's hi = x, lo = 0 to the bit.
    let hi = x - kf * LN2HI;
    let lo = kf * LN2LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 + (r * c / (2.0 - c) - lo + hi);
    F64x4(core::array::from_fn(|i| match k[i] {
        None => libm::exp(x.0[i]),
        Some(0) => y.0[i],
        // libm's scalbn for |k| <= 1022: one exact multiplication by 2^k.
        Some(k) => y.0[i] * f64::from_bits(((0x3ff + k) as u64) << 52),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::lanes::Lanes;

    /// A xorshift stream of f64 in [lo, hi).
    fn uniform(seed: u64, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
        let mut s = seed;
        core::iter::from_fn(move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            Some(lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64))
        })
    }

    fn check(values: &[f64]) {
        for chunk in values.chunks(LANES) {
            let x = F64x4::from_fn(|i| chunk[i % chunk.len()]);
            let (s, c) = sin_cos(x);
            let e = exp(x);
            for i in 0..LANES {
                let (ws, wc) = libm::sincos(x.0[i]);
                let v = x.0[i];
                assert_eq!(s.0[i].to_bits(), ws.to_bits(), "sin {v:e} ({:#x})", v.to_bits());
                assert_eq!(c.0[i].to_bits(), wc.to_bits(), "cos {v:e} ({:#x})", v.to_bits());
                assert_eq!(e.0[i].to_bits(), libm::exp(v).to_bits(), "exp {v:e} ({:#x})", v.to_bits());
            }
        }
    }

    #[test]
    fn every_lane_has_libms_bits_over_the_ranges_the_loop_uses() {
        // theta, the wave's phase (omega t up to a few hundred radians) and its decay exponent,
        // both signs, and the same mixed across lanes.
        for (seed, lo, hi) in [(1, -0.8, 0.8), (2, -400.0, 400.0), (3, -30.0, 30.0), (4, -1e6, 1e6), (5, -1e-6, 1e-6)] {
            check(&uniform(seed, lo, hi).take(40_000).collect::<Vec<_>>());
        }
        let mixed: Vec<f64> =
            uniform(6, -0.8, 0.8).zip(uniform(7, -400.0, 400.0)).take(20_000).flat_map(|(a, b)| [a, b]).collect();
        check(&mixed);
    }

    #[test]
    fn the_packed_paths_take_nearly_every_argument_of_those_ranges() {
        // Else the tests above would only compare libm with itself. (A batch with one angle
        // past pi/4 among small ones reduces them all, so its small ones take libm; a remainder
        // 2^16 times smaller than x, about 0.5 % of the wave's phases here, too.)
        let packed_share = |lo: f64, hi: f64| {
            let xs: Vec<f64> = uniform(8, lo, hi).take(40_000).collect();
            let (mut trig, mut exps) = (0, 0);
            for c in xs.chunks(LANES) {
                let x = F64x4::from_fn(|i| c[i]);
                let (f_n, y0, _) = first_round(x);
                let ix = x.0.map(high_word);
                let small = ix.iter().all(|i| (0x3e46_a09e..=0x3fe9_21fb).contains(i));
                for i in 0..LANES {
                    trig += usize::from(small || first_round_is_libms(c[i], ix[i], f_n.0[i] as i32, y0.0[i]));
                    exps += usize::from(exp_multiple(c[i]).is_some());
                }
            }
            (trig as f64 / xs.len() as f64, exps as f64 / xs.len() as f64)
        };
        // theta, the wave's phase omega t (past pi/4 once t > 0), the decay's exponent.
        for (lo, hi) in [(-0.7, 0.7), (1.0, 400.0), (-400.0, -1.0)] {
            let (trig, _) = packed_share(lo, hi);
            assert!(trig > 0.99, "sin_cos on [{lo}, {hi}]: {trig}");
        }
        let (_, exps) = packed_share(-30.0, 30.0);
        assert!(exps > 0.999, "exp on [-30, 30]: {exps}");
    }

    #[test]
    fn every_lane_has_libms_bits_at_the_branch_points() {
        // Each of libm's high-word thresholds and near-multiples of pi/2, a few ulps either
        // side; zeros, tiny, huge and non-finite arguments; exp's over- and underflow edges.
        let mut values = vec![0.0, -0.0, 1e-300, -1e-300, 5e-324, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        values.extend([709.78, 709.79, -708.39, -745.13, -745.14, 1e300, -1e300, 2f64.powi(-28), 0.3465, 1.0397]);
        let words = [
            0x3e30_0000u32,
            0x3e46_a09e,
            0x3fd6_2e42,
            0x3fe9_21fb,
            0x3ff0_a2b2,
            0x3ff9_21fb,
            0x4002_d97c,
            0x4009_21fb,
            0x400f_6a7a,
            0x4012_d97c,
            0x4015_fdbc,
            0x4019_21fb,
            0x401c_463b,
            0x4086_232b,
            0x4139_21fb,
        ];
        for w in words {
            for low in [0u64, 1, 0x5444_2d18, 0x8000_0000, 0xffff_ffff] {
                let v = f64::from_bits((u64::from(w) << 32) | low);
                values.extend([v, -v]);
            }
        }
        for k in 1..200 {
            let m = k as f64 * core::f64::consts::FRAC_PI_2;
            for d in -3i64..=3 {
                let v = f64::from_bits((m.to_bits() as i64 + d) as u64);
                values.extend([v, -v]);
            }
        }
        check(&values);
    }
}
