//! diveplane: simulation and fin control of the dive-plane (heave and pitch) motion of
//! small bio-inspired underwater vehicles, after Singh & Bandyopadhyay, "Biologically-Inspired
//! Bodies Under Surface Waves, Part 2: Theoretical Control of Maneuvering" (ASME J. Fluids
//! Eng., 1999).
//!
//! The layout follows the paper: [`vehicle`] (Eq. 1, 5, 6, the camber actuator and the fin
//! planform), [`analysis`] (Eq. 40-43), [`control`] (the command generators of Eq. 8, the
//! adaptive sliding-mode law of Eq. 9-20, the discrete pitch model and adaptive predictive
//! law of Eq. 21-38, the dorsal-only law of Eq. 44-57, and a reference governor for camber
//! limits), [`disturbance`] (Eq. 2 and Section C), [`foils`] (Eq. 3-4), [`sim`] (integrators
//! on a step API and the one closed loop of Fig. 2), [`scenario`] (input files and metrics)
//! and [`output`] (CSV and figure panels); [`tuning`] is the one tuning procedure every law
//! is tuned by.
//!
//! The closed loop is built from parts, so a law of your own plugs in beside the paper's:
//!
//! ```
//! use diveplane::prelude::*;
//!
//! // A proportional-derivative law on depth, for illustration.
//! #[derive(Clone)]
//! struct DepthPd;
//! impl DepthLaw for DepthPd {
//!     fn name(&self) -> &'static str { "depth_pd" }
//!     fn command(&self, i: &DepthInput, _rates: &mut [f64]) -> Result<DepthCommand, LawError> {
//!         let e = i.x[0] - i.reference[0];
//!         let e_dot = -3.6 * i.x[3].sin() + i.x[1] * i.x[3].cos() - i.reference[1];
//!         Ok(DepthCommand::new(-(0.02 * e + 0.01 * e_dot), i.x[0]))
//!     }
//! }
//!
//! let vehicle = VehicleParams::load(std::path::Path::new("../../vehicles/paper.toml")).unwrap();
//! let plant = VehicleModel::new(&vehicle);
//! let command = CommandGenerator::FourthOrder { lambda: 0.45, initial_depth: 0.0, target_depth: 1.0 };
//! let closed = ClosedLoop::new(plant, DepthPd, command).unwrap();
//! let run = closed.run(Rk4::new(1e-3), [0.0; 4], Sampling { t_end: 2.0, dt: 0.1 });
//! assert_eq!(run.samples.len(), 21);
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod config;
pub mod control;
pub mod disturbance;
pub mod foils;
pub mod math;
pub mod output;
pub mod param;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod tuning;
pub mod vehicle;

/// The types most programs need: the vehicle, the laws and their traits, the closed loop
/// and its steppers, and scenarios.
pub mod prelude {
    pub use crate::analysis::{analyze, LinearAnalysis};
    pub use crate::control::{
        AdaptivePredictive, AdaptiveSliding, CommandGenerator, ControlError, DepthCommand, DepthInput, DepthLaw,
        DorsalOnlyController, DorsalOnlyGains, HeldFoils, LawError, PitchLaw, PitchRequest, Switching,
    };
    pub use crate::disturbance::{Calm, Disturbance, RegularWave, WaveDisturbance};
    pub use crate::foils::{FlapMode, FoilCoefficientModel, FoilForcing, FoilPair, FoilSettings};
    pub use crate::scenario::{RunResult, Scenario, Summary};
    pub use crate::sim::{
        ClosedLoop, DormandPrince, LoopRun, PitchSetpoint, Rk4, Sample, Sampling, SimError, Simulation, Tolerances,
    };
    pub use crate::vehicle::{CamberActuator, VehicleModel, VehicleParams};
}
