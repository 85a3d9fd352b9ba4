//! `diveplane compare`: two runs overlaid in one figure and tabulated, and a folder that is
//! not a run output refused by name.

mod common;

use common::{cli, s};

#[test]
fn compare_draws_two_runs_and_tabulates_their_metrics() {
    let dir = common::tempdir();
    let nominal = dir.path().join("nominal");
    let faster = dir.path().join("k1_2");
    let scenario = common::paper_scenario("fig3_nominal");
    let a = cli(&["run", s(&scenario), "--out", s(&nominal)]);
    assert!(a.status.success(), "{}", common::stderr(&a));
    let b = cli(&["run", s(&scenario), "--out", s(&faster), "--set", "controller.k1=2"]);
    assert!(b.status.success(), "{}", common::stderr(&b));
    let out = dir.path().join("cmp");
    let run = cli(&["compare", s(&nominal), s(&faster), "--out", s(&out)]);
    assert!(run.status.success(), "{}", common::stderr(&run));
    // A drawn 4-curve figure, not an empty canvas.
    let png = std::fs::metadata(out.join("compare.png")).unwrap().len();
    assert!(png > 30_000, "compare.png is {png} bytes");
    assert!(out.join("compare.svg").exists());
    let svg = std::fs::read_to_string(out.join("compare.svg")).unwrap();
    for label in ["nominal: z", "k1_2: y_r", "(b) applied camber", "(c) pitch"] {
        assert!(svg.contains(label), "{label} not in compare.svg");
    }
    // The markdown on stdout and in compare.md: a column per run, a row per metric.
    let md = common::stdout(&run);
    assert_eq!(md.trim(), std::fs::read_to_string(out.join("compare.md")).unwrap().trim());
    assert!(md.contains("| metric | nominal | k1_2 |"), "{md}");
    let row = md.lines().find(|l| l.starts_with("| max_camber_mm |")).expect("a max_camber_mm row");
    assert_eq!(row.matches('|').count(), 4, "{row}");
    // The CSV: a row per run, a column per metric, the values of each run's summary.json.
    let mut csv = csv::Reader::from_path(out.join("compare.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_string).collect();
    for column in ["run", "max_camber_mm", "depth_rms_after_m", "settling_time_s", "max_pitch_deg"] {
        assert!(header.contains(&column.to_string()), "{column} not in {header:?}");
    }
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2);
    let col = header.iter().position(|h| h == "max_camber_mm").unwrap();
    for (row, folder) in rows.iter().zip([&nominal, &faster]) {
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap()).unwrap();
        assert_eq!(row[col].parse::<f64>().unwrap(), summary["max_camber_mm"].as_f64().unwrap());
    }
    assert_eq!(&rows[0][0], "nominal");
    assert_eq!(&rows[1][0], "k1_2");
}

#[test]
fn compare_names_a_folder_that_is_not_a_run_output() {
    let dir = common::tempdir();
    let run = dir.path().join("run");
    let a = cli(&["run", s(&common::paper_scenario("fig3_nominal")), "--out", s(&run)]);
    assert!(a.status.success(), "{}", common::stderr(&a));
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let out = dir.path().join("cmp");
    let err = common::stderr(&cli(&["compare", s(&run), s(&empty), "--out", s(&out)]));
    assert!(
        err.contains(&format!("{}: not a `diveplane run` output folder: summary.json is missing", empty.display())),
        "{err}"
    );
    std::fs::remove_file(run.join("timeseries.csv")).unwrap();
    let err = common::stderr(&cli(&["compare", s(&run), s(&run), "--out", s(&out)]));
    assert!(err.contains("timeseries.csv is missing") && err.contains(s(&run)), "{err}");
    let one = cli(&["compare", s(&run), "--out", s(&out)]);
    assert!(!one.status.success());
    assert!(!out.exists(), "nothing is written on an error");
}
