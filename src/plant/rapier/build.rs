//! Building the Rapier world of a robot: its bodies at their masses, its joints with their
//! limits, damping and mimic couplings, its wheels' contact balls, its casters' and links'
//! colliders, and the initial state. [`Rapier::new`] runs these stages in order.

use super::super::{check_start, ContactReading, PlantError, PlantSetup, Supports};
use super::convert::{to_iso, to_pose, vec3};
use super::{
    CoriolisTreatment, JointFriction, Rapier, RapierSettings, WheelContact, FRICTION_MOTOR_VELOCITY,
};
use crate::description::{Description, Shape};
use crate::model::{forward_kinematics, Data, JointModel, Model, FIRST_JOINT, PLATFORM_BODY};
use crate::spatial::{Placement, RigidInertia};
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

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
    /// let setup = PlantSetup { description: &description, model: &model, q0: &q0, nu0: &nu0, step: 1e-3, terrain: None };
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
        check_start(&model, q0, nu0, step)?;
        settings.check()?;
        // A `[terrain] mu` is the ground's and the wheels' friction.
        let terrain = setup.terrain.cloned();
        let mut owned = None;
        if let Some(mu) = terrain.as_ref().and_then(|t| t.config.mu) {
            owned = Some(RapierSettings {
                friction: mu,
                ..settings.clone()
            });
        }
        let settings = owned.as_ref().unwrap_or(settings);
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
        // With a friction map or uneven ground every ground collider asks the hook.
        let hooked = terrain
            .as_ref()
            .is_some_and(|t| t.has_regions() || t.config.has_geometry());
        let hooks = if hooked {
            ActiveHooks::MODIFY_SOLVER_CONTACTS
        } else {
            ActiveHooks::empty()
        };
        let ground = world.insert_collider(
            ColliderBuilder::halfspace(nalgebra::Unit::new_unchecked(Vector::Z))
                .friction(settings.friction)
                .active_hooks(hooks),
            None,
        );
        let (terrain_colliders, heightfield) = terrain.as_ref().map_or((Vec::new(), None), |t| {
            super::terrain::insert_terrain(&mut world, t, settings.friction, hooks)
        });
        let wheels = Self::insert_wheels(&mut world, setup.description, &model, &bodies, settings)?;
        let caster_colliders =
            Self::insert_casters(&mut world, setup.description, &model, &bodies, settings)?;
        if settings.link_colliders {
            Self::insert_links(&mut world, setup.description, &model, &bodies, settings)?;
        }
        // Over a heightfield each ball support meets a contact plane of its own.
        let supports: Vec<ColliderHandle> = (wheels.iter().map(|w| w.collider))
            .chain(caster_colliders.iter().copied())
            .collect();
        let contact_planes = super::terrain::ContactPlanes::insert(
            &mut world,
            heightfield,
            ground,
            &terrain_colliders,
            &supports,
            settings.friction,
            hooks,
        );
        let terrain_hook =
            (terrain.as_ref()).and_then(|t| super::terrain::TerrainHook::of(t, settings.friction));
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
            terrain_geometry: !terrain_colliders.is_empty(),
            contact_planes,
            terrain_hook,
            terrain,
            wheels,
            torques: DVector::zeros(nu),
            time: 0.0,
            steps: 0,
            step,
            friction: settings.friction,
            yaw: q0[PLATFORM_BODY],
            joint_friction: settings.joint_friction,
            lateral_split: settings.wheel_lateral_split,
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
            if friction > 0.0 && joint_friction == JointFriction::Coulomb {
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
        let mut armature = vec![0.0; mb.ndofs()];
        for i in FIRST_JOINT..model.nv() {
            if let Some(link) = links[i].and_then(|l| mb.link(l)) {
                displacement[link.assembly_id()] = q0[i];
                velocity[link.assembly_id()] = v0[i];
                damping[link.assembly_id()] = model.joint_damping[i];
                armature[link.assembly_id()] = model.armature[i];
            }
        }
        mb.damping_mut().copy_from_slice(&damping);
        // A gearbox's reflected rotor inertia (the model's armature): Rapier adds it to the
        // multibody mass matrix's diagonal, as mobman's CRBA does.
        if armature.iter().any(|a| *a != 0.0) {
            mb.armature_mut().copy_from_slice(&armature);
        }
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
}
