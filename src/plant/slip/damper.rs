//! The tyres' carcass damper solved implicitly, for light wheels on a tyre made for the robot's
//! mass (`build.rs`, `rk4_substeps_for`): the damper `c u'` with `u' = −v_s − (V/σ) u` acts on
//! the contact's slip velocity `v_s` with a rate `c / m_w` (`m_w = I_w / r²`) that on the
//! published 24 kg Stretch's 5e-5 kg m² wheels is 47 000 per second, 19 RK4 substeps a 1 ms step.
//!
//! At each substep's first stage, backward Euler on the damper and the joints' `<dynamics>`
//! together: with `J_s` the rows that give each wheel's slip velocity (forward, lateral) from the
//! free rates, `D = diag(φ c)` (φ Dugoff's scale at the current state) and `f` the explicit
//! generalized force (the damper's `−J_sᵀ D J_s w` in it), the damper's implicit step is
//!
//! `(M + h J_sᵀ D J_s)(w⁺ − w) = h f`,
//!
//! whose mass matrix the joints' resistance is then solved with (`JointResistance`, the same
//! law as every plant's): the two stiff dissipations see each other. The slip velocities
//! `v⁺ = J_s w⁺` at the substep's end are held by every stage of the substep, for the damper
//! and the deflection's rate, so the force is still Dugoff's of `k u + c u'` and the stiff mode
//! is integrated as backward Euler integrates it: stable at any step, first order in it.

use crate::model::Model;
use crate::plant::{JointResistance, ResistanceNotConverged};
use nalgebra::{DMatrix, DVector};

/// The damper's prediction and its scratch (a step allocates nothing).
#[derive(Default)]
pub(super) struct CarcassDamper {
    /// Whether the tyres' slip velocities are the held `held` (the stages of a substep).
    pub(super) use_held: bool,
    /// Whether the tyre pass records `current`, `rows` and `damping` (the explicit pass).
    pub(super) record: bool,
    /// The predicted slip velocities at the substep's end, per wheel (forward, lateral), m/s.
    pub(super) held: Vec<[f64; 2]>,
    /// Recorded by the explicit first-stage pass: the slip velocities (for reports), the rows
    /// `J_s` (over the full coordinates, two per wheel), the damping `φ c` of each row, the
    /// free mass matrix and the explicit generalized force.
    pub(super) current: Vec<[f64; 2]>,
    pub(super) rows: DMatrix<f64>,
    pub(super) damping: Vec<f64>,
    mass: DMatrix<f64>,
    force: DVector<f64>,
    free_rows: DMatrix<f64>,
    acceleration: DVector<f64>,
}

/// Why the prediction failed.
pub(super) enum PredictError {
    /// `M + h J_sᵀ D J_s` is not positive definite.
    Singular,
    /// The joints' resistance found no consistent set.
    Resistance(ResistanceNotConverged),
}

impl CarcassDamper {
    /// Sized for `wheels` wheels, `nv` coordinates and `nw` free rates.
    pub(super) fn new(wheels: usize, nv: usize, nw: usize) -> Self {
        let n = 2 * wheels;
        Self {
            use_held: false,
            record: false,
            held: vec![[0.0; 2]; wheels],
            current: vec![[0.0; 2]; wheels],
            rows: DMatrix::zeros(n, nv),
            damping: vec![0.0; n],
            mass: DMatrix::zeros(nw, nw),
            force: DVector::zeros(nw),
            free_rows: DMatrix::zeros(n, nw),
            acceleration: DVector::zeros(nw),
        }
    }

    /// Records the free mass matrix and the explicit generalized force of the recording pass.
    pub(super) fn record_dynamics(&mut self, mass: &DMatrix<f64>, force: &DVector<f64>) {
        self.mass.copy_from(mass);
        self.force.copy_from(force);
    }

    /// Predicts `held` from the recorded pass at the free rates `w` (`basis` is `P` of
    /// `v = P w`, `None` for the identity) over the substep `h`, solving the joints'
    /// resistance with the damper's mass matrix (its force is then held for the stages).
    pub(super) fn predict(
        &mut self,
        basis: Option<&DMatrix<f64>>,
        w: &DVector<f64>,
        h: f64,
        resistance: Option<&mut JointResistance>,
        (time, model): (f64, &Model),
    ) -> Result<(), PredictError> {
        match basis {
            Some(p) => self.rows.mul_to(p, &mut self.free_rows),
            None => self.free_rows.copy_from(&self.rows),
        }
        // Backward Euler on the damper: M a = f_rest − J_sᵀ D J_s (w + h a), that is
        // (M + h J_sᵀ D J_s) a = f_rest − J_sᵀ D v = f, the explicit force as recorded (its
        // damper force −D v at the current slip v = J_s w).
        let nw = self.mass.nrows();
        for (i, &d) in self.damping.iter().enumerate() {
            for a in 0..nw {
                let ra = self.free_rows[(i, a)];
                if ra == 0.0 {
                    continue;
                }
                for b in 0..nw {
                    self.mass[(a, b)] += h * ra * d * self.free_rows[(i, b)];
                }
            }
        }
        self.acceleration.copy_from(&self.force);
        if !crate::nonholonomic::cholesky_factor_in_place(&mut self.mass) {
            return Err(PredictError::Singular);
        }
        crate::nonholonomic::cholesky_substitute(&self.mass, &mut self.acceleration);
        if let Some(resistance) = resistance {
            resistance
                .solve(&self.mass, w, &mut self.acceleration, h, time, model)
                .map_err(PredictError::Resistance)?;
        }
        for (k, held) in self.held.iter_mut().enumerate() {
            for (direction, value) in held.iter_mut().enumerate() {
                let row = self.free_rows.row(2 * k + direction);
                *value = (0..nw)
                    .map(|a| row[a] * (w[a] + h * self.acceleration[a]))
                    .sum();
            }
        }
        Ok(())
    }
}
