//! One regression per distinct cause in the table of issue 13 (the hardening campaign):
//! each input is refused with a one-line error naming the file, the field, the value and
//! the limit, or it runs in bounded time and memory. Resume, merge and locking are in
//! `resume_integrity.rs`; broken pipes, thread counts and huge sample counts in `hardening.rs`.

mod common;

use common::{cli_bounded, s};
use std::path::{Path, PathBuf};

/// Asserts a clean refusal: non-zero exit, no panic, one line, every needle present, no "diverged".
fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = cli_bounded(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{args:?}: {err}");
    assert!(!err.contains("diverged"), "an input error, not a divergence: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err}");
    }
    err
}

/// A copy of the paper vehicle with `key = { value = ...` of one parameter replaced, and a
/// Fig. 3 scenario that flies it.
fn vehicle_with(dir: &Path, key: &str, value: &str) -> (PathBuf, PathBuf) {
    let text = std::fs::read_to_string(common::paper_vehicle()).unwrap();
    let prefix = format!("\n{key} = {{ value = ");
    let start = text.find(&prefix).unwrap_or_else(|| panic!("{key} not in paper.toml")) + prefix.len();
    let end = start + text[start..].find(',').unwrap();
    let vehicle = dir.join("vehicle.toml");
    std::fs::write(&vehicle, format!("{}{value}{}", &text[..start], &text[end..])).unwrap();
    let scenario = common::fig3_with(dir, &vehicle, &[]);
    (vehicle, scenario)
}

#[test]
fn implausible_vehicle_scales_and_coefficients_are_refused_with_their_range() {
    for (key, value, field) in [
        // The station table was "not increasing" past validation and panicked.
        ("length", "5e-324", "reference.length"),
        // These hung in nalgebra's SVD inside the linear analysis.
        ("speed", "1e300", "reference.speed"),
        ("z_w", "1e308", "hydrodynamics.z_w"),
        ("m_q", "-1e308", "hydrodynamics.m_q"),
        ("density", "0.001", "reference.density"),
    ] {
        let dir = common::tempdir();
        let (vehicle, scenario) = vehicle_with(dir.path(), key, value);
        let out = dir.path().join("out");
        let shown = value.trim_start_matches('-');
        refused(&["run", s(&scenario), "--out", s(&out)], &["vehicle.toml", field, shown, "plausible range"]);
        refused(&["analyze", s(&vehicle)], &["vehicle.toml", field, shown, "plausible range"]);
        assert!(!out.exists(), "nothing is written for refused input");
    }
}

#[test]
fn a_hundred_thousand_crossflow_stations_are_refused() {
    let dir = common::tempdir();
    let n = 100_000;
    let xs: Vec<String> = (0..n).map(|i| format!("{:.6}", -0.6 + 1.2 * i as f64 / (n - 1) as f64)).collect();
    let table = format!(
        "stations = {{ x = [{}], b = [{}], unit = \"m\", source = \"inferred\" }}",
        xs.join(", "),
        vec!["0.09"; n].join(", ")
    );
    let text = std::fs::read_to_string(common::paper_vehicle()).unwrap();
    let line = text.lines().find(|l| l.starts_with("breadth = ")).unwrap();
    let vehicle = dir.path().join("vehicle.toml");
    std::fs::write(&vehicle, text.replace(line, &table)).unwrap();
    refused(&["analyze", s(&vehicle)], &["vehicle.toml", "crossflow.stations", "100000", "limit of 1000"]);
}

#[test]
fn the_discrete_pitch_model_refuses_implausible_operating_points() {
    let v = common::paper_vehicle();
    // exp(A_p T_p) with T_p = 1e308 s never finished.
    refused(
        &["analyze", s(&v), "--pitch-model", "--frequency-hz", "1e-308"],
        &["--frequency-hz", "1e-308", "plausible range [0.01, 100]"],
    );
    refused(&["analyze", s(&v), "--pitch-model", "--theta-star-deg", "1.8e308"], &["--theta-star-deg", "paper.toml"]);
    refused(&["analyze", s(&v), "--pitch-model", "--st-star", "1e9"], &["st-star", "plausible range"]);
}

#[test]
fn pitch_set_points_beyond_the_model_limit_are_refused() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let scenario = common::root().join("scenarios/combined/pitch_setpoint.toml");
    // This one hung in plotters' tick search after the run.
    refused(
        &["run", s(&scenario), "--out", s(&out), "--set", "controller.theta_star_deg=1e300"],
        &["pitch_setpoint.toml", "controller.theta_star_deg", "1e300", "plausible range"],
    );
    refused(
        &["run", s(&scenario), "--out", s(&out), "--set", "controller.theta_star_deg=1.8e308"],
        &["controller.theta_star_deg", "1.8e308", "not a finite number"],
    );
    refused(
        &["run", s(&scenario), "--out", s(&out), "--set", "controller.theta_step_deg=80"],
        &["controller.theta_step_deg", "plausible range"],
    );
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("theta_star_deg = 0.0", "theta_star_deg = 1.8e308")
        .replace("../../vehicles/paper.toml", s(&common::paper_vehicle()));
    let file = dir.path().join("theta.toml");
    std::fs::write(&file, text).unwrap();
    refused(&["run", s(&file), "--out", s(&out)], &["theta.toml:"]);
    assert!(!out.exists());
}

#[test]
fn calibrating_to_a_vanishing_camber_is_refused_not_printed_as_nan() {
    let fig3 = common::paper_scenario("fig3_nominal");
    let err = refused(
        &["calibrate", s(&fig3), "--target-camber-mm", "1e-308"],
        &["--target-camber-mm", "1e-308", "camber_ref", "plausible range"],
    );
    assert!(!err.contains("NaN") && !err.contains("inf"), "{err}");
    let out = cli_bounded(&["calibrate", s(&fig3), "--target-camber-mm", "26.3"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && text.contains("885.14"), "{text}");
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
}

#[test]
fn sample_and_step_counts_beyond_the_limits_are_refused() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let fig3 = common::paper_scenario("fig3_nominal");
    let waves = common::root().join("sweeps/base_fig3_waves.toml");
    // 1e-308 gave a timeseries of "inf" rows.
    refused(
        &["run", s(&fig3), "--out", s(&out), "--set", "simulation.sample_s=1e-308"],
        &["simulation.sample_s", "inf", "limit of 1e6"],
    );
    refused(
        &["run", s(&fig3), "--out", s(&out), "--set", "simulation.duration_s=1e6", "--set", "simulation.sample_s=1e-6"],
        &["simulation.duration_s=1e6", "simulation.sample_s", "limit of 1e6"],
    );
    let long = common::edited(
        &fig3,
        &[
            ("vehicle = \"../../vehicles/paper.toml\"", &format!("vehicle = {:?}", common::paper_vehicle())),
            ("duration_s = 40.0", "duration_s = 1e9"),
            ("sample_s = 0.01", "sample_s = 1e3"),
            ("step_s = 0.001", "step_s = 1e-9"),
        ],
        dir.path(),
        "long.toml",
    );
    refused(&["run", s(&long), "--out", s(&out)], &["long.toml", "simulation.step_s", "1.000e18", "limit of 1e7"]);
    refused(
        &["run", s(&waves), "--out", s(&out), "--set", "simulation.max_step_s=1e-12"],
        &["simulation.max_step_s", "4.000e13", "limit of 1e7"],
    );
    assert!(!out.exists());
}

#[test]
fn non_finite_and_implausible_scenario_values_are_refused() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let fig3 = common::paper_scenario("fig3_nominal");
    let f = s(&fig3);
    let o = s(&out);
    for (set, needles) in [
        ("paper.max_camber_m.value=nan", &["paper.max_camber_m.value", "NaN", "not finite"][..]),
        ("actuators.camber_max_m=inf", &["camber_max_m", "inf"][..]),
        // Reported as a divergence at t = 0.001 s before.
        ("command.lambda_c=1e300", &["command.lambda_c", "1e300", "plausible range (0, 10]"][..]),
        ("command.lambda_c=11", &["command.lambda_c", "11", "plausible range (0, 10]"][..]),
        ("command.target_depth_m=1.8e308", &["command.target_depth_m", "1.8e308", "not a finite number"][..]),
        ("command.target_depth_m=1e5", &["command.target_depth_m", "100000 m", "rated depth", "[0, 100]"][..]),
        ("initial.z_m=-1", &["initial.z_m", "-1 m", "[0, 100]"][..]),
    ] {
        refused(&["run", f, "--out", o, "--set", set], needles);
    }
    refused(
        &["run", f, "--out", o, "--set", "command.lambda_c=5", "--set", "simulation.step_s=0.2"],
        &["command.lambda_c", "rate x step", "limit of 0.5"],
    );
    // The vehicle's own limit, written as TOML inf.
    let physical = common::root().join("vehicles/physical.toml");
    let text = std::fs::read_to_string(&physical).unwrap();
    let vehicle = dir.path().join("vehicle.toml");
    std::fs::write(&vehicle, text.replace("max = { value = 0.04,", "max = { value = inf,")).unwrap();
    std::fs::write(
        dir.path().join("physical_foils.csv"),
        std::fs::read(common::root().join("vehicles/physical_foils.csv")).unwrap(),
    )
    .unwrap();
    refused(&["analyze", s(&vehicle)], &["vehicle.toml", "actuators.camber.max", "inf", "not finite"]);
    // A rated depth given in the vehicle file is the one that applies.
    let rated = dir.path().join("rated.toml");
    let paper = std::fs::read_to_string(common::paper_vehicle()).unwrap();
    std::fs::write(
        &rated,
        paper.replace("[limits]\n", "[limits]\nrated_depth = { value = 0.5, unit = \"m\", source = \"inferred\" }\n"),
    )
    .unwrap();
    let scenario = common::fig3_with(dir.path(), &rated, &[]);
    refused(&["run", s(&scenario), "--out", o], &["scenario.toml", "command.target_depth_m", "[0, 0.5]"]);
    assert!(!out.exists());
}

#[test]
fn referenced_paths_that_are_not_regular_files_are_refused_by_the_referring_field() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let bench = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml")).unwrap();
    let fig3 = std::fs::read_to_string(common::paper_scenario("fig3_nominal")).unwrap();
    let sweep_dir = dir.path().join("sub");
    std::fs::create_dir(&sweep_dir).unwrap();
    for (name, target, problem) in [
        ("null", "/dev/null".to_string(), "not a regular file"),
        ("folder", s(&sweep_dir).to_string(), "is a directory"),
        ("self", "self.toml".to_string(), "the referring file itself"),
        ("missing", "missing.toml".to_string(), "cannot be read"),
    ] {
        let file = if name == "self" { "self.toml".to_string() } else { format!("{name}.toml") };
        let sweep = dir.path().join(format!("sweep_{file}"));
        let target_sweep = if name == "self" { format!("sweep_{file}") } else { target.clone() };
        std::fs::write(&sweep, bench.replace("base = \"base_fig3_waves.toml\"", &format!("base = {target_sweep:?}")))
            .unwrap();
        refused(&["sweep", s(&sweep), "--out", s(&out)], &[&format!("sweep_{file}"), "field `base`", problem]);
        let scenario = dir.path().join(&file);
        std::fs::write(
            &scenario,
            fig3.replace("vehicle = \"../../vehicles/paper.toml\"", &format!("vehicle = {target:?}")),
        )
        .unwrap();
        refused(&["run", s(&scenario), "--out", s(&out)], &[&file, "field `vehicle`", problem]);
    }
    refused(&["run", "/dev/null", "--out", s(&out)], &["/dev/null", "not a regular file"]);
    refused(&["analyze", s(&sweep_dir)], &["sub", "is a directory"]);
    assert!(!out.exists());
}

#[test]
fn extreme_gains_run_in_bounded_time_or_stop_with_the_time_they_diverged() {
    let dir = common::tempdir();
    for (scenario, name) in [
        (common::paper_scenario("fig3_nominal"), "rk4"),
        (common::root().join("sweeps/base_fig3_waves.toml"), "dopri5"),
    ] {
        let out = dir.path().join(name);
        let o = cli_bounded(&["run", s(&scenario), "--out", s(&out), "--set", "controller.k1=1e6"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        match o.status.code() {
            Some(0) => {
                let summary: serde_json::Value =
                    serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
                assert!(summary["final_depth_m"].as_f64().is_some_and(f64::is_finite), "{summary}");
            }
            // A divergence, or the adaptive step budget, each with the time it reached.
            Some(1) => assert!(
                (err.contains("diverged at t =") || err.contains("budget of a run"))
                    && err.trim_end().lines().count() == 1,
                "{err}"
            ),
            other => panic!("exit {other:?}: {err}"),
        }
    }
}

#[test]
fn a_grid_of_a_hundred_thousand_values_plans_quickly_and_is_bounded_by_batches() {
    let dir = common::tempdir();
    let text = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml")).unwrap();
    let values: Vec<String> = (0..100_000).map(|i| format!("{}", i as f64 * 1e-5)).collect();
    let sweep = dir.path().join("grid.toml");
    std::fs::write(
        &sweep,
        text.replace(
            "base = \"base_fig3_waves.toml\"",
            &format!("base = {:?}", common::root().join("sweeps/base_fig3_waves.toml")),
        )
        .replace("samples = 1000", "samples = 1")
        .replace("values = [0.0, 1.0]", &format!("values = [{}]", values.join(", "))),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = cli_bounded(&["sweep", s(&sweep), "--out", s(&out), "--stop-after-batches", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked") && err.contains("interrupted after 500 of 100000 runs"), "{err}");
    let manifest: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(manifest["total"], 100_000);
    let samples = dir.path().join("samples.toml");
    std::fs::write(
        &samples,
        std::fs::read_to_string(&sweep).unwrap().replace("samples = 1\n", "samples = 100000000\n"),
    )
    .unwrap();
    refused(&["sweep", s(&samples), "--out", s(&dir.path().join("o2"))], &["samples.toml", "limit of 100000000 runs"]);
}

/// Fuzz reproducers (`fuzz_long`, seed 1): a sweep's base scenario naming an empty or
/// folder path as its vehicle gave "`.: cannot read file`" without the base or the field.
#[test]
fn a_sweep_base_naming_a_bad_vehicle_names_the_base_and_its_field() {
    let dir = common::tempdir();
    let bench = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml")).unwrap();
    let base = std::fs::read_to_string(common::root().join("sweeps/base_fig3_waves.toml")).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), bench.replace("base_fig3_waves.toml", "base.toml")).unwrap();
    for (vehicle, problem) in [("", "is a directory"), (".", "is a directory"), ("nowhere.toml", "cannot be read")] {
        std::fs::write(
            dir.path().join("base.toml"),
            base.replace("vehicle = \"../vehicles/paper.toml\"", &format!("vehicle = {vehicle:?}")),
        )
        .unwrap();
        let out = dir.path().join("out");
        refused(
            &["sweep", s(&dir.path().join("sweep.toml")), "--out", s(&out)],
            &["base.toml", "field `vehicle`", problem],
        );
        assert!(!out.exists());
    }
}

/// Fuzz reproducer (`fuzz_long`, seed 1, case 448): a wave a million times faster made each
/// adaptive run crawl towards its step budget (a sweep of them outlived the kill-switch).
#[test]
fn a_wave_faster_than_any_sea_is_refused() {
    let dir = common::tempdir();
    let waves = common::root().join("sweeps/base_fig3_waves.toml");
    refused(
        &["run", s(&waves), "--out", s(&dir.path().join("out")), "--set", "waves.frequency_rad_s=5.817e6"],
        &["base_fig3_waves.toml", "waves.frequency_rad_s", "5.817e6", "plausible range (0, 50]"],
    );
}

/// Fuzz reproducer (`fuzz_long`, seed 7, case 2203): 8e6 samples were within the old limit
/// of 10^7 but took over a minute to write as CSV and draw on a loaded machine.
#[test]
fn a_million_samples_is_the_limit() {
    let dir = common::tempdir();
    let fig3 = common::paper_scenario("fig3_nominal");
    refused(
        &["run", s(&fig3), "--out", s(&dir.path().join("out")), "--set", "simulation.sample_s=1e-5"],
        &["simulation.sample_s", "4.000e6", "limit of 1e6"],
    );
}
