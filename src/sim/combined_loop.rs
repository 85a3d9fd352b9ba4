//! The combined dorsal + caudal closed loop (Fig. 2): a depth law on the dorsal fins
//! (the adaptive sliding mode of Eq. 9-20, or the dorsal-only law of Eq. 56 as a
//! baseline) and the flapping foils, either held at St* or driven once per cycle by the
//! adaptive predictive law of Eq. (34)-(38). Flap-cycle boundaries k T_p are events, so
//! integration steps end exactly on them and A_i changes only there.
//!
//! Loop state: `(z, w, q, theta, ∫(xi_1 - y_r), eta^(3), F^_d1, F^_d2)`.

use super::dorsal_loop::Sample;
use super::driver::{integrate, Monitored, Sampling, SimError};
use super::integrator::{OdeSystem, StepStats, Stepper};
use crate::control::adaptive_predictive::AdaptivePredictive;
use crate::control::adaptive_sliding::{AdaptiveSliding, ESTIMATES};
use crate::control::{CommandGenerator, ControlError, DorsalOnlyController};
use crate::disturbance::WaveDisturbance;
use crate::foils::FoilPair;
use crate::vehicle::{Forcing, VehicleModel};
use nalgebra::SVector;

/// Loop state dimension.
pub const COMBINED_STATES: usize = 10;
const NAMES: [&str; COMBINED_STATES] =
    ["z", "w", "q", "theta", "int_xi1", "eta_w", "eta_q", "eta_theta", "fd1_hat", "fd2_hat"];

/// The dorsal-fin depth law.
#[derive(Clone, Debug)]
pub enum DepthLaw {
    /// Eq. (13) with the adaptation of Eq. (17).
    AdaptiveSliding(AdaptiveSliding),
    /// Eq. (56), which needs no pitch control (the baseline with passive foils).
    DorsalOnly(DorsalOnlyController),
}

/// The caudal-foil pitch law.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per loop
pub enum PitchLaw {
    /// Both foils flap at St* throughout: no pitch control.
    Held,
    /// Eq. (34)-(38).
    AdaptivePredictive(AdaptivePredictive),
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
    /// rho^(k) after the update.
    pub estimate: [f64; 9],
}

/// The combined loop with its discrete (per-cycle) state.
#[derive(Clone, Debug)]
pub struct CombinedLoop {
    /// The simulated plant.
    pub plant: VehicleModel,
    /// Depth law.
    pub depth: DepthLaw,
    /// Pitch law.
    pub pitch: PitchLaw,
    /// The foils.
    pub foils: FoilPair,
    /// Depth reference.
    pub command: CommandGenerator,
    /// Optional waves.
    pub waves: Option<WaveDisturbance>,
    /// theta*(t).
    pub setpoint: PitchSetpoint,
    /// Initial (eta^, F^_d1, F^_d2).
    pub initial_estimates: [f64; ESTIMATES],
    /// The per-cycle state; start it with [`CycleState::at`] St*.
    pub cycles: CycleState,
}

/// The discrete state the flap-cycle events update.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleState {
    st: [f64; 2],
    next: usize,
    clip_count: usize,
    log: Vec<CycleLog>,
}

impl CycleState {
    /// Both foils at `st_star`, before the first cycle.
    pub fn at(st_star: f64) -> Self {
        Self { st: [st_star; 2], next: 0, clip_count: 0, log: Vec::new() }
    }
}

/// The continuous part of one evaluation.
struct Evaluation {
    delta: f64,
    s: f64,
    z_a: f64,
    xi1_rate: f64,
    rates: [f64; ESTIMATES],
    foil: (f64, f64),
}

impl CombinedLoop {
    /// Times a requested St or A was clipped.
    pub fn clip_count(&self) -> usize {
        self.cycles.clip_count
    }

    fn plant_state(x: &SVector<f64, COMBINED_STATES>) -> [f64; 4] {
        [x[0], x[1], x[2], x[3]]
    }

    fn evaluate(&self, t: f64, x: &SVector<f64, COMBINED_STATES>) -> Result<Evaluation, ControlError> {
        let p = Self::plant_state(x);
        let r = self.command.reference(t);
        let foil = self.foils.forces(t, self.cycles.st);
        Ok(match &self.depth {
            DepthLaw::AdaptiveSliding(law) => {
                let est = [x[5], x[6], x[7], x[8], x[9]];
                let out = law.law(t, &p, &est, &r, foil);
                Evaluation { delta: out.delta, s: out.s, z_a: p[0], xi1_rate: 0.0, rates: out.estimate_rates, foil }
            }
            DepthLaw::DorsalOnly(law) => {
                let out = law.camber(&p, x[4], &r)?;
                Evaluation {
                    delta: out.delta,
                    s: out.s,
                    z_a: out.lie.xi[0],
                    xi1_rate: out.lie.xi[0] - r[0],
                    rates: [0.0; ESTIMATES],
                    foil,
                }
            }
        })
    }

    fn forcing(&self, t: f64, z: f64, delta: f64, foil: (f64, f64)) -> Forcing<f64> {
        let d = self.waves.map(|w| w.at(t, z)).unwrap_or_default();
        self.plant.camber_forcing(
            delta,
            Forcing { heave: d.heave + foil.0, pitch: d.pitch + foil.1, zdot_fluid: d.zdot_fluid },
        )
    }

    fn sample(&self, t: f64, x: &SVector<f64, COMBINED_STATES>) -> Result<Sample, ControlError> {
        let ev = self.evaluate(t, x)?;
        let d = self.waves.map(|w| w.at(t, x[0])).unwrap_or_default();
        Ok(Sample {
            t,
            z: x[0],
            w: x[1],
            q: x[2],
            theta: x[3],
            z_a: ev.z_a,
            y_r: self.command.reference(t)[0],
            delta: ev.delta,
            s: ev.s,
            b_star: f64::NAN,
            f_d: d.heave,
            m_d: d.pitch,
            zdot_f: d.zdot_fluid,
            f_p: ev.foil.0,
            m_p: ev.foil.1,
            st: self.cycles.st,
            tip: self.cycles.st.map(|s| self.foils.tip_travel(s)),
            theta_star: self.setpoint.at(t),
        })
    }

    /// The loop state at `initial` plant state with the initial estimates.
    pub fn initial_state(&self, initial: [f64; 4]) -> SVector<f64, COMBINED_STATES> {
        let e = self.initial_estimates;
        SVector::from([initial[0], initial[1], initial[2], initial[3], 0.0, e[0], e[1], e[2], e[3], e[4]])
    }

    /// Runs the loop; returns samples, per-cycle logs, the clip count and the outcome.
    pub fn run<St: Stepper<COMBINED_STATES>>(
        &self,
        stepper: &mut St,
        initial: [f64; 4],
        sampling: Sampling,
    ) -> CombinedRun {
        let mut sys = self.clone();
        let mut samples = Vec::with_capacity(sampling.count());
        let mut estimates_max = 0.0f64;
        let x0 = self.initial_state(initial);
        let outcome = integrate(&mut sys, stepper, x0, sampling, |sys, t, x| {
            estimates_max = x.iter().skip(5).fold(estimates_max, |m, v| m.max(v.abs()));
            samples.push(sys.sample(t, x)?);
            Ok(())
        });
        let rho_max = sys.cycles.log.iter().flat_map(|c| c.estimate).fold(0.0f64, |m, v| m.max(v.abs()));
        CombinedRun {
            samples,
            cycles: sys.cycles.log,
            clip_count: sys.cycles.clip_count,
            estimate_max_abs: estimates_max.max(rho_max),
            outcome,
        }
    }
}

/// The result of a combined run.
#[derive(Clone, Debug)]
pub struct CombinedRun {
    /// Samples (up to a failure, if any).
    pub samples: Vec<Sample>,
    /// One entry per flap cycle.
    pub cycles: Vec<CycleLog>,
    /// Clipped requests.
    pub clip_count: usize,
    /// Largest |estimate| of any adapted parameter (eta^, F^_d, rho^).
    pub estimate_max_abs: f64,
    /// Counters, or why the run stopped.
    pub outcome: Result<StepStats, SimError>,
}

impl OdeSystem<COMBINED_STATES> for CombinedLoop {
    type Fault = ControlError;
    fn rhs(&self, t: f64, x: &SVector<f64, COMBINED_STATES>) -> Result<SVector<f64, COMBINED_STATES>, ControlError> {
        let ev = self.evaluate(t, x)?;
        let p = Self::plant_state(x);
        let d = self.plant.rhs(p, self.forcing(t, p[0], ev.delta, ev.foil));
        let r = ev.rates;
        Ok(SVector::from([d[0], d[1], d[2], d[3], ev.xi1_rate, r[0], r[1], r[2], r[3], r[4]]))
    }
}

impl Monitored<COMBINED_STATES> for CombinedLoop {
    fn state_names(&self) -> &[&'static str; COMBINED_STATES] {
        &NAMES
    }
    fn out_of_range(&self, x: &SVector<f64, COMBINED_STATES>) -> Option<String> {
        let limit = self.plant.theta_max;
        (x[3].abs() >= limit)
            .then(|| format!("|theta| = {:.4} rad reached the model limit theta_m = {limit} rad", x[3].abs()))
    }
    fn next_event(&self) -> Option<f64> {
        match self.pitch {
            PitchLaw::Held => None,
            PitchLaw::AdaptivePredictive(_) => Some(self.cycles.next as f64 * self.foils.period()),
        }
    }
    fn on_event(&mut self, t: f64, x: &SVector<f64, COMBINED_STATES>) -> Result<(), ControlError> {
        let theta_err = x[3] - self.setpoint.at(t);
        let st_star = self.foils.st_star;
        let PitchLaw::AdaptivePredictive(ctrl) = &mut self.pitch else {
            return Ok(());
        };
        let upd = ctrl.update(theta_err, 0.0);
        let limited = upd.requested.map(|r| self.foils.limit(st_star + r));
        let st = limited.map(|(s, _, _)| s);
        let clipped = limited.iter().any(|l| l.2);
        ctrl.commit([st[0] - st_star, st[1] - st_star]);
        self.cycles.clip_count += usize::from(clipped);
        self.cycles.st = st;
        self.cycles.log.push(CycleLog {
            k: self.cycles.next,
            t,
            theta_err,
            st,
            tip: st.map(|s| self.foils.tip_travel(s)),
            clipped,
            prediction_error: upd.prediction_error,
            estimate: ctrl.estimate(),
        });
        self.cycles.next += 1;
        Ok(())
    }
}
