//! `timeseries.csv`: one row per output sample, columns named with their units.

use crate::sim::Sample;

/// Column headers, in order.
pub const COLUMNS: [&str; 18] = [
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
    "xi1_err_m",
    "z_err_m",
    "s_m_s2",
    "b_star",
    "f_d_n",
    "m_d_nm",
    "zdot_f_m_s",
    "depth_err_to_target_m",
];

fn row(s: &Sample, target: f64) -> [f64; 18] {
    [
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
        s.z_a - s.y_r,
        s.z - s.y_r,
        s.s,
        s.b_star,
        s.f_d,
        s.m_d,
        s.zdot_f,
        s.z - target,
    ]
}

/// The CSV text of a run (shortest round-trip float formatting, so it is reproducible).
pub fn to_csv(samples: &[Sample], target_depth: f64) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(samples.len() * 200));
    w.write_record(COLUMNS)?;
    let mut fields: Vec<String> = Vec::with_capacity(COLUMNS.len());
    for s in samples {
        fields.clear();
        fields.extend(row(s, target_depth).iter().map(|v| v.to_string()));
        w.write_record(&fields)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}
