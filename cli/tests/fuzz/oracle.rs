//! The fuzz harness's oracle: the outcome class of one case from its exit, its stderr and
//! the outputs it left (clean refusal, divergence, complete finite success, or a failure).

use super::{Job, KILL_AFTER};
use std::path::Path;

/// The outcome classes counted by the harness; the last five are failures.
pub(crate) const CLASSES: &[&str] =
    &["rejected", "rejected_usage", "diverged", "ok", "panic", "abort", "timeout", "accepted_invalid", "bad_error"];

pub(crate) struct Outcome {
    pub(crate) class: &'static str,
    pub(crate) detail: String,
}

pub(crate) fn is_failure(class: &str) -> bool {
    matches!(class, "panic" | "abort" | "timeout" | "accepted_invalid" | "bad_error")
}

fn finite_json(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => a.iter().all(finite_json),
        serde_json::Value::Object(o) => o.values().all(finite_json),
        _ => true,
    }
}

fn has_non_finite_text(s: &str) -> bool {
    s.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-'))
        .any(|w| matches!(w.trim_start_matches('-').to_ascii_lowercase().as_str(), "nan" | "inf" | "infinity"))
}

/// A complete, finite time series: rows of the header's width, no infinity, and NaN only in
/// a column that is NaN throughout (a signal the law does not have, e.g. b* of the
/// sliding-mode law).
fn check_timeseries(ts: &str) -> Result<(), String> {
    let mut lines = ts.lines();
    let width = lines.next().ok_or("timeseries.csv is empty")?.split(',').count();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    if rows.is_empty() {
        return Err("timeseries.csv has no rows".into());
    }
    if let Some(r) = rows.iter().find(|r| r.len() != width) {
        return Err(format!("timeseries.csv: a row of {} fields under a header of {width}", r.len()));
    }
    for c in 0..width {
        let nan = rows.iter().filter(|r| r[c] == "NaN").count();
        if rows.iter().any(|r| has_non_finite_text(r[c]) && r[c] != "NaN") || (nan > 0 && nan < rows.len()) {
            return Err(format!("timeseries.csv: column {c} holds a non-finite value"));
        }
    }
    Ok(())
}

/// Leftover temporaries in a finished output.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for d in [dir.to_path_buf(), dir.join("parts")] {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if n.contains(".tmp") || n.contains(".new-") || n == ".diveplane.lock" {
                out.push(n);
            }
        }
    }
    out
}

/// Checks a successful command's outputs: complete and finite.
fn check_ok(job: &Job, dir: &Path, stdout: &str) -> Result<(), String> {
    let out = dir.join("out");
    match job {
        Job::Run { .. } => {
            let summary: serde_json::Value = serde_json::from_slice(
                &std::fs::read(out.join("summary.json")).map_err(|e| format!("summary.json: {e}"))?,
            )
            .map_err(|e| format!("summary.json: {e}"))?;
            if !finite_json(&summary) {
                return Err("summary.json holds a non-finite number".into());
            }
            let ts = std::fs::read_to_string(out.join("timeseries.csv")).map_err(|e| format!("timeseries.csv: {e}"))?;
            check_timeseries(&ts)?;
            for f in ["figure.png", "figure.svg"] {
                if !out.join(f).is_file() {
                    return Err(format!("{f} missing"));
                }
            }
        }
        Job::Analyze { .. } | Job::Calibrate { .. } => {
            if stdout.trim().is_empty() || has_non_finite_text(stdout) {
                return Err(format!(
                    "stdout is empty or non-finite: {}",
                    stdout.lines().take(3).collect::<Vec<_>>().join(" | ")
                ));
            }
        }
        Job::Sweep { .. } | Job::Resume { .. } => {
            let m: diveplane_sweep::Manifest =
                serde_json::from_slice(&std::fs::read(out.join("sweep.json")).map_err(|e| format!("sweep.json: {e}"))?)
                    .map_err(|e| format!("sweep.json: {e}"))?;
            let rows = diveplane_sweep::store::read_table(&out.join("runs.parquet"), &diveplane_sweep::layout_of(&m))
                .map_err(|e| e.to_string())?;
            let ids: Vec<u64> = rows.iter().map(|r| r.id).collect();
            if ids != (0..m.total).collect::<Vec<_>>() {
                return Err(format!("runs.parquet ids are not 0..{} once each: {ids:?}", m.total));
            }
            if rows.iter().any(|r| r.params.iter().any(|v| !v.is_finite())) {
                return Err("a parameter value is not finite".into());
            }
            if !out.join("summary.json").is_file() {
                return Err("summary.json missing".into());
            }
        }
    }
    let left = temporaries(&out);
    if !left.is_empty() {
        return Err(format!("temporaries left: {left:?}"));
    }
    Ok(())
}

pub(crate) fn classify(job: &Job, dir: &Path, code: Option<i32>, killed: bool, stdout: &str, stderr: &str) -> Outcome {
    let o = |class, detail: String| Outcome { class, detail };
    let first = stderr.lines().find(|l| !l.starts_with("warning: ")).unwrap_or("").to_string();
    if killed {
        return o("timeout", format!("killed after {} s", KILL_AFTER.as_secs()));
    }
    if code == Some(101) || stderr.contains("panicked") {
        return o("panic", stderr.lines().take(3).collect::<Vec<_>>().join(" | "));
    }
    let Some(code) = code else { return o("abort", stderr.lines().take(3).collect::<Vec<_>>().join(" | ")) };
    if stderr.contains("memory allocation") {
        return o("abort", first);
    }
    match code {
        0 => match check_ok(job, dir, stdout) {
            Ok(()) => o("ok", String::new()),
            Err(e) => o("accepted_invalid", e),
        },
        // clap's own usage errors (exit 2) come with its usage lines.
        2 if stderr.starts_with("error: ") && stderr.contains("--help") => o("rejected_usage", first),
        1 => {
            let lines: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("warning: ")).collect();
            let names_where =
                super::FILES.iter().chain(&["missing.toml", "/dev/", "out:", "out/", "--"]).any(|n| first.contains(n))
                    || first.contains(&dir.display().to_string());
            if lines.len() != 1 || !first.starts_with("error: ") || !names_where {
                o("bad_error", stderr.to_string())
            } else if first.contains("diverged at t =") || first.contains("stopped at t =") {
                o("diverged", first)
            } else {
                o("rejected", first)
            }
        }
        _ => o("bad_error", format!("exit {code}: {stderr}")),
    }
}
