//! The closed loop of Fig. 2, built from parts: the plant of Eq. (1) with its camber
//! actuator, optional caudal foils (Eq. 3-4), a depth law (Eq. 13, Eq. 56 or a user's own,
//! see [`DepthLaw`]), an optional discrete pitch law (Eq. 35-38, see [`PitchLaw`]), a
//! command generator (Eq. 8 or the fourth-order one) and a disturbance (Eq. 2).
//! Flap-cycle boundaries k T_p are events, so integration steps end exactly on them and
//! A_i changes only there.
//!
//! Loop state: `(z, w, q, theta [, delta], law states..., reference states...)`; the applied
//! camber delta is a state only when the actuator has a lag. It lives in a fixed-capacity
//! [`LoopState`] of [`MAX_STATES`] components whose first [`ClosedLoop::state_len`] are live
//! (the rest stay exactly zero), so a caller never names the state size. The command generator's model
//! is integrated with the plant rather than evaluated in closed form: the law compares the
//! reference with the stepper's approximation of the state, and with an exact reference it
//! would answer the stepper's own truncation error through its high gains, which costs an
//! adaptive stepper several times the steps. Everything is statically dispatched and the
//! right-hand side allocates nothing.

use super::sampled::{Computer, SampledControl, MAX_DELAY_SAMPLES};
use crate::control::{
    CommandGenerator, ControlError, DepthLaw, Diagnostic, HeldFoils, PitchLaw, ReferenceGovernor, MAX_DIAGNOSTICS,
    MAX_ESTIMATES,
};
use crate::disturbance::{Calm, Disturbance};
use crate::foils::FoilPair;
use crate::vehicle::{CamberActuator, VehicleModel, STATE_NAMES};
use diveplane_core::autopilot::Autopilot;

mod computer;
mod events;
mod record;
mod rhs;
mod run;
use nalgebra::SVector;
pub use record::{CycleLog, Sample};
pub use run::LoopRun;

/// The largest loop state the name table holds (plant 4 + actuator 1 + law states + reference 4).
pub const MAX_STATES: usize = 16;

/// The loop state: [`MAX_STATES`] components, the first [`ClosedLoop::state_len`] live.
pub type LoopState = SVector<f64, MAX_STATES>;

/// The command generator's states, integrated with the loop.
const REFERENCE_STATES: [&str; 4] = ["y_r", "y_r_d1", "y_r_d2", "y_r_d3"];

/// theta*(t): `initial` until `step_time`, then `initial + step` (rad, s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PitchSetpoint {
    /// theta* before the step (rad).
    pub initial: f64,
    /// Size of the step (rad).
    pub step: f64,
    /// Time of the step (s).
    pub step_time: f64,
}

impl PitchSetpoint {
    /// theta* at `t`.
    pub fn at(&self, t: f64) -> f64 {
        if t >= self.step_time {
            self.initial + self.step
        } else {
            self.initial
        }
    }
}

/// The discrete state the flap-cycle events update.
#[derive(Clone, Debug, PartialEq)]
struct CycleState {
    st: [f64; 2],
    next: usize,
    clip_count: usize,
    log: Vec<CycleLog>,
}

/// The closed loop. Build it with [`ClosedLoop::new`] and the `with_*` methods.
#[derive(Clone, Debug)]
pub struct ClosedLoop<D, P = HeldFoils, W = Calm> {
    plant: VehicleModel,
    camber: CamberActuator,
    foils: Option<FoilPair>,
    depth: D,
    pitch: P,
    command: CommandGenerator,
    disturbance: W,
    setpoint: PitchSetpoint,
    cycles: CycleState,
    governor: Option<ReferenceGovernor>,
    /// The vehicle computer, when the loop is closed at a fixed period (sampled data).
    computer: Option<Box<Computer<D>>>,
    names: [&'static str; MAX_STATES],
    len: usize,
    /// Whether the law's crossflow profile is the plant's, so that the plant reuses the
    /// breadth moments the law evaluated at the same state.
    shares_moments: bool,
}

impl<D: DepthLaw> ClosedLoop<D> {
    /// The plant under `depth` following `command`, in calm water, with an ideal camber
    /// actuator and no foils (f_p = m_p = 0, Eq. 39).
    ///
    /// ```
    /// use diveplane::scenario::Scenario;
    /// use diveplane::sim::{ClosedLoop, Rk4, Sampling};
    /// // The paper's Eq. (56) law, as its scenario designs it, on a plant of its own.
    /// let s = Scenario::load("../../scenarios/paper/fig3_nominal.toml".as_ref()).unwrap();
    /// let law = s.closed_loop.depth_law().clone();
    /// let l = ClosedLoop::new(s.plant_model().clone(), law, *s.closed_loop.command()).unwrap();
    /// let run = l.run(Rk4::new(1e-3), [0.0; 4], Sampling { t_end: 1.0, dt: 0.1 });
    /// assert_eq!(run.samples.len(), 11);
    /// ```
    pub fn new(plant: VehicleModel, depth: D, command: CommandGenerator) -> Result<Self, ControlError> {
        command.validate()?;
        let mut l = Self {
            plant,
            camber: CamberActuator::ideal(),
            foils: None,
            depth,
            pitch: HeldFoils,
            command,
            disturbance: Calm,
            setpoint: PitchSetpoint::default(),
            cycles: CycleState { st: [0.0; 2], next: 0, clip_count: 0, log: Vec::new() },
            governor: None,
            computer: None,
            names: [""; MAX_STATES],
            len: 0,
            shares_moments: false,
        };
        l.relayout()?;
        Ok(l)
    }
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> ClosedLoop<D, P, W> {
    fn relayout(&mut self) -> Result<(), ControlError> {
        let act = usize::from(self.camber.has_state());
        // A vehicle computer holds the law's and the command model's states itself.
        let sampled = self.computer.is_some();
        let aux = if sampled { &[] } else { self.depth.aux_names() };
        let reference = if sampled { 0 } else { self.command.model_states() };
        let len = 4 + act + aux.len() + reference;
        if self.depth.diagnostics().len() > MAX_DIAGNOSTICS {
            return Err(ControlError::LawInterface {
                reason: format!(
                    "{} declares {} diagnostics; the loop logs at most {MAX_DIAGNOSTICS}",
                    self.depth.name(),
                    self.depth.diagnostics().len()
                ),
            });
        }
        if self.depth.adapted().iter().any(|&i| i >= self.depth.aux_names().len()) {
            return Err(ControlError::LawInterface {
                reason: format!(
                    "{} names an adapted state outside its {} own states",
                    self.depth.name(),
                    self.depth.aux_names().len()
                ),
            });
        }
        if len > MAX_STATES {
            return Err(ControlError::TooManyStates { states: aux.len(), max: MAX_STATES + aux.len() - len });
        }
        self.names = [""; MAX_STATES];
        self.names[..4].copy_from_slice(&STATE_NAMES);
        if act == 1 {
            self.names[4] = "delta";
        }
        self.names[4 + act..4 + act + aux.len()].copy_from_slice(aux);
        self.names[len - reference..len].copy_from_slice(&REFERENCE_STATES[..reference]);
        self.len = len;
        self.shares_moments = self.law_has_the_plants_profile();
        if let Some(c) = self.computer.as_mut() {
            c.autopilot
                .set_camber_max(self.camber.max())
                .map_err(|e| ControlError::Param(crate::param::ParamError::new(e.field, e.requirement)))?;
        }
        Ok(())
    }

    /// Closes the loop on a vehicle computer at a fixed period (see [`super::sampled`]):
    /// the law runs on the sensors' readings through the estimator, its states in discrete
    /// time, its command held between ticks and delayed by whole periods.
    pub fn with_sampled_control(mut self, control: SampledControl) -> Result<Self, ControlError>
    where
        D: Clone,
    {
        if !(control.period_s > 0.0 && control.period_s.is_finite()) {
            return Err(ControlError::Param(crate::param::ParamError::requires(
                "period_s",
                "positive and finite",
                control.period_s,
            )));
        }
        if control.delay_samples > MAX_DELAY_SAMPLES {
            return Err(ControlError::Param(crate::param::ParamError::requires(
                "delay_samples",
                "at most 15",
                control.delay_samples as f64,
            )));
        }
        let port = control.sensors.as_ref().map_or(0.0, |s| s.depth().station());
        let autopilot =
            Autopilot::new(self.depth.clone(), control.estimator.clone(), control.period_s, self.camber.max())
                .and_then(|a| a.with_depth_port(port))
                .map_err(|e| ControlError::Param(crate::param::ParamError::new(e.field, e.requirement)))?;
        self.computer = Some(Box::new(Computer::new(autopilot, &control)));
        self.relayout()?;
        Ok(self)
    }

    fn law_has_the_plants_profile(&self) -> bool {
        self.depth.crossflow_profile().is_some_and(|p| p == self.plant.profile())
    }

    /// True when the plant reuses the breadth moments the law evaluated at the same state
    /// (the law's crossflow profile is the plant's).
    pub fn shares_breadth_moments(&self) -> bool {
        self.shares_moments
    }

    /// True when a vehicle computer closes the loop at a fixed period.
    pub fn is_sampled(&self) -> bool {
        self.computer.is_some()
    }

    /// The sensor suite's name, when a vehicle computer reads one.
    pub fn sensor_suite_name(&self) -> Option<&str> {
        self.computer.as_ref().and_then(|c| c.sensors.as_ref()).map(|s| s.name())
    }

    /// The vehicle computer's estimator and its pressure port's station (m), when the loop is
    /// sampled (what an autopilot image of the loop carries).
    pub fn onboard_estimator(&self) -> Option<(&diveplane_core::estimation::OnboardEstimator, f64)> {
        self.computer
            .as_ref()
            .map(|c| (c.autopilot.estimator(), c.sensors.as_ref().map_or(0.0, |s| s.depth().station())))
    }

    /// The vehicle computer's estimator, when the loop is sampled.
    pub fn estimator_name(&self) -> Option<&'static str> {
        use diveplane_core::estimation::Estimator;
        self.computer.as_ref().map(|c| c.autopilot.estimator().name())
    }

    /// The vehicle computer's period (s), when the loop is sampled.
    pub fn control_period(&self) -> Option<f64> {
        self.computer.as_ref().map(|c| c.period)
    }

    /// Replaces the depth law by another of the same type (a scenario's loop holds any law
    /// behind a pointer), its own states laid out anew. Refused on a loop closed by a vehicle
    /// computer, which holds its own copy of the law.
    pub fn with_depth_law(mut self, depth: D) -> Result<Self, ControlError> {
        if self.computer.is_some() {
            return Err(ControlError::LawInterface {
                reason: "the loop is closed by a vehicle computer, which holds its own copy of the law".into(),
            });
        }
        self.depth = depth;
        self.relayout()?;
        Ok(self)
    }

    /// The loop without its reference governor (the command as generated).
    pub fn without_governor(mut self) -> Result<Self, ControlError> {
        self.governor = None;
        self.relayout()?;
        Ok(self)
    }

    /// Replaces the camber actuator.
    pub fn with_camber_actuator(mut self, camber: CamberActuator) -> Result<Self, ControlError> {
        self.camber = camber;
        self.relayout()?;
        Ok(self)
    }

    /// Replaces the simulated plant (e.g. by the nominal model, to measure a response).
    pub fn with_plant(mut self, plant: VehicleModel) -> Self {
        self.plant = plant;
        self.shares_moments = self.law_has_the_plants_profile();
        self
    }

    /// Replaces the pitch set point.
    pub fn with_setpoint(mut self, setpoint: PitchSetpoint) -> Self {
        self.setpoint = setpoint;
        self
    }

    /// Replaces the command generator (and drops any governor, which belongs to the old one).
    pub fn with_command(mut self, command: CommandGenerator) -> Result<Self, ControlError> {
        command.validate()?;
        self.command = command;
        self.governor = None;
        self.relayout()?;
        Ok(self)
    }

    /// Drives the command through a reference governor (fourth-order command only); its
    /// filter becomes part of the loop state.
    pub fn with_governor(mut self, governor: ReferenceGovernor) -> Result<Self, ControlError> {
        self.governor = Some(governor);
        self.relayout()?;
        Ok(self)
    }

    /// Replaces the disturbance.
    pub fn with_disturbance<W2: Disturbance>(self, disturbance: W2) -> ClosedLoop<D, P, W2> {
        ClosedLoop {
            plant: self.plant,
            camber: self.camber,
            foils: self.foils,
            depth: self.depth,
            pitch: self.pitch,
            command: self.command,
            disturbance,
            setpoint: self.setpoint,
            cycles: self.cycles,
            governor: self.governor,
            computer: self.computer,
            names: self.names,
            len: self.len,
            shares_moments: self.shares_moments,
        }
    }

    /// Replaces the pitch law without adding foils (it then never runs): gives a loop
    /// without foils the pitch-law type of one with them.
    pub fn with_pitch_law<P2: PitchLaw>(self, pitch: P2) -> ClosedLoop<D, P2, W> {
        ClosedLoop {
            plant: self.plant,
            camber: self.camber,
            foils: self.foils,
            depth: self.depth,
            pitch,
            command: self.command,
            disturbance: self.disturbance,
            setpoint: self.setpoint,
            cycles: self.cycles,
            governor: self.governor,
            computer: self.computer,
            names: self.names,
            len: self.len,
            shares_moments: self.shares_moments,
        }
    }

    /// Adds the caudal foils, flown by `pitch` towards the set point `setpoint`; both foils
    /// start at St*.
    pub fn with_foils<P2: PitchLaw>(self, foils: FoilPair, pitch: P2, setpoint: PitchSetpoint) -> ClosedLoop<D, P2, W> {
        let st = [foils.st_star(); 2];
        ClosedLoop {
            plant: self.plant,
            camber: self.camber,
            foils: Some(foils),
            depth: self.depth,
            pitch,
            command: self.command,
            disturbance: self.disturbance,
            setpoint,
            cycles: CycleState { st, next: 0, clip_count: 0, log: Vec::new() },
            governor: self.governor,
            computer: self.computer,
            names: self.names,
            len: self.len,
            shares_moments: self.shares_moments,
        }
    }

    /// The simulated plant.
    pub fn plant(&self) -> &VehicleModel {
        &self.plant
    }
    /// The depth law.
    pub fn depth_law(&self) -> &D {
        &self.depth
    }
    /// The pitch law.
    pub fn pitch_law(&self) -> &P {
        &self.pitch
    }
    /// The camber actuator.
    pub fn camber_actuator(&self) -> &CamberActuator {
        &self.camber
    }
    /// The foils, if any.
    pub fn foils(&self) -> Option<&FoilPair> {
        self.foils.as_ref()
    }
    /// The pitch set point.
    pub fn setpoint(&self) -> &PitchSetpoint {
        &self.setpoint
    }
    /// The command generator.
    pub fn command(&self) -> &CommandGenerator {
        &self.command
    }
    /// The disturbance.
    pub fn disturbance(&self) -> &W {
        &self.disturbance
    }
    /// Number of loop states N.
    pub fn state_len(&self) -> usize {
        self.len
    }
    /// Names of the loop states, in order.
    pub fn state_names(&self) -> &[&'static str] {
        &self.names[..self.len]
    }
    /// The depth law's named outputs: the columns its samples' `diagnostics` fill.
    pub fn diagnostics(&self) -> &'static [Diagnostic] {
        self.depth.diagnostics()
    }
    /// The pitch law's estimate components, as its cycle log holds them (at most
    /// [`MAX_ESTIMATES`]; none without foils).
    pub fn estimates(&self) -> &'static [Diagnostic] {
        let all = if self.foils.is_some() { self.pitch.estimates() } else { &[] };
        &all[..all.len().min(MAX_ESTIMATES)]
    }
    /// The reference governor, if any.
    pub fn governor(&self) -> Option<&ReferenceGovernor> {
        self.governor.as_ref()
    }
    /// The flap cycles run so far.
    pub fn cycle_log(&self) -> &[CycleLog] {
        &self.cycles.log
    }

    fn offset(&self) -> usize {
        4 + usize::from(self.camber.has_state())
    }

    fn reference_offset(&self) -> usize {
        if self.computer.is_some() {
            self.len
        } else {
            self.len - self.command.model_states()
        }
    }

    /// The loop state at rest at plant state `initial`: the actuator at the trim-free zero,
    /// the law's states at their initial values.
    pub fn initial_state(&self, initial: [f64; 4]) -> LoopState {
        let mut x = LoopState::zeros();
        x.as_mut_slice()[..4].copy_from_slice(&initial);
        let off = self.offset();
        let r = self.reference_offset();
        if self.computer.is_none() {
            self.depth.initial_aux(&mut x.as_mut_slice()[off..r]);
            self.command.model_initial(&mut x.as_mut_slice()[r..self.len]);
        }
        x
    }
}
