//! `tune_law`: the one tuning procedure of `diveplane tune` (`diveplane::tuning`) on a law
//! file, on a thread of its own so that Ctrl-C stops it; and `NativeTuned`, its result.

use super::sweep::interruptible;
use super::DiveplaneError;
use diveplane::tuning::{tune, Progress, TuneOptions, Tuned};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Stops the tuning once Ctrl-C has set the flag.
struct StopFlag(Arc<AtomicBool>);

impl Progress for StopFlag {
    fn stopped(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// A tuned law: the scenario file's text (header included) and the objective's values.
#[pyclass(module = "diveplane._native", frozen)]
pub(crate) struct NativeTuned {
    tuned: Tuned,
}

#[pymethods]
impl NativeTuned {
    /// The tuned file's text, its `vehicle` path relative to the untuned file's folder.
    #[getter]
    fn text(&self) -> &str {
        &self.tuned.text
    }
    /// (training objective at the start point, tuned).
    #[getter]
    fn train(&self) -> (f64, f64) {
        self.tuned.train
    }
    /// ((held-out objective, stopped runs) at the start point, the same tuned).
    #[getter]
    fn held_out(&self) -> ((f64, usize), (f64, usize)) {
        self.tuned.held_out
    }
    /// The untuned law file.
    #[getter]
    fn law_path(&self) -> PathBuf {
        self.tuned.law_path.clone()
    }
    /// The text for a file at `out` (its `vehicle` path rewritten relative to `out`'s folder).
    fn text_at(&self, out: PathBuf) -> PyResult<String> {
        self.tuned.text_at(&out).map_err(|e| DiveplaneError::new_err(e.to_string()))
    }
}

/// Tunes the law of `scenario` on the conditions and plants of `spec`.
#[pyfunction]
#[pyo3(signature = (scenario, spec, budget, seed, threads))]
pub(crate) fn tune_law(
    py: Python<'_>,
    scenario: PathBuf,
    spec: PathBuf,
    budget: usize,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<NativeTuned> {
    if !(1..=100_000).contains(&budget) {
        return Err(DiveplaneError::new_err(format!("budget must be between 1 and 100000 evaluations, got {budget}")));
    }
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=1024).contains(&threads) {
        return Err(DiveplaneError::new_err(format!("threads must be between 1 and 1024, got {threads}")));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = StopFlag(stop.clone());
    let options = TuneOptions { budget, seed, threads };
    let result = interruptible(py, "tune", &stop, move || tune(&scenario, &spec, &options, &flag))?;
    let tuned = result.map_err(|e| DiveplaneError::new_err(e.to_string()))?;
    Ok(NativeTuned { tuned })
}
