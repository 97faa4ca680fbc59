//! The stated limits of the work one command may start, known before it starts (docs/cli.md
//! lists them with the flag that lifts each):
//!
//! | what | limit | lifted by |
//! |---|---|---|
//! | control steps of a run | [`MAX_CONTROL_STEPS`] (10⁹) | never: a longer run is a mistake |
//! | a run's log, estimated before the run | [`LOG_BUDGET_BYTES`] (2 GB) | `--allow-large` (`allow_large=True` in Python) |
//! | a run's log on disk | the free space of its folder | never |
//! | grid points of a sweep | [`MAX_SWEEP_POINTS`] (10⁶) | `--allow-large`, up to [`MAX_SWEEP_POINTS_ALLOWED`] (10⁸) |
//! | shards of a sweep | its grid points | never: a shard would be empty |
//! | frames of a 3D page or a GIF | [`MAX_FRAMES`] in total | never: frames are decimated to fit |
//! | triangles of a 3D page | [`MAX_PAGE_TRIANGLES`] in total | never: meshes are decimated to fit |
//! | points of a figure's curve | [`MAX_FIGURE_POINTS`] | never: rows are decimated to fit |

use std::path::Path;

/// Control steps one run may take, at most (10⁹: eleven days at 1 ms).
pub const MAX_CONTROL_STEPS: u64 = 1_000_000_000;
/// The estimated size of a run's log, bytes, beyond which the run is refused unless allowed.
pub const LOG_BUDGET_BYTES: u64 = 2_000_000_000;
/// Bytes a logged number takes at most: the shortest round-trip form of an `f64` (at most 24
/// characters, `-1.2345678901234567e-308`) and its separator.
pub const BYTES_PER_VALUE: u64 = 25;
/// Grid points of one sweep, beyond which it is refused unless allowed.
pub const MAX_SWEEP_POINTS: u64 = 1_000_000;
/// Grid points of one sweep even when allowed: the grid is held in memory (a 10⁹-point grid
/// took 7.4 GB and aborted), so more is never run.
pub const MAX_SWEEP_POINTS_ALLOWED: u64 = 100_000_000;
/// Frames of one 3D page or animated GIF, in total over every run it draws.
pub const MAX_FRAMES: usize = 3_000;
/// Triangles of one 3D page, in total over every mesh it embeds.
pub const MAX_PAGE_TRIANGLES: usize = 400_000;
/// Points of one curve of a figure.
pub const MAX_FIGURE_POINTS: usize = 20_000;

/// A limit passed: what, how much, the limit and how to proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} is {amount}, over the limit of {limit}: {remedy}")]
pub struct OverBudget {
    /// What was counted (`the log of 'ch4' on rapier, estimated`).
    pub what: String,
    /// How much, with its unit.
    pub amount: String,
    /// The limit, with its unit.
    pub limit: String,
    /// What to do: the flag that lifts it, or how to stay within it.
    pub remedy: String,
}

/// The control steps of a run of `duration` seconds at `period` seconds, or `None` when they
/// are more than [`MAX_CONTROL_STEPS`] (or the times are not positive and finite). O(1).
pub fn control_steps(duration: f64, period: f64) -> Option<u64> {
    let steps = (duration / period + 1e-9).floor();
    (duration.is_finite()
        && period.is_finite()
        && period > 0.0
        && steps >= 0.0
        && steps <= MAX_CONTROL_STEPS as f64)
        .then_some(steps as u64)
}

/// The rows a run of `steps` control steps logs with a row every `every` steps (the first
/// step, every `every`-th and the last). O(1).
///
/// ```
/// use mobman::safety::budget::logged_rows;
/// assert_eq!(logged_rows(10, 1), 11);
/// assert_eq!(logged_rows(10, 5), 3);  // 0, 5, 10
/// assert_eq!(logged_rows(10, 4), 4);  // 0, 4, 8, 10
/// assert_eq!(logged_rows(0, 7), 1);
/// ```
pub fn logged_rows(steps: u64, every: u64) -> u64 {
    let every = every.max(1);
    steps / every + 1 + u64::from(steps % every != 0)
}

/// The most a log of `rows` rows of `columns` numbers takes, bytes.
pub fn log_bytes(rows: u64, columns: usize) -> u64 {
    rows.saturating_mul(columns as u64)
        .saturating_mul(BYTES_PER_VALUE)
}

/// The bytes free for an unprivileged writer on the file system of `path` (or of its nearest
/// existing ancestor), where the system says.
pub fn available_space(path: &Path) -> Option<u64> {
    let existing = path.ancestors().find(|a| a.exists())?;
    available_space_at(existing)
}

#[cfg(unix)]
fn available_space_at(path: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let name = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
    let mut stat = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `name` is a NUL-terminated path and `stat` a buffer of the struct statvfs fills.
    let status = unsafe { libc::statvfs(name.as_ptr(), stat.as_mut_ptr()) };
    if status != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled the struct.
    let stat = unsafe { stat.assume_init() };
    // The field types differ between platforms (u32 on some 32-bit ones): cast for all.
    #[allow(clippy::unnecessary_cast)]
    Some((stat.f_bavail as u64).saturating_mul(stat.f_frsize as u64))
}

#[cfg(not(unix))]
fn available_space_at(_path: &Path) -> Option<u64> {
    None
}

/// `bytes` for a person: `1.2 GB`, `340 MB`, `12 kB`.
pub fn human_bytes(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", b / 1e3)
    }
}

/// The points of a grid whose axes have `lengths` values (an empty axis keeps one value), or
/// `None` if the product overflows. O(axes).
pub fn grid_points(lengths: &[usize]) -> Option<u64> {
    lengths
        .iter()
        .try_fold(1u64, |acc, &n| acc.checked_mul(n.max(1) as u64))
}

/// Every `stride`-th of `n` items and the last, for a total of at most `max`: the stride.
pub fn decimation_stride(n: usize, max: usize) -> usize {
    if max == 0 || n <= max {
        1
    } else {
        n.div_ceil(max.max(2) - 1).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The O(1) row count is the count of the loop's rule (the first, every `every`-th and
        /// the last step).
        #[test]
        fn logged_rows_counts_as_the_loop_logs(steps in 0u64..3000, every in 1u64..50) {
            let counted = (0..=steps).filter(|k| k % every == 0 || *k == steps).count() as u64;
            prop_assert_eq!(logged_rows(steps, every), counted);
        }

        /// Decimation keeps at most `max` items, the last among them.
        #[test]
        fn decimation_stays_within_its_limit(n in 0usize..100_000, max in 2usize..5000) {
            let stride = decimation_stride(n, max);
            let kept = (0..n).filter(|i| i % stride == 0 || *i + 1 == n).count();
            prop_assert!(kept <= max, "{} kept of {} (max {})", kept, n, max);
        }
    }

    #[test]
    fn absurd_durations_have_no_step_count() {
        assert_eq!(control_steps(1e300, 1e-3), None);
        assert_eq!(control_steps(1.0, 1e-300), None);
        assert_eq!(control_steps(f64::NAN, 1e-3), None);
        assert_eq!(control_steps(12.0, 1e-3), Some(12_000));
        assert_eq!(
            grid_points(&[1000, 1000, 1000, 1000]),
            Some(1_000_000_000_000)
        );
        assert_eq!(grid_points(&[usize::MAX, 3]), None);
    }

    #[test]
    fn the_free_space_of_a_folder_is_known() {
        let dir = std::env::temp_dir();
        assert!(available_space(&dir.join("not/yet/made")).is_some_and(|b| b > 0));
    }
}
