//! `kind = "cascaded_pid"`: the baseline cascade, depth error to a pitch set point to
//! camber (`crate::control::pid`), caudal fins inactive, tuned by pole placement; a gain
//! given in the file replaces the rule's value.

use super::{
    control_error, feedforward, gain, integral_max, invalid, no_feedforward, BuildContext, BuiltController,
    ControllerKind, FeedforwardMode, ScenarioDepthLaw, bandwidth,
};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::scenario::file::yes;
use serde::{Deserialize, Serialize};
use std::path::Path;
use crate::control::pid::{CascadedGains, CascadedPid};

/// The cascaded depth-to-pitch PID baseline, tuned by pole placement.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CascadedPidSpec {
    /// Closed-loop bandwidth of the tuning rule (rad/s) (default 0.5).
    #[serde(default = "super::pid::default_bandwidth")]
    pub bandwidth_rad_s: f64,
    /// Limit of the outer loop's pitch set point (rad) (default 0.35).
    #[serde(default = "default_theta_max")]
    pub theta_max_rad: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardMode,
    /// kpz, rad of pitch set point per m (default: the tuning rule's).
    #[serde(default)]
    pub kpz: Option<f64>,
    /// kiz, rad per m s (default: the tuning rule's).
    #[serde(default)]
    pub kiz: Option<f64>,
    /// kpt, m of camber per rad (default: the tuning rule's).
    #[serde(default)]
    pub kpt: Option<f64>,
    /// kdt, m of camber per rad/s (default: the tuning rule's).
    #[serde(default)]
    pub kdt: Option<f64>,
    /// kw, m of camber per m/s (default: the tuning rule's).
    #[serde(default)]
    pub kw: Option<f64>,
    /// Conditional integration against theta_max and the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

fn default_theta_max() -> f64 {
    0.35
}

impl ControllerKind for CascadedPidSpec {
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        bandwidth(ctx, self.bandwidth_rad_s)?;
        let law = cascaded(ctx.path, self, ctx.analysis)?;
        Ok(BuiltController { depth: ScenarioDepthLaw::new(law), pitch: None })
    }
}

/// The cascade of a `kind = "cascaded_pid"` controller.
fn cascaded(
    path: &Path,
    spec: &CascadedPidSpec,
    analysis: &LinearAnalysis,
) -> Result<CascadedPid, ConfigError> {
    if !(spec.theta_max_rad > 0.0 && spec.theta_max_rad < std::f64::consts::FRAC_PI_2) {
        return Err(invalid(path, "theta_max_rad", format!("must be in (0, pi/2), got {}", crate::config::number(spec.theta_max_rad))));
    }
    // The rule is needed only for the gains the file leaves out: a plant on which it fails
    // (a statically stable one can ask for kpt < 0) still flies explicit gains.
    let explicit = [spec.kpz, spec.kiz, spec.kpt, spec.kdt, spec.kw].iter().all(Option::is_some);
    let rule = if explicit {
        CascadedGains { theta_max: spec.theta_max_rad, ..CascadedGains::default() }
    } else {
        *CascadedPid::tuned(analysis, spec.bandwidth_rad_s, spec.theta_max_rad)
            .map_err(|e| control_error(path, "controller", e))?
            .gains()
    };
    let mut g = rule;
    g.kpz = gain(path, "kpz", spec.kpz, rule.kpz)?;
    g.kiz = gain(path, "kiz", spec.kiz, rule.kiz)?;
    g.kpt = gain(path, "kpt", spec.kpt, rule.kpt)?;
    g.kdt = gain(path, "kdt", spec.kdt, rule.kdt)?;
    g.kw = gain(path, "kw", spec.kw, rule.kw)?;
    g.anti_windup = spec.anti_windup;
    let law = CascadedPid::new(g).map_err(|e| control_error(path, "controller", e))?;
    law.with_feedforward(feedforward(path, spec.feedforward, analysis)?)
        .with_integral_max(integral_max(path, spec.integral_max_m_s)?)
        .map_err(|e| control_error(path, "controller", e))
}
