//! Laws written in Python, plugged into a scenario's closed loop in place of the file's:
//! a depth law (the `DepthLaw` shape: `command(inp)` returning the camber, and its own
//! continuous states if it names them) and a pitch law (the `PitchLaw` shape: `cycle(inp)`
//! once per flap cycle returning the two Strouhal deviations).
//!
//! The loop calls them with the GIL held. A law that raises, or returns something that is
//! not a finite number of the right shape, stops the run at once: the law returns
//! [`LawError::Failed`], which the loop turns into a fault at that time, and the failure
//! itself (the Python exception, or what was wrong with the value, and the time) waits in
//! the shared [`FailureSlot`] for the caller to report.

use diveplane::control::{DepthCommand, DepthInput, DepthLaw, LawError, PitchLaw, PitchRequest};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::fmt;
use std::sync::{Arc, Mutex};

/// The most own states a Python depth law may name (the loop holds 16 states in all: the
/// plant's 4, the camber servo's and the command model's come first).
pub const MAX_AUX: usize = 8;

/// What went wrong in a Python law.
pub enum Fault {
    /// It raised this exception.
    Raised(PyErr),
    /// It returned this (described: "returned ... ; ...").
    BadValue(String),
}

/// A law's first failure: when, and what.
pub struct Failure {
    /// The time (s) of the call that failed (for a pitch law, the cycle's k T_p).
    pub t: f64,
    /// What went wrong.
    pub fault: Fault,
}

/// The first failure of a law, shared by all copies of it that the loop makes.
pub type FailureSlot = Arc<Mutex<Option<Failure>>>;

fn record(slot: &FailureSlot, t: f64, fault: Fault) {
    let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
    if s.is_none() {
        *s = Some(Failure { t, fault });
    }
}

fn failed(slot: &FailureSlot) -> bool {
    slot.lock().map(|s| s.is_some()).unwrap_or(true)
}

/// Interns a name for the `&'static str` the law traits hand out (names repeat across runs,
/// so each distinct one is leaked once).
fn intern(name: &str) -> &'static str {
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(n) = names.iter().find(|n| **n == name) {
        return n;
    }
    let leaked: &'static str = Box::leak(name.to_string().into_boxed_str());
    names.push(leaked);
    leaked
}

fn intern_list(list: &[String]) -> &'static [&'static str] {
    static LISTS: Mutex<Vec<&'static [&'static str]>> = Mutex::new(Vec::new());
    let items: Vec<&'static str> = list.iter().map(|s| intern(s)).collect();
    let mut lists = LISTS.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(l) = lists.iter().find(|l| **l == items.as_slice()) {
        return l;
    }
    let leaked: &'static [&'static str] = Box::leak(items.into_boxed_slice());
    lists.push(leaked);
    leaked
}

/// A float64 numpy array of `values`.
fn numpy_array<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    static ARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let array = ARRAY.get_or_try_init(py, || py.import("numpy")?.getattr("array").map(Bound::unbind))?;
    array.bind(py).call1((PyTuple::new(py, values)?, "float64"))
}

/// A value that is one real number: a float (numpy's float64 is one), an int, or any numpy
/// scalar or 0-d array; not a bool, a string, a sequence or an array of another shape.
fn real(v: &Bound<'_, PyAny>) -> Result<f64, String> {
    if let Ok(f) = v.cast::<PyFloat>() {
        return Ok(f.value());
    }
    if v.is_instance_of::<PyBool>() {
        return Err(format!("a bool ({v})"));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<f64>().map_err(|e| format!("an int that is no float64 ({e})"));
    }
    let type_name = v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    if let Ok(ndim) = v.getattr("ndim").and_then(|n| n.extract::<usize>()) {
        if ndim == 0 && !type_name.starts_with("bool") {
            if let Ok(f) = v.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
                return Ok(f);
            }
        }
        let shape = v.getattr("shape").map(|s| s.to_string()).unwrap_or_default();
        return Err(format!("a {type_name} of shape {shape}"));
    }
    if v.is_none() {
        return Err("None".into());
    }
    Err(format!("a {type_name}"))
}

/// `n` real numbers from a sequence (a list, a tuple or a 1-d array).
fn reals(v: &Bound<'_, PyAny>, n: usize, into: &mut [f64]) -> Result<(), String> {
    if v.is_instance_of::<PyString>() || v.hasattr("__len__").ok() != Some(true) {
        return Err(real(v).map_or_else(|d| d, |_| "a single number".into()));
    }
    if let Ok(ndim) = v.getattr("ndim").and_then(|n| n.extract::<usize>()) {
        if ndim != 1 {
            let shape = v.getattr("shape").map(|s| s.to_string()).unwrap_or_default();
            return Err(format!("an array of shape {shape}"));
        }
    }
    let len = v.len().map_err(|e| e.to_string())?;
    if len != n {
        return Err(format!("{len} values"));
    }
    for (i, slot) in into.iter_mut().enumerate().take(n) {
        let item = v.get_item(i).map_err(|e| e.to_string())?;
        let x = real(&item).map_err(|d| format!("{d} at index {i}"))?;
        if !x.is_finite() {
            return Err(format!("{x} at index {i}"));
        }
        *slot = x;
    }
    Ok(())
}

/// What a Python depth law sees at one instant (the Rust `DepthInput`).
#[pyclass(module = "diveplane._native", name = "DepthInput", frozen)]
pub struct PyDepthInput {
    /// Time (s).
    #[pyo3(get)]
    t: f64,
    state: [f64; 4],
    reference_: [f64; 4],
    aux_: [f64; MAX_AUX],
    n_aux: usize,
    /// The camber actuator's magnitude limit (m); inf when it has none.
    #[pyo3(get)]
    camber_max: f64,
    /// The foils' net normal force f_p (N, positive down); 0 without active foils.
    #[pyo3(get)]
    foil_force: f64,
    /// Their net pitch moment m_p (N m, positive nose up).
    #[pyo3(get)]
    foil_moment: f64,
    /// Cycle-mean force F_10 + F_20 (N).
    #[pyo3(get)]
    foil_mean_force: f64,
    /// Cycle-mean moment M_10 + M_20 (N m).
    #[pyo3(get)]
    foil_mean_moment: f64,
}

#[pymethods]
impl PyDepthInput {
    /// The plant state (z, w, q, theta) in m, m/s, rad/s, rad, as a numpy array.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        numpy_array(py, &self.state)
    }
    /// The reference (y_r, y_r', y_r'', y_r''') in m, m/s, m/s², m/s³, as a numpy array.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        numpy_array(py, &self.reference_)
    }
    /// The law's own states, in its `aux_names` order, as a numpy array.
    #[getter]
    fn aux<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        numpy_array(py, &self.aux_[..self.n_aux])
    }
    /// Depth z (m, positive down).
    #[getter]
    fn z(&self) -> f64 {
        self.state[0]
    }
    /// Heave velocity w (m/s).
    #[getter]
    fn w(&self) -> f64 {
        self.state[1]
    }
    /// Pitch rate q (rad/s).
    #[getter]
    fn q(&self) -> f64 {
        self.state[2]
    }
    /// Pitch angle theta (rad).
    #[getter]
    fn theta(&self) -> f64 {
        self.state[3]
    }
    /// The reference depth y_r (m).
    #[getter]
    fn y_r(&self) -> f64 {
        self.reference_[0]
    }
    fn __repr__(&self) -> String {
        format!(
            "DepthInput(t={}, x={:?}, reference={:?}, aux={:?}, camber_max={})",
            self.t,
            self.state,
            self.reference_,
            &self.aux_[..self.n_aux],
            self.camber_max
        )
    }
}

/// What a Python pitch law sees at the start of flap cycle k.
#[pyclass(module = "diveplane._native", name = "PitchInput", frozen)]
pub struct PyPitchInput {
    /// The cycle's index k (from 0).
    #[pyo3(get)]
    k: usize,
    /// Its start k T_p (s).
    #[pyo3(get)]
    t: f64,
    /// theta~(k) = theta - theta* (rad).
    #[pyo3(get)]
    theta_err: f64,
}

#[pymethods]
impl PyPitchInput {
    fn __repr__(&self) -> String {
        format!("PitchInput(k={}, t={}, theta_err={})", self.k, self.t, self.theta_err)
    }
}

/// The law's name: its `name` attribute, else its class's (or function's) name.
fn law_name(obj: &Bound<'_, PyAny>, role: &str) -> PyResult<String> {
    if let Ok(n) = obj.getattr("name") {
        if !n.is_callable() {
            let s: String = n.extract().map_err(|_| {
                crate::DiveplaneError::new_err(format!("{role}.name: must be a string, got {}", n.get_type()))
            })?;
            let s = s.trim().to_string();
            if s.is_empty() || s.len() > 64 || s.chars().any(char::is_control) {
                return Err(crate::DiveplaneError::new_err(format!(
                    "{role}.name: must be 1 to 64 printable characters, got {s:?}"
                )));
            }
            return Ok(s);
        }
    }
    let named = if obj.hasattr("__name__")? && obj.hasattr("__call__")? && !obj.hasattr("command")? {
        obj.getattr("__name__")?
    } else {
        obj.get_type().getattr("__name__")?
    };
    Ok(named.extract::<String>().unwrap_or_else(|_| role.to_string()))
}

/// `obj.<method>` if it has one, else `obj` itself when callable.
fn entry(obj: &Bound<'_, PyAny>, method: &str, role: &str, shape: &str) -> PyResult<Py<PyAny>> {
    match obj.getattr(method) {
        Ok(m) if m.is_callable() => Ok(m.unbind()),
        _ if obj.is_callable() => Ok(obj.clone().unbind()),
        _ => Err(crate::DiveplaneError::new_err(format!(
            "{role}: a {} has no {method}() method and is not callable ({shape})",
            obj.get_type()
        ))),
    }
}

/// A Python object as a depth law.
#[derive(Clone)]
pub struct PyDepthLaw {
    command: Arc<Py<PyAny>>,
    name: &'static str,
    aux_names: &'static [&'static str],
    initial: [f64; MAX_AUX],
    /// The first failure, for the caller.
    pub failure: FailureSlot,
}

impl fmt::Debug for PyDepthLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PyDepthLaw({:?}, aux {:?})", self.name, self.aux_names)
    }
}

const DEPTH_SHAPE: &str =
    "a depth law has command(inp) returning the camber delta in m, or (delta, aux_rates) when it names aux_names";

impl PyDepthLaw {
    /// Wraps `obj`, reading its name, its states' names and their initial values now.
    pub fn new(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let role = "depth_law";
        let command = entry(obj, "command", role, DEPTH_SHAPE)?;
        let name = law_name(obj, role)?;
        let err = |field: &str, problem: String| {
            crate::DiveplaneError::new_err(format!("{role} {name:?}: {field}: {problem}"))
        };
        let names: Vec<String> = match obj.getattr("aux_names") {
            Err(_) => Vec::new(),
            Ok(v) if v.is_none() => Vec::new(),
            Ok(v) => {
                if v.is_instance_of::<PyString>() {
                    return Err(err("aux_names", "must be a sequence of strings, got one string".into()));
                }
                v.extract().map_err(|_| err("aux_names", format!("must be a sequence of strings, got {v}")))?
            }
        };
        if names.len() > MAX_AUX {
            return Err(err("aux_names", format!("{} states; a Python law may have at most {MAX_AUX}", names.len())));
        }
        if let Some(bad) = names.iter().find(|n| n.is_empty() || n.len() > 64 || n.chars().any(char::is_control)) {
            return Err(err("aux_names", format!("{bad:?} is not a name (1 to 64 printable characters)")));
        }
        let mut initial = [0.0; MAX_AUX];
        if let Ok(v) = obj.getattr("initial_aux") {
            if !v.is_none() {
                let v = if v.is_callable() { v.call0()? } else { v };
                reals(&v, names.len(), &mut initial)
                    .map_err(|d| err("initial_aux", format!("must be {} finite numbers, got {d}", names.len())))?;
            }
        }
        Ok(Self {
            command: Arc::new(command),
            name: intern(&name),
            aux_names: intern_list(&names),
            initial,
            failure: Arc::new(Mutex::new(None)),
        })
    }

    fn evaluate(&self, py: Python<'_>, input: &DepthInput, aux_rates: &mut [f64]) -> Result<f64, Fault> {
        let n = self.aux_names.len();
        let mut aux = [0.0; MAX_AUX];
        aux[..n].copy_from_slice(&input.aux[..n]);
        let inp = PyDepthInput {
            t: input.t,
            state: input.x,
            reference_: input.reference,
            aux_: aux,
            n_aux: n,
            camber_max: input.camber_max,
            foil_force: input.foil.force,
            foil_moment: input.foil.moment,
            foil_mean_force: input.foil.mean_force,
            foil_mean_moment: input.foil.mean_moment,
        };
        let out = self.command.bind(py).call1((inp,)).map_err(Fault::Raised)?;
        let bad = |d: String| Fault::BadValue(d);
        let delta_of = |v: &Bound<'_, PyAny>| -> Result<f64, Fault> {
            let delta = real(v).map_err(|d| bad(format!("returned {d} as the camber; it must be a float (m)")))?;
            if delta.is_finite() {
                Ok(delta)
            } else {
                Err(bad(format!("returned the camber {delta}; it must be a finite number (m)")))
            }
        };
        if n == 0 {
            return delta_of(&out);
        }
        let pair = if out.is_instance_of::<PyTuple>() || out.is_instance_of::<PyList>() {
            out.len().ok().filter(|&l| l == 2).and_then(|_| Some((out.get_item(0).ok()?, out.get_item(1).ok()?)))
        } else {
            None
        };
        let Some((delta, rates)) = pair else {
            let what = real(&out).map_or_else(|d| d, |_| "a single number".into());
            return Err(bad(format!(
                "returned {what}; a law with aux_names {:?} returns (delta, aux_rates)",
                self.aux_names
            )));
        };
        let delta = delta_of(&delta)?;
        reals(&rates, n, aux_rates)
            .map_err(|d| bad(format!("returned aux_rates {d}; it must be {n} finite numbers (aux_names order)")))?;
        Ok(delta)
    }
}

impl DepthLaw for PyDepthLaw {
    fn name(&self) -> &'static str {
        self.name
    }
    fn aux_names(&self) -> &'static [&'static str] {
        self.aux_names
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        let n = aux.len().min(MAX_AUX);
        aux[..n].copy_from_slice(&self.initial[..n]);
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        // After a failure every later call fails too (the loop may probe the law once more
        // while it reports the fault).
        if failed(&self.failure) {
            return Err(LawError::Failed { law: self.name });
        }
        match Python::attach(|py| self.evaluate(py, input, aux_rates)) {
            Ok(delta) => Ok(DepthCommand::new(delta, input.x[0])),
            Err(fault) => {
                record(&self.failure, input.t, fault);
                Err(LawError::Failed { law: self.name })
            }
        }
    }
}

/// A Python object as a pitch law. Each copy the loop makes (one per run, and one per probe
/// run of a reference governor) is a `copy.deepcopy` of the object, so that a law keeping
/// its own history starts every run afresh and the caller's object is left as it was.
pub struct PyPitchLaw {
    obj: Py<PyAny>,
    name: &'static str,
    period: f64,
    k: usize,
    /// The first failure, for the caller.
    pub failure: FailureSlot,
}

const PITCH_SHAPE: &str =
    "a pitch law has cycle(inp) returning the Strouhal deviations (st1, st2) of the two foils for the cycle";

fn deepcopy<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    obj.py().import("copy")?.getattr("deepcopy")?.call1((obj,))
}

impl PyPitchLaw {
    /// Wraps a copy of `obj` for foils flapping with period `period` (s).
    pub fn new(obj: &Bound<'_, PyAny>, period: f64) -> PyResult<Self> {
        let role = "pitch_law";
        match obj.getattr("cycle") {
            Ok(m) if m.is_callable() => {}
            _ => {
                return Err(crate::DiveplaneError::new_err(format!(
                    "{role}: a {} has no cycle() method ({PITCH_SHAPE})",
                    obj.get_type()
                )))
            }
        }
        let name = law_name(obj, role)?;
        let copy = deepcopy(obj).map_err(|e| {
            crate::DiveplaneError::new_err(format!(
                "{role} {name:?}: cannot be copied with copy.deepcopy ({e}); every run flies a fresh copy"
            ))
        })?;
        Ok(Self { obj: copy.unbind(), name: intern(&name), period, k: 0, failure: Arc::new(Mutex::new(None)) })
    }

    fn evaluate(&mut self, py: Python<'_>, theta_err: f64, t: f64) -> Result<[f64; 2], Fault> {
        let inp = PyPitchInput { k: self.k, t, theta_err };
        let out = self.obj.bind(py).call_method1("cycle", (inp,)).map_err(Fault::Raised)?;
        let mut st = [0.0; 2];
        reals(&out, 2, &mut st).map_err(|d| {
            Fault::BadValue(format!(
                "returned {d} as the Strouhal deviations; it must be two finite numbers (st1, st2)"
            ))
        })?;
        Ok(st)
    }
}

impl Clone for PyPitchLaw {
    fn clone(&self) -> Self {
        let obj = Python::attach(|py| {
            let bound = self.obj.bind(py);
            // Copyable when wrapped, so this fails only for a law whose state no longer copies;
            // the copies then share the object.
            deepcopy(bound).map(Bound::unbind).unwrap_or_else(|_| bound.clone().unbind())
        });
        Self { obj, name: self.name, period: self.period, k: self.k, failure: self.failure.clone() }
    }
}

impl fmt::Debug for PyPitchLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PyPitchLaw({:?}, cycle {})", self.name, self.k)
    }
}

impl PitchLaw for PyPitchLaw {
    fn name(&self) -> &'static str {
        self.name
    }
    fn cycle(&mut self, theta_err: f64) -> PitchRequest {
        // The loop calls try_cycle; this is the trait's infallible form.
        self.try_cycle(theta_err).unwrap_or(PitchRequest { st_deviation: [0.0; 2], prediction_error: None })
    }
    fn try_cycle(&mut self, theta_err: f64) -> Result<PitchRequest, LawError> {
        let t = self.k as f64 * self.period;
        if failed(&self.failure) {
            return Err(LawError::Failed { law: self.name });
        }
        let result = Python::attach(|py| self.evaluate(py, theta_err, t));
        self.k += 1;
        match result {
            Ok(st) => Ok(PitchRequest { st_deviation: st, prediction_error: None }),
            Err(fault) => {
                record(&self.failure, t, fault);
                Err(LawError::Failed { law: self.name })
            }
        }
    }
    fn applied(&mut self, st_deviation: [f64; 2]) {
        // The loop calls try_applied; this is the trait's infallible form.
        let _ = self.try_applied(st_deviation);
    }
    fn try_applied(&mut self, st_deviation: [f64; 2]) -> Result<(), LawError> {
        let t = self.k.saturating_sub(1) as f64 * self.period;
        let raised = Python::attach(|py| {
            let obj = self.obj.bind(py);
            match obj.hasattr("applied") {
                Ok(true) => obj.call_method1("applied", (st_deviation[0], st_deviation[1])).err(),
                Ok(false) => None,
                Err(e) => Some(e),
            }
        });
        match raised {
            None => Ok(()),
            Some(e) => {
                // The run stops at this cycle, not at the next one.
                record(&self.failure, t, Fault::Raised(e));
                Err(LawError::Failed { law: self.name })
            }
        }
    }
}
