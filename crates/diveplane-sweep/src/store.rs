//! Sweep rows on disk: Parquet (one file per finished batch, then `runs.parquet`
//! streamed part by part as row groups) and an optional CSV. Every file is written
//! through a temporary name and a rename, so each one on disk is complete.

use parquet::basic::Compression;
use parquet::column::reader::ColumnReader;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::parser::parse_message_type;
use std::path::Path;
use std::sync::Arc;

/// Outcome of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Ran to the end.
    Ok,
    /// Diverged (non-finite state, theta limit, step too small).
    Diverged,
    /// Could not be built or evaluated.
    Error,
}

impl Status {
    /// The text stored in the `status` column.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Diverged => "diverged",
            Self::Error => "error",
        }
    }
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "ok" => Self::Ok,
            "diverged" => Self::Diverged,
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
    /// ok, diverged or error.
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
pub fn column_name(param: &str) -> String {
    param.replace('.', "_")
}

impl Layout {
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
            s += &format!("  REQUIRED DOUBLE {};\n", column_name(p));
        }
        for m in &self.metrics {
            s += &format!("  OPTIONAL DOUBLE {m};\n");
        }
        s += "  REQUIRED BYTE_ARRAY status (UTF8);\n  REQUIRED BYTE_ARRAY message (UTF8);\n}";
        s
    }
}

/// Streams row groups into one Parquet file, renamed into place on `finish`.
pub struct TableWriter {
    writer: SerializedFileWriter<std::fs::File>,
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
    layout: Layout,
}

impl TableWriter {
    /// Starts `path` (written as a temporary file until [`TableWriter::finish`]).
    pub fn create(path: &Path, layout: &Layout) -> Result<Self, StoreError> {
        let schema = Arc::new(parse_message_type(&layout.schema()).map_err(|e| store_err(path, e))?);
        let props = Arc::new(WriterProperties::builder().set_compression(Compression::SNAPPY).build());
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("runs.parquet");
        let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| store_err(path, e))?;
        }
        let file = std::fs::File::create(&tmp).map_err(|e| store_err(&tmp, e))?;
        let writer = SerializedFileWriter::new(file, schema, props).map_err(|e| store_err(path, e))?;
        Ok(Self { writer, tmp, path: path.to_path_buf(), layout: layout.clone() })
    }

    /// Appends `rows` as one row group.
    pub fn write(&mut self, rows: &[Row]) -> Result<(), StoreError> {
        let p = &self.path;
        let e = |err| store_err(p, err);
        let mut rg = self.writer.next_row_group().map_err(e)?;
        let n_params = self.layout.params.len();
        let n_metrics = self.layout.metrics.len();
        let mut index = 0;
        while let Some(mut col) = rg.next_column().map_err(e)? {
            if index == 0 {
                let ids: Vec<i64> = rows.iter().map(|r| r.id as i64).collect();
                col.typed::<Int64Type>().write_batch(&ids, None, None).map_err(e)?;
            } else if index <= n_params {
                let v: Vec<f64> = rows.iter().map(|r| r.params[index - 1]).collect();
                col.typed::<DoubleType>().write_batch(&v, None, None).map_err(e)?;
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

    /// Writes the footer and renames the file into place.
    pub fn finish(self) -> Result<(), StoreError> {
        let p = self.path.clone();
        self.writer.close().map_err(|e| store_err(&p, e))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| store_err(&p, e))
    }
}

/// Writes `rows` to a complete Parquet file at `path`.
pub fn write_table(path: &Path, layout: &Layout, rows: &[Row]) -> Result<(), StoreError> {
    let mut w = TableWriter::create(path, layout)?;
    w.write(rows)?;
    w.finish()
}

/// Reads every row of a table written with `layout`.
pub fn read_table(path: &Path, layout: &Layout) -> Result<Vec<Row>, StoreError> {
    let file = std::fs::File::open(path).map_err(|e| store_err(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| store_err(path, e))?;
    let names: Vec<String> =
        reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    if names != layout.columns() {
        return Err(store_err(path, "columns differ from this sweep's parameters and metrics"));
    }
    let (np, nm) = (layout.params.len(), layout.metrics.len());
    let mut rows = Vec::new();
    for row in reader.get_row_iter(None).map_err(|e| store_err(path, e))? {
        let row = row.map_err(|e| store_err(path, e))?;
        let fields: Vec<&Field> = row.get_column_iter().map(|(_, f)| f).collect();
        let num = |f: &Field| match f {
            Field::Double(v) => Some(*v),
            _ => None,
        };
        let text = |f: &Field| match f {
            Field::Str(s) => s.clone(),
            _ => String::new(),
        };
        let id = match fields[0] {
            Field::Long(v) => *v as u64,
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

/// A table on disk read one column at a time, for [`crate::stats::SweepSummary::from_columns`].
pub struct ParquetColumns<'a> {
    path: &'a Path,
    layout: &'a Layout,
    reader: SerializedFileReader<std::fs::File>,
}

impl<'a> ParquetColumns<'a> {
    /// Opens `path`, checking that its columns are `layout`'s.
    pub fn open(path: &'a Path, layout: &'a Layout) -> Result<Self, StoreError> {
        let file = std::fs::File::open(path).map_err(|e| store_err(path, e))?;
        let reader = SerializedFileReader::new(file).map_err(|e| store_err(path, e))?;
        let names: Vec<String> =
            reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
        if names != layout.columns() {
            return Err(store_err(path, "columns differ from this sweep's parameters and metrics"));
        }
        Ok(Self { path, layout, reader })
    }

    /// Column `index` of every row group, as (definition levels, values).
    fn doubles(&self, index: usize) -> Result<(Vec<i16>, Vec<f64>), StoreError> {
        let e = |err| store_err(self.path, err);
        let (mut defs, mut values) = (Vec::new(), Vec::new());
        for g in 0..self.reader.num_row_groups() {
            let group = self.reader.get_row_group(g).map_err(e)?;
            let rows = usize::try_from(group.metadata().num_rows())
                .map_err(|_| e(ParquetError::General("row count".into())))?;
            match group.get_column_reader(index).map_err(e)? {
                ColumnReader::DoubleColumnReader(mut r) => {
                    let mut read = 0;
                    while read < rows {
                        let (records, _, _) =
                            r.read_records(rows - read, Some(&mut defs), None, &mut values).map_err(e)?;
                        if records == 0 {
                            return Err(store_err(self.path, "a row group ends early"));
                        }
                        read += records;
                    }
                }
                _ => return Err(store_err(self.path, format!("column {index} is not a number column"))),
            }
        }
        Ok((defs, values))
    }
}

impl crate::stats::Columns for ParquetColumns<'_> {
    type Error = StoreError;
    fn runs(&self) -> Result<usize, StoreError> {
        usize::try_from(self.reader.metadata().file_metadata().num_rows())
            .map_err(|_| store_err(self.path, "negative row count"))
    }
    fn param(&self, p: usize) -> Result<Vec<f64>, StoreError> {
        Ok(self.doubles(1 + p)?.1)
    }
    fn metric(&self, m: usize) -> Result<Vec<Option<f64>>, StoreError> {
        let (defs, values) = self.doubles(1 + self.layout.params.len() + m)?;
        let mut values = values.into_iter();
        defs.iter()
            .map(|&d| {
                if d > 0 {
                    values.next().map(Some).ok_or_else(|| store_err(self.path, "missing values"))
                } else {
                    Ok(None)
                }
            })
            .collect()
    }
    fn statuses(&self) -> Result<Vec<Status>, StoreError> {
        let index = 1 + self.layout.params.len() + self.layout.metrics.len();
        let e = |err| store_err(self.path, err);
        let mut out = Vec::new();
        for g in 0..self.reader.num_row_groups() {
            let group = self.reader.get_row_group(g).map_err(e)?;
            let rows = usize::try_from(group.metadata().num_rows())
                .map_err(|_| e(ParquetError::General("row count".into())))?;
            let ColumnReader::ByteArrayColumnReader(mut r) = group.get_column_reader(index).map_err(e)? else {
                return Err(store_err(self.path, "the status column is not text"));
            };
            let mut text = Vec::new();
            let mut read = 0;
            while read < rows {
                let (records, _, _) = r.read_records(rows - read, None, None, &mut text).map_err(e)?;
                if records == 0 {
                    return Err(store_err(self.path, "a row group ends early"));
                }
                read += records;
            }
            for t in &text {
                let s = std::str::from_utf8(t.data()).ok().and_then(Status::parse);
                out.push(s.ok_or_else(|| store_err(self.path, "unknown status"))?);
            }
        }
        Ok(out)
    }
}

/// Appends rows to a CSV writer (header written by the caller).
pub fn write_csv_rows<W: std::io::Write>(w: &mut csv::Writer<W>, rows: &[Row]) -> Result<(), csv::Error> {
    for r in rows {
        let mut rec = vec![r.id.to_string()];
        rec.extend(r.params.iter().map(|v| v.to_string()));
        rec.extend(r.metrics.iter().map(|m| m.map(|v| v.to_string()).unwrap_or_default()));
        rec.push(r.status.as_str().into());
        rec.push(r.message.clone());
        w.write_record(&rec)?;
    }
    Ok(())
}
