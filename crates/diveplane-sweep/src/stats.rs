//! A sweep's `summary.json` and figures: counts by status, quantiles of every metric,
//! failure rate per parameter bin, and each main metric against its most
//! influential parameters (by Spearman rank correlation).

use super::store::{Layout, Row, Status};
use diveplane::math::rng::SplitMix64;
use diveplane::output::panels::{Panel, Series};
use serde::Serialize;
use std::collections::BTreeMap;

/// Metrics drawn as histograms and scatter plots.
pub const MAIN_METRICS: [&str; 4] = ["max_depth_error_m", "max_camber_m", "max_pitch_deg", "settling_time_s"];
/// Bins of the failure-rate table.
pub const BINS: usize = 10;

/// Whether a parameter is a random seed (`sea.seed`, `sea_seed`, `seed`): a label of a draw,
/// whose order means nothing.
pub fn is_seed(parameter: &str) -> bool {
    parameter.rsplit(['.', '_']).next() == Some("seed")
}

/// Keys whose suffix reads as another unit: a depth-error integral is in m s, not m/s.
const UNIT_EXCEPTIONS: [(&str, &str); 2] = [("integral_max_m_s", "m s"), ("max_integral_m_s", "m s")];

/// The unit of a key from its suffix: (the stem, the unit), or `None` without one.
fn unit_suffix(key: &str) -> Option<(&str, &'static str)> {
    if let Some(&(_, unit)) = UNIT_EXCEPTIONS.iter().find(|(name, _)| key.ends_with(name)) {
        return key.strip_suffix("_m_s").map(|stem| (stem, unit));
    }
    [
        ("_rad_s", "rad/s"),
        ("_m2_s3", "m²/s³"),
        ("_m2_s", "m²/s"),
        ("_m_s", "m/s"),
        ("_hz", "Hz"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_m", "m"),
        ("_s", "s"),
    ]
    .into_iter()
    .find_map(|(suffix, unit)| key.strip_suffix(suffix).map(|stem| (stem, unit)))
}

/// A metric's name as an axis label: the unit suffix of its key in brackets
/// (`settling_time_s` is "settling time \[s\]").
pub fn with_unit(key: &str) -> String {
    match unit_suffix(key) {
        Some((stem, unit)) => format!("{} [{unit}]", stem.replace('_', " ")),
        None => key.replace('_', " "),
    }
}

/// A sweep parameter's name as an axis label, with its unit: a `plant.*` value and a
/// `*scale` are factors on the nominal value (runs.parquet holds the factor), a key with a
/// unit suffix takes it (`sea.hs_m [m]`), and any other key (a gain such as
/// `controller.k1`) is in its scenario file's unit.
pub fn parameter_label(parameter: &str) -> String {
    if parameter.starts_with("plant.") || parameter.starts_with("plant_") || parameter.ends_with("scale") {
        format!("{parameter} [factor on the nominal value]")
    } else if let Some((_, unit)) = unit_suffix(parameter) {
        format!("{parameter} [{unit}]")
    } else {
        format!("{parameter} [the scenario file's unit]")
    }
}

/// The influence figure's title, naming the seeds left out of the ranking.
pub fn influence_title(name: &str, params: &[String]) -> String {
    let seeds: Vec<&str> = params.iter().map(String::as_str).filter(|p| is_seed(p)).collect();
    let mut t = format!("{name}: metrics against their most influential parameters");
    if !seeds.is_empty() {
        t += &format!(" ({} not ranked: a seed labels a draw, it is no quantity)", seeds.join(", "));
    }
    t
}

/// A histogram's title: the metric, the runs drawn, and those without a value (a run that
/// never settled has no settling time) so that none is dropped silently.
pub fn histogram_title(key: &str, drawn: usize, missing: usize) -> String {
    let mut t = format!("{key} ({drawn} runs");
    if missing > 0 {
        let why = if key == "settling_time_s" { "did not settle or stopped" } else { "stopped or undefined" };
        t += &format!("; {missing} not drawn: {why}");
    }
    t + ")"
}

/// min, p05, p50, p95, max of one metric over the runs where it is defined.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Quantiles {
    /// Runs with a value.
    pub count: usize,
    /// Minimum.
    pub min: f64,
    /// 5th percentile.
    pub p05: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

/// One bin of the failure-rate table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bin {
    /// Lower edge.
    pub low: f64,
    /// Upper edge.
    pub high: f64,
    /// Runs in the bin.
    pub runs: usize,
    /// Runs that diverged or errored.
    pub failed: usize,
    /// failed / runs.
    pub failure_rate: f64,
}

/// A parameter's influence on a metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Influence {
    /// Parameter.
    pub parameter: String,
    /// Spearman rank correlation over the ok runs.
    pub spearman: f64,
}

/// The sweep's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Runs recorded.
    pub runs: usize,
    /// Runs that finished.
    pub ok: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs whose law could not be evaluated mid-run (e.g. a b* collapse of Eq. 56).
    pub controller_failed: usize,
    /// Runs whose input could not be built, or that used up their step budget.
    pub error: usize,
    /// Quantiles per metric.
    pub metrics: BTreeMap<String, Quantiles>,
    /// Failure rate per parameter bin (seeds left out: see `labels`).
    pub failure_rate: BTreeMap<String, Vec<Bin>>,
    /// Per main metric, parameters by decreasing |Spearman| (seeds left out).
    pub influence: BTreeMap<String, Vec<Influence>>,
    /// Parameters that label a draw (`sea.seed`): categorical, so neither binned nor ranked.
    pub labels: Vec<String>,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0;
        for k in i..=j {
            r[idx[k]] = avg;
        }
        i = j + 1;
    }
    r
}

/// Spearman rank correlation (0 for fewer than 3 points or a constant input).
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if sxx == 0.0 || syy == 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

/// Where the statistics read their columns: rows in memory, or a Parquet table one column
/// at a time ([`crate::store::ParquetColumns`]), so that a million-run summary holds one or
/// two columns at once rather than the table.
pub trait Columns {
    /// A failure to read a column.
    type Error;
    /// The number of runs.
    fn runs(&self) -> Result<usize, Self::Error>;
    /// Parameter `p` of every run.
    fn param(&self, p: usize) -> Result<Vec<f64>, Self::Error>;
    /// Metric `m` of every run (None where undefined).
    fn metric(&self, m: usize) -> Result<Vec<Option<f64>>, Self::Error>;
    /// The status of every run.
    fn statuses(&self) -> Result<Vec<Status>, Self::Error>;
}

impl Columns for [Row] {
    type Error = std::convert::Infallible;
    fn runs(&self) -> Result<usize, Self::Error> {
        Ok(self.len())
    }
    fn param(&self, p: usize) -> Result<Vec<f64>, Self::Error> {
        Ok(self.iter().map(|r| r.params[p]).collect())
    }
    fn metric(&self, m: usize) -> Result<Vec<Option<f64>>, Self::Error> {
        Ok(self.iter().map(|r| r.metrics[m]).collect())
    }
    fn statuses(&self) -> Result<Vec<Status>, Self::Error> {
        Ok(self.iter().map(|r| r.status).collect())
    }
}

/// About this many points at most per scatter panel: a million-point scatter shows no more
/// than a thinned one does, and costs minutes of rendering and a huge SVG.
pub const MAX_SCATTER_POINTS: usize = 20_000;

/// Which runs a thinned scatter shows: a SplitMix64 hash of the run id, not every k-th run,
/// because run ids interleave grid points (every even run is the same grid value).
fn scatter_hash(i: u64) -> u64 {
    SplitMix64::hash(i)
}

fn finite(v: &[Option<f64>]) -> Vec<f64> {
    v.iter().filter_map(|x| *x).filter(|x| x.is_finite()).collect()
}

impl SweepSummary {
    /// Statistics of `rows` (in any order).
    pub fn new(name: &str, layout: &Layout, rows: &[Row]) -> Self {
        match Self::from_columns(name, layout, rows) {
            Ok(s) => s,
            Err(never) => match never {},
        }
    }

    /// Statistics read column by column from `table` (in any row order).
    pub fn from_columns<C: Columns + ?Sized>(name: &str, layout: &Layout, table: &C) -> Result<Self, C::Error> {
        let statuses = table.statuses()?;
        let count = |s: Status| statuses.iter().filter(|&&r| r == s).count();
        let mut metrics = BTreeMap::new();
        for (m, key) in layout.metrics.iter().enumerate() {
            let mut v = finite(&table.metric(m)?);
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            metrics.insert(
                key.clone(),
                Quantiles {
                    count: v.len(),
                    min: v[0],
                    p05: quantile(&v, 0.05),
                    p50: quantile(&v, 0.5),
                    p95: quantile(&v, 0.95),
                    max: v[v.len() - 1],
                },
            );
        }
        let mut failure_rate = BTreeMap::new();
        // A seed's order means nothing: its bins and its rank correlation would read as a trend.
        let quantities = || layout.params.iter().enumerate().filter(|(_, name)| !is_seed(name));
        for (p, name) in quantities() {
            let values = table.param(p)?;
            let (lo, hi) =
                values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let width = if hi > lo { (hi - lo) / BINS as f64 } else { 1.0 };
            let mut bins: Vec<Bin> = (0..BINS)
                .map(|b| Bin {
                    low: lo + b as f64 * width,
                    high: lo + (b + 1) as f64 * width,
                    runs: 0,
                    failed: 0,
                    failure_rate: 0.0,
                })
                .collect();
            for (v, status) in values.iter().zip(&statuses) {
                let b = (((v - lo) / width) as usize).min(BINS - 1);
                bins[b].runs += 1;
                bins[b].failed += usize::from(*status != Status::Ok);
            }
            for b in &mut bins {
                b.failure_rate = if b.runs > 0 { b.failed as f64 / b.runs as f64 } else { 0.0 };
            }
            failure_rate.insert(name.clone(), bins);
        }
        let mut influence = BTreeMap::new();
        for key in MAIN_METRICS {
            let Some(m) = layout.metrics.iter().position(|k| k == key) else {
                continue;
            };
            let metric = table.metric(m)?;
            let ok: Vec<usize> = (0..metric.len()).filter(|&i| metric[i].is_some_and(f64::is_finite)).collect();
            let y: Vec<f64> = ok.iter().map(|&i| metric[i].unwrap_or(0.0)).collect();
            drop(metric);
            let mut list = Vec::with_capacity(layout.params.len());
            for (p, name) in quantities() {
                let values = table.param(p)?;
                let x: Vec<f64> = ok.iter().map(|&i| values[i]).collect();
                list.push(Influence { parameter: name.clone(), spearman: spearman(&x, &y) });
            }
            list.sort_by(|a, b| b.spearman.abs().total_cmp(&a.spearman.abs()).then(a.parameter.cmp(&b.parameter)));
            influence.insert(key.to_string(), list);
        }
        Ok(Self {
            name: name.to_string(),
            runs: table.runs()?,
            ok: count(Status::Ok),
            diverged: count(Status::Diverged),
            controller_failed: count(Status::ControllerFailed),
            error: count(Status::Error),
            metrics,
            failure_rate,
            influence,
            labels: layout.params.iter().filter(|p| is_seed(p)).cloned().collect(),
        })
    }

    /// The figures of a sweep as `(file stem, title, panels)`: `histograms` of the main
    /// metrics, and `influence`, each metric against its most influential parameters.
    pub fn figure_panels(&self, layout: &Layout, rows: &[Row]) -> Vec<(&'static str, String, Vec<Panel>)> {
        match self.figure_panels_from(layout, rows) {
            Ok(f) => f,
            Err(never) => match never {},
        }
    }

    /// [`Self::figure_panels`] reading the columns it draws from `table`. Histograms count
    /// every run; a scatter panel shows about [`MAX_SCATTER_POINTS`] at most, a fixed
    /// pseudo-random 1-in-k choice of runs (the same for every panel and every run of the
    /// sweep).
    #[allow(clippy::type_complexity)]
    pub fn figure_panels_from<C: Columns + ?Sized>(
        &self,
        layout: &Layout,
        table: &C,
    ) -> Result<Vec<(&'static str, String, Vec<Panel>)>, C::Error> {
        let mut hist = Vec::new();
        let mut scatter = Vec::new();
        for key in MAIN_METRICS {
            let Some(m) = layout.metrics.iter().position(|k| k == key) else {
                continue;
            };
            let metric = table.metric(m)?;
            let v = finite(&metric);
            if v.is_empty() {
                continue;
            }
            let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            let nb = 40;
            let w = if hi > lo { (hi - lo) / nb as f64 } else { 1.0 };
            let mut counts = vec![0usize; nb];
            for x in &v {
                counts[(((x - lo) / w) as usize).min(nb - 1)] += 1;
            }
            let mut outline = vec![(lo, 0.0)];
            for (b, &c) in counts.iter().enumerate() {
                outline.push((lo + b as f64 * w, c as f64));
                outline.push((lo + (b + 1) as f64 * w, c as f64));
            }
            outline.push((lo + nb as f64 * w, 0.0));
            hist.push(Panel {
                title: histogram_title(key, v.len(), metric.len() - v.len()),
                x_label: with_unit(key),
                y_label: "runs per bin".into(),
                series: vec![Series { label: format!("runs per bin ({nb} bins)"), points: outline, markers: false }],
                ..Panel::default()
            });
            let stride = metric.len().div_ceil(MAX_SCATTER_POINTS).max(1) as u64;
            for inf in self.influence.get(key).into_iter().flatten().take(2) {
                let p = layout.params.iter().position(|n| *n == inf.parameter).unwrap_or(0);
                let values = table.param(p)?;
                let pts: Vec<(f64, f64)> = metric
                    .iter()
                    .zip(&values)
                    .enumerate()
                    .filter(|(i, _)| stride == 1 || scatter_hash(*i as u64).is_multiple_of(stride))
                    .filter_map(|(_, (y, x))| y.map(|y| (*x, y)))
                    .collect();
                let shown = if stride > 1 { format!(", 1 run in {stride}") } else { String::new() };
                scatter.push(Panel {
                    title: format!("{key} vs {} (Spearman {:+.2}{shown})", inf.parameter, inf.spearman),
                    x_label: parameter_label(&inf.parameter),
                    y_label: with_unit(key),
                    series: vec![Series { label: "one run per marker".into(), points: pts, markers: true }],
                    ..Panel::default()
                });
            }
        }
        let mut out = vec![("histograms", format!("{}: metric distributions", self.name), hist)];
        if !scatter.is_empty() {
            out.push(("influence", influence_title(&self.name, &layout.params), scatter));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod figure_label_tests {
    use super::*;

    #[test]
    fn seeds_are_labels_metrics_get_units_and_missing_runs_are_counted() {
        for seed in ["sea.seed", "sea_seed", "seed"] {
            assert!(is_seed(seed), "{seed}");
        }
        for quantity in ["controller.k1", "plant_z_delta", "seeding_rate"] {
            assert!(!is_seed(quantity), "{quantity}");
        }
        assert_eq!(with_unit("settling_time_s"), "settling time [s]");
        assert_eq!(with_unit("max_depth_error_m"), "max depth error [m]");
        assert_eq!(with_unit("max_pitch_deg"), "max pitch [deg]");
        assert_eq!(with_unit("frequency_rad_s"), "frequency [rad/s]");
        assert_eq!(parameter_label("plant.z_w"), "plant.z_w [factor on the nominal value]");
        assert_eq!(parameter_label("waves.amplitude_scale"), "waves.amplitude_scale [factor on the nominal value]");
        assert_eq!(parameter_label("sea.hs_m"), "sea.hs_m [m]");
        assert_eq!(parameter_label("sea.tp_s"), "sea.tp_s [s]");
        assert_eq!(parameter_label("controller.max_integral_m_s"), "controller.max_integral_m_s [m s]");
        assert_eq!(with_unit("integral_max_m_s"), "integral max [m s]");
        assert_eq!(
            parameter_label("vehicle_computer.process_noise_depth_m2_s"),
            "vehicle_computer.process_noise_depth_m2_s [m²/s]"
        );
        assert_eq!(with_unit("process_noise_heave_velocity_m2_s3"), "process noise heave velocity [m²/s³]");
        assert_eq!(with_unit("estimation_rms_w_m_s"), "estimation rms w [m/s]");
        assert_eq!(parameter_label("controller.bandwidth_rad_s"), "controller.bandwidth_rad_s [rad/s]");
        assert_eq!(parameter_label("controller.k1"), "controller.k1 [the scenario file's unit]");
        assert_eq!(histogram_title("max_camber_m", 12, 0), "max_camber_m (12 runs)");
        let t = influence_title("s", &["plant.z_w".to_string(), "sea.seed".to_string()]);
        assert!(t.ends_with("(sea.seed not ranked: a seed labels a draw, it is no quantity)"), "{t}");
        assert_eq!(
            histogram_title("settling_time_s", 9, 3),
            "settling_time_s (9 runs; 3 not drawn: did not settle or stopped)"
        );
    }
}
