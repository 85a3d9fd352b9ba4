//! Tests of the tuning procedure on a small spec: one calm training run and one held-out run
//! on a +25 % plant, 8 s each, so a tuning takes a few seconds.

use super::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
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
    let a = tune(&law, &spec, &TuneOptions { budget: 4, seed: 9, threads: 1 }, &()).unwrap();
    let b = tune(&law, &spec, &TuneOptions { budget: 4, seed: 9, threads: 2 }, &()).unwrap();
    let c = tune(&law, &spec, &TuneOptions { budget: 4, seed: 9, threads: 1 }, &()).unwrap();
    assert_eq!(a.text, b.text);
    assert_eq!(a.text, c.text);
    assert_eq!(a.train.1.to_bits(), b.train.1.to_bits());
    assert!(a.text.contains("Held out (1 runs"), "{}", a.text);
    // The header names the vehicle trained on (the law file's own) and the command run.
    assert!(a.text.contains("# Vehicle: physical ("), "{}", a.text);
    assert!(a.text.contains(&format!("#   diveplane tune {} --spec {}", law.display(), spec.display())), "{}", a.text);
    // The written file is a scenario of the same law.
    let file: ScenarioFile = toml::from_str(&a.text).unwrap();
    assert!(matches!(file.controller, ControllerSpec::CascadedPid(_)));
}

#[test]
fn a_tiny_budget_never_worsens_the_objective() {
    for law in ["pid", "eq13", "lqi"] {
        let (_dir, path, spec) = small(law);
        for budget in [1, 3] {
            let t = tune(&path, &spec, &TuneOptions { budget, seed: 5, threads: 2 }, &()).unwrap();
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

/// The newcomer's vehicle: a 2 m copy of the physical vehicle flying at 2 m/s (the
/// derivatives are nondimensional, so its loads follow from the new length and speed), in a
/// temporary folder with its foil table. Returns the folder and the vehicle's path.
fn two_metre_vehicle(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("vehicles/physical.toml")).unwrap();
    let table = root().join("vehicles/physical_foils.csv").canonicalize().unwrap();
    let text = text
        .replacen("length = { value = 1.282,", "length = { value = 2.0,", 1)
        .replacen("speed = { value = 3.6,", "speed = { value = 2.0,", 1)
        .replacen("\"physical_foils.csv\"", &format!("{:?}", table.display().to_string()), 1);
    assert!(text.contains("length = { value = 2.0,") && text.contains("speed = { value = 2.0,"));
    let path = dir.join("vehicle_2m.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Max depth error (m) of `law_text` in the Hs 0.5 m sea of seed `seed`, or the stop message.
fn sea_run(law_path: &Path, law_text: &str, seed: u64) -> Result<f64, String> {
    let mut v: toml::Value = toml::from_str(law_text).unwrap();
    let sea: toml::Value = toml::from_str(&format!("hs_m = 0.5\ntp_s = 4.0\ngamma = 3.3\nseed = {seed}")).unwrap();
    set_toml_path(&mut v, "sea", sea, true).unwrap();
    let s = Scenario::from_file(law_path, v.try_into().unwrap()).map_err(|e| e.to_string())?;
    s.run().map(|r| r.summary.max_depth_error_m).map_err(|f| f.error.to_string())
}

/// Issue 23's done-when: `tune` on the newcomer's 2 m vehicle finds gains that survive a
/// JONSWAP sea of Hs 0.5 m. The start is Eq. (13) with its sliding surface 20 times too slow
/// for this vehicle (lambda = 0.05 1/s): it holds depth only to 0.5-1.2 m in that sea. Tuned
/// on seeds 1-2 with a budget of 8 evaluations, the law must keep every held-out seed (4-6)
/// within 0.25 m of the commanded depth, 3 m below the mean surface, with no stopped run.
#[test]
fn tune_on_a_two_metre_vehicle_finds_gains_that_survive_a_half_metre_sea() {
    let dir = tempfile::tempdir().unwrap();
    let vehicle = two_metre_vehicle(dir.path());
    let text = std::fs::read_to_string(root().join("scenarios/comparison/eq13.toml")).unwrap();
    let text = text
        .replace("\"../../vehicles/physical.toml\"", &format!("{:?}", vehicle.display().to_string()))
        .replace("duration_s = 40.0", "duration_s = 25.0")
        .replacen("lambda = 1.0 ", "lambda = 0.05", 1);
    assert!(text.contains("lambda = 0.05") && text.contains("duration_s = 25.0"));
    let law = dir.path().join("eq13_2m.toml");
    std::fs::write(&law, &text).unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        "laws = [\"eq13_2m.toml\"]\nseeds = [1, 2, 4, 5, 6]\n[[condition]]\nname = \"sea_moderate\"\nsea = { hs_m = 0.5, tp_s = 4.0, gamma = 3.3 }\n[[plant]]\nname = \"nominal\"\n",
    )
    .unwrap();

    // The shipped gains record the physical vehicle's B_21; this one's is 9.71 times smaller.
    let warnings = Scenario::load(&law).unwrap().warnings;
    assert!(warnings.iter().any(|w| w.contains("set_for_b21") && w.contains("9.710 times smaller")), "{warnings:?}");
    let untuned: Vec<f64> = HELD_OUT_SEEDS.iter().map(|&s| sea_run(&law, &text, s).unwrap()).collect();
    assert!(untuned.iter().any(|&e| e > 0.5), "the start should lose the depth: {untuned:?} m");

    let t = tune(&law, &spec, &TuneOptions { budget: 8, seed: 1, threads: 2 }, &()).unwrap();
    assert_eq!(t.held_out.1 .1, 0, "no held-out run may stop:\n{}", t.text);
    assert!(t.held_out.1 .0 < t.held_out.0 .0, "held out {:?}", t.held_out);
    let body = t.text.split_once("\n\n").unwrap().1;
    assert!(body.contains("set_for_b21 = 2.91"), "the tuned gains record this vehicle's B_21:\n{body}");
    for &seed in &HELD_OUT_SEEDS {
        let e = sea_run(&law, body, seed).unwrap_or_else(|m| panic!("seed {seed} stopped: {m}"));
        assert!(e < 0.25, "seed {seed}: max depth error {e} m (untuned {untuned:?} m)\n{}", t.text);
    }
}

/// Counts the batches and runs a tuning reports; stops after `stop_after` runs.
struct Counting {
    batches: std::sync::Mutex<Vec<usize>>,
    runs: std::sync::atomic::AtomicUsize,
    stop_after: usize,
}

impl Progress for Counting {
    fn batch(&self, runs: usize) {
        self.batches.lock().unwrap().push(runs);
    }
    fn run_done(&self) {
        self.runs.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    }
    fn stopped(&self) -> bool {
        self.runs.load(std::sync::atomic::Ordering::SeqCst) >= self.stop_after
    }
}

#[test]
fn progress_sees_every_run_and_a_stop_ends_the_tuning_early() {
    let (_dir, law, spec) = small("pid");
    let options = TuneOptions { budget: 3, seed: 2, threads: 2 };
    let all = Counting { batches: Default::default(), runs: 0.into(), stop_after: usize::MAX };
    let t = tune(&law, &spec, &options, &all).unwrap();
    // Three evaluations of the one training run, then the held-out run at the start and tuned.
    assert_eq!(*all.batches.lock().unwrap(), vec![1, 1, 1, 1, 1]);
    assert_eq!(all.runs.load(std::sync::atomic::Ordering::SeqCst), 5);
    assert_eq!(t.text, tune(&law, &spec, &options, &()).unwrap().text, "feedback changes nothing");

    let early = Counting { batches: Default::default(), runs: 0.into(), stop_after: 1 };
    match tune(&law, &spec, &options, &early) {
        Err(e @ TuneError::Stopped { .. }) => {
            assert!(e.to_string().contains("pid.toml: the tuning was stopped"), "{e}")
        }
        other => panic!("expected a stop, got {:?}", other.map(|t| t.train)),
    }
    assert_eq!(early.runs.load(std::sync::atomic::Ordering::SeqCst), 1, "no run after the stop");
}
