//! Several runs of the Eq. (56) loop integrated at once, one per [`F64x4`] lane: the plant of
//! Eq. (1/5) with its crossflow and hydrostatics, the Section C wave of Eq. (2) (or calm
//! water), the Eq. (56) law with its integral state, and the fourth-order command model. The
//! law's closed form (one nominal model for every run), the stepper's stage sums, sine and
//! cosine of theta and a regular wave in every lane are evaluated for four states in one pass
//! (the last two through `math::libm_lanes`, libm's bits); the breadth moments, the command
//! model, any other disturbance and each run's own plant rows stay scalar, per lane. A run's
//! output samples wait until it has four, across steps, and the law evaluates them together.
//!
//! Two ways to step four lanes with Dormand-Prince 5(4) (the stepper of
//! [`super::DormandPrince`], to the bit):
//! - [`Control::PerLane`]: each lane keeps its own time, step size and accept/reject decision,
//!   as if it ran alone, and a lane whose run ends takes the next one. Every run gets the bits of
//!   [`crate::scenario::Scenario::run_summary`].
//! - [`Control::Lockstep`]: four runs share the time and the step size, taken from the largest
//!   error of the four, and a step stands only if every lane accepts it.
//!
//! This is the measurement for sweeps of one Eq. (56) controller against many plants
//! (`sweeps/paper_uncertainty.toml`); loops with foils, actuator limits or lag, a governor, a
//! vehicle computer or a relative-velocity sea are refused ([`LanesError::Unsupported`]).

mod control;
mod stepper;

use super::driver::Sampling;
use super::integrator::{StepStats, Tolerances};
use super::Sample;
use crate::control::{DepthCommand, DepthInput, DepthLaw, DorsalOnlyController, DorsalOutput, FoilForcing, LawError};
use crate::disturbance::{Disturbance, Disturbances, WaveDisturbance, WaveLanes};
use crate::scenario::{Integrator, Scenario};
use crate::scenario::{SampleMetrics, Summary};
use crate::vehicle::{CamberActuator, Forcing, PlantModel};
use diveplane_core::law::SAMPLE_BATCH;
use diveplane_core::laws::command::ReferenceCommand;
use diveplane_core::laws::dorsal_only::DorsalOnlyLaw;
use diveplane_core::math::lanes::{F64x4, Lanes, LANES};
use stepper::error_norm;

/// Live loop states: `(z, w, q, theta, int_xi1, y_r, y_r', y_r'', y_r''')`.
const N: usize = 9;

// A batch of samples is one `F64x4` of thetas.
const _: () = assert!(SAMPLE_BATCH == LANES);

/// How the lanes share (or do not share) the step size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// One run at a time, `f64` arithmetic (the reference of the other two).
    Scalar,
    /// Each lane its own step-size control (the bits of a run alone).
    PerLane,
    /// One step size for four runs.
    Lockstep,
}

/// Why a set of scenarios cannot run in lanes.
#[derive(Debug, thiserror::Error)]
pub enum LanesError {
    /// The scenario's loop is not one this path covers.
    #[error("{path}: not a loop the lanes cover: {reason}")]
    Unsupported {
        /// The scenario file.
        path: String,
        /// What it has that the lanes do not.
        reason: &'static str,
    },
}

/// One run: its plant, sea and initial state; the law, the command and the tolerances are
/// the set's.
struct Case<'a> {
    plant: &'a PlantModel,
    disturbance: &'a Disturbances,
    /// The disturbance when it is one regular wave (the sweeps' calm runs are waves of zero
    /// amplitude): four lanes of those evaluate it in one pass.
    wave: Option<&'a WaveLanes<f64>>,
    camber: &'a CamberActuator,
    x0: [f64; N],
    shares_moments: bool,
}

/// What the runs of a set share.
struct Shared<'a> {
    law: &'a DorsalOnlyLaw,
    command: ReferenceCommand,
    target: f64,
    tol: Tolerances,
    sampling: Sampling,
}

/// The outcome of each run, in order, and the vector evaluations of the right-hand side.
#[derive(Debug)]
pub struct LaneRuns {
    /// Each run's summary (as `Scenario::run_summary` gives it), or the time at which it failed.
    pub summaries: Vec<Result<Summary, f64>>,
    /// Right-hand sides evaluated, counting four lanes as one (`Control::Scalar`: one run).
    pub vector_evals: u64,
    /// Of those, the ones whose lanes' waves were evaluated in one pass (every lane's sea one
    /// regular wave).
    pub wave_passes: u64,
}

fn unsupported(s: &Scenario, reason: &'static str) -> LanesError {
    LanesError::Unsupported { path: s.path.display().to_string(), reason }
}

fn case(s: &Scenario) -> Result<(Case<'_>, Shared<'_>), LanesError> {
    let l = &s.closed_loop;
    let law = l
        .depth_law()
        .downcast_ref::<DorsalOnlyController>()
        .ok_or_else(|| unsupported(s, "the depth law is not Eq. (56)"))?;
    let tol = match s.integrator {
        Integrator::Dopri5(tol) if !tol.locate_kinks => tol,
        _ => return Err(unsupported(s, "the integrator is not Dormand-Prince 5(4) (without locate_kinks)")),
    };
    let checks = [
        (l.foils().is_some(), "foils"),
        (l.camber_actuator().is_limited() || l.camber_actuator().has_state(), "a limited or lagged camber actuator"),
        (l.governor().is_some(), "a reference governor"),
        (l.is_sampled(), "a vehicle computer"),
        (l.disturbance().flow(0.0, 0.0).is_some(), "a sea in the relative-velocity formulation"),
        (l.state_len() != N, "a loop state other than the plant, one integral and the command model"),
    ];
    if let Some((_, reason)) = checks.iter().find(|c| c.0) {
        return Err(unsupported(s, reason));
    }
    let command = l.command().runtime();
    if !matches!(command, ReferenceCommand::FourthOrder { .. }) {
        return Err(unsupported(s, "the command model is not the fourth-order one"));
    }
    let x0 = l.initial_state(s.initial);
    let case = Case {
        plant: l.plant().plant(),
        disturbance: l.disturbance(),
        wave: match l.disturbance().parts() {
            [one] => (**one).as_any().downcast_ref::<WaveDisturbance>().map(WaveDisturbance::lanes),
            _ => None,
        },
        camber: l.camber_actuator(),
        x0: core::array::from_fn(|i| x0[i]),
        shares_moments: l.shares_breadth_moments(),
    };
    let shared = Shared { law: law.law(), command, target: l.command().target_depth(), tol, sampling: s.sampling };
    Ok((case, shared))
}

/// Runs `scenarios` (all with the same Eq. (56) law, command, tolerances and sampling) with
/// `control`, and returns their summaries in order.
pub fn run(scenarios: &[&Scenario], control: Control) -> Result<LaneRuns, LanesError> {
    run_with_progress(scenarios, control, &mut |_| {})
}

/// [`run`], calling `progress(n)` as runs end (`n` more have ended since the last call).
pub fn run_with_progress(
    scenarios: &[&Scenario],
    control: Control,
    progress: &mut dyn FnMut(usize),
) -> Result<LaneRuns, LanesError> {
    let mut cases = Vec::with_capacity(scenarios.len());
    let mut shared: Option<Shared> = None;
    for s in scenarios {
        let (c, sh) = case(s)?;
        if let Some(first) = &shared {
            let same = first.law == sh.law
                && first.command == sh.command
                && first.tol == sh.tol
                && first.sampling == sh.sampling
                && first.target == sh.target;
            if !same {
                return Err(unsupported(s, "a law, command, tolerance or sampling unlike the first scenario's"));
            }
        } else {
            shared = Some(sh);
        }
        cases.push(c);
    }
    let Some(shared) = shared else { return Ok(LaneRuns { summaries: Vec::new(), vector_evals: 0, wave_passes: 0 }) };
    let mut runner = Runner { shared: &shared, cases: &cases, vector_evals: 0, wave_passes: 0, progress };
    let summaries = match control {
        Control::Scalar => (0..cases.len()).map(|i| runner.per_lane::<f64>(&[i])).flat_map(|v| v.into_iter()).collect(),
        Control::PerLane => runner.per_lane::<F64x4>(&(0..cases.len()).collect::<Vec<_>>()),
        Control::Lockstep => {
            (0..cases.len()).collect::<Vec<_>>().chunks(LANES).flat_map(|c| runner.lockstep(c)).collect()
        }
    };
    Ok(LaneRuns { summaries, vector_evals: runner.vector_evals, wave_passes: runner.wave_passes })
}

/// The loop's state of every lane, component by component.
type States<T> = [T; N];

/// The lane types the law's closed form is instantiated for.
pub trait LaneLaw: Lanes {
    /// [`DorsalOnlyLaw::camber_lanes`] in these lanes.
    fn camber(
        law: &DorsalOnlyLaw,
        x: [Self; 4],
        trig: (Self, Self),
        moments: [Self; 4],
        integral: Self,
        reference: [Self; 4],
    ) -> Result<DorsalOutput<Self>, LawError>;
}

macro_rules! lane_law {
    ($($t:ty),*) => {$(
        impl LaneLaw for $t {
            #[inline(always)]
            fn camber(
                law: &DorsalOnlyLaw,
                x: [Self; 4],
                trig: (Self, Self),
                moments: [Self; 4],
                integral: Self,
                reference: [Self; 4],
            ) -> Result<DorsalOutput<Self>, LawError> {
                law.camber_lanes(x, trig, moments, integral, reference)
            }
        }
    )*};
}
lane_law!(f64, F64x4);

/// One lane's run under per-lane control.
struct Lane {
    run: Option<usize>,
    t: f64,
    h: f64,
    x: [f64; N],
    f: [f64; N],
    rejected_here: bool,
    next_sample: usize,
    /// Samples interpolated but not yet evaluated: the law takes them four at a time, across
    /// steps (a wave run's step holds one or two).
    pending: Pending,
    stats: StepStats,
    metrics: SampleMetrics,
}

#[derive(Clone, Copy)]
struct Pending {
    ts: [f64; SAMPLE_BATCH],
    xs: [[f64; N]; SAMPLE_BATCH],
    len: usize,
}

struct Runner<'a> {
    shared: &'a Shared<'a>,
    cases: &'a [Case<'a>],
    vector_evals: u64,
    wave_passes: u64,
    progress: &'a mut dyn FnMut(usize),
}

/// Reports the runs of `out` that ended since `seen` runs had.
fn report_ended(progress: &mut dyn FnMut(usize), out: &[Option<Result<Summary, f64>>], seen: &mut usize) {
    let ended = out.iter().filter(|o| o.is_some()).count();
    if ended > *seen {
        progress(ended - *seen);
        *seen = ended;
    }
}

impl Runner<'_> {
    /// The loop's right-hand side in every lane: lane `i` at time `t[i]` on run `run[i]`
    /// (`None`: an idle lane, evaluated on its state and ignored). `Err(i)`: lane `i`'s law
    /// failed (b* too small).
    #[inline]
    fn rhs<T: LaneLaw>(
        &mut self,
        t: [f64; LANES],
        x: &States<T>,
        run: &[Option<usize>; LANES],
    ) -> Result<States<T>, usize> {
        self.vector_evals += 1;
        let sh = self.shared;
        let lanes = T::COUNT;
        let law_profile = sh.law.model().profile();
        // An idle lane repeats a live lane's run, so that its sea does not break the wave's pass.
        let donor = run.iter().flatten().next().copied().unwrap_or(0);
        let case_of = |i: usize| &self.cases[run[i].unwrap_or(donor)];
        // sin and cos of theta, and a wave in every lane, in one pass (libm's bits).
        let tr = x[3].libm_sin_cos();
        let trig: [(f64, f64); LANES] =
            core::array::from_fn(|i| if i < lanes { (tr.0.lane(i), tr.1.lane(i)) } else { (0.0, 1.0) });
        let waves: [_; LANES] = core::array::from_fn(|i| case_of(i.min(lanes - 1)).wave);
        let mut forcing = [Forcing::default(); LANES];
        let all_waves = if let [Some(a), Some(b), Some(c), Some(d)] = waves { Some([a, b, c, d]) } else { None };
        if let Some(waves) = all_waves {
            self.wave_passes += 1;
            let f = WaveLanes::<T>::gather(|i| waves[i]).at(T::from_fn(|i| t[i]), x[0]);
            for (i, fi) in forcing.iter_mut().enumerate().take(lanes) {
                *fi = Forcing { heave: f.heave.lane(i), pitch: f.pitch.lane(i), zdot_fluid: f.zdot_fluid.lane(i) };
            }
        }
        // Per lane: the breadth moments, any other disturbance and the command model.
        let mut moments = [[0.0; 4]; LANES];
        let mut reference = [[0.0; 4]; LANES];
        let mut command_rate = [0.0; LANES];
        for i in 0..lanes {
            let lane = |k: usize| x[k].lane(i);
            moments[i] = law_profile.moments(lane(1), lane(2));
            if all_waves.is_none() {
                forcing[i] = case_of(i).disturbance.at(t[i], lane(0));
            }
            let mut rates = [0.0; 4];
            reference[i] = sh.command.model_reference(&[lane(5), lane(6), lane(7), lane(8)], sh.target, &mut rates);
            command_rate[i] = rates[3];
        }
        let p = [x[0], x[1], x[2], x[3]];
        let m = core::array::from_fn(|k| T::from_fn(|i| moments[i][k]));
        let r = core::array::from_fn(|k| T::from_fn(|i| reference[i][k]));
        let law = T::camber(sh.law, p, tr, m, x[4], r).map_err(|_| {
            (0..lanes)
                .filter(|&i| run[i].is_some())
                .find(|&i| {
                    let pi = p.map(|v| v.lane(i));
                    sh.law.camber_lanes(pi, trig[i], moments[i], x[4].lane(i), reference[i]).is_err()
                })
                .or_else(|| (0..lanes).find(|&i| run[i].is_some()))
                .unwrap_or(0)
        })?;
        let mut dx = [T::splat(0.0); N];
        // Each lane's own plant; an unlimited actuator applies the command.
        let mut plant = [[0.0; 4]; LANES];
        for (i, row) in plant.iter_mut().enumerate().take(lanes) {
            let case = case_of(i);
            let pi = p.map(|v| v.lane(i));
            let f = forcing[i];
            let extra = Forcing { heave: f.heave + 0.0, pitch: f.pitch + 0.0, zdot_fluid: f.zdot_fluid };
            let pf = case.plant.camber_forcing(case.camber.clip(law.delta.lane(i)), extra);
            let pm = if case.shares_moments { moments[i] } else { case.plant.profile().moments(pi[1], pi[2]) };
            *row = case.plant.rhs_given_moments(pi, pf, (pi[1], pi[2]), pm, trig[i]);
        }
        for (k, d) in dx.iter_mut().enumerate().take(4) {
            *d = T::from_fn(|i| plant[i][k]);
        }
        dx[4] = law.lie.xi[0] - r[0];
        dx[5] = x[6];
        dx[6] = x[7];
        dx[7] = x[8];
        dx[8] = T::from_fn(|i| command_rate[i]);
        Ok(dx)
    }

    /// The output samples of `run` at times `ts` and states `xs` (at most [`SAMPLE_BATCH`]),
    /// into its metrics in order: the law evaluates them in one pass
    /// ([`DepthLaw::commands`]), with the bits of `ClosedLoop::sample`. The metrics read no
    /// disturbance, so the wave is not evaluated. `Err(k)`: the law failed at sample `k`.
    fn samples(&self, run: usize, ts: &[f64], xs: &[[f64; N]], metrics: &mut SampleMetrics) -> Result<(), usize> {
        let sh = self.shared;
        let case = &self.cases[run];
        debug_assert!(ts.len() <= SAMPLE_BATCH && ts.len() == xs.len());
        let n = ts.len().min(xs.len()).min(SAMPLE_BATCH);
        if n == 0 {
            return Ok(());
        }
        let mut integral = [[0.0]; SAMPLE_BATCH];
        let mut reference = [[0.0; 4]; SAMPLE_BATCH];
        let (sin, cos) = F64x4::from_fn(|i| xs[i.min(n - 1)][3]).libm_sin_cos();
        let trig: [_; SAMPLE_BATCH] = core::array::from_fn(|i| (sin.0[i], cos.0[i]));
        for (i, x) in xs.iter().enumerate().take(n) {
            integral[i] = [x[4]];
            reference[i] = sh.command.model_reference(&[x[5], x[6], x[7], x[8]], sh.target, &mut [0.0; 4]);
        }
        let input = |i: usize| DepthInput {
            t: ts[i],
            x: [xs[i][0], xs[i][1], xs[i][2], xs[i][3]],
            aux: &integral[i],
            reference: reference[i],
            foil: FoilForcing::default(),
            camber_max: case.camber.max(),
            sin_cos_theta: Some(trig[i]),
        };
        let mut inputs = [input(0); SAMPLE_BATCH];
        for (i, slot) in inputs.iter_mut().enumerate().take(n).skip(1) {
            *slot = input(i);
        }
        let mut commands = [DepthCommand::new(0.0, 0.0); SAMPLE_BATCH];
        let failed = sh.law.commands(&inputs[..n], &mut commands).err().map(|(k, _)| k.min(n - 1));
        for (i, c) in commands.iter().enumerate().take(failed.unwrap_or(n)) {
            let x = &xs[i];
            let applied = case.camber.clip(c.delta);
            metrics.push(&Sample {
                t: ts[i],
                z: x[0],
                w: x[1],
                q: x[2],
                theta: x[3],
                z_a: c.output,
                y_r: reference[i][0],
                y_cmd: reference[i][0],
                delta: applied,
                delta_cmd: c.delta,
                camber_at_limit: case.camber.at_limit(applied, c.delta),
                diagnostics: c.diagnostics,
                f_d: 0.0,
                m_d: 0.0,
                zdot_f: 0.0,
                f_p: 0.0,
                m_p: 0.0,
                st: [0.0; 2],
                tip: [0.0; 2],
                theta_star: 0.0,
            });
        }
        failed.map_or(Ok(()), Err)
    }

    /// Whether a state left the loop's range (not finite, past the pitch limit or breached).
    fn diverged(&self, run: usize, x: &[f64; N]) -> bool {
        let case = &self.cases[run];
        !x.iter().all(|v| v.is_finite())
            || x[3].abs() >= case.plant.theta_max
            || case.disturbance.breached(x[0]).is_some()
    }

    /// A fresh lane on `run`: f(0, x0), the sample at 0 and Hairer's starting step, as the
    /// scalar driver and stepper do.
    fn start(&mut self, run: usize) -> Result<Lane, f64> {
        let sh = self.shared;
        let x = self.cases[run].x0;
        let mut runs = [None; LANES];
        runs[0] = Some(run);
        let mut stats = StepStats::default();
        let n = sh.sampling.count();
        let mut metrics = SampleMetrics::new(sh.target, sh.sampling.time(n.saturating_sub(1)));
        let f = self.rhs::<f64>([0.0; LANES], &x, &runs).map_err(|_| 0.0)?;
        stats.rhs_evals += 1;
        self.samples(run, &[0.0], &[x], &mut metrics).map_err(|_| 0.0)?;
        // Hairer's hinit, as `integrator::initial_step` with expo 1/5.
        let tol = &sh.tol;
        let zero = [0.0; N];
        let d0 = error_norm(tol, 0, &x, &x, &core::array::from_fn(|i| x[i] - zero[i]));
        let d1 = error_norm(tol, 0, &x, &x, &f);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let y: [f64; N] = core::array::from_fn(|i| x[i] + f[i] * h0);
        let f1 = self.rhs::<f64>([h0; LANES], &y, &runs).map_err(|_| h0)?;
        stats.rhs_evals += 1;
        let d2 = error_norm(tol, 0, &x, &x, &core::array::from_fn(|i| f1[i] - f[i])) / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        let h = (100.0 * h0).min(h1).min(tol.h_max);
        let pending = Pending { ts: [0.0; SAMPLE_BATCH], xs: [[0.0; N]; SAMPLE_BATCH], len: 0 };
        Ok(Lane { run: Some(run), t: 0.0, h, x, f, rejected_here: false, next_sample: 1, pending, stats, metrics })
    }

    /// The samples of lane `l`'s accepted step from `(t0, x0)` to its current state, and
    /// whether the run has ended. `Err`: the law failed at a sample.
    fn after_step(&self, l: &mut Lane, (t0, x0): (f64, [f64; N]), dense: &[[f64; N]; 4]) -> Result<bool, f64> {
        let sh = self.shared;
        let n = sh.sampling.count();
        let h = l.t - t0;
        while l.next_sample < n && sh.sampling.time(l.next_sample) < l.t {
            let ts = sh.sampling.time(l.next_sample);
            let xs = if h == 0.0 {
                l.x
            } else {
                let th = (ts - t0) / h;
                let th1 = 1.0 - th;
                let [r2, r3, r4, r5] = dense;
                core::array::from_fn(|i| x0[i] + (r2[i] + (r3[i] + (r4[i] + r5[i] * th1) * th) * th1) * th)
            };
            self.queue(l, ts, xs)?;
            l.next_sample += 1;
        }
        if l.next_sample < n && sh.sampling.time(l.next_sample) == l.t {
            self.queue(l, l.t, l.x)?;
            l.next_sample += 1;
        }
        let ended = l.t >= sh.sampling.t_end;
        if ended {
            self.flush(l)?;
        }
        Ok(ended)
    }

    /// Adds a sample to lane `l`'s pending ones, evaluating them once there are four.
    fn queue(&self, l: &mut Lane, t: f64, x: [f64; N]) -> Result<(), f64> {
        let p = &mut l.pending;
        (p.ts[p.len], p.xs[p.len]) = (t, x);
        p.len += 1;
        if p.len == SAMPLE_BATCH {
            self.flush(l)?;
        }
        Ok(())
    }

    /// Evaluates lane `l`'s pending samples into its metrics. `Err`: the time of the one at
    /// which the law failed.
    fn flush(&self, l: &mut Lane) -> Result<(), f64> {
        let p = l.pending;
        l.pending.len = 0;
        self.samples(l.run.unwrap_or(0), &p.ts[..p.len], &p.xs[..p.len], &mut l.metrics).map_err(|k| p.ts[k])
    }

    /// The time at which lane `l`'s run fails when it fails at `at`: that of a pending sample
    /// whose law fails, which the scalar driver evaluated before it went on.
    fn failure(&self, l: &mut Lane, at: f64) -> f64 {
        self.flush(l).err().unwrap_or(at)
    }

    fn summary(&self, l: &Lane) -> Summary {
        let mut s = l.metrics.summary(l.stats);
        s.actuators = l.metrics.actuators(&[], self.cases[l.run.unwrap_or(0)].camber);
        s
    }
}
