//! Disturbances of the closed loop, behind one trait so that other seas plug into it:
//! the paper's regular wave of Eq. (2) (Section C), linear seas in the relative-velocity
//! formulation (docs/waves.md) and a steady vertical current. Each kind is one module
//! holding its file spec, its checks and its run-time model; the `registry!` line below
//! makes it selectable from a scenario file as `[disturbance] kind = "..."`, alone or
//! composed with others of the same formulation (`[[disturbance]]`, [`Disturbances`]).

use crate::param::ParamError;
use crate::vehicle::{FlowKinematics, Forcing};
use std::fmt::Debug;

pub use sea::SeaBody;
pub use wave::{RegularWave, WaveDisturbance, WaveLanes};

/// A disturbance acting on the vehicle at time `t` (s) and depth `z` (m), in one of two
/// readings ([`Formulation`]): given loads (heave force N, pitch moment N m) and a vertical
/// fluid velocity (m/s) added to the depth kinematics, the paper's reading of Eq. (2); or
/// the incident flow, from which the plant computes its own loads
/// (`vehicle::FlowKinematics`), in which case the kinematic fluid velocity of the first is
/// not used.
pub trait Disturbance {
    /// (f_d, m_d, z'_f) at `t` and `z`, in the paper's reading.
    fn at(&self, t: f64, z: f64) -> Forcing<f64>;

    /// The incident flow at the body, for disturbances in the relative-velocity
    /// formulation; `None` (the default) for the paper's reading.
    fn flow(&self, _t: f64, _z: f64) -> Option<FlowKinematics> {
        None
    }

    /// For a disturbance with a free surface, the depth of the centre below it (m) once the
    /// body at depth `z` reaches it, so that the run stops there; `None` while submerged.
    fn breached(&self, _z: f64) -> Option<f64> {
        None
    }

    /// For a disturbance with a free surface, the largest crest above the mean surface that
    /// the body must stay below (m).
    fn crest(&self) -> Option<f64> {
        None
    }

    /// The dynamic pressure of the disturbance as a head of water, `p_d / (rho g)` (m), at
    /// time `t` (s), body station `x` (m, positive towards the nose) and depth `z` (m, the
    /// run's depth coordinate, positive down) of the point: what a pressure depth sensor
    /// there adds to its hydrostatic reading (`crate::sensors`). A linear deep-water wave's is
    /// `a e^{-k d} cos(phase)` at depth `d` below the mean surface, which is also the upward
    /// displacement of the water particles there. The default is 0 (calm water, a current);
    /// only the sensors call it, so it changes no run's dynamics.
    fn pressure_head(&self, _t: f64, _x: f64, _z: f64) -> f64 {
        0.0
    }

    /// What it is, in a few words with its main values, for titles and reports.
    fn describe(&self) -> String {
        "disturbance".into()
    }
}

/// Calm water: no disturbance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Calm;

impl Disturbance for Calm {
    fn at(&self, _t: f64, _z: f64) -> Forcing<f64> {
        Forcing::default()
    }
    fn describe(&self) -> String {
        "calm water".into()
    }
}

impl<D: Disturbance> Disturbance for Option<D> {
    fn at(&self, t: f64, z: f64) -> Forcing<f64> {
        self.as_ref().map(|d| d.at(t, z)).unwrap_or_default()
    }
    fn flow(&self, t: f64, z: f64) -> Option<FlowKinematics> {
        self.as_ref().and_then(|d| d.flow(t, z))
    }
    fn breached(&self, z: f64) -> Option<f64> {
        self.as_ref().and_then(|d| d.breached(z))
    }
    fn pressure_head(&self, t: f64, x: f64, z: f64) -> f64 {
        self.as_ref().map_or(0.0, |d| d.pressure_head(t, x, z))
    }
    fn describe(&self) -> String {
        self.as_ref().map_or_else(|| Calm.describe(), Disturbance::describe)
    }
}

/// How a disturbance reaches the plant; only disturbances of one formulation compose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// Given loads and a kinematic fluid velocity (the paper's reading of Eq. 2).
    GivenLoads,
    /// The incident flow; the plant computes its loads on the relative velocity.
    IncidentFlow,
}

/// A disturbance's file spec: its checks against the body, and the model it builds.
pub trait DisturbanceKind {
    /// The run-time model.
    type Built: Disturbance + Clone + Debug + Send + Sync + 'static;
    /// How it reaches the plant.
    fn formulation(&self) -> Formulation;
    /// The depth of z = 0 below the mean free surface (m), for a disturbance that has one:
    /// composed disturbances must agree on it.
    fn surface_depth(&self) -> Option<f64> {
        None
    }
    /// Checks the spec (fields named as in the file, below the table) and builds the model.
    fn build(&self, body: &SeaBody) -> Result<Self::Built, ParamError>;
}

/// A built disturbance behind a pointer, as a scenario holds it.
pub trait DynDisturbance: Disturbance + Debug + Send + Sync {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn DynDisturbance>;
    /// Itself, for a caller that handles one kind in its own way (`sim::lanes` evaluates
    /// four runs' regular waves in one pass).
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: Disturbance + Clone + Debug + Send + Sync + 'static> DynDisturbance for T {
    fn clone_box(&self) -> Box<dyn DynDisturbance> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

impl Clone for Box<dyn DynDisturbance> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Declares the disturbance modules and the tagged [`DisturbanceSpec`] of scenario files:
/// one line per kind, `module::Spec => Variant` (the `kind` is the variant in snake case).
macro_rules! registry {
    ($($(#[$doc:meta])* $module:ident :: $spec:ident => $variant:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// One disturbance of a scenario file, chosen by its `kind`.
        #[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum DisturbanceSpec {
            $($(#[$doc])* $variant($module::$spec),)*
        }

        impl DisturbanceSpec {
            fn formulation(&self) -> Formulation {
                match self {
                    $(Self::$variant(s) => s.formulation(),)*
                }
            }
            fn surface_depth(&self) -> Option<f64> {
                match self {
                    $(Self::$variant(s) => s.surface_depth(),)*
                }
            }
            /// Checks the spec and builds its model.
            pub fn build(&self, body: &SeaBody) -> Result<Box<dyn DynDisturbance>, ParamError> {
                Ok(match self {
                    $(Self::$variant(s) => Box::new(s.build(body)?),)*
                })
            }
        }
    };
}

registry! {
    /// One regular wave in the paper's reading of Eq. (2) (`kind = "wave"`, or `[waves]`).
    wave::WaveSpec => Wave,
    /// A JONSWAP sea or one regular train in the relative-velocity formulation
    /// (`kind = "sea"`, or `[sea]`).
    sea::SeaState => Sea,
    /// A steady vertical current (`kind = "current"`).
    current::SteadyCurrent => Current,
}

/// Why a list of disturbances does not compose: `index` is the offending entry.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{problem}")]
pub struct CompositionError {
    /// The entry (0-based) that conflicts with an earlier one.
    pub index: usize,
    /// Its field that conflicts.
    pub field: &'static str,
    /// What conflicts.
    pub problem: String,
}

/// Several disturbances acting at once, their loads and flows summed (linear waves and
/// currents superpose); none is calm water. Built by [`Disturbances::build`].
#[derive(Clone, Debug, Default)]
pub struct Disturbances(Vec<Box<dyn DynDisturbance>>);

impl Disturbances {
    /// Calm water.
    pub fn calm() -> Self {
        Self::default()
    }

    /// Checks and builds each of `specs`, then that they compose: one formulation, one
    /// free surface, and the body below the sum of the crests. Errors carry the entry's index
    /// and, for a composition, the field it concerns.
    ///
    /// ```
    /// use diveplane::disturbance::current::SteadyCurrent;
    /// use diveplane::disturbance::sea::SeaState;
    /// use diveplane::disturbance::{Disturbance, DisturbanceSpec, Disturbances, SeaBody};
    /// let specs = [
    ///     DisturbanceSpec::Sea(SeaState { hs_m: 0.2, tp_s: 3.0, ..SeaState::default() }),
    ///     DisturbanceSpec::Current(SteadyCurrent { vertical_m_s: 0.05 }),
    /// ];
    /// let d = Disturbances::build(&specs, &SeaBody::default()).unwrap();
    /// assert_eq!(d.describe(), "JONSWAP Hs 0.2 m, Tp 3 s, head sea + current 0.05 m/s down");
    /// // The flows add: the current's 0.05 m/s rides on the sea's orbital velocity.
    /// let sea_alone = Disturbances::build(&specs[..1], &SeaBody::default()).unwrap();
    /// let w = |d: &Disturbances| d.flow(1.0, 0.0).unwrap().w;
    /// assert!((w(&d) - w(&sea_alone) - 0.05).abs() < 1e-12);
    /// ```
    pub fn build(specs: &[DisturbanceSpec], body: &SeaBody) -> Result<Self, (usize, DisturbanceBuildError)> {
        let built: Vec<Box<dyn DynDisturbance>> = specs
            .iter()
            .enumerate()
            .map(|(i, s)| s.build(body).map_err(|e| (i, e.into())))
            .collect::<Result<_, _>>()?;
        let conflict = |index: usize, field: &'static str, problem: String| {
            Err((index, CompositionError { index, field, problem }.into()))
        };
        let mut surface: Option<(f64, f64)> = None;
        for (i, (s, d)) in specs.iter().zip(&built).enumerate() {
            if s.formulation() != specs[0].formulation() {
                return conflict(i, "kind", "a disturbance in the paper's reading of Eq. (2) (kind = \"wave\") gives its loads directly and does not compose with one in the relative-velocity formulation (docs/waves.md)".into());
            }
            let (Some(depth), Some(crest)) = (s.surface_depth(), d.crest()) else { continue };
            surface = match surface {
                None => Some((depth, crest)),
                Some((earlier, _)) if depth != earlier => {
                    return conflict(
                        i,
                        "mean_depth_m",
                        format!("{depth} m, but an earlier entry puts the vehicle {earlier} m below the same surface"),
                    );
                }
                Some((_, crests)) if depth < crests + crest + body.radius_m => {
                    return conflict(
                        i,
                        "mean_depth_m",
                        format!(
                            "{depth} m is above the composed seas' crests ({:.3} m) plus the hull radius",
                            crests + crest
                        ),
                    );
                }
                Some((_, crests)) => Some((depth, crests + crest)),
            };
        }
        Ok(Self(built))
    }

    /// A single built disturbance.
    pub fn one(d: impl DynDisturbance + 'static) -> Self {
        Self(vec![Box::new(d)])
    }

    /// Whether there is any disturbance.
    pub fn is_some(&self) -> bool {
        !self.0.is_empty()
    }

    /// The disturbances, in file order.
    pub fn parts(&self) -> &[Box<dyn DynDisturbance>] {
        &self.0
    }
}

/// Why one entry of a disturbance list could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DisturbanceBuildError {
    /// A field of the entry.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The entry conflicts with an earlier one.
    #[error(transparent)]
    Composition(#[from] CompositionError),
}

impl Disturbance for Disturbances {
    fn at(&self, t: f64, z: f64) -> Forcing<f64> {
        // A single disturbance is returned as it is (no sum with a zero, which would turn -0 into 0).
        match self.0.as_slice() {
            [] => Forcing::default(),
            [one] => one.at(t, z),
            [first, rest @ ..] => rest.iter().fold(first.at(t, z), |f, d| {
                let g = d.at(t, z);
                Forcing { heave: f.heave + g.heave, pitch: f.pitch + g.pitch, zdot_fluid: f.zdot_fluid + g.zdot_fluid }
            }),
        }
    }

    fn flow(&self, t: f64, z: f64) -> Option<FlowKinematics> {
        let mut flows = self.0.iter().filter_map(|d| d.flow(t, z));
        let first = flows.next()?;
        Some(flows.fold(first, |f, g| FlowKinematics {
            w: f.w + g.w,
            q: f.q + g.q,
            w_rate_local: f.w_rate_local + g.w_rate_local,
            q_rate_local: f.q_rate_local + g.q_rate_local,
            w_rate_body: f.w_rate_body + g.w_rate_body,
            q_rate_body: f.q_rate_body + g.q_rate_body,
        }))
    }

    fn breached(&self, z: f64) -> Option<f64> {
        self.0.iter().find_map(|d| d.breached(z))
    }

    /// The parts' heads summed (linear waves superpose; a current adds none).
    fn pressure_head(&self, t: f64, x: f64, z: f64) -> f64 {
        match self.0.as_slice() {
            [] => 0.0,
            [one] => one.pressure_head(t, x, z),
            [first, rest @ ..] => rest.iter().fold(first.pressure_head(t, x, z), |h, d| h + d.pressure_head(t, x, z)),
        }
    }

    fn describe(&self) -> String {
        if self.0.is_empty() {
            return Calm.describe();
        }
        self.0.iter().map(|d| d.describe()).collect::<Vec<_>>().join(" + ")
    }
}
