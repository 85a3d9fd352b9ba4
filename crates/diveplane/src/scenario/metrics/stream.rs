//! The sample-based metrics of a run in one pass over its samples, in time order: a sweep
//! feeds them as the loop produces them and keeps no samples, and a run uses the same
//! arithmetic on the samples it keeps (so both give the same bits).

use super::{ActuatorMetrics, CombinedMetrics, Summary, VehicleComputerMetrics, SETTLING_BAND, STEADY_WINDOW_S};
use crate::sim::sampled::TickRecord;
use crate::sim::{CycleLog, Sample, StepStats};
use crate::vehicle::CamberActuator;

/// Float sums start at -0.0, as `Iterator::sum` does, so that an empty or all-zero sum keeps
/// the sign the slice-based metrics gave it.
const SUM_START: f64 = -0.0;

/// Running metrics of the samples fed so far; see the module doc.
#[derive(Clone, Debug)]
pub struct SampleMetrics {
    target: f64,
    band: f64,
    /// Samples at or after these times are in the steady window and the second half.
    steady_from: f64,
    half_from: f64,
    count: usize,
    first_t: f64,
    second_t: Option<f64>,
    /// The latest sample's time, depth, delta², St_1² + St_2² and limit flag.
    last_t: f64,
    last_z: f64,
    last_delta_sq: f64,
    last_st_sq: f64,
    last_at_limit: bool,
    max_depth_error: f64,
    max_output_error: f64,
    max_camber: f64,
    max_pitch: f64,
    /// The settling time so far, and whether the latest sample was outside the band.
    settling: Option<f64>,
    ever_outside: bool,
    last_outside: bool,
    steady_lo: f64,
    steady_hi: f64,
    steady_pitch_max: f64,
    steady_offset_sum: f64,
    steady_count: usize,
    half_pitch_sq: f64,
    half_depth_sq: f64,
    half_count: usize,
    camber_effort: f64,
    strouhal_effort: f64,
    st_lo: f64,
    st_hi: f64,
    limit_hits: usize,
    limit_entries: usize,
    max_camber_command: f64,
    max_error_to_command: f64,
    max_command_lag: f64,
    max_error_to_command_half: f64,
}

impl SampleMetrics {
    /// Metrics towards `target_depth` (m) of a run whose last sample is at `t_last` (s): the
    /// steady window and the second half are measured back from it.
    pub fn new(target_depth: f64, t_last: f64) -> Self {
        Self {
            target: target_depth,
            band: SETTLING_BAND * target_depth.abs(),
            steady_from: t_last - STEADY_WINDOW_S,
            half_from: 0.5 * t_last,
            count: 0,
            first_t: 0.0,
            second_t: None,
            last_t: 0.0,
            last_z: 0.0,
            last_delta_sq: 0.0,
            last_st_sq: 0.0,
            last_at_limit: false,
            max_depth_error: 0.0,
            max_output_error: 0.0,
            max_camber: 0.0,
            max_pitch: 0.0,
            settling: None,
            ever_outside: false,
            last_outside: false,
            steady_lo: f64::INFINITY,
            steady_hi: f64::NEG_INFINITY,
            steady_pitch_max: 0.0,
            steady_offset_sum: SUM_START,
            steady_count: 0,
            half_pitch_sq: SUM_START,
            half_depth_sq: SUM_START,
            half_count: 0,
            camber_effort: SUM_START,
            strouhal_effort: SUM_START,
            st_lo: f64::INFINITY,
            st_hi: f64::NEG_INFINITY,
            limit_hits: 0,
            limit_entries: 0,
            max_camber_command: 0.0,
            max_error_to_command: 0.0,
            max_command_lag: 0.0,
            max_error_to_command_half: 0.0,
        }
    }

    /// The metrics of `samples` (time-ordered), towards `target_depth`.
    pub fn of(samples: &[Sample], target_depth: f64) -> Self {
        let mut m = Self::new(target_depth, samples.last().map_or(0.0, |s| s.t));
        samples.iter().for_each(|s| m.push(s));
        m
    }

    /// Adds the next sample.
    pub fn push(&mut self, s: &Sample) {
        let first = self.count == 0;
        match self.count {
            0 => self.first_t = s.t,
            1 => self.second_t = Some(s.t),
            _ => {}
        }
        self.count += 1;
        let max_abs = |m: &mut f64, v: f64| *m = m.max(v.abs());
        max_abs(&mut self.max_depth_error, s.z - s.y_r);
        max_abs(&mut self.max_output_error, s.z_a - s.y_r);
        max_abs(&mut self.max_camber, s.delta);
        max_abs(&mut self.max_pitch, s.theta);
        max_abs(&mut self.max_camber_command, s.delta_cmd);
        max_abs(&mut self.max_error_to_command, s.z - s.y_cmd);
        max_abs(&mut self.max_command_lag, s.y_r - s.y_cmd);
        // The settling time is the sample after the last one outside the band.
        if self.last_outside {
            self.settling = Some(s.t);
        }
        self.last_outside = (s.z - self.target).abs() > self.band;
        if self.last_outside {
            self.ever_outside = true;
            self.settling = None;
        }
        if s.t >= self.steady_from {
            self.steady_lo = self.steady_lo.min(s.z);
            self.steady_hi = self.steady_hi.max(s.z);
            max_abs(&mut self.steady_pitch_max, s.theta);
            self.steady_offset_sum += s.theta - s.theta_star;
            self.steady_count += 1;
        }
        if s.t >= self.half_from {
            self.half_pitch_sq += (s.theta - s.theta_star).powi(2);
            self.half_depth_sq += (s.z - s.y_r).powi(2);
            self.half_count += 1;
            max_abs(&mut self.max_error_to_command_half, s.z - s.y_cmd);
        }
        for v in s.st {
            (self.st_lo, self.st_hi) = (self.st_lo.min(v), self.st_hi.max(v));
        }
        let delta_sq = s.delta * s.delta;
        let st_sq = s.st[0] * s.st[0] + s.st[1] * s.st[1];
        if !first {
            let dt = s.t - self.last_t;
            self.camber_effort += 0.5 * (self.last_delta_sq + delta_sq) * dt;
            self.strouhal_effort += 0.5 * (self.last_st_sq + st_sq) * dt;
        }
        self.limit_hits += usize::from(s.camber_at_limit);
        self.limit_entries += usize::from(s.camber_at_limit && (first || !self.last_at_limit));
        (self.last_t, self.last_z, self.last_delta_sq, self.last_st_sq) = (s.t, s.z, delta_sq, st_sq);
        self.last_at_limit = s.camber_at_limit;
    }

    /// The summary of the samples fed, with the integrator's counters.
    pub fn summary(&self, stats: StepStats) -> Summary {
        let settling_time_s = if self.ever_outside { self.settling } else { Some(self.first_t) };
        let mean_sq = |sum: f64| if self.half_count == 0 { 0.0 } else { (sum / self.half_count as f64).sqrt() };
        let steady = self.steady_count > 0;
        Summary {
            max_depth_error_m: self.max_depth_error,
            max_output_error_m: self.max_output_error,
            max_camber_m: self.max_camber,
            max_camber_mm: self.max_camber * 1e3,
            max_pitch_deg: self.max_pitch.to_degrees(),
            max_pitch_rad: self.max_pitch,
            settling_time_s,
            final_depth_m: self.last_z,
            steady_depth_oscillation_pp_m: if steady { self.steady_hi - self.steady_lo } else { 0.0 },
            steady_pitch_amplitude_deg: self.steady_pitch_max.to_degrees(),
            steady_pitch_offset_deg: if steady {
                (self.steady_offset_sum / self.steady_count as f64).to_degrees()
            } else {
                0.0
            },
            pitch_rms_after_deg: mean_sq(self.half_pitch_sq).to_degrees(),
            depth_rms_after_m: mean_sq(self.half_depth_sq),
            camber_effort_m2_s: self.camber_effort,
            target_depth_m: self.target,
            duration_s: self.last_t,
            rhs_evals: stats.rhs_evals,
            steps_accepted: stats.accepted,
            steps_rejected: stats.rejected,
            combined: None,
            actuators: None,
            vehicle_computer: None,
        }
    }

    /// The actuator metrics, with the flap cycles; None when neither the camber nor the foils
    /// have limits that could bind (so the paper's unlimited runs keep their summary).
    pub fn actuators(&self, cycles: &[CycleLog], camber: &CamberActuator) -> Option<ActuatorMetrics> {
        if !camber.is_limited() {
            return None;
        }
        let (foil_hits, foil_entered) = super::entries(cycles.iter().map(|c| c.clipped));
        let has_cycles = !cycles.is_empty();
        let n = self.count;
        Some(ActuatorMetrics {
            camber_max_m: camber.max().is_finite().then(|| camber.max()),
            camber_rate_max_m_s: camber.rate_max().is_finite().then(|| camber.rate_max()),
            camber_limit_fraction: if n == 0 { 0.0 } else { self.limit_hits as f64 / n as f64 },
            camber_limit_entries: self.limit_entries.min(n),
            foil_limit_fraction: has_cycles.then(|| foil_hits as f64 / cycles.len() as f64),
            foil_limit_entries: has_cycles.then_some(foil_entered),
            max_camber_command_m: self.max_camber_command,
            max_depth_error_to_command_m: self.max_error_to_command,
            max_command_lag_m: self.max_command_lag,
            max_depth_error_second_half_m: self.max_error_to_command_half,
        })
    }

    /// The foils' and adaptive laws' metrics, with the cycle log and the loop's counters.
    pub fn combined(&self, cycles: &[CycleLog], clip_count: usize, estimate_max_abs: f64) -> CombinedMetrics {
        let errors: Vec<f64> = cycles.iter().filter_map(|c| c.prediction_error.map(f64::abs)).collect();
        let quarter = errors.len() / 4;
        let t_end = self.last_t;
        let tail: Vec<f64> = cycles.iter().filter(|c| c.t >= t_end - STEADY_WINDOW_S).map(|c| c.theta_err).collect();
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        CombinedMetrics {
            strouhal_min: self.st_lo,
            strouhal_max: self.st_hi,
            clip_count,
            estimate_max_abs,
            cycles: cycles.len(),
            strouhal_effort_s: self.strouhal_effort,
            steady_pitch_offset_sampled_deg: mean(&tail).map(f64::to_degrees),
            prediction_error_first_quarter_rad: mean(&errors[..quarter]),
            prediction_error_last_quarter_rad: mean(&errors[errors.len() - quarter..]),
        }
    }

    /// The vehicle-computer metrics of a sampled run, from its ticks and flap cycles; `setup`
    /// is (period s, delay in periods, sensor suite, estimator).
    pub fn vehicle_computer(
        &self,
        ticks: &[TickRecord],
        cycles: &[CycleLog],
        setup: (f64, usize, &str, &str),
        camber_max: f64,
    ) -> VehicleComputerMetrics {
        let (period, delay, sensors, estimator) = setup;
        let n = ticks.len().max(1) as f64;
        let commands = ticks.iter().map(|t| t.camber_command_m);
        let camber_rms_m = (commands.clone().map(|c| c * c).sum::<f64>() / n).sqrt();
        let camber_total_variation_m =
            ticks.windows(2).map(|w| (w[1].camber_command_m - w[0].camber_command_m).abs()).sum();
        let camber_command_peak_m = commands.clone().fold(0.0f64, |m, c| m.max(c.abs()));
        let past = commands.filter(|c| c.abs() > camber_max).count();
        let sample_dt = self.second_t.map_or(0.0, |t| t - self.first_t);
        let cycle_period = if cycles.len() > 1 { cycles[1].t - cycles[0].t } else { 0.0 };
        let clipped = cycles.iter().filter(|c| c.clipped).count();
        let rms = |i: usize| (ticks.iter().map(|t| (t.estimate.x[i] - t.truth[i]).powi(2)).sum::<f64>() / n).sqrt();
        VehicleComputerMetrics {
            control_period_s: period,
            control_delay_samples: delay,
            sensors: sensors.to_string(),
            estimator: estimator.to_string(),
            camber_rms_m,
            camber_total_variation_m,
            camber_command_peak_m,
            time_commanded_past_camber_limit_s: past as f64 * period,
            time_at_camber_limit_s: self.limit_hits as f64 * sample_dt,
            time_at_foil_limit_s: clipped as f64 * cycle_period,
            estimation_rms_z_m: rms(0),
            estimation_rms_w_m_s: rms(1),
            estimation_rms_q_rad_s: rms(2),
            estimation_rms_theta_rad: rms(3),
            faulted_ticks: ticks.iter().filter(|t| t.fault != 0).count(),
        }
    }
}
