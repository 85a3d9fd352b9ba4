//! The loop's side of the vehicle computer (`super::super::sampled`): its reset at the start
//! of a run, and one tick at t = k T on the plant's state.

use super::{ClosedLoop, LoopState};
use crate::control::{DepthLaw, PitchLaw, ReferenceGovernor};
use crate::disturbance::Disturbance;
use diveplane_core::autopilot::StepInput;

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> ClosedLoop<D, P, W> {
    /// The vehicle computer at rest at plant state `initial`: its estimator there, the law's
    /// states at their initial values, the command model at rest, no tick taken.
    pub(super) fn reset_computer(&mut self, initial: [f64; 4]) {
        let states = self.command.model_states();
        if let Some(c) = self.computer.as_mut() {
            c.autopilot.reset(initial);
            self.command.model_initial(&mut c.model[..states]);
        }
    }

    /// One tick of the vehicle computer at `t` on the plant state `x`.
    pub(super) fn computer_tick(&mut self, t: f64, x: &LoopState) {
        let truth = [x[0], x[1], x[2], x[3]];
        let target = self.governor.as_ref().map_or_else(|| self.command.target_depth(), ReferenceGovernor::target);
        let n = self.command.model_states();
        let applied = if self.camber.has_state() {
            x[4]
        } else {
            self.camber.clip(self.computer.as_ref().map_or(0.0, |c| c.held.delta))
        };
        let foil = self.foil_forcing(t);
        let adapted = self.depth.adapted();
        let command = self.command;
        let disturbance = &self.disturbance;
        let Some(c) = self.computer.as_mut() else { return };
        let measurement = c.read(t, truth, disturbance);
        // The command model at this tick, then one RK4 step of it to the next, target held.
        let mut rates = [0.0; 4];
        let reference = command.model_reference(&c.model[..n], target, &mut rates[..n]);
        let h = c.period;
        let stage = |y: &[f64; 4], k: &[f64; 4], a: f64| -> [f64; 4] { std::array::from_fn(|i| y[i] + a * k[i]) };
        let deriv = |y: &[f64; 4]| -> [f64; 4] {
            let mut r = [0.0; 4];
            command.model_reference(&y[..n], target, &mut r[..n]);
            r
        };
        let k1 = rates;
        let k2 = deriv(&stage(&c.model, &k1, 0.5 * h));
        let k3 = deriv(&stage(&c.model, &k2, 0.5 * h));
        let k4 = deriv(&stage(&c.model, &k3, h));
        for i in 0..n {
            c.model[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let input = StepInput { t, measurement, applied_camber_m: applied, reference, foil, truth: Some(truth) };
        c.tick(input, adapted);
    }
}
