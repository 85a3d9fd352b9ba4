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

use super::driver::{integrate, Divergence, Monitored, Sampling, SimError};
use super::integrator::{OdeSystem, StepStats, Stepper};
use super::sampled::{Computer, SampledControl, TickRecord, MAX_DELAY_SAMPLES};
use crate::control::{
    CommandGenerator, ControlError, DepthCommand, DepthInput, DepthLaw, Diagnostic, HeldFoils, PitchLaw,
    ReferenceGovernor, MAX_DIAGNOSTICS, MAX_ESTIMATES,
};
use crate::disturbance::{Calm, Disturbance};
use crate::foils::{FoilForcing, FoilPair};
use crate::vehicle::{CamberActuator, FlowKinematics, Forcing, VehicleModel, STATE_NAMES};
use diveplane_core::autopilot::Autopilot;

mod computer;
use nalgebra::SVector;

/// The largest loop state the name table holds (plant 4 + actuator 1 + law states + reference 4).
pub const MAX_STATES: usize = 16;

/// The loop state: [`MAX_STATES`] components, the first [`ClosedLoop::state_len`] live.
pub type LoopState = SVector<f64, MAX_STATES>;

/// The command generator's states, integrated with the loop.
const REFERENCE_STATES: [&str; 4] = ["y_r", "y_r_d1", "y_r_d2", "y_r_d3"];

/// One output sample, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Depth (m).
    pub z: f64,
    /// Heave velocity (m/s).
    pub w: f64,
    /// Pitch rate (rad/s).
    pub q: f64,
    /// Pitch (rad).
    pub theta: f64,
    /// The output the depth law controls (m): z_a = C~x for Eq. (56), z for Eq. (13).
    pub z_a: f64,
    /// Reference y_r the law tracks (m).
    pub y_r: f64,
    /// The command generator's reference (m); y_r lags it when a governor holds it back.
    pub y_cmd: f64,
    /// Camber applied by the actuator (m).
    pub delta: f64,
    /// Camber the law commanded (m).
    pub delta_cmd: f64,
    /// Whether the camber actuator was at a limit.
    pub camber_at_limit: bool,
    /// The depth law's own outputs, in [`DepthLaw::diagnostics`] order (zeros beyond).
    pub diagnostics: [f64; MAX_DIAGNOSTICS],
    /// Wave heave force f_d (N).
    pub f_d: f64,
    /// Wave pitch moment m_d (N m).
    pub m_d: f64,
    /// Fluid vertical velocity (m/s).
    pub zdot_f: f64,
    /// Foil normal force f_p (N).
    pub f_p: f64,
    /// Foil moment m_p (N m).
    pub m_p: f64,
    /// Strouhal numbers of the two foils.
    pub st: [f64; 2],
    /// Tip travels A_1, A_2 (m).
    pub tip: [f64; 2],
    /// Pitch set point theta* (rad).
    pub theta_star: f64,
}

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

/// What one flap cycle did, logged at its start t = k T_p.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleLog {
    /// Cycle index k.
    pub k: usize,
    /// Time k T_p (s).
    pub t: f64,
    /// theta~(k) = theta - theta* (rad).
    pub theta_err: f64,
    /// St_1, St_2 applied over the cycle.
    pub st: [f64; 2],
    /// A_1, A_2 applied (m).
    pub tip: [f64; 2],
    /// Whether a limit clipped the request.
    pub clipped: bool,
    /// A-priori one-step prediction error (rad), from k = 1.
    pub prediction_error: Option<f64>,
    /// The pitch law's estimate after the update, in [`PitchLaw::estimates`] order (zeros
    /// beyond).
    pub estimate: [f64; MAX_ESTIMATES],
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
}

/// The result of a run.
#[derive(Debug)]
pub struct LoopRun {
    /// Samples (up to a failure, if any).
    pub samples: Vec<Sample>,
    /// One entry per flap cycle (active pitch law only).
    pub cycles: Vec<CycleLog>,
    /// Cycles on which a foil limit clipped the request.
    pub clip_count: usize,
    /// Largest |estimate| of any adapted parameter (the depth law's [`DepthLaw::adapted`]
    /// states, and the pitch law's estimate); 0 when there is none.
    pub estimate_max_abs: f64,
    /// One entry per control tick (sampled-data loops only).
    pub ticks: Vec<TickRecord>,
    /// Counters, or why the run stopped.
    pub outcome: Result<StepStats, SimError>,
}

/// The law, the actuator and the disturbance at one instant: what the plant's rows and an
/// output sample need.
struct Control {
    command: DepthCommand,
    applied: f64,
    foil: FoilForcing,
    /// The disturbance's load on the body, flow excitation included, and the fluid's velocity.
    disturbance: Forcing<f64>,
    flow: Option<FlowKinematics>,
    reference: [f64; 4],
    /// sin and cos of the pitch, shared by the law and the plant.
    trig: (f64, f64),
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

    /// Replaces the camber actuator.
    pub fn with_camber_actuator(mut self, camber: CamberActuator) -> Result<Self, ControlError> {
        self.camber = camber;
        self.relayout()?;
        Ok(self)
    }

    /// Replaces the simulated plant (e.g. by the nominal model, to measure a response).
    pub fn with_plant(mut self, plant: VehicleModel) -> Self {
        self.plant = plant;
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

    /// The law, the actuator and the disturbance at `(t, x)`. The rates of the law's and the
    /// command model's states go into `dx` (the plant's rows are left to [`Self::plant_rates`]).
    #[inline]
    fn control(&self, t: f64, x: &LoopState, dx: &mut LoopState) -> Result<Control, ControlError> {
        let p = [x[0], x[1], x[2], x[3]];
        let trig = diveplane_core::math::sin_cos(p[3]);
        let (off, gov, len) = (self.offset(), self.reference_offset(), self.len);
        let foil = self.foils.as_ref().map(|f| f.forcing(t, self.cycles.st)).unwrap_or_default();
        let (command, reference) = match &self.computer {
            // Between ticks the actuator holds the computer's command.
            Some(c) => (c.held, c.reference),
            None => {
                let target =
                    self.governor.as_ref().map_or_else(|| self.command.target_depth(), ReferenceGovernor::target);
                let reference =
                    self.command.model_reference(&x.as_slice()[gov..len], target, &mut dx.as_mut_slice()[gov..len]);
                let input = DepthInput {
                    t,
                    x: p,
                    aux: &x.as_slice()[off..gov],
                    reference,
                    foil,
                    camber_max: self.camber.max(),
                    sin_cos_theta: Some(trig),
                };
                (self.depth.command(&input, &mut dx.as_mut_slice()[off..gov])?, reference)
            }
        };
        let applied = if self.camber.has_state() {
            dx[4] = self.camber.rate(x[4], command.delta);
            x[4]
        } else {
            self.camber.clip(command.delta)
        };
        let mut disturbance = self.disturbance.at(t, p[0]);
        let flow = self.disturbance.flow(t, p[0]);
        if let Some(flow) = &flow {
            // Reported as the load on the body held in the moving frame, and the fluid's
            // velocity; the plant's kinematics do not add it (docs/waves.md).
            let (heave, pitch) = self.plant.flow_excitation(flow);
            let d = disturbance;
            disturbance = Forcing { heave: d.heave + heave, pitch: d.pitch + pitch, zdot_fluid: d.zdot_fluid + flow.w };
        }
        Ok(Control { command, applied, foil, disturbance, flow, reference, trig })
    }

    /// The plant's rows of the loop's derivative, under the forcing `c` gives.
    #[inline]
    fn plant_rates(&self, x: &LoopState, c: &Control, dx: &mut LoopState) {
        let p = [x[0], x[1], x[2], x[3]];
        let d = &c.disturbance;
        let extra = Forcing { heave: d.heave + c.foil.force, pitch: d.pitch + c.foil.moment, zdot_fluid: d.zdot_fluid };
        let forcing = self.plant.camber_forcing(c.applied, extra);
        let pd = match &c.flow {
            None => self.plant.rhs_moments(p, forcing, p[1], p[2], c.trig),
            Some(flow) => self.plant.rhs_in_flow_moments(p, forcing, flow, c.trig),
        };
        dx.as_mut_slice()[..4].copy_from_slice(&pd);
    }

    /// [`Self::control`] alone, for samples and events (the rates it writes are dropped).
    fn control_only(&self, t: f64, x: &LoopState) -> Result<Control, ControlError> {
        self.control(t, x, &mut LoopState::zeros())
    }

    /// The output sample at time `t` and loop state `x`.
    pub fn sample(&self, t: f64, x: &LoopState) -> Result<Sample, ControlError> {
        let ev = self.control_only(t, x)?;
        let (st, tip) = match &self.foils {
            Some(f) => (self.cycles.st, self.cycles.st.map(|s| f.tip_travel(s))),
            None => ([0.0; 2], [0.0; 2]),
        };
        Ok(Sample {
            t,
            z: x[0],
            w: x[1],
            q: x[2],
            theta: x[3],
            z_a: ev.command.output,
            y_r: ev.reference[0],
            y_cmd: if self.governor.is_some() { self.command.reference(t)[0] } else { ev.reference[0] },
            delta: ev.applied,
            delta_cmd: ev.command.delta,
            camber_at_limit: self.camber.at_limit(ev.applied, ev.command.delta),
            diagnostics: ev.command.diagnostics,
            f_d: ev.disturbance.heave,
            m_d: ev.disturbance.pitch,
            zdot_f: ev.disturbance.zdot_fluid,
            f_p: ev.foil.force,
            m_p: ev.foil.moment,
            st,
            tip,
            theta_star: if self.foils.is_some() { self.setpoint.at(t) } else { 0.0 },
        })
    }

    /// Runs the loop from plant state `initial`, sampling on `sampling`. The samples taken
    /// before a failure are kept.
    pub fn run<St: Stepper<MAX_STATES>>(&self, stepper: St, initial: [f64; 4], sampling: Sampling) -> LoopRun
    where
        Self: Clone,
    {
        let mut samples = Vec::with_capacity(sampling.count());
        let mut run = self.run_observed(stepper, initial, sampling, |s| samples.push(*s));
        run.samples = samples;
        run
    }

    /// [`Self::run`] handing each output sample to `observe`, in time order, instead of
    /// keeping it (the run's `samples` stay empty): what a sweep that needs only metrics runs.
    pub fn run_observed<St: Stepper<MAX_STATES>>(
        &self,
        stepper: St,
        initial: [f64; 4],
        sampling: Sampling,
        mut observe: impl FnMut(&Sample),
    ) -> LoopRun
    where
        Self: Clone,
    {
        self.run_sampled(stepper, initial, sampling, |sys, t, x| {
            observe(&sys.sample(t, x)?);
            Ok(())
        })
    }

    /// [`Self::run`] giving only the plant state `(t, [z, w, q, theta])` at each output time:
    /// the law is not evaluated again at the samples (what a benchmark against a loop that
    /// records only the state, or a user who needs only the trajectory, runs).
    pub fn run_states<St: Stepper<MAX_STATES>>(
        &self,
        stepper: St,
        initial: [f64; 4],
        sampling: Sampling,
        mut observe: impl FnMut(f64, [f64; 4]),
    ) -> LoopRun
    where
        Self: Clone,
    {
        self.run_sampled(stepper, initial, sampling, |_, t, x| {
            observe(t, [x[0], x[1], x[2], x[3]]);
            Ok(())
        })
    }

    fn run_sampled<St: Stepper<MAX_STATES>>(
        &self,
        stepper: St,
        initial: [f64; 4],
        sampling: Sampling,
        mut at_sample: impl FnMut(&Self, f64, &LoopState) -> Result<(), ControlError>,
    ) -> LoopRun
    where
        Self: Clone,
    {
        let x0 = self.initial_state(initial);
        let off = self.offset();
        let estimates: Vec<usize> =
            if self.computer.is_some() { Vec::new() } else { self.depth.adapted().iter().map(|&i| off + i).collect() };
        let mut estimates_max = 0.0f64;
        let mut sys = self.clone();
        sys.reset_computer(initial);
        let (sys, outcome) = integrate(sys, stepper, x0, sampling, |sys, t, x| {
            estimates_max = estimates.iter().fold(estimates_max, |m, &i| m.max(x[i].abs()));
            at_sample(sys, t, x)
        });
        let rho_max = sys.cycles.log.iter().flat_map(|c| c.estimate).fold(0.0f64, |m, v| m.max(v.abs()));
        let (ticks, computer_max) = sys.computer.map_or((Vec::new(), 0.0), |c| (c.log, c.adapted_max));
        LoopRun {
            samples: Vec::new(),
            clip_count: sys.cycles.clip_count,
            cycles: sys.cycles.log,
            estimate_max_abs: estimates_max.max(rho_max).max(computer_max),
            ticks,
            outcome,
        }
    }
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> OdeSystem<MAX_STATES> for ClosedLoop<D, P, W> {
    type Fault = ControlError;
    fn rhs(&self, t: f64, x: &LoopState) -> Result<LoopState, ControlError> {
        let mut dx = LoopState::zeros();
        let c = self.control(t, x, &mut dx)?;
        self.plant_rates(x, &c, &mut dx);
        Ok(dx)
    }
    fn dimension(&self) -> usize {
        self.len
    }
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> Monitored<MAX_STATES> for ClosedLoop<D, P, W> {
    fn state_names(&self) -> &[&'static str] {
        &self.names[..self.len]
    }
    fn out_of_range(&self, x: &LoopState) -> Option<Divergence> {
        let limit = self.plant.theta_max;
        if x[3].abs() >= limit {
            return Some(Divergence::PitchLimit { theta: x[3].abs(), limit });
        }
        self.disturbance.breached(x[0]).map(|depth| Divergence::Breached { depth })
    }
    fn actuator_at_limit(&self, t: f64, x: &LoopState) -> Option<&'static str> {
        let ev = self.control_only(t, x).ok()?;
        if self.camber.at_limit(ev.applied, ev.command.delta) {
            return Some("camber");
        }
        self.cycles.log.last().filter(|c| c.clipped).map(|_| "foil")
    }
    fn next_event(&self) -> Option<f64> {
        let cycle = self.next_cycle();
        let governor = self.governor.as_ref().map(ReferenceGovernor::next_update);
        let tick = self.computer.as_ref().map(|c| c.next_tick());
        [cycle, governor, tick].into_iter().flatten().reduce(f64::min)
    }
    fn on_event(&mut self, t: f64, x: &LoopState) -> Result<(), ControlError> {
        // Events within a hair of each other are one event, so no sliver step separates them.
        let due = |te: f64| te <= t + 1e-9 * t.abs().max(1.0);
        if self.next_cycle().is_some_and(due) {
            self.flap_cycle(t, x);
        }
        // After the flap cycle, so that the law sees the Strouhal numbers of the new cycle.
        if self.computer.as_ref().is_some_and(|c| due(c.next_tick())) {
            self.computer_tick(t, x);
        }
        if self.governor.as_ref().is_some_and(|g| due(g.next_update())) {
            let camber = self.control_only(t, x)?.command.delta;
            if let Some(g) = self.governor.as_mut() {
                g.update(camber);
            }
        }
        Ok(())
    }
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> ClosedLoop<D, P, W> {
    fn next_cycle(&self) -> Option<f64> {
        let foils = self.foils.as_ref().filter(|_| self.pitch.is_active())?;
        Some(self.cycles.next as f64 * foils.period())
    }

    fn flap_cycle(&mut self, t: f64, x: &LoopState) {
        // On a vehicle computer the pitch law sees the latest estimate.
        let theta = self.computer.as_ref().and_then(|c| c.estimate).map_or(x[3], |e| e.x[3]);
        let theta_err = theta - self.setpoint.at(t);
        let Some(foils) = &self.foils else { return };
        let st_star = foils.st_star();
        let req = self.pitch.cycle(theta_err);
        let limited = req.st_deviation.map(|r| foils.limit(st_star + r));
        let st = limited.map(|(s, _, _)| s);
        let clipped = limited.iter().any(|l| l.2);
        self.pitch.applied([st[0] - st_star, st[1] - st_star]);
        let mut estimate = [0.0; MAX_ESTIMATES];
        let n = self.pitch.estimates().len().min(MAX_ESTIMATES);
        self.pitch.estimate_values(&mut estimate[..n]);
        self.cycles.clip_count += usize::from(clipped);
        self.cycles.st = st;
        self.cycles.log.push(CycleLog {
            k: self.cycles.next,
            t,
            theta_err,
            st,
            tip: st.map(|s| foils.tip_travel(s)),
            clipped,
            prediction_error: req.prediction_error,
            estimate,
        });
        self.cycles.next += 1;
    }
}
