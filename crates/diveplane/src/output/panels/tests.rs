//! Tests of the figure panels: layouts, limit lines, zooms and the per-cycle series.

use super::*;
use diveplane_core::estimation::StateEstimate;
use diveplane_core::sensing::{Measurement, PITCH_RATE};

/// Ten ticks at 0.1 s: depth fresh on even ticks only, pitch and rate on every tick,
/// the DVL on tick 3 only when `dvl`; the stale depth channel holds a value (9.0) that
/// must never be drawn.
fn ticks(dvl: bool) -> Vec<TickRecord> {
    (0..10)
        .map(|k| {
            let t = k as f64 * 0.1;
            let mut fresh = PITCH | PITCH_RATE;
            if k % 2 == 0 {
                fresh |= DEPTH;
            }
            if dvl && k == 3 {
                fresh |= HEAVE_VELOCITY;
            }
            TickRecord {
                t,
                measurement: Measurement {
                    depth_m: if k % 2 == 0 { 0.5 + t } else { 9.0 },
                    pitch_rad: 0.01,
                    pitch_rate_rad_s: 0.0,
                    heave_velocity_m_s: 0.2,
                    fresh,
                },
                applied_camber_m: 0.001,
                reference: [0.5; 4],
                foil: [0.0; 2],
                fault: 0,
                camber_command_m: 0.002,
                estimate: StateEstimate { x: [0.5 + t + 0.003, 0.1, 0.0, 0.02], std_dev: [0.0; 4], wave_depth_m: 0.0 },
                truth: [0.5 + t, 0.1, 0.0, 0.01],
            }
        })
        .collect()
}

fn samples() -> Vec<Sample> {
    (0..20).map(|i| Sample { t: i as f64 * 0.05, z: 0.5, delta: 0.001, ..Sample::default() }).collect()
}

fn labels(p: &Panel) -> Vec<&str> {
    p.series.iter().map(|s| s.label.as_str()).collect()
}

#[test]
fn vehicle_computer_panels_show_fresh_readings_estimate_truth_and_limits() {
    let (ticks, samples) = (ticks(false), samples());
    let p = vehicle_computer_panels(&ticks, &samples, 0.04);
    assert_eq!(p.len(), 5);
    assert_eq!(labels(&p[0]), ["pressure sensor (fresh readings)", "estimate", "truth", "reference y_r"]);
    assert_eq!(labels(&p[1]), ["IMU (fresh readings)", "estimate", "truth"]);
    // No DVL reading was ever fresh: no DVL series.
    assert_eq!(labels(&p[2]), ["estimate", "truth"]);
    assert_eq!(labels(&p[3]), ["command (per tick)", "applied"]);
    assert_eq!(labels(&p[4]), ["z error [mm]", "θ error [mrad]"]);
    for panel in &p {
        assert!(panel.y_label.contains('[') && panel.x_label == "t [s]", "{:?}", panel.y_label);
        assert!(panel.min_y_span > 0.0, "{} has no least span", panel.title);
    }

    // Depth: the five fresh readings only, as markers; the stale 9.0 never appears.
    let depth = &p[0].series[0];
    assert!(depth.markers);
    assert_eq!(depth.points.len(), 5);
    assert!(depth.points.iter().all(|&(t, z)| (z - (0.5 + t)).abs() < 1e-12 && z != 9.0));
    // Estimate per tick, truth and reference per sample, as lines.
    assert_eq!((p[0].series[1].points.len(), p[0].series[1].markers), (10, false));
    assert_eq!(p[0].series[2].points.len(), 20);
    assert_eq!(p[0].series[3].points.len(), 20);
    // Pitch in degrees, every tick fresh.
    assert_eq!(p[1].series[0].points.len(), 10);
    assert!((p[1].series[0].points[0].1 - 0.01f64.to_degrees()).abs() < 1e-12);

    // Camber in mm, per tick and per sample, with the limits at ±40 mm under one label.
    assert_eq!(p[3].series[0].points.len(), 10);
    assert!((p[3].series[0].points[0].1 - 2.0).abs() < 1e-12);
    assert!((p[3].series[1].points[0].1 - 1.0).abs() < 1e-12);
    let levels: Vec<(&str, f64)> = p[3].levels.iter().map(|l| (l.label.as_str(), l.y)).collect();
    assert_eq!(levels, [("limit ±40 mm", 40.0), ("limit ±40 mm", -40.0)]);
    assert!(p.iter().enumerate().all(|(i, panel)| i == 3 || panel.levels.is_empty()));

    // Estimation error: estimate - truth, 3 mm in z and 10 mrad in theta.
    assert!(p[4].series[0].points.iter().all(|&(_, e)| (e - 3.0).abs() < 1e-9));
    assert!(p[4].series[1].points.iter().all(|&(_, e)| (e - 10.0).abs() < 1e-9));

    // Without a finite limit no limit lines; a fresh DVL reading adds the DVL series.
    let p = vehicle_computer_panels(&self::ticks(true), &samples, f64::INFINITY);
    assert!(p.iter().all(|panel| panel.levels.is_empty()));
    assert_eq!(labels(&p[2]), ["DVL (fresh readings)", "estimate", "truth"]);
    assert_eq!(p[2].series[0].points, [(0.30000000000000004, 0.2)]);

    // No ticks and no samples: no panel.
    assert!(vehicle_computer_panels(&[], &[], 0.04).is_empty());
}

/// A clipped request is marked beside the applied St; with no clip only the applied.
#[test]
fn the_strouhal_panel_draws_a_clipped_request() {
    let s: Vec<Sample> = (0..100).map(|i| Sample { t: i as f64 * 0.1, st: [0.5; 2], ..Sample::default() }).collect();
    let cycles = |request: f64| -> Vec<CycleLog> {
        (0..100)
            .map(|k| CycleLog {
                k,
                t: k as f64 * 0.1,
                theta_err: 0.0,
                st: [request.min(0.5); 2],
                tip: [0.09; 2],
                st_requested: [request; 2],
                clipped: request > 0.5,
                prediction_error: None,
                estimate: [0.0; crate::control::MAX_ESTIMATES],
            })
            .collect()
    };
    let limits = FigureLimits { st_max: 0.5, a_max_m: 0.18, ..FigureLimits::default() };
    let labels = |request: f64| -> Vec<String> {
        let p = panels_with_limits(FigureLayout::Combined, &s, &cycles(request), &limits);
        p.iter().find(|p| p.title.starts_with("(d)")).unwrap().series.iter().map(|x| x.label.clone()).collect()
    };
    assert_eq!(labels(0.7), ["St_1", "St_2", "St_1 requested, clipped", "St_2 requested, clipped"]);
    assert_eq!(labels(0.3), ["St_1", "St_2"]);
    let p = panels_with_limits(FigureLayout::Combined, &s, &cycles(0.7), &limits);
    let st = p.iter().find(|p| p.title.starts_with("(d)")).unwrap();
    assert!(st.series[2].markers && st.series[2].points.len() == 100);
    assert!(st.series[2].points.iter().all(|&(_, y)| y == 0.7));
}

/// The combined layout: St and A with their limit lines, the estimates as changes from
/// the first cycle (0 there), and a zoom of a camber trace too dense to read.
#[test]
fn combined_panels_draw_limits_estimate_changes_and_a_zoom() {
    let s: Vec<Sample> = (0..4000)
        .map(|i| {
            let t = i as f64 * 0.01;
            Sample { t, delta: (60.0 * t).sin(), st: [0.25; 2], tip: [0.09; 2], ..Sample::default() }
        })
        .collect();
    let cycles: Vec<CycleLog> = (0..400)
        .map(|k| CycleLog {
            k,
            t: k as f64 * 0.1,
            theta_err: 0.0,
            st: [0.25; 2],
            tip: [0.09; 2],
            st_requested: [0.25; 2],
            clipped: false,
            prediction_error: (k > 0).then_some(0.001),
            estimate: std::array::from_fn(|i| 10.0 * i as f64 + k as f64 * 1e-3),
        })
        .collect();
    let limits = FigureLimits { st_max: 0.5, a_max_m: 0.18, ..FigureLimits::default() };
    let p = panels_with_limits(FigureLayout::Combined, &s, &cycles, &limits);
    let titles: Vec<&str> = p.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(p.len(), 8, "{titles:?}");
    let levels = |p: &Panel| p.levels.iter().map(|l| l.y).collect::<Vec<_>>();
    assert_eq!(levels(&p[3]), [0.5, 0.0]);
    assert_eq!(levels(&p[4]), [0.18, 0.0]);
    assert!(p[3].levels[0].label.contains("St_max = 0.5"));
    assert!(p[5].series.iter().all(|s| s.points[0].1 == 0.0), "changes start at 0");
    assert!((p[5].series[2].points[399].1 - 0.399).abs() < 1e-9);
    assert!(p[7].title.starts_with("(h) camber δ over the last 2 s"));
    assert!(p[7].series[0].points.iter().all(|pt| pt.0 >= 37.99 - 1e-9));
    assert_eq!(short_number(1.0 / 62.0), "0.01613");
    assert_eq!(short_number(-25.0), "-25");
    assert_eq!(
        (short_number(1e-9), short_number(1.5e-5), short_number(2.5e7)),
        ("1e-9".into(), "1.5e-5".into(), "2.5e7".into())
    );
    assert_eq!(short_number(f64::NAN), "NaN");
}
