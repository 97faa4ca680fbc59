//! Scenarios and the simulation loop (the only code that knows both a plant and a controller),
//! with the run's summary metrics and its output files.
//!
//! - [`scenario`]: scenario files (TOML) and what they build: plants, controllers, runs, replays.
//! - [`run()`]: the loop; [`config`]: its [`RunConfig`]; [`step`]: the stages of one control step, which
//!   the loop and Python's `Simulation` both run.
//! - [`timing`]: the plant step, the plant steps per control period and the control period,
//!   derived once ([`Timing`]).
//! - [`summary`]: `summary.json` from a log and its schema.
//! - [`outputs`]: the files of a run folder; [`record`]: a run folder read back as types.
//! - [`overrides`]: scenario keys set from outside the file (`--set`, Python's overrides).
//! - [`failure`]: why a run stopped early, typed ([`RunFailure`]).
//! - [`monitor`]: whether the plant's model still holds (tip-over, wheel lift-off, joint
//!   limits, ground contact) and the stability signals.
//! - [`interrupt`]: stopping cleanly on Ctrl-C or SIGTERM.
//! - [`open_loop`]: constant torques on the analytic plant and the energy balance.

pub mod batch;
pub mod config;
pub mod failure;
pub mod interrupt;
pub mod manifest;
pub mod monitor;
pub mod open_loop;
pub mod outputs;
pub mod overrides;
pub mod record;
mod recorder;
pub mod run;
pub mod scenario;
pub mod step;
pub mod stepper;
pub mod summary;
pub mod timing;

pub use crate::log::Log;
pub use config::{coordinate_roles, effort_limits, DivergenceBounds, RunConfig, TorqueLimits};
pub use failure::{FailureKind, LiftEvidence, RunFailure, TipEvidence};
pub use manifest::{Manifest, ScenarioOrigin};
pub use monitor::{MonitorConfig, OnModelViolation};
pub use outputs::write_outputs;
pub use overrides::{Override, OverrideError};
pub use record::{RecordError, RunRecord};
pub use recorder::RunOutcome;
pub use run::{run, task_point};
pub use scenario::{Deprecation, ParseError, Scenario, ScenarioError, ScenarioFile};
pub use step::{diverged_state, torque_failure, Actuation, ControlStep};
pub use summary::{contact_settle_time, StabilitySummary, Summary, WheelSlipSummary};
pub use timing::{Timing, TimingError};
