//! `diveplane run`: one scenario into a folder (timeseries.csv, summary.json, cycles.csv,
//! the figure), its summary printed; also the per-scenario writing that `paper` reuses.

use super::load_scenario;
use crate::outdir::OutputDir;
use crate::render;
use anyhow::Result;
use diveplane::output;
use diveplane::scenario::{Scenario, Summary};
use std::collections::BTreeMap;
use std::path::Path;

/// The overrides as recorded in summary.json (the last value of a key wins, as when applied).
fn override_map(overrides: &[(String, String)]) -> BTreeMap<String, String> {
    overrides.iter().cloned().collect()
}

/// summary.json: the run's [`Summary`], plus an `overrides` object when `--set` was used
/// (without overrides the bytes are exactly the Summary's).
fn summary_json(summary: &Summary, overrides: &[(String, String)]) -> Result<Vec<u8>> {
    #[derive(serde::Serialize)]
    struct WithOverrides<'a> {
        #[serde(flatten)]
        summary: &'a Summary,
        overrides: BTreeMap<String, String>,
    }
    if overrides.is_empty() {
        return Ok(serde_json::to_vec_pretty(summary)?);
    }
    Ok(serde_json::to_vec_pretty(&WithOverrides { summary, overrides: override_map(overrides) })?)
}

/// The figure title, from the values actually run (not the free-text description): the
/// scenario's name, the command, the depth law's main gains, the vehicle, the wave and the
/// camber limit, and any overrides.
fn figure_title(scenario: &Scenario, overrides: &[(String, String)]) -> String {
    use diveplane::control::{AdaptiveSliding, CommandGenerator, DorsalOnlyController};
    let l = &scenario.closed_loop;
    // Values as the file gives them: shortest round-trip form.
    // Four significant digits: a computed gain (mu = 1/62) printed as 0.016129 said nothing more.
    let short = output::panels::short_number;
    let mut facts = vec![match *l.command() {
        CommandGenerator::FourthOrder { lambda, target_depth, .. } => {
            format!("lambda_c = {}, z* = {} m", short(lambda), short(target_depth))
        }
        CommandGenerator::SecondOrder { zeta, omega, target_depth, .. } => {
            format!("zeta_r = {}, omega_r = {} rad/s, z* = {} m", short(zeta), short(omega), short(target_depth))
        }
    }];
    let law = l.depth_law();
    facts.push(if let Some(c) = law.downcast_ref::<DorsalOnlyController>() {
        let g = c.gains();
        format!("Eq. 56, k1 = {}, k2 = {}", short(g.k1), short(g.k2))
    } else if let Some(c) = law.downcast_ref::<AdaptiveSliding>() {
        let g = c.gains();
        format!("Eq. 13, mu = {}, lambda = {}", short(g.mu), short(g.lambda))
    } else {
        format!("baseline {}", diveplane::control::DepthLaw::name(law))
    });
    if let Some(f) = l.foils() {
        facts.push(format!("foils {} Hz, St* = {}", short(f.frequency_hz()), short(f.st_star())));
    }
    facts.push(format!("vehicle {}", scenario.nominal.name));
    if let Some(plant) = plant_description(&scenario.file.plant.scale) {
        facts.push(plant);
    }
    if l.disturbance().is_some() {
        facts.push(diveplane::disturbance::Disturbance::describe(l.disturbance()));
    }
    let max = l.camber_actuator().max();
    if max.is_finite() {
        facts.push(format!("camber <= {} mm", short(max * 1e3)));
    }
    let mut title = format!("{}: {}", scenario.file.name, facts.join(", "));
    if !overrides.is_empty() {
        let set: Vec<String> = override_map(overrides).iter().map(|(k, v)| format!("{k} = {v}")).collect();
        title += &format!(" [set {}]", set.join(", "));
    }
    title
}

/// The simulated plant's change from the nominal model, for the title: "plant +25 %" when
/// every listed coefficient is scaled by one factor, else each factor; None when nominal.
fn plant_description(scale: &BTreeMap<String, f64>) -> Option<String> {
    let factors: Vec<f64> = scale.values().copied().filter(|&f| f != 1.0).collect();
    let first = *factors.first()?;
    if factors.iter().all(|&f| f == first) {
        let pct = (first - 1.0) * 100.0;
        return Some(format!("plant {}{} %", if pct > 0.0 { "+" } else { "" }, output::panels::short_number(pct)));
    }
    let each: Vec<String> = scale
        .iter()
        .filter(|(_, &f)| f != 1.0)
        .map(|(k, f)| format!("{k} x{}", output::panels::short_number(*f)))
        .collect();
    Some(format!("plant {}", each.join(", ")))
}

/// The limits a run's figure draws, from the loop as run.
fn figure_limits(scenario: &Scenario) -> output::panels::FigureLimits {
    let l = &scenario.closed_loop;
    output::panels::FigureLimits {
        camber_m: l.camber_actuator().max(),
        st_max: l.foils().map_or(f64::INFINITY, |f| f.st_max()),
        // A = U St / f: St_max bounds the travel too, and is the tighter limit on the paper
        // vehicle (0.18 m against A_max = 0.4 m), where the traces flatten.
        a_max_m: l.foils().map_or(f64::INFINITY, |f| {
            f.a_max().min(f.st_max() * scenario.nominal.reference.speed.value / f.frequency_hz())
        }),
        paper_camber_unit: scenario.nominal.name == "paper",
    }
}

/// The title of `vehicle_computer.png`: the scenario, the control period, the sensors and
/// the estimator (as the summary names them), and any overrides.
fn vehicle_computer_title(scenario: &Scenario, overrides: &[(String, String)], setup: (f64, &str, &str)) -> String {
    let (period, sensors, estimator) = setup;
    let mut title = format!(
        "{}: vehicle computer, period T = {period} s, sensors {sensors}, estimator {estimator}",
        scenario.file.name
    );
    if !overrides.is_empty() {
        let set: Vec<String> = override_map(overrides).iter().map(|(k, v)| format!("{k} = {v}")).collect();
        title += &format!(" [set {}]", set.join(", "));
    }
    title
}

/// The vehicle computer's setup as the summary reports it, from the loop (for a run that
/// stopped early and has no summary).
fn vehicle_computer_setup(scenario: &Scenario) -> (f64, String, String) {
    let l = &scenario.closed_loop;
    (
        l.control_period().unwrap_or(f64::NAN),
        l.sensor_suite_name().unwrap_or("ideal").to_string(),
        l.estimator_name().unwrap_or_default().to_string(),
    )
}

/// Draws `vehicle_computer.png` and `.svg`: what the computer measured, estimated and
/// commanded per tick beside the truth (nothing for a run without ticks).
fn write_vehicle_computer_figure(
    dir: &Path,
    title: &str,
    ticks: &[diveplane::sim::sampled::TickRecord],
    samples: &[diveplane::sim::Sample],
    camber_limit_m: f64,
) -> std::result::Result<bool, String> {
    let panels = output::panels::vehicle_computer_panels(ticks, samples, camber_limit_m);
    if ticks.is_empty() || panels.is_empty() {
        return Ok(false);
    }
    render::write_figure(dir, "vehicle_computer", title, &panels).map(|()| true)
}

/// Writes `timeseries.csv`, `summary.json`, `cycles.csv` (foils active) and the figure into `dir`.
fn write_run(
    scenario: &Scenario,
    overrides: &[(String, String)],
    result: &diveplane::scenario::RunResult,
    dir: &Path,
) -> Result<()> {
    let target = scenario.target_depth();
    let csv = output::timeseries::to_csv(&result.samples, scenario.closed_loop.diagnostics(), target)?;
    let csv_path = dir.join("timeseries.csv");
    crate::outdir::write_atomic(&csv_path, &csv)?;
    let json = summary_json(&result.summary, overrides)?;
    let json_path = dir.join("summary.json");
    crate::outdir::write_atomic(&json_path, &json)?;
    if !result.cycles.is_empty() {
        let cycles_path = dir.join("cycles.csv");
        let text = output::timeseries::cycles_csv(&result.cycles, scenario.closed_loop.estimates())?;
        crate::outdir::write_atomic(&cycles_path, &text)?;
    }
    if !result.ticks.is_empty() {
        let ticks_path = dir.join("ticks.csv");
        let text = output::timeseries::ticks_csv(&result.ticks)?;
        crate::outdir::write_atomic(&ticks_path, &text)?;
    }
    let title = figure_title(scenario, overrides);
    let panels = output::panels::panels_with_limits(
        scenario.file.figure.layout,
        &result.samples,
        &result.cycles,
        &figure_limits(scenario),
    );
    render::write_figure(dir, "figure", &title, &panels).map_err(anyhow::Error::msg)?;
    if !result.ticks.is_empty() {
        let (period, sensors, estimator) = match &result.summary.vehicle_computer {
            Some(vc) => (vc.control_period_s, vc.sensors.clone(), vc.estimator.clone()),
            None => vehicle_computer_setup(scenario),
        };
        let title = vehicle_computer_title(scenario, overrides, (period, &sensors, &estimator));
        let limit = scenario.closed_loop.camber_actuator().max();
        write_vehicle_computer_figure(dir, &title, &result.ticks, &result.samples, limit)
            .map_err(anyhow::Error::msg)?;
    }
    Ok(())
}

/// Runs `scenario` and writes its folder into `dir` (named `shown` in messages). The outer
/// error is a failure to write; the inner one a run that stopped early, whose folder (the
/// partial samples and their figure, no summary.json) was written.
pub(crate) fn run_into(
    scenario: &Scenario,
    overrides: &[(String, String)],
    dir: &Path,
    shown: &Path,
) -> Result<std::result::Result<diveplane::scenario::RunResult, String>> {
    match scenario.run() {
        Ok(result) => {
            write_run(scenario, overrides, &result, dir)?;
            Ok(Ok(result))
        }
        Err(failure) => {
            let target = scenario.target_depth();
            let partial = dir.join("timeseries.partial.csv");
            let csv = output::timeseries::to_csv(&failure.partial, scenario.closed_loop.diagnostics(), target)?;
            crate::outdir::write_atomic(&partial, &csv)?;
            let stopped = failure.partial.last().map_or(0.0, |s| s.t);
            let title = format!("{} (stopped at t = {stopped:.2} s)", figure_title(scenario, overrides));
            let panels = output::panels::panels_with_limits(
                scenario.file.figure.layout,
                &failure.partial,
                &failure.cycles,
                &figure_limits(scenario),
            );
            let figure = if panels.is_empty() {
                String::new()
            } else {
                match render::write_figure(dir, "figure", &title, &panels) {
                    Ok(()) => " and figure.png".to_string(),
                    Err(e) => format!("; the partial figure could not be drawn: {e}"),
                }
            };
            let (period, sensors, estimator) = vehicle_computer_setup(scenario);
            let vc_title = format!(
                "{} (stopped at t = {stopped:.2} s)",
                vehicle_computer_title(scenario, overrides, (period, &sensors, &estimator))
            );
            let limit = scenario.closed_loop.camber_actuator().max();
            let vc = match write_vehicle_computer_figure(dir, &vc_title, &failure.ticks, &failure.partial, limit) {
                Ok(true) => format!(
                    "; the control ticks up to it are drawn in {}",
                    shown.join("vehicle_computer.png").display()
                ),
                Ok(false) => String::new(),
                Err(e) => format!("; the partial vehicle computer figure could not be drawn: {e}"),
            };
            Ok(Err(format!(
                "{}: {} (samples up to the failure are in {}{figure}{vc})",
                scenario.path.display(),
                failure.error,
                shown.join("timeseries.partial.csv").display()
            )))
        }
    }
}

/// Runs the scenario at `path` (with `--set` overrides) into `out`, replacing a non-empty
/// `out` only with `force`, and prints its summary.json.
pub fn command(path: &Path, out: &Path, force: bool, overrides: &[(String, String)]) -> Result<()> {
    let scenario = load_scenario(path, overrides)?;
    for w in &scenario.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    let dir = OutputDir::prepare(out, force)?;
    let outcome = run_into(&scenario, overrides, dir.path(), out)?;
    // A stopped run's folder replaces the old one too: it is this run's output.
    dir.commit()?;
    let result = outcome.map_err(anyhow::Error::msg)?;
    outln!("{}", String::from_utf8(summary_json(&result.summary, overrides)?)?);
    eprintln!("wrote {}", out.display());
    Ok(())
}
