//! The checks of a vehicle file: every parameter's unit, its plausible range (absolute, or
//! relative to the body's length), and the consistency of the whole (Eq. 1's mass matrix
//! positive, one camber and one crossflow description). Split from `params.rs`, which holds
//! the schema.

use super::params::*;
use crate::config::ConfigError;
use std::path::Path;

/// The rated depth of a vehicle file that gives none (m): the paper's 1.3 m, 9.4 kg body is
/// of the size of the smallest survey AUVs, which are rated to 100 m (REMUS 100, Hydroid).
pub const DEFAULT_RATED_DEPTH_M: f64 = 100.0;

/// The plausible range of each parameter, `(field, low, high, why)`; `low` and `high`
/// are inclusive. Fields whose range scales with the body (positions, breadths, areas)
/// are checked against the length in [`VehicleParams::validate`].
pub const PLAUSIBLE: &[(&str, f64, f64, &str)] = &[
    ("reference.length", 0.1, 100.0, "a 10 cm model to a large submarine"),
    ("reference.speed", 0.01, 30.0, "drifting to about 60 knots"),
    ("reference.density", 950.0, 1100.0, "fresh water to dense brine; sea water is 1020-1030"),
    ("reference.gravity", 9.7, 9.9, "Earth's surface gravity, 9.78-9.83"),
    ("mass.mass", 1e-6, 2.0, "a body inside a cube of side L weighs at most 2 (by 1/2 rho L^3)"),
    ("mass.iy", 1e-9, 1.0, "mass at most 2 at most L/2 from the centre"),
    ("hydrodynamics.z_wdot", -2.0, 2.0, "added mass is of the order of the displaced mass (at most 2)"),
    ("hydrodynamics.z_qdot", -2.0, 2.0, "as Z_wdot'"),
    ("hydrodynamics.z_w", -10.0, 10.0, "ten times a low-aspect-ratio lifting body's"),
    ("hydrodynamics.z_q", -10.0, 10.0, "as Z_w'"),
    ("hydrodynamics.m_wdot", -2.0, 2.0, "as Z_wdot'"),
    ("hydrodynamics.m_qdot", -1.0, 1.0, "added inertia is of the order of the inertia (at most 1)"),
    ("hydrodynamics.m_w", -10.0, 10.0, "as Z_w'"),
    ("hydrodynamics.m_q", -10.0, 10.0, "as Z_w'"),
    ("camber.z_delta", -100.0, 100.0, "the paper's 0.34, with a wide margin for the camber scale"),
    ("camber.m_delta", -100.0, 100.0, "as Z_delta'"),
    ("camber.camber_ref", 1e-6, 1e6, "the paper's calibrated 885 m, with a wide margin"),
    ("camber.fin.count", 1.0, 16.0, "a handful of fins"),
    ("crossflow.cd", 0.0, 2.0, "a flat plate broadside has C_D 2 (Hoerner 1965)"),
    ("foils.incidence", -std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, "at most a right angle"),
    ("foils.measured_at_speed", 0.01, 30.0, "as reference.speed"),
    ("foils.st_max", 1e-3, 2.0, "swimming animals flap at St 0.2-0.4 (Triantafyllou et al. 1993)"),
    ("foils.frequency_max", 1e-3, 100.0, "a flapping drive above 100 Hz is no foil"),
    ("foils.tip_acceleration_max", 1e-3, 1e4, "about 1000 g; flapping drives reach tens of g"),
    ("actuators.camber.rate_max", 1e-9, 100.0, "a fin that cambers in well under a millisecond"),
    ("actuators.camber.lag", 1e-6, 100.0, "a servo between a microsecond and minutes"),
    ("limits.rated_depth", 0.1, 11_000.0, "the deepest ocean, the Challenger Deep, is 10.9 km"),
];

/// The body-relative ranges: `(field, multiple of L)`; the absolute value may be at most
/// that multiple of the length (positive fields also above zero).
const PER_LENGTH: &[(&str, f64)] = &[
    ("mass.x_gb", 0.5),
    ("mass.z_gb", 0.5),
    ("camber.fin.chord", 1.0),
    ("camber.fin.span", 1.0),
    ("camber.fin.x_position", 0.5),
    ("crossflow.breadth", 1.0),
    ("foils.x_position", 1.0),
    ("foils.a_max", 1.0),
    ("foils.chord", 1.0),
    ("foils.span", 1.0),
    ("actuators.camber.max", 1.0),
];

impl VehicleParams {
    /// Every scalar field as `(dotted name, param, expected unit)`.
    fn fields(&self) -> Vec<(&'static str, &Param, &'static str)> {
        let r = &self.reference;
        let m = &self.mass;
        let h = &self.hydrodynamics;
        let c = &self.camber;
        let mut out = vec![
            ("reference.length", &r.length, "m"),
            ("reference.speed", &r.speed, "m/s"),
            ("reference.density", &r.density, "kg/m^3"),
            ("reference.gravity", &r.gravity, "m/s^2"),
            ("mass.mass", &m.mass, "-"),
            ("mass.iy", &m.iy, "-"),
            ("mass.x_gb", &m.x_gb, "m"),
            ("mass.z_gb", &m.z_gb, "m"),
            ("hydrodynamics.z_wdot", &h.z_wdot, "-"),
            ("hydrodynamics.z_qdot", &h.z_qdot, "-"),
            ("hydrodynamics.z_w", &h.z_w, "-"),
            ("hydrodynamics.z_q", &h.z_q, "-"),
            ("hydrodynamics.m_wdot", &h.m_wdot, "-"),
            ("hydrodynamics.m_qdot", &h.m_qdot, "-"),
            ("hydrodynamics.m_w", &h.m_w, "-"),
            ("hydrodynamics.m_q", &h.m_q, "-"),
            ("crossflow.cd", &self.crossflow.cd, "-"),
            ("limits.theta_max", &self.limits.theta_max, "rad"),
        ];
        if let Some(d) = &self.limits.rated_depth {
            out.push(("limits.rated_depth", d, "m"));
        }
        for (name, p, unit) in [
            ("camber.z_delta", &c.z_delta, "-"),
            ("camber.m_delta", &c.m_delta, "-"),
            ("camber.camber_ref", &c.camber_ref, "m"),
        ] {
            if let Some(p) = p {
                out.push((name, p, unit));
            }
        }
        if let Some(f) = &c.fin {
            out.push(("camber.fin.count", &f.count, "-"));
            out.push(("camber.fin.chord", &f.chord, "m"));
            out.push(("camber.fin.span", &f.span, "m"));
            out.push(("camber.fin.x_position", &f.x_position, "m"));
        }
        if let Some(b) = &self.crossflow.breadth {
            out.push(("crossflow.breadth", b, "m"));
        }
        if let Some(f) = &self.foils {
            out.push(("foils.x_position", &f.x_position, "m"));
            if let Some(a) = &f.area {
                out.push(("foils.area", a, "m^2"));
            }
            if let Some(b) = &f.incidence {
                out.push(("foils.incidence", b, "rad"));
            }
            for (name, p, unit) in [
                ("foils.measured_at_speed", &f.measured_at_speed, "m/s"),
                ("foils.st_max", &f.st_max, "-"),
                ("foils.a_max", &f.a_max, "m"),
                ("foils.frequency_max", &f.frequency_max, "Hz"),
                ("foils.tip_acceleration_max", &f.tip_acceleration_max, "m/s^2"),
                ("foils.chord", &f.chord, "m"),
                ("foils.span", &f.span, "m"),
            ] {
                if let Some(p) = p {
                    out.push((name, p, unit));
                }
            }
        }
        if let Some(s) = &self.sensors {
            out.extend(s.fields());
        }
        let c = &self.actuators.camber;
        for (name, p, unit) in [
            ("actuators.camber.max", &c.max, "m"),
            ("actuators.camber.rate_max", &c.rate_max, "m/s"),
            ("actuators.camber.lag", &c.lag, "s"),
        ] {
            if let Some(p) = p {
                out.push((name, p, unit));
            }
        }
        out
    }

    /// The rated depth (m).
    pub fn rated_depth(&self) -> f64 {
        self.limits.rated_depth.as_ref().map_or(DEFAULT_RATED_DEPTH_M, |p| p.value)
    }

    /// Refuses a value outside its plausible range ([`PLAUSIBLE`], [`PER_LENGTH`], [`MAX_STATIONS`]),
    /// giving the range and why; runs after the finiteness and unit checks.
    fn plausible(&self, file: &Path) -> Result<(), ConfigError> {
        let fields = self.fields();
        for &(name, low, high, why) in PLAUSIBLE {
            if let Some((_, p, unit)) = fields.iter().find(|(n, _, _)| *n == name) {
                if !(low..=high).contains(&p.value) {
                    return Err(ConfigError::invalid(
                        file,
                        name,
                        format!(
                            "{v}{u} is outside the plausible range [{}, {}]{u} ({why})",
                            crate::config::number(low),
                            crate::config::number(high),
                            v = crate::config::number(p.value),
                            u = if *unit == "-" { String::new() } else { format!(" {unit}") },
                        ),
                    ));
                }
            }
        }
        let l = self.reference.length.value;
        for &(name, k) in PER_LENGTH {
            if let Some((_, p, _)) = fields.iter().find(|(n, _, _)| *n == name) {
                if !(p.value.abs() <= k * l) {
                    return Err(ConfigError::invalid(
                        file,
                        name,
                        format!(
                            "{} m is outside the plausible range [-{k} L, {k} L] with L = {l} m",
                            crate::config::number(p.value)
                        ),
                    ));
                }
            }
        }
        if let Some(a) = self.foils.as_ref().and_then(|f| f.area.as_ref()) {
            if !(a.value <= l * l) {
                return Err(ConfigError::invalid(
                    file,
                    "foils.area",
                    format!(
                        "{} m^2 is outside the plausible range (0, L^2] with L = {l} m",
                        crate::config::number(a.value)
                    ),
                ));
            }
        }
        if let Some(s) = &self.crossflow.stations {
            if s.x.len() > MAX_STATIONS {
                return Err(ConfigError::invalid(
                    file,
                    "crossflow.stations",
                    format!(
                        "{} stations, above the limit of {MAX_STATIONS} (each is integrated at every step)",
                        s.x.len()
                    ),
                ));
            }
            for (name, v, k) in s.x.iter().map(|&x| ("x", x, 1.0)).chain(s.b.iter().map(|&b| ("b", b, 1.0))) {
                if !(v.is_finite() && v.abs() <= k * l) {
                    return Err(ConfigError::invalid(
                        file,
                        format!("crossflow.stations.{name}"),
                        format!("{} m is outside the plausible range [-L, L] with L = {l} m", crate::config::number(v)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The `[sensors]` table's own checks, after its units and finiteness (in [`Self::fields`]):
    /// a named suite, noise figures non-negative, rates in (0, 10000] Hz
    /// ([`crate::sensors::SuiteSpec::check`]), and the depth port on the body.
    fn validate_sensors(&self, s: &SensorsParams, file: &Path) -> Result<(), ConfigError> {
        if s.suite.trim().is_empty() {
            return Err(ConfigError::invalid(file, "sensors.suite", "must name the suite"));
        }
        s.spec().check().map_err(|e| ConfigError::invalid(file, format!("sensors.{}", e.field), e.problem))?;
        let (x, l) = (s.depth.x_position_m.value, self.reference.length.value);
        if !(x.abs() <= 0.5 * l) {
            return Err(ConfigError::invalid(
                file,
                "sensors.depth.x_position_m",
                format!("{} m is off the body, outside [-L/2, L/2] with L = {l} m", crate::config::number(x)),
            ));
        }
        Ok(())
    }

    /// Checks units, finiteness and physical ranges; errors name the field.
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        for (name, p, unit) in self.fields() {
            if !p.value.is_finite() {
                return Err(ConfigError::invalid(file, name, format!("value {} is not finite", p.value)));
            }
            if p.unit != unit {
                return Err(ConfigError::invalid(file, name, format!("unit must be \"{unit}\", got \"{}\"", p.unit)));
            }
        }
        let positive = [
            ("reference.length", self.reference.length.value),
            ("reference.speed", self.reference.speed.value),
            ("reference.density", self.reference.density.value),
            ("reference.gravity", self.reference.gravity.value),
            ("mass.mass", self.mass.mass.value),
            ("mass.iy", self.mass.iy.value),
        ];
        for (name, v) in positive {
            if v <= 0.0 {
                return Err(ConfigError::invalid(file, name, format!("must be positive, got {v}")));
            }
        }
        self.plausible(file)?;
        if self.crossflow.cd.value < 0.0 {
            return Err(ConfigError::invalid(file, "crossflow.cd", "must not be negative"));
        }
        let tm = self.limits.theta_max.value;
        if tm <= 0.0 || tm >= std::f64::consts::FRAC_PI_2 {
            return Err(ConfigError::invalid(file, "limits.theta_max", format!("must lie in (0, pi/2), got {tm}")));
        }
        match (&self.crossflow.breadth, &self.crossflow.stations) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::invalid(file, "crossflow", "give `breadth` or `stations`, not both"))
            }
            (None, None) => {
                return Err(ConfigError::invalid(file, "crossflow", "missing field `breadth` (or `stations`)"))
            }
            (Some(b), None) if b.value < 0.0 => {
                return Err(ConfigError::invalid(file, "crossflow.breadth", "must not be negative"))
            }
            (None, Some(s)) => {
                if s.unit != "m" {
                    return Err(ConfigError::invalid(file, "crossflow.stations.unit", "must be \"m\""));
                }
                if s.x.len() != s.b.len() {
                    return Err(ConfigError::invalid(file, "crossflow.stations", "`x` and `b` differ in length"));
                }
                let pts: Vec<_> = s.x.iter().copied().zip(s.b.iter().copied()).collect();
                crate::vehicle::BreadthProfile::from_stations(&pts)
                    .map_err(|e| ConfigError::invalid(file, "crossflow.stations", e.to_string()))?;
            }
            _ => {}
        }
        if let Some(f) = &self.foils {
            for (name, p) in [("foils.chord", &f.chord), ("foils.span", &f.span)] {
                match p {
                    Some(p) if !(p.value > 0.0) => {
                        return Err(ConfigError::invalid(file, name, format!("must be positive, got {}", p.value)))
                    }
                    None if f.chord.is_some() || f.span.is_some() => {
                        return Err(ConfigError::invalid(
                            file,
                            name,
                            "missing: give both `chord` and `span`, or neither",
                        ))
                    }
                    _ => {}
                }
            }
            match f.model {
                FoilModelKind::QuasiSteady => {
                    match &f.area {
                        Some(a) if a.value > 0.0 => {}
                        Some(_) => return Err(ConfigError::invalid(file, "foils.area", "must be positive")),
                        None => {
                            return Err(ConfigError::invalid(
                                file,
                                "foils.area",
                                "missing: the quasi-steady model needs it",
                            ))
                        }
                    }
                    if f.incidence.is_none() {
                        return Err(ConfigError::invalid(
                            file,
                            "foils.incidence",
                            "missing: the quasi-steady model needs it",
                        ));
                    }
                }
                FoilModelKind::Tabulated if f.table.is_none() => {
                    return Err(ConfigError::invalid(
                        file,
                        "foils.table",
                        "missing: the tabulated model needs a CSV file",
                    ))
                }
                FoilModelKind::Tabulated => {}
            }
        }
        let c = &self.camber;
        match (&c.fin, &c.z_delta, &c.camber_ref) {
            (Some(f), None, None) if c.m_delta.is_none() => {
                for (name, v) in [
                    ("camber.fin.count", f.count.value),
                    ("camber.fin.chord", f.chord.value),
                    ("camber.fin.span", f.span.value),
                ] {
                    if !(v > 0.0) {
                        return Err(ConfigError::invalid(file, name, format!("must be positive, got {v}")));
                    }
                }
            }
            (Some(_), _, _) => {
                return Err(ConfigError::invalid(
                    file,
                    "camber",
                    "give either `fin` (a planform) or `z_delta`, `m_delta` and `camber_ref`, not both",
                ))
            }
            (None, Some(_), Some(r)) => {
                if !(r.value > 0.0) {
                    return Err(ConfigError::invalid(
                        file,
                        "camber.camber_ref",
                        format!("must be positive, got {}", r.value),
                    ));
                }
            }
            (None, _, _) => {
                return Err(ConfigError::invalid(
                    file,
                    "camber",
                    "missing: give `z_delta` and `camber_ref` (and optionally `m_delta`), or a `fin` planform",
                ))
            }
        }
        for (name, p, _) in self.fields() {
            if (name.starts_with("actuators.") || name.ends_with("_max")) && !(p.value > 0.0) {
                return Err(ConfigError::invalid(file, name, format!("a limit must be positive, got {}", p.value)));
            }
        }
        let c = &self.actuators.camber;
        if c.rate_max.is_some() && c.lag.is_none() {
            return Err(ConfigError::invalid(
                file,
                "actuators.camber.rate_max",
                "a rate limit needs a servo time constant `lag`",
            ));
        }
        if let Some(s) = &self.sensors {
            self.validate_sensors(s, file)?;
        }
        let m_eff = self.mass.mass.value - self.hydrodynamics.z_wdot.value;
        let j_eff = self.mass.iy.value - self.hydrodynamics.m_qdot.value;
        if m_eff <= 0.0 || j_eff <= 0.0 {
            return Err(ConfigError::invalid(
                file,
                "hydrodynamics",
                "mass + added mass (m' - Z_wdot') and inertia + added inertia (I_y' - M_qdot') must be positive",
            ));
        }
        Ok(())
    }
}
