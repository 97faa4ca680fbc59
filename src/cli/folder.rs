//! Output folders that a run owns: `mobman run` and `mobman sweep` claim their `--out` folder
//! before writing and record what they wrote in it (`.mobman-outputs.json`).
//!
//! - A folder whose outputs another scenario or sweep wrote is refused (the message names that
//!   owner) unless `--force` is given: two studies never mix rows or figures silently.
//! - Rerun by its owner (or forced), the files the last run wrote are removed first, so that no
//!   figure or GIF of an earlier run with other options is left beside the new outputs. A file
//!   is removed only if it is a regular file inside the folder, reached through real folders (no
//!   symbolic link anywhere on its path below `--out`), listed in the manifest and still of the
//!   size and SHA-256 mobman recorded: a file the user changed, replaced or linked is kept. A
//!   resumed sweep (`--resume`) keeps its rows.
//! - A folder that holds files but no manifest (the user's own) is refused unless `--force`;
//!   `/`, the home folder, a folder that holds a git repository and a folder that holds the
//!   current directory are refused always.
//! - When the command ends (completed, stopped early or interrupted), every regular file under
//!   the folder written since the claim is recorded as this run's, with its size and hash.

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
    files: Vec<Entry>,
}

/// A file a run wrote, relative to its folder, with what it was when written.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(untagged)]
enum Entry {
    /// Written by this version: removable while it is still what was written.
    Recorded {
        path: PathBuf,
        size: u64,
        sha256: String,
    },
    /// A path only (a manifest of an earlier version): never removed, since nothing says it
    /// is still what mobman wrote.
    Legacy(PathBuf),
}

impl Entry {
    fn path(&self) -> &Path {
        match self {
            Entry::Recorded { path, .. } | Entry::Legacy(path) => path,
        }
    }
}

/// A claimed output folder, to be recorded when the command ends.
pub struct Claim {
    dir: PathBuf,
    owner: Owner,
    started: SystemTime,
    /// The files of the runs before, kept (a resumed sweep).
    kept: Vec<Entry>,
}

/// Refuses an output folder that no run should write into: `/`, the home folder, a folder that
/// holds a git repository, or one that holds the current directory.
pub fn refuse_unsafe_folder(dir: &Path) -> Result<(), CliError> {
    // A folder yet to be made is none of these; its nearest existing ancestor is what exists.
    let Ok(canonical) = std::fs::canonicalize(dir) else {
        return Ok(());
    };
    let refuse = |why: &str| {
        Err(CliError::Argument(format!(
            "--out {}: {why}; mobman writes and cleans its output folder, so give a folder of its \
             own (for example out/NAME)",
            dir.display()
        )))
    };
    if canonical.parent().is_none() {
        return refuse("that is the root of the file system");
    }
    let home = std::env::var_os("HOME").and_then(|h| std::fs::canonicalize(h).ok());
    if home.as_deref() == Some(canonical.as_path()) {
        return refuse("that is your home folder");
    }
    if std::fs::symlink_metadata(canonical.join(".git")).is_ok() {
        return refuse("that folder holds a git repository");
    }
    let cwd = std::env::current_dir()
        .ok()
        .and_then(|d| std::fs::canonicalize(d).ok());
    if cwd.is_some_and(|cwd| cwd != canonical && cwd.starts_with(&canonical)) {
        return refuse("that folder holds the current directory");
    }
    Ok(())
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
        refuse_unsafe_folder(dir)?;
        let manifest_path = dir.join(MANIFEST);
        let mut kept = Vec::new();
        // An unreadable manifest is treated as none: the files it named stay. The manifest is
        // read only as a regular file (a link named like it is no manifest).
        let last = std::fs::symlink_metadata(&manifest_path)
            .ok()
            .filter(|m| m.is_file())
            .and_then(|_| crate::safety::files::read_input(&manifest_path, "a manifest").ok())
            .and_then(|text| serde_json::from_str::<Manifest>(&text).ok());
        if last.is_none() && !force {
            let holds_files =
                std::fs::read_dir(dir).is_ok_and(|mut entries| entries.next().is_some());
            if holds_files {
                return Err(CliError::Argument(format!(
                    "{} holds files that no mobman run recorded writing (no {MANIFEST}): give an \
                     empty or new --out, or --force to write there (files of the same names are \
                     then overwritten; nothing else is removed)",
                    dir.display()
                )));
            }
        }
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
        let text = super::pretty_json(&manifest)?;
        let stamp = || {
            crate::log::write_atomic(&manifest_path, text.as_bytes())
                .map_err(|e| std::io::Error::other(e.to_string()))?;
            std::fs::symlink_metadata(&manifest_path).and_then(|m| m.modified())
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
        let mut written = Vec::new();
        collect_since(&self.dir, &self.dir, self.started, &mut written);
        let mut files: Vec<Entry> = self
            .kept
            .into_iter()
            .filter(|k| !written.iter().any(|w| w.path() == k.path()))
            .collect();
        files.extend(written);
        files.sort();
        files.dedup();
        let manifest = Manifest {
            owner: self.owner,
            files,
        };
        let path = self.dir.join(MANIFEST);
        let text = super::pretty_json(&manifest)?;
        crate::log::write_atomic(&path, text.as_bytes()).map_err(CliError::File)
    }
}

/// The size and SHA-256 (hex) of the regular file at `path`, read in blocks.
fn fingerprint(path: &Path) -> std::io::Result<(u64, String)> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let mut file = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    let mut size = 0u64;
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        size += n as u64;
        hasher.update(&buffer[..n]);
    }
    Ok((size, crate::safety::files::hex(&hasher.finalize())))
}

/// `dir/relative` if every folder on the way below `dir` is a real folder (not a symbolic link)
/// and the file itself is a regular file: the only files mobman removes.
fn real_file_inside(dir: &Path, relative: &Path) -> Option<PathBuf> {
    let mut components = relative.components().peekable();
    let mut path = dir.to_path_buf();
    while let Some(component) = components.next() {
        let std::path::Component::Normal(name) = component else {
            return None;
        };
        path.push(name);
        let meta = std::fs::symlink_metadata(&path).ok()?;
        let last = components.peek().is_none();
        let fits = if last { meta.is_file() } else { meta.is_dir() };
        if !fits || meta.file_type().is_symlink() {
            return None;
        }
    }
    Some(path)
}

/// Removes the recorded `files` that are still what mobman wrote (regular files inside `dir`,
/// through real folders, of the recorded size and hash; others are left alone), then the
/// subfolders this leaves empty, deepest first.
fn remove_files(dir: &Path, files: &[Entry]) {
    let mut removed: Vec<&Path> = Vec::new();
    for entry in files {
        let Entry::Recorded { path, size, sha256 } = entry else {
            continue;
        };
        let Some(file) = real_file_inside(dir, path) else {
            continue;
        };
        if fingerprint(&file).is_ok_and(|(s, h)| s == *size && h == *sha256)
            && std::fs::remove_file(&file).is_ok()
        {
            removed.push(path);
        }
    }
    let mut folders: Vec<&Path> = removed
        .iter()
        .flat_map(|f| f.ancestors().skip(1))
        .filter(|a| !a.as_os_str().is_empty())
        .collect();
    folders.sort_by(|a, b| {
        let depth = |p: &Path| p.components().count();
        depth(b).cmp(&depth(a)).then(a.cmp(b))
    });
    folders.dedup();
    for folder in folders {
        // Only a real folder inside, and only if empty (remove_dir fails on one that is not).
        let real = std::fs::symlink_metadata(dir.join(folder))
            .is_ok_and(|m| m.is_dir() && !m.file_type().is_symlink());
        if real {
            let _ = std::fs::remove_dir(dir.join(folder));
        }
    }
}

/// The regular files under `dir` (relative to `root`) modified at or after `since`, with their
/// size and hash, into `out`. Symbolic links are neither followed nor recorded.
fn collect_since(root: &Path, dir: &Path, since: SystemTime, out: &mut Vec<Entry>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        // A directory entry's metadata is the link's own, not its target's.
        let Ok(meta) = entry.metadata() else {
            continue;
        };
        if meta.file_type().is_symlink() {
            continue;
        }
        if meta.is_dir() {
            collect_since(root, &path, since, out);
        } else if meta.is_file()
            && path.file_name().is_some_and(|n| n != MANIFEST)
            && meta.modified().is_ok_and(|m| m >= since)
        {
            if let (Ok(relative), Ok((size, sha256))) =
                (path.strip_prefix(root), fingerprint(&path))
            {
                out.push(Entry::Recorded {
                    path: relative.to_path_buf(),
                    size,
                    sha256,
                });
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
