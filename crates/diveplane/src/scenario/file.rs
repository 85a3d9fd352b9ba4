//! The scenario file schema. Every field has its unit in its name or its doc;
//! unknown fields are rejected.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::disturbance::sea::SeaState;
use crate::disturbance::wave::WaveSpec;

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
    /// One regular wave in the paper's reading of Eq. (2): shorthand for a
    /// `[disturbance]` of `kind = "wave"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waves: Option<WaveSpec>,
    /// A sea in the relative-velocity formulation: shorthand for a `[disturbance]` of
    /// `kind = "sea"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea: Option<SeaState>,
    /// Disturbances by kind: one `[disturbance]` table, or several `[[disturbance]]`
    /// composed (`crate::disturbance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<super::disturbance::DisturbanceList>,
    /// The flapping foils (combined controller only).
    #[serde(default)]
    pub foils: Option<FoilsSpec>,
    /// How the simulated plant differs from the nominal model.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Actuator limits that replace the vehicle file's (e.g. a tighter camber limit).
    #[serde(default)]
    pub actuators: Option<ActuatorsSpec>,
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
        /// The reference governor under a camber limit (on by default when there is one).
        #[serde(default)]
        governor: Option<GovernorSpec>,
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

/// The reference governor of the fourth-order command.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GovernorSpec {
    /// Use it (default true; it only acts when the camber has a limit).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Fraction of the camber limit the predicted camber may use (default 0.8).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Time between target updates (s) (default 0.2).
    #[serde(default = "default_governor_period")]
    pub period_s: f64,
}

fn default_margin() -> f64 {
    crate::control::GovernorSettings::default().margin
}
fn default_governor_period() -> f64 {
    crate::control::GovernorSettings::default().period
}

/// sgn(S) or sat(S/epsilon), each with its own fields.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingSpec {
    /// sgn(S) (no fields: an empty struct variant, so that extra fields are refused).
    Sign {},
    /// sat(S/epsilon).
    Saturation {
        /// Boundary layer epsilon > 0 (m/s²).
        epsilon: f64,
    },
}

/// Camber actuator limits in a scenario (each replaces the vehicle file's value).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorsSpec {
    /// |delta| limit (m).
    #[serde(default)]
    pub camber_max_m: Option<f64>,
    /// |delta'| limit (m/s); needs a lag.
    #[serde(default)]
    pub camber_rate_max_m_s: Option<f64>,
    /// First-order servo time constant (s).
    #[serde(default)]
    pub camber_lag_s: Option<f64>,
    /// Leave the vehicle file's limits out altogether (the paper's unlimited fin).
    #[serde(default)]
    pub unlimited: bool,
}

/// Settings of the dorsal-only law of Eq. (56).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DorsalOnlySpec {
    /// lambda_0 of Pi(s) [1/s³].
    pub lambda_0: f64,
    /// lambda_1 [1/s²].
    pub lambda_1: f64,
    /// lambda_2 [1/s].
    pub lambda_2: f64,
    /// k_1 [1/s].
    pub k1: f64,
    /// k_2 [m/s³].
    pub k2: f64,
    /// Switching function, e.g. `{ kind = "saturation", epsilon = 0.01 }`.
    pub switching: SwitchingSpec,
    /// Hold the integral of Eq. (52) while the camber is at its limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Stop when |b*| < this fraction of |b*(0)| (default 1e-3).
    #[serde(default)]
    pub min_b_star_fraction: Option<f64>,
    /// Reference feed-forward: Eq. (56) is written in the command's derivatives, so only
    /// `"reference"` applies (default `"reference"`).
    #[serde(default = "reference_feedforward")]
    pub feedforward: FeedforwardSpec,
}

/// The reference feed-forward option every law has (`crate::control::feedforward`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FeedforwardSpec {
    /// Feedback only.
    None,
    /// The command's derivatives through the design model.
    Reference,
}

fn reference_feedforward() -> FeedforwardSpec {
    FeedforwardSpec::Reference
}
fn no_feedforward() -> FeedforwardSpec {
    FeedforwardSpec::None
}

/// The controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerSpec {
    /// Eq. (44)-(57), caudal fins inactive.
    DorsalOnly(DorsalOnlySpec),
    /// Dorsal depth law plus caudal pitch law (Fig. 2).
    Combined(CombinedSpec),
    /// Baseline: a depth PID with pitch damping, caudal fins inactive.
    Pid(PidSpec),
    /// Baseline: the cascaded depth-to-pitch PID, caudal fins inactive.
    CascadedPid(CascadedPidSpec),
    /// Baseline: LQI on the design model (Bryson weights), caudal fins inactive.
    Lqi(LqiSpec),
}

/// The depth PID baseline, tuned by pole placement on the design model.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Closed-loop bandwidth of the tuning rule (rad/s) (default 0.5).
    #[serde(default = "default_bandwidth")]
    pub bandwidth_rad_s: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardSpec,
    /// kp, m of camber per m (default: the tuning rule's).
    #[serde(default)]
    pub kp: Option<f64>,
    /// ki, m of camber per m s (default: the tuning rule's).
    #[serde(default)]
    pub ki: Option<f64>,
    /// kd, m of camber per m/s (default: the tuning rule's).
    #[serde(default)]
    pub kd: Option<f64>,
    /// Derivative filter time constant tau_d (s) (default: the tuning rule's).
    #[serde(default)]
    pub tau_d_s: Option<f64>,
    /// kq, m of camber per rad/s (default: the tuning rule's).
    #[serde(default)]
    pub kq: Option<f64>,
    /// ktheta, m of camber per rad (default: the tuning rule's).
    #[serde(default)]
    pub ktheta: Option<f64>,
    /// Conditional integration against the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

/// The cascaded depth-to-pitch PID baseline, tuned by pole placement.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CascadedPidSpec {
    /// Closed-loop bandwidth of the tuning rule (rad/s) (default 0.5).
    #[serde(default = "default_bandwidth")]
    pub bandwidth_rad_s: f64,
    /// Limit of the outer loop's pitch set point (rad) (default 0.35).
    #[serde(default = "default_theta_max")]
    pub theta_max_rad: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardSpec,
    /// kpz, rad of pitch set point per m (default: the tuning rule's).
    #[serde(default)]
    pub kpz: Option<f64>,
    /// kiz, rad per m s (default: the tuning rule's).
    #[serde(default)]
    pub kiz: Option<f64>,
    /// kpt, m of camber per rad (default: the tuning rule's).
    #[serde(default)]
    pub kpt: Option<f64>,
    /// kdt, m of camber per rad/s (default: the tuning rule's).
    #[serde(default)]
    pub kdt: Option<f64>,
    /// kw, m of camber per m/s (default: the tuning rule's).
    #[serde(default)]
    pub kw: Option<f64>,
    /// Conditional integration against theta_max and the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

/// The LQI baseline: Bryson's rule from the largest acceptable values.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LqiSpec {
    /// Largest acceptable depth error (m) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_depth_error_m: f64,
    /// Largest acceptable heave velocity (m/s) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_heave_velocity_m_s: f64,
    /// Largest acceptable pitch rate (rad/s) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_pitch_rate_rad_s: f64,
    /// Largest acceptable pitch (rad) (default 0.1).
    #[serde(default = "default_lqi_01")]
    pub max_pitch_rad: f64,
    /// Largest acceptable integral of the depth error (m s) (default 0.2).
    #[serde(default = "default_lqi_02")]
    pub max_integral_m_s: f64,
    /// Largest acceptable camber (m) (default 0.04).
    #[serde(default = "default_lqi_camber")]
    pub max_camber_m: f64,
    /// Reference feed-forward (default `"none"`).
    #[serde(default = "no_feedforward")]
    pub feedforward: FeedforwardSpec,
    /// Conditional integration against the camber limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Clamp of the depth-error integral (m s) (default none).
    #[serde(default)]
    pub integral_max_m_s: Option<f64>,
}

fn default_bandwidth() -> f64 {
    crate::control::pid::DEFAULT_BANDWIDTH
}
fn default_theta_max() -> f64 {
    0.35
}
fn default_lqi_01() -> f64 {
    0.1
}
fn default_lqi_02() -> f64 {
    0.2
}
fn default_lqi_camber() -> f64 {
    0.04
}

/// The combined dorsal + caudal controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CombinedSpec {
    /// Pitch set point theta* before any step (deg) (default 0).
    #[serde(default)]
    pub theta_star_deg: f64,
    /// Step added to theta* (deg) (default 0).
    #[serde(default)]
    pub theta_step_deg: f64,
    /// Time of the step (s) (default 0).
    #[serde(default)]
    pub theta_step_time_s: f64,
    /// Reference feed-forward: Eq. (13) is written in the command's derivatives, so only
    /// `"reference"` applies (default `"reference"`).
    #[serde(default = "reference_feedforward")]
    pub feedforward: FeedforwardSpec,
    /// The dorsal-fin depth law.
    pub depth: DepthSpec,
    /// The caudal-foil pitch law.
    pub pitch: PitchSpec,
}

/// The depth law of the combined controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum DepthSpec {
    /// Eq. (9)-(20).
    AdaptiveSliding(SlidingSpec),
    /// Eq. (56) (the baseline that needs no pitch control).
    DorsalOnly(DorsalOnlySpec),
}

/// The adaptive sliding-mode depth law of Eq. (9)-(20).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingSpec {
    /// lambda of S = e' + lambda e [1/s].
    pub lambda: f64,
    /// mu [1/s].
    pub mu: f64,
    /// k_1, the bound on |Delta alpha| [m of camber].
    pub k1: f64,
    /// epsilon of K = k_1 + epsilon [m of camber].
    pub epsilon: f64,
    /// Boundary layer phi [m/s]: sat(S/phi) instead of sgn(S).
    #[serde(default)]
    pub boundary_layer_m_s: Option<f64>,
    /// L_1 (diagonal) for eta on psi = (w, q, sin theta).
    pub l1: [f64; 3],
    /// L_2 for F_d1.
    pub l2: f64,
    /// L_3 for F_d2.
    pub l3: f64,
    /// The known wave frequency omega_o [rad/s].
    pub wave_frequency_rad_s: f64,
    /// Which foil forcing Eq. (13) cancels: `instantaneous` (as printed) or `cycle_mean`.
    #[serde(default)]
    pub foil_feedforward: crate::control::FoilFeedforward,
    /// Bounds on |eta^_1..3|, |F^_d1|, |F^_d2| for projection (default: unbounded).
    #[serde(default)]
    pub estimate_max: Option<[f64; 5]>,
    /// Hold the adaptation while the camber is at its limit (default true).
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Initial eta^ (default 0).
    #[serde(default)]
    pub initial_eta: [f64; 3],
    /// Initial (F^_d1, F^_d2) (default 0).
    #[serde(default)]
    pub initial_fd: [f64; 2],
}

/// The pitch law of the combined controller.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum PitchSpec {
    /// Foils held at St*: no pitch control.
    Held,
    /// Eq. (34)-(38).
    AdaptivePredictive(PredictiveSpec),
}

/// The adaptive predictive pitch law of Eq. (34)-(38).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PredictiveSpec {
    /// a(k) of Eq. (37), in (0, 2).
    pub a_gain: f64,
    /// c_1 > 0 of Eq. (37).
    pub c1: f64,
    /// lambda_d >= 0 of Eq. (34).
    pub lambda_d: f64,
    /// Run the estimator (default true); false keeps the nominal predictor.
    #[serde(default = "yes")]
    pub adapt: bool,
}

fn yes() -> bool {
    true
}

/// The flapping foils as flown (the coefficient model is in the vehicle file).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FoilsSpec {
    /// Flapping frequency f = omega_f / 2 pi (Hz); T_p = 1/f.
    pub frequency_hz: f64,
    /// Clapping or waving.
    pub mode: crate::foils::FlapMode,
    /// alpha_1 (deg) (default 0).
    #[serde(default)]
    pub phase_deg: f64,
    /// Operating point St*.
    pub st_star: f64,
    /// Upper Strouhal limit St_max.
    pub st_max: f64,
    /// Upper tip-travel limit A_max (m).
    pub a_max_m: f64,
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

/// Integration and sampling; each integrator has its own fields, so a field meant for
/// another one is refused.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "integrator", rename_all = "snake_case", deny_unknown_fields)]
pub enum SimulationSpec {
    /// Fixed-step classical RK4.
    Rk4 {
        /// Duration (s).
        duration_s: f64,
        /// Output sample interval (s) (default 0.01).
        #[serde(default = "default_sample")]
        sample_s: f64,
        /// Step (s) (default 1e-3).
        #[serde(default = "default_step")]
        step_s: f64,
    },
    /// Adaptive Dormand-Prince 5(4).
    Dopri5 {
        /// Duration (s).
        duration_s: f64,
        /// Output sample interval (s) (default 0.01).
        #[serde(default = "default_sample")]
        sample_s: f64,
        /// Relative tolerance (default 1e-8).
        #[serde(default = "default_rtol")]
        rtol: f64,
        /// Absolute tolerance (default 1e-10).
        #[serde(default = "default_atol")]
        atol: f64,
        /// Largest step (s) (default unlimited).
        #[serde(default = "default_max_step")]
        max_step_s: f64,
    },
}

impl SimulationSpec {
    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        match self {
            Self::Rk4 { duration_s, .. } | Self::Dopri5 { duration_s, .. } => *duration_s,
        }
    }
    /// Output sample interval (s).
    pub fn sample_s(&self) -> f64 {
        match self {
            Self::Rk4 { sample_s, .. } | Self::Dopri5 { sample_s, .. } => *sample_s,
        }
    }
}

fn default_step() -> f64 {
    1e-3
}
fn default_rtol() -> f64 {
    1e-8
}
fn default_atol() -> f64 {
    1e-10
}
fn default_max_step() -> f64 {
    f64::INFINITY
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
    /// Combined control: depth, camber, pitch, St, A, estimates, prediction error.
    Combined,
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
