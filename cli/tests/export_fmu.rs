//! `diveplane export-fmu`: the FMU archive of a scenario (FMI 2.0 co-simulation, docs/fmu.md)
//! holds its model description, library and resources, the same bytes every time, and what
//! the FMU cannot represent is refused with one line naming the field.

mod common;

use std::io::Read;

fn entries(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let name = f.name().unwrap().to_string();
            let mut out = Vec::new();
            f.read_to_end(&mut out).unwrap();
            (name, out)
        })
        .collect()
}

#[test]
fn the_fig6_plant_fmu_holds_its_description_library_and_resources_and_is_reproducible() {
    let dir = common::tempdir();
    let scenario = common::root().join("scenarios/physical/fig6_waves.toml");
    let mut archives = Vec::new();
    for name in ["a.fmu", "b.fmu"] {
        let out = dir.path().join(name);
        let run = common::cli(&["export-fmu", common::s(&scenario), "--out", common::s(&out)]);
        assert!(run.status.success(), "{}", common::stderr(&run));
        assert!(common::stdout(&run).contains("FMI 2.0 co-simulation FMU, plant of"), "{}", common::stdout(&run));
        archives.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(archives[0], archives[1], "the same scenario exports the same bytes");
    let files = entries(&archives[0]);
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/linux64/diveplane_plant.so",
            "resources/diveplane_fmu.toml",
            "resources/foils_table.csv",
            "resources/scenario.toml",
            "resources/vehicle.toml"
        ]
    );
    let xml = String::from_utf8(files[0].1.clone()).unwrap();
    let resources: Vec<(String, Vec<u8>)> =
        files.iter().filter_map(|(n, b)| Some((n.strip_prefix("resources/")?.to_string(), b.clone()))).collect();
    let guid = diveplane_fmu::resources::guid(&resources);
    assert!(xml.contains(&format!("guid=\"{guid}\"")), "{xml}");
    assert!(xml.contains("modelIdentifier=\"diveplane_plant\""));
    assert!(files[1].1.starts_with(b"\x7fELF"));
}

#[test]
fn a_law_the_controller_fmu_does_not_carry_is_refused_in_one_line() {
    let dir = common::tempdir();
    let out = dir.path().join("c.fmu");
    let scenario = common::root().join("scenarios/physical/fig6_waves.toml");
    let run = common::cli(&["export-fmu", common::s(&scenario), "--out", common::s(&out), "--controller"]);
    assert!(!run.status.success());
    let err = common::stderr(&run);
    assert!(err.contains("fig6_waves.toml: vehicle_computer: missing"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists());

    let scenario = common::root().join("scenarios/vehicle_computer/eq13.toml");
    let run = common::cli(&["export-fmu", common::s(&scenario), "--out", common::s(&out), "--controller"]);
    assert!(common::stderr(&run).contains("vehicle_computer.sensors:"), "{}", common::stderr(&run));

    let run = common::cli(&["export-fmu", "no/such.toml", "--out", common::s(&out)]);
    assert!(!run.status.success());
    assert!(common::stderr(&run).contains("no/such.toml"), "{}", common::stderr(&run));
}
