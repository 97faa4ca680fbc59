//! `mobman rerun DIR`: a run folder's scenario run again from the manifest in its summary
//! (docs/reproducibility.md), and whether the new log is the old one, bit for bit.
//!
//! Before running, the scenario file is read and hashed: a file edited since the run is reported
//! as changed, by its SHA-256, and not run (its log could not be the same). The robot's URDF
//! text is hashed as loaded, the same way. A build other than the run's (version, commit,
//! profile, platform) is named; the run goes ahead, and its verdict stands for that build.

use super::CliError;
use crate::simulation::{Manifest, Override, Scenario, Summary};
use std::io::Read;
use std::path::{Path, PathBuf};

/// A run folder's verdict.
enum Verdict {
    /// The new log is the old one, bit for bit (its rows).
    Same(usize),
    /// The logs differ from this row on (1 for the first data row), or in length.
    Differs(String),
    /// What produced the run is not there any more.
    Changed(Vec<String>),
}

/// The run folders under `dir`: itself if it holds a run, else its subfolders that do (a
/// multi-plant run), in name order.
fn run_folders(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let is_run = |d: &Path| d.join("summary.json").is_file() && d.join("log.csv").is_file();
    if is_run(dir) {
        return Ok(vec![dir.to_path_buf()]);
    }
    let entries = std::fs::read_dir(dir).map_err(|e| crate::log::FileError::new(dir, e))?;
    let mut runs: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .filter(|d| is_run(d))
        .collect();
    runs.sort();
    if runs.is_empty() {
        return Err(CliError::Argument(format!(
            "{}: no run here (no summary.json and log.csv, and no subfolder with them)",
            dir.display()
        )));
    }
    Ok(runs)
}

/// `mobman rerun DIR`: every run of `dir` again, each compared with its log.
pub(super) fn rerun_command(dir: &Path, allow_large: bool) -> Result<String, CliError> {
    let mut text = String::new();
    let mut all_same = true;
    for run in run_folders(dir)? {
        let (verdict, notes) = rerun_one(&run, allow_large)?;
        text += &format!("{}:\n", run.display());
        for note in notes {
            text += &format!("  note: {note}\n");
        }
        match verdict {
            Verdict::Same(rows) => {
                text += &format!("  log.csv the same, bit for bit ({rows} rows)\n");
            }
            Verdict::Differs(how) => {
                all_same = false;
                text += &format!("  log.csv differs: {how}\n");
            }
            Verdict::Changed(what) => {
                all_same = false;
                text += "  changed since the run, not run again:\n";
                for w in what {
                    text += &format!("    {w}\n");
                }
            }
        }
    }
    if all_same {
        Ok(text)
    } else {
        Err(CliError::RerunDiffers { report: text })
    }
}

/// One run folder again: its verdict, and notes on the build.
fn rerun_one(run: &Path, allow_large: bool) -> Result<(Verdict, Vec<String>), CliError> {
    let summary_path = run.join("summary.json");
    let summary_text = crate::safety::files::read_input(&summary_path, "a run's summary.json")
        .map_err(|e| crate::log::FileError::new(&summary_path, e))?;
    let summary: Summary = serde_json::from_str(&summary_text)
        .map_err(|e| crate::log::FileError::new(&summary_path, e))?;
    let no_manifest = || {
        CliError::Argument(format!(
            "{}: its summary.json has no manifest with a scenario file (a run of an older \
             mobman, or of a scenario made in code): run its scenario again by hand",
            run.display()
        ))
    };
    let manifest = summary.manifest.ok_or_else(no_manifest)?;
    let origin = manifest.scenario.as_ref().ok_or_else(no_manifest)?;
    let kind = manifest.plant;
    // The scenario file as it is now, hashed before anything else reads it.
    let now = crate::safety::files::read_input(&origin.file, "a scenario")
        .map_err(|e| crate::log::FileError::new(&origin.file, e))?;
    let now_sha = crate::simulation::manifest::sha256_hex(now.as_bytes());
    if now_sha != origin.sha256 {
        return Ok((
            Verdict::Changed(vec![format!(
                "the scenario {}: SHA-256 {} when run, {now_sha} now",
                origin.file.display(),
                origin.sha256
            )]),
            Vec::new(),
        ));
    }
    let overrides = (origin.overrides.iter())
        .map(|o| Override::parse(o))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::Argument(format!("{}: {e}", summary_path.display())))?;
    let (mut scenario, _) = Scenario::load_overridden(&origin.file, &origin.roles, &overrides)?;
    scenario.allow_large = allow_large;
    let again: Manifest = scenario.manifest(kind);
    if again.robot_sha256 != manifest.robot_sha256 {
        return Ok((
            Verdict::Changed(vec![format!(
                "the robot {}: its URDF's SHA-256 {} when run, {} now",
                scenario.robot.urdf.display(),
                manifest.robot_sha256,
                again.robot_sha256
            )]),
            Vec::new(),
        ));
    }
    let notes = manifest.build_differences(&again);
    let scratch = tempfile::tempdir().map_err(|e| {
        crate::log::FileError::new(&std::env::temp_dir(), format!("no scratch folder: {e}"))
    })?;
    let outcome = scenario.run_into(kind, true, scratch.path())?;
    crate::simulation::write_outputs(&outcome, scratch.path())?;
    let verdict = compare_files(&run.join("log.csv"), &scratch.path().join("log.csv"))?;
    Ok((verdict, notes))
}

/// Whether two files are the same bytes, read in blocks; where they first differ, as a line
/// (the header is line 0, so a log's line n is its row n).
fn compare_files(old: &Path, new: &Path) -> Result<Verdict, CliError> {
    let open = |p: &Path| {
        std::fs::File::open(p)
            .map(std::io::BufReader::new)
            .map_err(|e| crate::log::FileError::new(p, e))
    };
    let (mut a, mut b) = (open(old)?, open(new)?);
    let (mut block_a, mut block_b) = (vec![0u8; 1 << 16], vec![0u8; 1 << 16]);
    let mut lines = 0usize;
    loop {
        let n = read_full(&mut a, &mut block_a).map_err(|e| crate::log::FileError::new(old, e))?;
        let m = read_full(&mut b, &mut block_b).map_err(|e| crate::log::FileError::new(new, e))?;
        let common = n.min(m);
        if let Some(i) = (0..common).find(|&i| block_a[i] != block_b[i]) {
            lines += block_a[..i].iter().filter(|&&c| c == b'\n').count();
            return Ok(Verdict::Differs(format!("from row {lines} on")));
        }
        lines += block_a[..common].iter().filter(|&&c| c == b'\n').count();
        if n != m {
            let longer = if n > m { "the old log" } else { "the new log" };
            return Ok(Verdict::Differs(format!(
                "the same {lines} rows, then {longer} goes on"
            )));
        }
        if n == 0 {
            // Rows: the lines less the header.
            return Ok(Verdict::Same(lines.saturating_sub(1)));
        }
    }
}

/// Reads until `buf` is full or the file ends; the bytes read.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match r.read(&mut buf[filled..])? {
            0 => break,
            n => filled += n,
        }
    }
    Ok(filled)
}
