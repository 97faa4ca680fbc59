//! Output folders that a run owns: `mobman run` and `mobman sweep` claim their `--out` folder
//! before writing and record what they wrote in it (`.mobman-outputs.json`).
//!
//! - A folder whose outputs another scenario or sweep wrote is refused (the message names that
//!   owner) unless `--force` is given: two studies never mix rows or figures silently.
//! - Rerun by its owner (or forced), the files the last run wrote are removed first, so that no
//!   figure or GIF of an earlier run with other options is left beside the new outputs. Files
//!   mobman did not write are never touched. A resumed sweep (`--resume`) keeps its rows.
//! - When the command ends (completed, stopped early or interrupted), every file under the
//!   folder written since the claim is recorded as this run's.

use super::CliError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The record of a folder's owner and the files its last run wrote.
pub const MANIFEST: &str = ".mobman-outputs.json";

/// The command that writes a folder.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Writer {
    /// `mobman run`.
    Run,
    /// `mobman sweep`.
    Sweep,
}

impl Writer {
    /// The command's name.
    pub fn name(self) -> &'static str {
        match self {
            Writer::Run => "run",
            Writer::Sweep => "sweep",
        }
    }
}

/// The owner of a folder: what wrote it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Owner {
    /// The command.
    pub command: Writer,
    /// The scenario's or sweep's name.
    pub name: String,
    /// Its file, as an absolute path where it can be resolved.
    pub file: PathBuf,
}

impl Owner {
    /// The owner `command` of `name` from `file`.
    pub fn new(command: Writer, name: &str, file: &Path) -> Self {
        Self {
            command,
            name: name.to_string(),
            file: std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()),
        }
    }
}

#[derive(Serialize, Deserialize)]
struct Manifest {
    owner: Owner,
    /// The files of its last run, relative to the folder.
    files: Vec<PathBuf>,
}

/// A claimed output folder, to be recorded when the command ends.
pub struct Claim {
    dir: PathBuf,
    owner: Owner,
    started: SystemTime,
    /// The files of the runs before, kept (a resumed sweep).
    kept: Vec<PathBuf>,
}

/// The default output folder of a scenario or sweep named `name`: `out/<name>`, with every
/// character but letters, digits, `-`, `_` and `.` replaced by `_`.
pub fn default_folder(name: &str) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let safe = safe.trim_matches('.');
    Path::new("out").join(if safe.is_empty() { "run" } else { safe })
}

impl Claim {
    /// Claims `dir` for `owner`: refused if another owner's outputs are there (unless `force`);
    /// otherwise the files of the last run there are removed (unless `keep`).
    pub fn new(dir: &Path, owner: Owner, force: bool, keep: bool) -> Result<Self, CliError> {
        let manifest_path = dir.join(MANIFEST);
        let mut kept = Vec::new();
        // An unreadable manifest is treated as none: the files it named stay.
        let last = std::fs::read_to_string(&manifest_path)
            .ok()
            .and_then(|text| serde_json::from_str::<Manifest>(&text).ok());
        if let Some(manifest) = last {
            if manifest.owner != owner && !force {
                return Err(CliError::Argument(format!(
                    "{} holds the outputs of `mobman {}` of '{}' ({}): give another --out, or \
                     --force to replace them",
                    dir.display(),
                    manifest.owner.command.name(),
                    manifest.owner.name,
                    manifest.owner.file.display()
                )));
            }
            if keep && manifest.owner == owner {
                kept = manifest.files;
            } else {
                remove_files(dir, &manifest.files);
            }
        }
        // The claim is stamped by the file system's own clock (a file's time can lag the
        // system clock by a tick): the manifest's time is the mark.
        let file_error = |e: std::io::Error| {
            CliError::File(crate::log::FileError::new(
                &manifest_path,
                format!("cannot claim the output folder: {e}"),
            ))
        };
        std::fs::create_dir_all(dir).map_err(file_error)?;
        let manifest = Manifest {
            owner: owner.clone(),
            files: kept.clone(),
        };
        let text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
        let stamp = || {
            std::fs::write(&manifest_path, &text)?;
            std::fs::metadata(&manifest_path).and_then(|m| m.modified())
        };
        // Rewritten until the file clock has ticked past the first stamp (a few milliseconds at
        // most): a file written just before the claim is then older than the mark, and every
        // file the run writes is at least as new.
        let first = stamp().map_err(file_error)?;
        let mut started = first;
        for _ in 0..200 {
            if started > first {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
            started = stamp().map_err(file_error)?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            owner,
            started,
            kept,
        })
    }

    /// Records every file under the folder written since the claim as this run's (with `keep`,
    /// the files of the runs before too).
    pub fn record(self) -> Result<(), CliError> {
        if !self.dir.is_dir() {
            return Ok(());
        }
        let mut files = self.kept;
        collect_since(&self.dir, &self.dir, self.started, &mut files);
        files.sort();
        files.dedup();
        let manifest = Manifest {
            owner: self.owner,
            files,
        };
        let path = self.dir.join(MANIFEST);
        let text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
        std::fs::write(&path, text).map_err(|e| {
            CliError::File(crate::log::FileError::new(
                &path,
                format!("cannot record the outputs: {e}"),
            ))
        })
    }
}

/// Removes `files` (relative paths inside `dir`; others are left alone), then the subfolders
/// they were in that this leaves empty, deepest first.
fn remove_files(dir: &Path, files: &[PathBuf]) {
    let inside = |f: &Path| {
        f.components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
    };
    for file in files.iter().filter(|f| inside(f)) {
        let _ = std::fs::remove_file(dir.join(file));
    }
    let mut folders: Vec<&Path> = files
        .iter()
        .filter(|f| inside(f))
        .flat_map(|f| f.ancestors().skip(1))
        .filter(|a| !a.as_os_str().is_empty())
        .collect();
    folders.sort_by(|a, b| {
        let depth = |p: &Path| p.components().count();
        depth(b).cmp(&depth(a)).then(a.cmp(b))
    });
    folders.dedup();
    for folder in folders {
        // Fails, as it should, on a folder that still holds something.
        let _ = std::fs::remove_dir(dir.join(folder));
    }
}

/// The files under `dir` (relative to `root`) modified at or after `since`, into `out`.
fn collect_since(root: &Path, dir: &Path, since: SystemTime, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(meta) = entry.metadata() else {
            continue;
        };
        if meta.is_dir() {
            collect_since(root, &path, since, out);
        } else if path.file_name().is_some_and(|n| n != MANIFEST)
            && meta.modified().is_ok_and(|m| m >= since)
        {
            if let Ok(relative) = path.strip_prefix(root) {
                out.push(relative.to_path_buf());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::default_folder;
    use std::path::Path;

    #[test]
    fn default_folders_are_out_and_a_safe_name() {
        assert_eq!(default_folder("ch4_sim1"), Path::new("out/ch4_sim1"));
        assert_eq!(default_folder("my run/2"), Path::new("out/my_run_2"));
        assert_eq!(default_folder(".."), Path::new("out/run"));
    }
}
