//! `docs/formats.md` cannot drift from the schema: the keys of its tables are checked against
//! the field names of the schema source (every deserialised field documented, every
//! documented key a field of the schema) and against every key the project's own scenario,
//! vehicle and sweep files use.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The three schemas: their heading in docs/formats.md and the source files (or folders of
/// them) that declare them: a law or a disturbance declares its own table.
const SCHEMAS: [(&str, &[&str]); 3] = [
    (
        "Scenario file",
        &[
            "crates/diveplane/src/scenario/file.rs",
            "crates/diveplane/src/scenario/laws/",
            "crates/diveplane/src/disturbance/",
            // The laws whose settings are their own file tables (their run-time half, with
            // the settings types, lives in diveplane-core).
            "crates/diveplane-core/src/laws/",
            "crates/diveplane/src/control/lqr.rs",
            // The vehicle computer's estimators ([vehicle_computer.ekf], .wave_filter).
            "crates/diveplane-core/src/estimation/",
        ],
    ),
    ("Vehicle file", &["crates/diveplane/src/vehicle/params.rs"]),
    ("Sweep file", &["crates/diveplane-sweep/src/plan.rs"]),
];

/// The schema of `sources`: files, and the `.rs` files directly in folders.
fn schema_of_all(sources: &[&str]) -> Schema {
    let mut files = Vec::new();
    for s in sources {
        let p = common::root().join(s);
        if p.is_dir() {
            let mut here: Vec<PathBuf> = std::fs::read_dir(&p)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|f| f.extension().is_some_and(|x| x == "rs"))
                .collect();
            here.sort();
            files.extend(here);
        } else {
            files.push(p);
        }
    }
    let mut all = Schema::default();
    for f in files {
        let s = schema_of(&f);
        all.fields.extend(s.fields);
        all.tags.extend(s.tags);
        all.variants.extend(s.variants);
    }
    assert!(!all.fields.is_empty(), "{sources:?}: no Deserialize fields found");
    all
}

/// What a schema section of the doc holds: the documented keys (first backticked cell of each
/// table row) and all of its text (for allowed values).
struct DocSection {
    keys: Vec<String>,
    text: String,
}

fn doc() -> String {
    std::fs::read_to_string(common::root().join("docs/formats.md")).unwrap()
}

fn doc_sections() -> BTreeMap<String, DocSection> {
    let text = doc();
    let mut out = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            current = SCHEMAS.iter().find(|(name, _)| h.trim() == *name).map(|(name, _)| name.to_string());
            if let Some(c) = &current {
                out.insert(c.clone(), DocSection { keys: Vec::new(), text: String::new() });
            }
            continue;
        }
        let Some(section) = current.as_ref().and_then(|c| out.get_mut(c)) else { continue };
        section.text.push_str(line);
        section.text.push('\n');
        if let Some(rest) = line.strip_prefix("| `") {
            let key = rest.split('`').next().unwrap().to_string();
            assert!(!key.is_empty() && !key.contains(' '), "a table key is one dotted path: {line}");
            section.keys.push(key);
        }
    }
    for (name, _) in SCHEMAS {
        let s = out.get(name).unwrap_or_else(|| panic!("docs/formats.md has no `## {name}` section"));
        assert!(s.keys.len() > 10, "{name}: too few keys found ({})", s.keys.len());
    }
    out
}

/// A field of a `Deserialize` struct or enum variant in a schema source file.
#[derive(Debug)]
struct Field {
    item: String,
    name: String,
}

/// What the schema source declares: fields (with serde renames, without skipped ones), enum
/// tags, and enum variant names as they appear in a file.
#[derive(Default, Debug)]
struct Schema {
    fields: Vec<Field>,
    tags: BTreeSet<String>,
    variants: Vec<(String, String)>,
}

fn serde_attr(attrs: &[String], key: &str) -> Option<String> {
    attrs.iter().filter(|a| a.starts_with("#[serde(")).find_map(|a| {
        let start = a.find(&format!("{key} = \""))? + key.len() + 4;
        Some(a[start..].split('"').next()?.to_string())
    })
}

fn has_serde_flag(attrs: &[String], flag: &str) -> bool {
    attrs
        .iter()
        .filter(|a| a.starts_with("#[serde("))
        .any(|a| a.trim_start_matches("#[serde(").trim_end_matches(")]").split(',').any(|part| part.trim() == flag))
}

fn snake(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

fn identifier(s: &str) -> String {
    s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
}

/// An attribute as the parser reads it: diveplane-core's
/// `#[cfg_attr(feature = "serde", derive(..), serde(..))]` as the plain `#[derive(..)]` and
/// `#[serde(..)]` it stands for; any other attribute as it is.
fn unwrapped(attr: &str) -> Vec<String> {
    let Some(inner) = attr.strip_prefix("#[cfg_attr(feature = \"serde\", ").and_then(|r| r.strip_suffix(")]")) else {
        return vec![attr.to_string()];
    };
    let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(format!("#[{}]", inner[start..k].trim()));
                start = k + 1;
            }
            _ => {}
        }
    }
    parts.push(format!("#[{}]", inner[start..].trim()));
    parts
}

/// Reads the `Deserialize` items of a Rust source file as text.
fn schema_of(path: &Path) -> Schema {
    let text = std::fs::read_to_string(path).unwrap();
    let mut schema = Schema::default();
    let mut attrs: Vec<String> = Vec::new();
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        i += 1;
        if line.starts_with("#[") {
            attrs.extend(unwrapped(line));
            continue;
        }
        if line.starts_with("///") || line.is_empty() {
            continue;
        }
        let item =
            line.strip_prefix("pub struct ").map(|r| (false, r)).or(line.strip_prefix("pub enum ").map(|r| (true, r)));
        let derives = attrs.iter().any(|a| a.starts_with("#[derive(") && a.contains("Deserialize"));
        let item_attrs = std::mem::take(&mut attrs);
        let Some((is_enum, rest)) = item else { continue };
        if !derives || !line.ends_with('{') {
            continue;
        }
        let name = identifier(rest);
        let rename_all = serde_attr(&item_attrs, "rename_all");
        if let Some(tag) = serde_attr(&item_attrs, "tag") {
            schema.tags.insert(tag);
        }
        // The item's body, one line at a time, with the brace depth inside it.
        let mut depth = 1;
        let mut field_attrs: Vec<String> = Vec::new();
        let mut variant = String::new();
        while depth > 0 && i < lines.len() {
            let l = lines[i];
            i += 1;
            if l.starts_with("///") || l.is_empty() {
                continue;
            }
            if l.starts_with("#[") {
                field_attrs.extend(unwrapped(l));
                continue;
            }
            let at = depth;
            depth += l.matches('{').count() as i32 - l.matches('}').count() as i32;
            let attrs_here = std::mem::take(&mut field_attrs);
            let skipped = has_serde_flag(&attrs_here, "skip");
            let field_name = |decl: &str| serde_attr(&attrs_here, "rename").unwrap_or_else(|| identifier(decl));
            if !is_enum && at == 1 {
                if let Some(decl) = l.strip_prefix("pub ") {
                    if decl.contains(':') && !skipped {
                        schema.fields.push(Field { item: name.clone(), name: field_name(decl) });
                    }
                }
            } else if is_enum && at == 1 && !l.starts_with('}') {
                let v = identifier(l);
                variant = match rename_all.as_deref() {
                    Some("snake_case") => snake(&v),
                    Some("lowercase") => v.to_lowercase(),
                    _ => v.clone(),
                };
                schema.variants.push((name.clone(), variant.clone()));
            } else if is_enum && at == 2 && l.contains(':') && !skipped {
                schema.fields.push(Field { item: format!("{name}::{variant}"), name: field_name(l) });
            }
        }
    }
    schema
}

/// Every key of a TOML document as a dotted path: arrays of tables add no index, a vehicle
/// parameter table (`{ value, unit, source, note }`) is recorded as itself plus `<param>.<key>`.
fn toml_keys(value: &serde_json::Value, prefix: &str, vehicle: bool, out: &mut BTreeSet<String>) {
    match value {
        serde_json::Value::Object(map) => {
            let is_param = vehicle && map.contains_key("value") && map.contains_key("unit");
            for (k, v) in map {
                if is_param {
                    out.insert(prefix.to_string());
                    out.insert(format!("<param>.{k}"));
                    continue;
                }
                let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                match v {
                    serde_json::Value::Object(_) => toml_keys(v, &path, vehicle, out),
                    serde_json::Value::Array(items) if items.iter().any(|x| x.is_object()) => {
                        for item in items {
                            toml_keys(item, &path, vehicle, out);
                        }
                    }
                    _ => {
                        out.insert(path);
                    }
                }
            }
        }
        _ => panic!("a TOML document is a table"),
    }
}

/// Whether documented key `doc` (with `<name>` parts matching any one part) matches `key`.
fn matches(doc: &str, key: &str) -> bool {
    let (d, k): (Vec<&str>, Vec<&str>) = (doc.split('.').collect(), key.split('.').collect());
    d.len() == k.len() && d.iter().zip(&k).all(|(d, k)| d == k || (d.starts_with('<') && d.ends_with('>')))
}

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

/// The project's own input files by kind: scenarios name a `vehicle`, sweeps a `base`,
/// vehicles have `[reference]`.
fn project_files() -> BTreeMap<&'static str, Vec<(PathBuf, serde_json::Value)>> {
    let root = common::root();
    let mut files = Vec::new();
    for d in ["scenarios", "vehicles", "sweeps"] {
        toml_files(&root.join(d), &mut files);
    }
    let mut out: BTreeMap<&str, Vec<_>> = BTreeMap::new();
    for f in files {
        let v: serde_json::Value = diveplane::config::load_toml(&f).unwrap();
        let kind = if v.get("vehicle").is_some() {
            "Scenario file"
        } else if v.get("base").is_some() {
            "Sweep file"
        } else if v.get("reference").is_some() {
            "Vehicle file"
        } else if v.get("laws").is_some() {
            // The law comparison's spec (documented under its own heading; its keys are
            // the CLI's, not the library's schema).
            continue;
        } else {
            panic!("{}: neither a scenario, a vehicle nor a sweep", f.display())
        };
        out.entry(kind).or_default().push((f, v));
    }
    for (name, _) in SCHEMAS {
        assert!(out.get(name).is_some_and(|v| !v.is_empty()), "no project file of kind {name}");
    }
    out
}

#[test]
fn every_key_the_project_files_use_is_documented() {
    let docs = doc_sections();
    for (kind, files) in project_files() {
        let section = &docs[kind];
        for (path, value) in files {
            let mut keys = BTreeSet::new();
            toml_keys(&value, "", kind == "Vehicle file", &mut keys);
            for k in keys {
                assert!(
                    section.keys.iter().any(|d| matches(d, &k)),
                    "{}: key `{k}` is not in the {kind} section of docs/formats.md",
                    path.display()
                );
            }
        }
    }
}

#[test]
fn every_schema_field_is_documented_and_every_documented_key_is_in_the_schema() {
    let docs = doc_sections();
    for (kind, sources) in SCHEMAS {
        let schema = schema_of_all(sources);
        let source = sources.join(", ");
        let section = &docs[kind];
        // A table-valued field is documented as the prefix of its keys.
        let parts: BTreeSet<&str> = section.keys.iter().flat_map(|k| k.split('.')).collect();
        for f in &schema.fields {
            assert!(
                parts.contains(f.name.as_str()),
                "{source}: field `{}` of {} is not documented in the {kind} section of docs/formats.md",
                f.name,
                f.item
            );
        }
        let known: BTreeSet<&str> =
            schema.fields.iter().map(|f| f.name.as_str()).chain(schema.tags.iter().map(String::as_str)).collect();
        for key in &section.keys {
            for part in key.split('.') {
                if part.starts_with('<') && part.ends_with('>') {
                    continue;
                }
                assert!(known.contains(part), "docs/formats.md ({kind}): `{key}`: `{part}` is not a field of {source}");
            }
        }
        // Every value an enum of the schema accepts is listed (quoted or backticked).
        for (item, variant) in &schema.variants {
            let listed =
                section.text.contains(&format!("\"{variant}\"")) || section.text.contains(&format!("`{variant}`"));
            assert!(listed, "docs/formats.md ({kind}): value `{variant}` of {item} is not listed");
        }
    }
}

#[test]
fn values_from_other_modules_are_listed_too() {
    let docs = doc_sections();
    let scenario = &docs["Scenario file"].text;
    let names = |v: serde_json::Value| v.as_str().unwrap().to_string();
    use diveplane::control::FoilFeedforward;
    use diveplane::foils::FlapMode;
    for v in [
        serde_json::to_value(FlapMode::Clapping).unwrap(),
        serde_json::to_value(FlapMode::Waving).unwrap(),
        serde_json::to_value(FoilFeedforward::Instantaneous).unwrap(),
        serde_json::to_value(FoilFeedforward::CycleMean).unwrap(),
    ] {
        let v = names(v);
        assert!(scenario.contains(&format!("\"{v}\"")), "scenario section: `{v}` is not listed");
    }
    // Every coefficient a plant scale or a sweep may name.
    for c in diveplane::vehicle::SCALABLE {
        assert!(scenario.contains(&format!("`{c}`")), "scenario section: coefficient `{c}` is not listed");
    }
    // The foil table's columns.
    let header = diveplane::foils::TABLE_COLUMNS.join(",");
    assert!(docs["Vehicle file"].text.contains(&header), "vehicle section: foil table columns {header}");
    // Every special sweep target.
    for t in diveplane_sweep::plan::SPECIAL_TARGETS {
        assert!(docs["Sweep file"].text.contains(&format!("`{t}`")), "sweep section: `{t}`");
    }
}

#[test]
fn documented_defaults_are_the_schemas() {
    // The defaults a newcomer relies on most, read back from a minimal scenario.
    let dir = common::tempdir();
    let minimal = dir.path().join("minimal.toml");
    let vehicle = common::paper_vehicle();
    std::fs::write(
        &minimal,
        format!(
            "name = \"m\"\nvehicle = {:?}\n[command]\nkind = \"fourth_order\"\nlambda_c = 0.45\ntarget_depth_m = 1.0\n[controller]\nkind = \"dorsal_only\"\nlambda_0 = 20.0\nlambda_1 = 64.0\nlambda_2 = 17.0\nk1 = 1.0\nk2 = 0.0101\nswitching = {{ kind = \"sign\" }}\n[simulation]\nintegrator = \"dopri5\"\nduration_s = 1.0\n",
            vehicle.to_str().unwrap()
        ),
    )
    .unwrap();
    let s = diveplane::scenario::Scenario::load(&minimal).unwrap();
    let text = doc();
    let row = |key: &str| -> String {
        text.lines().find(|l| l.starts_with(&format!("| `{key}` |"))).unwrap_or_else(|| panic!("{key}")).to_string()
    };
    let default_cell = |key: &str| row(key).split('|').nth(3).unwrap().trim().to_string();
    assert_eq!(s.sampling.dt, 0.01);
    assert_eq!(default_cell("simulation.sample_s"), "`0.01`");
    let diveplane::scenario::Integrator::Dopri5(tol) = s.integrator else { panic!("dopri5") };
    assert_eq!((tol.rtol, tol.atol, tol.h_max), (1e-8, 1e-10, f64::INFINITY));
    assert_eq!(default_cell("simulation.rtol"), "`1e-8`");
    assert_eq!(default_cell("simulation.atol"), "`1e-10`");
    assert_eq!(default_cell("simulation.max_step_s"), "unlimited");
    let g = diveplane::control::GovernorSettings::default();
    assert_eq!(default_cell("command.governor.margin"), format!("`{}`", g.margin));
    assert_eq!(default_cell("command.governor.period_s"), format!("`{}`", g.period));
    let d = diveplane::control::DorsalOnlyGains::default();
    assert_eq!(default_cell("controller.min_b_star_fraction"), format!("`{:e}`", d.min_b_star_fraction));
    let file: diveplane::scenario::ScenarioFile = diveplane::config::load_toml(&minimal).unwrap();
    assert_eq!(file.figure.layout, diveplane::scenario::FigureLayout::Fig3);
    assert_eq!(default_cell("figure.layout"), "`\"fig3\"`");
    let rk4 = std::fs::read_to_string(&minimal).unwrap().replace("\"dopri5\"", "\"rk4\"");
    std::fs::write(&minimal, rk4).unwrap();
    let s = diveplane::scenario::Scenario::load(&minimal).unwrap();
    assert_eq!(s.integrator, diveplane::scenario::Integrator::Rk4 { step: 1e-3 });
    assert_eq!(default_cell("simulation.step_s"), "`1e-3`");
}

#[test]
fn the_parser_of_this_test_sees_what_it_should() {
    // Guards the text parsing above: a skipped field is left out, a renamed one renamed,
    // tags and variants found.
    let vehicle = schema_of(&common::root().join("crates/diveplane/src/vehicle/params.rs"));
    assert!(!vehicle.fields.iter().any(|f| f.name == "fin_scale"), "serde(skip) fields are not keys");
    assert!(vehicle.variants.iter().any(|(_, v)| v == "quasi_steady"));
    let sweep = schema_of(&common::root().join("crates/diveplane-sweep/src/plan.rs"));
    assert!(sweep.fields.iter().any(|f| f.name == "parameter") && !sweep.fields.iter().any(|f| f.name == "parameters"));
    let scenario = schema_of_all(SCHEMAS[0].1);
    for tag in ["kind", "integrator", "law"] {
        assert!(scenario.tags.contains(tag), "{tag}");
    }
    for field in ["lambda_c", "governor", "epsilon", "max_step_s", "camber_max_m", "foil_feedforward"] {
        assert!(scenario.fields.iter().any(|f| f.name == field), "{field}");
    }
    assert!(scenario.variants.iter().any(|(i, v)| i == "SwitchingSpec" && v == "sign"));
    assert!(matches("plant.scale.<coefficient>", "plant.scale.z_w"));
    assert!(!matches("plant.scale.<coefficient>", "plant.scale"));
}

/// The first backticked cell of every table row under `## Run outputs`.
fn output_columns_documented() -> BTreeSet<String> {
    let text = doc();
    let section = text.split("\n## Run outputs").nth(1).expect("docs/formats.md has a `## Run outputs` section");
    let section = section.split("\n## ").next().unwrap();
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .map(|rest| rest.split('`').next().unwrap().to_string())
        .collect()
}

#[test]
fn every_output_column_is_documented_and_every_documented_one_is_written() {
    use diveplane::output::timeseries::{CYCLE_COLUMNS, LEADING, TICK_COLUMNS, TRAILING};
    let mut written: BTreeSet<String> =
        LEADING.iter().chain(&TRAILING).chain(&CYCLE_COLUMNS).chain(&TICK_COLUMNS).map(|c| c.to_string()).collect();
    // The laws' own columns, from the laws every shipped scenario builds.
    let scenarios = &project_files()["Scenario file"];
    assert!(scenarios.len() > 10, "found {} scenario files", scenarios.len());
    for (path, _) in scenarios {
        let s = diveplane::scenario::Scenario::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let l = &s.closed_loop;
        written.extend(l.diagnostics().iter().chain(l.estimates()).map(|d| d.name.to_string()));
    }
    assert!(written.contains("b_star_m_s3_per_m") && written.contains("rho_beta2_2"), "{written:?}");
    let documented = output_columns_documented();
    for c in &written {
        assert!(documented.contains(c), "column `{c}` is not documented under `## Run outputs` in docs/formats.md");
    }
    for c in &documented {
        assert!(written.contains(c), "docs/formats.md documents column `{c}`, which no run writes");
    }
}

/// Every status a sweep row may hold is listed under `## Sweep outputs`, and summary.json
/// counts each under that name.
#[test]
fn every_sweep_status_is_documented_and_counted() {
    use diveplane_sweep::store::Status;
    let text = doc();
    let section = text.split("\n## Sweep outputs").nth(1).expect("docs/formats.md has a `## Sweep outputs` section");
    let section = section.split("\n## ").next().unwrap();
    let layout = diveplane_sweep::store::Layout { params: vec![], metrics: vec![], integer_params: vec![] };
    let summary = serde_json::to_value(diveplane_sweep::stats::SweepSummary::new("x", &layout, &[])).unwrap();
    for s in Status::ALL {
        assert!(section.contains(&format!("| `{}` |", s.as_str())), "status `{}` is not documented", s.as_str());
        assert!(summary[s.as_str()].is_number(), "summary.json has no count `{}`", s.as_str());
    }
    assert!(section.contains("`controller_failed`"));
}
