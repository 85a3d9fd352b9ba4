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

/// Gains further than this factor from the B_21 they were set for are warned.
pub(crate) const B21_WARNING_FACTOR: f64 = 2.0;

/// A warning when the vehicle's B_21 is more than [`B21_WARNING_FACTOR`] from the one the
/// gains record (`set_for_b21`): Eq. (13) is written in camber units, so its mu, k_1 and
/// epsilon go with 1/B_21 and L_1..L_3 with B_21.
pub(crate) fn b21_warning(law: &AdaptiveSliding) -> Option<String> {
    let set_for = law.gains().set_for_b21?;
    let b21 = law.b21();
    let ratio = b21 / set_for;
    if (1.0 / B21_WARNING_FACTOR..=B21_WARNING_FACTOR).contains(&ratio) {
        return None;
    }
    let how =
        if ratio > 1.0 { format!("{ratio:.3} times larger") } else { format!("{:.3} times smaller", 1.0 / ratio) };
    Some(format!(
        "controller.depth: the gains were set for B_21 = {set_for} 1/s^2 per m of camber (controller.depth.set_for_b21), but this vehicle's B_21 is {b21:.5} ({how}): Eq. (13)'s mu, k1 and epsilon go with 1/B_21 and L_1..L_3 with B_21 (docs/formats.md); rescale them, or run `diveplane tune`"
    ))
}
