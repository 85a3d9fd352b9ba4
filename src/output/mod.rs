//! Outputs at the edge: the time-series CSV, `summary.json`, the paper's figures
//! (PNG and SVG) and the comparison report. Every file is written atomically.

pub mod figures;
pub mod report;
pub mod timeseries;

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename,
/// so a reader never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

use crate::scenario::{RunResult, Scenario};

/// Writes `timeseries.csv`, `summary.json` and the scenario's figure into `dir`.
pub fn write_run(scenario: &Scenario, result: &RunResult, dir: &Path) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let target = scenario.target_depth();
    let csv = timeseries::to_csv(&result.samples, target).map_err(|e| e.to_string())?;
    let csv_path = dir.join("timeseries.csv");
    write_atomic(&csv_path, &csv).map_err(|e| io(&csv_path, e))?;
    let json = serde_json::to_vec_pretty(&result.summary).map_err(|e| e.to_string())?;
    let json_path = dir.join("summary.json");
    write_atomic(&json_path, &json).map_err(|e| io(&json_path, e))?;
    let layout = scenario.file.figure.layout;
    let title = scenario.file.description.clone().unwrap_or_else(|| scenario.file.name.clone());
    if !result.cycles.is_empty() {
        let cycles_path = dir.join("cycles.csv");
        let text = timeseries::cycles_csv(&result.cycles).map_err(|e| e.to_string())?;
        write_atomic(&cycles_path, &text).map_err(|e| io(&cycles_path, e))?;
    }
    figures::write_figure(dir, "figure", &title, &figures::panels(layout, &result.samples, &result.cycles))
}
