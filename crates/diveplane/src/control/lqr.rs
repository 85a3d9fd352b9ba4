//! An LQI depth law: linear-quadratic state feedback with integral action on the
//! depth error, designed on the linear model of Eq. (40) (`A`, `b` of
//! [`crate::analysis::LinearAnalysis`]), and the continuous-time algebraic Riccati
//! equation (CARE) solver it is built on.
//!
//! Design state `x_a = (e, w, q, theta, ∫e)` with `e = z - y_r` (m, m/s, rad/s, rad, m s):
//! `x_a' = A_a x_a + b_a delta` with `A_a = [[A, 0], [e_z', 0]]`, `b_a = (b, 0)` (the first
//! column of A is zero, so the depth error replaces z). The law is `delta = -K x_a`,
//! `K = R^-1 b_a' P` with `P` the stabilising solution of
//! `A_a' P + P A_a - P b_a R^-1 b_a' P + Q = 0` (Anderson & Moore, *Optimal Control: Linear
//! Quadratic Methods*, 1990). Weights follow Bryson's rule (Bryson & Ho, *Applied Optimal
//! Control*, 1975): `Q_ii = 1 / max_i^2`, `R = 1 / delta_max^2`, from the maxima of
//! [`LqiSettings`].
//!
//! The CARE is solved by the matrix sign function of the Hamiltonian
//! `H = [[A, -G], [-Q, -A']]`, `G = B R^-1 B'` (Roberts 1971; Byers 1987, determinant-scaled
//! Newton iteration), whose stable invariant subspace `[I; P]` gives `P` by least squares,
//! then polished by Newton-Kleinman steps (Kleinman 1968) with Kronecker-form Lyapunov
//! solves. Q must be symmetric positive semi-definite, R symmetric positive definite, and
//! (A, B) stabilisable (PBH test on every eigenvalue with Re >= 0); a Hamiltonian with
//! eigenvalues on the imaginary axis (an undetectable (A, Q) mode there) is refused.
//! The solver allocates (construction only); the law's `command` allocates nothing.
//! Optional, off by default: the reference feed-forward of [`super::feedforward`]
//! (`delta = delta_r - K (e, w - w_r, q - q_r, theta - theta_r, ∫e)`) and a clamp on the
//! integral (m s).

use super::feedforward::ReferenceFeedforward;
use super::law::{DepthCommand, DepthInput, DepthLaw, LawError};
use super::ControlError;
use crate::analysis::LinearAnalysis;
pub use diveplane_core::laws::lqi::LqiLaw;
use nalgebra::{Complex, DMatrix, SMatrix, SVector};

/// The augmented design matrix `A_a` (5 x 5) on `(e, w, q, theta, ∫e)`.
pub type Matrix5 = SMatrix<f64, 5, 5>;
/// A 5-vector on `(e, w, q, theta, ∫e)`.
pub type Vector5 = SVector<f64, 5>;

/// The augmented design model `(A_a, b_a)` on `(e, w, q, theta, ∫e)`, `e = z - y_r`.
pub(crate) fn augmented_design(analysis: &LinearAnalysis) -> (Matrix5, Vector5) {
    let mut a = Matrix5::zeros();
    a.fixed_view_mut::<4, 4>(0, 0).copy_from(&analysis.a);
    a[(4, 0)] = 1.0;
    let mut b = Vector5::zeros();
    b.fixed_rows_mut::<4>(0).copy_from(&analysis.b);
    (a, b)
}

/// Largest real part of the eigenvalues of `m` (1/s); negative for a Hurwitz matrix.
/// NaN when the eigenvalues cannot be computed (not finite, or not converged within
/// [`super::bounded::MAX_ITERATIONS`]), which every `< 0.0` test reads as not Hurwitz.
pub(crate) fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    super::bounded::spectral_abscissa(m, "closed-loop matrix").unwrap_or(f64::NAN)
}

fn bad(name: &'static str, requirement: &'static str, value: f64) -> ControlError {
    ControlError::Param(crate::param::ParamError::requires(name, requirement, value))
}

/// Relative residual of the CARE at `p`: `||A'P + PA - P G P + Q||_F` over the sum of the
/// four terms' norms.
pub(crate) fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let Some(ri) = r.clone().try_inverse() else { return f64::INFINITY };
    let g = b * ri * b.transpose();
    let (t1, t2, t3) = (a.transpose() * p, p * a, p * &g * p);
    let res = &t1 + &t2 - &t3 + q;
    res.norm() / (t1.norm() + t2.norm() + t3.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

/// Solves `X A + A' X = -M` for `X` by the Kronecker form (small n only).
fn lyapunov(a: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let at = a.transpose();
    // vec(A' X) = (I ⊗ A') vec X, vec(X A) = (A' ⊗ I) vec X.
    let op = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = DMatrix::from_iterator(n * n, 1, m.iter().map(|v| -v));
    let x = op.lu().solve(&rhs)?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&x + x.transpose()) * 0.5)
}

/// The stabilising solution `P` of `A'P + PA - P B R^-1 B' P + Q = 0`.
///
/// Refuses (as [`ControlError::Param`]) mismatched dimensions (`name` "a"), a `q` that is
/// not symmetric positive semi-definite ("q"), an `r` that is not symmetric positive
/// definite ("r"), an (A, B) that is not stabilisable ("(a, b)", value: the real part of
/// the uncontrollable eigenvalue), and a Hamiltonian with eigenvalues on the imaginary axis
/// ("q", undetectable (A, Q)).
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ControlError> {
    let n = a.nrows();
    let m = b.ncols();
    if n == 0 || a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) || m == 0 {
        return Err(bad("a", "square, with b n x m, q n x n and r m x m", n as f64));
    }
    let all_finite = a.iter().chain(b.iter()).chain(q.iter()).chain(r.iter()).all(|v| v.is_finite());
    if !all_finite {
        return Err(bad("a", "finite (a, b, q, r)", f64::NAN));
    }
    let sym_tol = |x: &DMatrix<f64>| 1e-12 * x.norm().max(f64::MIN_POSITIVE);
    if (q - q.transpose()).norm() > sym_tol(q) {
        return Err(bad("q", "symmetric", (q - q.transpose()).norm()));
    }
    let q_min = super::bounded::symmetric_min_eigenvalue(q, "weight q")?;
    if q_min < -1e-12 * q.norm() {
        return Err(bad("q", "positive semi-definite", q_min));
    }
    if (r - r.transpose()).norm() > sym_tol(r) {
        return Err(bad("r", "symmetric", (r - r.transpose()).norm()));
    }
    let r_min = super::bounded::symmetric_min_eigenvalue(r, "weight r")?;
    if !(r_min > 0.0) {
        return Err(bad("r", "positive definite (R > 0)", r_min));
    }
    check_stabilisable(a, b)?;

    let ri = r.clone().try_inverse().ok_or_else(|| bad("r", "invertible", r_min))?;
    let g = b * &ri * b.transpose();
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let imaginary =
        || bad("q", "such that (A, Q) is detectable (the Hamiltonian has imaginary-axis eigenvalues)", q_min);
    let mut z = h;
    let mut converged = false;
    for _ in 0..200 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let zi = lu.try_inverse().ok_or_else(imaginary)?;
        let c = if det.is_finite() && det != 0.0 { det.abs().powf(-1.0 / (2 * n) as f64) } else { 1.0 };
        let next = (&z * c + zi / c) * 0.5;
        let change = (&next - &z).norm();
        let size = next.norm();
        z = next;
        if !z.iter().all(|v| v.is_finite()) {
            return Err(imaginary());
        }
        if change <= 1e-12 * size {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(imaginary());
    }
    // (W + I) [I; P] = 0: [W12; W22 + I] P = -[W11 + I; W21].
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(z.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let p = super::bounded::svd_solve(&lhs, &rhs).ok_or_else(imaginary)?;
    let mut p = (&p + p.transpose()) * 0.5;
    // Newton-Kleinman polish from the (stabilising) sign-function solution.
    let mut res = care_residual(a, b, q, r, &p);
    for _ in 0..4 {
        let k = &ri * b.transpose() * &p;
        let acl = a - b * &k;
        if !(spectral_abscissa(&acl) < 0.0) {
            break;
        }
        let Some(next) = lyapunov(&acl, &(q + k.transpose() * r * &k)) else { break };
        let next_res = care_residual(a, b, q, r, &next);
        if next_res < res {
            p = next;
            res = next_res;
        } else {
            break;
        }
    }
    let k = &ri * b.transpose() * &p;
    let abscissa = spectral_abscissa(&(a - b * k));
    if !(abscissa < 0.0) || !(res < 1e-6) {
        return Err(imaginary());
    }
    Ok(p)
}

/// PBH test: `rank [A - lambda I, B] = n` for every eigenvalue with Re(lambda) >= 0.
fn check_stabilisable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<(), ControlError> {
    let n = a.nrows();
    let m = b.ncols();
    let scale = a.norm().max(b.norm()).max(f64::MIN_POSITIVE);
    for lambda in super::bounded::eigenvalues(a, "design matrix A")?.iter() {
        if lambda.re < -1e-9 * scale {
            continue;
        }
        let pbh = DMatrix::<Complex<f64>>::from_fn(n, n + m, |i, j| {
            if j < n {
                Complex::new(a[(i, j)], 0.0) - if i == j { *lambda } else { Complex::new(0.0, 0.0) }
            } else {
                Complex::new(b[(i, j - n)], 0.0)
            }
        });
        let sv = super::bounded::singular_values(&pbh, "PBH matrix [A - lambda I, B]")?;
        if sv.min() < 1e-10 * scale {
            return Err(bad("(a, b)", "stabilisable (an eigenvalue with Re >= 0 is uncontrollable)", lambda.re));
        }
    }
    Ok(())
}

/// The LQI's settings, as a scenario's `kind = "lqi"` gives them: Bryson's-rule maxima of
/// the design, `Q = diag(1/max^2)`, `R = 1/max_camber^2`, and the law's options. A field
/// left out of the file takes its default.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct LqiSettings {
    /// Largest acceptable depth error |z - y_r| (m); default 0.1.
    pub max_depth_error_m: f64,
    /// Largest acceptable heave velocity |w| (m/s); default 0.1.
    pub max_heave_velocity_m_s: f64,
    /// Largest acceptable pitch rate |q| (rad/s); default 0.1.
    pub max_pitch_rate_rad_s: f64,
    /// Largest acceptable pitch |theta| (rad); default 0.1 (5.7 deg).
    pub max_pitch_rad: f64,
    /// Largest acceptable integral of the depth error (m s); default 0.2.
    pub max_integral_m_s: f64,
    /// Largest acceptable camber |delta| (m); default 0.04 (the 40 mm limit of the
    /// README's physical loop; the paper's Fig. 3 peaks at 26.3 mm).
    pub max_camber_m: f64,
    /// Anti-windup: hold the integral while |delta| exceeds the actuator's limit and
    /// integrating would push it further (conditional integration); default true.
    pub anti_windup: bool,
    /// The reference feed-forward; default `"none"`.
    pub feedforward: super::FeedforwardMode,
    /// Clamp of the depth-error integral (m s); default none.
    pub integral_max_m_s: Option<f64>,
}

impl Default for LqiSettings {
    fn default() -> Self {
        Self {
            max_depth_error_m: 0.1,
            max_heave_velocity_m_s: 0.1,
            max_pitch_rate_rad_s: 0.1,
            max_pitch_rad: 0.1,
            max_integral_m_s: 0.2,
            max_camber_m: 0.04,
            anti_windup: true,
            feedforward: super::FeedforwardMode::None,
            integral_max_m_s: None,
        }
    }
}

impl LqiSettings {
    /// The diagonal of Q (on `(e, w, q, theta, ∫e)`) and R; refuses a non-positive maximum.
    pub fn matrices(&self) -> Result<([f64; 5], f64), ControlError> {
        let maxima = [
            ("max_depth_error_m", self.max_depth_error_m),
            ("max_heave_velocity_m_s", self.max_heave_velocity_m_s),
            ("max_pitch_rate_rad_s", self.max_pitch_rate_rad_s),
            ("max_pitch_rad", self.max_pitch_rad),
            ("max_integral_m_s", self.max_integral_m_s),
        ];
        let mut q = [0.0; 5];
        for (qi, (name, v)) in q.iter_mut().zip(maxima) {
            *qi = 1.0 / crate::param::positive(name, v)?.powi(2);
        }
        let r = 1.0 / crate::param::positive("max_camber_m", self.max_camber_m)?.powi(2);
        Ok((q, r))
    }
}

/// The LQI depth law `delta = -K (z - y_r, w, q, theta, ∫(z - y_r))`, designed: the
/// run-time [`LqiLaw`] (which it derefs to), with its Riccati solution and weights.
#[derive(Clone, Debug, PartialEq)]
pub struct LqiDepth {
    law: LqiLaw,
    riccati: Matrix5,
    weights: LqiSettings,
}

impl std::ops::Deref for LqiDepth {
    type Target = LqiLaw;
    fn deref(&self) -> &LqiLaw {
        &self.law
    }
}

impl LqiDepth {
    /// Designs the law on the linear model of `analysis` with Bryson weights, with the
    /// feed-forward and the integral clamp that `weights` asks for.
    pub fn new(analysis: &LinearAnalysis, weights: LqiSettings) -> Result<Self, ControlError> {
        let (qd, r) = weights.matrices()?;
        let (a, b) = augmented_design(analysis);
        let ad = DMatrix::from_column_slice(5, 5, a.as_slice());
        let bd = DMatrix::from_column_slice(5, 1, b.as_slice());
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&qd));
        let rd = DMatrix::from_element(1, 1, r);
        let p = solve_care(&ad, &bd, &q, &rd)?;
        let riccati = Matrix5::from_column_slice(p.as_slice());
        let k = riccati * b / r;
        let law = Self { law: LqiLaw::new(k.into(), weights.anti_windup), riccati, weights };
        let feedforward = match weights.feedforward {
            super::FeedforwardMode::None => None,
            super::FeedforwardMode::Reference => Some(ReferenceFeedforward::new(analysis)?),
        };
        law.with_feedforward(feedforward).with_integral_max(weights.integral_max_m_s.unwrap_or(f64::INFINITY))
    }

    /// Adds (or removes, with `None`) the reference feed-forward.
    pub fn with_feedforward(mut self, feedforward: Option<ReferenceFeedforward>) -> Self {
        self.law = self.law.with_feedforward(super::feedforward::runtime(feedforward));
        self
    }

    /// Clamps the depth-error integral to `integral_max` (m s; infinite: no clamp).
    pub fn with_integral_max(mut self, integral_max: f64) -> Result<Self, ControlError> {
        self.law = self.law.with_integral_max(super::pid::integral_limit(integral_max)?);
        Ok(self)
    }

    /// The run-time law, as the vehicle computer holds it.
    pub fn law(&self) -> &LqiLaw {
        &self.law
    }
    /// The Riccati solution P.
    pub fn riccati(&self) -> &Matrix5 {
        &self.riccati
    }
    /// The weights it was designed with.
    pub fn weights(&self) -> &LqiSettings {
        &self.weights
    }
}

impl DepthLaw for LqiDepth {
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn aux_names(&self) -> &'static [&'static str] {
        self.law.aux_names()
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        self.law.command(input, aux_rates)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::analyze;
    use crate::control::CommandGenerator;
    use crate::sim::{ClosedLoop, Rk4, Sampling};
    use crate::vehicle::{VehicleModel, VehicleParams};
    use std::path::Path;

    fn paper() -> VehicleModel {
        VehicleModel::new(
            &VehicleParams::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../vehicles/paper.toml"))).unwrap(),
        )
    }
    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn scalar_care_matches_its_closed_form() {
        for (a, b, q, r) in [(1.36, 0.22, 100.0, 625.0), (-2.0, 1.0, 1.0, 1.0), (0.0, 3.0, 0.5, 2.0)] {
            let p = solve_care(&m(1, 1, &[a]), &m(1, 1, &[b]), &m(1, 1, &[q]), &m(1, 1, &[r])).unwrap()[(0, 0)];
            let exact = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
            assert!((p - exact).abs() < 1e-10 * exact, "{p} vs {exact}");
        }
    }

    #[test]
    fn double_integrator_care_matches_its_closed_form() {
        let (q1, q2, r) = (4.0, 0.5, 0.25);
        let p = solve_care(
            &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &m(2, 2, &[q1, 0.0, 0.0, q2]),
            &m(1, 1, &[r]),
        )
        .unwrap();
        let p12 = (q1 * r).sqrt();
        let root = (q2 + 2.0 * p12).sqrt();
        let exact = [q1.sqrt() * root, p12, p12, r.sqrt() * root];
        for (got, want) in p.iter().zip(exact) {
            assert!((got - want).abs() < 1e-10 * want, "{got} vs {want}");
        }
    }

    #[test]
    fn care_refuses_bad_weights_and_unstabilisable_pairs() {
        let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = m(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let name = |e: ControlError| match e {
            ControlError::Param(p) => p.field,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(solve_care(&a, &b, &m(2, 2, &[1.0, 0.0, 0.0, -1.0]), &m(1, 1, &[1.0])).unwrap_err()), "q");
        assert_eq!(name(solve_care(&a, &b, &q, &m(1, 1, &[0.0])).unwrap_err()), "r");
        assert_eq!(name(solve_care(&a, &b, &q, &m(1, 1, &[-1.0])).unwrap_err()), "r");
        // An unstable mode (+1) the input cannot reach.
        let a2 = m(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        assert_eq!(name(solve_care(&a2, &m(2, 1, &[0.0, 1.0]), &q, &m(1, 1, &[1.0])).unwrap_err()), "(a, b)");
        // An uncontrollable but stable mode is fine (stabilisable).
        let a3 = m(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
        assert!(solve_care(&a3, &m(2, 1, &[0.0, 1.0]), &q, &m(1, 1, &[1.0])).is_ok());
        // Q = 0 on an oscillator: an undetectable imaginary-axis mode.
        let osc = m(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        assert_eq!(name(solve_care(&osc, &b, &DMatrix::zeros(2, 2), &m(1, 1, &[1.0])).unwrap_err()), "q");
        let w = LqiSettings { max_pitch_rad: 0.0, ..LqiSettings::default() };
        let analysis = analyze(&paper()).unwrap();
        assert_eq!(name(LqiDepth::new(&analysis, w).unwrap_err()), "max_pitch_rad");
        let w = LqiSettings { max_camber_m: f64::NAN, ..LqiSettings::default() };
        assert_eq!(name(LqiDepth::new(&analysis, w).unwrap_err()), "max_camber_m");
    }

    #[test]
    fn paper_design_is_hurwitz_with_a_small_residual() {
        let analysis = analyze(&paper()).unwrap();
        let law = LqiDepth::new(&analysis, LqiSettings::default()).unwrap();
        let (a, b) = augmented_design(&analysis);
        let k = Vector5::from(law.gain());
        let acl = a - b * k.transpose();
        let abscissa = spectral_abscissa(&DMatrix::from_column_slice(5, 5, acl.as_slice()));
        assert!(abscissa < -0.1, "closed loop abscissa {abscissa}");
        let (qd, r) = LqiSettings::default().matrices().unwrap();
        let res = care_residual(
            &DMatrix::from_column_slice(5, 5, a.as_slice()),
            &DMatrix::from_column_slice(5, 1, b.as_slice()),
            &DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&qd)),
            &DMatrix::from_element(1, 1, r),
            &DMatrix::from_column_slice(5, 5, law.riccati().as_slice()),
        );
        assert!(res < 1e-9, "relative residual {res}");
        // P is symmetric positive definite.
        let p = law.riccati();
        assert!((p - p.transpose()).norm() < 1e-12 * p.norm());
        assert!(p.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn lqi_takes_the_paper_vehicle_to_one_metre() {
        let plant = paper();
        let analysis = analyze(&plant).unwrap();
        let law = LqiDepth::new(&analysis, LqiSettings::default()).unwrap();
        let command = CommandGenerator::FourthOrder { lambda: 0.45, initial_depth: 0.0, target_depth: 1.0 };
        let run = ClosedLoop::new(plant, law, command).unwrap().run(
            Rk4::new(1e-3),
            [0.0; 4],
            Sampling { t_end: 60.0, dt: 0.05 },
        );
        run.outcome.as_ref().unwrap();
        let tail: Vec<_> = run.samples.iter().filter(|s| s.t >= 45.0).collect();
        assert!(!tail.is_empty());
        for s in tail {
            assert!((s.z - 1.0).abs() < 0.02, "z({}) = {}", s.t, s.z);
        }
        let peak = run.samples.iter().map(|s| s.delta.abs()).fold(0.0, f64::max);
        assert!(peak < 0.1, "peak camber {peak} m");
    }
}
