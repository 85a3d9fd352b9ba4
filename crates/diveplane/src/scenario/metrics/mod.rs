//! The metrics of `summary.json`, named as the paper names them:
//! z_em (max depth error), xi_1m (max output error), delta_m (max camber), peak pitch,
//! settling time, final depth and steady depth oscillation.

use crate::sim::{CycleLog, Sample, StepStats};

mod stream;
use crate::vehicle::CamberActuator;
use serde::Serialize;
pub use stream::SampleMetrics;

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
        SampleMetrics::of(samples, 0.0).vehicle_computer(ticks, cycles, setup, camber_max)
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
        SampleMetrics::of(samples, 0.0).actuators(cycles, camber)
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
        SampleMetrics::of(samples, 0.0).combined(cycles, clip_count, estimate_max_abs)
    }
}

impl Summary {
    /// Computes the metrics from samples of a run towards `target_depth`.
    pub fn from_samples(samples: &[Sample], target_depth: f64, stats: StepStats) -> Self {
        SampleMetrics::of(samples, target_depth).summary(stats)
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
