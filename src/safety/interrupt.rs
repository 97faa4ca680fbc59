//! Interruption by a signal (Ctrl-C, SIGTERM, SIGHUP). The command line installs the handler;
//! the simulation loop and sweeps look at the flag between steps and stop cleanly, keeping
//! what they have written.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the handler that sets the flag (once; later calls do nothing). Without it a signal
/// ends the process as usual.
pub fn install_handler() -> Result<(), HandlerError> {
    static INSTALLED: std::sync::OnceLock<Result<(), HandlerError>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst)).map_err(|e| HandlerError {
                reason: e.to_string(),
            })
        })
        .clone()
}

/// The signal handler could not be installed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot install the signal handler: {reason}")]
pub struct HandlerError {
    /// The system's message.
    pub reason: String,
}

/// Whether a signal asked the process to stop.
pub fn interrupted() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Asks every running loop and sweep to stop at its next step, as a signal does (for a host
/// that watches for signals itself: the Python package on Ctrl-C).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// Forgets a stop request, so that the next run goes on (a host that keeps running after an
/// interruption; the command line ends instead). The flag is the process's: a request stops every
/// run under way (tested from Python, `python/tests/test_run.py`, in a process of its own; a unit
/// test here would stop the runs of the tests beside it).
pub fn clear() {
    STOP.store(false, Ordering::SeqCst);
}
