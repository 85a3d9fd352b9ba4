//! Controllers and command generators: Eq. (8); the adaptive sliding-mode depth law,
//! Eq. (9)-(20); the discrete pitch model and adaptive predictive Strouhal law, Eq. (21)-(38);
//! and the dorsal-only law of Eq. (44)-(57).

pub mod adaptive_predictive;
pub mod adaptive_sliding;
pub mod command;
pub mod dorsal_only;
pub mod pitch_model;

pub use command::{CommandError, CommandGenerator};
pub use dorsal_only::{ControlError, DorsalOnlyController, DorsalOnlyGains, DorsalOutput, LieTerms, Switching};
