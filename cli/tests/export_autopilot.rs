//! `diveplane export-autopilot`: the image it writes reads back into the very law the
//! scenario flies, and what it cannot export it refuses by name.

mod common;

use diveplane::control::{DepthInput, DepthLaw, DorsalOnlyController, FoilForcing};
use diveplane::scenario::Scenario;
use diveplane_cli::commands::export_autopilot::image_from_scenario;
use diveplane_core::image::{AutopilotImage, EstimatorImage};
use std::path::PathBuf;

fn scenario(rel: &str) -> PathBuf {
    common::root().join(rel)
}

#[test]
fn the_image_builds_the_scenarios_own_law_bit_for_bit() {
    let dir = common::tempdir();
    let out = dir.path().join("autopilot.bin");
    let path = scenario("scenarios/paper/fig3_nominal.toml");
    let run = common::cli(&[
        "export-autopilot",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--period-s",
        "0.02",
        "--set",
        "actuators.camber_max_m=0.03",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("law dorsal_only, estimator ekf, period 0.02 s, camber limit 0.03 m"), "{stdout}");
    let bytes = std::fs::read(&out).unwrap();
    let image = AutopilotImage::from_bytes(&bytes).unwrap();
    assert_eq!(image.period_s, 0.02);
    assert_eq!(image.camber_max_m, 0.03);
    assert!(matches!(image.estimator, EstimatorImage::Ekf(s) if s == Default::default()));
    let pilot = image.build().unwrap();

    let s = Scenario::load(&path).unwrap();
    let controller = s.closed_loop.depth_law().downcast_ref::<DorsalOnlyController>().unwrap();
    assert_eq!(&image.plant, controller.law().model());
    assert_eq!(
        image,
        image_from_scenario(&s, Some(0.02))
            .map(|mut i| {
                i.camber_max_m = 0.03;
                i
            })
            .unwrap()
    );
    // The same commands at a spread of states and references, to the bit.
    for k in 0..50 {
        let t = k as f64 * 0.1;
        let x = [0.5 * t.sin(), 0.05 * (2.0 * t).cos(), 0.02 * (3.0 * t).sin(), 0.01 * t.cos()];
        let aux = [0.01 * t];
        let input = DepthInput {
            t,
            x,
            aux: &aux,
            reference: [0.3, 0.01, -0.001, 0.0],
            foil: FoilForcing::default(),
            camber_max: 0.03,
            sin_cos_theta: None,
        };
        let (mut r1, mut r2) = ([0.0], [0.0]);
        let want = controller.command(&input, &mut r1).unwrap();
        let got = pilot.law().command(&input, &mut r2).unwrap();
        assert_eq!(got, want);
        assert_eq!(r1[0].to_bits(), r2[0].to_bits());
    }
}

#[test]
fn other_laws_and_bad_periods_are_refused_by_name() {
    let dir = common::tempdir();
    let out = dir.path().join("autopilot.bin");
    let pid = scenario("scenarios/comparison/pid.toml");
    let run = common::cli(&["export-autopilot", pid.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("supports the dorsal-only controller") && stderr.contains("depth_pid"), "{stderr}");
    let fig3 = scenario("scenarios/paper/fig3_nominal.toml");
    let run =
        common::cli(&["export-autopilot", fig3.to_str().unwrap(), "--out", out.to_str().unwrap(), "--period-s=0"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("control period"));
    assert!(!out.exists());
}
