//! `diveplane analyze`: the linear analysis of a vehicle (Eq. 40-43) and its hull, fin and
//! foil derivatives, with `--pitch-model` the discrete pitch model of Eq. (21)-(33), and
//! with `--closed-loop` the margins of a scenario's linear depth law.

use crate::args::Mode;
use crate::report;
use anyhow::{bail, Context, Result};
use diveplane::analysis::{analyze_plant, LinearAnalysis};
use diveplane::control::pitch_model::PitchModel;
use diveplane::foils::{FlapMode, FoilCoefficientModel, FoilPair, FoilSettings};
use diveplane::vehicle::{VehicleModel, VehicleParams};
use std::path::Path;

/// The flags of `analyze --pitch-model`, as given (`None`: not given).
pub struct PitchFlags {
    /// `--pitch-model`.
    pub pitch_model: bool,
    /// `--frequency-hz`.
    pub frequency_hz: Option<f64>,
    /// `--st-star`.
    pub st_star: Option<f64>,
    /// `--mode`.
    pub mode: Option<Mode>,
    /// `--theta-star-deg`.
    pub theta_star_deg: Option<f64>,
}

/// Options of `analyze --pitch-model`.
struct PitchOptions {
    frequency_hz: f64,
    st_star: f64,
    mode: FlapMode,
    theta_star_deg: f64,
}

/// Prints the analysis of `vehicle` (JSON only with `as_json`); the operating-point flags
/// are refused without `--pitch-model`.
pub fn command(vehicle: &Path, as_json: bool, flags: PitchFlags) -> Result<()> {
    let PitchFlags { pitch_model, frequency_hz, st_star, mode, theta_star_deg } = flags;
    if !pitch_model {
        let given = [
            ("--frequency-hz", frequency_hz.is_some()),
            ("--st-star", st_star.is_some()),
            ("--mode", mode.is_some()),
            ("--theta-star-deg", theta_star_deg.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            bail!("{flag} needs --pitch-model (it sets the discrete pitch model's operating point)");
        }
    }
    let mode = match mode.unwrap_or(Mode::Clapping) {
        Mode::Clapping => FlapMode::Clapping,
        Mode::Waving => FlapMode::Waving,
    };
    let pitch = pitch_model.then_some(PitchOptions {
        frequency_hz: frequency_hz.unwrap_or(10.0),
        st_star: st_star.unwrap_or(0.25),
        mode,
        theta_star_deg: theta_star_deg.unwrap_or(0.0),
    });
    analyze(vehicle, as_json, pitch)
}

fn load_analysis(vehicle: &Path) -> Result<(LinearAnalysis, diveplane::vehicle::Breakdown)> {
    let params = VehicleParams::load(vehicle)?;
    let model = VehicleModel::new(&params);
    let r = analyze_plant(&model).with_context(|| format!("{}: linear analysis", vehicle.display()))?;
    Ok((r, *model.breakdown()))
}

/// The hull, fin and foil rows of `diveplane analyze`.
fn print_breakdown(b: &diveplane::vehicle::Breakdown) -> Result<()> {
    outln!("derivatives in SI (Z_w N s/m, Z_q N s, M_w N s, M_q N m s; Z_wdot kg, Z_qdot kg m, M_wdot kg m, M_qdot kg m^2):");
    outln!(
        "  {:<6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "",
        "Z_w",
        "Z_q",
        "M_w",
        "M_q",
        "Z_wdot",
        "Z_qdot",
        "M_wdot",
        "M_qdot"
    );
    for (name, d) in [("hull", b.hull), ("fins", b.fins), ("foils", b.foils), ("total", b.total())] {
        outln!(
            "  {name:<6} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
            d.z_w,
            d.z_q,
            d.m_w,
            d.m_q,
            d.z_wdot,
            d.z_qdot,
            d.m_wdot,
            d.m_qdot
        );
    }
    if b.fins != diveplane::vehicle::Derivatives::default() {
        outln!(
            "fins: r/s = {:.4}, K_W(B) + K_B(W) = (1 + r/s)^2 = {:.4} (incidence), k_W(B) + k_B(W) = K_W(B) = {:.4} (camber, on Z_delta)",
            b.fin_tau, b.fin_k_incidence, b.fin_k_camber
        );
    }
    if b.foils != diveplane::vehicle::Derivatives::default() {
        outln!(
            "foils: lift slope {:.4} /rad (Helmbold), fin downwash d(eps)/d(alpha) = {:.4}",
            b.foil_lift_slope,
            b.foil_downwash
        );
    }
    Ok(())
}

fn pitch_model_json(vehicle: &Path, o: &PitchOptions) -> Result<serde_json::Value> {
    if !(o.frequency_hz > 0.0 && o.frequency_hz.is_finite()) {
        bail!("--frequency-hz must be positive (T_p = 1/f), got {}", o.frequency_hz);
    }
    if !(o.st_star > 0.0 && o.st_star.is_finite()) {
        bail!("--st-star must be positive, got {}", o.st_star);
    }
    let params = VehicleParams::load(vehicle)?;
    let theta_m_deg = params.limits.theta_max.value.to_degrees();
    if !(o.theta_star_deg.abs() < theta_m_deg) {
        bail!(
            "--theta-star-deg {} is outside the plausible range (-{theta_m_deg:.1}, {theta_m_deg:.1}) deg (limits.theta_max of {})",
            diveplane::config::number(o.theta_star_deg),
            vehicle.display()
        );
    }
    let model = VehicleModel::new(&params);
    let coefficients = FoilCoefficientModel::from_vehicle(&params, vehicle)?;
    // St is capped by the vehicle's `foils.st_max`; without it a tabulated foil is flown
    // only over its table (an unlimited st_max once refused a valid vehicle with a
    // 309-digit number, naming an `--st-max` flag that does not exist).
    let limit = |get: fn(&diveplane::vehicle::FoilsParams) -> &Option<diveplane::vehicle::Param>| {
        params.foils.as_ref().and_then(|f| get(f).as_ref()).map(|p| p.value)
    };
    let table_top = match &coefficients {
        FoilCoefficientModel::Tabulated(t) => Some(t.range().1),
        _ => None,
    };
    let settings = FoilSettings {
        frequency_hz: o.frequency_hz,
        mode: o.mode,
        phase: 0.0,
        speed: params.reference.speed.value,
        st_star: o.st_star,
        st_max: limit(|f| &f.st_max).or(table_top).unwrap_or(f64::MAX),
        // The model at the operating point asked for, whatever the drive's travel.
        a_max: f64::MAX,
        tip_acceleration_max: f64::INFINITY,
    };
    let foils = FoilPair::new(coefficients, settings).map_err(|e| match e.field {
        // The flags of this command.
        "st_star" | "frequency_hz" => anyhow::anyhow!("--{}: {}", e.field.replace('_', "-"), e.problem),
        // The rest come from the vehicle file.
        field => anyhow::anyhow!("{}: field `foils.{field}`: {}", vehicle.display(), e.problem),
    })?;
    let pm = PitchModel::new(&model, &foils, o.theta_star_deg.to_radians());
    Ok(serde_json::to_value(&pm)?)
}

fn analyze(vehicle: &Path, as_json: bool, pitch: Option<PitchOptions>) -> Result<()> {
    let (r, breakdown) = load_analysis(vehicle)?;
    let pitch_json = pitch.as_ref().map(|o| pitch_model_json(vehicle, o)).transpose()?;
    if as_json {
        let mut v = serde_json::to_value(&r)?;
        v["derivatives"] = serde_json::to_value(breakdown)?;
        if let Some(p) = pitch_json {
            v["pitch_model"] = p;
        }
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!("vehicle: {}", vehicle.display());
    outln!("state order: (z, w, q, theta)");
    outln!("A =");
    for i in 0..4 {
        outln!("  [{}]", (0..4).map(|j| format!("{:>12.6}", r.a[(i, j)])).collect::<Vec<_>>().join(" "));
    }
    outln!("b = [{}]  (per m of camber)", r.b.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "));
    let fmt = |v: &[nalgebra::Complex<f64>]| {
        v.iter().map(|c| format!("{:.5}{:+.5}i", c.re, c.im)).collect::<Vec<_>>().join(", ")
    };
    let poly = |v: &[f64]| v.iter().map(|c| format!("{c:.6e}")).collect::<Vec<_>>().join(", ");
    outln!("poles of A: {}", fmt(&r.poles));
    outln!("zeros of z/delta: {}", fmt(&r.zeros));
    outln!("numerator of z/delta, ascending powers of s (s^0, s^1, ...): [{}]", poly(&r.numerator));
    outln!("denominator d_p(s), ascending powers of s (s^0, s^1, ...): [{}]", poly(&r.denominator));
    print_breakdown(&breakdown)?;
    if let Some(e) = &r.design_error {
        outln!("{}: {e}", if r.minimum_phase { "minimum phase" } else { "zeros" });
        outln!("mu1, mu2 and C~ of Eq. (42)-(43) are not defined for this vehicle");
        return print_pitch(pitch_json);
    }
    outln!("non-minimum phase: one right-half-plane zero mu1, as Eq. (41) needs");
    // The paper's values beside ours only for the paper's vehicle: its name, and the zeros
    // it reproduces (a renamed copy or an edited one gets none).
    let paper = params_name(vehicle).as_deref() == Some("paper")
        && (r.mu1 / report::PAPER_MU1 - 1.0).abs() < 1e-3
        && (r.mu2 / report::PAPER_MU2 - 1.0).abs() < 1e-3;
    let beside = |v: f64| if paper { format!(" (paper {v})") } else { String::new() };
    outln!("mu1 = {:.5} rad/s{}", r.mu1, beside(report::PAPER_MU1));
    outln!("mu2 = {:.5} rad/s{}", r.mu2, beside(report::PAPER_MU2));
    outln!("k_p = {:.6} m/s^2 per m of camber", r.k_p);
    // C~ in the state order of A, b, the JSON and export-model: (z, w, q, theta).
    let c = &r.c_tilde;
    outln!("C~ (z, w, q, theta) = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]", c[0], c[1], c[2], c[3]);
    if paper {
        // The paper prints (w, q, theta, z); shown here in state order, scaled to z = 1.
        let p = report::PAPER_C_TILDE_WQTZ;
        outln!(
            "paper C~ / 1.009 (z, w, q, theta) = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]",
            p[3] / 1.009,
            p[0] / 1.009,
            p[1] / 1.009,
            p[2] / 1.009
        );
    }
    print_pitch(pitch_json)
}

/// The vehicle file's `name`, if it loads.
fn params_name(vehicle: &Path) -> Option<String> {
    VehicleParams::load(vehicle).ok().map(|p| p.name)
}

fn print_pitch(pitch_json: Option<serde_json::Value>) -> Result<()> {
    if let Some(p) = pitch_json {
        outln!(
            "discrete pitch model (Eq. 21-33), state (q, theta~); arma: 1 + a_f1 q^-1 + a_f2 q^-2, predictor v and beta in ascending powers of q^-1 (v_0, v_1, v_2):\n{}",
            serde_json::to_string_pretty(&p)?
        );
    }
    Ok(())
}

/// `analyze SCENARIO --closed-loop`: L(s) of the scenario's depth law on its plant, broken
/// at the camber input; its margins, sensitivity peak and Bode table.
pub fn closed_loop(scenario: &Path, as_json: bool, bode_dir: Option<&Path>) -> Result<()> {
    use diveplane::analysis::closed_loop::loop_model;
    let s = super::load_scenario(scenario, &[])?;
    let plant =
        analyze_plant(s.plant_model()).with_context(|| format!("{}: the plant's linear model", scenario.display()))?;
    let l = loop_model(&plant, s.closed_loop.depth_law()).with_context(|| scenario.display().to_string())?;
    let m = l.margins().with_context(|| scenario.display().to_string())?;
    let bode = l.bode(1e-3, 1e3, 25).with_context(|| scenario.display().to_string())?;
    if let Some(dir) = bode_dir {
        let fine = l.bode(1e-3, 1e3, 601).with_context(|| scenario.display().to_string())?;
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
        let title =
            format!("Loop L(jw) of {} on the plant of {}, broken at the camber input", l.law, scenario.display());
        crate::render::write_figure(dir, "bode", &title, &bode_panels(&fine, &m))
            .map_err(anyhow::Error::msg)
            .with_context(|| dir.join("bode.png").display().to_string())?;
        eprintln!("wrote {}", dir.join("bode.png").display());
    }
    if as_json {
        let bode: Vec<serde_json::Value> = bode
            .iter()
            .map(|&(w, db, deg)| serde_json::json!({"w_rad_s": w, "magnitude_db": db, "phase_deg": deg}))
            .collect();
        let v = serde_json::json!({"scenario": scenario.display().to_string(), "loop": l, "margins": m, "bode": bode});
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let at = |w: f64| if w.is_nan() { "(no crossover)".to_string() } else { format!("at w = {w:.6} rad/s") };
    outln!("closed loop of {} on the plant of {}, broken at the camber input", l.law, scenario.display());
    outln!("  L(s) = -K(s) (sI - A)^-1 b: closing the loop is 1 + L = 0 (python-control's convention)");
    let db = 20.0 * m.gain_margin.log10();
    outln!("  gain margin      {:.6} ({db:.3} dB) {}", m.gain_margin, at(m.phase_crossover_rad_s));
    outln!("  phase margin     {:.4} deg {}", m.phase_margin_deg, at(m.gain_crossover_rad_s));
    let w_ms = if m.sensitivity_peak_rad_s.is_finite() {
        format!("at w = {:.6} rad/s", m.sensitivity_peak_rad_s)
    } else {
        "as w -> infinity (|S| <= 1 at every frequency)".to_string()
    };
    outln!("  sensitivity peak Ms = {:.6} {w_ms}", m.sensitivity_peak);
    let stable = if m.closed_loop_stable { "stable" } else { "UNSTABLE" };
    outln!("  closed loop      {stable} (largest real part of its eigenvalues {:.4e} 1/s)", m.closed_loop_max_real);
    outln!("Bode of L(jw):");
    outln!("  {:>12} {:>12} {:>12}", "w [rad/s]", "|L| [dB]", "arg L [deg]");
    for (w, db, deg) in bode {
        outln!("  {w:>12.4e} {db:>12.4} {deg:>12.4}");
    }
    Ok(())
}

/// The Bode plot of L(jw): |L| in dB with its 0 dB line and the phase crossover marked (the
/// gain margin in the caption), and arg L (unwrapped, deg) with its -180 deg line and the
/// gain crossover marked (the phase margin in the caption).
pub fn bode_panels(
    bode: &[(f64, f64, f64)],
    m: &diveplane::analysis::closed_loop::Margins,
) -> Vec<diveplane::output::panels::Panel> {
    use diveplane::output::panels::{LevelLine, Panel, Series};
    // arg L is in (-180, 180]: unwrap it, so the curve has no 360 deg jumps.
    let mut phase: Vec<(f64, f64)> = Vec::with_capacity(bode.len());
    let mut shift = 0.0;
    for (k, &(w, _, deg)) in bode.iter().enumerate() {
        if k > 0 {
            let step = deg + shift - phase[k - 1].1;
            shift -= 360.0 * (step / 360.0).round();
        }
        phase.push((w, deg + shift));
    }
    let magnitude: Vec<(f64, f64)> = bode.iter().map(|&(w, db, _)| (w, db)).collect();
    // The -180 deg line nearest the phase at the gain crossover (or at the lowest frequency).
    let at_crossover = |w: f64| phase.iter().min_by(|a, b| (a.0 - w).abs().total_cmp(&(b.0 - w).abs())).map(|p| p.1);
    let reference = at_crossover(if m.gain_crossover_rad_s.is_finite() { m.gain_crossover_rad_s } else { 0.0 })
        .map_or(-180.0, |p| -180.0 + 360.0 * ((p + 180.0) / 360.0).round());
    // The crossovers are marked on the curves, their margins stated in the captions (a text
    // label at a crossover near the edge would run off the plot).
    let mut mag_series = vec![Series { label: "|L(jw)|".into(), points: magnitude, markers: false }];
    let mut mag_title = "(a) |L(jw)|".to_string();
    if m.phase_crossover_rad_s.is_finite() {
        let point = (m.phase_crossover_rad_s, -20.0 * m.gain_margin.log10());
        mag_series.push(Series { label: "phase crossover".into(), points: vec![point], markers: true });
        mag_title += &format!(": gain margin {:.3} at {:.3} rad/s", m.gain_margin, m.phase_crossover_rad_s);
    }
    mag_title += &format!(", Ms = {:.4}", m.sensitivity_peak);
    let mut phase_title = "(b) arg L(jw), unwrapped".to_string();
    let mut phase_series = vec![Series { label: "arg L(jw)".into(), points: phase, markers: false }];
    if m.gain_crossover_rad_s.is_finite() {
        let point = (m.gain_crossover_rad_s, reference + m.phase_margin_deg);
        phase_series.push(Series { label: "gain crossover".into(), points: vec![point], markers: true });
        phase_title += &format!(": phase margin {:.1} deg at {:.3} rad/s", m.phase_margin_deg, m.gain_crossover_rad_s);
    }
    vec![
        Panel {
            title: mag_title,
            x_label: "w [rad/s]".into(),
            y_label: "|L| [dB]".into(),
            series: mag_series,
            levels: vec![LevelLine { label: "0 dB".into(), y: 0.0 }],
            log_x: true,
            ..Panel::default()
        },
        Panel {
            title: phase_title,
            x_label: "w [rad/s]".into(),
            y_label: "arg L [deg]".into(),
            series: phase_series,
            levels: vec![LevelLine { label: format!("{reference:.0} deg (-180 mod 360)"), y: reference }],
            log_x: true,
            ..Panel::default()
        },
    ]
}
