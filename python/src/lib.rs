//! `diveplane._native`: the Rust side of the Python package. It loads and validates
//! scenarios and vehicles through the library's own loaders (so errors are the CLI's, naming
//! file and field), runs them and sweeps with the GIL released, and hands results to the
//! Python layer (`python/diveplane/`) as raw little-endian `f64` buffers and JSON text that
//! the Python side turns into numpy arrays, dicts and pyarrow tables.

#![warn(missing_docs)]

mod closed_loop;
mod laws;
mod run;
mod sweep;
mod tuning;

use run::{attach_partial, layout_name, NativeRun};

use diveplane::analysis::analyze_plant;
use diveplane::config::{parse_toml, set_toml_path, ConfigError, MAX_NESTING};
use diveplane::control::{DepthLaw, PitchLaw};
use diveplane::output::{panels, timeseries};
use diveplane::scenario::{
    FigureLayout, RunFailure, RunResult, Scenario, ScenarioDepthLaw, ScenarioFile, ScenarioPitchLaw,
};
use diveplane::sim::{CycleLog, Sample};
use diveplane::vehicle::{VehicleModel, VehicleParams};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};

create_exception!(
    diveplane,
    DiveplaneError,
    PyValueError,
    "A scenario, vehicle or sweep that cannot be used, or a run that failed; the message names the file (or the dict's base directory) and the field."
);
create_exception!(
    diveplane,
    SimulationError,
    DiveplaneError,
    "A run that stopped early (diverged, a law could not be evaluated, or a Python law raised); the message gives the time and the state, or the law, the time and its traceback (the exception is then the __cause__). `partial` holds the timeseries columns up to the stop, `cycles` the flap cycles run and `stopped_at_s` the time."
);

/// The file name that stands for a dict in messages, beside its base directory.
const DICT_NAME: &str = "<dict>";

fn config_error(e: ConfigError) -> PyErr {
    DiveplaneError::new_err(e.to_string())
}

/// A Python value as TOML (`at` is its dotted key, for the error message).
///
/// Nesting is capped at the TOML parser's recursion limit ([`MAX_NESTING`], what the CLI
/// refuses in a file) and a dict or list that contains itself is refused: both once
/// recursed until the interpreter's stack overflowed (a segfault).
fn to_toml(obj: &Bound<'_, PyAny>, at: &str) -> Result<toml::Value, String> {
    to_toml_in(obj, at, &mut Vec::new())
}

/// [`to_toml`] with the containers being converted (their addresses), outermost first.
fn to_toml_in(obj: &Bound<'_, PyAny>, at: &str, open: &mut Vec<usize>) -> Result<toml::Value, String> {
    let container = obj.is_instance_of::<PyDict>() || obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>();
    if container {
        let name = if at.is_empty() { "the document".to_string() } else { format!("field `{at}`") };
        let id = obj.as_ptr() as usize;
        if open.contains(&id) {
            return Err(format!("{name}: the value contains itself (a cycle); a document is a tree"));
        }
        if open.len() >= MAX_NESTING {
            return Err(format!(
                "{name}: nested deeper than {MAX_NESTING} levels (the TOML parser's recursion limit, as for a file)"
            ));
        }
        open.push(id);
        let v = container_to_toml(obj, at, open);
        open.pop();
        return v;
    }
    scalar_to_toml(obj, at)
}

fn container_to_toml(obj: &Bound<'_, PyAny>, at: &str, open: &mut Vec<usize>) -> Result<toml::Value, String> {
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| format!("field `{at}`: keys must be strings, got {k:?}"))?;
            let child = if at.is_empty() { key.clone() } else { format!("{at}.{key}") };
            table.insert(key, to_toml_in(&v, &child, open)?);
        }
        return Ok(toml::Value::Table(table));
    }
    let items: Vec<Bound<'_, PyAny>> = obj.try_iter().map_err(|e| e.to_string())?.flatten().collect();
    let mut out = Vec::with_capacity(items.len());
    for (i, v) in items.iter().enumerate() {
        out.push(to_toml_in(v, &format!("{at}[{i}]"), open)?);
    }
    Ok(toml::Value::Array(out))
}

/// A value that is no dict, list or tuple as TOML.
fn scalar_to_toml(obj: &Bound<'_, PyAny>, at: &str) -> Result<toml::Value, String> {
    if obj.is_instance_of::<PyBool>() {
        return obj.extract::<bool>().map(toml::Value::Boolean).map_err(|e| e.to_string());
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|e| format!("field `{at}`: {e}"));
    }
    if obj.is_instance_of::<PyFloat>() {
        return obj.extract::<f64>().map(toml::Value::Float).map_err(|e| e.to_string());
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_string()));
    }
    if obj.hasattr("__fspath__").unwrap_or(false) {
        let p: PathBuf = obj.extract().map_err(|e| format!("field `{at}`: {e}"))?;
        return Ok(toml::Value::String(p.display().to_string()));
    }
    // numpy scalars and other number-likes: integers first, so 3 stays an integer.
    let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    if type_name == "bool_" || type_name == "bool" {
        if let Ok(b) = obj.extract::<bool>() {
            return Ok(toml::Value::Boolean(b));
        }
    }
    if obj.hasattr("__index__").unwrap_or(false) {
        if let Ok(i) = obj.call_method0("__index__").and_then(|i| i.extract::<i64>()) {
            return Ok(toml::Value::Integer(i));
        }
    }
    if obj.hasattr("__float__").unwrap_or(false) {
        if let Ok(f) = obj.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
            return Ok(toml::Value::Float(f));
        }
    }
    let what = if obj.is_none() { "None (leave the key out instead)".to_string() } else { type_name };
    Err(format!("field `{at}`: {what} is not a TOML value (use numbers, booleans, strings, lists and dicts)"))
}

/// A TOML value as a Python object.
fn from_toml<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let list = PyList::empty(py);
            for item in a {
                list.append(from_toml(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let dict = PyDict::new(py);
            for (k, item) in t {
                dict.set_item(k, from_toml(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A Python dict as a TOML document, with errors as [`DiveplaneError`] naming `file`.
fn dict_to_toml(obj: &Bound<'_, PyAny>, file: &Path) -> PyResult<toml::Value> {
    if !obj.is_instance_of::<PyDict>() {
        return Err(DiveplaneError::new_err(format!("{}: expected a dict, got {}", file.display(), obj.get_type())));
    }
    to_toml(obj, "").map_err(|e| DiveplaneError::new_err(format!("{}: {e}", file.display())))
}

/// Deserialises a TOML document into a schema type, refusing unknown and missing fields
/// as the file loaders do. The document goes through TOML text so that the parser's span
/// locates the problem; the error names the dotted field (`controller.k1`), since a dict
/// has no line numbers.
fn from_document<T: serde::de::DeserializeOwned>(doc: &toml::Value, file: &Path) -> Result<T, ConfigError> {
    let text = toml::to_string(doc).map_err(|e| ConfigError::invalid(file, "(document)", one_line(&e.to_string())))?;
    toml::from_str(&text).map_err(|e: toml::de::Error| {
        // The top-level table spans its keys up to the first table header.
        let root_end = if text.starts_with('[') { 0 } else { text.find("\n[").unwrap_or(text.len()) };
        let top_level = |span: &std::ops::Range<usize>| {
            span.start == 0 && if root_end == 0 { span.end == 0 } else { span.end + 2 >= root_end }
        };
        let field = match e.span() {
            Some(span) if !top_level(&span) => field_at(&text, span.start),
            _ => "(top level)".to_string(),
        };
        ConfigError::invalid(file, field, one_line(e.message()))
    })
}

/// The dotted field at byte `at` of TOML text written by `toml::to_string`: the table
/// header above it, and the key of its line if it has one.
fn field_at(text: &str, at: usize) -> String {
    let before = &text[..at.min(text.len())];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[').then(|| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    };
    let table = if let Some(h) = header(line) {
        return h;
    } else {
        before[..line_start].lines().rev().find_map(header).unwrap_or_default()
    };
    let key = line.split_once('=').map(|(k, _)| k.trim().trim_matches('"').to_string()).unwrap_or_default();
    match (table.is_empty(), key.is_empty()) {
        (true, true) => "(top level)".to_string(),
        (true, false) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A validated scenario with the document it was built from (the file's TOML, or a dict),
/// so that overrides apply to the document and go through the same validation again.
#[pyclass(module = "diveplane._native", frozen)]
struct NativeScenario {
    path: PathBuf,
    from_file: bool,
    doc: toml::Value,
    scenario: Scenario,
    /// The overrides applied since the file or dict, as `(key, value as TOML text)`, the last
    /// of each key kept: what `diveplane run --set` records in summary.json and the title.
    overrides: Vec<(String, String)>,
}

impl NativeScenario {
    fn build(py: Python<'_>, path: PathBuf, from_file: bool, doc: toml::Value) -> PyResult<Self> {
        let file: ScenarioFile = from_document(&doc, &path).map_err(config_error)?;
        // Building runs the governor's probe simulation: no need to hold the GIL.
        let scenario = py.detach(|| Scenario::from_file(&path, file)).map_err(config_error)?;
        Ok(Self { path, from_file, doc, scenario, overrides: Vec::new() })
    }
}

#[pymethods]
impl NativeScenario {
    /// Loads a scenario file exactly as `diveplane run` does.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let scenario = py.detach(|| Scenario::load(&path)).map_err(config_error)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| DiveplaneError::new_err(format!("{}: cannot read file: {e}", path.display())))?;
        let doc: toml::Value = parse_toml(&path, &text).map_err(config_error)?;
        Ok(Self { path, from_file: true, doc, scenario, overrides: Vec::new() })
    }

    /// Builds a scenario from a dict of the scenario file's schema; relative paths in it
    /// (`vehicle`) resolve against `base_dir`.
    #[staticmethod]
    fn from_dict(py: Python<'_>, value: &Bound<'_, PyAny>, base_dir: PathBuf) -> PyResult<Self> {
        let path = base_dir.join(DICT_NAME);
        let doc = dict_to_toml(value, &path)?;
        Self::build(py, path, false, doc)
    }

    /// A copy with `(dotted key, value)` overrides applied to the document, as
    /// `diveplane run --set` applies them (a key the schema does not have is refused).
    fn with_overrides(&self, py: Python<'_>, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        let mut doc = self.doc.clone();
        let mut applied = self.overrides.clone();
        for (key, value) in &overrides {
            let v =
                to_toml(value, key).map_err(|e| DiveplaneError::new_err(format!("{}: {e}", self.path.display())))?;
            applied.retain(|(k, _)| k != key);
            applied.push((key.clone(), v.to_string()));
            set_toml_path(&mut doc, key, v, true)
                .map_err(|e| config_error(ConfigError::invalid(&self.path, key, e)))?;
        }
        let file: ScenarioFile = from_document(&doc, &self.path).map_err(|e| {
            let keys: Vec<&str> = overrides.iter().map(|(k, _)| k.as_str()).collect();
            DiveplaneError::new_err(format!("{e} (after overriding {})", keys.join(", ")))
        })?;
        let scenario = py.detach(|| Scenario::from_file(&self.path, file)).map_err(config_error)?;
        Ok(Self { path: self.path.clone(), from_file: self.from_file, doc, scenario, overrides: applied })
    }

    /// The document as a dict (the file's keys as written, plus any overrides).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_toml(py, &self.doc)
    }

    /// The document as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.doc).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The scenario file, or `None` for a dict.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.from_file.then(|| self.path.clone())
    }

    /// The folder relative paths resolve against.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    /// The overrides applied by `with_overrides`, as `(key, value as TOML text)`.
    #[getter]
    fn overrides(&self) -> Vec<(String, String)> {
        self.overrides.clone()
    }

    /// The loader's warnings (what `diveplane run` prints as `warning: ...`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.scenario.warnings.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.scenario.file.name.clone()
    }

    #[getter]
    fn target_depth_m(&self) -> f64 {
        self.scenario.target_depth()
    }

    /// The figure layout the scenario asks for (`fig3` ... `combined`).
    #[getter]
    fn figure_layout(&self) -> String {
        layout_name(self.scenario.file.figure.layout)
    }

    /// Simulates the scenario with the GIL released, or, with a depth law or a pitch law
    /// written in Python in place of the file's, with the GIL held (the loop calls them).
    #[pyo3(signature = (depth_law=None, pitch_law=None))]
    fn run(
        &self,
        py: Python<'_>,
        depth_law: Option<&Bound<'_, PyAny>>,
        pitch_law: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<NativeRun> {
        if depth_law.is_none() && pitch_law.is_none() {
            let scenario = &self.scenario;
            let result = py.detach(|| scenario.run()).map_err(|f| self.stopped(py, scenario, f))?;
            return Ok(NativeRun::new(scenario, result));
        }
        let depth = depth_law.map(laws::PyDepthLaw::new).transpose()?;
        let pitch = match pitch_law {
            None => None,
            Some(obj) => {
                let Some(foils) = self.scenario.closed_loop.foils() else {
                    return Err(DiveplaneError::new_err(format!(
                        "{}: field `controller`: a pitch law flies the caudal foils, and this scenario has none: use one with kind = \"combined\" and [foils]",
                        self.path.display()
                    )));
                };
                Some(laws::PyPitchLaw::new(obj, foils.period())?)
            }
        };
        let mut slots = Vec::new();
        if let Some(d) = &depth {
            slots.push((format!("Python depth law {:?}", DepthLaw::name(d)), d.failure.clone()));
        }
        if let Some(p) = &pitch {
            slots.push((format!("Python pitch law {:?}", PitchLaw::name(p)), p.failure.clone()));
        }
        let failure = |slots: &[(String, laws::FailureSlot)]| -> Option<(String, laws::Failure)> {
            slots
                .iter()
                .find_map(|(who, slot)| slot.lock().unwrap_or_else(|p| p.into_inner()).take().map(|f| (who.clone(), f)))
        };
        let depth = depth.map(ScenarioDepthLaw::new);
        let pitch = pitch.map(|p| ScenarioPitchLaw::Custom(Box::new(p)));
        // Designing a reference governor runs the laws (its probe runs): a failure there is
        // the law's, reported as such.
        let scenario = match self.scenario.with_laws(depth, pitch) {
            Ok(s) => s,
            Err(e) => {
                return Err(match failure(&slots) {
                    Some((who, f)) => law_error(py, &self.path, &who, f, " of the reference governor's probe run"),
                    None => config_error(e),
                })
            }
        };
        let result = scenario.run();
        if let Some((who, f)) = failure(&slots) {
            let err = law_error(py, &self.path, &who, f, "");
            if let Err(stopped) = &result {
                attach_partial(py, &err, &scenario, stopped);
            }
            return Err(err);
        }
        let result = result.map_err(|f| self.stopped(py, &scenario, f))?;
        Ok(NativeRun::new(&scenario, result))
    }

    fn __repr__(&self) -> String {
        let source = if self.from_file {
            self.path.display().to_string()
        } else {
            format!("dict, base_dir {}", self.base_dir().display())
        };
        format!("Scenario({:?} from {source})", self.scenario.file.name)
    }
}

impl NativeScenario {
    /// The SimulationError of a run that stopped early, carrying its partial record.
    fn stopped(&self, py: Python<'_>, scenario: &Scenario, f: RunFailure) -> PyErr {
        let err = SimulationError::new_err(format!("{}: the run stopped early: {}", self.path.display(), f.error));
        attach_partial(py, &err, scenario, &f);
        err
    }
}

/// The error of a Python law that failed: a SimulationError naming the law and the time,
/// with the traceback in its message and the exception as its `__cause__`, for a law that
/// raised (a KeyboardInterrupt or SystemExit is raised as it is); a DiveplaneError for one
/// that returned something unusable.
fn law_error(py: Python<'_>, path: &Path, who: &str, f: laws::Failure, during: &str) -> PyErr {
    let at = format!("t = {:.6} s{during}", f.t);
    match f.fault {
        laws::Fault::Raised(e) => {
            if !e.is_instance_of::<pyo3::exceptions::PyException>(py) {
                return e;
            }
            let kind = e.get_type(py).name().map(|n| n.to_string()).unwrap_or_else(|_| "exception".into());
            let value = e.value(py);
            // The exception keeps its traceback as the cause, and the message carries it as text.
            if let Some(tb) = e.traceback(py) {
                let _ = value.setattr("__traceback__", tb);
            }
            let text = one_line(&value.str().map(|s| s.to_string()).unwrap_or_default());
            let traceback = py
                .import("traceback")
                .and_then(|m| {
                    m.getattr("format_exception")?.call1((value.get_type(), value, value.getattr("__traceback__")?))
                })
                .and_then(|lines| lines.extract::<Vec<String>>())
                .map(|lines| lines.concat())
                .unwrap_or_default();
            let err = SimulationError::new_err(format!(
                "{}: the {who} raised {kind}: {text} at {at}; the run stopped there\n{}",
                path.display(),
                traceback.trim_end()
            ));
            err.set_cause(py, Some(e));
            err
        }
        laws::Fault::BadValue(what) => DiveplaneError::new_err(format!("{}: the {who} {what} at {at}", path.display())),
    }
}

/// The linear analysis of a vehicle file (a path) or of a dict of the vehicle schema
/// (relative paths in it resolve against `base_dir`), as the JSON of `diveplane analyze --json`.
#[pyfunction]
#[pyo3(signature = (vehicle, base_dir))]
fn analyze_json(py: Python<'_>, vehicle: &Bound<'_, PyAny>, base_dir: PathBuf) -> PyResult<String> {
    let (params, path) = if vehicle.is_instance_of::<PyDict>() {
        let path = base_dir.join(DICT_NAME);
        let doc = dict_to_toml(vehicle, &path)?;
        let params: VehicleParams = from_document(&doc, &path).map_err(config_error)?;
        params.validate(&path).map_err(config_error)?;
        (params, path)
    } else {
        let path: PathBuf = vehicle.extract().map_err(|_| {
            DiveplaneError::new_err(format!("a vehicle is a path or a dict, got {}", vehicle.get_type()))
        })?;
        let path = if path.is_absolute() { path } else { base_dir.join(path) };
        (py.detach(|| VehicleParams::load(&path)).map_err(config_error)?, path)
    };
    let analysis = analyze_plant(&VehicleModel::new(&params))
        .map_err(|e| config_error(ConfigError::invalid(&path, "hydrodynamics", e.to_string())))?;
    serde_json::to_string(&analysis).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The native module; `diveplane/__init__.py` wraps it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DiveplaneError", py.get_type::<DiveplaneError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    // The columns every run has; a law's own outputs come between these (`Run.columns`).
    m.add("TIMESERIES_COLUMNS", timeseries::columns(&[]))?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<NativeScenario>()?;
    m.add_class::<NativeRun>()?;
    m.add_class::<laws::PyDepthInput>()?;
    m.add_class::<laws::PyPitchInput>()?;
    m.add_function(wrap_pyfunction!(analyze_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_dict_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_into, m)?)?;
    m.add_function(wrap_pyfunction!(closed_loop::closed_loop_json, m)?)?;
    m.add_class::<tuning::NativeTuned>()?;
    m.add_function(wrap_pyfunction!(tuning::tune_law, m)?)?;
    Ok(())
}
