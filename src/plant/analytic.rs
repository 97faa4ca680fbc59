//! The analytic plant: the reduced dynamics (3.22) integrated by classical RK4 at a fixed step.

use super::{GroundReaction, JointResistance, Plant, PlantError, PlantKind, Sensed, Supports};
use crate::log::named_values as named;
use crate::model::{frame_placement, kinetic_energy, potential_energy, Data, Model};
use crate::nonholonomic::{
    cholesky_solve_in_place, reduced_dynamics, reduced_rigid_dynamics, velocity_from_reduced_into,
    ReducedData,
};
use nalgebra::DVector;

/// State `(q, ν)` of the analytic plant: full coordinates and reduced rates. Velocities are
/// always `q' = S(q) ν`, so the rolling constraint holds exactly.
#[derive(Clone, Debug)]
pub struct Analytic {
    model: Model,
    data: Data,
    reduced: ReducedData,
    time: f64,
    /// Steps taken since the start (the time is their number times the step).
    steps: u64,
    step: f64,
    q: DVector<f64>,
    nu: DVector<f64>,
    torque: DVector<f64>,
    // RK4 stages.
    stage_q: DVector<f64>,
    stage_nu: DVector<f64>,
    dq: [DVector<f64>; 4],
    dnu: [DVector<f64>; 4],
    /// Whether the first stage's rates (`dq[0]`, `dnu[0]`) are those of the current state and
    /// torques (computed for the ground reaction), so the next step reuses them.
    first_stage_ready: bool,
    /// The joints' `<dynamics>` damping and friction, solved implicitly at each step's first
    /// stage and held over the others (`None` when no joint has any).
    resistance: Option<JointResistance>,
    /// A drivetrain's damping on the reduced coordinates (`Plant::set_drive_damping`).
    drive_damping: Vec<f64>,
    /// The supports, once known ([`Analytic::with_supports`]), and scratch for the reaction.
    supports: Option<Supports>,
    acceleration: DVector<f64>,
    flat: Vec<nalgebra::Vector2<f64>>,
    split: crate::stability::SplitScratch,
}

impl Analytic {
    /// A plant at configuration `q` with reduced rates `nu`, integrating with step `step` s.
    ///
    /// # Example
    ///
    /// With no torques and no gravity, the energy of a moving robot stays as it was.
    ///
    /// ```
    /// use mobman::description::Description;
    /// use mobman::model::Model;
    /// use mobman::plant::Analytic;
    /// use nalgebra::DVector;
    ///
    /// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
    /// let model = Model::with_gravity(&Description::from_urdf_file(urdf)?, 0.0);
    /// let nu = DVector::from_column_slice(&[2.0, 1.0, 0.5, 0.0, 0.0]);
    /// let mut plant = Analytic::new(model.clone(), model.neutral(), nu, 1e-3)?;
    /// let e0 = plant.energy();
    /// for _ in 0..1000 {
    ///     plant.step()?;
    /// }
    /// assert!((plant.energy() - e0).abs() < 1e-8 * e0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        model: Model,
        q: DVector<f64>,
        nu: DVector<f64>,
        step: f64,
    ) -> Result<Self, PlantError> {
        super::check_start(&model, &q, &nu, step)?;
        let (n, m) = (model.nv(), model.nu());
        let data = Data::new(&model);
        let reduced = ReducedData::new(&model);
        let resistance = JointResistance::new(&model, m, 0);
        let plant = Self {
            resistance,
            drive_damping: vec![0.0; m],
            data,
            reduced,
            time: 0.0,
            steps: 0,
            step,
            q,
            nu,
            torque: DVector::zeros(m),
            stage_q: DVector::zeros(n),
            stage_nu: DVector::zeros(m),
            dq: std::array::from_fn(|_| DVector::zeros(n)),
            dnu: std::array::from_fn(|_| DVector::zeros(m)),
            first_stage_ready: false,
            supports: None,
            acceleration: DVector::zeros(n),
            flat: Vec::new(),
            split: Default::default(),
            model,
        };
        plant.check_finite()?;
        Ok(plant)
    }

    /// The plant with the robot's supports known, so that it reports its ground reaction
    /// ([`Plant::ground_reaction_into`]).
    pub fn with_supports(mut self, supports: Supports) -> Self {
        self.supports = Some(supports);
        self
    }

    /// The model integrated.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Integration step, s.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// Generalized coordinates.
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Reduced rates `ν`.
    pub fn nu(&self) -> &DVector<f64> {
        &self.nu
    }

    /// Full velocity `v = S(q) ν`.
    pub fn v(&self) -> DVector<f64> {
        let mut v = DVector::zeros(self.model.nv());
        velocity_from_reduced_into(&self.model, &self.q, &self.nu, &mut v);
        v
    }

    /// Sets the torques on the reduced coordinates (the report's `τ_u`: right wheel, left wheel,
    /// arm joints, other joints; N m or N), held over the following steps.
    pub fn set_torques(&mut self, torque: &[f64]) -> Result<(), PlantError> {
        super::check_torques(self.time, torque, &self.model.reduced_names)?;
        // Bit for bit (a −0 torque is not a +0 one for the cached stage).
        if self
            .torque
            .iter()
            .zip(torque)
            .any(|(a, b)| a.to_bits() != b.to_bits())
        {
            self.first_stage_ready = false;
        }
        self.torque.copy_from_slice(torque);
        Ok(())
    }

    /// Reduced accelerations `ν'` at a state, into `out`.
    fn acceleration(
        &mut self,
        which_q: Stage,
        which_nu: Stage,
        out: usize,
    ) -> Result<(), PlantError> {
        let q = match which_q {
            Stage::Current => &self.q,
            Stage::Trial => &self.stage_q,
        };
        let nu = match which_nu {
            Stage::Current => &self.nu,
            Stage::Trial => &self.stage_nu,
        };
        let Some(resistance) = &mut self.resistance else {
            reduced_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
            self.dq[out].copy_from(&self.reduced.velocity);
            let rhs = &mut self.dnu[out];
            rhs.copy_from(&self.torque);
            *rhs -= &self.reduced.bias;
            if !cholesky_solve_in_place(&mut self.reduced.mass_matrix, rhs) {
                return Err(PlantError::Singular {
                    time: self.time,
                    q: named(&self.model.coordinate_names, q),
                });
            }
            return Ok(());
        };
        // The rigid bodies, then the joints' resistance: solved at the first stage, held after.
        reduced_rigid_dynamics(&self.model, &mut self.data, &mut self.reduced, q, nu);
        self.dq[out].copy_from(&self.reduced.velocity);
        let rhs = &mut self.dnu[out];
        rhs.copy_from(&self.torque);
        *rhs -= &self.reduced.bias;
        if out > 0 {
            *rhs += resistance.force();
        }
        if !cholesky_solve_in_place(&mut self.reduced.mass_matrix, rhs) {
            return Err(PlantError::Singular {
                time: self.time,
                q: named(&self.model.coordinate_names, q),
            });
        }
        if out == 0 {
            resistance
                .solve(
                    &self.reduced.mass_matrix,
                    nu,
                    rhs,
                    self.step,
                    self.time,
                    &self.model,
                )
                .map_err(PlantError::ResistanceNotConverged)?;
        }
        Ok(())
    }

    /// Advances one step of classical RK4 on `(q, ν)` with the torques held.
    pub fn step(&mut self) -> Result<(), PlantError> {
        let h = self.step;
        if !std::mem::take(&mut self.first_stage_ready) {
            self.acceleration(Stage::Current, Stage::Current, 0)?;
        }
        for (k, scale) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            self.stage_q.copy_from(&self.q);
            self.stage_q.axpy(scale * h, &self.dq[k - 1], 1.0);
            self.stage_nu.copy_from(&self.nu);
            self.stage_nu.axpy(scale * h, &self.dnu[k - 1], 1.0);
            self.acceleration(Stage::Trial, Stage::Trial, k)?;
        }
        for (k, w) in [(0, 1.0), (1, 2.0), (2, 2.0), (3, 1.0)] {
            self.q.axpy(w * h / 6.0, &self.dq[k], 1.0);
            self.nu.axpy(w * h / 6.0, &self.dnu[k], 1.0);
        }
        // t = k h exactly, not a running sum that gathers rounding.
        self.steps += 1;
        self.time = self.steps as f64 * h;
        self.check_finite()
    }

    fn check_finite(&self) -> Result<(), PlantError> {
        if self.q.iter().chain(self.nu.iter()).all(|x| x.is_finite()) {
            return Ok(());
        }
        Err(PlantError::NotFinite {
            time: self.time,
            what: "state".into(),
            values: format!(
                "{}; {}",
                named(&self.model.coordinate_names, &self.q),
                named(&self.model.reduced_names, &self.nu)
            ),
        })
    }

    /// Total mechanical energy (kinetic + gravitational), J.
    pub fn energy(&mut self) -> f64 {
        let v = self.v();
        kinetic_energy(&self.model, &mut self.data, &self.q, &v)
            + potential_energy(&self.model, &mut self.data, &self.q)
    }

    /// World position of the end-effector frame, if the model has an arm.
    pub fn end_effector_position(&mut self) -> Option<nalgebra::Vector3<f64>> {
        let frame = self.model.end_effector?;
        Some(frame_placement(&self.model, &mut self.data, &self.q, frame).translation)
    }
}

#[derive(Clone, Copy)]
enum Stage {
    Current,
    Trial,
}

impl Plant for Analytic {
    fn name(&self) -> &str {
        PlantKind::Analytic.name()
    }
    fn model(&self) -> &Model {
        &self.model
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step_size(&self) -> f64 {
        self.step
    }
    fn sense_into(&self, sensed: &mut Sensed) {
        sensed.time = self.time;
        sensed.q.copy_from(&self.q);
        velocity_from_reduced_into(&self.model, &self.q, &self.nu, &mut sensed.v);
        sensed.nu.copy_from(&self.nu);
    }
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        Analytic::set_torques(self, torques)
    }
    fn set_drive_damping(&mut self, damping: &[f64]) -> Result<(), PlantError> {
        super::check_damping(self.time, damping, &self.model.reduced_names)?;
        let free = (self.model.nu(), 0);
        let (slot, held) = (&mut self.resistance, &mut self.drive_damping);
        if JointResistance::update_drive_damping(slot, held, &self.model, free, damping) {
            self.first_stage_ready = false;
        }
        Ok(())
    }
    fn step(&mut self) -> Result<(), PlantError> {
        Analytic::step(self)
    }
    fn end_effector_position(&mut self) -> Option<nalgebra::Vector3<f64>> {
        Analytic::end_effector_position(self)
    }
    fn supports(&self) -> Option<&Supports> {
        self.supports.as_ref()
    }
    fn rolls_without_slipping(&self) -> bool {
        true
    }
    /// The reaction at the accelerations of the current state and torques: the first stage of
    /// the next step, computed here and reused there (bit for bit the same step).
    fn ground_reaction_into(&mut self, out: &mut GroundReaction) -> bool {
        if self.supports.is_none() {
            return false;
        }
        if !self.first_stage_ready {
            if self
                .acceleration(Stage::Current, Stage::Current, 0)
                .is_err()
            {
                return false;
            }
            self.first_stage_ready = true;
        }
        // a = S ν' + S' ν (the reduced data hold the current state's S and S' ν).
        self.acceleration.copy_from(&self.reduced.basis_rate);
        self.acceleration
            .gemv(1.0, &self.reduced.basis, &self.dnu[0], 1.0);
        let Some(supports) = self.supports.take() else {
            return false;
        };
        crate::stability::planar_ground_reaction(
            &self.model,
            &mut self.data,
            &supports,
            (&self.q, &self.dq[0], &self.acceleration),
            (&mut self.flat, &mut self.split),
            out,
        );
        self.supports = Some(supports);
        // Each wheel's rolling force: the contact's generalized force on the wheel's own
        // coordinate is what the equations of motion need there (RNEA) less what the joint
        // gets (the torque and its resistance), `r F` (the constraint's split between the
        // wheels along the axle is not known; along the rolling direction it is).
        out.wheel_traction.clear();
        for (k, wheel) in self.model.wheels.iter().enumerate() {
            let resistance = self.resistance.as_ref().map_or(0.0, |r| r.force()[k]);
            let applied = self.torque[k] + resistance;
            out.wheel_traction
                .push((self.data.tau[wheel.coordinate] - applied) / wheel.radius);
        }
        true
    }
}
