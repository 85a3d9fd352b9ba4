//! `diveplane sweep-merge`: the shard folders of one sweep merged into one runs.parquet,
//! every id checked to appear once, and the sweep's figures drawn.

use super::sweep::sweep_figures;
use crate::outdir::OutputDir;
use anyhow::Result;
use std::path::{Path, PathBuf};

/// Merges the shard folders `dirs` into `out` (replacing a non-empty `out` only with `force`).
pub fn command(dirs: &[PathBuf], out: &Path, force: bool) -> Result<()> {
    let dir = OutputDir::prepare(out, force)?;
    let summary = diveplane_sweep::merge(dirs, dir.path())?;
    sweep_figures(dir.path(), &summary)?;
    dir.commit()?;
    eprintln!("merged {} runs -> {}", summary.runs, out.display());
    Ok(())
}
