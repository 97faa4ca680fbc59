//! The general rigid-body model of a differential-drive mobile manipulator, built once from a
//! [`Description`] and never changed, and its scratch space [`Data`] (Pinocchio's Model/Data).
//!
//! Generalized coordinates `q = (base_x, base_y, base_yaw, joints…)`: the planar pose of the root
//! link frame in the world (its height is fixed by the wheels touching the ground z = 0; roll and
//! pitch are zero) followed by every non-fixed, non-locked URDF joint, parents before children in
//! document order. Velocities `v = q'` (world-frame x', y' and the yaw rate). Fixed joints (and
//! locked caster joints) are merged into their parent's inertia.
//!
//! Internally the planar base is three virtual joints (prismatic world x, prismatic world y,
//! revolute z), so every body has exactly one degree of freedom and body `i` carries coordinate `i`.

pub mod algorithms;
pub mod spatial;

pub use algorithms::*;

use crate::description::{Description, JointKind};
use nalgebra::{DMatrix, DVector, Unit, Vector3, Vector6};
use spatial::{Placement, RigidInertia};

/// The joint that moves a body relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointModel {
    /// Rotation about a unit axis of the body frame.
    Revolute(Unit<Vector3<f64>>),
    /// Translation along a unit axis of the body frame.
    Prismatic(Unit<Vector3<f64>>),
}

impl JointModel {
    /// Motion subspace `s` (a spatial motion in the body frame): `[a; 0]` or `[0; a]`.
    #[inline]
    pub fn motion_subspace(&self) -> Vector6<f64> {
        match self {
            JointModel::Revolute(a) => Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
            JointModel::Prismatic(a) => Vector6::new(0.0, 0.0, 0.0, a.x, a.y, a.z),
        }
    }

    /// The joint's displacement `X_J(q)`.
    #[inline]
    pub fn placement(&self, q: f64) -> Placement {
        match self {
            JointModel::Revolute(a) => Placement::from_axis_angle(a, q),
            JointModel::Prismatic(a) => Placement::from_translation(a.into_inner() * q),
        }
    }
}

/// A rigid body of the model (a URDF link with every link fixed to it).
#[derive(Clone, Debug)]
pub struct Body {
    /// Name of the URDF link (or `base_x`/`base_y` for the massless virtual base bodies).
    pub name: String,
    /// Parent body, `None` for the first virtual base body (whose parent is the world).
    pub parent: Option<usize>,
    /// The joint moving this body; its coordinate is the body's index.
    pub joint: JointModel,
    /// Pose of the joint frame in the parent body frame, `X_PJ`; the body frame is
    /// `X_PB(q) = X_PJ · X_J(q)`.
    pub tree_placement: Placement,
    /// Inertia about the body frame origin, body axes.
    pub inertia: RigidInertia,
}

/// A named frame rigidly attached to a body: every URDF link has one.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The URDF link name.
    pub name: String,
    /// The body it is attached to.
    pub body: usize,
    /// Pose of the frame in the body frame.
    pub placement: Placement,
}

/// A driven wheel, as the nonholonomic constraint sees it.
#[derive(Clone, Debug)]
pub struct WheelModel {
    /// URDF joint name.
    pub name: String,
    /// Coordinate index of the wheel angle.
    pub coordinate: usize,
    /// Rolling radius, m.
    pub radius: f64,
    /// Wheel centre in the root (platform) frame.
    pub center: Vector3<f64>,
    /// +1 when a positive wheel rate drives the wheel forward (+x of the root frame), −1 otherwise.
    pub forward_sign: f64,
}

/// How a joint coordinate follows the reduced coordinates `ν`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReducedMap {
    /// Column of `ν` that drives this coordinate.
    pub column: usize,
    /// `q'_i = factor · ν_column` (1, or a mimic multiplier).
    pub factor: f64,
    /// Offset of a mimic joint, `q_i = factor · q_master + offset` (0 otherwise).
    pub offset: f64,
}

/// The immutable model. Build it with [`Model::new`].
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name.
    pub name: String,
    /// Bodies; body `i` is moved by coordinate `i`. Bodies 0–2 are the planar base
    /// (body 2 is the platform, the URDF root link with everything fixed to it).
    pub bodies: Vec<Body>,
    /// Coordinate names: `base_x`, `base_y`, `base_yaw`, then URDF joint names.
    pub coordinate_names: Vec<String>,
    /// URDF link frames.
    pub frames: Vec<Frame>,
    /// Gravity in the world frame, m/s².
    pub gravity: Vector3<f64>,
    /// Height of the root link frame above the ground, m.
    pub base_height: f64,
    /// The driven wheels, right then left.
    pub wheels: [WheelModel; 2],
    /// Unit axle direction in the root frame (right wheel centre to left wheel centre, horizontal).
    pub axle_direction: Vector3<f64>,
    /// Coordinates of the arm joints, platform to end effector.
    pub arm: Vec<usize>,
    /// Frame index of the end effector, if there is an arm.
    pub end_effector: Option<usize>,
    /// For each coordinate from 3 on: how it follows `ν` (index `i − 3`).
    pub reduced_map: Vec<ReducedMap>,
    /// Names of the reduced coordinates `ν`: right wheel, left wheel, arm joints, other joints.
    pub reduced_names: Vec<String>,
    /// Coordinate index of each reduced coordinate.
    pub reduced_coordinates: Vec<usize>,
    /// Platform velocity in the root frame `(v_x, v_y, ω)` per unit wheel rate: `K` in
    /// `(v_x, v_y, ω)ᵀ = K (φ'_r, φ'_l)ᵀ`, the rolling constraints (3.10)–(3.11) and θ' = h(q1' − q2')
    /// solved for any wheel placement.
    pub base_from_wheels: nalgebra::Matrix3x2<f64>,
    /// Effort limit of each coordinate (infinite for the base and unlimited joints).
    pub effort_limits: Vec<f64>,
}

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

impl Model {
    /// Builds the model with standard gravity (9.81 m/s² along −z).
    pub fn new(description: &Description) -> Self {
        Self::with_gravity(description, STANDARD_GRAVITY)
    }

    /// Builds the model with gravity `g` (m/s²) along −z.
    pub fn with_gravity(d: &Description, g: f64) -> Self {
        let roles = &d.roles;
        let poses = d.zero_poses();
        let base_height = -roles.ground_height;
        let x_axis = Vector3::x_axis();
        let y_axis = Vector3::y_axis();
        let z_axis = Vector3::z_axis();
        let mut bodies = vec![
            Body {
                name: "base_x".into(),
                parent: None,
                joint: JointModel::Prismatic(x_axis),
                tree_placement: Placement::identity(),
                inertia: RigidInertia::zero(),
            },
            Body {
                name: "base_y".into(),
                parent: Some(0),
                joint: JointModel::Prismatic(y_axis),
                tree_placement: Placement::identity(),
                inertia: RigidInertia::zero(),
            },
            Body {
                name: d.links[d.root].name.clone(),
                parent: Some(1),
                joint: JointModel::Revolute(z_axis),
                tree_placement: Placement::from_translation(Vector3::new(0.0, 0.0, base_height)),
                inertia: RigidInertia::zero(),
            },
        ];
        let mut coordinate_names: Vec<String> =
            vec!["base_x".into(), "base_y".into(), "base_yaw".into()];
        let mut effort_limits = vec![f64::INFINITY; 3];
        // body index of each link that owns a body
        let mut body_of_link = vec![usize::MAX; d.links.len()];
        body_of_link[d.root] = 2;
        let mut joint_coordinate = vec![usize::MAX; d.joints.len()];
        for link in d.topological_links() {
            let Some(j) = d.parent_joint(link) else {
                continue;
            };
            let joint = &d.joints[j];
            if !joint.kind.is_movable() || roles.locked_joints.contains(&j) {
                continue;
            }
            let owner = d.rigid_owner(joint.parent);
            let parent_body = body_of_link[owner];
            let tree_placement = poses[owner]
                .inverse()
                .compose(&poses[joint.parent])
                .compose(&joint.origin);
            let joint_model = match joint.kind {
                JointKind::Revolute { axis, .. } | JointKind::Continuous { axis } => {
                    JointModel::Revolute(axis)
                }
                JointKind::Prismatic { axis, .. } => JointModel::Prismatic(axis),
                JointKind::Fixed => continue,
            };
            body_of_link[link] = bodies.len();
            joint_coordinate[j] = bodies.len();
            bodies.push(Body {
                name: d.links[link].name.clone(),
                parent: Some(parent_body),
                joint: joint_model,
                tree_placement,
                inertia: RigidInertia::zero(),
            });
            coordinate_names.push(joint.name.clone());
            effort_limits.push(joint.effort_limit);
        }
        // Merge every link's inertia into the body that carries it, and make the frames.
        let mut frames = Vec::with_capacity(d.links.len());
        for (i, link) in d.links.iter().enumerate() {
            let owner = d.rigid_owner(i);
            let body = body_of_link[owner];
            let placement = poses[owner].inverse().compose(&poses[i]);
            bodies[body].inertia = bodies[body]
                .inertia
                .add(&link.inertia.to_parent(&placement));
            frames.push(Frame {
                name: link.name.clone(),
                body,
                placement,
            });
        }

        // Wheels and the planar rolling constraints.
        let wheel = |w: &crate::description::Wheel| WheelModel {
            name: d.joints[w.joint].name.clone(),
            coordinate: joint_coordinate[w.joint],
            radius: w.radius,
            center: w.center,
            forward_sign: 0.0,
        };
        let mut wheels = [wheel(&roles.right_wheel), wheel(&roles.left_wheel)];
        let mut axle = roles.left_wheel.center - roles.right_wheel.center;
        axle.z = 0.0;
        let axle_direction = axle.normalize();
        for (w, desc) in wheels
            .iter_mut()
            .zip([&roles.right_wheel, &roles.left_wheel])
        {
            w.forward_sign = desc.axis.dot(&axle_direction).signum();
        }
        let base_from_wheels = rolling_basis(&wheels, &axle_direction);

        // Reduced coordinates: right wheel, left wheel, arm joints, other joints.
        let mut reduced_coordinates = vec![wheels[0].coordinate, wheels[1].coordinate];
        let arm: Vec<usize> = roles.arm.iter().map(|&j| joint_coordinate[j]).collect();
        reduced_coordinates.extend(&arm);
        let mut others: Vec<usize> = roles
            .other_joints
            .iter()
            .map(|&j| joint_coordinate[j])
            .collect();
        others.sort_unstable();
        reduced_coordinates.extend(&others);
        let reduced_names = reduced_coordinates
            .iter()
            .map(|&c| coordinate_names[c].clone())
            .collect();
        let mut reduced_map = vec![
            ReducedMap {
                column: usize::MAX,
                factor: 0.0,
                offset: 0.0
            };
            bodies.len() - 3
        ];
        for (column, &c) in reduced_coordinates.iter().enumerate() {
            reduced_map[c - 3] = ReducedMap {
                column,
                factor: 1.0,
                offset: 0.0,
            };
        }
        // Mimic joints follow their master (chains resolved; the parser rejected unknown masters).
        for _ in 0..d.joints.len() {
            for (j, joint) in d.joints.iter().enumerate() {
                let (Some(m), c) = (&joint.mimic, joint_coordinate[j]) else {
                    continue;
                };
                if c == usize::MAX {
                    continue;
                }
                let Some(master) = d.joint_index(&m.joint) else {
                    continue;
                };
                let mc = joint_coordinate[master];
                if mc == usize::MAX || reduced_map[mc - 3].column == usize::MAX {
                    continue;
                }
                let master_map = reduced_map[mc - 3];
                reduced_map[c - 3] = ReducedMap {
                    column: master_map.column,
                    factor: m.multiplier * master_map.factor,
                    offset: m.multiplier * master_map.offset + m.offset,
                };
            }
        }
        let end_effector = roles.end_effector;
        Model {
            name: d.robot_name.clone(),
            bodies,
            coordinate_names,
            frames,
            gravity: Vector3::new(0.0, 0.0, -g),
            base_height,
            wheels,
            axle_direction,
            arm,
            end_effector,
            reduced_map,
            reduced_names,
            reduced_coordinates,
            base_from_wheels,
            effort_limits,
        }
    }

    /// Number of generalized coordinates (= velocities).
    pub fn nv(&self) -> usize {
        self.bodies.len()
    }

    /// Number of reduced coordinates `ν`.
    pub fn nu(&self) -> usize {
        self.reduced_coordinates.len()
    }

    /// Index of the coordinate with this name.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinate_names.iter().position(|n| n == name)
    }

    /// Index of the frame (URDF link) with this name.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// The zero configuration (every coordinate 0, mimic offsets applied).
    pub fn neutral(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.nv());
        for (i, m) in self.reduced_map.iter().enumerate() {
            q[i + 3] = m.offset;
        }
        q
    }

    /// Half the axle width `d1` (distance from the axle midpoint to each wheel centre), m.
    pub fn half_axle_width(&self) -> f64 {
        let d = self.wheels[1].center - self.wheels[0].center;
        0.5 * (d.x * d.x + d.y * d.y).sqrt()
    }
}

/// Solves the three rolling constraints in the root frame for the platform velocity
/// `(v_x, v_y, ω)` given unit wheel rates: no lateral velocity at the axle midpoint, and each
/// wheel centre moving forward at `±r φ'`.
fn rolling_basis(wheels: &[WheelModel; 2], axle: &Vector3<f64>) -> nalgebra::Matrix3x2<f64> {
    let forward = axle.cross(&Vector3::z());
    let mid = 0.5 * (wheels[0].center + wheels[1].center);
    // Velocity of a point c of the platform: (v_x, v_y, 0) + ω ẑ × c.
    let row = |direction: &Vector3<f64>, c: &Vector3<f64>| {
        let lever = Vector3::z().cross(c).dot(direction);
        nalgebra::RowVector3::new(direction.x, direction.y, lever)
    };
    let constraints = nalgebra::Matrix3::from_rows(&[
        row(axle, &mid),
        row(&forward, &wheels[0].center),
        row(&forward, &wheels[1].center),
    ]);
    let rates = nalgebra::Matrix3x2::new(
        0.0,
        0.0,
        wheels[0].forward_sign * wheels[0].radius,
        0.0,
        0.0,
        wheels[1].forward_sign * wheels[1].radius,
    );
    // The wheels are distinct and coaxial (checked by the description), so this is invertible.
    constraints
        .try_inverse()
        .map_or_else(nalgebra::Matrix3x2::zeros, |inv| inv * rates)
}

/// Scratch space for the algorithms, made from a [`Model`]. Every field is written by the
/// algorithm named beside it and read back through its return value.
#[derive(Clone, Debug)]
pub struct Data {
    /// `X_λ(i),i(q)`: pose of each body in its parent (all algorithms).
    pub placements: Vec<Placement>,
    /// `X_W,i(q)`: pose of each body in the world ([`forward_kinematics`] and those that call it).
    pub world: Vec<Placement>,
    /// Spatial velocity of each body, body frame ([`rnea`]).
    pub velocities: Vec<Vector6<f64>>,
    /// Spatial acceleration of each body, body frame ([`rnea`]).
    pub accelerations: Vec<Vector6<f64>>,
    /// Spatial force on each body from its parent, body frame ([`rnea`]).
    pub forces: Vec<Vector6<f64>>,
    /// Composite inertia of each subtree, body frame ([`crba`]).
    pub composite: Vec<RigidInertia>,
    /// Joint-space mass matrix `M(q)`, nv × nv ([`crba`]).
    pub mass_matrix: DMatrix<f64>,
    /// Generalized forces ([`rnea`], [`bias`], [`gravity`]).
    pub tau: DVector<f64>,
    /// Coriolis matrix `C(q, v)` from Christoffel symbols ([`coriolis_matrix`]).
    pub coriolis: DMatrix<f64>,
    /// Frame Jacobian, 6 × nv, rows `[linear; angular]` ([`frame_jacobian`]).
    pub jacobian: DMatrix<f64>,
    /// Work vectors of length nv.
    pub work: [DVector<f64>; 3],
}

impl Data {
    /// Scratch space sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            placements: vec![Placement::identity(); n],
            world: vec![Placement::identity(); n],
            velocities: vec![Vector6::zeros(); n],
            accelerations: vec![Vector6::zeros(); n],
            forces: vec![Vector6::zeros(); n],
            composite: vec![RigidInertia::zero(); n],
            mass_matrix: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            coriolis: DMatrix::zeros(n, n),
            jacobian: DMatrix::zeros(6, n),
            work: [DVector::zeros(n), DVector::zeros(n), DVector::zeros(n)],
        }
    }
}
