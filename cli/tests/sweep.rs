//! Sweeps: bit-identical results across thread counts and shards, resume after an
//! interruption, merge that rejects missing or duplicated ids, and bad sweep files.

mod common;

use common::{cli, s};
use diveplane_sweep::store::read_table;
use diveplane_sweep::{layout_of, Manifest, Shard, SweepOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A small sweep (6 samples x 2 grid points, batches of 4) over the sweep base.
fn small_sweep(dir: &Path) -> PathBuf {
    let base = common::root().join("sweeps/base_fig3_waves.toml");
    let text = format!(
        r#"name = "small"
base = {base:?}
samples = 6
seed = 7
batch_size = 4

[[parameter]]
name = "plant.m_w"
distribution = "uniform"
mode = "relative"
low = -0.25
high = 0.25

[[parameter]]
name = "waves.moment_phase_deg"
distribution = "normal"
mode = "absolute"
mean = 70.0
std = 30.0

[[grid]]
name = "waves.amplitude_scale"
mode = "absolute"
values = [0.0, 1.0]
"#,
        base = base.to_str().unwrap()
    );
    let p = dir.join("small.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn opts(out: PathBuf, threads: usize, shard: Shard) -> SweepOptions {
    SweepOptions {
        out,
        threads: Some(threads),
        shard,
        resume: false,
        csv: true,
        progress: None,
        stop: None,
        stop_after_batches: None,
    }
}

fn manifest(dir: &Path) -> Manifest {
    serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap()
}

#[test]
fn results_are_bit_identical_across_threads_and_shards() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let whole = Shard { index: 0, count: 1 };
    let one = dir.path().join("t1");
    let two = dir.path().join("t2");
    diveplane_sweep::run(&sweep, &opts(one.clone(), 1, whole)).unwrap();
    diveplane_sweep::run(&sweep, &opts(two.clone(), 2, whole)).unwrap();
    assert_eq!(std::fs::read(one.join("runs.parquet")).unwrap(), std::fs::read(two.join("runs.parquet")).unwrap());
    assert_eq!(std::fs::read(one.join("runs.csv")).unwrap(), std::fs::read(two.join("runs.csv")).unwrap());
    let shards: Vec<PathBuf> = (0..3).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        diveplane_sweep::run(&sweep, &opts(s.clone(), 2, Shard { index: k as u64, count: 3 })).unwrap();
    }
    let merged = dir.path().join("merged");
    diveplane_sweep::merge(&shards, &merged).unwrap();
    let layout = layout_of(&manifest(&one));
    let a = read_table(&one.join("runs.parquet"), &layout).unwrap();
    let b = read_table(&merged.join("runs.parquet"), &layout).unwrap();
    assert_eq!(a.len(), 12);
    let bits = |rows: &[diveplane_sweep::store::Row]| -> Vec<(u64, Vec<u64>, Vec<Option<u64>>)> {
        rows.iter()
            .map(|r| {
                (
                    r.id,
                    r.params.iter().map(|v| v.to_bits()).collect(),
                    r.metrics.iter().map(|m| m.map(f64::to_bits)).collect(),
                )
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(a.iter().all(|r| r.status == diveplane_sweep::store::Status::Ok));
    // Runs 2m and 2m + 1 share sample m's draws; the grid point differs.
    assert_eq!(a[0].params[0], a[1].params[0]);
    assert_eq!((a[0].params[2], a[1].params[2]), (0.0, 1.0));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"], 12);
    for key in ["min", "p05", "p50", "p95", "max"] {
        assert!(summary["metrics"]["max_depth_error_m"][key].is_number());
    }
    assert_eq!(summary["failure_rate"]["plant.m_w"].as_array().unwrap().len(), 10);
    // The library gives the figures' panels; the CLI draws them (tested in cli_sweep_draws_its_figures).
    let manifest: Manifest = serde_json::from_slice(&std::fs::read(one.join("sweep.json")).unwrap()).unwrap();
    let layout = layout_of(&manifest);
    let rows = read_table(&one.join("runs.parquet"), &layout).unwrap();
    let stats: diveplane_sweep::stats::SweepSummary =
        diveplane_sweep::stats::SweepSummary::new(&manifest.name, &layout, &rows);
    let figures = stats.figure_panels(&layout, &rows);
    assert_eq!(figures.iter().map(|f| f.0).collect::<Vec<_>>(), ["histograms", "influence"]);
    assert!(figures.iter().all(|f| f.2.iter().all(|p| p.series.iter().all(|s| !s.points.is_empty()))));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_result() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let whole = Shard { index: 0, count: 1 };
    let reference = dir.path().join("ref");
    diveplane_sweep::run(&sweep, &opts(reference.clone(), 2, whole)).unwrap();
    let out = dir.path().join("cut");
    let mut o = opts(out.clone(), 2, whole);
    o.stop_after_batches = Some(1);
    let err = diveplane_sweep::run(&sweep, &o).unwrap_err();
    assert!(err.to_string().contains("--resume"), "{err}");
    let parts: Vec<_> = std::fs::read_dir(out.join("parts")).unwrap().collect();
    assert_eq!(parts.len(), 1, "the finished batch is on disk");
    let layout = layout_of(&manifest(&out));
    let first = read_table(&out.join("parts/batch-000000.parquet"), &layout).unwrap();
    assert_eq!(first.iter().map(|r| r.id).collect::<Vec<_>>(), vec![0, 1, 2, 3], "a valid file with the first batch");
    // Without --resume the directory is refused; with it only the missing ids run.
    assert!(diveplane_sweep::run(&sweep, &opts(out.clone(), 2, whole)).unwrap_err().to_string().contains("--resume"));
    let mut r = opts(out.clone(), 1, whole);
    r.resume = true;
    diveplane_sweep::run(&sweep, &r).unwrap();
    assert_eq!(
        std::fs::read(reference.join("runs.parquet")).unwrap(),
        std::fs::read(out.join("runs.parquet")).unwrap()
    );
    // --resume with a different sweep is refused and changes nothing.
    let other = dir.path().join("other.toml");
    std::fs::write(&other, std::fs::read_to_string(&sweep).unwrap().replace("seed = 7", "seed = 8")).unwrap();
    let before = std::fs::read(out.join("runs.parquet")).unwrap();
    let mut r = opts(out.clone(), 1, whole);
    r.resume = true;
    let err = diveplane_sweep::run(&other, &r).unwrap_err().to_string();
    assert!(err.contains("different sweep"), "{err}");
    assert_eq!(before, std::fs::read(out.join("runs.parquet")).unwrap());
}

#[test]
fn merge_rejects_missing_and_duplicated_ids() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let s0 = dir.path().join("s0");
    let s1 = dir.path().join("s1");
    diveplane_sweep::run(&sweep, &opts(s0.clone(), 1, Shard { index: 0, count: 2 })).unwrap();
    diveplane_sweep::run(&sweep, &opts(s1.clone(), 1, Shard { index: 1, count: 2 })).unwrap();
    let err = diveplane_sweep::merge(std::slice::from_ref(&s0), &dir.path().join("m1")).unwrap_err().to_string();
    assert!(err.contains("missing"), "{err}");
    let err =
        diveplane_sweep::merge(&[s0.clone(), s1.clone(), s1.clone()], &dir.path().join("m2")).unwrap_err().to_string();
    assert!(err.contains("more than once"), "{err}");
    diveplane_sweep::merge(&[s1, s0], &dir.path().join("m3")).unwrap();
}

fn cli_error(args: &[&str]) -> String {
    let out = cli(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn bad_sweep_input_gets_a_clear_error() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let text = std::fs::read_to_string(&sweep).unwrap();
    let cases = [
        (text.replace("name = \"plant.m_w\"", "name = \"plant.m_ww\""), "unknown parameter"),
        (text.replace("low = -0.25\nhigh = 0.25", "low = 0.25\nhigh = -0.25"), "above the high end"),
        (text.replace("std = 30.0", "std = -1.0"), "negative"),
        (text.replace("samples = 6", "samples = 0"), "samples"),
    ];
    for (i, (t, needle)) in cases.iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&p, t).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let err = cli_error(&["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(err.contains(needle) && err.contains(&format!("bad{i}.toml")), "{err}");
        assert!(!out.exists(), "nothing written for a bad sweep file");
    }
    let out = dir.path().join("o");
    for shard in ["3", "2/2", "a/b", "1/0"] {
        let err = cli_error(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--shard", shard]);
        assert!(err.contains("--shard"), "{err}");
    }
    // An existing output directory is never overwritten.
    let done = dir.path().join("done");
    diveplane_sweep::run(&sweep, &opts(done.clone(), 1, Shard { index: 0, count: 1 })).unwrap();
    let before = std::fs::read(done.join("runs.parquet")).unwrap();
    let err = cli_error(&["sweep", sweep.to_str().unwrap(), "--out", done.to_str().unwrap()]);
    assert!(err.contains("nothing was overwritten"), "{err}");
    assert_eq!(before, std::fs::read(done.join("runs.parquet")).unwrap());
}

/// bench_1000 (2,000 runs) in batches of 20: the first batch is on disk long before the last.
fn small_batch_sweep(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml"))
        .unwrap()
        .replace(
            "base = \"base_fig3_waves.toml\"",
            &format!("base = {:?}", common::root().join("sweeps/base_fig3_waves.toml")),
        )
        .replace("batch_size = 500", "batch_size = 20");
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The finished batches in `out/parts` (a batch in flight has a hidden temporary name).
fn finished_batches(out: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(out.join("parts")) else { return Vec::new() };
    let mut parts: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| !n.to_string_lossy().starts_with('.')))
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    parts.sort();
    parts
}

#[test]
fn sigint_keeps_finished_batches_and_resume_completes() {
    let dir = common::tempdir();
    let sweep = small_batch_sweep(dir.path());
    let out = dir.path().join("sig");
    let mut child = common::command()
        .args(["sweep", s(&sweep), "--out", s(&out), "--threads", "2"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Signal once the first batch is on disk: an interruption mid-sweep, whatever the speed.
    let t0 = std::time::Instant::now();
    while finished_batches(&out).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep ended ({status}) before its first batch was seen");
        }
        if t0.elapsed() > common::CLI_TIMEOUT {
            let _ = child.kill();
            panic!("no finished batch after {} s", common::CLI_TIMEOUT.as_secs());
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let interrupted = child.wait_with_output().unwrap();
    let err = common::stderr(&interrupted);
    assert_eq!(interrupted.status.code(), Some(1), "an interrupted sweep fails: {err}");
    assert!(err.contains("interrupted after") && err.contains("--resume"), "{err}");
    assert!(!out.join("runs.parquet").exists(), "the sweep did not finish: {err}");
    let layout = layout_of(&manifest(&out));
    let kept = finished_batches(&out);
    assert!(!kept.is_empty() && kept.len() < 100, "{} of 100 batches kept", kept.len());
    for p in &kept {
        assert_eq!(read_table(p, &layout).unwrap().len(), 20, "{} is a complete batch", p.display());
    }
    let resumed = cli(&["sweep", s(&sweep), "--out", s(&out), "--resume", "--threads", "2"]);
    assert!(resumed.status.success(), "{}", common::stderr(&resumed));
    let whole = dir.path().join("whole");
    let uninterrupted = cli(&["sweep", s(&sweep), "--out", s(&whole), "--threads", "2"]);
    assert!(uninterrupted.status.success(), "{}", common::stderr(&uninterrupted));
    assert_eq!(read_table(&out.join("runs.parquet"), &layout).unwrap().len(), 2000);
    assert!(
        std::fs::read(out.join("runs.parquet")).unwrap() == std::fs::read(whole.join("runs.parquet")).unwrap(),
        "the resumed runs.parquet differs from an uninterrupted run's"
    );
}

#[test]
fn cli_sweep_draws_its_figures() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let out = dir.path().join("out");
    let status = common::command()
        .args(["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "2"])
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["runs.parquet", "summary.json", "histograms.png", "histograms.svg", "influence.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

/// Combined-controller and foil parameters are sweepable, and runs.parquet carries every
/// metric of a combined run (the foils', the adaptive laws' and the actuators').
#[test]
fn combined_laws_and_foils_can_be_swept() {
    let dir = common::tempdir();
    let base = common::root().join("scenarios/combined/waves_depth_change.toml");
    let text = std::fs::read_to_string(&base)
        .unwrap()
        .replace("vehicle = \"../../vehicles/paper.toml\"", &format!("vehicle = {:?}", common::paper_vehicle()))
        .replace("duration_s = 40.0", "duration_s = 4.0");
    let base_copy = dir.path().join("base.toml");
    std::fs::write(&base_copy, text).unwrap();
    let sweep = dir.path().join("combined.toml");
    std::fs::write(
        &sweep,
        format!(
            r#"name = "combined"
base = {base_copy:?}
samples = 1
seed = 3

[[grid]]
name = "foils.frequency_hz"
mode = "absolute"
values = [8.0, 10.0]

[[grid]]
name = "controller.depth.mu"
mode = "relative"
values = [0.0, 0.5]

[[grid]]
name = "controller.pitch.a_gain"
mode = "absolute"
values = [0.1]
"#
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    diveplane_sweep::run(&sweep, &opts(out.clone(), 2, Shard { index: 0, count: 1 })).unwrap();
    let manifest: Manifest = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    let layout = layout_of(&manifest);
    for metric in diveplane::scenario::Summary::metric_names(true) {
        assert!(layout.metrics.iter().any(|m| m == metric), "{metric} missing from runs.parquet");
    }
    let rows = read_table(&out.join("runs.parquet"), &layout).unwrap();
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| r.status == diveplane_sweep::store::Status::Ok), "{:?}", rows[0].message);
    let cycles = layout.metrics.iter().position(|m| m == "cycles").unwrap();
    // 4 s of flapping at 8 and 10 Hz: the cycle counts follow the swept frequency.
    let counts: Vec<f64> = rows.iter().map(|r| r.metrics[cycles].unwrap()).collect();
    assert_eq!(counts, [33.0, 33.0, 41.0, 41.0], "{counts:?}");
    let rms = layout.metrics.iter().position(|m| m == "pitch_rms_after_deg").unwrap();
    assert_ne!(rows[0].metrics[rms], rows[1].metrics[rms], "mu changes the run");
}

/// A requeued job-array task runs the same command as its first try: `--resume` on a folder
/// that does not exist yet starts the sweep.
#[test]
fn resume_on_a_missing_folder_starts_the_sweep() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let out = dir.path().join("not-yet");
    let status = common::command()
        .args(["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume"])
        .status()
        .unwrap();
    assert!(status.success());
    assert!(out.join("runs.parquet").exists());
}

/// The baselines run, and an irregular-sea sweep over Hs and seed gives the same rows at
/// one and two threads.
#[test]
fn a_sea_sweep_over_hs_and_seed_is_bit_identical_across_threads() {
    let dir = common::tempdir();
    let text = std::fs::read_to_string(common::root().join("scenarios/comparison/lqi.toml"))
        .unwrap()
        .replace(
            "vehicle = \"../../vehicles/physical.toml\"",
            &format!("vehicle = {:?}", common::root().join("vehicles/physical.toml")),
        )
        .replace("duration_s = 40.0", "duration_s = 6.0")
        + "\n[sea]\nhs_m = 0.2\ntp_s = 3.0\n";
    let base = dir.path().join("base.toml");
    std::fs::write(&base, text).unwrap();
    for law in ["pid", "cascaded_pid", "lqi"] {
        let s = std::fs::read_to_string(&base).unwrap().replace("kind = \"lqi\"", &format!("kind = \"{law}\""));
        let p = dir.path().join(format!("{law}.toml"));
        std::fs::write(&p, s).unwrap();
        // The cascade runs too: on the statically stable physical vehicle its pole-placement
        // rule gives a negative pitch gain, which it accepts (docs/vehicles.md).
        diveplane::scenario::Scenario::load(&p).unwrap().run().unwrap_or_else(|f| panic!("{law}: {}", f.error));
    }
    let sweep = dir.path().join("sea.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"sea\"\nbase = {base:?}\nsamples = 1\nseed = 5\n\n[[grid]]\nname = \"sea.hs_m\"\nmode = \"absolute\"\nvalues = [0.1, 0.3]\n\n[[grid]]\nname = \"sea.seed\"\nmode = \"absolute\"\nvalues = [1, 2, 3]\n"
        ),
    )
    .unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    diveplane_sweep::run(&sweep, &opts(one.clone(), 1, Shard { index: 0, count: 1 })).unwrap();
    diveplane_sweep::run(&sweep, &opts(two.clone(), 2, Shard { index: 0, count: 1 })).unwrap();
    assert_eq!(std::fs::read(one.join("runs.parquet")).unwrap(), std::fs::read(two.join("runs.parquet")).unwrap());
    let manifest: Manifest = serde_json::from_slice(&std::fs::read(one.join("sweep.json")).unwrap()).unwrap();
    let layout = layout_of(&manifest);
    let rows = read_table(&one.join("runs.parquet"), &layout).unwrap();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r.status == diveplane_sweep::store::Status::Ok), "{}", rows[0].message);
    let camber = layout.metrics.iter().position(|m| m == "max_camber_m").unwrap();
    let peaks: Vec<f64> = rows.iter().map(|r| r.metrics[camber].unwrap()).collect();
    assert!(peaks[0] != peaks[1] && peaks[1] != peaks[2], "the seed changes the sea: {peaks:?}");
    assert!(peaks[3] > peaks[0], "a higher sea needs more camber: {peaks:?}");
}

/// Temporaries that a killed sweep left behind are gone once a later --resume finishes.
#[test]
fn a_finished_resume_leaves_no_temporaries() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let out = dir.path().join("out");
    let mut o = opts(out.clone(), 1, Shard { index: 0, count: 1 });
    o.stop_after_batches = Some(1);
    assert!(diveplane_sweep::run(&sweep, &o).is_err(), "interrupted after one batch");
    std::fs::write(out.join("parts").join(".batch-000001.parquet.tmp4242"), b"half a batch").unwrap();
    std::fs::write(out.join(".influence.tmp4242.png"), b"half a figure").unwrap();
    o.stop_after_batches = None;
    o.resume = true;
    diveplane_sweep::run(&sweep, &o).unwrap();
    for d in [out.clone(), out.join("parts")] {
        for e in std::fs::read_dir(&d).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.contains(".tmp"), "{name} left in {}", d.display());
        }
    }
}

/// A relative plant draw is stored as the factor the run used, and an integer target
/// (`sea.seed`) as an integer column.
#[test]
fn columns_hold_the_factor_the_run_used_and_seeds_as_integers() {
    let dir = common::tempdir();
    let base = common::root().join("sweeps/base_fig3_waves.toml");
    let text = format!(
        "name = \"cols\"\nbase = {:?}\nsamples = 2\nseed = 3\nbatch_size = 4\n\n[[parameter]]\nname = \"plant.z_delta\"\ndistribution = \"uniform\"\nmode = \"relative\"\nlow = -0.25\nhigh = 0.25\n\n[[grid]]\nname = \"sea.seed\"\nmode = \"absolute\"\nvalues = [1, 2]\n",
        base.to_str().unwrap()
    );
    let sweep = dir.path().join("cols.toml");
    std::fs::write(&sweep, text).unwrap();
    let out = dir.path().join("out");
    diveplane_sweep::run(&sweep, &opts(out.clone(), 1, Shard { index: 0, count: 1 })).unwrap();
    let layout = layout_of(&manifest(&out));
    assert_eq!(layout.integer_params, vec!["sea.seed".to_string()]);
    let plan = diveplane_sweep::plan::Plan::load(&sweep).unwrap();
    let rows = read_table(&out.join("runs.parquet"), &layout).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let draw = plan.values(r.id)[0];
        assert_eq!(r.params[0], 1.0 + draw, "run {}: the factor, not the draw {draw}", r.id);
        assert!((0.75..=1.25).contains(&r.params[0]));
        assert!(r.params[1] == 1.0 || r.params[1] == 2.0);
    }
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let seeds: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap()).collect();
    assert_eq!(seeds, ["1", "2", "1", "2"]);
}

#[test]
fn without_a_terminal_the_sweep_prints_progress_lines() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path());
    let out = dir.path().join("out");
    let run = common::output_within(
        common::command()
            .args(["sweep", s(&sweep), "--out", s(&out), "--threads", "1"])
            // The 12 runs take about 0.05 s in the lanes.
            .env("DIVEPLANE_PROGRESS_INTERVAL_S", "0.002"),
        "sweep with progress",
    );
    let err = common::stderr(&run);
    assert!(run.status.success(), "{err}");
    let all: Vec<&str> = err.lines().filter(|l| l.starts_with("progress: sweep")).collect();
    assert!(all.iter().all(|l| l.ends_with(" elapsed")), "{err}");
    // Once the sweep has read its plan, lines count runs of the 12; once runs are done, they
    // give a rate and the time left.
    let lines: Vec<&str> = all.iter().copied().skip_while(|l| !l.contains("/12 runs")).collect();
    assert!(lines.len() >= 2, "at least two counted progress lines in a sweep of 12 runs at 0.002 s:\n{err}");
    assert!(lines.iter().all(|l| l.contains("/12 runs")), "{err}");
    let rated: Vec<&&str> = lines.iter().filter(|l| l.contains(" runs/s, about ")).collect();
    assert!(!rated.is_empty() && rated.iter().all(|l| l.contains(" left, ")), "{err}");
    // A bad interval is named and the default used.
    let bad = common::output_within(
        common::command()
            .args(["sweep", s(&sweep), "--out", s(&out), "--force", "--threads", "1"])
            .env("DIVEPLANE_PROGRESS_INTERVAL_S", "often"),
        "sweep with a bad interval",
    );
    let err = common::stderr(&bad);
    assert!(bad.status.success(), "{err}");
    assert!(err.contains("DIVEPLANE_PROGRESS_INTERVAL_S=\"often\" is not a positive number of seconds"), "{err}");
}

/// `paper` without a terminal prints progress lines naming its section, and ends with each
/// section's time. It runs here on a repository of two paper scenarios (the other sections'
/// defaults are absent, so they are skipped), so it takes a second, not `paper`'s minutes.
#[test]
fn without_a_terminal_paper_prints_progress_lines_naming_its_section() {
    let dir = common::tempdir();
    let scenarios = dir.path().join("scenarios/paper");
    std::fs::create_dir_all(&scenarios).unwrap();
    let vehicles = common::root().join("vehicles").canonicalize().unwrap();
    for name in ["fig3_nominal.toml", "fig3_slow.toml"] {
        let text = std::fs::read_to_string(common::root().join("scenarios/paper").join(name)).unwrap();
        let text = text.replace("\"../../vehicles/", &format!("\"{}/", vehicles.display()));
        std::fs::write(scenarios.join(name), text).unwrap();
    }
    let run = common::output_within(
        common::command()
            .args(["paper", "--out", "out"])
            .current_dir(dir.path())
            .env("DIVEPLANE_PROGRESS_INTERVAL_S", "0.02"),
        "paper with progress",
    );
    let err = common::stderr(&run);
    assert!(run.status.success(), "{err}");
    let lines: Vec<&str> =
        err.lines().filter(|l| l.starts_with("progress: paper, section 1 of 2: paper scenarios: ")).collect();
    assert!(lines.len() >= 2, "progress lines every 0.02 s:\n{err}");
    assert!(lines.iter().all(|l| l.contains("/2 runs") && l.ends_with(" elapsed")), "{err}");
    let timing = err.lines().find(|l| l.starts_with("paper took ")).unwrap_or_else(|| panic!("{err}"));
    assert!(timing.contains(": paper scenarios ") && timing.contains(", report "), "{timing}");
    assert!(dir.path().join("out/report.md").exists());
}
