//! The integration loop: steps a system to the end time, samples it on a grid
//! that does not depend on the step size (Hermite interpolation inside steps),
//! and stops with the time and state when the state stops being finite or leaves
//! the model's validity range.

use super::integrator::{hermite, OdeSystem, StepError, StepStats, Stepper};
use nalgebra::SVector;

/// A run that could not be completed. Every variant gives the time and the state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state became non-finite or left the model's range.
    #[error("diverged at t = {t:.6} s: {reason}; state {state}")]
    Diverged {
        /// Time (s).
        t: f64,
        /// Named state values.
        state: String,
        /// What went wrong.
        reason: String,
    },
    /// The system (e.g. the controller) could not be evaluated.
    #[error("stopped at t = {t:.6} s: {message}; state {state}")]
    Fault {
        /// Time (s).
        t: f64,
        /// Named state values.
        state: String,
        /// The fault.
        message: String,
    },
    /// The adaptive stepper could not meet its tolerance.
    #[error("step size {h:.3e} s fell below the minimum at t = {t:.6} s; state {state}")]
    StepSizeTooSmall {
        /// Time (s).
        t: f64,
        /// Step (s).
        h: f64,
        /// Named state values.
        state: String,
    },
    /// Settings that cannot run.
    #[error("invalid simulation settings: {0}")]
    Settings(String),
}

impl SimError {
    /// True for a run that diverged (as opposed to one that faulted).
    pub fn is_divergence(&self) -> bool {
        matches!(self, Self::Diverged { .. } | Self::StepSizeTooSmall { .. })
    }
}

/// Formats a state with its names, e.g. `[z=1.0, w=0.2]`.
pub fn format_state<const N: usize>(names: &[&str; N], x: &SVector<f64, N>) -> String {
    let parts: Vec<String> = names.iter().zip(x.iter()).map(|(n, v)| format!("{n}={v:.6e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// What the loop needs to know about a system beyond its right-hand side: names,
/// validity, and discrete events (e.g. flap-cycle boundaries) on which steps end.
pub trait Monitored<const N: usize>: OdeSystem<N> {
    /// State names, for messages.
    fn state_names(&self) -> &[&'static str; N];
    /// `Some(reason)` when the state has left the model's validity range.
    fn out_of_range(&self, x: &SVector<f64, N>) -> Option<String>;
    /// Time of the next unhandled event (s), if any. Steps end exactly there.
    fn next_event(&self) -> Option<f64> {
        None
    }
    /// Handles the event due at `t` (updates discrete state); the loop then
    /// re-evaluates the derivative, since the right-hand side may have changed.
    fn on_event(&mut self, _t: f64, _x: &SVector<f64, N>) -> Result<(), Self::Fault> {
        Ok(())
    }
}

/// Output sampling: every `dt` seconds from 0 to `t_end`, both included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// End time (s).
    pub t_end: f64,
    /// Sample interval (s).
    pub dt: f64,
}

impl Sampling {
    /// Number of samples.
    pub fn count(&self) -> usize {
        (self.t_end / self.dt + 1e-9).floor() as usize + 1
    }
    /// Time of sample `k` (computed, never accumulated).
    pub fn time(&self, k: usize) -> f64 {
        (k as f64 * self.dt).min(self.t_end)
    }
}

/// Integrates `sys` from `x0` at t = 0 to `sampling.t_end`, calling `observe(sys, t, x)`
/// at every sample time (after any event due then). Returns the stepper's counters.
pub fn integrate<S, St, const N: usize>(
    sys: &mut S,
    stepper: &mut St,
    x0: SVector<f64, N>,
    sampling: Sampling,
    mut observe: impl FnMut(&S, f64, &SVector<f64, N>) -> Result<(), S::Fault>,
) -> Result<StepStats, SimError>
where
    S: Monitored<N>,
    St: Stepper<N>,
{
    if !(sampling.t_end > 0.0 && sampling.dt > 0.0 && sampling.t_end.is_finite()) {
        return Err(SimError::Settings(format!(
            "duration {} s and sample interval {} s must be positive",
            sampling.t_end, sampling.dt
        )));
    }
    let names = *sys.state_names();
    let fault = |t: f64, x: &SVector<f64, N>, f: S::Fault| SimError::Fault {
        t,
        state: format_state(&names, x),
        message: f.to_string(),
    };
    let (mut t, mut x) = (0.0, x0);
    // Events due at the start (e.g. the first flap cycle) come before the first derivative.
    while let Some(te) = sys.next_event().filter(|&te| te <= t) {
        sys.on_event(te, &x).map_err(|e| fault(te, &x, e))?;
    }
    let mut f = sys.rhs(t, &x).map_err(|e| fault(t, &x, e))?;
    stepper.count_eval();
    observe(sys, t, &x).map_err(|e| fault(t, &x, e))?;
    let n_samples = sampling.count();
    let mut next = 1;
    while t < sampling.t_end {
        let t_max = sys.next_event().map_or(sampling.t_end, |te| te.min(sampling.t_end));
        let mut step = stepper.step(sys, t, &x, &f, t_max).map_err(|e| match e {
            StepError::Fault { t: tf, fault: fl } => fault(tf, &x, fl),
            StepError::StepSizeTooSmall { t, h } => {
                SimError::StepSizeTooSmall { t, h, state: format_state(&names, &x) }
            }
        })?;
        let bad = if step.x.iter().all(|v| v.is_finite()) {
            sys.out_of_range(&step.x)
        } else {
            Some("state is not finite".to_string())
        };
        if let Some(reason) = bad {
            return Err(SimError::Diverged { t: step.t, state: format_state(&names, &step.x), reason });
        }
        // Samples strictly inside the step come before any event at its end; a sample at the
        // end itself sees the state after the event.
        while next < n_samples && sampling.time(next) < step.t {
            let ts = sampling.time(next);
            let xs = hermite(t, &x, &f, &step, ts);
            observe(sys, ts, &xs).map_err(|e| fault(ts, &xs, e))?;
            next += 1;
        }
        let mut handled = false;
        while let Some(te) = sys.next_event().filter(|&te| te <= step.t) {
            sys.on_event(te, &step.x).map_err(|e| fault(te, &step.x, e))?;
            handled = true;
        }
        if handled {
            step.f = sys.rhs(step.t, &step.x).map_err(|e| fault(step.t, &step.x, e))?;
            stepper.count_eval();
        }
        if next < n_samples && sampling.time(next) == step.t {
            observe(sys, step.t, &step.x).map_err(|e| fault(step.t, &step.x, e))?;
            next += 1;
        }
        (t, x, f) = (step.t, step.x, step.f);
    }
    Ok(stepper.stats())
}
