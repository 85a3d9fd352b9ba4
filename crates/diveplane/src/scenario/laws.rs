//! The laws a scenario file can name, as one enum per role so that a scenario's loop
//! has a single static type. A new law adds a variant here and a spec in `file.rs`.

use crate::control::lqr::LqiDepth;
use crate::control::pid::{CascadedPid, DepthPid};
use crate::control::{
    AdaptivePredictive, AdaptiveSliding, ControlError, DepthCommand, DepthInput, DepthLaw, Diagnostic,
    DorsalOnlyController, HeldFoils, PitchLaw, PitchRequest,
};

/// A depth law named by a scenario.
#[derive(Clone, Debug)]
pub enum ScenarioDepthLaw {
    /// Eq. (56), the dorsal-only law for the non-minimum-phase vehicle.
    DorsalOnly(DorsalOnlyController),
    /// Eq. (13) with the adaptation of Eq. (17).
    AdaptiveSliding(AdaptiveSliding),
    /// Baseline depth PID.
    Pid(DepthPid),
    /// Baseline cascaded depth-to-pitch PID.
    CascadedPid(CascadedPid),
    /// Baseline LQI.
    Lqi(LqiDepth),
}

/// Calls `$f` on whichever law the enum holds.
macro_rules! each_law {
    ($self:expr, $l:ident => $e:expr) => {
        match $self {
            ScenarioDepthLaw::DorsalOnly($l) => $e,
            ScenarioDepthLaw::AdaptiveSliding($l) => $e,
            ScenarioDepthLaw::Pid($l) => $e,
            ScenarioDepthLaw::CascadedPid($l) => $e,
            ScenarioDepthLaw::Lqi($l) => $e,
        }
    };
}

impl DepthLaw for ScenarioDepthLaw {
    fn name(&self) -> &'static str {
        each_law!(self, l => l.name())
    }
    fn aux_names(&self) -> &'static [&'static str] {
        each_law!(self, l => l.aux_names())
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        each_law!(self, l => l.initial_aux(aux))
    }
    fn adapted(&self) -> &'static [usize] {
        each_law!(self, l => l.adapted())
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        each_law!(self, l => l.diagnostics())
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, ControlError> {
        each_law!(self, l => l.command(input, aux_rates))
    }
}

/// A pitch law named by a scenario.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per loop
pub enum ScenarioPitchLaw {
    /// Foils held at St*, or no foils at all.
    Held(HeldFoils),
    /// Eq. (34)-(38).
    AdaptivePredictive(AdaptivePredictive),
}

impl PitchLaw for ScenarioPitchLaw {
    fn name(&self) -> &'static str {
        match self {
            Self::Held(l) => l.name(),
            Self::AdaptivePredictive(l) => l.name(),
        }
    }
    fn is_active(&self) -> bool {
        match self {
            Self::Held(l) => l.is_active(),
            Self::AdaptivePredictive(l) => l.is_active(),
        }
    }
    fn cycle(&mut self, theta_err: f64) -> PitchRequest {
        match self {
            Self::Held(l) => l.cycle(theta_err),
            Self::AdaptivePredictive(l) => l.cycle(theta_err),
        }
    }
    fn applied(&mut self, st_deviation: [f64; 2]) {
        match self {
            Self::Held(l) => l.applied(st_deviation),
            Self::AdaptivePredictive(l) => l.applied(st_deviation),
        }
    }
    fn estimates(&self) -> &'static [Diagnostic] {
        match self {
            Self::Held(l) => l.estimates(),
            Self::AdaptivePredictive(l) => l.estimates(),
        }
    }
    fn estimate_values(&self, out: &mut [f64]) {
        match self {
            Self::Held(l) => l.estimate_values(out),
            Self::AdaptivePredictive(l) => l.estimate_values(out),
        }
    }
}
