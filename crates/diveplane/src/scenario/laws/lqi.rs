//! `kind = "lqi"`: the baseline LQI on the design model (`crate::control::lqr`), with
//! Bryson's weights from the largest acceptable values, caudal fins inactive. Its file
//! table is the law's own [`LqiSettings`].

use super::{control_error, in_range, integral_max, BuildContext, BuiltController, ControllerKind, ScenarioDepthLaw, GAIN_MAX};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use std::path::Path;
pub(super) use crate::control::lqr::LqiSettings;
use crate::control::lqr::LqiDepth;

impl ControllerKind for LqiSettings {
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        let law = lqi(ctx.path, self, ctx.analysis)?;
        Ok(BuiltController { depth: ScenarioDepthLaw::new(law), pitch: None })
    }
}

/// The LQI of a `kind = "lqi"` controller: its maxima bounded, its design by the law.
fn lqi(path: &Path, spec: &LqiSettings, analysis: &LinearAnalysis) -> Result<LqiDepth, ConfigError> {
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
    integral_max(path, spec.integral_max_m_s)?;
    LqiDepth::new(analysis, *spec).map_err(|e| control_error(path, "controller", e))
}
