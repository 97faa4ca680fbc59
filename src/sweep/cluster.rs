//! Running a sweep: on all cores, in shards (`--shard K/N`), their merge, and Slurm job scripts
//! that run the shards as a job array.

use super::table::{read_rows, write_rows, Row};
use super::{save_figure, Sweep, SweepError, Variation};
use crate::log::FileError;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The finished rows of an earlier, interrupted run of the same sweep in `path` (runs that a
/// signal stopped are left out, to run again).
fn finished_rows(path: &Path, variations: &[Variation]) -> Result<Vec<Row>, SweepError> {
    let mut rows = read_rows(path)?;
    if let Some(row) = rows
        .iter()
        .find(|row| variations.get(row.variation.index) != Some(&row.variation))
    {
        return Err(SweepError::OtherSweep {
            file: path.display().to_string(),
            run: row.variation.index,
        });
    }
    rows.retain(|row| !row.interrupted());
    Ok(rows)
}

/// The K-th of N disjoint, deterministic slices of a grid: the runs whose index is K mod N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s}: give K/N with 0 ≤ K < N, for example 0/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether this shard runs grid point `index`.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// Runs the sweep on `threads` worker threads (0: all cores) into `out`: `sweep.csv`, appended
/// as runs finish and rewritten in grid order at the end, and the figure of the metric. With
/// `resume`, the finished rows of an earlier, interrupted sweep in `out` are kept and only the
/// others run. A signal (Ctrl-C, SIGTERM) stops the sweep: its finished rows are kept in grid
/// order and the error says how to resume.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    progress: bool,
) -> Result<Vec<Row>, SweepError> {
    run_sweep_with(sweep, out, threads, progress, false, None)
}

/// [`run_sweep`], resuming an interrupted sweep when `resume` is set, and running only the
/// grid points of `shard` (without the figure, which `merge` draws) when one is given.
pub fn run_sweep_with(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    progress: bool,
    resume: bool,
    shard: Option<Shard>,
) -> Result<Vec<Row>, SweepError> {
    std::fs::create_dir_all(out).map_err(|e| FileError::new(out, e))?;
    sweep.write_definition(out)?;
    let csv_path = out.join("sweep.csv");
    let grid = sweep.variations();
    let all: Vec<Variation> = grid
        .iter()
        .filter(|v| shard.is_none_or(|s| s.owns(v.index)))
        .cloned()
        .collect();
    let done = if resume {
        finished_rows(&csv_path, &grid)?
    } else {
        Vec::new()
    };
    // The live file starts with the rows kept, so an interruption now loses nothing either.
    write_rows(&csv_path, &done)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| FileError::new(&csv_path, e))?;
    let live = Mutex::new(csv::Writer::from_writer(file));
    let variations: Vec<Variation> = all
        .iter()
        .filter(|v| !done.iter().any(|r| r.variation.index == v.index))
        .cloned()
        .collect();
    use std::io::IsTerminal;
    let lines = progress && !std::io::stderr().is_terminal();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let last_line = Mutex::new(std::time::Instant::now());
    let bar = (progress && !lines).then(|| {
        let bar = indicatif::ProgressBar::new(variations.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "sweep [{bar:40}] {pos}/{len} runs ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Threads {
            reason: e.to_string(),
        })?;
    let mut rows: Vec<Row> = pool.install(|| {
        variations
            .par_iter()
            .filter(|_| !crate::simulation::interrupt::interrupted())
            .map(|v| {
                let row = sweep.run_one(v);
                if let Ok(mut w) = live.lock() {
                    // A row that cannot be written now is still in the final file.
                    if let Ok(cells) = row.cells() {
                        let _ = w.write_record(cells);
                    }
                    let _ = w.flush();
                }
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
                let n = finished.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                if let (true, Ok(mut last)) = (lines, last_line.lock()) {
                    if last.elapsed().as_secs_f64() >= 5.0 || n == variations.len() {
                        *last = std::time::Instant::now();
                        eprintln!("sweep: {n} of {} runs finished", variations.len());
                    }
                }
                row
            })
            .collect()
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    rows.retain(|r| !r.interrupted());
    rows.extend(done);
    rows.sort_by_key(|r| r.variation.index);
    write_rows(&csv_path, &rows)?;
    if rows.len() < all.len() {
        return Err(SweepError::Interrupted {
            finished: rows.len(),
            total: all.len(),
            file: csv_path.display().to_string(),
        });
    }
    if shard.is_none() {
        save_figure(sweep, &rows, out)?;
    }
    Ok(rows)
}

impl Sweep {
    /// Writes the sweep's definition into `out/sweep.toml`, with the scenario's path absolute,
    /// so that `merge` (and a rerun) can find everything from the output folder alone.
    fn write_definition(&self, out: &Path) -> Result<(), SweepError> {
        let mut config = self.config.clone();
        let scenario = Path::new(&self.base.1);
        config.scenario = std::fs::canonicalize(scenario).unwrap_or_else(|_| scenario.into());
        let path = out.join("sweep.toml");
        let text = toml::to_string(&config).map_err(|e| FileError::new(&path, e))?;
        Ok(crate::log::write_atomic(
            &path,
            format!("# written by mobman sweep: the sweep these rows belong to\n{text}").as_bytes(),
        )?)
    }
}

/// Joins the rows of shard folders (each written by `mobman sweep --shard K/N`) into `out`:
/// the `sweep.csv` and figure that the whole sweep on one machine gives. Every grid point must
/// be in exactly one shard.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<Row>, SweepError> {
    let first = dirs.first().ok_or_else(|| SweepError::Shards {
        reason: "name the shard folders".into(),
    })?;
    // The sweep was allowed when its shards ran.
    let sweep = Sweep::load_with(&first.join("sweep.toml"), true)?;
    let grid = sweep.variations();
    let mut rows: Vec<Row> = Vec::with_capacity(grid.len());
    for dir in dirs {
        let other = Sweep::load_with(&dir.join("sweep.toml"), true)?;
        if other.config != sweep.config {
            return Err(SweepError::Shards {
                reason: format!(
                    "{}: a shard of another sweep than {}'s",
                    dir.display(),
                    first.display()
                ),
            });
        }
        let path = dir.join("sweep.csv");
        if !path.exists() {
            return Err(SweepError::Shards {
                reason: format!("{}: no sweep.csv", dir.display()),
            });
        }
        rows.extend(finished_rows(&path, &grid)?);
    }
    rows.sort_by_key(|r| r.variation.index);
    let duplicate = rows
        .windows(2)
        .find(|w| w[0].variation.index == w[1].variation.index);
    if let Some(w) = duplicate {
        return Err(SweepError::Shards {
            reason: format!(
                "run {} is in two shards; merge the shards of one --shard K/N split",
                w[0].variation.index
            ),
        });
    }
    let missing: Vec<String> = grid
        .iter()
        .filter(|v| !rows.iter().any(|r| r.variation.index == v.index))
        .map(|v| v.index.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Shards {
            reason: format!(
                "runs {} are in no shard (an unfinished shard? rerun it with --resume)",
                missing.join(", ")
            ),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| FileError::new(out, e))?;
    sweep.write_definition(out)?;
    write_rows(&out.join("sweep.csv"), &rows)?;
    save_figure(&sweep, &rows, out)?;
    Ok(rows)
}

/// A Slurm job array of `shards` tasks, one shard each, and a merge job that depends on it:
/// writes `array.sh`, `merge.sh` and `submit.sh` into `out/slurm` and returns the folder.
/// `mobman` is the path of the binary the jobs run.
///
/// Every path is written as one POSIX shell word ([`crate::safety::shell::quote`]), so a folder
/// named `o $(touch x)` is a folder, never a command; a path with a newline or a NUL is refused.
/// The scripts change no directory and run nothing but `mobman` and `sbatch`.
pub fn slurm_scripts(
    sweep_file: &Path,
    out: &Path,
    shards: usize,
    mobman: &Path,
) -> Result<PathBuf, SweepError> {
    use crate::safety::shell::quote_path;
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let quoted = |p: &Path, what: &str| {
        quote_path(p, what).map_err(|e| SweepError::Shards {
            reason: e.to_string(),
        })
    };
    // Checked before anything is written.
    for (path, what) in [
        (sweep_file, "the sweep file"),
        (out, "--out"),
        (mobman, "the mobman binary"),
    ] {
        quoted(path, what)?;
    }
    let dir = out.join("slurm");
    std::fs::create_dir_all(&dir).map_err(|e| FileError::new(&dir, e))?;
    let (sweep_file, out, mobman) = (absolute(sweep_file), absolute(out), absolute(mobman));
    let dir = out.join("slurm");
    let word = |p: &Path, what: &str| quoted(p, what);
    let out_word = |rest: &str| word(&out.join(rest), "--out");
    let array = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=mobman-sweep\n\
         #SBATCH --array=0-{last}\n\
         # One shard of the sweep per task; `--resume` lets a requeued task keep its rows.\n\
         exec {mobman} sweep {sweep} --shard \"${{SLURM_ARRAY_TASK_ID}}\"/{shards} \\\n  \
         --out {out}/shard_\"${{SLURM_ARRAY_TASK_ID}}\" --threads \"${{SLURM_CPUS_PER_TASK:-0}}\" --resume\n",
        last = shards.saturating_sub(1),
        mobman = word(&mobman, "the mobman binary")?,
        sweep = word(&sweep_file, "the sweep file")?,
        out = word(&out, "--out")?,
    );
    let shard_dirs: Vec<String> = (0..shards)
        .map(|k| out_word(&format!("shard_{k}")))
        .collect::<Result<_, _>>()?;
    let merge = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=mobman-merge\n\
         exec {mobman} sweep merge {dirs} --out {out}\n",
        mobman = word(&mobman, "the mobman binary")?,
        dirs = shard_dirs.join(" "),
        out = word(&out, "--out")?,
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the shards as a job array and the merge as a job that waits for all of them.\n\
         # The logs are named here, where the shell quotes them (an #SBATCH line is not shell).\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable --output={array_log} {array})\n\
         sbatch --parsable --output={merge_log} --dependency=afterok:\"${{array}}\" {merge}\n",
        array_log = out_word("slurm/shard_%a.log")?,
        merge_log = out_word("slurm/merge.log")?,
        array = word(&dir.join("array.sh"), "--out")?,
        merge = word(&dir.join("merge.sh"), "--out")?,
    );
    for (name, text) in [
        ("array.sh", array),
        ("merge.sh", merge),
        ("submit.sh", submit),
    ] {
        let path = dir.join(name);
        crate::log::write_atomic(&path, text.as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755));
        }
    }
    Ok(dir)
}
