//! The laws a scenario file can name (`[controller] kind = ...`). Each is one module that
//! holds its file spec, its checks and its builder from the shared [`BuildContext`]; its
//! run-time half is in `crate::control`, which knows nothing of files. The
//! `controllers!` line below makes a module selectable: adding a law takes its module and
//! that one line.

mod adaptive_predictive;
mod adaptive_sliding;
pub(crate) use adaptive_sliding::b21_warning;
mod runtime;

pub use combined::{CombinedSpec, DepthSpec, PitchSpec};
pub use dorsal_only::{DorsalOnlySpec, SwitchingSpec};
pub use runtime::{ScenarioDepthLaw, ScenarioPitchLaw, SceneLaw, ScenePitchLaw};

use super::file::ScenarioFile;
use crate::analysis::LinearAnalysis;
use crate::config::ConfigError;
use crate::control::pitch_model::PitchModel;
use crate::control::{ControlError, FeedforwardMode, ReferenceFeedforward};
use crate::foils::FoilPair;
use crate::sim::PitchSetpoint;
use crate::vehicle::{VehicleModel, VehicleParams};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What every law's builder may use: the files, the nominal vehicle (the controller's
/// model) and its linear analysis.
pub(crate) struct BuildContext<'a> {
    /// The scenario file, for errors.
    pub path: &'a Path,
    /// The vehicle file, for errors about its values.
    pub vehicle_path: &'a Path,
    /// The parsed scenario (a law with foils reads `[foils]`).
    pub file: &'a ScenarioFile,
    /// The nominal vehicle.
    pub nominal: &'a VehicleParams,
    /// Its model.
    pub nominal_model: &'a VehicleModel,
    /// Its linear analysis.
    pub analysis: &'a LinearAnalysis,
    /// The camber servo's time constant (s) as flown (the vehicle's, or the scenario's).
    pub camber_lag_s: Option<f64>,
}

/// The caudal-foil half of a controller: the foils as flown, the pitch law, theta*(t) and
/// the discrete pitch model the law was designed on.
pub(crate) struct PitchPart {
    /// The foil pair.
    pub foils: FoilPair,
    /// The pitch law.
    pub law: ScenarioPitchLaw,
    /// theta*(t).
    pub setpoint: PitchSetpoint,
    /// The nominal discrete pitch model.
    pub model: PitchModel,
}

/// A built controller: the depth law, and the pitch half when it flies the foils.
pub(crate) struct BuiltController {
    /// The dorsal depth law.
    pub depth: ScenarioDepthLaw,
    /// The caudal half, for a controller that flies the foils.
    pub pitch: Option<PitchPart>,
}

/// A law's file spec: its checks and its builder.
pub(crate) trait ControllerKind {
    /// Whether it flies the caudal foils (and so needs `[foils]`); otherwise `[foils]` is refused.
    fn flies_foils(&self) -> bool {
        false
    }
    /// Checks the spec (errors name `controller.<key>` in `ctx.path`) and builds the law.
    fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError>;
}

/// Declares the law modules and the tagged [`ControllerSpec`]: one line per law,
/// `module::Spec => Variant` (the `kind` is the variant in snake case).
macro_rules! controllers {
    ($($(#[$doc:meta])* $module:ident :: $spec:ident => $variant:ident),* $(,)?) => {
        $(mod $module;)*

        /// The controller of a scenario file, chosen by its `kind`.
        #[derive(Clone, Debug, Deserialize, Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum ControllerSpec {
            $($(#[$doc])* $variant($module::$spec),)*
        }

        impl ControllerSpec {
            fn kind(&self) -> &dyn ControllerKind {
                match self {
                    $(Self::$variant(s) => s,)*
                }
            }
        }
    };
}

controllers! {
    /// Eq. (44)-(57), caudal fins inactive.
    dorsal_only::DorsalOnlySpec => DorsalOnly,
    /// Dorsal depth law plus caudal pitch law (Fig. 2).
    combined::CombinedSpec => Combined,
    /// Baseline: a depth PID with pitch damping, caudal fins inactive.
    pid::PidSpec => Pid,
    /// Baseline: the cascaded depth-to-pitch PID, caudal fins inactive.
    cascaded_pid::CascadedPidSpec => CascadedPid,
    /// Baseline: LQI on the design model (Bryson weights), caudal fins inactive.
    lqi::LqiSettings => Lqi,
}

pub use cascaded_pid::CascadedPidSpec;
pub use pid::PidSpec;

impl ControllerSpec {
    /// Checks the spec against `[foils]` and builds the controller.
    pub(crate) fn build(&self, ctx: &BuildContext) -> Result<BuiltController, ConfigError> {
        let kind = self.kind();
        if !kind.flies_foils() && ctx.file.foils.is_some() {
            return Err(ConfigError::invalid(
                ctx.path,
                "foils",
                "this controller keeps the caudal fins inactive; remove [foils] or use kind = \"combined\"",
            ));
        }
        kind.build(ctx)
    }
}

fn reference_feedforward() -> FeedforwardMode {
    FeedforwardMode::Reference
}
fn no_feedforward() -> FeedforwardMode {
    FeedforwardMode::None
}

/// A [`ControlError`] as an error on the field it names, under the law's table `prefix`.
pub(super) fn control_error(path: &Path, prefix: &str, e: ControlError) -> ConfigError {
    let field = match &e {
        ControlError::NotHurwitz { .. } => format!("{prefix}.lambda_0/lambda_1/lambda_2"),
        ControlError::Param(p) => format!("{prefix}.{}", p.field),
        _ => prefix.to_string(),
    };
    ConfigError::invalid(path, field, e.to_string())
}

/// Refuses `feedforward = "none"` for a law written in the command's derivatives.
fn reference_only(path: &Path, field: &str, mode: FeedforwardMode) -> Result<(), ConfigError> {
    match mode {
        FeedforwardMode::Reference => Ok(()),
        FeedforwardMode::None => Err(ConfigError::invalid(
            path,
            field,
            "this law's sliding surface is written in the command's derivatives, so only \"reference\" applies",
        )),
    }
}

/// Largest magnitude of an explicit baseline gain (any unit): far beyond any stable loop on
/// a plausible vehicle, so only a typo or an overflow is refused.
pub(crate) const GAIN_MAX: f64 = 1e6;
/// Largest derivative-filter time constant (s): a filter slower than the command itself
/// (lambda_c <= 10 1/s gives time constants >= 0.1 s) is no derivative.
pub(crate) const TAU_D_MAX_S: f64 = 10.0;
/// Largest bandwidth of the baselines' tuning rule on any fin (rad/s): ten times the
/// physical fin's servo bandwidth (its 0.05 s lag, 20 rad/s). Past it the pole placement is so
/// far out that the design's eigenvalue problems lose all accuracy (at 1e20 rad/s nalgebra's
/// Schur iteration, uncapped, never returned; the design calls are now capped too, see
/// `crate::control::bounded`).
pub(crate) const BANDWIDTH_MAX: f64 = 200.0;
/// A loop at most this many times faster than the camber servo (1 / lag): a faster loop asks
/// for camber the fin does not give.
pub(crate) const BANDWIDTH_PER_SERVO: f64 = 10.0;

fn invalid(path: &Path, field: &str, problem: String) -> ConfigError {
    ConfigError::invalid(path, format!("controller.{field}"), problem)
}

/// An explicit gain, or the tuning rule's when absent.
fn gain(path: &Path, field: &str, given: Option<f64>, rule: f64) -> Result<f64, ConfigError> {
    match given {
        None => Ok(rule),
        Some(v) if v.is_finite() && v.abs() <= GAIN_MAX => Ok(v),
        Some(v) => Err(invalid(
            path,
            field,
            format!("must be finite with abs <= {GAIN_MAX:e}, got {}", crate::config::number(v)),
        )),
    }
}

fn in_range(path: &Path, field: &str, v: f64, low_open: f64, high: f64) -> Result<f64, ConfigError> {
    if v > low_open && v <= high {
        Ok(v)
    } else {
        Err(invalid(
            path,
            field,
            format!(
                "must be in ({}, {}], got {}",
                crate::config::number(low_open),
                crate::config::number(high),
                crate::config::number(v)
            ),
        ))
    }
}

/// The tuning rule's `bandwidth_rad_s`, in (0, min([`BANDWIDTH_MAX`],
/// [`BANDWIDTH_PER_SERVO`] / lag)] for the camber servo as flown: the error says why.
pub(super) fn bandwidth(ctx: &BuildContext, v: f64) -> Result<f64, ConfigError> {
    let (high, why) = match ctx.camber_lag_s {
        Some(lag) if BANDWIDTH_PER_SERVO / lag < BANDWIDTH_MAX => (
            BANDWIDTH_PER_SERVO / lag,
            format!("{BANDWIDTH_PER_SERVO} times the camber servo's bandwidth, 1 / {} s: no fin follows a faster loop", crate::config::number(lag)),
        ),
        _ => (
            BANDWIDTH_MAX,
            "ten times a 0.05 s camber servo's bandwidth: no fin follows a faster loop, and the pole placement is then ill-conditioned".to_string(),
        ),
    };
    if v > 0.0 && v <= high {
        Ok(v)
    } else {
        Err(invalid(
            ctx.path,
            "bandwidth_rad_s",
            format!("{} rad/s is outside (0, {}] rad/s ({why})", crate::config::number(v), crate::config::number(high)),
        ))
    }
}

fn integral_max(path: &Path, given: Option<f64>) -> Result<f64, ConfigError> {
    match given {
        None => Ok(f64::INFINITY),
        Some(v) => in_range(path, "integral_max_m_s", v, 0.0, GAIN_MAX),
    }
}

fn feedforward(
    path: &Path,
    mode: FeedforwardMode,
    analysis: &LinearAnalysis,
) -> Result<Option<ReferenceFeedforward>, ConfigError> {
    match mode {
        FeedforwardMode::None => Ok(None),
        FeedforwardMode::Reference => {
            ReferenceFeedforward::new(analysis).map(Some).map_err(|e| control_error(path, "controller", e))
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use std::path::PathBuf;

    fn load(scenario: &str, set: &[(&str, &str)]) -> Result<Scenario, String> {
        let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/comparison")).join(scenario);
        let set: Vec<(String, String)> = set.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        Scenario::load_with_overrides(&path, &set).map_err(|e| e.to_string())
    }

    /// Eq. (13)'s gains record the B_21 they were set for: the shipped files fly their own
    /// vehicle unwarned, gains set for the paper vehicle's B_21 on the physical one (127 times
    /// larger) are warned with both values, and a bad record is refused by name.
    #[test]
    fn gains_set_for_another_b21_are_warned() {
        let b21_warnings = |s: &Scenario| s.warnings.iter().filter(|w| w.contains("set_for_b21")).count();
        let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
        let mut checked = 0;
        for dir in ["paper", "physical", "combined", "seas", "comparison", "comparison/tuned", "vehicle_computer"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                let text = std::fs::read_to_string(&path).unwrap_or_default();
                if path.extension().is_some_and(|e| e == "toml") && text.contains("law = \"adaptive_sliding\"") {
                    assert!(text.contains("set_for_b21 = "), "{} records no B_21", path.display());
                    assert_eq!(b21_warnings(&Scenario::load(&path).unwrap()), 0, "{}", path.display());
                    checked += 1;
                }
            }
        }
        assert!(checked >= 20, "{checked} files");
        let s = load("eq13.toml", &[("controller.depth.set_for_b21", "0.22265")]).unwrap();
        let w: Vec<&String> = s.warnings.iter().filter(|w| w.contains("set_for_b21")).collect();
        assert_eq!(w.len(), 1, "{:?}", s.warnings);
        assert!(w[0].contains("B_21 = 0.22265") && w[0].contains("28.29497") && w[0].contains("127.08"), "{}", w[0]);
        assert!(w[0].contains("diveplane tune"), "{}", w[0]);
        // Within a factor of 2 (the +-25 % plants, say) nothing is said.
        assert_eq!(b21_warnings(&load("eq13.toml", &[("controller.depth.set_for_b21", "20.0")]).unwrap()), 0);
        for bad in ["-1.0", "0.0", "nan"] {
            let e = load("eq13.toml", &[("controller.depth.set_for_b21", bad)]).unwrap_err();
            assert!(e.contains("set_for_b21") && !e.contains('\n'), "{bad}: {e}");
        }
    }

    /// A law plugged in from outside (`Scenario::with_laws`) replaces the file's Eq. (13) law,
    /// and that law's B_21 warning goes with it; plugging the same law back brings it back.
    #[test]
    fn a_replaced_law_takes_its_b21_warning_with_it() {
        let b21_warnings = |s: &Scenario| s.warnings.iter().filter(|w| w.contains("set_for_b21")).count();
        let s = load("eq13.toml", &[("controller.depth.set_for_b21", "0.22265")]).unwrap();
        assert_eq!(b21_warnings(&s), 1, "{:?}", s.warnings);
        let other = load("pid.toml", &[]).unwrap().closed_loop.depth_law().clone();
        let replaced = s.with_laws(Some(other), None).unwrap();
        assert_eq!(b21_warnings(&replaced), 0, "{:?}", replaced.warnings);
        let back = replaced.with_laws(Some(s.closed_loop.depth_law().clone()), None).unwrap();
        assert_eq!(b21_warnings(&back), 1, "{:?}", back.warnings);
        assert_eq!(b21_warnings(&s.with_laws(None, None).unwrap()), 1);
    }

    /// A PID bandwidth of 1e20 rad/s once hung in nalgebra's uncapped Schur iteration
    /// (`pid::tuned_feedback`): it is refused at load with its key, in scientific notation,
    /// with the reason for the bound.
    #[test]
    fn a_pid_bandwidth_past_the_servo_is_refused_before_the_schur_iteration() {
        for file in ["pid.toml", "cascaded_pid.toml"] {
            for v in ["1e20", "1e100", "1e300", "201.0", "0.0", "-1.0", "nan", "inf"] {
                let e = load(file, &[("controller.bandwidth_rad_s", v)]).unwrap_err();
                assert!(e.contains("controller.bandwidth_rad_s") && e.contains("camber servo"), "{file} {v}: {e}");
                assert!(!e.contains("00000000") && !e.contains('\n'), "{e}");
            }
            // The bound itself is not refused by the range (the design may still refuse it).
            if let Err(e) = load(file, &[("controller.bandwidth_rad_s", "200.0")]) {
                assert!(!e.contains("is outside") && !e.contains('\n'), "{file}: {e}");
            }
        }
        let e = load("cascaded_pid.toml", &[("controller.theta_max_rad", "1e300")]).unwrap_err();
        assert!(e.contains("controller.theta_max_rad") && e.contains("1e300"), "{e}");
    }

    /// The bandwidth bound follows the servo as flown: a 0.5 s servo (a scenario may slow the
    /// physical fin's 0.05 s one) allows 10 / 0.5 = 20 rad/s, not the 0.05 s servo's 200.
    #[test]
    fn the_pid_bandwidth_bound_is_ten_times_the_servo_flown() {
        for file in ["pid.toml", "cascaded_pid.toml"] {
            let slow = ("actuators.camber_lag_s", "0.5");
            let e = load(file, &[slow, ("controller.bandwidth_rad_s", "25.0")]).unwrap_err();
            assert!(
                e.contains("controller.bandwidth_rad_s") && e.contains("(0, 20]") && e.contains("1 / 0.5 s"),
                "{e}"
            );
            assert!(load(file, &[slow, ("controller.bandwidth_rad_s", "0.5")]).is_ok(), "{file}");
        }
    }

    /// The LQI's refusals once named the Riccati solver's matrices (`controller.a`,
    /// `controller.q`, `controller.r`), not the `max_*` key given.
    #[test]
    fn lqi_refusals_name_the_max_key_not_the_riccati_matrices() {
        for key in [
            "max_depth_error_m",
            "max_heave_velocity_m_s",
            "max_pitch_rate_rad_s",
            "max_pitch_rad",
            "max_integral_m_s",
            "max_camber_m",
        ] {
            for v in ["1e-300", "1e-7", "nan", "1e300", "0.0", "-1.0"] {
                let e = load("lqi.toml", &[(&format!("controller.{key}"), v)]).unwrap_err();
                // The key itself, or the six maxima together when their ratio is refused.
                assert!(e.contains("field `controller.max_") && e.contains(key), "{key} = {v}: {e}");
                assert!(!e.contains("controller.a") && !e.contains("controller.q") && !e.contains("controller.r`"));
                assert!(!e.contains("00000000") && !e.contains('\n'), "{e}");
            }
        }
        if let Err(e) = load("lqi.toml", &[("controller.max_camber_m", "1e-6")]) {
            assert!(e.contains("max_camber_m") && !e.contains('\n'), "{e}");
        }
    }
}
