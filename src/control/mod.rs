//! Controllers and command generators: Eq. (8), and the dorsal-only law of Eq. (44)-(57).

pub mod command;
pub mod dorsal_only;

pub use command::{CommandError, CommandGenerator};
pub use dorsal_only::{
    ControlError, DorsalOnlyController, DorsalOnlyGains, DorsalOutput, LieTerms, Switching,
};
