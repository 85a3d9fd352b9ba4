//! The loop's right-hand side (Fig. 2 at one instant): the depth law (Eq. 13, Eq. 56 or a
//! user's), the camber actuator, the foils' forcing (Eq. 3-4) and the disturbance (Eq. 2),
//! then the plant's rows (Eq. 1/5); the output sample built from the same evaluation; and
//! the switching functions whose zeros are the loop's corners.

use super::{ClosedLoop, LoopState, Sample, MAX_STATES};
use crate::control::{ControlError, DepthCommand, DepthInput, DepthLaw, PitchLaw, ReferenceGovernor};
use crate::disturbance::Disturbance;
use crate::foils::FoilForcing;
use crate::sim::driver::SAMPLE_CHUNK;
use crate::sim::integrator::{OdeSystem, MAX_SWITCHING};
use crate::vehicle::{FlowKinematics, Forcing};
use diveplane_core::law::MAX_SWITCHING as LAW_SWITCHING;

/// The law, the actuator and the disturbance at one instant: what the plant's rows and an
/// output sample need.
pub(super) struct Control {
    pub(super) command: DepthCommand,
    pub(super) applied: f64,
    foil: FoilForcing,
    /// The disturbance's load on the body, flow excitation included, and the fluid's velocity.
    disturbance: Forcing<f64>,
    flow: Option<FlowKinematics>,
    reference: [f64; 4],
    /// sin and cos of the pitch, shared by the law and the plant.
    trig: (f64, f64),
    /// The law's breadth moments at the state's (w, q), when the plant may reuse them.
    moments: Option<[f64; 4]>,
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> ClosedLoop<D, P, W> {
    /// The law, the actuator and the disturbance at `(t, x)`. The rates of the law's and the
    /// command model's states go into `dx` (the plant's rows are left to [`Self::plant_rates`]).
    #[inline]
    pub(super) fn control(&self, t: f64, x: &LoopState, dx: &mut LoopState) -> Result<Control, ControlError> {
        let trig = diveplane_core::math::sin_cos(x[3]);
        let (off, gov) = (self.offset(), self.reference_offset());
        let foil = self.foil_forcing(t);
        let (command, reference) = match &self.computer {
            // Between ticks the actuator holds the computer's command.
            Some(c) => (c.held, c.reference),
            None => {
                let input = self.law_input(t, x, foil, trig, dx);
                (self.depth.command(&input, &mut dx.as_mut_slice()[off..gov])?, input.reference)
            }
        };
        Ok(self.control_given(t, x, dx, command, reference, foil, trig))
    }

    /// [`Self::control`] with the law's `command` (for `reference`) given.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn control_given(
        &self,
        t: f64,
        x: &LoopState,
        dx: &mut LoopState,
        command: DepthCommand,
        reference: [f64; 4],
        foil: FoilForcing,
        trig: (f64, f64),
    ) -> Control {
        let p = [x[0], x[1], x[2], x[3]];
        let applied = if self.camber.has_state() {
            dx[4] = self.camber.rate(x[4], command.delta);
            x[4]
        } else {
            self.camber.clip(command.delta)
        };
        let mut disturbance = self.disturbance.at(t, p[0]);
        let flow = self.disturbance.flow(t, p[0]);
        if let Some(flow) = &flow {
            // Reported as the load on the body held in the moving frame, and the fluid's
            // velocity; the plant's kinematics do not add it (docs/waves.md).
            let (heave, pitch) = self.plant.flow_excitation(flow);
            let d = disturbance;
            disturbance = Forcing { heave: d.heave + heave, pitch: d.pitch + pitch, zdot_fluid: d.zdot_fluid + flow.w };
        }
        // On a vehicle computer the held command's moments belong to the last tick's state.
        let moments = command.breadth_moments.filter(|_| self.shares_moments && self.computer.is_none());
        Control { command, applied, foil, disturbance, flow, reference, trig, moments }
    }

    /// The foils' forcing at `t` in the current flap cycle (zero without foils).
    pub(super) fn foil_forcing(&self, t: f64) -> FoilForcing {
        self.foils.as_ref().map(|f| f.forcing(t, self.cycles.st)).unwrap_or_default()
    }

    /// What the depth law sees at `(t, x)` (a loop that integrates it), the command model's
    /// rates going into `dx`.
    #[inline]
    pub(super) fn law_input<'a>(
        &self,
        t: f64,
        x: &'a LoopState,
        foil: FoilForcing,
        trig: (f64, f64),
        dx: &mut LoopState,
    ) -> DepthInput<'a> {
        let (off, gov, len) = (self.offset(), self.reference_offset(), self.len);
        let target = self.governor.as_ref().map_or_else(|| self.command.target_depth(), ReferenceGovernor::target);
        let reference = self.command.model_reference(&x.as_slice()[gov..len], target, &mut dx.as_mut_slice()[gov..len]);
        DepthInput {
            t,
            x: [x[0], x[1], x[2], x[3]],
            aux: &x.as_slice()[off..gov],
            reference,
            foil,
            camber_max: self.camber.max(),
            sin_cos_theta: Some(trig),
        }
    }

    /// The plant's rows of the loop's derivative, under the forcing `c` gives.
    #[inline]
    pub(super) fn plant_rates(&self, x: &LoopState, c: &Control, dx: &mut LoopState) {
        let p = [x[0], x[1], x[2], x[3]];
        let d = &c.disturbance;
        let extra = Forcing { heave: d.heave + c.foil.force, pitch: d.pitch + c.foil.moment, zdot_fluid: d.zdot_fluid };
        let forcing = self.plant.camber_forcing(c.applied, extra);
        let pd = match &c.flow {
            None => match c.moments {
                Some(m) => self.plant.rhs_given_moments(p, forcing, (p[1], p[2]), m, c.trig),
                None => self.plant.rhs_moments(p, forcing, p[1], p[2], c.trig),
            },
            Some(flow) => self.plant.rhs_in_flow_moments(p, forcing, flow, c.trig),
        };
        dx.as_mut_slice()[..4].copy_from_slice(&pd);
    }

    /// [`Self::control`] alone, for samples and events (the rates it writes are dropped).
    pub(super) fn control_only(&self, t: f64, x: &LoopState) -> Result<Control, ControlError> {
        self.control(t, x, &mut LoopState::zeros())
    }

    /// The output sample at time `t` and loop state `x`.
    pub fn sample(&self, t: f64, x: &LoopState) -> Result<Sample, ControlError> {
        Ok(self.sample_given(t, x, self.control_only(t, x)?))
    }

    /// The output samples at times `ts` and loop states `xs`, handed to `observe` in order,
    /// each with the bits of [`Self::sample`]: the law evaluates them in batches
    /// ([`DepthLaw::commands`]). At the first sample where the loop fails, returns its index
    /// and error, the samples before it observed.
    pub fn samples(
        &self,
        ts: &[f64],
        xs: &[LoopState],
        mut observe: impl FnMut(&Sample),
    ) -> Result<(), (usize, ControlError)> {
        if self.computer.is_some() {
            for (i, (&t, x)) in ts.iter().zip(xs).enumerate() {
                observe(&self.sample(t, x).map_err(|e| (i, e))?);
            }
            return Ok(());
        }
        let mut scratch = LoopState::zeros();
        for (chunk, (ts, xs)) in ts.chunks(SAMPLE_CHUNK).zip(xs.chunks(SAMPLE_CHUNK)).enumerate() {
            let n = ts.len().min(xs.len());
            if n == 0 {
                break;
            }
            let mut trig = [(0.0, 1.0); SAMPLE_CHUNK];
            let mut foil = [FoilForcing::default(); SAMPLE_CHUNK];
            for i in 0..n {
                trig[i] = diveplane_core::math::sin_cos(xs[i][3]);
                foil[i] = self.foil_forcing(ts[i]);
            }
            let mut inputs = [self.law_input(ts[0], &xs[0], foil[0], trig[0], &mut scratch); SAMPLE_CHUNK];
            for i in 1..n {
                inputs[i] = self.law_input(ts[i], &xs[i], foil[i], trig[i], &mut scratch);
            }
            let mut commands = [DepthCommand::new(0.0, 0.0); SAMPLE_CHUNK];
            // (A law that names an index past the batch fails at its last sample.)
            let failed = self.depth.commands(&inputs[..n], &mut commands).err().map(|(k, e)| (k.min(n - 1), e));
            for i in 0..n {
                if let Some((k, e)) = failed.filter(|(k, _)| *k == i) {
                    return Err((chunk * SAMPLE_CHUNK + k, e.into()));
                }
                let ev =
                    self.control_given(ts[i], &xs[i], &mut scratch, commands[i], inputs[i].reference, foil[i], trig[i]);
                observe(&self.sample_given(ts[i], &xs[i], ev));
            }
        }
        Ok(())
    }

    /// The output sample at time `t` and loop state `x` from the loop's evaluation `ev` there.
    fn sample_given(&self, t: f64, x: &LoopState, ev: Control) -> Sample {
        let (st, tip) = match &self.foils {
            Some(f) => (self.cycles.st, self.cycles.st.map(|s| f.tip_travel(s))),
            None => ([0.0; 2], [0.0; 2]),
        };
        Sample {
            t,
            z: x[0],
            w: x[1],
            q: x[2],
            theta: x[3],
            z_a: ev.command.output,
            y_r: ev.reference[0],
            y_cmd: if self.governor.is_some() { self.command.reference(t)[0] } else { ev.reference[0] },
            delta: ev.applied,
            delta_cmd: ev.command.delta,
            camber_at_limit: self.camber.at_limit(ev.applied, ev.command.delta),
            diagnostics: ev.command.diagnostics,
            f_d: ev.disturbance.heave,
            m_d: ev.disturbance.pitch,
            zdot_f: ev.disturbance.zdot_fluid,
            f_p: ev.foil.force,
            m_p: ev.foil.moment,
            st,
            tip,
            theta_star: if self.foils.is_some() { self.setpoint.at(t) } else { 0.0 },
        }
    }
}

impl<D: DepthLaw, P: PitchLaw, W: Disturbance> OdeSystem<MAX_STATES> for ClosedLoop<D, P, W> {
    type Fault = ControlError;
    fn rhs(&self, t: f64, x: &LoopState) -> Result<LoopState, ControlError> {
        let mut dx = LoopState::zeros();
        let c = self.control(t, x, &mut dx)?;
        self.plant_rates(x, &c, &mut dx);
        Ok(dx)
    }
    fn dimension(&self) -> usize {
        self.len
    }
    /// The depth law's switching functions (when the loop integrates it) and the camber
    /// actuator's limit corners, from one evaluation of the law; none where it cannot be
    /// evaluated.
    fn switching(&self, t: f64, x: &LoopState, out: &mut [f64; MAX_SWITCHING]) -> usize {
        let mut n = 0;
        let command = match &self.computer {
            Some(c) => c.held.delta,
            None => {
                let mut rates = LoopState::zeros();
                let input = self.law_input(t, x, self.foil_forcing(t), diveplane_core::math::sin_cos(x[3]), &mut rates);
                let mut law = [0.0; LAW_SWITCHING];
                n = self.depth.switching(&input, &mut law).min(LAW_SWITCHING);
                out[..n].copy_from_slice(&law[..n]);
                if !self.camber.is_limited() {
                    return n;
                }
                let (off, gov) = (self.offset(), self.reference_offset());
                match self.depth.command(&input, &mut rates.as_mut_slice()[off..gov]) {
                    Ok(c) => c.delta,
                    Err(_) => return n,
                }
            }
        };
        if self.camber.is_limited() {
            let applied = if self.camber.has_state() { x[4] } else { self.camber.clip(command) };
            n += self.camber.corners(applied, command, &mut out[n..]);
        }
        n
    }
}
