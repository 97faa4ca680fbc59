//! `.xacro` files, expanded by the `xacro` tool (the registry's Python package `xacro`, or
//! ROS's) before they are read as URDF: `xacro FILE name:=value …`, its output parsed in
//! memory (nothing is written beside the file). `MOBMAN_XACRO` names another program.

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
    let program = program();
    let output = std::process::Command::new(&program)
        .arg(path)
        .args(args)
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
        let message = stderr
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("no message")
            .trim()
            .to_string();
        return Err(DescriptionError::XacroFailed {
            file,
            message: format!("{program} failed ({}): {message}", output.status),
        });
    }
    String::from_utf8(output.stdout).map_err(|_| DescriptionError::XacroFailed {
        file,
        message: format!("{program} wrote something that is not UTF-8 text"),
    })
}
