//! Parquet and CSV tables (polars), written atomically, and the conversion
//! of the library's plain [`Table`]s into polars frames.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use serde::{Deserialize, Serialize};

use super::write_atomic_with;
use crate::error::{Error, Result};
use crate::table::{Table, Values};

/// Output table formats (a study's `output.formats`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Apache Parquet.
    Parquet,
    /// Comma-separated values.
    Csv,
}

impl Format {
    /// The file extension (`parquet`, `csv`).
    pub(crate) fn extension(self) -> &'static str {
        match self {
            Format::Parquet => "parquet",
            Format::Csv => "csv",
        }
    }
}

fn to_io(e: PolarsError) -> std::io::Error {
    match e {
        PolarsError::IO { error, .. } => std::io::Error::new(error.kind(), error.to_string()),
        e => std::io::Error::other(e.to_string()),
    }
}

/// Writes `df` as Parquet (zstd, statistics) with file-level key–value
/// metadata, atomically.
pub(crate) fn write_parquet(
    path: &Path,
    df: &mut DataFrame,
    metadata: &[(String, String)],
) -> PolarsResult<()> {
    write_atomic_with(path, |w| {
        let kv = (!metadata.is_empty()).then(|| KeyValueMetadata::from_static(metadata.to_vec()));
        ParquetWriter::new(w)
            .with_key_value_metadata(kv)
            .finish(df)
            .map(|_| ())
            .map_err(to_io)
    })
    .map_err(PolarsError::from)
}

/// Writes `df` as CSV with a header, atomically.
pub(crate) fn write_csv(path: &Path, df: &mut DataFrame) -> PolarsResult<()> {
    write_atomic_with(path, |w| {
        CsvWriter::new(w)
            .include_header(true)
            .finish(df)
            .map_err(to_io)
    })
    .map_err(PolarsError::from)
}

/// Reads a Parquet file into a DataFrame.
pub(crate) fn read_parquet(path: &Path) -> PolarsResult<DataFrame> {
    let f = File::open(path)?;
    ParquetReader::new(f).finish()
}

/// The polars frame of a [`Table`].
pub(crate) fn frame(t: &Table) -> PolarsResult<DataFrame> {
    let cols = t
        .columns
        .iter()
        .map(|(name, v)| {
            let name = PlSmallStr::from(name.as_str());
            match v {
                Values::U64(v) => Column::new(name, v),
                Values::U32(v) => Column::new(name, v),
                Values::F64(v) => Column::new(name, v),
                Values::Bool(v) => Column::new(name, v),
                Values::Str(v) => Column::new(name, v),
            }
        })
        .collect();
    DataFrame::new_infer_height(cols)
}

/// A table's name: its file's stem.
fn table_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Reads a Parquet file written by [`write_table`] back into a [`Table`]
/// named after the file's stem (columns of other types are refused).
pub(crate) fn read_table(path: &Path) -> Result<Table> {
    let table_error = |message: String| Error::Table {
        path: path.to_path_buf(),
        message,
    };
    let df = read_parquet(path).map_err(|e| table_error(e.to_string()))?;
    let mut t = Table::new(table_name(path));
    for c in df.columns() {
        let values = table_values(c).map_err(|e| table_error(e.to_string()))?;
        t.columns.push((c.name().to_string(), values));
    }
    Ok(t)
}

/// Reads a CSV file written by [`write_table`] back into a [`Table`] named
/// after the file's stem, the types inferred from the text: whole numbers
/// ≥ 0 as unsigned, other numbers (and `NaN`, `inf`) as floats, `true` /
/// `false` as booleans, anything else as text; an empty cell is missing.
pub(crate) fn read_csv_table(path: &Path) -> Result<Table> {
    let table_error = |e: PolarsError| Error::Table {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(None)
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(table_error)?;
    let mut t = Table::new(table_name(path));
    for c in df.columns() {
        let values = match c.dtype() {
            DataType::Int64 | DataType::Int32 => {
                let v = c.cast(&DataType::Int64).map_err(table_error)?;
                let v: Vec<Option<i64>> = v.i64().map_err(table_error)?.iter().collect();
                if v.iter().flatten().all(|&x| x >= 0) {
                    Values::U64(v.iter().map(|x| x.map(|x| x as u64)).collect())
                } else {
                    Values::F64(v.iter().map(|x| x.map(|x| x as f64)).collect())
                }
            }
            DataType::Float64 | DataType::Float32 => {
                let v = c.cast(&DataType::Float64).map_err(table_error)?;
                Values::F64(v.f64().map_err(table_error)?.iter().collect())
            }
            DataType::Boolean => Values::Bool(c.bool().map_err(table_error)?.iter().collect()),
            _ => {
                let v = c.cast(&DataType::String).map_err(table_error)?;
                let text: Vec<Option<String>> = v
                    .str()
                    .map_err(table_error)?
                    .iter()
                    .map(|v| v.map(str::to_string))
                    .collect();
                let floats: Option<Vec<Option<f64>>> = text
                    .iter()
                    .map(|v| match v {
                        None => Some(None),
                        Some(s) => s.parse::<f64>().ok().map(Some),
                    })
                    .collect();
                match floats {
                    Some(f) if text.iter().any(Option::is_some) => Values::F64(f),
                    _ => Values::Str(text),
                }
            }
        };
        t.columns.push((c.name().to_string(), values));
    }
    Ok(t)
}

/// A polars column as [`Values`], by its type.
fn table_values(c: &Column) -> PolarsResult<Values> {
    Ok(match c.dtype() {
        DataType::UInt64 => Values::U64(c.u64()?.iter().collect()),
        DataType::UInt32 => Values::U32(c.u32()?.iter().collect()),
        DataType::Float64 => Values::F64(c.f64()?.iter().collect()),
        DataType::Boolean => Values::Bool(c.bool()?.iter().collect()),
        DataType::String => Values::Str(c.str()?.iter().map(|v| v.map(str::to_string)).collect()),
        other => {
            polars_bail!(ComputeError: "column {} has type {other}, not one a table holds", c.name())
        }
    })
}

/// Writes a table as `dir/NAME.parquet` (with `metadata`) and/or
/// `dir/NAME.csv`, per `formats`; returns the files written.
pub(crate) fn write_table(
    dir: &Path,
    table: &Table,
    formats: &[Format],
    metadata: &[(String, String)],
) -> Result<Vec<PathBuf>> {
    let table_error = |path: &Path, e: PolarsError| Error::Table {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut df = frame(table).map_err(|e| table_error(&dir.join(&table.name), e))?;
    let mut files = Vec::new();
    for f in formats {
        let path = dir.join(format!("{}.{}", table.name, f.extension()));
        match f {
            Format::Parquet => write_parquet(&path, &mut df, metadata),
            Format::Csv => write_csv(&path, &mut df),
        }
        .map_err(|e| table_error(&path, e))?;
        files.push(path);
    }
    Ok(files)
}

/// A Parquet file written one row group at a time (bounded memory), to a
/// temporary file renamed into place by [`StreamingParquet::finish`].
pub(crate) struct StreamingParquet {
    writer: polars::io::parquet::write::BatchedWriter<File>,
    tmp: PathBuf,
    path: PathBuf,
}

impl StreamingParquet {
    /// Starts a file with the given schema and key–value metadata.
    pub(crate) fn create(
        path: &Path,
        schema: &Schema,
        metadata: &[(String, String)],
    ) -> PolarsResult<Self> {
        // The same target rules as every atomic write (links followed,
        // devices and directories refused).
        let path = &super::output_target(path)?;
        std::fs::create_dir_all(super::parent_dir(path))?;
        let tmp = super::tmp_path(path)?;
        let f = File::create(&tmp)?;
        let kv = (!metadata.is_empty()).then(|| KeyValueMetadata::from_static(metadata.to_vec()));
        let writer = ParquetWriter::new(f)
            .with_key_value_metadata(kv)
            .batched(schema)?;
        Ok(Self {
            writer,
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Appends a batch (one or more row groups).
    pub(crate) fn write(&mut self, df: &DataFrame) -> PolarsResult<()> {
        self.writer.write_batch(df)
    }

    /// Gives up: removes the temporary file.
    pub(crate) fn abandon(self) {
        let _ = std::fs::remove_file(&self.tmp);
    }

    /// Writes the footer and renames the file into place.
    pub(crate) fn finish(self) -> PolarsResult<()> {
        self.writer.finish()?;
        std::fs::rename(&self.tmp, &self.path)?;
        Ok(())
    }
}
