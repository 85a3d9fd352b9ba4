//! The newcomer's command line: output folders that never mix runs (`--force` replaces a
//! folder whole, refusal without it), `--set` overrides recorded in summary.json, flags that
//! behave the same everywhere, and an example in every `--help`.

mod common;

use common::{cli, s, stderr};
use std::path::Path;
use std::process::Output;

fn ok(args: &[&str]) -> Output {
    let out = cli(args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

/// Asserts a failure with a one-line error holding every needle.
fn fails(args: &[&str], needles: &[&str]) -> String {
    let out = cli(args);
    let err = stderr(&out);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err:?}");
    }
    err
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The Fig. 3 run that loses the vehicle: a tight camber limit with the governor off.
fn diverging_scenario(dir: &Path) -> std::path::PathBuf {
    common::fig3_with(
        dir,
        &common::paper_vehicle(),
        &[
            ("target_depth_m = 1.0", "target_depth_m = 1.0\ngovernor = { enabled = false }"),
            ("[simulation]", "[actuators]\ncamber_max_m = 0.002\n\n[simulation]"),
            ("duration_s = 40.0", "duration_s = 60.0"),
        ],
    )
}

#[test]
fn force_replaces_a_combined_run_with_a_dorsal_only_one() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let combined = common::root().join("scenarios/combined/waves_depth_change.toml");
    ok(&["run", s(&combined), "--out", s(&out)]);
    assert!(out.join("cycles.csv").exists());
    let before = std::fs::read(out.join("summary.json")).unwrap();

    // Refused without --force, and nothing is touched.
    let fig3 = common::paper_scenario("fig3_nominal");
    fails(&["run", s(&fig3), "--out", s(&out)], &[s(&out), "--force", "nothing was overwritten"]);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);

    // With --force the folder is the new run's alone.
    ok(&["run", s(&fig3), "--out", s(&out), "--force"]);
    assert_eq!(names(&out), ["figure.png", "figure.svg", "summary.json", "timeseries.csv"]);
    assert_ne!(std::fs::read(out.join("summary.json")).unwrap(), before);
    // No temporary sibling is left behind.
    assert_eq!(names(dir.path()), ["out"]);
}

#[test]
fn a_diverged_run_draws_its_figure_and_a_good_forced_run_replaces_it() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let bad = diverging_scenario(dir.path());
    let err = fails(&["run", s(&bad), "--out", s(&out)], &["timeseries.partial.csv"]);
    assert!(err.contains(s(&out.join("timeseries.partial.csv"))), "{err}");
    assert_eq!(names(&out), ["figure.png", "figure.svg", "timeseries.partial.csv"]);
    let png = std::fs::read(out.join("figure.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(std::fs::read_to_string(out.join("figure.svg")).unwrap().contains("stopped at t ="));

    // A forced rerun of the diverged scenario names the final folder, not the temporary one.
    let err = fails(&["run", s(&bad), "--out", s(&out), "--force"], &[s(&out.join("timeseries.partial.csv"))]);
    assert!(!err.contains(".new-"), "{err}");

    let good = common::paper_scenario("fig3_nominal");
    ok(&["run", s(&good), "--out", s(&out), "--force"]);
    assert!(!out.join("timeseries.partial.csv").exists(), "no stale partial samples after a good run");
    assert!(out.join("summary.json").exists() && out.join("timeseries.csv").exists());
    assert_eq!(names(dir.path()), ["out", "scenario.toml"]);
}

#[test]
fn a_failed_forced_run_keeps_the_old_folder() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let good = common::paper_scenario("fig3_nominal");
    ok(&["run", s(&good), "--out", s(&out)]);
    let before = names(&out);
    // A scenario that does not load never touches the folder, with or without --force.
    fails(&["run", s(&good), "--out", s(&out), "--force", "--set", "controller.k9=1"], &["controller.k9"]);
    assert_eq!(names(&out), before);
    assert_eq!(names(dir.path()), ["out"]);
}

#[test]
fn set_changes_the_run_and_is_recorded() {
    let dir = common::tempdir();
    let fig3 = common::paper_scenario("fig3_nominal");
    let (plain, set) = (dir.path().join("plain"), dir.path().join("set"));
    let plain_stdout = ok(&["run", s(&fig3), "--out", s(&plain)]).stdout;
    let set_stdout =
        ok(&["run", s(&fig3), "--out", s(&set), "--set", "command.lambda_c=0.6", "--set", "controller.k1=2"]).stdout;

    // Without --set, summary.json is exactly the library's Summary, byte for byte.
    let bytes = std::fs::read(plain.join("summary.json")).unwrap();
    let library = diveplane::scenario::Scenario::load(&fig3).unwrap().run().unwrap();
    assert_eq!(bytes, serde_json::to_vec_pretty(&library.summary).unwrap());
    let a: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert!(a.get("overrides").is_none());
    assert_eq!(a, serde_json::from_slice::<serde_json::Value>(&plain_stdout).unwrap(), "run prints its summary");

    let b: serde_json::Value = serde_json::from_slice(&std::fs::read(set.join("summary.json")).unwrap()).unwrap();
    assert_eq!(b["overrides"], serde_json::json!({"command.lambda_c": "0.6", "controller.k1": "2"}));
    assert_eq!(b, serde_json::from_slice::<serde_json::Value>(&set_stdout).unwrap());
    assert_ne!(a["settling_time_s"], b["settling_time_s"], "a faster command settles at another time");
    assert_ne!(a["max_camber_m"], b["max_camber_m"]);
    // The same values as the library gives for the edited file.
    let edited = common::fig3_with(
        dir.path(),
        &common::paper_vehicle(),
        &[("lambda_c = 0.45          #", "lambda_c = 0.6 #"), ("k1 = 1.0", "k1 = 2")],
    );
    let lib = diveplane::scenario::Scenario::load(&edited).unwrap().run().unwrap();
    assert_eq!(b["max_camber_m"].as_f64().unwrap(), lib.summary.max_camber_m);

    // The figure's title says what was run.
    let svg = std::fs::read_to_string(set.join("figure.svg")).unwrap();
    assert!(svg.contains("[set command.lambda_c = 0.6, controller.k1 = 2]"), "title with the overrides");
    assert!(!std::fs::read_to_string(plain.join("figure.svg")).unwrap().contains("[set"));
}

#[test]
fn set_on_time_and_calibrate() {
    let fig3 = common::paper_scenario("fig3_nominal");
    let plain = String::from_utf8(ok(&["calibrate", s(&fig3)]).stdout).unwrap();
    let set = String::from_utf8(ok(&["calibrate", s(&fig3), "--set", "command.lambda_c=0.6"]).stdout).unwrap();
    assert_ne!(plain.lines().next(), set.lines().next(), "another peak camber");
    let t = ok(&["time", s(&fig3), "--repeat", "1", "--set", "simulation.step_s=0.002"]).stdout;
    let v: serde_json::Value = serde_json::from_slice(&t).unwrap();
    assert_eq!(v["steps"], 20_000);
}

#[test]
fn unknown_set_keys_are_one_line_errors_naming_the_key() {
    let dir = common::tempdir();
    let fig3 = common::paper_scenario("fig3_nominal");
    let out = dir.path().join("o");
    for key in ["controller.k9", "nonsense", "command.lambda_c.x"] {
        let arg = format!("{key}=1");
        fails(&["run", s(&fig3), "--out", s(&out), "--set", "command.lambda_c=0.6", "--set", &arg], &[key]);
        fails(&["time", s(&fig3), "--set", &arg], &[key]);
        fails(&["calibrate", s(&fig3), "--set", &arg], &[key]);
    }
    fails(&["run", s(&fig3), "--out", s(&out), "--set", "command.lambda_c=-1"], &["command.lambda_c"]);
    assert!(!out.exists(), "nothing written for a bad override");
}

#[test]
fn a_vehicle_file_given_as_a_scenario_says_so() {
    let dir = common::tempdir();
    let v = common::paper_vehicle();
    for args in [
        vec!["run", s(&v), "--out", s(&dir.path().join("o"))],
        vec!["time", s(&v)],
        vec!["calibrate", s(&v)],
        vec!["export-model", s(&v)],
    ] {
        fails(&args, &["this is a vehicle file, not a scenario"]);
    }
}

#[test]
fn analyze_flags() {
    let v = common::paper_vehicle();
    for flag in [["--frequency-hz", "10"], ["--st-star", "0.3"], ["--mode", "waving"], ["--theta-star-deg", "2"]] {
        fails(&["analyze", s(&v), flag[0], flag[1]], &[flag[0], "needs --pitch-model"]);
    }
    // --pitch-model --json prints JSON only; the default frequency is 10 Hz.
    let out = ok(&["analyze", s(&v), "--pitch-model", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((j["pitch_model"]["period_s"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    // The text output orders C~ as the state (z, w, q, theta), labelled, and says how polynomials read.
    let text = String::from_utf8(ok(&["analyze", s(&v)]).stdout).unwrap();
    let c = text.lines().find(|l| l.starts_with("C~ (z, w, q, theta) = [")).expect("C~ line");
    let first: f64 = c.trim_start_matches("C~ (z, w, q, theta) = [").split(", ").next().unwrap().parse().unwrap();
    assert_eq!(first, 1.0, "z entry first: {c}");
    assert!(text.contains("(paper 4.5325)") && text.contains("paper C~ / 1.009 (z, w, q, theta)"), "{text}");
    assert!(text.contains("numerator of z/delta, ascending powers of s"), "{text}");
    assert!(text.contains("denominator d_p(s), ascending powers of s"), "{text}");
}

#[test]
fn analyze_prints_paper_values_only_for_the_paper_vehicle() {
    let dir = common::tempdir();
    let mine =
        common::edited(&common::paper_vehicle(), &[("name = \"paper\"", "name = \"mine\"")], dir.path(), "mine.toml");
    let text = String::from_utf8(ok(&["analyze", s(&mine)]).stdout).unwrap();
    assert!(text.contains("mu1 = ") && text.contains("C~ (z, w, q, theta) = ["), "{text}");
    assert!(!text.contains("paper"), "a user's vehicle gets no paper values:\n{text}");
}

#[test]
fn time_writes_its_timeseries_under_either_flag() {
    let dir = common::tempdir();
    let fig3 = common::paper_scenario("fig3_nominal");
    for flag in ["--timeseries", "--csv"] {
        let p = dir.path().join(format!("{}.csv", &flag[2..]));
        ok(&["time", s(&fig3), "--repeat", "1", flag, s(&p)]);
        assert!(std::fs::read_to_string(&p).unwrap().starts_with("t_s,"));
    }
    let help = String::from_utf8(ok(&["time", "--help"]).stdout).unwrap();
    assert!(help.contains("--timeseries") && !help.contains("--csv"), "the alias stays hidden: {help}");
}

#[test]
fn every_subcommand_is_listed_and_has_an_example() {
    let top = String::from_utf8(ok(&["--help"]).stdout).unwrap();
    for sub in ["analyze", "run", "paper", "sweep", "sweep-merge", "export-model", "time", "calibrate", "tune"] {
        assert!(top.lines().any(|l| l.trim_start().starts_with(sub)), "{sub} in --help: {top}");
        let help = String::from_utf8(ok(&[sub, "--help"]).stdout).unwrap();
        assert!(help.contains("Example"), "{sub} --help has no example: {help}");
        assert!(help.contains(&format!("diveplane {sub} ")), "{sub}: the example runs {sub}");
    }
}

fn tiny_sweep(dir: &Path, name: &str, samples: u32) -> std::path::PathBuf {
    let base = common::root().join("sweeps/base_fig3_waves.toml");
    let text = format!(
        "name = \"tiny\"\nbase = {:?}\nsamples = {samples}\nseed = 3\nbatch_size = 2\n\n[[parameter]]\nname = \"plant.m_w\"\ndistribution = \"uniform\"\nmode = \"relative\"\nlow = -0.1\nhigh = 0.1\n",
        base.to_str().unwrap()
    );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn sweep_and_merge_refuse_a_used_folder_and_force_replaces_it() {
    let dir = common::tempdir();
    let out = dir.path().join("sw");
    let (four, two) = (tiny_sweep(dir.path(), "four.toml", 4), tiny_sweep(dir.path(), "two.toml", 2));
    ok(&["sweep", s(&four), "--out", s(&out), "--threads", "2", "--csv"]);
    assert!(out.join("runs.csv").exists());

    // Any non-empty folder is refused, not only one holding a sweep.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    fails(&["sweep", s(&two), "--out", s(&other)], &["--force", "nothing was overwritten"]);
    assert_eq!(names(&other), ["notes.txt"]);
    fails(&["sweep", s(&two), "--out", s(&out)], &["--force"]);
    let err = cli(&["sweep", s(&two), "--out", s(&out), "--force", "--resume"]);
    assert!(!err.status.success(), "--force and --resume exclude each other");

    // --force: the two-run sweep alone, no runs.csv left from the first.
    ok(&["sweep", s(&two), "--out", s(&out), "--force", "--threads", "2"]);
    assert!(!out.join("runs.csv").exists(), "no stale runs.csv");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"], 2, "{summary}");
    assert!(out.join("histograms.png").exists());

    // --resume keeps working on its own folder.
    ok(&["sweep", s(&two), "--out", s(&out), "--resume"]);

    // sweep-merge follows the same rule.
    let merged = dir.path().join("merged");
    ok(&["sweep-merge", s(&out), "--out", s(&merged)]);
    fails(&["sweep-merge", s(&out), "--out", s(&merged)], &["--force"]);
    ok(&["sweep-merge", s(&out), "--out", s(&merged), "--force"]);
    assert!(merged.join("runs.parquet").exists() && merged.join("influence.png").exists());
    let mut left = names(dir.path());
    left.retain(|n| n.starts_with('.'));
    assert!(left.is_empty(), "temporary folders left: {left:?}");
}
