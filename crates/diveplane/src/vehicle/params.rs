//! The vehicle file: the Appendix parameters of the paper (nondimensional, as
//! printed) with a unit and a provenance for every value.
//!
//! Coefficients are nondimensional as in Eq. (1): forces by `½ρL²U²`, moments by
//! `½ρL³U²`, mass by `½ρL³`, inertia by `½ρL⁵`. They are converted to SI in one
//! place, [`crate::vehicle::VehicleModel::new`].

use crate::config::{load_toml, ConfigError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Where a value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// Printed in the paper's Appendix.
    Appendix,
    /// Inferred from the paper's printed results (the note says how).
    Inferred,
    /// Calibrated against a printed result (the note says to what).
    Calibrated,
    /// Taken from the wider literature (the note gives the reference).
    Literature,
}

/// One value with its unit and provenance.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// The value, in `unit`.
    pub value: f64,
    /// The unit; `-` for a nondimensional coefficient. Must match the field's unit.
    pub unit: String,
    /// Where the value comes from.
    pub source: Source,
    /// How it was inferred or calibrated, or what the Appendix printed.
    #[serde(default)]
    pub note: Option<String>,
}

/// Reference scales and environment.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Body length L (m).
    pub length: Param,
    /// Held forward speed U [m/s].
    pub speed: Param,
    /// Water density rho [kg/m^3].
    pub density: Param,
    /// Gravitational acceleration g [m/s^2].
    pub gravity: Param,
}

/// Mass properties.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    /// Mass m' [-] (by ½ρL³); neutrally buoyant, so W = B = m g.
    pub mass: Param,
    /// Pitch moment of inertia I_y' [-] (by ½ρL⁵).
    pub iy: Param,
    /// x_GB = x_G - x_B (m); the centre of buoyancy is taken at the origin.
    pub x_gb: Param,
    /// z_GB = z_G - z_B (m) (positive: CG below CB, restoring).
    pub z_gb: Param,
}

/// Nondimensional hydrodynamic derivatives of Eq. (1).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    /// Z_wdot' [-].
    pub z_wdot: Param,
    /// Z_qdot' [-].
    pub z_qdot: Param,
    /// Z_w' [-].
    pub z_w: Param,
    /// Z_q' [-].
    pub z_q: Param,
    /// M_wdot' [-].
    pub m_wdot: Param,
    /// M_qdot' [-].
    pub m_qdot: Param,
    /// M_w' [-].
    pub m_w: Param,
    /// M_q' [-].
    pub m_q: Param,
}

/// Dorsal fin camber effectiveness: either the paper's nondimensional derivatives with a
/// calibrated camber scale, or a fin planform (see [`crate::vehicle::FinPlanform`]).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Camber {
    /// Z_delta' [-]: normal force per unit nondimensional camber.
    #[serde(default)]
    pub z_delta: Option<Param>,
    /// M_delta' [-]: moment per unit nondimensional camber (0 in the paper).
    #[serde(default)]
    pub m_delta: Option<Param>,
    /// Camber (m) that corresponds to a nondimensional camber of 1.
    #[serde(default)]
    pub camber_ref: Option<Param>,
    /// The fins' planform, from which Z_delta follows (instead of the three above).
    #[serde(default)]
    pub fin: Option<FinParams>,
    /// A factor on the fins' force per camber (what `plant.z_delta` scales for a planform).
    #[serde(skip, default = "one")]
    pub fin_scale: f64,
}

fn one() -> f64 {
    1.0
}

/// The planform of the dorsal fins.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FinParams {
    /// Number of fins [-].
    pub count: Param,
    /// Streamwise chord c (m).
    pub chord: Param,
    /// Span outward from the hull (m).
    pub span: Param,
    /// Body-axis position of the fins' centre of pressure (m).
    pub x_position: Param,
    /// Where the planform comes from.
    #[serde(default)]
    pub note: Option<String>,
}

impl FinParams {
    /// The planform in SI.
    pub fn planform(&self) -> crate::vehicle::FinPlanform {
        crate::vehicle::FinPlanform {
            count: self.count.value,
            chord: self.chord.value,
            span: self.span.value,
            x_position: self.x_position.value,
        }
    }
}

/// Breadth stations for the crossflow integral.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Stations {
    /// Body-axis positions (m), tail first, increasing.
    pub x: Vec<f64>,
    /// Breadths (m) at those positions.
    pub b: Vec<f64>,
    /// Always "m".
    pub unit: String,
    /// Provenance.
    pub source: Source,
    /// How the table was obtained.
    #[serde(default)]
    pub note: Option<String>,
}

/// Crossflow drag: `C_D ∫ b(x)(w - xq)|w - xq| dx`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Crossflow {
    /// Crossflow drag coefficient C_D [-].
    pub cd: Param,
    /// A constant breadth (m) from -L/2 to L/2 (give this or `stations`).
    #[serde(default)]
    pub breadth: Option<Param>,
    /// A breadth table (give this or `breadth`).
    #[serde(default)]
    pub stations: Option<Stations>,
}

/// Model validity limits.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// theta_m (rad) < pi/2: a run whose |theta| reaches it stops (Eq. 12 assumes |theta| <= theta_m).
    pub theta_max: Param,
    /// Rated depth (m): no command or initial depth may lie deeper (default [`DEFAULT_RATED_DEPTH_M`](crate::vehicle::DEFAULT_RATED_DEPTH_M)).
    #[serde(default)]
    pub rated_depth: Option<Param>,
}

/// The most crossflow stations: the integral is evaluated piece by piece at every step.
pub use diveplane_core::model::MAX_STATIONS;

/// Which foil coefficient model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FoilModelKind {
    /// The quasi-steady default (`area`, `incidence`).
    QuasiSteady,
    /// A CSV table (`table`).
    Tabulated,
}

/// The caudal foils (optional; needed by the combined dorsal + caudal controller).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FoilsParams {
    /// Coefficient model.
    pub model: FoilModelKind,
    /// Body-axis position x_f of the foils (m) (negative: aft).
    pub x_position: Param,
    /// Planform area of one foil [m^2] (quasi-steady model).
    #[serde(default)]
    pub area: Option<Param>,
    /// Mount incidence beta (rad): foil 1 at +beta, foil 2 at -beta (quasi-steady model).
    #[serde(default)]
    pub incidence: Option<Param>,
    /// CSV table relative to the vehicle file (tabulated model).
    #[serde(default)]
    pub table: Option<std::path::PathBuf>,
    /// The forward speed the table was measured or computed at (m/s); a table's forces hold
    /// at its own speed only, so a vehicle flying at another one is warned.
    #[serde(default)]
    pub measured_at_speed: Option<Param>,
    /// Largest Strouhal number the foil drive reaches [-].
    #[serde(default)]
    pub st_max: Option<Param>,
    /// Largest tip travel A (m).
    #[serde(default)]
    pub a_max: Option<Param>,
    /// Largest flapping frequency (Hz).
    #[serde(default)]
    pub frequency_max: Option<Param>,
    /// Largest peak tip acceleration `2 pi^2 f^2 A` of the flapping drive (m/s^2); at
    /// frequency f it caps the tip travel at `A = a / (2 pi^2 f^2)` (absent: no limit).
    #[serde(default)]
    pub tip_acceleration_max: Option<Param>,
    /// Chord of one foil (m): with `span`, adds the foils' own lift and added mass to the
    /// hull's derivatives (see [`crate::vehicle::Breakdown`]).
    #[serde(default)]
    pub chord: Option<Param>,
    /// Span of one foil (m).
    #[serde(default)]
    pub span: Option<Param>,
    /// Where the model comes from.
    #[serde(default)]
    pub note: Option<String>,
}

impl FoilsParams {
    /// The foils' planform in SI (two foils), if the file gives `chord` and `span`.
    pub fn planform(&self) -> Option<crate::vehicle::FoilPlanform> {
        Some(crate::vehicle::FoilPlanform {
            count: 2.0,
            chord: self.chord.as_ref()?.value,
            span: self.span.as_ref()?.value,
            x_position: self.x_position.value,
        })
    }
}

/// The dorsal camber actuator's limits; any may be absent (no limit).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CamberActuatorParams {
    /// |delta| limit (m).
    #[serde(default)]
    pub max: Option<Param>,
    /// |delta'| limit (m/s); needs `lag`.
    #[serde(default)]
    pub rate_max: Option<Param>,
    /// First-order servo time constant (s).
    #[serde(default)]
    pub lag: Option<Param>,
}

/// Actuators of the vehicle (the foils' limits are in `[foils]`).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    /// The dorsal camber actuator.
    #[serde(default)]
    pub camber: CamberActuatorParams,
}

/// A whole vehicle file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Display name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Reference scales.
    pub reference: Reference,
    /// Mass properties.
    pub mass: MassProperties,
    /// Hydrodynamic derivatives.
    pub hydrodynamics: Hydrodynamics,
    /// Dorsal camber effectiveness.
    pub camber: Camber,
    /// Crossflow drag.
    pub crossflow: Crossflow,
    /// Validity limits.
    pub limits: Limits,
    /// Caudal foils, if the vehicle has them.
    #[serde(default)]
    pub foils: Option<FoilsParams>,
    /// Actuator limits (none: the paper's ideal fin).
    #[serde(default)]
    pub actuators: ActuatorParams,
    /// The sensors of the vehicle computer (none: the laws see the exact state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<SensorsParams>,
}

/// The `[sensors]` table: a named suite of a pressure depth sensor, an IMU and optionally a
/// heave-velocity sensor (docs/sensors.md, [`crate::sensors`]). Every figure is a [`Param`]
/// with its unit and source; the unit is the one the field's name ends with.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsParams {
    /// The suite's name, e.g. the products it is made of.
    pub suite: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The pressure depth sensor.
    pub depth: DepthSensorParams,
    /// The attitude and rate unit.
    pub imu: ImuParams,
    /// The heave-velocity sensor (a DVL), if the vehicle has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heave_velocity: Option<HeaveVelocityParams>,
}

/// `[sensors.depth]`: a pressure depth sensor.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DepthSensorParams {
    /// The product, for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub product: Option<String>,
    /// White noise of one reading, standard deviation (m), >= 0.
    pub sigma_m: Param,
    /// Constant bias (m), finite.
    pub bias_m: Param,
    /// Output resolution (m), >= 0 (0: none).
    pub resolution_m: Param,
    /// Readings per second (Hz), in (0, 10000].
    pub rate_hz: Param,
    /// Station of the pressure port (m, positive towards the nose), within half a length.
    pub x_position_m: Param,
}

/// `[sensors.imu]`: an attitude and rate unit.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ImuParams {
    /// The product, for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub product: Option<String>,
    /// White noise of the pitch, standard deviation (rad), >= 0.
    pub pitch_sigma_rad: Param,
    /// Constant pitch bias (rad), finite.
    pub pitch_bias_rad: Param,
    /// Pitch output resolution (rad), >= 0 (absent or 0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_resolution_rad: Option<Param>,
    /// Gyro rate noise density ((rad/s)/sqrt(Hz), unit `rad/s/sqrt(Hz)`), >= 0.
    pub rate_noise_density_rad_s_sqrt_hz: Param,
    /// Rate random walk of the gyro bias ((rad/s)/sqrt(s), unit `rad/s/sqrt(s)`), >= 0.
    pub rate_bias_walk_rad_s_sqrt_s: Param,
    /// Pitch-rate output resolution (rad/s), >= 0 (absent or 0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_resolution_rad_s: Option<Param>,
    /// Gyro (pitch-rate) readings per second (Hz), in (0, 10000].
    pub rate_hz: Param,
    /// Attitude (pitch) readings per second (Hz), in (0, 10000] (absent: `rate_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude_rate_hz: Option<Param>,
}

/// `[sensors.heave_velocity]`: a heave-velocity sensor (a DVL).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HeaveVelocityParams {
    /// The product, for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub product: Option<String>,
    /// White noise of one reading, standard deviation (m/s), >= 0.
    pub sigma_m_s: Param,
    /// Constant bias (m/s), finite.
    pub bias_m_s: Param,
    /// Readings per second (Hz), in (0, 10000].
    pub rate_hz: Param,
}

impl SensorsParams {
    /// The figures in SI, as [`crate::sensors::SensorSuite::new`] takes them.
    pub fn spec(&self) -> crate::sensors::SuiteSpec {
        let d = &self.depth;
        let i = &self.imu;
        let or_zero = |p: &Option<Param>| p.as_ref().map_or(0.0, |p| p.value);
        crate::sensors::SuiteSpec {
            depth: crate::sensors::DepthSpec {
                sigma_m: d.sigma_m.value,
                bias_m: d.bias_m.value,
                resolution_m: d.resolution_m.value,
                rate_hz: d.rate_hz.value,
                x_position_m: d.x_position_m.value,
            },
            imu: crate::sensors::ImuSpec {
                pitch_sigma_rad: i.pitch_sigma_rad.value,
                pitch_bias_rad: i.pitch_bias_rad.value,
                pitch_resolution_rad: or_zero(&i.pitch_resolution_rad),
                rate_noise_density_rad_s_sqrt_hz: i.rate_noise_density_rad_s_sqrt_hz.value,
                rate_bias_walk_rad_s_sqrt_s: i.rate_bias_walk_rad_s_sqrt_s.value,
                rate_resolution_rad_s: or_zero(&i.rate_resolution_rad_s),
                rate_hz: i.rate_hz.value,
                attitude_rate_hz: i.attitude_rate_hz.as_ref().map_or(i.rate_hz.value, |p| p.value),
            },
            heave_velocity: self.heave_velocity.as_ref().map(|h| crate::sensors::HeaveVelocitySpec {
                sigma_m_s: h.sigma_m_s.value,
                bias_m_s: h.bias_m_s.value,
                rate_hz: h.rate_hz.value,
            }),
        }
    }

    /// Every figure as `(dotted name below the file's root, param, expected unit)`.
    pub(crate) fn fields(&self) -> Vec<(&'static str, &Param, &'static str)> {
        let d = &self.depth;
        let i = &self.imu;
        let mut out = vec![
            ("sensors.depth.sigma_m", &d.sigma_m, "m"),
            ("sensors.depth.bias_m", &d.bias_m, "m"),
            ("sensors.depth.resolution_m", &d.resolution_m, "m"),
            ("sensors.depth.rate_hz", &d.rate_hz, "Hz"),
            ("sensors.depth.x_position_m", &d.x_position_m, "m"),
            ("sensors.imu.pitch_sigma_rad", &i.pitch_sigma_rad, "rad"),
            ("sensors.imu.pitch_bias_rad", &i.pitch_bias_rad, "rad"),
            ("sensors.imu.rate_noise_density_rad_s_sqrt_hz", &i.rate_noise_density_rad_s_sqrt_hz, "rad/s/sqrt(Hz)"),
            ("sensors.imu.rate_bias_walk_rad_s_sqrt_s", &i.rate_bias_walk_rad_s_sqrt_s, "rad/s/sqrt(s)"),
            ("sensors.imu.rate_hz", &i.rate_hz, "Hz"),
        ];
        if let Some(p) = &i.pitch_resolution_rad {
            out.push(("sensors.imu.pitch_resolution_rad", p, "rad"));
        }
        if let Some(p) = &i.rate_resolution_rad_s {
            out.push(("sensors.imu.rate_resolution_rad_s", p, "rad/s"));
        }
        if let Some(p) = &i.attitude_rate_hz {
            out.push(("sensors.imu.attitude_rate_hz", p, "Hz"));
        }
        if let Some(h) = &self.heave_velocity {
            out.push(("sensors.heave_velocity.sigma_m_s", &h.sigma_m_s, "m/s"));
            out.push(("sensors.heave_velocity.bias_m_s", &h.bias_m_s, "m/s"));
            out.push(("sensors.heave_velocity.rate_hz", &h.rate_hz, "Hz"));
        }
        out
    }
}

/// The coefficients a scenario or sweep may scale by name, with their units.
pub const SCALABLE: &[&str] = &[
    "z_wdot", "z_qdot", "z_w", "z_q", "m_wdot", "m_qdot", "m_w", "m_q", "z_delta", "m_delta", "cd", "mass", "iy",
    "z_gb", "x_gb",
];

impl VehicleParams {
    /// Reads and validates a vehicle file.
    ///
    /// ```
    /// use diveplane::vehicle::{VehicleModel, VehicleParams};
    /// let p = VehicleParams::load("../../vehicles/paper.toml".as_ref()).unwrap();
    /// let m = VehicleModel::new(&p);
    /// // At rest and level, the depth does not change (z' = w cos theta - U sin theta).
    /// assert_eq!(m.drift([0.0; 4])[0], 0.0);
    /// ```
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let params: Self = load_toml(path)?;
        params.validate(path)?;
        Ok(params)
    }

    /// Mutable access to a scalable coefficient by its [`SCALABLE`] name.
    pub fn coefficient_mut(&mut self, name: &str) -> Option<&mut f64> {
        let h = &mut self.hydrodynamics;
        Some(match name {
            "z_wdot" => &mut h.z_wdot.value,
            "z_qdot" => &mut h.z_qdot.value,
            "z_w" => &mut h.z_w.value,
            "z_q" => &mut h.z_q.value,
            "m_wdot" => &mut h.m_wdot.value,
            "m_qdot" => &mut h.m_qdot.value,
            "m_w" => &mut h.m_w.value,
            "m_q" => &mut h.m_q.value,
            "z_delta" => match (&mut self.camber.z_delta, &self.camber.fin) {
                (_, Some(_)) => &mut self.camber.fin_scale,
                (Some(z), None) => &mut z.value,
                (None, None) => return None,
            },
            "m_delta" => &mut self.camber.m_delta.as_mut()?.value,
            "cd" => &mut self.crossflow.cd.value,
            "mass" => &mut self.mass.mass.value,
            "iy" => &mut self.mass.iy.value,
            "z_gb" => &mut self.mass.z_gb.value,
            "x_gb" => &mut self.mass.x_gb.value,
            _ => return None,
        })
    }

    /// A copy with the named coefficients multiplied by their factors.
    /// `file` and `field` locate the scale table for error messages.
    pub fn scaled(&self, factors: &BTreeMap<String, f64>, file: &Path, field: &str) -> Result<Self, ConfigError> {
        let mut out = self.clone();
        for (name, &factor) in factors {
            if !factor.is_finite() {
                return Err(ConfigError::invalid(file, format!("{field}.{name}"), "factor is not finite"));
            }
            let slot = out.coefficient_mut(name).ok_or_else(|| {
                ConfigError::invalid(
                    file,
                    format!("{field}.{name}"),
                    format!("unknown coefficient; expected one of {}", SCALABLE.join(", ")),
                )
            })?;
            *slot *= factor;
        }
        out.validate(file)?;
        Ok(out)
    }
}
