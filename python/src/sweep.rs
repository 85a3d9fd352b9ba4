//! Sweeps from Python: `sweep_dict_to_toml` (a sweep dict as a sweep file) and `sweep_into`
//! (the library code of `diveplane sweep`), run by [`interruptible`] on a thread of its own so
//! that Ctrl-C stops it after the batch in flight; `tune_law` waits the same way.

use super::{dict_to_toml, DiveplaneError, DICT_NAME};
use diveplane_sweep::{Shard, SweepError, SweepOptions};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

/// A sweep dict as sweep-file TOML text, its `base` made absolute against `base_dir` so
/// that the text can be run from any folder.
#[pyfunction]
pub(crate) fn sweep_dict_to_toml(value: &Bound<'_, PyAny>, base_dir: PathBuf) -> PyResult<String> {
    let path = base_dir.join(DICT_NAME);
    let mut doc = dict_to_toml(value, &path)?;
    if let Some(toml::Value::String(base)) = doc.get_mut("base") {
        let resolved = base_dir.join(&*base);
        *base = resolved.display().to_string();
    }
    toml::to_string(&doc).map_err(|e| DiveplaneError::new_err(format!("{}: {e}", path.display())))
}

/// How often a running sweep looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a thread of its own (named after `what`) while this one, without the GIL,
/// waits for it and checks for signals every [`SIGNAL_POLL`]: on Ctrl-C it sets `stop`, lets
/// the work wind down (a sweep finishes the batch in flight), and re-raises.
pub(crate) fn interruptible<R: Send + 'static>(
    py: Python<'_>,
    what: &str,
    stop: &AtomicBool,
    work: impl FnOnce() -> R + Send + 'static,
) -> PyResult<R> {
    let (done_tx, done_rx) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .name(format!("diveplane-{what}"))
        .spawn(move || {
            // The receiver only goes away if this function has already returned.
            let _ = done_tx.send(work());
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the {what} thread: {e}")))?;
    // A Receiver is not Sync, so each wait takes it and hands it back.
    let mut done_rx = done_rx;
    let result = loop {
        let (rx, waited) = py.detach(move || {
            let waited = done_rx.recv_timeout(SIGNAL_POLL);
            (done_rx, waited)
        });
        done_rx = rx;
        match waited {
            Ok(result) => break result,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    stop.store(true, Ordering::SeqCst);
                    let _ = py.detach(|| worker.join());
                    return Err(interrupt);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(format!("the {what} thread ended without a result (it panicked)")));
            }
        }
    };
    let _ = py.detach(|| worker.join());
    Ok(result)
}

/// Runs a sweep file into `out` with the library code `diveplane sweep` uses, with the GIL
/// released; returns its `summary.json` text. On Ctrl-C (a pending KeyboardInterrupt) the
/// sweep stops after the batch in flight, keeping every finished batch in `out` for
/// `resume`, and the KeyboardInterrupt is raised.
#[pyfunction]
#[pyo3(signature = (spec, out, threads, shard_index, shard_count, resume))]
pub(crate) fn sweep_into(
    py: Python<'_>,
    spec: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    shard_index: u64,
    shard_count: u64,
    resume: bool,
) -> PyResult<String> {
    if let Some(n) = threads.filter(|&n| n == 0 || n > 1024) {
        return Err(DiveplaneError::new_err(format!("threads must be between 1 and 1024, got {n}")));
    }
    if shard_count == 0 || shard_index >= shard_count {
        return Err(DiveplaneError::new_err(format!(
            "shard must be (K, N) with 0 <= K < N, got ({shard_index}, {shard_count})"
        )));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let opts = SweepOptions {
        out,
        threads,
        shard: Shard { index: shard_index, count: shard_count },
        resume,
        csv: false,
        progress: None,
        stop: Some(stop.clone()),
        stop_after_batches: None,
    };
    let result = interruptible(py, "sweep", &stop, move || diveplane_sweep::run(&spec, &opts))?;
    let summary = result.map_err(sweep_error)?;
    serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

fn sweep_error(e: SweepError) -> PyErr {
    DiveplaneError::new_err(e.to_string())
}
