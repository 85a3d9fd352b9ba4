//! Reference depth trajectories y_r(t) and their first three derivatives:
//! the second-order command generator of Eq. (8),
//! `y'' + 2 zeta_r omega_r y' + omega_r² y = omega_r² z*`, and the fourth-order one
//! used in the simulations, `(s + lambda_c)^4 y_r = lambda_c^4 z*`.
//!
//! Both start at rest at the initial depth and are evaluated in closed form, so
//! the reference carries no integration error. The evaluation is `diveplane-core`'s
//! [`ReferenceCommand`], which the vehicle computer runs; this module checks the parameters.

pub use diveplane_core::laws::command::ReferenceCommand;

/// A command generator. All start at rest at `initial_depth`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CommandGenerator {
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

use super::ControlError;

impl CommandGenerator {
    /// Checks the parameters; names in errors are the scenario's field names.
    pub fn validate(&self) -> Result<(), ControlError> {
        let finite = |name, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ControlError::Param(crate::param::ParamError::requires(name, "finite", v)))
            }
        };
        match *self {
            Self::SecondOrder { zeta, omega, initial_depth, target_depth } => {
                crate::param::positive("zeta", zeta)?;
                crate::param::positive("omega_rad_s", omega)?;
                finite("initial.z_m", initial_depth)?;
                finite("target_depth_m", target_depth)
            }
            Self::FourthOrder { lambda, initial_depth, target_depth } => {
                crate::param::positive("lambda_c", lambda)?;
                finite("initial.z_m", initial_depth)?;
                finite("target_depth_m", target_depth)
            }
        }
    }

    /// The run-time generator, as the vehicle computer holds it.
    pub fn runtime(&self) -> ReferenceCommand {
        match *self {
            Self::SecondOrder { zeta, omega, initial_depth, target_depth } => {
                ReferenceCommand::SecondOrder { zeta, omega, initial_depth, target_depth }
            }
            Self::FourthOrder { lambda, initial_depth, target_depth } => {
                ReferenceCommand::FourthOrder { lambda, initial_depth, target_depth }
            }
        }
    }

    /// Number of states of the generator's own model, `(y_r, y_r', ...)`, when it is
    /// integrated with the loop: 4 for the fourth order, 2 for Eq. (8).
    pub(crate) fn model_states(&self) -> usize {
        self.runtime().model_states()
    }

    /// The model's state at rest at the initial depth.
    pub(crate) fn model_initial(&self, y: &mut [f64]) {
        self.runtime().model_initial(y)
    }

    /// `[y_r, y_r', y_r'', y_r''']` from the model's state `y` driven towards `target` (m),
    /// and the state's time derivative in `rates`. Integrated with the plant, the reference
    /// carries the same discretisation as the state the law compares it with.
    pub(crate) fn model_reference(&self, y: &[f64], target: f64, rates: &mut [f64]) -> [f64; 4] {
        self.runtime().model_reference(y, target, rates)
    }

    /// The target depth z* (m).
    pub fn target_depth(&self) -> f64 {
        self.runtime().target_depth()
    }

    /// `[y_r, y_r', y_r'', y_r''']` at time `t` (s) (SI units).
    pub fn reference(&self, t: f64) -> [f64; 4] {
        self.runtime().reference(t)
    }
}

impl From<CommandGenerator> for ReferenceCommand {
    fn from(g: CommandGenerator) -> Self {
        g.runtime()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of `reference` against its own derivatives.
    fn check_derivatives(g: CommandGenerator) {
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

    /// The closed form of Eq. (8) as it was written on nalgebra's `Complex`, before the
    /// evaluation moved to `diveplane-core`.
    fn second_order_on_nalgebra(zeta: f64, omega: f64, e0: f64, target_depth: f64, t: f64) -> [f64; 4] {
        use nalgebra::Complex;
        let mut out = [target_depth, 0.0, 0.0, 0.0];
        let disc = Complex::new(zeta * zeta - 1.0, 0.0).sqrt() * omega;
        let r1 = Complex::new(-zeta * omega, 0.0) + disc;
        let r2 = Complex::new(-zeta * omega, 0.0) - disc;
        let c1 = -r2 * e0 / (r1 - r2);
        let c2 = r1 * e0 / (r1 - r2);
        let (x1, x2) = ((r1 * t).exp() * c1, (r2 * t).exp() * c2);
        let (mut p1, mut p2) = (Complex::new(1.0, 0.0), Complex::new(1.0, 0.0));
        for (k, o) in out.iter_mut().enumerate() {
            if k > 0 {
                p1 *= r1;
                p2 *= r2;
            }
            *o += (x1 * p1 + x2 * p2).re;
        }
        out
    }

    /// To round-off: the core evaluates sin and cos through libm, nalgebra's `Complex::exp`
    /// through the platform library (they differ in the last bit on about 2 % of angles).
    #[test]
    fn second_order_matches_its_nalgebra_form() {
        for zeta in [0.05, 0.5, 0.7, 0.999, 1.001, 1.7, 4.0] {
            for omega in [0.1, 0.8, 3.0] {
                for (initial_depth, target_depth) in [(0.0, 1.0), (2.0, -1.0), (-0.3, 7.5)] {
                    let g = CommandGenerator::SecondOrder { zeta, omega, initial_depth, target_depth };
                    for i in 0..400 {
                        let t = i as f64 * 0.173;
                        let want = second_order_on_nalgebra(zeta, omega, initial_depth - target_depth, target_depth, t);
                        let got = g.reference(t);
                        let scale = (initial_depth - target_depth).abs() + target_depth.abs();
                        for k in 0..4 {
                            let tol = 1e-14 * scale * omega.max(1.0).powi(k as i32);
                            assert!(
                                (got[k] - want[k]).abs() <= tol,
                                "zeta {zeta} omega {omega} t {t}: {got:?} {want:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn fourth_order_starts_at_rest_and_converges() {
        let g = CommandGenerator::FourthOrder { lambda: 0.45, initial_depth: 0.0, target_depth: 1.0 };
        assert_eq!(g.reference(0.0), [0.0, 0.0, 0.0, 0.0]);
        assert!((g.reference(80.0)[0] - 1.0).abs() < 1e-9);
        check_derivatives(g);
        // The fourth derivative obeys (s + lambda)^4 y = lambda^4 z*, checked by differencing y'''.
        let (l, t, h) = (0.45, 3.0, 1e-5);
        let r = g.reference(t);
        let y4 = (g.reference(t + h)[3] - g.reference(t - h)[3]) / (2.0 * h);
        let lhs = y4 + 4.0 * l * r[3] + 6.0 * l * l * r[2] + 4.0 * l.powi(3) * r[1] + l.powi(4) * r[0];
        assert!((lhs - l.powi(4)).abs() < 1e-7);
    }

    #[test]
    fn second_order_in_all_damping_regimes() {
        for zeta in [0.5, 1.0, 1.7] {
            let g = CommandGenerator::SecondOrder { zeta, omega: 0.8, initial_depth: 2.0, target_depth: -1.0 };
            let r0 = g.reference(0.0);
            assert!((r0[0] - 2.0).abs() < 1e-12 && r0[1].abs() < 1e-12);
            assert!((g.reference(60.0)[0] + 1.0).abs() < 1e-6);
            check_derivatives(g);
        }
    }

    #[test]
    fn rejects_non_positive_parameters() {
        let g = CommandGenerator::FourthOrder { lambda: 0.0, initial_depth: 0.0, target_depth: 1.0 };
        assert!(g.validate().is_err());
        let g = CommandGenerator::SecondOrder { zeta: -1.0, omega: 1.0, initial_depth: 0.0, target_depth: 1.0 };
        assert!(g.validate().is_err());
    }
}
