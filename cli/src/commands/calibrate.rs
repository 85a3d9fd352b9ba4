//! `diveplane calibrate`: the `camber_ref` that makes a scenario's peak camber equal a target.

use super::load_scenario;
use anyhow::{bail, Result};
use std::path::Path;

/// Prints the `camber_ref` (m) for which the scenario at `path` peaks at `target_mm` of camber.
pub fn command(path: &Path, target_mm: f64, overrides: &[(String, String)]) -> Result<()> {
    if !(target_mm > 0.0 && target_mm.is_finite()) {
        bail!("--target-camber-mm must be positive, got {target_mm}");
    }
    let scenario = load_scenario(path, overrides)?;
    let result = scenario.run().map_err(|f| anyhow::anyhow!("{}: {}", path.display(), f.error))?;
    let Some(current) = scenario.nominal.camber.camber_ref.as_ref().map(|r| r.value) else {
        bail!(
            "{}: the vehicle's camber comes from a fin planform; there is no camber_ref to calibrate",
            path.display()
        );
    };
    let peak_mm = result.summary.max_camber_mm;
    if !(peak_mm > 0.0 && peak_mm.is_finite()) {
        bail!("{}: the run's peak camber is {peak_mm} mm; there is nothing to scale", path.display());
    }
    let calibrated = current * target_mm / peak_mm;
    // The answer must be a camber_ref the vehicle file would accept.
    let (_, low, high, _) = diveplane::vehicle::PLAUSIBLE
        .iter()
        .find(|(name, ..)| *name == "camber.camber_ref")
        .copied()
        .unwrap_or(("", f64::MIN_POSITIVE, f64::MAX, ""));
    if !(low..=high).contains(&calibrated) {
        bail!(
            "--target-camber-mm {}: needs camber_ref = {} m, outside the plausible range [{}, {}] m (peak camber now {peak_mm:.6} mm)",
            diveplane::config::number(target_mm),
            diveplane::config::number(calibrated),
            diveplane::config::number(low),
            diveplane::config::number(high)
        );
    }
    outln!("peak camber with camber_ref = {current} m: {peak_mm:.6} mm");
    outln!("camber_ref for a {target_mm} mm peak: {calibrated:.6} m");
    outln!("implied Z_delta = {:.6} N per m of camber", scenario.plant_model().z_delta * current / calibrated);
    Ok(())
}
