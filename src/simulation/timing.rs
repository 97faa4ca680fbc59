//! The timing of a run, derived once and carried: the plant step `h`, the plant steps per
//! control period `n`, and the control period `T = n h` that follows from them.
//!
//! Three different counts are called "steps" or "substeps" in simulators; mobman gives each
//! its own name (docs/DESIGN.md, "Three kinds of step"):
//!
//! - **plant steps per control period** ([`Timing::steps_per_period`]): how many times the
//!   plant steps between two controller updates (`[simulation] control_period / plant_step`);
//! - **Rapier's solver substeps** (`[rapier] solver_substeps`, `RapierSettings::solver_substeps`):
//!   how many substeps Rapier's TGS solver splits one plant step into;
//! - **the slip plant's RK4 substeps** (`Slip::rk4_substeps`, logged as `slip_substeps`): how
//!   many RK4 substeps one slip-plant step takes so that a stiff tyre stays stable.

/// Why a timing cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimingError {
    /// A time that must be positive and finite is not.
    #[error("{what} = {value}: give a positive time in seconds")]
    NotPositive {
        /// Which time (`plant_step`, `control_period`).
        what: &'static str,
        /// Its value, s.
        value: f64,
    },
    /// The control period is not a whole number of plant steps.
    #[error("control_period = {control_period} s is not a whole multiple of plant_step = {plant_step} s")]
    NotWholeMultiple {
        /// The control period, s.
        control_period: f64,
        /// The plant step, s.
        plant_step: f64,
    },
    /// No plant step in a control period.
    #[error("a control period of 0 plant steps: give at least 1")]
    NoSteps,
}

/// The plant step and the plant steps per control period of a run; the control period follows
/// from them and is computed here only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    plant_step: f64,
    steps_per_period: usize,
}

impl Timing {
    /// A plant step of `plant_step` seconds, `steps_per_period` of them per control period.
    pub fn new(plant_step: f64, steps_per_period: usize) -> Result<Self, TimingError> {
        if !(plant_step > 0.0 && plant_step.is_finite()) {
            return Err(TimingError::NotPositive {
                what: "plant_step",
                value: plant_step,
            });
        }
        if steps_per_period == 0 {
            return Err(TimingError::NoSteps);
        }
        Ok(Self {
            plant_step,
            steps_per_period,
        })
    }

    /// The controller at every plant step.
    pub fn every_step(plant_step: f64) -> Result<Self, TimingError> {
        Self::new(plant_step, 1)
    }

    /// From a scenario's `[simulation]` times: `control_period` must be a whole multiple of
    /// `plant_step` (within 10⁻⁶ of a plant step).
    pub fn from_periods(control_period: f64, plant_step: f64) -> Result<Self, TimingError> {
        for (what, value) in [
            ("control_period", control_period),
            ("plant_step", plant_step),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(TimingError::NotPositive { what, value });
            }
        }
        let ratio = control_period / plant_step;
        let steps = ratio.round();
        if steps < 1.0 || (ratio - steps).abs() > 1e-6 || steps > usize::MAX as f64 {
            return Err(TimingError::NotWholeMultiple {
                control_period,
                plant_step,
            });
        }
        Self::new(plant_step, steps as usize)
    }

    /// The plant step `h`, s.
    pub fn plant_step(&self) -> f64 {
        self.plant_step
    }

    /// Plant steps per control period `n`.
    pub fn steps_per_period(&self) -> usize {
        self.steps_per_period
    }

    /// The control period `T = n h`, s (the period the controller sees and the log's rows are
    /// spaced by).
    pub fn control_period(&self) -> f64 {
        self.plant_step * self.steps_per_period as f64
    }

    /// Whether a plant stepping by `step` seconds runs at this timing (bit-equal steps: a
    /// plant built from this timing's [`Timing::plant_step`]).
    pub fn matches_plant_step(&self, step: f64) -> bool {
        step == self.plant_step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_control_period_is_a_whole_number_of_plant_steps() {
        let t = Timing::from_periods(0.003, 0.001).expect("3 steps");
        assert_eq!(t.steps_per_period(), 3);
        assert_eq!(t.control_period(), 0.001 * 3.0);
        assert_eq!(
            Timing::from_periods(0.0015, 0.001),
            Err(TimingError::NotWholeMultiple {
                control_period: 0.0015,
                plant_step: 0.001
            })
        );
        assert!(matches!(
            Timing::from_periods(1e-3, -1e-3),
            Err(TimingError::NotPositive {
                what: "plant_step",
                ..
            })
        ));
        assert!(Timing::from_periods(1e-3, f64::NAN).is_err());
        assert!(Timing::from_periods(1e300, 1e-300).is_err());
        assert_eq!(Timing::new(1e-3, 0), Err(TimingError::NoSteps));
    }
}
