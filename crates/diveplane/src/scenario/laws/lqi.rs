//! `kind = "lqi"`: the baseline LQI on the design model (`crate::control::lqr`), with
//! Bryson's weights from the largest acceptable values, caudal fins inactive.

use super::{
    control_error, feedforward, in_range, integral_max, no_feedforward, BuildContext, BuiltController,
    ControllerKind, FeedforwardSpec, ScenarioDepthLaw, GAIN_MAX,
};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::scenario::file::yes;
use serde::{Deserialize, Serialize};
use std::path::Path;
use crate::control::lqr::{LqiDepth, LqiWeights};

/// The LQI baseline: Bryson's rule from the largest acceptable values.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LqiSpec {
    /// Largest acceptable depth error (m) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_depth_error_m: f64,
    /// Largest acceptable heave velocity (m/s) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_heave_velocity_m_s: f64,
    /// Largest acceptable pitch rate (rad/s) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_pitch_rate_rad_s: f64,
    /// Largest acceptable pitch (rad) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_pitch_rad: f64,
    /// Largest acceptable integral of the depth error (m s) (default 0.2).
    #[serde(default = "default_lqi_02")]
    pub max_integral_m_s: f64,
    /// Largest acceptable camber (m) (default 0.04).
    #[serde(default = "default_lqi_camber")]
    pub max_camber_m: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardSpec,
    /// Conditional integration against the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

fn default_lqi_01() -> f64 {
    0.1
}
fn default_lqi_02() -> f64 {
    0.2
}
fn default_lqi_camber() -> f64 {
    0.04
}

impl ControllerKind for LqiSpec {
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        let law = lqi(ctx.path, self, ctx.analysis)?;
        Ok(BuiltController { depth: ScenarioDepthLaw::new(law), pitch: None })
    }
}

/// The LQI of a `kind = "lqi"` controller.
fn lqi(path: &Path, spec: &LqiSpec, analysis: &LinearAnalysis) -> Result<LqiDepth, ConfigError> {
    let maxima = [
        ("max_depth_error_m", spec.max_depth_error_m),
        ("max_heave_velocity_m_s", spec.max_heave_velocity_m_s),
        ("max_pitch_rate_rad_s", spec.max_pitch_rate_rad_s),
        ("max_pitch_rad", spec.max_pitch_rad),
        ("max_integral_m_s", spec.max_integral_m_s),
        ("max_camber_m", spec.max_camber_m),
    ];
    for (field, v) in maxima {
        in_range(path, field, v, 0.0, GAIN_MAX)?;
    }
    let weights = LqiWeights {
        max_depth_error_m: spec.max_depth_error_m,
        max_heave_velocity_m_s: spec.max_heave_velocity_m_s,
        max_pitch_rate_rad_s: spec.max_pitch_rate_rad_s,
        max_pitch_rad: spec.max_pitch_rad,
        max_integral_m_s: spec.max_integral_m_s,
        max_camber_m: spec.max_camber_m,
        anti_windup: spec.anti_windup,
    };
    let law = LqiDepth::new(analysis, weights).map_err(|e| control_error(path, "controller", e))?;
    law.with_feedforward(feedforward(path, spec.feedforward, analysis)?)
        .with_integral_max(integral_max(path, spec.integral_max_m_s)?)
        .map_err(|e| control_error(path, "controller", e))
}
