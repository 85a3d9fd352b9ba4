//! `kind = "dorsal_only"`: the dorsal-only law of Eq. (39)-(57) for the non-minimum-phase
//! vehicle (`crate::control::dorsal_only`), caudal fins inactive; also the depth law of a
//! combined controller (`[controller.depth] law = "dorsal_only"`).

use super::{control_error, reference_feedforward, reference_only, BuildContext, BuiltController, ControllerKind};
use super::{FeedforwardMode, ScenarioDepthLaw};
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::control::{DorsalOnlyController, DorsalOnlyGains, Switching};
use crate::scenario::file::yes;
use crate::vehicle::VehicleModel;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// sgn(S) or sat(S/epsilon), each with its own fields.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingSpec {
    /// sgn(S) (no fields: an empty struct variant, so that extra fields are refused).
    Sign {},
    /// sat(S/epsilon).
    Saturation {
        /// Boundary layer epsilon > 0 (m/s²).
        epsilon: f64,
    },
}

/// Settings of the dorsal-only law of Eq. (56).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DorsalOnlySpec {
    /// lambda_0 of Pi(s) [1/s³].
    pub lambda_0: f64,
    /// lambda_1 [1/s²].
    pub lambda_1: f64,
    /// lambda_2 [1/s].
    pub lambda_2: f64,
    /// k_1 [1/s].
    pub k1: f64,
    /// k_2 [m/s³].
    pub k2: f64,
    /// Switching function, e.g. `{ kind = "saturation", epsilon = 0.01 }`.
    pub switching: SwitchingSpec,
    /// Hold the integral of Eq. (52) while the camber is at its limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Stop when |b*| < this fraction of |b*(0)| (default 1e-3).
    #[serde(default)]
    pub min_b_star_fraction: Option<f64>,
    /// Reference feed-forward: Eq. (56) is written in the command's derivatives, so only
    /// `"reference"` applies (default `"reference"`).
    #[serde(default = "reference_feedforward")]
    pub feedforward: FeedforwardMode,
}

impl ControllerKind for DorsalOnlySpec {
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        let law = build(ctx.path, "controller", self, ctx.nominal_model.clone(), ctx.analysis)?;
        Ok(BuiltController { depth: ScenarioDepthLaw::new(law), pitch: None })
    }
}

/// The law of `spec`, with its errors under `prefix` (`controller` or `controller.depth`).
pub(super) fn build(
    path: &Path,
    prefix: &str,
    spec: &DorsalOnlySpec,
    model: VehicleModel,
    analysis: &LinearAnalysis,
) -> Result<DorsalOnlyController, ConfigError> {
    reference_only(path, &format!("{prefix}.feedforward"), spec.feedforward)?;
    let switching = match spec.switching {
        SwitchingSpec::Sign {} => Switching::Sign,
        SwitchingSpec::Saturation { epsilon } => Switching::Saturation { epsilon },
    };
    let gains = DorsalOnlyGains {
        lambda: [spec.lambda_0, spec.lambda_1, spec.lambda_2],
        k1: spec.k1,
        k2: spec.k2,
        switching,
        anti_windup: spec.anti_windup,
        min_b_star_fraction: spec.min_b_star_fraction.unwrap_or(DorsalOnlyGains::default().min_b_star_fraction),
    };
    DorsalOnlyController::new(model, analysis, gains).map_err(|e| control_error(path, prefix, e))
}

