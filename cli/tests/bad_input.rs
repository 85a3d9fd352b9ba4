//! Every bad input of the core issue exits non-zero with one line naming the file
//! and the field, and never panics.

mod common;

use common::{cli, stderr};
use std::path::Path;

/// Asserts a one-line error mentioning every needle, and no panic.
fn assert_clean_error(args: &[&str], needles: &[&str]) {
    let out = cli(args);
    let (ok, err) = (out.status.success(), stderr(&out));
    assert!(!ok, "expected failure for {args:?}");
    assert!(!err.contains("panicked"), "panic: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err:?}");
    }
}

fn run_args<'a>(scenario: &'a Path, out: &'a Path) -> Vec<&'a str> {
    vec!["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]
}

fn bad_vehicle(dir: &Path, from: &str, to: &str) -> std::path::PathBuf {
    common::edited(&common::paper_vehicle(), &[(from, to)], dir, "vehicle.toml")
}

#[test]
fn missing_file() {
    assert_clean_error(&["analyze", "no/such/vehicle.toml"], &["no/such/vehicle.toml", "cannot read"]);
    assert_clean_error(&["run", "no/such/scenario.toml", "--out", "x"], &["no/such/scenario.toml"]);
}

#[test]
fn malformed_toml() {
    let dir = common::tempdir();
    let v = bad_vehicle(dir.path(), "[reference]", "[reference");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml:"]);
}

#[test]
fn unknown_field_in_vehicle_and_scenario() {
    let dir = common::tempdir();
    let v = bad_vehicle(
        dir.path(),
        "[hydrodynamics]\n",
        "[hydrodynamics]\nz_ww = { value = 1.0, unit = \"-\", source = \"appendix\" }\n",
    );
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "z_ww"]);
    let s = common::fig3_with(dir.path(), &common::paper_vehicle(), &[("k1 = 1.0", "k_1 = 1.0")]);
    let out = dir.path().join("out");
    assert_clean_error(&run_args(&s, &out), &["scenario.toml", "k_1"]);
}

#[test]
fn missing_required_field() {
    let dir = common::tempdir();
    let v = bad_vehicle(dir.path(), "z_w = { value = -0.569e-2, unit = \"-\", source = \"appendix\" }\n", "");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "z_w"]);
    let s = common::fig3_with(dir.path(), &common::paper_vehicle(), &[("k2 = 0.0101\n", "")]);
    assert_clean_error(&run_args(&s, &dir.path().join("out")), &["scenario.toml", "k2"]);
}

#[test]
fn non_positive_length_or_speed() {
    let dir = common::tempdir();
    let v = bad_vehicle(dir.path(), "length = { value = 1.282", "length = { value = 0.0");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "reference.length", "positive"]);
    let v = bad_vehicle(dir.path(), "speed = { value = 3.6", "speed = { value = -3.6");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "reference.speed", "positive"]);
}

#[test]
fn nan_coefficient() {
    let dir = common::tempdir();
    let v = bad_vehicle(dir.path(), "m_w = { value = 0.314e-2", "m_w = { value = nan");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "hydrodynamics.m_w", "not finite"]);
}

#[test]
fn wrong_unit() {
    let dir = common::tempdir();
    let v =
        bad_vehicle(dir.path(), "z_gb = { value = 0.005788, unit = \"m\"", "z_gb = { value = 0.5788, unit = \"cm\"");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "mass.z_gb", "unit"]);
}

#[test]
fn non_hurwitz_lambda() {
    let dir = common::tempdir();
    // lambda_2 lambda_1 = 17 * 1 < lambda_0 = 20.
    let s = common::fig3_with(dir.path(), &common::paper_vehicle(), &[("lambda_1 = 64.0", "lambda_1 = 1.0")]);
    assert_clean_error(&run_args(&s, &dir.path().join("out")), &["scenario.toml", "controller.lambda", "Hurwitz"]);
}

#[test]
fn non_positive_epsilon() {
    let dir = common::tempdir();
    for eps in ["0.0", "-0.01"] {
        let line = format!("epsilon = {eps} }}");
        let s = common::fig3_with(dir.path(), &common::paper_vehicle(), &[("epsilon = 0.01 }", line.as_str())]);
        assert_clean_error(&run_args(&s, &dir.path().join("out")), &["scenario.toml", "controller.switching.epsilon"]);
    }
}

#[test]
fn unknown_plant_coefficient() {
    let dir = common::tempdir();
    let s = common::fig3_with(
        dir.path(),
        &common::paper_vehicle(),
        &[("[simulation]", "[plant]\nscale = { z_v = 1.1 }\n\n[simulation]")],
    );
    assert_clean_error(&run_args(&s, &dir.path().join("out")), &["scenario.toml", "plant.scale.z_v"]);
}

#[test]
fn vehicle_without_unstable_zero_or_not_controllable() {
    let dir = common::tempdir();
    // A minimum-phase vehicle is analysed (and said to be so); the dorsal-only law refuses it.
    let v = bad_vehicle(dir.path(), "m_w = { value = 0.314e-2", "m_w = { value = -0.314e-2");
    let out = common::command().args(["analyze", v.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("minimum phase: z/delta has no right-half-plane zero"));
    let s = common::fig3_with(dir.path(), &v, &[]);
    let run_out = dir.path().join("out");
    assert_clean_error(&run_args(&s, &run_out), &["field `controller`", "right-half-plane zero", "minimum phase"]);
    let v = bad_vehicle(dir.path(), "z_delta = { value = 0.3398", "z_delta = { value = 0.0");
    assert_clean_error(&["analyze", v.to_str().unwrap()], &["vehicle.toml", "not controllable"]);
}

/// Settings meant for another integrator or switching kind are refused, naming the field.
#[test]
fn settings_that_do_not_apply_are_refused() {
    let dir = common::tempdir();
    let cases: [(&[(&str, &str)], &str); 4] = [
        (&[("step_s = 0.001", "step_s = 0.001\nrtol = 1e-6")], "rtol"),
        (&[("step_s = 0.001", "step_s = 0.001\nmax_step_s = 0.01")], "max_step_s"),
        (&[("integrator = \"rk4\"", "integrator = \"dopri5\"")], "step_s"),
        (&[("{ kind = \"saturation\", epsilon = 0.01 }", "{ kind = \"sign\", epsilon = 0.01 }")], "epsilon"),
    ];
    for (i, (edits, field)) in cases.iter().enumerate() {
        let sub = dir.path().join(format!("c{i}"));
        std::fs::create_dir_all(&sub).unwrap();
        let s = common::fig3_with(&sub, &common::paper_vehicle(), edits);
        assert_clean_error(&run_args(&s, &sub.join("out")), &["scenario.toml", &format!("unknown field `{field}`")]);
    }
}

/// `--set` type errors say "a number", not serde's `f64`; a `waves.*` override on a sea
/// scenario names the table it would start and the `[sea]` keys the scenario has.
#[test]
fn set_errors_say_a_number_and_name_the_sea_keys() {
    let dir = common::tempdir();
    let out = dir.path().join("o");
    let fig3 = common::root().join("scenarios/paper/fig3_nominal.toml");
    let mut args = run_args(&fig3, &out);
    args.extend(["--set", "controller.k1=two"]);
    assert_clean_error(&args, &["fig3_nominal.toml", "controller.k1", "expected a number"]);
    let out = cli(&args);
    assert!(!stderr(&out).contains("f64"), "{}", stderr(&out));

    let sea = common::root().join("scenarios/seas/physical_small.toml");
    let out_p = dir.path().join("p");
    let mut args = run_args(&sea, &out_p);
    args.extend(["--set", "waves.frequency_rad_s=1"]);
    assert_clean_error(
        &args,
        &["physical_small.toml", "waves.frequency_rad_s", "no [waves] table", "sea.tp_s", "decay_per_m"],
    );
}
