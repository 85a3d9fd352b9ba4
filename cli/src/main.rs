//! The `diveplane` command line: `analyze` (Eq. 40-43), `run` and `paper` (the paper's
//! simulations and beyond), `calibrate`, `sweep` and `sweep-merge`, and `time` and
//! `export-model` for bench/. Every command that writes a folder refuses a non-empty one
//! unless `--force`, and then replaces it whole (see [`OutputDir`]).

// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod comparison;
mod optimise;
mod render;
mod report;
mod report_tuned;
mod tune;

/// `println!` that returns a closed or full stdout (`| head`, `> /dev/full`) as an error
/// instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use diveplane::analysis::{analyze_plant, LinearAnalysis};
use diveplane::config::ConfigError;
use diveplane::control::pitch_model::PitchModel;
use diveplane::foils::{FlapMode, FoilCoefficientModel, FoilPair, FoilSettings};
use diveplane::output;
use diveplane::scenario::{Scenario, Summary};
use diveplane::vehicle::{VehicleModel, VehicleParams};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "diveplane", version, about = "Dive-plane simulation and fin control (Singh & Bandyopadhyay 1999)")]
#[command(
    after_help = "Examples:\n  diveplane paper\n  diveplane run scenarios/paper/fig3_nominal.toml --out out/fig3\n  diveplane run scenarios/paper/fig3_nominal.toml --out out/fig3 --force --set command.lambda_c=0.6\n\nFile formats (scenario, vehicle, sweep): docs/formats.md"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Help text of `--force`, shared by every command that writes a folder.
const FORCE_HELP: &str = "Replace a non-empty --out: the new output is written into a fresh sibling folder that then replaces the old one, so the folder never mixes two runs";

/// Help text of `--set`.
const SET_HELP: &str = "Override one value of the scenario file, KEY=VALUE with a dotted KEY and a TOML VALUE (e.g. command.lambda_c=0.6, controller.switching={ kind = \"sign\" }); repeatable";

#[derive(Subcommand)]
enum Command {
    /// Linear analysis of a vehicle (Eq. 40-43): A, b, poles, zeros, mu1, mu2, k_p, C~.
    #[command(
        after_help = "Examples:\n  diveplane analyze vehicles/paper.toml\n  diveplane analyze vehicles/paper.toml --json\n  diveplane analyze vehicles/paper.toml --pitch-model --frequency-hz 10 --st-star 0.25 --mode clapping"
    )]
    Analyze {
        /// Vehicle file.
        vehicle: PathBuf,
        /// Print JSON only (with --pitch-model, the discrete model is its `pitch_model` key).
        #[arg(long)]
        json: bool,
        /// Also print the discrete pitch model of Eq. (21)-(33) for the vehicle's foils.
        #[arg(long)]
        pitch_model: bool,
        /// Flapping frequency f (Hz), for --pitch-model [default: 10, as in every scenario].
        #[arg(long)]
        frequency_hz: Option<f64>,
        /// Operating point St*, for --pitch-model [default: 0.25].
        #[arg(long)]
        st_star: Option<f64>,
        /// Flapping mode, for --pitch-model [default: clapping].
        #[arg(long, value_enum)]
        mode: Option<Mode>,
        /// Pitch set point theta* (deg), for --pitch-model [default: 0].
        #[arg(long)]
        theta_star_deg: Option<f64>,
    },
    /// Simulate one scenario into a folder (timeseries.csv, summary.json, figure.png/svg) and print its summary.
    #[command(
        after_help = "summary.json is also printed to stdout. A run that stops early writes timeseries.partial.csv and its figure, no summary.json, and exits non-zero.\n\nExamples:\n  diveplane run scenarios/paper/fig3_nominal.toml --out out/fig3\n  diveplane run scenarios/paper/fig3_nominal.toml --out out/fig3 --force --set command.lambda_c=0.6 --set controller.k1=2"
    )]
    Run {
        /// Scenario file.
        scenario: PathBuf,
        /// Output folder (must be absent or empty unless --force).
        #[arg(long)]
        out: PathBuf,
        #[arg(long, help = FORCE_HELP)]
        force: bool,
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override, help = SET_HELP)]
        set: Vec<(String, String)>,
    },
    /// Run every paper scenario, the combined and physical-vehicle ones and the trade-off sweep, and write report.md.
    #[command(
        after_help = "The default paths are those of the repository: when the working directory has no scenarios/paper, the repository is looked for above the working directory, then above the diveplane executable.\n\nExamples:\n  diveplane paper\n  diveplane paper --out results/paper --force\n  diveplane paper --scenarios scenarios/paper --out /tmp/paper"
    )]
    Paper {
        /// Output folder [default: results/paper of the repository].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder of scenario files [default: scenarios/paper of the repository].
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Folder of the combined-control scenarios ("Beyond the paper") [default: scenarios/combined, skipped if absent].
        #[arg(long)]
        combined: Option<PathBuf>,
        /// Folder of the physical-vehicle scenarios [default: scenarios/physical, skipped if absent].
        #[arg(long)]
        physical: Option<PathBuf>,
        /// The wave-rejection trade-off sweep [default: sweeps/wave_tradeoff.toml, skipped if absent].
        #[arg(long)]
        tradeoff: Option<PathBuf>,
        /// The law comparison [default: sweeps/comparison.toml, skipped if absent].
        #[arg(long)]
        comparison: Option<PathBuf>,
        #[arg(long, help = FORCE_HELP)]
        force: bool,
    },
    /// Run a Monte-Carlo / grid sweep over a base scenario into DIR (runs.parquet, summary.json, figures).
    #[command(
        after_help = "Examples:\n  diveplane sweep sweeps/paper_uncertainty.toml --out out/pu --threads 8\n  diveplane sweep sweeps/paper_uncertainty.toml --out out/pu --resume\n  diveplane sweep sweeps/paper_uncertainty.toml --out shards/3 --shard 3/16 --csv"
    )]
    Sweep {
        /// Sweep file.
        sweep: PathBuf,
        /// Output folder (must be absent or empty unless --force or --resume).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Run only the ids with id % N == K.
        #[arg(long, default_value = "0/1")]
        shard: diveplane_sweep::Shard,
        /// Continue an interrupted sweep in --out.
        #[arg(long, conflicts_with = "force")]
        resume: bool,
        /// Also write runs.csv.
        #[arg(long)]
        csv: bool,
        #[arg(long, help = FORCE_HELP)]
        force: bool,
        /// Stop after this many new batches, as an interruption would (for tests).
        #[arg(long, hide = true)]
        stop_after_batches: Option<usize>,
    },
    /// Merge shard folders of one sweep into one runs.parquet, checking every id appears once.
    #[command(after_help = "Example:\n  diveplane sweep-merge shards/0 shards/1 shards/2 --out merged")]
    SweepMerge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder (must be absent or empty unless --force).
        #[arg(long)]
        out: PathBuf,
        #[arg(long, help = FORCE_HELP)]
        force: bool,
    },
    /// Print a dorsal-only scenario's model, controller and command as JSON (used by bench/).
    #[command(after_help = "Example:\n  diveplane export-model scenarios/paper/fig3_nominal.toml > model.json")]
    ExportModel {
        /// Scenario file.
        scenario: PathBuf,
    },
    /// Time repeated runs of a scenario and print seconds per run as JSON (used by bench/).
    #[command(
        after_help = "Examples:\n  diveplane time scenarios/paper/fig3_nominal.toml --repeat 20\n  diveplane time scenarios/paper/fig3_nominal.toml --rtol 1e-8 --atol 1e-10 --timeseries /tmp/z.csv"
    )]
    Time {
        /// Scenario file.
        scenario: PathBuf,
        /// Runs to time.
        #[arg(long, default_value_t = 20)]
        repeat: usize,
        /// Use Dormand-Prince with this rtol (with --atol) instead of the file's integrator.
        #[arg(long)]
        rtol: Option<f64>,
        /// Absolute tolerance with --rtol.
        #[arg(long, default_value_t = 1e-10)]
        atol: f64,
        /// Write the last run's timeseries CSV to this file.
        #[arg(long, value_name = "FILE", alias = "csv")]
        timeseries: Option<PathBuf>,
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override, help = SET_HELP)]
        set: Vec<(String, String)>,
    },
    /// Tune a law of the comparison (or --all of them) by the one procedure of cli/src/tune.rs, into a scenario file.
    #[command(
        after_help = "The objective, training and held-out sets and bounds are in the tuned file's header.\n\nExamples:\n  diveplane tune scenarios/comparison/pid.toml --out /tmp/pid_tuned.toml --budget 48 --seed 1\n  diveplane tune --all --spec sweeps/comparison.toml --out scenarios/comparison/tuned --budget 48 --seed 1"
    )]
    Tune {
        /// The law's scenario file (not with --all).
        scenario: Option<PathBuf>,
        /// The comparison spec whose conditions and plants make the training and held-out sets.
        #[arg(long, default_value = "sweeps/comparison.toml")]
        spec: PathBuf,
        /// Tune every law of the spec; --out is then a folder.
        #[arg(long)]
        all: bool,
        /// The tuned scenario file (with --all: the folder of them, one per law, named as the law's file).
        #[arg(long)]
        out: PathBuf,
        /// Evaluations of the objective per law (each runs every training condition).
        #[arg(long, default_value_t = tune::DEFAULT_BUDGET, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        budget: u64,
        /// Seed of the optimiser.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Threads for the runs of one evaluation (results do not depend on it).
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=1024))]
        threads: u64,
    },
    /// Print the camber_ref (m) that makes a scenario's peak camber equal a target.
    #[command(
        after_help = "Example:\n  diveplane calibrate scenarios/paper/fig3_nominal.toml --target-camber-mm 26.3"
    )]
    Calibrate {
        /// Scenario file (normally scenarios/paper/fig3_nominal.toml).
        scenario: PathBuf,
        /// Target peak camber (mm) (the paper's delta_m = 26.3 mm for Fig. 3).
        #[arg(long, default_value_t = 26.3)]
        target_camber_mm: f64,
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override, help = SET_HELP)]
        set: Vec<(String, String)>,
    },
}

/// `KEY=VALUE` of `--set`.
fn parse_override(text: &str) -> Result<(String, String), String> {
    let (key, value) = text.split_once('=').ok_or_else(|| format!("`{text}`: expected KEY=VALUE"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("`{text}`: the key is empty"));
    }
    Ok((key.to_string(), value.trim().to_string()))
}

/// Flapping mode on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Mode {
    Clapping,
    Waving,
}

/// Options of `analyze --pitch-model`.
struct PitchOptions {
    frequency_hz: f64,
    st_star: f64,
    mode: FlapMode,
    theta_star_deg: f64,
}

fn main() -> ExitCode {
    match dispatch(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stopped early (`| head`) is not a failure of ours.
        Err(e) if e.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Analyze { vehicle, json, pitch_model, frequency_hz, st_star, mode, theta_star_deg } => {
            if !pitch_model {
                let given = [
                    ("--frequency-hz", frequency_hz.is_some()),
                    ("--st-star", st_star.is_some()),
                    ("--mode", mode.is_some()),
                    ("--theta-star-deg", theta_star_deg.is_some()),
                ];
                if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
                    bail!("{flag} needs --pitch-model (it sets the discrete pitch model's operating point)");
                }
            }
            let mode = match mode.unwrap_or(Mode::Clapping) {
                Mode::Clapping => FlapMode::Clapping,
                Mode::Waving => FlapMode::Waving,
            };
            let pitch = pitch_model.then_some(PitchOptions {
                frequency_hz: frequency_hz.unwrap_or(10.0),
                st_star: st_star.unwrap_or(0.25),
                mode,
                theta_star_deg: theta_star_deg.unwrap_or(0.0),
            });
            cmd_analyze(&vehicle, json, pitch)
        }
        Command::Run { scenario, out, force, set } => cmd_run(&scenario, &out, force, &set),
        Command::Paper { out, scenarios, combined, physical, tradeoff, comparison, force } => {
            let paths = paper_paths(out, scenarios)?;
            let sections = PaperSections {
                combined: optional_input(combined, &paths.root, "scenarios/combined")?,
                physical: optional_input(physical, &paths.root, "scenarios/physical")?,
                tradeoff: optional_input(tradeoff, &paths.root, "sweeps/wave_tradeoff.toml")?,
                comparison: optional_input(comparison, &paths.root, "sweeps/comparison.toml")?,
            };
            cmd_paper(&paths.scenarios, &sections, &paths.out, force)
        }
        Command::Tune { scenario, spec, all, out, budget, seed, threads } => {
            tune::command(scenario.as_deref(), &spec, all, &out, budget as usize, seed, threads as usize)
        }
        Command::Calibrate { scenario, target_camber_mm, set } => cmd_calibrate(&scenario, target_camber_mm, &set),
        Command::ExportModel { scenario } => cmd_export(&scenario),
        Command::Time { scenario, repeat, rtol, atol, timeseries, set } => {
            cmd_time(&scenario, repeat, rtol, atol, timeseries.as_deref(), &set)
        }
        Command::Sweep { sweep, out, threads, shard, resume, csv, force, stop_after_batches } => {
            if let Some(n) = threads.filter(|&n| n == 0 || n > 1024) {
                bail!("--threads must be between 1 and 1024, got {n}");
            }
            // --resume continues the folder's own sweep; otherwise the folder is new or replaced.
            let dir = if resume { OutputDir::in_place(&out)? } else { OutputDir::prepare(&out, force)? };
            // SIGINT/SIGTERM: finish the batch in flight, keep every finished batch, exit non-zero.
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = stop.clone();
            let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst));
            let bar = progress_bar();
            let progress = bar.clone().map(|bar| {
                std::sync::Arc::new(move |done: u64, total: u64, failed: u64| {
                    bar.set_length(total);
                    bar.set_position(done);
                    bar.set_message(format!("failed {failed}"));
                }) as diveplane_sweep::Progress
            });
            let opts = diveplane_sweep::SweepOptions {
                out: dir.path().to_path_buf(),
                threads,
                shard,
                resume,
                csv,
                progress,
                stop: Some(stop),
                stop_after_batches,
            };
            let t0 = std::time::Instant::now();
            let outcome = diveplane_sweep::run(&sweep, &opts);
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
            let summary = match outcome {
                Ok(summary) => summary,
                Err(diveplane_sweep::SweepError::Interrupted { done, total, .. }) => {
                    // The fresh folder holds this sweep's finished batches: it replaces the old one
                    // so that --resume can continue it.
                    dir.commit()?;
                    bail!(
                        "interrupted after {done} of {total} runs; every finished batch is in {}; rerun with --resume",
                        out.display()
                    );
                }
                Err(e) => return Err(e.into()),
            };
            sweep_figures(dir.path(), &summary)?;
            dir.commit()?;
            eprintln!(
                "{} runs ({} ok, {} diverged, {} error) in {:.2} s -> {}",
                summary.runs,
                summary.ok,
                summary.diverged,
                summary.error,
                t0.elapsed().as_secs_f64(),
                out.display()
            );
            Ok(())
        }
        Command::SweepMerge { dirs, out, force } => {
            let dir = OutputDir::prepare(&out, force)?;
            let summary = diveplane_sweep::merge(&dirs, dir.path())?;
            sweep_figures(dir.path(), &summary)?;
            dir.commit()?;
            eprintln!("merged {} runs -> {}", summary.runs, out.display());
            Ok(())
        }
    }
}

/// An output folder that never mixes two runs. An absent or empty `--out` is written in
/// place; a non-empty one is refused unless `--force`, and then the new output goes into a
/// fresh sibling folder that replaces the old one on [`OutputDir::commit`] (the old folder is
/// renamed aside, the new one renamed in, the old one deleted). Dropped without a commit,
/// the fresh folder is deleted and the old one is left as it was.
struct OutputDir {
    /// Held while the output is written: a second writer of the same `--out` is refused.
    lock: FolderLock,
    /// The folder the user named.
    target: PathBuf,
    /// Where the output is written: `target`, or the fresh sibling.
    work: PathBuf,
    /// `work` is a fresh sibling that replaces `target` on commit.
    replaces: bool,
    /// Committed (or nothing to clean up).
    done: bool,
}

impl OutputDir {
    /// Writes straight into `target` (for `sweep --resume`, which continues the folder's own output).
    fn in_place(target: &Path) -> Result<Self> {
        let lock = FolderLock::acquire(target)?;
        Ok(Self { lock, target: target.to_path_buf(), work: target.to_path_buf(), replaces: false, done: true })
    }

    fn prepare(target: &Path, force: bool) -> Result<Self> {
        match std::fs::metadata(target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::in_place(target),
            Err(e) => bail!("{}: {e}", target.display()),
            Ok(meta) if !meta.is_dir() => {
                bail!("{}: exists and is not a folder; choose another --out", target.display())
            }
            Ok(_) => {}
        }
        let lock = FolderLock::acquire(target)?;
        let mut names: Vec<String> = std::fs::read_dir(target)
            .with_context(|| target.display().to_string())?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| n != LOCK_INFO)
            .collect();
        if names.is_empty() {
            return Ok(Self {
                lock,
                target: target.to_path_buf(),
                work: target.to_path_buf(),
                replaces: false,
                done: true,
            });
        }
        if !force {
            names.sort();
            bail!(
                "{}: already holds output ({} entries, e.g. `{}`); pass --force to replace it, or choose another --out (nothing was overwritten)",
                target.display(),
                names.len(),
                names[0]
            );
        }
        let (parent, name) = Self::split(target)?;
        let work = parent.join(format!(".{name}.new-{}", std::process::id()));
        if work.exists() {
            std::fs::remove_dir_all(&work).with_context(|| work.display().to_string())?;
        }
        std::fs::create_dir(&work)
            .with_context(|| format!("{}: cannot create the new output folder", work.display()))?;
        Ok(Self { lock, target: target.to_path_buf(), work, replaces: true, done: false })
    }

    /// The parent folder and the name of `target`.
    fn split(target: &Path) -> Result<(PathBuf, String)> {
        let full = if target.file_name().is_some() {
            target.to_path_buf()
        } else {
            target.canonicalize().with_context(|| target.display().to_string())?
        };
        let name = full.file_name().map(|n| n.to_string_lossy().into_owned());
        let parent = full.parent().map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p });
        match (parent, name) {
            (Some(parent), Some(name)) => Ok((parent.to_path_buf(), name)),
            _ => bail!("{}: cannot be replaced (no parent folder); choose another --out", target.display()),
        }
    }

    /// Where to write.
    fn path(&self) -> &Path {
        &self.work
    }

    /// Removes the `.NAME.new-PID` and `.NAME.old-PID` folders that a killed `--force` run
    /// left beside `target`; called while `target` is locked, so no other writer has one.
    fn remove_stale_siblings(&self) {
        let Ok((parent, name)) = Self::split(&self.target) else { return };
        let Ok(entries) = std::fs::read_dir(&parent) else { return };
        let (new, old) = (format!(".{name}.new-"), format!(".{name}.old-"));
        for entry in entries.flatten() {
            let n = entry.file_name().to_string_lossy().into_owned();
            let pid = n.strip_prefix(&new).or_else(|| n.strip_prefix(&old));
            if pid.is_some_and(|p| p.parse::<u32>().is_ok()) && entry.path() != self.work && entry.path().is_dir() {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
    }

    /// Puts the new output in place of the old.
    fn commit(mut self) -> Result<()> {
        self.done = true;
        if !self.replaces {
            self.remove_stale_siblings();
            return Ok(());
        }
        // While `target` is still locked: after the swap the lock is on the old folder's
        // inode, and a second writer could already have a `.NAME.new-PID` of its own.
        self.remove_stale_siblings();
        let (parent, name) = Self::split(&self.target)?;
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        if old.exists() {
            std::fs::remove_dir_all(&old).with_context(|| old.display().to_string())?;
        }
        std::fs::rename(&self.target, &old)
            .with_context(|| format!("{}: cannot move the old output aside", self.target.display()))?;
        if let Err(e) = std::fs::rename(&self.work, &self.target) {
            let _ = std::fs::rename(&old, &self.target);
            let _ = std::fs::remove_dir_all(&self.work);
            bail!("{}: cannot move the new output in place: {e} (the old output was kept)", self.target.display());
        }
        if let Err(e) = std::fs::remove_dir_all(&old) {
            eprintln!("warning: {}: the replaced output could not be deleted: {e}", old.display());
        }
        self.lock.moved();
        Ok(())
    }
}

/// The file in a locked output folder that names the holder (removed on release).
const LOCK_INFO: &str = ".diveplane.lock";

/// An advisory lock (flock) on an output folder, held by the folder's own handle, so the
/// kernel releases it when the holder exits or is killed: nothing stale to detect. The
/// holder's PID and command line are written to [`LOCK_INFO`] for the refusal message.
struct FolderLock {
    dir: PathBuf,
    /// The locked handle; dropping it releases the lock.
    _handle: std::fs::File,
    /// We created the folder (it is removed again if nothing was written into it).
    created: bool,
}

impl FolderLock {
    fn acquire(dir: &Path) -> Result<Self> {
        let created = !dir.exists();
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
        let handle = std::fs::File::open(dir).with_context(|| dir.display().to_string())?;
        let info = dir.join(LOCK_INFO);
        if let Err(e) = handle.try_lock() {
            if let std::fs::TryLockError::WouldBlock = e {
                let holder = std::fs::read_to_string(&info).unwrap_or_default();
                let holder = holder.trim();
                bail!(
                    "{}: another diveplane is writing this folder ({}); wait for it to finish or choose another --out",
                    dir.display(),
                    if holder.is_empty() { "holder unknown" } else { holder }
                );
            }
            bail!("{}: cannot lock the output folder: {e:?}", dir.display());
        }
        let command: Vec<String> = std::env::args().collect();
        let text = format!("pid {}: {}\n", std::process::id(), command.join(" "));
        std::fs::write(&info, text).with_context(|| format!("{}: cannot write the lock file", info.display()))?;
        Ok(Self { dir: dir.to_path_buf(), _handle: handle, created })
    }

    /// The locked folder was replaced by the new output (and deleted with its lock file).
    fn moved(&mut self) {
        self.created = false;
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let info = self.dir.join(LOCK_INFO);
        // Only our own record: after a `--force` swap the folder at `dir` is the new one.
        if std::fs::read_to_string(&info).is_ok_and(|t| t.starts_with(&format!("pid {}:", std::process::id()))) {
            let _ = std::fs::remove_file(&info);
        }
        if self.created {
            // Fails (and keeps it) unless it is empty: a refused input leaves no folder.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.replaces && !self.done {
            let _ = std::fs::remove_dir_all(&self.work);
        }
    }
}

/// Loads a scenario with `--set` overrides. A vehicle file given as a scenario, and an
/// override the schema refuses, get an error that says so and names the key.
fn load_scenario(path: &Path, overrides: &[(String, String)]) -> Result<Scenario> {
    if let Ok(text) = std::fs::read_to_string(path) {
        if let Ok(serde_json::Value::Object(top)) = diveplane::config::parse_toml::<serde_json::Value>(path, &text) {
            let vehicle_like = top.get("reference").is_some_and(|v| v.is_object()) || top.contains_key("hydrodynamics");
            if vehicle_like && !top.contains_key("vehicle") {
                bail!(
                    "{}: this is a vehicle file, not a scenario (it has [reference] or [hydrodynamics]); a scenario names its vehicle with `vehicle = \"...\"` (e.g. scenarios/paper/fig3_nominal.toml), and `diveplane analyze {}` analyses a vehicle",
                    path.display(),
                    path.display()
                );
            }
        }
    }
    if overrides.is_empty() {
        return Ok(Scenario::load(path)?);
    }
    match Scenario::load_with_overrides(path, overrides) {
        Ok(s) => Ok(s),
        Err(e) => {
            // The file alone is bad: that is the error.
            Scenario::load(path)?;
            // Otherwise name the first override that the file does not accept on its own.
            for (key, value) in overrides {
                match Scenario::load_with_overrides(path, &[(key.clone(), value.clone())]) {
                    Ok(_) => {}
                    Err(ConfigError::Invalid { file, field, problem }) if field == "--set" || field == *key => {
                        let problem = problem.strip_prefix("--set: ").unwrap_or(&problem);
                        bail!("{}: --set {key}={value}: {problem}", file.display());
                    }
                    Err(one) => bail!("--set {key}={value}: {one}"),
                }
            }
            let keys: Vec<&str> = overrides.iter().map(|(k, _)| k.as_str()).collect();
            bail!("--set {} (together): {e}", keys.join(", "))
        }
    }
}

/// The overrides as recorded in summary.json (the last value of a key wins, as when applied).
fn override_map(overrides: &[(String, String)]) -> BTreeMap<String, String> {
    overrides.iter().cloned().collect()
}

/// summary.json: the run's [`Summary`], plus an `overrides` object when `--set` was used
/// (without overrides the bytes are exactly the Summary's).
fn summary_json(summary: &Summary, overrides: &[(String, String)]) -> Result<Vec<u8>> {
    #[derive(serde::Serialize)]
    struct WithOverrides<'a> {
        #[serde(flatten)]
        summary: &'a Summary,
        overrides: BTreeMap<String, String>,
    }
    if overrides.is_empty() {
        return Ok(serde_json::to_vec_pretty(summary)?);
    }
    Ok(serde_json::to_vec_pretty(&WithOverrides { summary, overrides: override_map(overrides) })?)
}

/// The figure title, from the values actually run (not the free-text description): the
/// scenario's name, the command, the depth law's main gains, the vehicle, the wave and the
/// camber limit, and any overrides.
fn figure_title(scenario: &Scenario, overrides: &[(String, String)]) -> String {
    use diveplane::control::CommandGenerator;
    use diveplane::scenario::ScenarioDepthLaw;
    let l = &scenario.closed_loop;
    // Values as the file gives them: shortest round-trip form.
    let short = |v: f64| format!("{v}");
    let mut facts = vec![match *l.command() {
        CommandGenerator::FourthOrder { lambda, target_depth, .. } => {
            format!("lambda_c = {}, z* = {} m", short(lambda), short(target_depth))
        }
        CommandGenerator::SecondOrder { zeta, omega, target_depth, .. } => {
            format!("zeta_r = {}, omega_r = {} rad/s, z* = {} m", short(zeta), short(omega), short(target_depth))
        }
    }];
    facts.push(match l.depth_law() {
        ScenarioDepthLaw::DorsalOnly(c) => {
            let g = c.gains();
            format!("Eq. 56, k1 = {}, k2 = {}", short(g.k1), short(g.k2))
        }
        ScenarioDepthLaw::AdaptiveSliding(c) => {
            let g = c.gains();
            format!("Eq. 13, mu = {}, lambda = {}", short(g.mu), short(g.lambda))
        }
        other => format!("baseline {}", diveplane::control::DepthLaw::name(other)),
    });
    if let Some(f) = l.foils() {
        facts.push(format!("foils {} Hz, St* = {}", short(f.frequency_hz()), short(f.st_star())));
    }
    facts.push(format!("vehicle {}", scenario.nominal.name));
    if l.disturbance().is_some() {
        facts.push("waves".into());
    }
    let max = l.camber_actuator().max();
    if max.is_finite() {
        facts.push(format!("camber <= {} mm", short(max * 1e3)));
    }
    let mut title = format!("{}: {}", scenario.file.name, facts.join(", "));
    if !overrides.is_empty() {
        let set: Vec<String> = override_map(overrides).iter().map(|(k, v)| format!("{k} = {v}")).collect();
        title += &format!(" [set {}]", set.join(", "));
    }
    title
}

/// A progress bar on stderr when it is a terminal.
fn progress_bar() -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {msg}, {per_sec}, eta {eta}")
    {
        bar.set_style(style);
    }
    Some(bar)
}

/// Draws a finished sweep's `histograms` and `influence` figures from its runs.parquet.
fn sweep_figures(out: &Path, summary: &diveplane_sweep::stats::SweepSummary) -> Result<()> {
    let manifest_path = out.join("sweep.json");
    let text = std::fs::read_to_string(&manifest_path).with_context(|| manifest_path.display().to_string())?;
    let manifest: diveplane_sweep::Manifest = serde_json::from_str(&text)?;
    let layout = diveplane_sweep::layout_of(&manifest);
    let runs = out.join("runs.parquet");
    let table = diveplane_sweep::store::ParquetColumns::open(&runs, &layout)?;
    for (stem, title, panels) in summary.figure_panels_from(&layout, &table)? {
        render::write_figure(out, stem, &title, &panels).map_err(anyhow::Error::msg)?;
    }
    Ok(())
}

/// Writes `timeseries.csv`, `summary.json`, `cycles.csv` (foils active) and the figure into `dir`.
fn write_run(
    scenario: &Scenario,
    overrides: &[(String, String)],
    result: &diveplane::scenario::RunResult,
    dir: &Path,
) -> Result<()> {
    let target = scenario.target_depth();
    let csv = output::timeseries::to_csv(&result.samples, scenario.closed_loop.diagnostics(), target)?;
    let csv_path = dir.join("timeseries.csv");
    output::write_atomic(&csv_path, &csv).with_context(|| csv_path.display().to_string())?;
    let json = summary_json(&result.summary, overrides)?;
    let json_path = dir.join("summary.json");
    output::write_atomic(&json_path, &json).with_context(|| json_path.display().to_string())?;
    if !result.cycles.is_empty() {
        let cycles_path = dir.join("cycles.csv");
        let text = output::timeseries::cycles_csv(&result.cycles, scenario.closed_loop.estimates())?;
        output::write_atomic(&cycles_path, &text).with_context(|| cycles_path.display().to_string())?;
    }
    let title = figure_title(scenario, overrides);
    let panels = output::panels::panels(scenario.file.figure.layout, &result.samples, &result.cycles);
    render::write_figure(dir, "figure", &title, &panels).map_err(anyhow::Error::msg)
}

fn load_analysis(vehicle: &Path) -> Result<(LinearAnalysis, diveplane::vehicle::Breakdown)> {
    let params = VehicleParams::load(vehicle)?;
    let model = VehicleModel::new(&params);
    let r = analyze_plant(&model).with_context(|| format!("{}: linear analysis", vehicle.display()))?;
    Ok((r, *model.breakdown()))
}

/// The hull, fin and foil rows of `diveplane analyze`.
fn print_breakdown(b: &diveplane::vehicle::Breakdown) -> Result<()> {
    outln!("derivatives in SI (Z_w N s/m, Z_q N s, M_w N s, M_q N m s; Z_wdot kg, Z_qdot kg m, M_wdot kg m, M_qdot kg m^2):");
    outln!(
        "  {:<6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "",
        "Z_w",
        "Z_q",
        "M_w",
        "M_q",
        "Z_wdot",
        "Z_qdot",
        "M_wdot",
        "M_qdot"
    );
    for (name, d) in [("hull", b.hull), ("fins", b.fins), ("foils", b.foils), ("total", b.total())] {
        outln!(
            "  {name:<6} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
            d.z_w,
            d.z_q,
            d.m_w,
            d.m_q,
            d.z_wdot,
            d.z_qdot,
            d.m_wdot,
            d.m_qdot
        );
    }
    if b.fins != diveplane::vehicle::Derivatives::default() {
        outln!(
            "fins: r/s = {:.4}, K_W(B) + K_B(W) = (1 + r/s)^2 = {:.4} (incidence), k_W(B) + k_B(W) = K_W(B) = {:.4} (camber, on Z_delta)",
            b.fin_tau, b.fin_k_incidence, b.fin_k_camber
        );
    }
    if b.foils != diveplane::vehicle::Derivatives::default() {
        outln!(
            "foils: lift slope {:.4} /rad (Helmbold), fin downwash d(eps)/d(alpha) = {:.4}",
            b.foil_lift_slope,
            b.foil_downwash
        );
    }
    Ok(())
}

fn pitch_model_json(vehicle: &Path, o: &PitchOptions) -> Result<serde_json::Value> {
    if !(o.frequency_hz > 0.0 && o.frequency_hz.is_finite()) {
        bail!("--frequency-hz must be positive (T_p = 1/f), got {}", o.frequency_hz);
    }
    if !(o.st_star > 0.0 && o.st_star.is_finite()) {
        bail!("--st-star must be positive, got {}", o.st_star);
    }
    let params = VehicleParams::load(vehicle)?;
    let theta_m_deg = params.limits.theta_max.value.to_degrees();
    if !(o.theta_star_deg.abs() < theta_m_deg) {
        bail!(
            "--theta-star-deg {} is outside the plausible range (-{theta_m_deg:.1}, {theta_m_deg:.1}) deg (limits.theta_max of {})",
            diveplane::config::number(o.theta_star_deg),
            vehicle.display()
        );
    }
    let model = VehicleModel::new(&params);
    let settings = FoilSettings {
        frequency_hz: o.frequency_hz,
        mode: o.mode,
        phase: 0.0,
        speed: params.reference.speed.value,
        st_star: o.st_star,
        st_max: f64::MAX,
        a_max: f64::MAX,
        tip_acceleration_max: f64::INFINITY,
    };
    let foils = FoilPair::new(FoilCoefficientModel::from_vehicle(&params, vehicle)?, settings)
        .map_err(|e| anyhow::anyhow!("--{}: {}", e.field.replace('_', "-"), e.problem))?;
    let pm = PitchModel::new(&model, &foils, o.theta_star_deg.to_radians());
    Ok(serde_json::to_value(&pm)?)
}

fn cmd_analyze(vehicle: &Path, as_json: bool, pitch: Option<PitchOptions>) -> Result<()> {
    let (r, breakdown) = load_analysis(vehicle)?;
    let pitch_json = pitch.as_ref().map(|o| pitch_model_json(vehicle, o)).transpose()?;
    if as_json {
        let mut v = serde_json::to_value(&r)?;
        v["derivatives"] = serde_json::to_value(breakdown)?;
        if let Some(p) = pitch_json {
            v["pitch_model"] = p;
        }
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!("vehicle: {}", vehicle.display());
    outln!("state order: (z, w, q, theta)");
    outln!("A =");
    for i in 0..4 {
        outln!("  [{}]", (0..4).map(|j| format!("{:>12.6}", r.a[(i, j)])).collect::<Vec<_>>().join(" "));
    }
    outln!("b = [{}]  (per m of camber)", r.b.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "));
    let fmt = |v: &[nalgebra::Complex<f64>]| {
        v.iter().map(|c| format!("{:.5}{:+.5}i", c.re, c.im)).collect::<Vec<_>>().join(", ")
    };
    let poly = |v: &[f64]| v.iter().map(|c| format!("{c:.6e}")).collect::<Vec<_>>().join(", ");
    outln!("poles of A: {}", fmt(&r.poles));
    outln!("zeros of z/delta: {}", fmt(&r.zeros));
    outln!("numerator of z/delta, ascending powers of s (s^0, s^1, ...): [{}]", poly(&r.numerator));
    outln!("denominator d_p(s), ascending powers of s (s^0, s^1, ...): [{}]", poly(&r.denominator));
    print_breakdown(&breakdown)?;
    if let Some(e) = &r.design_error {
        outln!("{}: {e}", if r.minimum_phase { "minimum phase" } else { "zeros" });
        outln!("mu1, mu2 and C~ of Eq. (42)-(43) are not defined for this vehicle");
        return print_pitch(pitch_json);
    }
    outln!("non-minimum phase: one right-half-plane zero mu1, as Eq. (41) needs");
    outln!("mu1 = {:.5} rad/s (paper {})", r.mu1, report::PAPER_MU1);
    outln!("mu2 = {:.5} rad/s (paper {})", r.mu2, report::PAPER_MU2);
    outln!("k_p = {:.6} m/s^2 per m of camber", r.k_p);
    // C~ in the order the paper prints it and the README uses: (w, q, theta, z).
    let c = &r.c_tilde;
    outln!("C~ (w, q, theta, z) = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]", c[1], c[2], c[3], c[0]);
    let p = report::PAPER_C_TILDE_WQTZ;
    outln!(
        "paper C~ / 1.009 (w, q, theta, z) = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]",
        p[0] / 1.009,
        p[1] / 1.009,
        p[2] / 1.009,
        p[3] / 1.009
    );
    print_pitch(pitch_json)
}

fn print_pitch(pitch_json: Option<serde_json::Value>) -> Result<()> {
    if let Some(p) = pitch_json {
        outln!(
            "discrete pitch model (Eq. 21-33), state (q, theta~); arma: 1 + a_f1 q^-1 + a_f2 q^-2, predictor v and beta in ascending powers of q^-1 (v_0, v_1, v_2):\n{}",
            serde_json::to_string_pretty(&p)?
        );
    }
    Ok(())
}

/// Runs `scenario` and writes its folder into `dir` (named `shown` in messages). The outer
/// error is a failure to write; the inner one a run that stopped early, whose folder (the
/// partial samples and their figure, no summary.json) was written.
fn run_into(
    scenario: &Scenario,
    overrides: &[(String, String)],
    dir: &Path,
    shown: &Path,
) -> Result<std::result::Result<diveplane::scenario::RunResult, String>> {
    match scenario.run() {
        Ok(result) => {
            write_run(scenario, overrides, &result, dir)?;
            Ok(Ok(result))
        }
        Err(failure) => {
            let target = scenario.target_depth();
            let partial = dir.join("timeseries.partial.csv");
            let csv = output::timeseries::to_csv(&failure.partial, scenario.closed_loop.diagnostics(), target)?;
            output::write_atomic(&partial, &csv).with_context(|| partial.display().to_string())?;
            let stopped = failure.partial.last().map_or(0.0, |s| s.t);
            let title = format!("{} (stopped at t = {stopped:.2} s)", figure_title(scenario, overrides));
            let panels = output::panels::panels(scenario.file.figure.layout, &failure.partial, &failure.cycles);
            let figure = if panels.is_empty() {
                String::new()
            } else {
                match render::write_figure(dir, "figure", &title, &panels) {
                    Ok(()) => " and figure.png".to_string(),
                    Err(e) => format!("; the partial figure could not be drawn: {e}"),
                }
            };
            Ok(Err(format!(
                "{}: {} (samples up to the failure are in {}{figure})",
                scenario.path.display(),
                failure.error,
                shown.join("timeseries.partial.csv").display()
            )))
        }
    }
}

fn cmd_run(path: &Path, out: &Path, force: bool, overrides: &[(String, String)]) -> Result<()> {
    let scenario = load_scenario(path, overrides)?;
    let dir = OutputDir::prepare(out, force)?;
    let outcome = run_into(&scenario, overrides, dir.path(), out)?;
    // A stopped run's folder replaces the old one too: it is this run's output.
    dir.commit()?;
    let result = outcome.map_err(anyhow::Error::msg)?;
    outln!("{}", String::from_utf8(summary_json(&result.summary, overrides)?)?);
    eprintln!("wrote {}", out.display());
    Ok(())
}

const REPORT_NOTES: &str = r#"## Notes

- **Calibration.** One value is calibrated: `camber.camber_ref` in `vehicles/paper.toml`, the camber whose
  nondimensional value is 1, chosen so that the nominal Fig. 3 run peaks at the paper's delta_m = 26.3 mm
  (`diveplane calibrate scenarios/paper/fig3_nominal.toml`). Camber enters the loop only through Z_delta
  delta, and Eq. (56) divides by b* which is proportional to Z_delta, so every camber history scales exactly
  with camber_ref and nothing else in the runs depends on it. Everything else is from the Appendix or
  inferred from the printed zeros and C~ (see the vehicle file).
- **Pitch units.** The paper prints a maximum pitch of "0.03 deg" for Fig. 3, while the Fig. 3 pitch axis
  runs to -0.03: the value is most likely radians. Both units are reported; the model is not distorted to
  match 0.03 deg.
- **+-25 %.** Z_w, Z_q, M_w, M_q, Z_delta and C_D of the plant are scaled; added mass, inertia and
  hydrostatics are kept, so b changes by exactly 25 % as the paper says. The controller keeps the nominal model.
- **Waves.** The Section C amplitudes are read as SI (N, N m, m/s), applied beside Z_delta delta in Eq. (1).
"#;

fn scenario_files(dir: &Path, order: &[&str]) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list scenarios", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort_by_key(|p| {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
        (order.iter().position(|o| *o == stem).unwrap_or(order.len()), stem)
    });
    Ok(files)
}

/// Runs every scenario of `files` into `dir/<name>/` (`shown/<name>/` in messages); returns
/// the report entries and the first scenario's linear analysis.
fn run_all(
    files: &[PathBuf],
    dir: &Path,
    shown: &Path,
) -> Result<(Vec<report::ReportEntry>, Option<LinearAnalysis>, usize)> {
    let mut entries = Vec::new();
    let mut analysis = None;
    let mut failures = 0;
    for path in files {
        let scenario = Scenario::load(path)?;
        let name = scenario.file.name.clone();
        eprintln!("running {name} ...");
        let outcome = match run_into(&scenario, &[], &dir.join(&name), &shown.join(&name)) {
            Ok(Ok(r)) => Ok(r.summary),
            Ok(Err(stopped)) => Err(stopped),
            Err(e) => Err(format!("{e:#}")),
        };
        if let Err(e) = &outcome {
            eprintln!("error: {e}");
            failures += 1;
        }
        analysis.get_or_insert_with(|| scenario.analysis.clone());
        entries.push(report::ReportEntry {
            name,
            description: scenario.file.description.clone().unwrap_or_default(),
            outcome,
            paper: scenario.file.paper.clone(),
        });
    }
    Ok((entries, analysis, failures))
}

/// The optional inputs of `paper`: given explicitly, they must exist; by default they are
/// used when present.
struct PaperSections {
    combined: Option<PathBuf>,
    physical: Option<PathBuf>,
    tradeoff: Option<PathBuf>,
    comparison: Option<PathBuf>,
}

fn optional_input(given: Option<PathBuf>, root: &Option<PathBuf>, default: &str) -> Result<Option<PathBuf>> {
    match given {
        Some(p) if !p.exists() => bail!("{}: not found", p.display()),
        Some(p) => Ok(Some(p)),
        None => {
            let p = in_root(root, default);
            if p.exists() {
                Ok(Some(p))
            } else {
                eprintln!("note: {} not found; its section of the report is left out", p.display());
                Ok(None)
            }
        }
    }
}

/// `rel` in the repository `root` (`None`: the working directory).
fn in_root(root: &Option<PathBuf>, rel: &str) -> PathBuf {
    match root {
        Some(r) => r.join(rel),
        None => PathBuf::from(rel),
    }
}

/// Where `paper` reads and writes.
struct PaperPaths {
    /// The repository the defaults come from (`None`: relative to the working directory,
    /// which holds them, or nothing was found and every default path is relative).
    root: Option<PathBuf>,
    scenarios: PathBuf,
    out: PathBuf,
}

/// The first of `start` and its parents that holds `scenarios/paper`.
fn repository_above(start: &Path) -> Option<PathBuf> {
    start.ancestors().find(|d| d.join("scenarios/paper").is_dir()).map(Path::to_path_buf)
}

/// Resolves `paper`'s default paths against the repository: the working directory when it
/// holds `scenarios/paper`, else the first folder above it that does, else the first folder
/// above the executable that does.
fn paper_paths(out: Option<PathBuf>, scenarios: Option<PathBuf>) -> Result<PaperPaths> {
    let cwd = std::env::current_dir().ok();
    let exe = std::env::current_exe().ok().map(|e| e.canonicalize().unwrap_or(e));
    let root = if Path::new("scenarios/paper").is_dir() {
        None
    } else {
        let found = cwd
            .as_deref()
            .and_then(repository_above)
            .or_else(|| exe.as_deref().and_then(Path::parent).and_then(repository_above));
        if found.is_none() && scenarios.is_none() {
            let show = |p: Option<&Path>| p.map_or("(unknown)".to_string(), |p| p.display().to_string());
            bail!(
                "cannot find the repository's scenarios/paper: looked in {} and every folder above it, and above the executable {}; pass --scenarios DIR (and --out DIR)",
                show(cwd.as_deref()),
                show(exe.as_deref())
            );
        }
        found
    };
    let scenarios = scenarios.unwrap_or_else(|| in_root(&root, "scenarios/paper"));
    let out = out.unwrap_or_else(|| in_root(&root, "results/paper"));
    Ok(PaperPaths { root, scenarios, out })
}

/// `comparison.png`: the median of each law's depth RMS, pitch RMS and peak camber per
/// condition, nominal plant, one series per law.
fn draw_comparison(cells: &[comparison::Cell], out: &Path) -> Result<()> {
    use diveplane::output::panels::{Panel, Series};
    let mut conditions: Vec<&str> = Vec::new();
    let mut laws: Vec<&str> = Vec::new();
    for c in cells.iter().filter(|c| !c.tuned) {
        if !conditions.contains(&c.condition.as_str()) {
            conditions.push(&c.condition);
        }
        if !laws.contains(&c.law.as_str()) {
            laws.push(&c.law);
        }
    }
    let metric = |title: &str, y: &str, f: &dyn Fn(&diveplane::scenario::Summary) -> f64| Panel {
        title: format!("{title} (median over seeds, nominal plant; x: {})", conditions.join(", ")),
        x_label: "condition".into(),
        y_label: y.into(),
        series: laws
            .iter()
            .map(|law| Series {
                label: law.to_string(),
                points: cells
                    .iter()
                    .filter(|c| c.law == *law && c.plant == "nominal" && !c.tuned)
                    .filter_map(|c| {
                        let x = conditions.iter().position(|k| *k == c.condition)? as f64 + 1.0;
                        comparison::spread(c, f).map(|(m, _, _)| (x, m))
                    })
                    .collect(),
                markers: true,
            })
            .collect(),
    };
    let panels = vec![
        metric("(a) depth RMS after t/2", "depth RMS [cm]", &|s| s.depth_rms_after_m * 100.0),
        metric("(b) pitch RMS after t/2", "pitch RMS [deg]", &|s| s.pitch_rms_after_deg),
        metric("(c) peak camber", "peak camber [mm]", &|s| s.max_camber_m * 1e3),
        metric("(d) camber effort", "int delta^2 dt [mm^2 s]", &|s| s.camber_effort_m2_s * 1e6),
    ];
    render::write_figure(out, "comparison", "The paper's laws beside the baselines, physical vehicle", &panels)
        .map_err(anyhow::Error::msg)
}

/// Runs the wave trade-off sweep into `out/wave_tradeoff` (replacing an earlier one), draws
/// `wave_tradeoff.png`, and returns its points.
fn run_tradeoff(sweep: &Path, out: &Path) -> Result<Vec<report::TradeoffPoint>> {
    let dir = out.join("wave_tradeoff");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).with_context(|| dir.display().to_string())?;
    }
    eprintln!("running the wave trade-off sweep {} ...", sweep.display());
    let opts = diveplane_sweep::SweepOptions {
        out: dir.clone(),
        threads: None,
        shard: diveplane_sweep::Shard { index: 0, count: 1 },
        resume: false,
        csv: true,
        progress: None,
        stop: None,
        stop_after_batches: None,
    };
    diveplane_sweep::run(sweep, &opts)?;
    let manifest: diveplane_sweep::Manifest = serde_json::from_slice(&std::fs::read(dir.join("sweep.json"))?)?;
    let layout = diveplane_sweep::layout_of(&manifest);
    let rows = diveplane_sweep::store::read_table(&dir.join("runs.parquet"), &layout)?;
    let param = |name: &str| layout.params.iter().position(|p| p == name);
    let metric = |name: &str| layout.metrics.iter().position(|p| p == name);
    let (Some(k1), Some(k2)) = (param("controller.k1"), param("controller.k2")) else {
        bail!("{}: the trade-off sweep must grid controller.k1 and controller.k2", sweep.display());
    };
    let (camber, pp, xi) =
        (metric("max_camber_m"), metric("steady_depth_oscillation_pp_m"), metric("max_output_error_m"));
    let points: Vec<report::TradeoffPoint> = rows
        .iter()
        .map(|r| {
            let get = |m: Option<usize>| m.and_then(|i| r.metrics[i]);
            report::TradeoffPoint {
                k1: r.params[k1],
                k2: r.params[k2],
                camber_m: get(camber),
                oscillation_m: get(pp),
                output_error_m: get(xi),
                limit_fraction: get(metric("camber_limit_fraction")),
                status: format!("{:?}", r.status).to_lowercase(),
            }
        })
        .collect();
    let mut k2s: Vec<f64> = points.iter().map(|p| p.k2).collect();
    k2s.sort_by(f64::total_cmp);
    k2s.dedup();
    let series = |f: &dyn Fn(&report::TradeoffPoint) -> Option<(f64, f64)>, markers: bool| {
        k2s.iter()
            .map(|&k2| diveplane::output::panels::Series {
                label: format!("k2 = {k2}"),
                points: points.iter().filter(|p| p.k2 == k2).filter_map(f).collect(),
                markers,
            })
            .collect::<Vec<_>>()
    };
    let panels = vec![
        diveplane::output::panels::Panel {
            title: "(a) Peak camber against steady depth oscillation (each point one k1)".into(),
            x_label: "steady depth oscillation, last 10 s [mm p-p]".into(),
            y_label: "peak camber [mm]".into(),
            series: series(&|p| Some((p.oscillation_m? * 1e3, p.camber_m? * 1e3)), true),
        },
        diveplane::output::panels::Panel {
            title: "(b) Steady depth oscillation against k1".into(),
            x_label: "k1 [1/s]".into(),
            y_label: "oscillation [mm p-p]".into(),
            series: series(&|p| Some((p.k1, p.oscillation_m? * 1e3)), false),
        },
    ];
    render::write_figure(
        out,
        "wave_tradeoff",
        "Wave rejection against camber: Eq. (56) on the paper vehicle, Section C wave",
        &panels,
    )
    .map_err(anyhow::Error::msg)?;
    Ok(points)
}

fn cmd_paper(dir: &Path, sections: &PaperSections, shown: &Path, force: bool) -> Result<()> {
    let files =
        scenario_files(dir, &["fig3_nominal", "fig3_slow", "fig4_large", "fig5_plus25", "fig5_minus25", "fig6_waves"])?;
    if files.is_empty() {
        bail!("{}: no scenario files", dir.display());
    }
    let out_dir = OutputDir::prepare(shown, force)?;
    let out = out_dir.path();
    let (entries, analysis, mut failures) = run_all(&files, out, shown)?;
    let combined_order =
        ["waves_depth_change", "waves_plus25", "waves_minus25", "pitch_setpoint", "waves_foils_passive"];
    let mut combined = Vec::new();
    if let Some(d) = &sections.combined {
        let (c, _, f) = run_all(&scenario_files(d, &combined_order)?, out, shown)?;
        failures += f;
        combined = c;
    }
    let mut physical = Vec::new();
    if let Some(d) = &sections.physical {
        let order: Vec<&str> = ["fig3_nominal", "fig3_slow", "fig4_large", "fig5_plus25", "fig5_minus25", "fig6_waves"]
            .into_iter()
            .chain(combined_order)
            .collect();
        let (p, _, f) = run_all(&scenario_files(d, &order)?, out, shown)?;
        failures += f;
        physical = p;
    }
    let tradeoff = sections.tradeoff.as_deref().map(|s| run_tradeoff(s, out)).transpose()?;
    let mut comparison = Vec::new();
    if let Some(d) = &sections.comparison {
        eprintln!("running the law comparison {} ...", d.display());
        comparison = comparison::run(d, 2)?;
        draw_comparison(&comparison, out)?;
    }
    let analysis = analysis.ok_or_else(|| anyhow::anyhow!("{}: no scenario ran", dir.display()))?;
    let mut text = report::render(&analysis, &entries, &combined, "");
    let mut reference = entries;
    reference.extend(combined);
    report::render_wave_readings(&mut text);
    let physical_model = sections
        .physical
        .as_deref()
        .and_then(|d| scenario_files(d, &["fig3_nominal"]).ok())
        .and_then(|files| files.into_iter().next())
        .and_then(|f| Scenario::load(&f).ok())
        .map(|s| s.closed_loop.plant().clone());
    report::render_physical(&mut text, &physical, &reference, physical_model.as_ref());
    if let Some(points) = &tradeoff {
        report::render_tradeoff(&mut text, points);
    }
    report::render_comparison(&mut text, &comparison);
    if let Some(d) = &sections.comparison {
        report_tuned::render_tuned(&mut text, &comparison, &comparison::tuned_headers(d)?);
    }
    text.push_str(REPORT_NOTES);
    let report_path = out.join("report.md");
    output::write_atomic(&report_path, text.as_bytes()).with_context(|| report_path.display().to_string())?;
    out_dir.commit()?;
    let report_path = shown.join("report.md");
    outln!("{}", report_path.display());
    if failures > 0 {
        bail!("{failures} scenario(s) failed; see {}", report_path.display());
    }
    Ok(())
}

fn cmd_calibrate(path: &Path, target_mm: f64, overrides: &[(String, String)]) -> Result<()> {
    if !(target_mm > 0.0 && target_mm.is_finite()) {
        bail!("--target-camber-mm must be positive, got {target_mm}");
    }
    let scenario = load_scenario(path, overrides)?;
    let result = scenario.run().map_err(|f| anyhow::anyhow!("{}: {}", path.display(), f.error))?;
    let Some(current) = scenario.nominal.camber.camber_ref.as_ref().map(|r| r.value) else {
        bail!(
            "{}: the vehicle's camber comes from a fin planform; there is no camber_ref to calibrate",
            path.display()
        );
    };
    let peak_mm = result.summary.max_camber_mm;
    if !(peak_mm > 0.0 && peak_mm.is_finite()) {
        bail!("{}: the run's peak camber is {peak_mm} mm; there is nothing to scale", path.display());
    }
    let calibrated = current * target_mm / peak_mm;
    // The answer must be a camber_ref the vehicle file would accept.
    let (_, low, high, _) = diveplane::vehicle::PLAUSIBLE
        .iter()
        .find(|(name, ..)| *name == "camber.camber_ref")
        .copied()
        .unwrap_or(("", f64::MIN_POSITIVE, f64::MAX, ""));
    if !(low..=high).contains(&calibrated) {
        bail!(
            "--target-camber-mm {}: needs camber_ref = {} m, outside the plausible range [{}, {}] m (peak camber now {peak_mm:.6} mm)",
            diveplane::config::number(target_mm),
            diveplane::config::number(calibrated),
            diveplane::config::number(low),
            diveplane::config::number(high)
        );
    }
    outln!("peak camber with camber_ref = {current} m: {peak_mm:.6} mm");
    outln!("camber_ref for a {target_mm} mm peak: {calibrated:.6} m");
    outln!("implied Z_delta = {:.6} N per m of camber", scenario.plant_model().z_delta * current / calibrated);
    Ok(())
}

fn cmd_export(path: &Path) -> Result<()> {
    let s = load_scenario(path, &[])?;
    let l = &s.closed_loop;
    let diveplane::scenario::ScenarioDepthLaw::DorsalOnly(controller) = l.depth_law() else {
        bail!("{}: export-model supports the dorsal-only controller", path.display());
    };
    let g = controller.gains();
    let epsilon = match g.switching {
        diveplane::control::Switching::Saturation { epsilon } => Some(epsilon),
        diveplane::control::Switching::Sign => None,
    };
    let lambda_c = match *l.command() {
        diveplane::control::CommandGenerator::FourthOrder { lambda, .. } => lambda,
        _ => bail!("{}: export-model supports the fourth-order command", path.display()),
    };
    let v = json!({
        "plant": l.plant().coefficients_json(),
        "controller": {
            "nominal": VehicleModel::new(&s.nominal).coefficients_json(),
            "c_tilde": controller.c_tilde(),
            "b": s.analysis.b.as_slice(),
            "lambda": g.lambda,
            "k1": g.k1,
            "k2": g.k2,
            "epsilon": epsilon,
        },
        "command": {"lambda_c": lambda_c, "initial_depth": s.initial[0], "target_depth": s.target_depth()},
        "duration_s": s.sampling.t_end,
        "sample_s": s.sampling.dt,
        "has_waves": l.disturbance().is_some(),
    });
    outln!("{}", serde_json::to_string_pretty(&v)?);
    Ok(())
}

/// The most repeats of `time`: a benchmark of a 40 s run takes at most minutes.
const MAX_REPEAT: usize = 10_000;

fn cmd_time(
    path: &Path,
    repeat: usize,
    rtol: Option<f64>,
    atol: f64,
    timeseries: Option<&Path>,
    overrides: &[(String, String)],
) -> Result<()> {
    if !(1..=MAX_REPEAT).contains(&repeat) {
        bail!("--repeat must be between 1 and {MAX_REPEAT}, got {repeat}");
    }
    if let Some(rtol) = rtol {
        for (flag, v) in [("--rtol", rtol), ("--atol", atol)] {
            if !(v.is_finite() && (1e-14..=1.0).contains(&v)) {
                bail!(
                    "--{}: {} is outside the range [1e-14, 1] (tighter than f64 resolves, or no accuracy at all)",
                    &flag[2..],
                    diveplane::config::number(v)
                );
            }
        }
    }
    let mut s = load_scenario(path, overrides)?;
    if let Some(rtol) = rtol {
        s.integrator =
            diveplane::scenario::Integrator::Dopri5(diveplane::sim::Tolerances { rtol, atol, ..Default::default() });
    }
    let mut last = None;
    let t0 = std::time::Instant::now();
    for _ in 0..repeat {
        last = Some(s.run().map_err(|f| anyhow::anyhow!("{}: {}", path.display(), f.error))?);
    }
    let per_run = t0.elapsed().as_secs_f64() / repeat as f64;
    let Some(r) = last else { bail!("--repeat must be at least 1") };
    if let Some(p) = timeseries {
        let bytes = output::timeseries::to_csv(&r.samples, s.closed_loop.diagnostics(), s.target_depth())?;
        output::write_atomic(p, &bytes)?;
    }
    outln!(
        "{}",
        json!({"seconds_per_run": per_run, "repeat": repeat, "rhs_evals": r.stats.rhs_evals, "steps": r.stats.accepted})
    );
    Ok(())
}
