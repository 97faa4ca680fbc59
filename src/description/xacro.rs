//! `.xacro` files, expanded by the `xacro` tool (the registry's Python package `xacro`, or
//! ROS's) before they are read as URDF: `xacro name:=value … -- FILE`, its output parsed in
//! memory (nothing is written beside the file). `MOBMAN_XACRO` names another program.
//!
//! **A `.xacro` is a program.** xacro evaluates the Python expressions of `${…}` in the file
//! (its name filter is bypassed easily), so expanding a file runs whatever it says, with your
//! rights. mobman expands a `.xacro` only when you name it (a URDF argument, a scenario's
//! `[robot] urdf`), says so on stderr once per file, and keeps the expanded URDF in every run
//! folder (`robot.urdf`), so that reading a folder back (`view`, `animate`, `plot`, `compare`,
//! Python's `Run`) never runs xacro. Expand only files you trust.

use super::DescriptionError;
use std::path::Path;

/// The program run: `MOBMAN_XACRO`, else `xacro` on the `PATH`.
pub fn program() -> String {
    std::env::var("MOBMAN_XACRO").unwrap_or_else(|_| "xacro".to_string())
}

/// Whether the program of [`program`] can be run here.
pub fn installed() -> bool {
    std::process::Command::new(program())
        .arg("--help")
        .output()
        .is_ok()
}

/// The URDF that `xacro` makes of the file at `path` with the arguments `args`
/// (`name:=value` each).
pub fn expand(path: &Path, args: &[String]) -> Result<String, DescriptionError> {
    let file = path.display().to_string();
    if let Some(bad) = args.iter().find(|a| !a.contains(":=")) {
        return Err(DescriptionError::XacroFailed {
            file,
            message: format!("the xacro argument '{bad}' is not name:=value"),
        });
    }
    warn_once(path);
    let program = program();
    // The arguments first, then `--`: a file named like an option (`-o.urdf.xacro`) is a file.
    let output = std::process::Command::new(&program)
        .args(args)
        .arg("--")
        .arg(path)
        .stdin(std::process::Stdio::null())
        .output();
    let output = match output {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(DescriptionError::XacroMissing { file, program });
        }
        Err(e) => {
            return Err(DescriptionError::XacroFailed {
                file,
                message: format!("cannot run {program}: {e}"),
            })
        }
    };
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let message = stderr.trim();
        let message = if message.is_empty() {
            "no message"
        } else {
            message
        };
        return Err(DescriptionError::XacroFailed {
            file,
            message: format!("{program} failed ({}); it said:\n{message}", output.status),
        });
    }
    String::from_utf8(output.stdout).map_err(|_| DescriptionError::XacroFailed {
        file,
        message: format!("{program} wrote something that is not UTF-8 text"),
    })
}

/// Says on stderr, once per file and process, that expanding `path` runs the Python in it.
fn warn_once(path: &Path) {
    static WARNED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());
    let Ok(mut warned) = WARNED.lock() else {
        return;
    };
    if warned.iter().any(|p| p == path) {
        return;
    }
    warned.push(path.to_path_buf());
    eprintln!(
        "note: expanding {} with xacro, which evaluates the Python expressions in the file: \
         expand only files you trust (the run folder keeps the expanded robot.urdf)",
        path.display()
    );
}
