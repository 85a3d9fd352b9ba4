//! Tests of `diveplane tune` on a small spec: one calm training run and one held-out run
//! on a +25 % plant, 8 s each, so a tuning takes a few seconds.

use super::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A spec and a short copy of a comparison law in a temporary folder.
fn small(law: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(format!("scenarios/comparison/{law}.toml"))).unwrap();
    let vehicle = root().join("vehicles/physical.toml").canonicalize().unwrap();
    let text = text
        .replace("\"../../vehicles/physical.toml\"", &format!("{:?}", vehicle.display().to_string()))
        .replace("duration_s = 40.0", "duration_s = 8.0");
    let law_path = dir.path().join(format!("{law}.toml"));
    std::fs::write(&law_path, text).unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        format!("laws = [\"{law}.toml\"]\nseeds = [1]\n[[condition]]\nname = \"calm\"\n[[plant]]\nname = \"nominal\"\n[[plant]]\nname = \"plus25\"\nscale = {{ z_w = 1.25, m_w = 1.25 }}\n"),
    )
    .unwrap();
    (dir, law_path, spec)
}

#[test]
fn tuning_is_deterministic_for_a_seed_and_any_thread_count() {
    let (_dir, law, spec) = small("cascaded_pid");
    let a = tune(&law, &spec, 4, 9, 1).unwrap();
    let b = tune(&law, &spec, 4, 9, 2).unwrap();
    let c = tune(&law, &spec, 4, 9, 1).unwrap();
    assert_eq!(a.text, b.text);
    assert_eq!(a.text, c.text);
    assert_eq!(a.train.1.to_bits(), b.train.1.to_bits());
    assert!(a.text.contains("Held out (1 runs"), "{}", a.text);
    // The header names the vehicle trained on (the law file's own) and the command run.
    assert!(a.text.contains("# Vehicle: physical ("), "{}", a.text);
    assert!(a.text.contains(&format!("#   diveplane tune {} --spec {}", law.display(), spec.display())), "{}", a.text);
    // The written file is a scenario of the same law.
    let file: diveplane::scenario::ScenarioFile = toml::from_str(&a.text).unwrap();
    assert!(matches!(file.controller, ControllerSpec::CascadedPid(_)));
}

#[test]
fn a_tiny_budget_never_worsens_the_objective() {
    for law in ["pid", "eq13", "lqi"] {
        let (_dir, path, spec) = small(law);
        for budget in [1, 3] {
            let t = tune(&path, &spec, budget, 5, 2).unwrap();
            assert!(t.train.1 <= t.train.0, "{law}, budget {budget}: {:?}", t.train);
            assert!(t.train.0.is_finite() && t.train.0 < FAILED_RUN_COST, "{law}: the start point should finish");
        }
    }
}

#[test]
fn parameters_map_onto_their_bounds_and_back() {
    let p = Parameter::gain("controller.kp", -0.02);
    assert!((p.value(p.unit()) + 0.02).abs() < 1e-15);
    assert!((p.value(0.0) + 0.0002).abs() < 1e-15 && (p.value(1.0) + 2.0).abs() < 1e-12);
    let b = Parameter::bounded("controller.tau_d_s", 5.0, 1e-3, 1.0);
    assert_eq!(b.unit(), 1.0);
}

#[test]
fn a_failed_run_costs_the_stated_penalty() {
    assert_eq!(run_cost(&Err("diverged".into())), FAILED_RUN_COST);
    assert!((run_cost(&Ok((0.02, 0.004, 0.04))) - 2.1).abs() < 1e-12);
}
