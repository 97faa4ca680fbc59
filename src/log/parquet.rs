//! `log.parquet`: a run's log as a columnar file (docs/cli.md, "Outputs of a run"), written
//! beside `log.csv` when a scenario asks for it (`[simulation] parquet = true`, `--parquet`).
//!
//! One `DOUBLE` column per signal, in the log's order and with its name, required (a NaN is a
//! value, as in the CSV). The file's key-value metadata holds `mobman.signals`, the run's
//! `signals.json` (every column's unit and kind), and `mobman.unit.<column>` for each column.
//! The values are stored as their bits (byte-stream-split encoding, zstd-compressed), so they
//! read back equal to the CSV's numbers bit for bit. Rows are written in row groups of
//! [`ROW_GROUP_ROWS`]: memory holds one group however long the run.

use super::{FileError, Log, Schema};
use parquet::basic::{Compression, Encoding, Repetition, Type as PhysicalType, ZstdLevel};
use parquet::data_type::DoubleType;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The rows of one row group (64 columns of them: 4 MiB buffered).
pub const ROW_GROUP_ROWS: usize = 8192;
/// A run folder's Parquet log.
pub const LOG_PARQUET: &str = "log.parquet";
/// The key of the signal schema in the file's metadata.
pub const SIGNALS_KEY: &str = "mobman.signals";
/// The key of the SHA-256 of the values, each row group's columns in order, their
/// little-endian bits: Parquet's own page checksums are optional and not written by the
/// writer used here, so a corrupted page would otherwise decode to other numbers silently.
pub const VALUES_SHA256_KEY: &str = "mobman.values_sha256";

/// A Parquet log being written, a row group at a time.
pub struct ParquetLogWriter {
    path: PathBuf,
    writer: SerializedFileWriter<std::io::BufWriter<std::fs::File>>,
    /// The current row group's values, a column each.
    columns: Vec<Vec<f64>>,
    /// The hash of every value written ([`VALUES_SHA256_KEY`]).
    hash: Sha256,
}

impl ParquetLogWriter {
    /// A new file at `path` (refused through a symbolic link) for `schema`'s columns.
    pub fn create(path: &Path, schema: &Schema) -> Result<Self, FileError> {
        let bad = |e: &dyn std::fmt::Display| FileError::new(path, e);
        let fields = (schema.signals.iter())
            .map(|s| {
                Type::primitive_type_builder(&s.name, PhysicalType::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad(&e))?;
        let message = Type::group_type_builder("log")
            .with_fields(fields)
            .build()
            .map_err(|e| bad(&e))?;
        let signals = serde_json::to_string(schema).map_err(|e| bad(&e))?;
        let mut metadata = vec![KeyValue::new(SIGNALS_KEY.to_string(), signals)];
        for s in &schema.signals {
            metadata.push(KeyValue::new(
                format!("mobman.unit.{}", s.name),
                s.unit.clone(),
            ));
        }
        let level = ZstdLevel::try_new(3).map_err(|e| bad(&e))?;
        let properties = WriterProperties::builder()
            .set_writer_version(WriterVersion::PARQUET_2_0)
            .set_compression(Compression::ZSTD(level))
            .set_dictionary_enabled(false)
            .set_encoding(Encoding::BYTE_STREAM_SPLIT)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            // Chunk statistics only (no per-page column index, which the writer holds in
            // memory until the footer): memory stays flat however many row groups.
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_offset_index_disabled(true)
            .set_key_value_metadata(Some(metadata))
            .set_created_by(format!("mobman {}", env!("CARGO_PKG_VERSION")))
            .build();
        let file = super::create_file(path).map_err(|e| bad(&e))?;
        let out = std::io::BufWriter::with_capacity(1 << 16, file);
        let writer = SerializedFileWriter::new(out, Arc::new(message), Arc::new(properties))
            .map_err(|e| bad(&e))?;
        let columns = (0..schema.signals.len())
            .map(|_| Vec::with_capacity(ROW_GROUP_ROWS))
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            columns,
            hash: Sha256::new(),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one row (a value per column); a full row group goes to the file.
    pub fn write_row(&mut self, row: &[f64]) -> Result<(), FileError> {
        for (column, &x) in self.columns.iter_mut().zip(row) {
            column.push(x);
        }
        if self
            .columns
            .first()
            .is_some_and(|c| c.len() >= ROW_GROUP_ROWS)
        {
            self.flush_group()?;
        }
        Ok(())
    }

    fn flush_group(&mut self) -> Result<(), FileError> {
        let path = self.path.clone();
        let bad = |e: parquet::errors::ParquetError| FileError::new(&path, e);
        if self.columns.first().is_none_or(Vec::is_empty) {
            return Ok(());
        }
        let mut group = self.writer.next_row_group().map_err(bad)?;
        for values in &mut self.columns {
            let mut column = group
                .next_column()
                .map_err(bad)?
                .ok_or_else(|| FileError::new(&path, "fewer columns than the schema"))?;
            hash_values(&mut self.hash, values);
            column
                .typed::<DoubleType>()
                .write_batch(values, None, None)
                .map_err(bad)?;
            column.close().map_err(bad)?;
            values.clear();
        }
        group.close().map_err(bad)?;
        Ok(())
    }

    /// Writes the last row group and the footer.
    pub fn finish(mut self) -> Result<(), FileError> {
        self.flush_group()?;
        let digest = crate::safety::files::hex(&std::mem::take(&mut self.hash).finalize());
        self.writer
            .append_key_value_metadata(KeyValue::new(VALUES_SHA256_KEY.to_string(), digest));
        let path = self.path.clone();
        let out = self
            .writer
            .into_inner()
            .map_err(|e| FileError::new(&path, e))?;
        let file = out
            .into_inner()
            .map_err(|e| FileError::new(&path, e.error().to_string()))?;
        file.sync_all().map_err(|e| FileError::new(&path, e))
    }
}

impl Log {
    /// Writes the log as Parquet (see the module's notes) with `schema`'s units and kinds.
    pub fn write_parquet(&self, path: &Path, schema: &Schema) -> Result<(), FileError> {
        let mut writer = ParquetLogWriter::create(path, schema)?;
        for row in &self.rows {
            writer.write_row(row)?;
        }
        writer.finish()
    }

    /// Reads a `log.parquet` written by mobman, keeping at most `max_rows` rows, evenly spaced
    /// with the first and the last (the rows [`Log::read_csv_decimated`] keeps of the same
    /// log). A file that is not such a log (truncated, corrupted, a column not `DOUBLE`) is
    /// refused with what is wrong.
    pub fn read_parquet(path: &Path, max_rows: usize) -> Result<Self, FileError> {
        let bad = |what: &dyn std::fmt::Display| {
            FileError::new(path, format!("not a readable Parquet log: {what}"))
        };
        let file = std::fs::File::open(path).map_err(|e| FileError::new(path, e))?;
        let reader = SerializedFileReader::new(file).map_err(|e| bad(&e))?;
        let metadata = reader.metadata();
        let schema = metadata.file_metadata().schema_descr();
        let columns: Vec<String> = (schema.columns().iter())
            .map(|c| c.name().to_string())
            .collect();
        if let Some(c) =
            (schema.columns().iter()).find(|c| c.physical_type() != PhysicalType::DOUBLE)
        {
            return Err(bad(&format!("its column '{}' is not DOUBLE", c.name())));
        }
        let total = usize::try_from(metadata.file_metadata().num_rows())
            .map_err(|_| bad(&"a negative row count"))?;
        let budget = crate::safety::budget::MAX_CONTROL_STEPS as usize + 1;
        if total > budget {
            return Err(bad(&format!(
                "{total} rows, more than a run makes ({budget})"
            )));
        }
        let recorded = (metadata.file_metadata().key_value_metadata())
            .and_then(|kv| kv.iter().find(|k| k.key == VALUES_SHA256_KEY))
            .and_then(|k| k.value.clone());
        let mut hash = Sha256::new();
        let stride = crate::safety::budget::decimation_stride(total, max_rows).max(1);
        let last = total.saturating_sub(1);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut first_row = 0usize;
        for g in 0..metadata.num_row_groups() {
            let group = reader.get_row_group(g).map_err(|e| bad(&e))?;
            let n = usize::try_from(group.metadata().num_rows()).map_err(|_| bad(&"rows"))?;
            if first_row + n > total {
                return Err(bad(&"its row groups hold more rows than its footer says"));
            }
            let kept: Vec<usize> = (first_row..first_row + n)
                .filter(|i| i % stride == 0 || *i == last)
                .collect();
            let start = rows.len();
            rows.extend(kept.iter().map(|_| Vec::with_capacity(columns.len())));
            let mut values: Vec<f64> = Vec::with_capacity(n);
            for (c, name) in columns.iter().enumerate() {
                values.clear();
                let column = group.get_column_reader(c).map_err(|e| bad(&e))?;
                let parquet::column::reader::ColumnReader::DoubleColumnReader(mut column) = column
                else {
                    return Err(bad(&format!("its column '{name}' is not DOUBLE")));
                };
                // `read_records` appends to `values`.
                while values.len() < n {
                    let (records, _, _) = column
                        .read_records(n - values.len(), None, None, &mut values)
                        .map_err(|e| bad(&e))?;
                    if records == 0 {
                        return Err(bad(&format!("its column '{name}' ends early")));
                    }
                }
                hash_values(&mut hash, &values);
                for (row, &i) in rows[start..].iter_mut().zip(&kept) {
                    row.push(values[i - first_row]);
                }
            }
            first_row += n;
        }
        if first_row != total {
            return Err(bad(&format!(
                "{first_row} rows in its groups, {total} in its footer"
            )));
        }
        // A file of another writer has no hash to check.
        if let Some(recorded) = recorded {
            if crate::safety::files::hex(&hash.finalize()) != recorded {
                return Err(bad(
                    &"its values are not those written (their SHA-256 differs): \
                     the file is corrupted; run the scenario again",
                ));
            }
        }
        Ok(Self { columns, rows })
    }
}

/// Feeds `values`' little-endian bits to `hash`.
fn hash_values(hash: &mut Sha256, values: &[f64]) {
    for x in values {
        hash.update(x.to_le_bytes());
    }
}
