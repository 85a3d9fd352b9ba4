//! Sign conventions of the model (Eq. 1, 5): z and w positive down, q and theta
//! positive nose up, restoring from z_GB > 0, Munk moment from M_w > 0, drag opposing w.

mod common;

use diveplane::vehicle::{Forcing, VehicleModel, VehicleParams};

fn model() -> VehicleModel {
    VehicleModel::new(&VehicleParams::load(&common::paper_vehicle()).unwrap())
}

#[test]
fn positive_camber_pushes_the_body_down() {
    let m = model();
    let f = m.rhs([0.0; 4], m.camber_forcing(0.01, Forcing::default()));
    assert!(f[1] > 0.0, "w' = {}", f[1]);
}

#[test]
fn nose_up_pitch_makes_the_body_rise() {
    let m = model();
    let f = m.drift([0.0, 0.0, 0.0, 0.1]);
    assert!((f[0] + m.speed * 0.1f64.sin()).abs() < 1e-15);
}

#[test]
fn hydrostatics_restore_pitch_and_munk_moment_destabilises() {
    let m = model();
    let f = m.drift([0.0, 0.0, 0.0, 0.1]);
    let expected = -m.weight * m.z_gb * 0.1f64.sin();
    assert!(f[2] < 0.0, "restoring q' = {}", f[2]);
    // Only the restoring moment acts at w = q = 0: q' = (inverse inertia) * (-W z_GB sin theta).
    let per_moment = m.rhs([0.0; 4], Forcing { heave: 0.0, pitch: 1.0, zdot_fluid: 0.0 })[2];
    assert!((f[2] - per_moment * expected).abs() < 1e-12);
    let g = m.drift([0.0, 0.01, 0.0, 0.0]);
    assert!(g[2] > 0.0, "positive M_w: downward w pitches the nose up, q' = {}", g[2]);
}

#[test]
fn crossflow_drag_opposes_heave_quadratically() {
    let p = VehicleParams::load(&common::paper_vehicle()).unwrap();
    let mut no_drag = p.clone();
    no_drag.crossflow.cd.value = 0.0;
    let (with, without) = (VehicleModel::new(&p), VehicleModel::new(&no_drag));
    let drag = |w: f64| with.drift([0.0, w, 0.0, 0.0])[1] - without.drift([0.0, w, 0.0, 0.0])[1];
    assert!(drag(0.2) < 0.0 && drag(-0.2) > 0.0);
    assert!((drag(0.4) / drag(0.2) - 4.0).abs() < 1e-9);
    // Exact value: 1/2 rho C_D b L w^2 through the heave mass.
    let per_force = with.rhs([0.0; 4], Forcing { heave: 1.0, pitch: 0.0, zdot_fluid: 0.0 })[1];
    let force = 0.5 * 1025.9 * 1.0 * 0.0956 * 1.282 * 0.04;
    assert!((drag(0.2) + per_force * force).abs() < 1e-12);
}

#[test]
fn fluid_velocity_enters_the_depth_kinematics() {
    let m = model();
    let f = m.rhs([0.0; 4], Forcing { heave: 0.0, pitch: 0.0, zdot_fluid: 0.03 });
    assert_eq!(f[0], 0.03);
}

#[test]
fn a_station_table_equal_to_the_constant_breadth_gives_the_same_model() {
    let dir = common::tempdir();
    let table = common::edited(
        &common::paper_vehicle(),
        &[(
            "breadth = { value = 0.0956,",
            "stations = { x = [-0.641, -0.2, 0.3, 0.641], b = [0.0956, 0.0956, 0.0956, 0.0956], unit = \"m\", source = \"inferred\" }\n# was: breadth = { value = 0.0956,",
        )],
        dir.path(),
        "table.toml",
    );
    let text = std::fs::read_to_string(&table).unwrap().replace("# was: breadth", "# breadth");
    std::fs::write(&table, text).unwrap();
    let a = model();
    let b = VehicleModel::new(&VehicleParams::load(&table).unwrap());
    for x in [[0.0, 0.1, 0.2, 0.05], [1.0, -0.05, 0.3, -0.1]] {
        let (fa, fb) = (a.drift(x), b.drift(x));
        for i in 0..4 {
            assert!((fa[i] - fb[i]).abs() < 1e-12 * fa[i].abs().max(1.0));
        }
    }
}
