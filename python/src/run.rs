//! Runs from Python: `NativeRun` (a finished run's summary, timeseries and flap-cycle columns
//! as numpy-ready bytes, its figure panels and the CSV files `diveplane run` writes) and the
//! partial samples a stopped run carries on its exception.

use super::*;

/// The raw timeseries columns of `samples`: (names, samples, column-major little-endian f64).
pub(crate) fn sample_columns<'py>(
    py: Python<'py>,
    samples: &[Sample],
    diagnostics: &'static [diveplane::control::Diagnostic],
    target: f64,
) -> PyResult<(Vec<&'static str>, usize, Bound<'py, PyBytes>)> {
    let n = samples.len();
    let names = timeseries::columns(diagnostics);
    let width = names.len();
    // Column-major, written straight into the bytes object, so that each numpy column is a
    // contiguous slice of one buffer.
    let data = PyBytes::new_with(py, n * width * 8, |bytes| {
        for (i, s) in samples.iter().enumerate() {
            for (c, v) in timeseries::row(s, diagnostics.len(), target).iter().enumerate() {
                let at = (c * n + i) * 8;
                bytes[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        Ok(())
    })?;
    Ok((names, n, data))
}

/// The `cycles.csv` columns of `cycles` as (names, cycles, column-major little-endian f64):
/// k and clipped as numbers, a missing prediction error as NaN.
pub(crate) fn cycle_columns<'py>(
    py: Python<'py>,
    cycles: &[CycleLog],
    estimates: &'static [diveplane::control::Diagnostic],
) -> (Vec<String>, usize, Bound<'py, PyBytes>) {
    let m = estimates.len().min(diveplane::control::MAX_ESTIMATES);
    let mut names: Vec<String> = timeseries::CYCLE_COLUMNS.iter().map(|c| c.to_string()).collect();
    names.extend(estimates[..m].iter().map(|d| d.name.to_string()));
    let n = cycles.len();
    let mut data = vec![0.0f64; names.len() * n];
    for (i, c) in cycles.iter().enumerate() {
        let mut row = vec![
            c.k as f64,
            c.t,
            c.theta_err,
            c.st[0],
            c.st[1],
            c.tip[0],
            c.tip[1],
            c.st_requested[0],
            c.st_requested[1],
            f64::from(u8::from(c.clipped)),
            c.prediction_error.unwrap_or(f64::NAN),
        ];
        row.extend_from_slice(&c.estimate[..m]);
        for (j, v) in row.iter().enumerate() {
            data[j * n + i] = *v;
        }
    }
    (names, n, f64_bytes(py, data.into_iter()))
}

/// Puts a stopped run's record on its exception: `_partial` (the timeseries columns up to
/// the stop) and `_cycles`, which the Python side turns into numpy arrays.
pub(crate) fn attach_partial(py: Python<'_>, err: &PyErr, scenario: &Scenario, f: &RunFailure) {
    let value = err.value(py);
    let l = &scenario.closed_loop;
    if let Ok(cols) = sample_columns(py, &f.partial, l.diagnostics(), scenario.target_depth()) {
        let _ = value.setattr("_partial", cols);
    }
    let _ = value.setattr("_cycles", cycle_columns(py, &f.cycles, l.estimates()));
    let _ = value.setattr("stopped_at_s", f.error.time());
}

pub(crate) fn layout_name(layout: FigureLayout) -> String {
    serde_json::to_value(layout).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

pub(crate) fn f64_bytes<'py>(py: Python<'py>, values: impl Iterator<Item = f64>) -> Bound<'py, PyBytes> {
    let mut bytes = Vec::with_capacity(values.size_hint().0 * 8);
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    PyBytes::new(py, &bytes)
}

/// One finished run.
#[pyclass(module = "diveplane._native", frozen)]
pub(crate) struct NativeRun {
    result: RunResult,
    target: f64,
    layout: FigureLayout,
    /// The depth law's named outputs (its own CSV columns).
    diagnostics: &'static [diveplane::control::Diagnostic],
    /// The pitch law's estimate components (cycles.csv's last columns).
    estimates: &'static [diveplane::control::Diagnostic],
}

impl NativeRun {
    pub(crate) fn new(scenario: &Scenario, result: RunResult) -> Self {
        Self {
            target: scenario.target_depth(),
            layout: scenario.file.figure.layout,
            diagnostics: scenario.closed_loop.diagnostics(),
            estimates: scenario.closed_loop.estimates(),
            result,
        }
    }
}

#[pymethods]
impl NativeRun {
    /// The `timeseries.csv` columns: (names, samples, one buffer of little-endian f64
    /// holding column after column).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<(Vec<&'static str>, usize, Bound<'py, PyBytes>)> {
        sample_columns(py, &self.result.samples, self.diagnostics, self.target)
    }

    /// The `cycles.csv` columns (one row per flap cycle of an active pitch law): (names,
    /// cycles, one buffer of little-endian f64 holding column after column).
    fn cycles<'py>(&self, py: Python<'py>) -> (Vec<String>, usize, Bound<'py, PyBytes>) {
        cycle_columns(py, &self.result.cycles, self.estimates)
    }

    /// `cycles.csv` as `diveplane run` writes it (header only when no cycle was run).
    fn cycles_csv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = timeseries::cycles_csv(&self.result.cycles, self.estimates)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// `summary.json` as written by `diveplane run` without `--set` (the Python side adds
    /// `overrides`).
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.result.summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// `timeseries.csv` as `diveplane run` writes it.
    fn timeseries_csv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = timeseries::to_csv(&self.result.samples, self.diagnostics, self.target)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The figure's panels as the CLI draws them: a list of dicts with title, x_label,
    /// y_label and series (label, markers, x and y as f64 buffers).
    fn panels<'py>(&self, py: Python<'py>, layout: Option<&str>) -> PyResult<Bound<'py, PyList>> {
        let layout = match layout {
            None => self.layout,
            Some(name) => serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
                DiveplaneError::new_err(format!(
                    "unknown figure layout {name:?}: use fig3, fig4, fig5, fig6 or combined"
                ))
            })?,
        };
        let out = PyList::empty(py);
        for p in panels::panels(layout, &self.result.samples, &self.result.cycles) {
            let d = PyDict::new(py);
            d.set_item("title", &p.title)?;
            d.set_item("x_label", &p.x_label)?;
            d.set_item("y_label", &p.y_label)?;
            let series = PyList::empty(py);
            for s in &p.series {
                let sd = PyDict::new(py);
                sd.set_item("label", &s.label)?;
                sd.set_item("markers", s.markers)?;
                sd.set_item("x", f64_bytes(py, s.points.iter().map(|p| p.0)))?;
                sd.set_item("y", f64_bytes(py, s.points.iter().map(|p| p.1)))?;
                series.append(sd)?;
            }
            d.set_item("series", series)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The scenario's figure layout.
    #[getter]
    fn figure_layout(&self) -> String {
        layout_name(self.layout)
    }
}
