//! `kind = "lqi"`: the baseline LQI on the design model (`crate::control::lqr`), with
//! Bryson's weights from the largest acceptable values, caudal fins inactive. Its file
//! table is the law's own [`LqiSettings`].

use super::{control_error, in_range, integral_max, invalid, BuildContext, BuiltController, ControllerKind, ScenarioDepthLaw, GAIN_MAX};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::control::ControlError;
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
        if v < 1.0 / GAIN_MAX {
            return Err(invalid(
                path,
                field,
                format!(
                    "{} is below {:e} (Bryson's weight 1 / max^2 would exceed {:e}, past what the Riccati solution resolves)",
                    crate::config::number(v),
                    1.0 / GAIN_MAX,
                    GAIN_MAX * GAIN_MAX
                ),
            ));
        }
    }
    integral_max(path, spec.integral_max_m_s)?;
    LqiDepth::new(analysis, *spec).map_err(|e| design_error(path, e))
}

/// The design's refusal named by the keys of the file: the Riccati solver speaks of its
/// matrices (`a`, `q`, `r`), which are built from the `max_*` values (Q, R) and the vehicle
/// (A, B). A refusal of Q (the sign iteration finds the Hamiltonian ill-conditioned, which
/// the ratio of all six weights decides) names the six maxima, of R `max_camber_m`, and of A
/// or (A, B) the vehicle's design model.
fn design_error(path: &Path, e: ControlError) -> ConfigError {
    const MAXIMA: &str =
        "max_depth_error_m/max_heave_velocity_m_s/max_pitch_rate_rad_s/max_pitch_rad/max_integral_m_s/max_camber_m";
    match &e {
        ControlError::Param(p) => match p.field {
            "q" => invalid(
                path,
                MAXIMA,
                format!("the LQI design from these maxima failed (Bryson's weights 1 / max^2 too far apart for the Riccati solution): {e}"),
            ),
            "r" => invalid(path, "max_camber_m", format!("the LQI weight from it is refused: {e}")),
            "a" | "b" | "(a, b)" => ConfigError::invalid(
                path,
                "controller",
                format!("the vehicle's design model does not admit the LQI: {e}"),
            ),
            _ => control_error(path, "controller", e),
        },
        _ => control_error(path, "controller", e),
    }
}
