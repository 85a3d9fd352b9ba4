//! Settings are bounded and tables strict before any work (issue 21): a nanosecond governor
//! period once sized its camber-response table at 7 TB and aborted the process, the values of
//! an inactive governor went unchecked, and a held pitch law ignored keys it does not have.

use diveplane::scenario::Scenario;
use std::path::PathBuf;

fn load(set: &[(&str, &str)]) -> Result<Scenario, String> {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/physical/fig3_nominal.toml"));
    let set: Vec<(String, String)> = set.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    Scenario::load_with_overrides(&path, &set).map_err(|e| e.to_string())
}

#[test]
fn a_nanosecond_governor_period_is_refused_before_its_response_table_is_allocated() {
    for period in ["1e-9", "1e-6", "1e-3", "0.0", "-1.0", "nan", "11.0"] {
        let e = load(&[("command.governor", &format!("{{ period_s = {period} }}"))]).unwrap_err();
        assert!(e.contains("command.governor.period_s") && e.contains("[0.01, 10]"), "{period}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // The bounds themselves are flown: the physical vehicle has a camber limit, so it acts.
    for period in ["0.01", "10.0"] {
        let s = load(&[("command.governor", &format!("{{ period_s = {period} }}"))]).unwrap();
        assert!(s.closed_loop.governor().is_some(), "{period}");
    }
}

#[test]
fn an_inactive_governor_is_checked_too() {
    for (key, value) in
        [("period_s", "1e-9"), ("period_s", "nan"), ("margin", "2.0"), ("margin", "nan"), ("margin", "0.0")]
    {
        let set = format!("{{ enabled = false, {key} = {value} }}");
        let e = load(&[("command.governor", &set)]).unwrap_err();
        assert!(e.contains(&format!("command.governor.{key}")), "{key} = {value}: {e}");
    }
    assert!(load(&[("command.governor", "{ enabled = false }")]).unwrap().closed_loop.governor().is_none());
}

/// `[controller.pitch] law = "held"` has no keys of its own; one given there was once
/// ignored (issue 21).
#[test]
fn an_unknown_key_under_a_held_pitch_law_is_refused() {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/physical/fig3_nominal.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("law = \"held\""), "the physical scenarios hold the foils");
    let dir = std::env::temp_dir().join(format!("diveplane-held-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vehicle = path.parent().unwrap().join("../../vehicles/physical.toml");
    let edited = text
        .replace("law = \"held\"", "law = \"held\"\nextra = 1.0")
        .replace("\"../../vehicles/physical.toml\"", &format!("{:?}", vehicle.display().to_string()));
    let file = dir.join("held_extra.toml");
    std::fs::write(&file, edited).unwrap();
    let e = Scenario::load(&file).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert!(e.contains("extra") && !e.contains('\n'), "{e}");
    // The file as shipped still loads.
    assert!(Scenario::load(&path).is_ok());
}
