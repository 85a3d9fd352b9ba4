//! Scenarios: a file names a vehicle, a command, a controller, waves, foils, a plant
//! perturbation and integrator settings; [`Scenario::load`] validates all of it
//! and [`Scenario::run`] simulates it.

mod file;
mod metrics;

pub use file::*;
pub use metrics::{CombinedMetrics, Summary};

use crate::analysis::{analyze, LinearAnalysis};
use crate::config::{load_toml, resolve_beside, ConfigError};
use crate::control::adaptive_predictive::{AdaptivePredictive, PredictiveSettings};
use crate::control::adaptive_sliding::{AdaptiveSliding, SlidingGains};
use crate::control::pitch_model::PitchModel;
use crate::control::{CommandGenerator, ControlError, DorsalOnlyController, DorsalOnlyGains, Switching};
use crate::disturbance::WaveDisturbance;
use crate::foils::{FoilCoefficientModel, FoilPair};
use crate::sim::combined_loop::{CombinedLoop, CycleLog, CycleState, DepthLaw, PitchLaw, PitchSetpoint};
use crate::sim::{DormandPrince, DorsalLoop, Rk4, Sample, Sampling, SimError, StepStats, Tolerances};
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

/// The closed loop a scenario simulates.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per scenario, never in a hot collection
pub enum ClosedLoop {
    /// The paper's simulations: dorsal-only law, caudal fins inactive.
    DorsalOnly(DorsalLoop),
    /// Dorsal depth law plus caudal pitch law.
    Combined(CombinedLoop),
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
    /// The discrete pitch model of the nominal vehicle (combined controller only).
    pub pitch_model: Option<PitchModel>,
    /// The closed loop.
    pub closed_loop: ClosedLoop,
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
    /// One entry per flap cycle (combined controller with active foils).
    pub cycles: Vec<CycleLog>,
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
        Err(ConfigError::invalid(path, field, format!("value {v} is not finite")))
    }
}

fn positive(path: &Path, field: &str, v: f64) -> Result<f64, ConfigError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::invalid(path, field, format!("must be positive, got {v}")))
    }
}

impl Scenario {
    /// Reads, validates and builds a scenario file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let file: ScenarioFile = load_toml(path)?;
        Self::from_file(path, file)
    }

    /// Builds a scenario from an already-parsed file.
    pub fn from_file(path: &Path, file: ScenarioFile) -> Result<Self, ConfigError> {
        let nominal = VehicleParams::load(&resolve_beside(path, &file.vehicle))?;
        Self::from_parts(path, file, nominal)
    }

    /// Builds a scenario from a parsed file and its already-loaded nominal vehicle
    /// (a sweep loads the vehicle once for all samples).
    pub fn from_parts(path: &Path, file: ScenarioFile, nominal: VehicleParams) -> Result<Self, ConfigError> {
        let vehicle_path = resolve_beside(path, &file.vehicle);
        let plant = nominal.scaled(&file.plant.scale, path, "plant.scale")?;
        let nominal_model = VehicleModel::new(&nominal);
        let plant_model = VehicleModel::new(&plant);
        let analysis =
            analyze(&nominal_model).map_err(|e| ConfigError::invalid(&vehicle_path, "hydrodynamics", e.to_string()))?;

        let i = &file.initial;
        let initial = [
            finite(path, "initial.z_m", i.z_m)?,
            finite(path, "initial.w_m_s", i.w_m_s)?,
            finite(path, "initial.q_rad_s", i.q_rad_s)?,
            finite(path, "initial.theta_rad", i.theta_rad)?,
        ];
        let command = match file.command {
            CommandSpec::FourthOrder { lambda_c, target_depth_m } => CommandGenerator::FourthOrder {
                lambda: positive(path, "command.lambda_c", lambda_c)?,
                initial_depth: initial[0],
                target_depth: finite(path, "command.target_depth_m", target_depth_m)?,
            },
            CommandSpec::SecondOrder { zeta, omega_rad_s, target_depth_m } => CommandGenerator::SecondOrder {
                zeta: positive(path, "command.zeta", zeta)?,
                omega: positive(path, "command.omega_rad_s", omega_rad_s)?,
                initial_depth: initial[0],
                target_depth: finite(path, "command.target_depth_m", target_depth_m)?,
            },
        };
        let waves = file.waves.as_ref().map(|w| Self::build_waves(path, w)).transpose()?;
        let mut pitch_model = None;
        let closed_loop = match &file.controller {
            ControllerSpec::DorsalOnly(spec) => {
                if file.foils.is_some() {
                    return Err(ConfigError::invalid(path, "foils", "the dorsal-only controller keeps the caudal fins inactive; remove [foils] or use kind = \"combined\""));
                }
                let controller = Self::dorsal_only(path, "controller", spec, nominal_model, &analysis)?;
                ClosedLoop::DorsalOnly(DorsalLoop { plant: plant_model, controller, command, waves })
            }
            ControllerSpec::Combined(spec) => {
                let foils_spec = file.foils.as_ref().ok_or_else(|| {
                    ConfigError::invalid(path, "foils", "missing: the combined controller needs [foils]")
                })?;
                let coefficients = FoilCoefficientModel::from_vehicle(&nominal, &vehicle_path)?;
                let foils = Self::build_foils(path, foils_spec, coefficients, nominal.reference.speed.value)?;
                let setpoint = PitchSetpoint {
                    initial: finite(path, "controller.theta_star_deg", spec.theta_star_deg)?.to_radians(),
                    step: finite(path, "controller.theta_step_deg", spec.theta_step_deg)?.to_radians(),
                    step_time: finite(path, "controller.theta_step_time_s", spec.theta_step_time_s)?,
                };
                let model = PitchModel::new(&nominal_model, &foils, setpoint.initial);
                let pitch = match &spec.pitch {
                    PitchSpec::Held => PitchLaw::Held,
                    PitchSpec::AdaptivePredictive(p) => {
                        let settings =
                            PredictiveSettings { a_gain: p.a_gain, c1: p.c1, lambda_d: p.lambda_d, adapt: p.adapt };
                        let ctrl = AdaptivePredictive::new(settings, &model.predictor).map_err(|e| {
                            let field = match e {
                                crate::control::adaptive_predictive::PredictiveError::AGain(_) => "a_gain",
                                crate::control::adaptive_predictive::PredictiveError::C1(_) => "c1",
                                crate::control::adaptive_predictive::PredictiveError::LambdaD(_) => "lambda_d",
                            };
                            ConfigError::invalid(path, format!("controller.pitch.{field}"), e.to_string())
                        })?;
                        PitchLaw::AdaptivePredictive(ctrl)
                    }
                };
                let (depth, estimates) = match &spec.depth {
                    DepthSpec::DorsalOnly(d) => (
                        DepthLaw::DorsalOnly(Self::dorsal_only(path, "controller.depth", d, nominal_model, &analysis)?),
                        [0.0; 5],
                    ),
                    DepthSpec::AdaptiveSliding(d) => {
                        let gains = SlidingGains {
                            lambda: d.lambda,
                            mu: d.mu,
                            k1: d.k1,
                            epsilon: d.epsilon,
                            boundary_layer: d.boundary_layer_m_s,
                            l1: d.l1,
                            l2: d.l2,
                            l3: d.l3,
                            omega_o: d.wave_frequency_rad_s,
                            camber_limit: d.camber_limit_m,
                        };
                        let law = AdaptiveSliding::new(nominal_model, gains).map_err(|e| {
                            let field = match e.name {
                                "boundary_layer" => "boundary_layer_m_s",
                                "camber_limit" => "camber_limit_m",
                                n => n,
                            };
                            ConfigError::invalid(path, format!("controller.depth.{field}"), e.to_string())
                        })?;
                        let e =
                            [d.initial_eta[0], d.initial_eta[1], d.initial_eta[2], d.initial_fd[0], d.initial_fd[1]];
                        (DepthLaw::AdaptiveSliding(law), e)
                    }
                };
                pitch_model = Some(model);
                let cycles = CycleState::at(foils.st_star);
                ClosedLoop::Combined(CombinedLoop {
                    plant: plant_model,
                    depth,
                    pitch,
                    foils,
                    command,
                    waves,
                    setpoint,
                    initial_estimates: estimates,
                    cycles,
                })
            }
        };
        let s = &file.simulation;
        let sampling = Sampling {
            t_end: positive(path, "simulation.duration_s", s.duration_s)?,
            dt: positive(path, "simulation.sample_s", s.sample_s)?,
        };
        let integrator = match s.integrator {
            IntegratorSpec::Rk4 => {
                Integrator::Rk4 { step: positive(path, "simulation.step_s", s.step_s.unwrap_or(1e-3))? }
            }
            IntegratorSpec::Dopri5 => {
                let d = Tolerances::default();
                Integrator::Dopri5(Tolerances {
                    rtol: positive(path, "simulation.rtol", s.rtol.unwrap_or(d.rtol))?,
                    atol: positive(path, "simulation.atol", s.atol.unwrap_or(d.atol))?,
                    h_max: positive(path, "simulation.max_step_s", s.max_step_s.unwrap_or(d.h_max))?,
                    h_min: d.h_min,
                })
            }
        };
        Ok(Self {
            path: path.to_path_buf(),
            nominal,
            plant,
            analysis,
            pitch_model,
            closed_loop,
            initial,
            sampling,
            integrator,
            file,
        })
    }

    /// The target depth z* (m).
    pub fn target_depth(&self) -> f64 {
        match &self.closed_loop {
            ClosedLoop::DorsalOnly(l) => l.command.target_depth(),
            ClosedLoop::Combined(l) => l.command.target_depth(),
        }
    }

    /// The simulated plant.
    pub fn plant_model(&self) -> &VehicleModel {
        match &self.closed_loop {
            ClosedLoop::DorsalOnly(l) => &l.plant,
            ClosedLoop::Combined(l) => &l.plant,
        }
    }

    fn dorsal_only(
        path: &Path,
        prefix: &str,
        spec: &DorsalOnlySpec,
        model: VehicleModel,
        analysis: &LinearAnalysis,
    ) -> Result<DorsalOnlyController, ConfigError> {
        let switching = match (spec.switching, spec.epsilon) {
            (SwitchingSpec::Sign, _) => Switching::Sign,
            (SwitchingSpec::Saturation, Some(epsilon)) => Switching::Saturation { epsilon },
            (SwitchingSpec::Saturation, None) => {
                return Err(ConfigError::invalid(
                    path,
                    format!("{prefix}.epsilon"),
                    "missing: `saturation` needs epsilon > 0",
                ))
            }
        };
        let gains = DorsalOnlyGains {
            lambda: [spec.lambda_0, spec.lambda_1, spec.lambda_2],
            k1: spec.k1,
            k2: spec.k2,
            switching,
            camber_limit: spec.camber_limit_m,
            min_b_star_fraction: spec.min_b_star_fraction.unwrap_or(DorsalOnlyGains::default().min_b_star_fraction),
        };
        DorsalOnlyController::new(model, analysis, gains).map_err(|e| {
            let field = match &e {
                ControlError::NotHurwitz { .. } => format!("{prefix}.lambda_0/lambda_1/lambda_2"),
                ControlError::BadGain { name, .. } => match *name {
                    "camber_limit" => format!("{prefix}.camber_limit_m"),
                    n => format!("{prefix}.{n}"),
                },
                ControlError::BStarTooSmall { .. } => prefix.to_string(),
            };
            ConfigError::invalid(path, field, e.to_string())
        })
    }

    fn build_foils(
        path: &Path,
        spec: &FoilsSpec,
        model: FoilCoefficientModel,
        speed: f64,
    ) -> Result<FoilPair, ConfigError> {
        let f = positive(path, "foils.frequency_hz", spec.frequency_hz)?;
        let st_max = positive(path, "foils.st_max", spec.st_max)?;
        let a_max = positive(path, "foils.a_max_m", spec.a_max_m)?;
        let st_star = positive(path, "foils.st_star", spec.st_star)?;
        if st_star > st_max {
            return Err(ConfigError::invalid(path, "foils.st_star", format!("must not exceed st_max = {st_max}")));
        }
        let pair = FoilPair {
            model,
            omega: 2.0 * std::f64::consts::PI * f,
            phases: FoilPair::phases_for(spec.mode, finite(path, "foils.phase_deg", spec.phase_deg)?.to_radians()),
            speed,
            st_star,
            st_max,
            a_max,
        };
        if pair.tip_travel(st_star) > a_max {
            return Err(ConfigError::invalid(
                path,
                "foils.a_max_m",
                format!("the operating point needs A* = {:.4} m", pair.tip_travel(st_star)),
            ));
        }
        if let FoilCoefficientModel::Tabulated(t) = &pair.model {
            let (lo, hi) = t.range();
            if st_max > hi || lo > 0.0 {
                return Err(ConfigError::invalid(
                    path,
                    "foils.st_max",
                    format!("the foil table covers St {lo}..{hi}; it must cover 0..st_max = {st_max}"),
                ));
            }
        }
        Ok(pair)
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
            fluid_velocity_amplitude: f("fluid_velocity_amplitude_m_s", w.fluid_velocity_amplitude_m_s)?,
            fluid_velocity_phase: f("fluid_velocity_phase_deg", w.fluid_velocity_phase_deg)?.to_radians(),
        })
    }

    /// Simulates the scenario.
    pub fn run(&self) -> Result<RunResult, RunFailure> {
        let target = self.target_depth();
        let (samples, cycles, combined, outcome) = match &self.closed_loop {
            ClosedLoop::DorsalOnly(l) => {
                let (samples, outcome) = match self.integrator {
                    Integrator::Rk4 { step } => l.run(&mut Rk4::new(step), self.initial, self.sampling),
                    Integrator::Dopri5(tol) => l.run(&mut DormandPrince::new(tol), self.initial, self.sampling),
                };
                (samples, Vec::new(), None, outcome)
            }
            ClosedLoop::Combined(l) => {
                let run = match self.integrator {
                    Integrator::Rk4 { step } => l.run(&mut Rk4::new(step), self.initial, self.sampling),
                    Integrator::Dopri5(tol) => l.run(&mut DormandPrince::new(tol), self.initial, self.sampling),
                };
                let metrics = CombinedMetrics::new(&run.samples, &run.cycles, run.clip_count, run.estimate_max_abs);
                (run.samples, run.cycles, Some(metrics), run.outcome)
            }
        };
        match outcome {
            Ok(stats) => {
                let mut summary = Summary::from_samples(&samples, target, stats);
                summary.combined = combined;
                Ok(RunResult { samples, cycles, stats, summary })
            }
            Err(error) => Err(RunFailure { error, partial: samples }),
        }
    }
}
