//! `mobman step`: constant torques from rest, on the analytic plant with its energy balance, or
//! on any plant open loop with the outputs of a run.

use super::dynamics::sized;
use super::CliError;
use crate::description::Description;
use crate::model::Model;
use crate::plant::PlantKind;
use nalgebra::DVector;

/// `mobman step`: integrate with constant torques and print a table and the energy balance.
pub fn step(
    model: &Model,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    duration: f64,
    dt: f64,
    every: f64,
) -> Result<String, CliError> {
    let (torques, nu) = step_inputs(model, torques, nu, duration, dt, every)?;
    let rows =
        crate::simulation::open_loop::energy_balance(model, &torques, &nu, duration, dt, every)?;
    let mut out = format!(
        "{} on the analytic (no-slip) plant, dt = {dt} s, torques ({}) = ({})\n",
        model.name,
        model.reduced_names.join(", "),
        torques
            .iter()
            .map(|t| format!("{t}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    out += &format!(
        "{:>8} {:>10} {:>10} {:>10} {:>12} {:>12}\n",
        "t [s]", "x [m]", "y [m]", "yaw [deg]", "energy [J]", "work [J]"
    );
    for r in &rows {
        out += &format!(
            "{:>8.3} {:>10.5} {:>10.5} {:>10.4} {:>12.6} {:>12.6}\n",
            r.time,
            r.x,
            r.y,
            r.yaw.to_degrees(),
            r.energy_change,
            r.work
        );
    }
    if let Some(last) = rows.last() {
        out += &format!(
            "energy change {:.9} J, work of the torques {:.9} J, difference {:.3e} J\n",
            last.energy_change,
            last.work,
            (last.energy_change - last.work).abs()
        );
    }
    Ok(out)
}

/// Rows `mobman step` prints (or a step on a plant logs) at most.
const STEP_ROWS_LIMIT: f64 = 1e6;

/// The checked inputs of `mobman step`: positive times with a step no longer than the run, and
/// the torques and initial rates (zero when not given), one per reduced coordinate.
fn step_inputs(
    model: &Model,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    duration: f64,
    dt: f64,
    every: f64,
) -> Result<(DVector<f64>, DVector<f64>), CliError> {
    for (flag, value) in [("duration", duration), ("dt", dt), ("every", every)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(CliError::Argument(format!(
                "--{flag} {value}: give a positive time in seconds"
            )));
        }
    }
    if crate::safety::budget::control_steps(duration, dt).is_none() {
        return Err(CliError::Argument(format!(
            "--duration {duration} at --dt {dt} is {:.3e} steps, over the limit of {:.0e} \
             (docs/cli.md, Limits): shorten the duration or lengthen the step",
            duration / dt,
            crate::safety::budget::MAX_CONTROL_STEPS as f64
        )));
    }
    if duration / every > STEP_ROWS_LIMIT {
        return Err(CliError::Argument(format!(
            "--duration {duration} at --every {every} prints {:.3e} rows, over the limit of \
             {STEP_ROWS_LIMIT:.0e} (docs/cli.md, Limits): give a longer --every",
            duration / every
        )));
    }
    if dt > duration {
        return Err(CliError::Argument(format!(
            "--dt {dt} is longer than --duration {duration}: the run would have no step; give a \
             step of at most the duration"
        )));
    }
    let values = |flag: &str, given: Option<&[f64]>| match given {
        Some(v) => sized(flag, v, &model.reduced_names),
        None => Ok(DVector::zeros(model.nu())),
    };
    Ok((values("torques", torques)?, values("nu", nu)?))
}

/// `mobman step --plant`: constant torques on any plant, open loop, from rest at the zero
/// configuration (or with reduced rates `nu`), with the outputs of a run in `out`.
pub(super) fn step_on_plant(
    description: &Description,
    model: &Model,
    kind: PlantKind,
    torques: Option<&[f64]>,
    nu: Option<&[f64]>,
    (duration, dt): (f64, f64),
    out: Option<&std::path::Path>,
) -> Result<String, CliError> {
    let (torques, nu) = step_inputs(model, torques, nu, duration, dt, dt)?;
    let q0 = model.neutral();
    let setup = crate::plant::PlantSetup::new(description, model, &q0, &nu, dt);
    let mut plant =
        crate::plant::build_plant(kind, &setup, &crate::plant::PlantSettings::default())?;
    // The torques held from t = 0: a one-row history replayed.
    let mut history = crate::log::Log {
        columns: vec!["t".to_string()],
        rows: vec![vec![0.0]],
    };
    for (name, tau) in model.reduced_names.iter().zip(torques.iter()) {
        history.columns.push(format!("tau_{name}"));
        history.rows[0].push(*tau);
    }
    let mut controller =
        crate::controller::Replay::from_log(&history, &model.reduced_names, "--torques")?;
    let timing = crate::simulation::Timing::every_step(dt)
        .map_err(|e| CliError::Argument(format!("--dt: {e}")))?;
    let mut config = crate::simulation::RunConfig::new("step", model, timing, duration);
    config.plant_label = crate::plant::PlantSettings::default().label(kind);
    config.progress = true;
    // Open loop nothing holds the arm: its joints pass their limits as it falls. The run
    // records what broke the plant's model and goes on.
    config.monitor.on_violation = crate::simulation::OnModelViolation::Warn;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| crate::log::FileError::new(dir, e))?;
        config.stream = Some(dir.join("log.csv"));
    }
    let outcome = crate::simulation::run(
        plant.as_mut(),
        &mut controller,
        &crate::trajectory::Trajectory::default(),
        &config,
    );
    let q = plant.sense().q;
    let mut text = outcome.summary.text();
    text += &format!(
        "  platform at x = {:.5} m, y = {:.5} m, yaw = {:.4}° after {:.3} s\n",
        q[0],
        q[1],
        q[2].to_degrees(),
        plant.time()
    );
    if let Some(dir) = out {
        crate::simulation::write_outputs(&outcome, dir)?;
        let record = crate::simulation::RunRecord::of_decimated(
            &outcome,
            dir,
            crate::safety::budget::MAX_FIGURE_POINTS,
        )?;
        let files = crate::plot::plot_record(&record)?;
        text += &format!(
            "  wrote log.csv, signals.json, summary.json and {} figures into {}\n",
            files.len(),
            dir.display()
        );
    }
    super::run::finish(
        &outcome.summary,
        text,
        out.unwrap_or(std::path::Path::new(".")),
    )
}
