//! `mobman sweep`: run a sweep (all of it or one shard), merge shards, or write Slurm scripts.

use super::CliError;
use super::{SweepAction, SweepArgs};
use std::path::Path;

/// `mobman sweep`: run (all or one shard), merge shards, or write Slurm scripts.
pub(super) fn sweep_command(args: &SweepArgs) -> Result<String, CliError> {
    match &args.action {
        Some(SweepAction::Merge { dirs, out }) => {
            let rows = crate::sweep::merge(dirs, out)?;
            Ok(sweep_text(&rows, out))
        }
        Some(SweepAction::Slurm {
            sweep,
            out,
            shards,
            allow_large,
        }) => slurm(sweep, out, *shards, *allow_large),
        None => {
            let file = args.sweep.as_ref().ok_or_else(|| {
                CliError::Argument("give a sweep file, or `merge` and the shard folders".into())
            })?;
            let name = file
                .file_stem()
                .map_or("sweep".into(), |s| s.to_string_lossy());
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| super::folder::default_folder(&name));
            if args.slurm {
                return slurm(file, &out, args.shards, args.allow_large);
            }
            let loaded = crate::sweep::Sweep::load_with(file, args.allow_large)?;
            let owner = super::folder::Owner::new(super::folder::Writer::Sweep, &name, file);
            // A resumed sweep keeps its rows; so do the shards of one sweep sharing a folder.
            let keep = args.resume || args.shard.is_some();
            let claim = super::folder::Claim::new(&out, owner, args.force, keep)?;
            let result = crate::sweep::run_sweep_with(
                &loaded,
                &out,
                args.threads,
                true,
                args.resume,
                args.shard,
            );
            claim.record()?;
            Ok(sweep_text(&result?, &out))
        }
    }
}

/// `mobman sweep slurm`: the job scripts of a sweep in `shards` shards.
fn slurm(file: &Path, out: &Path, shards: usize, allow_large: bool) -> Result<String, CliError> {
    let sweep = crate::sweep::Sweep::load_with(file, allow_large)?;
    if shards == 0 {
        return Err(CliError::Argument(
            "--shards 0: give at least one shard".into(),
        ));
    }
    // A shard with no grid point would be a task that runs nothing; counted, never made.
    let points = sweep.points().unwrap_or(u64::MAX);
    if shards as u64 > points {
        return Err(CliError::Argument(format!(
            "--shards {shards}: the sweep has {points} grid points; give at most that many shards \
             (one point a shard)"
        )));
    }
    let mobman =
        std::env::current_exe().map_err(|e| crate::log::FileError::new(Path::new("mobman"), e))?;
    let dir = crate::sweep::slurm_scripts(file, out, shards, &mobman)?;
    Ok(format!(
        "wrote array.sh ({shards} tasks, one shard each), merge.sh and submit.sh into {}; \
         submit with `bash {}/submit.sh`",
        dir.display(),
        dir.display()
    ))
}

/// The rows of a sweep as a short table (a grade column where the grade is swept).
fn sweep_text(rows: &[crate::sweep::Row], out: &std::path::Path) -> String {
    let graded = rows.iter().any(|r| r.variation.grade.is_some());
    let grade = |value: String| {
        if graded {
            format!(" {value:>6}")
        } else {
            String::new()
        }
    };
    let mut text = format!(
        "{:>5} {:<8} {:>6}{} {:>6} {:>8} {:<17} {:>10} {:>12} {:>12} {:>10}\n",
        "run",
        "plant",
        "μ",
        grade("grade".into()),
        "speed",
        "payload",
        "platform",
        "rms [mm]",
        "settle [s]",
        "platform [mm]",
        "slip [m/s]"
    );
    let mm = |x: Option<f64>| x.map_or(f64::NAN, |x| x * 1e3);
    let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    for r in rows {
        let v = &r.variation;
        let m = &r.metrics;
        text += &format!(
            "{:>5} {:<8} {:>6}{} {:>6} {:>8} {:<17} {:>10.3} {:>12.3} {:>12.3} {:>10.2e}\n",
            v.index,
            v.plant.name(),
            v.mu.map_or("-".to_string(), |x| x.to_string()),
            grade(v.grade.map_or("-".to_string(), |x| x.to_string())),
            v.speed,
            v.payload,
            v.platform.map_or("-", |p| p.name()),
            mm(m.rms_error),
            nan(m.convergence_time_10mm),
            mm(m.platform_tracking_rms),
            nan(m.slip_rms)
        );
        if let Some(f) = &r.failure {
            text += &format!("      stopped early ({}): {}\n", f.kind, f.message);
        }
    }
    let failed = rows.iter().filter(|r| r.failure.is_some()).count();
    text += &format!(
        "{} runs ({failed} stopped early); wrote sweep.csv (and, for a whole sweep, sweep.png/svg) into {}\n",
        rows.len(),
        out.display()
    );
    text
}
