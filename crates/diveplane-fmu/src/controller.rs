//! The controller FMU's model: the scenario's depth law (the adaptive sliding mode of
//! Eq. 9-20, the dorsal-only law of Eq. 44-57, or any law a scenario file names) on
//! `diveplane-core`'s vehicle computer (`Autopilot`), as the simulator's sampled loop runs it
//! (`diveplane::sim::sampled`, docs/vehicle_computer.md): at every communication point
//! t = k T it reads the exact state (the scenario's `sensors = "ideal"`), steps the estimator,
//! evaluates the law against the command model's reference (Eq. 8 or the fourth-order
//! command, one RK4 step of it per period with the target held), takes one forward-Euler
//! step of the law's own states, and outputs the camber command, held until the next point.
//!
//! Refused, naming the field: a scenario without `[vehicle_computer]` (the law has no
//! period), sensors other than `ideal`, a command delay, a reference governor, and an active
//! pitch law (the FMU carries the depth law only; the foils' Strouhal numbers are the
//! plant FMU's inputs).

use diveplane::scenario::Scenario;
use diveplane::scenario::{ScenarioDepthLaw, SensorChoice};
use diveplane_core::autopilot::{Autopilot, StepInput};
use diveplane_core::estimation::OnboardEstimator;
use diveplane_core::law::{FoilForcing, PitchLaw};
use diveplane_core::laws::command::ReferenceCommand;
use diveplane_core::sensing::{Measurement, DEPTH, HEAVE_VELOCITY, PITCH, PITCH_RATE};

/// Value references of the controller FMU.
pub mod vr {
    /// Input: measured depth z (m).
    pub const Z: u32 = 0;
    /// Input: measured heave velocity w (m/s).
    pub const W: u32 = 1;
    /// Input: measured pitch rate q (rad/s).
    pub const Q: u32 = 2;
    /// Input: measured pitch angle theta (rad).
    pub const THETA: u32 = 3;
    /// Input: the camber applied over the last period (m).
    pub const DELTA: u32 = 4;
    /// Input: the foils' normal force f_p (N).
    pub const F_P: u32 = 5;
    /// Input: the foils' pitch moment m_p (N m).
    pub const M_P: u32 = 6;
    /// Input: the foils' normal force averaged over the flap cycle (N).
    pub const F_P_MEAN: u32 = 7;
    /// Input: the foils' pitch moment averaged over the flap cycle (N m).
    pub const M_P_MEAN: u32 = 8;
    /// Output: the camber command delta_c (m).
    pub const CAMBER_CMD: u32 = 10;
    /// Output: the reference depth y_r the law followed at the last tick (m).
    pub const Y_R: u32 = 11;
    /// Output: 0, or the code of the fault that made the computer hold its command.
    pub const FAULT: u32 = 12;
}

/// The controller FMU's model.
#[derive(Clone, Debug)]
pub struct Controller {
    autopilot: Autopilot<ScenarioDepthLaw, OnboardEstimator>,
    command: ReferenceCommand,
    model: [f64; 4],
    period_s: f64,
    duration_s: f64,
    t: f64,
    inputs: [f64; 9],
    camber_cmd: f64,
    y_r: f64,
    fault: u32,
}

impl Controller {
    /// The sampled law of `s`, at rest at its initial state. Refuses what the FMU cannot
    /// represent, naming the field.
    pub fn from_scenario(s: &Scenario) -> Result<Self, String> {
        let Some(vc) = &s.file.vehicle_computer else {
            return Err("vehicle_computer: missing; the controller FMU runs the law at vehicle_computer.period_s \
                        (add a [vehicle_computer] table with sensors = \"ideal\")"
                .into());
        };
        if vc.sensors != SensorChoice::Ideal {
            return Err("vehicle_computer.sensors: the controller FMU reads its inputs as exact measurements; \
                        set sensors = \"ideal\" (model the sensors outside the FMU)"
                .into());
        }
        if vc.delay_samples != 0 {
            return Err(format!(
                "vehicle_computer.delay_samples = {}: the controller FMU has no delay line; set it to 0 (delay the \
                 command in the master)",
                vc.delay_samples
            ));
        }
        let l = &s.closed_loop;
        if l.governor().is_some() {
            return Err("command.governor: the controller FMU does not carry the reference governor; set \
                        command.governor.enabled = false or give no camber limit"
                .into());
        }
        if l.foils().is_some() && l.pitch_law().is_active() {
            return Err(format!(
                "controller.pitch.law = \"{}\": the controller FMU carries the depth law only; hold the foils \
                 (law = \"held\") and drive the plant FMU's Strouhal inputs from the master",
                l.pitch_law().name()
            ));
        }
        let (estimator, port) = l.onboard_estimator().ok_or("vehicle_computer: the scenario's loop is not sampled")?;
        let duration_s = s.file.simulation.duration_s();
        let autopilot =
            Autopilot::new(l.depth_law().clone(), estimator.clone(), vc.period_s, l.camber_actuator().max())
                .and_then(|a| a.with_depth_port(port))
                .map_err(|e| format!("vehicle_computer.{}: must be {}", e.field, e.requirement))?;
        let command = l.command().runtime();
        let mut c = Self {
            autopilot,
            command,
            model: [0.0; 4],
            period_s: vc.period_s,
            duration_s,
            t: 0.0,
            inputs: [0.0; 9],
            camber_cmd: 0.0,
            y_r: s.initial[0],
            fault: 0,
        };
        c.inputs[..4].copy_from_slice(&s.initial);
        c.autopilot.reset(s.initial);
        let n = c.command.model_states();
        c.command.model_initial(&mut c.model[..n]);
        Ok(c)
    }

    /// The control period T (s): every communication step must be one.
    pub fn period(&self) -> f64 {
        self.period_s
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The scenario's duration (s).
    pub fn stop_time(&self) -> f64 {
        self.duration_s
    }

    /// The start value of input `vr`: the scenario's initial state, zero for the rest.
    pub fn start(&self, vr: u32) -> f64 {
        self.inputs.get(vr as usize).copied().unwrap_or(0.0)
    }

    /// One tick at `t` on the inputs as set, then the time moves to `t + h` (h = T).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        crate::check_step(self.t, self.duration_s, t, h)?;
        if !((h - self.period_s).abs() <= 1e-9 * self.period_s) {
            return Err(format!(
                "communicationStepSize {h} s is not vehicle_computer.period_s = {} s, the law's period",
                self.period_s
            ));
        }
        let [z, w, q, theta, applied, f_p, m_p, f_p_mean, m_p_mean] = self.inputs;
        let truth = [z, w, q, theta];
        let measurement = Measurement {
            depth_m: z,
            pitch_rad: theta,
            pitch_rate_rad_s: q,
            heave_velocity_m_s: w,
            fresh: DEPTH | PITCH | PITCH_RATE | HEAVE_VELOCITY,
        };
        // The command model at this tick, then one RK4 step of it over the period, target
        // held (as the simulator's vehicle computer steps it).
        let n = self.command.model_states();
        let target = self.command.target_depth();
        let command = self.command;
        let deriv = |y: &[f64; 4]| -> [f64; 4] {
            let mut r = [0.0; 4];
            command.model_reference(&y[..n], target, &mut r[..n]);
            r
        };
        let mut rates = [0.0; 4];
        let reference = command.model_reference(&self.model[..n], target, &mut rates[..n]);
        let stage = |y: &[f64; 4], k: &[f64; 4], a: f64| -> [f64; 4] { std::array::from_fn(|i| y[i] + a * k[i]) };
        let k1 = rates;
        let k2 = deriv(&stage(&self.model, &k1, 0.5 * h));
        let k3 = deriv(&stage(&self.model, &k2, 0.5 * h));
        let k4 = deriv(&stage(&self.model, &k3, h));
        for i in 0..n {
            self.model[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let input = StepInput {
            t,
            measurement,
            applied_camber_m: applied,
            reference,
            foil: FoilForcing { force: f_p, moment: m_p, mean_force: f_p_mean, mean_moment: m_p_mean },
            truth: Some(truth),
        };
        match self.autopilot.step(&input) {
            Ok(out) => {
                self.camber_cmd = out.command.delta;
                self.fault = 0;
            }
            Err(f) => {
                // As on the vehicle: the last safe command is held.
                self.camber_cmd = self.autopilot.held_command();
                self.fault = f.code();
            }
        }
        self.y_r = reference[0];
        self.t = t + h; // the master's time, never accumulated
        Ok(())
    }

    /// The value of variable `vr`.
    pub fn get(&self, vr: u32) -> Result<f64, String> {
        Ok(match vr {
            0..=8 => self.inputs[vr as usize],
            vr::CAMBER_CMD => self.camber_cmd,
            vr::Y_R => self.y_r,
            vr::FAULT => f64::from(self.fault),
            _ => return Err(format!("the controller FMU has no variable with valueReference {vr}")),
        })
    }

    /// Sets input `vr`. A non-finite measurement is accepted: the vehicle computer drops it
    /// and reports a fault, as on the vehicle.
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match self.inputs.get_mut(vr as usize) {
            Some(v) => *v = value,
            None => return Err(format!("valueReference {vr} is not an input of the controller FMU")),
        }
        Ok(())
    }
}
