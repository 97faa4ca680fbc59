//! The files of a run folder, each written atomically (a temporary file, then renamed): `log.csv` (one row per control step), `signals.json` (what each
//! column is: its unit and kind), `summary.json` (the metrics), and the robot as the run loaded
//! it: `robot.urdf` (its URDF text, a `.xacro` expanded) and `robot.json` (its merged roles and
//! the file each mesh resolved to). Readers of the folder load the robot from those two, so a
//! folder received from someone else never makes mobman run xacro (which evaluates Python).
//! A run over a heightfield also writes the grid it drove on, `heightfield.csv` (a generated
//! ground cannot be read back from anywhere else: the second engines' yardstick reads it).

use super::RunOutcome;
use crate::log::FileError;
use std::path::Path;

/// The run folder's copy of the robot's URDF text.
pub const ROBOT_URDF: &str = "robot.urdf";
/// The run folder's record of the robot's roles and mesh files.
pub const ROBOT_JSON: &str = "robot.json";
/// The run folder's copy of the heightfield the run drove on.
pub const HEIGHTFIELD_CSV: &str = "heightfield.csv";

/// Writes `log.csv`, `signals.json`, `summary.json`, (where the run knows its robot)
/// `robot.urdf` and `robot.json`, and (over a heightfield) `heightfield.csv` into `dir`
/// (created if needed).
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
    crate::log::write_atomic(&summary_path, (json + "\n").as_bytes())?;
    if let Some(provenance) = outcome.provenance.as_deref().filter(|p| !p.urdf.is_empty()) {
        write_robot(provenance, dir)?;
    }
    if let Some(grid) = outcome.terrain.as_deref().and_then(|t| t.grid.as_ref()) {
        crate::log::write_atomic(&dir.join(HEIGHTFIELD_CSV), grid.to_csv().as_bytes())?;
    }
    Ok(())
}

/// Writes `robot.urdf` and `robot.json` of `provenance` into `dir`.
pub fn write_robot(
    provenance: &crate::description::Provenance,
    dir: &Path,
) -> Result<(), FileError> {
    let json_path = dir.join(ROBOT_JSON);
    let json =
        serde_json::to_string_pretty(provenance).map_err(|e| FileError::new(&json_path, e))?;
    crate::log::write_atomic(&dir.join(ROBOT_URDF), provenance.urdf.as_bytes())?;
    crate::log::write_atomic(&json_path, (json + "\n").as_bytes())
}
