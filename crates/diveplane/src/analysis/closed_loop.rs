//! Closed-loop analysis of a linear depth law on the plant's linear model: the loop
//! transfer L(s) broken at the camber input, its Bode response, gain and phase margins with
//! their crossover frequencies, and the sensitivity peak Ms = max |1/(1 + L)|.
//!
//! The loop is `x' = A x + b u`, the law `xc' = Ac xc + Bc x`, `u = Cc xc + Dc x` (reference
//! zero: the operating point). Broken at u, `L(s) = -(Cc (sI - Ac)^-1 Bc + Dc)(sI - A)^-1 b`,
//! so that closing it (`u_in = u_out`) is `1 + L = 0`, the convention of python-control.

use super::LinearAnalysis;
use crate::control::lqr::LqiDepth;
use crate::control::pid::{CascadedPid, DepthPid};
use crate::control::DepthLaw;
use crate::scenario::ScenarioDepthLaw;
use nalgebra::{Complex, DMatrix, DVector};

/// L(s) as a state-space system `(A, B, C, D)` with one input and one output.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoopModel {
    /// The law's name.
    pub law: String,
    /// The states: the plant's (z, w, q, theta), then the law's.
    pub states: Vec<String>,
    /// A of L (rows).
    pub a: Vec<Vec<f64>>,
    /// B of L (column, as a list).
    pub b: Vec<f64>,
    /// C of L (row).
    pub c: Vec<f64>,
    /// D of L.
    pub d: f64,
}

/// Margins of L, as python-control's `margin` reports them: the gain margin nearest 1 (in
/// log) over the phase crossovers, the phase margin smallest in magnitude over the gain
/// crossovers.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Margins {
    /// Gain margin 1/|L| at the phase crossover (infinite: L never crosses the negative real axis).
    pub gain_margin: f64,
    /// The phase crossover (rad/s); NaN without one.
    pub phase_crossover_rad_s: f64,
    /// Phase margin (deg), in [-180, 180): `mod(arg L, 360) - 180` at the gain crossover.
    pub phase_margin_deg: f64,
    /// The gain crossover |L| = 1 (rad/s); NaN without one.
    pub gain_crossover_rad_s: f64,
    /// The sensitivity peak max |1/(1 + L(jw))|.
    pub sensitivity_peak: f64,
    /// Where it is (rad/s); infinite when the supremum is |S(j inf)| (an LQ loop: |S| <= 1).
    pub sensitivity_peak_rad_s: f64,
    /// Whether the closed loop `A - B C` (with D = 0) has every eigenvalue in the open left half-plane.
    pub closed_loop_stable: bool,
    /// The largest real part of the closed loop's eigenvalues (1/s).
    pub closed_loop_max_real: f64,
}

/// Why a law has no closed-loop analysis.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClosedLoopError {
    /// The law is not one with a linear form.
    #[error("the depth law `{law}` has no linear form about the operating point (closed-loop analysis covers pid, cascaded_pid and lqi)")]
    NotLinear {
        /// The law's name.
        law: String,
    },
    /// The loop's response could not be evaluated.
    #[error("L(jw) is singular at w = {w} rad/s (a pole on the imaginary axis)")]
    Singular {
        /// The frequency.
        w: f64,
    },
}

/// The law as `(Ac, Bc, Cc, Dc)` on the plant state, with its states' names.
type LawForm = (DMatrix<f64>, DMatrix<f64>, DVector<f64>, DVector<f64>, Vec<&'static str>);

fn law_form(law: &ScenarioDepthLaw) -> Result<LawForm, ClosedLoopError> {
    if let Some(pid) = law.downcast_ref::<DepthPid>() {
        // xc = (∫e, e_f), e = z: u = -(kp e + ki ∫e + kd (e - e_f)/tau + kq q + ktheta theta).
        let g = pid.gains();
        let ac = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -1.0 / g.tau_d]);
        let bc = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 1.0 / g.tau_d, 0.0, 0.0, 0.0]);
        let cc = DVector::from_column_slice(&[-g.ki, g.kd / g.tau_d]);
        let dc = DVector::from_column_slice(&[-(g.kp + g.kd / g.tau_d), 0.0, -g.kq, -g.ktheta]);
        return Ok((ac, bc, cc, dc, vec!["pid_depth_error_integral", "pid_depth_error_filtered"]));
    }
    if let Some(lqi) = law.downcast_ref::<LqiDepth>() {
        // xc = ∫e: u = -K (z, w, q, theta, ∫e).
        let k = lqi.gain();
        let ac = DMatrix::zeros(1, 1);
        let bc = DMatrix::from_row_slice(1, 4, &[1.0, 0.0, 0.0, 0.0]);
        let cc = DVector::from_column_slice(&[-k[4]]);
        let dc = DVector::from_column_slice(&[-k[0], -k[1], -k[2], -k[3]]);
        return Ok((ac, bc, cc, dc, vec!["lqi_depth_error_integral"]));
    }
    if let Some(c) = law.downcast_ref::<CascadedPid>() {
        // Inside theta_max: theta_ref = kpz e + kiz ∫e, u = -(kpt (theta - theta_ref) + kdt q + kw w).
        let g = c.gains();
        let ac = DMatrix::zeros(1, 1);
        let bc = DMatrix::from_row_slice(1, 4, &[1.0, 0.0, 0.0, 0.0]);
        let cc = DVector::from_column_slice(&[g.kpt * g.kiz]);
        let dc = DVector::from_column_slice(&[g.kpt * g.kpz, -g.kw, -g.kdt, -g.kpt]);
        return Ok((ac, bc, cc, dc, vec!["cascaded_depth_error_integral"]));
    }
    Err(ClosedLoopError::NotLinear { law: law.name().to_string() })
}

/// L(s) of `law` on the plant whose linear model is `plant`.
pub fn loop_model(plant: &LinearAnalysis, law: &ScenarioDepthLaw) -> Result<LoopModel, ClosedLoopError> {
    let (ac, bc, cc, dc, names) = law_form(law)?;
    let nc = ac.nrows();
    let n = 4 + nc;
    let mut a = DMatrix::<f64>::zeros(n, n);
    for i in 0..4 {
        for j in 0..4 {
            a[(i, j)] = plant.a[(i, j)];
        }
    }
    for i in 0..nc {
        for j in 0..4 {
            a[(4 + i, j)] = bc[(i, j)];
        }
        for j in 0..nc {
            a[(4 + i, 4 + j)] = ac[(i, j)];
        }
    }
    let mut b = vec![0.0; n];
    b[..4].copy_from_slice(plant.b.as_slice());
    // The output is minus the law's command.
    let c: Vec<f64> = dc.iter().chain(cc.iter()).map(|v| -v).collect();
    let mut states: Vec<String> = crate::vehicle::STATE_NAMES.iter().map(|s| s.to_string()).collect();
    states.extend(names.iter().map(|s| s.to_string()));
    let rows = (0..n).map(|i| (0..n).map(|j| a[(i, j)]).collect()).collect();
    Ok(LoopModel { law: law.name().to_string(), states, a: rows, b, c, d: 0.0 })
}

impl LoopModel {
    fn a_matrix(&self) -> DMatrix<f64> {
        let n = self.b.len();
        DMatrix::from_fn(n, n, |i, j| self.a[i][j])
    }

    /// L(jw).
    pub fn response(&self, w: f64) -> Result<Complex<f64>, ClosedLoopError> {
        let n = self.b.len();
        let a = self.a_matrix();
        let m = DMatrix::from_fn(n, n, |i, j| Complex::new(-a[(i, j)], if i == j { w } else { 0.0 }));
        let rhs = DVector::from_iterator(n, self.b.iter().map(|&v| Complex::new(v, 0.0)));
        let x = m.lu().solve(&rhs).ok_or(ClosedLoopError::Singular { w })?;
        let y: Complex<f64> = self.c.iter().zip(x.iter()).map(|(&c, x)| x * c).sum();
        Ok(y + self.d)
    }

    /// `(w, |L| in dB, arg L in deg)` at `count` frequencies spaced evenly in log from `lo` to `hi` rad/s.
    pub fn bode(&self, lo: f64, hi: f64, count: usize) -> Result<Vec<(f64, f64, f64)>, ClosedLoopError> {
        log_grid(lo, hi, count)
            .into_iter()
            .map(|w| self.response(w).map(|l| (w, 20.0 * l.norm().log10(), l.arg().to_degrees())))
            .collect()
    }

    /// The margins and sensitivity peak, found on a log grid from 1e-4 to 1e4 rad/s and
    /// refined by bisection (crossovers) and golden-section search (peak).
    pub fn margins(&self) -> Result<Margins, ClosedLoopError> {
        let grid = log_grid(1e-4, 1e4, 8001);
        let values: Vec<Complex<f64>> = grid.iter().map(|&w| self.response(w)).collect::<Result<_, _>>()?;
        let mut gains = Vec::new();
        let mut phases = Vec::new();
        for k in 1..grid.len() {
            let (l0, l1) = (values[k - 1], values[k]);
            if (l0.norm() - 1.0).signum() != (l1.norm() - 1.0).signum() {
                let w = self.bisect(grid[k - 1], grid[k], &|l: Complex<f64>| l.norm() - 1.0)?;
                gains.push(w);
            }
            if l0.im.signum() != l1.im.signum() && (l0.re < 0.0 || l1.re < 0.0) {
                let w = self.bisect(grid[k - 1], grid[k], &|l: Complex<f64>| l.im)?;
                if self.response(w)?.re < 0.0 {
                    phases.push(w);
                }
            }
        }
        let mut gm = (f64::INFINITY, f64::NAN);
        for &w in &phases {
            let g = 1.0 / self.response(w)?.norm();
            if g.ln().abs() < gm.0.ln().abs() {
                gm = (g, w);
            }
        }
        let mut pm = (f64::INFINITY, f64::NAN);
        for &w in &gains {
            let p = self.response(w)?.arg().to_degrees().rem_euclid(360.0) - 180.0;
            if p.abs() < pm.0.abs() {
                pm = (p, w);
            }
        }
        let s = |w: f64| self.response(w).map(|l| 1.0 / (Complex::new(1.0, 0.0) + l).norm());
        let mut best = 0;
        let mut peak = 0.0;
        for (k, l) in values.iter().enumerate() {
            let v = 1.0 / (Complex::new(1.0, 0.0) + l).norm();
            if v > peak {
                peak = v;
                best = k;
            }
        }
        let (mut lo, mut hi) = (grid[best.saturating_sub(1)].ln(), grid[(best + 1).min(grid.len() - 1)].ln());
        let phi = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..100 {
            let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
            if s(x1.exp())? > s(x2.exp())? {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        let mut w_ms = ((lo + hi) / 2.0).exp();
        let mut ms = s(w_ms)?.max(peak);
        // |S(j inf)| = 1/|1 + D|: the supremum when the peak is only approached at infinity.
        let at_infinity = 1.0 / (1.0 + self.d).abs();
        if at_infinity >= ms {
            (ms, w_ms) = (at_infinity, f64::INFINITY);
        }
        let a_cl = self.a_matrix() - DMatrix::from_fn(self.b.len(), self.b.len(), |i, j| self.b[i] * self.c[j]);
        let max_real = a_cl.complex_eigenvalues().iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
        Ok(Margins {
            gain_margin: gm.0,
            phase_crossover_rad_s: gm.1,
            phase_margin_deg: pm.0,
            gain_crossover_rad_s: pm.1,
            sensitivity_peak: ms,
            sensitivity_peak_rad_s: w_ms,
            closed_loop_stable: max_real < 0.0,
            closed_loop_max_real: max_real,
        })
    }

    /// The root of `f(L(jw))` between `lo` and `hi` (a sign change), bisected in log w.
    fn bisect(&self, lo: f64, hi: f64, f: &dyn Fn(Complex<f64>) -> f64) -> Result<f64, ClosedLoopError> {
        let (mut lo, mut hi) = (lo.ln(), hi.ln());
        let mut f_lo = f(self.response(lo.exp())?);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let f_mid = f(self.response(mid.exp())?);
            if f_mid.signum() == f_lo.signum() {
                lo = mid;
                f_lo = f_mid;
            } else {
                hi = mid;
            }
        }
        Ok((0.5 * (lo + hi)).exp())
    }
}

fn log_grid(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    let last = count.max(2) - 1;
    (0..=last).map(|k| (a + (b - a) * k as f64 / last as f64).exp()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// L(s) = k / (s (s + 1)^2): phase -180 deg at w = 1, |L(j1)| = k/2, so GM = 2/k; the
    /// gain crossover solves w (1 + w^2) = k.
    #[test]
    fn a_known_loop_has_its_margins_by_hand() {
        let k = 0.5;
        // States (x1, x2, x3): x1' = -x1 + u, x2' = x1 - x2, x3' = x2; y = k x3.
        let l = LoopModel {
            law: "test".into(),
            states: vec![],
            a: vec![vec![-1.0, 0.0, 0.0], vec![1.0, -1.0, 0.0], vec![0.0, 1.0, 0.0]],
            b: vec![1.0, 0.0, 0.0],
            c: vec![0.0, 0.0, k],
            d: 0.0,
        };
        let m = l.margins().unwrap();
        assert!((m.gain_margin - 2.0 / k).abs() < 1e-9, "{m:?}");
        assert!((m.phase_crossover_rad_s - 1.0).abs() < 1e-9, "{m:?}");
        // w (1 + w^2) = 0.5 by Newton's method, then PM = 180 - 90 - 2 atan(w).
        let mut w: f64 = 0.5;
        for _ in 0..50 {
            w -= (w * (1.0 + w * w) - k) / (1.0 + 3.0 * w * w);
        }
        assert!((m.gain_crossover_rad_s - w).abs() < 1e-9, "{m:?} against {w}");
        let pm = 90.0 - 2.0 * w.atan().to_degrees();
        assert!((m.phase_margin_deg - pm).abs() < 1e-7, "{m:?} against {pm}");
        assert!(m.closed_loop_stable && m.sensitivity_peak > 1.0);
        // |S| peaks where |1 + L| is least: check against a fine scan.
        let scan = log_grid(0.01, 10.0, 200_001)
            .into_iter()
            .map(|w| 1.0 / (Complex::new(1.0, 0.0) + l.response(w).unwrap()).norm())
            .fold(0.0, f64::max);
        assert!((m.sensitivity_peak - scan).abs() < 1e-8 * scan, "{} against {scan}", m.sensitivity_peak);
    }
}
