//! Robustness campaigns over diveplane scenarios: Monte-Carlo and grid sweeps over a base scenario, run in
//! parallel (rayon), streamed to Parquet in bounded batches, resumable after an
//! interruption, and shardable across machines (`--shard K/N`, merged by
//! [`merge`]). Run `id`'s result depends only on the sweep file and `id`.

#![warn(missing_docs)]

mod merge;
pub mod plan;
pub mod stats;
pub mod store;

use std::sync::Arc;

use diveplane::config::resolve_beside;
use diveplane::scenario::{Scenario, Summary};
use diveplane::sim::{lanes, SimError};
use diveplane::vehicle::VehicleParams;
use plan::Plan;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stats::SweepSummary;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use store::{Layout, Row, Status};

pub use merge::merge;

/// Metric columns of a sweep over `base`: every metric of its `summary.json`.
pub fn metric_names(base: &diveplane::scenario::ScenarioFile) -> Vec<String> {
    let combined = matches!(base.controller, diveplane::scenario::ControllerSpec::Combined(_));
    diveplane::scenario::Summary::metric_names(combined).iter().map(|k| k.to_string()).collect()
}

/// `K/N`: run the ids with `id % N == K`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, 0-based.
    pub index: u64,
    /// N >= 1.
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard must be K/N with 0 <= K < N, got {s:?}");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (k.trim().parse::<u64>().map_err(|_| bad())?, n.trim().parse::<u64>().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// What identifies a sweep's output directory: the inputs' text and the shard.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Sweep name.
    pub name: String,
    /// The sweep file's text.
    pub sweep: String,
    /// The base scenario's text.
    pub base: String,
    /// The vehicle file's text.
    pub vehicle: String,
    /// Total runs of the whole sweep.
    pub total: u64,
    /// Runs per batch.
    pub batch_size: usize,
    /// This directory's shard.
    pub shard: Shard,
    /// Parameter columns.
    pub params: Vec<String>,
    /// Metric columns.
    pub metrics: Vec<String>,
    /// The parameter columns stored as integers (absent in a sweep without any).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub integer_params: Vec<String>,
}

/// A progress callback: (runs done, runs of this shard, failed so far).
pub type Progress = Arc<dyn Fn(u64, u64, u64) + Send + Sync>;

/// Options of one sweep invocation.
#[derive(Clone)]
pub struct SweepOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Shard of the sweep.
    pub shard: Shard,
    /// Continue an interrupted sweep in `out` (or start it there, if `out` holds nothing yet).
    pub resume: bool,
    /// Also write runs.csv.
    pub csv: bool,
    /// Called after every run with (runs done, runs of this shard, failed so far).
    pub progress: Option<Progress>,
    /// Set (e.g. by a signal handler) to stop after the batch in flight.
    pub stop: Option<Arc<AtomicBool>>,
    /// Stop after this many batches (tests of interruption).
    pub stop_after_batches: Option<usize>,
}

/// Why a sweep could not run or finish.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// Bad input file.
    #[error(transparent)]
    Config(#[from] diveplane::config::ConfigError),
    /// Output problem.
    #[error(transparent)]
    Store(#[from] store::StoreError),
    /// A file or folder of the output could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// `--out` already holds output that this command would overwrite.
    #[error("{}: already holds {what}; {hint} (nothing was overwritten)", dir.display())]
    OutputExists {
        /// The folder.
        dir: PathBuf,
        /// What it holds.
        what: &'static str,
        /// What to do instead.
        hint: &'static str,
    },
    /// `--resume` (or a merge) met output from a different sweep.
    #[error("{}: {problem}; nothing was changed", dir.display())]
    DifferentSweep {
        /// The folder.
        dir: PathBuf,
        /// How it differs.
        problem: String,
    },
    /// The merged rows do not hold every sample id exactly once.
    #[error("{problem} (sample id {id} of 0..{total})")]
    Ids {
        /// The first offending id.
        id: u64,
        /// The sweep's total.
        total: u64,
        /// missing, duplicated or out of range.
        problem: &'static str,
    },
    /// Bad options (threads, directories).
    #[error("{0}")]
    Options(String),
    /// Stopped by a signal (or the test knob) after writing every finished batch.
    #[error("interrupted after {done} of {total} runs; every finished batch is in {dir}; rerun with --resume")]
    Interrupted {
        /// Runs on disk.
        done: usize,
        /// Runs of this shard.
        total: usize,
        /// The directory.
        dir: String,
    },
}

/// What a `sweep.json` that cannot be read as a manifest is (a refusal once said only
/// `EOF while parsing ...`).
const MANIFEST_HINT: &str = "this sweep.json is truncated or not written by diveplane sweep (an interrupted copy?)";
/// What `sweep-merge` needs.
const MERGE_HINT: &str = "sweep-merge needs the --out folders of finished `diveplane sweep --shard K/N` runs";

fn io_err(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// Everything a worker needs to run one sample.
struct Runner<'a> {
    plan: &'a Plan,
    nominal: &'a VehicleParams,
    metrics: Vec<&'a str>,
}

/// Runs a worker takes at a time: four lanes of `sim::lanes`, refilled as runs end.
const GROUP: usize = 16;

/// A run whose scenario was built, or the row of one that could not be.
enum Built {
    Ready { id: u64, params: Vec<f64>, scenario: Box<Scenario> },
    Failed(Row),
}

impl Runner<'_> {
    /// The scenario of run `id`, with the parameters its row records.
    fn build(&self, id: u64) -> Built {
        let draws = self.plan.values(id);
        // The row holds what the run used (a factor, a seed), not the raw draw.
        let params = self.plan.recorded(&draws, self.nominal);
        let file = match self.plan.scenario_file(&draws, self.nominal) {
            Ok(f) => f,
            Err(m) => return Built::Failed(self.failed(id, params, Status::Error, m)),
        };
        match Scenario::from_parts(&self.plan.base_path, file, self.nominal.clone()) {
            Ok(s) => Built::Ready { id, params, scenario: Box::new(s) },
            Err(e) => Built::Failed(self.failed(id, params, Status::Error, e.to_string())),
        }
    }

    fn failed(&self, id: u64, params: Vec<f64>, status: Status, message: String) -> Row {
        Row { id, params, metrics: vec![None; self.metrics.len()], status, message }
    }

    /// The rows of runs `ids`, in order. Metrics only: the samples stream into them and none
    /// is kept. Loops that `sim::lanes` covers run four at a time in its lanes, which give
    /// each run the bits of `Scenario::run_summary` (a test); the others, and any run that
    /// fails there, run alone, so that a failure's row carries the scalar run's error.
    fn run_group(&self, ids: &[u64], progress: &(dyn Fn(usize) + Sync)) -> Vec<Row> {
        let built: Vec<Built> = ids.iter().map(|&id| self.build(id)).collect();
        progress(built.iter().filter(|b| matches!(b, Built::Failed(_))).count());
        let ready: Vec<&Scenario> = built
            .iter()
            .filter_map(|b| match b {
                Built::Ready { scenario, .. } => Some(&**scenario),
                Built::Failed(_) => None,
            })
            .collect();
        // A run that fails in the lanes runs again alone, for the scalar run's error; a group
        // the lanes refuse (laws that differ, say) runs alone in parallel.
        let summaries: Vec<Result<Summary, Box<SimError>>> =
            match lanes::run_with_progress(&ready, lanes::Control::PerLane, &mut |n| progress(n)) {
                Ok(r) => r
                    .summaries
                    .into_iter()
                    .zip(&ready)
                    .map(|(lane, s)| match lane {
                        Ok(summary) => Ok(summary),
                        Err(_) => s.run_summary(),
                    })
                    .collect(),
                Err(_) => ready
                    .par_iter()
                    .map(|s| {
                        let summary = s.run_summary();
                        progress(1);
                        summary
                    })
                    .collect(),
            };
        drop(ready);
        let mut summaries = summaries.into_iter();
        built
            .into_iter()
            .map(|b| match b {
                Built::Failed(row) => row,
                Built::Ready { id, params, .. } => {
                    let summary = summaries.next().expect("one summary per built scenario");
                    self.row(id, params, summary)
                }
            })
            .collect()
    }

    fn row(&self, id: u64, params: Vec<f64>, summary: Result<Summary, Box<SimError>>) -> Row {
        match summary {
            Ok(summary) => {
                Row { id, metrics: summary.values(&self.metrics), params, status: Status::Ok, message: String::new() }
            }
            Err(error) => {
                let status = if error.is_divergence() {
                    Status::Diverged
                } else if error.is_controller_failure() {
                    Status::ControllerFailed
                } else {
                    Status::Error
                };
                self.failed(id, params, status, error.to_string())
            }
        }
    }
}

fn part_path(out: &Path, batch: usize) -> PathBuf {
    out.join("parts").join(format!("batch-{batch:06}.parquet"))
}

fn manifest_for(plan: &Plan, shard: Shard) -> Result<Manifest, SweepError> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| io_err(p, e));
    let vehicle_path = resolve_beside(&plan.base_path, &plan.base.vehicle);
    Ok(Manifest {
        name: plan.file.name.clone(),
        sweep: read(&plan.path)?,
        base: read(&plan.base_path)?,
        vehicle: read(&vehicle_path)?,
        total: plan.total(),
        batch_size: plan.batch_size(),
        shard,
        params: plan.parameter_names(),
        metrics: metric_names(&plan.base),
        integer_params: plan.integer_parameters(),
    })
}

/// The fingerprint every table of a sweep directory carries: of its whole manifest
/// (the inputs' text, total, batch size and shard).
pub(crate) fn fingerprint_of(m: &Manifest) -> String {
    store::fingerprint(&serde_json::to_vec(m).unwrap_or_default())
}

/// Checks that `rows` hold exactly the ids of `expected`, in order.
fn same_ids(rows: &[Row], expected: &[u64]) -> Result<(), String> {
    if rows.len() != expected.len() {
        return Err(format!("holds {} runs, the batch has {}", rows.len(), expected.len()));
    }
    match rows.iter().zip(expected).find(|(r, &id)| r.id != id) {
        Some((r, id)) => Err(format!("holds run {} where run {id} belongs", r.id)),
        None => Ok(()),
    }
}

/// The layout of a manifest's tables.
pub fn layout_of(m: &Manifest) -> Layout {
    Layout { params: m.params.clone(), metrics: m.metrics.clone(), integer_params: m.integer_params.clone() }
}

/// Reads a sweep file, its base scenario and vehicle, and builds the base once: what [`run`]
/// checks before its first run, for callers (`diveplane paper`) that check every input first.
pub fn check(sweep_path: &Path) -> Result<(), SweepError> {
    load_checked(sweep_path).map(|_| ())
}

fn load_checked(sweep_path: &Path) -> Result<(Plan, VehicleParams), SweepError> {
    let plan = Plan::load(sweep_path)?;
    let nominal =
        diveplane::config::load_referenced(&plan.base_path, "vehicle", &plan.base.vehicle, VehicleParams::load)?;
    // Build the base once so that a broken base scenario fails before any run.
    Scenario::from_parts(&plan.base_path, plan.base.clone(), nominal.clone())?;
    Ok((plan, nominal))
}

/// The scenarios of runs `ids` of the sweep file, as its runs build them (for running them
/// another way, e.g. in [`diveplane::sim::lanes`]).
pub fn scenarios(sweep_path: &Path, ids: std::ops::Range<u64>) -> Result<Vec<Scenario>, SweepError> {
    let (plan, nominal) = load_checked(sweep_path)?;
    ids.map(|id| {
        let file = plan
            .scenario_file(&plan.values(id), &nominal)
            .map_err(|m| SweepError::Io { path: sweep_path.to_path_buf(), message: format!("run {id}: {m}") })?;
        Ok(Scenario::from_parts(&plan.base_path, file, nominal.clone())?)
    })
    .collect()
}

/// Runs (or resumes) a sweep into `opts.out`; returns the summary.
pub fn run(sweep_path: &Path, opts: &SweepOptions) -> Result<SweepSummary, SweepError> {
    run_counted(sweep_path, opts).map(|(summary, _)| summary)
}

/// What one call of [`run_counted`] did: a `--resume` keeps the runs an earlier call made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunCounts {
    /// Runs this call made.
    pub ran: usize,
    /// Runs found finished on disk and kept.
    pub kept: usize,
}

/// [`run`], also telling the runs this call made from those it found done.
pub fn run_counted(sweep_path: &Path, opts: &SweepOptions) -> Result<(SweepSummary, RunCounts), SweepError> {
    let (plan, nominal) = load_checked(sweep_path)?;
    let manifest = manifest_for(&plan, opts.shard)?;
    let out = &opts.out;
    let manifest_path = out.join("sweep.json");
    let has_output = manifest_path.exists() || out.join("runs.parquet").exists() || out.join("parts").exists();
    // --resume on a folder that holds nothing yet starts the sweep, so one command serves
    // every try of a job-array task.
    if opts.resume && has_output {
        let text = std::fs::read_to_string(&manifest_path).map_err(|e| {
            io_err(&manifest_path, format!("{e}; --resume needs a directory from an earlier run of this sweep"))
        })?;
        let old: Manifest = serde_json::from_str(&text).map_err(|e| {
            io_err(
                &manifest_path,
                format!("{e}; {MANIFEST_HINT}; --resume needs a directory from an earlier run of this sweep"),
            )
        })?;
        if old != manifest {
            return Err(SweepError::DifferentSweep {
                dir: out.clone(),
                problem: "--resume on a directory from a different sweep (the sweep file, base scenario, vehicle or shard differ)".into(),
            });
        }
    } else {
        if has_output {
            return Err(SweepError::OutputExists {
                dir: out.clone(),
                what: "sweep output",
                hint: "use --resume to continue it, or another --out",
            });
        }
        let json = serde_json::to_vec_pretty(&manifest).map_err(|e| io_err(&manifest_path, e))?;
        diveplane::output::write_atomic(&manifest_path, &json).map_err(|e| io_err(&manifest_path, e))?;
    }
    let layout = layout_of(&manifest);
    let fp = fingerprint_of(&manifest);
    let ids: Vec<u64> = (0..plan.total()).filter(|id| id % opts.shard.count == opts.shard.index).collect();
    let batches: Vec<&[u64]> = ids.chunks(plan.batch_size()).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| SweepError::Options(format!("thread pool: {e}")))?;
    let runner =
        Runner { plan: &plan, nominal: &nominal, metrics: layout.metrics.iter().map(String::as_str).collect() };
    let failed = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let total = ids.len() as u64;
    let report = |done: usize| {
        if let Some(p) = &opts.progress {
            p(done as u64, total, failed.load(Ordering::Relaxed) as u64);
        }
    };
    let mut announced = false;
    let mut written = 0;
    let mut done = 0;
    let mut kept = 0;
    for (b, batch) in batches.iter().enumerate() {
        let path = part_path(out, b);
        if path.exists() {
            // A part is kept only if it is this sweep's, this batch's and intact; any other
            // is run again, so no mix of files can give a missing or duplicated id.
            match store::read_table_of(&path, &layout, &fp).map_err(|e| e.to_string()).and_then(|rows| {
                same_ids(&rows, batch)
                    .map(|()| rows.iter().filter(|row| row.status != Status::Ok).count())
                    .map_err(|p| format!("{}: {p}", path.display()))
            }) {
                Ok(failures) => {
                    done += batch.len();
                    kept += batch.len();
                    // A kept part's failures count as the ones run now do.
                    failed.fetch_add(failures, Ordering::Relaxed);
                    finished.fetch_add(batch.len(), Ordering::Relaxed);
                    report(finished.load(Ordering::Relaxed));
                    continue;
                }
                Err(problem) => {
                    eprintln!("warning: {problem}; running batch {b} again");
                    std::fs::remove_file(&path).map_err(|e| io_err(&path, e))?;
                }
            }
        }
        let stopped = opts.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst));
        if stopped || opts.stop_after_batches.is_some_and(|n| written >= n) {
            return Err(SweepError::Interrupted { done, total: ids.len(), dir: out.display().to_string() });
        }
        if !announced {
            // The total (and the runs kept so far) before the first group: its first run ends
            // some milliseconds in.
            report(finished.load(Ordering::Relaxed));
            announced = true;
        }
        let rows: Vec<Row> = pool.install(|| {
            batch
                .par_chunks(GROUP)
                .flat_map_iter(|ids| {
                    let ended = |n: usize| {
                        if n > 0 {
                            report(finished.fetch_add(n, Ordering::Relaxed) + n);
                        }
                    };
                    let rows = runner.run_group(ids, &ended);
                    let failures = rows.iter().filter(|row| row.status != Status::Ok).count();
                    failed.fetch_add(failures, Ordering::Relaxed);
                    rows
                })
                .collect()
        });
        // Again once the batch's failures are all counted (a group adds its own as it ends,
        // after its runs were reported).
        report(finished.load(Ordering::Relaxed));
        store::write_table(&path, &layout, &rows, &fp)?;
        written += 1;
        done += batch.len();
    }
    let summary = finish(out, &manifest, &layout, &batches, opts.csv)?;
    Ok((summary, RunCounts { ran: done - kept, kept }))
}

/// Streams the parts into `runs.parquet` (one row group per part), optionally `runs.csv`,
/// then writes `summary.json` (the figures are the caller's: [`SweepSummary::figure_panels`]).
fn finish(
    out: &Path,
    manifest: &Manifest,
    layout: &Layout,
    batches: &[&[u64]],
    csv: bool,
) -> Result<SweepSummary, SweepError> {
    let runs_path = out.join("runs.parquet");
    let fp = fingerprint_of(manifest);
    let mut writer = store::TableWriter::create(&runs_path, layout, &fp)?;
    // The CSV streams into a temporary file too: a million rows are far larger as text.
    let csv_path = out.join("runs.csv");
    let csv_tmp = out.join(format!(".runs.csv.tmp{}", std::process::id()));
    let mut csv_writer = if csv {
        let file = std::fs::File::create(&csv_tmp).map_err(|e| io_err(&csv_tmp, e))?;
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
        w.write_record(layout.columns()).map_err(|e| io_err(&csv_tmp, e))?;
        Some(w)
    } else {
        None
    };
    for (b, batch) in batches.iter().enumerate() {
        let path = part_path(out, b);
        let rows = store::read_table_of(&path, layout, &fp)?;
        same_ids(&rows, batch).map_err(|p| io_err(&path, p))?;
        writer.write(&rows)?;
        if let Some(w) = csv_writer.as_mut() {
            store::write_csv_rows(w, &rows).map_err(|e| io_err(&csv_tmp, e))?;
        }
    }
    writer.finish()?;
    if let Some(w) = csv_writer {
        let file = w.into_inner().map_err(|e| io_err(&csv_tmp, e))?.into_inner().map_err(|e| io_err(&csv_tmp, e))?;
        file.sync_all().map_err(|e| io_err(&csv_tmp, e))?;
        std::fs::rename(&csv_tmp, &csv_path).map_err(|e| io_err(&csv_path, e))?;
    }
    let summary = summarize_table(out, &manifest.name, layout)?;
    remove_temporaries(out)?;
    remove_stray_parts(out, batches.len())?;
    Ok(summary)
}

/// Writes `summary.json` from `out/runs.parquet`, read one column at a time.
fn summarize_table(out: &Path, name: &str, layout: &Layout) -> Result<SweepSummary, SweepError> {
    let path = out.join("runs.parquet");
    let table = store::ParquetColumns::open(&path, layout)?;
    let summary = SweepSummary::from_columns(name, layout, &table)?;
    write_summary(out, &summary)?;
    Ok(summary)
}

fn write_summary(out: &Path, summary: &SweepSummary) -> Result<(), SweepError> {
    let p = out.join("summary.json");
    let json = serde_json::to_vec_pretty(summary).map_err(|e| io_err(&p, e))?;
    diveplane::output::write_atomic(&p, &json).map_err(|e| io_err(&p, e))
}

/// Removes files in `out/parts` that are no batch of this sweep (e.g. a copy of a part
/// under another name): they were never read, and would confuse a reader of the folder.
fn remove_stray_parts(out: &Path, parts: usize) -> Result<(), SweepError> {
    let dir = out.join("parts");
    let Ok(entries) = std::fs::read_dir(&dir) else { return Ok(()) };
    let ours: std::collections::BTreeSet<PathBuf> = (0..parts).map(|b| part_path(out, b)).collect();
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("batch-") && name.ends_with(".parquet") && path.is_file() && !ours.contains(&path) {
            eprintln!("warning: {}: not a batch of this sweep; removed", path.display());
            std::fs::remove_file(&path).map_err(|e| io_err(&path, e))?;
        }
    }
    Ok(())
}

/// Removes the temporaries an interrupted writer left in `out` and `out/parts` (hidden
/// files with `.tmp` in their name): a finished sweep leaves none behind.
fn remove_temporaries(out: &Path) -> Result<(), SweepError> {
    for dir in [out.to_path_buf(), out.join("parts")] {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.flatten() {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if name.starts_with('.') && name.contains(".tmp") && entry.path().is_file() {
                std::fs::remove_file(entry.path()).map_err(|e| io_err(&entry.path(), e))?;
            }
        }
    }
    Ok(())
}
