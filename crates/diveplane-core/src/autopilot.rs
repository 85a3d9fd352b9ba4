//! The vehicle computer's control step, run at a fixed period T: the estimator turns the
//! sensors' readings into a state estimate, the depth law (Eq. 13, Eq. 56, PID, LQI or a
//! user's own) turns the estimate into a camber command, and the law's own states (the
//! integral of Eq. 52, the adaptation of Eq. 17, a PID's integral) advance by one forward
//! Euler step of T, `a(k+1) = a(k) + T a'(k)`, as a vehicle's fixed-rate loop updates them.
//!
//! A step that cannot give a command returns a [`Fault`], and [`Autopilot::held_command`]
//! stays the last safe command, which the vehicle keeps applying. A non-finite reading is
//! dropped: the estimator still predicts over the period and takes in the channels that are
//! finite, so that its estimate does not fall behind the vehicle, but the law is not run and
//! its states stay as they were. A non-finite time, camber or reference changes nothing. An
//! estimator failure leaves the estimator as it was; a law failure (or a non-finite command)
//! leaves the law's states as they were, while the estimator keeps the reading it has taken in.

use crate::estimation::{Estimator, EstimatorError, StateEstimate};
use crate::law::{DepthCommand, DepthInput, DepthLaw, FoilForcing, LawError};
use crate::sensing::Measurement;
use core::fmt;

/// The most continuous states a depth law may have on the vehicle computer.
pub const MAX_LAW_STATES: usize = 12;

/// Why a control step gave no command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// A fresh reading is NaN or infinite.
    NonFiniteMeasurement,
    /// The applied camber, the time or the reference is not finite.
    NonFiniteInput,
    /// The estimator failed.
    Estimator(EstimatorError),
    /// The law failed (for example b*(x) of Eq. 50 collapsed).
    Law(LawError),
    /// The law asked for a non-finite camber.
    NonFiniteCommand,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFiniteMeasurement => f.write_str("a fresh sensor reading is not finite"),
            Self::NonFiniteInput => f.write_str("the time, applied camber or reference is not finite"),
            Self::Estimator(e) => write!(f, "estimator: {e}"),
            Self::Law(e) => write!(f, "law: {e}"),
            Self::NonFiniteCommand => f.write_str("the law asked for a non-finite camber"),
        }
    }
}

impl core::error::Error for Fault {}

impl Fault {
    /// The fault's stable number, as the C interface returns it (`DP_FAULT_*`) and as
    /// `ticks.csv` records it: 20 non-finite reading, 21 non-finite input, 22 estimator
    /// covariance lost, 23 singular innovation, 24 other estimator failure, 25 b*(x) too
    /// small, 26 other law failure, 27 non-finite command.
    pub fn code(&self) -> u32 {
        match self {
            Self::NonFiniteMeasurement | Self::Estimator(EstimatorError::NonFiniteMeasurement) => 20,
            Self::NonFiniteInput | Self::Estimator(EstimatorError::InvalidInput) => 21,
            Self::Estimator(EstimatorError::CovarianceNotPositiveDefinite) => 22,
            Self::Estimator(EstimatorError::SingularInnovation) => 23,
            Self::Estimator(_) => 24,
            Self::Law(LawError::BStarTooSmall { .. }) => 25,
            Self::Law(_) => 26,
            Self::NonFiniteCommand => 27,
        }
    }
}

/// A setting the autopilot refuses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutopilotError {
    /// The setting.
    pub field: &'static str,
    /// What it must be.
    pub requirement: &'static str,
}

impl fmt::Display for AutopilotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} must be {}", self.field, self.requirement)
    }
}

impl core::error::Error for AutopilotError {}

/// What one control step is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInput {
    /// Time (s).
    pub t: f64,
    /// The sensors' readings.
    pub measurement: Measurement,
    /// The camber applied over the last period (m): the last command as the actuator
    /// delivered it (from a fin-position sensor, or the command clipped to the limit).
    pub applied_camber_m: f64,
    /// Reference `[y_r, y_r', y_r'', y_r''']` (m, m/s, m/s², m/s³).
    pub reference: [f64; 4],
    /// The foils' known forcing (zero without caudal fins).
    pub foil: FoilForcing,
    /// The true state, in simulation only (for the `TrueState` estimator).
    pub truth: Option<[f64; 4]>,
}

/// What one control step gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// The law's command and diagnostics.
    pub command: DepthCommand,
    /// The state estimate the law was given.
    pub estimate: StateEstimate,
}

/// `m` with every non-finite fresh channel marked stale (its value is then never read).
fn without_non_finite(mut m: Measurement) -> Measurement {
    use crate::sensing::{DEPTH, HEAVE_VELOCITY, PITCH, PITCH_RATE};
    for (bit, v) in [
        (DEPTH, m.depth_m),
        (PITCH, m.pitch_rad),
        (PITCH_RATE, m.pitch_rate_rad_s),
        (HEAVE_VELOCITY, m.heave_velocity_m_s),
    ] {
        if !v.is_finite() {
            m.fresh &= !bit;
        }
    }
    m
}

/// A depth law and its estimator, stepped at a fixed period.
#[derive(Clone, Debug)]
pub struct Autopilot<L, E> {
    law: L,
    estimator: E,
    period_s: f64,
    camber_max_m: f64,
    states: [f64; MAX_LAW_STATES],
    depth_port_x_m: f64,
    held: f64,
    steps: u64,
    faults: u64,
}

impl<L: DepthLaw, E: Estimator> Autopilot<L, E> {
    /// `law` and `estimator` at period `period_s` (s), seeing the camber limit `camber_max_m`
    /// (m; infinite for none). Refuses a period that is not positive and finite, a NaN or
    /// non-positive limit, and a law with more than [`MAX_LAW_STATES`] states.
    pub fn new(law: L, estimator: E, period_s: f64, camber_max_m: f64) -> Result<Self, AutopilotError> {
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(AutopilotError { field: "period_s", requirement: "positive and finite" });
        }
        if !(camber_max_m > 0.0) {
            return Err(AutopilotError { field: "camber_max_m", requirement: "positive (infinite for no limit)" });
        }
        if law.aux_names().len() > MAX_LAW_STATES {
            return Err(AutopilotError { field: "law", requirement: "a law with at most 12 states" });
        }
        let mut pilot = Self {
            law,
            estimator,
            period_s,
            camber_max_m,
            states: [0.0; MAX_LAW_STATES],
            depth_port_x_m: 0.0,
            held: 0.0,
            steps: 0,
            faults: 0,
        };
        pilot.reset([0.0; 4]);
        Ok(pilot)
    }

    /// With the pressure port at `x_m` (m, positive towards the nose): each depth reading is
    /// moved to the centre, `z = z_port + x sin(theta)`, with the measured pitch, before the
    /// estimator sees it (a quarter of a metre at 3 degrees is 13 mm).
    pub fn with_depth_port(mut self, x_m: f64) -> Result<Self, AutopilotError> {
        if !x_m.is_finite() {
            return Err(AutopilotError { field: "depth_port_x_m", requirement: "finite" });
        }
        self.depth_port_x_m = x_m;
        Ok(self)
    }

    /// Replaces the camber limit the law sees (m; infinite for none).
    pub fn set_camber_max(&mut self, camber_max_m: f64) -> Result<(), AutopilotError> {
        if !(camber_max_m > 0.0) {
            return Err(AutopilotError { field: "camber_max_m", requirement: "positive (infinite for no limit)" });
        }
        self.camber_max_m = camber_max_m;
        Ok(())
    }

    /// Back to the start: the law's states at their initial values, the estimator at `x0`,
    /// the held command zero.
    pub fn reset(&mut self, x0: [f64; 4]) {
        let n = self.law.aux_names().len();
        self.states = [0.0; MAX_LAW_STATES];
        self.law.initial_aux(&mut self.states[..n]);
        self.estimator.reset(x0);
        self.held = 0.0;
        self.steps = 0;
        self.faults = 0;
    }

    /// One control step; see the module doc for what a fault leaves.
    pub fn step(&mut self, input: &StepInput) -> Result<StepOutput, Fault> {
        let out = self.try_step(input);
        match &out {
            Ok(o) => self.held = o.command.delta,
            Err(_) => self.faults += 1,
        }
        self.steps += 1;
        out
    }

    fn try_step(&mut self, input: &StepInput) -> Result<StepOutput, Fault> {
        let finite_input = input.t.is_finite()
            && input.applied_camber_m.is_finite()
            && input.reference.iter().all(|v| v.is_finite())
            && input.truth.is_none_or(|x| x.iter().all(|v| v.is_finite()));
        if !finite_input {
            return Err(Fault::NonFiniteInput);
        }
        let n = self.law.aux_names().len();
        let readings_finite = input.measurement.is_finite();
        let mut measurement = without_non_finite(input.measurement);
        if self.depth_port_x_m != 0.0 {
            if measurement.pitch_rad.is_finite() {
                measurement.depth_m += self.depth_port_x_m * crate::math::sin(measurement.pitch_rad);
            } else {
                // Without a pitch the port's depth cannot be moved to the centre.
                measurement.fresh &= !crate::sensing::DEPTH;
            }
        }
        let estimate = self
            .estimator
            .update(self.period_s, &measurement, input.applied_camber_m, input.truth)
            .map_err(Fault::Estimator)?;
        if !readings_finite {
            return Err(Fault::NonFiniteMeasurement);
        }
        let law_input = DepthInput {
            t: input.t,
            x: estimate.x,
            aux: &self.states[..n],
            reference: input.reference,
            foil: input.foil,
            camber_max: self.camber_max_m,
            sin_cos_theta: None,
        };
        let mut rates = [0.0; MAX_LAW_STATES];
        let command = self.law.command(&law_input, &mut rates[..n]).map_err(Fault::Law)?;
        if !command.delta.is_finite() {
            return Err(Fault::NonFiniteCommand);
        }
        for (a, r) in self.states[..n].iter_mut().zip(rates) {
            *a += self.period_s * r;
        }
        Ok(StepOutput { command, estimate })
    }

    /// The last safe command (m): what the vehicle applies, before and after a fault.
    pub fn held_command(&self) -> f64 {
        self.held
    }

    /// The law's own states, in its `aux_names` order.
    pub fn law_states(&self) -> &[f64] {
        &self.states[..self.law.aux_names().len()]
    }

    /// The period T (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Steps taken and steps that faulted since the last reset.
    pub fn counts(&self) -> (u64, u64) {
        (self.steps, self.faults)
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The estimator.
    pub fn estimator(&self) -> &E {
        &self.estimator
    }
}
