//! `closed_loop_json`: the closed-loop analysis of `diveplane analyze SCENARIO --closed-loop`
//! (L(s) of a linear depth law broken at the camber input, its margins and sensitivity peak)
//! for a scenario object, as the same JSON the CLI writes.

use super::{DiveplaneError, NativeScenario};
use diveplane::analysis::analyze_plant;
use diveplane::analysis::closed_loop::loop_model;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// `{"loop": {law, states, a, b, c, d}, "margins": {...}, "bode": [{w_rad_s, magnitude_db,
/// phase_deg}, ...]}` for `count` log-spaced frequencies over `[w_min, w_max]` rad/s.
#[pyfunction]
#[pyo3(signature = (scenario, w_min = 1e-3, w_max = 1e3, count = 25))]
pub(crate) fn closed_loop_json(
    scenario: PyRef<'_, NativeScenario>,
    w_min: f64,
    w_max: f64,
    count: usize,
) -> PyResult<String> {
    let name = scenario.path.display().to_string();
    let failed = |e: &dyn std::fmt::Display| DiveplaneError::new_err(format!("{name}: {e}"));
    if !(w_min > 0.0 && w_max > w_min && w_max.is_finite() && (2..=100_000).contains(&count)) {
        return Err(DiveplaneError::new_err(format!(
            "{name}: a Bode grid needs 0 < w_min < w_max (finite) and 2 to 100000 points, got w_min = {w_min}, w_max = {w_max}, count = {count}"
        )));
    }
    let s = &scenario.scenario;
    let plant = analyze_plant(s.plant_model()).map_err(|e| failed(&format!("the plant's linear model: {e}")))?;
    let l = loop_model(&plant, s.closed_loop.depth_law()).map_err(|e| failed(&e))?;
    let margins = l.margins().map_err(|e| failed(&e))?;
    let bode: Vec<serde_json::Value> = l
        .bode(w_min, w_max, count)
        .map_err(|e| failed(&e))?
        .into_iter()
        .map(|(w, db, deg)| serde_json::json!({"w_rad_s": w, "magnitude_db": db, "phase_deg": deg}))
        .collect();
    let v = serde_json::json!({"scenario": name, "loop": l, "margins": margins, "bode": bode});
    serde_json::to_string(&v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}
