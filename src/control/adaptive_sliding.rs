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

use crate::vehicle::{Forcing, VehicleModel};

/// Gains of Eq. (13)-(19).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingGains {
    /// lambda > 0 of Eq. (9) (1/s).
    pub lambda: f64,
    /// mu > 0 of Eq. (13) (1/s).
    pub mu: f64,
    /// k_1 >= |Delta alpha| bound of Eq. (19) (m of camber).
    pub k1: f64,
    /// epsilon > 0 of Eq. (18) (m of camber).
    pub epsilon: f64,
    /// Optional boundary layer phi (m/s): sat(S/phi) instead of sgn(S).
    pub boundary_layer: Option<f64>,
    /// L_1 (diagonal) of Eq. (15)-(17).
    pub l1: [f64; 3],
    /// L_2.
    pub l2: f64,
    /// L_3.
    pub l3: f64,
    /// Known wave frequency omega_o (rad/s).
    pub omega_o: f64,
    /// Optional camber limit (m).
    pub camber_limit: Option<f64>,
}

/// A gain that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} must be {requirement}, got {value}")]
pub struct SlidingGainError {
    /// Gain name.
    pub name: &'static str,
    /// What it must be.
    pub requirement: &'static str,
    /// Its value.
    pub value: f64,
}

/// Number of adapted parameters: eta (3), F_d1, F_d2.
pub const ESTIMATES: usize = 5;

/// One evaluation of Eq. (13) and (17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingOutput {
    /// Camber applied (m).
    pub delta: f64,
    /// S (m/s).
    pub s: f64,
    /// d/dt of (eta^1, eta^2, eta^3, F^_d1, F^_d2).
    pub estimate_rates: [f64; ESTIMATES],
}

/// The controller on a nominal model.
#[derive(Clone, Debug)]
pub struct AdaptiveSliding {
    model: VehicleModel,
    b21: f64,
    gains: SlidingGains,
}

impl AdaptiveSliding {
    /// Builds the law; B_21 is the nominal camber effectiveness on w'.
    pub fn new(model: VehicleModel, gains: SlidingGains) -> Result<Self, SlidingGainError> {
        let positive = [
            ("lambda", gains.lambda),
            ("mu", gains.mu),
            ("epsilon", gains.epsilon),
            ("l2", gains.l2),
            ("l3", gains.l3),
            ("wave_frequency_rad_s", gains.omega_o),
        ];
        for (name, value) in positive.into_iter().chain(gains.l1.iter().map(|&v| ("l1", v))) {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SlidingGainError { name, requirement: "positive", value });
            }
        }
        if !(gains.k1 >= 0.0 && gains.k1.is_finite()) {
            return Err(SlidingGainError { name: "k1", requirement: "non-negative", value: gains.k1 });
        }
        for (name, v) in [("boundary_layer", gains.boundary_layer), ("camber_limit", gains.camber_limit)] {
            if let Some(value) = v {
                if !(value > 0.0) {
                    return Err(SlidingGainError { name, requirement: "positive", value });
                }
            }
        }
        let b21 = model.camber_column()[1];
        Ok(Self { model, b21, gains })
    }

    /// The gains.
    pub fn gains(&self) -> &SlidingGains {
        &self.gains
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
        let [z, w, q, theta] = *x;
        let (s_th, c_th) = theta.sin_cos();
        let u = self.model.speed;
        let g = &self.gains;
        let e = z - reference[0];
        let e_dot = -u * s_th + w * c_th - reference[1];
        let s = e_dot + g.lambda * e;
        let w_dot = self.model.rhs(*x, Forcing { heave: foil.0, pitch: foil.1, zdot_fluid: 0.0 })[1];
        let kinematic = -u * q * c_th - w * q * s_th - reference[2] + g.lambda * e_dot;
        let alpha = w_dot / self.b21 + kinematic / (self.b21 * c_th);
        let psi = [w, q, s_th];
        let (cw, sw) = ((g.omega_o * t).cos(), (g.omega_o * t).sin());
        let switching = match g.boundary_layer {
            Some(phi) => (s / phi).clamp(-1.0, 1.0),
            None => s.signum() * f64::from(u8::from(s != 0.0)),
        };
        let k = g.k1 + g.epsilon;
        let eta_psi = est[0] * psi[0] + est[1] * psi[1] + est[2] * psi[2];
        let raw = -alpha - eta_psi - est[3] * cw - est[4] * sw - g.mu * s - k * switching;
        let delta = g.camber_limit.map_or(raw, |l| raw.clamp(-l, l));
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
