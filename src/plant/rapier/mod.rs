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
//!   `<dynamics damping>` is Rapier's (implicit) per-DoF damping and `<dynamics friction>` a
//!   velocity motor towards zero rate whose force is capped at the friction, solved with the
//!   contacts: exact Coulomb friction with stiction, the law every plant integrates
//!   (`plant::JointResistance`; `joint_friction = "smooth"` applies the nominal model's
//!   `f tanh(q'/ε)`, ε = [`FRICTION_VELOCITY`], instead). **Mimic joints** are held to their master by Rapier's
//!   multibody DoF coupling, the velocity-level equality `q = m q_master + o` solved with the
//!   contacts (its constraint force acts on both joints).
//! - Collision meshes of casters (and of a base whose mesh reaches the ground) are convex hulls
//!   of their STL vertices.
//! - Friction is Rapier's `Coulomb` model (one friction cone per contact point), not its default
//!   `Simplified` model, whose extra twist constraint resists turning on point contacts.
//! - **The two wheels' lateral friction is split by load in the warm start** after every step
//!   ([`lateral_split`], `[rapier] wheel_lateral_split`): rigid contacts leave the split
//!   undetermined, and the squeeze Rapier's warm start kept turned into a yaw couple on a robot
//!   whose axles are tilted in a pitched platform (docs/plants.md).

mod build;
mod convert;
mod lateral_split;
mod settings;
mod terrain;

use convert::{to_iso, vec3};
pub use lateral_split::LateralSplit;
pub use settings::{CoriolisTreatment, JointFriction, RapierSettings, FRICTION_MOTOR_VELOCITY};

use super::{
    check_length, ContactReading, ContactSignals, GroundReaction, Plant, PlantError, PlantKind,
    Sensed, Supports,
};
use crate::log::{named_values, RowSink, SchemaBuilder, SignalKind};
use crate::model::{
    kinematics, Data, JointModel, Model, FIRST_JOINT, FRICTION_VELOCITY, PLATFORM_BODY,
};
use crate::spatial::Placement;
use nalgebra::{DVector, Isometry3, Matrix3, Vector3};
use rapier3d_f64::prelude::*;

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
    /// Whether the ground has colliders besides its half-space (`[terrain]` obstacles, a
    /// heightfield and its contact planes): a wheel's ground contacts are then gathered from
    /// every ground collider.
    terrain_geometry: bool,
    /// The ball supports' contact planes over a heightfield.
    contact_planes: Option<terrain::ContactPlanes>,
    /// The terrain's hook (a `[terrain]` with regions or uneven ground).
    terrain_hook: Option<terrain::TerrainHook>,
    /// The ground (`[terrain]`).
    terrain: Option<std::sync::Arc<crate::terrain::Terrain>>,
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
    /// How the warm start's lateral friction is split between the wheels after each step.
    lateral_split: LateralSplit,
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

impl Rapier {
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

    /// Whether `collider` is the ground's: its half-space or a terrain collider.
    fn is_ground(&self, collider: ColliderHandle) -> bool {
        terrain::is_ground(&self.world.colliders, collider)
    }

    /// The normal and the tangential force of the ground's contacts on the wheel `collider`
    /// over the last step, N.
    fn wheel_contact_forces(&self, collider: ColliderHandle) -> (f64, f64) {
        let (mut n, mut t) = (0.0, 0.0);
        let mut add = |pair: &ContactPair| {
            for m in pair.solver_manifolds() {
                for point in &m.points {
                    n += point.data.impulse;
                    t += point.data.tangent_impulse.norm();
                }
            }
        };
        let narrow = &self.world.narrow_phase;
        if !self.terrain_geometry {
            if let Some(pair) = narrow.contact_pair(collider, self.ground) {
                add(pair);
            }
        } else {
            for pair in narrow.contact_pairs_with(collider) {
                let other = if pair.collider1 == collider {
                    pair.collider2
                } else {
                    pair.collider1
                };
                if self.is_ground(other) {
                    add(pair);
                }
            }
        }
        (n / self.step, t / self.step)
    }

    /// Normal load on each wheel contact and on everything else touching the ground, N.
    pub fn ground_loads(&self) -> (f64, f64, f64) {
        let mut total = 0.0;
        for pair in self.world.narrow_phase.contact_pairs() {
            if self.is_ground(pair.collider1) || self.is_ground(pair.collider2) {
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

    /// The wheels' lateral squeeze taken out of the warm start ([`lateral_split`]).
    fn relax_lateral_squeeze(&mut self) {
        let Some(pose) = self.root_pose() else {
            return;
        };
        let a = pose.rotation * self.model.axle_direction;
        lateral_split::relax_lateral_squeeze(
            &mut self.world.narrow_phase,
            [self.wheels[0].collider, self.wheels[1].collider],
            self.ground,
            rapier3d_f64::math::Vector::new(a.x, a.y, a.z),
        );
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
        // `<dynamics friction>` as the controllers' nominal model has it, `f tanh(q'/ε)` at the
        // step's start rate, only when asked for (the default is the friction motor).
        if self.joint_friction != JointFriction::Smooth {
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
        let forces = self
            .wheels
            .each_ref()
            .map(|w| self.wheel_contact_forces(w.collider));
        let mut kinematics = kinematics(&self.model, &mut self.data, q);
        for (k, (load, tangential)) in forces.into_iter().enumerate() {
            let w = self.wheels[k].clone();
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
            let mu = (self.terrain.as_ref())
                .map_or(self.friction, |t| t.mu_or(center.xy(), self.friction));
            let saturated = load > 0.0 && tangential >= 0.999 * mu * load;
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
    /// A drivetrain's damping on top of the URDF's, as Rapier's implicit per-DoF damping.
    fn set_drive_damping(&mut self, damping: &[f64]) -> Result<(), PlantError> {
        super::check_damping(self.time, damping, &self.model.reduced_names)?;
        let Some(mb) = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
        else {
            return Err(PlantError::Engine {
                reason: "the robot's multibody is missing".into(),
            });
        };
        for (j, &extra) in damping.iter().enumerate() {
            let c = self.model.reduced_coordinates[j];
            if let Some(link) = self.links[c].and_then(|l| mb.link(l)) {
                let dof = link.assembly_id();
                mb.damping_mut()[dof] = self.model.joint_damping[c] + extra;
            }
        }
        Ok(())
    }
    fn step(&mut self) -> Result<(), PlantError> {
        self.apply_joint_torques();
        if let Some(planes) = &self.contact_planes {
            planes.place(&mut self.world);
        }
        match &self.terrain_hook {
            Some(hook) => self.world.step_with_events(hook, &()),
            None => self.world.step(),
        }
        if self.lateral_split == LateralSplit::Load {
            self.relax_lateral_squeeze();
        }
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
    fn models_terrain(&self) -> bool {
        true
    }
    /// The reaction of the last step's contacts: each support's load is the normal impulse of
    /// its colliders' ground contacts over the step, the vertical force their sum with every
    /// other link's ground contacts, the horizontal force the rate of the robot's linear
    /// momentum over the step less gravity's part along the ground (the friction forces' sum), and the moment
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
        let terrain = self.terrain.as_ref().filter(|t| t.config.has_geometry());
        out.points.extend(self.supports.points.iter().map(|p| {
            let w = root.transform_point(&nalgebra::Point3::new(p.x, p.y, height));
            // On uneven ground each support stands at the ground's height below it.
            let z = terrain.map_or(0.0, |t| t.height_at(nalgebra::Vector2::new(w.x, w.y)));
            Vector3::new(w.x, w.y, z)
        }));
        out.loads.clear();
        out.loads.resize(out.points.len(), 0.0);
        let (mass, com) = self.mass_center();
        let (mut f_z, mut moment) = (0.0, Vector3::zeros());
        for pair in self.world.narrow_phase.contact_pairs() {
            let other = if self.is_ground(pair.collider1) {
                pair.collider2
            } else if self.is_ground(pair.collider2) {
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
            for m in pair.solver_manifolds() {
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
        // The ground's force along the plane: the momentum's rate less gravity's part along it
        // (none on a level ground).
        let g = self.model.gravity;
        let horizontal = Vector3::new(
            self.momentum_rate.x - mass * g.x,
            self.momentum_rate.y - mass * g.y,
            0.0,
        );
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
