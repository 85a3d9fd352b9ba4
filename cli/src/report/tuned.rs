//! The report's tuned comparison: every law of `sweeps/comparison.toml` before and after
//! the one tuning procedure of `diveplane tune` (cli/src/commands/tune.rs), side by side, with the
//! procedure, the held-out result from each tuned file's header, and a plain statement,
//! computed from the table, of where the paper's laws win and lose.

use crate::comparison::{camber_rms_spread, spread, Cell};
use std::fmt::Write as _;

/// The paper's laws among the comparison's names.
const PAPER_LAWS: [&str; 2] = ["eq13", "combined"];

fn find<'a>(cells: &'a [Cell], law: &str, condition: &str, plant: &str, tuned: bool) -> Option<&'a Cell> {
    cells.iter().find(|c| c.law == law && c.condition == condition && c.plant == plant && c.tuned == tuned)
}

fn median_error_cm(c: Option<&Cell>) -> Option<f64> {
    c.and_then(|c| spread(c, |s| s.max_depth_error_m * 100.0)).map(|x| x.0)
}

fn cell_text(c: Option<&Cell>) -> (String, String, String) {
    let Some(c) = c else { return ("-".into(), "-".into(), "-".into()) };
    let runs = if c.failures.is_empty() {
        c.runs.len().to_string()
    } else {
        format!("{} ({} stopped)", c.runs.len(), c.failures.len())
    };
    let err = spread(c, |s| s.max_depth_error_m * 100.0).map_or("-".into(), |m| format!("{:.2}", m.0));
    let rms = camber_rms_spread(c).map_or("-".into(), |m| format!("{:.2}", m.0 * 1e3));
    (runs, err, rms)
}

/// Appends the tuned section; nothing when no cell is tuned.
pub(crate) fn render_tuned(out: &mut String, cells: &[Cell], headers: &[(String, Vec<String>)]) {
    if !cells.iter().any(|c| c.tuned) {
        return;
    }
    let mut laws: Vec<&str> = Vec::new();
    let mut conditions: Vec<&str> = Vec::new();
    let mut plants: Vec<&str> = Vec::new();
    for c in cells {
        for (list, v) in [(&mut laws, &c.law), (&mut conditions, &c.condition), (&mut plants, &c.plant)] {
            if !list.contains(&v.as_str()) {
                list.push(v);
            }
        }
    }
    let _ = writeln!(out, "## Every law tuned by one procedure\n");
    let _ = writeln!(
        out,
        "The untuned laws above are as their files give them (the baselines by pole placement at 0.5 rad/s or Bryson weights, without feed-forward). Below, every law, the paper's Eq. (13) and the combined controller included, is tuned by the same procedure (`diveplane tune`, `crates/diveplane/src/tuning/mod.rs`): a seeded Latin hypercube then Nelder-Mead over each law's gains in log space (two decades either side of the untuned value), the same evaluation budget for every law, on the same training runs (nominal plant; calm, the Section C wave as a regular head sea and both seas with seeds 1-2, all in the relative-velocity formulation of `docs/waves.md`), minimising the mean over runs of max depth error / 1 cm + camber RMS / camber limit (40 mm), with every actuator limit on and a stopped run costing 1000. The baselines are tuned with the reference feed-forward (`feedforward = \"reference\"`), which the paper's laws have by construction. Seeds 4-6 and the +-25 % plants are held out. Tables: medians over seeds; camber RMS over the whole run.\n"
    );
    for (law, lines) in headers {
        let pick = |prefix: &str| lines.iter().find(|l| l.starts_with(prefix)).cloned().unwrap_or_default();
        let _ = writeln!(out, "- `{law}`: {} {} {}", pick("Optimiser"), pick("Training objective"), pick("Held out"));
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "| law | condition | plant | runs untuned / tuned | max depth error [cm] untuned / tuned | camber RMS [mm] untuned / tuned |\n|---|---|---|---|---|---|"
    );
    for plant in &plants {
        for law in &laws {
            for condition in &conditions {
                let (ru, eu, cu) = cell_text(find(cells, law, condition, plant, false));
                let (rt, et, ct) = cell_text(find(cells, law, condition, plant, true));
                let _ = writeln!(out, "| {law} | {condition} | {plant} | {ru} / {rt} | {eu} / {et} | {cu} / {ct} |");
            }
        }
    }
    let _ = writeln!(out);
    // Where the paper's laws win and lose, tuned against tuned, by median max depth error.
    let _ = writeln!(out, "Tuned against tuned, by median max depth error (lower wins):\n");
    for plant in &plants {
        for condition in &conditions {
            let mut ranked: Vec<(f64, &str)> = laws
                .iter()
                .filter_map(|l| {
                    let c = find(cells, l, condition, plant, true)?;
                    let e = median_error_cm(Some(c))?;
                    // A law that lost a run ranks behind every law that finished all.
                    Some((if c.failures.is_empty() { e } else { e + 1e6 }, *l))
                })
                .collect();
            ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
            let Some(best) = ranked.first() else { continue };
            let paper_best = ranked.iter().find(|(_, l)| PAPER_LAWS.contains(l));
            let verdict = match paper_best {
                Some((_, l)) if *l == best.1 => format!("the paper's `{l}` wins"),
                Some((e, l)) => format!(
                    "the paper's laws lose: best of them `{l}` ({}), winner `{}` ({})",
                    shown(*e),
                    best.1,
                    shown(best.0)
                ),
                None => "no paper law finished".into(),
            };
            let order: Vec<String> = ranked.iter().map(|(e, l)| format!("{l} {}", shown(*e))).collect();
            let _ = writeln!(out, "- {condition}, {plant}: {verdict} ({})", order.join(", "));
        }
    }
    let _ = writeln!(out);
}

fn shown(e: f64) -> String {
    if e >= 1e6 {
        format!("{:.2} cm, some runs stopped", e - 1e6)
    } else {
        format!("{e:.2} cm")
    }
}
