//! The baseline laws built from their files (`scenario/laws/{pid,cascaded_pid,lqi}.rs`):
//! every knob out of range is refused by name, the defaults and the tuning rule's own gains
//! written out leave runs bit-identical, and the reference feed-forward changes them.

use diveplane::scenario::Scenario;
use std::path::PathBuf;

fn law(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/comparison")).join(format!("{name}.toml"))
}
fn load(name: &str, set: &[(&str, &str)]) -> Result<Scenario, String> {
    let set: Vec<(String, String)> = set.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    Scenario::load_with_overrides(&law(name), &set).map_err(|e| e.to_string())
}

#[test]
fn every_new_knob_out_of_range_is_refused_naming_its_field() {
    let cases = [
        ("pid", "controller.kp", "nan"),
        ("pid", "controller.ki", "1e7"),
        ("pid", "controller.kd", "inf"),
        ("pid", "controller.kq", "-2e6"),
        ("pid", "controller.ktheta", "nan"),
        ("pid", "controller.tau_d_s", "0.0"),
        ("pid", "controller.tau_d_s", "11.0"),
        ("pid", "controller.integral_max_m_s", "-1.0"),
        ("pid", "controller.bandwidth_rad_s", "0.0"),
        ("cascaded_pid", "controller.kpz", "nan"),
        ("cascaded_pid", "controller.kiz", "1e9"),
        ("cascaded_pid", "controller.kpt", "inf"),
        ("cascaded_pid", "controller.kdt", "nan"),
        ("cascaded_pid", "controller.kw", "-1e7"),
        ("cascaded_pid", "controller.theta_max_rad", "1.6"),
        ("cascaded_pid", "controller.integral_max_m_s", "0.0"),
        ("lqi", "controller.max_pitch_rad", "0.0"),
        ("lqi", "controller.integral_max_m_s", "nan"),
        ("eq13", "controller.feedforward", "\"none\""),
    ];
    for (file, key, value) in cases {
        let e = load(file, &[(key, value)]).err().unwrap_or_else(|| panic!("{file}: {key} = {value} accepted"));
        assert!(e.contains(key) && !e.contains('\n') && e.contains(&format!("{file}.toml")), "{key} = {value}: {e}");
    }
    let e = load("lqi", &[("controller.feedforward", "\"sometimes\"")]).unwrap_err();
    assert!(e.contains("feedforward") && !e.contains('\n'), "{e}");
}

#[test]
fn default_feedforward_and_explicit_rule_gains_leave_runs_bit_identical() {
    let short = ("simulation.duration_s", "6.0");
    for (file, explicit) in [
        ("pid", vec![("controller.feedforward", "\"none\""), ("controller.anti_windup", "true")]),
        ("cascaded_pid", vec![("controller.feedforward", "\"none\"")]),
        ("lqi", vec![("controller.feedforward", "\"none\"")]),
    ] {
        let a = load(file, &[short]).unwrap().run().unwrap();
        let mut set = vec![short];
        set.extend(explicit);
        let b = load(file, &set).unwrap().run().unwrap();
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!((x.z.to_bits(), x.delta.to_bits()), (y.z.to_bits(), y.delta.to_bits()), "{file}");
        }
    }
    // The rule's own gains written out give the same law, to the bit.
    let s = load("pid", &[short]).unwrap();
    let g = *diveplane::control::pid::DepthPid::tuned(&s.analysis, 0.5).unwrap().gains();
    let (kp, ki, kd, kq, kt, td) = (
        format!("{:e}", g.kp),
        format!("{:e}", g.ki),
        format!("{:e}", g.kd),
        format!("{:e}", g.kq),
        format!("{:e}", g.ktheta),
        format!("{:e}", g.tau_d),
    );
    let b = load(
        "pid",
        &[
            short,
            ("controller.kp", &kp),
            ("controller.ki", &ki),
            ("controller.kd", &kd),
            ("controller.kq", &kq),
            ("controller.ktheta", &kt),
            ("controller.tau_d_s", &td),
        ],
    )
    .unwrap()
    .run()
    .unwrap();
    let a = s.run().unwrap();
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(x.z.to_bits(), y.z.to_bits());
    }
}

#[test]
fn the_reference_feedforward_changes_the_baselines() {
    for file in ["pid", "cascaded_pid", "lqi"] {
        let short = ("simulation.duration_s", "10.0");
        let a = load(file, &[short]).unwrap().run().unwrap();
        let b = load(file, &[short, ("controller.feedforward", "\"reference\"")]).unwrap().run().unwrap();
        assert_ne!(a.summary.max_depth_error_m, b.summary.max_depth_error_m, "{file}");
    }
}
