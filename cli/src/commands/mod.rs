//! One module per subcommand, each with its entry point `command`; `load_scenario` is
//! shared by the commands that read a scenario file.

pub mod analyze;
pub mod calibrate;
pub mod compare;
pub mod export_autopilot;
pub mod export_fmu;
pub mod export_model;
pub mod paper;
pub mod run;
pub mod sweep;
pub mod sweep_merge;
pub mod time;
pub mod tune;

use anyhow::{bail, Result};
use diveplane::config::ConfigError;
use diveplane::scenario::Scenario;
use std::path::Path;

/// Loads a scenario with `--set` overrides. A vehicle file given as a scenario, and an
/// override the schema refuses, get an error that says so and names the key.
pub(crate) fn load_scenario(path: &Path, overrides: &[(String, String)]) -> Result<Scenario> {
    if let Ok(text) = std::fs::read_to_string(path) {
        if let Ok(serde_json::Value::Object(top)) = diveplane::config::parse_toml::<serde_json::Value>(path, &text) {
            let vehicle_like = top.get("reference").is_some_and(|v| v.is_object()) || top.contains_key("hydrodynamics");
            if vehicle_like && !top.contains_key("vehicle") {
                bail!(
                    "{}: this is a vehicle file, not a scenario (it has [reference] or [hydrodynamics]); a scenario names its vehicle with `vehicle = \"...\"` (e.g. scenarios/paper/fig3_nominal.toml), and `diveplane analyze {}` analyses a vehicle",
                    path.display(),
                    path.display()
                );
            }
        }
    }
    if overrides.is_empty() {
        return Ok(Scenario::load(path)?);
    }
    match Scenario::load_with_overrides(path, overrides) {
        Ok(s) => Ok(s),
        Err(e) => {
            // The file alone is bad: that is the error.
            Scenario::load(path)?;
            // Otherwise name the first override that the file does not accept on its own.
            for (key, value) in overrides {
                match Scenario::load_with_overrides(path, &[(key.clone(), value.clone())]) {
                    Ok(_) => {}
                    Err(ConfigError::Invalid { file, field, problem }) if field == "--set" || field == *key => {
                        let problem = problem.strip_prefix("--set: ").unwrap_or(&problem);
                        bail!("{}: --set {key}={value}: {problem}", file.display());
                    }
                    Err(one) => bail!("--set {key}={value}: {one}"),
                }
            }
            let keys: Vec<&str> = overrides.iter().map(|(k, _)| k.as_str()).collect();
            bail!("--set {} (together): {e}", keys.join(", "))
        }
    }
}
