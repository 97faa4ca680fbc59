//! `mobman run`: a scenario on one plant, or on several compared with the first; and the end of
//! every command that runs (its printed summary, or the error that says why it stopped early).

use super::CliError;
use crate::compare::{cases_table, run_cases, Case};
use crate::plant::PlantKind;
use crate::simulation::{Scenario, Summary};

/// What `mobman run` writes besides the logs and summaries.
#[derive(Clone, Copy, Debug)]
pub(super) struct Outputs {
    /// The figures.
    pub plots: bool,
    /// `animation.gif`.
    pub animate: bool,
    /// `view.html`.
    pub view: bool,
    /// `run.mcap`.
    pub mcap: bool,
}

/// `mobman run SCENARIO`: the folder `out` (default `out/<scenario name>`) claimed for the
/// scenario `file` (`force`: even if another's outputs are there), the run, its figures,
/// animation and 3D view, and the folder's manifest recorded whatever happened.
pub(super) fn run_command(
    scenario: &Scenario,
    file: &std::path::Path,
    plants: &[PlantKind],
    out: Option<&std::path::Path>,
    force: bool,
    outputs: Outputs,
) -> Result<String, CliError> {
    let out = &out.map_or_else(
        || super::folder::default_folder(&scenario.config.name),
        std::path::PathBuf::from,
    );
    let owner = super::folder::Owner::new(super::folder::Writer::Run, &scenario.config.name, file);
    let claim = super::folder::Claim::new(out, owner, force, false)?;
    let result = run_scenario(scenario, plants, out, outputs.plots);
    let result = animated(result, out, outputs.animate);
    let result = viewed(result, out, outputs.view);
    let result = exported(result, out, outputs.mcap);
    claim.record()?;
    result
}

/// `mobman run`: one plant into `out`, or several into `out/<plant>`, each compared with the
/// first (into `out` for two plants, `out/<first>_vs_<other>` for more).
fn run_scenario(
    scenario: &Scenario,
    plants: &[PlantKind],
    out: &std::path::Path,
    plots: bool,
) -> Result<String, CliError> {
    let mut plants = plants.to_vec();
    plants.dedup();
    if let [plant] = plants.as_slice() {
        let outcome = scenario.run_into(*plant, true, out)?;
        crate::simulation::write_outputs(&outcome, out)?;
        let mut text = outcome.summary.text();
        if plots {
            let record = crate::simulation::RunRecord::of_decimated(
                &outcome,
                out,
                crate::safety::budget::MAX_FIGURE_POINTS,
            )?;
            let files = crate::plot::plot_record(&record)?;
            text += &format!(
                "  wrote log.csv, signals.json, summary.json and {} figures into {}\n",
                files.len(),
                out.display()
            );
        } else {
            text += &format!(
                "  wrote log.csv, signals.json and summary.json into {}\n",
                out.display()
            );
        }
        return finish(&outcome.summary, text, out);
    }
    // A plant that refuses this scenario (a tyre it cannot integrate, say) fails in its own row;
    // the others run. Only when none can run is it the scenario's error.
    let mut refused = Vec::new();
    let mut first_refusal = None;
    plants.retain(|&p| match scenario.plant(p) {
        Ok(_) => true,
        Err(e) => {
            refused.push(format!(
                "{}: refused: {e}",
                scenario.config.plant_settings().label(p)
            ));
            first_refusal.get_or_insert(e);
            false
        }
    });
    if let (true, Some(e)) = (plants.is_empty(), first_refusal) {
        return Err(e.into());
    }
    let first = plants.first().copied().unwrap_or(PlantKind::Analytic);
    let cases: Vec<Case> = plants
        .iter()
        .map(|&p| Case {
            label: scenario.config.plant_settings().label(p),
            scenario,
            plant: p,
            dir: out.join(p.name()),
            comparison_dir: if plants.len() == 2 {
                out.to_path_buf()
            } else {
                out.join(format!("{first}_vs_{p}"))
            },
        })
        .collect();
    // A plant's folder is written and cleaned below --out: never through a link planted there.
    for case in &cases {
        crate::log::refuse_link(&case.dir).map_err(|e| crate::log::FileError::new(&case.dir, e))?;
    }
    let results = run_cases(&cases, plots, true)?;
    let mut text = String::new();
    for r in &results {
        text += &r.outcome.summary.text();
    }
    for (r, case) in results.iter().zip(&cases) {
        if let Some(c) = &r.comparison {
            text += &c.text();
            text += &format!(
                "  wrote the comparison (comparison.json and overlay figures) into {}\n",
                case.comparison_dir.display()
            );
        }
    }
    text += "\n";
    text += &cases_table(&results);
    for r in &refused {
        text += &format!("{r}\n");
    }
    let failures: Vec<&crate::simulation::RunFailure> = results
        .iter()
        .filter_map(|r| r.outcome.summary.failure.as_ref())
        .collect();
    if failures.is_empty() && refused.is_empty() {
        return Ok(text);
    }
    let reasons: Vec<String> = results
        .iter()
        .filter_map(|r| {
            let s = &r.outcome.summary;
            s.failure.as_ref().map(|f| format!("{}: {f}", s.plant))
        })
        .chain(refused.iter().cloned())
        .collect();
    Err(CliError::RunFailed {
        summary: text,
        reason: reasons.join("; "),
        interrupted: failures.iter().any(|f| f.is_interruption()),
        dir: out.display().to_string(),
    })
}

/// The printed text of a run, or the error that says why it stopped early (after its outputs
/// were written).
pub(super) fn finish(
    summary: &Summary,
    text: String,
    out: &std::path::Path,
) -> Result<String, CliError> {
    match &summary.failure {
        Some(failure) => Err(CliError::RunFailed {
            summary: text,
            reason: failure.to_string(),
            interrupted: failure.is_interruption(),
            dir: out.display().to_string(),
        }),
        None => Ok(text),
    }
}

/// Whether a run's `result` means it wrote its outputs (also when it stopped early).
fn wrote_outputs(result: &Result<String, CliError>) -> bool {
    matches!(result, Ok(_) | Err(CliError::RunFailed { .. }))
}

/// `result` with `line` added to its printed summary (a run that stopped early keeps its error).
fn with_line(result: Result<String, CliError>, line: &str) -> Result<String, CliError> {
    match result {
        Ok(text) => Ok(text + line),
        Err(CliError::RunFailed {
            summary,
            reason,
            interrupted,
            dir,
        }) => Err(CliError::RunFailed {
            summary: summary + line,
            reason,
            interrupted,
            dir,
        }),
        Err(e) => Err(e),
    }
}

/// `result` with `animation.gif` added into `out` when `animate` is asked and the run wrote its
/// outputs (also when it stopped early).
pub(super) fn animated(
    result: Result<String, CliError>,
    out: &std::path::Path,
    animate: bool,
) -> Result<String, CliError> {
    // A run a signal stopped starts no more work (its figures are already drawn).
    if !(animate && wrote_outputs(&result)) || crate::simulation::interrupt::interrupted() {
        return result;
    }
    let gif = out.join("animation.gif");
    let frames = crate::plot::animate(out, &gif, 25.0)?;
    with_line(
        result,
        &format!("  wrote {frames} frames into {}\n", gif.display()),
    )
}

/// `result` with `view.html` added into `out` when `view` is asked and the run wrote its outputs
/// (also when it stopped early: the page shows where).
/// `result` with `run.mcap` written into `out` (if asked and the run wrote its outputs).
fn exported(
    result: Result<String, CliError>,
    out: &std::path::Path,
    mcap: bool,
) -> Result<String, CliError> {
    if !(mcap && wrote_outputs(&result)) || crate::simulation::interrupt::interrupted() {
        return result;
    }
    let file = out.join("run.mcap");
    let stats = crate::plot::mcap::export_mcap(out, &file)?;
    with_line(result, &format!("  {}\n", super::mcap_line(&stats, &file)))
}

pub(super) fn viewed(
    result: Result<String, CliError>,
    out: &std::path::Path,
    view: bool,
) -> Result<String, CliError> {
    if !(view && wrote_outputs(&result)) || crate::simulation::interrupt::interrupted() {
        return result;
    }
    let page = out.join("view.html");
    let started = std::time::Instant::now();
    let stats = crate::plot::view::view(out, &page)?;
    let line = super::view_line(&stats, &page, started.elapsed().as_secs_f64());
    with_line(result, &format!("  {line}\n"))
}
