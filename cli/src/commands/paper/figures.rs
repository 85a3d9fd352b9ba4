//! The figures of `diveplane paper`'s own sections: the law comparison (`comparison.png`)
//! and the wave trade-off sweep (`wave_tradeoff.png`), which it also runs.

use crate::{comparison, render, report};
use anyhow::{bail, Context, Result};
use std::path::Path;

/// `comparison.png`: per metric a grouped chart, the conditions on the x axis and in each
/// group one marker per law at its median over seeds with a bar over their range, nominal
/// plant. A log axis, as PID's tens of centimetres squashed every other law to zero.
pub(crate) fn comparison_panels(cells: &[comparison::Cell]) -> Vec<diveplane::output::panels::Panel> {
    use diveplane::output::panels::{Panel, RangeBar, Series};
    let mut conditions: Vec<&str> = Vec::new();
    let mut laws: Vec<&str> = Vec::new();
    for c in cells.iter().filter(|c| !c.tuned) {
        if !conditions.contains(&c.condition.as_str()) {
            conditions.push(&c.condition);
        }
        if !laws.contains(&c.law.as_str()) {
            laws.push(&c.law);
        }
    }
    // The laws of a group side by side, within 0.7 of a category slot.
    let offset = |k: usize| (k as f64 - (laws.len() as f64 - 1.0) / 2.0) * 0.7 / laws.len().max(1) as f64;
    let metric = |title: &str, y: &str, f: &dyn Fn(&diveplane::scenario::Summary) -> f64| {
        let mut ranges = vec![];
        let series = laws
            .iter()
            .enumerate()
            .map(|(k, law)| Series {
                label: law.to_string(),
                points: cells
                    .iter()
                    .filter(|c| c.law == *law && c.plant == "nominal" && !c.tuned)
                    .filter_map(|c| {
                        let x = conditions.iter().position(|n| *n == c.condition)? as f64 + 1.0 + offset(k);
                        let (m, lo, hi) = comparison::spread(c, f)?;
                        ranges.push(RangeBar { series: k, x, lo, hi });
                        Some((x, m))
                    })
                    .collect(),
                markers: true,
            })
            .collect();
        Panel {
            title: title.to_string(),
            x_label: "condition (calm and the regular wave: one run; seas: seeds' range as a bar)".into(),
            y_label: y.into(),
            series,
            ranges,
            x_categories: conditions.iter().map(|c| c.to_string()).collect(),
            log_y: true,
            ..Panel::default()
        }
    };
    vec![
        metric("(a) depth RMS after t/2", "depth RMS [cm, log scale]", &|s| s.depth_rms_after_m * 100.0),
        metric("(b) pitch RMS after t/2", "pitch RMS [deg, log scale]", &|s| s.pitch_rms_after_deg),
        metric("(c) peak camber", "peak camber [mm, log scale]", &|s| s.max_camber_m * 1e3),
        metric("(d) camber effort", "∫δ² dt [mm² s, log scale]", &|s| s.camber_effort_m2_s * 1e6),
    ]
}

pub(super) fn draw_comparison(cells: &[comparison::Cell], out: &Path) -> Result<()> {
    render::write_figure(
        out,
        "comparison",
        "The paper's laws beside the baselines, physical vehicle, nominal plant: median over seeds (marker) and range (bar)",
        &comparison_panels(cells),
    )
    .map_err(anyhow::Error::msg)
}

/// Runs the wave trade-off sweep into `out/wave_tradeoff` (replacing an earlier one), draws
/// `wave_tradeoff.png`, and returns its points.
pub(super) fn run_tradeoff(sweep: &Path, out: &Path) -> Result<Vec<report::TradeoffPoint>> {
    let dir = out.join("wave_tradeoff");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).with_context(|| dir.display().to_string())?;
    }
    eprintln!("running the wave trade-off sweep {} ...", sweep.display());
    let opts = diveplane_sweep::SweepOptions {
        out: dir.clone(),
        threads: None,
        shard: diveplane_sweep::Shard { index: 0, count: 1 },
        resume: false,
        csv: true,
        progress: Some(std::sync::Arc::new(crate::progress::set)),
        stop: None,
        stop_after_batches: None,
    };
    diveplane_sweep::run(sweep, &opts)?;
    let manifest: diveplane_sweep::Manifest = serde_json::from_slice(&std::fs::read(dir.join("sweep.json"))?)?;
    let layout = diveplane_sweep::layout_of(&manifest);
    let rows = diveplane_sweep::store::read_table(&dir.join("runs.parquet"), &layout)?;
    let param = |name: &str| layout.params.iter().position(|p| p == name);
    let metric = |name: &str| layout.metrics.iter().position(|p| p == name);
    let (Some(k1), Some(k2)) = (param("controller.k1"), param("controller.k2")) else {
        bail!("{}: the trade-off sweep must grid controller.k1 and controller.k2", sweep.display());
    };
    let (camber, pp, xi) =
        (metric("max_camber_m"), metric("steady_depth_oscillation_pp_m"), metric("max_output_error_m"));
    let points: Vec<report::TradeoffPoint> = rows
        .iter()
        .map(|r| {
            let get = |m: Option<usize>| m.and_then(|i| r.metrics[i]);
            report::TradeoffPoint {
                k1: r.params[k1],
                k2: r.params[k2],
                camber_m: get(camber),
                oscillation_m: get(pp),
                output_error_m: get(xi),
                limit_fraction: get(metric("camber_limit_fraction")),
                status: r.status.as_str().to_string(),
            }
        })
        .collect();
    render::write_figure(
        out,
        "wave_tradeoff",
        "Wave rejection against camber: Eq. (56) on the paper vehicle, Section C wave (cambers in its calibrated unit, unlimited)",
        &tradeoff_panels(&points),
    )
    .map_err(anyhow::Error::msg)?;
    Ok(points)
}

/// The k1 values of the runs that stopped, as "3, 4, 6" (each once).
fn stopped_k1(points: &[report::TradeoffPoint]) -> Vec<f64> {
    let mut k1: Vec<f64> = points.iter().filter(|p| p.status != "ok").map(|p| p.k1).collect();
    k1.sort_by(f64::total_cmp);
    k1.dedup();
    k1
}

/// The notes that keep clear of each other: a note within 6 % of the axes' spans of one
/// already kept is left out (the small k1 crowd together), so no label covers another.
fn spaced_notes(notes: Vec<diveplane::output::panels::Note>) -> Vec<diveplane::output::panels::Note> {
    let span = |f: fn(&(f64, f64)) -> f64| {
        let v = notes.iter().map(|n| f(&n.at));
        v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
    };
    let (sx, sy) = (span(|p| p.0), span(|p| p.1));
    let mut kept: Vec<diveplane::output::panels::Note> = vec![];
    for n in notes {
        let clear = kept.iter().all(|k| (k.at.0 - n.at.0).abs() > 0.06 * sx || (k.at.1 - n.at.1).abs() > 0.06 * sy);
        if clear {
            kept.push(n);
        }
    }
    kept
}

/// `wave_tradeoff.png`'s panels: (a) peak camber against oscillation, one series per k2,
/// each point labelled with its k1; (b) oscillation against k1, with the runs that stopped
/// marked at the top of the axis (they have no oscillation to plot).
pub(crate) fn tradeoff_panels(points: &[report::TradeoffPoint]) -> Vec<diveplane::output::panels::Panel> {
    use diveplane::output::panels::{Note, Panel, Series};
    let mut k2s: Vec<f64> = points.iter().map(|p| p.k2).collect();
    k2s.sort_by(f64::total_cmp);
    k2s.dedup();
    let ok = |p: &&report::TradeoffPoint| p.status == "ok";
    let series = |f: &dyn Fn(&report::TradeoffPoint) -> Option<(f64, f64)>, markers: bool| {
        k2s.iter()
            .map(|&k2| Series {
                label: format!("k2 = {k2}"),
                points: points.iter().filter(ok).filter(|p| p.k2 == k2).filter_map(f).collect(),
                markers,
            })
            .collect::<Vec<_>>()
    };
    let scatter = |p: &report::TradeoffPoint| Some((p.oscillation_m? * 1e3, p.camber_m? * 1e3));
    // One label per k1 (the k2 series lie close together): at its k2 = first point.
    let notes = spaced_notes(
        points
            .iter()
            .filter(ok)
            .filter(|p| Some(&p.k2) == k2s.first())
            .filter_map(|p| scatter(p).map(|at| Note { at, text: format!("k1 = {}", p.k1) }))
            .collect(),
    );
    let stopped = stopped_k1(points);
    let stopped_text = if stopped.is_empty() {
        String::new()
    } else {
        let k: Vec<String> = stopped.iter().map(|k| k.to_string()).collect();
        format!("; stopped: k1 = {}", k.join(", "))
    };
    let mut by_k1 = series(&|p| Some((p.k1, p.oscillation_m? * 1e3)), false);
    let top = by_k1.iter().flat_map(|s| &s.points).map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    if !stopped.is_empty() {
        let y = if top.is_finite() { top * 1.1 } else { 1.0 };
        by_k1.push(Series {
            label: "stopped (no oscillation: marked at the top)".into(),
            points: stopped.iter().map(|&k1| (k1, y)).collect(),
            markers: true,
        });
    }
    vec![
        Panel {
            title: format!("(a) Peak camber against steady depth oscillation, points labelled by k1{stopped_text}"),
            x_label: "steady depth oscillation, last 10 s [mm p-p]".into(),
            y_label: "peak camber [mm, paper vehicle's unit]".into(),
            series: series(&scatter, true),
            notes,
            ..Default::default()
        },
        Panel {
            title: "(b) Steady depth oscillation against k1".into(),
            x_label: "k1 [1/s]".into(),
            y_label: "oscillation [mm p-p]".into(),
            series: by_k1,
            ..Default::default()
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// Runs that stopped have no metrics: they are counted in the title and marked at the
    /// top of (b), one marker per k1.
    #[test]
    fn tradeoff_marks_stopped_runs() {
        let point = |k1: f64, k2: f64, status: &str| report::TradeoffPoint {
            k1,
            k2,
            camber_m: (status == "ok").then_some(k1),
            oscillation_m: (status == "ok").then_some(0.01 / k1),
            output_error_m: None,
            limit_fraction: None,
            status: status.to_string(),
        };
        let points =
            [point(1.0, 0.0, "ok"), point(2.0, 0.0, "ok"), point(3.0, 0.0, "diverged"), point(3.0, 0.01, "diverged")];
        let p = tradeoff_panels(&points);
        assert!(p[0].title.contains("stopped: k1 = 3"), "{}", p[0].title);
        let stopped = p[1].series.iter().find(|s| s.label.starts_with("stopped")).unwrap();
        assert_eq!(stopped.points, [(3.0, 10.0 * 1.1)]);
        assert!(stopped.markers);
        assert_eq!(p[0].notes.iter().map(|n| n.text.as_str()).collect::<Vec<_>>(), ["k1 = 1", "k1 = 2"]);
    }

    /// The trade-off sweep as `paper` runs it: every finished run a labelled point, the runs
    /// that stopped marked. Set `DIVEPLANE_FIGURE_DIR` to keep the figure.
    #[test]
    fn tradeoff_figure_labels_k1_and_marks_stopped_runs() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let dir = tempfile::tempdir().unwrap();
        let out = std::env::var_os("DIVEPLANE_FIGURE_DIR").map_or_else(|| dir.path().to_path_buf(), PathBuf::from);
        let points = run_tradeoff(&root.join("sweeps/wave_tradeoff.toml"), &out).unwrap();
        assert!(out.join("wave_tradeoff.png").exists());
        let panels = tradeoff_panels(&points);
        let finished = points.iter().filter(|p| p.status == "ok" && p.oscillation_m.is_some()).count();
        let drawn: usize = panels[0].series.iter().map(|s| s.points.len()).sum();
        assert_eq!(drawn, finished);
        assert!(panels[0].notes.iter().all(|n| n.text.starts_with("k1 = ")) && !panels[0].notes.is_empty());
        let stopped = stopped_k1(&points);
        let marked = panels[1].series.iter().find(|s| s.label.starts_with("stopped"));
        assert_eq!(marked.map_or(0, |s| s.points.len()), stopped.len());
        assert!(stopped.is_empty() || panels[0].title.contains("stopped: k1 = "));
    }

    /// A small law comparison (every law, calm, the wave and one sea over two seeds,
    /// nominal plant) drawn as `comparison.png`: categories on the axis, a range bar per
    /// law and condition, a log axis. Set `DIVEPLANE_FIGURE_DIR` to keep the figure.
    #[test]
    fn comparison_figure_groups_laws_by_named_condition_with_ranges() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let laws: Vec<String> = ["eq13", "combined", "lqi", "cascaded_pid", "pid"]
            .iter()
            .map(|l| format!("{:?}", root.join(format!("scenarios/comparison/{l}.toml")).display().to_string()))
            .collect();
        let spec = format!(
            "laws = [{}]\nseeds = [1, 2]\n[[condition]]\nname = \"calm\"\n[[condition]]\nname = \"wave\"\nsea = {{ spectrum = \"regular\", height_m = 0.1099, period_s = 2.2083, phase_deg = 0.0, heading_deg = 180.0, mean_depth_m = 1.0 }}\n[[condition]]\nname = \"sea_small\"\nsea = {{ hs_m = 0.2, tp_s = 3.0, gamma = 3.3 }}\n[[plant]]\nname = \"nominal\"\n",
            laws.join(", ")
        );
        let dir = tempfile::tempdir().unwrap();
        let spec_path = dir.path().join("comparison.toml");
        std::fs::write(&spec_path, spec).unwrap();
        let cells = comparison::run(&spec_path, 2).unwrap();
        let panels = comparison_panels(&cells);
        assert_eq!(panels.len(), 4);
        for p in &panels {
            assert_eq!(p.x_categories, ["calm", "wave", "sea_small"], "{}", p.title);
            assert!(p.log_y);
            assert_eq!(p.series.len(), 5, "one series per law");
            // Every law's marker sits inside its condition's slot, beside a bar.
            for s in &p.series {
                for &(x, _) in &s.points {
                    assert!((x - x.round()).abs() < 0.5 && (1.0..=3.0).contains(&x.round()), "{x}");
                }
            }
            assert_eq!(p.ranges.len(), p.series.iter().map(|s| s.points.len()).sum::<usize>());
            // The sea's two seeds give a range; each bar holds its median.
            for (r, &(_, m)) in p.ranges.iter().zip(p.series.iter().flat_map(|s| &s.points)) {
                assert!(r.lo <= m && m <= r.hi, "{} {r:?} {m}", p.title);
            }
        }
        let out = std::env::var_os("DIVEPLANE_FIGURE_DIR").map_or_else(|| dir.path().to_path_buf(), PathBuf::from);
        draw_comparison(&cells, &out).unwrap();
        assert!(out.join("comparison.png").exists());
    }
}
