//! `diveplane time`: seconds per run of a scenario over repeated runs, as JSON (for bench/).

use super::load_scenario;
use crate::args::Method;
use anyhow::{bail, Result};
use diveplane::output;
use diveplane::scenario::Integrator;
use diveplane::sim::Tolerances;
use serde_json::json;
use std::path::Path;

/// The most repeats of `time`: a benchmark of a 40 s run takes at most minutes.
const MAX_REPEAT: usize = 10_000;

/// Times `repeat` runs of the scenario at `path` (with the adaptive `method` at `rtol`/`atol`
/// when `rtol` is given) and prints seconds per run; writes the last run to `timeseries`.
pub fn command(
    path: &Path,
    repeat: usize,
    rtol: Option<(f64, Method)>,
    atol: f64,
    timeseries: Option<&Path>,
    overrides: &[(String, String)],
) -> Result<()> {
    if !(1..=MAX_REPEAT).contains(&repeat) {
        bail!("--repeat must be between 1 and {MAX_REPEAT}, got {repeat}");
    }
    if let Some((rtol, _)) = rtol {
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
    if let Some((rtol, method)) = rtol {
        let tol = Tolerances { rtol, atol, ..Default::default() };
        s.integrator = match method {
            Method::Dopri5 => Integrator::Dopri5(tol),
            Method::Dop853 => Integrator::Dop853(tol),
        };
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
        json!({"seconds_per_run": per_run, "repeat": repeat, "rhs_evals": r.stats.rhs_evals, "steps": r.stats.accepted, "rejected": r.stats.rejected})
    );
    Ok(())
}
