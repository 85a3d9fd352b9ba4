//! The plant FMU's model: the dive-plane equations of motion, Eq. (1) written as Eq. (5)-(6)
//! (`diveplane::vehicle::VehicleModel`), under the camber actuator (limit, rate limit and
//! first-order servo lag, `diveplane::vehicle::CamberActuator`), the caudal foils' force and
//! moment (Eq. 3-4, `diveplane::foils::FoilPair`) and the scenario's disturbance (Eq. 2, the
//! Section C wave or a sea, in the scenario's formulation), as the simulator's closed loop
//! (`diveplane::sim::ClosedLoop`) forms its plant rows, integrated by the simulator's RK4 at
//! the scenario's `simulation.step_s`.
//!
//! Inputs are held over a communication step (zero-order hold). The camber command goes
//! through the actuator at once; the two Strouhal numbers are latched at each flap-cycle
//! boundary k T_p (T_p the foils' period) and clipped to the foils' limits, as the paper's
//! pitch law sets them once per cycle (Eq. 35-38).

use diveplane::disturbance::{Disturbance, Disturbances};
use diveplane::foils::FoilPair;
use diveplane::scenario::{Scenario, SimulationSpec};
use diveplane::sim::{OdeSystem, Rk4, Stepper};
use diveplane::vehicle::{CamberActuator, Forcing, VehicleModel};
use nalgebra::SVector;

/// The plant's state: `(z, w, q, theta, delta)`, the applied camber delta live only when the
/// actuator has a lag.
type State = SVector<f64, 5>;

/// Value references of the plant FMU.
pub mod vr {
    /// Input: the camber command delta_c (m).
    pub const CAMBER_CMD: u32 = 0;
    /// Input: foil 1's Strouhal number request.
    pub const ST1: u32 = 1;
    /// Input: foil 2's Strouhal number request.
    pub const ST2: u32 = 2;
    /// Output: depth z (m, positive down).
    pub const Z: u32 = 10;
    /// Output: heave velocity w (m/s).
    pub const W: u32 = 11;
    /// Output: pitch rate q (rad/s).
    pub const Q: u32 = 12;
    /// Output: pitch angle theta (rad).
    pub const THETA: u32 = 13;
    /// Output: the applied camber delta (m).
    pub const DELTA: u32 = 14;
    /// Output: the disturbance's heave force f_d (N), flow excitation included.
    pub const F_D: u32 = 15;
    /// Output: the disturbance's pitch moment m_d (N m), flow excitation included.
    pub const M_D: u32 = 16;
    /// Output: the fluid's vertical velocity z'_f (m/s).
    pub const ZDOT_F: u32 = 17;
    /// Output: the foils' normal force f_p (N).
    pub const F_P: u32 = 18;
    /// Output: the foils' pitch moment m_p (N m).
    pub const M_P: u32 = 19;
    /// Output: foil 1's applied Strouhal number (this cycle's).
    pub const ST1_APPLIED: u32 = 20;
    /// Output: foil 2's applied Strouhal number (this cycle's).
    pub const ST2_APPLIED: u32 = 21;
    /// Output: the foils' normal force averaged over the current flap cycle (N).
    pub const F_P_MEAN: u32 = 22;
    /// Output: the foils' pitch moment averaged over the current flap cycle (N m).
    pub const M_P_MEAN: u32 = 23;
}

/// The plant FMU's model.
#[derive(Clone, Debug)]
pub struct Plant {
    model: VehicleModel,
    camber: CamberActuator,
    foils: Option<FoilPair>,
    disturbance: Disturbances,
    step_s: f64,
    duration_s: f64,
    t: f64,
    x: State,
    /// The inputs, as last set.
    camber_cmd: f64,
    st_request: [f64; 2],
    /// The Strouhal numbers of the current flap cycle, and the next cycle's index.
    st: [f64; 2],
    next_cycle: usize,
    failed: Option<String>,
}

/// The plant's forcing and rates at one instant.
struct Eval {
    applied: f64,
    foil: diveplane::foils::FoilForcing,
    disturbance: Forcing<f64>,
    dx: State,
}

struct Rhs<'a>(&'a Plant);

impl OdeSystem<5> for Rhs<'_> {
    type Fault = std::convert::Infallible;
    fn rhs(&self, t: f64, x: &State) -> Result<State, Self::Fault> {
        Ok(self.0.eval(t, x).dx)
    }
    fn dimension(&self) -> usize {
        4 + usize::from(self.0.camber.lag().is_some())
    }
}

impl Plant {
    /// The plant of `s`: its simulated vehicle (`plant.scale` applied), camber actuator,
    /// foils and disturbance, at its initial state. Refuses a scenario the FMU cannot
    /// represent, naming the field.
    pub fn from_scenario(s: &Scenario) -> Result<Self, String> {
        let SimulationSpec::Rk4 { duration_s, step_s, .. } = s.file.simulation else {
            return Err(
                "simulation.integrator: the plant FMU integrates with RK4 at a fixed step_s; set integrator = \"rk4\""
                    .into(),
            );
        };
        let l = &s.closed_loop;
        let foils = l.foils().cloned();
        let st = foils.as_ref().map_or([0.0; 2], |f| [f.st_star(); 2]);
        let mut x = State::zeros();
        x.as_mut_slice()[..4].copy_from_slice(&s.initial);
        Ok(Self {
            model: l.plant().clone(),
            camber: *l.camber_actuator(),
            foils,
            disturbance: l.disturbance().clone(),
            step_s,
            duration_s,
            t: 0.0,
            x,
            camber_cmd: 0.0,
            st_request: st,
            st,
            next_cycle: 0,
            failed: None,
        })
    }

    /// The start value of input `vr` (the Strouhal inputs start at St*).
    pub fn start(&self, vr: u32) -> f64 {
        match vr {
            vr::ST1 | vr::ST2 => self.foils.as_ref().map_or(0.0, |f| f.st_star()),
            _ => 0.0,
        }
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The scenario's duration (s).
    pub fn stop_time(&self) -> f64 {
        self.duration_s
    }

    /// `(z, w, q, theta)`.
    pub fn state(&self) -> [f64; 4] {
        [self.x[0], self.x[1], self.x[2], self.x[3]]
    }

    fn eval(&self, t: f64, x: &State) -> Eval {
        let p = [x[0], x[1], x[2], x[3]];
        let trig = diveplane_core::math::sin_cos(p[3]);
        let foil = self.foils.as_ref().map(|f| f.forcing(t, self.st)).unwrap_or_default();
        let mut dx = State::zeros();
        let applied = if self.camber.lag().is_some() {
            dx[4] = self.camber.rate(x[4], self.camber_cmd);
            x[4]
        } else {
            self.camber.clip(self.camber_cmd)
        };
        let mut disturbance = self.disturbance.at(t, p[0]);
        let flow = self.disturbance.flow(t, p[0]);
        if let Some(flow) = &flow {
            let (heave, pitch) = self.model.flow_excitation(flow);
            let d = disturbance;
            disturbance = Forcing { heave: d.heave + heave, pitch: d.pitch + pitch, zdot_fluid: d.zdot_fluid + flow.w };
        }
        let d = &disturbance;
        let extra = Forcing { heave: d.heave + foil.force, pitch: d.pitch + foil.moment, zdot_fluid: d.zdot_fluid };
        let forcing = self.model.camber_forcing(applied, extra);
        let pd = match &flow {
            None => self.model.rhs_moments(p, forcing, p[1], p[2], trig),
            Some(flow) => self.model.rhs_in_flow_moments(p, forcing, flow, trig),
        };
        dx.as_mut_slice()[..4].copy_from_slice(&pd);
        Eval { applied, foil, disturbance, dx }
    }

    /// Time of the next flap-cycle boundary (s), if there are foils.
    fn next_boundary(&self) -> Option<f64> {
        self.foils.as_ref().map(|f| self.next_cycle as f64 * f.period())
    }

    /// Latches the Strouhal requests for every cycle that starts by `t`.
    fn latch_cycles(&mut self, t: f64) {
        let Some(foils) = &self.foils else { return };
        while self.next_cycle as f64 * foils.period() <= t + 1e-9 * t.abs().max(1.0) {
            self.st = self.st_request.map(|s| foils.limit(s).0);
            self.next_cycle += 1;
        }
    }

    /// Integrates from `t` (the FMU's time) to `t + h` with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if let Some(why) = &self.failed {
            return Err(format!("the plant stopped earlier: {why}"));
        }
        crate::check_step(self.t, self.duration_s, t, h)?;
        // To the master's t + h, so the time is never accumulated step by step.
        let out = self.integrate(t + h);
        if let Err(why) = &out {
            self.failed = Some(why.clone());
        }
        out
    }

    fn integrate(&mut self, t_end: f64) -> Result<(), String> {
        let mut rk4 = Rk4::new(self.step_s);
        self.latch_cycles(self.t);
        let mut f = self.eval(self.t, &self.x).dx;
        while self.t < t_end {
            let t_max = self.next_boundary().map_or(t_end, |b| b.min(t_end));
            let step = Stepper::<5>::step(&mut rk4, &Rhs(self), self.t, &self.x, &f, t_max)
                .map_err(|_| "the plant's right-hand side failed".to_string())?;
            if !step.x.iter().all(|v| v.is_finite()) {
                return Err(format!("the state is not finite at t = {} s", step.t));
            }
            if step.x[3].abs() >= self.model.theta_max {
                return Err(format!(
                    "diverged at t = {} s: |theta| = {} rad reached the vehicle's limits.theta_max = {} rad",
                    step.t,
                    step.x[3].abs(),
                    self.model.theta_max
                ));
            }
            if let Some(depth) = self.disturbance.breached(step.x[0]) {
                return Err(format!("diverged at t = {} s: the vehicle breached the surface (z = {depth} m)", step.t));
            }
            (self.t, self.x, f) = (step.t, step.x, step.f);
            if t_max < t_end && self.t >= t_max {
                self.latch_cycles(self.t);
                f = self.eval(self.t, &self.x).dx;
            }
        }
        self.t = t_end;
        Ok(())
    }

    /// The value of variable `vr` at the FMU's time.
    pub fn get(&self, vr: u32) -> Result<f64, String> {
        let e = || self.eval(self.t, &self.x);
        Ok(match vr {
            vr::CAMBER_CMD => self.camber_cmd,
            vr::ST1 => self.st_request[0],
            vr::ST2 => self.st_request[1],
            vr::Z => self.x[0],
            vr::W => self.x[1],
            vr::Q => self.x[2],
            vr::THETA => self.x[3],
            vr::DELTA => e().applied,
            vr::F_D => e().disturbance.heave,
            vr::M_D => e().disturbance.pitch,
            vr::ZDOT_F => e().disturbance.zdot_fluid,
            vr::F_P => e().foil.force,
            vr::M_P => e().foil.moment,
            vr::ST1_APPLIED => self.st[0],
            vr::ST2_APPLIED => self.st[1],
            vr::F_P_MEAN => e().foil.mean_force,
            vr::M_P_MEAN => e().foil.mean_moment,
            _ => return Err(format!("the plant FMU has no variable with valueReference {vr}")),
        })
    }

    /// Sets input `vr`; refuses a non-finite value and a variable that is not an input.
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("input valueReference {vr}: value {value} is not finite"));
        }
        match vr {
            vr::CAMBER_CMD => self.camber_cmd = value,
            vr::ST1 => self.st_request[0] = value,
            vr::ST2 => self.st_request[1] = value,
            _ => return Err(format!("valueReference {vr} is not an input of the plant FMU")),
        }
        Ok(())
    }
}
