//! The two control-law traits the closed loop is built from (Fig. 2), on the simulator and
//! on the vehicle alike: a continuous
//! depth law on the dorsal camber (Eq. 13, Eq. 56, or a user's own) and an optional
//! discrete pitch law on the foils' Strouhal numbers, run once per flap cycle (Eq. 35).
//!
//! Each trait has one required method, a name, and a description of the law's own
//! state, in the spirit of argmin's `Solver`. A law also names its own outputs
//! ([`Diagnostic`]: Eq. 13's and Eq. 56's sliding variable S, Eq. 50's b*(x), Eq. 37's
//! estimate rho^) and says which of its states are adapted estimates, so outputs carry
//! exactly the columns a law has. A law never owns the actuators: it sees
//! their limits, so it can stop integrating while they saturate (anti-windup), but the
//! plant applies them.

use crate::model::BreadthProfile;
use core::fmt;

/// The foils' force and moment, as the depth law sees them (Eq. 3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FoilForcing {
    /// Net normal force f_p at this instant (N, positive down).
    pub force: f64,
    /// Net pitch moment m_p at this instant (N m, positive nose up).
    pub moment: f64,
    /// Cycle-mean force F_10 + F_20 (N): f_p without its flap-frequency harmonics.
    pub mean_force: f64,
    /// Cycle-mean moment M_10 + M_20 (N m).
    pub mean_moment: f64,
}

/// Why a law could not give a command at one instant. Plain data (no allocation), so that a
/// vehicle computer can hold, log and report it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum LawError {
    /// b*(x) too small to invert: the law of Eq. (56) cannot be evaluated.
    BStarTooSmall {
        /// b*(x).
        b_star: f64,
        /// The threshold.
        threshold: f64,
    },
    /// A law's input or output is not a finite number.
    NonFinite {
        /// Which one.
        what: &'static str,
    },
    /// A law that keeps its own account of what went wrong (e.g. one written in another
    /// language, whose exception its host holds) could not be evaluated.
    Failed {
        /// The law's name.
        law: &'static str,
    },
}

impl fmt::Display for LawError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BStarTooSmall { b_star, threshold } => {
                // b* with its sign: the guard is on its magnitude, against a fraction of b*(0).
                write!(
                    f,
                    "b*(x) = {b_star:.3e} crossed the guard abs(b*) > {threshold:.3e} (min_b_star_fraction of abs(b*(0))): the law of Eq. (56) divides by b* and cannot be evaluated"
                )
            }
            Self::NonFinite { what } => write!(f, "{what} is not a finite number"),
            Self::Failed { law } => write!(f, "the law {law} could not be evaluated"),
        }
    }
}

impl core::error::Error for LawError {}

/// The most diagnostics a depth law reports: their values ride in [`DepthCommand`], so the
/// right-hand side allocates nothing.
pub const MAX_DIAGNOSTICS: usize = 4;

/// The most switching functions a depth law reports ([`DepthLaw::switching`]).
pub const MAX_SWITCHING: usize = 4;

/// The most estimate components a pitch law logs per flap cycle.
pub const MAX_ESTIMATES: usize = 9;

/// A named output of a law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Its name with a unit suffix, as written as a CSV column (e.g. `b_star_m_s3_per_m`).
    pub name: &'static str,
    /// What it is, in a few words.
    pub meaning: &'static str,
}

/// The sliding variable S of Eq. (13) and Eq. (56) (the law's own units).
pub const SLIDING_VARIABLE: Diagnostic = Diagnostic { name: "s_sliding", meaning: "the sliding variable S" };

/// What a depth law sees at one instant.
#[derive(Clone, Copy, Debug)]
pub struct DepthInput<'a> {
    /// Time (s).
    pub t: f64,
    /// Plant state (z, w, q, theta) in m, m/s, rad/s, rad.
    pub x: [f64; 4],
    /// The law's own continuous states (its integrals and estimates), [`DepthLaw::aux_names`] order.
    pub aux: &'a [f64],
    /// Reference `[y_r, y_r', y_r'', y_r''']` (m, m/s, m/s², m/s³).
    pub reference: [f64; 4],
    /// The foils' forcing (zero when the caudal fins are inactive).
    pub foil: FoilForcing,
    /// The camber actuator's magnitude limit (m); infinite when it has none.
    pub camber_max: f64,
    /// `(sin theta, cos theta)` of `x[3]`, when the caller has computed them (the closed
    /// loop computes them once for the law and the plant); `None` lets the law compute them.
    pub sin_cos_theta: Option<(f64, f64)>,
}

/// One evaluation of a depth law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthCommand {
    /// Camber the law asks for (m), before the actuator's limits.
    pub delta: f64,
    /// The output the law controls (m): z_a = C~x for Eq. (56), z for Eq. (13).
    pub output: f64,
    /// The values of [`DepthLaw::diagnostics`], in that order; the rest are zero.
    pub diagnostics: [f64; MAX_DIAGNOSTICS],
    /// The signed breadth moments `S_0..S_3` the law evaluated at the state's `(w, q)` on
    /// its [`DepthLaw::crossflow_profile`], if it did: a plant with the same profile at the
    /// same velocities reuses them.
    pub breadth_moments: Option<[f64; 4]>,
}

impl DepthCommand {
    /// Camber `delta` (m) for controlled output `output` (m), without diagnostics.
    pub fn new(delta: f64, output: f64) -> Self {
        Self { delta, output, diagnostics: [0.0; MAX_DIAGNOSTICS], breadth_moments: None }
    }
    /// With the values of [`DepthLaw::diagnostics`] (at most [`MAX_DIAGNOSTICS`]).
    pub fn with_diagnostics(mut self, values: &[f64]) -> Self {
        self.diagnostics[..values.len()].copy_from_slice(values);
        self
    }
}

/// How many inputs a law that runs in SIMD lanes evaluates at once in [`DepthLaw::commands`]:
/// the width of [`crate::math::lanes::F64x4`].
pub const SAMPLE_BATCH: usize = 4;

/// The most states of its own a law may have for [`DepthLaw::commands`]' default, which hands
/// [`DepthLaw::command`] a scratch of this many rates (the simulator's loop holds 16 states:
/// the plant's 4, the command model's 4 and at most 8 of the law's).
pub const MAX_AUX: usize = 12;

/// A continuous depth law on the dorsal camber.
pub trait DepthLaw {
    /// Short name, as written in outputs.
    fn name(&self) -> &'static str;
    /// Names of the law's continuous states; the loop integrates them.
    fn aux_names(&self) -> &'static [&'static str] {
        &[]
    }
    /// Their values at t = 0 (zeros unless the law says otherwise).
    fn initial_aux(&self, aux: &mut [f64]) {
        aux.fill(0.0);
    }
    /// Which of those states (indices into [`DepthLaw::aux_names`]) are adapted
    /// estimates, whose largest magnitude a run reports.
    fn adapted(&self) -> &'static [usize] {
        &[]
    }
    /// The law's own outputs (at most [`MAX_DIAGNOSTICS`]), whose values each
    /// [`DepthCommand`] carries in this order.
    fn diagnostics(&self) -> &'static [Diagnostic] {
        &[]
    }
    /// The camber command, and the time derivatives of the law's states in `aux_rates`.
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError>;
    /// The commands at several inputs (output samples, whose rates of the law's states are
    /// dropped), in order into `out` (at least as long as `inputs`). Entry `i` has the bits
    /// of [`DepthLaw::command`] at `inputs[i]`. At the first input where the law fails, returns
    /// its index and error, the entries before it written. The default calls
    /// [`DepthLaw::command`] once per input; a law whose closed form runs in SIMD lanes
    /// ([`crate::math::lanes`]) evaluates [`SAMPLE_BATCH`] at a time.
    fn commands(&self, inputs: &[DepthInput], out: &mut [DepthCommand]) -> Result<(), (usize, LawError)> {
        debug_assert!(out.len() >= inputs.len() && inputs.iter().all(|i| i.aux.len() <= MAX_AUX));
        let mut rates = [0.0; MAX_AUX];
        for (i, (input, out)) in inputs.iter().zip(out).enumerate() {
            *out = self.command(input, &mut rates[..input.aux.len().min(MAX_AUX)]).map_err(|e| (i, e))?;
        }
        Ok(())
    }
    /// The law's switching functions at `input`, into `out` (at most [`MAX_SWITCHING`]):
    /// values whose sign changes mark where the camber it asks for stops being smooth in the
    /// state, such as the corners of sat(S/epsilon). An adaptive stepper that locates kinks
    /// ends a failed step on their zeros. Returns how many it wrote; the default has none,
    /// and a law that cannot be evaluated at `input` reports none.
    fn switching(&self, _input: &DepthInput, _out: &mut [f64; MAX_SWITCHING]) -> usize {
        0
    }
    /// The breadth profile whose moments the law evaluates at the state's `(w, q)` and
    /// returns in [`DepthCommand::breadth_moments`], if any.
    fn crossflow_profile(&self) -> Option<&BreadthProfile> {
        None
    }
}

/// What a pitch law asks for at the start of a flap cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchRequest {
    /// St~(k) = St(k) - St* for the two foils, before the limits.
    pub st_deviation: [f64; 2],
    /// The law's a-priori one-step prediction error (rad), when it predicts.
    pub prediction_error: Option<f64>,
}

/// A discrete pitch law, run once per flap cycle at t = k T_p.
pub trait PitchLaw {
    /// Short name, as written in outputs.
    fn name(&self) -> &'static str;
    /// False for foils held at St* (no events, no cycle log).
    fn is_active(&self) -> bool {
        true
    }
    /// Cycle k: takes theta~(k) = theta - theta* (rad) and asks for St~(k).
    fn cycle(&mut self, theta_err: f64) -> PitchRequest;
    /// [`PitchLaw::cycle`] for a law that can fail (the loop calls this one): an error
    /// stops the run at the cycle. The default never fails.
    fn try_cycle(&mut self, theta_err: f64) -> Result<PitchRequest, LawError> {
        Ok(self.cycle(theta_err))
    }
    /// The St~(k) actually applied after the foils' limits (for the law's history).
    fn applied(&mut self, _st_deviation: [f64; 2]) {}
    /// [`PitchLaw::applied`] for a law that can fail (the loop calls this one): an error
    /// stops the run at the cycle it was applied in. The default never fails.
    fn try_applied(&mut self, st_deviation: [f64; 2]) -> Result<(), LawError> {
        self.applied(st_deviation);
        Ok(())
    }
    /// The components of the law's parameter estimate (at most [`MAX_ESTIMATES`]), logged
    /// per cycle in this order.
    fn estimates(&self) -> &'static [Diagnostic] {
        &[]
    }
    /// The estimate's values in [`PitchLaw::estimates`] order, into `out` (that long).
    fn estimate_values(&self, _out: &mut [f64]) {}
}

/// Both foils held at St*: the caudal fins give their mean force and no control.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldFoils;

impl PitchLaw for HeldFoils {
    fn name(&self) -> &'static str {
        "held"
    }
    fn is_active(&self) -> bool {
        false
    }
    fn cycle(&mut self, _theta_err: f64) -> PitchRequest {
        PitchRequest { st_deviation: [0.0; 2], prediction_error: None }
    }
}
