//! The law comparison of `diveplane paper`: every law of `scenarios/comparison/` against
//! every condition (calm, the Section C wave of Eq. 2, irregular seas) and plant (nominal,
//! +-25 % as in Section B), seas once per seed, so that each cell is a median with its
//! spread. The spec is `sweeps/comparison.toml`; its `tuned` laws (the files `diveplane
//! tune --all` writes) run beside the untuned ones.

use anyhow::{Context, Result};
use diveplane::config::{load_toml, set_toml_path};
use diveplane::scenario::{Scenario, ScenarioFile, Summary};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The comparison spec (`sweeps/comparison.toml`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Spec {
    /// Law scenario files, relative to the spec.
    pub laws: Vec<PathBuf>,
    /// The same laws after `diveplane tune`, relative to the spec (default none).
    #[serde(default)]
    pub tuned: Vec<PathBuf>,
    /// Seeds of the sea conditions.
    pub seeds: Vec<u64>,
    #[serde(rename = "condition")]
    pub conditions: Vec<Condition>,
    #[serde(rename = "plant")]
    pub plants: Vec<Plant>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Condition {
    pub name: String,
    #[serde(default)]
    pub waves: Option<toml::Value>,
    #[serde(default)]
    pub sea: Option<toml::Value>,
}

impl Condition {
    /// The sea seeds this condition runs with: every seed for a random sea, none (one run)
    /// for calm water, a `[waves]` wave or a regular train, which have no random phases.
    pub(crate) fn seeds(&self, seeds: &[u64]) -> Vec<Option<u64>> {
        let random = self.sea.as_ref().is_some_and(|s| s.get("spectrum").and_then(|k| k.as_str()) != Some("regular"));
        if random {
            seeds.iter().map(|&s| Some(s)).collect()
        } else {
            vec![None]
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Plant {
    pub name: String,
    #[serde(default)]
    pub scale: Option<toml::Value>,
}

/// A law's scenario (as TOML) in condition `c` on plant `p`, with sea seed `seed`.
pub(crate) fn variant(base: &toml::Value, c: &Condition, p: &Plant, seed: Option<u64>) -> Result<toml::Value> {
    let mut v = base.clone();
    let set = |v: &mut toml::Value, key: &str, value: toml::Value| {
        set_toml_path(v, key, value, true).map_err(anyhow::Error::msg)
    };
    if let Some(w) = &c.waves {
        set(&mut v, "waves", w.clone())?;
    }
    if let Some(s) = &c.sea {
        set(&mut v, "sea", s.clone())?;
        if let Some(seed) = seed {
            set(&mut v, "sea.seed", toml::Value::Integer(seed as i64))?;
        }
    }
    if let Some(scale) = &p.scale {
        set(&mut v, "plant.scale", scale.clone())?;
    }
    Ok(v)
}

/// `f` on every job on `threads` threads; the results keep the jobs' order whatever the
/// thread count.
pub(crate) fn in_parallel<T: Sync, R: Send>(jobs: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let chunk = jobs.len().div_ceil(threads.max(1)).max(1);
    crate::progress::count(jobs.len() as u64);
    let f = &|job: &T| {
        let r = f(job);
        crate::progress::tick();
        r
    };
    std::thread::scope(|scope| {
        let handles: Vec<_> =
            jobs.chunks(chunk).map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<_>>())).collect();
        handles.into_iter().flat_map(|h| h.join().expect("a comparison run panicked")).collect()
    })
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

/// RMS of the applied camber over a run's samples (m): the camber effort of the tuning
/// objective and of the report.
pub(crate) fn camber_rms(samples: &[diveplane::sim::Sample]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    (samples.iter().map(|s| s.delta * s.delta).sum::<f64>() / samples.len() as f64).sqrt()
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
