//! Axis ranges and tick labels: data bounds with a least span for constant series (so no
//! panel is autoscaled to noise), and one tick precision per axis.

use diveplane::output::panels::{Panel, Series};
use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;

/// Whether the curve runs vertically along `x = x0` or `x = x1` (a histogram outline).
fn vertical_edge(s: &Series, x0: f64, x1: f64) -> bool {
    !s.markers && s.points.windows(2).any(|w| w[0].0 == w[1].0 && (w[0].0 == x0 || w[0].0 == x1) && w[0].1 != w[1].1)
}

/// The largest coordinate that sets an axis: plotters' tick search does not end on a
/// range near f64's limits, and such a point is off any readable scale anyway (it is clipped).
const PLOT_LIMIT: f64 = 1e15;

pub(super) fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in panel.series.iter().flat_map(|s| &s.points) {
        if x.abs() <= PLOT_LIMIT && y.abs() <= PLOT_LIMIT {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return ((0.0, 1.0), (-1.0, 1.0));
    }
    // Level lines are always in view.
    for l in panel.levels.iter().filter(|l| l.y.abs() <= PLOT_LIMIT) {
        y0 = y0.min(l.y);
        y1 = y1.max(l.y);
    }
    // A categorical axis holds each category's group with half a slot either side.
    if !panel.x_categories.is_empty() {
        (x0, x1) = (0.5, panel.x_categories.len() as f64 + 0.5);
    }
    for r in panel.ranges.iter().filter(|r| r.lo.abs() <= PLOT_LIMIT && r.hi.abs() <= PLOT_LIMIT) {
        y0 = y0.min(r.lo);
        y1 = y1.max(r.hi);
    }
    // A time axis whose first point is just after 0 (per-cycle values from the first cycle
    // on) starts at 0, so it gets a 0 tick like its neighbours.
    if x0 > 0.0 && x0 < 0.1 * (x1 - x0) && !panel.series.iter().any(|s| s.markers) && panel.x_categories.is_empty() {
        x0 = 0.0;
    }
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x0 + 0.5);
    } else if panel.x_categories.is_empty() && panel.series.iter().any(|s| s.markers || vertical_edge(s, x0, x1)) {
        // Markers on the edge of a scatter plot stay whole, and the first and last rise
        // of a histogram's outline stay clear of the axis.
        let pad = (x1 - x0) * if panel.series.iter().any(|s| s.markers) { 0.03 } else { 0.012 };
        (x0, x1) = (x0 - pad, x1 + pad);
    }
    // The panel's least span, centred on the data, and for a constant 20 % of its level:
    // a St held at St* was autoscaled to its rounding noise, ticks 0.08995.
    let least = panel.min_y_span.max(least_span(y0, y1));
    let pad = ((y1 - y0) * 0.06).max(1e-9);
    let (mut y0, mut y1) = (y0 - pad, y1 + pad);
    if least.is_finite() && y1 - y0 < least {
        let (mid, half) = (0.5 * (y0 + y1), 0.5 * least);
        (y0, y1) = (mid - half, mid + half);
    }
    ((x0, x1), (y0, y1))
}

/// The least span of a y axis over data in `y0..y1`. For data constant to 1 part in 10^4
/// it is 20 % of their level (so a constant reads as one, its value in the middle of a
/// readable scale), and 2 when they are all zero; otherwise 0 (the data set the axis).
pub fn least_span(y0: f64, y1: f64) -> f64 {
    let level = y0.abs().max(y1.abs());
    if !(level.is_finite() && y1 - y0 <= 1e-4 * level) {
        0.0
    } else if level > 0.0 {
        0.2 * level
    } else {
        2.0
    }
}

/// Tick labels at one precision for a whole axis: as many decimals as the tick step
/// needs and no more, and never "-0".
pub(super) struct TickFormat {
    decimals: usize,
    pub(super) scientific: bool,
}

impl TickFormat {
    /// For the ticks plotters draws on `lo..hi` with `labels` labels at most.
    pub(super) fn new(lo: f64, hi: f64, labels: usize) -> Self {
        let ticks = RangedCoordf64::from(lo..hi).key_points(BoldPoints(labels));
        let mut step = ticks.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        if !(step.is_finite() && step > 0.0) {
            step = (hi - lo).abs().max(f64::MIN_POSITIVE);
        }
        let magnitude = ticks.iter().fold(lo.abs().max(hi.abs()), |m, t| m.max(t.abs()));
        let fits = |d: usize| {
            let scale = 10f64.powi(d as i32);
            ticks.iter().all(|t| ((t * scale).round() / scale - t).abs() <= step * 1e-3)
        };
        match (0..=6).find(|&d| fits(d)) {
            Some(decimals) if magnitude < 1e6 => Self { decimals, scientific: false },
            _ => {
                let digits = (magnitude.log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
                Self { decimals: digits, scientific: true }
            }
        }
    }

    pub(super) fn format(&self, v: f64) -> String {
        let s = if self.scientific { format!("{:.*e}", self.decimals, v) } else { format!("{:.*}", self.decimals, v) };
        match s.strip_prefix('-') {
            Some(rest) if rest.chars().take_while(|c| *c != 'e').all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => s,
        }
    }
}

/// A tick label of a log axis at log10 value `t`: the value itself, to 2 significant digits.
pub fn log_tick(t: f64) -> String {
    let v = 10f64.powf(t);
    if !v.is_finite() {
        return String::new();
    }
    let digits = (1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// A tick label of a log x axis at log10 value `t`: a decade as plain digits (0.001, 1,
/// 1000), any other tick as [`log_tick`] gives it.
pub fn decade_tick(t: f64) -> String {
    if (t - t.round()).abs() < 1e-9 && t.abs() < 16.0 {
        let decimals = (-t.round()).max(0.0) as usize;
        format!("{:.*}", decimals, 10f64.powi(t.round() as i32))
    } else {
        log_tick(t)
    }
}

/// The y tick labels of panel `p` over `y0..y1`.
pub(super) fn y_tick_label(p: &Panel, fmt: &TickFormat, t: f64) -> String {
    if p.log_y {
        log_tick(t)
    } else {
        fmt.format(t)
    }
}
