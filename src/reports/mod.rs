//! Reports on a robot that the command line prints and Python returns, computed here once:
//! what loading found ([`InspectReport`], `mobman inspect`), the frames and Jacobians at a
//! configuration ([`PoseReport`], `mobman pose`) and the dynamics at a state ([`evaluate`],
//! `mobman dynamics`).

pub mod dynamics;
pub mod inspect;
pub mod pose;

pub use dynamics::{evaluate, DynamicsReport, Rates};
pub use inspect::InspectReport;
pub use pose::{FramePose, PoseReport};
