//! The dorsal camber actuator, part of the plant: a magnitude limit, and optionally a
//! first-order servo lag with a rate limit. The controller's command δ_c becomes the
//! applied camber δ of Eq. (1):
//!
//! ```text
//! without a lag:  δ = clamp(δ_c, -δ_max, δ_max)
//! with a lag τ:   δ' = clamp((clamp(δ_c, -δ_max, δ_max) - δ) / τ, -δ'_max, δ'_max)
//! ```
//! The foils' limits (Strouhal range, tip travel) are those of [`crate::foils::FoilPair`].

use crate::param::ParamError;
/// The camber actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CamberActuator {
    max: f64,
    rate_max: f64,
    lag: Option<f64>,
}

impl Default for CamberActuator {
    fn default() -> Self {
        Self::ideal()
    }
}

impl CamberActuator {
    /// No limit and no lag: δ = δ_c (the paper's simulations).
    pub fn ideal() -> Self {
        Self { max: f64::INFINITY, rate_max: f64::INFINITY, lag: None }
    }

    /// An actuator with an optional magnitude limit δ_max (m), rate limit δ'_max (m/s) and
    /// servo time constant τ (s). A rate limit needs a lag.
    ///
    /// ```
    /// use diveplane::vehicle::CamberActuator;
    /// let a = CamberActuator::new(Some(0.04), Some(0.2), Some(0.05)).unwrap();
    /// assert_eq!(a.clip(0.1), 0.04);
    /// // A rate limit without a servo lag has nothing to act on.
    /// assert_eq!(CamberActuator::new(None, Some(0.2), None).unwrap_err().field, "rate_max_m_s");
    /// ```
    pub fn new(max: Option<f64>, rate_max: Option<f64>, lag: Option<f64>) -> Result<Self, ParamError> {
        let check = |field, v: Option<f64>| match v {
            Some(value) if !(value > 0.0 && value.is_finite()) => {
                Err(ParamError::requires(field, "positive and finite", value))
            }
            _ => Ok(v),
        };
        let max = check("max_m", max)?.unwrap_or(f64::INFINITY);
        let rate_max = check("rate_max_m_s", rate_max)?;
        let lag = check("lag_s", lag)?;
        if rate_max.is_some() && lag.is_none() {
            return Err(ParamError::new(
                "rate_max_m_s",
                "is a camber rate limit, which needs a servo time constant (lag_s)",
            ));
        }
        Ok(Self { max, rate_max: rate_max.unwrap_or(f64::INFINITY), lag })
    }

    /// δ_max (m); infinite without a limit.
    pub fn max(&self) -> f64 {
        self.max
    }
    /// δ'_max (m/s); infinite without a limit.
    pub fn rate_max(&self) -> f64 {
        self.rate_max
    }
    /// The servo time constant (s), if the actuator has one.
    pub fn lag(&self) -> Option<f64> {
        self.lag
    }
    /// Whether the applied camber is a state of the loop (it is when there is a lag).
    pub(crate) fn has_state(&self) -> bool {
        self.lag.is_some()
    }
    /// Whether any limit is set.
    pub(crate) fn is_limited(&self) -> bool {
        self.max.is_finite() || self.rate_max.is_finite()
    }

    /// The command clipped to ±δ_max.
    pub fn clip(&self, command: f64) -> f64 {
        command.clamp(-self.max, self.max)
    }

    /// δ' of the lagged actuator at applied camber `applied` and command `command`.
    pub fn rate(&self, applied: f64, command: f64) -> f64 {
        let tau = self.lag.unwrap_or(f64::MIN_POSITIVE);
        ((self.clip(command) - applied) / tau).clamp(-self.rate_max, self.rate_max)
    }

    /// The corners of the limits at applied camber `applied` and command `command`, as
    /// values whose zeros mark them (δ_c = ∓δ_max; the servo's rate at ∓δ'_max), into `out`
    /// (room for 4); returns how many.
    pub(crate) fn corners(&self, applied: f64, command: f64, out: &mut [f64]) -> usize {
        let mut n = 0;
        if self.max.is_finite() {
            (out[0], out[1]) = (command + self.max, command - self.max);
            n = 2;
        }
        if let (Some(tau), true) = (self.lag, self.rate_max.is_finite()) {
            let rate = (self.clip(command) - applied) / tau;
            (out[n], out[n + 1]) = (rate + self.rate_max, rate - self.rate_max);
            n += 2;
        }
        n
    }

    /// Whether the actuator is at a limit: the command is past δ_max, or the servo is rate-limited.
    pub(crate) fn at_limit(&self, applied: f64, command: f64) -> bool {
        command.abs() > self.max || (self.has_state() && self.rate(applied, command).abs() >= self.rate_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_passes_the_command_through_bit_for_bit() {
        let a = CamberActuator::ideal();
        for c in [0.0, -0.0, 1e-300, -3.7, 1e300] {
            assert_eq!(a.clip(c).to_bits(), c.to_bits());
            assert!(!a.at_limit(c, c));
        }
    }

    #[test]
    fn the_corners_are_where_the_limits_start_to_bind() {
        let mut g = [0.0; 4];
        assert_eq!(CamberActuator::ideal().corners(0.0, 0.3, &mut g), 0);
        let clip_only = CamberActuator::new(Some(0.04), None, None).unwrap();
        assert_eq!(clip_only.corners(0.0, 0.04, &mut g), 2);
        assert_eq!(g[1], 0.0, "the command at +max is a corner");
        // With the servo: 0.01 m away at tau = 0.05 s is 0.2 m/s, twice the rate limit.
        let servo = CamberActuator::new(Some(0.04), Some(0.1), Some(0.05)).unwrap();
        assert_eq!(servo.corners(0.0, 0.01, &mut g), 4);
        assert!((g[3] - 0.1).abs() < 1e-15 && g[2] > 0.0, "{g:?}");
        servo.corners(0.0, 0.005, &mut g);
        assert!(g[3].abs() < 1e-15, "0.005 m away is exactly the limit: {g:?}");
    }

    #[test]
    fn limits_clip_and_are_reported() {
        let a = CamberActuator::new(Some(0.01), Some(0.1), Some(0.05)).unwrap();
        assert_eq!(a.clip(0.5), 0.01);
        assert!(a.at_limit(0.0, 0.5));
        // 0.01 m away with tau = 0.05 s asks for 0.2 m/s: rate-limited to 0.1.
        assert_eq!(a.rate(0.0, 0.01), 0.1);
        assert!((a.rate(0.0, 0.002) - 0.04).abs() < 1e-15);
        assert!(!a.at_limit(0.0, 0.002));
    }

    #[test]
    fn bad_limits_are_refused() {
        assert_eq!(
            CamberActuator::new(Some(0.0), None, None),
            Err(ParamError::requires("max_m", "positive and finite", 0.0))
        );
        assert!(CamberActuator::new(Some(f64::INFINITY), None, None).is_err());
        assert_eq!(
            CamberActuator::new(None, Some(0.1), None),
            Err(ParamError::new("rate_max_m_s", "is a camber rate limit, which needs a servo time constant (lag_s)"))
        );
        assert!(CamberActuator::new(None, None, Some(f64::NAN)).is_err());
    }
}
