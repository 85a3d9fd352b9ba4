//! `diveplane analyze SCENARIO --closed-loop --bode DIR`: the Bode figure of L(jw) with its
//! margins, checked against the margins the analysis reports.

mod common;
use common::*;
use diveplane::analysis::analyze_plant;
use diveplane::analysis::closed_loop::loop_model;
use diveplane::scenario::Scenario;
use diveplane_cli::commands::analyze::bode_panels;

/// The magnitude panel crosses 0 dB at the gain crossover, the unwrapped phase has no jump
/// and stands the phase margin above its -180 deg line there, and both crossovers are marked
/// with their margins in the captions.
#[test]
fn the_bode_figure_shows_the_reported_margins() {
    for law in ["pid", "lqi", "cascaded_pid"] {
        let s = Scenario::load(&root().join(format!("scenarios/comparison/{law}.toml"))).unwrap();
        let l = loop_model(&analyze_plant(s.plant_model()).unwrap(), s.closed_loop.depth_law()).unwrap();
        let m = l.margins().unwrap();
        let panels = bode_panels(&l.bode(1e-3, 1e3, 601).unwrap(), &m);
        assert_eq!(panels.len(), 2);
        assert!(panels.iter().all(|p| p.log_x && p.x_label == "w [rad/s]"));
        let (mag, phase) = (&panels[0].series[0].points, &panels[1].series[0].points);
        // Linear interpolation in log w of the 0 dB crossing nearest the reported crossover.
        let crossing = mag
            .windows(2)
            .filter(|p| p[0].1.signum() != p[1].1.signum())
            .map(|p| {
                let (a, b) = (p[0].0.ln(), p[1].0.ln());
                (a + (b - a) * p[0].1 / (p[0].1 - p[1].1)).exp()
            })
            .min_by(|a, b| (a / m.gain_crossover_rad_s).ln().abs().total_cmp(&(b / m.gain_crossover_rad_s).ln().abs()))
            .unwrap();
        assert!((crossing / m.gain_crossover_rad_s - 1.0).abs() < 5e-3, "{law}: {crossing} vs {m:?}");
        assert!(phase.windows(2).all(|p| (p[1].1 - p[0].1).abs() < 30.0), "{law}: the phase is unwrapped");
        let reference = panels[1].levels[0].y;
        assert_eq!((reference + 180.0).rem_euclid(360.0), 0.0, "{law}: a -180 deg line");
        let at = phase
            .iter()
            .min_by(|a, b| (a.0 - m.gain_crossover_rad_s).abs().total_cmp(&(b.0 - m.gain_crossover_rad_s).abs()))
            .unwrap();
        assert!((at.1 - reference - m.phase_margin_deg).abs() < 1.0, "{law}: phase {} at crossover, {m:?}", at.1);
        assert!(panels[0].title.contains(&format!("gain margin {:.3} at", m.gain_margin)), "{}", panels[0].title);
        assert!(
            panels[1].title.contains(&format!("phase margin {:.1} deg", m.phase_margin_deg)),
            "{}",
            panels[1].title
        );
        assert!(panels[0].title.contains(&format!("Ms = {:.4}", m.sensitivity_peak)));
        // The crossovers are marked where the curves cross their lines.
        let marked = &panels[1].series[1];
        assert!(marked.markers && (marked.points[0].1 - at.1).abs() < 1.0, "{law}: {marked:?}");
        assert!((panels[0].series[1].points[0].1 + 20.0 * m.gain_margin.log10()).abs() < 1e-12);
    }
}

#[test]
fn analyze_closed_loop_writes_the_bode_figure() {
    let dir = tempdir();
    let out = dir.path().join("loop");
    let o = cli(&["analyze", s(&root().join("scenarios/comparison/pid.toml")), "--closed-loop", "--bode", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("phase margin"), "the table is still printed");
    for f in ["bode.png", "bode.svg"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 5_000, "{f}");
    }
    // --bode needs --closed-loop.
    let o = cli(&["analyze", s(&root().join("vehicles/physical.toml")), "--bode", s(&out)]);
    assert!(!o.status.success() && stderr(&o).contains("--closed-loop"), "{}", stderr(&o));
}
