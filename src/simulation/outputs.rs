//! The files of a run folder, each written atomically (a temporary file, then renamed): `log.csv` (one row per control step), `signals.json` (what each
//! column is: its unit and kind) and `summary.json` (the metrics).

use super::RunOutcome;
use crate::log::{Log, Schema};
use std::path::Path;

/// Writes `log.csv`, `signals.json` and `summary.json` into `dir` (created if needed).
pub fn write_outputs(outcome: &RunOutcome, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create the output folder: {e}", dir.display()))?;
    let log_path = dir.join("log.csv");
    match &outcome.log_file {
        // Streamed: already there, or copied from where it was streamed.
        Some(file) if *file == log_path => {}
        Some(file) => {
            std::fs::copy(file, &log_path).map_err(|e| format!("{}: {e}", log_path.display()))?;
        }
        None => outcome
            .log
            .write_csv(&log_path)
            .map_err(|e| format!("{}: {e}", log_path.display()))?,
    }
    outcome.schema.write_json(&dir.join("signals.json"))?;
    let summary_path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&outcome.summary).map_err(|e| e.to_string())?;
    crate::log::write_atomic(&summary_path, (json + "\n").as_bytes())
}

/// Reads a run folder's log, schema and summary (as JSON).
pub fn read_run(dir: &Path) -> Result<(Log, Schema, serde_json::Value), String> {
    let log = Log::read_csv(&dir.join("log.csv"))?;
    let schema = Schema::read_json(&dir.join("signals.json"))?;
    if schema.names() != log.columns {
        return Err(format!(
            "{}: signals.json does not describe the columns of log.csv; rerun the scenario",
            dir.display()
        ));
    }
    let summary_path = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary_path)
        .map_err(|e| format!("{}: {e}", summary_path.display()))?;
    let summary =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", summary_path.display()))?;
    Ok((log, schema, summary))
}
