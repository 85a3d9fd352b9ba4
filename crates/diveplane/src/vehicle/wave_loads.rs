//! Wave loads in the relative-velocity formulation (docs/waves.md): the body's own
//! state (w, q) is its motion relative to the earth, the hydrodynamic reactions of
//! Eq. (1) (the linear derivatives, the crossflow drag and the added mass) act on the
//! motion relative to the water, and the incident wave adds its Froude-Krylov force.
//!
//! With the incident normal velocity along the body fitted as `w_f(x) = w̄ - x q_f`
//! (least squares over the length, exact for the force and the moment), the relative
//! velocities are `w_r = w - w̄`, `q_r = q - q_f`, and the Eq. (1) rows gain
//! ```text
//! heave: m ∂w̄/∂t  - Z_wdot Dw̄/Dt - Z_qdot Dq_f/Dt - Z_w w̄ - Z_q q_f
//! pitch: I_f ∂q_f/∂t - M_wdot Dw̄/Dt - M_qdot Dq_f/Dt - M_w w̄ - M_q q_f
//! ```
//! (Froude-Krylov with the local acceleration ∂/∂t at a fixed point, so `omega²` for a
//! component; added mass with the rate seen by the moving body D/Dt, so `omega omega_e`;
//! `m = rho V` for a neutrally buoyant body; `I_f` the displaced water's pitch inertia;
//! the crossflow integral at (w_r, q_r)). The depth kinematics are `z' = w cos θ - U sin θ`:
//! the fluid velocity is not added there, since w is already absolute. The `M_w w̄` term
//! is the Munk moment of the orbital flow.
//!
//! The paper's own reading of Section C (Eq. 2: given f_d, m_d and z'_f in the
//! kinematics, damping on the state's w) stays in [`VehicleModel::rhs`] and
//! `crate::disturbance::WaveDisturbance`.

use super::model::{Forcing, VehicleModel};

/// The incident flow at the body, fitted along its length (positive down, as w; SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowKinematics {
    /// Length-averaged vertical fluid velocity w̄ (m/s).
    pub w: f64,
    /// The fluid's equivalent pitch rate q_f = -d w_f/dx (rad/s), from the first moment.
    pub q: f64,
    /// ∂w̄/∂t at fixed points in the earth frame (m/s²), for the Froude-Krylov force.
    pub w_rate_local: f64,
    /// ∂q_f/∂t at fixed points (rad/s²).
    pub q_rate_local: f64,
    /// Dw̄/Dt as seen by the moving body (m/s²), for the added-mass force.
    pub w_rate_body: f64,
    /// Dq_f/Dt as seen by the moving body (rad/s²).
    pub q_rate_body: f64,
}

impl VehicleModel {
    /// The force (N, down) and moment (N m, nose up) of the incident flow on the body held
    /// at rest in the moving frame (w = q = 0): Froude-Krylov, added mass and the linear
    /// damping of the fluid's velocity, without the (quadratic) crossflow drag.
    pub fn flow_excitation(&self, flow: &FlowKinematics) -> (f64, f64) {
        let c = self.coefficients();
        let ma = &self.added_mass;
        let z_q = c.z_q_net - self.mass * self.speed;
        let m_q = c.m_q_net + self.mass * self.x_gb * self.speed;
        let heave = self.mass * flow.w_rate_local + ma[0][0] * flow.w_rate_body + ma[0][1] * flow.q_rate_body
            - c.z_w * flow.w
            - z_q * flow.q;
        let pitch = self.displaced_pitch_inertia * flow.q_rate_local
            + ma[1][0] * flow.w_rate_body
            + ma[1][1] * flow.q_rate_body
            - c.m_w * flow.w
            - m_q * flow.q;
        (heave, pitch)
    }

    /// The right-hand side in the relative-velocity formulation: `forcing` holds the
    /// control and the excitation of [`Self::flow_excitation`] (its `zdot_fluid` is not
    /// used), and the crossflow drag acts on the velocity relative to `flow`.
    pub fn rhs_in_flow(&self, x: [f64; 4], forcing: Forcing<f64>, flow: &FlowKinematics) -> [f64; 4] {
        let forcing = Forcing { zdot_fluid: 0.0, ..forcing };
        self.rhs_with_crossflow(x, forcing, x[1] - flow.w, x[2] - flow.q)
    }

    /// [`Self::rhs_in_flow`] through [`PlantModel::rhs_moments`] (the closed loop's path).
    ///
    /// [`PlantModel::rhs_moments`]: diveplane_core::model::PlantModel::rhs_moments
    pub fn rhs_in_flow_moments(
        &self,
        x: [f64; 4],
        forcing: Forcing<f64>,
        flow: &FlowKinematics,
        sin_cos_theta: (f64, f64),
    ) -> [f64; 4] {
        let forcing = Forcing { zdot_fluid: 0.0, ..forcing };
        self.rhs_moments(x, forcing, x[1] - flow.w, x[2] - flow.q, sin_cos_theta)
    }
}
