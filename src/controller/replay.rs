//! Open-loop replay of a recorded torque history (`tau_<joint>` columns of a log), held over
//! each control period: the same inputs on any plant, for comparing plants without feedback.
//! A joint whose drivetrain takes rates or positions (a scenario's `[actuators]`) replays its
//! recorded commands instead (`command_<joint>`), through the same drivetrain.

use super::{ControlError, Controller};
use crate::log::FileError;
use crate::sensing::Sensed;
use crate::trajectory::Desired;
use nalgebra::DVector;

/// Plays back torques recorded at a fixed control period.
pub struct Replay {
    times: Vec<f64>,
    torques: Vec<DVector<f64>>,
    /// The interface of each replayed column (effort: a torque).
    interfaces: Vec<crate::drivetrain::CommandInterface>,
}

impl Replay {
    /// From log rows: times and torques in the plant's reduced order (names must match).
    pub fn from_log(
        log: &crate::log::Log,
        reduced_names: &[String],
        file: &str,
    ) -> Result<Self, FileError> {
        let efforts = vec![crate::drivetrain::CommandInterface::Effort; reduced_names.len()];
        Self::from_log_with(log, reduced_names, &efforts, file)
    }

    /// From log rows, each reduced coordinate's column in its `interfaces` entry: `tau_<joint>`
    /// for an effort, else the recorded command `command_<joint>`.
    pub fn from_log_with(
        log: &crate::log::Log,
        reduced_names: &[String],
        interfaces: &[crate::drivetrain::CommandInterface],
        file: &str,
    ) -> Result<Self, FileError> {
        let missing = |reason: String| FileError {
            path: file.to_string(),
            reason,
        };
        let t = log
            .column("t")
            .ok_or_else(|| missing("the log has no column 't'".into()))?;
        let mut columns = Vec::new();
        for (j, name) in reduced_names.iter().enumerate() {
            let interface = interfaces
                .get(j)
                .copied()
                .unwrap_or(crate::drivetrain::CommandInterface::Effort);
            let column = match interface {
                crate::drivetrain::CommandInterface::Effort => format!("tau_{name}"),
                other => {
                    let column = format!("command_{name}");
                    if log.column_index(&column).is_none() {
                        return Err(missing(format!(
                            "the log has no column '{column}': joint {name}'s drivetrain takes \
                             {} commands; replay a log of a run with the same [actuators]",
                            other.name()
                        )));
                    }
                    column
                }
            };
            let c = log.column(&column).ok_or_else(|| {
                missing(format!(
                    "the log has no column '{column}'; replay a log of the same robot"
                ))
            })?;
            columns.push(c);
        }
        let torques = (0..t.len())
            .map(|i| DVector::from_iterator(columns.len(), columns.iter().map(|c| c[i])))
            .collect();
        Ok(Self {
            times: t,
            torques,
            interfaces: interfaces.to_vec(),
        })
    }
}

impl Controller for Replay {
    fn tracks(&self) -> crate::log::Tracking {
        crate::log::Tracking::Nothing
    }

    fn command_interface(&self, j: usize) -> crate::drivetrain::CommandInterface {
        self.interfaces
            .get(j)
            .copied()
            .unwrap_or(crate::drivetrain::CommandInterface::Effort)
    }

    fn control_into(
        &mut self,
        sensed: &Sensed,
        _desired: &Desired,
        _period: f64,
        torques: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        // The last recorded row at or before the current time (zero-order hold).
        let i = self
            .times
            .partition_point(|&t| t <= sensed.time + 1e-9)
            .saturating_sub(1);
        let row = self
            .torques
            .get(i)
            .ok_or_else(|| ControlError::Unsuitable {
                reason: "the replayed log has no torques".to_string(),
            })?;
        torques.copy_from(row);
        Ok(())
    }
}
