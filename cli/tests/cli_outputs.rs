//! The command line's outputs: `analyze --json`, `run` (CSV, summary, figures),
//! `paper` (every section and the report, run once), and a stopped run's message.

mod common;

use common::cli;

#[test]
fn analyze_json_has_the_documented_keys() {
    let out = cli(&["analyze", common::paper_vehicle().to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["state_order"], serde_json::json!(["z", "w", "q", "theta"]));
    assert_eq!(v["a"].as_array().unwrap().len(), 4);
    assert_eq!(v["b"].as_array().unwrap().len(), 4);
    assert_eq!(v["poles"].as_array().unwrap().len(), 4);
    assert_eq!(v["zeros"][0].as_array().unwrap().len(), 2);
    assert!((v["mu1"].as_f64().unwrap() - 4.5325).abs() < 5e-3);
    assert!((v["mu2"].as_f64().unwrap() - 11.3806).abs() < 1e-2);
    assert!(v["k_p"].as_f64().unwrap() > 0.0);
    assert_eq!(v["c_tilde"]["z"].as_f64().unwrap(), 1.0);
    for k in ["w", "q", "theta"] {
        assert!(v["c_tilde"][k].is_number());
    }
}

#[test]
fn run_writes_timeseries_summary_and_fig3_panels() {
    let dir = common::tempdir();
    let out_dir = dir.path().join("fig3");
    let out =
        cli(&["run", common::paper_scenario("fig3_nominal").to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(out_dir.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in ["t_s", "z_m", "w_m_s", "q_rad_s", "theta_rad", "z_a_m", "y_r_m", "delta_m"] {
        assert!(header.contains(&col), "{col}");
    }
    assert_eq!(csv.lines().count(), 4002);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "max_depth_error_m",
        "max_output_error_m",
        "max_camber_m",
        "max_pitch_deg",
        "max_pitch_rad",
        "settling_time_s",
        "final_depth_m",
        "steady_depth_oscillation_pp_m",
    ] {
        assert!(summary[key].is_number(), "{key}");
    }
    let png = std::fs::read(out_dir.join("figure.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 20_000, "a drawn figure, not an empty canvas");
    let svg = std::fs::read_to_string(out_dir.join("figure.svg")).unwrap();
    for panel in [
        "(a) output z_a, depth z, reference y_r",
        "(b) heave velocity w",
        "(c) camber",
        "(d) pitch angle",
        "(e) pitch rate q",
    ] {
        assert!(svg.contains(panel), "{panel}");
    }
    // The paper vehicle's camber is in its calibrated unit, and the label says so (the SVG
    // escapes its apostrophe).
    assert!(svg.contains("camber δ [mm, paper vehicle") && svg.contains("pitch θ [deg]"));
}

#[test]
fn a_stopped_run_reports_time_and_state_and_keeps_its_samples() {
    let dir = common::tempdir();
    // A camber limit of 8 % of the free peak with the reference governor off: the unstable
    // pitch mode escapes while the camber is pinned at its limit, and theta runs to theta_m.
    let s = common::fig3_with(
        dir.path(),
        &common::paper_vehicle(),
        &[
            ("target_depth_m = 1.0", "target_depth_m = 1.0\ngovernor = { enabled = false }"),
            ("[simulation]", "[actuators]\ncamber_max_m = 0.002\n\n[simulation]"),
            ("duration_s = 40.0", "duration_s = 60.0"),
        ],
    );
    let out_dir = dir.path().join("out");
    let out = cli(&["run", s.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("t = ") && err.contains("theta="), "{err}");
    assert!(err.contains("theta_m") && err.contains("camber actuator was at its limit"), "{err}");
    let partial = std::fs::read_to_string(out_dir.join("timeseries.partial.csv")).unwrap();
    assert!(partial.lines().count() > 10);
}

#[test]
fn analyze_pitch_model_prints_the_discrete_model() {
    let out =
        cli(&["analyze", common::paper_vehicle().to_str().unwrap(), "--json", "--pitch-model", "--frequency-hz", "10"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = &v["pitch_model"];
    assert!((p["period_s"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    for key in ["a_p", "a_c", "b_c", "arma", "predictor", "effectiveness", "d_c_equilibrium_offset"] {
        assert!(!p[key].is_null(), "{key}");
    }
    assert_eq!(p["predictor"]["v"].as_array().unwrap().len(), 3);
    let bad = cli(&["analyze", common::paper_vehicle().to_str().unwrap(), "--pitch-model", "--frequency-hz", "0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("T_p"));
}

/// One `paper` run with the defaults, started from another working directory, checked for
/// every section: `paper` takes minutes, so the suite runs it once.
#[test]
fn paper_runs_every_section_from_another_working_directory() {
    let dir = common::tempdir();
    let out_dir = dir.path().join("paper");
    let run =
        common::command().args(["paper", "--out", out_dir.to_str().unwrap()]).current_dir(dir.path()).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    for name in ["fig3_nominal", "fig3_slow", "fig4_large", "fig5_plus25", "fig5_minus25", "fig6_waves"] {
        assert!(out_dir.join(name).join("summary.json").exists(), "{name}");
        assert!(report.contains(&format!("## {name}")), "{name}");
    }
    assert!(report.contains("(paper 0.02630)") && report.contains("not printed in the paper's text"));
    assert!(!report.contains("failed"));
    // The default sections are found from any working directory.
    assert!(report.contains("## The physically sized vehicle, limits active"));
    assert!(report.contains("## Wave rejection against camber"));
    assert!(out_dir.join("wave_tradeoff.png").exists());
    // Every physical run stays within its 40 mm fin.
    for entry in std::fs::read_dir(&out_dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if name.starts_with("physical_") {
            let s: serde_json::Value =
                serde_json::from_slice(&std::fs::read(path.join("summary.json")).unwrap()).unwrap();
            assert!(s["max_camber_m"].as_f64().unwrap() <= 0.04 + 1e-12, "{name}");
        }
    }
    // A second run into the same folder is refused without --force.
    let scenarios = common::root().join("scenarios/paper");
    let again = cli(&["paper", "--out", out_dir.to_str().unwrap(), "--scenarios", scenarios.to_str().unwrap()]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    // An explicit section that does not exist is an error, not a silent skip.
    let missing = cli(&["paper", "--out", dir.path().join("x").to_str().unwrap(), "--combined", "/nonexistent"]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent: not found"));
}
