//! The closed loop of the paper's simulations: the (possibly perturbed) plant of
//! Eq. (1) with waves (Eq. 2, Section C), the command generator, and the
//! dorsal-only law of Eq. (56) built on the nominal model, with f_p = m_p = 0 (Eq. 39).
//!
//! Loop state: `(z, w, q, theta, ∫(xi_1 - y_r) dt)`; the integral feeds Eq. (52).

use super::driver::{integrate, Monitored, Sampling, SimError};
use super::integrator::{OdeSystem, StepStats, Stepper};
use crate::control::{CommandGenerator, ControlError, DorsalOnlyController};
use crate::disturbance::WaveDisturbance;
use crate::vehicle::{Forcing, VehicleModel};
use nalgebra::SVector;

/// Loop state dimension.
pub const LOOP_STATES: usize = 5;
const NAMES: [&str; LOOP_STATES] = ["z", "w", "q", "theta", "int_xi1"];

/// One output sample of a dorsal-only run, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Depth (m).
    pub z: f64,
    /// Heave velocity [m/s].
    pub w: f64,
    /// Pitch rate [rad/s].
    pub q: f64,
    /// Pitch (rad).
    pub theta: f64,
    /// Output z_a = C~x (m).
    pub z_a: f64,
    /// Reference y_r (m).
    pub y_r: f64,
    /// Camber applied (m).
    pub delta: f64,
    /// Sliding variable S [m/s²].
    pub s: f64,
    /// b*(x) [1/s³ per m of camber... in SI: m/s³ per m].
    pub b_star: f64,
    /// Wave heave force f_d (N).
    pub f_d: f64,
    /// Wave pitch moment m_d [N m].
    pub m_d: f64,
    /// Fluid vertical velocity [m/s].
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

/// Everything one closed-loop run needs.
#[derive(Clone, Debug)]
pub struct DorsalLoop {
    /// The simulated plant (perturbed or not).
    pub plant: VehicleModel,
    /// The controller (built on the nominal model).
    pub controller: DorsalOnlyController,
    /// The reference.
    pub command: CommandGenerator,
    /// Optional surface waves.
    pub waves: Option<WaveDisturbance>,
}

impl DorsalLoop {
    fn split(x: &SVector<f64, LOOP_STATES>) -> [f64; 4] {
        [x[0], x[1], x[2], x[3]]
    }

    fn disturbance(&self, t: f64, z: f64) -> Forcing<f64> {
        self.waves.map(|w| w.at(t, z)).unwrap_or_default()
    }

    /// The sample at time `t` and loop state `x`.
    pub fn sample(&self, t: f64, x: &SVector<f64, LOOP_STATES>) -> Result<Sample, ControlError> {
        let p = Self::split(x);
        let r = self.command.reference(t);
        let out = self.controller.camber(&p, x[4], &r)?;
        let d = self.disturbance(t, p[0]);
        Ok(Sample {
            t,
            z: p[0],
            w: p[1],
            q: p[2],
            theta: p[3],
            z_a: out.lie.xi[0],
            y_r: r[0],
            delta: out.delta,
            s: out.s,
            b_star: out.lie.b_star,
            f_d: d.heave,
            m_d: d.pitch,
            zdot_f: d.zdot_fluid,
            ..Sample::default()
        })
    }

    /// The loop state at rest at `initial` plant state (integral zero).
    pub fn initial_state(initial: [f64; 4]) -> SVector<f64, LOOP_STATES> {
        SVector::from([initial[0], initial[1], initial[2], initial[3], 0.0])
    }

    /// Runs the loop and collects samples. The samples taken before a failure are
    /// returned beside it, so nothing computed is lost.
    pub fn run<St: Stepper<LOOP_STATES>>(
        &self,
        stepper: &mut St,
        initial: [f64; 4],
        sampling: Sampling,
    ) -> (Vec<Sample>, Result<StepStats, SimError>) {
        let mut samples = Vec::with_capacity(sampling.count());
        let mut sys = self.clone();
        let outcome = integrate(&mut sys, stepper, Self::initial_state(initial), sampling, |sys, t, x| {
            samples.push(sys.sample(t, x)?);
            Ok(())
        });
        (samples, outcome)
    }
}

impl OdeSystem<LOOP_STATES> for DorsalLoop {
    type Fault = ControlError;
    fn rhs(&self, t: f64, x: &SVector<f64, LOOP_STATES>) -> Result<SVector<f64, LOOP_STATES>, ControlError> {
        let p = Self::split(x);
        let r = self.command.reference(t);
        let out = self.controller.camber(&p, x[4], &r)?;
        let forcing = self.plant.camber_forcing(out.delta, self.disturbance(t, p[0]));
        let d = self.plant.rhs(p, forcing);
        Ok(SVector::from([d[0], d[1], d[2], d[3], out.lie.xi[0] - r[0]]))
    }
}

impl Monitored<LOOP_STATES> for DorsalLoop {
    fn state_names(&self) -> &[&'static str; LOOP_STATES] {
        &NAMES
    }
    fn out_of_range(&self, x: &SVector<f64, LOOP_STATES>) -> Option<String> {
        let limit = self.plant.theta_max;
        (x[3].abs() >= limit)
            .then(|| format!("|theta| = {:.4} rad reached the model limit theta_m = {limit} rad", x[3].abs()))
    }
}
