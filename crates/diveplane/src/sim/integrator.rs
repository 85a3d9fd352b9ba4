//! ODE steppers on a step API: fixed-step classical RK4 and adaptive
//! Dormand-Prince 5(4) with rtol/atol error control.
//!
//! A step never passes the `t_max` it is given, so callers can land exactly on
//! events and the end time. Each step returns the derivative at its end, which
//! the next step reuses (FSAL) and the sampler uses for Hermite interpolation.

use nalgebra::SVector;

/// A first-order system `x' = f(t, x)` that may fault (e.g. a controller that cannot be evaluated).
pub trait OdeSystem<const N: usize> {
    /// The fault a right-hand side can report.
    type Fault: std::fmt::Display;
    /// `f(t, x)`.
    fn rhs(&self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Fault>;
    /// The live components, `x[..dimension()]` (at most N): a system in a fixed-capacity
    /// vector keeps the rest at exactly zero, and error norms average over these alone.
    fn dimension(&self) -> usize {
        N
    }
}

/// Why a step failed.
#[derive(Debug)]
pub enum StepError<F> {
    /// The system's right-hand side faulted at time `t`.
    Fault {
        /// Time of the failing evaluation (s).
        t: f64,
        /// The fault.
        fault: F,
    },
    /// The adaptive step fell below its minimum.
    StepSizeTooSmall {
        /// Time (s).
        t: f64,
        /// Step (s).
        h: f64,
    },
}

/// The end of one accepted step.
#[derive(Clone, Copy, Debug)]
pub struct Step<const N: usize> {
    /// New time (s).
    pub t: f64,
    /// New state.
    pub x: SVector<f64, N>,
    /// f(t, x) at the new point.
    pub f: SVector<f64, N>,
    /// The method's own continuous extension over the step, or cubic Hermite interpolation.
    pub dense: Dense<N>,
}

/// A step's continuous extension.
#[derive(Clone, Copy, Debug)]
pub enum Dense<const N: usize> {
    /// None of its own: cubic Hermite interpolation between the step's ends.
    Hermite,
    /// Dormand-Prince's fourth-order extension (Hairer, Norsett & Wanner 1993, II.6): the
    /// `rcont` of Hairer's DOPRI5 over the `n` live components.
    Dopri5 {
        /// Live components.
        n: usize,
        /// Coefficients.
        r: [SVector<f64, N>; 5],
    },
}

impl<const N: usize> Step<N> {
    /// The state at `ts` in `[t0, self.t]`, for a step that started at `(t0, x0)` with
    /// derivative `f0`.
    pub fn interpolate(&self, t0: f64, x0: &SVector<f64, N>, f0: &SVector<f64, N>, ts: f64) -> SVector<f64, N> {
        match &self.dense {
            Dense::Dopri5 { n, r: [r1, r2, r3, r4, r5] } => {
                let h = self.t - t0;
                if h == 0.0 {
                    return self.x;
                }
                let th = (ts - t0) / h;
                let th1 = 1.0 - th;
                let mut out = SVector::<f64, N>::zeros();
                for i in 0..span::<N>(*n) {
                    out[i] = r1[i] + (r2[i] + (r3[i] + (r4[i] + r5[i] * th1) * th) * th1) * th;
                }
                out
            }
            Dense::Hermite => hermite(t0, x0, f0, self, ts),
        }
    }
}

/// Counters, pinned by tests so algorithm changes show up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct StepStats {
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
}

/// One integration method.
pub trait Stepper<const N: usize> {
    /// Advances from `(t, x)` with `f = f(t, x)` by one step, ending at or before `t_max`.
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f: &SVector<f64, N>,
        t_max: f64,
    ) -> Result<Step<N>, StepError<S::Fault>>;
    /// Counters so far.
    fn stats(&self) -> StepStats;
    /// Counts one evaluation made outside `step` (the initial derivative).
    fn count_eval(&mut self);
}

fn eval<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    x: &SVector<f64, N>,
    stats: &mut StepStats,
) -> Result<SVector<f64, N>, StepError<S::Fault>> {
    stats.rhs_evals += 1;
    sys.rhs(t, x).map_err(|fault| StepError::Fault { t, fault })
}

/// End time of a step of nominal size `h` from `t`, snapped to `t_max` when within 1e-6 h of it
/// (so accumulated round-off never leaves a sliver step before an event or the end).
fn step_end(t: f64, h: f64, t_max: f64) -> f64 {
    let end = t + h;
    if end >= t_max - 1e-6 * h.max(f64::EPSILON) {
        t_max
    } else {
        end
    }
}

/// The live components of `v`.
#[inline(always)]
fn live<const N: usize>(v: &SVector<f64, N>, n: usize) -> &[f64] {
    &v.as_slice()[..n]
}

#[inline(always)]
fn live_mut<const N: usize>(v: &mut SVector<f64, N>, n: usize) -> &mut [f64] {
    &mut v.as_mut_slice()[..n]
}

/// Lanes per block of the stage sums (an SSE2 register of f64).
const W: usize = 2;

/// The components the stage sums run over: the `n` live ones rounded up to whole blocks. The
/// extra ones are zero in every input, so the same expression leaves them the zero they hold.
#[inline(always)]
fn span<const N: usize>(n: usize) -> usize {
    (n.div_ceil(W) * W).min(N)
}

/// `base + (k[0] * a[0] + k[1] * a[1] + ...) * h` (or without `base`) over the live components,
/// summed left to right as nalgebra sums `k1 * A1 + k2 * A2 + ...`, so results are
/// bit-identical to the whole-vector expression while skipping the dead components and the
/// temporaries. Components are taken in fixed blocks of `W` so that they vectorise.
#[inline(always)]
fn combine<const N: usize, const M: usize>(
    n: usize,
    base: Option<&SVector<f64, N>>,
    k: [&SVector<f64, N>; M],
    a: [f64; M],
    h: f64,
) -> SVector<f64, N> {
    let mut out = SVector::zeros();
    let m = span::<N>(n);
    let lane = |i: usize| {
        let mut s = k[0][i] * a[0];
        for j in 1..M {
            s += k[j][i] * a[j];
        }
        match base {
            Some(x) => x[i] + s * h,
            None => s * h,
        }
    };
    let blocks = m / W;
    for b in 0..blocks {
        let i0 = b * W;
        let mut acc = [0.0; W];
        for (j, kj) in k.iter().enumerate() {
            let kb: &[f64; W] = kj.as_slice()[i0..i0 + W].try_into().expect("block");
            for l in 0..W {
                if j == 0 {
                    acc[l] = kb[l] * a[0];
                } else {
                    acc[l] += kb[l] * a[j];
                }
            }
        }
        for l in 0..W {
            out[i0 + l] = match base {
                Some(x) => x[i0 + l] + acc[l] * h,
                None => acc[l] * h,
            };
        }
    }
    for i in blocks * W..m {
        out[i] = lane(i);
    }
    out
}

/// `(k[0] * a[0] + ...) * h` over the live components, as [`combine`].
#[inline(always)]
fn weighted<const N: usize, const M: usize>(
    n: usize,
    k: [&SVector<f64, N>; M],
    a: [f64; M],
    h: f64,
) -> SVector<f64, N> {
    combine(n, None, k, a, h)
}

/// `x + (k[0] * a[0] + ...) * h` over the live components, as [`combine`]. With `h = 1.0` and
/// one term it is `x + k * a` exactly (the multiplication by one is exact).
#[inline(always)]
fn stage<const N: usize, const M: usize>(
    n: usize,
    x: &SVector<f64, N>,
    k: [&SVector<f64, N>; M],
    a: [f64; M],
    h: f64,
) -> SVector<f64, N> {
    combine(n, Some(x), k, a, h)
}

/// Classical fourth-order Runge-Kutta with a fixed step.
#[derive(Clone, Debug)]
pub struct Rk4 {
    h: f64,
    stats: StepStats,
}

impl Rk4 {
    /// A stepper with step `h` (s) > 0.
    pub fn new(h: f64) -> Self {
        Self { h, stats: StepStats::default() }
    }
}

impl<const N: usize> Stepper<N> for Rk4 {
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f: &SVector<f64, N>,
        t_max: f64,
    ) -> Result<Step<N>, StepError<S::Fault>> {
        let t1 = step_end(t, self.h, t_max);
        let h = t1 - t;
        let st = &mut self.stats;
        let n = sys.dimension().min(N);
        let k1 = *f;
        let hh = 0.5 * h;
        let k2 = eval(sys, t + hh, &stage(n, x, [&k1], [hh], 1.0), st)?;
        let k3 = eval(sys, t + hh, &stage(n, x, [&k2], [hh], 1.0), st)?;
        let k4 = eval(sys, t1, &stage(n, x, [&k3], [h], 1.0), st)?;
        // `x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)`, live components only.
        let h6 = h / 6.0;
        let mut x1 = SVector::<f64, N>::zeros();
        let (o, x0, k1s, k2s, k3s, k4s) =
            (live_mut(&mut x1, n), live(x, n), live(&k1, n), live(&k2, n), live(&k3, n), live(&k4, n));
        for i in 0..n {
            o[i] = x0[i] + (k1s[i] + (k2s[i] + k3s[i]) * 2.0 + k4s[i]) * h6;
        }
        let f1 = eval(sys, t1, &x1, st)?;
        st.accepted += 1;
        Ok(Step { t: t1, x: x1, f: f1, dense: Dense::Hermite })
    }
    fn stats(&self) -> StepStats {
        self.stats
    }
    fn count_eval(&mut self) {
        self.stats.rhs_evals += 1;
    }
}

/// Settings of the adaptive stepper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (s).
    pub h_max: f64,
    /// Smallest step (s) before giving up.
    pub h_min: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-10, h_max: f64::INFINITY, h_min: 1e-12 }
    }
}

/// Dormand-Prince 5(4) with the elementary step-size controller `h * 0.9 err^-1/5`, which,
/// as in Hairer's DOPRI5 and SciPy's RK45, does not let the step grow right after a
/// rejection. (A PI controller, beta = 0.02-0.08, took 2-20 % more evaluations on Fig. 3
/// and the Section C wave.)
#[derive(Clone, Debug)]
pub struct DormandPrince {
    tol: Tolerances,
    h: Option<f64>,
    stats: StepStats,
}

impl DormandPrince {
    /// An adaptive stepper.
    pub fn new(tol: Tolerances) -> Self {
        Self { tol, h: None, stats: StepStats::default() }
    }
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights: b - b_hat.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output weights of Dormand-Prince 5(4) (Hairer, Norsett & Wanner, II.6).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

impl DormandPrince {
    /// RMS of the scaled error over the `n` live components.
    fn error_norm<const N: usize>(
        &self,
        n: usize,
        x: &SVector<f64, N>,
        x1: &SVector<f64, N>,
        err: &SVector<f64, N>,
    ) -> f64 {
        let mut acc = 0.0;
        for i in 0..n {
            let sc = self.tol.atol + self.tol.rtol * x[i].abs().max(x1[i].abs());
            acc += (err[i] / sc).powi(2);
        }
        (acc / n as f64).sqrt()
    }

    /// Hairer's starting step guess.
    fn initial_step<S: OdeSystem<N>, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f: &SVector<f64, N>,
    ) -> Result<f64, StepError<S::Fault>> {
        let n = sys.dimension().min(N);
        let zero = SVector::<f64, N>::zeros();
        let d0 = self.error_norm(n, x, x, &(x - zero));
        let d1 = self.error_norm(n, x, x, f);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let f1 = eval(sys, t + h0, &(x + f * h0), &mut self.stats)?;
        let d2 = self.error_norm(n, x, x, &(f1 - f)) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        Ok((100.0 * h0).min(h1).min(self.tol.h_max))
    }
}

impl<const N: usize> Stepper<N> for DormandPrince {
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f: &SVector<f64, N>,
        t_max: f64,
    ) -> Result<Step<N>, StepError<S::Fault>> {
        let mut h = match self.h {
            Some(h) => h,
            None => self.initial_step(sys, t, x, f)?,
        };
        let n = sys.dimension().min(N);
        let mut rejected_here = false;
        loop {
            if h < self.tol.h_min {
                return Err(StepError::StepSizeTooSmall { t, h });
            }
            let t1 = step_end(t, h, t_max);
            let hh = t1 - t;
            let st = &mut self.stats;
            let k1 = *f;
            let k2 = eval(sys, t + C2 * hh, &stage(n, x, [&k1], [A21 * hh], 1.0), st)?;
            let k3 = eval(sys, t + C3 * hh, &stage(n, x, [&k1, &k2], [A31, A32], hh), st)?;
            let k4 = eval(sys, t + C4 * hh, &stage(n, x, [&k1, &k2, &k3], [A41, A42, A43], hh), st)?;
            let y5 = stage(n, x, [&k1, &k2, &k3, &k4], [A51, A52, A53, A54], hh);
            let k5 = eval(sys, t + C5 * hh, &y5, st)?;
            let y6 = stage(n, x, [&k1, &k2, &k3, &k4, &k5], [A61, A62, A63, A64, A65], hh);
            let k6 = eval(sys, t1, &y6, st)?;
            let x1 = stage(n, x, [&k1, &k3, &k4, &k5, &k6], [B1, B3, B4, B5, B6], hh);
            let k7 = eval(sys, t1, &x1, st)?;
            let err = weighted(n, [&k1, &k3, &k4, &k5, &k6, &k7], [E1, E3, E4, E5, E6, E7], hh);
            let en = self.error_norm(n, x, &x1, &err);
            let st = &mut self.stats;
            let factor = if en == 0.0 { 5.0 } else { (0.9 * en.powf(-0.2)).clamp(0.2, 5.0) };
            if en <= 1.0 && en.is_finite() {
                st.accepted += 1;
                // No growth on the step that follows a rejection: it was just shown too long.
                let factor = if rejected_here { factor.min(1.0) } else { factor };
                // Keep the controller's step, not one shortened to hit t_max.
                let base = if t1 == t_max && hh < h { h } else { hh };
                self.h = Some((base * factor).min(self.tol.h_max));
                // Dense output coefficients (the rcont of Hairer's DOPRI5).
                let r5 = weighted(n, [&k1, &k3, &k4, &k5, &k6, &k7], [D1, D3, D4, D5, D6, D7], hh);
                let (mut r2, mut r3, mut r4) = (SVector::zeros(), SVector::zeros(), SVector::zeros());
                let (x0, x1s, k1s, k7s) = (live(x, n), live(&x1, n), live(&k1, n), live(&k7, n));
                let (o2, o3, o4) = (live_mut(&mut r2, n), live_mut(&mut r3, n), live_mut(&mut r4, n));
                for i in 0..n {
                    o2[i] = x1s[i] - x0[i];
                    o3[i] = k1s[i] * hh - o2[i];
                    o4[i] = o2[i] - k7s[i] * hh - o3[i];
                }
                return Ok(Step { t: t1, x: x1, f: k7, dense: Dense::Dopri5 { n, r: [*x, r2, r3, r4, r5] } });
            }
            st.rejected += 1;
            rejected_here = true;
            h = hh * if en.is_finite() { factor.min(1.0) } else { 0.2 };
        }
    }
    fn stats(&self) -> StepStats {
        self.stats
    }
    fn count_eval(&mut self) {
        self.stats.rhs_evals += 1;
    }
}

/// Cubic Hermite interpolation between two step ends at time `ts`.
pub(crate) fn hermite<const N: usize>(
    t0: f64,
    x0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    s: &Step<N>,
    ts: f64,
) -> SVector<f64, N> {
    let h = s.t - t0;
    if h == 0.0 {
        return s.x;
    }
    let th = (ts - t0) / h;
    let th2 = th * th;
    let th3 = th2 * th;
    let h00 = 2.0 * th3 - 3.0 * th2 + 1.0;
    let h10 = th3 - 2.0 * th2 + th;
    let h01 = -2.0 * th3 + 3.0 * th2;
    let h11 = th3 - th2;
    x0 * h00 + f0 * (h10 * h) + s.x * h01 + s.f * (h11 * h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator x'' = -x, exact solution (cos t, -sin t).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        type Fault = String;
        fn rhs(&self, _t: f64, x: &Vector2<f64>) -> Result<Vector2<f64>, String> {
            Ok(Vector2::new(x[1], -x[0]))
        }
    }

    fn run<St: Stepper<2>>(st: &mut St, t_end: f64) -> Vector2<f64> {
        let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
        let mut f = Oscillator.rhs(t, &x).unwrap();
        while t < t_end {
            let s = st.step(&Oscillator, t, &x, &f, t_end).unwrap();
            (t, x, f) = (s.t, s.x, s.f);
        }
        assert_eq!(t, t_end);
        x
    }

    #[test]
    fn rk4_is_fourth_order() {
        let e1 = (run(&mut Rk4::new(0.1), 5.0) - Vector2::new(5f64.cos(), -5f64.sin())).norm();
        let e2 = (run(&mut Rk4::new(0.05), 5.0) - Vector2::new(5f64.cos(), -5f64.sin())).norm();
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "order {order}");
    }

    #[test]
    fn dopri_meets_its_tolerance_and_lands_on_t_end() {
        let mut dp = DormandPrince::new(Tolerances { rtol: 1e-10, atol: 1e-12, ..Default::default() });
        let x = run(&mut dp, 10.0);
        assert!((x - Vector2::new(10f64.cos(), -10f64.sin())).norm() < 1e-8);
        let stats = <DormandPrince as Stepper<2>>::stats(&dp);
        assert!(stats.accepted > 10 && stats.rhs_evals > 6 * stats.accepted);
    }

    #[test]
    fn dopri_dense_output_is_fourth_order_inside_a_step() {
        // One large step of the oscillator; the continuous extension at mid-step against the
        // exact solution, for two step sizes: halving h cuts the error by about 2^5.
        let err = |h: f64| {
            let mut dp = DormandPrince::new(Tolerances { rtol: 1.0, atol: 1.0, ..Default::default() });
            dp.h = Some(h);
            let x0 = Vector2::new(1.0, 0.0);
            let f0 = Oscillator.rhs(0.0, &x0).unwrap();
            let s = dp.step(&Oscillator, 0.0, &x0, &f0, h).unwrap();
            assert_eq!(s.t, h);
            let mid = s.interpolate(0.0, &x0, &f0, 0.5 * h);
            (mid - Vector2::new((0.5 * h).cos(), -(0.5 * h).sin())).norm()
        };
        let (e1, e2) = (err(0.4), err(0.2));
        assert!(e1 < 1e-5 && (e1 / e2).log2() > 4.5, "{e1:e} {e2:e}");
    }

    #[test]
    fn hermite_interpolates_to_third_order() {
        let x0 = Vector2::new(1.0, 0.0);
        let f0 = Oscillator.rhs(0.0, &x0).unwrap();
        let h: f64 = 0.1;
        let x1 = Vector2::new(h.cos(), -h.sin());
        let s = Step { t: h, x: x1, f: Oscillator.rhs(h, &x1).unwrap(), dense: Dense::Hermite };
        let mid = hermite(0.0, &x0, &f0, &s, 0.05);
        assert!((mid - Vector2::new(0.05f64.cos(), -0.05f64.sin())).norm() < 1e-6);
    }
}
