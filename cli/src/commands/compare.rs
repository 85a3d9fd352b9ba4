//! `diveplane compare RUN_DIR RUN_DIR ...`: one overlay figure of two or more `run` folders
//! (depth and reference, camber, pitch, St) and a table of their summary.json metrics.

use crate::outdir::OutputDir;
use crate::render;
use anyhow::{bail, Context, Result};
use diveplane::output::panels::{Panel, Series};
use std::path::{Path, PathBuf};

/// The most points drawn per curve: a 40 s run at 100 Hz is thinned, not its shape.
const MAX_POINTS: usize = 2000;

/// One run folder as read.
struct RunDir {
    /// The folder's name (the legend and table label).
    name: String,
    /// summary.json's numeric metrics, in file order (null: `None`).
    metrics: Vec<(String, Option<f64>)>,
    /// Columns of timeseries.csv by name.
    columns: Vec<(String, Vec<f64>)>,
}

impl RunDir {
    fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
}

/// Reads one `diveplane run` folder; a folder that is not one is named with its missing file.
fn read_run(dir: &Path) -> Result<RunDir> {
    if !dir.is_dir() {
        bail!("{}: not a folder (compare takes the --out folders of `diveplane run`)", dir.display());
    }
    let summary_path = dir.join("summary.json");
    let series_path = dir.join("timeseries.csv");
    for p in [&summary_path, &series_path] {
        if !p.is_file() {
            let partial = dir.join("timeseries.partial.csv").is_file();
            let why = if partial { " (the run stopped early: it has timeseries.partial.csv)" } else { "" };
            bail!(
                "{}: not a `diveplane run` output folder: {} is missing{why}",
                dir.display(),
                p.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()
            );
        }
    }
    let text = std::fs::read_to_string(&summary_path).with_context(|| summary_path.display().to_string())?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", summary_path.display()))?;
    let Some(object) = value.as_object() else {
        bail!("{}: expected a JSON object of metrics", summary_path.display());
    };
    let metrics =
        object.iter().filter(|(_, v)| v.is_number() || v.is_null()).map(|(k, v)| (k.clone(), v.as_f64())).collect();
    let mut reader =
        csv::Reader::from_path(&series_path).with_context(|| format!("{}: cannot read", series_path.display()))?;
    let headers: Vec<String> = reader
        .headers()
        .with_context(|| format!("{}: no header row", series_path.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: row {}", series_path.display(), i + 2))?;
        for (j, field) in record.iter().enumerate().take(headers.len()) {
            let v: f64 = field.parse().with_context(|| {
                format!("{}: row {}, column {}: {field:?} is not a number", series_path.display(), i + 2, headers[j])
            })?;
            values[j].push(v);
        }
    }
    let name = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    let run = RunDir { name, metrics, columns: headers.into_iter().zip(values).collect() };
    if run.column("t_s").is_none() {
        bail!("{}: no t_s column", series_path.display());
    }
    Ok(run)
}

/// `(t, y)` of a column, thinned to at most [`MAX_POINTS`].
fn curve(run: &RunDir, column: &str, scale: f64) -> Option<Vec<(f64, f64)>> {
    let t = run.column("t_s")?;
    let y = run.column(column)?;
    let step = t.len().div_ceil(MAX_POINTS).max(1);
    Some(t.iter().zip(y).step_by(step).map(|(&t, &y)| (t, y * scale)).collect())
}

/// The overlay panels: each run's curves, labelled by run.
fn panels(runs: &[RunDir]) -> Vec<Panel> {
    let panel = |title: &str, y_label: &str, curves: &[(&str, &str, f64)]| Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y_label.into(),
        series: runs
            .iter()
            .flat_map(|r| {
                curves.iter().filter_map(move |(column, what, scale)| {
                    let label = if what.is_empty() { r.name.clone() } else { format!("{}: {what}", r.name) };
                    curve(r, column, *scale).map(|points| Series { label, points, markers: false })
                })
            })
            .collect(),
        ..Panel::default()
    };
    let mut out = vec![
        panel(
            "(a) depth z and reference y_r",
            "depth [m] (positive down)",
            &[("z_m", "z", 1.0), ("y_r_m", "y_r", 1.0)],
        ),
        panel("(b) applied camber", "camber δ [mm]", &[("delta_mm", "", 1.0)]),
        panel("(c) pitch", "pitch θ [deg]", &[("theta_deg", "", 1.0)]),
        panel("(d) Strouhal number of the caudal foils", "St [-]", &[("st1_1", "St1", 1.0), ("st2_1", "St2", 1.0)]),
    ];
    // Runs without foils have St = 0 throughout: that panel is left out, as any with no curve.
    out[3].series.retain(|s| s.points.iter().any(|&(_, y)| y != 0.0));
    out.retain(|p| !p.series.is_empty());
    out
}

/// The metric names of all runs, first run's order first.
fn metric_names(runs: &[RunDir]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in runs {
        for (k, _) in &r.metrics {
            if !names.contains(k) {
                names.push(k.clone());
            }
        }
    }
    names
}

fn value(run: &RunDir, name: &str) -> Option<f64> {
    run.metrics.iter().find(|(k, _)| k == name).and_then(|(_, v)| *v)
}

/// `compare.csv`: one row per run, one column per metric (empty: not in that run, or null).
fn csv_table(runs: &[RunDir], names: &[String]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["run".to_string()];
    header.extend(names.iter().cloned());
    w.write_record(&header)?;
    for r in runs {
        let mut row = vec![r.name.clone()];
        row.extend(names.iter().map(|n| value(r, n).map_or(String::new(), |v| format!("{v}"))));
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("compare.csv: {e}"))
}

/// The markdown table: one row per metric, one column per run (a run per column keeps
/// the ~20 metrics readable).
fn markdown(runs: &[RunDir], names: &[String], dirs: &[PathBuf]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut text = String::from("# diveplane compare\n\n");
    for (r, d) in runs.iter().zip(dirs) {
        text.push_str(&format!("- `{}`: {}\n", cell(&r.name), d.display()));
    }
    text.push_str("\n| metric |");
    for r in runs {
        text.push_str(&format!(" {} |", cell(&r.name)));
    }
    text.push_str("\n|---|");
    text.push_str(&"---:|".repeat(runs.len()));
    text.push('\n');
    for n in names {
        text.push_str(&format!("| {n} |"));
        for r in runs {
            let shown = value(r, n).map_or("-".to_string(), |v| format!("{v:.6e}"));
            text.push_str(&format!(" {shown} |"));
        }
        text.push('\n');
    }
    text
}

/// Reads the run folders `dirs`, writes compare.png/svg, compare.md and compare.csv into
/// `out`, and prints the markdown table.
pub fn command(dirs: &[PathBuf], out: &Path, force: bool) -> Result<()> {
    if dirs.len() < 2 {
        bail!("compare needs two or more run folders, got {}", dirs.len());
    }
    let mut runs = dirs.iter().map(|d| read_run(d)).collect::<Result<Vec<_>>>()?;
    // Two folders of one name (a/run, b/run) get their position to tell them apart.
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    for (i, r) in runs.iter_mut().enumerate() {
        if names.iter().filter(|n| **n == r.name).count() > 1 {
            r.name = format!("{} ({})", r.name, i + 1);
        }
    }
    let dir = OutputDir::prepare(out, force)?;
    let metrics = metric_names(&runs);
    let title = format!(
        "Comparison of {} runs: {}",
        runs.len(),
        runs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", ")
    );
    render::write_figure(dir.path(), "compare", &title, &panels(&runs)).map_err(anyhow::Error::msg)?;
    let md = markdown(&runs, &metrics, dirs);
    crate::outdir::write_atomic(&dir.path().join("compare.md"), md.as_bytes())?;
    crate::outdir::write_atomic(&dir.path().join("compare.csv"), &csv_table(&runs, &metrics)?)?;
    dir.commit()?;
    outln!("{md}");
    eprintln!("wrote {}", out.display());
    Ok(())
}
