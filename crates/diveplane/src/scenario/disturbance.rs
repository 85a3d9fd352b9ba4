//! The scenario file's disturbances: `[disturbance]` (one table with its `kind`) or
//! `[[disturbance]]` (several, composed), and the one-table shorthands `[waves]`
//! (`kind = "wave"`) and `[sea]` (`kind = "sea"`) that files have always used; the kinds
//! themselves are registered in `crate::disturbance`. Errors name the field as written:
//! `waves.decay_per_m`, `sea.hs_m`, `disturbance.vertical_m_s`, `disturbance[1].hs_m`.

use crate::config::ConfigError;
use crate::disturbance::{DisturbanceBuildError, DisturbanceSpec, Disturbances, SeaBody};
use crate::vehicle::VehicleParams;
use serde::de::{MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;

use super::ScenarioFile;

/// The `[disturbance]` table or the `[[disturbance]]` array, as written.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum DisturbanceList {
    /// One `[disturbance]` table.
    One(DisturbanceSpec),
    /// An array of `[[disturbance]]` tables.
    Many(Vec<DisturbanceSpec>),
}

impl<'de> Deserialize<'de> for DisturbanceList {
    // By hand rather than `untagged`, so that an error inside a table keeps its own message.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Tables;
        impl<'de> Visitor<'de> for Tables {
            type Value = DisturbanceList;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a [disturbance] table or an array of [[disturbance]] tables, each with a kind")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                DisturbanceSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(DisturbanceList::One)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut all = Vec::new();
                while let Some(s) = seq.next_element()? {
                    all.push(s);
                }
                Ok(DisturbanceList::Many(all))
            }
        }
        d.deserialize_any(Tables)
    }
}

/// The file's disturbances in order, each with the prefix its fields are named under.
pub(crate) fn entries(path: &Path, file: &ScenarioFile) -> Result<Vec<(String, DisturbanceSpec)>, ConfigError> {
    let mut out = Vec::new();
    if let Some(w) = &file.waves {
        out.push(("waves".to_string(), DisturbanceSpec::Wave(w.clone())));
    }
    if let Some(s) = &file.sea {
        if !out.is_empty() {
            return Err(ConfigError::invalid(
                path,
                "sea",
                "give [waves] (one wave) or [sea] (an irregular sea), not both",
            ));
        }
        out.push(("sea".to_string(), DisturbanceSpec::Sea(*s)));
    }
    match &file.disturbance {
        None => {}
        Some(_) if !out.is_empty() => {
            return Err(ConfigError::invalid(
                path,
                "disturbance",
                format!("give the disturbances in [disturbance] alone: [{}] is its one-table shorthand", out[0].0),
            ))
        }
        Some(DisturbanceList::One(d)) => out.push(("disturbance".to_string(), d.clone())),
        Some(DisturbanceList::Many(all)) => {
            out.extend(all.iter().enumerate().map(|(i, d)| (format!("disturbance[{i}]"), d.clone())))
        }
    }
    Ok(out)
}

/// The body the disturbances act on, from the nominal vehicle.
pub(crate) fn body(vehicle: &VehicleParams) -> SeaBody {
    let r = &vehicle.reference;
    let radius = vehicle.crossflow.breadth.as_ref().map_or(SeaBody::default().radius_m, |b| 0.5 * b.value);
    SeaBody { length_m: r.length.value, radius_m: radius, gravity_m_s2: r.gravity.value, speed_m_s: r.speed.value }
}

/// Checks and builds the file's disturbances (calm water when there are none).
pub(crate) fn build(path: &Path, file: &ScenarioFile, vehicle: &VehicleParams) -> Result<Disturbances, ConfigError> {
    let entries = entries(path, file)?;
    let specs: Vec<DisturbanceSpec> = entries.iter().map(|(_, s)| s.clone()).collect();
    Disturbances::build(&specs, &body(vehicle)).map_err(|(i, e)| {
        let prefix = &entries[i].0;
        match e {
            DisturbanceBuildError::Param(p) => {
                ConfigError::invalid(path, format!("{prefix}.{}", p.field), p.to_string())
            }
            DisturbanceBuildError::Composition(c) => {
                ConfigError::invalid(path, format!("{prefix}.{}", c.field), c.problem)
            }
        }
    })
}
