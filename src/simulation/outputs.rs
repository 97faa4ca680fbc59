//! The files of a run folder, each written atomically (a temporary file, then renamed): `log.csv` (one row per control step), `signals.json` (what each
//! column is: its unit and kind) and `summary.json` (the metrics).

use super::RunOutcome;
use crate::log::FileError;
use std::path::Path;

/// Writes `log.csv`, `signals.json` and `summary.json` into `dir` (created if needed).
pub fn write_outputs(outcome: &RunOutcome, dir: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FileError::new(dir, format!("cannot create the output folder: {e}")))?;
    let log_path = dir.join("log.csv");
    match &outcome.log_file {
        // Streamed: already there, or copied from where it was streamed.
        Some(file) if *file == log_path => {}
        Some(file) => {
            std::fs::copy(file, &log_path).map_err(|e| FileError::new(&log_path, e))?;
        }
        None => outcome
            .log
            .write_csv(&log_path)
            .map_err(|e| FileError::new(&log_path, e))?,
    }
    outcome.schema.write_json(&dir.join("signals.json"))?;
    let summary_path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&outcome.summary)
        .map_err(|e| FileError::new(&summary_path, e))?;
    crate::log::write_atomic(&summary_path, (json + "\n").as_bytes())
}
