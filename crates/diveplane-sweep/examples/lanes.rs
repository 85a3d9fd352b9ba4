//! Runs the first N runs of a sweep (default `sweeps/paper_uncertainty.toml`, N = 64) alone and
//! through `diveplane::sim::lanes` (scalar, per-lane, lockstep), and prints each way's time
//! and work: `cargo run --release -p diveplane-sweep --example lanes -- [SWEEP] [N] [MODE]`,
//! MODE one of all (default), run_summary, scalar, per_lane, lockstep (one, for profiling).

use diveplane::sim::lanes::{run, Control};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let sweep = args.get(1).map_or("sweeps/paper_uncertainty.toml", String::as_str);
    let n: u64 = args.get(2).map_or(Ok(64), |s| s.parse())?;
    let mode = args.get(3).map_or("all", String::as_str);
    let scenarios = diveplane_sweep::scenarios(std::path::Path::new(sweep), 0..n)?;
    let refs: Vec<_> = scenarios.iter().collect();
    if matches!(mode, "all" | "run_summary") {
        let t0 = Instant::now();
        let evals: u64 = scenarios.iter().filter_map(|s| s.run_summary().ok()).map(|s| s.rhs_evals).sum();
        let dt = t0.elapsed().as_secs_f64();
        println!("run_summary: {:.3} ms per run, {evals} evaluations", 1e3 * dt / n as f64);
    }
    for (name, control) in
        [("scalar", Control::Scalar), ("per_lane", Control::PerLane), ("lockstep", Control::Lockstep)]
    {
        if mode != "all" && mode != name {
            continue;
        }
        let t0 = Instant::now();
        let out = run(&refs, control)?;
        let dt = t0.elapsed().as_secs_f64();
        let ok: Vec<_> = out.summaries.iter().filter_map(|s| s.as_ref().ok()).collect();
        let evals: u64 = ok.iter().map(|s| s.rhs_evals).sum();
        let steps: u64 = ok.iter().map(|s| s.steps_accepted + s.steps_rejected).sum();
        println!(
            "{name}: {:.3} ms per run, {evals} evaluations per lane, {} vector evaluations, {steps} steps, {} of {n} ran",
            1e3 * dt / n as f64,
            out.vector_evals,
            ok.len()
        );
    }
    Ok(())
}
