//! Actuator limits on the paper vehicle: with a camber limit below the free peak of the
//! Fig. 3 run, the reference governor and anti-windup keep the vehicle, and the tracking
//! of the command is what the limit costs.

mod common;

use diveplane::scenario::Scenario;

fn fig3_limited(dir: &std::path::Path, limit: Option<f64>) -> diveplane::scenario::Summary {
    let block = limit.map(|l| format!("[actuators]\ncamber_max_m = {l}\n\n[simulation]"));
    let edits: Vec<(&str, &str)> = block.iter().map(|b| ("[simulation]", b.as_str())).collect();
    let s = common::fig3_with(dir, &common::paper_vehicle(), &edits);
    Scenario::load(&s).unwrap().run().unwrap_or_else(|f| panic!("limit {limit:?}: {}", f.error)).summary
}

#[test]
fn tighter_camber_limits_cost_tracking_not_the_vehicle() {
    let dir = common::tempdir();
    let free = fig3_limited(dir.path(), None);
    assert!(free.actuators.is_none(), "no limit, no actuator metrics (the paper's summary is unchanged)");
    let mut previous = free.max_depth_error_m;
    for fraction in [0.9, 0.5, 0.25] {
        let limit = fraction * free.max_camber_m;
        let s = fig3_limited(dir.path(), Some(limit));
        let a = s.actuators.as_ref().unwrap();
        assert!(s.max_camber_m <= limit * (1.0 + 1e-12), "{fraction}: camber {} over {limit}", s.max_camber_m);
        assert!((s.final_depth_m - 1.0).abs() < 0.02, "{fraction}: final depth {}", s.final_depth_m);
        let error = a.max_depth_error_to_command_m;
        assert!(error > previous, "{fraction}: depth error {error} does not grow (previous {previous})");
        previous = error;
    }
}
