//! `timeseries.csv`: one row per output sample, columns named with their units.

use crate::sim::CycleLog;
use crate::sim::Sample;

/// Column headers, in order.
pub const COLUMNS: [&str; 29] = [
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
    "s_sliding",
    "b_star_m_s3_per_m",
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

/// One sample's values in [`COLUMNS`] order, as `timeseries.csv` holds them (`target` is
/// the target depth, for `depth_err_to_target_m`).
pub fn row(s: &Sample, target: f64) -> [f64; 29] {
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
        s.delta_cmd,
        f64::from(u8::from(s.camber_at_limit)),
        s.y_cmd,
        s.z_a - s.y_r,
        s.z - s.y_r,
        s.s,
        s.b_star,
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
    ]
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

/// The CSV text of a run (shortest round-trip float formatting, so it is reproducible).
pub fn to_csv(samples: &[Sample], target_depth: f64) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(samples.len() * 200));
    w.write_record(COLUMNS)?;
    let mut fields: Vec<String> = Vec::with_capacity(COLUMNS.len());
    for s in samples {
        fields.clear();
        fields.extend(row(s, target_depth).iter().map(|v| shortest(*v)));
        w.write_record(&fields)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// `cycles.csv`: one row per flap cycle with the foil commands, the estimate rho^ and the
/// one-step prediction error (empty when k = 0).
pub fn cycles_csv(cycles: &[CycleLog]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header =
        vec!["k", "t_s", "theta_err_rad", "st1_1", "st2_1", "a1_m", "a2_m", "clipped", "prediction_error_rad"]
            .into_iter()
            .map(String::from)
            .collect::<Vec<_>>();
    header.extend(
        ["v0", "v1", "v2", "beta0_1", "beta0_2", "beta1_1", "beta1_2", "beta2_1", "beta2_2"]
            .map(|n| format!("rho_{n}")),
    );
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
            u8::from(c.clipped).to_string(),
            c.prediction_error.map(shortest).unwrap_or_default(),
        ];
        rec.extend(c.estimate.iter().map(|v| shortest(*v)));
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
