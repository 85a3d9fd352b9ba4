//! `diveplane paper`: every paper scenario, the combined and physical-vehicle ones, the
//! wave trade-off sweep and the law comparison, written with report.md into one folder.

use super::run::run_into;
use crate::outdir::OutputDir;
use crate::{comparison, report};
use anyhow::{bail, Context, Result};
use diveplane::analysis::LinearAnalysis;
use diveplane::scenario::Scenario;
use figures::{draw_comparison, run_tradeoff};
use std::path::{Path, PathBuf};

mod figures;

/// Runs everything into `out` (default: results/paper of the repository) from the scenario
/// folder `scenarios` and the optional sections (by default those the repository has).
pub fn command(out: Option<PathBuf>, scenarios: Option<PathBuf>, given: Sections, force: bool) -> Result<()> {
    let paths = paper_paths(out, scenarios)?;
    let sections = PaperSections {
        combined: optional_input(given.combined, &paths.root, "scenarios/combined")?,
        physical: optional_input(given.physical, &paths.root, "scenarios/physical")?,
        tradeoff: optional_input(given.tradeoff, &paths.root, "sweeps/wave_tradeoff.toml")?,
        comparison: optional_input(given.comparison, &paths.root, "sweeps/comparison.toml")?,
        vehicle_computer: optional_input(given.vehicle_computer, &paths.root, "sweeps/vehicle_computer.toml")?,
    };
    write_paper(&paths.scenarios, &sections, &paths.out, force)
}

pub(crate) const REPORT_NOTES: &str = r#"## Notes

- **Calibration.** One value is calibrated: `camber.camber_ref` in `vehicles/paper.toml`, the camber whose
  nondimensional value is 1, chosen so that the nominal Fig. 3 run peaks at the paper's delta_m = 26.3 mm
  (`diveplane calibrate scenarios/paper/fig3_nominal.toml`). Camber enters the loop only through Z_delta
  delta, and Eq. (56) divides by b* which is proportional to Z_delta, so every camber history scales exactly
  with camber_ref and nothing else in the runs depends on it. Everything else is from the Appendix or
  inferred from the printed zeros and C~ (see the vehicle file).
- **Pitch units.** The paper prints a maximum pitch of "0.03 deg" for Fig. 3, while the Fig. 3 pitch axis
  runs to -0.03: the value is most likely radians. Both units are reported; the model is not distorted to
  match 0.03 deg.
- **+-25 %.** Z_w, Z_q, M_w, M_q, Z_delta and C_D of the plant are scaled; added mass, inertia and
  hydrostatics are kept, so b changes by exactly 25 % as the paper says. The controller keeps the nominal model.
- **Waves.** The Section C amplitudes are read as SI (N, N m, m/s), applied beside Z_delta delta in Eq. (1).
"#;

fn scenario_files(dir: &Path, order: &[&str]) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list scenarios", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort_by_key(|p| {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
        (order.iter().position(|o| *o == stem).unwrap_or(order.len()), stem)
    });
    Ok(files)
}

/// Runs every scenario of `files` into `dir/<name>/` (`shown/<name>/` in messages); returns
/// the report entries and the first scenario's linear analysis.
fn run_all(
    files: &[PathBuf],
    dir: &Path,
    shown: &Path,
) -> Result<(Vec<report::ReportEntry>, Option<LinearAnalysis>, usize)> {
    let mut entries = Vec::new();
    let mut analysis = None;
    let mut failures = 0;
    crate::progress::count(files.len() as u64);
    for path in files {
        let scenario = Scenario::load(path)?;
        let name = scenario.file.name.clone();
        eprintln!("running {name} ...");
        let outcome = match run_into(&scenario, &[], &dir.join(&name), &shown.join(&name)) {
            Ok(Ok(r)) => Ok(r.summary),
            Ok(Err(stopped)) => Err(stopped),
            Err(e) => Err(format!("{e:#}")),
        };
        if let Err(e) = &outcome {
            eprintln!("error: {e}");
            failures += 1;
        }
        analysis.get_or_insert_with(|| scenario.analysis.clone());
        entries.push(report::ReportEntry {
            name,
            description: scenario.file.description.clone().unwrap_or_default(),
            outcome,
            paper: scenario.file.paper.clone(),
        });
        crate::progress::tick();
    }
    Ok((entries, analysis, failures))
}

/// The optional inputs of `paper`: given explicitly, they must exist; by default they are
/// used when present.
/// The optional sections of `diveplane paper` as given on the command line (none: the
/// repository's default, skipped if absent).
pub struct Sections {
    /// `scenarios/combined`.
    pub combined: Option<PathBuf>,
    /// `scenarios/physical`.
    pub physical: Option<PathBuf>,
    /// `sweeps/wave_tradeoff.toml`.
    pub tradeoff: Option<PathBuf>,
    /// `sweeps/comparison.toml`.
    pub comparison: Option<PathBuf>,
    /// `sweeps/vehicle_computer.toml`.
    pub vehicle_computer: Option<PathBuf>,
}

struct PaperSections {
    combined: Option<PathBuf>,
    physical: Option<PathBuf>,
    tradeoff: Option<PathBuf>,
    comparison: Option<PathBuf>,
    vehicle_computer: Option<PathBuf>,
}

fn optional_input(given: Option<PathBuf>, root: &Option<PathBuf>, default: &str) -> Result<Option<PathBuf>> {
    match given {
        Some(p) if !p.exists() => bail!("{}: not found", p.display()),
        Some(p) => Ok(Some(p)),
        None => {
            let p = in_root(root, default);
            if p.exists() {
                Ok(Some(p))
            } else {
                eprintln!("note: {} not found; its section of the report is left out", p.display());
                Ok(None)
            }
        }
    }
}

/// `rel` in the repository `root` (`None`: the working directory).
fn in_root(root: &Option<PathBuf>, rel: &str) -> PathBuf {
    match root {
        Some(r) => r.join(rel),
        None => PathBuf::from(rel),
    }
}

/// Where `paper` reads and writes.
struct PaperPaths {
    /// The repository the defaults come from (`None`: relative to the working directory,
    /// which holds them, or nothing was found and every default path is relative).
    root: Option<PathBuf>,
    scenarios: PathBuf,
    out: PathBuf,
}

/// The first of `start` and its parents that holds `scenarios/paper`.
fn repository_above(start: &Path) -> Option<PathBuf> {
    start.ancestors().find(|d| d.join("scenarios/paper").is_dir()).map(Path::to_path_buf)
}

/// Resolves `paper`'s default paths against the repository: the working directory when it
/// holds `scenarios/paper`, else the first folder above it that does, else the first folder
/// above the executable that does.
fn paper_paths(out: Option<PathBuf>, scenarios: Option<PathBuf>) -> Result<PaperPaths> {
    let cwd = std::env::current_dir().ok();
    let exe = std::env::current_exe().ok().map(|e| e.canonicalize().unwrap_or(e));
    let root = if Path::new("scenarios/paper").is_dir() {
        None
    } else {
        let found = cwd
            .as_deref()
            .and_then(repository_above)
            .or_else(|| exe.as_deref().and_then(Path::parent).and_then(repository_above));
        if found.is_none() && scenarios.is_none() {
            let show = |p: Option<&Path>| p.map_or("(unknown)".to_string(), |p| p.display().to_string());
            bail!(
                "cannot find the repository's scenarios/paper: looked in {} and every folder above it, and above the executable {}; pass --scenarios DIR (and --out DIR)",
                show(cwd.as_deref()),
                show(exe.as_deref())
            );
        }
        found
    };
    let scenarios = scenarios.unwrap_or_else(|| in_root(&root, "scenarios/paper"));
    let out = out.unwrap_or_else(|| in_root(&root, "results/paper"));
    Ok(PaperPaths { root, scenarios, out })
}

/// Reads and builds every input of every section (scenario files, sweeps, the laws of the
/// comparison and the study) before the first run, so that a broken file stops `paper` in
/// seconds, not after the minutes of work before its section.
fn check_inputs(files: &[PathBuf], sections: &PaperSections) -> Result<()> {
    let mut scenarios = files.to_vec();
    for dir in [&sections.combined, &sections.physical].into_iter().flatten() {
        scenarios.extend(scenario_files(dir, &[])?);
    }
    for path in &scenarios {
        Scenario::load(path)?;
    }
    if let Some(sweep) = &sections.tradeoff {
        diveplane_sweep::check(sweep)?;
    }
    if let Some(spec) = &sections.comparison {
        comparison::check(spec)?;
    }
    if let Some(spec) = &sections.vehicle_computer {
        crate::vehicle_study::check(spec)?;
    }
    Ok(())
}

/// Times `paper`'s sections and names the running one in the progress lines.
struct SectionTimer {
    started: std::time::Instant,
    current: Option<(&'static str, std::time::Instant)>,
    done: Vec<(&'static str, f64)>,
    count: usize,
}

impl SectionTimer {
    fn new(sections: &PaperSections) -> SectionTimer {
        let optional = [
            sections.combined.is_some(),
            sections.physical.is_some(),
            sections.tradeoff.is_some(),
            sections.comparison.is_some(),
            sections.vehicle_computer.is_some(),
        ];
        // The paper scenarios and the report are always there.
        let count = 2 + optional.iter().filter(|&&b| b).count();
        SectionTimer { started: std::time::Instant::now(), current: None, done: Vec::new(), count }
    }

    /// Ends the running section and starts `name`.
    fn begin(&mut self, name: &'static str) {
        self.end();
        self.current = Some((name, std::time::Instant::now()));
        crate::progress::section(&format!("paper, section {} of {}: {name}", self.done.len() + 1, self.count));
    }

    fn end(&mut self) {
        if let Some((name, t)) = self.current.take() {
            self.done.push((name, t.elapsed().as_secs_f64()));
        }
    }

    /// `paper took 92.1 s: paper scenarios 3.2 s, ...`.
    fn finish(mut self) -> String {
        self.end();
        let parts: Vec<String> = self.done.iter().map(|(n, s)| format!("{n} {s:.1} s")).collect();
        format!("paper took {:.1} s: {}", self.started.elapsed().as_secs_f64(), parts.join(", "))
    }
}

fn write_paper(dir: &Path, sections: &PaperSections, shown: &Path, force: bool) -> Result<()> {
    let files =
        scenario_files(dir, &["fig3_nominal", "fig3_slow", "fig4_large", "fig5_plus25", "fig5_minus25", "fig6_waves"])?;
    if files.is_empty() {
        bail!("{}: no scenario files", dir.display());
    }
    check_inputs(&files, sections)?;
    let out_dir = OutputDir::prepare(shown, force)?;
    let out = out_dir.path();
    let _reporter = crate::progress::Reporter::start("paper");
    let mut timer = SectionTimer::new(sections);
    timer.begin("paper scenarios");
    let (entries, analysis, mut failures) = run_all(&files, out, shown)?;
    let combined_order =
        ["waves_depth_change", "waves_plus25", "waves_minus25", "pitch_setpoint", "waves_foils_passive"];
    let mut combined = Vec::new();
    if let Some(d) = &sections.combined {
        timer.begin("combined scenarios");
        let (c, _, f) = run_all(&scenario_files(d, &combined_order)?, out, shown)?;
        failures += f;
        combined = c;
    }
    let mut physical = Vec::new();
    if let Some(d) = &sections.physical {
        let order: Vec<&str> = ["fig3_nominal", "fig3_slow", "fig4_large", "fig5_plus25", "fig5_minus25", "fig6_waves"]
            .into_iter()
            .chain(combined_order)
            .collect();
        timer.begin("physical-vehicle scenarios");
        let (p, _, f) = run_all(&scenario_files(d, &order)?, out, shown)?;
        failures += f;
        physical = p;
    }
    if sections.tradeoff.is_some() {
        timer.begin("wave trade-off sweep");
    }
    let tradeoff = sections.tradeoff.as_deref().map(|s| run_tradeoff(s, out)).transpose()?;
    let mut comparison = Vec::new();
    if let Some(d) = &sections.comparison {
        timer.begin("law comparison");
        eprintln!("running the law comparison {} ...", d.display());
        comparison = comparison::run(d, 2)?;
        draw_comparison(&comparison, out)?;
    }
    let study = match &sections.vehicle_computer {
        Some(d) => {
            timer.begin("vehicle-computer study");
            eprintln!("running the vehicle-computer study {} ...", d.display());
            Some(crate::vehicle_study::run(d, 2)?)
        }
        None => None,
    };
    timer.begin("report");
    let analysis = analysis.ok_or_else(|| anyhow::anyhow!("{}: no scenario ran", dir.display()))?;
    let mut text = report::render(&analysis, &entries, &combined, "");
    let mut reference = entries;
    reference.extend(combined);
    report::render_wave_readings(&mut text);
    let physical_model = sections
        .physical
        .as_deref()
        .and_then(|d| scenario_files(d, &["fig3_nominal"]).ok())
        .and_then(|files| files.into_iter().next())
        .and_then(|f| Scenario::load(&f).ok())
        .map(|s| s.closed_loop.plant().clone());
    report::render_physical(&mut text, &physical, &reference, physical_model.as_ref());
    if let Some(points) = &tradeoff {
        report::render_tradeoff(&mut text, points);
    }
    report::render_comparison(&mut text, &comparison);
    if let Some(d) = &sections.comparison {
        report::tuned::render_tuned(&mut text, &comparison, &comparison::tuned_headers(d)?);
    }
    if let Some((spec, cells)) = &study {
        report::vehicle_computer::render(&mut text, spec, cells);
    }
    text.push_str(REPORT_NOTES);
    let report_path = out.join("report.md");
    crate::outdir::write_atomic(&report_path, text.as_bytes())?;
    out_dir.commit()?;
    eprintln!("{}", timer.finish());
    let report_path = shown.join("report.md");
    outln!("{}", report_path.display());
    if failures > 0 {
        bail!("{failures} scenario(s) failed; see {}", report_path.display());
    }
    Ok(())
}
