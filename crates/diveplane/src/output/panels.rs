//! What the paper's figures show (Fig. 3-6 layouts, and the combined controller's), as
//! plain data: panels of labelled curves. Drawing them is left to the caller (the CLI
//! renders them with plotters), so the library carries no plotting dependency.

use crate::scenario::FigureLayout;
use crate::sim::sampled::TickRecord;
use crate::sim::CycleLog;
use crate::sim::Sample;
use diveplane_core::sensing::{DEPTH, HEAVE_VELOCITY, PITCH};

/// One curve of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points; x is time in the run figures.
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line (scatter plots).
    pub markers: bool,
}

/// A horizontal line across a panel at a fixed value (e.g. an actuator's limit), drawn
/// dashed in grey. Lines sharing a label share one legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelLine {
    /// Legend text.
    pub label: String,
    /// The value (y).
    pub y: f64,
}

/// A vertical bar from `lo` to `hi` at `x`, drawn with caps in the colour of series
/// `series` (a range over seeds around its median marker).
#[derive(Clone, Debug, PartialEq)]
pub struct RangeBar {
    /// Index of the series whose colour the bar takes.
    pub series: usize,
    /// Position (x).
    pub x: f64,
    /// Lower end (y).
    pub lo: f64,
    /// Upper end (y).
    pub hi: f64,
}

/// A text label at a data point, drawn just right of and above it.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    /// Position (x, y) in data units.
    pub at: (f64, f64),
    /// The text.
    pub text: String,
}

/// One panel of a figure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Panel caption, e.g. "(a) Output z_a, depth z and reference y_r".
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Horizontal lines at fixed values; they are inside the y axis's range.
    pub levels: Vec<LevelLine>,
    /// The least span of the y axis (in its unit), so that a constant curve is drawn on a
    /// readable scale rather than blown up to rounding noise; 0 for the renderer's default.
    pub min_y_span: f64,
    /// A categorical x axis: when not empty, category `i` sits at x = i + 1 and its name is
    /// the axis label there (no numeric x ticks).
    pub x_categories: Vec<String>,
    /// A logarithmic y axis (values <= 0 are not drawn).
    pub log_y: bool,
    /// A logarithmic x axis (values <= 0 are not drawn), e.g. a Bode plot's frequency.
    pub log_x: bool,
    /// Range bars, drawn under the curves.
    pub ranges: Vec<RangeBar>,
    /// Text labels at points.
    pub notes: Vec<Note>,
}

fn series(samples: &[Sample], label: &str, f: impl Fn(&Sample) -> f64) -> Series {
    Series { label: label.to_string(), points: samples.iter().map(|s| (s.t, f(s))).collect(), markers: false }
}

fn panel(title: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_string(),
        x_label: "t [s]".to_string(),
        y_label: y_label.to_string(),
        series,
        ..Panel::default()
    }
}

fn per_cycle(cycles: &[CycleLog], label: &str, f: impl Fn(&CycleLog) -> Option<f64>) -> Series {
    Series {
        label: label.to_string(),
        points: cycles.iter().filter_map(|c| f(c).map(|v| (c.t, v))).collect(),
        markers: false,
    }
}

/// The panels drawn for a layout: the paper's for Fig. 3-6, and for the combined
/// controller the per-cycle foil commands, estimates and prediction error as well.
/// Panels with nothing to draw (e.g. estimates when the foils are held) are left out.
pub fn panels(layout: FigureLayout, s: &[Sample], cycles: &[CycleLog]) -> Vec<Panel> {
    panels_with_limits(layout, s, cycles, &FigureLimits::default())
}

/// [`panels`], with the actuator limits drawn where they apply and the commanded camber
/// beside the applied one under a camber limit.
pub fn panels_with_limits(
    layout: FigureLayout,
    s: &[Sample],
    cycles: &[CycleLog],
    limits: &FigureLimits,
) -> Vec<Panel> {
    let mut out = layout_panels(layout, s, cycles, limits);
    out.retain(|p| p.series.iter().any(|s| !s.points.is_empty()));
    out
}

/// What a vehicle computer saw in a sampled-data run, per control tick, beside the true
/// motion: (a) depth, (b) pitch, (c) heave velocity, each with the sensor's fresh readings
/// only (markers; a stale channel repeats an old value and is not drawn), the estimate and
/// the truth; (d) the camber the computer commanded per tick and the camber applied, with
/// the limits ±`camber_limit_m` when finite; (e) the estimation error of z and theta.
/// Channels no sensor ever read (a vehicle without a DVL) are left out of their panel.
pub fn vehicle_computer_panels(ticks: &[TickRecord], samples: &[Sample], camber_limit_m: f64) -> Vec<Panel> {
    let fresh = |label: &str, bit: u32, f: &dyn Fn(&TickRecord) -> f64| Series {
        label: label.to_string(),
        points: ticks.iter().filter(|k| k.measurement.is_fresh(bit)).map(|k| (k.t, f(k))).collect(),
        markers: true,
    };
    let per_tick = |label: &str, f: &dyn Fn(&TickRecord) -> f64| Series {
        label: label.to_string(),
        points: ticks.iter().map(|k| (k.t, f(k))).collect(),
        markers: false,
    };
    let with_span = |mut p: Panel, span: f64| {
        p.min_y_span = span;
        p
    };
    let depth = panel(
        "(a) depth: pressure sensor, estimate, truth, reference",
        "depth z [m]",
        vec![
            fresh("pressure sensor (fresh readings)", DEPTH, &|k| k.measurement.depth_m),
            per_tick("estimate", &|k| k.estimate.x[0]),
            series(samples, "truth", |s| s.z),
            series(samples, "reference y_r", |s| s.y_r),
        ],
    );
    let pitch = panel(
        "(b) pitch: IMU, estimate, truth",
        "pitch θ [deg]",
        vec![
            fresh("IMU (fresh readings)", PITCH, &|k| k.measurement.pitch_rad.to_degrees()),
            per_tick("estimate", &|k| k.estimate.x[3].to_degrees()),
            series(samples, "truth", |s| s.theta.to_degrees()),
        ],
    );
    let mut heave_series = vec![];
    let dvl = fresh("DVL (fresh readings)", HEAVE_VELOCITY, &|k| k.measurement.heave_velocity_m_s);
    if !dvl.points.is_empty() {
        heave_series.push(dvl);
    }
    heave_series.push(per_tick("estimate", &|k| k.estimate.x[1]));
    heave_series.push(series(samples, "truth", |s| s.w));
    let heave = panel("(c) heave velocity: estimate, truth", "heave velocity w [m/s]", heave_series);
    let mut camber = panel(
        "(d) camber: computer's command per tick, applied",
        "camber δ [mm]",
        vec![
            per_tick("command (per tick)", &|k| k.camber_command_m * 1e3),
            series(samples, "applied", |s| s.delta * 1e3),
        ],
    );
    if camber_limit_m.is_finite() {
        let label = format!("limit ±{} mm", camber_limit_m * 1e3);
        camber.levels = [1.0, -1.0]
            .into_iter()
            .map(|sign| LevelLine { label: label.clone(), y: sign * camber_limit_m * 1e3 })
            .collect();
    }
    let error = panel(
        "(e) estimation error (estimate - truth)",
        "error: z [mm], θ [mrad]",
        vec![
            per_tick("z error [mm]", &|k| (k.estimate.x[0] - k.truth[0]) * 1e3),
            per_tick("θ error [mrad]", &|k| (k.estimate.x[3] - k.truth[3]) * 1e3),
        ],
    );
    let mut out = vec![
        with_span(depth, 0.05),
        with_span(pitch, 1.0),
        with_span(heave, 0.02),
        with_span(camber, 1.0),
        with_span(error, 1.0),
    ];
    out.retain(|p| p.series.iter().any(|s| !s.points.is_empty()));
    out
}

/// The actuator limits a run's figure draws as dashed level lines, and whether the camber
/// is in the paper vehicle's calibrated unit (its Z_delta is 179 times a real fin's, so its
/// cambers read as metres on no real fin; `docs/vehicles.md`). Infinite means no limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureLimits {
    /// |delta| <= camber_m (m).
    pub camber_m: f64,
    /// St <= st_max, for both foils.
    pub st_max: f64,
    /// A <= a_max_m (m), for both foils: the tightest of the travel limit and the travel
    /// St_max allows at the flapping frequency (A = U St / f).
    pub a_max_m: f64,
    /// The camber is the paper vehicle's calibrated unit, not a real fin's.
    pub paper_camber_unit: bool,
}

impl Default for FigureLimits {
    fn default() -> Self {
        Self { camber_m: f64::INFINITY, st_max: f64::INFINITY, a_max_m: f64::INFINITY, paper_camber_unit: false }
    }
}

/// Lines at `+-limit` (or at `limit` and 0 when `one_sided`) under one legend entry;
/// none for an infinite limit.
fn limit_lines(label: &str, limit: f64, one_sided: bool) -> Vec<LevelLine> {
    if !limit.is_finite() {
        return vec![];
    }
    let low = if one_sided { 0.0 } else { -limit };
    [limit, low].into_iter().map(|y| LevelLine { label: label.to_string(), y }).collect()
}

/// Short numbers for labels: four significant digits, no trailing zeros; far from 1
/// (below 1e-3, from 1e6) in scientific form, "1.5e-5".
pub fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if v.abs() < 1e-3 || v.abs() >= 1e6 {
        let s = format!("{v:.3e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{exponent}", trim(mantissa));
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    trim(&format!("{v:.digits$}"))
}

/// The camber panel: the applied camber, and where a limit applies the commanded one beside
/// it with the limit lines. Without a limit command and applied camber are one curve.
fn camber_panel(title: &str, s: &[Sample], limits: &FigureLimits) -> Panel {
    let unit = if limits.paper_camber_unit { "camber δ [mm, paper vehicle's unit]" } else { "camber δ [mm]" };
    let mut p = if limits.camber_m.is_finite() {
        let mut p = panel(
            title,
            unit,
            vec![series(s, "applied δ", |x| x.delta * 1e3), series(s, "commanded δ_c", |x| x.delta_cmd * 1e3)],
        );
        p.levels =
            limit_lines(&format!("limit ±{} mm", short_number(limits.camber_m * 1e3)), limits.camber_m * 1e3, false);
        p
    } else {
        panel(title, unit, vec![series(s, "δ (commanded = applied: no camber limit)", |x| x.delta * 1e3)])
    };
    p.min_y_span = 1.0;
    p
}

/// Whether a curve swings back and forth too often to be read at full width: more than
/// one reversal per 6 px of a 1200 px figure's half-width panel.
fn dense(points: &[(f64, f64)]) -> bool {
    let reversals = points.windows(3).filter(|w| (w[1].1 - w[0].1) * (w[2].1 - w[1].1) < 0.0).count();
    reversals > 90
}

/// A zoom of `p` over its last `seconds`, so a dense oscillation shows its shape.
fn zoom(p: &Panel, title: &str, seconds: f64) -> Panel {
    let end = p.series.iter().flat_map(|s| s.points.last()).map(|pt| pt.0).fold(f64::NEG_INFINITY, f64::max);
    let mut z = p.clone();
    z.title = title.to_string();
    for s in &mut z.series {
        s.points.retain(|pt| pt.0 >= end - seconds);
    }
    z
}

/// The estimates' change since the first cycle: their values differ by orders of magnitude,
/// so drawn as they are the changes vanish into flat lines.
fn estimate_changes(cycles: &[CycleLog]) -> Vec<Series> {
    let names = ["v0", "v1", "v2", "β0,1", "β0,2", "β1,1", "β1,2", "β2,1", "β2,2"];
    let first = cycles.first().map(|c| c.estimate);
    names.iter().enumerate().map(|(i, n)| per_cycle(cycles, n, |c| first.map(|f| c.estimate[i] - f[i]))).collect()
}

fn combined_panels(s: &[Sample], cycles: &[CycleLog], limits: &FigureLimits) -> Vec<Panel> {
    let mut st = panel(
        "(d) Strouhal numbers per cycle",
        "St [-]",
        vec![series(s, "St_1", |x| x.st[0]), series(s, "St_2", |x| x.st[1])],
    );
    st.levels = limit_lines(&format!("limits 0, St_max = {}", short_number(limits.st_max)), limits.st_max, true);
    // Where a limit clipped the law's request, the request is marked beside what the foils
    // flew (as the camber panel draws delta_c beside delta); elsewhere they are one line.
    for i in 0..2 {
        let mut clipped = per_cycle(cycles, &format!("St_{} requested, clipped", i + 1), |c| {
            (c.st_requested[i] != c.st[i]).then_some(c.st_requested[i])
        });
        if !clipped.points.is_empty() {
            clipped.markers = true;
            st.series.push(clipped);
        }
    }
    let mut tip = panel(
        "(e) tip travel per cycle",
        "A [m]",
        vec![series(s, "A_1", |x| x.tip[0]), series(s, "A_2", |x| x.tip[1])],
    );
    tip.levels = limit_lines(&format!("limits 0, A_max = {} m", short_number(limits.a_max_m)), limits.a_max_m, true);
    let mut estimates = panel(
        "(f) predictor estimates ρ^ (Eq. 37): change since the first cycle",
        "ρ^(k) - ρ^(0) [-]",
        estimate_changes(cycles),
    );
    estimates.min_y_span = 1e-3;
    let camber = camber_panel("(b) camber δ", s, limits);
    let mut out = vec![
        panel(
            "(a) depth z and reference y_r",
            "depth [m, down positive]",
            vec![series(s, "z", |x| x.z), series(s, "y_r", |x| x.y_r)],
        ),
        camber.clone(),
        panel(
            "(c) pitch θ and set point θ*",
            "pitch [deg]",
            vec![series(s, "θ", |x| x.theta.to_degrees()), series(s, "θ*", |x| x.theta_star.to_degrees())],
        ),
        st,
        tip,
        estimates,
        panel(
            "(g) one-step prediction error",
            "error [deg]",
            vec![per_cycle(cycles, "θ~(k) - φᵀρ^", |c| c.prediction_error.map(f64::to_degrees))],
        ),
    ];
    // Held foils leave (f) and (g) empty; the zoom takes the next letter after those kept.
    out.retain(|p| p.series.iter().any(|s| !s.points.is_empty()));
    if camber.series.first().is_some_and(|c| dense(&c.points)) {
        let letter = char::from(b'a' + out.len() as u8);
        out.push(zoom(&camber, &format!("({letter}) camber δ over the last 2 s (zoom of (b))"), 2.0));
    }
    out
}

fn layout_panels(layout: FigureLayout, s: &[Sample], cycles: &[CycleLog], limits: &FigureLimits) -> Vec<Panel> {
    // Depth is positive down, as in the model; the curves rise to the target depth as the
    // paper's step responses do, and the axis label says so.
    let depths = |title: &str| {
        panel(
            title,
            "depth [m, down positive]",
            vec![
                series(s, "z_a (output)", |x| x.z_a),
                series(s, "z (depth)", |x| x.z),
                series(s, "y_r (reference)", |x| x.y_r),
            ],
        )
    };
    let camber = |title: &str| camber_panel(title, s, limits);
    let pitch = |title: &str| panel(title, "pitch θ [deg]", vec![series(s, "θ", |x| x.theta.to_degrees())]);
    match layout {
        FigureLayout::Fig3 => vec![
            depths("(a) output z_a, depth z, reference y_r"),
            panel("(b) heave velocity w", "w [m/s, down positive]", vec![series(s, "w", |x| x.w)]),
            camber("(c) camber δ = u"),
            pitch("(d) pitch angle"),
            panel("(e) pitch rate q", "q [deg/s]", vec![series(s, "q", |x| x.q.to_degrees())]),
        ],
        FigureLayout::Fig4 => vec![depths("(a) output z_a, depth z, reference"), camber("(b) camber δ = u")],
        FigureLayout::Fig5 => vec![
            camber("(a) camber δ = u"),
            panel(
                "(b) output error e = z_a - y_r and depth error z_e = z - y_r",
                "error [m]",
                vec![series(s, "e = ξ_1", |x| x.z_a - x.y_r), series(s, "z_e", |x| x.z - x.y_r)],
            ),
        ],
        FigureLayout::Fig6 => {
            let c = camber("(c) camber δ = u");
            let mut out = vec![
                panel("(a) depth error z_e = z - y_r", "z_e [m]", vec![series(s, "z_e", |x| x.z - x.y_r)]),
                panel(
                    "(b) depth z and reference y_r",
                    "depth [m, down positive]",
                    vec![series(s, "z", |x| x.z), series(s, "y_r", |x| x.y_r)],
                ),
                c.clone(),
                pitch("(d) pitch angle"),
            ];
            if c.series.first().is_some_and(|c| dense(&c.points)) {
                out.push(zoom(&c, "(e) camber δ over the last 2 s (zoom of (c))", 2.0));
            }
            out
        }
        FigureLayout::Combined => combined_panels(s, cycles, limits),
    }
}

#[cfg(test)]
mod tests;
