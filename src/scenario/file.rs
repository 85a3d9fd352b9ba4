//! The scenario file schema. Every field has its unit in its name or its doc;
//! unknown fields are rejected.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name; also the output folder name in `diveplane paper`.
    pub name: String,
    /// What the scenario reproduces.
    #[serde(default)]
    pub description: Option<String>,
    /// The nominal vehicle file, relative to this scenario file.
    pub vehicle: PathBuf,
    /// The reference trajectory.
    pub command: CommandSpec,
    /// The depth controller.
    pub controller: ControllerSpec,
    /// Initial plant state (defaults to rest at the surface origin).
    #[serde(default)]
    pub initial: InitialSpec,
    /// Optional surface waves.
    #[serde(default)]
    pub waves: Option<WaveSpec>,
    /// How the simulated plant differs from the nominal model.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Integrator, duration and sampling.
    pub simulation: SimulationSpec,
    /// Which figure to draw.
    #[serde(default)]
    pub figure: FigureSpec,
    /// Values the paper prints for this run, keyed by summary metric.
    #[serde(default)]
    pub paper: BTreeMap<String, PaperValue>,
}

/// The command generator.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CommandSpec {
    /// `(s + lambda_c)^4 y_r = lambda_c^4 z*` (the paper's simulations).
    FourthOrder {
        /// lambda_c [1/s].
        lambda_c: f64,
        /// z* (m).
        target_depth_m: f64,
    },
    /// Eq. (8).
    SecondOrder {
        /// zeta_r [-].
        zeta: f64,
        /// omega_r [rad/s].
        omega_rad_s: f64,
        /// z* (m).
        target_depth_m: f64,
    },
}

/// sgn(S) or sat(S/epsilon).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SwitchingSpec {
    /// sgn(S).
    Sign,
    /// sat(S/epsilon).
    Saturation,
}

/// The dorsal-only controller of Eq. (56).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Eq. (44)-(57).
    DorsalOnly {
        /// lambda_0 of Pi(s) [1/s³].
        lambda_0: f64,
        /// lambda_1 [1/s²].
        lambda_1: f64,
        /// lambda_2 [1/s].
        lambda_2: f64,
        /// k_1 [1/s].
        k1: f64,
        /// k_2 [m/s³].
        k2: f64,
        /// Switching function.
        switching: SwitchingSpec,
        /// Boundary layer epsilon [m/s²], required with `saturation`.
        #[serde(default)]
        epsilon: Option<f64>,
        /// Optional camber limit (m).
        #[serde(default)]
        camber_limit_m: Option<f64>,
        /// Stop when |b*| < this fraction of |b*(0)| (default 1e-3).
        #[serde(default)]
        min_b_star_fraction: Option<f64>,
    },
}

/// Initial plant state.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// z(0) (m).
    #[serde(default)]
    pub z_m: f64,
    /// w(0) [m/s].
    #[serde(default)]
    pub w_m_s: f64,
    /// q(0) [rad/s].
    #[serde(default)]
    pub q_rad_s: f64,
    /// theta(0) (rad).
    #[serde(default)]
    pub theta_rad: f64,
}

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

/// How the plant differs from the nominal vehicle.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Multipliers on named coefficients of the nondimensional vehicle file.
    #[serde(default)]
    pub scale: BTreeMap<String, f64>,
    /// Why these.
    #[serde(default)]
    pub note: Option<String>,
}

/// Which integrator.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Fixed-step RK4 (`step_s`).
    Rk4,
    /// Adaptive Dormand-Prince 5(4) (`rtol`, `atol`, `max_step_s`).
    Dopri5,
}

/// Integration and sampling.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Duration (s).
    pub duration_s: f64,
    /// Output sample interval (s) (default 0.01).
    #[serde(default = "default_sample")]
    pub sample_s: f64,
    /// Integrator.
    pub integrator: IntegratorSpec,
    /// RK4 step (s) (default 1e-3).
    #[serde(default)]
    pub step_s: Option<f64>,
    /// Dopri5 relative tolerance (default 1e-8).
    #[serde(default)]
    pub rtol: Option<f64>,
    /// Dopri5 absolute tolerance (default 1e-10).
    #[serde(default)]
    pub atol: Option<f64>,
    /// Dopri5 largest step (s) (default 0.1).
    #[serde(default)]
    pub max_step_s: Option<f64>,
}

fn default_sample() -> f64 {
    0.01
}

/// The paper's figure layouts.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FigureLayout {
    /// Fig. 3: z_a, z, y_r; w and q; camber; pitch.
    #[default]
    Fig3,
    /// Fig. 4: z_a, z, y_r; camber.
    Fig4,
    /// Fig. 5: camber; output and depth errors.
    Fig5,
    /// Fig. 6: depth error; depth and reference; camber; pitch.
    Fig6,
}

/// Figure settings.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// Layout.
    #[serde(default)]
    pub layout: FigureLayout,
}

/// A value the paper prints (or withholds) for a summary metric.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PaperValue {
    /// The printed value, in the metric's unit; absent when withheld.
    #[serde(default)]
    pub value: Option<f64>,
    /// How the paper states it.
    #[serde(default)]
    pub text: Option<String>,
}
