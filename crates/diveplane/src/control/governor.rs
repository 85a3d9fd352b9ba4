//! A reference governor for camber limits: the command of the paper's simulations,
//! `(s + lambda_c)^4 y_r = lambda_c^4 g`, is driven by a governed target g(t) that steps
//! towards z* only as far as the camber actuator allows.
//!
//! The depth laws (Eq. 13, Eq. 56) track y_r with camber that grows with the reference's
//! jerk; on this vehicle the open loop has an unstable pitch pole, so a camber limit that
//! binds for long lets that mode escape. Clipping alone cannot prevent that, and the
//! integral anti-windup of Eq. (52) does not either: the demand itself must shrink. Every
//! `period` the governor predicts the camber the loop will ask for from the targets it has
//! already released (superposition of the loop's unit-step camber response k(t), measured
//! once on the nominal model) and releases the largest further step that keeps the
//! prediction within `margin` δ_max, after allowing for what the prediction does not
//! explain now (waves, model error). With no limit the whole step is released at t = 0 and
//! the command is the paper's.

use super::ControlError;

/// Settings of the governor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GovernorSettings {
    /// Fraction of δ_max the predicted camber may use, in (0, 1].
    pub margin: f64,
    /// Time between target updates (s).
    pub period: f64,
}

impl Default for GovernorSettings {
    fn default() -> Self {
        Self { margin: 0.8, period: 0.2 }
    }
}

/// The governor's discrete state.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceGovernor {
    settings: GovernorSettings,
    lambda: f64,
    goal: f64,
    target: f64,
    camber_max: f64,
    /// k(j period): camber (m) per metre of target step, j = 0..len.
    response: Vec<f64>,
    /// Camber predicted 0, 1, 2, ... periods from now by the steps already released (m),
    /// updated in place at each release, so an update costs O(len), not O(len²).
    predicted: Vec<f64>,
    next: usize,
}

impl ReferenceGovernor {
    /// A governor for the fourth-order command with pole `lambda` (1/s) from `initial` to
    /// `goal` (m), under the camber limit `camber_max` (m), with the loop's unit-step camber
    /// response `response` sampled every `settings.period`.
    pub fn new(
        settings: GovernorSettings,
        lambda: f64,
        initial: f64,
        goal: f64,
        camber_max: f64,
        response: Vec<f64>,
    ) -> Result<Self, ControlError> {
        if !(settings.margin > 0.0 && settings.margin <= 1.0) {
            return Err(ControlError::Param(crate::param::ParamError::requires(
                "margin",
                "in (0, 1]",
                settings.margin,
            )));
        }
        crate::param::positive("period_s", settings.period)?;
        crate::param::positive("lambda_c", lambda)?;
        if response.is_empty() || response.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::Design {
                reason: "the loop's camber step response is empty or not finite".into(),
            });
        }
        let predicted = vec![0.0; response.len()];
        Ok(Self { settings, lambda, goal, target: initial, camber_max, response, predicted, next: 0 })
    }

    /// The pole lambda_c of the reference filter (1/s).
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
    /// The target released so far, g (m).
    pub fn target(&self) -> f64 {
        self.target
    }
    /// Time of the next update (s).
    pub(crate) fn next_update(&self) -> f64 {
        self.next as f64 * self.settings.period
    }

    /// The update at the current time, given the camber the law asks for now (m).
    pub fn update(&mut self, camber_now: f64) {
        let k = &self.response;
        let unexplained = (camber_now - self.predicted[0]).abs();
        let bound = self.settings.margin * self.camber_max - unexplained;
        let remaining = self.goal - self.target;
        let sign = remaining.signum();
        let mut step = remaining.abs();
        if !self.camber_max.is_finite() {
            // No limit: release everything.
        } else if !(bound > 0.0) {
            step = 0.0;
        } else {
            for (&p, &kj) in self.predicted.iter().zip(k) {
                let slope = sign * kj;
                // |p + step * slope| <= bound.
                let cap = if slope > 0.0 {
                    (bound - p) / slope
                } else if slope < 0.0 {
                    (bound + p) / -slope
                } else {
                    f64::INFINITY
                };
                step = step.min(cap.max(0.0));
            }
        }
        let released = sign * step;
        self.target += released;
        // Add the new step's response, then move the prediction one period on.
        for (p, &kj) in self.predicted.iter_mut().zip(k) {
            *p += released * kj;
        }
        self.predicted.rotate_left(1);
        if let Some(last) = self.predicted.last_mut() {
            *last = 0.0;
        }
        self.next += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn response() -> Vec<f64> {
        // A camber response that peaks at 0.03 m per metre after 3 periods, then decays.
        (0..40).map(|j| 0.03 * (j as f64 / 3.0) * (1.0 - j as f64 / 3.0).exp()).collect()
    }

    #[test]
    fn without_a_limit_the_whole_step_goes_at_once() {
        let mut g =
            ReferenceGovernor::new(GovernorSettings::default(), 0.45, 0.0, 1.0, f64::INFINITY, response()).unwrap();
        g.update(0.0);
        assert_eq!(g.target(), 1.0);
    }

    #[test]
    fn a_limit_holds_the_predicted_camber_within_the_margin() {
        let settings = GovernorSettings { margin: 0.8, period: 0.2 };
        let k = response();
        let mut g = ReferenceGovernor::new(settings, 0.45, 0.0, 1.0, 0.01, k.clone()).unwrap();
        let mut steps = Vec::new();
        for _ in 0..200 {
            // The loop's camber is exactly the superposition (no disturbance).
            let now: f64 = steps
                .iter()
                .rev()
                .enumerate()
                .map(|(a, s): (usize, &f64)| s * k.get(a + 1).copied().unwrap_or(0.0))
                .sum();
            let before = g.target();
            g.update(now);
            steps.push(g.target() - before);
        }
        // Realised camber of the released steps stays within 0.8 * 0.01 at every instant.
        for t in 0..steps.len() {
            let c: f64 = (0..=t).map(|i| steps[i] * k.get(t - i).copied().unwrap_or(0.0)).sum();
            assert!(c.abs() <= 0.008 + 1e-12, "t = {t}: {c}");
        }
        assert!((g.target() - 1.0).abs() < 1e-9, "reaches the goal: {}", g.target());
        assert!(steps[0] < 0.5, "the first step is governed: {}", steps[0]);
    }

    #[test]
    fn bad_settings_are_refused() {
        for margin in [0.0, 1.5, f64::NAN] {
            let s = GovernorSettings { margin, period: 0.2 };
            assert!(ReferenceGovernor::new(s, 0.45, 0.0, 1.0, 0.01, response()).is_err());
        }
        let s = GovernorSettings { margin: 0.8, period: 0.0 };
        assert!(ReferenceGovernor::new(s, 0.45, 0.0, 1.0, 0.01, response()).is_err());
    }
}
