//! The run-time half of the reference depth trajectories y_r(t) and their first three
//! derivatives: the second-order command generator of Eq. (8),
//! `y'' + 2 zeta_r omega_r y' + omega_r² y = omega_r² z*`, and the fourth-order one
//! used in the simulations, `(s + lambda_c)^4 y_r = lambda_c^4 z*`.
//!
//! Both start at rest at the initial depth and are evaluated in closed form, so
//! the reference carries no integration error; or their own models are integrated with
//! the loop ([`ReferenceCommand::model_reference`]). The `diveplane` crate checks the
//! parameters. The over- and under-damped Eq. (8) goes through its complex roots, with the
//! few complex operations it needs written out here (no allocation, no nalgebra).

use crate::math::{cos, exp, powi, sin, sqrt};

/// A command generator, as the vehicle computer evaluates it. All start at rest at
/// `initial_depth`. Parameters unchecked (positive zeta, omega, lambda; finite depths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceCommand {
    /// Eq. (8) with damping ratio `zeta` [-] and natural frequency `omega` [rad/s].
    SecondOrder {
        /// Damping ratio zeta_r > 0.
        zeta: f64,
        /// Natural frequency omega_r > 0 [rad/s].
        omega: f64,
        /// Start depth (m).
        initial_depth: f64,
        /// Target depth z* (m).
        target_depth: f64,
    },
    /// `(s + lambda)^4 y_r = lambda^4 z*`, lambda [1/s].
    FourthOrder {
        /// Pole lambda_c > 0 [1/s].
        lambda: f64,
        /// Start depth (m).
        initial_depth: f64,
        /// Target depth z* (m).
        target_depth: f64,
    },
}

/// A complex number, with exactly the operations (and operation order) of the usual
/// `re`/`im` formulas: sum, difference, product, quotient by the squared norm, exp.
#[derive(Clone, Copy, Debug, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

const fn c(re: f64, im: f64) -> C {
    C { re, im }
}

impl C {
    fn add(self, o: C) -> C {
        c(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C) -> C {
        c(self.re - o.re, self.im - o.im)
    }
    fn neg(self) -> C {
        c(-self.re, -self.im)
    }
    fn scale(self, k: f64) -> C {
        c(self.re * k, self.im * k)
    }
    fn mul(self, o: C) -> C {
        c(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    /// `self *= o`, in place.
    fn mul_assign(&mut self, o: C) {
        let a = self.re;
        self.re *= o.re;
        self.re -= self.im * o.im;
        self.im *= o.re;
        self.im += a * o.im;
    }
    fn div(self, o: C) -> C {
        let norm_sqr = o.re * o.re + o.im * o.im;
        let re = self.re * o.re + self.im * o.im;
        let im = self.im * o.re - self.re * o.im;
        c(re / norm_sqr, im / norm_sqr)
    }
    /// `e^(re + i im) = e^re (cos im + i sin im)`, with the infinite and NaN corner cases.
    fn exp(self) -> C {
        let C { re, mut im } = self;
        if re.is_infinite() {
            if re < 0.0 {
                if !im.is_finite() {
                    return c(0.0, 0.0);
                }
            } else if im == 0.0 || !im.is_finite() {
                if im.is_infinite() {
                    im = f64::NAN;
                }
                return c(re, im);
            }
        } else if re.is_nan() && im == 0.0 {
            return self;
        }
        let r = exp(re);
        c(r * cos(im), r * sin(im))
    }
}

/// The principal square root of the real number `x` (+0 imaginary part), as a complex number.
fn sqrt_of_real(x: f64) -> C {
    if x.is_sign_positive() {
        c(sqrt(x), 0.0)
    } else {
        c(0.0, sqrt(-x))
    }
}

impl ReferenceCommand {
    /// Number of states of the generator's own model, `(y_r, y_r', ...)`, when it is
    /// integrated with the loop: 4 for the fourth order, 2 for Eq. (8).
    pub fn model_states(&self) -> usize {
        match self {
            Self::FourthOrder { .. } => 4,
            Self::SecondOrder { .. } => 2,
        }
    }

    /// The model's state at rest at the initial depth.
    pub fn model_initial(&self, y: &mut [f64]) {
        y.fill(0.0);
        y[0] = match *self {
            Self::SecondOrder { initial_depth, .. } | Self::FourthOrder { initial_depth, .. } => initial_depth,
        };
    }

    /// `[y_r, y_r', y_r'', y_r''']` from the model's state `y` driven towards `target` (m),
    /// and the state's time derivative in `rates`. Integrated with the plant, the reference
    /// carries the same discretisation as the state the law compares it with.
    #[inline]
    pub fn model_reference(&self, y: &[f64], target: f64, rates: &mut [f64]) -> [f64; 4] {
        match *self {
            Self::FourthOrder { lambda: l, .. } => {
                rates[..3].copy_from_slice(&y[1..4]);
                rates[3] = powi(l, 4) * (target - y[0]) - 4.0 * l * y[3] - 6.0 * l * l * y[2] - 4.0 * powi(l, 3) * y[1];
                [y[0], y[1], y[2], y[3]]
            }
            Self::SecondOrder { zeta, omega, .. } => {
                let y2 = omega * omega * (target - y[0]) - 2.0 * zeta * omega * y[1];
                let y3 = -omega * omega * y[1] - 2.0 * zeta * omega * y2;
                rates[0] = y[1];
                rates[1] = y2;
                [y[0], y[1], y2, y3]
            }
        }
    }

    /// The target depth z* (m).
    pub fn target_depth(&self) -> f64 {
        match *self {
            Self::SecondOrder { target_depth, .. } | Self::FourthOrder { target_depth, .. } => target_depth,
        }
    }

    /// `[y_r, y_r', y_r'', y_r''']` at time `t` (s) (SI units).
    pub fn reference(&self, t: f64) -> [f64; 4] {
        let t = t.max(0.0);
        match *self {
            Self::FourthOrder { lambda, initial_depth, target_depth } => {
                let e0 = initial_depth - target_depth;
                let tau = lambda * t;
                let ex = exp(-tau);
                let (t2, t3) = (tau * tau, tau * tau * tau);
                [
                    target_depth + e0 * ex * (1.0 + tau + t2 / 2.0 + t3 / 6.0),
                    -e0 * lambda * ex * t3 / 6.0,
                    -e0 * lambda * lambda * ex * (t2 / 2.0 - t3 / 6.0),
                    -e0 * powi(lambda, 3) * ex * (tau - t2 + t3 / 6.0),
                ]
            }
            Self::SecondOrder { zeta, omega, initial_depth, target_depth } => {
                let e0 = initial_depth - target_depth;
                let mut out = [target_depth, 0.0, 0.0, 0.0];
                if (zeta - 1.0).abs() < 1e-9 {
                    let tau = omega * t;
                    let ex = exp(-tau);
                    out[0] += e0 * (1.0 + tau) * ex;
                    out[1] = -e0 * omega * tau * ex;
                    out[2] = -e0 * omega * omega * (1.0 - tau) * ex;
                    out[3] = -e0 * powi(omega, 3) * (tau - 2.0) * ex;
                } else {
                    // e(t) = c1 e^{r1 t} + c2 e^{r2 t}, e(0) = e0, e'(0) = 0.
                    let disc = sqrt_of_real(zeta * zeta - 1.0).scale(omega);
                    let r1 = c(-zeta * omega, 0.0).add(disc);
                    let r2 = c(-zeta * omega, 0.0).sub(disc);
                    let c1 = r2.neg().scale(e0).div(r1.sub(r2));
                    let c2 = r1.scale(e0).div(r1.sub(r2));
                    let (x1, x2) = (r1.scale(t).exp().mul(c1), r2.scale(t).exp().mul(c2));
                    let (mut p1, mut p2) = (c(1.0, 0.0), c(1.0, 0.0));
                    for (k, o) in out.iter_mut().enumerate() {
                        if k > 0 {
                            p1.mul_assign(r1);
                            p2.mul_assign(r2);
                        }
                        *o += x1.mul(p1).add(x2.mul(p2)).re;
                    }
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of `reference` against its own derivatives.
    fn check_derivatives(g: ReferenceCommand) {
        let h = 1e-5;
        for &t in &[0.3, 1.0, 2.5, 7.0, 15.0] {
            let (a, b) = (g.reference(t - h), g.reference(t + h));
            let r = g.reference(t);
            for k in 0..3 {
                let fd = (b[k] - a[k]) / (2.0 * h);
                assert!((fd - r[k + 1]).abs() < 1e-6, "{g:?} t={t} k={k}: {fd} vs {}", r[k + 1]);
            }
        }
    }

    #[test]
    fn second_order_in_all_damping_regimes() {
        for zeta in [0.5, 1.0, 1.7] {
            let g = ReferenceCommand::SecondOrder { zeta, omega: 0.8, initial_depth: 2.0, target_depth: -1.0 };
            let r0 = g.reference(0.0);
            assert!((r0[0] - 2.0).abs() < 1e-12 && r0[1].abs() < 1e-12);
            assert!((g.reference(60.0)[0] + 1.0).abs() < 1e-6);
            check_derivatives(g);
        }
    }
}
