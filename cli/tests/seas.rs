//! The irregular-sea scenario files (`scenarios/seas/`) run with `diveplane run`, in the
//! relative-velocity formulation (docs/waves.md), within the physical vehicle's limits, and
//! bit-identically for a seed; a sea that cannot apply is a one-line error naming its field.

mod common;

use diveplane::scenario::Scenario;

#[test]
fn the_sea_scenarios_run_within_the_limits_and_repeat_bit_for_bit() {
    for name in ["physical_small", "physical_moderate"] {
        let path = common::root().join(format!("scenarios/seas/{name}.toml"));
        let s = Scenario::load(&path).unwrap();
        let a = s.run().unwrap_or_else(|f| panic!("{name}: {}", f.error));
        let b = s.run().unwrap();
        assert_eq!(a.samples.len(), b.samples.len());
        assert!(
            a.samples.iter().zip(&b.samples).all(|(x, y)| x.z.to_bits() == y.z.to_bits()),
            "{name}: not repeatable"
        );
        // The sea reached the body: nonzero excitation and fluid velocity, no fluid velocity
        // added to the kinematics (that is the paper's reading only).
        assert!(a.samples.iter().any(|x| x.f_d.abs() > 0.1 && x.zdot_f.abs() > 1e-3), "{name}: no sea");
        let camber_max = 0.04;
        assert!(a.summary.max_camber_m <= camber_max + 1e-12, "{name}: {} m of camber", a.summary.max_camber_m);
        assert!(a.summary.max_depth_error_m < 0.2, "{name}: max depth error {} m", a.summary.max_depth_error_m);
        // A different seed is a different sea.
        let other = s.file.clone();
        let mut v = toml::Value::try_from(&other).unwrap();
        diveplane::config::set_toml_path(&mut v, "sea.seed", toml::Value::Integer(7), true).unwrap();
        let c = Scenario::from_file(&path, v.try_into().unwrap()).unwrap().run().unwrap();
        assert!(c.samples.iter().zip(&a.samples).any(|(x, y)| x.z != y.z), "{name}: the seed changed nothing");
    }
    let out = common::tempdir();
    let status = common::command()
        .args(["run", "scenarios/seas/physical_small.toml", "--out"])
        .arg(out.path().join("small"))
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    assert!(out.path().join("small/summary.json").is_file());
}

/// `diveplane run FILE --set SET` into a fresh folder: (success, stderr).
fn run_with(file: &str, set: &str) -> (bool, String) {
    let out = common::tempdir();
    let o = common::command()
        .args(["run", file, "--set", set, "--out"])
        .arg(out.path().join("x"))
        .current_dir(common::root())
        .output()
        .unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn a_sea_that_cannot_apply_is_a_one_line_error_naming_its_field() {
    let cases = [
        ("scenarios/seas/physical_moderate.toml", "sea.mean_depth_m=0.2", "sea.mean_depth_m"),
        ("scenarios/seas/physical_moderate.toml", "sea.hs_m=3.0", "sea.hs_m"),
        ("scenarios/seas/physical_moderate.toml", "sea.height_m=0.1", "sea.height_m"),
        // A regular train needs its height and period.
        ("scenarios/seas/physical_moderate.toml", "sea.spectrum=\"regular\"", "sea.height_m"),
        // A 0.3 s wave is 0.14 m long: too short for slender-body strip loads.
        ("scenarios/physical/fig6_waves.toml", "sea.period_s=0.3", "slender-body"),
    ];
    for (file, set, expect) in cases {
        let (ok, err) = run_with(file, set);
        assert!(!ok, "{set} was accepted");
        assert!(err.contains(expect), "{set}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{set}: {err}");
    }
}
