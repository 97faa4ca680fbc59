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
//!
//! **`$(find NAME)`** is resolved as mobman resolves `package://NAME` (`mesh::package_folders`:
//! `--package-path`, the folders above the file, the packages beside the outermost of them,
//! `ROS_PACKAGE_PATH`). The registry's xacro asks ROS's `ament_index_python` for it, which is
//! not on the registry; where ROS's is not installed, mobman puts a stand-in module of that name
//! last on xacro's `PYTHONPATH` (a temporary folder, removed after) that answers from the
//! packages mobman found.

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

/// The stand-in for ROS's `ament_index_python` (module documentation).
const AMENT_INDEX_STAND_IN: &str = r#"# ament_index_python's get_package_share_directory for xacro's $(find NAME), written by
# mobman: the packages it found (as it resolves package://NAME), by name, in the environment
# variable MOBMAN_XACRO_PACKAGES (JSON). Used only where ROS's own module is not installed.
import json
import os


class PackageNotFoundError(KeyError):
    pass


def get_package_share_directory(package_name, print_warning=True):
    found = json.loads(os.environ.get("MOBMAN_XACRO_PACKAGES", "{}"))
    if package_name not in found:
        raise PackageNotFoundError(
            "package '%s' was not found by mobman (it searched the folders above the file, the "
            "packages beside them, --package-path and ROS_PACKAGE_PATH); give its folder with "
            "--package-path" % package_name
        )
    return found[package_name]
"#;

/// A temporary folder holding the stand-in module, and the `PYTHONPATH` that puts it last.
fn ament_index_stand_in() -> std::io::Result<(tempfile::TempDir, std::ffi::OsString)> {
    let dir = tempfile::Builder::new().prefix("mobman-xacro.").tempdir()?;
    let module = dir.path().join("ament_index_python");
    std::fs::create_dir(&module)?;
    std::fs::write(module.join("packages.py"), AMENT_INDEX_STAND_IN)?;
    std::fs::write(
        module.join("__init__.py"),
        "from .packages import PackageNotFoundError, get_package_share_directory\n",
    )?;
    let mut paths: Vec<std::path::PathBuf> = std::env::var_os("PYTHONPATH")
        .map(|v| std::env::split_paths(&v).collect())
        .unwrap_or_default();
    paths.push(dir.path().to_path_buf());
    let joined = std::env::join_paths(paths).map_err(std::io::Error::other)?;
    Ok((dir, joined))
}

/// The URDF that `xacro` makes of the file at `path` with the arguments `args`
/// (`name:=value` each), `$(find NAME)` resolved as `package://NAME` is with `packages`.
pub fn expand(
    path: &Path,
    args: &[String],
    packages: &super::mesh::PackagePaths,
) -> Result<String, DescriptionError> {
    let file = path.display().to_string();
    if let Some(bad) = args.iter().find(|a| !a.contains(":=")) {
        return Err(DescriptionError::XacroFailed {
            file,
            message: format!("the xacro argument '{bad}' is not name:=value"),
        });
    }
    warn_once(path);
    let program = program();
    // Absolute: xacro takes a relative include as relative to the including file.
    let folder = std::path::absolute(path.parent().unwrap_or(Path::new(".")))
        .unwrap_or_else(|_| path.parent().unwrap_or(Path::new(".")).to_path_buf());
    let found: serde_json::Map<String, serde_json::Value> =
        super::mesh::package_folders(&folder, packages)
            .into_iter()
            .map(|(name, dir)| (name, dir.display().to_string().into()))
            .collect();
    let stand_in = ament_index_stand_in().map_err(|e| DescriptionError::XacroFailed {
        file: file.clone(),
        message: format!("cannot write the stand-in for ament_index_python: {e}"),
    })?;
    // The arguments first, then `--`: a file named like an option (`-o.urdf.xacro`) is a file.
    let output = std::process::Command::new(&program)
        .args(args)
        .arg("--")
        .arg(path)
        .env("PYTHONPATH", &stand_in.1)
        .env(
            "MOBMAN_XACRO_PACKAGES",
            serde_json::Value::Object(found).to_string(),
        )
        .stdin(std::process::Stdio::null())
        .output();
    drop(stand_in);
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
