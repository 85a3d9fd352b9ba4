//! `kind = "combined"`: the combined controller of Fig. 2, a dorsal depth law (Eq. 13 or
//! Eq. 56) beside a caudal pitch law (held at St*, or Eq. 34-38) on the flapping foils of
//! `[foils]` (Eq. 3-4).

use super::{adaptive_predictive, adaptive_sliding, dorsal_only, reference_feedforward, reference_only};
use super::{BuildContext, BuiltController, ControllerKind, FeedforwardMode, PitchPart, ScenarioPitchLaw};
use super::DorsalOnlySpec;
use crate::control::{PredictiveSettings, SlidingGains};
use crate::config::ConfigError;
use crate::control::pitch_model::PitchModel;
use crate::control::HeldFoils;
use crate::foils::{FoilCoefficientModel, FoilPair, FoilSettings};
use crate::scenario::file::FoilsSpec;
use crate::sim::PitchSetpoint;
use crate::vehicle::VehicleParams;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The combined dorsal + caudal controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CombinedSpec {
    /// Pitch set point theta* before any step (deg) (default 0).
    #[serde(default)]
    pub theta_star_deg: f64,
    /// Step added to theta* (deg) (default 0).
    #[serde(default)]
    pub theta_step_deg: f64,
    /// Time of the step (s) (default 0).
    #[serde(default)]
    pub theta_step_time_s: f64,
    /// Reference feed-forward: Eq. (13) is written in the command's derivatives, so only
    /// `"reference"` applies (default `"reference"`).
    #[serde(default = "reference_feedforward")]
    pub feedforward: FeedforwardMode,
    /// The dorsal-fin depth law.
    pub depth: DepthSpec,
    /// The caudal-foil pitch law.
    pub pitch: PitchSpec,
}

/// The depth law of the combined controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum DepthSpec {
    /// Eq. (9)-(20).
    AdaptiveSliding(SlidingGains),
    /// Eq. (56) (the baseline that needs no pitch control).
    DorsalOnly(DorsalOnlySpec),
}

/// The pitch law of the combined controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum PitchSpec {
    /// Foils held at St*: no pitch control (no fields: an empty struct variant, so that
    /// extra fields are refused).
    Held {},
    /// Eq. (34)-(38).
    AdaptivePredictive(PredictiveSettings),
}

impl ControllerKind for CombinedSpec {
    fn flies_foils(&self) -> bool {
        true
    }

    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        let (path, nominal) = (ctx.path, ctx.nominal);
        reference_only(path, "controller.feedforward", self.feedforward)?;
        let foils_spec = ctx
            .file
            .foils
            .as_ref()
            .ok_or_else(|| ConfigError::invalid(path, "foils", "missing: the combined controller needs [foils]"))?;
        let coefficients = FoilCoefficientModel::from_vehicle(nominal, ctx.vehicle_path)?;
        let foils = build_foils(path, ctx.vehicle_path, foils_spec, coefficients, nominal)?;
        // Both pitch setpoints lie inside the model's validity, |theta| < theta_m.
        let theta_m_deg = nominal.limits.theta_max.value.to_degrees();
        let pitch_deg = |field: &str, v: f64| {
            if v.abs() < theta_m_deg {
                Ok(v)
            } else {
                Err(ConfigError::invalid(
                    path,
                    field,
                    format!("{} deg is outside the plausible range (-{theta_m_deg:.1}, {theta_m_deg:.1}) deg (the vehicle's limits.theta_max)", crate::config::number(v)),
                ))
            }
        };
        let theta0 = pitch_deg("controller.theta_star_deg", self.theta_star_deg)?;
        pitch_deg(
            "controller.theta_step_deg",
            theta0 + super::super::finite(path, "controller.theta_step_deg", self.theta_step_deg)?,
        )?;
        let setpoint = PitchSetpoint {
            initial: theta0.to_radians(),
            step: self.theta_step_deg.to_radians(),
            step_time: super::super::finite(path, "controller.theta_step_time_s", self.theta_step_time_s)?,
        };
        let model = PitchModel::new(ctx.nominal_model, &foils, setpoint.initial);
        let law = match &self.pitch {
            PitchSpec::Held {} => ScenarioPitchLaw::Held(HeldFoils),
            PitchSpec::AdaptivePredictive(p) => adaptive_predictive::build(path, p, &model)?,
        };
        let depth = match &self.depth {
            DepthSpec::DorsalOnly(d) => super::ScenarioDepthLaw::new(dorsal_only::build(
                path,
                "controller.depth",
                d,
                ctx.nominal_model.clone(),
                ctx.analysis,
            )?),
            DepthSpec::AdaptiveSliding(d) => adaptive_sliding::build(path, d, ctx.nominal_model.clone())?,
        };
        Ok(BuiltController { depth, pitch: Some(PitchPart { foils, law, setpoint, model }) })
    }
}

fn build_foils(
    path: &Path,
    vehicle_path: &Path,
    spec: &FoilsSpec,
    model: FoilCoefficientModel,
    nominal: &VehicleParams,
) -> Result<FoilPair, ConfigError> {
    let limits = nominal.foils.as_ref();
    let vehicle_limit = |get: fn(&crate::vehicle::FoilsParams) -> &Option<crate::vehicle::Param>| {
        limits.and_then(|f| get(f).as_ref()).map(|p| p.value)
    };
    if let Some(f_max) = vehicle_limit(|f| &f.frequency_max) {
        if spec.frequency_hz > f_max {
            return Err(ConfigError::invalid(
                path,
                "foils.frequency_hz",
                format!(
                    "{} Hz is above the foil drive's limit of {f_max} Hz ({})",
                    spec.frequency_hz,
                    vehicle_path.display()
                ),
            ));
        }
    }
    // A scenario may tighten a vehicle limit, never loosen it, and its own value is checked
    // first: `f64::min` drops a NaN, so `foils.st_max = nan` once left the vehicle's limit in
    // force silently.
    for (key, v) in [("foils.st_max", spec.st_max), ("foils.a_max_m", spec.a_max_m)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ConfigError::invalid(
                path,
                key,
                format!("must be positive and finite, got {}", crate::config::number(v)),
            ));
        }
    }
    let st_max = vehicle_limit(|f| &f.st_max).map_or(spec.st_max, |v| v.min(spec.st_max));
    let a_max = vehicle_limit(|f| &f.a_max).map_or(spec.a_max_m, |v| v.min(spec.a_max_m));
    let settings = FoilSettings {
        frequency_hz: spec.frequency_hz,
        mode: spec.mode,
        phase: super::super::finite(path, "foils.phase_deg", spec.phase_deg)?.to_radians(),
        speed: nominal.reference.speed.value,
        st_star: spec.st_star,
        st_max,
        a_max,
        tip_acceleration_max: vehicle_limit(|f| &f.tip_acceleration_max).unwrap_or(f64::INFINITY),
    };
    FoilPair::new(model, settings).map_err(|e| match e.field {
        "tip_acceleration_max" => ConfigError::invalid(vehicle_path, "foils.tip_acceleration_max", e.problem),
        field => ConfigError::invalid(path, format!("foils.{field}"), e.problem),
    })
}

