//! One Dormand-Prince 5(4) attempt in every lane (its stages through the loop's right-hand
//! side, the Eq. (1/5) plant and the Eq. (56) law), with the tableau of Hairer's DOPRI5
//! (`integrator::dopri5`) and its sums taken in the scalar stepper's order, so that each lane
//! gets the bits of a run alone; and the lane's error norm for the step-size control.

use super::{LaneLaw, Runner, States, N};
use crate::sim::integrator::dopri5::{
    A21, A31, A32, A41, A42, A43, A51, A52, A53, A54, A61, A62, A63, A64, A65, B1, B3, B4, B5, B6, C2, C3, C4, C5, D1,
    D3, D4, D5, D6, D7, E1, E3, E4, E5, E6, E7,
};
use crate::sim::integrator::Tolerances;
use diveplane_core::math::lanes::{Lanes, LANES};

// The tableau of `integrator::dopri5` (Hairer's DOPRI5), by stage.
const A3: [f64; 2] = [A31, A32];
const A4: [f64; 3] = [A41, A42, A43];
const A5: [f64; 4] = [A51, A52, A53, A54];
const A6: [f64; 5] = [A61, A62, A63, A64, A65];
const B: [f64; 5] = [B1, B3, B4, B5, B6];
const E: [f64; 6] = [E1, E3, E4, E5, E6, E7];
const D: [f64; 6] = [D1, D3, D4, D5, D6, D7];

/// `base + (k[0] a[0] + k[1] a[1] + ...) h`, summed left to right as the scalar stepper does.
#[inline(always)]
fn combine<T: Lanes, const M: usize>(base: Option<&States<T>>, k: [&States<T>; M], a: [f64; M], h: T) -> States<T> {
    let mut out = [T::splat(0.0); N];
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = k[0][i] * a[0];
        for j in 1..M {
            s = s + k[j][i] * a[j];
        }
        *o = match base {
            Some(x) => x[i] + s * h,
            None => s * h,
        };
    }
    out
}

/// `f(a[i], b[i])` for each component.
#[inline(always)]
fn zip<T: Lanes>(a: &States<T>, b: &States<T>, f: impl Fn(T, T) -> T) -> States<T> {
    let mut out = *a;
    for (o, &v) in out.iter_mut().zip(b) {
        *o = f(*o, v);
    }
    out
}

/// The scaled RMS error of lane `i`, as the scalar stepper's.
pub(super) fn error_norm<T: Lanes>(tol: &Tolerances, i: usize, x: &States<T>, x1: &States<T>, err: &States<T>) -> f64 {
    let mut acc = 0.0;
    for c in 0..N {
        let sc = tol.atol + tol.rtol * x[c].lane(i).abs().max(x1[c].lane(i).abs());
        acc += (err[c].lane(i) / sc).powi(2);
    }
    (acc / N as f64).sqrt()
}

/// One attempted step in every lane.
pub(super) struct Attempt<T> {
    pub(super) x1: States<T>,
    pub(super) k7: States<T>,
    /// The dense-output coefficients r2..r5 of Hairer's DOPRI5.
    pub(super) dense: [States<T>; 4],
    pub(super) err: States<T>,
}

impl Runner<'_> {
    /// The rates at one stage; `Err((i, t))`: lane `i`'s law failed at its time `t`.
    #[inline(always)]
    fn stage<T: LaneLaw>(
        &mut self,
        t: [f64; LANES],
        x: &States<T>,
        run: &[Option<usize>; LANES],
    ) -> Result<States<T>, (usize, f64)> {
        self.rhs(t, x, run).map_err(|i| (i, t[i]))
    }

    /// One Dormand-Prince attempt in every lane from `(t, x, k1)` with step `hh` (per lane).
    #[allow(clippy::type_complexity)]
    pub(super) fn attempt<T: LaneLaw>(
        &mut self,
        t: [f64; LANES],
        (hh, t1): ([f64; LANES], [f64; LANES]),
        x: &States<T>,
        k1: &States<T>,
        run: &[Option<usize>; LANES],
    ) -> Result<Attempt<T>, (usize, f64)> {
        let h = T::from_fn(|i| hh[i]);
        let at = |c: f64| core::array::from_fn(|i| t[i] + c * hh[i]);
        let a21 = h * A21;
        let y2 = zip(x, k1, |x, k| x + k * a21 * 1.0);
        let k2 = self.stage(at(C2), &y2, run)?;
        let k3 = self.stage(at(C3), &combine(Some(x), [k1, &k2], A3, h), run)?;
        let k4 = self.stage(at(C4), &combine(Some(x), [k1, &k2, &k3], A4, h), run)?;
        let k5 = self.stage(at(C5), &combine(Some(x), [k1, &k2, &k3, &k4], A5, h), run)?;
        let k6 = self.stage(t1, &combine(Some(x), [k1, &k2, &k3, &k4, &k5], A6, h), run)?;
        let x1 = combine(Some(x), [k1, &k3, &k4, &k5, &k6], B, h);
        let k7 = self.stage(t1, &x1, run)?;
        let ks = [k1, &k3, &k4, &k5, &k6, &k7];
        let err = combine(None, ks, E, h);
        let r5 = combine(None, ks, D, h);
        let r2 = zip(&x1, x, |a, b| a - b);
        let r3 = zip(k1, &r2, |k, r| k * h - r);
        let r4 = zip(&zip(&r2, &k7, |r, k| r - k * h), &r3, |a, b| a - b);
        Ok(Attempt { x1, k7, dense: [r2, r3, r4, r5], err })
    }
}
