//! Sweep rows on disk: Parquet (one file per finished batch, then `runs.parquet`
//! streamed part by part as row groups) and an optional CSV. Every file is written
//! through a temporary name and a rename, so each one on disk is complete.
//!
//! Each Parquet file carries, in its key-value metadata, the fingerprint of the sweep
//! that wrote it, its row count, its first and last id and a CRC-32 of its rows, so a
//! reader can tell a part of another sweep or shard, a truncated or an edited one.

use parquet::basic::Compression;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::parser::parse_message_type;
use std::path::Path;
use std::sync::Arc;

mod columns;
pub(crate) use columns::write_csv_rows;
pub use columns::ParquetColumns;

/// Outcome of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Ran to the end.
    Ok,
    /// Diverged (non-finite state, theta limit, step too small).
    Diverged,
    /// Stopped because its law could not be evaluated mid-run (e.g. b* of Eq. 56 collapsed):
    /// a property of the run, not of the input.
    ControllerFailed,
    /// Its input could not be built into a run (bad input), or it used up its step budget.
    Error,
}

impl Status {
    /// Every status, in the order summary.json counts them.
    pub const ALL: [Status; 4] = [Self::Ok, Self::Diverged, Self::ControllerFailed, Self::Error];

    /// The text stored in the `status` column.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Diverged => "diverged",
            Self::ControllerFailed => "controller_failed",
            Self::Error => "error",
        }
    }
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "ok" => Self::Ok,
            "diverged" => Self::Diverged,
            "controller_failed" => Self::ControllerFailed,
            "error" => Self::Error,
            _ => return None,
        })
    }
}

/// One run's row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// run_id (the Monte-Carlo sample is run_id / grid points).
    pub id: u64,
    /// Parameter values, in the plan's order.
    pub params: Vec<f64>,
    /// Metric values (None when the run failed or the metric is undefined).
    pub metrics: Vec<Option<f64>>,
    /// ok, diverged, controller_failed or error.
    pub status: Status,
    /// Why it failed (empty when ok).
    pub message: String,
}

/// Column layout of a sweep's tables.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Parameter names (dots become underscores in column names).
    pub params: Vec<String>,
    /// Metric names.
    pub metrics: Vec<String>,
    /// The parameters whose target takes only integers (`sea.seed`): stored as INT64.
    pub integer_params: Vec<String>,
}

/// A storage problem, with the file it concerns.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct StoreError {
    /// The file.
    pub file: String,
    /// What went wrong.
    pub message: String,
}

fn store_err(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError { file: path.display().to_string(), message: e.to_string() }
}

/// The column name of a parameter.
pub(crate) fn column_name(param: &str) -> String {
    param.replace('.', "_")
}

impl Layout {
    /// Whether parameter `p` is stored as an integer.
    pub fn is_integer(&self, p: &str) -> bool {
        self.integer_params.iter().any(|q| q == p)
    }

    /// All column names in order.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["run_id".to_string()];
        c.extend(self.params.iter().map(|p| column_name(p)));
        c.extend(self.metrics.iter().cloned());
        c.push("status".into());
        c.push("message".into());
        c
    }

    fn schema(&self) -> String {
        let mut s = String::from("message runs {\n  REQUIRED INT64 run_id;\n");
        for p in &self.params {
            let kind = if self.is_integer(p) { "INT64" } else { "DOUBLE" };
            s += &format!("  REQUIRED {kind} {};\n", column_name(p));
        }
        for m in &self.metrics {
            s += &format!("  OPTIONAL DOUBLE {m};\n");
        }
        s += "  REQUIRED BYTE_ARRAY status (UTF8);\n  REQUIRED BYTE_ARRAY message (UTF8);\n}";
        s
    }
}

/// Metadata keys of a table's integrity record.
const KEY_FINGERPRINT: &str = "diveplane.fingerprint";
const KEY_ROWS: &str = "diveplane.rows";
const KEY_FIRST: &str = "diveplane.first_id";
const KEY_LAST: &str = "diveplane.last_id";
const KEY_CHECKSUM: &str = "diveplane.rows_crc32";

/// A running CRC-32 over the rows' exact content (ids, bit patterns, status, message).
#[derive(Default)]
struct RowDigest {
    crc: crc32fast::Hasher,
    rows: u64,
    first: Option<u64>,
    last: Option<u64>,
}

impl RowDigest {
    fn add(&mut self, r: &Row) {
        let c = &mut self.crc;
        c.update(&r.id.to_le_bytes());
        for v in &r.params {
            c.update(&v.to_bits().to_le_bytes());
        }
        for m in &r.metrics {
            match m {
                Some(v) => {
                    c.update(&[1]);
                    c.update(&v.to_bits().to_le_bytes());
                }
                None => c.update(&[0]),
            }
        }
        c.update(r.status.as_str().as_bytes());
        c.update(&(r.message.len() as u64).to_le_bytes());
        c.update(r.message.as_bytes());
        self.rows += 1;
        self.first.get_or_insert(r.id);
        self.last = Some(r.id);
    }

    fn record(&self) -> Integrity {
        Integrity {
            fingerprint: String::new(),
            rows: self.rows,
            first_id: self.first,
            last_id: self.last,
            checksum: format!("{:08x}", self.crc.clone().finalize()),
        }
    }
}

/// A table's integrity record, as stored in its metadata.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Integrity {
    /// The fingerprint of the sweep (and shard) that wrote it ([`fingerprint`]).
    pub fingerprint: String,
    /// Rows in the file.
    pub rows: u64,
    /// The first row's id (none when empty).
    pub first_id: Option<u64>,
    /// The last row's id.
    pub last_id: Option<u64>,
    /// CRC-32 of the rows, hex.
    pub checksum: String,
}

/// The fingerprint of a sweep's identity (its manifest, serialised): CRC-32 in hex, with
/// the length, so a part of another sweep or another shard does not pass for one of ours.
pub fn fingerprint(identity: &[u8]) -> String {
    format!("{:08x}-{}", crc32fast::hash(identity), identity.len())
}

/// Streams row groups into one Parquet file, renamed into place on `finish`.
pub(crate) struct TableWriter {
    writer: SerializedFileWriter<std::fs::File>,
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
    layout: Layout,
    fingerprint: String,
    digest: RowDigest,
}

impl TableWriter {
    /// Starts `path` (written as a temporary file until [`TableWriter::finish`]), for the
    /// sweep whose [`fingerprint`] is given.
    pub fn create(path: &Path, layout: &Layout, fingerprint: &str) -> Result<Self, StoreError> {
        let schema = Arc::new(parse_message_type(&layout.schema()).map_err(|e| store_err(path, e))?);
        let props = Arc::new(WriterProperties::builder().set_compression(Compression::SNAPPY).build());
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("runs.parquet");
        let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| store_err(path, e))?;
        }
        let file = std::fs::File::create(&tmp).map_err(|e| store_err(&tmp, e))?;
        let writer = SerializedFileWriter::new(file, schema, props).map_err(|e| store_err(path, e))?;
        Ok(Self {
            writer,
            tmp,
            path: path.to_path_buf(),
            layout: layout.clone(),
            fingerprint: fingerprint.to_string(),
            digest: RowDigest::default(),
        })
    }

    /// Appends `rows` as one row group.
    pub fn write(&mut self, rows: &[Row]) -> Result<(), StoreError> {
        let p = &self.path;
        let e = |err| store_err(p, err);
        let mut rg = self.writer.next_row_group().map_err(e)?;
        let n_params = self.layout.params.len();
        let n_metrics = self.layout.metrics.len();
        if let Some(r) = rows.iter().find(|r| r.params.len() != n_params || r.metrics.len() != n_metrics) {
            return Err(store_err(p, format!("run {} does not have this table's columns", r.id)));
        }
        for r in rows {
            self.digest.add(r);
        }
        let mut index = 0;
        while let Some(mut col) = rg.next_column().map_err(e)? {
            if index == 0 {
                let ids: Vec<i64> = rows.iter().map(|r| r.id as i64).collect();
                col.typed::<Int64Type>().write_batch(&ids, None, None).map_err(e)?;
            } else if index <= n_params {
                if self.layout.is_integer(&self.layout.params[index - 1]) {
                    // Whole numbers by construction (grid values of an integer target).
                    let v: Vec<i64> = rows.iter().map(|r| r.params[index - 1] as i64).collect();
                    col.typed::<Int64Type>().write_batch(&v, None, None).map_err(e)?;
                } else {
                    let v: Vec<f64> = rows.iter().map(|r| r.params[index - 1]).collect();
                    col.typed::<DoubleType>().write_batch(&v, None, None).map_err(e)?;
                }
            } else if index <= n_params + n_metrics {
                let m = index - 1 - n_params;
                let defs: Vec<i16> = rows.iter().map(|r| i16::from(r.metrics[m].is_some())).collect();
                let v: Vec<f64> = rows.iter().filter_map(|r| r.metrics[m]).collect();
                col.typed::<DoubleType>().write_batch(&v, Some(&defs), None).map_err(e)?;
            } else {
                let text: Vec<ByteArray> = rows
                    .iter()
                    .map(|r| {
                        ByteArray::from(if index == n_params + n_metrics + 1 {
                            r.status.as_str()
                        } else {
                            r.message.as_str()
                        })
                    })
                    .collect();
                col.typed::<ByteArrayType>().write_batch(&text, None, None).map_err(e)?;
            }
            col.close().map_err(e)?;
            index += 1;
        }
        rg.close().map_err(e)?;
        Ok(())
    }

    /// Drops the unfinished file (a refused merge leaves nothing behind).
    pub fn abandon(self) {
        drop(self.writer);
        let _ = std::fs::remove_file(&self.tmp);
    }

    /// Writes the footer and renames the file into place.
    pub fn finish(mut self) -> Result<(), StoreError> {
        let p = self.path.clone();
        let rec = self.digest.record();
        let id = |v: Option<u64>| v.map_or_else(String::new, |v| v.to_string());
        for (k, v) in [
            (KEY_FINGERPRINT, self.fingerprint.clone()),
            (KEY_ROWS, rec.rows.to_string()),
            (KEY_FIRST, id(rec.first_id)),
            (KEY_LAST, id(rec.last_id)),
            (KEY_CHECKSUM, rec.checksum),
        ] {
            self.writer.append_key_value_metadata(KeyValue::new(k.to_string(), v));
        }
        self.writer.close().map_err(|e| store_err(&p, e))?;
        // On disk before it takes the name, as every output of write_atomic is.
        std::fs::File::open(&self.tmp).and_then(|f| f.sync_all()).map_err(|e| store_err(&self.tmp, e))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| store_err(&p, e))
    }
}

/// Writes `rows` to a complete Parquet file at `path`.
pub fn write_table(path: &Path, layout: &Layout, rows: &[Row], fingerprint: &str) -> Result<(), StoreError> {
    let mut w = TableWriter::create(path, layout, fingerprint)?;
    w.write(rows)?;
    w.finish()
}

/// Reads every row of a table written with `layout`, checking its rows against its
/// integrity record (a table without one is refused: it was not written by this version).
pub fn read_table(path: &Path, layout: &Layout) -> Result<Vec<Row>, StoreError> {
    read_checked(path, layout).map(|(rows, _)| rows)
}

/// Reads a table as [`read_table`] does and also requires it to carry `fingerprint`.
pub(crate) fn read_table_of(path: &Path, layout: &Layout, fingerprint: &str) -> Result<Vec<Row>, StoreError> {
    let (rows, rec) = read_checked(path, layout)?;
    same_fingerprint(path, &rec, fingerprint)?;
    Ok(rows)
}

/// The table was written by the sweep (and shard) whose fingerprint is `expected`.
fn same_fingerprint(path: &Path, rec: &Integrity, expected: &str) -> Result<(), StoreError> {
    if rec.fingerprint == expected {
        return Ok(());
    }
    Err(store_err(
        path,
        format!("written by another sweep or shard (fingerprint {}, expected {expected})", rec.fingerprint),
    ))
}

/// Runs a Parquet decode, turning a panic of the reader into an error of the file: parquet 53
/// panics on some damaged footers (its thrift decoder's "not implemented"), and a damaged
/// file is the file's fault. The panic message is silenced for the duration (hooks are
/// global, so the swap is serialised).
fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, StoreError>) -> Result<T, StoreError> {
    static HOOK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _serial = HOOK.lock().unwrap_or_else(|e| e.into_inner());
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(hook);
    result.unwrap_or_else(|_| Err(store_err(path, "is damaged: the Parquet reader cannot decode it")))
}

/// The rows and the integrity record, once they agree.
fn read_checked(path: &Path, layout: &Layout) -> Result<(Vec<Row>, Integrity), StoreError> {
    guarded(path, || read_checked_unguarded(path, layout))
}

fn read_checked_unguarded(path: &Path, layout: &Layout) -> Result<(Vec<Row>, Integrity), StoreError> {
    let (reader, stored) = open_with_record(path, layout)?;
    let rows = decode(path, reader.get_row_iter(None).map_err(|e| store_err(path, e))?, layout)?;
    let mut digest = RowDigest::default();
    rows.iter().for_each(|r| digest.add(r));
    compare_record(path, &stored, &digest)?;
    Ok((rows, stored))
}

/// Opens a table and reads its integrity record; the columns must be `layout`'s.
fn open_with_record(
    path: &Path,
    layout: &Layout,
) -> Result<(SerializedFileReader<std::fs::File>, Integrity), StoreError> {
    if let Some(problem) = diveplane::config::not_a_regular_file(path).filter(|p| !p.contains("bytes")) {
        return Err(store_err(path, problem));
    }
    let file = std::fs::File::open(path).map_err(|e| store_err(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| store_err(path, e))?;
    let names: Vec<String> =
        reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    if names != layout.columns() {
        return Err(store_err(path, "columns differ from this sweep's parameters and metrics"));
    }
    let kv = reader.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
    let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone());
    let no_record = || {
        store_err(path, "has no integrity record (fingerprint, id range, checksum); it was not written by this version of diveplane")
    };
    let num = |k: &str| -> Result<Option<u64>, StoreError> {
        match get(k) {
            None => Err(no_record()),
            Some(v) if v.is_empty() => Ok(None),
            Some(v) => {
                v.parse().map(Some).map_err(|_| store_err(path, format!("metadata {k} = {v:?} is not a number")))
            }
        }
    };
    let stored = Integrity {
        fingerprint: get(KEY_FINGERPRINT).ok_or_else(no_record)?,
        rows: num(KEY_ROWS)?.ok_or_else(no_record)?,
        first_id: num(KEY_FIRST)?,
        last_id: num(KEY_LAST)?,
        checksum: get(KEY_CHECKSUM).ok_or_else(no_record)?,
    };
    Ok((reader, stored))
}

/// The rows read agree with the stored record, or the file is refused.
fn compare_record(path: &Path, stored: &Integrity, digest: &RowDigest) -> Result<(), StoreError> {
    let found = Integrity { fingerprint: stored.fingerprint.clone(), ..digest.record() };
    if found != *stored {
        return Err(store_err(
            path,
            format!(
                "its rows do not match its integrity record ({} rows, ids {:?}..{:?}, crc {} stored; {} rows, ids {:?}..{:?}, crc {} found)",
                stored.rows, stored.first_id, stored.last_id, stored.checksum, found.rows, found.first_id, found.last_id, found.checksum
            ),
        ));
    }
    Ok(())
}

/// A table read one row group at a time, for merges larger than memory: the fingerprint
/// is checked on opening and the rows against the integrity record once the last is read.
pub(crate) struct TableReader<'a> {
    path: &'a Path,
    layout: &'a Layout,
    reader: SerializedFileReader<std::fs::File>,
    record: Integrity,
    next_group: usize,
    buffered: std::vec::IntoIter<Row>,
    digest: RowDigest,
    verified: bool,
}

impl<'a> TableReader<'a> {
    /// Opens `path`, which must carry `fingerprint`.
    pub fn open(path: &'a Path, layout: &'a Layout, fingerprint: &str) -> Result<Self, StoreError> {
        let (reader, record) = guarded(path, || open_with_record(path, layout))?;
        same_fingerprint(path, &record, fingerprint)?;
        Ok(Self {
            path,
            layout,
            reader,
            record,
            next_group: 0,
            buffered: Vec::new().into_iter(),
            digest: RowDigest::default(),
            verified: false,
        })
    }

    /// The integrity record the file claims (checked as its rows are read).
    pub fn record(&self) -> &Integrity {
        &self.record
    }

    /// The next row, or None after the last one, once the rows read match the record.
    pub fn next_row(&mut self) -> Result<Option<Row>, StoreError> {
        loop {
            if let Some(row) = self.buffered.next() {
                self.digest.add(&row);
                return Ok(Some(row));
            }
            if self.next_group >= self.reader.num_row_groups() {
                if !self.verified {
                    compare_record(self.path, &self.record, &self.digest)?;
                    self.verified = true;
                }
                return Ok(None);
            }
            let (path, layout, g) = (self.path, self.layout, self.next_group);
            let reader = &self.reader;
            let rows = guarded(path, || {
                let group = reader.get_row_group(g).map_err(|e| store_err(path, e))?;
                decode(path, group.get_row_iter(None).map_err(|e| store_err(path, e))?, layout)
            })?;
            self.next_group += 1;
            self.buffered = rows.into_iter();
        }
    }
}

fn decode(
    path: &Path,
    row_iter: parquet::record::reader::RowIter<'_>,
    layout: &Layout,
) -> Result<Vec<Row>, StoreError> {
    let (np, nm) = (layout.params.len(), layout.metrics.len());
    let mut rows = Vec::new();
    for row in row_iter {
        let row = row.map_err(|e| store_err(path, e))?;
        let fields: Vec<&Field> = row.get_column_iter().map(|(_, f)| f).collect();
        // The schema was checked, but a row of another shape is an error, not an index panic.
        if fields.len() != 3 + np + nm {
            return Err(store_err(path, "a row has the wrong number of columns"));
        }
        let num = |f: &Field| match f {
            Field::Double(v) => Some(*v),
            Field::Long(v) => Some(*v as f64),
            _ => None,
        };
        let text = |f: &Field| match f {
            Field::Str(s) => s.clone(),
            _ => String::new(),
        };
        let id = match fields[0] {
            Field::Long(v) => u64::try_from(*v).map_err(|_| store_err(path, format!("run_id {v} is negative")))?,
            _ => return Err(store_err(path, "run_id is not an integer")),
        };
        let status = Status::parse(&text(fields[1 + np + nm])).ok_or_else(|| store_err(path, "unknown status"))?;
        rows.push(Row {
            id,
            params: fields[1..=np].iter().map(|f| num(f).unwrap_or(f64::NAN)).collect(),
            metrics: fields[1 + np..1 + np + nm].iter().map(|f| num(f)).collect(),
            status,
            message: text(fields[2 + np + nm]),
        });
    }
    Ok(rows)
}
