//! Interruption by a signal (Ctrl-C, SIGTERM, SIGHUP). The command line installs the handler;
//! the simulation loop and sweeps look at the flag between steps and stop cleanly, keeping
//! what they have written.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler that sets the flag (once; later calls do nothing). Without it a signal
/// ends the process as usual.
pub fn install_handler() -> Result<(), String> {
    static INSTALLED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst))
                .map_err(|e| format!("cannot install the signal handler: {e}"))
        })
        .clone()
}

/// Whether a signal asked the process to stop.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Sets the flag as a signal would (for tests and embedding programs).
pub fn request_stop() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// The failure text of a run stopped by a signal at time `t`.
pub fn interrupted_at(t: f64) -> String {
    format!("interrupted at t = {t:.4} s by a signal (Ctrl-C or SIGTERM); the log so far is kept")
}
