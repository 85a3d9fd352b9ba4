//! The adaptive sliding-mode depth controller, Eq. (9)-(20).
//!
//! `S = e' + lambda e` with `e = z - y_r` (Eq. 9), and
//! `S' = cos(theta) B_21 [alpha + Delta alpha + eta^T psi + F_d1 cos(omega_o t) + F_d2 sin(omega_o t) + delta]`
//! (Eq. 12). The known part alpha comes from the nominal model, including the known foil
//! force and moment f_p, m_p. The regressor is `psi(x) = (w, q, sin theta)`: eta stands for
//! the errors of the heave row's linear and restoring coefficients (scaled by B_21).
//! The law is Eq. (13) with `K = k_1 + epsilon` (Eq. 18-19), sgn(S) or sat(S/phi), and the
//! adaptation laws of Eq. (17). The fluid velocity z'_f is unknown, so e' uses the model's
//! kinematics `-U sin theta + w cos theta`.

//! With actuator limits, adaptation is held while the camber is past its limit, and the
//! estimates can be projected onto a box (anti-windup). The flap-aware option feeds
//! forward only the cycle-mean foil force of Eq. (3).

use crate::law::{DepthCommand, DepthInput, DepthLaw, Diagnostic, LawError, MAX_SWITCHING, SLIDING_VARIABLE};
use crate::math::{cos, sin, sin_cos};
use crate::model::{Forcing, PlantModel};

/// Which part of the known foil forcing Eq. (13) cancels through the fins.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(rename_all = "snake_case"))]
pub enum FoilFeedforward {
    /// f_p and m_p as they are, flap-frequency harmonics included (Eq. 13 as printed).
    #[default]
    Instantaneous,
    /// Only the cycle-mean F_i0, M_i0 of Eq. (3); the vehicle's inertia filters the harmonics.
    CycleMean,
}

/// Gains of Eq. (13)-(19) and the initial estimates, as a scenario's
/// `[controller.depth] law = "adaptive_sliding"` gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize, serde::Serialize), serde(deny_unknown_fields))]
pub struct SlidingGains {
    /// lambda > 0 of Eq. (9), S = e' + lambda e (1/s).
    pub lambda: f64,
    /// mu > 0 of Eq. (13) (1/s).
    pub mu: f64,
    /// k_1 >= |Delta alpha| bound of Eq. (19) (m of camber).
    pub k1: f64,
    /// epsilon > 0 of Eq. (18), K = k_1 + epsilon (m of camber).
    pub epsilon: f64,
    /// Optional boundary layer phi (m/s): sat(S/phi) instead of sgn(S).
    #[cfg_attr(feature = "serde", serde(default, rename = "boundary_layer_m_s"))]
    pub boundary_layer: Option<f64>,
    /// L_1 (diagonal) of Eq. (15)-(17), for eta on psi = (w, q, sin theta).
    pub l1: [f64; 3],
    /// L_2, for F_d1.
    pub l2: f64,
    /// L_3, for F_d2.
    pub l3: f64,
    /// Known wave frequency omega_o (rad/s).
    #[cfg_attr(feature = "serde", serde(rename = "wave_frequency_rad_s"))]
    pub omega_o: f64,
    /// Which foil forcing Eq. (13) cancels: `instantaneous` (as printed) or `cycle_mean`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub foil_feedforward: FoilFeedforward,
    /// Bounds on |eta^_1..3|, |F^_d1|, |F^_d2| (projection onto a box); None: unbounded.
    #[cfg_attr(feature = "serde", serde(default))]
    pub estimate_max: Option<[f64; ESTIMATES]>,
    /// Hold the adaptation of Eq. (17) while the camber actuator is past its limit (default true).
    #[cfg_attr(feature = "serde", serde(default = "held"))]
    pub anti_windup: bool,
    /// Initial eta^ (default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub initial_eta: [f64; 3],
    /// Initial (F^_d1, F^_d2) (default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub initial_fd: [f64; 2],
    /// The B_21 these gains were set for (1/s^2 per m of camber), as a record: the law does
    /// not use it, but mu, k_1 and epsilon go with 1/B_21 and L_1..L_3 with B_21, so a
    /// scenario warns when its vehicle's B_21 is far from it.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub set_for_b21: Option<f64>,
}

#[cfg(feature = "serde")]
fn held() -> bool {
    true
}

/// Number of adapted parameters: eta (3), F_d1, F_d2.
pub const ESTIMATES: usize = 5;

/// One evaluation of Eq. (13) and (17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingOutput {
    /// Camber the law asks for (m).
    pub delta: f64,
    /// S (m/s).
    pub s: f64,
    /// d/dt of (eta^1, eta^2, eta^3, F^_d1, F^_d2), before projection.
    pub estimate_rates: [f64; ESTIMATES],
}

/// The controller on a nominal model.
#[derive(Clone, Debug)]
pub struct AdaptiveSlidingLaw {
    model: PlantModel,
    b21: f64,
    gains: SlidingGains,
    initial: [f64; ESTIMATES],
}

impl AdaptiveSlidingLaw {
    /// The law on the nominal `model`, with its initial estimates (eta^, F^_d1, F^_d2) from
    /// `gains`; B_21 is the nominal camber effectiveness on w'. The gains are taken as given:
    /// the `diveplane` crate's `AdaptiveSliding::new` checks them.
    pub fn new(model: PlantModel, gains: SlidingGains) -> Self {
        let (eta, fd) = (gains.initial_eta, gains.initial_fd);
        let initial = [eta[0], eta[1], eta[2], fd[0], fd[1]];
        let b21 = model.camber_vector()[1];
        Self { model, b21, gains, initial }
    }

    /// B_21, the nominal camber effectiveness on w' (1/s^2 per m of camber).
    pub fn b21(&self) -> f64 {
        self.b21
    }

    /// The gains.
    pub fn gains(&self) -> &SlidingGains {
        &self.gains
    }

    /// `(e', S)` of Eq. (9) at plant state `x` with `(sin theta, cos theta)` and reference
    /// `[y_r, y_r', ...]`: `e' = -U sin theta + w cos theta - y_r'`, `S = e' + lambda e`.
    fn surface(&self, x: &[f64; 4], (s_th, c_th): (f64, f64), reference: &[f64; 4]) -> (f64, f64) {
        let e = x[0] - reference[0];
        let e_dot = -self.model.speed * s_th + x[1] * c_th - reference[1];
        (e_dot, e_dot + self.gains.lambda * e)
    }

    /// Eq. (13) and (17) at time `t`, plant state `x`, estimates `est`, reference
    /// `[y_r, y_r', y_r'', y_r''']`, and the foils' known force f_p (N) and moment m_p (N m).
    pub fn law(
        &self,
        t: f64,
        x: &[f64; 4],
        est: &[f64; ESTIMATES],
        reference: &[f64; 4],
        foil: (f64, f64),
    ) -> SlidingOutput {
        let [_, w, q, theta] = *x;
        let (s_th, c_th) = sin_cos(theta);
        let u = self.model.speed;
        let g = &self.gains;
        let (e_dot, s) = self.surface(x, (s_th, c_th), reference);
        let w_dot = self.model.rhs(*x, Forcing { heave: foil.0, pitch: foil.1, zdot_fluid: 0.0 })[1];
        let kinematic = -u * q * c_th - w * q * s_th - reference[2] + g.lambda * e_dot;
        let alpha = w_dot / self.b21 + kinematic / (self.b21 * c_th);
        let psi = [w, q, s_th];
        let (cw, sw) = (cos(g.omega_o * t), sin(g.omega_o * t));
        let switching = match g.boundary_layer {
            Some(phi) => (s / phi).clamp(-1.0, 1.0),
            None => s.signum() * f64::from(u8::from(s != 0.0)),
        };
        let k = g.k1 + g.epsilon;
        let eta_psi = est[0] * psi[0] + est[1] * psi[1] + est[2] * psi[2];
        let delta = -alpha - eta_psi - est[3] * cw - est[4] * sw - g.mu * s - k * switching;
        SlidingOutput {
            delta,
            s,
            estimate_rates: [
                psi[0] * s / g.l1[0],
                psi[1] * s / g.l1[1],
                psi[2] * s / g.l1[2],
                s * cw / g.l2,
                s * sw / g.l3,
            ],
        }
    }
}

impl DepthLaw for AdaptiveSlidingLaw {
    fn name(&self) -> &'static str {
        "adaptive_sliding"
    }
    fn aux_names(&self) -> &'static [&'static str] {
        &["eta_w", "eta_q", "eta_theta", "fd1_hat", "fd2_hat"]
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        aux.copy_from_slice(&self.initial);
    }
    fn adapted(&self) -> &'static [usize] {
        // F^_d1, F^_d2: the adapted disturbance estimates the run reports.
        &[3, 4]
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        &[SLIDING_VARIABLE]
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        let est: [f64; ESTIMATES] = core::array::from_fn(|i| input.aux[i]);
        let foil = match self.gains.foil_feedforward {
            FoilFeedforward::Instantaneous => (input.foil.force, input.foil.moment),
            FoilFeedforward::CycleMean => (input.foil.mean_force, input.foil.mean_moment),
        };
        let out = self.law(input.t, &input.x, &est, &input.reference, foil);
        let hold = self.gains.anti_windup && out.delta.abs() > input.camber_max;
        for (i, rate) in out.estimate_rates.iter().enumerate() {
            // Projection onto the box: an estimate at its bound may only move inwards.
            let at_bound = self.gains.estimate_max.is_some_and(|m| est[i].abs() >= m[i] && est[i] * rate > 0.0);
            aux_rates[i] = if hold || at_bound { 0.0 } else { *rate };
        }
        Ok(DepthCommand::new(out.delta, input.x[0]).with_diagnostics(&[out.s]))
    }
    /// The corners of sat(S/phi) at S = -phi and S = +phi, or the jump of sgn(S) at S = 0.
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        let (_, s) = self.surface(&input.x, sin_cos(input.x[3]), &input.reference);
        match self.gains.boundary_layer {
            Some(phi) => {
                (out[0], out[1]) = (s + phi, s - phi);
                2
            }
            None => {
                out[0] = s;
                1
            }
        }
    }
}
