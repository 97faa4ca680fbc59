//! Open-loop integration of the analytic plant with constant torques, with its energy balance
//! (`mobman step`): the change of mechanical energy must equal the work of the torques.

use super::config::DivergenceBounds;
use crate::log::named_values;
use crate::model::Model;
use crate::plant::{Analytic, PlantError};
use nalgebra::DVector;

/// One printed row of an open-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyRow {
    /// Time, s.
    pub time: f64,
    /// Platform position (root frame origin), m.
    pub x: f64,
    /// Platform position, m.
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
    /// Change of kinetic plus potential energy since t = 0, J.
    pub energy_change: f64,
    /// Work of the torques since t = 0 (Σ τ Δq over the steps), J.
    pub work: f64,
}

/// Integrates the analytic plant of `model` from the zero configuration with reduced rates
/// `nu` under constant `torques` for the whole steps of `dt` that fit in `duration`, and
/// returns a row every `every` seconds (and the last). A state whose rates pass the robot's
/// divergence bounds ends the integration with [`PlantError::Diverged`].
pub fn energy_balance(
    model: &Model,
    torques: &DVector<f64>,
    nu: &DVector<f64>,
    duration: f64,
    dt: f64,
    every: f64,
) -> Result<Vec<EnergyRow>, PlantError> {
    let mut plant = Analytic::new(model.clone(), model.neutral(), nu.clone(), dt)?;
    plant.set_torques(torques.as_slice())?;
    let steps = (duration / dt + 1e-9).floor() as usize;
    let every_steps = ((every / dt).round() as usize).max(1);
    let e0 = plant.energy();
    let mut work = 0.0;
    let row = |plant: &mut Analytic, work: f64| {
        let q = plant.q().clone();
        EnergyRow {
            time: plant.time(),
            x: q[0],
            y: q[1],
            yaw: q[2],
            energy_change: plant.energy() - e0,
            work,
        }
    };
    let mut rows = vec![row(&mut plant, 0.0)];
    let mut before = DVector::zeros(model.nu());
    let bounds = DivergenceBounds::for_model(model);
    for k in 1..=steps {
        if super::interrupt::interrupted() {
            return Err(PlantError::Engine {
                reason: format!(
                    "interrupted by a signal (Ctrl-C or SIGTERM) at t = {:.4} s",
                    plant.time()
                ),
            });
        }
        for (i, &c) in model.reduced_coordinates.iter().enumerate() {
            before[i] = plant.q()[c];
        }
        plant.step()?;
        let v = plant.v();
        // The coordinate furthest past its bound names the culprit.
        let worst = v
            .iter()
            .enumerate()
            .map(|(i, x)| (i, *x, x.abs() / bounds.rates[i]))
            .fold(None, |best: Option<(usize, f64, f64)>, c| match best {
                Some(b) if b.2 >= c.2 || c.2.is_nan() => Some(b),
                _ => Some(c),
            })
            .filter(|w| w.2 > 1.0 || w.2.is_nan());
        if let Some((i, x, _)) = worst {
            return Err(PlantError::Diverged {
                time: plant.time(),
                quantity: format!("{}_rate", model.coordinate_names[i]),
                value: x,
                bound: bounds.rates[i],
                derivation: bounds.derivation.clone(),
                configuration: named_values(&model.coordinate_names, plant.q()),
            });
        }
        for (i, &c) in model.reduced_coordinates.iter().enumerate() {
            work += torques[i] * (plant.q()[c] - before[i]);
        }
        if k % every_steps == 0 || k == steps {
            rows.push(row(&mut plant, work));
        }
    }
    Ok(rows)
}
