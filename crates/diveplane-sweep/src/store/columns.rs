//! Reading a stored table column by column for the statistics (`crate::stats::Columns`),
//! and writing rows as CSV.

use super::*;
use parquet::column::reader::ColumnReader;
use parquet::errors::ParquetError;

/// A table on disk read one column at a time, for [`crate::stats::SweepSummary::from_columns`].
pub struct ParquetColumns<'a> {
    path: &'a Path,
    layout: &'a Layout,
    reader: SerializedFileReader<std::fs::File>,
}

impl<'a> ParquetColumns<'a> {
    /// Opens `path`, checking that its columns are `layout`'s and that it has an integrity
    /// record (its rows are not re-checked: it is the table this process just wrote).
    pub fn open(path: &'a Path, layout: &'a Layout) -> Result<Self, StoreError> {
        let (reader, _) = guarded(path, || open_with_record(path, layout))?;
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
                // An integer parameter column (`sea.seed`), read as the numbers it holds.
                ColumnReader::Int64ColumnReader(mut r) => {
                    let mut ints = Vec::new();
                    let mut read = 0;
                    while read < rows {
                        let (records, _, _) =
                            r.read_records(rows - read, Some(&mut defs), None, &mut ints).map_err(e)?;
                        if records == 0 {
                            return Err(store_err(self.path, "a row group ends early"));
                        }
                        read += records;
                    }
                    values.extend(ints.into_iter().map(|v| v as f64));
                }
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
pub(crate) fn write_csv_rows<W: std::io::Write>(w: &mut csv::Writer<W>, rows: &[Row]) -> Result<(), csv::Error> {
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
