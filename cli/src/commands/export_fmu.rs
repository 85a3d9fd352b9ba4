//! `diveplane export-fmu`: an FMI 2.0 co-simulation FMU of a scenario's plant (Eq. 1 as
//! Eq. 5-6, with the camber actuator, the foils of Eq. 3-4 and the disturbance of Eq. 2), or
//! with `--controller` of its sampled depth law (Eq. 13, Eq. 56 or another scenario law), for
//! Simulink, OpenModelica, Dymola or FMPy (crates/diveplane-fmu, docs/fmu.md).
//!
//! The archive holds `modelDescription.xml`, `binaries/linux64/<model>.so` (the shared
//! library `crates/diveplane-fmu` builds, found beside this executable) and `resources/`
//! (the scenario, its vehicle and the vehicle's foil table). Entries are written in a fixed
//! order with a fixed time stamp, so the same scenario and library give the same bytes.

use super::load_scenario;
use anyhow::{bail, Context, Result};
use diveplane_fmu::resources::{self, Role};
use diveplane_fmu::Model;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The shared library's file name.
const LIB: &str = "libdiveplane_fmu.so";

/// The FMU's shared library: `$DIVEPLANE_FMU_LIB`, or the newest `libdiveplane_fmu.so` of
/// this executable's folder and its `deps/` (cargo builds the library there with the CLI, which
/// depends on it, and copies it up only for `cargo build -p diveplane-fmu`), or one folder up
/// (a test binary in `target/release/deps/`).
pub fn library_path() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os("DIVEPLANE_FMU_LIB") {
        let p = PathBuf::from(p);
        if !p.is_file() {
            bail!("DIVEPLANE_FMU_LIB={}: no such file", p.display());
        }
        return Ok(p);
    }
    let exe = std::env::current_exe().context("locating the diveplane executable")?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join(LIB), dir.join("deps").join(LIB), dir.join("..").join(LIB)];
    let modified = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    candidates.iter().filter(|p| p.is_file()).max_by_key(|p| modified(p)).cloned().with_context(|| {
        format!(
            "{LIB} is not beside {} (nor in deps/ or one folder up): build it with `cargo build --release -p \
             diveplane-fmu`, or set DIVEPLANE_FMU_LIB to its path",
            exe.display()
        )
    })
}

/// The FMU's files, in archive order: `modelDescription.xml`, the binary, the resources.
pub fn fmu_files(path: &Path, role: Role, lib: &[u8]) -> Result<Vec<(String, Vec<u8>)>> {
    let scenario = load_scenario(path, &[])?;
    let model = Model::build(role, &scenario).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let files = resources::bundle(path, role).map_err(anyhow::Error::msg)?;
    let guid = resources::guid(&files);
    // What the FMU will read at fmi2Instantiate: the bundled copy must load and build as the
    // original did (a file the scenario or vehicle names and the bundle missed shows here).
    let stage = tempdir_for(&guid)?;
    let checked = resources::write_dir(&stage, &files)
        .and_then(|()| resources::load(&stage, &guid))
        .and_then(|(r, s)| Model::build(r, &s).map(|_| ()));
    let _ = std::fs::remove_dir_all(&stage);
    checked.map_err(|e| anyhow::anyhow!("{}: the FMU's resources do not load: {e}", path.display()))?;
    let step = match (&model, scenario.closed_loop.control_period()) {
        (Model::Controller(c), _) => c.period(),
        (Model::Plant(_), Some(period)) => period,
        (Model::Plant(_), None) => scenario.sampling.dt,
    };
    let description = scenario.file.description.clone().unwrap_or_default();
    let xml = diveplane_fmu::model_description(role, &model, &scenario.file.name, &description, &guid, step);
    let mut out = vec![("modelDescription.xml".to_string(), xml.into_bytes())];
    out.push((format!("binaries/linux64/{}.so", role.model_identifier()), lib.to_vec()));
    out.extend(files.into_iter().map(|(n, b)| (format!("resources/{n}"), b)));
    Ok(out)
}

fn tempdir_for(guid: &str) -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("diveplane-fmu-{}-{guid}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    Ok(dir)
}

/// Writes `files` as a zip archive to `out`, atomically (a sibling file renamed over it).
pub fn write_zip(out: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    let written = write_zip_to(&partial, files).and_then(|()| {
        std::fs::rename(&partial, out).with_context(|| format!("renaming {} to {}", partial.display(), out.display()))
    });
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

fn write_zip_to(out: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    let file = std::fs::File::create(out).with_context(|| format!("writing {}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, bytes) in files {
        let mode = if name.starts_with("binaries/") { 0o755 } else { 0o644 };
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(mode);
        zip.start_file(name.as_str(), options).with_context(|| format!("{}: {name}", out.display()))?;
        zip.write_all(bytes).with_context(|| format!("{}: {name}", out.display()))?;
    }
    zip.finish().with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}

/// Writes the FMU of the scenario at `path` to `out` and prints what it holds.
pub fn command(path: &Path, out: &Path, controller: bool) -> Result<()> {
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64")) {
        bail!("export-fmu writes binaries/linux64 and runs on x86_64 Linux only");
    }
    let role = if controller { Role::Controller } else { Role::Plant };
    let lib_path = library_path()?;
    let lib = std::fs::read(&lib_path).with_context(|| format!("reading {}", lib_path.display()))?;
    let files = fmu_files(path, role, &lib)?;
    write_zip(out, &files)?;
    let guid = resources::guid(
        &files
            .iter()
            .filter_map(|(n, b)| Some((n.strip_prefix("resources/")?.to_string(), b.clone())))
            .collect::<Vec<_>>(),
    );
    outln!(
        "{}: FMI 2.0 co-simulation FMU, {} of {}, GUID {guid}, library {} ({} bytes)",
        out.display(),
        role.as_str(),
        path.display(),
        lib_path.display(),
        lib.len()
    );
    Ok(())
}
