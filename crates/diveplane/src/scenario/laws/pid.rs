//! `kind = "pid"`: the baseline depth PID with pitch damping (`crate::control::pid`),
//! caudal fins inactive. Its tuning rule (pole placement on the design model) gives every
//! gain, a gain given in the file replaces the rule's value, and the reference feed-forward
//! and the integral clamp are added when asked for.

use super::{
    control_error, feedforward, gain, in_range, integral_max, no_feedforward, BuildContext, BuiltController,
    ControllerKind, FeedforwardMode, ScenarioDepthLaw, TAU_D_MAX_S, bandwidth,
};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::scenario::file::yes;
use serde::{Deserialize, Serialize};
use std::path::Path;
use crate::control::pid::DepthPid;

/// The depth PID baseline, tuned by pole placement on the design model.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Closed-loop bandwidth of the tuning rule (rad/s) (default 0.5).
    #[serde(default = "default_bandwidth")]
    pub bandwidth_rad_s: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardMode,
    /// kp, m of camber per m (default: the tuning rule's).
    #[serde(default)]
    pub kp: Option<f64>,
    /// ki, m of camber per m s (default: the tuning rule's).
    #[serde(default)]
    pub ki: Option<f64>,
    /// kd, m of camber per m/s (default: the tuning rule's).
    #[serde(default)]
    pub kd: Option<f64>,
    /// Derivative filter time constant tau_d (s) (default: the tuning rule's).
    #[serde(default)]
    pub tau_d_s: Option<f64>,
    /// kq, m of camber per rad/s (default: the tuning rule's).
    #[serde(default)]
    pub kq: Option<f64>,
    /// ktheta, m of camber per rad (default: the tuning rule's).
    #[serde(default)]
    pub ktheta: Option<f64>,
    /// Conditional integration against the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

pub(super) fn default_bandwidth() -> f64 {
    crate::control::pid::DEFAULT_BANDWIDTH
}

impl ControllerKind for PidSpec {
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        bandwidth(ctx, self.bandwidth_rad_s)?;
        let law = pid(ctx.path, self, ctx.analysis)?;
        Ok(BuiltController { depth: ScenarioDepthLaw::new(law), pitch: None })
    }
}

/// The depth PID of a `kind = "pid"` controller.
fn pid(path: &Path, spec: &PidSpec, analysis: &LinearAnalysis) -> Result<DepthPid, ConfigError> {
    let rule =
        *DepthPid::tuned(analysis, spec.bandwidth_rad_s).map_err(|e| control_error(path, "controller", e))?.gains();
    let mut g = rule;
    g.kp = gain(path, "kp", spec.kp, rule.kp)?;
    g.ki = gain(path, "ki", spec.ki, rule.ki)?;
    g.kd = gain(path, "kd", spec.kd, rule.kd)?;
    g.kq = gain(path, "kq", spec.kq, rule.kq)?;
    g.ktheta = gain(path, "ktheta", spec.ktheta, rule.ktheta)?;
    if let Some(t) = spec.tau_d_s {
        g.tau_d = in_range(path, "tau_d_s", t, 0.0, TAU_D_MAX_S)?;
    }
    g.anti_windup = spec.anti_windup;
    let law = DepthPid::new(g).map_err(|e| control_error(path, "controller", e))?;
    law.with_feedforward(feedforward(path, spec.feedforward, analysis)?)
        .with_integral_max(integral_max(path, spec.integral_max_m_s)?)
        .map_err(|e| control_error(path, "controller", e))
}
