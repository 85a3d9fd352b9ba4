//! report.md's tables stay tables whatever the messages hold.

use super::*;
use diveplane::scenario::Scenario;
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

/// The cells of a table row: split on every `|` that is not escaped.
fn cells(row: &str) -> usize {
    let (mut n, mut escaped) = (0usize, false);
    for c in row.trim().chars() {
        match c {
            '\\' => escaped = !escaped,
            '|' if !escaped => n += 1,
            _ => escaped = false,
        }
    }
    n.saturating_sub(1)
}

/// Every markdown table of `text`: header, rule and rows, each with the header's cell count.
fn check_tables(text: &str) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    let mut tables = 0;
    let mut i = 0;
    while i < lines.len() {
        if !lines[i].starts_with('|') {
            i += 1;
            continue;
        }
        let header = cells(lines[i]);
        assert!(lines.get(i + 1).is_some_and(|r| r.starts_with("|---")), "a table without a rule: {}", lines[i]);
        while i < lines.len() && lines[i].starts_with('|') {
            assert_eq!(
                cells(lines[i]),
                header,
                "row of {} cells under a header of {header}: {}",
                cells(lines[i]),
                lines[i]
            );
            i += 1;
        }
        tables += 1;
    }
    tables
}

const B_STAR: &str = "scenarios/x.toml: stopped at t = 3.2 s: |b*(x)| = 2.973e-2 and |theta| > theta_m: the law of Eq. (56) cannot be evaluated at all, whatever the gains and the sea state and the vehicle; state z=1";

#[test]
fn every_table_has_its_headers_cell_count_when_messages_hold_pipes() {
    let scenario = Scenario::load(&repo("scenarios/paper/fig3_nominal.toml")).unwrap();
    let analysis = diveplane::analysis::analyze_plant(scenario.closed_loop.plant()).unwrap();
    let summary = scenario.run().map_err(|f| f.error.to_string()).unwrap().summary;
    let entry = |name: &str, outcome: Result<Summary, String>| ReportEntry {
        name: name.into(),
        description: "a | description".into(),
        outcome,
        paper: scenario.file.paper.clone(),
    };
    let entries = vec![entry("fig3_nominal", Ok(summary.clone())), entry("broken", Err(B_STAR.into()))];
    let combined = vec![entry("waves_depth_change", Err(B_STAR.into())), entry("ok", Ok(summary.clone()))];
    let mut text = render(&analysis, &entries, &combined, "");
    render_wave_readings(&mut text);
    let physical = vec![entry("physical_fig3_nominal", Ok(summary.clone())), entry("physical_x", Err(B_STAR.into()))];
    render_physical(&mut text, &physical, &entries, Some(scenario.closed_loop.plant()));
    let point = |status: &str| TradeoffPoint {
        k1: 1.0,
        k2: 0.01,
        camber_m: None,
        oscillation_m: None,
        output_error_m: None,
        limit_fraction: None,
        status: status.into(),
    };
    render_tradeoff(&mut text, &[point("ok"), point("a | b")]);
    let cell = crate::comparison::Cell {
        law: "eq56".into(),
        tuned: false,
        condition: "calm".into(),
        plant: "nominal".into(),
        runs: vec![summary.clone()],
        camber_rms: vec![0.0],
        failures: vec![B_STAR.into()],
    };
    render_comparison(&mut text, std::slice::from_ref(&cell));
    let tuned = crate::comparison::Cell { tuned: true, ..cell };
    tuned::render_tuned(&mut text, &[tuned], &[]);
    let spec = crate::vehicle_study::Spec {
        laws: vec![],
        estimators: vec![],
        seeds: vec![1],
        physical_camber_limit_m: 0.04,
        conditions: vec![],
    };
    let vc = crate::vehicle_study::Cell {
        law: "eq56".into(),
        estimator: "ekf".into(),
        condition: "calm".into(),
        runs: vec![summary],
        failures: vec![B_STAR.into()],
    };
    vehicle_computer::render(&mut text, &spec, &[vc]);
    text.push_str(crate::commands::paper::REPORT_NOTES);
    assert!(text.contains("\\|b*(x)\\|"), "the message's pipes are escaped");
    // The comparison and vehicle-computer cells shorten the message after a whole word.
    assert!(!text.contains("the law of E)"));
    assert!(text.contains("and the sea …)") && text.contains("at all, whatever …)"), "{text}");
    assert!(check_tables(&text) >= 9, "{text}");
}

#[test]
fn clip_cuts_after_a_whole_word_and_says_so() {
    let m = "stopped: the law of Eq. (56) cannot be inverted";
    assert_eq!(clip(m, 100), m);
    assert_eq!(clip(m, 22), "stopped: the law of …");
    assert_eq!(clip(m, 21), "stopped: the law of …");
    assert_eq!(clip(m, 8), "stopped …");
    assert_eq!(clip("abcdefgh", 3), "abc…");
    assert_eq!(cell("|b*| < eps\nnext"), "\\|b*\\| < eps next");
}
