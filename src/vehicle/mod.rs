//! The vehicle: its file (Appendix parameters with provenance), the crossflow
//! integrals, and the nonlinear dive-plane model of Eq. (1), (5), (6).

mod crossflow;
mod model;
mod params;

pub use crossflow::{BreadthProfile, ProfileError};
pub use model::{idx, Forcing, VehicleModel, STATE_NAMES};
pub use params::{
    Camber, Crossflow, FoilModelKind, FoilsParams, Hydrodynamics, Limits, MassProperties, Param, Reference, Source,
    Stations, VehicleParams, SCALABLE,
};
