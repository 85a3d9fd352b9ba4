//! `timeseries.csv`: one row per output sample, columns named with their units, the depth
//! law's own outputs (e.g. S and b*(x) of Eq. 50 and 56) named by the law; `cycles.csv`:
//! one row per flap cycle, with the pitch law's estimate (rho^ of Eq. 37) named by the law.

use crate::control::{Diagnostic, MAX_DIAGNOSTICS};
use crate::sim::CycleLog;
use crate::sim::Sample;

/// The columns before the depth law's diagnostics, in order.
pub const LEADING: [&str; 15] = [
    "t_s",
    "z_m",
    "w_m_s",
    "q_rad_s",
    "theta_rad",
    "theta_deg",
    "z_a_m",
    "y_r_m",
    "delta_m",
    "delta_mm",
    "delta_cmd_m",
    "camber_at_limit",
    "y_cmd_m",
    "xi1_err_m",
    "z_err_m",
];

/// The columns after the depth law's diagnostics, in order.
pub const TRAILING: [&str; 12] = [
    "f_d_n",
    "m_d_nm",
    "zdot_f_m_s",
    "depth_err_to_target_m",
    "f_p_n",
    "m_p_nm",
    "st1_1",
    "st2_1",
    "a1_m",
    "a2_m",
    "theta_star_rad",
    "theta_err_rad",
];

/// The column headers of a run whose depth law reports `diagnostics`: [`LEADING`], one
/// column per diagnostic (named by it), [`TRAILING`].
pub fn columns(diagnostics: &[Diagnostic]) -> Vec<&'static str> {
    LEADING.iter().copied().chain(diagnostics.iter().map(|d| d.name)).chain(TRAILING).collect()
}

/// One sample's values in [`columns`] order, as `timeseries.csv` holds them, for a law with
/// `diagnostics` named outputs (`target` is the target depth, for `depth_err_to_target_m`).
pub fn row(s: &Sample, diagnostics: usize, target: f64) -> Vec<f64> {
    let leading = [
        s.t,
        s.z,
        s.w,
        s.q,
        s.theta,
        s.theta.to_degrees(),
        s.z_a,
        s.y_r,
        s.delta,
        s.delta * 1e3,
        s.delta_cmd,
        f64::from(u8::from(s.camber_at_limit)),
        s.y_cmd,
        s.z_a - s.y_r,
        s.z - s.y_r,
    ];
    let trailing = [
        s.f_d,
        s.m_d,
        s.zdot_f,
        s.z - target,
        s.f_p,
        s.m_p,
        s.st[0],
        s.st[1],
        s.tip[0],
        s.tip[1],
        s.theta_star,
        s.theta - s.theta_star,
    ];
    let n = diagnostics.min(MAX_DIAGNOSTICS);
    leading.into_iter().chain(s.diagnostics[..n].iter().copied()).chain(trailing).collect()
}

/// A float in its shortest round-trip form, in exponent notation when that is shorter
/// (`1.4841264342717474e-9`, not `0.0000000014841264342717474`).
pub fn shortest(v: f64) -> String {
    let plain = v.to_string();
    let exp = format!("{v:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// The CSV text of a run whose depth law reports `diagnostics` (shortest round-trip float
/// formatting, so it is reproducible).
pub fn to_csv(samples: &[Sample], diagnostics: &[Diagnostic], target_depth: f64) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(samples.len() * 200));
    let header = columns(diagnostics);
    w.write_record(&header)?;
    let mut fields: Vec<String> = Vec::with_capacity(header.len());
    for s in samples {
        fields.clear();
        fields.extend(row(s, diagnostics.len(), target_depth).iter().map(|v| shortest(*v)));
        w.write_record(&fields)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// The columns of `cycles.csv` before the pitch law's estimate, in order.
pub const CYCLE_COLUMNS: [&str; 11] = [
    "k",
    "t_s",
    "theta_err_rad",
    "st1_1",
    "st2_1",
    "a1_m",
    "a2_m",
    "st1_requested",
    "st2_requested",
    "clipped",
    "prediction_error_rad",
];

/// `cycles.csv`: one row per flap cycle with the foil commands, the one-step prediction
/// error (empty when k = 0) and the pitch law's `estimates` (one column each, named by it).
pub fn cycles_csv(cycles: &[CycleLog], estimates: &[Diagnostic]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = CYCLE_COLUMNS.map(String::from).to_vec();
    let n = estimates.len().min(crate::control::MAX_ESTIMATES);
    header.extend(estimates[..n].iter().map(|d| d.name.to_string()));
    w.write_record(&header)?;
    for c in cycles {
        let mut rec = vec![
            c.k.to_string(),
            shortest(c.t),
            shortest(c.theta_err),
            shortest(c.st[0]),
            shortest(c.st[1]),
            shortest(c.tip[0]),
            shortest(c.tip[1]),
            shortest(c.st_requested[0]),
            shortest(c.st_requested[1]),
            u8::from(c.clipped).to_string(),
            c.prediction_error.map(shortest).unwrap_or_default(),
        ];
        rec.extend(c.estimate[..n].iter().map(|v| shortest(*v)));
        w.write_record(&rec)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// The columns of `ticks.csv`, one row per control tick of a sampled-data run: what the
/// vehicle computer read, was told and commanded, and the truth beside its estimate. It is
/// also the recorded stream the C interface's replay takes (docs/autopilot.md).
pub const TICK_COLUMNS: [&str; 23] = [
    "t_s",
    "depth_m",
    "pitch_rad",
    "pitch_rate_rad_s",
    "heave_velocity_m_s",
    "fresh",
    "applied_camber_m",
    "y_r_m",
    "y_r_d1_m_s",
    "y_r_d2_m_s2",
    "y_r_d3_m_s3",
    "foil_force_n",
    "foil_moment_n_m",
    "fault",
    "camber_command_m",
    "est_z_m",
    "est_w_m_s",
    "est_q_rad_s",
    "est_theta_rad",
    "true_z_m",
    "true_w_m_s",
    "true_q_rad_s",
    "true_theta_rad",
];

/// `ticks.csv` ([`TICK_COLUMNS`]), numbers in their shortest round-trip form.
pub fn ticks_csv(ticks: &[crate::sim::sampled::TickRecord]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(TICK_COLUMNS)?;
    for k in ticks {
        let m = &k.measurement;
        let mut rec: Vec<String> =
            [k.t, m.depth_m, m.pitch_rad, m.pitch_rate_rad_s, m.heave_velocity_m_s].into_iter().map(shortest).collect();
        rec.push(m.fresh.to_string());
        rec.extend([k.applied_camber_m].into_iter().chain(k.reference).chain(k.foil).map(shortest));
        rec.push(k.fault.to_string());
        rec.extend([k.camber_command_m].into_iter().chain(k.estimate.x).chain(k.truth).map(shortest));
        w.write_record(&rec)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

#[cfg(test)]
mod tests {
    use super::shortest;

    #[test]
    fn floats_are_written_short_and_round_trip() {
        for v in [0.0, -0.0, 1.0, 0.01, 40.0, -1.4841264342717474e-9, 123456789.5, 1e300, f64::MIN_POSITIVE] {
            let s = shortest(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v}: {s}");
        }
        assert_eq!(shortest(-1.4841264342717474e-9), "-1.4841264342717474e-9");
        assert_eq!(shortest(0.01), "0.01");
    }
}
