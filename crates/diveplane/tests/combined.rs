//! The combined dorsal + caudal controller on its five scenarios: stability, limits,
//! bounded estimates, learning, the pitch set point, active vs passive foils, and
//! A_i changing only on flap-cycle boundaries.

mod common;

use diveplane::scenario::{RunResult, Scenario};
use std::path::PathBuf;

fn combined(name: &str) -> PathBuf {
    common::root().join("scenarios/combined").join(format!("{name}.toml"))
}

fn run(name: &str) -> (Scenario, RunResult) {
    let s = Scenario::load(&combined(name)).unwrap();
    let r = s.run().unwrap_or_else(|e| panic!("{name}: {e}"));
    (s, r)
}

#[test]
fn all_five_run_stable_with_bounded_depth_error_and_st_in_limits() {
    for name in ["waves_depth_change", "waves_plus25", "waves_minus25", "pitch_setpoint", "waves_foils_passive"] {
        let (s, r) = run(name);
        assert_eq!(r.samples.last().unwrap().t, s.sampling.t_end, "{name} ran to the end");
        let m = r.summary.combined.as_ref().unwrap();
        let st_max = s.file.foils.as_ref().unwrap().st_max;
        assert!(
            m.strouhal_min >= 0.0 && m.strouhal_max <= st_max,
            "{name}: St in [{}, {}]",
            m.strouhal_min,
            m.strouhal_max
        );
        let after: f64 = r.samples.iter().filter(|x| x.t >= 20.0).map(|x| (x.z - x.y_r).abs()).fold(0.0, f64::max);
        assert!(after < 0.05, "{name}: depth error after the transient {after}");
        assert!(m.estimate_max_abs < 100.0, "{name}: estimates bounded, {}", m.estimate_max_abs);
    }
}

#[test]
fn the_estimator_learns_on_the_nominal_and_plus_25_plants() {
    for name in ["waves_depth_change", "waves_plus25"] {
        let (_, r) = run(name);
        let m = r.summary.combined.unwrap();
        let (first, last) =
            (m.prediction_error_first_quarter_rad.unwrap(), m.prediction_error_last_quarter_rad.unwrap());
        assert!(last < first, "{name}: prediction error {first} -> {last}");
    }
}

#[test]
fn active_foils_cut_pitch_rms_by_30_percent_against_passive() {
    let (_, active) = run("waves_depth_change");
    let (_, passive) = run("waves_foils_passive");
    let (a, p) = (active.summary.pitch_rms_after_deg, passive.summary.pitch_rms_after_deg);
    assert!(a <= 0.7 * p, "active {a} deg vs passive {p} deg");
}

#[test]
fn pitch_setpoint_reaches_two_degrees_at_the_cycle_instants() {
    let (_, r) = run("pitch_setpoint");
    let m = r.summary.combined.unwrap();
    let offset = m.steady_pitch_offset_sampled_deg.unwrap();
    assert!(offset.abs() < 0.1, "theta(kT_p) - 2 deg = {offset}");
    let last = r.samples.last().unwrap();
    assert!((last.theta_star.to_degrees() - 2.0).abs() < 1e-12);
}

#[test]
fn tip_travel_changes_only_on_cycle_boundaries_for_any_step() {
    for (integrator, step) in [("rk4", "step_s = 0.0007"), ("dopri5", "max_step_s = 0.01")] {
        let dir = common::tempdir();
        let line = format!("vehicle = {:?}", common::paper_vehicle().to_str().unwrap());
        let sim = format!("integrator = \"{integrator}\"\n{step}");
        let path = common::edited(
            &combined("waves_depth_change"),
            &[
                ("vehicle = \"../../vehicles/paper.toml\"", line.as_str()),
                (
                    "duration_s = 40.0\nsample_s = 0.01\nintegrator = \"rk4\"\nstep_s = 0.001",
                    "duration_s = 3.0\nsample_s = 0.001\nSIM",
                ),
            ],
            dir.path(),
            "s.toml",
        );
        let text = std::fs::read_to_string(&path).unwrap().replace("SIM", &sim);
        std::fs::write(&path, text).unwrap();
        let s = Scenario::load(&path).unwrap();
        let r = s.run().unwrap();
        let period = s.pitch_model.as_ref().unwrap().period;
        assert!((period - 0.1).abs() < 1e-15);
        for (k, c) in r.cycles.iter().enumerate() {
            assert_eq!(c.k, k);
            assert_eq!(c.t, k as f64 * period, "cycle {k} starts exactly at k T_p");
        }
        let mut changes = 0;
        for w in r.samples.windows(2) {
            if w[1].tip != w[0].tip {
                changes += 1;
                // A cycle boundary k T_p lies in (t_prev, t].
                let k = (w[1].t / period).floor();
                let boundary = [k, k + 1.0].map(|k| k * period).into_iter().any(|b| w[0].t < b && b <= w[1].t);
                assert!(boundary, "{integrator}: A changed between t = {} and {}", w[0].t, w[1].t);
            }
        }
        assert!(changes > 10, "{integrator}: the foils were driven ({changes} changes)");
    }
}
