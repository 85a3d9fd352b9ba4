//! The flapping caudal foils, Eq. (3), (4), (38).
//!
//! Two foils at the end of the tailcone flap at one frequency omega_f. Foil i has a tip
//! excursion A_i, held over each cycle, so its Strouhal number is `St_i = f A_i / U`
//! (Eq. 4, f = omega_f / 2 pi). Its normal force and moment are
//! `F_i0(St_i) + F_i1(St_i) cos(omega_f t + alpha_i)` and `M_i0 + M_i1 cos(...)` (Eq. 3).
//! Clapping puts the foils out of phase (alpha_2 = alpha_1 + pi), waving in phase.
//!
//! The coefficient functions are pluggable ([`FoilCoefficientModel`]): a documented
//! quasi-steady default, or a table loaded from CSV.
//!
//! The drive's limits cap A_i where Eq. (38) sets it: `A <= a_max`, `St <= st_max`, and
//! a peak tip acceleration `2 pi^2 f^2 A <= tip_acceleration_max`, so at frequency f the
//! allowed travel is `A = a_tip / (2 pi^2 f^2)`.

use crate::config::ConfigError;
use crate::param::ParamError;
use std::f64::consts::PI;
use std::path::Path;

pub use diveplane_core::law::FoilForcing;

/// Force (N) and moment [N m] terms of one foil at one Strouhal number (or their St-derivatives).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FoilTerms {
    /// Mean normal force F_i0 (N, positive down).
    pub f0: f64,
    /// Fundamental normal force amplitude F_i1 (N).
    pub f1: f64,
    /// Mean pitch moment M_i0 (N m, positive nose up).
    pub m0: f64,
    /// Fundamental moment amplitude M_i1 (N m).
    pub m1: f64,
}

/// The quasi-steady default coefficient model.
///
/// A heaving foil at Strouhal number St sees an induced angle of attack of amplitude
/// `pi St` (heave velocity amplitude `pi f A = pi St U`). Thin-aerofoil theory with lift
/// slope 2 pi gives a fundamental normal force `F_1 = q S 2 pi² St`, and a mean thrust
/// `T = q S pi³ St²`, the low-frequency limit of Garrick (1936, NACA Rep. 567) for a
/// heaving plate. Each foil is mounted at a fixed incidence beta_i (foil 1 at +beta,
/// foil 2 at -beta), which tilts its thrust and adds static lift:
/// `F_0 = -q S (2 pi beta_i + pi³ St² sin beta_i)`. Moments are the forces times the arm
/// to the tailcone, `M = -x_f F`. The thrust-optimal band St 0.25-0.35 (Triantafyllou et
/// al. 1993) is where the default operating point lies. `dF_0/dSt = -2 q S pi³ St sin beta_i`
/// is non-zero for St > 0, and of opposite sign for the two foils, so raising St on foil 1
/// pitches the nose down and on foil 2 pitches it up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuasiSteady {
    /// `q S = ½ rho U² S` (N), S the planform area of one foil.
    pub q_s: f64,
    /// Mount incidences beta_i (rad).
    pub incidence: [f64; 2],
    /// Body-axis position of the foils x_f (m, negative aft).
    pub x_f: f64,
}

/// A tabulated coefficient model: St -> terms of both foils, linear interpolation.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    st: Vec<f64>,
    rows: Vec<[FoilTerms; 2]>,
}

/// How the foil terms depend on St.
#[derive(Clone, Debug, PartialEq)]
pub enum FoilCoefficientModel {
    /// The quasi-steady default.
    QuasiSteady(QuasiSteady),
    /// A CSV table.
    Tabulated(Tabulated),
}

impl QuasiSteady {
    fn terms(&self, foil: usize, st: f64) -> FoilTerms {
        let b = self.incidence[foil];
        let f0 = -self.q_s * (2.0 * PI * b + PI.powi(3) * st * st * b.sin());
        let f1 = self.q_s * 2.0 * PI * PI * st;
        FoilTerms { f0, f1, m0: -self.x_f * f0, m1: -self.x_f * f1 }
    }
    fn slopes(&self, foil: usize, st: f64) -> FoilTerms {
        let b = self.incidence[foil];
        let f0 = -self.q_s * 2.0 * PI.powi(3) * st * b.sin();
        let f1 = self.q_s * 2.0 * PI * PI;
        FoilTerms { f0, f1, m0: -self.x_f * f0, m1: -self.x_f * f1 }
    }
}

fn lerp(a: &FoilTerms, b: &FoilTerms, w: f64) -> FoilTerms {
    FoilTerms {
        f0: a.f0 + (b.f0 - a.f0) * w,
        f1: a.f1 + (b.f1 - a.f1) * w,
        m0: a.m0 + (b.m0 - a.m0) * w,
        m1: a.m1 + (b.m1 - a.m1) * w,
    }
}

fn slope(a: &FoilTerms, b: &FoilTerms, h: f64) -> FoilTerms {
    FoilTerms { f0: (b.f0 - a.f0) / h, f1: (b.f1 - a.f1) / h, m0: (b.m0 - a.m0) / h, m1: (b.m1 - a.m1) / h }
}

/// The CSV header of a foil table.
pub const TABLE_COLUMNS: [&str; 9] = ["st", "f10_n", "f11_n", "m10_nm", "m11_nm", "f20_n", "f21_n", "m20_nm", "m21_nm"];

impl Tabulated {
    /// Reads a table with the columns of [`TABLE_COLUMNS`]; St must increase strictly, two rows at least.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let bad = |field: &str, problem: String| ConfigError::invalid(path, field, problem);
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| ConfigError::Io { file: path.to_path_buf(), message: e.to_string() })?;
        let header = reader.headers().map_err(|e| bad("header", e.to_string()))?.clone();
        let names: Vec<&str> = header.iter().map(str::trim).collect();
        if names != TABLE_COLUMNS {
            return Err(bad("header", format!("must be {}", TABLE_COLUMNS.join(","))));
        }
        let (mut st, mut rows) = (Vec::new(), Vec::new());
        for (i, rec) in reader.records().enumerate() {
            let line = i + 2;
            let rec = rec.map_err(|e| bad(&format!("line {line}"), e.to_string()))?;
            let mut v = [0.0; 9];
            for (j, cell) in rec.iter().enumerate().take(9) {
                v[j] = cell.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                    bad(&format!("line {line}, column {}", TABLE_COLUMNS[j]), format!("not a finite number: {cell:?}"))
                })?;
            }
            if rec.len() != 9 {
                return Err(bad(&format!("line {line}"), format!("expected 9 columns, got {}", rec.len())));
            }
            if let Some(&prev) = st.last() {
                if v[0] <= prev {
                    return Err(bad(
                        &format!("line {line}, column st"),
                        "St must increase strictly (not monotonic)".into(),
                    ));
                }
            }
            st.push(v[0]);
            rows.push([
                FoilTerms { f0: v[1], f1: v[2], m0: v[3], m1: v[4] },
                FoilTerms { f0: v[5], f1: v[6], m0: v[7], m1: v[8] },
            ]);
        }
        if st.len() < 2 {
            return Err(bad("rows", format!("a foil table needs at least two rows, got {}", st.len())));
        }
        Ok(Self { st, rows })
    }

    /// The St range covered.
    pub fn range(&self) -> (f64, f64) {
        (self.st[0], self.st[self.st.len() - 1])
    }

    fn segment(&self, st: f64) -> usize {
        self.st.partition_point(|&s| s <= st).clamp(1, self.st.len() - 1)
    }

    fn terms(&self, foil: usize, st: f64) -> FoilTerms {
        let i = self.segment(st);
        let (a, b) = (self.st[i - 1], self.st[i]);
        lerp(&self.rows[i - 1][foil], &self.rows[i][foil], (st - a) / (b - a))
    }

    fn slopes(&self, foil: usize, st: f64) -> FoilTerms {
        let seg = |i: usize| slope(&self.rows[i - 1][foil], &self.rows[i][foil], self.st[i] - self.st[i - 1]);
        let i = self.segment(st);
        // On an interior node the two neighbouring slopes are averaged.
        match self.st.iter().position(|&s| s == st) {
            Some(k) if k > 0 && k + 1 < self.st.len() => lerp(&seg(k), &seg(k + 1), 0.5),
            _ => seg(i),
        }
    }
}

/// The largest relative difference between a foil table's speed and the vehicle's before a
/// warning: the forces go with U^2, so 5 % in speed is about 10 % in force.
pub const TABLE_SPEED_TOLERANCE: f64 = 0.05;

/// A warning when the vehicle's foil table was measured at a speed more than
/// [`TABLE_SPEED_TOLERANCE`] away from the vehicle's U (`reference.speed`).
pub fn table_speed_warning(params: &crate::vehicle::VehicleParams) -> Option<String> {
    let f = params.foils.as_ref()?;
    let measured = f.measured_at_speed.as_ref()?.value;
    let u = params.reference.speed.value;
    if matches!(f.model, crate::vehicle::FoilModelKind::Tabulated) && (measured - u).abs() > TABLE_SPEED_TOLERANCE * u {
        let table = f.table.as_deref().map_or_else(|| "the foil table".to_string(), |t| t.display().to_string());
        return Some(format!(
            "foils.table {table} was measured at {measured} m/s (foils.measured_at_speed), but the vehicle flies at U = {u} m/s (reference.speed): its forces, which go with the square of the speed, are used as they are"
        ));
    }
    None
}

impl FoilCoefficientModel {
    /// Builds the model a vehicle file describes; `vehicle_file` locates a relative table.
    pub fn from_vehicle(params: &crate::vehicle::VehicleParams, vehicle_file: &Path) -> Result<Self, ConfigError> {
        use crate::vehicle::FoilModelKind;
        let f = params.foils.as_ref().ok_or_else(|| {
            ConfigError::invalid(vehicle_file, "foils", "missing: this controller needs the vehicle's caudal foils")
        })?;
        Ok(match f.model {
            FoilModelKind::QuasiSteady => {
                let u = params.reference.speed.value;
                let area = f.area.as_ref().map_or(0.0, |a| a.value);
                let beta = f.incidence.as_ref().map_or(0.0, |b| b.value);
                Self::QuasiSteady(QuasiSteady {
                    q_s: 0.5 * params.reference.density.value * u * u * area,
                    incidence: [beta, -beta],
                    x_f: f.x_position.value,
                })
            }
            FoilModelKind::Tabulated => {
                let rel = f.table.as_deref().unwrap_or(Path::new(""));
                Self::Tabulated(crate::config::load_referenced(vehicle_file, "foils.table", rel, Tabulated::load)?)
            }
        })
    }

    /// Terms of foil `foil` (0 or 1) at Strouhal number `st`.
    pub fn terms(&self, foil: usize, st: f64) -> FoilTerms {
        match self {
            Self::QuasiSteady(q) => q.terms(foil, st),
            Self::Tabulated(t) => t.terms(foil, st),
        }
    }

    /// d(terms)/dSt of foil `foil` at `st`, as Eq. (22) needs.
    pub fn slopes(&self, foil: usize, st: f64) -> FoilTerms {
        match self {
            Self::QuasiSteady(q) => q.slopes(foil, st),
            Self::Tabulated(t) => t.slopes(foil, st),
        }
    }
}

/// Flapping pattern of the pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlapMode {
    /// Out of phase (alpha_2 = alpha_1 + pi).
    Clapping,
    /// In phase (alpha_2 = alpha_1).
    Waving,
}

/// How the foil pair is flown: frequency, pattern and limits (the coefficient model comes
/// from the vehicle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoilSettings {
    /// Flapping frequency f (Hz); T_p = 1/f.
    pub frequency_hz: f64,
    /// Clapping or waving.
    pub mode: FlapMode,
    /// alpha_1 (rad).
    pub phase: f64,
    /// Forward speed U (m/s).
    pub speed: f64,
    /// Operating point St*.
    pub st_star: f64,
    /// Upper Strouhal limit St_max.
    pub st_max: f64,
    /// Upper tip-travel limit A_max (m).
    pub a_max: f64,
    /// Upper peak tip acceleration `2 pi^2 f^2 A` (m/s^2) (`f64::INFINITY`: none).
    pub tip_acceleration_max: f64,
}

/// The foil pair as flown: coefficients, frequency, phases and limits.
#[derive(Clone, Debug, PartialEq)]
pub struct FoilPair {
    model: FoilCoefficientModel,
    omega: f64,
    phases: [f64; 2],
    speed: f64,
    st_star: f64,
    st_max: f64,
    a_max: f64,
}

/// Peak tip acceleration (m/s^2) of a sinusoidal stroke of travel `a` (m, peak to peak)
/// at `f` (Hz): `(2 pi f)^2 A / 2`.
pub(crate) fn tip_acceleration(f: f64, a: f64) -> f64 {
    2.0 * PI * PI * f * f * a
}

/// The largest tip travel (m) at `f` (Hz) whose peak acceleration stays within `acc` (m/s^2).
pub(crate) fn travel_for_acceleration(f: f64, acc: f64) -> f64 {
    acc / (2.0 * PI * PI * f * f)
}

/// The slowest flapping accepted (Hz): the discrete pitch model (Eq. 21-38) needs the
/// flap period well inside a run, and `exp(A_p T_p)` overflows long before 1/f = 1e308 s.
pub const MIN_FREQUENCY_HZ: f64 = 0.01;
/// The fastest flapping accepted (Hz): no flapping drive reaches 100 Hz (fish tails beat
/// at 1-20 Hz), and each cycle is an integration event.
pub const MAX_FREQUENCY_HZ: f64 = 100.0;
/// The largest Strouhal number accepted: swimming animals flap at 0.2-0.4 (Triantafyllou
/// et al. 1993); 2 leaves a wide margin.
pub const MAX_ST: f64 = 2.0;

fn st_star_ok(st: f64) -> bool {
    st > 0.0 && st <= MAX_ST
}

impl FoilPair {
    /// Validates the settings against each other and the coefficient model.
    pub fn new(model: FoilCoefficientModel, s: FoilSettings) -> Result<Self, ParamError> {
        let positive = |field: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(ParamError::new(field, format!("must be positive and finite, got {v}")))
            }
        };
        let f = positive("frequency_hz", s.frequency_hz)?;
        if !(MIN_FREQUENCY_HZ..=MAX_FREQUENCY_HZ).contains(&f) {
            let problem = format!(
                "{} Hz is outside the plausible range [{MIN_FREQUENCY_HZ}, {MAX_FREQUENCY_HZ}] Hz (a flap period from 10 ms to 100 s)",
                crate::config::number(f)
            );
            return Err(ParamError::new("frequency_hz", problem));
        }
        if !(st_star_ok(s.st_star)) {
            let problem = format!("{} is outside the plausible range (0, {MAX_ST}]", s.st_star);
            return Err(ParamError::new("st_star", problem));
        }
        let st_max = positive("st_max", s.st_max)?;
        let a_travel = positive("a_max_m", s.a_max)?;
        if !(s.tip_acceleration_max > 0.0) {
            let problem = format!("must be positive, got {}", s.tip_acceleration_max);
            return Err(ParamError::new("tip_acceleration_max", problem));
        }
        // Eq. (38) sets A = U St / f; the drive's tip-acceleration limit caps it at f.
        let a_max = a_travel.min(travel_for_acceleration(f, s.tip_acceleration_max));
        let st_star = positive("st_star", s.st_star)?;
        let speed = positive("speed", s.speed)?;
        if !s.phase.is_finite() {
            return Err(ParamError::new("phase_deg", format!("must be finite, got {}", s.phase)));
        }
        if st_star > st_max {
            return Err(ParamError::new("st_star", format!("must not exceed st_max = {st_max}")));
        }
        let pair = Self {
            model,
            omega: 2.0 * PI * f,
            phases: Self::phases_for(s.mode, s.phase),
            speed,
            st_star,
            st_max,
            a_max,
        };
        if pair.tip_travel(st_star) > a_travel {
            let problem = format!("the operating point needs A* = {:.4} m", pair.tip_travel(st_star));
            return Err(ParamError::new("a_max_m", problem));
        }
        if pair.tip_travel(st_star) > a_max {
            let problem = format!(
                "the operating point needs A* = {:.4} m at {} Hz, a tip acceleration of {:.1} m/s^2, above the drive's tip_acceleration_max of {} m/s^2",
                pair.tip_travel(st_star),
                crate::config::number(f),
                tip_acceleration(f, pair.tip_travel(st_star)),
                crate::config::number(s.tip_acceleration_max)
            );
            return Err(ParamError::new("st_star", problem));
        }
        if let FoilCoefficientModel::Tabulated(t) = &pair.model {
            let (lo, hi) = t.range();
            if st_max > hi || lo > 0.0 {
                let problem = format!(
                    "the foil table covers St {}..{}; it must cover 0..st_max = {}",
                    crate::config::number(lo),
                    crate::config::number(hi),
                    crate::config::number(st_max)
                );
                return Err(ParamError::new("st_max", problem));
            }
        }
        Ok(pair)
    }

    /// Phases for a mode with alpha_1 = `alpha1`.
    pub(crate) fn phases_for(mode: FlapMode, alpha1: f64) -> [f64; 2] {
        match mode {
            FlapMode::Clapping => [alpha1, alpha1 + PI],
            FlapMode::Waving => [alpha1, alpha1],
        }
    }

    /// The coefficient model.
    pub fn model(&self) -> &FoilCoefficientModel {
        &self.model
    }
    /// omega_f (rad/s).
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// alpha_1, alpha_2 (rad).
    pub fn phases(&self) -> [f64; 2] {
        self.phases
    }
    /// The operating point St*.
    pub fn st_star(&self) -> f64 {
        self.st_star
    }
    /// St_max.
    pub fn st_max(&self) -> f64 {
        self.st_max
    }
    /// A_max (m): the smaller of the travel limit and the travel the tip-acceleration limit allows at f.
    pub fn a_max(&self) -> f64 {
        self.a_max
    }

    /// Flapping frequency f (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.omega / (2.0 * PI)
    }

    /// Cycle period T_p = 2 pi / omega_f (s).
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// Tip travel for a Strouhal number, Eq. (38): `A = U St / f` (m).
    pub fn tip_travel(&self, st: f64) -> f64 {
        self.speed * st / self.frequency_hz()
    }

    /// Strouhal number of a tip travel, Eq. (4).
    pub fn strouhal(&self, tip_travel: f64) -> f64 {
        self.frequency_hz() * tip_travel / self.speed
    }

    /// Clips a requested St to `[0, St_max]` and to the tip-travel limit; returns (St, A, clipped).
    pub fn limit(&self, st: f64) -> (f64, f64, bool) {
        let st_cap = self.st_max.min(self.strouhal(self.a_max));
        let clipped_st = st.clamp(0.0, st_cap);
        (clipped_st, self.tip_travel(clipped_st), clipped_st != st)
    }

    /// Net normal force f_p (N) and moment m_p (N m) at time `t` for Strouhal numbers `st`.
    pub fn forces(&self, t: f64, st: [f64; 2]) -> (f64, f64) {
        let f = self.forcing(t, st);
        (f.force, f.moment)
    }

    /// f_p, m_p and their cycle means at time `t` for Strouhal numbers `st` (Eq. 3).
    pub fn forcing(&self, t: f64, st: [f64; 2]) -> FoilForcing {
        let mut out = FoilForcing::default();
        for (i, &s) in st.iter().enumerate() {
            let c = self.model.terms(i, s);
            let cos = (self.omega * t + self.phases[i]).cos();
            out.force += c.f0 + c.f1 * cos;
            out.moment += c.m0 + c.m1 * cos;
            out.mean_force += c.f0;
            out.mean_moment += c.m0;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_flown_at_another_speed_is_warned_naming_both() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/physical.toml");
        let mut v = crate::vehicle::VehicleParams::load(&path).unwrap();
        assert_eq!(table_speed_warning(&v), None, "the table's own speed");
        v.reference.speed.value = 3.7;
        assert_eq!(table_speed_warning(&v), None, "within 5 %");
        v.reference.speed.value = 2.0;
        let w = table_speed_warning(&v).unwrap();
        assert!(w.contains("3.6 m/s") && w.contains("U = 2 m/s") && w.contains("physical_foils.csv"), "{w}");
        v.foils.as_mut().unwrap().measured_at_speed = None;
        assert_eq!(table_speed_warning(&v), None, "a table without its speed says nothing");
    }

    #[test]
    fn quasi_steady_slopes_match_differences_and_are_nonzero_at_the_operating_point() {
        let q = QuasiSteady { q_s: 10.0, incidence: [0.17, -0.17], x_f: -0.64 };
        let m = FoilCoefficientModel::QuasiSteady(q);
        let (st, h) = (0.25, 1e-6);
        for foil in 0..2 {
            let (a, b) = (m.terms(foil, st - h), m.terms(foil, st + h));
            let d = m.slopes(foil, st);
            assert!(((b.f0 - a.f0) / (2.0 * h) - d.f0).abs() < 1e-6);
            assert!(((b.m1 - a.m1) / (2.0 * h) - d.m1).abs() < 1e-6);
            assert!(d.f0.abs() > 1.0);
        }
        assert!(m.slopes(0, st).m0 * m.slopes(1, st).m0 < 0.0, "the two foils pitch opposite ways");
    }

    #[test]
    fn clapping_cancels_the_fundamental_of_equal_foils() {
        let q = QuasiSteady { q_s: 10.0, incidence: [0.17, -0.17], x_f: -0.64 };
        let settings = FoilSettings {
            frequency_hz: 5.0,
            mode: FlapMode::Clapping,
            phase: 0.0,
            speed: 3.6,
            st_star: 0.25,
            st_max: 0.5,
            a_max: 0.5,
            tip_acceleration_max: f64::INFINITY,
        };
        let pair = FoilPair::new(FoilCoefficientModel::QuasiSteady(q), settings).unwrap();
        let bad = FoilPair::new(pair.model().clone(), FoilSettings { st_star: 0.6, ..settings });
        assert_eq!(bad.unwrap_err().field, "st_star");
        for t in [0.0, 0.013, 0.07] {
            let (f, m) = pair.forces(t, [0.3, 0.3]);
            assert!(f.abs() < 1e-12 && m.abs() < 1e-12);
        }
        assert!((pair.strouhal(pair.tip_travel(0.3)) - 0.3).abs() < 1e-15);
        let (st, _, clipped) = pair.limit(0.9);
        assert!(clipped && st == 0.5);
        assert!(pair.limit(-0.1).2);
    }

    #[test]
    fn the_tip_acceleration_limit_caps_the_travel_at_the_frequency() {
        // 12 Hz and 0.15 m: (2 pi 12)^2 0.075 = 426 m/s^2, 43 g.
        assert!((tip_acceleration(12.0, 0.15) - 426.4).abs() < 0.1, "{}", tip_acceleration(12.0, 0.15));
        // 150 m/s^2 at 10 Hz allows 150 / (2 pi^2 100) = 0.0760 m, St 0.211 at 3.6 m/s.
        assert!((travel_for_acceleration(10.0, 150.0) - 0.075991).abs() < 1e-6);
        let q = QuasiSteady { q_s: 10.0, incidence: [0.17, -0.17], x_f: -0.64 };
        let s = FoilSettings {
            frequency_hz: 10.0,
            mode: FlapMode::Clapping,
            phase: 0.0,
            speed: 3.6,
            st_star: 0.11,
            st_max: 0.5,
            a_max: 0.15,
            tip_acceleration_max: 150.0,
        };
        let pair = FoilPair::new(FoilCoefficientModel::QuasiSteady(q), s).unwrap();
        assert!((pair.a_max() - 0.075991).abs() < 1e-6);
        let (st, a, clipped) = pair.limit(0.4);
        assert!(clipped && (st - 0.21109).abs() < 1e-4 && (tip_acceleration(10.0, a) - 150.0).abs() < 1e-9);
        // An operating point above it is refused, naming st_star.
        let bad = FoilPair::new(pair.model().clone(), FoilSettings { st_star: 0.25, ..s }).unwrap_err();
        assert_eq!(bad.field, "st_star");
        assert!(bad.problem.contains("tip_acceleration_max"), "{}", bad.problem);
        let zero = FoilPair::new(pair.model().clone(), FoilSettings { tip_acceleration_max: 0.0, ..s });
        assert_eq!(zero.unwrap_err().field, "tip_acceleration_max");
    }
}
