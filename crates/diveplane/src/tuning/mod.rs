//! One tuning procedure for every law of the comparison (`sweeps/comparison.toml`), the
//! paper's laws (Eq. 13 with the foils held, and the combined controller of Eq. 9-38)
//! included; `diveplane tune` and `diveplane.tune` in Python run it.
//!
//! - **Free parameters** (`free_parameters`): each law's gains, filters and limits, six
//!   at most, searched in log space within two decades either side of the untuned file's
//!   value (gains), or within stated absolute bounds (`tau_d_s` in [1e-3, 1] s,
//!   `theta_max_rad` in [0.05, 1.2] rad). Signs are those of the untuned law. The
//!   baselines are tuned with `feedforward = "reference"` (the paper's laws have it by
//!   construction), so every law has the same two-degree-of-freedom structure.
//! - **Training set**: the nominal plant (the spec's first plant), every condition of the
//!   spec, random seas with seeds [`TRAIN_SEEDS`] (calm, the regular wave, two seas x 2
//!   seeds: 6 runs).
//! - **Objective** (`run_cost`): the mean over the training runs of
//!   `max|z - y_r| / 1 cm + RMS(delta) / camber limit` (the vehicle's limit, 40 mm on the
//!   physical vehicle), every run under the vehicle's actuator limits; a run that stops
//!   (divergence, b* collapse) or a law that cannot be built (e.g. a non-Hurwitz Pi(s))
//!   costs [`FAILED_RUN_COST`] per run.
//! - **Optimiser**: `optimise::minimise` (the start point, a Latin hypercube,
//!   then Nelder-Mead), the same evaluation budget for every law.
//! - **Held out**: random seas with seeds [`HELD_OUT_SEEDS`] on every plant, and the
//!   conditions without random phases on the other plants (the +-25 % plants are never seen in training).
//!
//! Runs go in parallel and are gathered in order, so a result is bit-identical for any
//! thread count. The tuned law is a scenario file whose header records all of the above
//! and the held-out result ([`Tuned::text`]).

use crate::config::{load_toml, resolve_beside, set_toml_path, ConfigError};
use crate::control::pid::{CascadedPid, DepthPid};
use crate::scenario::{ControllerSpec, Scenario, ScenarioFile};
use spec::{camber_rms, in_parallel, variant, Spec};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod optimise;
pub mod spec;

/// Sea seeds of the training set.
pub const TRAIN_SEEDS: [u64; 2] = [1, 2];
/// Sea seeds of the held-out set (on every plant).
pub const HELD_OUT_SEEDS: [u64; 3] = [4, 5, 6];
/// Depth-error scale of the objective (m): 1 cm of max depth error costs 1.
pub const DEPTH_SCALE_M: f64 = 0.01;
/// Cost of a run that stops or a law that cannot be built (per run).
pub const FAILED_RUN_COST: f64 = 1000.0;
/// Camber scale when the vehicle has no camber limit (m): the physical fin's 40 mm.
pub const CAMBER_SCALE_M: f64 = 0.04;
/// Default evaluation budget per law.
pub const DEFAULT_BUDGET: u64 = 30;
/// Gains range over this factor either side of the untuned value.
pub const GAIN_DECADES: f64 = 2.0;

/// One free parameter: a dotted scenario key, its sign, and log bounds on its magnitude.
#[derive(Clone, Debug)]
pub(crate) struct Parameter {
    /// The scenario key (as for `--set`).
    pub key: String,
    /// The untuned value.
    pub start: f64,
    /// Bounds on the magnitude.
    pub low: f64,
    /// Upper bound on the magnitude.
    pub high: f64,
}

impl Parameter {
    fn gain(key: &str, start: f64) -> Self {
        let f = 10f64.powf(GAIN_DECADES);
        Self { key: key.into(), start, low: start.abs() / f, high: start.abs() * f }
    }
    fn bounded(key: &str, start: f64, low: f64, high: f64) -> Self {
        Self { key: key.into(), start, low, high }
    }
    fn value(&self, u: f64) -> f64 {
        let sign = if self.start < 0.0 { -1.0 } else { 1.0 };
        sign * (self.low.ln() + u * (self.high.ln() - self.low.ln())).exp()
    }
    fn unit(&self) -> f64 {
        ((self.start.abs().ln() - self.low.ln()) / (self.high.ln() - self.low.ln())).clamp(0.0, 1.0)
    }
}

/// The free parameters of the law of `scenario`, at their untuned values.
pub(crate) fn free_parameters(scenario: &Scenario) -> Result<Vec<Parameter>, TuneError> {
    let params = law_parameters(scenario).map_err(|message| TuneError::invalid(&scenario.path, message))?;
    // A log-space search cannot start from zero: the file must give a nonzero value.
    if let Some(p) = params.iter().find(|p| !(p.start.is_finite() && p.start != 0.0)) {
        let message = format!(
            "tuning searches {} in log space around its value, which must be finite and nonzero, got {}",
            p.key, p.start
        );
        return Err(TuneError::invalid(&scenario.path, message));
    }
    Ok(params)
}

fn law_parameters(scenario: &Scenario) -> Result<Vec<Parameter>, String> {
    let a = &scenario.analysis;
    let given = |v: Option<f64>, rule: f64| v.unwrap_or(rule);
    Ok(match &scenario.file.controller {
        ControllerSpec::Pid(s) => {
            let r = *DepthPid::tuned(a, s.bandwidth_rad_s).map_err(|e| e.to_string())?.gains();
            vec![
                Parameter::gain("controller.kp", given(s.kp, r.kp)),
                Parameter::gain("controller.ki", given(s.ki, r.ki)),
                Parameter::gain("controller.kd", given(s.kd, r.kd)),
                Parameter::gain("controller.kq", given(s.kq, r.kq)),
                Parameter::gain("controller.ktheta", given(s.ktheta, r.ktheta)),
                Parameter::bounded("controller.tau_d_s", given(s.tau_d_s, r.tau_d), 1e-3, 1.0),
            ]
        }
        ControllerSpec::CascadedPid(s) => {
            let r = *CascadedPid::tuned(a, s.bandwidth_rad_s, s.theta_max_rad).map_err(|e| e.to_string())?.gains();
            vec![
                Parameter::gain("controller.kpz", given(s.kpz, r.kpz)),
                Parameter::gain("controller.kiz", given(s.kiz, r.kiz)),
                Parameter::gain("controller.kpt", given(s.kpt, r.kpt)),
                Parameter::gain("controller.kdt", given(s.kdt, r.kdt)),
                Parameter::gain("controller.kw", given(s.kw, r.kw)),
                Parameter::bounded("controller.theta_max_rad", s.theta_max_rad, 0.05, 1.2),
            ]
        }
        // Only the ratios of Bryson's maxima matter; max_camber_m stays as the scale.
        ControllerSpec::Lqi(s) => vec![
            Parameter::gain("controller.max_depth_error_m", s.max_depth_error_m),
            Parameter::gain("controller.max_heave_velocity_m_s", s.max_heave_velocity_m_s),
            Parameter::gain("controller.max_pitch_rate_rad_s", s.max_pitch_rate_rad_s),
            Parameter::gain("controller.max_pitch_rad", s.max_pitch_rad),
            Parameter::gain("controller.max_integral_m_s", s.max_integral_m_s),
        ],
        ControllerSpec::DorsalOnly(s) => {
            let epsilon = match s.switching {
                crate::scenario::SwitchingSpec::Saturation { epsilon } => epsilon,
                crate::scenario::SwitchingSpec::Sign {} => {
                    return Err("tuning needs switching.kind = \"saturation\"".into())
                }
            };
            vec![
                Parameter::gain("controller.lambda_0", s.lambda_0),
                Parameter::gain("controller.lambda_1", s.lambda_1),
                Parameter::gain("controller.lambda_2", s.lambda_2),
                Parameter::gain("controller.k1", s.k1),
                Parameter::gain("controller.k2", s.k2),
                Parameter::gain("controller.switching.epsilon", epsilon),
            ]
        }
        ControllerSpec::Combined(s) => match &s.depth {
            crate::scenario::DepthSpec::AdaptiveSliding(d) => {
                let phi = d.boundary_layer.ok_or("tuning needs controller.depth.boundary_layer_m_s")?;
                // The sixth parameter: the pitch law's c_1 when the foils are active, the
                // wave-adaptation gain L_2 of Eq. (17) when they are held.
                let sixth = match &s.pitch {
                    crate::scenario::PitchSpec::AdaptivePredictive(p) => Parameter::gain("controller.pitch.c1", p.c1),
                    crate::scenario::PitchSpec::Held {} => Parameter::gain("controller.depth.l2", d.l2),
                };
                vec![
                    Parameter::gain("controller.depth.lambda", d.lambda),
                    Parameter::gain("controller.depth.mu", d.mu),
                    Parameter::gain("controller.depth.k1", d.k1),
                    Parameter::gain("controller.depth.epsilon", d.epsilon),
                    Parameter::gain("controller.depth.boundary_layer_m_s", phi),
                    sixth,
                ]
            }
            _ => return Err("tuning needs controller.depth.law = \"adaptive_sliding\"".into()),
        },
    })
}

/// The cost of one run's outcome (see the module doc).
pub(crate) fn run_cost(outcome: &Result<(f64, f64, f64), String>) -> f64 {
    match outcome {
        Ok((max_err, rms, limit)) => max_err / DEPTH_SCALE_M + rms / limit,
        Err(_) => FAILED_RUN_COST,
    }
}

/// The jobs of a tuning: (label, scenario TOML) for the training and the held-out sets.
type Jobs = Vec<(String, toml::Value)>;

fn job_sets(spec: &Spec, law: &toml::Value) -> Result<(Jobs, Jobs), String> {
    let (mut train, mut held) = (Vec::new(), Vec::new());
    for (pi, p) in spec.plants.iter().enumerate() {
        for c in &spec.conditions {
            for seed in c.seeds(&spec.seeds) {
                let label = format!("{}/{}{}", c.name, p.name, seed.map(|s| format!("/seed {s}")).unwrap_or_default());
                let v = variant(law, c, p, seed)?;
                let training = pi == 0 && seed.is_none_or(|s| TRAIN_SEEDS.contains(&s));
                let held_out = seed.map_or(pi != 0, |s| HELD_OUT_SEEDS.contains(&s));
                if training {
                    train.push((label, v));
                } else if held_out {
                    held.push((label, v));
                }
            }
        }
    }
    Ok((train, held))
}

/// Runs the jobs and returns (mean cost, failures).
fn evaluate(path: &Path, jobs: &[(String, toml::Value)], threads: usize, progress: &dyn Progress) -> (f64, usize) {
    progress.batch(jobs.len());
    let run_done = || progress.run_done();
    let outcomes = in_parallel(
        jobs,
        threads,
        |(_, v)| -> Result<(f64, f64, f64), String> {
            // Once stopped, the runs not yet started are skipped; the tuning then ends.
            if progress.stopped() {
                return Err("stopped".into());
            }
            let file: ScenarioFile = v.clone().try_into().map_err(|e: toml::de::Error| e.to_string())?;
            let s = Scenario::from_file(path, file).map_err(|e| e.to_string())?;
            let r = s.run().map_err(|f| f.error.to_string())?;
            let limit = r.summary.actuators.as_ref().and_then(|a| a.camber_max_m).unwrap_or(CAMBER_SCALE_M);
            Ok((r.summary.max_depth_error_m, camber_rms(&r.samples), limit))
        },
        &run_done,
    );
    let failed = outcomes.iter().filter(|o| o.is_err()).count();
    (outcomes.iter().map(run_cost).sum::<f64>() / jobs.len().max(1) as f64, failed)
}

/// `law` with the parameters at unit-box point `u` and the tuned structure.
fn with_parameters(law: &toml::Value, params: &[Parameter], u: &[f64], baseline: bool) -> Result<toml::Value, String> {
    let mut v = law.clone();
    for (p, x) in params.iter().zip(u) {
        set_toml_path(&mut v, &p.key, toml::Value::Float(p.value(*x)), true)?;
    }
    if baseline {
        set_toml_path(&mut v, "controller.feedforward", toml::Value::String("reference".into()), true)?;
    }
    Ok(v)
}

/// What went wrong in a tuning: a file that cannot be read or built, or a law or spec that
/// cannot be tuned (the message names the field).
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// A spec, law or vehicle file could not be read or built.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The file cannot be tuned as given.
    #[error("{}: {message}", file.display())]
    Invalid {
        /// The spec or law file.
        file: PathBuf,
        /// What is wrong, naming the field.
        message: String,
    },
    /// [`Progress::stopped`] asked for it before the tuning finished.
    #[error("{}: the tuning was stopped before it finished", file.display())]
    Stopped {
        /// The law file.
        file: PathBuf,
    },
}

impl TuneError {
    fn invalid(file: &Path, message: impl Into<String>) -> Self {
        Self::Invalid { file: file.to_path_buf(), message: message.into() }
    }
}

/// Feedback on a tuning's runs: told the size of each batch of runs (the training set once
/// per evaluation, then the held-out set twice) and each run's end, from the worker threads.
pub trait Progress: Sync {
    /// A batch of `runs` runs starts.
    fn batch(&self, runs: usize) {
        let _ = runs;
    }
    /// One run of the batch has finished.
    fn run_done(&self) {}
    /// Whether to stop: the runs not yet started are skipped (those in flight finish) and
    /// [`tune`] gives [`TuneError::Stopped`].
    fn stopped(&self) -> bool {
        false
    }
}

/// No feedback.
impl Progress for () {}

/// How long to search, from where, and on how many threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TuneOptions {
    /// Evaluations of the training objective, the start point included.
    pub budget: usize,
    /// Seed of the optimiser's draws.
    pub seed: u64,
    /// Threads for the runs of an evaluation; the result does not depend on it.
    pub threads: usize,
}

impl Default for TuneOptions {
    fn default() -> Self {
        Self { budget: DEFAULT_BUDGET as usize, seed: 1, threads: 1 }
    }
}

/// The result of tuning one law.
#[derive(Clone, Debug)]
pub struct Tuned {
    /// The tuned scenario file's text, header included. Its `vehicle` path is the law
    /// file's own, relative to the law file's folder: [`Tuned::text_at`] gives the text for
    /// a file elsewhere.
    pub text: String,
    /// Training objective at the start and at the tuned point.
    pub train: (f64, f64),
    /// Held-out objective (and failures) at the start and at the tuned point.
    pub held_out: ((f64, usize), (f64, usize)),
    /// The untuned law file.
    pub law_path: PathBuf,
}

impl Tuned {
    /// The tuned file's text for a file at `out`: the `vehicle` path rewritten relative to
    /// `out`'s folder, which must exist.
    pub fn text_at(&self, out: &Path) -> Result<String, TuneError> {
        relocate(&self.text, &self.law_path, out)
    }
}

/// Tunes the law of `scenario_path` on the conditions of `spec_path` (see the module doc).
pub fn tune(
    scenario_path: &Path,
    spec_path: &Path,
    options: &TuneOptions,
    progress: &dyn Progress,
) -> Result<Tuned, TuneError> {
    let &TuneOptions { budget, seed, threads } = options;
    let spec: Spec = load_toml(spec_path)?;
    if spec.plants.is_empty() || spec.conditions.is_empty() {
        return Err(TuneError::invalid(spec_path, "the spec needs a plant and a condition"));
    }
    let law: toml::Value = load_toml(scenario_path)?;
    let scenario = Scenario::load(scenario_path)?;
    let params = free_parameters(&scenario)?;
    let invalid = |message: String| TuneError::invalid(scenario_path, message);
    let baseline = matches!(
        scenario.file.controller,
        ControllerSpec::Pid(_) | ControllerSpec::CascadedPid(_) | ControllerSpec::Lqi(_)
    );
    let (train, held) = job_sets(&spec, &law).map_err(invalid)?;
    let start: Vec<f64> = params.iter().map(Parameter::unit).collect();
    let cost = |u: &[f64]| -> f64 {
        if progress.stopped() {
            return FAILED_RUN_COST;
        }
        let jobs = with_parameters(&law, &params, u, baseline).and_then(|v| job_sets(&spec, &v));
        match jobs {
            Ok((train, _)) => evaluate(scenario_path, &train, threads, progress).0,
            Err(_) => FAILED_RUN_COST,
        }
    };
    let best = optimise::minimise(cost, &start, budget, seed);
    if progress.stopped() {
        return Err(TuneError::Stopped { file: scenario_path.to_path_buf() });
    }
    let tuned = with_parameters(&law, &params, &best.x, baseline).map_err(invalid)?;
    let start_law = with_parameters(&law, &params, &start, baseline).map_err(invalid)?;
    let held_start = evaluate(scenario_path, &job_sets(&spec, &start_law).map_err(invalid)?.1, threads, progress);
    let held_tuned = evaluate(scenario_path, &job_sets(&spec, &tuned).map_err(invalid)?.1, threads, progress);
    if progress.stopped() {
        return Err(TuneError::Stopped { file: scenario_path.to_path_buf() });
    }
    let name = law.get("name").and_then(|v| v.as_str()).unwrap_or("law");
    let mut header = String::new();
    let _ = writeln!(header, "# {name}, tuned by `diveplane tune` (crates/diveplane/src/tuning/mod.rs) with:");
    let _ = writeln!(
        header,
        "#   diveplane tune {} --spec {} --budget {budget} --seed {seed}",
        scenario_path.display(),
        spec_path.display()
    );
    // Every run is on the law file's own vehicle: the spec sets only seas and plant scales.
    let _ = writeln!(
        header,
        "# Vehicle: {} ({}), the law file's own, in every training and held-out run.",
        scenario.nominal.name,
        law.get("vehicle").and_then(|v| v.as_str()).unwrap_or("?")
    );
    let _ = writeln!(
        header,
        "# Objective: mean over runs of max|z - y_r| / {DEPTH_SCALE_M} m + RMS(camber) / camber limit, actuator limits on; a stopped run costs {FAILED_RUN_COST}."
    );
    let _ = writeln!(
        header,
        "# Optimiser: start point, Latin hypercube, Nelder-Mead; budget {budget} evaluations, seed {seed}."
    );
    let _ = writeln!(
        header,
        "# Training set ({} runs): plant {}, every condition, sea seeds {:?}.",
        train.len(),
        spec.plants[0].name,
        TRAIN_SEEDS
    );
    let _ = writeln!(header, "# Free parameters (untuned -> tuned, log bounds on the magnitude):");
    for (p, u) in params.iter().zip(&best.x) {
        let _ =
            writeln!(header, "#   {} {:.6e} -> {:.6e} in [{:.3e}, {:.3e}]", p.key, p.start, p.value(*u), p.low, p.high);
    }
    if baseline {
        let _ = writeln!(header, "#   controller.feedforward = \"reference\" (fixed for every baseline)");
    }
    let _ = writeln!(
        header,
        "# Training objective: {:.4} at the start point (the untuned file{}) -> {:.4} tuned.",
        best.start_value,
        if baseline { " with the feed-forward on" } else { "" },
        best.value
    );
    let _ = writeln!(
        header,
        "# Held out ({} runs: sea seeds {:?} on every plant, calm and wave on the other plants): {:.4} ({} stopped) at the start point -> {:.4} ({} stopped) tuned.",
        held.len(),
        HELD_OUT_SEEDS,
        held_start.0,
        held_start.1,
        held_tuned.0,
        held_tuned.1
    );
    let mut out = tuned.clone();
    // The tuned gains are set for this vehicle: record its B_21, so a far one is warned.
    if let Some(law) = scenario.closed_loop.depth_law().downcast_ref::<crate::control::AdaptiveSliding>() {
        set_toml_path(&mut out, "controller.depth.set_for_b21", toml::Value::Float(law.b21()), true)
            .map_err(invalid)?;
    }
    if let Some(d) = out.get("description").and_then(|d| d.as_str()).map(|d| format!("{d}, tuned")) {
        set_toml_path(&mut out, "description", toml::Value::String(d), true).map_err(invalid)?;
    }
    // The vehicle path is relative to the untuned file; the tuned file lies in a sibling folder.
    let body = toml::to_string(&out).map_err(|e| invalid(format!("writing the tuned file: {e}")))?;
    Ok(Tuned {
        text: format!("{header}\n{body}"),
        train: (best.start_value, best.value),
        held_out: (held_start, held_tuned),
        law_path: scenario_path.to_path_buf(),
    })
}

/// Rewrites the `vehicle` path of a tuned law for a file in `out_dir`.
fn relocate(text: &str, law_path: &Path, out: &Path) -> Result<String, TuneError> {
    let invalid = |message: String| TuneError::invalid(law_path, message);
    let law: toml::Value =
        toml::from_str(text.split_once("\n\n").map(|x| x.1).unwrap_or(text)).map_err(|e| invalid(e.to_string()))?;
    let vehicle =
        law.get("vehicle").and_then(|v| v.as_str()).ok_or_else(|| invalid("the law has no vehicle".into()))?;
    let absolute = resolve_beside(law_path, Path::new(vehicle));
    let absolute = absolute.canonicalize().map_err(|e| invalid(format!("vehicle: {}: {e}", absolute.display())))?;
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let out_dir =
        parent.canonicalize().map_err(|e| TuneError::invalid(out, format!("its folder {}: {e}", parent.display())))?;
    let relative = relative_path(&out_dir, &absolute);
    let old = format!("vehicle = {}", toml::Value::String(vehicle.into()));
    let new = format!("vehicle = {}", toml::Value::String(relative.display().to_string()));
    Ok(text.replacen(&old, &new, 1))
}

fn relative_path(from_dir: &Path, to: &Path) -> PathBuf {
    let from: Vec<_> = from_dir.components().collect();
    let to_c: Vec<_> = to.components().collect();
    let common = from.iter().zip(&to_c).take_while(|(a, b)| a == b).count();
    let mut p = PathBuf::new();
    for _ in common..from.len() {
        p.push("..");
    }
    for c in &to_c[common..] {
        p.push(c);
    }
    p
}

#[cfg(test)]
mod tests;
