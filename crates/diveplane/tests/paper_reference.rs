//! The paper's printed results as a reference harness: the linear analysis
//! (mu1, mu2, C~) and the nominal Fig. 3 run, against the tolerances.

mod common;

use diveplane::analysis::analyze;
use diveplane::scenario::Scenario;
use diveplane::vehicle::{VehicleModel, VehicleParams};

#[test]
fn zeros_and_c_tilde_match_the_paper() {
    let p = VehicleParams::load(&common::paper_vehicle()).unwrap();
    let r = analyze(&VehicleModel::new(&p)).unwrap();
    assert!((r.mu1 / 4.5325 - 1.0).abs() < 1e-3, "mu1 = {}", r.mu1);
    assert!((r.mu2 / 11.3806 - 1.0).abs() < 1e-3, "mu2 = {}", r.mu2);
    // Printed (w, q, theta, z) = [-8.586e-05, -0.0708, -0.8015, 1.009], a common factor 1.009.
    let printed = [(2, -0.0708), (3, -0.8015), (0, 1.009)];
    for (i, v) in printed {
        let want = v / 1.009;
        assert!((r.c_tilde[i] / want - 1.0).abs() < 0.01, "C~[{i}] = {} vs {want}", r.c_tilde[i]);
    }
    assert!(r.c_tilde[1].abs() < 2e-4);
}

#[test]
fn fig3_nominal_meets_the_printed_results() {
    let s = Scenario::load(&common::paper_scenario("fig3_nominal")).unwrap();
    let r = s.run().unwrap();
    let m = &r.summary;
    assert!((m.max_camber_m / 0.0263 - 1.0).abs() < 0.05, "delta_m = {}", m.max_camber_m);
    assert!((m.max_depth_error_m / 0.025 - 1.0).abs() < 0.20, "z_em = {}", m.max_depth_error_m);
    assert!(m.max_output_error_m < 1e-4, "xi_1m = {}", m.max_output_error_m);
    assert!((m.max_pitch_rad / 0.03 - 1.0).abs() < 0.25, "pitch = {}", m.max_pitch_rad);
    let ts = m.settling_time_s.expect("settles");
    assert!((14.0..=22.0).contains(&ts), "settling {ts}");
    assert!((m.final_depth_m - 1.0).abs() < 1e-3, "final {}", m.final_depth_m);
    // Diving needs nose-down pitch: the peak is negative, as on the Fig. 3 axis.
    let min_theta = r.samples.iter().map(|s| s.theta).fold(f64::INFINITY, f64::min);
    assert!((min_theta + m.max_pitch_rad).abs() < 1e-12);
    // Pinned solver statistics: RK4 at 1 ms over 40 s, 4 RHS calls a step plus the first.
    assert_eq!((r.stats.accepted, r.stats.rhs_evals, r.stats.rejected), (40_000, 160_001, 0));
}

#[test]
fn perturbed_plants_change_camber_the_way_the_paper_says() {
    let run = |n: &str| Scenario::load(&common::paper_scenario(n)).unwrap().run().unwrap().summary;
    let (nom, plus, minus) = (run("fig3_nominal"), run("fig5_plus25"), run("fig5_minus25"));
    // "Smaller control input is required ... b has increased by 25%" and larger for -25 %.
    assert!(plus.max_camber_m < nom.max_camber_m && nom.max_camber_m < minus.max_camber_m);
    for s in [&plus, &minus] {
        assert!((s.final_depth_m - 1.0).abs() < 2e-3);
    }
}
