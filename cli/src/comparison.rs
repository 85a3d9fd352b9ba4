//! The law comparison of `diveplane paper`: every law of `scenarios/comparison/` against
//! every condition (calm, the Section C wave of Eq. 2, irregular seas) and plant (nominal,
//! +-25 % as in Section B), seas once per seed, so that each cell is a median with its
//! spread. The spec is `sweeps/comparison.toml`; its `tuned` laws (the files `diveplane
//! tune --all` writes) run beside the untuned ones.

use anyhow::{Context, Result};
use diveplane::config::load_toml;
use diveplane::scenario::{Scenario, ScenarioFile, Summary};
use std::path::{Path, PathBuf};

pub(crate) use diveplane::tuning::spec::{camber_rms, Condition, Plant, Spec};

/// A law's scenario (as TOML) in condition `c` on plant `p`, with sea seed `seed`.
pub(crate) fn variant(base: &toml::Value, c: &Condition, p: &Plant, seed: Option<u64>) -> Result<toml::Value> {
    diveplane::tuning::spec::variant(base, c, p, seed).map_err(anyhow::Error::msg)
}

/// `f` on every job on `threads` threads, counted on the progress line; the results keep
/// the jobs' order whatever the thread count.
pub(crate) fn in_parallel<T: Sync, R: Send>(jobs: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    crate::progress::count(jobs.len() as u64);
    diveplane::tuning::spec::in_parallel(jobs, threads, f, &crate::progress::tick)
}

/// One cell: a law in a condition on a plant, over seeds.
pub(crate) struct Cell {
    /// The law's scenario name.
    pub law: String,
    /// Whether this is the law after `diveplane tune` (the spec's `tuned` list).
    pub tuned: bool,
    /// The condition's name.
    pub condition: String,
    /// The plant's name.
    pub plant: String,
    /// The summaries of the runs that finished.
    pub runs: Vec<Summary>,
    /// RMS of the applied camber over each finished run (m), as `runs`.
    pub camber_rms: Vec<f64>,
    /// Runs that stopped, with why.
    pub failures: Vec<String>,
}

/// One run of the comparison: (law, tuned, condition, plant, law file, scenario).
type Job = (String, bool, String, String, PathBuf, ScenarioFile);

/// Reads the spec and every law file into the runs, in the spec's order (law, condition,
/// plant, seed).
fn jobs(spec_path: &Path) -> Result<Vec<Job>> {
    let spec: Spec = load_toml(spec_path)?;
    let mut jobs = Vec::new();
    let laws = spec.laws.iter().map(|l| (l, false)).chain(spec.tuned.iter().map(|l| (l, true)));
    for (law, tuned) in laws {
        let law_path = diveplane::config::resolve_beside(spec_path, law);
        let base: toml::Value = load_toml(&law_path)?;
        let name = base.get("name").and_then(|v| v.as_str()).unwrap_or("law").to_string();
        for c in &spec.conditions {
            for p in &spec.plants {
                for seed in c.seeds(&spec.seeds) {
                    let file: ScenarioFile = variant(&base, c, p, seed)?
                        .try_into()
                        .with_context(|| format!("{}: condition {}, plant {}", law_path.display(), c.name, p.name))?;
                    jobs.push((name.clone(), tuned, c.name.clone(), p.name.clone(), law_path.clone(), file));
                }
            }
        }
    }
    Ok(jobs)
}

/// Checks the spec and every law before anything runs: each file is read, and each law is
/// built in its first condition and plant (a law that cannot be built there is a broken
/// file, not a result of the comparison).
pub(crate) fn check(spec_path: &Path) -> Result<()> {
    let jobs = jobs(spec_path)?;
    let runs = jobs.iter().map(|(_, _, c, p, path, file)| (path.as_path(), file, format!("condition {c}, plant {p}")));
    build_each_law(&format!("law comparison {}", spec_path.display()), runs)
}

/// Builds the first run of each law file of `runs` (law file, scenario, where in the spec),
/// so that a broken law stops `paper` before its first run.
pub(crate) fn build_each_law<'a>(
    spec: &str,
    runs: impl Iterator<Item = (&'a Path, &'a ScenarioFile, String)>,
) -> Result<()> {
    let mut seen: Vec<&Path> = Vec::new();
    for (path, file, place) in runs {
        if !seen.contains(&path) {
            seen.push(path);
            Scenario::from_file(path, file.clone()).with_context(|| format!("{spec}: {place}"))?;
        }
    }
    Ok(())
}

/// Reads the spec, runs every cell on `threads` threads, and returns the cells in the
/// spec's order (law, condition, plant).
pub(crate) fn run(spec_path: &Path, threads: usize) -> Result<Vec<Cell>> {
    let jobs = jobs(spec_path)?;
    let results: Vec<Result<(Summary, f64), String>> = in_parallel(&jobs, threads, |(_, _, _, _, path, file)| {
        let s = Scenario::from_file(path, file.clone()).map_err(|e| e.to_string())?;
        s.run().map(|r| (r.summary, camber_rms(&r.samples))).map_err(|f| f.error.to_string())
    });
    let mut cells: Vec<Cell> = Vec::new();
    for ((law, tuned, condition, plant, _, _), result) in jobs.into_iter().zip(results) {
        let same = cells
            .last()
            .is_some_and(|c| c.law == law && c.tuned == tuned && c.condition == condition && c.plant == plant);
        if !same {
            cells.push(Cell {
                law,
                tuned,
                condition,
                plant,
                runs: Vec::new(),
                camber_rms: Vec::new(),
                failures: Vec::new(),
            });
        }
        let cell = cells.last_mut().expect("pushed");
        match result {
            Ok((s, rms)) => {
                cell.runs.push(s);
                cell.camber_rms.push(rms);
            }
            Err(e) => cell.failures.push(e),
        }
    }
    Ok(cells)
}

/// The header lines (`# ...`) of each tuned law's file, by law name, in the spec's order.
pub(crate) fn tuned_headers(spec_path: &Path) -> Result<Vec<(String, Vec<String>)>> {
    let spec: Spec = load_toml(spec_path)?;
    let mut out = Vec::new();
    for law in &spec.tuned {
        let path = diveplane::config::resolve_beside(spec_path, law);
        let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
        let v: toml::Value = toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
        let name = v.get("name").and_then(|n| n.as_str()).unwrap_or("law").to_string();
        let lines = text.lines().take_while(|l| l.starts_with('#')).map(|l| l.trim_start_matches("# ").to_string());
        out.push((name, lines.collect()));
    }
    Ok(out)
}

/// (median, min, max) of `f` over the cell's runs.
pub(crate) fn spread(cell: &Cell, f: impl Fn(&Summary) -> f64) -> Option<(f64, f64, f64)> {
    median_range(cell.runs.iter().map(f).collect())
}

/// (median, min, max) of the cell's camber RMS (m).
pub(crate) fn camber_rms_spread(cell: &Cell) -> Option<(f64, f64, f64)> {
    median_range(cell.camber_rms.clone())
}

fn median_range(v: Vec<f64>) -> Option<(f64, f64, f64)> {
    let mut v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
    Some((median, v[0], v[n - 1]))
}
