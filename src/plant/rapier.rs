//! The Rapier plant: the same description as a Rapier multibody (rapier3d-f64) with a free
//! root, standing on a ground plane and held to it only by wheel–ground friction contacts.
//! Rolling, grip and slip emerge from contact physics rather than from a constraint.
//!
//! Choices (measured facts in docs/DESIGN.md):
//! - Every link's mass, centre of mass and inertia are the description's (colliders have zero
//!   density); fixed joints are merged as in the analytic model.
//! - Wheels touch the ground through a **ball** of the wheel radius at the wheel centre, whatever
//!   the URDF's wheel shape: Rapier's cylinder contacts do not roll correctly (contact points lag,
//!   the load swings, energy is injected), while a ball rolls and slips at the Coulomb limit.
//! - Casters keep their URDF shape (cylinders as balls), with friction `caster_friction` (0 by
//!   default) combined by `Min`, so they carry load and add no traction.
//! - No other link has a collider: the arm cannot hit the ground or the platform.
//! - Multibody damping is zeroed (Rapier's default 0.1 per DoF eats most of a commanded torque).
//! - **Joint torque motors**: Rapier has no generalized-force input, so a revolute joint's torque
//!   τ is an equal and opposite pair of body torques ±τ a (a the joint axis in the world) on the
//!   child and parent links, and a prismatic joint's force a pair of forces ±τ a at the child
//!   frame origin. User forces are reset every step. The test suite shows q'' = M⁻¹τ to 1e-9.
//! - **The platform's Rapier body frame sits at its centre of mass**, because Rapier 0.36.1
//!   integrates a free multibody root's frame position with its centre-of-mass velocity (a frame
//!   elsewhere creeps sideways in turns; docs/DESIGN.md has the measurement). Sensing converts
//!   back to the URDF root frame; `tests/rapier_plant.rs` pins it.
//! - **Joints as the URDF writes them**: `<limit lower upper>` become Rapier joint limits (unless
//!   `joint_limits = false`, see [`RapierSettings::joint_limits`]);
//!   `<dynamics damping>` is Rapier's (implicit) per-DoF damping and `<dynamics friction>` the
//!   model's own law `f tanh(q'/ε)` (ε = [`FRICTION_VELOCITY`]) applied at each step's start
//!   rate, so that every plant and the controllers' nominal model resist alike. **Mimic joints** are held to their master by Rapier's
//!   multibody DoF coupling, the velocity-level equality `q = m q_master + o` solved with the
//!   contacts (its constraint force acts on both joints).
//! - Collision meshes of casters (and of a base whose mesh reaches the ground) are convex hulls
//!   of their STL vertices.
//! - Friction is Rapier's `Coulomb` model (one friction cone per contact point), not its default
//!   `Simplified` model, whose extra twist constraint resists turning on point contacts.

use super::{
    check_length, ContactReading, ContactSignals, GroundReaction, Plant, PlantError, PlantKind,
    PlantSetup, Sensed, Supports,
};
use crate::description::{Description, Shape};
use crate::log::{named_values, RowSink, SchemaBuilder, SignalKind};
use crate::model::{
    forward_kinematics, kinematics, Data, JointModel, Model, FIRST_JOINT, FRICTION_VELOCITY,
    PLATFORM_BODY,
};
use crate::spatial::{Placement, RigidInertia};
use nalgebra::{DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use serde::Deserialize;
use std::borrow::Cow;

/// Contact and solver settings of the Rapier plant (a scenario's `[rapier]` table; a run's
/// summary records them).
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RapierSettings {
    /// Wheel–ground friction coefficient μ.
    pub friction: f64,
    /// Caster–ground friction coefficient (combined with `Min`).
    pub caster_friction: f64,
    /// Rapier's solver substeps per plant step (its `num_solver_iterations`: the TGS solver
    /// splits each plant step into this many substeps). `[rapier] substeps`, the key's old
    /// name, is still read, with a deprecation note.
    #[serde(alias = "substeps")]
    pub solver_substeps: usize,
    /// Warm-start coefficient (0 to 1).
    pub warmstart: f64,
    /// Natural frequency of the contact constraint against the ground, Hz (stiffness).
    pub contact_frequency: f64,
    /// Damping ratio of the contact constraint against the ground.
    pub contact_damping_ratio: f64,
    /// Removed: Rapier's friction model reaches only rigid-body contacts, and a robot in the
    /// Rapier plant is a multibody, so the setting changed nothing. A scenario that still gives
    /// it is refused with that reason ([`RapierSettings::check`]); every contact is one Coulomb
    /// friction cone per contact point.
    #[serde(skip_serializing)]
    pub friction_model: Option<String>,
    /// How `<dynamics friction>` acts: `model` (default), the analytic plants' law
    /// `f tanh(q'/ε)` applied at each step's start rate, so every plant resists alike; or
    /// `motor`, exact Coulomb friction with stiction through a velocity motor capped at `f`
    /// (mobman's treatment before, which the analytic plants cannot match).
    pub joint_friction: JointFriction,
    /// Solve each wheel contact's two friction directions as one coupled 2×2 block (the
    /// vendored patch 0011, default), or each with its own diagonal (Rapier 0.36.1, whose
    /// wheels slip artificially in turns; kept to compare against the published crate).
    pub coupled_friction: bool,
    /// Refresh the multibody's mass matrix and free accelerations at every substep (Rapier
    /// 0.36.1's default) instead of keeping the step's start ones through its substeps (the
    /// vendored patch 0012's switch; mobman's default). The contacts keep the step's start
    /// jacobians through the substeps, so the refresh makes gravity and the contact forces that
    /// carry it act through different mass matrices once the robot has moved within the step: a
    /// heading that drifts with the substep count (docs/plants.md). Kept to compare against the
    /// published crate.
    pub per_substep_dynamics: bool,
    /// Hold the platform fixed in the world (for checking joint motors and arm dynamics).
    pub fixed_base: bool,
    /// Give every link the arm moves its URDF collision shapes against the ground (default),
    /// so that the floor stops an arm driven into it; off: the arm passes through the floor
    /// (mobman before, kept to compare against the published crate's references).
    pub link_colliders: bool,
    /// Let the robot's links collide with each other too (off by default: they meet only the
    /// ground). Links joined by a joint never collide; the platform's own shapes are not
    /// colliders, its wheels and casters are.
    pub self_collision: bool,
    /// Make the URDF's `<limit lower upper>` Rapier joint limits (default): an arm stops at its
    /// stops, as the robot's would. Off: the joints pass their limits, as in the analytic plants
    /// (which stop the run there, `RunFailure::JointLimit`).
    pub joint_limits: bool,
    /// How Rapier treats the multibody's Coriolis, centrifugal and gyroscopic forces:
    /// `implicit` (Rapier's semi-implicit default) or `explicit` (the vendored patch 0003: one
    /// mass matrix and one factorization per step instead of two; its cost and accuracy are in
    /// docs/performance.md).
    pub coriolis: CoriolisTreatment,
}

impl Default for RapierSettings {
    fn default() -> Self {
        Self {
            friction: 0.8,
            caster_friction: 0.0,
            solver_substeps: 1,
            warmstart: 1.0,
            contact_frequency: 200.0,
            contact_damping_ratio: 10.0,
            friction_model: None,
            joint_friction: JointFriction::Model,
            coupled_friction: true,
            per_substep_dynamics: false,
            fixed_base: false,
            link_colliders: true,
            self_collision: false,
            joint_limits: true,
            coriolis: CoriolisTreatment::Implicit,
        }
    }
}

/// How the Rapier plant applies `<dynamics friction>` (a scenario's `[rapier] joint_friction`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointFriction {
    /// The model's `f tanh(q'/ε)`, as the analytic plants and the controllers' nominal model.
    #[default]
    Model,
    /// Exact Coulomb friction with stiction: a force-based velocity motor towards zero rate,
    /// its force capped at the friction.
    Motor,
}

/// Joint rate at which the friction motor of [`JointFriction::Motor`] reaches its cap (rad/s
/// or m/s): far below any rate of interest, so the cap is Coulomb friction.
pub const FRICTION_MOTOR_VELOCITY: f64 = 1e-4;

/// How the Rapier multibody integrates its velocity-dependent forces (a scenario's
/// `[rapier] coriolis`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoriolisTreatment {
    /// Rapier's default: their velocity derivative enters a second, unsymmetric matrix each
    /// step (semi-implicit), with an energy guard.
    #[default]
    Implicit,
    /// Evaluated at the step's start velocities and solved with the mass matrix alone.
    Explicit,
}

impl RapierSettings {
    /// `Ok` if every setting is in range, else the first that is not.
    pub fn check(&self) -> Result<(), PlantError> {
        let bad = |setting, value: f64, fix| {
            Err(PlantError::Setting {
                plant: "rapier".into(),
                setting: Cow::Borrowed(setting),
                value: value.to_string(),
                fix: Cow::Borrowed(fix),
            })
        };
        if self.solver_substeps == 0 {
            return bad("solver_substeps", 0.0, "give at least 1");
        }
        if let Some(model) = &self.friction_model {
            return Err(PlantError::Setting {
                plant: "rapier".into(),
                setting: "friction_model".into(),
                value: format!("\"{model}\""),
                fix: "this setting was removed: Rapier's friction model reaches only rigid-body \
                      contacts, and a robot in the Rapier plant is a multibody, so it changed \
                      nothing; delete the line"
                    .into(),
            });
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return bad("friction", self.friction, "give μ ≥ 0");
        }
        if !(self.caster_friction >= 0.0 && self.caster_friction.is_finite()) {
            return bad("caster_friction", self.caster_friction, "give μ ≥ 0");
        }
        if !(self.contact_frequency > 0.0 && self.contact_frequency.is_finite()) {
            return bad(
                "contact_frequency",
                self.contact_frequency,
                "give a positive frequency in Hz",
            );
        }
        if !(self.contact_damping_ratio >= 0.0 && self.contact_damping_ratio.is_finite()) {
            return bad(
                "contact_damping_ratio",
                self.contact_damping_ratio,
                "give a damping ratio ≥ 0",
            );
        }
        if !(0.0..=1.0).contains(&self.warmstart) {
            return bad(
                "warmstart",
                self.warmstart,
                "give a coefficient from 0 to 1",
            );
        }
        Ok(())
    }
}

/// Contact-point speed above which a wheel counts as sliding, m/s.
pub const SLIDING_SPEED: f64 = 1e-3;

/// One driven wheel as the plant sees it.
#[derive(Clone, Debug)]
struct WheelContact {
    collider: ColliderHandle,
    frame: usize,
    center_in_frame: Vector3<f64>,
    radius: f64,
}

/// The Rapier plant.
pub struct Rapier {
    world: PhysicsWorld,
    model: Model,
    data: Data,
    handles: Vec<Option<RigidBodyHandle>>,
    /// Pose of each Rapier body frame in the model body frame: identity, except the platform's,
    /// which sits at the platform's centre of mass (see [`Rapier`]'s notes).
    frames: Vec<Placement>,
    /// Inverses of `frames` as isometries (Rapier body frame → model body frame).
    frames_inverse: Vec<Isometry3<f64>>,
    /// Multibody link id of each model body (none for the virtual base bodies).
    links: Vec<Option<usize>>,
    multibody: MultibodyIndex,
    ground: ColliderHandle,
    wheels: [WheelContact; 2],
    torques: DVector<f64>,
    time: f64,
    /// Steps taken since the start (the time is their number times the step).
    steps: u64,
    step: f64,
    friction: f64,
    yaw: f64,
    /// How `<dynamics friction>` acts.
    joint_friction: JointFriction,
    /// Each wheel's contact after the last step, and the handles of its signals once declared.
    contacts: [ContactReading; 2],
    contact_signals: Vec<ContactSignals>,
    /// The logged height of the platform's root frame (`base_z`).
    height_signal: Option<crate::log::SignalId>,
    /// The state after the last step (for the finite check and the wheel signals), and the
    /// coordinates at its start: the configuration at which Rapier built that step's contacts.
    state_q: DVector<f64>,
    state_v: DVector<f64>,
    step_start_q: DVector<f64>,
    /// The 6-D velocity of a wheel's contact frame (scratch for the wheel signals).
    contact_twist: DVector<f64>,
    /// The supports (wheels, then casters), the casters' colliders, and whether the base is
    /// fixed (no ground reaction then).
    supports: Supports,
    caster_colliders: Vec<ColliderHandle>,
    fixed_base: bool,
    /// Whether the arm's links collide with the ground.
    link_colliders: bool,
    /// The robot's linear momentum after the last step, kg m/s, and its rate over that step.
    momentum: Vector3<f64>,
    momentum_rate: Vector3<f64>,
}

/// How a URDF cylinder becomes a Rapier collider.
#[derive(Clone, Copy, PartialEq)]
enum Cylinders {
    /// A ball of its radius (casters: Rapier's cylinders roll badly, docs/DESIGN.md).
    AsBalls,
    /// A Rapier cylinder turned onto the URDF's z axis (an arm link meeting the floor).
    AsCylinders,
}

/// The Rapier collider of a URDF collision shape and the turn, if any, to compose after its
/// origin (a Rapier cylinder's axis is its y, a URDF cylinder's its z). `None` for a mesh that
/// could not be read or has no hull.
fn collider_of(
    shape: &Shape,
    cylinders: Cylinders,
) -> Option<(ColliderBuilder, Option<Placement>)> {
    let none = None;
    Some(match shape {
        &Shape::Sphere { radius } => (ColliderBuilder::ball(radius), none),
        &Shape::Cylinder { radius, .. } if cylinders == Cylinders::AsBalls => {
            (ColliderBuilder::ball(radius), none)
        }
        &Shape::Cylinder { radius, length } => (
            ColliderBuilder::cylinder(0.5 * length, radius),
            Some(Placement::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vector3::x()),
                std::f64::consts::FRAC_PI_2,
            )),
        ),
        &Shape::Box { size } => (
            ColliderBuilder::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z),
            none,
        ),
        &Shape::Capsule { radius, length } => {
            (ColliderBuilder::capsule_z(0.5 * length, radius), none)
        }
        Shape::Mesh {
            points: Ok(points), ..
        } => {
            let points: Vec<Vector> = points.iter().map(vec3).collect();
            (ColliderBuilder::convex_hull(&points)?, none)
        }
        Shape::Mesh { .. } => return None,
    })
}

fn to_iso(p: &Placement) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_matrix(&p.rotation);
    Isometry3::from_parts(Translation3::from(p.translation), rotation)
}

fn to_pose(p: &Placement) -> Pose {
    to_iso(p).into()
}

fn vec3(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A rotation whose x axis is `axis` (Rapier's revolute and prismatic joints move along local x).
fn x_to(axis: &Vector3<f64>) -> Placement {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Placement::new(r.to_rotation_matrix().into_inner(), Vector3::zeros())
}

fn mass_properties(inertia: &RigidInertia) -> MassProperties {
    let c = inertia.com();
    let i: Matrix3<f64> = inertia.inertia_about_com();
    let m = glamx::DMat3::from_cols(
        Vector::new(i[(0, 0)], i[(1, 0)], i[(2, 0)]),
        Vector::new(i[(0, 1)], i[(1, 1)], i[(2, 1)]),
        Vector::new(i[(0, 2)], i[(1, 2)], i[(2, 2)]),
    );
    MassProperties::with_inertia_matrix(vec3(&c), inertia.mass, m)
}

/// The Rapier bodies of the model's bodies (none for the virtual base bodies) and the pose of
/// each Rapier body frame in its model body frame.
struct Bodies {
    handles: Vec<Option<RigidBodyHandle>>,
    frames: Vec<Placement>,
}

impl Bodies {
    fn handle(&self, i: usize) -> Result<RigidBodyHandle, PlantError> {
        self.handles[i].ok_or_else(|| PlantError::Engine {
            reason: format!("model body {i} has no Rapier body"),
        })
    }
}

impl Rapier {
    /// Builds the Rapier world for the robot of `setup` at its initial state, with `settings`.
    ///
    /// # Example
    ///
    /// ```
    /// use mobman::description::Description;
    /// use mobman::model::Model;
    /// use mobman::plant::{Plant, PlantSetup, Rapier, RapierSettings};
    /// use nalgebra::DVector;
    ///
    /// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
    /// let description = Description::from_urdf_file(urdf)?;
    /// let model = Model::new(&description);
    /// let (q0, nu0) = (model.neutral(), DVector::zeros(model.nu()));
    /// let setup = PlantSetup { description: &description, model: &model, q0: &q0, nu0: &nu0, step: 1e-3 };
    /// let mut plant = Rapier::new(&setup, &RapierSettings::default())?;
    /// plant.set_torques(&[1.0, 1.0, 0.0, 0.0, 0.0])?;
    /// for _ in 0..100 {
    ///     plant.step()?;
    /// }
    /// assert!(plant.sense().q[0] > 0.0, "equal forward wheel torques drive it forward");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(setup: &PlantSetup, settings: &RapierSettings) -> Result<Self, PlantError> {
        let (model, q0, nu0, step) = (setup.model.clone(), setup.q0, setup.nu0, setup.step);
        super::check_start(&model, q0, nu0, step)?;
        settings.check()?;
        let mut world = PhysicsWorld::new();
        world.gravity = vec3(&model.gravity);
        let p = &mut world.integration_parameters;
        p.dt = step;
        p.num_solver_iterations = settings.solver_substeps;
        p.warmstart_coefficient = settings.warmstart;
        // One friction cone per contact point; the multibody's contacts do not read this.
        p.friction_model = rapier3d_f64::dynamics::FrictionModel::Coulomb;
        p.multibody_friction_coupling = settings.coupled_friction;
        p.multibody_dynamics_per_substep = settings.per_substep_dynamics;
        p.static_contact_softness.natural_frequency = settings.contact_frequency;
        p.static_contact_softness.damping_ratio = settings.contact_damping_ratio;

        let mut data = Data::new(&model);
        let bodies = Self::insert_bodies(&mut world, &model, &mut data, q0, settings.fixed_base);
        let (multibody, links) = Self::insert_joints(&mut world, &model, &bodies, settings)?;
        Self::set_initial_state(&mut world, &model, multibody, &links, q0, nu0, settings)?;
        let ground = world.insert_collider(
            ColliderBuilder::halfspace(nalgebra::Unit::new_unchecked(Vector::Z))
                .friction(settings.friction),
            None,
        );
        let wheels = Self::insert_wheels(&mut world, setup.description, &model, &bodies, settings)?;
        let caster_colliders =
            Self::insert_casters(&mut world, setup.description, &model, &bodies, settings)?;
        if settings.link_colliders {
            Self::insert_links(&mut world, setup.description, &model, &bodies, settings)?;
        }
        let nu = model.nu();
        let mut plant = Self {
            world,
            data,
            frames_inverse: bodies.frames.iter().map(|f| to_iso(&f.inverse())).collect(),
            handles: bodies.handles,
            frames: bodies.frames,
            links,
            multibody,
            ground,
            wheels,
            torques: DVector::zeros(nu),
            time: 0.0,
            steps: 0,
            step,
            friction: settings.friction,
            yaw: q0[PLATFORM_BODY],
            joint_friction: settings.joint_friction,
            contacts: [ContactReading::default(); 2],
            contact_signals: Vec::new(),
            height_signal: None,
            state_q: DVector::zeros(model.nv()),
            state_v: DVector::zeros(model.nv()),
            step_start_q: DVector::zeros(model.nv()),
            contact_twist: DVector::zeros(6),
            supports: Supports::of(setup.description, &model),
            caster_colliders,
            fixed_base: settings.fixed_base,
            link_colliders: settings.link_colliders,
            momentum: Vector3::zeros(),
            momentum_rate: Vector3::zeros(),
            model,
        };
        plant.momentum = plant.linear_momentum();
        plant.yaw = plant.measured_yaw(q0[PLATFORM_BODY]);
        let (mut q, mut v) = (
            std::mem::take(&mut plant.state_q),
            std::mem::take(&mut plant.state_v),
        );
        plant.state_into(&mut q, &mut v);
        (plant.state_q, plant.state_v) = (q, v);
        Ok(plant)
    }

    /// One dynamic Rapier body per model body from the platform on, at the initial base pose
    /// with every joint at zero (the joints are displaced afterwards), carrying the model body's
    /// mass properties. The platform's Rapier frame sits at its centre of mass.
    fn insert_bodies(
        world: &mut PhysicsWorld,
        model: &Model,
        data: &mut Data,
        q0: &DVector<f64>,
        fixed_base: bool,
    ) -> Bodies {
        let mut q_zero = q0.clone();
        for i in FIRST_JOINT..model.nv() {
            q_zero[i] = 0.0;
        }
        forward_kinematics(model, data, &q_zero);
        let mut handles: Vec<Option<RigidBodyHandle>> = vec![None; model.nv()];
        let mut frames = vec![Placement::identity(); model.nv()];
        frames[PLATFORM_BODY] =
            Placement::from_translation(model.bodies[PLATFORM_BODY].inertia.com());
        for i in PLATFORM_BODY..model.nv() {
            let builder = if i == PLATFORM_BODY && fixed_base {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let body = builder
                .pose(to_pose(&data.world[i].compose(&frames[i])))
                .additional_mass_properties(mass_properties(
                    &model.bodies[i].inertia.to_parent(&frames[i].inverse()),
                ))
                .can_sleep(false)
                .build();
            handles[i] = Some(world.insert_body(body));
        }
        Bodies { handles, frames }
    }

    /// One multibody joint per model joint (Rapier's joints move along their local x axis, so
    /// each joint frame is turned to put x on the model's axis); returns the multibody and the
    /// link id of each model body.
    fn insert_joints(
        world: &mut PhysicsWorld,
        model: &Model,
        bodies: &Bodies,
        settings: &RapierSettings,
    ) -> Result<(MultibodyIndex, Vec<Option<usize>>), PlantError> {
        let (joint_limits, joint_friction) = (settings.joint_limits, settings.joint_friction);
        let frames = &bodies.frames;
        for i in FIRST_JOINT..model.nv() {
            let b = &model.bodies[i];
            let parent = b.parent.unwrap_or(PLATFORM_BODY);
            let (mask, axis) = match b.joint {
                JointModel::Revolute(a) => (JointAxesMask::LOCKED_REVOLUTE_AXES, a.into_inner()),
                JointModel::Prismatic(a) => (JointAxesMask::LOCKED_PRISMATIC_AXES, a.into_inner()),
            };
            let align = x_to(&axis);
            let free_axis = match b.joint {
                JointModel::Revolute(_) => JointAxis::AngX,
                JointModel::Prismatic(_) => JointAxis::LinX,
            };
            let mut builder = GenericJointBuilder::new(mask);
            let (lower, upper) = model.position_limits[i];
            if joint_limits && lower.is_finite() && upper.is_finite() {
                builder = builder.limits(free_axis, [lower, upper]);
            }
            let friction = model.joint_friction[i];
            if friction > 0.0 && joint_friction == JointFriction::Motor {
                builder = builder
                    .motor_model(free_axis, MotorModel::ForceBased)
                    .motor_velocity(free_axis, 0.0, friction / FRICTION_MOTOR_VELOCITY)
                    .motor_max_force(free_axis, friction);
            }
            let joint = builder
                .local_frame1(to_pose(
                    &frames[parent]
                        .inverse()
                        .compose(&b.tree_placement)
                        .compose(&align),
                ))
                .local_frame2(to_pose(&frames[i].inverse().compose(&align)))
                .contacts_enabled(false)
                .build();
            world
                .insert_multibody_joint(bodies.handle(parent)?, bodies.handle(i)?, joint)
                .ok_or_else(|| PlantError::Engine {
                    reason: format!("Rapier refused the joint that moves link {}", b.name),
                })?;
        }
        let root = bodies.handle(PLATFORM_BODY)?;
        let multibody = world
            .multibody_joints
            .rigid_body_link(root)
            .ok_or_else(|| PlantError::Engine {
                reason: "the platform is not part of a multibody".into(),
            })?
            .multibody;
        let links = (0..model.nv())
            .map(|i| {
                bodies.handles[i]
                    .and_then(|h| world.multibody_joints.rigid_body_link(h))
                    .map(|id| id.id)
            })
            .collect();
        Ok((multibody, links))
    }

    /// The URDF's damping (zero when it gives none, not Rapier's default), self contacts as the
    /// settings say (between links not joined by a joint); the joints displaced to `q0` and the initial root and
    /// joint velocities from `ν0` (the free root's linear DoFs are its centre of mass's velocity).
    fn set_initial_state(
        world: &mut PhysicsWorld,
        model: &Model,
        multibody: MultibodyIndex,
        links: &[Option<usize>],
        q0: &DVector<f64>,
        nu0: &DVector<f64>,
        settings: &RapierSettings,
    ) -> Result<(), PlantError> {
        let PhysicsWorld {
            multibody_joints,
            bodies,
            ..
        } = world;
        let mb = multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| PlantError::Engine {
                reason: "the robot's multibody is missing".into(),
            })?;
        mb.set_self_contacts_enabled(settings.self_collision);
        mb.set_explicit_velocity_terms(settings.coriolis == CoriolisTreatment::Explicit);
        let mut displacement = vec![0.0; mb.ndofs()];
        let mut velocity = vec![0.0; mb.ndofs()];
        let mut v0 = DVector::zeros(model.nv());
        crate::nonholonomic::velocity_from_reduced_into(model, q0, nu0, &mut v0);
        let mut damping = vec![0.0; mb.ndofs()];
        for i in FIRST_JOINT..model.nv() {
            if let Some(link) = links[i].and_then(|l| mb.link(l)) {
                displacement[link.assembly_id()] = q0[i];
                velocity[link.assembly_id()] = v0[i];
                damping[link.assembly_id()] = model.joint_damping[i];
            }
        }
        mb.damping_mut().copy_from_slice(&damping);
        // Mimic joints: a coordinate whose reduced column belongs to another coordinate.
        for i in FIRST_JOINT..model.nv() {
            let map = model.reduced_map[i - FIRST_JOINT];
            let Some(column) = map.column else { continue };
            let master = model.reduced_coordinates[column];
            let (Some(link1), Some(link2)) = (links[master], links[i]) else {
                continue;
            };
            let axis = |c: usize| match model.bodies[c].joint {
                JointModel::Revolute(_) => 3,
                JointModel::Prismatic(_) => 0,
            };
            if master != i {
                mb.add_dof_coupling(MultibodyDofCoupling {
                    link1,
                    dof1: 0,
                    axis1: axis(master),
                    link2,
                    dof2: 0,
                    axis2: axis(i),
                    coeff: map.factor,
                    offset: map.offset,
                });
            }
        }
        mb.apply_displacements(&displacement);
        if mb.root().joint().ndofs() == 6 {
            // v_C = v_O + ω × (p_C − p_O).
            let com = model.bodies[PLATFORM_BODY].inertia.com();
            let (s, c) = q0[PLATFORM_BODY].sin_cos();
            let offset = Vector3::new(c * com.x - s * com.y, s * com.x + c * com.y, com.z);
            let v_com = Vector3::new(v0[0], v0[1], 0.0)
                + Vector3::new(0.0, 0.0, v0[PLATFORM_BODY]).cross(&offset);
            velocity[0] = v_com.x;
            velocity[1] = v_com.y;
            velocity[5] = v0[PLATFORM_BODY];
        }
        mb.generalized_velocity_mut().copy_from_slice(&velocity);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        Ok(())
    }

    /// A ball of the wheel radius at each driven wheel's centre, with friction μ.
    fn insert_wheels(
        world: &mut PhysicsWorld,
        description: &Description,
        model: &Model,
        bodies: &Bodies,
        settings: &RapierSettings,
    ) -> Result<[WheelContact; 2], PlantError> {
        let zero_poses = description.zero_poses();
        let roles = [
            &description.roles.right_wheel,
            &description.roles.left_wheel,
        ];
        let mut wheels = Vec::with_capacity(2);
        for (w, role) in model.wheels.iter().zip(roles) {
            let link = description.joints[role.joint].child;
            let frame = model
                .frame_index(&description.links[link].name)
                .ok_or_else(|| PlantError::Engine {
                    reason: format!("wheel {} has no link frame", w.name),
                })?;
            let f = &model.frames[frame];
            // Wheel centre in the wheel link frame (the root-frame centre at the zero configuration).
            let center_in_frame = zero_poses[link].inverse().transform_point(&w.center);
            let center_in_body = bodies.frames[f.body]
                .inverse()
                .transform_point(&f.placement.transform_point(&center_in_frame));
            let collider = ColliderBuilder::ball(w.radius)
                .translation(vec3(&center_in_body))
                .density(0.0)
                .friction(settings.friction);
            let collider = world.insert_collider(collider, Some(bodies.handle(w.coordinate)?));
            wheels.push(WheelContact {
                collider,
                frame,
                center_in_frame,
                radius: w.radius,
            });
        }
        let [right, left]: [WheelContact; 2] =
            wheels.try_into().map_err(|_| PlantError::Engine {
                reason: "the model needs two wheels".into(),
            })?;
        Ok([right, left])
    }

    /// Each caster's collision shapes (cylinders as balls), frictionless by default and combined
    /// by `Min`, so they carry load and add no traction.
    fn insert_casters(
        world: &mut PhysicsWorld,
        description: &Description,
        model: &Model,
        bodies: &Bodies,
        settings: &RapierSettings,
    ) -> Result<Vec<ColliderHandle>, PlantError> {
        let mut colliders = Vec::new();
        for &caster in &description.roles.casters {
            let name = &description.links[caster].name;
            let frame = model.frame_index(name).ok_or_else(|| PlantError::Engine {
                reason: format!("caster {name} has no link frame"),
            })?;
            let f = &model.frames[frame];
            let body = f.body.max(PLATFORM_BODY);
            for c in &description.links[caster].collisions {
                let Some((shape, turn)) = collider_of(&c.shape, Cylinders::AsBalls) else {
                    continue;
                };
                let mut placement = bodies.frames[body]
                    .inverse()
                    .compose(&f.placement)
                    .compose(&c.origin);
                if let Some(turn) = turn {
                    placement = placement.compose(&turn);
                }
                colliders.push(
                    world.insert_collider(
                        shape
                            .position(to_pose(&placement))
                            .density(0.0)
                            .friction(settings.caster_friction)
                            .friction_combine_rule(CoefficientCombineRule::Min),
                        Some(bodies.handle(body)?),
                    ),
                );
            }
        }
        // Declared supports: frictionless balls on the links that carry them.
        for support in &description.roles.supports {
            let name = &description.links[support.link].name;
            let frame = model.frame_index(name).ok_or_else(|| PlantError::Engine {
                reason: format!("support link {name} has no link frame"),
            })?;
            let f = &model.frames[frame];
            let body = f.body.max(PLATFORM_BODY);
            let placement = bodies.frames[body]
                .inverse()
                .compose(&f.placement)
                .compose(&Placement::from_translation(support.center));
            colliders.push(
                world.insert_collider(
                    ColliderBuilder::ball(support.radius)
                        .position(to_pose(&placement))
                        .density(0.0)
                        .friction(settings.caster_friction)
                        .friction_combine_rule(CoefficientCombineRule::Min),
                    Some(bodies.handle(body)?),
                ),
            );
        }
        Ok(colliders)
    }

    /// The collision shapes of every link the arm moves (on a body past the platform, not a
    /// wheel or a caster), massless, so that the arm meets the ground instead of passing
    /// through it. The multibody's self-contacts are off, so they touch nothing but the ground.
    /// Cylinders are Rapier cylinders turned onto the URDF's z axis; meshes their convex hulls.
    fn insert_links(
        world: &mut PhysicsWorld,
        description: &Description,
        model: &Model,
        bodies: &Bodies,
        settings: &RapierSettings,
    ) -> Result<(), PlantError> {
        let wheel_bodies: Vec<usize> = model.wheels.iter().map(|w| w.coordinate).collect();
        for (index, link) in description.links.iter().enumerate() {
            if description.roles.casters.contains(&index) {
                continue;
            }
            let Some(frame) = model.frame_index(&link.name) else {
                continue;
            };
            let f = &model.frames[frame];
            if f.body <= PLATFORM_BODY || wheel_bodies.contains(&f.body) {
                continue;
            }
            for c in &link.collisions {
                let Some((shape, turn)) = collider_of(&c.shape, Cylinders::AsCylinders) else {
                    continue;
                };
                let mut placement = bodies.frames[f.body]
                    .inverse()
                    .compose(&f.placement)
                    .compose(&c.origin);
                if let Some(turn) = turn {
                    placement = placement.compose(&turn);
                }
                world.insert_collider(
                    shape
                        .position(to_pose(&placement))
                        .density(0.0)
                        .friction(settings.friction),
                    Some(bodies.handle(f.body)?),
                );
            }
        }
        Ok(())
    }

    /// The robot's linear momentum `Σ m_i v_i` (Rapier's velocities are its bodies' centre of
    /// mass velocities), kg m/s.
    fn linear_momentum(&self) -> Vector3<f64> {
        let mut p = Vector3::zeros();
        for b in self
            .handles
            .iter()
            .flatten()
            .filter_map(|h| self.world.bodies.get(*h))
        {
            let v = b.linvel();
            p += Vector3::new(v.x, v.y, v.z) * b.mass();
        }
        p
    }

    /// The robot's mass and centre of mass as Rapier holds them, world frame.
    fn mass_center(&self) -> (f64, Vector3<f64>) {
        let (mut m, mut moment) = (0.0, Vector3::zeros());
        for b in self
            .handles
            .iter()
            .flatten()
            .filter_map(|h| self.world.bodies.get(*h))
        {
            let c = b.center_of_mass();
            m += b.mass();
            moment += Vector3::new(c.x, c.y, c.z) * b.mass();
        }
        (m, if m > 0.0 { moment / m } else { moment })
    }

    /// The support (index into [`Supports`]) a contact of `collider` at world point `p` loads:
    /// its wheel, the nearest caster support of a caster, none for any other link.
    fn support_of(
        &self,
        collider: ColliderHandle,
        p: &Vector3<f64>,
        points: &[Vector3<f64>],
    ) -> Option<usize> {
        if let Some(k) = self.wheels.iter().position(|w| w.collider == collider) {
            return Some(k);
        }
        if !self.caster_colliders.contains(&collider) {
            return None;
        }
        (2..points.len()).min_by(|&a, &b| {
            let da = (points[a].xy() - p.xy()).norm_squared();
            let db = (points[b].xy() - p.xy()).norm_squared();
            da.total_cmp(&db)
        })
    }

    fn multibody(&self) -> Option<&Multibody> {
        self.world.multibody_joints.get_multibody(self.multibody)
    }

    /// World pose of the platform's (URDF root link) frame.
    fn root_pose(&self) -> Option<Isometry3<f64>> {
        self.body_pose(PLATFORM_BODY)
    }

    /// World pose of model body `i`'s frame.
    fn body_pose(&self, i: usize) -> Option<Isometry3<f64>> {
        let h = self.handles.get(i).copied().flatten()?;
        let rapier: Isometry3<f64> = (*self.world.bodies.get(h)?.position()).into();
        Some(rapier * self.frames_inverse[i])
    }

    /// Heading of the platform's x axis, unwrapped to stay near `previous`.
    fn measured_yaw(&self, previous: f64) -> f64 {
        let Some(pose) = self.root_pose() else {
            return previous;
        };
        let x = pose.rotation * Vector3::x();
        let yaw = x.y.atan2(x.x);
        let turns = ((previous - yaw) / std::f64::consts::TAU).round();
        yaw + turns * std::f64::consts::TAU
    }

    /// Mass, centre of mass (in the body frame) and inertia about the centre of mass of the
    /// Rapier body that carries model body `i`, as Rapier holds them.
    pub fn body_mass_properties(&self, i: usize) -> Option<(f64, Vector3<f64>, Matrix3<f64>)> {
        let b = self
            .world
            .bodies
            .get(self.handles.get(i).copied().flatten()?)?;
        let mp = b.mass_properties().local_mprops;
        let m = mp.reconstruct_inertia_matrix();
        let inertia = Matrix3::new(
            m.x_axis.x, m.y_axis.x, m.z_axis.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, m.x_axis.z,
            m.y_axis.z, m.z_axis.z,
        );
        // Back into the model body frame (the platform's Rapier frame sits at its centre of mass).
        let f = &self.frames[i];
        let com = f.transform_point(&Vector3::new(
            mp.local_com.x,
            mp.local_com.y,
            mp.local_com.z,
        ));
        Some((
            mp.mass(),
            com,
            f.rotation * inertia * f.rotation.transpose(),
        ))
    }

    /// Normal load on each wheel contact and on everything else touching the ground, N.
    pub fn ground_loads(&self) -> (f64, f64, f64) {
        let mut total = 0.0;
        for pair in self.world.narrow_phase.contact_pairs() {
            if pair.collider1 == self.ground || pair.collider2 == self.ground {
                total += pair.total_impulse().z.abs() / self.step;
            }
        }
        let [right, left] = self.contacts.map(|c| c.load);
        (right, left, total - right - left)
    }

    /// Height of the platform's root frame above the ground, m.
    pub fn base_height(&self) -> f64 {
        self.root_pose().map_or(f64::NAN, |p| p.translation.z)
    }

    fn apply_joint_torques(&mut self) {
        for h in self.handles.iter().flatten() {
            if let Some(b) = self.world.bodies.get_mut(*h) {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        for k in 0..self.torques.len() {
            let coordinate = self.model.reduced_coordinates[k];
            self.apply_generalized_force(coordinate, self.torques[k]);
        }
        // `<dynamics friction>` as the analytic plants and the controllers' nominal model have
        // it, `f tanh(q'/ε)` at the step's start rate (its damping is Rapier's own, implicit).
        if self.joint_friction != JointFriction::Model {
            return;
        }
        for c in FIRST_JOINT..self.model.nv() {
            let friction = self.model.joint_friction[c];
            if friction > 0.0 {
                let v = self.state_v[c];
                self.apply_generalized_force(c, -friction * (v / FRICTION_VELOCITY).tanh());
            }
        }
    }

    /// Applies the generalized force `tau` of one joint coordinate as an equal and opposite
    /// pair of body torques (revolute) or forces (prismatic) on its child and parent links.
    fn apply_generalized_force(&mut self, coordinate: usize, tau: f64) {
        if tau == 0.0 {
            return;
        }
        let body = &self.model.bodies[coordinate];
        let (Some(child), Some(parent)) = (
            self.handles[coordinate],
            body.parent.and_then(|p| self.handles[p]),
        ) else {
            return;
        };
        let Some(child_pose) = self.body_pose(coordinate) else {
            return;
        };
        match body.joint {
            JointModel::Revolute(axis) => {
                let a = vec3(&(child_pose.rotation * axis.into_inner())) * tau;
                if let Some(b) = self.world.bodies.get_mut(child) {
                    b.add_torque(a, true);
                }
                if let Some(b) = self.world.bodies.get_mut(parent) {
                    b.add_torque(-a, true);
                }
            }
            JointModel::Prismatic(axis) => {
                let f = vec3(&(child_pose.rotation * axis.into_inner())) * tau;
                let point = vec3(&child_pose.translation.vector);
                if let Some(b) = self.world.bodies.get_mut(child) {
                    b.add_force_at_point(f, point, true);
                }
                if let Some(b) = self.world.bodies.get_mut(parent) {
                    b.add_force_at_point(-f, point, true);
                }
            }
        }
    }

    /// Full coordinates and velocities from the multibody state, into `q` and `v` (of the
    /// model's size).
    fn state_into(&self, q: &mut DVector<f64>, v: &mut DVector<f64>) {
        let n = self.model.nv();
        q.fill(0.0);
        v.fill(0.0);
        let Some(mb) = self.multibody() else {
            return;
        };
        if let Some(pose) = self.root_pose() {
            q[0] = pose.translation.x;
            q[1] = pose.translation.y;
        }
        q[PLATFORM_BODY] = self.yaw;
        let gv = mb.generalized_velocity();
        if mb.root().joint().ndofs() == 6 {
            // The free root's linear velocity is that of the platform's centre of mass; the
            // sensors report the root frame origin's: v_O = v_C + ω × (p_O − p_C).
            let omega = Vector3::new(gv[3], gv[4], gv[5]);
            let com = self.handles[PLATFORM_BODY]
                .and_then(|h| self.world.bodies.get(h))
                .map_or(Vector3::zeros(), |b| {
                    let c = b.center_of_mass();
                    Vector3::new(c.x, c.y, c.z)
                });
            let origin = self.root_pose().map_or(com, |p| p.translation.vector);
            let v_origin = Vector3::new(gv[0], gv[1], gv[2]) + omega.cross(&(origin - com));
            v[0] = v_origin.x;
            v[1] = v_origin.y;
            v[PLATFORM_BODY] = gv[5];
        }
        for i in FIRST_JOINT..n {
            if let Some(link) = self.links[i].and_then(|l| mb.link(l)) {
                let coords = link.joint().coords();
                q[i] = match self.model.bodies[i].joint {
                    JointModel::Revolute(_) => coords[3],
                    JointModel::Prismatic(_) => coords[0],
                };
                v[i] = gv[link.assembly_id()];
            }
        }
    }

    /// Per wheel: normal load (N), longitudinal and lateral slip velocity of the contact point
    /// (m/s) and whether the friction force is at the Coulomb limit. The velocity is that of
    /// the wheel's material point below its centre, `J(q_k) v_(k+1)`: the step's new rates at
    /// the configuration `q` of the step's start, where Rapier built the contact constraints it
    /// solved for them. (At the step's end configuration a gripping wheel would show a spurious
    /// sideways velocity of `dt` times the centripetal acceleration, 1e-5 m/s on Ch. 4 Sim. III,
    /// from the turn during the step, not from sliding.)
    fn wheel_signals(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        let (s, c) = q[PLATFORM_BODY].sin_cos();
        let axle_root = self.model.axle_direction;
        let axle = Vector3::new(
            c * axle_root.x - s * axle_root.y,
            s * axle_root.x + c * axle_root.y,
            0.0,
        );
        let forward = axle.cross(&Vector3::z());
        let mut kinematics = kinematics(&self.model, &mut self.data, q);
        for k in 0..2 {
            let w = self.wheels[k].clone();
            let (load, tangential) = match self
                .world
                .narrow_phase
                .contact_pair(w.collider, self.ground)
            {
                Some(pair) => {
                    let (mut n, mut t) = (0.0, 0.0);
                    for m in pair.manifolds() {
                        for point in &m.points {
                            n += point.data.impulse;
                            t += point.data.tangent_impulse.norm();
                        }
                    }
                    (n / self.step, t / self.step)
                }
                None => (0.0, 0.0),
            };
            // Velocity of the wheel's material point at the contact, from the multibody state.
            let x = kinematics.frame_pose(w.frame);
            let j = kinematics.frame_jacobian_at(w.frame, &x.translation);
            let jv = &mut self.contact_twist;
            j.mul_to(v, jv);
            let (v_origin, omega) = (
                Vector3::new(jv[0], jv[1], jv[2]),
                Vector3::new(jv[3], jv[4], jv[5]),
            );
            let center = x.transform_point(&w.center_in_frame);
            let v_center = v_origin + omega.cross(&(center - x.translation));
            let v_contact = v_center + omega.cross(&Vector3::new(0.0, 0.0, -w.radius));
            // Sliding: the contact point moves faster than SLIDING_SPEED (a sticking ball contact
            // creeps at about 4e-5 m/s), or the friction force is at the Coulomb limit.
            let slip_speed = (v_contact.x * v_contact.x + v_contact.y * v_contact.y).sqrt();
            let saturated = load > 0.0 && tangential >= 0.999 * self.friction * load;
            let sliding =
                slip_speed > SLIDING_SPEED || (saturated && slip_speed > 0.1 * SLIDING_SPEED);
            self.contacts[k] = ContactReading {
                load,
                slip_longitudinal: v_contact.dot(&forward),
                slip_lateral: v_contact.dot(&axle),
                sliding,
            };
        }
    }
}

impl Plant for Rapier {
    fn name(&self) -> &str {
        PlantKind::Rapier.name()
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
        self.state_into(&mut sensed.q, &mut sensed.v);
        crate::nonholonomic::reduced_from_velocity_into(&self.model, &sensed.v, &mut sensed.nu);
    }
    fn set_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        check_length("torque", torques.len(), &self.model.reduced_names)?;
        if torques.iter().any(|t| !t.is_finite()) {
            return Err(PlantError::NotFinite {
                time: self.time,
                what: "torque".into(),
                values: format!("{torques:?}"),
            });
        }
        self.torques.copy_from_slice(torques);
        Ok(())
    }
    fn step(&mut self) -> Result<(), PlantError> {
        self.apply_joint_torques();
        self.world.step();
        // t = k h exactly, not a running sum that gathers rounding.
        self.steps += 1;
        self.time = self.steps as f64 * self.step;
        let momentum = self.linear_momentum();
        self.momentum_rate = (momentum - self.momentum) / self.step;
        self.momentum = momentum;
        self.yaw = self.measured_yaw(self.yaw);
        // The step started where the last one ended.
        std::mem::swap(&mut self.step_start_q, &mut self.state_q);
        let (mut q, mut v, start) = (
            std::mem::take(&mut self.state_q),
            std::mem::take(&mut self.state_v),
            std::mem::take(&mut self.step_start_q),
        );
        self.state_into(&mut q, &mut v);
        let finite = q.iter().chain(v.iter()).all(|x| x.is_finite());
        if finite {
            self.wheel_signals(&start, &v);
        }
        self.step_start_q = start;
        let error = (!finite).then(|| PlantError::NotFinite {
            time: self.time,
            what: "Rapier state".into(),
            values: named_values(&self.model.coordinate_names, &q),
        });
        (self.state_q, self.state_v) = (q, v);
        error.map_or(Ok(()), Err)
    }
    fn end_effector_position(&mut self) -> Option<Vector3<f64>> {
        let frame = self.model.end_effector?;
        let f = &self.model.frames[frame];
        let pose = self.body_pose(f.body)?;
        let local = to_iso(&f.placement);
        Some((pose * local).translation.vector)
    }
    fn supports(&self) -> Option<&Supports> {
        (!self.fixed_base).then_some(&self.supports)
    }
    fn links_meet_the_ground(&self) -> bool {
        self.link_colliders
    }
    /// The reaction of the last step's contacts: each support's load is the normal impulse of
    /// its colliders' ground contacts over the step, the vertical force their sum with every
    /// other link's ground contacts, the horizontal force the rate of the robot's linear
    /// momentum over the step (the friction forces' sum: gravity is vertical), and the moment
    /// about the centre of mass that of the normal forces at their contact points plus that of
    /// the horizontal force on the ground plane.
    fn ground_reaction_into(&mut self, out: &mut GroundReaction) -> bool {
        // Before the first step there are no contacts yet.
        if self.fixed_base || self.time <= 0.0 {
            return false;
        }
        let Some(root) = self.root_pose() else {
            return false;
        };
        let height = -self.model.base_height;
        out.points.clear();
        out.points.extend(self.supports.points.iter().map(|p| {
            let w = root.transform_point(&nalgebra::Point3::new(p.x, p.y, height));
            Vector3::new(w.x, w.y, 0.0)
        }));
        out.loads.clear();
        out.loads.resize(out.points.len(), 0.0);
        let (_, com) = self.mass_center();
        let (mut f_z, mut moment) = (0.0, Vector3::zeros());
        for pair in self.world.narrow_phase.contact_pairs() {
            let other = if pair.collider1 == self.ground {
                pair.collider2
            } else if pair.collider2 == self.ground {
                pair.collider1
            } else {
                continue;
            };
            let Some(pose) = self.world.colliders.get(other).map(|c| {
                let pose: Isometry3<f64> = (*c.position()).into();
                pose
            }) else {
                continue;
            };
            for m in pair.manifolds() {
                for point in &m.points {
                    let f = point.data.impulse / self.step;
                    if f <= 0.0 {
                        continue;
                    }
                    let local = if pair.collider1 == other {
                        point.local_p1
                    } else {
                        point.local_p2
                    };
                    let p = pose.transform_point(&nalgebra::Point3::new(local.x, local.y, local.z));
                    let p = Vector3::new(p.x, p.y, p.z);
                    f_z += f;
                    moment += (p - com).cross(&Vector3::new(0.0, 0.0, f));
                    if let Some(k) = self.support_of(other, &p, &out.points) {
                        out.loads[k] += f;
                    }
                }
            }
        }
        let horizontal = Vector3::new(self.momentum_rate.x, self.momentum_rate.y, 0.0);
        moment += Vector3::new(0.0, 0.0, -com.z).cross(&horizontal);
        out.force = Vector3::new(horizontal.x, horizontal.y, f_z);
        out.moment = moment;
        out.center_of_mass = com;
        out.infeasible = false;
        out.contact = true;
        let r = root.rotation.to_rotation_matrix();
        let r = r.matrix();
        out.up = Vector3::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]);
        out.roll = r[(2, 1)].atan2(r[(2, 2)]);
        out.pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        true
    }
    fn declare_signals(&mut self, schema: &mut SchemaBuilder) {
        self.contact_signals = self
            .model
            .wheels
            .iter()
            .map(|w| ContactSignals::declare(schema, &w.name))
            .collect();
        self.height_signal = Some(schema.declare("base_z", "m", SignalKind::BaseHeight));
    }
    fn write_signals(&mut self, row: &mut RowSink) {
        for (handles, contact) in self.contact_signals.iter().zip(&self.contacts) {
            handles.write(row, contact);
        }
        if let Some(id) = self.height_signal {
            let z = self.root_pose().map_or(f64::NAN, |p| p.translation.z);
            row.write(id, z);
        }
    }
}
