//! `[controller.depth] law = "adaptive_sliding"`: the adaptive sliding-mode depth law of
//! Eq. (9)-(20) (`crate::control::adaptive_sliding`), the depth half of a combined
//! controller. Its file table is the law's own [`SlidingGains`].

use super::{control_error, ScenarioDepthLaw};
use crate::config::ConfigError;
use crate::control::{AdaptiveSliding, SlidingGains};
use crate::vehicle::VehicleModel;
use std::path::Path;

/// The law of `gains`, with its errors under `controller.depth`.
pub(super) fn build(path: &Path, gains: &SlidingGains, model: VehicleModel) -> Result<ScenarioDepthLaw, ConfigError> {
    let law = AdaptiveSliding::new(model, *gains).map_err(|e| control_error(path, "controller.depth", e))?;
    Ok(ScenarioDepthLaw::new(law))
}
