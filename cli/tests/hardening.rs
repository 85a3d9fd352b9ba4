//! Regressions from the hardening campaign: a closed or full stdout is not a panic.

mod common;

use std::process::Stdio;

#[test]
fn a_reader_that_stops_early_is_not_a_panic() {
    let mut child = common::command()
        .args(["analyze", common::paper_vehicle().to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close our end before the program has started writing, as `| head -0` does: its
    // first write meets a broken pipe.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.code().is_some_and(|c| c == 0 || c == 1), "{:?}", out.status);
}

#[test]
fn a_full_stdout_is_a_clean_error() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else { return };
    let out =
        common::command().args(["analyze", common::paper_vehicle().to_str().unwrap()]).stdout(full).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{err}");
}

fn clean_error(args: &[&str], needles: &[&str]) {
    let out = common::cli(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err}");
    }
}

/// Inputs whose work or memory the campaign found unbounded are refused before any work.
#[test]
fn unbounded_work_is_refused_up_front() {
    let dir = common::tempdir();
    let fig3 = common::paper_scenario("fig3_nominal");
    let combined = common::root().join("scenarios/combined/waves_depth_change.toml");
    let out = dir.path().join("out");
    let (f3, cb, o) = (fig3.to_str().unwrap(), combined.to_str().unwrap(), out.to_str().unwrap());
    clean_error(&["run", f3, "--out", o, "--set", "simulation.sample_s=1e-9"], &["simulation.sample_s", "limit"]);
    clean_error(&["run", f3, "--out", o, "--set", "simulation.step_s=1e-12"], &["simulation.step_s", "limit"]);
    clean_error(
        &["run", cb, "--out", o, "--set", "foils.frequency_hz=1e9"],
        &["foils.frequency_hz", "1e9", "plausible range"],
    );
    let sweep = common::root().join("sweeps/bench_1000.toml");
    clean_error(&["sweep", sweep.to_str().unwrap(), "--out", o, "--threads", "18446744073709551615"], &["--threads"]);
    let huge = dir.path().join("huge.toml");
    let text = std::fs::read_to_string(&sweep)
        .unwrap()
        .replace(
            "base = \"base_fig3_waves.toml\"",
            &format!("base = {:?}", common::root().join("sweeps/base_fig3_waves.toml")),
        )
        .replace("samples = 1000", "samples = 9223372036854775807");
    std::fs::write(&huge, text).unwrap();
    clean_error(&["sweep", huge.to_str().unwrap(), "--out", o], &["huge.toml", "samples", "limit"]);
    assert!(!out.exists(), "nothing is written for refused input");
}

/// A sea, a baseline law or weights out of range are one-line errors naming the field.
#[test]
fn bad_seas_and_baseline_settings_are_refused() {
    let dir = common::tempdir();
    let law = |name: &str| common::root().join(format!("scenarios/comparison/{name}.toml"));
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let lqi = law("lqi");
    let l = lqi.to_str().unwrap();
    for (set, field) in [
        ("sea.hs_m=0", "sea.hs_m"),
        ("sea.tp_s=100", "sea.tp_s"),
        ("sea.gamma=9", "sea.gamma"),
        ("sea.components=0", "sea.components"),
        ("sea.components=100000", "sea.components"),
        ("sea.seed=1.5", "seed"),
        ("controller.max_camber_m=0", "max_camber_m"),
        ("controller.max_pitch_rad=-1", "max_pitch_rad"),
    ] {
        clean_error(&["run", l, "--out", o, "--set", set], &[field]);
    }
    let pid = law("pid");
    clean_error(&["run", pid.to_str().unwrap(), "--out", o, "--set", "controller.bandwidth_rad_s=-1"], &["bandwidth"]);
    // The knobs every gain, filter and limit got: through the CLI too.
    for (set, field) in [
        ("controller.tau_d_s=0", "controller.tau_d_s"),
        ("controller.kp=1e9", "controller.kp"),
        ("controller.integral_max_m_s=-2", "controller.integral_max_m_s"),
        ("controller.feedforward=\"often\"", "controller.feedforward"),
    ] {
        clean_error(&["run", pid.to_str().unwrap(), "--out", o, "--set", set], &[field]);
    }
    let cascade = law("cascaded_pid");
    clean_error(
        &["run", cascade.to_str().unwrap(), "--out", o, "--set", "controller.theta_max_rad=2"],
        &["controller.theta_max_rad"],
    );
    clean_error(
        &["run", law("eq13").to_str().unwrap(), "--out", o, "--set", "controller.feedforward=\"none\""],
        &["controller.feedforward"],
    );
    assert!(!out.exists());
}
