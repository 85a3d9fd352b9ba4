//! `[controller.pitch] law = "adaptive_predictive"`: the discrete adaptive predictive
//! Strouhal law of Eq. (21)-(38) (`crate::control::adaptive_predictive`), the pitch half of
//! a combined controller. Its file table is the law's own [`PredictiveSettings`].

use super::{control_error, ScenarioPitchLaw};
use crate::config::ConfigError;
use crate::control::pitch_model::PitchModel;
use crate::control::{AdaptivePredictive, PredictiveSettings};
use std::path::Path;

/// The law of `settings` on the nominal pitch model, with its errors under `controller.pitch`.
pub(super) fn build(
    path: &Path,
    settings: &PredictiveSettings,
    model: &PitchModel,
) -> Result<ScenarioPitchLaw, ConfigError> {
    let law =
        AdaptivePredictive::new(*settings, &model.predictor).map_err(|e| control_error(path, "controller.pitch", e))?;
    Ok(ScenarioPitchLaw::AdaptivePredictive(law))
}
