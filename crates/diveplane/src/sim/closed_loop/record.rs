//! What a run of the closed loop records: one output [`Sample`] per sample time, and one
//! [`CycleLog`] per flap cycle of the discrete pitch law (Eq. 35-38).

use crate::control::{MAX_DIAGNOSTICS, MAX_ESTIMATES};

/// One output sample, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Depth (m).
    pub z: f64,
    /// Heave velocity (m/s).
    pub w: f64,
    /// Pitch rate (rad/s).
    pub q: f64,
    /// Pitch (rad).
    pub theta: f64,
    /// The output the depth law controls (m): z_a = C~x for Eq. (56), z for Eq. (13).
    pub z_a: f64,
    /// Reference y_r the law tracks (m).
    pub y_r: f64,
    /// The command generator's reference (m); y_r lags it when a governor holds it back.
    pub y_cmd: f64,
    /// Camber applied by the actuator (m).
    pub delta: f64,
    /// Camber the law commanded (m).
    pub delta_cmd: f64,
    /// Whether the camber actuator was at a limit.
    pub camber_at_limit: bool,
    /// The depth law's own outputs, in [`DepthLaw::diagnostics`](crate::control::DepthLaw::diagnostics) order (zeros beyond).
    pub diagnostics: [f64; MAX_DIAGNOSTICS],
    /// Wave heave force f_d (N).
    pub f_d: f64,
    /// Wave pitch moment m_d (N m).
    pub m_d: f64,
    /// Fluid vertical velocity (m/s).
    pub zdot_f: f64,
    /// Foil normal force f_p (N).
    pub f_p: f64,
    /// Foil moment m_p (N m).
    pub m_p: f64,
    /// Strouhal numbers of the two foils.
    pub st: [f64; 2],
    /// Tip travels A_1, A_2 (m).
    pub tip: [f64; 2],
    /// Pitch set point theta* (rad).
    pub theta_star: f64,
}

/// What one flap cycle did, logged at its start t = k T_p.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleLog {
    /// Cycle index k.
    pub k: usize,
    /// Time k T_p (s).
    pub t: f64,
    /// theta~(k) = theta - theta* (rad).
    pub theta_err: f64,
    /// St_1, St_2 applied over the cycle.
    pub st: [f64; 2],
    /// A_1, A_2 applied (m).
    pub tip: [f64; 2],
    /// St_1, St_2 the pitch law asked for, St* + St~(k), before the foils' limits.
    pub st_requested: [f64; 2],
    /// Whether a limit clipped the request.
    pub clipped: bool,
    /// A-priori one-step prediction error (rad), from k = 1.
    pub prediction_error: Option<f64>,
    /// The pitch law's estimate after the update, in [`PitchLaw::estimates`](crate::control::PitchLaw::estimates) order (zeros
    /// beyond).
    pub estimate: [f64; MAX_ESTIMATES],
}
