//! The sweep file and what it asks for: a base scenario, distributions for any
//! number of parameters (uniform or normal, relative or absolute), full-factorial
//! grids, a sample count and a seed. Sample `m` draws its values from `(seed, m)`
//! alone (a counter-based generator), so results do not depend on threads or shards.

use diveplane::config::{load_toml, resolve_beside, ConfigError};
use diveplane::math::rng::SplitMix64;
use diveplane::scenario::ScenarioFile;
use diveplane::vehicle::SCALABLE;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A sweep file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name of the sweep.
    pub name: String,
    /// What it studies.
    #[serde(default)]
    pub description: Option<String>,
    /// The base scenario, relative to the sweep file.
    pub base: PathBuf,
    /// Monte-Carlo samples (each is run once per grid point).
    pub samples: u64,
    /// Seed of the counter-based generator.
    pub seed: u64,
    /// Runs per output batch (default 256).
    #[serde(default)]
    pub batch_size: Option<usize>,
    /// Random parameters.
    #[serde(default, rename = "parameter")]
    pub parameters: Vec<ParameterSpec>,
    /// Full-factorial grid parameters.
    #[serde(default, rename = "grid")]
    pub grids: Vec<GridSpec>,
}

/// Uniform or normal.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on [low, high].
    Uniform,
    /// Normal with mean and std.
    Normal,
}

/// Relative (a fraction of the base value) or absolute (the value itself).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The draw x gives value = base * (1 + x).
    Relative,
    /// The draw is the value.
    Absolute,
}

/// One random parameter.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Target, e.g. `plant.z_w`, `controller.k1`, `command.lambda_c`, `waves.force_phase_deg`.
    pub name: String,
    /// Distribution.
    pub distribution: Distribution,
    /// Relative or absolute.
    pub mode: Mode,
    /// Uniform lower end.
    #[serde(default)]
    pub low: Option<f64>,
    /// Uniform upper end.
    #[serde(default)]
    pub high: Option<f64>,
    /// Normal mean.
    #[serde(default)]
    pub mean: Option<f64>,
    /// Normal standard deviation.
    #[serde(default)]
    pub std: Option<f64>,
}

/// One grid parameter.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Target, as for [`ParameterSpec::name`].
    pub name: String,
    /// Relative or absolute.
    pub mode: Mode,
    /// The values.
    pub values: Vec<f64>,
}

/// A sweep parameter is `plant.<coefficient>` (a scale on the plant's coefficient),
/// `waves.amplitude_scale` (all three wave amplitudes at once), or the dotted path of any
/// number in the scenario file, e.g. `controller.k1`, `controller.depth.mu`,
/// `foils.frequency_hz`, `controller.switching.epsilon` or `actuators.camber_max_m`.
pub const SPECIAL_TARGETS: &[&str] = &["waves.amplitude_scale"];

/// The most runs one sweep may hold (its ids, manifest and summary).
pub const MAX_RUNS: u64 = 100_000_000;
/// The largest batch: a batch's rows are held in memory (and a merge holds one batch).
pub const MAX_BATCH_SIZE: usize = 1_000_000;

/// A resolved random draw.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Draw {
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, std: f64 },
}

/// A validated parameter.
#[derive(Clone, Debug, PartialEq)]
struct Axis {
    name: String,
    mode: Mode,
    draw: Option<Draw>,
    grid: Vec<f64>,
}

/// A validated sweep: what sample `id` runs.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The sweep file path.
    pub path: PathBuf,
    /// The parsed sweep file.
    pub file: SweepFile,
    /// The base scenario path.
    pub base_path: PathBuf,
    /// The parsed base scenario.
    pub base: ScenarioFile,
    base_value: toml::Value,
    random: Vec<Axis>,
    grids: Vec<Axis>,
}

/// A uniform number in (0, 1) that depends only on (seed, sample, stream): SplitMix64
/// hashes chained, so every draw is a pure function of its coordinates.
pub fn unit(seed: u64, sample: u64, stream: u64) -> f64 {
    let hash = SplitMix64::hash;
    let h = hash(hash(hash(seed) ^ sample) ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
    ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

impl Plan {
    /// Reads and validates a sweep file and its base scenario.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let file: SweepFile = load_toml(path)?;
        let bad = |field: String, problem: String| ConfigError::invalid(path, field, problem);
        if file.samples == 0 {
            return Err(bad("samples".into(), "must be at least 1".into()));
        }
        if file.batch_size == Some(0) {
            return Err(bad("batch_size".into(), "must be at least 1".into()));
        }
        let base_path = resolve_beside(path, &file.base);
        let base_value: toml::Value = diveplane::config::load_referenced(path, "base", &file.base, load_toml)?;
        let base: ScenarioFile = load_toml(&base_path)?;
        let mut random = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        let check_name =
            |i: usize, kind: &str, name: &str, mode: Mode, seen: &mut std::collections::BTreeSet<String>| {
                let field = format!("{kind}[{i}].name");
                if let Some(coef) = name.strip_prefix("plant.") {
                    if !SCALABLE.contains(&coef) {
                        let plants: Vec<String> = SCALABLE.iter().map(|c| format!("plant.{c}")).collect();
                        return Err(bad(
                            field,
                            format!("unknown parameter `{name}`; expected one of {}", plants.join(", ")),
                        ));
                    }
                } else {
                    // The override must land on a number the scenario schema accepts.
                    let mut v = base_value.clone();
                    let probe = if mode == Mode::Relative { 0.0 } else { 1.0 };
                    override_value(&mut v, name, mode, probe).map_err(|m| bad(field.clone(), m))?;
                    v.try_into::<ScenarioFile>().map_err(|e| {
                        bad(field.clone(), format!("`{name}` is not a number of this scenario: {}", e.message().trim()))
                    })?;
                }
                if !seen.insert(name.to_string()) {
                    return Err(bad(field, format!("`{name}` is given twice")));
                }
                Ok(())
            };
        for (i, p) in file.parameters.iter().enumerate() {
            check_name(i, "parameter", &p.name, p.mode, &mut seen)?;
            let f = |k: &str| format!("parameter[{i}].{k}");
            let need = |k: &str, v: Option<f64>| {
                v.filter(|x| x.is_finite())
                    .ok_or_else(|| bad(f(k), format!("missing or not finite for a {:?} distribution", p.distribution)))
            };
            let draw = match p.distribution {
                Distribution::Uniform => {
                    let (low, high) = (need("low", p.low)?, need("high", p.high)?);
                    if low > high {
                        return Err(bad(f("low"), format!("low end {low} is above the high end {high}")));
                    }
                    Draw::Uniform { low, high }
                }
                Distribution::Normal => {
                    let (mean, std) = (need("mean", p.mean)?, need("std", p.std)?);
                    if std < 0.0 {
                        return Err(bad(f("std"), format!("standard deviation {std} is negative")));
                    }
                    Draw::Normal { mean, std }
                }
            };
            random.push(Axis { name: p.name.clone(), mode: p.mode, draw: Some(draw), grid: Vec::new() });
        }
        let mut grids = Vec::new();
        for (i, g) in file.grids.iter().enumerate() {
            check_name(i, "grid", &g.name, g.mode, &mut seen)?;
            if g.values.is_empty() || g.values.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("grid[{i}].values"), "needs at least one finite value".into()));
            }
            grids.push(Axis { name: g.name.clone(), mode: g.mode, draw: None, grid: g.values.clone() });
        }
        // Counts derived from input are checked, and bounded before any work starts.
        let points = grids.iter().try_fold(1u64, |acc, g| acc.checked_mul(g.grid.len() as u64));
        let total = points.and_then(|p| p.checked_mul(file.samples)).filter(|&t| t <= MAX_RUNS);
        if total.is_none() {
            return Err(bad(
                "samples".into(),
                format!("samples x grid points exceeds the limit of {MAX_RUNS} runs per sweep (split it into sweeps)"),
            ));
        }
        if file.batch_size.is_some_and(|b| b > MAX_BATCH_SIZE) {
            return Err(bad(
                "batch_size".into(),
                format!("must be at most {MAX_BATCH_SIZE} (a batch is held in memory)"),
            ));
        }
        Ok(Self { path: path.to_path_buf(), file, base_path, base, base_value, random, grids })
    }

    /// Number of grid points (1 without grids).
    pub fn grid_points(&self) -> u64 {
        self.grids.iter().map(|g| g.grid.len() as u64).product()
    }

    /// Total runs: samples × grid points.
    pub fn total(&self) -> u64 {
        self.file.samples * self.grid_points()
    }

    /// Runs per batch.
    pub fn batch_size(&self) -> usize {
        self.file.batch_size.unwrap_or(256)
    }

    /// Parameter names in column order: random first, then grids.
    pub fn parameter_names(&self) -> Vec<String> {
        self.random.iter().chain(&self.grids).map(|a| a.name.clone()).collect()
    }

    /// The parameter values of run `id` (Monte-Carlo sample `id / grid_points`).
    pub fn values(&self, id: u64) -> Vec<f64> {
        let points = self.grid_points();
        let (sample, mut g) = (id / points, id % points);
        let seed = self.file.seed;
        let mut out = Vec::with_capacity(self.random.len() + self.grids.len());
        for (p, axis) in self.random.iter().enumerate() {
            let p = p as u64;
            out.push(match axis.draw.expect("random axis") {
                Draw::Uniform { low, high } => low + (high - low) * unit(seed, sample, 2 * p),
                Draw::Normal { mean, std } => {
                    let (u1, u2) = (unit(seed, sample, 2 * p), unit(seed, sample, 2 * p + 1));
                    mean + std * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
                }
            });
        }
        for axis in self.grids.iter().rev() {
            let n = axis.grid.len() as u64;
            out.push(axis.grid[(g % n) as usize]);
            g /= n;
        }
        let tail = out.split_off(self.random.len());
        out.extend(tail.into_iter().rev());
        out
    }

    /// The value each parameter takes in the run, from its draw or grid value `values`: for
    /// `plant.<coefficient>` the factor on the nominal coefficient, for
    /// `waves.amplitude_scale` the factor on the amplitudes, for any other path the number
    /// the scenario gets. These are the table's parameter columns (a relative draw of
    /// -0.045 on a base factor of 1 is the factor 0.955).
    pub fn recorded(&self, values: &[f64], nominal: &diveplane::vehicle::VehicleParams) -> Vec<f64> {
        let axes = self.random.iter().chain(&self.grids);
        axes.zip(values)
            .map(|(axis, &x)| match (axis.name.strip_prefix("plant."), axis.mode) {
                (Some(coef), Mode::Relative) => self.base.plant.scale.get(coef).copied().unwrap_or(1.0) * (1.0 + x),
                (Some(coef), Mode::Absolute) => {
                    let mut v = nominal.clone();
                    match v.coefficient_mut(coef).map(|c| *c) {
                        Some(n) if n != 0.0 => x / n,
                        // The run is refused with the reason; the column keeps the value given.
                        _ => x,
                    }
                }
                (None, Mode::Absolute) => x,
                (None, Mode::Relative) if axis.name == "waves.amplitude_scale" => 1.0 + x,
                (None, Mode::Relative) => {
                    let base =
                        axis.name.split('.').try_fold(&self.base_value, |node, key| node.get(key)).and_then(number);
                    base.map_or(x, |mut b| {
                        set(&mut b, Mode::Relative, x);
                        b
                    })
                }
            })
            .collect()
    }

    /// The parameters whose target the scenario schema takes only as an integer
    /// (`sea.seed`, `sea.components`): absolute grids of whole numbers, stored as integers.
    pub fn integer_parameters(&self) -> Vec<String> {
        self.grids
            .iter()
            .filter(|g| g.mode == Mode::Absolute && !g.name.starts_with("plant.") && g.name != "waves.amplitude_scale")
            .filter(|g| g.grid.iter().all(|v| v.fract() == 0.0 && v.abs() < 9.0e15))
            .filter(|g| {
                let mut v = self.base_value.clone();
                override_value(&mut v, &g.name, Mode::Absolute, 0.5).is_ok() && v.try_into::<ScenarioFile>().is_err()
            })
            .map(|g| g.name.clone())
            .collect()
    }

    /// The base scenario with run `id`'s values applied.
    pub fn scenario_file(
        &self,
        values: &[f64],
        nominal: &diveplane::vehicle::VehicleParams,
    ) -> Result<ScenarioFile, String> {
        let axes: Vec<&Axis> = self.random.iter().chain(&self.grids).collect();
        let mut v = self.base_value.clone();
        for (axis, &x) in axes.iter().zip(values) {
            if !axis.name.starts_with("plant.") {
                override_value(&mut v, &axis.name, axis.mode, x)?;
            }
        }
        let mut f: ScenarioFile = v.try_into().map_err(|e: toml::de::Error| e.message().trim().to_string())?;
        for (axis, &x) in axes.iter().zip(values) {
            if let Some(coef) = axis.name.strip_prefix("plant.") {
                scale_plant(&mut f, nominal, coef, axis.mode, x)?;
            }
        }
        Ok(f)
    }
}

fn set(slot: &mut f64, mode: Mode, x: f64) {
    *slot = match mode {
        Mode::Relative => *slot * (1.0 + x),
        Mode::Absolute => x,
    };
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Sets the number at dotted `path` of a scenario's TOML (creating tables for an absolute
/// value), or scales all three wave amplitudes for `waves.amplitude_scale`.
fn override_value(root: &mut toml::Value, path: &str, mode: Mode, x: f64) -> Result<(), String> {
    if path == "waves.amplitude_scale" {
        let waves = root.get_mut("waves").and_then(|w| w.as_table_mut()).ok_or("the base scenario has no [waves]")?;
        let k = match mode {
            Mode::Relative => 1.0 + x,
            Mode::Absolute => x,
        };
        for key in ["force_amplitude_n", "moment_amplitude_nm", "fluid_velocity_amplitude_m_s"] {
            let slot = waves.get_mut(key).ok_or_else(|| format!("[waves] has no `{key}`"))?;
            let old = number(slot).ok_or_else(|| format!("waves.{key} is not a number"))?;
            *slot = toml::Value::Float(old * k);
        }
        return Ok(());
    }
    let current = path.split('.').try_fold(&*root, |node, key| node.get(key)).and_then(number);
    let new = match (mode, current) {
        (Mode::Absolute, _) => x,
        (Mode::Relative, Some(mut old)) => {
            set(&mut old, mode, x);
            old
        }
        (Mode::Relative, None) => {
            return Err(format!("`{path}` is not a number of the base scenario; a relative change needs one"))
        }
    };
    // A whole number is written as an integer, so integer fields (`sea.seed`,
    // `sea.components`) accept it; float fields take integers as well.
    let value = if new.fract() == 0.0 && new.abs() < 9.0e15 {
        toml::Value::Integer(new as i64)
    } else {
        toml::Value::Float(new)
    };
    diveplane::config::set_toml_path(root, path, value, mode == Mode::Absolute).map(|_| ())
}

fn scale_plant(
    f: &mut ScenarioFile,
    nominal: &diveplane::vehicle::VehicleParams,
    coef: &str,
    mode: Mode,
    x: f64,
) -> Result<(), String> {
    let base = f.plant.scale.get(coef).copied().unwrap_or(1.0);
    let factor = match mode {
        Mode::Relative => base * (1.0 + x),
        Mode::Absolute => {
            let mut v = nominal.clone();
            let nominal_value = *v.coefficient_mut(coef).ok_or("unknown coefficient")?;
            if nominal_value == 0.0 {
                return Err(format!("`plant.{coef}` is 0 in the nominal vehicle; an absolute value cannot be a scale"));
            }
            x / nominal_value
        }
    };
    f.plant.scale.insert(coef.to_string(), factor);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_draws_are_pure_and_spread() {
        assert_eq!(unit(1, 2, 3).to_bits(), unit(1, 2, 3).to_bits());
        assert_ne!(unit(1, 2, 3), unit(1, 3, 3));
        let mean: f64 = (0..10_000).map(|i| unit(9, i, 0)).sum::<f64>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.01);
        assert!((0..1000).all(|i| {
            let u = unit(4, i, 1);
            u > 0.0 && u < 1.0
        }));
    }
}
