//! `[controller.pitch] law = "adaptive_predictive"`: the discrete adaptive predictive
//! Strouhal law of Eq. (21)-(38) (`crate::control::adaptive_predictive`), the pitch half of
//! a combined controller.

use super::{control_error, ScenarioPitchLaw};
use crate::config::ConfigError;
use crate::control::pitch_model::PitchModel;
use crate::control::{AdaptivePredictive, PredictiveSettings};
use crate::scenario::file::yes;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The adaptive predictive pitch law of Eq. (34)-(38).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PredictiveSpec {
    /// a(k) of Eq. (37), in (0, 2).
    pub a_gain: f64,
    /// c_1 > 0 of Eq. (37).
    pub c1: f64,
    /// lambda_d >= 0 of Eq. (34).
    pub lambda_d: f64,
    /// Run the estimator (default true); false keeps the nominal predictor.
    #[serde(default = "yes")]
    pub adapt: bool,
}

/// The law of `p` on the nominal pitch model, with its errors under `controller.pitch`.
pub(super) fn build(path: &Path, p: &PredictiveSpec, model: &PitchModel) -> Result<ScenarioPitchLaw, ConfigError> {
    let settings = PredictiveSettings { a_gain: p.a_gain, c1: p.c1, lambda_d: p.lambda_d, adapt: p.adapt };
    let law =
        AdaptivePredictive::new(settings, &model.predictor).map_err(|e| control_error(path, "controller.pitch", e))?;
    Ok(ScenarioPitchLaw::AdaptivePredictive(law))
}
