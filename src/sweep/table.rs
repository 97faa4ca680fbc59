//! `sweep.csv`: one [`Row`] per run, its columns the fields of [`Variation`], then of
//! [`Metrics`], then `failure_kind` and `failure`. Every part is written and read by serde, by
//! column name: a new metric is one field of [`Metrics`] (and its value in [`Metrics::of`]).
//! Numbers are in shortest round-trip form (reading a row back gives the same bits); an
//! undefined metric (a run that never settles, a plant without slip) is an empty cell.

use super::Variation;
use crate::simulation::{FailureKind, RunFailure, Summary};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The metrics of one run, each a column of `sweep.csv` (by its field name) and a possible
/// `metric` of a sweep file. `None` where undefined.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// RMS end-effector error, m.
    pub rms_error: Option<f64>,
    /// Largest end-effector error, m.
    pub max_error: Option<f64>,
    /// Final end-effector error, m.
    pub final_error: Option<f64>,
    /// First time after which the error stays below 10 mm, s.
    pub convergence_time_10mm: Option<f64>,
    /// RMS distance of the platform's steered point from its set point, m.
    pub platform_tracking_rms: Option<f64>,
    /// Largest RMS contact slip speed over the wheels, m/s.
    pub slip_rms: Option<f64>,
    /// Largest contact slip speed, m/s.
    pub slip_max: Option<f64>,
    /// Longest time a driven joint spent at its motor's current or voltage limit, s (a
    /// scenario's `[actuators]` with a motor or a loop; empty without).
    #[serde(default)]
    pub saturated_time: Option<f64>,
    /// Simulated time reached, s.
    pub duration: Option<f64>,
}

impl Metrics {
    /// The metrics of a run's summary.
    pub fn of(s: &Summary) -> Self {
        let slip = (!s.slip.is_empty()).then(|| {
            s.slip
                .values()
                .fold((0.0_f64, 0.0_f64), |(a, b), w| (a.max(w.rms), b.max(w.max)))
        });
        Self {
            rms_error: Some(s.rms_error),
            max_error: Some(s.max_error),
            final_error: Some(s.final_error),
            convergence_time_10mm: s.convergence_time_10mm,
            platform_tracking_rms: s.platform_tracking_rms,
            slip_rms: slip.map(|(rms, _)| rms),
            slip_max: slip.map(|(_, max)| max),
            saturated_time: (!s.saturation.is_empty()).then(|| {
                s.saturation
                    .iter()
                    .map(|j| j.current + j.voltage)
                    .fold(0.0, f64::max)
            }),
            duration: Some(s.duration),
        }
    }

    /// Every metric: its column name, how to read it, and its unit and scale on a figure
    /// (lengths in mm, times in s, speeds in m/s). In column order (a test holds it to the
    /// struct's serialized columns).
    const FIELDS: [MetricField; 9] = [
        ("rms_error", |m| m.rms_error, "mm", 1e3),
        ("max_error", |m| m.max_error, "mm", 1e3),
        ("final_error", |m| m.final_error, "mm", 1e3),
        (
            "convergence_time_10mm",
            |m| m.convergence_time_10mm,
            "s",
            1.0,
        ),
        (
            "platform_tracking_rms",
            |m| m.platform_tracking_rms,
            "mm",
            1e3,
        ),
        ("slip_rms", |m| m.slip_rms, "m/s", 1.0),
        ("slip_max", |m| m.slip_max, "m/s", 1.0),
        ("saturated_time", |m| m.saturated_time, "s", 1.0),
        ("duration", |m| m.duration, "s", 1.0),
    ];

    /// The metric names, in column order.
    pub fn names() -> Vec<String> {
        Self::FIELDS.iter().map(|f| f.0.to_string()).collect()
    }

    /// The metric of this name, if it is one and defined.
    pub fn get(&self, name: &str) -> Option<f64> {
        let field = Self::FIELDS.iter().find(|f| f.0 == name)?;
        (field.1)(self)
    }

    /// The unit of a metric on a figure and the factor that takes it there: lengths in mm,
    /// times in s, speeds in m/s (s for a name that is no metric's).
    pub fn unit(name: &str) -> (&'static str, f64) {
        Self::FIELDS
            .iter()
            .find(|f| f.0 == name)
            .map_or(("s", 1.0), |f| (f.2, f.3))
    }
}

/// A metric's column name, its reader, and its unit and scale on a figure.
type MetricField = (&'static str, fn(&Metrics) -> Option<f64>, &'static str, f64);

/// Why a sweep run stopped early: its kind and its message. What a row keeps of a
/// [`RunFailure`], plus [`FailureKind::Setup`] for a grid point that could not start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowFailure {
    /// What kind of failure.
    pub kind: FailureKind,
    /// The human message.
    pub message: String,
}

impl RowFailure {
    /// The row's account of a run's failure.
    pub fn of(failure: &RunFailure) -> Self {
        Self {
            kind: failure.kind(),
            message: failure.to_string(),
        }
    }
}

/// One finished run of a sweep: a row of `sweep.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The grid point.
    pub variation: Variation,
    /// Its metrics (none where undefined, all none for a run that could not start).
    pub metrics: Metrics,
    /// Why it stopped early, if it did.
    pub failure: Option<RowFailure>,
}

/// The failure columns of a row.
#[derive(Default, Serialize, Deserialize)]
struct FailureColumns {
    failure_kind: Option<FailureKind>,
    failure: Option<String>,
}

impl Row {
    /// Whether the run was stopped by a signal (it is run again on `--resume`).
    pub fn interrupted(&self) -> bool {
        self.failure
            .as_ref()
            .is_some_and(|f| f.kind == FailureKind::Interrupted)
    }

    fn failure_columns(&self) -> FailureColumns {
        FailureColumns {
            failure_kind: self.failure.as_ref().map(|f| f.kind),
            failure: self.failure.as_ref().map(|f| f.message.clone()),
        }
    }

    /// The row's header and cells.
    fn record(&self) -> Result<(Vec<String>, Vec<String>), csv::Error> {
        let mut header = Vec::new();
        let mut cells = Vec::new();
        for (names, values) in [
            columns(&self.variation)?,
            columns(&self.metrics)?,
            columns(&self.failure_columns())?,
        ] {
            header.extend(names);
            cells.extend(values);
        }
        Ok((header, cells))
    }

    /// The row of a record of a file whose header is `header`, each part found by its column
    /// names.
    fn from_record(header: &csv::StringRecord, record: &csv::StringRecord) -> Result<Row, String> {
        let variation: Variation = part(header, record)?;
        let metrics: Metrics = part(header, record)?;
        let failure: FailureColumns = part(header, record)?;
        let failure = match (failure.failure_kind, failure.failure) {
            (None, _) => None,
            (Some(kind), message) => Some(RowFailure {
                kind,
                message: message.unwrap_or_default(),
            }),
        };
        Ok(Row {
            variation,
            metrics,
            failure,
        })
    }
}

/// Columns added to `sweep.csv` after its first version: a file without them reads them as
/// empty (not swept, undefined).
const LATER_COLUMNS: [&str; 2] = ["saturated_time", "grade"];

/// The column names and cells of one flat serde struct, as the CSV writer spells them.
fn columns<T: Serialize>(value: &T) -> Result<(Vec<String>, Vec<String>), csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.serialize(value)?;
    let bytes = writer
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let names = reader.headers()?.iter().map(str::to_string).collect();
    let cells = match reader.records().next() {
        Some(record) => record?.iter().map(str::to_string).collect(),
        None => Vec::new(),
    };
    Ok((names, cells))
}

/// The part `T` of a row: its fields' columns looked up in `header` by name.
fn part<T: Serialize + DeserializeOwned + Default>(
    header: &csv::StringRecord,
    record: &csv::StringRecord,
) -> Result<T, String> {
    let (names, _) = columns(&T::default()).map_err(|e| e.to_string())?;
    let mut cells = csv::StringRecord::new();
    for name in &names {
        match header.iter().position(|h| h == name) {
            Some(i) => cells.push_field(record.get(i).unwrap_or("")),
            // A column added since the file was written reads as undefined.
            None if LATER_COLUMNS.contains(&name.as_str()) => cells.push_field(""),
            None => return Err(format!("no column {name}")),
        }
    }
    let names = csv::StringRecord::from(names);
    cells.deserialize(Some(&names)).map_err(|e| e.to_string())
}

impl Default for Variation {
    fn default() -> Self {
        Self {
            index: 0,
            plant: crate::plant::PlantKind::Analytic,
            mu: None,
            speed: 1.0,
            payload: 0.0,
            platform: None,
            gain_scale: 1.0,
            grade: None,
        }
    }
}

/// What went wrong reading or writing `sweep.csv`.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A row is not one of mobman's.
    #[error("{path}: row {row}: {message}; remove the file or give another --out")]
    Row {
        /// The file.
        path: String,
        /// The row's line number.
        row: usize,
        /// What is wrong with it.
        message: String,
    },
}

/// The rows of a `sweep.csv` (none if it does not exist).
pub fn read_rows(path: &Path) -> Result<Vec<Row>, TableError> {
    let file = path.display().to_string();
    let mut reader = match csv::Reader::from_path(path) {
        Ok(r) => r,
        Err(_) if !path.exists() => return Ok(Vec::new()),
        Err(e) => {
            return Err(TableError::Io {
                path: file,
                message: e.to_string(),
            })
        }
    };
    let header = reader
        .headers()
        .map_err(|e| TableError::Io {
            path: file.clone(),
            message: e.to_string(),
        })?
        .clone();
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let bad = |message: String| TableError::Row {
            path: file.clone(),
            row: k + 2,
            message,
        };
        let record = record.map_err(|e| bad(e.to_string()))?;
        rows.push(Row::from_record(&header, &record).map_err(bad)?);
    }
    Ok(rows)
}

/// Writes rows (any order) as `sweep.csv`, with the header, atomically.
pub fn write_rows(path: &Path, rows: &[Row]) -> Result<(), TableError> {
    let io = |e: &dyn std::fmt::Display| TableError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let tmp = crate::log::temporary_beside(path);
    let mut w = csv::Writer::from_path(&tmp).map_err(|e| io(&e))?;
    let (header, _) = Row::default_record().map_err(|e| io(&e))?;
    w.write_record(&header).map_err(|e| io(&e))?;
    for row in rows {
        let (_, cells) = row.record().map_err(|e| io(&e))?;
        w.write_record(&cells).map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))?;
    drop(w);
    std::fs::rename(&tmp, path).map_err(|e| io(&e))
}

impl Row {
    fn default_record() -> Result<(Vec<String>, Vec<String>), csv::Error> {
        Row {
            variation: Variation::default(),
            metrics: Metrics::default(),
            failure: None,
        }
        .record()
    }

    /// The row's cells as the CSV line `sweep.csv` holds for it.
    pub(super) fn cells(&self) -> Result<Vec<String>, csv::Error> {
        Ok(self.record()?.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::PlatformLawKind;
    use crate::plant::PlantKind;

    #[test]
    fn rows_round_trip_by_column_name_whatever_the_column_order() {
        let row = Row {
            variation: Variation {
                index: 7,
                plant: PlantKind::Rapier,
                mu: Some(0.1),
                speed: 3.0,
                payload: 0.5,
                platform: Some(PlatformLawKind::TractionControl),
                gain_scale: 1.0,
                grade: Some(0.1),
            },
            metrics: Metrics {
                rms_error: Some(1.234_567_890_123e-3),
                duration: Some(12.0),
                slip_rms: Some(1e-7),
                ..Metrics::default()
            },
            failure: Some(RowFailure {
                kind: FailureKind::TorqueLimit,
                message: "at t = 1 s, \"quoted\", with commas".into(),
            }),
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.csv");
        write_rows(&path, std::slice::from_ref(&row)).unwrap();
        assert_eq!(read_rows(&path).unwrap(), vec![row.clone()]);
        // The columns read by name: a file with its columns reversed reads the same.
        let text = std::fs::read_to_string(&path).unwrap();
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        let record: Vec<String> = reader
            .records()
            .next()
            .unwrap()
            .unwrap()
            .iter()
            .map(String::from)
            .collect();
        let mut w = csv::Writer::from_path(&path).unwrap();
        w.write_record(header.iter().rev()).unwrap();
        w.write_record(record.iter().rev()).unwrap();
        drop(w);
        assert_eq!(read_rows(&path).unwrap(), vec![row.clone()]);
        // A file written before the grade was a column reads as not swept.
        let g = header
            .iter()
            .position(|h| h == "grade")
            .expect("a grade column");
        let mut w = csv::Writer::from_path(&path).unwrap();
        w.write_record(
            header
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != g)
                .map(|p| p.1),
        )
        .unwrap();
        w.write_record(
            record
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != g)
                .map(|p| p.1),
        )
        .unwrap();
        drop(w);
        let older = read_rows(&path).unwrap();
        assert_eq!(older[0].variation.grade, None);
        assert_eq!(older[0].variation.mu, row.variation.mu);
        assert_eq!(row.metrics.get("rms_error"), Some(1.234_567_890_123e-3));
        assert_eq!(row.metrics.get("max_error"), None);
        assert_eq!(row.metrics.get("no_such_metric"), None);
        assert!(Metrics::names().contains(&"slip_max".to_string()));
        // The table of fields is the struct's columns, in order, each read back as written.
        let m = Metrics {
            rms_error: Some(1.0),
            max_error: Some(2.0),
            final_error: Some(3.0),
            convergence_time_10mm: Some(4.0),
            platform_tracking_rms: Some(5.0),
            slip_rms: Some(6.0),
            slip_max: Some(7.0),
            saturated_time: Some(7.5),
            duration: Some(8.0),
        };
        let (names, values) = columns(&m).expect("columns");
        assert_eq!(names, Metrics::names());
        for (name, value) in names.iter().zip(&values) {
            assert_eq!(m.get(name), value.parse().ok(), "{name}");
        }
        assert_eq!(Metrics::unit("platform_tracking_rms"), ("mm", 1e3));
        assert_eq!(Metrics::unit("slip_rms"), ("m/s", 1.0));
        assert_eq!(header.last().map(String::as_str), Some("failure"));
    }
}
