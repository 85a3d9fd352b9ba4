//! A fuzz harness over the CLI (issue 13): proptest generates mutations of the three
//! schemas (vehicle, scenario, sweep), of the paths they name, of `--set` overrides and
//! flags, and of a sweep's output before `--resume`. Each case runs the release binary
//! under an address-space limit (`ulimit -v`, 3 GiB) and a kill-switch, and the outcome
//! must be one of: a clean one-line error naming a file or flag, a divergence naming its
//! file and time, or exit 0 with complete, finite outputs. A panic, an abort, a kill or
//! an invalid success is a failure.
//!
//! The short, seeded version runs in the normal suite (`fuzz_short`). The long mode runs
//! for N minutes and saves every failing case (its files, command and outcome) as a
//! reproducer:
//!
//! ```text
//! DIVEPLANE_FUZZ_MINUTES=30 DIVEPLANE_FUZZ_OUT=/tmp/fuzz \
//!   cargo nextest run --release -p diveplane-cli -E 'test(fuzz_long)' --run-ignored only --no-capture
//! ```
//!
//! It prints the count per outcome class and writes it to `$DIVEPLANE_FUZZ_OUT/counts.json`;
//! `DIVEPLANE_FUZZ_SEED` picks the seed and `DIVEPLANE_FUZZ_BIN` another binary.

#[path = "../common/mod.rs"]
mod common;
mod oracle;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use oracle::{classify, is_failure, Outcome, CLASSES};

/// Address-space limit of each case (KiB): the campaign's 3 GiB.
const MEMORY_KIB: u64 = 3 << 20;
/// The kill-switch against hangs. The slowest accepted input (10^7 RK4 or adaptive steps)
/// takes 12-20 s on an idle core; the machines running the suite are shared (load 3 on 2
/// cores while this was written), so this is generous.
const KILL_AFTER: Duration = Duration::from_secs(120);

/// Replacement values for a number: boundaries, non-finite, huge integers, wrong types.
const VALUES: &[&str] = &[
    "0",
    "-0.0",
    "1",
    "-1",
    "0.5",
    "2",
    "17",
    "1e3",
    "1e6",
    "1e9",
    "5e-324",
    "1e-308",
    "1e-12",
    "1e-6",
    "1e300",
    "-1e300",
    "1e308",
    "-1e308",
    "1.7e308",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "\"text\"",
    "[1, 2]",
    "true",
    "{ value = 1 }",
    // Issue 21: inline tables and lists for the new parts (a governor, a sea, a paper value).
    "{ period_s = 1e-9 }",
    "{ enabled = false, margin = nan }",
    "{ hs_m = 25.0 }",
    "[25.0]",
    "[]",
    "[0.5, \"printed\"]",
];

/// Keys a `--set` may aim at (and some it may not).
const SET_KEYS: &[&str] = &[
    "command.lambda_c",
    "command.target_depth_m",
    "command.governor.margin",
    "controller.k1",
    "controller.k2",
    "controller.lambda_0",
    "controller.switching.epsilon",
    "controller.theta_star_deg",
    "controller.theta_step_deg",
    "controller.depth.mu",
    "controller.pitch.a_gain",
    "initial.z_m",
    "initial.theta_rad",
    "simulation.duration_s",
    "simulation.sample_s",
    "simulation.step_s",
    "simulation.max_step_s",
    "simulation.rtol",
    "waves.frequency_rad_s",
    "waves.decay_per_m",
    "waves.force_amplitude_n",
    "foils.frequency_hz",
    "foils.st_star",
    "foils.a_max_m",
    "plant.scale.z_w",
    "plant.scale.m_q",
    "plant.scale.mass",
    "actuators.camber_max_m",
    "actuators.camber_lag_s",
    "paper.max_camber_m.value",
    "sea.hs_m",
    // Issue 21: seas, actuators, limits, PID/cascaded PID/LQI, governor, switching, inline tables.
    "sea",
    "sea.tp_s",
    "sea.components",
    "sea.heading_deg",
    "command.governor",
    "command.governor.period_s",
    "controller.bandwidth_rad_s",
    "controller.theta_max_rad",
    "controller.kp",
    "controller.tau_d_s",
    "controller.integral_max_m_s",
    "controller.max_depth_error_m",
    "controller.max_pitch_rad",
    "controller.max_camber_m",
    "controller.switching",
    "controller.pitch.extra",
    "foils.st_max",
    "actuators.camber_rate_max_m_s",
    "paper.max_camber_m",
    "nonsense.key",
];

/// The number of scenario templates of [`Job::Run`].
const TEMPLATES: usize = 8;

/// The templates a [`Job::Sweep`] sweeps over: the Fig. 3 wave base, the PID law on the
/// physical vehicle, and a sea on the physical vehicle.
const SWEEP_TEMPLATES: [usize; 3] = [2, 3, 6];

/// Scenario keys a sweep's extra `[[grid]]` axis may aim at (issue 21: the new parts).
const SWEEP_KEYS: &[&str] = &[
    "sea.hs_m",
    "sea.tp_s",
    "sea.seed",
    "command.governor.period_s",
    "command.governor.margin",
    "actuators.camber_max_m",
    "actuators.camber_lag_s",
    "actuators.camber_rate_max_m_s",
    "controller.bandwidth_rad_s",
    "controller.k1",
    "foils.st_max",
    "simulation.sample_s",
    "plant.scale",
    "nonsense.key",
];

/// The files a case writes, which its mutations may aim at (`Case::file`): the paper
/// vehicle, the scenario, the sweep, and the physical vehicle with its foil table (issue
/// 21: its `[actuators]`, `[sensors]` and the table CSV).
const FILES: [&str; 5] = ["vehicle.toml", "scenario.toml", "sweep.toml", "physical.toml", "physical_foils.csv"];

/// What a path field is replaced by.
const PATHS: &[&str] =
    &["/dev/null", "/dev/zero", ".", "missing.toml", "scenario.toml", "sweep.toml", "vehicle.toml", ""];

#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the `pick`-th number of the file with `VALUES[value]`, or scale it.
    Number { pick: usize, value: usize, scale: Option<f64> },
    /// Delete a line.
    DropLine { pick: usize },
    /// Repeat a line (a duplicate key).
    DupLine { pick: usize },
    /// Replace the `pick`-th quoted path (`vehicle`, `base`, `table`) with `PATHS[to]`.
    Path { pick: usize, to: usize },
}

#[derive(Clone, Debug)]
enum Job {
    /// `run` a scenario (0: Fig. 3, 1: combined control, 2: the sweep base with dopri5;
    /// issue 21: 3-5 the PID, cascaded-PID and LQI comparison laws, 6 a sea on the physical
    /// vehicle with its foil table, 7 Eq. 13 on its vehicle computer with sensors and EKF).
    Run { template: usize },
    /// `analyze` the vehicle, optionally with the pitch model and its flags.
    Analyze { pitch: Option<(usize, usize)> },
    /// `calibrate` Fig. 3 to a target.
    Calibrate { target: usize },
    /// `sweep` a small sweep of `SWEEP_TEMPLATES[template]`, with a thread count, and with
    /// a grid over `SWEEP_KEYS[key]` at two of `VALUES` when `axis` is given.
    Sweep { threads: usize, template: usize, axis: Option<(usize, usize, usize)> },
    /// A small sweep stopped after `stop` batches, its output damaged, then `--resume`d.
    Resume { stop: usize, damage: Damage },
}

#[derive(Clone, Debug)]
enum Damage {
    Truncate { part: usize, keep: f64 },
    CopyOver { from: usize, to: usize },
    Garbage { part: usize, seed: u64 },
    ManifestNumber { value: usize },
    Temporary,
}

#[derive(Clone, Debug)]
struct Case {
    job: Job,
    /// Which of `FILES` the mutations apply to.
    file: usize,
    mutations: Vec<Mutation>,
    sets: Vec<(usize, usize)>,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), 0..VALUES.len(), prop::option::of(prop_oneof![Just(-1.0), Just(1e-3), Just(1e3), Just(1e6), -10.0..10.0f64]))
            .prop_map(|(pick, value, scale)| Mutation::Number { pick, value, scale }),
        1 => any::<usize>().prop_map(|pick| Mutation::DropLine { pick }),
        1 => any::<usize>().prop_map(|pick| Mutation::DupLine { pick }),
        1 => (any::<usize>(), 0..PATHS.len()).prop_map(|(pick, to)| Mutation::Path { pick, to }),
    ]
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (0..2usize, 0.0..1.0f64).prop_map(|(part, keep)| Damage::Truncate { part, keep }),
        (0..2usize, 0..2usize).prop_map(|(from, to)| Damage::CopyOver { from, to }),
        (0..2usize, any::<u64>()).prop_map(|(part, seed)| Damage::Garbage { part, seed }),
        (0..VALUES.len()).prop_map(|value| Damage::ManifestNumber { value }),
        Just(Damage::Temporary),
    ]
}

fn job() -> impl Strategy<Value = Job> {
    prop_oneof![
        5 => (0..TEMPLATES).prop_map(|template| Job::Run { template }),
        2 => prop::option::of((0..VALUES.len(), 0..3usize)).prop_map(|pitch| Job::Analyze { pitch }),
        1 => (0..VALUES.len()).prop_map(|target| Job::Calibrate { target }),
        2 => (0..5usize, 0..SWEEP_TEMPLATES.len(), prop::option::of((0..SWEEP_KEYS.len(), 0..VALUES.len(), 0..VALUES.len())))
            .prop_map(|(threads, template, axis)| Job::Sweep { threads, template, axis }),
        2 => (0..2usize, damage()).prop_map(|(stop, damage)| Job::Resume { stop, damage }),
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (
        job(),
        0..FILES.len(),
        prop::collection::vec(mutation(), 0..3),
        prop::collection::vec((0..SET_KEYS.len(), 0..VALUES.len()), 0..2),
    )
        .prop_map(|(job, file, mutations, sets)| Case { job, file, mutations, sets })
}

/// Spans of the numbers of a TOML text (outside strings and comments, not part of a key).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let (mut i, mut in_str, mut in_comment) = (0, false, false);
    while i < b.len() {
        let c = b[i];
        if in_comment {
            in_comment = c != b'\n';
        } else if in_str {
            in_str = c != b'"';
        } else if c == b'"' {
            in_str = true;
        } else if c == b'#' {
            in_comment = true;
        } else if (c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'))
        {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i])) {
                i += 1;
            }
            spans.push((start, i));
            continue;
        }
        i += 1;
    }
    spans
}

fn apply(text: &str, m: &Mutation) -> String {
    match *m {
        Mutation::Number { pick, value, scale } => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, z) = spans[pick % spans.len()];
            let line_start = text[..a].rfind('\n').map_or(0, |p| p + 1);
            let counts = ["samples", "batch_size"].iter().any(|k| text[line_start..].starts_with(k));
            let new = match (scale, text[a..z].replace('_', "").parse::<f64>()) {
                // A count is replaced, never scaled: a sweep of millions of runs is work, not a bug.
                (Some(f), Ok(v)) if !counts => format!("{:e}", v * f),
                _ if counts => {
                    ["0", "1", "3", "-1", "1.5", "1e300", "9223372036854775807", "\"x\""][value % 8].to_string()
                }
                _ => VALUES[value].to_string(),
            };
            format!("{}{new}{}", &text[..a], &text[z..])
        }
        Mutation::DropLine { pick } | Mutation::DupLine { pick } => {
            let lines: Vec<&str> = text.lines().collect();
            let k = pick % lines.len().max(1);
            let mut out = Vec::new();
            for (i, l) in lines.iter().enumerate() {
                if i != k || matches!(m, Mutation::DupLine { .. }) {
                    out.push(*l);
                }
                if i == k && matches!(m, Mutation::DupLine { .. }) {
                    out.push(*l);
                }
            }
            out.join("\n") + "\n"
        }
        Mutation::Path { pick, to } => {
            let keys = ["vehicle = \"", "base = \"", "table = \""];
            let found: Vec<usize> =
                keys.iter().flat_map(|k| text.match_indices(k).map(move |(i, _)| i + k.len())).collect();
            if found.is_empty() {
                return text.to_string();
            }
            let a = found[pick % found.len()];
            let z = a + text[a..].find('"').unwrap_or(0);
            format!("{}{}{}", &text[..a], PATHS[to], &text[z..])
        }
    }
}

/// The binary under test: `DIVEPLANE_FUZZ_BIN` (e.g. a copy, so that a long run is not
/// disturbed by a rebuild), else the one cargo built.
fn binary() -> PathBuf {
    std::env::var_os("DIVEPLANE_FUZZ_BIN").map_or_else(common::bin, PathBuf::from)
}

/// Runs the binary under the limits.
fn exec(dir: &Path, args: &[String]) -> (Option<i32>, bool, String, String) {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(binary())
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh");
    // Drain the pipes on threads so a chatty child cannot block on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut so, &mut v);
        v
    });
    let t_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut se, &mut v);
        v
    });
    let t0 = Instant::now();
    let mut killed = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > KILL_AFTER {
            let _ = child.kill();
            killed = true;
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stdout = String::from_utf8_lossy(&t_out.join().unwrap_or_default()).into_owned();
    let stderr = String::from_utf8_lossy(&t_err.join().unwrap_or_default()).into_owned();
    (status.code(), killed, stdout, stderr)
}

/// The small sweep of the harness: 1 plant x 2 wave amplitudes, one run per batch (a mutated
/// base can make each run take up to the step budget, so the sweep is kept small).
fn sweep_text(axis: Option<(usize, usize, usize)>) -> String {
    let mut text = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml"))
        .unwrap()
        .replace("base = \"base_fig3_waves.toml\"", "base = \"scenario.toml\"")
        .replace("samples = 1000", "samples = 1")
        .replace("batch_size = 500", "batch_size = 1");
    if let Some((key, a, b)) = axis {
        text.push_str(&format!(
            "\n[[grid]]\nname = \"{}\"\nmode = \"absolute\"\nvalues = [{}, {}]\n",
            SWEEP_KEYS[key], VALUES[a], VALUES[b]
        ));
    }
    text
}

/// Writes the case's files into `dir` and returns the command line.
fn prepare(case: &Case, dir: &Path) -> Vec<String> {
    let templates: [PathBuf; TEMPLATES] = [
        common::paper_scenario("fig3_nominal"),
        common::root().join("scenarios/combined/pitch_setpoint.toml"),
        common::root().join("sweeps/base_fig3_waves.toml"),
        common::root().join("scenarios/comparison/pid.toml"),
        common::root().join("scenarios/comparison/cascaded_pid.toml"),
        common::root().join("scenarios/comparison/lqi.toml"),
        common::root().join("scenarios/seas/physical_small.toml"),
        common::root().join("scenarios/vehicle_computer/eq13.toml"),
    ];
    // The physical vehicle and its foil table are copied beside the scenario, as
    // `physical.toml` (whose `table` names the copy), for their own mutations.
    let physical = "vehicle = \"physical.toml\"";
    let template = match case.job {
        Job::Run { template } => template,
        Job::Sweep { template, .. } => SWEEP_TEMPLATES[template],
        Job::Resume { .. } => 2,
        _ => 0,
    };
    let axis = match case.job {
        Job::Sweep { axis, .. } => axis,
        _ => None,
    };
    let scenario = std::fs::read_to_string(&templates[template])
        .unwrap()
        .replace("vehicle = \"../../vehicles/paper.toml\"", "vehicle = \"vehicle.toml\"")
        .replace("vehicle = \"../vehicles/paper.toml\"", "vehicle = \"vehicle.toml\"")
        .replace("vehicle = \"../../vehicles/physical.toml\"", physical)
        // Shorter runs, so that more cases fit in a minute; the limits are unchanged.
        .replace("duration_s = 40.0", "duration_s = 8.0")
        .replace("duration_s = 60.0", "duration_s = 8.0");
    let vehicle = |name: &str| std::fs::read_to_string(common::root().join("vehicles").join(name)).unwrap();
    let mut files =
        [vehicle("paper.toml"), scenario, sweep_text(axis), vehicle("physical.toml"), vehicle("physical_foils.csv")];
    for m in &case.mutations {
        files[case.file] = apply(&files[case.file], m);
    }
    for (name, text) in FILES.iter().zip(&files) {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let sets: Vec<String> =
        case.sets.iter().flat_map(|&(k, v)| ["--set".to_string(), format!("{}={}", SET_KEYS[k], VALUES[v])]).collect();
    let a = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match &case.job {
        Job::Run { .. } => [a(&["run", "scenario.toml", "--out", "out"]), sets].concat(),
        Job::Analyze { pitch: None } => a(&["analyze", "vehicle.toml"]),
        Job::Analyze { pitch: Some((v, flag)) } => {
            let flag = ["--frequency-hz", "--st-star", "--theta-star-deg"][*flag];
            a(&["analyze", "vehicle.toml", "--pitch-model", flag, VALUES[*v]])
        }
        Job::Calibrate { target } => {
            [a(&["calibrate", "scenario.toml", "--target-camber-mm", VALUES[*target]]), sets].concat()
        }
        Job::Sweep { threads, .. } => {
            let t = ["1", "2", "0", "18446744073709551615", "-3"][*threads];
            a(&["sweep", "sweep.toml", "--out", "out", "--threads", t])
        }
        Job::Resume { .. } => a(&["sweep", "sweep.toml", "--out", "out", "--resume", "--threads", "2"]),
    }
}

/// For a resume case: the interrupted sweep, then the damage, before the command runs.
fn damage_output(case: &Case, dir: &Path) {
    let Job::Resume { stop, damage } = &case.job else { return };
    let _ = exec(
        dir,
        &[
            "sweep".into(),
            "sweep.toml".into(),
            "--out".into(),
            "out".into(),
            "--stop-after-batches".into(),
            stop.to_string(),
        ],
    );
    let part = |b: usize| dir.join("out/parts").join(format!("batch-{b:06}.parquet"));
    match *damage {
        Damage::Truncate { part: b, keep } => {
            if let Ok(bytes) = std::fs::read(part(b)) {
                let n = (bytes.len() as f64 * keep) as usize;
                std::fs::write(part(b), &bytes[..n.min(bytes.len())]).unwrap();
            }
        }
        Damage::CopyOver { from, to } => {
            let _ = std::fs::copy(part(from), part(to));
        }
        Damage::Garbage { part: b, seed } => {
            if let Ok(mut bytes) = std::fs::read(part(b)) {
                let len = bytes.len().max(1);
                for k in 0..8u64 {
                    let i = (seed.wrapping_mul(k + 1).rotate_left(17) as usize) % len;
                    if let Some(x) = bytes.get_mut(i) {
                        *x ^= 0x5a;
                    }
                }
                std::fs::write(part(b), bytes).unwrap();
            }
        }
        Damage::ManifestNumber { value } => {
            let p = dir.join("out/sweep.json");
            if let Ok(text) = std::fs::read_to_string(&p) {
                std::fs::write(&p, text.replacen("\"total\": 2", &format!("\"total\": {}", VALUES[value]), 1)).unwrap();
            }
        }
        Damage::Temporary => {
            let _ = std::fs::create_dir_all(dir.join("out/parts"));
            std::fs::write(dir.join("out/parts/.batch-000001.parquet.tmp777"), b"half").unwrap();
            std::fs::write(dir.join("out/.influence.tmp777.png"), b"half").unwrap();
        }
    }
}

/// Runs one case in a fresh folder; returns the outcome and the command line.
fn run_case(case: &Case) -> (Outcome, Vec<String>, tempfile::TempDir) {
    let dir = common::tempdir();
    let args = prepare(case, dir.path());
    damage_output(case, dir.path());
    let (code, killed, stdout, stderr) = exec(dir.path(), &args);
    (classify(&case.job, dir.path(), code, killed, &stdout, &stderr), args, dir)
}

fn save_reproducer(root: &Path, n: usize, case: &Case, args: &[String], outcome: &Outcome, dir: &Path) {
    let to = root.join(format!("{:05}-{}", n, outcome.class));
    std::fs::create_dir_all(&to).unwrap();
    for name in FILES {
        let _ = std::fs::copy(dir.join(name), to.join(name));
    }
    let text = format!("{case:?}\n\ncd <this folder> && diveplane {}\n\n{}\n", args.join(" "), outcome.detail);
    std::fs::write(to.join("case.txt"), text).unwrap();
}

/// The seeded short run of the normal suite: every case must be a clean outcome.
#[test]
fn fuzz_short() {
    let config = Config { cases: 200, failure_persistence: None, max_shrink_iters: 16, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[13; 32]));
    let counts: std::cell::RefCell<BTreeMap<&str, usize>> = Default::default();
    let result = runner.run(&case(), |case| {
        let (outcome, args, _dir) = run_case(&case);
        *counts.borrow_mut().entry(outcome.class).or_default() += 1;
        prop_assert!(!is_failure(outcome.class), "{}: diveplane {}\n{}", outcome.class, args.join(" "), outcome.detail);
        Ok(())
    });
    eprintln!("fuzz_short outcomes: {:?}", counts.borrow());
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// The long mode: `DIVEPLANE_FUZZ_MINUTES` minutes (default 1), reproducers and counts in
/// `DIVEPLANE_FUZZ_OUT` (default `target/fuzz`), seed `DIVEPLANE_FUZZ_SEED` (default 1).
#[test]
#[ignore = "long; run with DIVEPLANE_FUZZ_MINUTES (see the module doc)"]
fn fuzz_long() {
    let minutes: f64 = std::env::var("DIVEPLANE_FUZZ_MINUTES").ok().and_then(|v| v.parse().ok()).unwrap_or(1.0);
    let seed: u64 = std::env::var("DIVEPLANE_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let out =
        std::env::var_os("DIVEPLANE_FUZZ_OUT").map(PathBuf::from).unwrap_or_else(|| common::root().join("target/fuzz"));
    std::fs::create_dir_all(&out).unwrap();
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &bytes));
    let strategy = case();
    let mut counts: BTreeMap<&str, usize> = CLASSES.iter().map(|c| (*c, 0)).collect();
    let t0 = Instant::now();
    let mut n = 0;
    while t0.elapsed().as_secs_f64() < minutes * 60.0 {
        let case = strategy.new_tree(&mut runner).unwrap().current();
        let (outcome, args, dir) = run_case(&case);
        *counts.entry(outcome.class).or_default() += 1;
        if is_failure(outcome.class) {
            save_reproducer(&out, n, &case, &args, &outcome, dir.path());
        }
        n += 1;
        // After every case, so that a campaign stopped early still leaves its table.
        write_counts(&out, n, t0.elapsed().as_secs_f64(), seed, &counts, false);
    }
    let summary = write_counts(&out, n, t0.elapsed().as_secs_f64(), seed, &counts, true);
    eprintln!("{summary}");
    let failures: usize = counts.iter().filter(|(c, _)| is_failure(c)).map(|(_, n)| n).sum();
    assert_eq!(failures, 0, "failing cases saved in {}", out.display());
}

/// Writes the campaign's table to `out/counts.json` (`finished` false while it runs).
fn write_counts(
    out: &Path,
    cases: usize,
    seconds: f64,
    seed: u64,
    counts: &BTreeMap<&str, usize>,
    finished: bool,
) -> serde_json::Value {
    let summary = serde_json::json!({
        "cases": cases,
        "seconds": seconds,
        "seed": seed,
        "finished": finished,
        "counts": counts,
    });
    std::fs::write(out.join("counts.json"), serde_json::to_vec_pretty(&summary).unwrap()).unwrap();
    summary
}
