//! The progress a sweep reports: a resumed sweep counts the failures of the parts it keeps,
//! so that it ends on the same count as one that ran whole.

use diveplane_sweep::store::{read_table, Status};
use diveplane_sweep::{layout_of, Manifest, Shard, SweepOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// paper_uncertainty with +-90 % on every coefficient (some plants diverge), 16 samples of
/// both seas in batches of 8.
fn wide_sweep(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
    let mut text = std::fs::read_to_string(root.join("paper_uncertainty.toml")).unwrap();
    let base = root.join("base_fig3_waves.toml").display().to_string();
    text = text.replace("base = \"base_fig3_waves.toml\"", &format!("base = {base:?}"));
    text = text.replace("low = -0.25", "low = -0.9").replace("high = 0.25", "high = 0.9");
    text = text.replace("samples = 10000", "samples = 16").replace("batch_size = 500", "batch_size = 8");
    let path = dir.join("wide.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The options for `out`, and the last failure count the sweep reported.
fn opts(out: PathBuf) -> (SweepOptions, Arc<AtomicU64>) {
    let last_failed = Arc::new(AtomicU64::new(u64::MAX));
    let seen = last_failed.clone();
    let o = SweepOptions {
        out,
        threads: Some(2),
        shard: Shard { index: 0, count: 1 },
        resume: false,
        csv: false,
        progress: Some(Arc::new(move |_, _, failed| seen.store(failed, Ordering::SeqCst))),
        stop: None,
        stop_after_batches: None,
    };
    (o, last_failed)
}

#[test]
fn a_resumed_sweep_counts_the_failures_of_the_parts_it_keeps() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = wide_sweep(dir.path());
    let (whole, whole_failed) = opts(dir.path().join("whole"));
    diveplane_sweep::run(&sweep, &whole).unwrap();
    let failed = whole_failed.load(Ordering::SeqCst);
    let cut = dir.path().join("cut");
    let (mut first, _) = opts(cut.clone());
    first.stop_after_batches = Some(1);
    assert!(diveplane_sweep::run(&sweep, &first).is_err(), "stopped after one batch");
    let manifest: Manifest = serde_json::from_str(&std::fs::read_to_string(cut.join("sweep.json")).unwrap()).unwrap();
    let kept = read_table(&cut.join("parts/batch-000000.parquet"), &layout_of(&manifest)).unwrap();
    let kept_failures = kept.iter().filter(|r| r.status != Status::Ok).count() as u64;
    assert!(kept_failures > 0 && kept_failures < failed, "{kept_failures} of {failed} failures in the kept part");
    let (mut resumed, resumed_failed) = opts(cut);
    resumed.resume = true;
    diveplane_sweep::run(&sweep, &resumed).unwrap();
    assert_eq!(resumed_failed.load(Ordering::SeqCst), failed);
}
