//! Issue 21 (hardening, round two): refusals that named no file or key, and what a failed
//! or interrupted writer left behind. Each test is named after the cause.

mod common;

use common::s;
use std::path::Path;

fn clean_error(args: &[&str], needles: &[&str]) -> String {
    let out = common::cli_bounded(args);
    let err = common::stderr(&out);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err}");
    }
    err
}

fn tiny_sweep(dir: &Path, samples: u32) -> std::path::PathBuf {
    let base = common::root().join("sweeps/base_fig3_waves.toml");
    let text = format!(
        "name = \"tiny\"\nbase = {:?}\nsamples = {samples}\nseed = 3\nbatch_size = 2\n\n[[parameter]]\nname = \"plant.m_w\"\ndistribution = \"uniform\"\nmode = \"relative\"\nlow = -0.1\nhigh = 0.1\n",
        base.to_str().unwrap()
    );
    let p = dir.join("tiny.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The TOML parser leaves the message of a NUL byte in a comment empty (`x.toml:1: `).
#[test]
fn a_nul_byte_in_a_comment_names_the_character_not_an_empty_message() {
    let dir = common::tempdir();
    let x = dir.path().join("x.toml");
    std::fs::write(&x, b"#\x00\n").unwrap();
    let err = clean_error(&["analyze", s(&x)], &["x.toml:1:", "control character U+0000"]);
    assert!(!err.trim_end().ends_with(':'), "{err}");
}

/// One shard's folder alone once said only `sample ids are missing ...`; a truncated
/// `sweep.json` said `EOF while parsing` without the hint the other refusals give.
#[test]
fn sweep_merge_of_a_lone_shard_or_a_truncated_manifest_names_the_folder_and_what_is_needed() {
    let dir = common::tempdir();
    let spec = tiny_sweep(dir.path(), 4);
    let s1 = dir.path().join("s1");
    let out = common::cli(&["sweep", s(&spec), "--out", s(&s1), "--shard", "1/2", "--threads", "1"]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let merged = dir.path().join("merged");
    clean_error(&["sweep-merge", s(&s1), "--out", s(&merged)], &[s(&s1), "shard 0/2", "every shard's folder"]);
    let manifest = s1.join("sweep.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, &text[..text.len() / 2]).unwrap();
    clean_error(&["sweep-merge", s(&s1), "--out", s(&merged)], &["sweep.json", "truncated", "sweep-merge needs"]);
    clean_error(
        &["sweep", s(&spec), "--out", s(&s1), "--shard", "1/2", "--resume"],
        &["sweep.json", "truncated", "--resume needs"],
    );
}

/// `analyze --pitch-model` on a tabulated-foil vehicle without `foils.st_max` once flew an
/// unlimited st_max: it refused a valid vehicle with a 309-digit number and named an
/// `--st-max` flag that does not exist. It now flies the table's range.
#[test]
fn pitch_model_of_a_tabulated_vehicle_without_st_max_flies_the_tables_range() {
    let dir = common::tempdir();
    let src = common::root().join("vehicles/physical.toml");
    let text = std::fs::read_to_string(&src).unwrap();
    let kept: Vec<&str> = text.lines().filter(|l| !l.starts_with("st_max =")).collect();
    let v = dir.path().join("no_st_max.toml");
    std::fs::write(&v, kept.join("\n")).unwrap();
    std::fs::copy(common::root().join("vehicles/physical_foils.csv"), dir.path().join("physical_foils.csv")).unwrap();
    let out = common::cli_bounded(&["analyze", s(&v), "--pitch-model", "--json"]);
    let err = common::stderr(&out);
    assert!(!err.contains("--st-max") && !err.contains("00000000"), "{err}");
    assert!(out.status.success(), "{err}");
    // A st_star past the table is refused with the flag that exists.
    clean_error(&["analyze", s(&v), "--pitch-model", "--st-star", "1e300"], &["--st-star"]);
}

/// A scenario's `[actuators]` replaced the vehicle's camber limits, so it could fly the
/// physical 40 mm fin at 80 mm, a 10 ms servo or no limit at all. It may now only tighten.
#[test]
fn a_scenario_tightens_the_vehicles_camber_limits_and_never_loosens_them() {
    let dir = common::tempdir();
    let fig3 = common::root().join("scenarios/physical/fig3_nominal.toml");
    let out = dir.path().join("o");
    for (set, needles) in [
        (
            "actuators.camber_max_m=0.08",
            &["actuators.camber_max_m", "0.08 m", "actuators.camber.max = 0.04 m", "physical.toml"][..],
        ),
        (
            "actuators.camber_rate_max_m_s=1.0",
            &["actuators.camber_rate_max_m_s", "actuators.camber.rate_max = 0.1 m/s"][..],
        ),
        ("actuators.camber_lag_s=0.01", &["actuators.camber_lag_s", "actuators.camber.lag = 0.05 s"][..]),
        ("actuators.unlimited=true", &["actuators.unlimited", "never drop them"][..]),
    ] {
        let err = clean_error(&["run", s(&fig3), "--set", set, "--out", s(&out)], needles);
        assert!(err.contains("fig3_nominal.toml"), "{err}");
    }
    // Tightening is a valid study: a 30 mm fin and a slower servo fly.
    let ok = common::cli_bounded(&[
        "run",
        s(&fig3),
        "--set",
        "actuators.camber_max_m=0.03",
        "--set",
        "actuators.camber_lag_s=0.08",
        "--out",
        s(&out),
    ]);
    assert!(ok.status.success(), "{}", common::stderr(&ok));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["max_camber_m"].as_f64().unwrap() <= 0.03 + 1e-12);
}

/// `paper` read a broken law of the comparison only when that section began, after minutes
/// of the other sections' runs. Every input is now read and built before the first run.
#[test]
fn paper_refuses_a_broken_comparison_law_before_its_first_run() {
    let dir = common::tempdir();
    let root = common::root();
    let vehicles = root.join("vehicles");
    let law = std::fs::read_to_string(root.join("scenarios/comparison/pid.toml"))
        .unwrap()
        .replace("../../vehicles", vehicles.to_str().unwrap())
        .replace("bandwidth_rad_s = 0.5", "bandwidth_rad_s = 1e20");
    assert!(law.contains("1e20"));
    let law_path = dir.path().join("broken_pid.toml");
    std::fs::write(&law_path, law).unwrap();
    let spec = std::fs::read_to_string(root.join("sweeps/comparison.toml")).unwrap();
    let mut lines: Vec<String> = Vec::new();
    let mut skipping = false;
    for line in spec.lines() {
        if line.starts_with("laws = [") || line.starts_with("tuned = [") {
            let key = if line.starts_with("laws") { "laws" } else { "tuned" };
            let value = if key == "laws" { format!("[{:?}]", law_path.to_str().unwrap()) } else { "[]".into() };
            lines.push(format!("{key} = {value}"));
            skipping = !line.trim_end().ends_with(']');
        } else if skipping {
            skipping = !line.trim_end().ends_with(']');
        } else {
            lines.push(line.to_string());
        }
    }
    let spec_path = dir.path().join("comparison.toml");
    std::fs::write(&spec_path, lines.join("\n")).unwrap();
    let out = dir.path().join("paper");
    clean_error(
        &["paper", "--out", s(&out), "--comparison", s(&spec_path)],
        &["broken_pid.toml", "controller.bandwidth_rad_s", "1e20", "law comparison"],
    );
    assert!(!out.exists(), "nothing ran, and no output folder was made");
}
