//! Interruption by a signal: the flag lives in [`crate::safety::interrupt`] (a low layer, so that
//! the log readers below the simulation can look at it too); this path keeps the name the
//! simulation loop, the command line and the Python package have always used.

pub use crate::safety::interrupt::{clear, install_handler, interrupted, request_stop};
