//! The loop's events and monitor: the flap-cycle boundaries k T_p, where the discrete pitch
//! law (Eq. 35-38) sets the next cycle's Strouhal numbers, the reference governor's updates
//! and the vehicle computer's ticks; and the checks that stop a diverging run.

use super::{ClosedLoop, CycleLog, LoopState, MAX_STATES};
use crate::control::{ControlError, DepthLaw, PitchLaw, ReferenceGovernor, MAX_ESTIMATES};
use crate::disturbance::Disturbance;
use crate::sim::driver::{Divergence, Monitored};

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
            self.flap_cycle(t, x)?;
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

    fn flap_cycle(&mut self, t: f64, x: &LoopState) -> Result<(), ControlError> {
        // On a vehicle computer the pitch law sees the latest estimate.
        let theta = self.computer.as_ref().and_then(|c| c.estimate).map_or(x[3], |e| e.x[3]);
        let theta_err = theta - self.setpoint.at(t);
        let Some(foils) = &self.foils else { return Ok(()) };
        let st_star = foils.st_star();
        let req = self.pitch.try_cycle(theta_err)?;
        let st_requested = req.st_deviation.map(|r| st_star + r);
        let limited = st_requested.map(|s| foils.limit(s));
        let st = limited.map(|(s, _, _)| s);
        let clipped = limited.iter().any(|l| l.2);
        self.pitch.try_applied([st[0] - st_star, st[1] - st_star])?;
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
            st_requested,
            clipped,
            prediction_error: req.prediction_error,
            estimate,
        });
        self.cycles.next += 1;
        Ok(())
    }
}
