//! Two classical depth laws on the dorsal camber, with a tuning rule from the linear
//! design model of Eq. (40) ([`crate::analysis::LinearAnalysis`]):
//!
//! - [`DepthPid`]: `delta = -(kp e + ki ∫e + kd e_f' + kq q + ktheta theta)` on
//!   `e = z - y_r`, the derivative taken on the first-order-filtered error
//!   (`e_f' = (e - e_f) / tau_d`, the textbook filtered derivative of Åström & Hägglund,
//!   *PID Controllers*, 1995), anti-windup by conditional integration against
//!   [`DepthInput::camber_max`].
//! - [`CascadedPid`]: the usual AUV depth autopilot (Fossen, *Handbook of Marine Craft
//!   Hydrodynamics and Motion Control*, 2011, Ch. 12): an outer depth PI giving a pitch set
//!   point `theta_ref = sat(kpz e + kiz ∫e, ±theta_max)`, an inner pitch PD with
//!   heave-velocity (angle-of-attack, `alpha = w/U`) damping
//!   `delta = -(kpt (theta - theta_ref) + kdt q + kw w)`.
//!
//! Signs, checked on the linear model: positive camber gives `w' > 0` (`b = (0, b_w, 0, 0)`,
//! `b_w > 0`), which the Munk moment `M_w` turns into nose-up pitch, and nose up
//! (`theta > 0`) rises (`z' = -U sin theta + w cos theta`). So diving (`e < 0`) needs
//! `theta_ref < 0`: `theta_ref = +kpz e` with `kpz > 0` (equivalently `-kpz (y_r - z)`),
//! not `-(kpz e)`. For the same reason, once the pitch terms stabilise the attitude,
//! [`DepthPid`]'s depth gains `kp`, `ki` come out negative.
//!
//! The plant is non-minimum phase (zero at `+mu1`) and open-loop unstable in pitch (a pole
//! at +1.36 rad/s on the paper vehicle). A pure depth PID (`kq = ktheta = 0`) does not
//! stabilise the paper vehicle's linear model: a search over gains of both signs over five
//! decades finds no stable loop (a unit test checks a grid), since with camber only
//! reaching pitch through `w`, three depth gains cannot move all six closed-loop poles
//! left. The pitch terms are therefore part of [`DepthPid::tuned`].
//!
//! Tuning rule ([`DepthPid::tuned`], [`CascadedPid::tuned`]), not fitted to any metric:
//! pole placement (Ackermann's formula) on the augmented design model
//! `(e, w, q, theta, ∫e)` of `super::lqr::augmented_design`, with target poles from a
//! bandwidth `omega_b` (rad/s): every eigenvalue `lambda` of A is mirrored into the left
//! half plane (`-|Re lambda| + i Im lambda`, the minimum-effort choice that the LQR's
//! expensive-control limit also makes), and every target slower than `omega_b` (the two
//! integrators of z and theta, and the integral state) is moved to `Re = -omega_b`. On the
//! paper vehicle that is `{-9.13, -1.36, -omega_b, -omega_b, -omega_b}`. The paper's laws
//! have a command pole `lambda_c = 0.45 1/s` and a slowest sliding-surface root of
//! `s^3 + 17 s^2 + 64 s + 20` at -0.34 1/s; [`DEFAULT_BANDWIDTH`] = 0.5 rad/s is
//! comparable. The state feedback `K` on `(e, w, q, theta, ∫e)` maps one to one onto
//! both structures (below), with `e' = w - U theta` in the linearisation. For
//! [`DepthPid`], `tau_d = 0.1 / max |target pole|`. Both laws allocate nothing per
//! evaluation.
//!
//! Options beyond the tuning rule, off by default (so the default laws are unchanged to
//! the bit): a reference feed-forward ([`super::feedforward`]: the feedback then acts on
//! `x - x_r` and `delta_r` is added) and a clamp on the depth-error integral
//! (`integral_max`, m s: the integral is held while `|∫e| >= integral_max` and `e` would
//! grow it).

use super::feedforward::ReferenceFeedforward;
use super::law::{DepthCommand, DepthInput, DepthLaw, LawError};
use super::lqr::{augmented_design, Matrix5, Vector5};
use super::ControlError;
use crate::analysis::LinearAnalysis;
use crate::param::ParamError;
pub use diveplane_core::laws::pid::{CascadedGains, CascadedPidLaw, DepthPidGains, DepthPidLaw};
use nalgebra::{Complex, DMatrix};

/// The tuning rule's default bandwidth (rad/s).
pub const DEFAULT_BANDWIDTH: f64 = 0.5;

fn finite(name: &'static str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ControlError::Param(ParamError::requires(name, "finite", value)))
    }
}

/// The target poles of the tuning rule (see the module doc), on `(e, w, q, theta, ∫e)`.
pub(crate) fn target_poles(analysis: &LinearAnalysis, bandwidth: f64) -> Result<[Complex<f64>; 5], ControlError> {
    crate::param::positive("bandwidth_rad_s", bandwidth)?;
    let mut poles = [Complex::new(-bandwidth, 0.0); 5];
    let open_loop = super::bounded::eigenvalues_of(4, analysis.a.as_slice(), "design model's A")?;
    for (p, lambda) in poles.iter_mut().zip(open_loop.iter()) {
        let re = -lambda.re.abs();
        *p = Complex::new(re.min(-bandwidth), lambda.im);
    }
    Ok(poles)
}

/// Ackermann's formula: the `K` with `eig(A - b K)` = `poles` (complex poles in conjugate pairs).
pub(crate) fn place(a: &Matrix5, b: &Vector5, poles: &[Complex<f64>; 5]) -> Result<Vector5, ControlError> {
    // Characteristic polynomial, lowest power first.
    let mut c = [Complex::new(0.0, 0.0); 6];
    c[0] = Complex::new(1.0, 0.0);
    for (deg, p) in poles.iter().enumerate() {
        for k in (0..=deg + 1).rev() {
            let lower = if k > 0 { c[k - 1] } else { Complex::new(0.0, 0.0) };
            c[k] = lower - *p * c[k];
        }
    }
    let mut phi = Matrix5::zeros();
    let mut power = Matrix5::identity();
    for ck in c.iter() {
        phi += power * ck.re;
        power *= a;
    }
    let mut ctrb = Matrix5::zeros();
    let mut col = *b;
    for k in 0..5 {
        ctrb.set_column(k, &col);
        col = a * col;
    }
    let mut e5 = Vector5::zeros();
    e5[4] = 1.0;
    let sv =
        super::bounded::singular_values(&DMatrix::from_column_slice(5, 5, ctrb.as_slice()), "controllability matrix")?;
    let ratio = sv.min() / sv.max().max(f64::MIN_POSITIVE);
    if !(ratio > 1e-14) {
        return Err(ControlError::Design {
            reason: format!("it is not controllable from the camber (controllability ratio {ratio:.1e})"),
        });
    }
    let row = ctrb.transpose().lu().solve(&e5).ok_or(ControlError::Design {
        reason: format!("it is not controllable from the camber (controllability ratio {ratio:.1e})"),
    })?;
    Ok(phi.transpose() * row)
}

fn tuned_feedback(analysis: &LinearAnalysis, bandwidth: f64) -> Result<(Vector5, f64), ControlError> {
    let poles = target_poles(analysis, bandwidth)?;
    let (a, b) = augmented_design(analysis);
    let k = place(&a, &b, &poles)?;
    let acl = a - b * k.transpose();
    let abscissa =
        super::bounded::spectral_abscissa(&DMatrix::from_column_slice(5, 5, acl.as_slice()), "closed-loop matrix")?;
    if !(abscissa < 0.0) {
        return Err(ControlError::Design {
            reason: format!(
                "pole placement at this bandwidth gives an unstable loop (spectral abscissa {abscissa:.3e})"
            ),
        });
    }
    let fastest = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    Ok((k, fastest))
}

/// The depth PID of the module doc, checked: the run-time [`DepthPidLaw`] (which it
/// derefs to). Its states: the error integral (m s) and the filtered error `e_f` (m), both
/// starting at zero (start the loop with `z = y_r(0)` to avoid a derivative kick).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthPid {
    law: DepthPidLaw,
}

impl std::ops::Deref for DepthPid {
    type Target = DepthPidLaw;
    fn deref(&self) -> &DepthPidLaw {
        &self.law
    }
}

/// Checks an integral limit (m s): positive, or infinite for none.
pub(crate) fn integral_limit(value: f64) -> Result<f64, ControlError> {
    if value > 0.0 && !value.is_nan() {
        Ok(value)
    } else {
        Err(ControlError::Param(ParamError::requires("integral_max_m_s", "positive", value)))
    }
}

impl DepthPid {
    /// Checks the gains: all finite, `tau_d > 0`.
    pub fn new(gains: DepthPidGains) -> Result<Self, ControlError> {
        finite("kp", gains.kp)?;
        finite("ki", gains.ki)?;
        finite("kd", gains.kd)?;
        finite("kq", gains.kq)?;
        finite("ktheta", gains.ktheta)?;
        crate::param::positive("tau_d_s", gains.tau_d)?;
        Ok(Self { law: DepthPidLaw::new(gains) })
    }

    /// Adds (or removes, with `None`) the reference feed-forward.
    pub fn with_feedforward(mut self, feedforward: Option<ReferenceFeedforward>) -> Self {
        self.law = self.law.with_feedforward(super::feedforward::runtime(feedforward));
        self
    }

    /// Clamps the depth-error integral to `integral_max` (m s; infinite: no clamp).
    pub fn with_integral_max(mut self, integral_max: f64) -> Result<Self, ControlError> {
        self.law = self.law.with_integral_max(integral_limit(integral_max)?);
        Ok(self)
    }

    /// The run-time law, as the vehicle computer holds it.
    pub fn law(&self) -> &DepthPidLaw {
        &self.law
    }

    /// The tuning rule of the module doc at `bandwidth` (rad/s): with `K` on
    /// `(e, w, q, theta, ∫e)`, `kp = K_e`, `kd = K_w`, `kq = K_q`,
    /// `ktheta = K_theta + U K_w`, `ki = K_I`, `tau_d = 0.1 / max |pole|`.
    pub fn tuned(analysis: &LinearAnalysis, bandwidth: f64) -> Result<Self, ControlError> {
        let (k, fastest) = tuned_feedback(analysis, bandwidth)?;
        let speed = -analysis.a[(0, 3)];
        Self::new(DepthPidGains {
            kp: k[0],
            ki: k[4],
            kd: k[1],
            tau_d: 0.1 / fastest,
            kq: k[2],
            ktheta: k[3] + speed * k[1],
            anti_windup: true,
        })
    }
}

impl DepthLaw for DepthPid {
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

/// The cascaded depth/pitch autopilot of the module doc, checked: the run-time
/// [`CascadedPidLaw`] (which it derefs to); its state is the depth-error integral (m s),
/// starting at zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadedPid {
    law: CascadedPidLaw,
}

impl std::ops::Deref for CascadedPid {
    type Target = CascadedPidLaw;
    fn deref(&self) -> &CascadedPidLaw {
        &self.law
    }
}

impl CascadedPid {
    /// Checks the gains: all finite, `theta_max` in (0, pi/2).
    pub fn new(gains: CascadedGains) -> Result<Self, ControlError> {
        finite("kpz", gains.kpz)?;
        finite("kiz", gains.kiz)?;
        finite("kpt", gains.kpt)?;
        finite("kdt", gains.kdt)?;
        finite("kw", gains.kw)?;
        if !(gains.theta_max > 0.0 && gains.theta_max < std::f64::consts::FRAC_PI_2) {
            return Err(ControlError::Param(ParamError::requires("theta_max_rad", "in (0, pi/2)", gains.theta_max)));
        }
        Ok(Self { law: CascadedPidLaw::new(gains) })
    }

    /// Adds (or removes, with `None`) the reference feed-forward: the set point becomes
    /// `theta_r + sat(kpz e + kiz ∫e)`, the inner loop damps `q - q_r`, `w - w_r`, and
    /// `delta_r` is added.
    pub fn with_feedforward(mut self, feedforward: Option<ReferenceFeedforward>) -> Self {
        self.law = self.law.with_feedforward(super::feedforward::runtime(feedforward));
        self
    }

    /// Clamps the depth-error integral to `integral_max` (m s; infinite: no clamp).
    pub fn with_integral_max(mut self, integral_max: f64) -> Result<Self, ControlError> {
        self.law = self.law.with_integral_max(integral_limit(integral_max)?);
        Ok(self)
    }

    /// The run-time law, as the vehicle computer holds it.
    pub fn law(&self) -> &CascadedPidLaw {
        &self.law
    }

    /// The tuning rule of the module doc at `bandwidth` (rad/s), with set-point limit
    /// `theta_max` (rad): with `K` on `(e, w, q, theta, ∫e)`, `kpt = K_theta`,
    /// `kdt = K_q`, `kw = K_w`, `kpz = -K_e / kpt`, `kiz = -K_I / kpt` (the unsaturated
    /// loop is then exactly `delta = -K x`). Refuses `K_theta = 0` (no pitch loop). Its sign
    /// follows the plant: positive on the bare hull, where camber reaches pitch through the
    /// Munk moment (nose up), negative on a statically stable vehicle, whose tail turns the
    /// same heave into nose-down pitch (vehicles/physical.toml: kpt = -0.28).
    pub fn tuned(analysis: &LinearAnalysis, bandwidth: f64, theta_max: f64) -> Result<Self, ControlError> {
        let (k, _) = tuned_feedback(analysis, bandwidth)?;
        if !(k[3].abs() > 0.0) {
            return Err(ControlError::Design {
                reason: format!("the tuning rule gives no pitch gain (kpt = {})", k[3]),
            });
        }
        Self::new(CascadedGains {
            kpz: -k[0] / k[3],
            kiz: -k[4] / k[3],
            theta_max,
            kpt: k[3],
            kdt: k[2],
            kw: k[1],
            anti_windup: true,
        })
    }
}

impl DepthLaw for CascadedPid {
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

/// The linearised loop of a [`DepthPid`] on `(e, w, q, theta, ∫e, e_f)` (for tests and
/// analysis): `A_cl` with `delta` replaced by the law.
pub fn depth_pid_linear_loop(analysis: &LinearAnalysis, gains: &DepthPidGains) -> DMatrix<f64> {
    let (a, b) = augmented_design(analysis);
    let mut m = DMatrix::<f64>::zeros(6, 6);
    m.view_mut((0, 0), (5, 5)).copy_from(&a);
    m[(5, 0)] = 1.0 / gains.tau_d;
    m[(5, 5)] = -1.0 / gains.tau_d;
    // delta = -(kp e + ki I + kd (e - e_f)/tau_d + kq q + ktheta theta).
    let k = [gains.kp + gains.kd / gains.tau_d, 0.0, gains.kq, gains.ktheta, gains.ki, -gains.kd / gains.tau_d];
    for i in 0..5 {
        for (j, kj) in k.iter().enumerate() {
            m[(i, j)] -= b[i] * kj;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::analyze;
    use crate::control::lqr::spectral_abscissa;
    use crate::control::CommandGenerator;
    use crate::sim::{ClosedLoop, LoopRun, Rk4, Sampling};
    use crate::vehicle::{CamberActuator, VehicleModel, VehicleParams};
    use std::path::Path;

    fn paper() -> VehicleModel {
        VehicleModel::new(
            &VehicleParams::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../vehicles/paper.toml"))).unwrap(),
        )
    }
    fn command() -> CommandGenerator {
        CommandGenerator::FourthOrder { lambda: 0.45, initial_depth: 0.0, target_depth: 1.0 }
    }
    fn settles_at_one_metre(run: &LoopRun, from: f64) {
        run.outcome.as_ref().unwrap();
        let tail: Vec<_> = run.samples.iter().filter(|s| s.t >= from).collect();
        assert!(!tail.is_empty());
        for s in tail {
            assert!((s.z - 1.0).abs() < 0.02, "z({}) = {}", s.t, s.z);
        }
    }
    fn cascade_loop(g: &CascadedGains, analysis: &LinearAnalysis) -> DMatrix<f64> {
        let (a, b) = augmented_design(analysis);
        let k = Vector5::from([-g.kpt * g.kpz, g.kw, g.kdt, g.kpt, -g.kpt * g.kiz]);
        let acl = a - b * k.transpose();
        DMatrix::from_column_slice(5, 5, acl.as_slice())
    }

    #[test]
    fn placement_puts_the_poles_where_asked() {
        let analysis = analyze(&paper()).unwrap();
        let poles = target_poles(&analysis, 0.5).unwrap();
        let mut want: Vec<f64> = poles.iter().map(|p| p.re).collect();
        want.sort_by(f64::total_cmp);
        assert!((want[0] + 9.133).abs() < 1e-3 && (want[1] + 1.3613).abs() < 1e-3, "{want:?}");
        assert!(want[2..].iter().all(|p| (p + 0.5).abs() < 1e-12));
        let (a, b) = augmented_design(&analysis);
        // Distinct poles, so the eigenvalues are well conditioned.
        let distinct = [-9.0, -1.5, -0.4, -0.6, -0.8].map(|r| Complex::new(r, 0.0));
        let k = place(&a, &b, &distinct).unwrap();
        let mut got: Vec<f64> = (a - b * k.transpose()).complex_eigenvalues().iter().map(|c| c.re).collect();
        got.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip([-9.0, -1.5, -0.8, -0.6, -0.4]) {
            assert!((g - w).abs() < 1e-6, "{got:?}");
        }
    }

    #[test]
    fn defaults_are_the_tuning_rule_on_the_paper_vehicle() {
        let analysis = analyze(&paper()).unwrap();
        let t = *DepthPid::tuned(&analysis, DEFAULT_BANDWIDTH).unwrap().gains();
        let d = DepthPidGains::default();
        for (got, want) in
            [(t.kp, d.kp), (t.ki, d.ki), (t.kd, d.kd), (t.tau_d, d.tau_d), (t.kq, d.kq), (t.ktheta, d.ktheta)]
        {
            assert!((got - want).abs() < 2e-3 * want.abs(), "{t:?}");
        }
        let c = *CascadedPid::tuned(&analysis, DEFAULT_BANDWIDTH, 0.35).unwrap().gains();
        let d = CascadedGains::default();
        for (got, want) in [(c.kpz, d.kpz), (c.kiz, d.kiz), (c.kpt, d.kpt), (c.kdt, d.kdt), (c.kw, d.kw)] {
            assert!((got - want).abs() < 2e-3 * want.abs(), "{c:?}");
        }
        assert!(c.kpz > 0.0 && c.kiz > 0.0, "diving (e < 0) must ask for nose down: {c:?}");
    }

    #[test]
    fn tuned_linear_loops_are_stable() {
        let analysis = analyze(&paper()).unwrap();
        for bw in [0.3, 0.5, 0.8] {
            let pid = DepthPid::tuned(&analysis, bw).unwrap();
            let abscissa = spectral_abscissa(&depth_pid_linear_loop(&analysis, pid.gains()));
            assert!(abscissa < -0.2 * bw, "depth PID at {bw}: {abscissa}");
            let cas = CascadedPid::tuned(&analysis, bw, 0.35).unwrap();
            let abscissa = spectral_abscissa(&cascade_loop(cas.gains(), &analysis));
            assert!((abscissa + bw).abs() < 0.05 * bw, "cascade at {bw}: {abscissa}");
        }
    }

    #[test]
    fn a_pure_depth_pid_does_not_stabilise_the_paper_vehicle() {
        // kq = ktheta = 0: a grid over both signs and five decades of kp, ki, kd.
        let analysis = analyze(&paper()).unwrap();
        let values: Vec<f64> = (-8..=8).map(|i| 10f64.powf(i as f64 / 2.0 - 1.0)).collect();
        let signed: Vec<f64> = values.iter().flat_map(|v| [*v, -*v]).chain([0.0]).collect();
        let mut best = f64::INFINITY;
        for &kp in &signed {
            for &ki in &signed {
                for &kd in &signed {
                    let g = DepthPidGains { kp, ki, kd, tau_d: 0.02, kq: 0.0, ktheta: 0.0, anti_windup: true };
                    best = best.min(spectral_abscissa(&depth_pid_linear_loop(&analysis, &g)));
                }
            }
        }
        assert!(best > 0.1, "a pure depth PID stabilised the linear model: abscissa {best}");
    }

    #[test]
    fn tuned_depth_pid_takes_the_paper_vehicle_to_one_metre() {
        let plant = paper();
        let analysis = analyze(&plant).unwrap();
        let law = DepthPid::tuned(&analysis, DEFAULT_BANDWIDTH).unwrap();
        let run = ClosedLoop::new(plant, law, command()).unwrap().run(
            Rk4::new(1e-3),
            [0.0; 4],
            Sampling { t_end: 60.0, dt: 0.05 },
        );
        settles_at_one_metre(&run, 45.0);
    }

    #[test]
    fn tuned_cascade_takes_the_paper_vehicle_to_one_metre_also_with_a_camber_limit() {
        let plant = paper();
        let analysis = analyze(&plant).unwrap();
        let law = CascadedPid::tuned(&analysis, DEFAULT_BANDWIDTH, 0.35).unwrap();
        let closed = ClosedLoop::new(plant, law, command()).unwrap();
        let run = closed.run(Rk4::new(1e-3), [0.0; 4], Sampling { t_end: 60.0, dt: 0.05 });
        settles_at_one_metre(&run, 45.0);
        let limited = closed.with_camber_actuator(CamberActuator::new(Some(0.04), None, None).unwrap()).unwrap();
        let run = limited.run(Rk4::new(1e-3), [0.0; 4], Sampling { t_end: 60.0, dt: 0.05 });
        settles_at_one_metre(&run, 45.0);
    }

    #[test]
    fn conditional_integration_holds_the_integral_at_the_limit() {
        let law = DepthPid::new(DepthPidGains::default()).unwrap();
        let aux = [0.0, 0.0];
        let mut rates = [0.0; 2];
        // Far above the reference: e = -1, delta = -kp e > 0 beyond a 1 mm limit; -ki e < 0
        // pulls it back, so the integral keeps running.
        let input = DepthInput {
            t: 0.0,
            x: [0.0; 4],
            aux: &aux,
            reference: [1.0, 0.0, 0.0, 0.0],
            foil: Default::default(),
            camber_max: 1e-3,
            sin_cos_theta: None,
        };
        let c = law.command(&input, &mut rates).unwrap();
        assert!(c.delta < -1e-3 || c.delta > 1e-3);
        let pushes = (-law.gains().ki * -1.0) * c.delta > 0.0;
        assert_eq!(rates[0] == 0.0, pushes);
        let aux = [-100.0, -1.0];
        let input = DepthInput { aux: &aux, ..input };
        let c = law.command(&input, &mut rates).unwrap();
        // ki < 0 and a large negative integral give delta < 0; integrating e = -1 adds
        // -ki e = -0.135 < 0 per second: further out, so held.
        assert!(c.delta < -1e-3, "{}", c.delta);
        assert_eq!(rates[0], 0.0);
        let free = DepthInput { camber_max: f64::INFINITY, ..input };
        law.command(&free, &mut rates).unwrap();
        assert_eq!(rates[0], -1.0);
    }

    #[test]
    fn bad_gains_are_refused_with_their_names() {
        let name = |e: ControlError| match e {
            ControlError::Param(p) => p.field,
            other => panic!("{other:?}"),
        };
        let d = DepthPidGains::default();
        assert_eq!(name(DepthPid::new(DepthPidGains { tau_d: 0.0, ..d }).unwrap_err()), "tau_d_s");
        assert_eq!(name(DepthPid::new(DepthPidGains { kd: f64::NAN, ..d }).unwrap_err()), "kd");
        let c = CascadedGains::default();
        assert_eq!(name(CascadedPid::new(CascadedGains { theta_max: 1.6, ..c }).unwrap_err()), "theta_max_rad");
        assert_eq!(name(CascadedPid::new(CascadedGains { kw: f64::INFINITY, ..c }).unwrap_err()), "kw");
        let analysis = analyze(&paper()).unwrap();
        assert_eq!(name(DepthPid::tuned(&analysis, -1.0).unwrap_err()), "bandwidth_rad_s");
        assert_eq!(name(CascadedPid::tuned(&analysis, 0.5, 0.0).unwrap_err()), "theta_max_rad");
    }
}
