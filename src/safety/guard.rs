//! A panic inside a dependency, caught where mobman calls it and turned into an error.
//!
//! mobman's own code does not panic on input; some of the crates it calls do on hostile files
//! (the mesh reader's `assert!`s and `todo!()`s on odd COLLADA files). [`catch`] runs such a call
//! and returns its panic as an `Err` with the panic's message. The process's panic hook is
//! wrapped once so that a panic caught here prints nothing (the error says it instead); every
//! other panic still reaches the hook as before. An allocation failure is an abort, not a panic,
//! and cannot be caught: sizes are checked before such calls (see `description::mesh`).

use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};

thread_local! {
    /// Whether this thread is inside [`catch`] (its panics are reported by the error).
    static CATCHING: Cell<bool> = const { Cell::new(false) };
}

/// Wraps the process's panic hook, once, so that it stays silent inside [`catch`].
fn install_quiet_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CATCHING.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

/// A panic caught by [`catch`]: its message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct Panic {
    /// The panic's message.
    pub message: String,
}

/// Runs `f`; a panic in it is returned as `Err(Panic)` with its message.
///
/// ```
/// use mobman::safety::guard::catch;
/// assert_eq!(catch(|| 2 + 2), Ok(4));
/// let e = catch(|| -> u32 { panic!("index out of bounds") }).unwrap_err();
/// assert!(e.message.contains("index out of bounds"));
/// ```
pub fn catch<T>(f: impl FnOnce() -> T) -> Result<T, Panic> {
    install_quiet_hook();
    let outer = CATCHING.with(|c| c.replace(true));
    let result = catch_unwind(AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(outer));
    result
        .map_err(|payload| {
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string())
        })
        .map_err(|message| Panic { message })
}
