//! Surface-wave disturbances: Eq. (2) and the Section C wave.
//!
//! `f_d = F_d e^{-k z} sin(omega t + alpha_f)` (N), `m_d = M_d e^{-k z} sin(omega t + alpha_m)` [N m],
//! `z'_f = W_f sin(omega t + alpha_w)` [m/s]. Eq. (2)'s cosine form is the same with the phase
//! advanced by 90 deg. The force and moment enter Eq. (1) beside Z_δ δ and m_p, so they act
//! through the mass matrix (d_1, d_2 of Eq. 5); z'_f enters the depth kinematics.

use crate::vehicle::Forcing;

/// A single-frequency surface-wave disturbance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveDisturbance {
    /// omega_o [rad/s].
    pub frequency: f64,
    /// Depth decay k [1/m] in e^{-k z}.
    pub decay: f64,
    /// F_d (N).
    pub force_amplitude: f64,
    /// alpha_f (rad).
    pub force_phase: f64,
    /// M_d [N m].
    pub moment_amplitude: f64,
    /// alpha_m (rad).
    pub moment_phase: f64,
    /// Fluid vertical velocity amplitude [m/s].
    pub fluid_velocity_amplitude: f64,
    /// Its phase (rad).
    pub fluid_velocity_phase: f64,
}

impl WaveDisturbance {
    /// The Section C wave of the paper.
    pub fn paper_section_c() -> Self {
        Self {
            frequency: 5.817,
            decay: 0.1,
            force_amplitude: 0.3075,
            force_phase: -std::f64::consts::PI,
            moment_amplitude: 0.3512,
            moment_phase: 70f64.to_radians(),
            fluid_velocity_amplitude: 0.03,
            fluid_velocity_phase: 0.0,
        }
    }

    /// (f_d, m_d, z'_f) at time `t` (s) and depth `z` (m).
    pub fn at(&self, t: f64, z: f64) -> Forcing<f64> {
        let decay = (-self.decay * z).exp();
        let wt = self.frequency * t;
        Forcing {
            heave: self.force_amplitude * decay * (wt + self.force_phase).sin(),
            pitch: self.moment_amplitude * decay * (wt + self.moment_phase).sin(),
            zdot_fluid: self.fluid_velocity_amplitude * (wt + self.fluid_velocity_phase).sin(),
        }
    }
}
