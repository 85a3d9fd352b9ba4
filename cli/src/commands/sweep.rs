//! `diveplane sweep`: a Monte-Carlo or grid sweep into a folder (runs.parquet, summary.json,
//! figures), interruptible by SIGINT/SIGTERM and continued with `--resume`.

use crate::outdir::OutputDir;
use crate::render;
use anyhow::{bail, Context, Result};
use std::path::Path;

/// The flags of `sweep` besides the sweep file and `--out`.
pub struct SweepFlags {
    /// `--threads` (default: all cores).
    pub threads: Option<usize>,
    /// `--shard K/N`.
    pub shard: diveplane_sweep::Shard,
    /// `--resume`: continue the sweep already in `--out`.
    pub resume: bool,
    /// `--csv`: also write runs.csv.
    pub csv: bool,
    /// `--force`: replace a non-empty `--out`.
    pub force: bool,
    /// Stop after this many new batches, as an interruption would (for tests).
    pub stop_after_batches: Option<usize>,
}

/// Runs the sweep file `sweep` into `out` and draws its figures.
pub fn command(sweep: &Path, out: &Path, flags: SweepFlags) -> Result<()> {
    let SweepFlags { threads, shard, resume, csv, force, stop_after_batches } = flags;
    if let Some(n) = threads.filter(|&n| n == 0 || n > 1024) {
        bail!("--threads must be between 1 and 1024, got {n}");
    }
    // --resume continues the folder's own sweep; otherwise the folder is new or replaced.
    let dir = if resume { OutputDir::in_place(out)? } else { OutputDir::prepare(out, force)? };
    // SIGINT/SIGTERM: finish the batch in flight, keep every finished batch, exit non-zero.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst));
    let reporter = crate::progress::Reporter::start("sweep");
    let progress = Some(reporter.sweep_callback());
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
    let outcome = diveplane_sweep::run_counted(sweep, &opts);
    drop(reporter);
    let (summary, counts) = match outcome {
        Ok(done) => done,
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
    // The time is this call's: runs an earlier call left finished are counted apart.
    let kept = if counts.kept > 0 { format!(", {} already done", counts.kept) } else { String::new() };
    eprintln!(
        "{} runs ({} ok, {} diverged, {} controller_failed, {} error): {} run in {:.2} s{kept} -> {}",
        summary.runs,
        summary.ok,
        summary.diverged,
        summary.controller_failed,
        summary.error,
        counts.ran,
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// Draws a finished sweep's `histograms` and `influence` figures from its runs.parquet.
pub(crate) fn sweep_figures(out: &Path, summary: &diveplane_sweep::stats::SweepSummary) -> Result<()> {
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
