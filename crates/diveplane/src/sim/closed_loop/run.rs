//! Running the closed loop: the whole record ([`ClosedLoop::run`]), each sample handed to
//! an observer (what a sweep that needs only metrics runs), or the plant state alone.

use super::{ClosedLoop, CycleLog, LoopState, Sample, MAX_STATES};
use crate::control::{ControlError, DepthLaw, PitchLaw};
use crate::disturbance::Disturbance;
use crate::sim::driver::{integrate, Sampling, SimError};
use crate::sim::integrator::{StepStats, Stepper};
use crate::sim::sampled::TickRecord;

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

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> ClosedLoop<D, P, W> {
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
        self.run_sampled(stepper, initial, sampling, |sys, ts, xs| sys.samples(ts, xs, &mut observe))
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
        self.run_sampled(stepper, initial, sampling, |_, ts, xs| {
            for (&t, x) in ts.iter().zip(xs) {
                observe(t, [x[0], x[1], x[2], x[3]]);
            }
            Ok(())
        })
    }

    fn run_sampled<St: Stepper<MAX_STATES>>(
        &self,
        stepper: St,
        initial: [f64; 4],
        sampling: Sampling,
        mut at_samples: impl FnMut(&Self, &[f64], &[LoopState]) -> Result<(), (usize, ControlError)>,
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
        let (sys, outcome) = integrate(sys, stepper, x0, sampling, |sys, ts, xs| {
            let observed = at_samples(sys, ts, xs);
            let seen = observed.as_ref().err().map_or(xs.len(), |(k, _)| k + 1);
            estimates_max =
                xs[..seen].iter().fold(estimates_max, |m, x| estimates.iter().fold(m, |m, &i| m.max(x[i].abs())));
            observed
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
