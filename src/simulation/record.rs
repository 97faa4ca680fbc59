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
}

impl RunRecord {
    /// Reads a run folder: `log.csv`, `signals.json` and `summary.json`.
    pub fn read(dir: &Path) -> Result<Self, RecordError> {
        let log = Log::read_csv(&dir.join("log.csv"))?;
        let schema = Schema::read_json(&dir.join("signals.json"))?;
        if schema.names() != log.columns {
            return Err(RecordError::Mismatch {
                dir: dir.display().to_string(),
            });
        }
        let summary_path = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&summary_path).map_err(|e| FileError::new(&summary_path, e))?;
        let summary: Summary =
            serde_json::from_str(&text).map_err(|e| FileError::new(&summary_path, e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            log,
            schema,
            summary,
        })
    }

    /// The record of a run just made, whose outputs are in `dir`: from memory, except a log
    /// that was streamed to disk, which is read back.
    pub fn of(outcome: &RunOutcome, dir: &Path) -> Result<Self, RecordError> {
        let log = match &outcome.log_file {
            Some(file) => Log::read_csv(file)?,
            None => outcome.log.clone(),
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            log,
            schema: outcome.schema.clone(),
            summary: outcome.summary.clone(),
        })
    }

    /// The robot as the run loaded it (its URDF with the roles named for it).
    pub fn description(&self) -> Result<Description, RecordError> {
        let dir = self.dir.display().to_string();
        let robot = self
            .summary
            .robot
            .as_ref()
            .ok_or_else(|| RecordError::NoRobot { dir: dir.clone() })?;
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
