//! Data files of rows (CSV or Parquet, chosen by the extension), read a
//! chunk at a time, with six numeric columns taken out by name and checked
//! row by row; and the matching writer, atomic (a temporary file renamed
//! into place when complete, removed when the run fails).
//!
//! Parquet inputs are read in slices of [`CHUNK_ROWS`] rows (bounded memory
//! for any length); CSV inputs are read whole (text has no row groups to
//! seek to), so a CSV file longer than [`super::MAX_CSV_BYTES`] is refused
//! before it is read. Rows are numbered from 1 in messages; for CSV the line (the
//! header is line 1) is given too.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::error::{Error, Result};
use crate::output::tables::StreamingParquet;

/// One value of a numeric column, or what it is and what is allowed instead.
type Cell = std::result::Result<f64, (String, &'static str)>;

/// Rows per chunk of a Parquet input.
pub const CHUNK_ROWS: usize = 1 << 20;

/// The format of a data file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TableFormat {
    /// Comma-separated text with a header line.
    Csv,
    /// Apache Parquet.
    Parquet,
}

impl TableFormat {
    /// The format of `path` by its extension (`.csv`, `.parquet` or
    /// `.pq`); `flag` names the option in the error.
    pub(crate) fn of(path: &Path, flag: &str) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(Self::Csv),
            Some("parquet") | Some("pq") => Ok(Self::Parquet),
            _ => Err(Error::invalid(
                flag,
                path.display(),
                "a file name ending in .csv or .parquet",
            )),
        }
    }
}

fn table_error(path: &Path, e: PolarsError) -> Error {
    Error::Input {
        path: path.to_path_buf(),
        reason: format!(
            "cannot read it as a table: {}",
            crate::error::clipped_message(&e.to_string())
        ),
    }
}

/// A chunk of an input file: its first row's 0-based index and its rows.
pub(crate) struct Chunk {
    /// Index of the chunk's first row in the file (0-based).
    pub offset: usize,
    /// The rows, every column of the file.
    pub frame: DataFrame,
}

/// Rows of six numbers, and per row the message of a bad row.
pub(crate) type NumberRows = (Vec<[f64; 6]>, Vec<Option<String>>);

/// A data file read a chunk at a time.
pub(crate) struct RowReader {
    path: PathBuf,
    format: TableFormat,
    rows: usize,
    next: usize,
    whole: Option<DataFrame>,
    chunk_rows: usize,
    /// CSV: the line of each data row (computed when needed).
    csv_lines: std::cell::OnceCell<Vec<usize>>,
}

impl RowReader {
    /// Opens `path` (format by extension; `flag` names the option in
    /// errors). `numeric` are the columns that must hold numbers: a CSV
    /// file reads them as numbers (and, when that fails, as text to find
    /// the row that is not one).
    pub(crate) fn open(path: &Path, flag: &str, numeric: &[String]) -> Result<Self> {
        let format = TableFormat::of(path, flag)?;
        if !path.is_file() {
            return Err(Error::Input {
                path: path.to_path_buf(),
                reason: if path.exists() {
                    "not a file".into()
                } else {
                    "no such file".into()
                },
            });
        }
        let csv_lines = std::cell::OnceCell::new();
        let (rows, whole) = match format {
            TableFormat::Parquet => {
                let f = File::open(path).map_err(|e| Error::io("read", path, e))?;
                let n = ParquetReader::new(f)
                    .num_rows()
                    .map_err(|e| table_error(path, e))?;
                (n, None)
            }
            TableFormat::Csv => {
                super::check_file_size(
                    path,
                    "the CSV file",
                    super::MAX_CSV_BYTES,
                    "CSV is read whole: write a longer table as Parquet (.parquet), which is read a chunk of rows at a time",
                )?;
                let df = read_csv(path, numeric, DataType::Float64)
                    .or_else(|_| read_csv(path, numeric, DataType::String))
                    .map_err(|e| {
                        let ragged = std::fs::read(path).ok().and_then(|b| ragged_record(&b));
                        match ragged {
                            Some((line, fields, columns)) => Error::Input {
                                path: path.to_path_buf(),
                                reason: format!(
                                    "line {line}: {fields} fields, but the header (line 1) names {columns} columns; every row needs one value per column"
                                ),
                            },
                            None => table_error(path, e),
                        }
                    })?;
                if let Some(dup) = df.get_column_names().iter().find_map(|n| {
                    n.as_str()
                        .split_once("_duplicated_")
                        .map(|p| p.0.to_string())
                }) {
                    return Err(Error::Input {
                        path: path.to_path_buf(),
                        reason: format!(
                            "line 1: column `{}` appears twice in the header",
                            crate::error::clipped(&dup)
                        ),
                    });
                }
                let (df, lines) = drop_blank_lines(path, df)?;
                if let Some(l) = lines {
                    let _ = csv_lines.set(l);
                }
                (df.height(), Some(df))
            }
        };
        if rows == 0 {
            return Err(Error::Input {
                path: path.to_path_buf(),
                reason: "no data rows".into(),
            });
        }
        Ok(Self {
            path: path.to_path_buf(),
            format,
            rows,
            next: 0,
            whole,
            chunk_rows: CHUNK_ROWS,
            csv_lines,
        })
    }

    /// Reads Parquet inputs `n` rows at a time (at least 1).
    pub(crate) fn with_chunk_rows(mut self, n: usize) -> Self {
        self.chunk_rows = n.max(1);
        self
    }

    /// Number of data rows.
    pub(crate) fn rows(&self) -> usize {
        self.rows
    }

    /// The file.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// The next chunk, `None` at the end.
    pub(crate) fn next_chunk(&mut self) -> Result<Option<Chunk>> {
        if self.next >= self.rows {
            return Ok(None);
        }
        let offset = self.next;
        let frame = match self.whole.take() {
            Some(df) => df,
            None => {
                let f = File::open(&self.path).map_err(|e| Error::io("read", &self.path, e))?;
                ParquetReader::new(f)
                    .with_slice(Some((offset, self.chunk_rows)))
                    .finish()
                    .map_err(|e| table_error(&self.path, e))?
            }
        };
        self.next = offset + frame.height().max(1);
        Ok(Some(Chunk { offset, frame }))
    }

    /// Where row `index` (0-based) is, for messages: `row 17 (line 18)` for
    /// CSV, `row 17` for Parquet.
    pub(crate) fn locate(&self, index: usize) -> String {
        match self.format {
            TableFormat::Csv => {
                let lines = self.csv_lines.get_or_init(|| {
                    std::fs::read(&self.path)
                        .map(|b| {
                            csv_records(&b)
                                .into_iter()
                                .filter(|r| !r.1)
                                .map(|r| r.0)
                                .collect()
                        })
                        .unwrap_or_default()
                });
                match lines.get(index) {
                    Some(l) => format!("row {} (line {l})", index + 1),
                    None => format!("row {}", index + 1),
                }
            }
            TableFormat::Parquet => format!("row {}", index + 1),
        }
    }

    /// The six columns `names` of `chunk` as rows of numbers. A missing
    /// column is an error; a missing, non-numeric or non-finite value is an
    /// error naming its row, or with `skip_bad` a row of NaN with its
    /// message in the second vector.
    ///
    /// A column of text (a CSV column where some value is not a number) is
    /// replaced in `chunk` by its numbers (null where bad), so the output
    /// keeps numeric columns.
    pub(crate) fn numbers(
        &self,
        chunk: &mut Chunk,
        names: &[String; 6],
        skip_bad: bool,
    ) -> Result<NumberRows> {
        let n = chunk.frame.height();
        let mut rows = vec![[0.0f64; 6]; n];
        let mut bad: Vec<Option<String>> = vec![None; n];
        for (c, name) in names.iter().enumerate() {
            let col = self.column_of(chunk, name, names)?;
            if col.dtype() == &DataType::Float64 && col.null_count() == 0 {
                // The common case: plain finite doubles, no per-cell work.
                let ca = col.f64().map_err(|e| table_error(&self.path, e))?;
                let values = ca.downcast_iter().flat_map(|arr| arr.values().iter());
                for (i, &x) in values.enumerate() {
                    if x.is_finite() {
                        rows[i][c] = x;
                    } else {
                        bad[i].get_or_insert(format!(
                            "invalid value for `{name}`: {} (allowed: a finite number)",
                            crate::numbers::number(x)
                        ));
                    }
                }
                continue;
            }
            let cells = self.cells(&col, name)?;
            if col.dtype() == &DataType::String {
                let parsed: Vec<Option<f64>> =
                    cells.iter().map(|c| c.as_ref().ok().copied()).collect();
                chunk
                    .frame
                    .replace(name, Column::new(name.as_str().into(), parsed))
                    .map_err(|e| table_error(&self.path, e))?;
            }
            for (i, cell) in cells.into_iter().enumerate() {
                match cell {
                    Ok(x) => rows[i][c] = x,
                    Err((value, allowed)) => {
                        let msg =
                            format!("invalid value for `{name}`: {value} (allowed: {allowed})");
                        bad[i].get_or_insert(msg);
                    }
                }
            }
        }
        if !skip_bad {
            // The first bad row of the file (any column) stops the run.
            if let Some(i) = bad.iter().position(Option::is_some) {
                return Err(Error::Input {
                    path: self.path.clone(),
                    reason: format!(
                        "{}: {}",
                        self.locate(chunk.offset + i),
                        bad[i].as_deref().unwrap_or_default()
                    ),
                });
            }
        }
        for (r, b) in rows.iter_mut().zip(&bad) {
            if b.is_some() {
                *r = [f64::NAN; 6];
            }
        }
        Ok((rows, bad))
    }

    /// The column `name` of `chunk`, or an error listing the file's columns
    /// and the `needed` ones.
    fn column_of(&self, chunk: &Chunk, name: &str, needed: &[String; 6]) -> Result<Column> {
        chunk.frame.column(name).cloned().map_err(|_| {
            let have: Vec<_> = chunk
                .frame
                .get_column_names()
                .iter()
                .map(|s| crate::error::clipped(s.as_str()))
                .collect();
            Error::Input {
                path: self.path.clone(),
                reason: format!(
                    "no column `{}` (the file has {}; it needs {})",
                    crate::error::clipped(name),
                    have.join(", "),
                    needed.join(", ")
                ),
            }
        })
    }

    /// Each value of a text or numeric column, or what it is and what is
    /// allowed instead; another type is an error naming the column.
    fn cells(&self, col: &Column, name: &str) -> Result<Vec<Cell>> {
        let finite = |x: f64, shown: &dyn Fn() -> String| -> Cell {
            if x.is_finite() {
                Ok(x)
            } else {
                Err((shown(), "a finite number"))
            }
        };
        Ok(match col.dtype() {
            DataType::String => {
                let ca = col.str().map_err(|e| table_error(&self.path, e))?;
                ca.iter()
                    .map(|v| match v {
                        None => Err(("(missing)".to_string(), "a number")),
                        Some(s) => match s.trim().parse::<f64>() {
                            Ok(x) => finite(x, &|| crate::error::quoted(s)),
                            Err(_) => Err((crate::error::quoted(s), "a number")),
                        },
                    })
                    .collect()
            }
            t if t.is_primitive_numeric() => {
                let f = col
                    .cast(&DataType::Float64)
                    .map_err(|e| table_error(&self.path, e))?;
                let ca = f.f64().map_err(|e| table_error(&self.path, e))?;
                ca.iter()
                    .map(|v| match v {
                        None => Err(("(missing)".to_string(), "a number")),
                        Some(x) => finite(x, &|| crate::numbers::number(x)),
                    })
                    .collect()
            }
            t => {
                return Err(Error::Input {
                    path: self.path.clone(),
                    reason: format!("column `{name}` holds {t} values (allowed: numbers)"),
                })
            }
        })
    }

    /// The float column `name` of `chunk`, when it has one that is numeric
    /// (e.g. a time column `t` for messages).
    pub(crate) fn optional_numbers(chunk: &Chunk, name: &str) -> Option<Vec<Option<f64>>> {
        let col = chunk.frame.column(name).ok()?;
        if !col.dtype().is_primitive_numeric() {
            return None;
        }
        let f = col.cast(&DataType::Float64).ok()?;
        Some(f.f64().ok()?.iter().collect())
    }
}

/// The data records of a CSV file (after the header): their first line and
/// whether they are blank. Quoted fields may hold line breaks.
fn csv_records(bytes: &[u8]) -> Vec<(usize, bool)> {
    let mut out = Vec::new();
    let mut line = 1usize;
    let mut start_line = 1usize;
    let mut blank = true;
    let mut quoted = false;
    let mut header = true;
    let mut any = false;
    for &b in bytes {
        match b {
            b'"' => {
                quoted = !quoted;
                blank = false;
                any = true;
            }
            b'\n' => {
                line += 1;
                if !quoted {
                    if header {
                        header = false;
                    } else {
                        out.push((start_line, blank));
                    }
                    start_line = line;
                    blank = true;
                    any = false;
                }
            }
            b'\r' => {}
            c => {
                any = true;
                if !c.is_ascii_whitespace() {
                    blank = false;
                }
            }
        }
    }
    if any && !header {
        out.push((start_line, blank));
    }
    out
}

/// The first record of a CSV file with more fields than its header has
/// columns: its first line, its field count and the header's, or `None`.
/// Commas inside quotes are part of a field.
fn ragged_record(bytes: &[u8]) -> Option<(usize, usize, usize)> {
    let (mut line, mut start_line) = (1usize, 1usize);
    let (mut fields, mut quoted, mut blank) = (1usize, false, true);
    let mut columns: Option<usize> = None;
    let mut end_record = |fields: usize, blank: bool, start_line: usize| match columns {
        None => {
            columns = Some(fields);
            None
        }
        Some(c) if !blank && fields > c => Some((start_line, fields, c)),
        Some(_) => None,
    };
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    for &b in bytes {
        match b {
            b'"' => {
                quoted = !quoted;
                blank = false;
            }
            b',' if !quoted => {
                fields += 1;
                blank = false;
            }
            b'\n' => {
                line += 1;
                if !quoted {
                    if let Some(r) = end_record(fields, blank, start_line) {
                        return Some(r);
                    }
                    (fields, blank, start_line) = (1, true, line);
                }
            }
            c => {
                if !c.is_ascii_whitespace() {
                    blank = false;
                }
            }
        }
    }
    end_record(fields, blank, start_line)
}

/// Drops the rows of blank lines from a CSV frame (pandas and DuckDB skip
/// them too): rows whose every value is missing and whose record is a blank
/// line. Returns the frame and, when rows were dropped, the line of each
/// remaining row.
fn drop_blank_lines(path: &Path, df: DataFrame) -> Result<(DataFrame, Option<Vec<usize>>)> {
    let n = df.height();
    if df.columns().iter().any(|c| c.null_count() == 0) {
        return Ok((df, None));
    }
    let mut mask = BooleanChunked::full("all_null".into(), true, n);
    for c in df.columns() {
        mask = &mask & &c.is_null();
    }
    let all_null: Vec<bool> = mask.iter().map(|v| v.unwrap_or(false)).collect();
    if !all_null.iter().any(|&b| b) {
        return Ok((df, None));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io("read", path, e))?;
    let records = csv_records(&bytes);
    if records.len() != n {
        return Ok((df, None));
    }
    let keep: Vec<bool> = (0..n).map(|i| !(all_null[i] && records[i].1)).collect();
    let lines = (0..n).filter(|&i| keep[i]).map(|i| records[i].0).collect();
    let mask = BooleanChunked::from_slice("keep".into(), &keep);
    let df = df.filter(&mask).map_err(|e| table_error(path, e))?;
    Ok((df, Some(lines)))
}

/// Reads a whole CSV file with the `numeric` columns as `dtype`.
fn read_csv(path: &Path, numeric: &[String], dtype: DataType) -> PolarsResult<DataFrame> {
    let overwrite = Schema::from_iter(
        numeric
            .iter()
            .map(|n| Field::new(n.as_str().into(), dtype.clone())),
    );
    CsvReadOptions::default()
        .with_has_header(true)
        .with_schema_overwrite(Some(Arc::new(overwrite)))
        .try_into_reader_with_file_path(Some(path.to_path_buf()))?
        .finish()
}

/// Where `path` would resolve to once written (its folders created): `.`
/// and `..` taken lexically (as creating the folders makes them), then the
/// canonical form of the longest existing ancestor followed by the rest.
fn resolved(path: &Path) -> PathBuf {
    use std::path::Component;
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut lexical = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                lexical.pop();
            }
            c => lexical.push(c),
        }
    }
    let mut base = lexical.clone();
    let mut rest = Vec::new();
    while std::fs::canonicalize(&base).is_err() {
        match (base.file_name().map(|n| n.to_os_string()), base.parent()) {
            (Some(n), Some(p)) => {
                rest.push(n);
                base = p.to_path_buf();
            }
            _ => return lexical,
        }
    }
    let mut out = std::fs::canonicalize(&base).unwrap_or(base);
    for part in rest.iter().rev() {
        out.push(part);
    }
    out
}

/// Refuses an output that is the input file (however it is spelled).
pub(crate) fn check_not_input(output: &Path, flag: &str, input: &Path) -> Result<()> {
    if std::fs::canonicalize(input).is_ok_and(|a| a == resolved(output)) {
        return Err(Error::invalid(
            flag,
            output.display(),
            "a file other than the input",
        ));
    }
    Ok(())
}

enum Sink {
    Parquet(Box<StreamingParquet>),
    Csv {
        writer: polars::io::csv::write::BatchedWriter<File>,
        tmp: PathBuf,
        path: PathBuf,
    },
}

/// Whether the CSV writer can write a column of type `dtype`: numbers,
/// text, booleans, dates and times, categories and decimals. Nested types
/// (lists, arrays, structs), durations, binary and object columns it
/// cannot (a test tries every type against the writer).
pub(crate) fn csv_writable(dtype: &DataType) -> bool {
    use DataType as D;
    matches!(
        dtype,
        D::Null
            | D::Boolean
            | D::Int8
            | D::Int16
            | D::Int32
            | D::Int64
            | D::Int128
            | D::UInt8
            | D::UInt16
            | D::UInt32
            | D::UInt64
            | D::UInt128
            | D::Float16
            | D::Float32
            | D::Float64
            | D::String
            | D::Date
            | D::Time
            | D::Datetime(..)
            | D::Decimal(..)
            | D::Categorical(..)
            | D::Enum(..)
    )
}

/// Refuses, before any work, an input whose columns (copied through to
/// the output) a CSV output cannot hold: the error names the input, the
/// column and its type, and what to do instead.
pub(crate) fn check_csv_copy(input: &Path, output: &Path, frame: &DataFrame) -> Result<()> {
    if TableFormat::of(output, "--out")? != TableFormat::Csv {
        return Ok(());
    }
    for c in frame.columns() {
        if !csv_writable(c.dtype()) {
            return Err(Error::Input {
                path: input.to_path_buf(),
                reason: format!(
                    "column `{}` has type {}, which a CSV output cannot hold (every input column is copied to --out {}): write a .parquet output, or drop the column from the input",
                    crate::error::clipped(c.name()),
                    c.dtype(),
                    output.display()
                ),
            });
        }
    }
    Ok(())
}

/// An output data file written a chunk at a time, renamed into place by
/// [`RowWriter::finish`]; dropped unfinished, it leaves nothing behind.
pub(crate) struct RowWriter {
    sink: Option<Sink>,
    path: PathBuf,
}

impl RowWriter {
    /// Creates the output (format by extension; `flag` names the option in
    /// errors) for frames of `schema`, refusing to overwrite `input`.
    pub(crate) fn create(path: &Path, flag: &str, schema: &Schema, input: &Path) -> Result<Self> {
        let format = TableFormat::of(path, flag)?;
        check_not_input(path, flag, input)?;
        let write_error = |e: PolarsError| Error::Table {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let sink = match format {
            TableFormat::Parquet => Sink::Parquet(Box::new(
                StreamingParquet::create(path, schema, &[]).map_err(write_error)?,
            )),
            TableFormat::Csv => {
                let target =
                    crate::output::output_target(path).map_err(|e| Error::io("write", path, e))?;
                std::fs::create_dir_all(crate::output::parent_dir(&target))
                    .map_err(|e| Error::io("create", path, e))?;
                let tmp =
                    crate::output::tmp_path(&target).map_err(|e| Error::io("write", path, e))?;
                let f = File::create(&tmp).map_err(|e| Error::io("create", &tmp, e))?;
                let writer = CsvWriter::new(f)
                    .include_header(true)
                    .batched(schema)
                    .map_err(write_error)?;
                Sink::Csv {
                    writer,
                    tmp,
                    path: target,
                }
            }
        };
        Ok(Self {
            sink: Some(sink),
            path: path.to_path_buf(),
        })
    }

    /// Appends rows.
    pub(crate) fn write(&mut self, df: &DataFrame) -> Result<()> {
        let r = match self.sink.as_mut().expect("not finished") {
            Sink::Parquet(p) => p.write(df),
            Sink::Csv { writer, .. } => writer.write_batch(df),
        };
        r.map_err(|e| Error::Table {
            path: self.path.clone(),
            message: e.to_string(),
        })
    }

    /// Completes the file and renames it into place.
    pub(crate) fn finish(mut self) -> Result<()> {
        let path = self.path.clone();
        let err = |e: PolarsError| Error::Table {
            path: path.clone(),
            message: e.to_string(),
        };
        match self.sink.take().expect("not finished") {
            Sink::Parquet(p) => p.finish().map_err(err),
            Sink::Csv {
                mut writer,
                tmp,
                path: target,
            } => {
                writer.finish().map_err(err)?;
                drop(writer);
                std::fs::rename(&tmp, &target).map_err(|e| Error::io("write", &target, e))
            }
        }
    }
}

impl Drop for RowWriter {
    fn drop(&mut self) {
        match self.sink.take() {
            Some(Sink::Csv { tmp, .. }) => {
                let _ = std::fs::remove_file(tmp);
            }
            Some(Sink::Parquet(p)) => p.abandon(),
            None => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-row column of each type, as the CSV writer is given them.
    fn columns() -> Vec<Column> {
        let int = Series::new("v".into(), &[1i64]);
        let text = Series::new("v".into(), &["a"]);
        let mut out: Vec<Series> = Vec::new();
        for t in [
            DataType::Boolean,
            DataType::Int8,
            DataType::Int32,
            DataType::UInt64,
            DataType::Float32,
            DataType::Float64,
            DataType::Date,
            DataType::Datetime(TimeUnit::Milliseconds, None),
            DataType::Duration(TimeUnit::Milliseconds),
            DataType::Time,
            DataType::List(Box::new(DataType::Int64)),
        ] {
            out.push(int.cast(&t).unwrap());
        }
        out.push(text.clone());
        out.push(text.cast(&DataType::Binary).unwrap());
        let list = int
            .cast(&DataType::List(Box::new(DataType::Int64)))
            .unwrap();
        out.push(
            list.cast(&DataType::Array(Box::new(DataType::Int64), 1))
                .unwrap(),
        );
        out.push(
            StructChunked::from_series("v".into(), 1, [int.clone()].iter())
                .unwrap()
                .into_series(),
        );
        out.into_iter().map(Column::from).collect()
    }

    #[test]
    fn csv_writable_is_what_the_writer_writes() {
        let mut refused = 0;
        for c in columns() {
            let mut df = DataFrame::new(1, vec![c.clone()]).unwrap();
            let mut buf = Vec::new();
            let written = CsvWriter::new(&mut buf).finish(&mut df).is_ok();
            assert_eq!(csv_writable(c.dtype()), written, "{}", c.dtype());
            refused += usize::from(!written);
        }
        // list, duration, binary, array and struct
        assert_eq!(refused, 5);
    }
}
