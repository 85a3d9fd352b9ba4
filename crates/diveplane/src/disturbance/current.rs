//! A steady, uniform vertical current (`kind = "current"`), in the relative-velocity
//! formulation of docs/waves.md: the water moves down at `w_c` (m/s, positive down as w
//! and z), so the plant's damping, crossflow and Munk moment act on `w - w_c` while the
//! depth kinematics keep the absolute w. With no acceleration there is no Froude-Krylov or
//! added-mass load. The body-normal component is taken as `w_c`, the same small-angle
//! projection the seas use.
//!
//! A horizontal current is left out on purpose: it moves the vehicle over the ground but
//! not relative to the water, and the dive-plane model (U is the speed through the water)
//! sees only the latter.

use super::{Disturbance, DisturbanceKind, Formulation, SeaBody};
use crate::param::{check, ParamError};
use crate::vehicle::{FlowKinematics, Forcing};
use serde::{Deserialize, Serialize};

/// The largest vertical current accepted (m/s): the strongest measured in the ocean, in
/// large internal solitary waves, are of this order; open-ocean up- and downwelling is
/// below 1 mm/s.
pub const MAX_VERTICAL_CURRENT: f64 = 0.5;

/// A steady vertical current: the file spec and the model at once (its units are the
/// model's).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyCurrent {
    /// Vertical water velocity w_c (m/s, positive down), |w_c| <= 0.5 and at most a
    /// quarter of the vehicle's speed through the water.
    pub vertical_m_s: f64,
}

impl DisturbanceKind for SteadyCurrent {
    type Built = SteadyCurrent;

    fn formulation(&self) -> Formulation {
        Formulation::IncidentFlow
    }

    fn build(&self, body: &SeaBody) -> Result<SteadyCurrent, ParamError> {
        let w = self.vertical_m_s;
        check("vertical_m_s", w.abs() <= MAX_VERTICAL_CURRENT, "within +-0.5 m/s (the strongest ocean vertical currents)", w)?;
        // The crossflow and linear derivatives are small-angle models of the flow's angle of
        // attack atan(w_c / U); a current as fast as the vehicle is far outside them.
        let u = body.speed_m_s;
        check("vertical_m_s", w.abs() <= 0.25 * u, "at most a quarter of the vehicle's speed (an angle of attack within 14 deg)", w)?;
        Ok(*self)
    }
}

impl Disturbance for SteadyCurrent {
    fn at(&self, _t: f64, _z: f64) -> Forcing<f64> {
        Forcing::default()
    }

    fn flow(&self, _t: f64, _z: f64) -> Option<FlowKinematics> {
        Some(FlowKinematics { w: self.vertical_m_s, ..FlowKinematics::default() })
    }

    fn describe(&self) -> String {
        let w = self.vertical_m_s;
        format!("current {} m/s {}", w.abs(), if w >= 0.0 { "down" } else { "up" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_current_is_a_uniform_flow_with_no_acceleration() {
        let c = SteadyCurrent { vertical_m_s: 0.1 }.build(&SeaBody::default()).unwrap();
        let f = c.flow(3.0, 1.5).unwrap();
        assert_eq!(f, FlowKinematics { w: 0.1, ..FlowKinematics::default() });
        assert_eq!(c.at(3.0, 1.5), Forcing::default());
        assert_eq!(c.describe(), "current 0.1 m/s down");
        for bad in [0.6, -0.51, f64::NAN, f64::INFINITY] {
            assert_eq!(SteadyCurrent { vertical_m_s: bad }.build(&SeaBody::default()).unwrap_err().field, "vertical_m_s");
        }
        let slow = SeaBody { speed_m_s: 0.2, ..SeaBody::default() };
        assert!(SteadyCurrent { vertical_m_s: 0.1 }.build(&slow).is_err());
    }
}
