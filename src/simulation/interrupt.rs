//! Interruption by a signal (Ctrl-C, SIGTERM, SIGHUP). The command line installs the handler;
//! the simulation loop and sweeps look at the flag between steps and stop cleanly, keeping
//! what they have written.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the handler that sets the flag (once; later calls do nothing). Without it a signal
/// ends the process as usual.
pub fn install_handler() -> Result<(), String> {
    static INSTALLED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst))
                .map_err(|e| format!("cannot install the signal handler: {e}"))
        })
        .clone()
}

/// Whether a signal asked the process to stop.
pub fn interrupted() -> bool {
    STOP.load(Ordering::SeqCst)
}
