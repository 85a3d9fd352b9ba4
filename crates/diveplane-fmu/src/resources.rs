//! The FMU's `resources/` folder: the scenario (its laws, actuators, foils and disturbance:
//! Eq. 1-20 and Section C as the scenario file sets them), its vehicle file and any table
//! the vehicle names, and `diveplane_fmu.toml`, which says which of the two FMUs the shared
//! library is. The GUID is derived from these bytes, so the same scenario always exports the
//! same GUID and an FMU whose resources were changed refuses to instantiate.

use diveplane::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The manifest's file name in `resources/`.
pub const MANIFEST: &str = "diveplane_fmu.toml";
/// The scenario's file name in `resources/`.
pub const SCENARIO: &str = "scenario.toml";
/// The vehicle's file name in `resources/`.
pub const VEHICLE: &str = "vehicle.toml";
/// The foils' force table's file name in `resources/`, when the vehicle has one.
pub const FOIL_TABLE: &str = "foils_table.csv";

/// Which FMU an instance is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The vehicle with its actuators and disturbance.
    Plant,
    /// The scenario's sampled depth law.
    Controller,
}

impl Role {
    /// The manifest's name of the role.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Controller => "controller",
        }
    }

    /// The FMU's model identifier (its shared library's name in `binaries/linux64/`).
    pub fn model_identifier(self) -> &'static str {
        match self {
            Self::Plant => "diveplane_plant",
            Self::Controller => "diveplane_controller",
        }
    }
}

/// A file of `resources/`: its name and bytes.
pub type ResourceFile = (String, Vec<u8>);

/// The GUID of an FMU whose `resources/` hold `files`: two FNV-1a hashes (64 bit, different
/// offsets) of every file's name, length and bytes, in name order, written as a UUID.
pub fn guid(files: &[ResourceFile]) -> String {
    let mut sorted: Vec<&ResourceFile> = files.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    let mut h = [0xcbf2_9ce4_8422_2325u64, 0x6c62_272e_07bb_0142u64];
    let mut feed = |bytes: &[u8]| {
        for &b in bytes {
            for v in h.iter_mut() {
                *v ^= u64::from(b);
                *v = v.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    };
    feed(b"diveplane-fmu 1\0");
    for (name, bytes) in sorted {
        feed(name.as_bytes());
        feed(&(bytes.len() as u64).to_le_bytes());
        feed(bytes);
    }
    let hex = format!("{:016x}{:016x}", h[0], h[1]);
    format!("{}-{}-{}-{}-{}", &hex[..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..])
}

/// The folder a `file:` URI names (`file:///tmp/x/resources`, `file:/tmp/x/resources/`,
/// percent-encoded bytes decoded), as FMI 2.0 hands `fmuResourceLocation` over.
pub fn path_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("fmuResourceLocation `{uri}` is not a file: URI"))?;
    if !rest.starts_with('/') {
        return Err(format!("fmuResourceLocation `{uri}` is not an absolute file: URI"));
    }
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            let v = hex
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("fmuResourceLocation `{uri}` has a bad percent escape"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out).map_err(|_| format!("fmuResourceLocation `{uri}` is not UTF-8"))?;
    Ok(PathBuf::from(text))
}

/// The regular files of `dir` (not its subfolders), in name order.
pub fn read_dir(dir: &Path) -> Result<Vec<ResourceFile>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("resources folder {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("resources folder {}: {e}", dir.display()))?;
        let path = entry.path();
        if !path.is_file() {
            continue;
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        files.push((name, bytes));
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(files)
}

/// The role `resources/diveplane_fmu.toml` names.
pub fn read_role(files: &[ResourceFile]) -> Result<Role, String> {
    let (_, bytes) = files
        .iter()
        .find(|(n, _)| n == MANIFEST)
        .ok_or_else(|| format!("resources/{MANIFEST} is missing (not a diveplane FMU's resources folder)"))?;
    let text = std::str::from_utf8(bytes).map_err(|_| format!("resources/{MANIFEST} is not UTF-8"))?;
    let table: toml::Table = toml::from_str(text).map_err(|e| format!("resources/{MANIFEST}: {}", e.message()))?;
    match table.get("role").and_then(|v| v.as_str()) {
        Some("plant") => Ok(Role::Plant),
        Some("controller") => Ok(Role::Controller),
        Some(other) => Err(format!("resources/{MANIFEST}: role `{other}` is neither \"plant\" nor \"controller\"")),
        None => Err(format!("resources/{MANIFEST}: role is missing")),
    }
}

/// Loads the FMU's scenario from its resources folder `dir`, checking that the folder's
/// content has the GUID `expected`. Gives the role and the scenario.
pub fn load(dir: &Path, expected: &str) -> Result<(Role, Scenario), String> {
    let files = read_dir(dir)?;
    let role = read_role(&files)?;
    let actual = guid(&files);
    if actual != expected {
        return Err(format!(
            "fmuGUID `{expected}` is not this FMU's: its resources ({}) have GUID `{actual}`",
            dir.display()
        ));
    }
    let scenario = Scenario::load(&dir.join(SCENARIO)).map_err(|e| one_line(&e.to_string()))?;
    Ok((role, scenario))
}

/// `text` on one line (a scenario error may span several).
pub(crate) fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The resources of the FMU of `role` for the scenario file `scenario`: the scenario with its
/// `vehicle` pointing at `vehicle.toml`, the vehicle with its `foils.table` (if any) pointing
/// at `foils_table.csv`, that table, and the manifest. Errors name the file and field.
pub fn bundle(scenario: &Path, role: Role) -> Result<Vec<ResourceFile>, String> {
    let read = |path: &Path| std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()));
    let parse = |path: &Path, text: &str| {
        toml::from_str::<toml::Table>(text).map_err(|e| format!("{}: {}", path.display(), one_line(e.message())))
    };
    let mut doc = parse(scenario, &read(scenario)?)?;
    let vehicle_rel = doc
        .get("vehicle")
        .and_then(|v| v.as_str())
        .ok_or_else(|| format!("{}: vehicle: missing (the vehicle file's path)", scenario.display()))?
        .to_string();
    let vehicle_path = diveplane::config::resolve_beside(scenario, Path::new(&vehicle_rel));
    doc.insert("vehicle".into(), toml::Value::String(VEHICLE.into()));
    let mut vehicle = parse(&vehicle_path, &read(&vehicle_path)?)?;
    let mut files = Vec::new();
    let table = vehicle.get_mut("foils").and_then(|f| f.as_table_mut()).and_then(|f| f.get_mut("table"));
    if let Some(table) = table {
        let rel = table.as_str().ok_or_else(|| format!("{}: foils.table: not a path", vehicle_path.display()))?;
        let table_path = diveplane::config::resolve_beside(&vehicle_path, Path::new(rel));
        let bytes = std::fs::read(&table_path)
            .map_err(|e| format!("{}: foils.table: {}: {e}", vehicle_path.display(), table_path.display()))?;
        *table = toml::Value::String(FOIL_TABLE.into());
        files.push((FOIL_TABLE.to_string(), bytes));
    }
    let text = |t: &toml::Table| toml::to_string(t).map_err(|e| format!("writing the FMU's resources: {e}"));
    files.push((SCENARIO.to_string(), text(&doc)?.into_bytes()));
    files.push((VEHICLE.to_string(), text(&vehicle)?.into_bytes()));
    files.push((MANIFEST.to_string(), format!("role = \"{}\"\n", role.as_str()).into_bytes()));
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(files)
}

/// Writes `files` into the folder `dir` (created if missing).
pub fn write_dir(dir: &Path, files: &[ResourceFile]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (name, bytes) in files {
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_decode_to_paths() {
        assert_eq!(path_from_uri("file:///tmp/a%20b/resources").unwrap(), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(path_from_uri("file:/tmp/x/").unwrap(), PathBuf::from("/tmp/x/"));
        assert_eq!(path_from_uri("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert!(path_from_uri("http://example.org/x").unwrap_err().contains("not a file: URI"));
        assert!(path_from_uri("file:///tmp/%zz").unwrap_err().contains("percent"));
        assert!(path_from_uri("file:relative").is_err());
    }

    #[test]
    fn the_guid_follows_the_content_not_the_order() {
        let a = vec![("a".to_string(), b"1".to_vec()), ("b".to_string(), b"2".to_vec())];
        let b = vec![a[1].clone(), a[0].clone()];
        assert_eq!(guid(&a), guid(&b));
        assert_eq!(guid(&a).len(), 36);
        let c = vec![("a".to_string(), b"1".to_vec()), ("b".to_string(), b"3".to_vec())];
        assert_ne!(guid(&a), guid(&c));
        // A byte moved from one file to the next changes it too (the lengths are hashed).
        let d = vec![("a".to_string(), b"12".to_vec()), ("b".to_string(), Vec::new())];
        let e = vec![("a".to_string(), b"1".to_vec()), ("b".to_string(), b"2".to_vec())];
        assert_ne!(guid(&d), guid(&e));
    }
}
