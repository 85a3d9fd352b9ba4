//! diveplane-fmu: FMI 2.0 co-simulation FMUs of diveplane's dive-plane model (Singh &
//! Bandyopadhyay 1999), for Simulink, OpenModelica, Dymola or FMPy (docs/fmu.md).
//!
//! One shared library serves two FMUs; which one an instance is comes from its
//! `resources/diveplane_fmu.toml`:
//!
//! - the **plant** ([`plant`]): Eq. (1) as Eq. (5)-(6) with the camber actuator (limit,
//!   rate limit, servo lag), the caudal foils (Eq. 3-4, their Strouhal numbers latched once
//!   per flap cycle) and the scenario's disturbance (Eq. 2, waves and seas), integrated by
//!   the simulator's RK4 at the scenario's `step_s`. Inputs: the camber command and the two
//!   Strouhal numbers; outputs: the state, the applied camber, the foils' and the
//!   disturbance's loads.
//! - the **controller** ([`controller`]): the scenario's depth law (Eq. 13 or Eq. 56, or any
//!   law of the scenario files) on `diveplane-core`'s vehicle computer, sampled at
//!   `vehicle_computer.period_s`, with its command model (Eq. 8 or the fourth-order one).
//!   Inputs: the measured state, the applied camber and the foils' loads; output: the camber
//!   command.
//!
//! [`fmi2`] holds every `extern "C"` function of the FMI 2.0 co-simulation interface;
//! [`description`] writes `modelDescription.xml`; [`resources`] lays out and reads the
//! scenario the FMU carries, and derives its GUID from the content.
#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod controller;
pub mod description;
pub mod fmi2;
pub mod plant;
pub mod resources;

pub use controller::Controller;
pub use description::{model_description, variables, Variable};
pub use plant::Plant;
pub use resources::{guid, Role};

/// One FMU's model: what an instance steps.
#[derive(Clone, Debug)]
pub enum Model {
    /// The vehicle with its actuators and disturbance.
    Plant(Box<Plant>),
    /// The scenario's sampled depth law.
    Controller(Box<Controller>),
}

impl Model {
    /// The model of `role` built from a loaded scenario, or a one-line reason naming the field
    /// the FMU cannot represent.
    pub fn build(role: Role, scenario: &diveplane::scenario::Scenario) -> Result<Self, String> {
        Ok(match role {
            Role::Plant => Self::Plant(Box::new(Plant::from_scenario(scenario)?)),
            Role::Controller => Self::Controller(Box::new(Controller::from_scenario(scenario)?)),
        })
    }

    /// The value of variable `vr`.
    pub fn get(&self, vr: u32) -> Result<f64, String> {
        match self {
            Self::Plant(p) => p.get(vr),
            Self::Controller(c) => c.get(vr),
        }
    }

    /// Sets input `vr` to `value`.
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match self {
            Self::Plant(p) => p.set(vr, value),
            Self::Controller(c) => c.set(vr, value),
        }
    }

    /// Advances from `t` (s) by `h` (s).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match self {
            Self::Plant(p) => p.do_step(t, h),
            Self::Controller(c) => c.do_step(t, h),
        }
    }

    /// The time it has reached (s).
    pub fn time(&self) -> f64 {
        match self {
            Self::Plant(p) => p.time(),
            Self::Controller(c) => c.time(),
        }
    }

    /// The last time it can reach (s): the scenario's `simulation.duration_s`.
    pub fn stop_time(&self) -> f64 {
        match self {
            Self::Plant(p) => p.stop_time(),
            Self::Controller(c) => c.stop_time(),
        }
    }
}

/// Checks a communication step `[t, t + h]` against a model at time `now` that ends at
/// `stop` (the scenario's duration): the step must start where the model is and stay
/// within the scenario.
pub(crate) fn check_step(now: f64, stop: f64, t: f64, h: f64) -> Result<(), String> {
    if !(h > 0.0 && h.is_finite()) {
        return Err(format!("communicationStepSize must be positive and finite, got {h}"));
    }
    if !((t - now).abs() <= 1e-9 * now.abs().max(1.0)) {
        return Err(format!("currentCommunicationPoint {t} s is not the FMU's time {now} s"));
    }
    if t + h > stop * (1.0 + 1e-12) + 1e-12 {
        return Err(format!(
            "the step to {} s goes past simulation.duration_s = {stop} s, the last time the FMU's scenario \
             (its sea, its command) is built for",
            t + h
        ));
    }
    Ok(())
}
