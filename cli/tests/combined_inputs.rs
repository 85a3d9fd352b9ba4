//! Bad input of the combined controller, the tabulated foil model, and the discrete
//! pitch model's ARMA form (Eq. 28-33) against the state-space recursion it comes from.

mod common;

use diveplane::control::pitch_model::PitchModel;
use diveplane::foils::{FlapMode, FoilCoefficientModel, FoilPair, FoilSettings, Tabulated};
use diveplane::scenario::Scenario;
use diveplane::vehicle::{VehicleModel, VehicleParams};
use nalgebra::Vector2;
use std::path::{Path, PathBuf};

fn scenario_with(dir: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let src = common::root().join("scenarios/combined/waves_depth_change.toml");
    let line = format!("vehicle = {:?}", common::paper_vehicle().to_str().unwrap());
    let mut all = vec![("vehicle = \"../../vehicles/paper.toml\"", line.as_str())];
    all.extend_from_slice(edits);
    common::edited(&src, &all, dir, "combined.toml")
}

fn assert_error(path: &Path, needles: &[&str]) {
    let out = common::command()
        .args(["run", path.to_str().unwrap(), "--out", path.with_extension("out").to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err:?}");
    }
}

#[test]
fn bad_foil_and_estimator_settings_name_their_field() {
    let dir = common::tempdir();
    let cases: [(&str, &str, &str); 7] = [
        ("st_max = 0.5", "st_max = 0.0", "foils.st_max"),
        ("frequency_hz = 10.0", "frequency_hz = 0.0", "foils.frequency_hz"),
        ("frequency_hz = 10.0", "frequency_hz = -1.0", "foils.frequency_hz"),
        ("a_gain = 0.1 ", "a_gain = 2.0 ", "controller.pitch.a_gain"),
        ("a_gain = 0.1 ", "a_gain = 0.0 ", "controller.pitch.a_gain"),
        ("c1 = 1e-4 ", "c1 = 0.0 ", "controller.pitch.c1"),
        ("lambda_d = 1e-3 ", "lambda_d = -1e-3 ", "controller.pitch.lambda_d"),
    ];
    for (from, to, field) in cases {
        let p = scenario_with(dir.path(), &[(from, to)]);
        assert_error(&p, &["combined.toml", field]);
    }
}

fn tabulated_vehicle(dir: &Path, table: &str) -> PathBuf {
    std::fs::write(dir.join("foils.csv"), table).unwrap();
    common::edited(
        &common::paper_vehicle(),
        &[("model = \"quasi_steady\"", "model = \"tabulated\"\ntable = \"foils.csv\"")],
        dir,
        "vehicle.toml",
    )
}

const HEADER: &str = "st,f10_n,f11_n,m10_nm,m11_nm,f20_n,f21_n,m20_nm,m21_nm\n";

#[test]
fn a_foil_table_must_be_monotonic_with_two_rows() {
    let dir = common::tempdir();
    for (body, needle) in [
        ("0.0,0,0,0,0,0,0,0,0\n0.3,1,1,1,1,1,1,1,1\n0.2,2,2,2,2,2,2,2,2\n", "not monotonic"),
        ("0.0,0,0,0,0,0,0,0,0\n", "at least two rows"),
    ] {
        let v = tabulated_vehicle(dir.path(), &format!("{HEADER}{body}"));
        let p = VehicleParams::load(&v).unwrap();
        let err = FoilCoefficientModel::from_vehicle(&p, &v).unwrap_err().to_string();
        assert!(err.contains("foils.csv") && err.contains(needle), "{err}");
        let s = scenario_with(dir.path(), &[]);
        let text = std::fs::read_to_string(&s)
            .unwrap()
            .replace(common::paper_vehicle().to_str().unwrap(), v.to_str().unwrap());
        std::fs::write(&s, text).unwrap();
        assert_error(&s, &["foils.csv", needle]);
    }
}

#[test]
fn a_table_sampled_from_the_default_model_reproduces_it() {
    let dir = common::tempdir();
    let params = VehicleParams::load(&common::paper_vehicle()).unwrap();
    let default = FoilCoefficientModel::from_vehicle(&params, &common::paper_vehicle()).unwrap();
    let mut csv = HEADER.to_string();
    for i in 0..=100 {
        let st = i as f64 * 0.006;
        let (a, b) = (default.terms(0, st), default.terms(1, st));
        csv += &format!("{st},{},{},{},{},{},{},{},{}\n", a.f0, a.f1, a.m0, a.m1, b.f0, b.f1, b.m0, b.m1);
    }
    std::fs::write(dir.path().join("t.csv"), csv).unwrap();
    let table = FoilCoefficientModel::Tabulated(Tabulated::load(&dir.path().join("t.csv")).unwrap());
    for st in [0.1, 0.25, 0.31] {
        let (x, y) = (default.terms(0, st), table.terms(0, st));
        assert!((x.f0 - y.f0).abs() < 1e-2 * x.f0.abs().max(1.0));
        let (dx, dy) = (default.slopes(1, st), table.slopes(1, st));
        assert!((dx.m0 - dy.m0).abs() < 2e-2 * dx.m0.abs(), "{} vs {}", dx.m0, dy.m0);
    }
}

#[test]
fn arma_predictor_reproduces_the_state_space_recursion() {
    let params = VehicleParams::load(&common::paper_vehicle()).unwrap();
    let model = VehicleModel::new(&params);
    let settings = FoilSettings {
        frequency_hz: 10.0,
        mode: FlapMode::Clapping,
        phase: 0.0,
        speed: 3.6,
        st_star: 0.25,
        st_max: 0.5,
        a_max: 0.4,
        tip_acceleration_max: f64::INFINITY,
    };
    let model_terms = FoilCoefficientModel::from_vehicle(&params, &common::paper_vehicle()).unwrap();
    let foils = FoilPair::new(model_terms, settings).unwrap();
    let pm = PitchModel::new(&model, &foils, 0.0);
    // x(k+1) = A_c x(k) + B_c u(k) + D with a constant D; theta(k+1) from Eq. (32) must match.
    let d = Vector2::new(1e-3, -2e-4);
    let mut x = Vector2::new(0.01, -0.002);
    let (mut th, mut u) = (vec![x[1]], vec![[0.0f64; 2]]);
    for k in 0..12 {
        let uk = [0.01 * (k as f64).sin(), -0.02 * (k as f64 * 0.7).cos()];
        x = pm.a_c * x + pm.b_c * Vector2::new(uk[0], uk[1]) + d;
        u.push(uk);
        th.push(x[1]);
        if k >= 3 {
            let n = th.len() - 1;
            let p = &pm.predictor;
            let pred = p.v[0] * th[n - 1]
                + p.v[1] * th[n - 2]
                + p.v[2] * th[n - 3]
                + (0..3).map(|j| p.beta[j][0] * u[n - j][0] + p.beta[j][1] * u[n - j][1]).sum::<f64>();
            assert!((pred - th[n]).abs() < 1e-12, "k={k}: {pred} vs {}", th[n]);
        }
    }
    assert!(pm.b_c.norm() > 0.0 && pm.effectiveness[0].c0 * pm.effectiveness[1].c0 < 0.0);
}

#[test]
fn combined_scenarios_need_foils() {
    let dir = common::tempdir();
    let p = scenario_with(dir.path(), &[("[foils]\nfrequency_hz = 10.0", "[unused]\nfrequency_hz = 10.0")]);
    assert!(Scenario::load(&p).is_err());
}
