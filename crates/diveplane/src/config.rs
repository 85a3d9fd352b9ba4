//! Loading TOML input files (vehicles, scenarios) with one-line errors that name
//! the file, the field and the problem.

use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// An input file that could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A file named by another file's field could not be used.
    #[error("{}: field `{field}` names {}, which {}", file.display(), target.display(), referenced_problem(cause))]
    Referenced {
        /// The file that names it.
        file: PathBuf,
        /// The field that names it.
        field: String,
        /// The resolved path.
        target: PathBuf,
        /// What is wrong with it (in the message, so the error stays one line).
        cause: Box<ConfigError>,
    },
    /// The file could not be read.
    #[error("{file}: cannot read file: {message}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// Malformed TOML, an unknown field, a missing field or a wrong type.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// 1-based line of the offending item.
        line: usize,
        /// The parser's message, on one line (names the field).
        message: String,
    },
    /// A value that parsed but is not acceptable.
    #[error("{file}: field `{field}`: {problem}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted path of the field.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn referenced_problem(e: &ConfigError) -> String {
    match e {
        ConfigError::Io { message, .. } => format!("cannot be read ({message})"),
        other => format!("is not usable: {other}"),
    }
}

/// Loads the file that `field` of `file` names (relative paths resolve against `file`'s
/// folder); an error names the referring file and field and the resolved path.
pub fn load_referenced<T>(
    file: &Path,
    field: &str,
    named: &Path,
    load: impl FnOnce(&Path) -> Result<T, ConfigError>,
) -> Result<T, ConfigError> {
    let target = resolve_beside(file, named);
    let refused = |message: String| ConfigError::Referenced {
        file: file.to_path_buf(),
        field: field.into(),
        target: target.clone(),
        cause: Box::new(ConfigError::Io { file: target.clone(), message }),
    };
    if let Some(problem) = not_a_regular_file(&target) {
        return Err(refused(problem));
    }
    // A file naming itself would be read as the other kind of file, with a confusing error.
    if let (Ok(a), Ok(b)) = (file.canonicalize(), target.canonicalize()) {
        if a == b {
            return Err(refused("is the referring file itself".into()));
        }
    }
    load(&target).map_err(|e| match e {
        // Errors inside the named file already say where they are.
        e @ (ConfigError::Parse { .. } | ConfigError::Invalid { .. } | ConfigError::Referenced { .. }) => e,
        e => ConfigError::Referenced { file: file.to_path_buf(), field: field.into(), target, cause: Box::new(e) },
    })
}

/// A number for an error message: as written for ordinary magnitudes, in scientific
/// notation for the extreme ones (so 1e300 is not printed as 301 digits).
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The largest input file read (bytes): the project's files are a few kB; a table of
/// 1,000 stations or foil rows is well under 1 MB.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Why `path` cannot be an input file (a directory, a device such as `/dev/null`, a FIFO,
/// or too large), or `None` if it is a regular file (a missing file is left to the reader).
pub fn not_a_regular_file(path: &Path) -> Option<String> {
    let meta = std::fs::metadata(path).ok()?;
    if meta.is_dir() {
        Some("is a directory, not a file".into())
    } else if !meta.is_file() {
        Some("is not a regular file (a device, FIFO or socket)".into())
    } else if meta.len() > MAX_INPUT_BYTES {
        Some(format!("is {} bytes, above the limit of {MAX_INPUT_BYTES} for an input file", meta.len()))
    } else {
        None
    }
}

impl ConfigError {
    /// An [`ConfigError::Invalid`] for `field` of `file`.
    pub fn invalid(file: &Path, field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Invalid { file: file.to_path_buf(), field: field.into(), problem: problem.into() }
    }
}

/// Reads and deserialises a TOML file.
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    if let Some(message) = not_a_regular_file(path) {
        return Err(ConfigError::Io { file: path.to_path_buf(), message });
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::Io { file: path.to_path_buf(), message: e.to_string() })?;
    parse_toml(path, &text)
}

/// serde's type names in a message said in words: `expected f64` says nothing to a user who
/// wrote `k1 = "two"`.
pub fn readable_types(message: &str) -> String {
    let mut out = message.to_string();
    for (rust, words) in [
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected usize", "expected a whole number >= 0"),
        ("expected u16", "expected a whole number >= 0"),
        ("expected u8", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected i32", "expected a whole number"),
    ] {
        out = out.replace(rust, words);
    }
    out
}

/// Deserialises TOML text that came from `path`.
pub fn parse_toml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1).unwrap_or(0);
        let mut message = readable_types(&e.message().split_whitespace().collect::<Vec<_>>().join(" "));
        if message.is_empty() {
            message = unexplained_parse_error(text, line);
        }
        ConfigError::Parse { file: path.to_path_buf(), line, message }
    })
}

/// The deepest nesting of arrays and tables a document may have: the TOML parser's own
/// recursion limit (a file nested deeper is refused with "recursion limit exceeded"), which
/// the Python bindings apply to dicts too.
pub const MAX_NESTING: usize = 80;

/// A message for a parse error the parser left empty: a NUL byte in a comment was refused
/// with none (`x.toml:1: `). TOML allows no control character but tab in a comment or
/// string, so the first such character on the line (or in the file) is named.
fn unexplained_parse_error(text: &str, line: usize) -> String {
    let bad = |c: char| c.is_control() && c != '\t' && c != '\n' && c != '\r';
    let on_line =
        text.split('\n').nth(line.saturating_sub(1)).and_then(|l| l.chars().position(bad).map(|col| (l, col)));
    match on_line {
        Some((l, col)) => {
            let c = l.chars().nth(col).unwrap_or('\0');
            format!("control character U+{:04X} at column {} is not allowed in TOML", c as u32, col + 1)
        }
        None => match text.chars().find(|&c| bad(c)) {
            Some(c) => format!("control character U+{:04X} is not allowed in TOML", c as u32),
            None => "invalid TOML".to_string(),
        },
    }
}

/// Sets the value at the dotted `path` of a TOML document (`controller.k1`), creating the
/// tables on the way when `create` is true. The old value, if any, is returned.
pub fn set_toml_path(
    root: &mut toml::Value,
    path: &str,
    value: toml::Value,
    create: bool,
) -> Result<Option<toml::Value>, String> {
    let mut keys = path.split('.').peekable();
    let mut node = root;
    while let Some(key) = keys.next() {
        if key.is_empty() {
            return Err(format!("`{path}` has an empty part"));
        }
        let table = node.as_table_mut().ok_or_else(|| format!("`{path}`: a part before `{key}` is not a table"))?;
        if keys.peek().is_none() {
            return Ok(table.insert(key.to_string(), value));
        }
        if !table.contains_key(key) {
            if !create {
                return Err(format!("`{path}`: the file has no `{key}`"));
            }
            table.insert(key.to_string(), toml::Value::Table(Default::default()));
        }
        node = table.get_mut(key).ok_or_else(|| format!("`{path}`: no `{key}`"))?;
    }
    Err(format!("`{path}` is empty"))
}

/// Parses the value of a `--set key=value` override as TOML (a number, a boolean, an
/// array or table, or a quoted string); bare words are taken as strings.
pub(crate) fn parse_override_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Resolves `relative` against the folder holding `base_file`.
pub fn resolve_beside(base_file: &Path, relative: &Path) -> PathBuf {
    if relative.is_absolute() {
        relative.to_path_buf()
    } else {
        base_file.parent().unwrap_or_else(|| Path::new(".")).join(relative)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_type_names_are_said_in_words() {
        let e = parse_toml::<std::collections::BTreeMap<String, f64>>(Path::new("x.toml"), "k1 = \"two\"\n");
        let e = e.unwrap_err().to_string();
        assert!(e.contains("expected a number") && !e.contains("f64"), "{e}");
        assert_eq!(
            readable_types("invalid type: floating point `1.5`, expected u64"),
            "invalid type: floating point `1.5`, expected a whole number >= 0"
        );
    }

    /// A NUL byte in a comment was refused with an empty message (`x.toml:1: `).
    #[test]
    fn a_nul_byte_in_a_comment_is_named_not_an_empty_message() {
        for text in ["#\0\n", "name = \"x\"\n# a \u{1} b\n"] {
            let e = parse_toml::<toml::Table>(Path::new("x.toml"), text).unwrap_err().to_string();
            assert!(e.starts_with("x.toml:") && e.contains("control character U+000"), "{e:?}");
            assert!(!e.contains('\n'), "{e:?}");
        }
    }

    #[test]
    fn the_nesting_limit_is_the_parsers() {
        let nested = |n: usize| format!("a = {}{}\n", "[".repeat(n), "]".repeat(n));
        assert!(parse_toml::<toml::Table>(Path::new("x.toml"), &nested(MAX_NESTING - 2)).is_ok());
        let e = parse_toml::<toml::Table>(Path::new("x.toml"), &nested(MAX_NESTING + 1)).unwrap_err();
        assert!(e.to_string().contains("recursion limit"), "{e}");
    }
}
