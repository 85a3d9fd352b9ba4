//! `diveplane tune`: the one tuning procedure of `diveplane::tuning` (Eq. 13, the combined
//! controller of Eq. 9-38 and the baselines alike) on one law file, or on every law of the
//! spec (`--all`), each written atomically as a scenario file whose header records the
//! objective, the budget and the held-out result. Runs are counted on the progress line.

use anyhow::{bail, Context, Result};
use diveplane::config::{load_toml, resolve_beside};
use diveplane::tuning::spec::Spec;
use diveplane::tuning::{tune, Progress, TuneOptions};
use std::path::{Path, PathBuf};

pub use diveplane::tuning::DEFAULT_BUDGET;

/// The tuning's runs on the command's progress line.
struct ProgressLine;

impl Progress for ProgressLine {
    fn batch(&self, runs: usize) {
        crate::progress::count(runs as u64);
    }
    fn run_done(&self) {
        crate::progress::tick();
    }
}

/// Writes `text` to `path` atomically.
fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, text).with_context(|| format!("{}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}", path.display()))
}

/// `diveplane tune`: one law into a file, or (`all`) every law of the spec into a folder.
pub fn command(
    scenario: Option<&Path>,
    spec: &Path,
    all: bool,
    out: &Path,
    budget: usize,
    seed: u64,
    threads: usize,
) -> Result<()> {
    let laws: Vec<(PathBuf, PathBuf)> = if all {
        let s: Spec = load_toml(spec)?;
        std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
        s.laws
            .iter()
            .map(|l| {
                let path = resolve_beside(spec, l);
                let file = out.join(path.file_name().unwrap_or_default());
                (path, file)
            })
            .collect()
    } else {
        match scenario {
            Some(s) => vec![(s.to_path_buf(), out.to_path_buf())],
            None => bail!("give a scenario file, or --all"),
        }
    };
    for (law, file) in laws {
        let started = std::time::Instant::now();
        eprintln!("tuning {} (budget {budget}, seed {seed}) ...", law.display());
        let t = tune(&law, spec, &TuneOptions { budget, seed, threads }, &ProgressLine)?;
        write_atomically(&file, &t.text_at(&file)?)?;
        eprintln!(
            "  {}: training {:.4} -> {:.4}, held out {:.4} ({} stopped) -> {:.4} ({} stopped), {:.0} s",
            file.display(),
            t.train.0,
            t.train.1,
            t.held_out.0 .0,
            t.held_out.0 .1,
            t.held_out.1 .0,
            t.held_out.1 .1,
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
