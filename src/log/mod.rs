//! A run's record: the [`Log`] (named columns, one row per control step, CSV on disk) and its
//! [`Schema`] (what each column means: its unit and [`SignalKind`], `signals.json` on disk).
//!
//! Summaries, figures and comparisons find signals by their kind, never by a controller's or a
//! plant's column name: a new controller or plant declares its signals once
//! ([`crate::controller::Controller::signals`], [`crate::plant::Plant::signals`]) and the
//! generic code picks them up. This module sits below plants, controllers and the simulation.

mod schema;

pub use schema::{Axis, JointRole, Schema, Signal, SignalKind, SlipDirection};

use nalgebra::DVector;
use std::path::Path;

/// A run's log: named columns, one row per control step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// Column names (`t`, coordinates, `<name>_rate`, `tau_<joint>`, `ee_*`, controller signals,
    /// plant signals).
    pub columns: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Log {
    /// An empty log with the columns of `schema`.
    pub fn for_schema(schema: &Schema) -> Self {
        Self {
            columns: schema.names(),
            rows: Vec::new(),
        }
    }

    /// Index of a column.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of a column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.column_at(i))
    }

    /// The values of the column at index `i`.
    pub fn column_at(&self, i: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i]).collect()
    }

    /// Writes the log as CSV (atomically: a temporary file, then renamed). Values are written in Rust's shortest round-trip form, so that
    /// reading them back gives the same `f64` bits and the same run gives the same file.
    pub fn write_csv(&self, path: &Path) -> Result<(), std::io::Error> {
        let tmp = temporary_beside(path);
        self.write_csv_to(&tmp)?;
        std::fs::rename(&tmp, path)
    }

    fn write_csv_to(&self, path: &Path) -> Result<(), std::io::Error> {
        let mut writer = csv::Writer::from_path(path).map_err(std::io::Error::other)?;
        writer
            .write_record(&self.columns)
            .map_err(std::io::Error::other)?;
        for row in &self.rows {
            writer
                .write_record(row.iter().map(|x| format!("{x}")))
                .map_err(std::io::Error::other)?;
        }
        writer.flush()
    }

    /// Reads a CSV log written by [`Log::write_csv`] (or any CSV with a header of names and
    /// numeric rows, such as a torque history with `t` and `tau_<joint>` columns).
    pub fn read_csv(path: &Path) -> Result<Self, String> {
        let file = path.display().to_string();
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| format!("{file}: cannot read the log: {e}"))?;
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| format!("{file}: bad CSV header: {e}"))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("{file}: row {}: {e}", i + 2))?;
            let row: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
            rows.push(row.map_err(|e| format!("{file}: row {}: {e}", i + 2))?);
        }
        Ok(Self { columns, rows })
    }
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it, so
/// that a reader (or an interruption) never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = temporary_beside(path);
    std::fs::write(&tmp, bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// `dir/.name.tmp.ext` for `dir/name.ext` (keeping the extension, which some writers read).
pub fn temporary_beside(path: &Path) -> std::path::PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy().into_owned());
    let name = match path.extension() {
        Some(ext) => format!(".{stem}.tmp.{}", ext.to_string_lossy()),
        None => format!(".{stem}.tmp"),
    };
    path.with_file_name(name)
}

/// `name=value, …` of a configuration or any named vector, six decimals, for messages.
pub fn named_values(names: &[String], values: &DVector<f64>) -> String {
    names
        .iter()
        .zip(values.iter())
        .map(|(n, v)| format!("{n}={v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}
