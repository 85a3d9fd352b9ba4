//! Controllers and command generators: Eq. (8); the adaptive sliding-mode depth law,
//! Eq. (9)-(20); the discrete pitch model and adaptive predictive Strouhal law, Eq. (21)-(38);
//! the dorsal-only law of Eq. (44)-(57); and a reference governor for camber limits.

pub mod adaptive_predictive;
pub mod adaptive_sliding;
pub mod bounded;
pub mod command;
pub mod dorsal_only;
pub mod feedforward;
pub mod governor;
pub mod law;
pub mod lqr;
pub mod pid;
pub mod pitch_model;

use crate::param::ParamError;
pub use adaptive_predictive::{AdaptivePredictive, PredictiveSettings};
pub use adaptive_sliding::{AdaptiveSliding, FoilFeedforward, SlidingGains};
pub use command::CommandGenerator;
pub use dorsal_only::{DorsalOnlyController, DorsalOnlyGains, DorsalOutput, LieTerms, Switching};
pub use feedforward::{FeedforwardMode, ReferenceFeedforward};
pub use governor::{GovernorSettings, ReferenceGovernor};
pub use law::{
    DepthCommand, DepthInput, DepthLaw, Diagnostic, FoilForcing, HeldFoils, LawError, PitchLaw, PitchRequest,
    MAX_DIAGNOSTICS, MAX_ESTIMATES, MAX_SWITCHING, SAMPLE_BATCH, SLIDING_VARIABLE,
};

/// Why a controller or command generator could not be built or evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// Pi(s) of Eq. (54) is not Hurwitz.
    #[error(
        "Pi(s) = s^3 + {l2} s^2 + {l1} s + {l0} is not Hurwitz (need all lambda > 0 and lambda_2 lambda_1 > lambda_0)"
    )]
    NotHurwitz {
        /// lambda_0.
        l0: f64,
        /// lambda_1.
        l1: f64,
        /// lambda_2.
        l2: f64,
    },
    /// A gain or setting outside its range, named as the law's file table spells it.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The design model does not admit the law (uncontrollable, or singular where the law
    /// inverts it); a property of the vehicle, not of a gain.
    #[error("the design model does not admit this law: {reason}")]
    Design {
        /// Why.
        reason: String,
    },
    /// A depth law whose declarations do not fit the loop (a programming error in the law).
    #[error("{reason}")]
    LawInterface {
        /// What does not fit.
        reason: String,
    },
    /// A depth law with more continuous states than the loop holds.
    #[error("the depth law has {states} continuous states; the loop holds at most {max}")]
    TooManyStates {
        /// The law's states.
        states: usize,
        /// The most it may have.
        max: usize,
    },
    /// The vehicle's zeros do not have the structure the dorsal-only law needs (Eq. 41).
    #[error("the dorsal-only law does not apply to this vehicle: {reason}")]
    NotApplicable {
        /// Why, from the linear analysis.
        reason: String,
    },
    /// b*(x) too small to invert.
    #[error("{}", LawError::BStarTooSmall { b_star: *b_star, threshold: *threshold })]
    BStarTooSmall {
        /// b*(x).
        b_star: f64,
        /// The threshold.
        threshold: f64,
    },
    /// A law's input or output is not a finite number.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which one.
        what: &'static str,
    },
}

impl From<LawError> for ControlError {
    fn from(e: LawError) -> Self {
        match e {
            LawError::BStarTooSmall { b_star, threshold } => Self::BStarTooSmall { b_star, threshold },
            LawError::NonFinite { what } => Self::NonFinite { what },
            // LawError is non_exhaustive; a new variant reads as its own message.
            #[allow(unreachable_patterns)]
            _ => Self::LawInterface { reason: e.to_string() },
        }
    }
}
