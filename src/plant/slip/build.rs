//! Building the slip plant: its tyres from the robot and the settings, the normal loads at
//! rest, and the RK4 substeps a stiff tyre needs.

use super::super::{
    check_start, GroundReaction, JointResistance, PlantError, PlantSetup, Supports,
};
use super::{
    CarcassDamper, Rate, Slip, SlipSettings, SlipWork, State, TyreLaw, TyreWheel, MAX_RK4_SUBSTEPS,
};
use crate::model::{forward_kinematics, Data, JointModel, Model, FIRST_JOINT, PLATFORM_BODY};
use crate::nonholonomic::velocity_from_reduced_into;
use crate::terrain::FrictionRegion;
use nalgebra::{DMatrix, DVector};

impl Slip {
    /// Builds the slip plant of `description`'s robot (whose model is `model`) at `q0` with
    /// reduced rates `nu0` (velocities `S(q0) ν0`, rolling: no slip at t = 0).
    pub fn new(setup: &PlantSetup, settings: &SlipSettings) -> Result<Self, PlantError> {
        let (model, q0, nu0, step) = (setup.model.clone(), setup.q0, setup.nu0, setup.step);
        check_start(&model, q0, nu0, step)?;
        settings.check()?;
        let mut data = Data::new(&model);
        let static_loads = Self::static_loads(setup);
        let regions = setup.terrain.map_or(&[][..], |t| &t.config.regions[..]);
        let wheels = Self::wheels(&model, &mut data, settings, &static_loads, regions)?;
        let (rk4_substeps, implicit_damper) =
            Self::rk4_substeps_for(&model, &wheels, regions, step)?;
        let casters = setup.description.caster_support_points();
        if casters.is_empty() {
            return Err(PlantError::Engine {
                reason: format!(
                "the slip plant needs a support off the axle line to share the normal loads, and \
                 {} has no caster; name one (the casters role) or declare one (supports = [{{ \
                 link, xyz, radius }}] in the sidecar or the scenario's [robot.roles])",
                model.name
            ),
            });
        }
        let basis = Self::free_basis(&model);
        let mimic_free = basis.is_identity(0.0);
        let mut v0 = DVector::zeros(model.nv());
        velocity_from_reduced_into(&model, q0, nu0, &mut v0);
        let mut w0 = DVector::zeros(FIRST_JOINT + model.nu());
        for i in 0..FIRST_JOINT {
            w0[i] = v0[i];
        }
        for (k, value) in nu0.iter().enumerate() {
            w0[FIRST_JOINT + k] = *value;
        }
        let n_wheels = wheels.len();
        let state = State {
            q: q0.clone(),
            w: w0,
            deflection: vec![[0.0; 2]; n_wheels],
            work: [0.0; 2],
        };
        let (nv, nw, supports) = (model.nv(), state.w.len(), n_wheels + casters.len());
        let work = SlipWork {
            stage: state.clone(),
            rates: std::array::from_fn(|_| Rate::zeros_like(&state)),
            tyres: Vec::with_capacity(n_wheels),
            v: DVector::zeros(nv),
            generalized: DVector::zeros(nv),
            rhs: DVector::zeros(nv),
            m_free: DMatrix::zeros(nw, nw),
            pt_m: DMatrix::zeros(nw, nv),
            points: Vec::with_capacity(supports),
            shares: DMatrix::zeros(3, supports),
            loads: Vec::with_capacity(supports),
            flat: Vec::with_capacity(supports),
            split: Default::default(),
            damper: CarcassDamper::new(n_wheels, nv, nw),
        };
        let resistance = JointResistance::new(&model, nw, FIRST_JOINT);
        let plant = Self {
            resistance,
            drive_damping: vec![0.0; model.nu()],
            tyre_signals: Vec::new(),
            last_acceleration: DVector::zeros(model.nv()),
            torques: DVector::zeros(model.nu()),
            state,
            basis_transpose: basis.transpose(),
            work,
            first_stage_ready: false,
            supports: Supports::of(setup.description, &model),
            reaction_v: DVector::zeros(model.nv()),
            reaction_a: DVector::zeros(model.nv()),
            basis,
            mimic_free,
            casters,
            wheels,
            settings: settings.clone(),
            terrain: setup.terrain.cloned(),
            rk4_substeps,
            rk4_substeps_signal: None,
            implicit_damper,
            time: 0.0,
            steps: 0,
            step,
            data,
            model,
        };
        Ok(plant)
    }

    /// Each support's load with the robot at rest at its initial configuration (wheels first),
    /// N: the unilateral split of its weight.
    fn static_loads(setup: &PlantSetup) -> Vec<f64> {
        let model = setup.model;
        let supports = Supports::of(setup.description, model);
        let zeros = DVector::zeros(model.nv());
        let mut reaction = GroundReaction::default();
        crate::stability::planar_ground_reaction(
            model,
            &mut Data::new(model),
            &supports,
            (setup.q0, &zeros, &zeros),
            (&mut Vec::new(), &mut Default::default()),
            &mut reaction,
        );
        reaction.loads
    }

    fn wheels(
        model: &Model,
        data: &mut Data,
        settings: &SlipSettings,
        static_loads: &[f64],
        regions: &[FrictionRegion],
    ) -> Result<Vec<TyreWheel>, PlantError> {
        let weight = -model.gravity.z * model.total_mass();
        let share = weight / static_loads.len().max(1) as f64;
        forward_kinematics(model, data, &model.neutral());
        let root = data.world[PLATFORM_BODY];
        let half_mass = 0.5 * model.total_mass();
        model
            .wheels
            .iter()
            .enumerate()
            .map(|(i, w)| {
                // A wheel the robot does not stand on at rest (it leans on its casters) gets the
                // mean share of the weight instead of no tyre.
                let load = static_loads
                    .get(i)
                    .copied()
                    .filter(|f| *f > 0.0)
                    .unwrap_or(share);
                let derived = settings.load_stiffness * load;
                let own = [
                    settings.cx.unwrap_or(derived),
                    settings.cy.unwrap_or(derived),
                ];
                let frame = model
                    .frames
                    .iter()
                    .position(|f| f.body == w.coordinate)
                    .ok_or_else(|| PlantError::Engine {
                        reason: format!("wheel {} has no link frame", w.name),
                    })?;
                let body = data.world[w.coordinate];
                let center_in_body = body
                    .inverse()
                    .transform_point(&root.transform_point(&w.center));
                let sigma = settings.relaxation_length.unwrap_or(w.radius);
                let law = |c| TyreLaw::new(c, sigma, settings.damping_ratio, half_mass);
                // A region's own cx or cy replaces the tyre's there (the other stays).
                let region_laws = regions
                    .iter()
                    .map(|r| {
                        (r.cx.is_some() || r.cy.is_some())
                            .then(|| law([r.cx.unwrap_or(own[0]), r.cy.unwrap_or(own[1])]))
                    })
                    .collect();
                Ok(TyreWheel {
                    coordinate: w.coordinate,
                    frame,
                    center_in_body,
                    radius: w.radius,
                    forward_sign: w.forward_sign,
                    law: law(own),
                    region_laws,
                })
            })
            .collect()
    }

    /// The RK4 substeps a step needs for its stiffest tyre, and whether the carcass damper is
    /// integrated implicitly: the wheel's spin against its carcass spring is an oscillator of
    /// `ω = √(k / m_w)` with a damping rate `c / m_w` (`m_w = I_w / r²`, the wheel's inertia
    /// about its axle seen at the contact), and RK4 is stable only while both times the
    /// (sub)step stay below about 2.5: `n = ⌈rate · h / 2.5⌉`. Light wheels on a tyre made for
    /// the robot's mass (the default tyre damps the platform on it critically) have a damping
    /// rate tens of times their spring's: where fewer substeps do with the damper solved
    /// implicitly at each substep's first stage (`damper.rs`, the spring's `ω h ≤ 0.5`), it is.
    /// More than
    /// [`MAX_RK4_SUBSTEPS`] is refused with a tyre and a step that pass.
    fn rk4_substeps_for(
        model: &Model,
        wheels: &[TyreWheel],
        regions: &[FrictionRegion],
        step: f64,
    ) -> Result<(usize, bool), PlantError> {
        const LIMIT: f64 = 2.5;
        // With the damper implicit, the spring's `ω h` must stay below 0.5: measured on the
        // Stretch without its wheel dynamics, one substep (ω h = 0.95) diverges in 0.14 s, two
        // (0.48) end within 0.1 mrad of thirteen explicit ones.
        const IMPLICIT_LIMIT: f64 = 0.5;
        let (mut spring_substeps, mut damper_substeps) = (1_usize, 1_usize);
        let mut implicit_substeps = 1_usize;
        for w in wheels {
            let body = &model.bodies[w.coordinate];
            let JointModel::Revolute(axis) = body.joint else {
                continue;
            };
            let inertia = axis.dot(&(body.inertia.rotational * axis.into_inner()));
            let m_w = inertia / (w.radius * w.radius);
            if m_w.is_nan() || m_w <= 0.0 {
                continue;
            }
            for (region, law) in w.laws() {
                let k = law.stiffness[0].max(law.stiffness[1]);
                let c = law.damping[0].max(law.damping[1]);
                let rate = (k / m_w).sqrt();
                let needed = (rate * step / LIMIT).ceil();
                if needed > MAX_RK4_SUBSTEPS as f64 {
                    let wheel = &model.coordinate_names[w.coordinate];
                    let scale = (LIMIT * MAX_RK4_SUBSTEPS as f64 / (rate * step)).powi(2);
                    let (tyre, table, otherwise) = match region {
                        None => (
                            "tyre".to_string(),
                            "the [slip] table".to_string(),
                            "a tyre derived from the robot",
                        ),
                        Some(i) => {
                            let r = regions[i].label(i);
                            let table = format!("[[terrain.regions]] {r}");
                            (format!("tyre on {r}"), table, "the tyre's own")
                        }
                    };
                    let stiffest = law.slip_stiffness[0].max(law.slip_stiffness[1]) * scale;
                    let step_below = LIMIT * MAX_RK4_SUBSTEPS as f64 / rate;
                    return Err(PlantError::Engine {
                        reason: format!(
                            "the slip plant's {tyre} is too stiff for wheel {wheel} at a {step} s \
                             step: its spin against the carcass spring (k = {k:.3e} N/m, c = \
                             {c:.3e} N s/m) on a wheel of {inertia:.3e} kg m² has a rate of \
                             {rate:.3e} 1/s, and RK4 would need {needed} RK4 substeps (at most \
                             {MAX_RK4_SUBSTEPS}). Give {table} cx and cy below {stiffest:.3e} N \
                             (or leave them out for {otherwise}), or a plant_step below \
                             {step_below:.3e} s"
                        ),
                    });
                }
                spring_substeps = spring_substeps.max(needed.max(1.0) as usize);
                let implicit = (rate * step / IMPLICIT_LIMIT).ceil().clamp(1.0, 1e9) as usize;
                implicit_substeps = implicit_substeps.max(implicit);
                let damper = ((c / m_w) * step / LIMIT).ceil();
                damper_substeps = damper_substeps.max(damper.clamp(1.0, 1e9) as usize);
            }
        }
        // Explicitly unless the implicit damper needs fewer substeps (the report's robots, whose
        // results stay bit for bit, and every shipped scenario stay explicit).
        let explicit_substeps = spring_substeps.max(damper_substeps);
        if implicit_substeps < explicit_substeps && implicit_substeps <= MAX_RK4_SUBSTEPS {
            Ok((implicit_substeps, true))
        } else if explicit_substeps <= MAX_RK4_SUBSTEPS {
            Ok((explicit_substeps, false))
        } else {
            Err(PlantError::Engine {
                reason: format!(
                    "the slip plant's tyre is too stiff for the wheels at a {step} s step: its \
                     carcass damper would need {explicit_substeps} RK4 substeps explicitly and \
                     {implicit_substeps} implicitly (at most {MAX_RK4_SUBSTEPS}). Give the [slip] \
                     table a smaller damping_ratio, cx and cy (or leave them out for a tyre \
                     derived from the robot), or a smaller plant_step"
                ),
            })
        }
    }

    /// The RK4 substeps each plant step takes (1 unless a stiff tyre needs more).
    pub fn rk4_substeps(&self) -> usize {
        self.rk4_substeps
    }

    /// `P`: identity on the base rows, each joint row the reduced column that drives it.
    fn free_basis(model: &Model) -> DMatrix<f64> {
        let mut p = DMatrix::zeros(model.nv(), FIRST_JOINT + model.nu());
        for i in 0..FIRST_JOINT {
            p[(i, i)] = 1.0;
        }
        for (i, m) in model.reduced_map.iter().enumerate() {
            if let Some(column) = m.column {
                p[(FIRST_JOINT + i, FIRST_JOINT + column)] = m.factor;
            }
        }
        p
    }
}
