//! The lanes of `diveplane::sim::lanes` against the scalar runs of the same sweep: per-lane
//! control gives every run the bits of `Scenario::run_summary`, and lockstep stays within the
//! sweep's tolerance of it.

use diveplane::sim::lanes::{run, Control};
use std::path::Path;

fn sweep() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/paper_uncertainty.toml")
}

#[test]
fn per_lane_control_gives_every_run_the_bits_of_a_scalar_run() {
    // Runs 2m are calm, 2m + 1 in the Section C wave; nine runs leave one lane to refill.
    let scenarios = diveplane_sweep::scenarios(&sweep(), 0..9).unwrap();
    let refs: Vec<_> = scenarios.iter().collect();
    let reference: Vec<_> = scenarios.iter().map(|s| s.run_summary().unwrap()).collect();
    for control in [Control::Scalar, Control::PerLane] {
        let lanes = run(&refs, control).unwrap();
        // The calm runs are waves of zero amplitude: every evaluation takes the wave in one pass.
        assert_eq!(lanes.wave_passes, lanes.vector_evals, "{control:?}");
        for (k, (got, want)) in lanes.summaries.iter().zip(&reference).enumerate() {
            let got = got.as_ref().unwrap_or_else(|t| panic!("{control:?}: run {k} failed at {t} s"));
            assert_eq!(
                serde_json::to_string(got).unwrap(),
                serde_json::to_string(want).unwrap(),
                "{control:?}: run {k}"
            );
        }
    }
}

#[test]
fn lanes_mixing_calm_water_with_waves_evaluate_each_sea_alone_with_the_same_bits() {
    // Runs 0, 3 and 4 in calm water (no disturbance at all, not a wave of zero amplitude):
    // a set of four lanes holding one of them evaluates each lane's sea on its own.
    let mut scenarios = diveplane_sweep::scenarios(&sweep(), 0..7).unwrap();
    for k in [0, 3, 4] {
        let s = &mut scenarios[k];
        s.closed_loop = s.closed_loop.clone().with_disturbance(diveplane::disturbance::Disturbances::default());
    }
    let refs: Vec<_> = scenarios.iter().collect();
    let lanes = run(&refs, Control::PerLane).unwrap();
    assert!(lanes.wave_passes < lanes.vector_evals, "{} of {}", lanes.wave_passes, lanes.vector_evals);
    for (k, (got, s)) in lanes.summaries.iter().zip(&scenarios).enumerate() {
        let got = got.as_ref().unwrap_or_else(|t| panic!("run {k} failed at {t} s"));
        let want = s.run_summary().unwrap();
        assert_eq!(serde_json::to_string(got).unwrap(), serde_json::to_string(&want).unwrap(), "run {k}");
    }
}

#[test]
fn lockstep_stays_within_the_tolerance_and_takes_the_most_steps() {
    let scenarios = diveplane_sweep::scenarios(&sweep(), 0..8).unwrap();
    let refs: Vec<_> = scenarios.iter().collect();
    let per_lane = run(&refs, Control::PerLane).unwrap();
    let lockstep = run(&refs, Control::Lockstep).unwrap();
    for (k, (a, b)) in per_lane.summaries.iter().zip(&lockstep.summaries).enumerate() {
        let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
        // rtol 1e-6 on a depth of about 1 m; the camber is the law's high-gain output.
        assert!((a.max_depth_error_m - b.max_depth_error_m).abs() < 1e-5, "run {k}");
        assert!((a.final_depth_m - b.final_depth_m).abs() < 1e-5, "run {k}");
        assert!((a.max_camber_m - b.max_camber_m).abs() < 1e-3 * a.max_camber_m, "run {k}");
        // One step size for four runs is never larger than each run's own.
        assert!(b.steps_accepted >= a.steps_accepted, "run {k}: {} {}", b.steps_accepted, a.steps_accepted);
    }
    // Four lanes per vector evaluation.
    let evals: u64 = per_lane.summaries.iter().map(|s| s.as_ref().unwrap().rhs_evals).sum();
    assert!(per_lane.vector_evals * 4 >= evals - 2 * 8 && per_lane.vector_evals < evals);
}

#[test]
fn runs_that_fail_alone_fail_in_the_lanes_and_the_others_keep_their_bits() {
    // +-90 % on the heave and pitch damping: some plants diverge, the law's b* may vanish.
    let dir = tempfile::tempdir().unwrap();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/base_fig3_waves.toml");
    let mut text = std::fs::read_to_string(sweep()).unwrap();
    text = text.replace("base = \"base_fig3_waves.toml\"", &format!("base = {:?}", base.display().to_string()));
    text = text.replace("low = -0.25", "low = -0.9").replace("high = 0.25", "high = 0.9");
    let path = dir.path().join("wide.toml");
    std::fs::write(&path, text).unwrap();
    let scenarios = diveplane_sweep::scenarios(&path, 0..24).unwrap();
    let refs: Vec<_> = scenarios.iter().collect();
    let alone: Vec<_> = scenarios.iter().map(|s| s.run_summary()).collect();
    let failures = alone.iter().filter(|r| r.is_err()).count();
    assert!(failures > 0 && failures < alone.len(), "{failures} of {} failed: pick a wider range", alone.len());
    let lanes = run(&refs, Control::PerLane).unwrap();
    for (k, (got, want)) in lanes.summaries.iter().zip(&alone).enumerate() {
        match (got, want) {
            (Ok(got), Ok(want)) => {
                assert_eq!(serde_json::to_string(got).unwrap(), serde_json::to_string(want).unwrap(), "run {k}")
            }
            (Err(t), Err(e)) => {
                let te = e.time().unwrap_or(f64::NAN);
                assert_eq!(t.to_bits(), te.to_bits(), "run {k}: lanes {t}, alone {e}");
            }
            _ => panic!("run {k}: lanes {got:?}, alone {want:?}"),
        }
    }
}
