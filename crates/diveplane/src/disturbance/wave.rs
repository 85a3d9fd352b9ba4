//! One regular surface wave in the paper's reading of Eq. (2) and Section C: given loads
//! `f_d = F_d e^{-k z} sin(omega t + alpha_f)` (N), `m_d = M_d e^{-k z} sin(omega t + alpha_m)`
//! (N m), and a vertical fluid velocity `z'_f = W_f sin(omega t + alpha_w)` (m/s) added to
//! the depth kinematics. Eq. (2)'s cosine form is the same with the phase advanced by
//! 90 deg. The force and moment enter Eq. (1) beside Z_δ δ and m_p, so they act through the
//! mass matrix (d_1, d_2 of Eq. 5). Scenario files name it `kind = "wave"` (or `[waves]`).
//!
//! Its dynamic pressure (for a pressure depth sensor, [`Disturbance::pressure_head`]): the
//! paper gives no surface elevation, only the fluid's vertical velocity, so the head is the
//! one of linear deep-water theory for that velocity, the upward displacement of the water
//! particles, `h = (W_f / omega) e^{-k z} cos(omega t + alpha_w)` (m): amplitude
//! `a = W_f / omega` where `z'_f` holds (z = 0), decaying with the wave's own `k` as its
//! loads do, so that `-dh/dt = z'_f` at z = 0. The paper's `z'_f` itself does not decay with
//! depth; neither does anything depend on the station along the body.

use super::{Disturbance, DisturbanceKind, Formulation, SeaBody};
use crate::param::ParamError;
use crate::vehicle::Forcing;
use diveplane_core::math::lanes::Lanes;
use serde::{Deserialize, Serialize};

/// The fastest regular wave (rad/s): a 0.13 s period, shorter than any wave whose motion
/// reaches a vehicle below the surface (ocean waves are 0.05-3 Hz); faster ones only make
/// an adaptive integrator crawl to its step budget.
pub const MAX_WAVE_FREQUENCY: f64 = 50.0;

/// A surface wave (Eq. 2, Section C), sine form.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WaveSpec {
    /// omega_o [rad/s].
    pub frequency_rad_s: f64,
    /// k in e^{-k z} [1/m].
    pub decay_per_m: f64,
    /// F_d (N).
    pub force_amplitude_n: f64,
    /// Phase of f_d (deg).
    pub force_phase_deg: f64,
    /// M_d [N m].
    pub moment_amplitude_nm: f64,
    /// Phase of m_d (deg).
    pub moment_phase_deg: f64,
    /// Amplitude of z'_f [m/s].
    pub fluid_velocity_amplitude_m_s: f64,
    /// Phase of z'_f (deg).
    pub fluid_velocity_phase_deg: f64,
}

impl DisturbanceKind for WaveSpec {
    type Built = WaveDisturbance;

    fn formulation(&self) -> Formulation {
        Formulation::GivenLoads
    }

    fn build(&self, _body: &SeaBody) -> Result<WaveDisturbance, ParamError> {
        let f = self.frequency_rad_s;
        if !(f <= MAX_WAVE_FREQUENCY) {
            let range = format!("in the plausible range (0, {MAX_WAVE_FREQUENCY}] rad/s (a wave period of 0.13 s or longer)");
            return Err(ParamError::requires("frequency_rad_s", &range, f));
        }
        WaveDisturbance::new(RegularWave {
            frequency: f,
            decay: self.decay_per_m,
            force_amplitude: self.force_amplitude_n,
            force_phase: self.force_phase_deg.to_radians(),
            moment_amplitude: self.moment_amplitude_nm,
            moment_phase: self.moment_phase_deg.to_radians(),
            fluid_velocity_amplitude: self.fluid_velocity_amplitude_m_s,
            fluid_velocity_phase: self.fluid_velocity_phase_deg.to_radians(),
        })
    }
}

/// The parameters of a single-frequency wave (sine form, SI units, phases in rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegularWave {
    /// omega_o (rad/s) > 0.
    pub frequency: f64,
    /// Depth decay k (1/m) in e^{-k z}.
    pub decay: f64,
    /// F_d (N).
    pub force_amplitude: f64,
    /// alpha_f (rad).
    pub force_phase: f64,
    /// M_d (N m).
    pub moment_amplitude: f64,
    /// alpha_m (rad).
    pub moment_phase: f64,
    /// Fluid vertical velocity amplitude (m/s).
    pub fluid_velocity_amplitude: f64,
    /// Its phase (rad).
    pub fluid_velocity_phase: f64,
}

impl Default for RegularWave {
    /// The Section C wave of the paper.
    fn default() -> Self {
        Self {
            frequency: 5.817,
            decay: 0.1,
            force_amplitude: 0.3075,
            force_phase: -std::f64::consts::PI,
            moment_amplitude: 0.3512,
            moment_phase: 70f64.to_radians(),
            fluid_velocity_amplitude: 0.03,
            fluid_velocity_phase: 0.0,
        }
    }
}

/// A validated single-frequency surface-wave disturbance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveDisturbance {
    wave: RegularWave,
    /// Its run-time values, with the (cos, sin) of its phases, so that an evaluation takes
    /// one `sin_cos` of omega t.
    values: WaveLanes<f64>,
}

impl WaveDisturbance {
    /// Checks the wave: a positive frequency, finite values.
    pub fn new(wave: RegularWave) -> Result<Self, ParamError> {
        if !(wave.frequency > 0.0 && wave.frequency.is_finite()) {
            return Err(ParamError::requires("frequency_rad_s", "positive and finite", wave.frequency));
        }
        let fields = [
            ("decay_per_m", wave.decay),
            ("force_amplitude_n", wave.force_amplitude),
            ("force_phase_deg", wave.force_phase),
            ("moment_amplitude_nm", wave.moment_amplitude),
            ("moment_phase_deg", wave.moment_phase),
            ("fluid_velocity_amplitude_m_s", wave.fluid_velocity_amplitude),
            ("fluid_velocity_phase_deg", wave.fluid_velocity_phase),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err(ParamError::requires(field, "finite", value));
            }
        }
        Ok(Self::from_valid(wave))
    }

    fn from_valid(wave: RegularWave) -> Self {
        let cs = |a: f64| (diveplane_core::math::cos(a), diveplane_core::math::sin(a));
        let values = WaveLanes {
            frequency: wave.frequency,
            decay: wave.decay,
            amplitudes: [wave.force_amplitude, wave.moment_amplitude, wave.fluid_velocity_amplitude],
            phases: [cs(wave.force_phase), cs(wave.moment_phase), cs(wave.fluid_velocity_phase)],
        };
        Self { wave, values }
    }

    /// The Section C wave of the paper.
    pub fn paper_section_c() -> Self {
        Self::from_valid(RegularWave::default())
    }

    /// The wave's parameters.
    pub fn params(&self) -> &RegularWave {
        &self.wave
    }

    /// Its run-time values, which [`WaveLanes::gather`] puts side by side.
    pub fn lanes(&self) -> &WaveLanes<f64> {
        &self.values
    }
}

/// `e^{-k z}` and `(sin, cos)` of `omega t`, through libm in every build and lane
/// ([`Lanes::libm_exp`]): the same bits on every platform where libm computes in software
/// (all but 32-bit x86 without SSE), and in the sweep lanes, which evaluate four waves in
/// one pass.
#[inline(always)]
fn decay_and_phase<T: Lanes>(decay: T, frequency: T, t: T, z: T) -> (T, (T, T)) {
    ((-decay * z).libm_exp(), (frequency * t).libm_sin_cos())
}

/// The run-time values of waves side by side, one per lane ([`Lanes`]: `f64` for one wave,
/// `F64x4` for the four runs of `sim::lanes`), and their Eq. (2) loads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveLanes<T> {
    frequency: T,
    decay: T,
    /// F_d, M_d and the fluid velocity's amplitude.
    amplitudes: [T; 3],
    /// (cos, sin) of their phases.
    phases: [(T, T); 3],
}

impl<T: Lanes> WaveLanes<T> {
    /// The waves `wave(0), wave(1), ...`, one per lane.
    #[inline(always)]
    pub fn gather<'a>(wave: impl Fn(usize) -> &'a WaveLanes<f64>) -> Self {
        let field = |f: fn(&WaveLanes<f64>) -> f64| T::from_fn(|i| f(wave(i)));
        Self {
            frequency: field(|w| w.frequency),
            decay: field(|w| w.decay),
            amplitudes: [field(|w| w.amplitudes[0]), field(|w| w.amplitudes[1]), field(|w| w.amplitudes[2])],
            phases: [
                (field(|w| w.phases[0].0), field(|w| w.phases[0].1)),
                (field(|w| w.phases[1].0), field(|w| w.phases[1].1)),
                (field(|w| w.phases[2].0), field(|w| w.phases[2].1)),
            ],
        }
    }

    /// (f_d, m_d, z'_f) of Eq. (2) in every lane at its time `t` and depth `z`.
    #[inline(always)]
    pub fn at(&self, t: T, z: T) -> Forcing<T> {
        let (decay, (s, c)) = decay_and_phase(self.decay, self.frequency, t, z);
        // sin(omega t + alpha) = sin(omega t) cos(alpha) + cos(omega t) sin(alpha).
        let wave = |(ca, sa): (T, T)| s * ca + c * sa;
        let [force, moment, velocity] = self.amplitudes;
        Forcing {
            heave: force * decay * wave(self.phases[0]),
            pitch: moment * decay * wave(self.phases[1]),
            zdot_fluid: velocity * wave(self.phases[2]),
        }
    }
}

impl Disturbance for WaveDisturbance {
    fn at(&self, t: f64, z: f64) -> Forcing<f64> {
        self.values.at(t, z)
    }

    fn pressure_head(&self, t: f64, _x: f64, z: f64) -> f64 {
        let w = &self.wave;
        let (decay, (s, c)) = decay_and_phase(w.decay, w.frequency, t, z);
        // cos(omega t + alpha) = cos(omega t) cos(alpha) - sin(omega t) sin(alpha).
        let (ca, sa) = self.values.phases[2];
        w.fluid_velocity_amplitude / w.frequency * decay * (c * ca - s * sa)
    }

    fn describe(&self) -> String {
        format!("regular wave {} rad/s (Eq. 2)", self.wave.frequency)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wave_is_the_sine_of_eq_2_with_its_decay() {
        let d = WaveDisturbance::paper_section_c();
        let w = RegularWave::default();
        for (t, z) in [(0.0, 0.0), (0.37, 1.0), (12.9, 4.0), (39.99, -0.5)] {
            let f = d.at(t, z);
            let decay = (-w.decay * z).exp();
            let expect = |amp: f64, phase: f64, dec: f64| amp * dec * (w.frequency * t + phase).sin();
            assert!((f.heave - expect(w.force_amplitude, w.force_phase, decay)).abs() < 1e-14);
            assert!((f.pitch - expect(w.moment_amplitude, w.moment_phase, decay)).abs() < 1e-14);
            assert!((f.zdot_fluid - expect(w.fluid_velocity_amplitude, w.fluid_velocity_phase, 1.0)).abs() < 1e-14);
        }
        // The head: a e^{-k z} cos(omega t + alpha_w) with a = W_f / omega, whose rate is
        // -z'_f at z = 0; none in calm water.
        let a = w.fluid_velocity_amplitude / w.frequency;
        for (t, z) in [(0.0, 0.0), (0.37, 1.0), (12.9, 4.0), (39.99, -0.5)] {
            let expect = a * (-w.decay * z).exp() * (w.frequency * t + w.fluid_velocity_phase).cos();
            assert!((d.pressure_head(t, 0.3, z) - expect).abs() < 1e-15, "t {t}, z {z}");
            let dt = 1e-6;
            let rate = (d.pressure_head(t + dt, 0.0, 0.0) - d.pressure_head(t - dt, 0.0, 0.0)) / (2.0 * dt);
            assert!((rate + d.at(t, 0.0).zdot_fluid).abs() < 1e-8, "t {t}: {rate}");
            assert_eq!(crate::disturbance::Calm.pressure_head(t, 0.3, z), 0.0);
        }
        let bad = RegularWave { frequency: 0.0, ..w };
        assert_eq!(WaveDisturbance::new(bad).unwrap_err().field, "frequency_rad_s");
    }
}
