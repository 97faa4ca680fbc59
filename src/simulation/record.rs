//! A run folder read back as types: [`RunRecord`] (its log, its schema, its summary, and the
//! robot as the run loaded it). Figures, animations and comparisons take a record, whether it
//! was just run (in memory, [`RunRecord::of`]) or read from disk ([`RunRecord::read`]).

use super::{RunOutcome, Summary};
use crate::description::{Description, DescriptionError};
use crate::log::{FileError, Log, Schema};
use std::path::{Path, PathBuf};

/// Why a run folder cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A file of the folder is missing or unreadable.
    #[error("{0} (every run folder has log.csv, signals.json and summary.json; rerun the scenario with this version of mobman)")]
    File(#[from] FileError),
    /// `signals.json` does not describe `log.csv`.
    #[error("{dir}: signals.json does not describe the columns of log.csv; rerun the scenario")]
    Mismatch {
        /// The folder.
        dir: String,
    },
    /// The summary names no robot to load.
    #[error("{dir}: the summary names no robot (a replay or an older run); rerun the scenario with this version of mobman")]
    NoRobot {
        /// The folder.
        dir: String,
    },
    /// The folder keeps no robot of its own and its summary names a `.xacro`: expanding it
    /// would run the Python in that file, which a folder read back never does.
    #[error(
        "{dir}: the run keeps no robot.urdf and its summary names the xacro file {urdf}; \
         mobman does not expand a .xacro named by a folder it reads back (xacro evaluates the \
         Python in the file). Rerun the scenario with this version of mobman, which keeps the \
         expanded robot in the folder"
    )]
    UntrustedXacro {
        /// The folder.
        dir: String,
        /// The `.xacro` file named.
        urdf: String,
    },
    /// The robot the summary names does not load any more.
    #[error("{dir}: the run's robot: {source}")]
    Robot {
        /// The folder.
        dir: String,
        /// Why.
        source: DescriptionError,
    },
}

/// A run: its log, what each column is, its summary, and the folder it lives in.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// The run folder.
    pub dir: PathBuf,
    /// The log.
    pub log: Log,
    /// What each column of the log is.
    pub schema: Schema,
    /// The summary (`summary.json`).
    pub summary: Summary,
    /// The robot as the run loaded it (`robot.urdf` and `robot.json`), where the folder has it.
    pub provenance: Option<std::sync::Arc<crate::description::Provenance>>,
}

/// The robot a run folder keeps (`robot.urdf` and `robot.json`), if it has both.
fn read_provenance(
    dir: &Path,
) -> Result<Option<std::sync::Arc<crate::description::Provenance>>, RecordError> {
    use super::outputs::{ROBOT_JSON, ROBOT_URDF};
    let (urdf_path, json_path) = (dir.join(ROBOT_URDF), dir.join(ROBOT_JSON));
    if !(urdf_path.is_file() && json_path.is_file()) {
        return Ok(None);
    }
    let text = crate::safety::files::read_input(&json_path, "a run's robot.json")
        .map_err(|e| FileError::new(&json_path, e))?;
    let mut provenance: crate::description::Provenance =
        serde_json::from_str(&text).map_err(|e| FileError::new(&json_path, e))?;
    provenance.urdf = crate::safety::files::read_input(&urdf_path, "a run's robot.urdf")
        .map_err(|e| FileError::new(&urdf_path, e))?
        .into();
    Ok(Some(std::sync::Arc::new(provenance)))
}

impl RunRecord {
    /// Reads a run folder: `log.csv`, `signals.json`, `summary.json` and, where it has them,
    /// `robot.urdf` and `robot.json`.
    pub fn read(dir: &Path) -> Result<Self, RecordError> {
        Self::read_decimated(dir, usize::MAX)
    }

    /// [`RunRecord::read`] keeping at most `max_rows` rows of the log, evenly spaced with the
    /// first and the last (what a figure or a page draws of a long run), read as a stream.
    pub fn read_decimated(dir: &Path, max_rows: usize) -> Result<Self, RecordError> {
        // A command that reads a folder back stops on a signal while it reads.
        // `log.csv`, or where a folder keeps only its columnar log, `log.parquet`.
        let csv = dir.join("log.csv");
        let parquet = dir.join(crate::log::parquet::LOG_PARQUET);
        let log = if !csv.exists() && parquet.exists() {
            Log::read_parquet(&parquet, max_rows)?
        } else {
            Log::read_csv_with(&csv, max_rows, true)?
        };
        let schema = Schema::read_json(&dir.join("signals.json"))?;
        if schema.names() != log.columns {
            return Err(RecordError::Mismatch {
                dir: dir.display().to_string(),
            });
        }
        let summary_path = dir.join("summary.json");
        let text = crate::safety::files::read_input(&summary_path, "a run's summary.json")
            .map_err(|e| FileError::new(&summary_path, e))?;
        let summary: Summary =
            serde_json::from_str(&text).map_err(|e| FileError::new(&summary_path, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            log,
            schema,
            summary,
            provenance: read_provenance(dir)?,
        })
    }

    /// The record of a run just made, whose outputs are in `dir`: from memory, except a log
    /// that was streamed to disk, which is read back.
    pub fn of(outcome: &RunOutcome, dir: &Path) -> Result<Self, RecordError> {
        Self::of_decimated(outcome, dir, usize::MAX)
    }

    /// [`RunRecord::of`] keeping at most `max_rows` rows of the log (what its figures draw): a
    /// streamed log is read back decimated, so memory is bounded however long the run.
    pub fn of_decimated(
        outcome: &RunOutcome,
        dir: &Path,
        max_rows: usize,
    ) -> Result<Self, RecordError> {
        let log = match &outcome.log_file {
            Some(file) => Log::read_csv_decimated(file, max_rows)?,
            None => outcome.log.decimated(max_rows),
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            log,
            schema: outcome.schema.clone(),
            summary: outcome.summary.clone(),
            provenance: outcome.provenance.clone(),
        })
    }

    /// The robot as the run loaded it: from the folder's `robot.urdf` and `robot.json` where it
    /// has them (nothing is expanded or searched again); else, for a folder of an earlier version,
    /// from the URDF its summary names, unless that is a `.xacro`, which is refused.
    pub fn description(&self) -> Result<Description, RecordError> {
        let dir = self.dir.display().to_string();
        if let Some(provenance) = self.provenance.as_deref().filter(|p| !p.urdf.is_empty()) {
            let source = self
                .dir
                .join(super::outputs::ROBOT_URDF)
                .display()
                .to_string();
            return Description::from_provenance(provenance, &source)
                .map_err(|source| RecordError::Robot { dir, source });
        }
        let robot = self
            .summary
            .robot
            .as_ref()
            .ok_or_else(|| RecordError::NoRobot { dir: dir.clone() })?;
        if robot.urdf.to_string_lossy().ends_with(".xacro") {
            return Err(RecordError::UntrustedXacro {
                dir,
                urdf: robot.urdf.display().to_string(),
            });
        }
        robot
            .load()
            .map_err(|source| RecordError::Robot { dir, source })
    }

    /// The plant the run was on, if it is one of mobman's.
    pub fn plant(&self) -> Option<crate::plant::PlantKind> {
        self.summary.plant.parse().ok()
    }

    /// The plant and what distinguishes it (`rapier plant, μ = 0.8`), or the plant's name.
    pub fn plant_label(&self) -> &str {
        if self.summary.plant_label.is_empty() {
            &self.summary.plant
        } else {
            &self.summary.plant_label
        }
    }

    /// The title of the run's figures: `scenario (plant label)`.
    pub fn title(&self) -> String {
        format!("{} ({})", self.summary.scenario, self.plant_label())
    }
}
