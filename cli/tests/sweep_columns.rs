//! Sweep statistics read column by column from `runs.parquet` equal those computed from the
//! rows in memory, so a summary of a million runs needs memory for a column, not the table.

mod common;

use diveplane_sweep::stats::{Columns, SweepSummary, MAX_SCATTER_POINTS};
use diveplane_sweep::store::{read_table, Layout, ParquetColumns, Row, Status};
use diveplane_sweep::{layout_of, Manifest, Shard, SweepOptions};

#[test]
fn column_statistics_equal_row_statistics() {
    let dir = common::tempdir();
    let base = common::root().join("sweeps/base_fig3_waves.toml");
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"cols\"\nbase = {:?}\nsamples = 9\nseed = 3\nbatch_size = 4\n\n[[parameter]]\nname = \"plant.m_w\"\n\
             distribution = \"uniform\"\nmode = \"relative\"\nlow = -0.9\nhigh = 0.9\n\n[[grid]]\nname = \"controller.k1\"\n\
             mode = \"absolute\"\nvalues = [0.0, 1.0]\n",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let opts = SweepOptions {
        out: out.clone(),
        threads: Some(2),
        shard: Shard { index: 0, count: 1 },
        resume: false,
        csv: true,
        progress: None,
        stop: None,
        stop_after_batches: None,
    };
    let written = diveplane_sweep::run(&sweep, &opts).unwrap();
    let manifest: Manifest = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    let layout = layout_of(&manifest);
    let path = out.join("runs.parquet");
    let rows = read_table(&path, &layout).unwrap();
    let table = ParquetColumns::open(&path, &layout).unwrap();
    // Several row groups (batches of 4) and optional metrics with gaps.
    assert_eq!(rows.len(), 18);
    assert_eq!(table.runs().unwrap(), 18);
    assert!(rows.iter().any(|r| r.metrics.iter().any(Option::is_none)), "some metric is undefined somewhere");
    assert_eq!(table.statuses().unwrap(), rows.iter().map(|r| r.status).collect::<Vec<_>>());
    for m in 0..layout.metrics.len() {
        assert_eq!(table.metric(m).unwrap(), rows.iter().map(|r| r.metrics[m]).collect::<Vec<_>>());
    }
    let from_rows = SweepSummary::new(&manifest.name, &layout, &rows);
    assert_eq!(SweepSummary::from_columns(&manifest.name, &layout, &table).unwrap(), from_rows);
    assert_eq!(written, from_rows, "the sweep's own summary is the row summary");
    assert_eq!(from_rows.figure_panels(&layout, &rows), from_rows.figure_panels_from(&layout, &table).unwrap());
    // runs.csv, streamed through a temporary file, holds the header and every row.
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 19);
    assert!(std::fs::read_dir(&out).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains(".tmp")));
}

#[test]
fn scatter_panels_are_thinned_without_aliasing_the_grid() {
    let layout = Layout {
        params: vec!["waves.amplitude_scale".into()],
        metrics: vec!["max_camber_m".into()],
        integer_params: vec![],
    };
    // Run ids alternate between two grid points, as a sweep with a two-value grid does.
    let n = 4 * MAX_SCATTER_POINTS + 7;
    let rows: Vec<Row> = (0..n as u64)
        .map(|id| Row {
            id,
            params: vec![(id % 2) as f64],
            metrics: vec![Some(2.0 * id as f64)],
            status: Status::Ok,
            message: String::new(),
        })
        .collect();
    let summary = SweepSummary::new("thin", &layout, &rows);
    let figures = summary.figure_panels(&layout, &rows);
    let histogram = &figures[0].2[0];
    assert_eq!(histogram.title, format!("max_camber_m ({n} runs)"), "histograms count every run");
    let scatter = &figures[1].2[0];
    let points = &scatter.series[0].points;
    let shown = points.len() as f64;
    assert!((shown - n as f64 / 5.0).abs() < 0.05 * shown, "about 1 in 5 runs: {shown}");
    let waves = points.iter().filter(|p| p.0 == 1.0).count() as f64;
    assert!((waves / shown - 0.5).abs() < 0.02, "both grid points are shown: {waves} of {shown}");
    assert!(scatter.title.contains("1 run in 5"), "{}", scatter.title);
}

/// A seed labels a draw: summary.json neither bins it nor ranks it, lists it under `labels`,
/// and the influence panels carry the parameters' units.
#[test]
fn seeds_are_categorical_in_the_summary_and_parameter_axes_have_units() {
    let layout = Layout {
        params: vec!["sea.seed".into(), "plant.z_w".into(), "sea.hs_m".into()],
        metrics: vec!["max_depth_error_m".into()],
        integer_params: vec!["sea.seed".into()],
    };
    // The metric rises with the seed (a spurious trend a rank would report as +1) and with Hs.
    let rows: Vec<Row> = (0..40u64)
        .map(|id| Row {
            id,
            params: vec![id as f64, 1.0 + 0.01 * (id % 7) as f64, 0.1 + 0.01 * id as f64],
            metrics: vec![Some(0.01 * id as f64)],
            status: Status::Ok,
            message: String::new(),
        })
        .collect();
    let summary = SweepSummary::new("seeds", &layout, &rows);
    assert_eq!(summary.labels, ["sea.seed"]);
    assert!(!summary.failure_rate.contains_key("sea.seed"));
    let ranked: Vec<&str> = summary.influence["max_depth_error_m"].iter().map(|i| i.parameter.as_str()).collect();
    assert_eq!(ranked, ["sea.hs_m", "plant.z_w"], "ranked by |Spearman|, the seed left out");
    assert!((summary.influence["max_depth_error_m"][0].spearman - 1.0).abs() < 1e-12);
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["labels"][0], "sea.seed");
    let figures = summary.figure_panels(&layout, &rows);
    let labels: Vec<&str> = figures[1].2.iter().map(|p| p.x_label.as_str()).collect();
    assert_eq!(labels, ["sea.hs_m [m]", "plant.z_w [factor on the nominal value]"]);
}
