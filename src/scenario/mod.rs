//! Scenarios: a file names a vehicle, a command, a controller, waves, a plant
//! perturbation and integrator settings; [`Scenario::load`] validates all of it
//! and [`Scenario::run`] simulates it.

mod file;
mod metrics;

pub use file::*;
pub use metrics::Summary;

use crate::analysis::{analyze, LinearAnalysis};
use crate::config::{load_toml, resolve_beside, ConfigError};
use crate::control::{
    CommandGenerator, ControlError, DorsalOnlyController, DorsalOnlyGains, Switching,
};
use crate::disturbance::WaveDisturbance;
use crate::sim::{
    DormandPrince, DorsalLoop, Rk4, Sample, Sampling, SimError, StepStats, Tolerances,
};
use crate::vehicle::{VehicleModel, VehicleParams};
use std::path::{Path, PathBuf};

/// Integrator choice, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Fixed step (s).
    Rk4 {
        /// Step (s).
        step: f64,
    },
    /// Adaptive.
    Dopri5(Tolerances),
}

/// A validated, ready-to-run scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The file it came from.
    pub path: PathBuf,
    /// The parsed file.
    pub file: ScenarioFile,
    /// The nominal vehicle (the controller's model).
    pub nominal: VehicleParams,
    /// The simulated plant's parameters.
    pub plant: VehicleParams,
    /// Linear analysis of the nominal model.
    pub analysis: LinearAnalysis,
    /// The closed loop.
    pub closed_loop: DorsalLoop,
    /// Initial plant state.
    pub initial: [f64; 4],
    /// Output sampling.
    pub sampling: Sampling,
    /// Integrator.
    pub integrator: Integrator,
}

/// The result of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Samples on the output grid.
    pub samples: Vec<Sample>,
    /// Integrator counters.
    pub stats: StepStats,
    /// Metrics.
    pub summary: Summary,
}

/// A run that stopped early: the error, and the samples taken before it.
#[derive(Clone, Debug, thiserror::Error)]
#[error("{error}")]
pub struct RunFailure {
    /// Why it stopped (time and state included).
    pub error: SimError,
    /// Samples up to the failure.
    pub partial: Vec<Sample>,
}

fn finite(path: &Path, field: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::invalid(
            path,
            field,
            format!("value {v} is not finite"),
        ))
    }
}

fn positive(path: &Path, field: &str, v: f64) -> Result<f64, ConfigError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::invalid(
            path,
            field,
            format!("must be positive, got {v}"),
        ))
    }
}

impl Scenario {
    /// Reads, validates and builds a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let file: ScenarioFile = load_toml(path)?;
        Self::from_file(path, file)
    }

    /// Builds a scenario from an already-parsed file (e.g. one modified by a sweep).
    pub fn from_file(path: &Path, file: ScenarioFile) -> Result<Self, ConfigError> {
        let vehicle_path = resolve_beside(path, &file.vehicle);
        let nominal = VehicleParams::load(&vehicle_path)?;
        let plant = nominal.scaled(&file.plant.scale, path, "plant.scale")?;
        let nominal_model = VehicleModel::new(&nominal);
        let plant_model = VehicleModel::new(&plant);
        let analysis = analyze(&nominal_model)
            .map_err(|e| ConfigError::invalid(&vehicle_path, "hydrodynamics", e.to_string()))?;

        let i = &file.initial;
        let initial = [
            finite(path, "initial.z_m", i.z_m)?,
            finite(path, "initial.w_m_s", i.w_m_s)?,
            finite(path, "initial.q_rad_s", i.q_rad_s)?,
            finite(path, "initial.theta_rad", i.theta_rad)?,
        ];
        let command = match file.command {
            CommandSpec::FourthOrder {
                lambda_c,
                target_depth_m,
            } => CommandGenerator::FourthOrder {
                lambda: positive(path, "command.lambda_c", lambda_c)?,
                initial_depth: initial[0],
                target_depth: finite(path, "command.target_depth_m", target_depth_m)?,
            },
            CommandSpec::SecondOrder {
                zeta,
                omega_rad_s,
                target_depth_m,
            } => CommandGenerator::SecondOrder {
                zeta: positive(path, "command.zeta", zeta)?,
                omega: positive(path, "command.omega_rad_s", omega_rad_s)?,
                initial_depth: initial[0],
                target_depth: finite(path, "command.target_depth_m", target_depth_m)?,
            },
        };
        let controller = Self::build_controller(path, &file.controller, nominal_model, &analysis)?;
        let waves = file
            .waves
            .as_ref()
            .map(|w| Self::build_waves(path, w))
            .transpose()?;
        let s = &file.simulation;
        let sampling = Sampling {
            t_end: positive(path, "simulation.duration_s", s.duration_s)?,
            dt: positive(path, "simulation.sample_s", s.sample_s)?,
        };
        let integrator = match s.integrator {
            IntegratorSpec::Rk4 => Integrator::Rk4 {
                step: positive(path, "simulation.step_s", s.step_s.unwrap_or(1e-3))?,
            },
            IntegratorSpec::Dopri5 => {
                let d = Tolerances::default();
                Integrator::Dopri5(Tolerances {
                    rtol: positive(path, "simulation.rtol", s.rtol.unwrap_or(d.rtol))?,
                    atol: positive(path, "simulation.atol", s.atol.unwrap_or(d.atol))?,
                    h_max: positive(
                        path,
                        "simulation.max_step_s",
                        s.max_step_s.unwrap_or(d.h_max),
                    )?,
                    h_min: d.h_min,
                })
            }
        };
        Ok(Self {
            path: path.to_path_buf(),
            nominal,
            plant,
            analysis,
            closed_loop: DorsalLoop {
                plant: plant_model,
                controller,
                command,
                waves,
            },
            initial,
            sampling,
            integrator,
            file,
        })
    }

    fn build_controller(
        path: &Path,
        spec: &ControllerSpec,
        model: VehicleModel,
        analysis: &LinearAnalysis,
    ) -> Result<DorsalOnlyController, ConfigError> {
        let ControllerSpec::DorsalOnly {
            lambda_0,
            lambda_1,
            lambda_2,
            k1,
            k2,
            switching,
            epsilon,
            camber_limit_m,
            min_b_star_fraction,
        } = *spec;
        let switching = match (switching, epsilon) {
            (SwitchingSpec::Sign, _) => Switching::Sign,
            (SwitchingSpec::Saturation, Some(epsilon)) => Switching::Saturation { epsilon },
            (SwitchingSpec::Saturation, None) => {
                return Err(ConfigError::invalid(
                    path,
                    "controller.epsilon",
                    "missing: `saturation` needs epsilon > 0",
                ))
            }
        };
        let gains = DorsalOnlyGains {
            lambda: [lambda_0, lambda_1, lambda_2],
            k1,
            k2,
            switching,
            camber_limit: camber_limit_m,
            min_b_star_fraction: min_b_star_fraction
                .unwrap_or(DorsalOnlyGains::default().min_b_star_fraction),
        };
        DorsalOnlyController::new(model, analysis, gains).map_err(|e| {
            let field = match &e {
                ControlError::NotHurwitz { .. } => {
                    "controller.lambda_0/lambda_1/lambda_2".to_string()
                }
                ControlError::BadGain { name, .. } => match *name {
                    "camber_limit" => "controller.camber_limit_m".to_string(),
                    n => format!("controller.{n}"),
                },
                ControlError::BStarTooSmall { .. } => "controller".to_string(),
            };
            ConfigError::invalid(path, field, e.to_string())
        })
    }

    fn build_waves(path: &Path, w: &WaveSpec) -> Result<WaveDisturbance, ConfigError> {
        let f = |field: &str, v: f64| finite(path, &format!("waves.{field}"), v);
        Ok(WaveDisturbance {
            frequency: positive(path, "waves.frequency_rad_s", w.frequency_rad_s)?,
            decay: f("decay_per_m", w.decay_per_m)?,
            force_amplitude: f("force_amplitude_n", w.force_amplitude_n)?,
            force_phase: f("force_phase_deg", w.force_phase_deg)?.to_radians(),
            moment_amplitude: f("moment_amplitude_nm", w.moment_amplitude_nm)?,
            moment_phase: f("moment_phase_deg", w.moment_phase_deg)?.to_radians(),
            fluid_velocity_amplitude: f(
                "fluid_velocity_amplitude_m_s",
                w.fluid_velocity_amplitude_m_s,
            )?,
            fluid_velocity_phase: f("fluid_velocity_phase_deg", w.fluid_velocity_phase_deg)?
                .to_radians(),
        })
    }

    /// Simulates the scenario.
    pub fn run(&self) -> Result<RunResult, RunFailure> {
        let (samples, outcome) = match self.integrator {
            Integrator::Rk4 { step } => {
                self.closed_loop
                    .run(&mut Rk4::new(step), self.initial, self.sampling)
            }
            Integrator::Dopri5(tol) => {
                self.closed_loop
                    .run(&mut DormandPrince::new(tol), self.initial, self.sampling)
            }
        };
        match outcome {
            Ok(stats) => {
                let summary =
                    Summary::from_samples(&samples, self.closed_loop.command.target_depth(), stats);
                Ok(RunResult {
                    samples,
                    stats,
                    summary,
                })
            }
            Err(error) => Err(RunFailure {
                error,
                partial: samples,
            }),
        }
    }
}
