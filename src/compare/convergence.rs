//! Is the Rapier plant's answer the solver's or the physics'? [`rapier_convergence`] runs a
//! scenario on the Rapier plant at its settings and again at four times its solver substeps
//! (each a quarter of the plant step), and reports how far the two runs move apart: the platform's path, its
//! heading and the end effector. A converged contact solve gives the same answer at both.

use crate::log::{Axis, SignalKind};
use crate::plant::PlantKind;
use crate::simulation::{summary::vectors, RunFailure, RunOutcome, Scenario, ScenarioError};
use serde::Serialize;

/// How far a scenario's Rapier run moves when its solver substeps are multiplied by four.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Convergence {
    /// The scenario.
    pub scenario: String,
    /// Rapier's solver substeps in the scenario's run and in the finer one.
    pub solver_substeps: [usize; 2],
    /// Simulated time compared, s.
    pub duration: f64,
    /// Largest distance between the two platforms' root frames, m.
    pub platform: f64,
    /// Largest difference of heading, rad.
    pub heading: f64,
    /// Largest distance between the two end effectors, m (none without an arm).
    pub end_effector: Option<f64>,
    /// Why a run stopped early, if one did (the comparison then covers what both ran).
    pub failures: Vec<RunFailure>,
    /// The robot's stability at rest where it starts, on the scenario's ground (none without
    /// a support polygon).
    pub at_rest: Option<RestingStability>,
}

/// The stability at rest where a scenario's robot starts (its `[terrain]`'s gravity).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RestingStability {
    /// The centre of mass's distance inside the support polygon along gravity, m (negative:
    /// outside).
    pub center_of_mass_margin: f64,
    /// The force-angle measure β, N m (negative: it tips).
    pub force_angle: f64,
    /// The critical edge's angle θ, rad.
    pub angle: f64,
    /// The critical edge's two supports.
    pub edge: [String; 2],
}

impl RestingStability {
    /// That of `scenario`'s plant model at its initial state.
    pub fn of(scenario: &Scenario) -> Option<Self> {
        let model = &scenario.plant_model;
        let supports = crate::stability::Supports::of(&scenario.description, model);
        let mut data = crate::model::Data::new(model);
        let (margin, s) =
            crate::check::resting_stability(model, &mut data, &supports, &scenario.q0)?;
        Some(Self {
            center_of_mass_margin: margin,
            force_angle: s.margin,
            angle: s.angle,
            edge: s.edge.map(|k| supports.names[k].clone()),
        })
    }
}

impl Convergence {
    /// A short printed report.
    pub fn text(&self) -> String {
        let mm = |x: f64| format!("{:.3} mm", x * 1e3);
        let mut out = format!(
            "{}: the Rapier plant at {} and at {} solver substeps over {:.3} s\n",
            self.scenario, self.solver_substeps[0], self.solver_substeps[1], self.duration
        );
        out += &format!("  platform path apart by at most {}\n", mm(self.platform));
        out += &format!(
            "  heading apart by at most {:.3} mrad\n",
            self.heading * 1e3
        );
        if let Some(e) = self.end_effector {
            out += &format!("  end effector apart by at most {}\n", mm(e));
        }
        for f in &self.failures {
            out += &format!("  a run stopped early: {f}\n");
        }
        if let Some(r) = &self.at_rest {
            out += &format!(
                "  at rest where it starts: centre of mass {} inside the support polygon, \
                 force-angle margin {:.3} N m (θ = {:.4} rad about {}–{})\n",
                mm(r.center_of_mass_margin),
                r.force_angle,
                r.angle,
                r.edge[0],
                r.edge[1]
            );
        }
        out
    }
}

/// Runs `scenario` on the Rapier plant at its own solver substeps and at four times as many, for at
/// most `duration` s (all of it: `None`), and measures how far the runs move apart.
pub fn rapier_convergence(
    scenario: &Scenario,
    duration: Option<f64>,
) -> Result<Convergence, ScenarioError> {
    let base = scenario.config.plants.rapier.solver_substeps;
    let run = |solver_substeps: usize| -> Result<RunOutcome, ScenarioError> {
        let mut variant = scenario.clone();
        variant.config.plants.rapier.solver_substeps = solver_substeps;
        if let Some(d) = duration {
            let s = &mut variant.config.simulation;
            s.duration = s.duration.min(d.max(s.control_period));
        }
        variant.run(PlantKind::Rapier, false)
    };
    let (a, b) = (run(base)?, run(4 * base)?);
    let n = a.log.rows.len().min(b.log.rows.len());
    let column = |o: &RunOutcome, name: &str| o.schema.index_of_name(name);
    let (mut platform, mut heading): (f64, f64) = (0.0, 0.0);
    if let (Some(xa), Some(ya), Some(ta), Some(xb), Some(yb), Some(tb)) = (
        column(&a, "base_x"),
        column(&a, "base_y"),
        column(&a, "base_yaw"),
        column(&b, "base_x"),
        column(&b, "base_y"),
        column(&b, "base_yaw"),
    ) {
        for (ra, rb) in a.log.rows[..n].iter().zip(&b.log.rows[..n]) {
            platform = platform.max((ra[xa] - rb[xb]).hypot(ra[ya] - rb[yb]));
            heading = heading.max((ra[ta] - rb[tb]).abs());
        }
    }
    let has_arm = scenario.plant_model.end_effector.is_some();
    let end_effector = has_arm.then(|| {
        let ee =
            |o: &RunOutcome| vectors(&o.log, &o.schema, |axis| SignalKind::EndEffector { axis });
        let (ea, eb) = (ee(&a), ee(&b));
        ea.iter()
            .zip(&eb)
            .take(n)
            .map(|(p, q)| {
                Axis::ALL
                    .iter()
                    .map(|&k| (p[k.index()] - q[k.index()]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max)
    });
    let t = a.schema.index_of(&SignalKind::Time);
    let duration = t.map_or(0.0, |t| {
        a.log.rows.get(n.wrapping_sub(1)).map_or(0.0, |r| r[t])
    });
    Ok(Convergence {
        scenario: scenario.config.name.clone(),
        solver_substeps: [base, 4 * base],
        duration,
        platform,
        heading,
        end_effector,
        failures: [a.summary.failure, b.summary.failure]
            .into_iter()
            .flatten()
            .collect(),
        at_rest: RestingStability::of(scenario),
    })
}
