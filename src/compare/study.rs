//! A study: several runs (a scenario on a plant, or variants of one), each written into its own
//! folder, every later run compared with the first. `mobman run --plant analytic,rapier` and the
//! `rapier_slip` example are both studies.

use super::{compare_records, write_record_comparison, Comparison};
use crate::plant::PlantKind;
use crate::simulation::RunRecord;
use crate::simulation::{write_outputs, RunOutcome, Scenario, ScenarioError};
use std::path::PathBuf;
use std::time::Instant;
use thiserror::Error;

/// One run of a study.
pub struct Case<'a> {
    /// How the run is named in the table.
    pub label: String,
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The plant.
    pub plant: PlantKind,
    /// Its output folder.
    pub dir: PathBuf,
    /// Where its comparison with the first run goes (unused for the first).
    pub comparison_dir: PathBuf,
}

/// What a run of a study gave.
pub struct CaseResult {
    /// The case's label.
    pub label: String,
    /// The run.
    pub outcome: RunOutcome,
    /// Its output folder.
    pub dir: PathBuf,
    /// Wall time of the run alone, s.
    pub seconds: f64,
    /// The comparison with the first run (none for the first).
    pub comparison: Option<Comparison>,
}

/// Why a study could not be carried out (a run that stops early is not an error: it is
/// reported in its summary and its row).
#[derive(Debug, Error)]
pub enum StudyError {
    /// A plant or controller could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An output could not be written.
    #[error(transparent)]
    File(#[from] crate::log::FileError),
    /// A run just written could not be read back.
    #[error(transparent)]
    Record(#[from] crate::simulation::RecordError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Two runs could not be compared.
    #[error(transparent)]
    Compare(#[from] super::CompareError),
}

/// Runs every case, writing its log, schema, summary and (with `plots`) figures into its
/// folder, then compares each later case with the first, writing `comparison.json` and the
/// overlay figures into its `comparison_dir`.
pub fn run_cases(
    cases: &[Case],
    plots: bool,
    progress: bool,
) -> Result<Vec<CaseResult>, StudyError> {
    let mut results: Vec<CaseResult> = Vec::with_capacity(cases.len());
    let mut first: Option<RunRecord> = None;
    for case in cases {
        if crate::simulation::interrupt::interrupted() && !results.is_empty() {
            break;
        }
        let started = Instant::now();
        let outcome = case.scenario.run_into(case.plant, progress, &case.dir)?;
        let seconds = started.elapsed().as_secs_f64();
        write_outputs(&outcome, &case.dir)?;
        let record = RunRecord::of(&outcome, &case.dir)?;
        if plots {
            crate::plot::plot_record(&record)?;
        }
        let comparison = match &first {
            Some(first) => {
                let c = compare_records(first, &record)?;
                write_record_comparison(&c, first, &record, &case.comparison_dir)?;
                Some(c)
            }
            None => None,
        };
        first.get_or_insert(record);
        results.push(CaseResult {
            label: case.label.clone(),
            outcome,
            dir: case.dir.clone(),
            seconds,
            comparison,
        });
    }
    Ok(results)
}

/// The table of a study: tracking RMS and final error, the time from which the error stays
/// below 10 mm, contact slip (RMS and largest over the wheels), the largest distance of the
/// platform from the first run's, and the wall time; a failed run says so in its row.
pub fn cases_table(results: &[CaseResult]) -> String {
    use crate::log::Tracking;
    // The tracking columns say what the runs track: the end effector's error against its
    // trajectory, the platform's twist against its command, or nothing (open loop).
    let tracking = results.first().map_or(Tracking::Nothing, |r| {
        let s = &r.outcome.summary;
        match s.tracking {
            Tracking::EndEffector if s.arm_joints.is_empty() => Tracking::Nothing,
            other => other,
        }
    });
    let (names, units): ([&str; 3], [&str; 3]) = match tracking {
        Tracking::EndEffector => (
            ["rms err", "final err", "settle 10mm"],
            ["[mm]", "[mm]", "[s]"],
        ),
        Tracking::PlatformTwist => (["v rms err", "ω rms err", ""], ["[mm/s]", "[mrad/s]", ""]),
        Tracking::Nothing => (["tracking", "", ""], ["(none)", "", ""]),
    };
    let mut out = format!(
        "{:<26} {:>10} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10}\n",
        "run", names[0], names[1], names[2], "slip rms", "slip max", "drift", "wall time"
    );
    out += &format!(
        "{:<26} {:>10} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10}\n",
        "", units[0], units[1], units[2], "[m/s]", "[m/s]", "max [mm]", "[s]"
    );
    for r in results {
        let s = &r.outcome.summary;
        let (slip_rms, slip_max) = s
            .slip
            .values()
            .fold((0.0_f64, 0.0_f64), |(a, b), w| (a.max(w.rms), b.max(w.max)));
        let slip = |x: f64| {
            if s.slip.is_empty() {
                "-".to_string()
            } else {
                format!("{x:.2e}")
            }
        };
        let drift = r.comparison.as_ref().map_or("-".to_string(), |c| {
            format!("{:.3}", c.platform_position.max * 1e3)
        });
        let tracked: [String; 3] = match tracking {
            Tracking::EndEffector => [
                format!("{:.3}", s.rms_error * 1e3),
                format!("{:.3}", s.final_error * 1e3),
                s.convergence_time_10mm
                    .map_or("never".to_string(), |t| format!("{t:.3}")),
            ],
            Tracking::PlatformTwist => match s.twist_tracking_rms {
                Some([v, w]) => [
                    format!("{:.3}", v * 1e3),
                    format!("{:.3}", w * 1e3),
                    String::new(),
                ],
                None => ["-".into(), "-".into(), String::new()],
            },
            Tracking::Nothing => ["-".into(), String::new(), String::new()],
        };
        out += &format!(
            "{:<26} {:>10} {:>10} {:>12} {:>12} {:>12} {:>14} {:>10.2}\n",
            r.label,
            tracked[0],
            tracked[1],
            tracked[2],
            slip(slip_rms),
            slip(slip_max),
            drift,
            r.seconds
        );
        if let Some(f) = &s.failure {
            out += &format!("{:<26} stopped early at t = {:.3} s: {f}\n", "", s.duration);
        }
    }
    out
}
