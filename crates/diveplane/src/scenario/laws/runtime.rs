//! The laws of a scenario's loop, one type per role so that the loop has a single static
//! type: any depth law behind a pointer (one virtual call per evaluation, against the law's
//! own hundreds of operations), and the two pitch laws of the combined controller or any
//! other behind a pointer (a law plugged in from outside, e.g. from Python).

use crate::control::{
    AdaptivePredictive, DepthCommand, DepthInput, DepthLaw, Diagnostic, HeldFoils, LawError, PitchLaw, PitchRequest,
    MAX_SWITCHING,
};
use std::any::Any;
use std::fmt::Debug;

/// A depth law as a scenario's loop holds it: any [`DepthLaw`] behind a pointer, so that a
/// law module needs no variant of its own here.
pub trait SceneLaw: DepthLaw + Debug + Send + Sync + Any {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn SceneLaw>;
    /// Itself, for [`ScenarioDepthLaw::downcast_ref`].
    fn as_any(&self) -> &dyn Any;
}

impl<T: DepthLaw + Clone + Debug + Send + Sync + 'static> SceneLaw for T {
    fn clone_box(&self) -> Box<dyn SceneLaw> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// The depth law of a scenario.
#[derive(Debug)]
pub struct ScenarioDepthLaw(Box<dyn SceneLaw>);

impl Clone for ScenarioDepthLaw {
    fn clone(&self) -> Self {
        Self(self.0.clone_box())
    }
}

impl ScenarioDepthLaw {
    /// Wraps `law`.
    pub fn new(law: impl SceneLaw) -> Self {
        Self(Box::new(law))
    }

    /// The law as its own type, if it is a `T` (for example `DorsalOnlyController`, to read
    /// its gains).
    pub fn downcast_ref<T: 'static>(&self) -> Option<&T> {
        self.0.as_any().downcast_ref()
    }
}

impl DepthLaw for ScenarioDepthLaw {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn aux_names(&self) -> &'static [&'static str] {
        self.0.aux_names()
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        self.0.initial_aux(aux)
    }
    fn adapted(&self) -> &'static [usize] {
        self.0.adapted()
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        self.0.diagnostics()
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        self.0.command(input, aux_rates)
    }
    fn commands(&self, inputs: &[DepthInput], out: &mut [DepthCommand]) -> Result<(), (usize, LawError)> {
        self.0.commands(inputs, out)
    }
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        self.0.switching(input, out)
    }
    fn crossflow_profile(&self) -> Option<&diveplane_core::model::BreadthProfile> {
        self.0.crossflow_profile()
    }
}

/// A pitch law as a scenario's loop may hold one from outside the file: any [`PitchLaw`]
/// behind a pointer.
pub trait ScenePitchLaw: PitchLaw + Debug + Send + Sync {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn ScenePitchLaw>;
}

impl<T: PitchLaw + Clone + Debug + Send + Sync + 'static> ScenePitchLaw for T {
    fn clone_box(&self) -> Box<dyn ScenePitchLaw> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn ScenePitchLaw> {
    fn clone(&self) -> Self {
        self.clone_box()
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
    /// A law plugged in from outside the scenario file ([`crate::scenario::Scenario::with_laws`]).
    Custom(Box<dyn ScenePitchLaw>),
}

impl PitchLaw for ScenarioPitchLaw {
    fn name(&self) -> &'static str {
        match self {
            Self::Held(l) => l.name(),
            Self::AdaptivePredictive(l) => l.name(),
            Self::Custom(l) => l.name(),
        }
    }
    fn is_active(&self) -> bool {
        match self {
            Self::Held(l) => l.is_active(),
            Self::AdaptivePredictive(l) => l.is_active(),
            Self::Custom(l) => l.is_active(),
        }
    }
    fn cycle(&mut self, theta_err: f64) -> PitchRequest {
        match self {
            Self::Held(l) => l.cycle(theta_err),
            Self::AdaptivePredictive(l) => l.cycle(theta_err),
            Self::Custom(l) => l.cycle(theta_err),
        }
    }
    fn try_cycle(&mut self, theta_err: f64) -> Result<PitchRequest, LawError> {
        match self {
            Self::Held(l) => l.try_cycle(theta_err),
            Self::AdaptivePredictive(l) => l.try_cycle(theta_err),
            Self::Custom(l) => l.try_cycle(theta_err),
        }
    }
    fn applied(&mut self, st_deviation: [f64; 2]) {
        match self {
            Self::Held(l) => l.applied(st_deviation),
            Self::AdaptivePredictive(l) => l.applied(st_deviation),
            Self::Custom(l) => l.applied(st_deviation),
        }
    }
    fn try_applied(&mut self, st_deviation: [f64; 2]) -> Result<(), LawError> {
        match self {
            Self::Held(l) => l.try_applied(st_deviation),
            Self::AdaptivePredictive(l) => l.try_applied(st_deviation),
            Self::Custom(l) => l.try_applied(st_deviation),
        }
    }
    fn estimates(&self) -> &'static [Diagnostic] {
        match self {
            Self::Held(l) => l.estimates(),
            Self::AdaptivePredictive(l) => l.estimates(),
            Self::Custom(l) => l.estimates(),
        }
    }
    fn estimate_values(&self, out: &mut [f64]) {
        match self {
            Self::Held(l) => l.estimate_values(out),
            Self::AdaptivePredictive(l) => l.estimate_values(out),
            Self::Custom(l) => l.estimate_values(out),
        }
    }
}
