//! The metrics of `summary.json`, named as the paper names them:
//! z_em (max depth error), xi_1m (max output error), delta_m (max camber), peak pitch,
//! settling time, final depth and steady depth oscillation.

use crate::sim::{CycleLog, Sample, StepStats};
use crate::vehicle::CamberActuator;
use serde::Serialize;

/// Settling band as a fraction of |z*|.
pub(crate) const SETTLING_BAND: f64 = 0.02;
/// Window of the steady oscillation metric (s).
pub(crate) const STEADY_WINDOW_S: f64 = 10.0;

/// Metrics of one run (SI unless the key says otherwise).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// z_em = max |z - y_r| (m).
    pub max_depth_error_m: f64,
    /// xi_1m = max |z_a - y_r| (m).
    pub max_output_error_m: f64,
    /// delta_m = max |delta| (m).
    pub max_camber_m: f64,
    /// delta_m (mm).
    pub max_camber_mm: f64,
    /// max |theta| (deg).
    pub max_pitch_deg: f64,
    /// max |theta| (rad).
    pub max_pitch_rad: f64,
    /// First time after which |z - z*| stays within 2 % of |z*| (s); null if it never does.
    pub settling_time_s: Option<f64>,
    /// z at the end (m).
    pub final_depth_m: f64,
    /// max z - min z over the last 10 s (m).
    pub steady_depth_oscillation_pp_m: f64,
    /// max |theta| over the last 10 s (deg).
    pub steady_pitch_amplitude_deg: f64,
    /// Mean of theta - theta* over the last 10 s (deg): the steady pitch offset.
    pub steady_pitch_offset_deg: f64,
    /// RMS of theta - theta* over the second half of the run (deg).
    pub pitch_rms_after_deg: f64,
    /// RMS of z - y_r over the second half of the run (m).
    pub depth_rms_after_m: f64,
    /// Integral of the applied camber squared over the run (m² s): an energy proxy.
    pub camber_effort_m2_s: f64,
    /// Target depth z* (m).
    pub target_depth_m: f64,
    /// Run duration (s).
    pub duration_s: f64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps_accepted: u64,
    /// Rejected steps.
    pub steps_rejected: u64,
    /// Metrics of the caudal foils (combined controller only).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub combined: Option<CombinedMetrics>,
    /// Time at the actuators' limits (only when some limit is set).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub actuators: Option<ActuatorMetrics>,
    /// What the vehicle computer demanded and how well it estimated (sampled-data runs only).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub vehicle_computer: Option<VehicleComputerMetrics>,
}

/// The cost of running the law on a vehicle computer: the fin demand beside the depth error,
/// and the estimator's error, over the control ticks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleComputerMetrics {
    /// Control period T (s).
    pub control_period_s: f64,
    /// Periods of delay between a reading and its command.
    pub control_delay_samples: usize,
    /// The sensor suite's name, or `ideal`.
    pub sensors: String,
    /// The estimator's name.
    pub estimator: String,
    /// RMS of the commanded camber over the ticks (m): the fin demand.
    pub camber_rms_m: f64,
    /// Total variation of the commanded camber, sum of |c(k) - c(k-1)| (m): how much the fin
    /// is asked to travel.
    pub camber_total_variation_m: f64,
    /// max |commanded camber| (m).
    pub camber_command_peak_m: f64,
    /// Time the command asked for more than the camber limit (s); 0 without a limit.
    pub time_commanded_past_camber_limit_s: f64,
    /// Time the camber actuator spent at a limit, magnitude or rate (s), from the output samples.
    pub time_at_camber_limit_s: f64,
    /// Time the foils' Strouhal requests were clipped (s): clipped flap cycles times the period.
    pub time_at_foil_limit_s: f64,
    /// RMS of estimate minus truth of z (m).
    pub estimation_rms_z_m: f64,
    /// RMS of estimate minus truth of w (m/s).
    pub estimation_rms_w_m_s: f64,
    /// RMS of estimate minus truth of q (rad/s).
    pub estimation_rms_q_rad_s: f64,
    /// RMS of estimate minus truth of theta (rad).
    pub estimation_rms_theta_rad: f64,
    /// Ticks on which the computer held its command because of a fault.
    pub faulted_ticks: usize,
}

impl VehicleComputerMetrics {
    /// From the ticks, the output samples and the flap cycles of a sampled run.
    pub fn new(
        ticks: &[crate::sim::sampled::TickRecord],
        samples: &[Sample],
        cycles: &[CycleLog],
        setup: (f64, usize, &str, &str),
        camber_max: f64,
    ) -> Self {
        let (period, delay, sensors, estimator) = setup;
        let n = ticks.len().max(1) as f64;
        let commands = ticks.iter().map(|t| t.camber_command_m);
        let camber_rms_m = (commands.clone().map(|c| c * c).sum::<f64>() / n).sqrt();
        let camber_total_variation_m =
            ticks.windows(2).map(|w| (w[1].camber_command_m - w[0].camber_command_m).abs()).sum();
        let camber_command_peak_m = commands.clone().fold(0.0f64, |m, c| m.max(c.abs()));
        let past = commands.filter(|c| c.abs() > camber_max).count();
        let sample_dt = if samples.len() > 1 { samples[1].t - samples[0].t } else { 0.0 };
        let at_limit = samples.iter().filter(|s| s.camber_at_limit).count();
        let cycle_period = if cycles.len() > 1 { cycles[1].t - cycles[0].t } else { 0.0 };
        let clipped = cycles.iter().filter(|c| c.clipped).count();
        let rms = |i: usize| (ticks.iter().map(|t| (t.estimate.x[i] - t.truth[i]).powi(2)).sum::<f64>() / n).sqrt();
        Self {
            control_period_s: period,
            control_delay_samples: delay,
            sensors: sensors.to_string(),
            estimator: estimator.to_string(),
            camber_rms_m,
            camber_total_variation_m,
            camber_command_peak_m,
            time_commanded_past_camber_limit_s: past as f64 * period,
            time_at_camber_limit_s: at_limit as f64 * sample_dt,
            time_at_foil_limit_s: clipped as f64 * cycle_period,
            estimation_rms_z_m: rms(0),
            estimation_rms_w_m_s: rms(1),
            estimation_rms_q_rad_s: rms(2),
            estimation_rms_theta_rad: rms(3),
            faulted_ticks: ticks.iter().filter(|t| t.fault != 0).count(),
        }
    }
}

/// How much of a run the actuators spent at their limits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorMetrics {
    /// The camber limit |delta| <= delta_max (m), if any.
    pub camber_max_m: Option<f64>,
    /// The camber rate limit (m/s), if any.
    pub camber_rate_max_m_s: Option<f64>,
    /// Fraction of the samples with the camber actuator at a limit [-].
    pub camber_limit_fraction: f64,
    /// Times the camber actuator entered a limit.
    pub camber_limit_entries: usize,
    /// Fraction of flap cycles whose Strouhal request was clipped [-] (null without foils).
    pub foil_limit_fraction: Option<f64>,
    /// Times the foils entered a limit (runs of clipped cycles).
    pub foil_limit_entries: Option<usize>,
    /// max |delta_cmd| (m): the camber the law asked for.
    pub max_camber_command_m: f64,
    /// max |z - y_cmd| (m): the depth error against the command generator's reference,
    /// which grows when a governor holds the reference back.
    pub max_depth_error_to_command_m: f64,
    /// max |y_r - y_cmd| (m): how far the governor held the reference back.
    pub max_command_lag_m: f64,
    /// max |z - y_cmd| over the second half of the run (m): the tracking left once the
    /// manoeuvre is over.
    pub max_depth_error_second_half_m: f64,
}

fn entries(flags: impl Iterator<Item = bool>) -> (usize, usize) {
    let (mut n, mut hits, mut entered, mut prev) = (0, 0, 0, false);
    for f in flags {
        n += 1;
        hits += usize::from(f);
        entered += usize::from(f && !prev);
        prev = f;
    }
    (hits, entered.min(n))
}

impl ActuatorMetrics {
    /// From the samples and cycles; None when neither the camber nor the foils have limits
    /// that could bind (so the paper's unlimited runs keep their summary).
    pub fn new(samples: &[Sample], cycles: &[CycleLog], camber: &CamberActuator) -> Option<Self> {
        if !camber.is_limited() {
            return None;
        }
        let (hits, entered) = entries(samples.iter().map(|s| s.camber_at_limit));
        let (foil_hits, foil_entered) = entries(cycles.iter().map(|c| c.clipped));
        let has_cycles = !cycles.is_empty();
        Some(Self {
            camber_max_m: camber.max().is_finite().then(|| camber.max()),
            camber_rate_max_m_s: camber.rate_max().is_finite().then(|| camber.rate_max()),
            camber_limit_fraction: if samples.is_empty() { 0.0 } else { hits as f64 / samples.len() as f64 },
            camber_limit_entries: entered,
            foil_limit_fraction: has_cycles.then(|| foil_hits as f64 / cycles.len() as f64),
            foil_limit_entries: has_cycles.then_some(foil_entered),
            max_camber_command_m: max_abs(samples, |s| s.delta_cmd),
            max_depth_error_to_command_m: max_abs(samples, |s| s.z - s.y_cmd),
            max_command_lag_m: max_abs(samples, |s| s.y_r - s.y_cmd),
            max_depth_error_second_half_m: {
                let half = 0.5 * samples.last().map_or(0.0, |s| s.t);
                samples.iter().filter(|s| s.t >= half).map(|s| (s.z - s.y_cmd).abs()).fold(0.0, f64::max)
            },
        })
    }
}

/// Metrics of the foils and the adaptive laws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CombinedMetrics {
    /// Smallest St of either foil over the run.
    pub strouhal_min: f64,
    /// Largest St of either foil over the run.
    pub strouhal_max: f64,
    /// Cycles on which a limit clipped the request.
    pub clip_count: usize,
    /// Largest |estimate| of any adapted parameter (eta^, F^_d, rho^).
    pub estimate_max_abs: f64,
    /// Flap cycles run.
    pub cycles: usize,
    /// Integral of St_1² + St_2² over the run (s): an energy proxy of the foils.
    pub strouhal_effort_s: f64,
    /// Mean theta~(k) at the cycle instants k T_p over the last 10 s (deg): what the
    /// one-step-ahead law regulates (the continuous mean also carries the flap ripple).
    pub steady_pitch_offset_sampled_deg: Option<f64>,
    /// Mean |one-step prediction error| over the first quarter of the cycles (rad).
    pub prediction_error_first_quarter_rad: Option<f64>,
    /// Mean |one-step prediction error| over the last quarter of the cycles (rad).
    pub prediction_error_last_quarter_rad: Option<f64>,
}

impl CombinedMetrics {
    /// From the samples, the per-cycle log, and the loop's counters.
    pub fn new(samples: &[Sample], cycles: &[CycleLog], clip_count: usize, estimate_max_abs: f64) -> Self {
        let st = samples.iter().flat_map(|s| s.st);
        let (lo, hi) = st.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let errors: Vec<f64> = cycles.iter().filter_map(|c| c.prediction_error.map(f64::abs)).collect();
        let quarter = errors.len() / 4;
        let t_end = samples.last().map_or(0.0, |s| s.t);
        let tail: Vec<f64> = cycles.iter().filter(|c| c.t >= t_end - STEADY_WINDOW_S).map(|c| c.theta_err).collect();
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        Self {
            strouhal_min: lo,
            strouhal_max: hi,
            clip_count,
            estimate_max_abs,
            cycles: cycles.len(),
            strouhal_effort_s: integral(samples, |s| s.st[0] * s.st[0] + s.st[1] * s.st[1]),
            steady_pitch_offset_sampled_deg: mean(&tail).map(f64::to_degrees),
            prediction_error_first_quarter_rad: mean(&errors[..quarter]),
            prediction_error_last_quarter_rad: mean(&errors[errors.len() - quarter..]),
        }
    }
}

/// Trapezoidal integral of `f` over the samples.
fn integral(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    samples.windows(2).map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * (w[1].t - w[0].t)).sum()
}

fn max_abs(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max)
}

impl Summary {
    /// Computes the metrics from samples of a run towards `target_depth`.
    pub fn from_samples(samples: &[Sample], target_depth: f64, stats: StepStats) -> Self {
        let last = samples.last().copied().unwrap_or_default();
        let band = SETTLING_BAND * target_depth.abs();
        let settling_time_s = match samples.iter().rposition(|s| (s.z - target_depth).abs() > band) {
            None => Some(samples.first().map_or(0.0, |s| s.t)),
            Some(i) if i + 1 < samples.len() => Some(samples[i + 1].t),
            Some(_) => None,
        };
        // The steady window and the second half are suffixes of the time-ordered samples.
        let tail = &samples[samples.partition_point(|s| s.t < last.t - STEADY_WINDOW_S)..];
        let (lo, hi) = tail.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| (lo.min(s.z), hi.max(s.z)));
        let max_pitch_rad = max_abs(samples, |s| s.theta);
        let second_half = &samples[samples.partition_point(|s| s.t < 0.5 * last.t)..];
        let rms = |f: &dyn Fn(&Sample) -> f64| {
            if second_half.is_empty() {
                0.0
            } else {
                (second_half.iter().map(|s| f(s).powi(2)).sum::<f64>() / second_half.len() as f64).sqrt()
            }
        };
        let max_camber_m = max_abs(samples, |s| s.delta);
        Self {
            max_depth_error_m: max_abs(samples, |s| s.z - s.y_r),
            max_output_error_m: max_abs(samples, |s| s.z_a - s.y_r),
            max_camber_m,
            max_camber_mm: max_camber_m * 1e3,
            max_pitch_deg: max_pitch_rad.to_degrees(),
            max_pitch_rad,
            settling_time_s,
            final_depth_m: last.z,
            steady_depth_oscillation_pp_m: if tail.is_empty() { 0.0 } else { hi - lo },
            steady_pitch_amplitude_deg: tail.iter().map(|s| s.theta.abs()).fold(0.0, f64::max).to_degrees(),
            steady_pitch_offset_deg: if tail.is_empty() {
                0.0
            } else {
                (tail.iter().map(|s| s.theta - s.theta_star).sum::<f64>() / tail.len() as f64).to_degrees()
            },
            pitch_rms_after_deg: rms(&|s| s.theta - s.theta_star).to_degrees(),
            depth_rms_after_m: rms(&|s| s.z - s.y_r),
            camber_effort_m2_s: integral(samples, |s| s.delta * s.delta),
            target_depth_m: target_depth,
            duration_s: last.t,
            rhs_evals: stats.rhs_evals,
            steps_accepted: stats.accepted,
            steps_rejected: stats.rejected,
            combined: None,
            actuators: None,
            vehicle_computer: None,
        }
    }

    /// The physical metrics of the paper-scenario report, in order.
    pub const REPORT_METRICS: [&'static str; 9] = [
        "max_depth_error_m",
        "max_output_error_m",
        "max_camber_m",
        "max_pitch_deg",
        "max_pitch_rad",
        "settling_time_s",
        "final_depth_m",
        "steady_depth_oscillation_pp_m",
        "steady_pitch_amplitude_deg",
    ];

    /// Every scalar metric of a run, as `summary.json` names them, in its order.
    pub const METRICS: [&'static str; 19] = [
        "max_depth_error_m",
        "max_output_error_m",
        "max_camber_m",
        "max_camber_mm",
        "max_pitch_deg",
        "max_pitch_rad",
        "settling_time_s",
        "final_depth_m",
        "steady_depth_oscillation_pp_m",
        "steady_pitch_amplitude_deg",
        "steady_pitch_offset_deg",
        "pitch_rms_after_deg",
        "depth_rms_after_m",
        "camber_effort_m2_s",
        "target_depth_m",
        "duration_s",
        "rhs_evals",
        "steps_accepted",
        "steps_rejected",
    ];

    /// The metrics of the foils and adaptive laws (combined controller).
    pub const COMBINED_METRICS: [&'static str; 9] = [
        "strouhal_min",
        "strouhal_max",
        "clip_count",
        "estimate_max_abs",
        "cycles",
        "strouhal_effort_s",
        "steady_pitch_offset_sampled_deg",
        "prediction_error_first_quarter_rad",
        "prediction_error_last_quarter_rad",
    ];

    /// The actuator metrics (present when a limit is set).
    pub const ACTUATOR_METRICS: [&'static str; 10] = [
        "camber_max_m",
        "camber_rate_max_m_s",
        "camber_limit_fraction",
        "camber_limit_entries",
        "foil_limit_fraction",
        "foil_limit_entries",
        "max_camber_command_m",
        "max_depth_error_to_command_m",
        "max_command_lag_m",
        "max_depth_error_second_half_m",
    ];

    /// The metric columns of a sweep: every metric of `summary.json`, the combined ones
    /// when `combined`.
    pub fn metric_names(combined: bool) -> Vec<&'static str> {
        let mut out = Self::METRICS.to_vec();
        if combined {
            out.extend(Self::COMBINED_METRICS);
        }
        out.extend(Self::ACTUATOR_METRICS);
        out
    }

    /// The values of `names` (None when a metric is undefined or absent from this run).
    pub fn values(&self, names: &[&str]) -> Vec<Option<f64>> {
        let v = serde_json::to_value(self).unwrap_or_default();
        names
            .iter()
            .map(|n| match v.get(*n) {
                Some(serde_json::Value::Number(x)) => x.as_f64(),
                Some(serde_json::Value::Bool(b)) => Some(f64::from(u8::from(*b))),
                _ => None,
            })
            .collect()
    }

    /// `(key, value)` pairs of the report's metrics, in [`Summary::REPORT_METRICS`] order.
    pub fn metrics(&self) -> Vec<(&'static str, Option<f64>)> {
        Self::REPORT_METRICS.iter().copied().zip(self.values(&Self::REPORT_METRICS)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The metric lists name exactly the keys `summary.json` has.
    #[test]
    fn metric_lists_match_the_serialised_summary() {
        let stats = StepStats::default();
        let samples = [Sample { t: 0.0, ..Sample::default() }, Sample { t: 1.0, z: 1.0, ..Sample::default() }];
        let mut s = Summary::from_samples(&samples, 1.0, stats);
        let keys = |s: &Summary| -> Vec<String> {
            serde_json::to_value(s).unwrap().as_object().unwrap().keys().cloned().collect()
        };
        let sorted = |v: &[&str]| -> Vec<String> {
            let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
            v.sort();
            v
        };
        assert_eq!(keys(&s), sorted(&Summary::METRICS));
        s.combined = Some(CombinedMetrics::new(&samples, &[], 0, 0.0));
        let camber = CamberActuator::new(Some(0.01), None, None).unwrap();
        s.actuators = ActuatorMetrics::new(&samples, &[], &camber);
        assert_eq!(keys(&s), sorted(&Summary::metric_names(true)));
    }
}
