//! The adaptive sliding-mode depth controller, Eq. (9)-(20): its design half, which checks
//! the gains. The run-time law of Eq. (13) and (17) is `diveplane-core`'s
//! [`AdaptiveSlidingLaw`], which the vehicle computer runs.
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

use super::law::{DepthCommand, DepthInput, DepthLaw, Diagnostic, LawError, MAX_SWITCHING};
use super::ControlError;
use crate::vehicle::VehicleModel;
pub use diveplane_core::laws::adaptive_sliding::{
    AdaptiveSlidingLaw, FoilFeedforward, SlidingGains, SlidingOutput, ESTIMATES,
};

/// The controller on a nominal model: the run-time [`AdaptiveSlidingLaw`] (which it derefs
/// to), with checked gains.
#[derive(Clone, Debug)]
pub struct AdaptiveSliding {
    law: AdaptiveSlidingLaw,
}

impl std::ops::Deref for AdaptiveSliding {
    type Target = AdaptiveSlidingLaw;
    fn deref(&self) -> &AdaptiveSlidingLaw {
        &self.law
    }
}

impl AdaptiveSliding {
    /// Builds the law, with its initial estimates (eta^, F^_d1, F^_d2) from `gains`; B_21 is
    /// the nominal camber effectiveness on w'. Names in errors are the scenario's field names.
    pub fn new(model: VehicleModel, gains: SlidingGains) -> Result<Self, ControlError> {
        let (eta, fd) = (gains.initial_eta, gains.initial_fd);
        let initial = [eta[0], eta[1], eta[2], fd[0], fd[1]];
        crate::param::positive("lambda", gains.lambda)?;
        crate::param::positive("mu", gains.mu)?;
        crate::param::positive("epsilon", gains.epsilon)?;
        crate::param::positive("l2", gains.l2)?;
        crate::param::positive("l3", gains.l3)?;
        crate::param::positive("wave_frequency_rad_s", gains.omega_o)?;
        for v in gains.l1 {
            crate::param::positive("l1", v)?;
        }
        crate::param::non_negative("k1", gains.k1)?;
        if let Some(phi) = gains.boundary_layer {
            crate::param::positive("boundary_layer_m_s", phi)?;
        }
        if let Some(b) = gains.set_for_b21 {
            crate::param::positive("set_for_b21", b)?;
        }
        for v in gains.estimate_max.into_iter().flatten() {
            crate::param::positive("estimate_max", v)?;
        }
        for (i, v) in initial.into_iter().enumerate() {
            let field = if i < 3 { "initial_eta" } else { "initial_fd" };
            crate::param::finite(field, v)?;
        }
        Ok(Self { law: AdaptiveSlidingLaw::new(model.plant().clone(), gains) })
    }

    /// The run-time law, as the vehicle computer holds it.
    pub fn law(&self) -> &AdaptiveSlidingLaw {
        &self.law
    }
}

impl DepthLaw for AdaptiveSliding {
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn aux_names(&self) -> &'static [&'static str] {
        self.law.aux_names()
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        self.law.initial_aux(aux)
    }
    fn adapted(&self) -> &'static [usize] {
        self.law.adapted()
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        self.law.diagnostics()
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        self.law.command(input, aux_rates)
    }
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        self.law.switching(input, out)
    }
}
