//! Landing on kinks. Where the right-hand side has a corner (the saturation of a law, a
//! crossflow root leaving the hull), an embedded pair's error estimate over a step across
//! it is of low order whatever the method's, so the controller rejects the step, shrinks it
//! by its factor, possibly several times, and then regrows it from there. When a system
//! names its corners as the zeros of switching functions ([`OdeSystem::switching`]), a
//! failed step across a sign change is instead retried to end on the located zero, and the
//! step after it resumes at the size tried before: each corner then costs one rejection
//! and one short step (Hairer, Norsett & Wanner, Solving ODEs I, II.6, on discontinuities).
//! A second zero seen in the same failed step (the far corner of a saturation the state
//! crosses in milliseconds) is where the next step ends, without a rejection of its own.

use super::{OdeSystem, MAX_SWITCHING};
use nalgebra::SVector;

/// Failures by at most this factor of the tolerance are left to the controller: they are
/// its overshoots on smooth ground (on the Section C wave, failures across a corner of the
/// law were 2.5-35 times the tolerance, and checking the smaller ones for corners cost more
/// evaluations than it saved).
pub(super) const MIN_ERROR: f64 = 2.0;

/// A zero closer than this fraction of the failed step to its start is not landed on: the
/// step already starts on the kink (a landing put it there), so its failure is its own.
const MIN_FRACTION: f64 = 1e-3;

/// Nor is one this close to the step's end: the part after it is too short to have caused
/// the failure.
const MAX_FRACTION: f64 = 0.95;

/// A second zero closer than this fraction of the failed step to the first is the same
/// corner for the stepper: a step across it so near its start stays accurate.
const APART: f64 = 0.05;

/// Regula falsi refinements of the first zero, each one evaluation of the switching
/// functions on the step's interpolant (on the Section C wave, more than one moved no step;
/// from the second on, an end kept twice is halved, the Illinois rule).
const REFINEMENTS: usize = 1;

/// What a stepper remembers of the kinks it found: the time of a zero seen beyond the one
/// it landed on, where its next step ends.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Kinks {
    next: Option<f64>,
}

impl Kinks {
    /// The size of a step from `t` whose controller asks for `h`, and the size to resume at
    /// after it when it is shortened to end on a zero already seen.
    pub(super) fn plan(&mut self, t: f64, h: f64) -> (f64, Option<f64>) {
        match self.next.take() {
            Some(next) if next > t + MIN_FRACTION * h && next < t + h => (next - t, Some(h)),
            _ => (h, None),
        }
    }

    /// The size of the retry after a failed step of size `hh` from `t`: with zeros at the
    /// fractions `(first, later)` of it, ending on the first, the step after it to resume at
    /// `planned`; without, the controller's `shrunk` size, and no resuming (the retry failed
    /// on smooth ground).
    pub(super) fn retry(
        &mut self,
        t: f64,
        hh: f64,
        zeros: Option<(f64, Option<f64>)>,
        (planned, resume): (f64, &mut Option<f64>),
        shrunk: f64,
    ) -> f64 {
        match zeros {
            Some((first, later)) => {
                self.next = later.map(|l| t + l * hh);
                *resume = Some(planned);
                first * hh
            }
            None => {
                *resume = None;
                shrunk
            }
        }
    }
}

/// The fraction of the failed step from `(t, x)` to `(t + h, x1)` at which a switching
/// function first changes sign, refined on `at(tau)`, the state at `t + tau h` by the
/// step's own interpolant, with the next sign change of another function after it (by
/// linear interpolation); `None` when none changes sign in `[MIN_FRACTION, MAX_FRACTION]`.
pub(super) fn first_zero<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    h: f64,
    (x, x1): (&SVector<f64, N>, &SVector<f64, N>),
    at: impl Fn(f64) -> SVector<f64, N>,
) -> Option<(f64, Option<f64>)> {
    let (mut g0, mut g1) = ([0.0; MAX_SWITCHING], [0.0; MAX_SWITCHING]);
    // The functions are matched by position: ends that report different sets (a law that
    // cannot be evaluated at one of them) are not compared.
    let n = sys.switching(t, x, &mut g0);
    if sys.switching(t + h, x1, &mut g1) != n {
        return None;
    }
    // The sign changes by linear interpolation between the ends, earliest first.
    let mut zeros = [(0, f64::INFINITY); MAX_SWITCHING];
    let mut found = 0;
    for i in 0..n {
        if g0[i] != 0.0 && (g0[i] < 0.0) != (g1[i] < 0.0) {
            zeros[found] = (i, g0[i] / (g0[i] - g1[i]));
            found += 1;
        }
    }
    let zeros = &mut zeros[..found];
    zeros.sort_by(|a, b| a.1.total_cmp(&b.1));
    let &(i, mut tau) = zeros.first()?;
    let ((mut lo, mut g_lo), (mut hi, mut g_hi)) = ((0.0, g0[i]), (1.0, g1[i]));
    let mut g = [0.0; MAX_SWITCHING];
    let mut kept_low = None;
    for _ in 0..REFINEMENTS {
        if sys.switching(t + tau * h, &at(tau), &mut g) <= i || g[i] == 0.0 {
            break;
        }
        // Keep the bracket; halve the value at an end kept twice running (Illinois), so the
        // estimate does not stall on one side.
        let low_side = (g[i] < 0.0) == (g_lo < 0.0);
        if low_side {
            (lo, g_lo) = (tau, g[i]);
            if kept_low == Some(false) {
                g_hi *= 0.5;
            }
        } else {
            (hi, g_hi) = (tau, g[i]);
            if kept_low == Some(true) {
                g_lo *= 0.5;
            }
        }
        kept_low = Some(!low_side);
        tau = lo + (hi - lo) * g_lo / (g_lo - g_hi);
    }
    let later = zeros.iter().filter(|z| z.0 != i).map(|z| z.1).find(|&l| l > tau + APART && l < 1.0);
    (MIN_FRACTION..=MAX_FRACTION).contains(&tau).then_some((tau, later))
}

/// The cubic Hermite interpolant of a step of size `h` from `(x, f)` to `(x1, f1)`, at the
/// fraction `tau` of it.
pub(super) fn hermite<const N: usize>(
    h: f64,
    (x, f): (&SVector<f64, N>, &SVector<f64, N>),
    (x1, f1): (&SVector<f64, N>, &SVector<f64, N>),
    tau: f64,
) -> SVector<f64, N> {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    x * (2.0 * t3 - 3.0 * t2 + 1.0)
        + f * ((t3 - 2.0 * t2 + tau) * h)
        + x1 * (3.0 * t2 - 2.0 * t3)
        + f1 * ((t3 - t2) * h)
}

#[cfg(test)]
mod tests {
    use super::super::{OdeSystem, MAX_SWITCHING};
    use super::*;
    use nalgebra::Vector2;

    /// x' = 1 (so x = t from 0): one switching function x - 0.3.
    struct Ramp;
    impl OdeSystem<2> for Ramp {
        type Fault = String;
        fn rhs(&self, _t: f64, _x: &Vector2<f64>) -> Result<Vector2<f64>, String> {
            Ok(Vector2::new(1.0, 0.0))
        }
        fn switching(&self, _t: f64, x: &Vector2<f64>, out: &mut [f64; MAX_SWITCHING]) -> usize {
            out[0] = (x[0] - 0.3) * (x[0] + 2.0); // a zero at 0.3, curved so refinement matters
            1
        }
    }

    #[test]
    fn the_first_zero_is_located_on_the_interpolant_and_ends_are_left_alone() {
        let (x, x1) = (Vector2::zeros(), Vector2::new(1.0, 0.0));
        let line = |tau: f64| Vector2::new(tau, 0.0);
        let (tau, later) = first_zero(&Ramp, 0.0, 1.0, (&x, &x1), line).unwrap();
        // The chord puts the zero at 0.6 / 2.7 = 0.222; one regula falsi step on the
        // interpolant moves it to 0.281, from the bracket's low side.
        let chord = 0.6 / 2.7;
        assert!(tau > chord && tau < 0.3 && (0.3 - tau) < 0.25 * (0.3 - chord), "{tau}");
        assert_eq!(later, None);
        // No sign change, or one at the very start or end: nothing to land on.
        assert_eq!(first_zero(&Ramp, 0.0, 1.0, (&x, &Vector2::new(0.2, 0.0)), line), None);
        let start = Vector2::new(0.2999999, 0.0);
        assert_eq!(first_zero(&Ramp, 0.0, 1.0, (&start, &x1), |tau| start + (x1 - start) * tau), None);
        let end = Vector2::new(0.30001, 0.0);
        assert_eq!(first_zero(&Ramp, 0.0, 1.0, (&x, &end), |tau| end * tau), None);
    }

    #[test]
    fn hermite_reproduces_a_cubic() {
        // x = t³ over [0, 2]: x' = 3t².
        let h = 2.0;
        let (x, f, x1, f1) = (Vector2::zeros(), Vector2::zeros(), Vector2::new(8.0, 0.0), Vector2::new(12.0, 0.0));
        let mid = hermite(h, (&x, &f), (&x1, &f1), 0.25);
        assert!((mid[0] - 0.125).abs() < 1e-14, "{mid}");
    }
}
