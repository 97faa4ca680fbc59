//! Stability-aware control: a guard around any trajectory-tracking controller that slows its
//! task when the robot's tip-over margin would fall below a floor `m` (`stability_margin = m`
//! in a scenario's `[controller]` table).
//!
//! Every control step the guard predicts, on the controller's own nominal model, the
//! force-angle margin β ([`crate::stability`]) of the motion the torques command,
//!
//! `ν' = M_r⁻¹ (τ − h_r)` (the reduced dynamics),  `a = S ν' + S' ν`,
//!
//! the ground's wrench from the full model's inverse dynamics at `(q, v, a)` and its split over
//! the supports, exactly as the planar plants compute it (`β_dyn`, logged as
//! `predicted_margin`), and β of the robot held still where it is (gravity alone, `β_rest`,
//! logged as `rest_margin`). The task's clock runs at the rate
//!
//! `s* = clamp(((β_rest − m) / b − 1/4) / (3/4), 0, 1)`,  `s'' = ω² (s* − s) − 2 ω s'`,
//! `s ∈ [0, 1]`:
//!
//! full speed while β_rest ≥ m + b, halted at β_rest ≤ m + b/4, with the band `b = m` and a
//! critically damped filter of `ω = 1/T = 10 rad/s`. Why these choices (each measured on
//! `tests/data/tippy_arm2_reach.toml`):
//!
//! - the rate follows `β_rest`, not `β_dyn`: braking a forward reach moves the centre of pressure
//!   forward, so a rate driven by the dynamic margin brakes harder the more it brakes (a limit
//!   cycle of the rate); the quarter band of headroom covers the slowed motion's dynamic share
//!   and a contact plant's compliance;
//! - `s'` is a filter state: a step of the rate would step the commanded acceleration (and while
//!   the rate followed the dynamic margin, a first-order filter's `s'` answered at once to the
//!   margin that `s' dy/dτ` changes, a loop that diverged in a few steps).
//!
//! The closed loop
//! evaluates the trajectory at the task's time `τ` (`τ' = s`) with the reference's rates scaled
//! by the chain rule, `y_d' = s dy/dτ`, `y_d'' = s² d²y/dτ² + s' dy/dτ`
//! ([`crate::simulation::run`]): the task is slowed or halted, never bent, and the delay is
//! logged (`task_rate`, `task_delay`) and summarised (`task_delay` in `summary.json`).
//!
//! A redundant task-space controller also uses its null space first (drive the platform rather
//! than reach: [`super::TaskSpace`]'s margin gradient); the guard slows what the redundancy could
//! not keep.

use super::{ControlError, Controller};
use crate::log::{RowSink, SchemaBuilder, SignalId, SignalKind};
use crate::model::{Data, Model};
use crate::nonholonomic::{reduced_dynamics, ReducedData};
use crate::sensing::Sensed;
use crate::stability::{Assessor, GroundReaction, SplitScratch, Supports};
use crate::trajectory::Desired;
use nalgebra::{DMatrix, DVector, Vector2};

/// The task halts at `β = m + HALT_HEADROOM · b`: a quarter of the band kept for what the rate's
/// margin at rest does not see (the slowed motion's own dynamics, a contact plant's compliance).
pub const HALT_HEADROOM: f64 = 0.25;

/// Time constant T = 1/ω of the task rate's critically damped filter, s.
pub const TASK_RATE_FILTER: f64 = 0.1;

/// The margin predictor of the guard (also used by the task-space controller's null-space
/// term): the force-angle margin of a commanded motion on the nominal model.
pub(crate) struct MarginPredictor {
    model: Model,
    data: Data,
    reduced: ReducedData,
    supports: Supports,
    assessor: Assessor,
    reaction: GroundReaction,
    flat: Vec<Vector2<f64>>,
    split: SplitScratch,
    nu_dot: DVector<f64>,
    acceleration: DVector<f64>,
    zeros: DVector<f64>,
    mass: DMatrix<f64>,
}

impl MarginPredictor {
    /// The predictor for `model` on `supports`; an error if they span no polygon.
    pub(crate) fn new(model: Model, supports: Supports) -> Result<Self, ControlError> {
        let hull = crate::stability::convex_hull(&supports.points);
        if hull.len() < 3 {
            return Err(ControlError::Unsuitable {
                reason: format!(
                    "stability_margin needs a support polygon, but the supports of {} ({}) are \
                     collinear: declare the casters (`supports = [{{ link, xyz, radius }}]` in \
                     the robot's roles) or remove stability_margin",
                    model.name,
                    supports.names.join(", ")
                ),
            });
        }
        Ok(Self {
            data: Data::new(&model),
            reduced: ReducedData::new(&model),
            assessor: Assessor::default(),
            reaction: GroundReaction::default(),
            flat: Vec::new(),
            split: SplitScratch::default(),
            nu_dot: DVector::zeros(model.nu()),
            acceleration: DVector::zeros(model.nv()),
            zeros: DVector::zeros(model.nv()),
            mass: DMatrix::zeros(model.nu(), model.nu()),
            supports,
            model,
        })
    }

    /// β of the robot at rest at `q` (gravity alone), N m; −∞ if the split fails.
    pub(crate) fn at_rest(&mut self, q: &DVector<f64>) -> f64 {
        crate::stability::planar_ground_reaction(
            &self.model,
            &mut self.data,
            &self.supports,
            (q, &self.zeros, &self.zeros),
            (&mut self.flat, &mut self.split),
            &mut self.reaction,
        );
        self.assessor
            .assess(&self.reaction)
            .map_or(f64::NEG_INFINITY, |s| s.margin)
    }

    /// β of the motion the reduced torques `tau` command at the sensed state, N m (−∞ when the
    /// reduced mass matrix cannot be factored).
    pub(crate) fn commanded(&mut self, sensed: &Sensed, tau: &DVector<f64>) -> f64 {
        let (q, nu) = (&sensed.q, &sensed.nu);
        reduced_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
        self.nu_dot.copy_from(tau);
        self.nu_dot -= &self.reduced.bias;
        // M_r factored in a kept buffer: a guarded step allocates nothing.
        self.mass.copy_from(&self.reduced.mass_matrix);
        let mass = std::mem::replace(&mut self.mass, DMatrix::zeros(0, 0));
        let Some(chol) = nalgebra::Cholesky::new(mass) else {
            self.mass = self.reduced.mass_matrix.clone();
            return f64::NEG_INFINITY;
        };
        chol.solve_mut(&mut self.nu_dot);
        self.mass = chol.unpack();
        self.acceleration.copy_from(&self.reduced.basis_rate);
        self.acceleration
            .gemv(1.0, &self.reduced.basis, &self.nu_dot, 1.0);
        crate::stability::planar_ground_reaction(
            &self.model,
            &mut self.data,
            &self.supports,
            (q, &self.reduced.velocity, &self.acceleration),
            (&mut self.flat, &mut self.split),
            &mut self.reaction,
        );
        if self.reaction.infeasible {
            // The supports cannot hold it: report the measure's sign (negative) all the same.
            return self
                .assessor
                .assess(&self.reaction)
                .map_or(f64::NEG_INFINITY, |s| s.margin.min(0.0));
        }
        self.assessor
            .assess(&self.reaction)
            .map_or(f64::NEG_INFINITY, |s| s.margin)
    }
}

/// A controller whose task slows when the predicted tip-over margin nears `margin`.
pub struct StabilityGuard {
    inner: Box<dyn Controller>,
    predictor: MarginPredictor,
    /// The floor m and the band b, N m.
    margin: f64,
    band: f64,
    /// The task rate s now and its rate of change s', 1/s.
    rate: f64,
    rate_change: f64,
    /// The predicted margins of the last step, N m.
    predicted: f64,
    at_rest: f64,
    /// The task's delay behind the clock for the next step, s.
    delay: f64,
    /// The clock the step just controlled used (its log row).
    used: super::TaskClock,
    signals: Option<[SignalId; 4]>,
}

impl StabilityGuard {
    /// Guards `inner` (whose nominal model is `model`) to keep the margin above `margin` N m on
    /// the robot's `supports`.
    pub fn new(
        inner: Box<dyn Controller>,
        model: Model,
        supports: Supports,
        margin: f64,
    ) -> Result<Self, ControlError> {
        if !(margin > 0.0 && margin.is_finite()) {
            return Err(ControlError::Unsuitable {
                reason: format!(
                    "stability_margin must be a force-angle margin > 0 N m, not {margin} (`mobman \
                     check` prints the robot's margin at rest; a fifth to a third of it is a start)"
                ),
            });
        }
        Ok(Self {
            inner,
            predictor: MarginPredictor::new(model, supports)?,
            margin,
            band: margin,
            rate: 1.0,
            rate_change: 0.0,
            predicted: f64::NAN,
            at_rest: f64::NAN,
            delay: 0.0,
            used: super::TaskClock::ON_TIME,
            signals: None,
        })
    }
}

impl Controller for StabilityGuard {
    fn control_into(
        &mut self,
        sensed: &Sensed,
        desired: &Desired,
        period: f64,
        torques: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        self.inner.control_into(sensed, desired, period, torques)?;
        // This step's reference was at `delay`; over the period the task's time advances by
        // s · period, so it falls (1 − s) · period further behind.
        self.used = self.task_clock();
        self.delay += (1.0 - self.rate) * period;
        self.predicted = self.predictor.commanded(sensed, torques);
        self.at_rest = self.predictor.at_rest(&sensed.q);
        // The rate follows the margin at rest: braking a forward reach moves the centre of
        // pressure forward, so a rate driven by the dynamic margin brakes harder the more it
        // brakes (a limit cycle measured on tests/data/tippy_arm2_reach.toml).
        let beta = self.at_rest;
        let target = (((beta - self.margin) / self.band - HALT_HEADROOM) / (1.0 - HALT_HEADROOM))
            .clamp(0.0, 1.0);
        // A critically damped second-order filter (semi-implicit Euler): s' is a state, so the
        // reference's acceleration term s' dy/dτ never steps.
        let w = 1.0 / TASK_RATE_FILTER;
        self.rate_change += period * (w * w * (target - self.rate) - 2.0 * w * self.rate_change);
        self.rate += period * self.rate_change;
        if self.rate >= 1.0 {
            self.rate = 1.0;
            self.rate_change = self.rate_change.min(0.0);
        } else if self.rate <= 0.0 {
            self.rate = 0.0;
            self.rate_change = self.rate_change.max(0.0);
        }
        Ok(())
    }

    fn task_clock(&self) -> super::TaskClock {
        super::TaskClock {
            delay: self.delay,
            rate: self.rate,
            rate_change: self.rate_change,
        }
    }

    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.inner.declare_signals(schema);
        self.signals = Some([
            schema.declare("task_rate", "1", SignalKind::Internal),
            schema.declare("task_delay", "s", SignalKind::Internal),
            schema.declare("predicted_margin", "N m", SignalKind::Internal),
            schema.declare("rest_margin", "N m", SignalKind::Internal),
        ]);
    }

    fn write_signals(&self, row: &mut RowSink) {
        self.inner.write_signals(row);
        if let Some([rate, delay, predicted, rest]) = self.signals {
            row.write(rate, self.used.rate);
            row.write(delay, self.used.delay);
            row.write(predicted, self.predicted);
            row.write(rest, self.at_rest);
        }
    }

    fn tracks(&self) -> crate::log::Tracking {
        self.inner.tracks()
    }

    fn notes(&self) -> Vec<String> {
        self.inner.notes()
    }
}
