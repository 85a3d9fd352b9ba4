//! The vehicle-computer study of `diveplane paper`: every law of `scenarios/vehicle_computer/`
//! closed at its stated period on the datasheet sensor suite, with each estimator, in calm
//! water, the Section C wave and two seas (seas once per seed). The spec is
//! `sweeps/vehicle_computer.toml`; each cell is a median over seeds, and the report's survival
//! table says which laws finish within the physical camber limit and at what fin demand.

use crate::comparison::{in_parallel, variant, Condition, Plant};
use anyhow::{Context, Result};
use diveplane::config::{load_toml, set_toml_path};
use diveplane::scenario::{Scenario, ScenarioFile, Summary};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The study spec (`sweeps/vehicle_computer.toml`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Spec {
    /// Law scenario files (each with its `[vehicle_computer]` table), relative to the spec.
    pub laws: Vec<PathBuf>,
    /// Estimators each law flies with (`true_state`, `ekf`, `wave_filter`).
    pub estimators: Vec<String>,
    /// Seeds of the sea conditions and of the sensors' noise.
    pub seeds: Vec<u64>,
    /// The physical camber limit a demand is judged against (m): the physical vehicle's.
    pub physical_camber_limit_m: f64,
    #[serde(rename = "condition")]
    pub conditions: Vec<StudyCondition>,
}

/// A condition of the comparison, with the wave filter's peak frequency at encounter.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StudyCondition {
    pub name: String,
    #[serde(default)]
    pub sea: Option<toml::Value>,
    /// omega0 of the wave filter in this condition (rad/s): the sea's peak at encounter.
    pub wave_peak_frequency_rad_s: f64,
}

/// One cell: a law with an estimator in a condition, over seeds.
pub(crate) struct Cell {
    pub law: String,
    pub estimator: String,
    pub condition: String,
    /// The summaries of the runs that finished.
    pub runs: Vec<Summary>,
    /// Runs that stopped, with why.
    pub failures: Vec<String>,
}

/// One run of the study: (law, estimator, condition, law file, scenario).
type Job = (String, String, String, PathBuf, ScenarioFile);

/// Reads the spec and every law file into the runs, in the spec's order (law, estimator,
/// condition, seed).
fn jobs(spec_path: &Path) -> Result<(Spec, Vec<Job>)> {
    let spec: Spec = load_toml(spec_path)?;
    let mut jobs = Vec::new();
    let nominal = Plant { name: "nominal".into(), scale: None };
    for law in &spec.laws {
        let law_path = diveplane::config::resolve_beside(spec_path, law);
        let base: toml::Value = load_toml(&law_path)?;
        let name = base.get("name").and_then(|v| v.as_str()).unwrap_or("law").to_string();
        for estimator in &spec.estimators {
            for c in &spec.conditions {
                let condition = Condition { name: c.name.clone(), waves: None, sea: c.sea.clone() };
                let seeds: Vec<u64> = match condition.seeds(&spec.seeds).as_slice() {
                    [None] => vec![spec.seeds.first().copied().unwrap_or(1)],
                    s => s.iter().flatten().copied().collect(),
                };
                for seed in seeds {
                    let mut v = variant(&base, &condition, &nominal, condition.sea.as_ref().map(|_| seed))?;
                    let mut set = |key: &str, value: toml::Value| {
                        set_toml_path(&mut v, key, value, true).map_err(anyhow::Error::msg)
                    };
                    set("vehicle_computer.estimator", toml::Value::String(estimator.clone()))?;
                    set("vehicle_computer.seed", toml::Value::Integer(seed as i64))?;
                    if estimator == "wave_filter" {
                        let mut t = toml::Table::new();
                        t.insert("wave_peak_frequency_rad_s".into(), c.wave_peak_frequency_rad_s.into());
                        set("vehicle_computer.wave_filter", toml::Value::Table(t))?;
                    }
                    let file: ScenarioFile = v.try_into().with_context(|| {
                        format!("{}: estimator {estimator}, condition {}", law_path.display(), c.name)
                    })?;
                    jobs.push((name.clone(), estimator.clone(), c.name.clone(), law_path.clone(), file));
                }
            }
        }
    }
    Ok((spec, jobs))
}

/// Checks the spec and every law before anything runs: each file is read, and each law is
/// built with its first estimator in its first condition.
pub(crate) fn check(spec_path: &Path) -> Result<()> {
    let (_, jobs) = jobs(spec_path)?;
    let runs = jobs.iter().map(|(_, e, c, path, file)| (path.as_path(), file, format!("estimator {e}, condition {c}")));
    crate::comparison::build_each_law(&format!("vehicle-computer study {}", spec_path.display()), runs)
}

/// Reads the spec, runs every cell on `threads` threads, and returns the cells in the
/// spec's order (law, estimator, condition).
pub(crate) fn run(spec_path: &Path, threads: usize) -> Result<(Spec, Vec<Cell>)> {
    let (spec, jobs) = jobs(spec_path)?;
    let results: Vec<Result<Summary, String>> = in_parallel(&jobs, threads, |(_, _, _, path, file)| {
        let s = Scenario::from_file(path, file.clone()).map_err(|e| e.to_string())?;
        s.run().map(|r| r.summary).map_err(|f| f.error.to_string())
    });
    let mut cells: Vec<Cell> = Vec::new();
    for ((law, estimator, condition, _, _), result) in jobs.into_iter().zip(results) {
        let same = cells.last().is_some_and(|c| c.law == law && c.estimator == estimator && c.condition == condition);
        if !same {
            cells.push(Cell { law, estimator, condition, runs: Vec::new(), failures: Vec::new() });
        }
        let cell = cells.last_mut().expect("pushed");
        match result {
            Ok(s) => cell.runs.push(s),
            Err(e) => cell.failures.push(e),
        }
    }
    Ok((spec, cells))
}

/// The median of `f` over the cell's finished runs.
pub(crate) fn median(cell: &Cell, f: impl Fn(&Summary) -> Option<f64>) -> Option<f64> {
    let mut v: Vec<f64> = cell.runs.iter().filter_map(&f).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// The largest of `f` over the cell's finished runs.
pub(crate) fn largest(cell: &Cell, f: impl Fn(&Summary) -> Option<f64>) -> Option<f64> {
    cell.runs.iter().filter_map(f).filter(|x| x.is_finite()).reduce(f64::max)
}
