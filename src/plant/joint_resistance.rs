//! The joints' `<dynamics>` damping `d` and dry friction `f`, integrated over a plant step as
//! every plant integrates them (docs/plants.md, "Joint damping and friction"): implicit in the
//! velocity, with exact Coulomb friction.
//!
//! Over a step `h` from the free rates `w` with the free acceleration `a = M⁻¹ (τ − b)` (the
//! rigid bodies and the torques only), the joint rates `u = J w⁺` at the step's end and the
//! resistance `r` satisfy
//!
//! `M (w⁺ − w − h a) = −h Jᵀ r`,  `r_i = d_i u_i + f_i s_i`,  `s_i = sign(u_i)`, `s_i ∈ [−1, 1]`
//! where `u_i = 0`,
//!
//! the optimality conditions of the strictly convex problem
//! `min ½ ‖w⁺ − w − h a‖²_M + h Σ_i (½ d_i u_i² + f_i |u_i|)`: backward Euler in the damping
//! (stable at any `d`, as Rapier's own multibody damping), and friction as a constraint whose
//! impulse is bounded by `h f_i`, so that a joint held by less than its friction stays exactly
//! still (stiction) and one driven by more slides against exactly `f_i`. The force `r` is then
//! held over the step's stages, like a torque; the Rapier plant has the same law from its
//! implicit damping and a velocity motor capped at `f` (`JointFriction::Coulomb`).
//!
//! With `λ = h r` the impulses and `W = J M⁻¹ Jᵀ` (the Delassus matrix of the joints),
//! `u = u* − W λ` with `u* = J (w + h a)`. A sticking joint has `(W λ)_i = u*_i` and
//! `|λ_i| ≤ h f_i`; a sliding one `λ_i + h d_i (W λ)_i = h d_i u*_i + h f_i s_i` with
//! `s_i u_i > 0`. The sets are found by projected Gauss–Seidel, then made exact by block
//! pivoting (solve the linear system of the guessed sets, move the joints that violate their
//! set, repeat), which ends in a few solves; a joint without friction always slides.

use crate::log::named_values;
use crate::model::{Model, FIRST_JOINT};
use nalgebra::{DMatrix, DVector};

/// Projected Gauss–Seidel sweeps that guess the sticking and sliding joints.
const GUESS_SWEEPS: usize = 8;
/// Rounds of block pivoting before the solve is declared unconverged.
const PIVOTING_ROUNDS: usize = 64;
/// Relative slack of the sets' inequalities (rounding of the linear solve).
const SLACK: f64 = 1e-9;

/// One joint with `<dynamics>`: its coordinate, the free rate it follows (`u = factor · w_c`)
/// and its damping and friction.
#[derive(Clone, Debug)]
struct Resisted {
    coordinate: usize,
    column: usize,
    factor: f64,
    damping: f64,
    friction: f64,
    /// A drivetrain's damping on top of `damping` for the coming steps (`Plant::set_drive_damping`).
    drive_damping: f64,
}

impl Resisted {
    /// The damping the step integrates: the joint's and its drivetrain's.
    fn total_damping(&self) -> f64 {
        self.damping + self.drive_damping
    }
}

/// The resistance solve of one plant, with its scratch (a step allocates nothing).
#[derive(Clone, Debug)]
pub struct JointResistance {
    joints: Vec<Resisted>,
    /// `M⁻¹ e_c` for the free column `c` of each joint, as columns.
    inverse_columns: DMatrix<f64>,
    delassus: DMatrix<f64>,
    free_rates: Vec<f64>,
    impulses: Vec<f64>,
    sliding: Vec<Option<f64>>,
    system: DMatrix<f64>,
    rhs: Vec<f64>,
    unit: DVector<f64>,
    /// The generalized force `−Jᵀ r` on the free rates, held over the step's stages.
    force: DVector<f64>,
}

/// The resistance solve found no consistent set of sticking and sliding joints.
#[derive(Clone, Debug, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[error(
    "at t = {time:.6} s the joints' <dynamics> friction solve did not converge ({joints}); \
     a step this long against friction and damping this large may need a smaller plant_step"
)]
pub struct ResistanceNotConverged {
    /// Simulated time, s.
    pub time: f64,
    /// The joints' rates before the solve, with their names.
    pub joints: String,
}

impl JointResistance {
    /// The solve for the joints of `model` with damping or friction in a plant of `n_free` free
    /// rates whose reduced rates `ν` start at `first_reduced` (0 for the analytic plant's
    /// `ν`, the base's three rates before them in the slip plant's): each joint's rate is its
    /// reduced column times its factor (mimic joints; a joint no column drives cannot move).
    /// `None` when no joint resists.
    pub fn new(model: &Model, n_free: usize, first_reduced: usize) -> Option<Self> {
        Self::covering(model, n_free, first_reduced, false)
    }

    /// [`Self::new`], with every reduced coordinate's joint solved for too when `drives` (a
    /// drivetrain may give it a damping: [`Self::set_drive_damping`]).
    fn covering(model: &Model, n_free: usize, first_reduced: usize, drives: bool) -> Option<Self> {
        let rows = |c: usize| {
            let map = model.reduced_map[c - FIRST_JOINT];
            map.column
                .map(|column| (first_reduced + column, map.factor))
        };
        let joints: Vec<Resisted> = (FIRST_JOINT..model.nv())
            .filter_map(|c| {
                let (damping, friction) = (model.joint_damping[c], model.joint_friction[c]);
                let driven = drives && model.reduced_coordinates.contains(&c);
                if damping <= 0.0 && friction <= 0.0 && !driven {
                    return None;
                }
                let (column, factor) = rows(c)?;
                (factor != 0.0).then_some(Resisted {
                    coordinate: c,
                    column,
                    factor,
                    damping,
                    friction,
                    drive_damping: 0.0,
                })
            })
            .collect();
        if joints.is_empty() {
            return None;
        }
        let k = joints.len();
        Some(Self {
            inverse_columns: DMatrix::zeros(n_free, k),
            delassus: DMatrix::zeros(k, k),
            free_rates: vec![0.0; k],
            impulses: vec![0.0; k],
            sliding: vec![None; k],
            system: DMatrix::zeros(k, k),
            rhs: vec![0.0; k],
            unit: DVector::zeros(n_free),
            force: DVector::zeros(n_free),
            joints,
        })
    }

    /// A plant's `Plant::set_drive_damping`: `damping` (per reduced coordinate, ≥ 0) kept in
    /// `held` and set on `slot`'s solve when it differs from `held` bit for bit; `true` then
    /// (the plant's cached first stage is stale).
    pub fn update_drive_damping(
        slot: &mut Option<Self>,
        held: &mut [f64],
        model: &Model,
        free: (usize, usize),
        damping: &[f64],
    ) -> bool {
        if held
            .iter()
            .zip(damping)
            .all(|(a, b)| a.to_bits() == b.to_bits())
        {
            return false;
        }
        held.copy_from_slice(damping);
        Self::set_drive_damping(slot, model, free, damping);
        true
    }

    /// Sets a drivetrain's extra damping `damping` (per reduced coordinate, ≥ 0) on the
    /// joints of `slot`'s solve for the coming steps, building the solve over every reduced
    /// coordinate's joint first if a damped joint is not in it (once; then nothing allocates).
    pub fn set_drive_damping(
        slot: &mut Option<Self>,
        model: &Model,
        (n_free, first_reduced): (usize, usize),
        damping: &[f64],
    ) {
        let covered = |r: &Self| {
            damping.iter().enumerate().all(|(j, &d)| {
                d == 0.0
                    || r.joints
                        .iter()
                        .any(|joint| joint.coordinate == model.reduced_coordinates[j])
            })
        };
        if !slot.as_ref().is_some_and(covered) {
            if damping.iter().all(|d| *d == 0.0) {
                return;
            }
            let previous = slot.take();
            *slot = Self::covering(model, n_free, first_reduced, true);
            // The previous solve's impulses stay the first guess of the joints it had.
            if let (Some(new), Some(old)) = (slot.as_mut(), previous) {
                for (i, joint) in new.joints.iter().enumerate() {
                    if let Some(k) = old
                        .joints
                        .iter()
                        .position(|o| o.coordinate == joint.coordinate)
                    {
                        new.impulses[i] = old.impulses[k];
                    }
                }
                new.force.copy_from(&old.force);
            }
        }
        if let Some(r) = slot.as_mut() {
            for joint in &mut r.joints {
                joint.drive_damping = model
                    .reduced_coordinates
                    .iter()
                    .position(|&c| c == joint.coordinate)
                    .map_or(0.0, |j| damping[j]);
            }
        }
    }

    /// The generalized force `−Jᵀ r` of the last solve on the free rates (zero before the
    /// first), to be added to the torques of the step's later stages.
    pub fn force(&self) -> &DVector<f64> {
        &self.force
    }

    /// Solves the step's resistance at free rates `rates` and free acceleration
    /// `acceleration` (`M⁻¹ (τ − b)`, `M` factored by `cholesky_factor_in_place` in `factor`),
    /// holds its force ([`Self::force`]) and adds `M⁻¹` of it to `acceleration`.
    pub fn solve(
        &mut self,
        factor: &DMatrix<f64>,
        rates: &DVector<f64>,
        acceleration: &mut DVector<f64>,
        h: f64,
        time: f64,
        model: &Model,
    ) -> Result<(), ResistanceNotConverged> {
        let k = self.joints.len();
        for (i, joint) in self.joints.iter().enumerate() {
            self.unit.fill(0.0);
            self.unit[joint.column] = 1.0;
            crate::nonholonomic::cholesky_substitute(factor, &mut self.unit);
            self.inverse_columns.set_column(i, &self.unit);
            self.free_rates[i] =
                joint.factor * (rates[joint.column] + h * acceleration[joint.column]);
        }
        for i in 0..k {
            for j in 0..k {
                let (a, b) = (&self.joints[i], &self.joints[j]);
                self.delassus[(i, j)] = a.factor * self.inverse_columns[(a.column, j)] * b.factor;
            }
        }
        // The previous step's impulses are the first guess (the same motion, nearly).
        self.guess(h);
        if !self.pivot(h) {
            return Err(ResistanceNotConverged {
                time,
                joints: self.rates_named(model),
            });
        }
        self.force.fill(0.0);
        for (i, joint) in self.joints.iter().enumerate() {
            let r = self.impulses[i] / h;
            self.force[joint.column] -= joint.factor * r;
            acceleration.axpy(-joint.factor * r, &self.inverse_columns.column(i), 1.0);
        }
        Ok(())
    }

    /// Projected Gauss–Seidel sweeps from the current impulses; the sets they end in.
    fn guess(&mut self, h: f64) {
        let k = self.joints.len();
        for _ in 0..GUESS_SWEEPS {
            for i in 0..k {
                let w = self.delassus[(i, i)];
                let mut b = self.free_rates[i];
                for j in 0..k {
                    if j != i {
                        b -= self.delassus[(i, j)] * self.impulses[j];
                    }
                }
                let joint = &self.joints[i];
                let cap = w * h * joint.friction;
                self.impulses[i] = if b.abs() <= cap {
                    b / w
                } else {
                    let d = joint.total_damping();
                    let u = (b - b.signum() * cap) / (1.0 + w * h * d);
                    h * (d * u + joint.friction * b.signum())
                };
            }
        }
        for (i, joint) in self.joints.iter().enumerate() {
            let bound = h * joint.friction;
            self.sliding[i] = if joint.friction > 0.0 && self.impulses[i].abs() < bound {
                None
            } else {
                Some(if self.impulses[i] < 0.0 { -1.0 } else { 1.0 })
            };
        }
    }

    /// Block pivoting from the guessed sets: `true` once the impulses satisfy every joint's
    /// set exactly (to rounding).
    fn pivot(&mut self, h: f64) -> bool {
        let k = self.joints.len();
        for _ in 0..PIVOTING_ROUNDS {
            for i in 0..k {
                let joint = &self.joints[i];
                match self.sliding[i] {
                    None => {
                        for j in 0..k {
                            self.system[(i, j)] = self.delassus[(i, j)];
                        }
                        self.rhs[i] = self.free_rates[i];
                    }
                    Some(sign) => {
                        let hd = h * joint.total_damping();
                        for j in 0..k {
                            self.system[(i, j)] = hd * self.delassus[(i, j)];
                        }
                        self.system[(i, i)] += 1.0;
                        self.rhs[i] = hd * self.free_rates[i] + h * joint.friction * sign;
                    }
                }
            }
            if !solve_in_place(&mut self.system, &mut self.rhs) {
                return false;
            }
            self.impulses.copy_from_slice(&self.rhs);
            let mut consistent = true;
            for i in 0..k {
                let joint = &self.joints[i];
                let bound = h * joint.friction;
                let scale = self.free_rates[i].abs().max(self.delassus[(i, i)] * bound);
                match self.sliding[i] {
                    None if self.impulses[i].abs() > bound * (1.0 + SLACK) => {
                        self.sliding[i] = Some(self.impulses[i].signum());
                        consistent = false;
                    }
                    Some(sign) if joint.friction > 0.0 => {
                        let u = self.joint_rate(i);
                        if u * sign < -SLACK * scale {
                            self.sliding[i] = None;
                            consistent = false;
                        }
                    }
                    _ => {}
                }
            }
            if consistent {
                return true;
            }
        }
        false
    }

    /// Joint `i`'s rate at the step's end with the current impulses, `u*_i − (W λ)_i`.
    fn joint_rate(&self, i: usize) -> f64 {
        let mut u = self.free_rates[i];
        for (j, lambda) in self.impulses.iter().enumerate() {
            u -= self.delassus[(i, j)] * lambda;
        }
        u
    }

    fn rates_named(&self, model: &Model) -> String {
        let names: Vec<String> = self
            .joints
            .iter()
            .map(|j| model.coordinate_names[j.coordinate].clone())
            .collect();
        named_values(&names, &DVector::from_column_slice(&self.free_rates))
    }
}

/// Solves `a x = b` in place by Gaussian elimination with partial pivoting (`b` becomes `x`;
/// `a` is overwritten). Returns `false` if `a` is singular.
pub(crate) fn solve_in_place(a: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[(i, col)].abs().total_cmp(&a[(j, col)].abs()))
            .unwrap_or(col);
        if a[(pivot, col)] == 0.0 || !a[(pivot, col)].is_finite() {
            return false;
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            b.swap(pivot, col);
        }
        for row in col + 1..n {
            let m = a[(row, col)] / a[(col, col)];
            if m == 0.0 {
                continue;
            }
            for j in col..n {
                a[(row, j)] -= m * a[(col, j)];
            }
            b[row] -= m * b[col];
        }
    }
    for row in (0..n).rev() {
        let mut s = b[row];
        for j in row + 1..n {
            s -= a[(row, j)] * b[j];
        }
        b[row] = s / a[(row, row)];
    }
    true
}
