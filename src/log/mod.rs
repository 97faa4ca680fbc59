//! A run's record: the [`Log`] (named columns, one row per control step, CSV on disk) and its
//! [`Schema`] (what each column means: its unit and [`SignalKind`], `signals.json` on disk).
//!
//! Summaries, figures and comparisons find signals by their kind, never by a controller's or a
//! plant's column name: a new controller or plant declares its signals once on a
//! [`SchemaBuilder`] ([`crate::controller::Controller::declare_signals`],
//! [`crate::plant::Plant::declare_signals`]), keeps their handles and writes their values through
//! them into a [`RowSink`]; the generic code picks them up. This module sits below plants, controllers and the simulation.

pub mod extended;
pub mod parquet;
mod schema;
mod sink;

pub use schema::{
    Axis, DriveQuantity, JointRole, Schema, Signal, SignalKind, SlipDirection, Tracking,
};
pub use sink::{RowSink, SchemaBuilder, SignalId, SignalRange};

use nalgebra::DVector;
use std::path::Path;

/// A file that could not be read or written, or whose contents are not what they should be:
/// the file and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct FileError {
    /// The file.
    pub path: String,
    /// Why (the system's message, or what is wrong in it).
    pub reason: String,
}

impl FileError {
    /// The error of `path` for `reason`.
    pub fn new(path: &Path, reason: impl std::fmt::Display) -> Self {
        Self {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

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

    /// Writes the log as CSV (atomically: a temporary file, then renamed). Values are written in
    /// their shortest round-trip form ([`push_number`]), so that reading them back gives the
    /// same `f64` bits and the same run gives the same file.
    pub fn write_csv(&self, path: &Path) -> Result<(), std::io::Error> {
        refuse_link(path)?;
        let tmp = temporary_beside(path);
        self.write_csv_to(&tmp)?;
        std::fs::rename(&tmp, path)
    }

    fn write_csv_to(&self, path: &Path) -> Result<(), std::io::Error> {
        use std::io::Write;
        let mut writer = csv::Writer::from_writer(create_temporary(path)?);
        writer
            .write_record(&self.columns)
            .map_err(std::io::Error::other)?;
        // The rows go through one buffer of their own (the bare file would take a system call
        // per row: 5.8 µs per row of 57 columns against 1.5 µs buffered).
        let mut out = std::io::BufWriter::with_capacity(
            1 << 16,
            writer.into_inner().map_err(|e| e.into_error())?,
        );
        let mut line = Vec::with_capacity(1024);
        for row in &self.rows {
            push_row(&mut line, row);
            out.write_all(&line)?;
        }
        out.flush()
    }

    /// The log with at most `max_rows` rows, evenly spaced, the first and the last among them:
    /// the rows [`Log::read_csv_decimated`] keeps of the same file.
    pub fn decimated(&self, max_rows: usize) -> Self {
        let stride = crate::safety::budget::decimation_stride(self.rows.len(), max_rows);
        if stride <= 1 {
            return self.clone();
        }
        let last = self.rows.len().saturating_sub(1);
        let rows = self
            .rows
            .iter()
            .enumerate()
            .filter(|(i, _)| i % stride == 0 || *i == last)
            .map(|(_, r)| r.clone())
            .collect();
        Self {
            columns: self.columns.clone(),
            rows,
        }
    }

    /// Reads a CSV log written by [`Log::write_csv`] (or any CSV with a header of names and
    /// numeric rows, such as a torque history with `t` and `tau_<joint>` columns). Refused: a
    /// column name given twice, and a time column `t` that is not finite or runs backwards.
    pub fn read_csv(path: &Path) -> Result<Self, FileError> {
        Self::read_csv_decimated(path, usize::MAX)
    }

    /// [`Log::read_csv`] keeping at most `max_rows` rows, evenly spaced, the first and the last
    /// among them (what a figure or a page draws of a long run): read as a stream in two passes,
    /// so memory holds only the rows kept. Every row is still checked.
    pub fn read_csv_decimated(path: &Path, max_rows: usize) -> Result<Self, FileError> {
        Self::read_csv_with(path, max_rows, false)
    }

    /// [`Log::read_csv_decimated`]; with `stop_on_signal`, a signal (Ctrl-C, SIGTERM) stops
    /// the read within 4096 rows with an error (what a command that only reads does).
    pub fn read_csv_with(
        path: &Path,
        max_rows: usize,
        stop_on_signal: bool,
    ) -> Result<Self, FileError> {
        let open = || {
            csv::Reader::from_path(path)
                .map_err(|e| FileError::new(path, format!("cannot read the log: {e}")))
        };
        let mut reader = open()?;
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| FileError::new(path, format!("bad CSV header: {e}")))?
            .iter()
            .map(str::to_string)
            .collect();
        if let Some(twice) = columns
            .iter()
            .enumerate()
            .find_map(|(i, c)| columns[..i].contains(c).then_some(c))
        {
            return Err(FileError::new(
                path,
                format!("the column '{twice}' is in the header twice: name each column once"),
            ));
        }
        let stride = if max_rows == usize::MAX {
            1
        } else {
            let mut record = csv::ByteRecord::new();
            let mut n = 0usize;
            while reader
                .read_byte_record(&mut record)
                .map_err(|e| FileError::new(path, format!("row {}: {e}", n + 2)))?
            {
                n += 1;
                if stop_on_signal {
                    stop_reading_if_interrupted(path, n)?;
                }
            }
            reader = open()?;
            reader
                .headers()
                .map_err(|e| FileError::new(path, format!("bad CSV header: {e}")))?;
            crate::safety::budget::decimation_stride(n, max_rows)
        };
        let time = columns.iter().position(|c| c == "t");
        let mut rows = Vec::new();
        let mut previous = f64::NEG_INFINITY;
        let mut record = csv::StringRecord::new();
        let mut i = 0usize;
        let mut last: Option<Vec<f64>> = None;
        loop {
            let at_row =
                |e: &dyn std::fmt::Display| FileError::new(path, format!("row {}: {e}", i + 2));
            if !reader.read_record(&mut record).map_err(|e| at_row(&e))? {
                break;
            }
            if stop_on_signal {
                stop_reading_if_interrupted(path, i)?;
            }
            let row: Vec<f64> = record
                .iter()
                .map(str::parse::<f64>)
                .collect::<Result<_, _>>()
                .map_err(|e| at_row(&e))?;
            if let Some(t) = time.map(|k| row[k]) {
                if !t.is_finite() {
                    return Err(at_row(&format!("the time t = {t} is not a finite number")));
                }
                if t < previous {
                    return Err(at_row(&format!(
                        "the time t = {t} s is before the row above's ({previous} s): a log's \
                         time runs forward"
                    )));
                }
                previous = t;
            }
            if i % stride == 0 {
                rows.push(row);
                last = None;
            } else {
                last = Some(row);
            }
            i += 1;
        }
        rows.extend(last);
        Ok(Self { columns, rows })
    }
}

/// Appends `x` to `out` in `ryu`'s shortest round-trip form (`1.0`, `0.25`, `1e-7`,
/// `-1.3818690494385332e15`): the fewest digits that read back to the same `f64`, several times
/// faster than `core::fmt` (which spells the same values without exponents and, in ties of the
/// 17th digit, sometimes with the other digit). `NaN`, `inf` and `-inf` as Rust writes them.
pub fn push_number(out: &mut Vec<u8>, x: f64) {
    if x.is_finite() {
        out.extend_from_slice(ryu::Buffer::new().format_finite(x).as_bytes());
    } else {
        out.extend_from_slice(format!("{x}").as_bytes());
    }
}

/// `line` := the CSV row of `values` (numbers need no quoting), newline included.
pub fn push_row(line: &mut Vec<u8>, values: &[f64]) {
    line.clear();
    for (k, &x) in values.iter().enumerate() {
        if k > 0 {
            line.push(b',');
        }
        push_number(line, x);
    }
    line.push(b'\n');
}

/// An error if a signal asked the process to stop, looked at every 4096 rows of a long read.
fn stop_reading_if_interrupted(path: &Path, row: usize) -> Result<(), FileError> {
    if row % 4096 == 0 && crate::safety::interrupt::interrupted() {
        return Err(FileError::new(
            path,
            "reading it was interrupted by a signal (Ctrl-C or SIGTERM)",
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it, so
/// that a reader (or an interruption) never sees half a file.
/// Neither the file nor its temporary is written through a symbolic link.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    use std::io::Write;
    refuse_link(path).map_err(|e| FileError::new(path, e))?;
    let tmp = temporary_beside(path);
    let mut file = create_temporary(&tmp).map_err(|e| FileError::new(&tmp, e))?;
    file.write_all(bytes)
        .and_then(|()| file.flush())
        .map_err(|e| FileError::new(&tmp, e))?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| FileError::new(path, e))
}

/// An error if `path` is a symbolic link: mobman writes no file through a link (a link planted
/// in an output folder could point anywhere).
pub fn refuse_link(path: &Path) -> std::io::Result<()> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(std::io::Error::other(
            "it is a symbolic link, and mobman writes no file through a link: remove the link \
             or give another output folder",
        ));
    }
    Ok(())
}

/// Opens `path` for writing (created, or emptied), never through a symbolic link: on Unix the
/// open itself refuses a link (`O_NOFOLLOW`), so no link made in between is followed either.
pub fn create_file(path: &Path) -> std::io::Result<std::fs::File> {
    refuse_link(path)?;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    options.open(path)
}

/// Creates the temporary file `tmp` (a name of mobman's, beside its output): a stale one of an
/// interrupted run is removed first (a link by that name is removed as a link, its target
/// untouched), and the new one is created exclusively, so that it is a new regular file.
pub fn create_temporary(tmp: &Path) -> std::io::Result<std::fs::File> {
    if std::fs::symlink_metadata(tmp).is_ok_and(|m| !m.is_dir()) {
        std::fs::remove_file(tmp)?;
    }
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
}

/// A temporary file of mobman's that is removed when dropped unless [`TemporaryFile::keep`]
/// renamed it to its output: an error or an interruption leaves no `.name.tmp.ext` behind.
#[derive(Debug)]
pub struct TemporaryFile {
    path: std::path::PathBuf,
    kept: bool,
}

impl TemporaryFile {
    /// The temporary of `out` ([`temporary_beside`]), created new ([`create_temporary`]), and
    /// its open file.
    pub fn beside(out: &Path) -> Result<(Self, std::fs::File), FileError> {
        let path = temporary_beside(out);
        let file = create_temporary(&path).map_err(|e| FileError::new(&path, e))?;
        Ok((Self { path, kept: false }, file))
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames it over `out` (never through a link at `out`).
    pub fn keep(mut self, out: &Path) -> Result<(), FileError> {
        refuse_link(out).map_err(|e| FileError::new(out, e))?;
        std::fs::rename(&self.path, out).map_err(|e| FileError::new(out, e))?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for TemporaryFile {
    fn drop(&mut self) {
        if !self.kept {
            let _ = std::fs::remove_file(&self.path);
        }
    }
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

#[cfg(test)]
mod number_tests {
    use super::push_number;

    fn check(x: f64) {
        let mut out = Vec::new();
        push_number(&mut out, x);
        let text = String::from_utf8(out).unwrap();
        let back: f64 = text.parse().unwrap();
        assert!(
            back.to_bits() == x.to_bits() || (x.is_nan() && back.is_nan()),
            "{x:e} ({:#x}) written as {text}",
            x.to_bits()
        );
        // Never longer than Rust's own shortest digits (plus the exponent's few characters).
        assert!(text.len() <= format!("{x:e}").len() + 2, "{text} vs {x:e}");
    }

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            1.5e-300,
            5e-324,
            1e21,
            1.7976931348623157e308,
            123456.789,
            0.3,
            9007199254740993.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            check(x);
        }
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..500_000 {
            check(f64::from_bits(next()));
            let magnitude = 10f64.powi((next() % 40) as i32 - 20);
            check(magnitude * ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5));
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// A log read back from any CSV of careless names and cells: refused, or a log whose
        /// names are distinct, whose rows have one value per column and whose time runs
        /// forward; decimated, its rows are a subset of the whole read with the first and last.
        #[test]
        fn any_log_read_back_is_checked_and_decimates_to_a_subset(
            header in proptest::collection::vec(0usize..5, 1..6),
            cells in proptest::collection::vec(proptest::collection::vec(0usize..7, 1..6), 0..30),
            max_rows in 1usize..8,
        ) {
            let names = ["t", "x", "y", "t", "tau_a"];
            let values = ["0", "1", "2", "-1", "NaN", "inf", "abc"];
            let mut text = header.iter().map(|&i| names[i]).collect::<Vec<_>>().join(",");
            text.push('\n');
            for (k, row) in cells.iter().enumerate() {
                // Mostly increasing times, so that some logs are accepted.
                let mut cells: Vec<String> = row.iter().map(|&i| values[i].to_string()).collect();
                if k % 3 != 0 {
                    cells[0] = k.to_string();
                }
                text += &cells.join(",");
                text.push('\n');
            }
            let dir = tempfile::tempdir().unwrap();
            let file = dir.path().join("log.csv");
            std::fs::write(&file, &text).unwrap();
            let whole = super::Log::read_csv(&file);
            let decimated = super::Log::read_csv_decimated(&file, max_rows);
            proptest::prop_assert_eq!(whole.is_ok(), decimated.is_ok());
            if let (Ok(whole), Ok(decimated)) = (whole, decimated) {
                let names: std::collections::BTreeSet<&String> = whole.columns.iter().collect();
                proptest::prop_assert_eq!(names.len(), whole.columns.len());
                proptest::prop_assert!(whole.rows.iter().all(|r| r.len() == whole.columns.len()));
                if let Some(t) = whole.columns.iter().position(|c| c == "t") {
                    proptest::prop_assert!(whole.rows.windows(2).all(|w| w[0][t] <= w[1][t]));
                }
                // Compared bit for bit (a NaN cell equals itself).
                let bits = |log: &super::Log| -> Vec<Vec<u64>> {
                    log.rows.iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect()
                };
                let (all, kept) = (bits(&whole), bits(&decimated));
                proptest::prop_assert!(kept.len() <= max_rows.max(2) + 1);
                proptest::prop_assert!(kept.iter().all(|r| all.contains(r)));
                proptest::prop_assert_eq!(kept.first(), all.first());
                proptest::prop_assert_eq!(kept.last(), all.last());
                proptest::prop_assert_eq!(&kept, &bits(&whole.decimated(max_rows)));
            }
        }
    }
}
