//! `--resume` and `sweep-merge` verify what they keep (issue 13): every part carries its
//! sweep's fingerprint, its id range and a checksum, so a part of another shard, a
//! truncated part or a copy under another name is run again (resume) or refused (merge),
//! never counted twice. An output folder has one writer at a time, and a finished run
//! leaves no temporaries.

mod common;

use common::{cli, s};
use diveplane_sweep::store::read_table;
use std::path::{Path, PathBuf};

/// A 12-run sweep (6 plants, calm and waves) in batches of 2.
fn small_sweep(dir: &Path, seed: u64) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml")).unwrap();
    let path = dir.join(format!("small_{seed}.toml"));
    let text = text
        .replace(
            "base = \"base_fig3_waves.toml\"",
            &format!("base = {:?}", common::root().join("sweeps/base_fig3_waves.toml")),
        )
        .replace("samples = 1000", "samples = 6")
        .replace("batch_size = 500", "batch_size = 2")
        .replace("seed = 19990301", &format!("seed = {seed}"));
    std::fs::write(&path, text).unwrap();
    path
}

fn ok(args: &[&str]) -> String {
    let o = cli(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    err
}

fn fails(args: &[&str], needles: &[&str]) {
    let o = cli(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked") && err.trim_end().lines().count() == 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} missing from {err}");
    }
}

/// The ids of a finished folder's runs.parquet, which must be 0..n (once each) for `shard`.
fn ids(dir: &Path) -> Vec<u64> {
    let m: diveplane_sweep::Manifest = serde_json::from_slice(&std::fs::read(dir.join("sweep.json")).unwrap()).unwrap();
    read_table(&dir.join("runs.parquet"), &diveplane_sweep::layout_of(&m)).unwrap().iter().map(|r| r.id).collect()
}

#[test]
fn resume_runs_again_a_swapped_truncated_or_copied_part() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path(), 19990301);
    let (s0, s1, whole) = (dir.path().join("s0"), dir.path().join("s1"), dir.path().join("whole"));
    ok(&["sweep", s(&sweep), "--out", s(&whole)]);
    ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2"]);
    ok(&["sweep", s(&sweep), "--out", s(&s1), "--shard", "1/2"]);
    let reference = std::fs::read(s0.join("runs.parquet")).unwrap();
    let part = |d: &Path, b: usize| d.join("parts").join(format!("batch-{b:06}.parquet"));

    // One batch swapped for the other shard's batch of the same number: the same name,
    // the same size, other ids (the campaign's 80 accepted-invalid cases).
    std::fs::copy(part(&s1, 1), part(&s0, 1)).unwrap();
    let err = ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2", "--resume"]);
    assert!(err.contains("batch-000001.parquet") && err.contains("another sweep or shard"), "{err}");
    assert_eq!(std::fs::read(s0.join("runs.parquet")).unwrap(), reference, "the batch was run again");
    assert_eq!(ids(&s0), vec![0, 2, 4, 6, 8, 10]);

    // Whole-sweep parts are of another shard too, even where the ids would fit.
    std::fs::copy(part(&whole, 0), part(&s0, 0)).unwrap();
    let err = ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2", "--resume"]);
    assert!(err.contains("batch-000000.parquet"), "{err}");
    assert_eq!(std::fs::read(s0.join("runs.parquet")).unwrap(), reference);

    // A truncated part.
    let p2 = part(&s0, 2);
    let bytes = std::fs::read(&p2).unwrap();
    std::fs::write(&p2, &bytes[..bytes.len() / 2]).unwrap();
    let err = ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2", "--resume"]);
    assert!(err.contains("batch-000002.parquet"), "{err}");
    assert_eq!(std::fs::read(s0.join("runs.parquet")).unwrap(), reference);

    // A part copied under another batch's name, and under a name that is no batch.
    std::fs::copy(part(&s0, 0), part(&s0, 1)).unwrap();
    std::fs::copy(part(&s0, 0), part(&s0, 7)).unwrap();
    let err = ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2", "--resume"]);
    assert!(err.contains("batch-000001.parquet") && err.contains("where run 4 belongs"), "{err}");
    assert!(err.contains("batch-000007.parquet") && err.contains("not a batch"), "{err}");
    assert!(!part(&s0, 7).exists());
    assert_eq!(std::fs::read(s0.join("runs.parquet")).unwrap(), reference);
}

#[test]
fn merge_refuses_a_part_of_another_shard_or_sweep_and_an_absurd_total() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path(), 19990301);
    let other = small_sweep(dir.path(), 42);
    let (s0, s1, x1) = (dir.path().join("s0"), dir.path().join("s1"), dir.path().join("x1"));
    ok(&["sweep", s(&sweep), "--out", s(&s0), "--shard", "0/2"]);
    ok(&["sweep", s(&sweep), "--out", s(&s1), "--shard", "1/2"]);
    ok(&["sweep", s(&other), "--out", s(&x1), "--shard", "1/2"]);
    let m = |name: &str| dir.path().join(name);
    ok(&["sweep-merge", s(&s0), s(&s1), "--out", s(&m("good"))]);
    assert_eq!(ids(&m("good")), (0..12).collect::<Vec<_>>());

    fails(&["sweep-merge", s(&s0), s(&x1), "--out", s(&m("a"))], &["x1", "different sweep"]);
    fails(&["sweep-merge", s(&s0), s(&s0), "--out", s(&m("b"))], &["more than once"]);
    fails(&["sweep-merge", s(&s0), "--out", s(&m("c"))], &["missing"]);

    // s1's rows replaced by s0's: the table's fingerprint is not s1's.
    let keep = std::fs::read(s1.join("runs.parquet")).unwrap();
    std::fs::copy(s0.join("runs.parquet"), s1.join("runs.parquet")).unwrap();
    fails(&["sweep-merge", s(&s0), s(&s1), "--out", s(&m("d"))], &["s1/runs.parquet", "another sweep or shard"]);
    // Truncated.
    std::fs::write(s1.join("runs.parquet"), &keep[..keep.len() - 100]).unwrap();
    fails(&["sweep-merge", s(&s0), s(&s1), "--out", s(&m("e"))], &["s1/runs.parquet"]);
    std::fs::write(s1.join("runs.parquet"), &keep).unwrap();

    // total = u64::MAX overflowed the id table's capacity (a panic).
    let text = std::fs::read_to_string(s1.join("sweep.json")).unwrap();
    std::fs::write(s1.join("sweep.json"), text.replace("\"total\": 12", "\"total\": 18446744073709551615")).unwrap();
    fails(
        &["sweep-merge", s(&s1), s(&s0), "--out", s(&m("f"))],
        &["s1", "not a valid manifest", "18446744073709551615"],
    );
    for name in ["a", "b", "c", "d", "e", "f"] {
        assert!(!m(name).exists(), "a refused merge writes nothing ({name})");
    }
}

#[test]
fn a_second_writer_of_the_same_folder_is_refused_naming_the_holder() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    // Hold the folder as a writer does: an flock on the folder, with the holder's record.
    let handle = std::fs::File::open(&out).unwrap();
    handle.try_lock().unwrap();
    std::fs::write(out.join(".diveplane.lock"), "pid 4242: diveplane sweep other.toml --out out\n").unwrap();
    let sweep = small_sweep(dir.path(), 42);
    let fig3 = common::paper_scenario("fig3_nominal");
    for args in [
        vec!["sweep", s(&sweep), "--out", s(&out)],
        vec!["sweep", s(&sweep), "--out", s(&out), "--resume"],
        vec!["run", s(&fig3), "--out", s(&out), "--force"],
    ] {
        fails(&args, &["out", "another diveplane is writing this folder", "pid 4242", "other.toml"]);
    }
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1, "nothing written beside the holder's record");
    drop(handle);
    // Released (the holder exited or was killed): the stale record does not block.
    ok(&["sweep", s(&sweep), "--out", s(&out), "--resume"]);
    assert!(!out.join(".diveplane.lock").exists(), "the lock record is removed when the writer finishes");
}

#[test]
fn two_sweeps_started_together_on_one_folder_never_mix() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let a = small_sweep(dir.path(), 19990301);
    let b = small_sweep(dir.path(), 42);
    let spawn = |sweep: &Path| {
        common::command()
            .args(["sweep", s(sweep), "--out", s(&out), "--threads", "1"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (pa, pb) = (spawn(&a), spawn(&b));
    let (ra, rb) = (pa.wait_with_output().unwrap(), pb.wait_with_output().unwrap());
    let winners = [&ra, &rb].iter().filter(|r| r.status.success()).count();
    assert!(winners >= 1, "{ra:?} {rb:?}");
    for r in [&ra, &rb] {
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!err.contains("panicked"), "{err}");
    }
    // Whoever finished, the rows are the manifest's sweep's: re-running it gives the same bytes.
    let m: diveplane_sweep::Manifest = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    let seed = if m.sweep.contains("seed = 42") { 42 } else { 19990301 };
    let check = dir.path().join("check");
    ok(&["sweep", s(&small_sweep(dir.path(), seed)), "--out", s(&check)]);
    let layout = diveplane_sweep::layout_of(&m);
    let rows = |d: &Path| read_table(&d.join("runs.parquet"), &layout).unwrap();
    let (got, want) = (rows(&out), rows(&check));
    assert_eq!(got.len(), want.len());
    assert!(got.iter().zip(&want).all(|(x, y)| x.id == y.id && x.params == y.params && x.metrics == y.metrics));
}

#[test]
fn a_successful_force_run_removes_what_killed_runs_left_beside_and_inside() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let fig3 = common::paper_scenario("fig3_nominal");
    ok(&["run", s(&fig3), "--out", s(&out)]);
    // What a SIGKILLed `--force` run leaves: its fresh folder and the one moved aside.
    for stale in [".out.new-999999", ".out.old-999998"] {
        std::fs::create_dir(dir.path().join(stale)).unwrap();
        std::fs::write(dir.path().join(stale).join("timeseries.csv"), b"half").unwrap();
    }
    ok(&["run", s(&fig3), "--out", s(&out), "--force"]);
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.starts_with(".out.")), "{names:?}");
    let inside: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(inside.iter().all(|n| !n.starts_with('.')), "{inside:?}");
}

/// Fuzz reproducer (`fuzz_long`, seed 1, case 1502): eight flipped bytes in a part made the
/// Parquet reader panic ("not implemented" in its thrift decoder) during `--resume`.
#[test]
fn a_part_with_flipped_bytes_is_run_again_not_a_panic() {
    let dir = common::tempdir();
    let d = dir.path();
    std::fs::copy(common::paper_vehicle(), d.join("vehicle.toml")).unwrap();
    let base = std::fs::read_to_string(common::root().join("sweeps/base_fig3_waves.toml")).unwrap();
    std::fs::write(
        d.join("scenario.toml"),
        base.replace("vehicle = \"../vehicles/paper.toml\"", "vehicle = \"vehicle.toml\"")
            .replace("duration_s = 40.0", "duration_s = 8.0"),
    )
    .unwrap();
    let bench = std::fs::read_to_string(common::root().join("sweeps/bench_1000.toml")).unwrap();
    std::fs::write(
        d.join("sweep.toml"),
        bench
            .replace("base = \"base_fig3_waves.toml\"", "base = \"scenario.toml\"")
            .replace("samples = 1000", "samples = 3")
            .replace("batch_size = 500", "batch_size = 2"),
    )
    .unwrap();
    let (sweep, out) = (d.join("sweep.toml"), d.join("out"));
    let o = cli(&["sweep", s(&sweep), "--out", s(&out), "--stop-after-batches", "2"]);
    assert_eq!(o.status.code(), Some(1));
    let part = out.join("parts/batch-000000.parquet");
    let mut bytes = std::fs::read(&part).unwrap();
    let seed: u64 = 1936054686572139235;
    for k in 0..8u64 {
        let i = (seed.wrapping_mul(k + 1).rotate_left(17) as usize) % bytes.len();
        bytes[i] ^= 0x5a;
    }
    std::fs::write(&part, bytes).unwrap();
    let err = ok(&["sweep", s(&sweep), "--out", s(&out), "--resume"]);
    assert!(err.contains("batch-000000.parquet") && !err.contains("panicked"), "{err}");
    assert_eq!(ids(&out), (0..6).collect::<Vec<_>>());
}

/// The merge streams its shards row group by row group (10^6 runs in about 100 MB), so a
/// damaged row is found mid-stream: it must still be refused with nothing written, and a
/// good merge must equal the single-process sweep byte for byte.
#[test]
fn a_streamed_merge_equals_the_whole_sweep_and_refuses_damage_found_mid_stream() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path(), 5);
    let d = |name: &str| dir.path().join(name);
    ok(&["sweep", s(&sweep), "--out", s(&d("whole"))]);
    for k in 0..3 {
        ok(&["sweep", s(&sweep), "--out", s(&d(&format!("s{k}"))), "--shard", &format!("{k}/3")]);
    }
    ok(&["sweep", s(&sweep), "--out", s(&d("t1")), "--shard", "1/2"]);
    ok(&["sweep-merge", s(&d("s2")), s(&d("s0")), s(&d("s1")), "--out", s(&d("merged"))]);
    let read = |p: PathBuf| std::fs::read(p).unwrap();
    assert_eq!(read(d("merged/runs.parquet")), read(d("whole/runs.parquet")));
    assert_eq!(read(d("merged/summary.json")), read(d("whole/summary.json")));

    fails(&["sweep-merge", s(&d("s0")), s(&d("t1")), "--out", s(&d("m1"))], &["t1", "shard 1/2", "3 shards"]);
    // The first column chunk of s1 damaged (the footer and its record are intact; bytes in
    // page statistics or the page index, which no row reads, would not be found, nor matter).
    let path = d("s1/runs.parquet");
    let mut bytes = read(path.clone());
    bytes[4..132].iter_mut().for_each(|b| *b ^= 0x5a);
    std::fs::write(&path, &bytes).unwrap();
    fails(&["sweep-merge", s(&d("s0")), s(&d("s1")), s(&d("s2")), "--out", s(&d("m2"))], &["s1/runs.parquet"]);
    for name in ["m1", "m2"] {
        assert!(!d(name).exists(), "a refused merge writes nothing ({name})");
    }
}

/// A merge names every shard it lacks, and an unfinished shard's folder by its shard; after
/// `--resume` the closing line counts the runs this call made apart from those kept.
#[test]
fn merge_names_missing_and_unfinished_shards_and_resume_counts_only_its_own_runs() {
    let dir = common::tempdir();
    let sweep = small_sweep(dir.path(), 7);
    let d = |name: &str| dir.path().join(name);
    for k in 0..3 {
        ok(&["sweep", s(&sweep), "--out", s(&d(&format!("s{k}"))), "--shard", &format!("{k}/3")]);
    }
    fails(&["sweep-merge", s(&d("s0")), "--out", s(&d("m0"))], &["shard 1/3, 2/3 are not among", "shards given: 0"]);
    std::fs::remove_file(d("s1/runs.parquet")).unwrap();
    fails(
        &["sweep-merge", s(&d("s0")), s(&d("s1")), s(&d("s2")), "--out", s(&d("m1"))],
        &["s1", "shard 1/3 but no runs.parquet", "--shard 1/3 --resume"],
    );

    let o = cli(&["sweep", s(&sweep), "--out", s(&d("r")), "--stop-after-batches", "2"]);
    assert_eq!(o.status.code(), Some(1));
    let err = ok(&["sweep", s(&sweep), "--out", s(&d("r")), "--resume"]);
    assert!(err.contains("12 runs (") && err.contains(": 8 run in") && err.contains(", 4 already done"), "{err}");
}
