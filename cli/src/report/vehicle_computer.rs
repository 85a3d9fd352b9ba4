//! The report's vehicle-computer section: which laws survive a fixed-rate loop on real
//! sensors, and at what fin demand (the survival table of `sweeps/vehicle_computer.toml`).

use crate::vehicle_study::{largest, median, Cell, Spec};
use diveplane::scenario::{Summary, VehicleComputerMetrics};
use std::fmt::Write as _;

fn vc(s: &Summary) -> Option<&VehicleComputerMetrics> {
    s.vehicle_computer.as_ref()
}

/// What a cell's runs say: survived, finished with a demand no fin gives, or lost.
fn verdict(c: &Cell, limit: f64) -> String {
    if !c.failures.is_empty() {
        // The message after the file name, whole words only, as one table cell.
        let why = c.failures[0].split_once(": ").map_or(c.failures[0].as_str(), |(_, rest)| rest);
        let why = super::cell(&super::clip(why, 120));
        return format!("lost ({} of {}: {why})", c.failures.len(), c.failures.len() + c.runs.len());
    }
    let limited = c.runs.iter().any(|s| s.actuators.as_ref().is_some_and(|a| a.camber_max_m.is_some()));
    match largest(c, |s| vc(s).map(|v| v.camber_command_peak_m)) {
        // A fin with a limit clips the demand; the run finished, so the law lived with it.
        Some(peak) if peak > limit && limited => {
            let past = median(c, |s| vc(s).map(|v| v.time_commanded_past_camber_limit_s)).unwrap_or(0.0);
            format!("survives, saturating (asks {:.0} mm, {past:.2} s past the limit)", peak * 1e3)
        }
        Some(peak) if peak > limit => format!("demand not physical ({:.0} mm > {:.0} mm)", peak * 1e3, limit * 1e3),
        Some(_) => "survives".into(),
        None => "-".into(),
    }
}

/// The survival table and what it shows.
pub(crate) fn render(out: &mut String, spec: &Spec, cells: &[Cell]) {
    if cells.is_empty() {
        return;
    }
    let limit = spec.physical_camber_limit_m;
    let _ = writeln!(out, "## On a vehicle computer: sampled control, real sensors, an estimator\n");
    let _ = writeln!(
        out,
        "Every law of `scenarios/vehicle_computer/` runs as a vehicle computer would run it: at 50 Hz with a zero-order hold, its own states (the Eq. 52 integral, the Eq. 17 adaptation, the PID integrals) updated in discrete time, on the vehicle file's datasheet sensor suite (a Bar30 pressure sensor at 20 Hz that also reads the wave's dynamic pressure, an MTi-300 IMU at 100 Hz with a gyro bias walk, a DVL A50 at 5 Hz; `docs/sensors.md`), through each estimator: `true_state` (the simulator's state, today's behaviour), `ekf` (the extended Kalman filter on the vehicle's nonlinear model) and `wave_filter` (the EKF with a wave oscillator on the pressure depth at the condition's encounter peak). The laws and their gains are those of the comparison above (`eq56` on the paper vehicle, the others on the physical vehicle); `eq56_slow` is Eq. (56) with every root of Pi(s) halved. Seas run once per seed ({seeds:?}), which also seeds the sensors. A demand is judged against the physical fin's camber limit, {lim:.0} mm, also on the paper vehicle, which has no limit of its own. Medians over seeds; the peak is the largest over seeds. The same code runs on the vehicle: `diveplane-core` (`#![no_std]`) holds the laws, the estimators and the control step, and the C interface (`docs/autopilot.md`) replays a recorded stream to 1e-12.\n",
        seeds = spec.seeds,
        lim = limit * 1e3,
    );
    let _ = writeln!(
        out,
        "| law | estimator | condition | runs | verdict | max depth error [cm] | camber RMS [mm] | peak command [mm] | total variation [m] | past limit [s] | at a camber limit [s] | est. RMS z [mm] | est. RMS w [mm/s] | est. RMS theta [mrad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let num =
        |v: Option<f64>, scale: f64, digits: usize| v.map_or("-".to_string(), |v| format!("{:.digits$}", v * scale));
    for c in cells {
        let m = |f: fn(&VehicleComputerMetrics) -> f64| median(c, |s| vc(s).map(f));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.law,
            c.estimator,
            c.condition,
            c.runs.len() + c.failures.len(),
            verdict(c, limit),
            num(median(c, |s| Some(s.max_depth_error_m)), 100.0, 2),
            num(m(|v| v.camber_rms_m), 1e3, 2),
            num(largest(c, |s| vc(s).map(|v| v.camber_command_peak_m)), 1e3, 1),
            num(m(|v| v.camber_total_variation_m), 1.0, 3),
            num(m(|v| v.time_commanded_past_camber_limit_s), 1.0, 2),
            num(m(|v| v.time_at_camber_limit_s), 1.0, 2),
            num(m(|v| v.estimation_rms_z_m), 1e3, 2),
            num(m(|v| v.estimation_rms_w_m_s), 1e3, 2),
            num(m(|v| v.estimation_rms_theta_rad), 1e3, 2),
        );
    }
    let _ = writeln!(out);
    // Per law: does it survive every condition with an estimator a vehicle has?
    let mut laws: Vec<&str> = cells.iter().map(|c| c.law.as_str()).collect();
    laws.dedup();
    let _ = writeln!(out, "**Which laws survive real sensors.** With an estimator a vehicle has (`ekf` or `wave_filter`), in every condition:\n");
    for law in laws {
        let real: Vec<&Cell> = cells.iter().filter(|c| c.law == law && c.estimator != "true_state").collect();
        let truth: Vec<&Cell> = cells.iter().filter(|c| c.law == law && c.estimator == "true_state").collect();
        let ok = |set: &[&Cell]| set.iter().filter(|c| verdict(c, limit).starts_with("survives")).count();
        let rms = |set: &[&Cell]| {
            set.iter().filter_map(|c| median(c, |s| vc(s).map(|v| v.camber_rms_m))).fold(0.0f64, f64::max)
        };
        let _ = writeln!(
            out,
            "- `{law}`: survives {} of {} cells (on the true state {} of {}); worst camber RMS {:.2} mm against {:.2} mm on the true state.",
            ok(&real),
            real.len(),
            ok(&truth),
            truth.len(),
            rms(&real) * 1e3,
            rms(&truth) * 1e3,
        );
    }
    let _ = writeln!(out);
}
