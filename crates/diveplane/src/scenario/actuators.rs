//! The camber actuator a scenario flies: the vehicle file's limits, tightened (never
//! loosened) by the scenario's `[actuators]`.

use super::{Scenario, ScenarioFile};
use crate::config::ConfigError;
use crate::vehicle::{CamberActuator, VehicleModel, VehicleParams};
use std::path::{Path, PathBuf};

impl Scenario {
    /// The camber actuator: the vehicle file's limits, each tightened by the scenario's. A
    /// scenario never loosens a limit of the vehicle it flies: a larger camber or rate limit, a
    /// faster servo, or `unlimited` on a limited fin is an error naming both files' keys.
    pub(super) fn camber_actuator(
        path: &Path,
        vehicle_path: &Path,
        file: &ScenarioFile,
        nominal: &VehicleParams,
        plant: &VehicleModel,
    ) -> Result<CamberActuator, ConfigError> {
        let v = &nominal.actuators.camber;
        let spec = file.actuators.clone().unwrap_or_default();
        let from_vehicle = |a: &Option<crate::vehicle::Param>| a.as_ref().map(|p| p.value);
        let (v_max, v_rate, v_lag) = (from_vehicle(&v.max), from_vehicle(&v.rate_max), from_vehicle(&v.lag));
        if spec.unlimited {
            if let Some((key, _)) =
                [("max", v_max), ("rate_max", v_rate), ("lag", v_lag)].iter().find(|(_, x)| x.is_some())
            {
                return Err(ConfigError::invalid(
                    path,
                    "actuators.unlimited",
                    format!(
                        "the vehicle {} sets actuators.camber.{key}, and a scenario may tighten a vehicle's limits but never drop them (for an ideal-fin study, fly a copy of the vehicle file without [actuators.camber])",
                        vehicle_path.display()
                    ),
                ));
            }
        }
        // (scenario key, vehicle key, scenario value, vehicle value, true when the scenario's
        // value is looser: a larger limit or a shorter lag).
        let checks = [
            ("camber_max_m", "max", spec.camber_max_m, v_max, "m", false),
            ("camber_rate_max_m_s", "rate_max", spec.camber_rate_max_m_s, v_rate, "m/s", false),
            ("camber_lag_s", "lag", spec.camber_lag_s, v_lag, "s", true),
        ];
        for (key, vehicle_key, s, vv, unit, lower_is_looser) in checks {
            let (Some(s), Some(vv)) = (s, vv) else { continue };
            let looser = if lower_is_looser { s < vv } else { s > vv };
            if looser {
                return Err(ConfigError::invalid(
                    path,
                    format!("actuators.{key}"),
                    format!(
                        "{} {unit} loosens the vehicle's actuators.camber.{vehicle_key} = {} {unit} ({}): a scenario may only tighten a vehicle's limits",
                        crate::config::number(s),
                        crate::config::number(vv),
                        vehicle_path.display()
                    ),
                ));
            }
        }
        let max = spec.camber_max_m.or(v_max);
        let rate = spec.camber_rate_max_m_s.or(v_rate);
        let lag = spec.camber_lag_s.or(v_lag);
        let where_ = |field: &str| -> (PathBuf, String) {
            let scenario_field = match field {
                "max_m" => ("actuators.camber_max_m", spec.camber_max_m.is_some()),
                "rate_max_m_s" => ("actuators.camber_rate_max_m_s", spec.camber_rate_max_m_s.is_some()),
                _ => ("actuators.camber_lag_s", spec.camber_lag_s.is_some()),
            };
            if scenario_field.1 {
                (path.to_path_buf(), scenario_field.0.to_string())
            } else {
                let vf = match field {
                    "max_m" => "actuators.camber.max",
                    "rate_max_m_s" => "actuators.camber.rate_max",
                    _ => "actuators.camber.lag",
                };
                (vehicle_path.to_path_buf(), vf.to_string())
            }
        };
        let actuator = CamberActuator::new(max, rate, lag).map_err(|e| {
            let (f, name) = where_(e.field);
            ConfigError::invalid(&f, name, e.to_string())
        })?;
        let trim = plant.trim_camber();
        if actuator.max().is_finite() && !(trim.abs() < actuator.max()) {
            let (f, name) = where_("max_m");
            return Err(ConfigError::invalid(
                &f,
                name,
                format!("the limit {} m is below the {:.4e} m of camber the steady trim needs", actuator.max(), trim),
            ));
        }
        Ok(actuator)
    }
}
