//! `[controller.depth] law = "adaptive_sliding"`: the adaptive sliding-mode depth law of
//! Eq. (9)-(20) (`crate::control::adaptive_sliding`), the depth half of a combined controller.

use super::{control_error, ScenarioDepthLaw};
use crate::config::ConfigError;
use crate::control::{AdaptiveSliding, SlidingGains};
use crate::scenario::file::yes;
use crate::vehicle::VehicleModel;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The adaptive sliding-mode depth law of Eq. (9)-(20).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingSpec {
    /// lambda of S = e' + lambda e [1/s].
    pub lambda: f64,
    /// mu [1/s].
    pub mu: f64,
    /// k_1, the bound on |Delta alpha| [m of camber].
    pub k1: f64,
    /// epsilon of K = k_1 + epsilon [m of camber].
    pub epsilon: f64,
    /// Boundary layer phi [m/s]: sat(S/phi) instead of sgn(S).
    #[serde(default)]
    pub boundary_layer_m_s: Option<f64>,
    /// L_1 (diagonal) for eta on psi = (w, q, sin theta).
    pub l1: [f64; 3],
    /// L_2 for F_d1.
    pub l2: f64,
    /// L_3 for F_d2.
    pub l3: f64,
    /// The known wave frequency omega_o [rad/s].
    pub wave_frequency_rad_s: f64,
    /// Which foil forcing Eq. (13) cancels: `instantaneous` (as printed) or `cycle_mean`.
    #[serde(default)]
    pub foil_feedforward: crate::control::FoilFeedforward,
    /// Bounds on |eta^_1..3|, |F^_d1|, |F^_d2| for projection (default: unbounded).
    #[serde(default)]
    pub estimate_max: Option<[f64; 5]>,
    /// Hold the adaptation while the camber is at its limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Initial eta^ (default 0).
    #[serde(default)]
    pub initial_eta: [f64; 3],
    /// Initial (F^_d1, F^_d2) (default 0).
    #[serde(default)]
    pub initial_fd: [f64; 2],
}

/// The law of `d`, with its errors under `controller.depth`.
pub(super) fn build(path: &Path, d: &SlidingSpec, model: VehicleModel) -> Result<ScenarioDepthLaw, ConfigError> {
    let gains = SlidingGains {
        lambda: d.lambda,
        mu: d.mu,
        k1: d.k1,
        epsilon: d.epsilon,
        boundary_layer: d.boundary_layer_m_s,
        l1: d.l1,
        l2: d.l2,
        l3: d.l3,
        omega_o: d.wave_frequency_rad_s,
        foil_feedforward: d.foil_feedforward,
        estimate_max: d.estimate_max,
        anti_windup: d.anti_windup,
    };
    let e = [d.initial_eta[0], d.initial_eta[1], d.initial_eta[2], d.initial_fd[0], d.initial_fd[1]];
    let law = AdaptiveSliding::new(model, gains, e).map_err(|e| control_error(path, "controller.depth", e))?;
    Ok(ScenarioDepthLaw::new(law))
}
