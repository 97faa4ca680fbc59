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
pub mod regressor;

pub use algorithms::*;

use crate::description::{Description, JointKind};
use crate::spatial::{Placement, RigidInertia};
use nalgebra::{DMatrix, DVector, Unit, Vector3, Vector6};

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
    /// Column of `ν` that drives this coordinate (`None` for a coordinate no column drives).
    pub column: Option<usize>,
    /// `q'_i = factor · ν_column` (1, or a mimic multiplier).
    pub factor: f64,
    /// Offset of a mimic joint, `q_i = factor · q_master + offset` (0 otherwise).
    pub offset: f64,
}

/// Body (and coordinate) index of the platform: the URDF root link with everything fixed to it.
/// Bodies 0 and 1 are the massless virtual bodies of the planar base (`base_x`, `base_y`); the
/// platform's own coordinate is `base_yaw`.
pub const PLATFORM_BODY: usize = 2;

/// Coordinate (and body) index of the first URDF joint: coordinates `0..FIRST_JOINT` are the
/// planar base pose `base_x, base_y, base_yaw`.
pub const FIRST_JOINT: usize = 3;

/// The immutable model. Build it with [`Model::new`].
///
/// # Example
///
/// ```
/// use mobman::description::Description;
/// use mobman::model::{crba, Data, Model};
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
/// let description = Description::from_urdf_file(urdf)?;
/// let model = Model::with_gravity(&description, 9.8);
/// let mut data = Data::new(&model);
/// let m = crba(&model, &mut data, &model.neutral());
/// assert_eq!(m.nrows(), model.nv());
/// assert_eq!(model.coordinate_names[..3], ["base_x", "base_y", "base_yaw"]);
/// # Ok::<(), mobman::description::DescriptionError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name.
    pub name: String,
    /// Bodies; body `i` is moved by coordinate `i`. Bodies `0..FIRST_JOINT` are the planar base
    /// ([`PLATFORM_BODY`] is the platform, the URDF root link with everything fixed to it).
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
    /// For each coordinate from [`FIRST_JOINT`] on: how it follows `ν` (index `i − FIRST_JOINT`).
    pub reduced_map: Vec<ReducedMap>,
    /// Names of the reduced coordinates `ν`: right wheel, left wheel, arm joints, other joints.
    pub reduced_names: Vec<String>,
    /// Coordinate index of each reduced coordinate.
    pub reduced_coordinates: Vec<usize>,
    /// Platform velocity in the root frame `(v_x, v_y, ω)` per unit wheel rate: `K` in
    /// `(v_x, v_y, ω)ᵀ = K (φ'_r, φ'_l)ᵀ`, the rolling constraints (3.10)–(3.11) and θ' = h(q1' − q2')
    /// solved for any wheel placement.
    pub base_from_wheels: nalgebra::Matrix3x2<f64>,
    /// Effort limit of each coordinate from the URDF's `<limit effort>` (infinite for the base
    /// and for joints without one), N m or N. The simulation uses the smallest limit of the
    /// reduced coordinates as the default torque limit.
    pub effort_limits: Vec<f64>,
    /// Position limits `(lower, upper)` of each coordinate from `<limit lower upper>` (infinite
    /// for the base and for continuous joints), rad or m.
    pub position_limits: Vec<(f64, f64)>,
    /// Viscous damping `d` of each coordinate from `<dynamics damping>`, N m s/rad or N s/m.
    pub joint_damping: Vec<f64>,
    /// Coulomb friction `f` of each coordinate from `<dynamics friction>`, N m or N.
    pub joint_friction: Vec<f64>,
    /// Armature of each coordinate, kg m² or kg: inertia added to the mass matrix's diagonal,
    /// as a gearbox's reflected rotor inertia `N² J_rotor` is (MuJoCo's `armature`, Pinocchio's
    /// `model.armature`, Drake's reflected inertia). Zero unless a scenario's `[actuators]`
    /// gives a rotor inertia (`crate::drivetrain`); the URDF has no such element.
    pub armature: Vec<f64>,
}

/// Joint rate (rad/s or m/s) over which the controllers' nominal Coulomb friction
/// `f tanh(q'/ε)` rises to its full value (a feed-forward cannot be set-valued). The plants
/// integrate exact Coulomb friction with stiction instead (`plant::JointResistance`).
pub const FRICTION_VELOCITY: f64 = 1e-2;

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The bodies and coordinates of the planar base and of the URDF joints, with the body of each
/// link and the coordinate of each joint.
struct Tree {
    bodies: Vec<Body>,
    coordinate_names: Vec<String>,
    effort_limits: Vec<f64>,
    position_limits: Vec<(f64, f64)>,
    joint_damping: Vec<f64>,
    joint_friction: Vec<f64>,
    body_of_link: Vec<Option<usize>>,
    joint_coordinate: Vec<Option<usize>>,
}

/// The SI units of one generalized coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoordinateUnits {
    /// Its position: `m` or `rad`.
    pub position: &'static str,
    /// Its rate: `m/s` or `rad/s`.
    pub rate: &'static str,
    /// Its effort: `N` or `N m`.
    pub effort: &'static str,
}

impl Model {
    /// Builds the model with standard gravity (9.81 m/s² along −z).
    pub fn new(description: &Description) -> Self {
        Self::with_gravity(description, STANDARD_GRAVITY)
    }

    /// Builds the model with gravity `g` (m/s²) along −z.
    pub fn with_gravity(d: &Description, g: f64) -> Self {
        let base_height = -d.roles.ground_height;
        let mut tree = Self::tree(d, base_height);
        let frames = Self::merge_links(d, &mut tree);
        let (wheels, axle_direction) = Self::wheel_models(d, &tree);
        let base_from_wheels = rolling_basis(&wheels, &axle_direction);
        let coordinate = |j: &usize| tree.joint_coordinate[*j];
        let arm: Vec<usize> = d.roles.arm.iter().filter_map(coordinate).collect();
        let mut others: Vec<usize> = d.roles.other_joints.iter().filter_map(coordinate).collect();
        others.sort_unstable();
        // Reduced coordinates: right wheel, left wheel, arm joints, other joints.
        let mut reduced_coordinates = vec![wheels[0].coordinate, wheels[1].coordinate];
        reduced_coordinates.extend(&arm);
        reduced_coordinates.extend(&others);
        let reduced_map = Self::reduced_map(d, &tree, &reduced_coordinates);
        let reduced_names = reduced_coordinates
            .iter()
            .map(|&c| tree.coordinate_names[c].clone())
            .collect();
        Model {
            name: d.robot_name.clone(),
            bodies: tree.bodies,
            coordinate_names: tree.coordinate_names,
            frames,
            gravity: Vector3::new(0.0, 0.0, -g),
            base_height,
            wheels,
            axle_direction,
            arm,
            end_effector: d.roles.end_effector,
            reduced_map,
            reduced_names,
            reduced_coordinates,
            base_from_wheels,
            effort_limits: tree.effort_limits,
            position_limits: tree.position_limits,
            armature: vec![0.0; tree.joint_damping.len()],
            joint_damping: tree.joint_damping,
            joint_friction: tree.joint_friction,
        }
    }

    /// The planar base (prismatic x, prismatic y, revolute z at the base height) and one body
    /// per movable, unlocked URDF joint, parents before children.
    fn tree(d: &Description, base_height: f64) -> Tree {
        let virtual_body = |name: &str, parent, joint, tree_placement| Body {
            name: name.into(),
            parent,
            joint,
            tree_placement,
            inertia: RigidInertia::zero(),
        };
        let mut bodies = vec![
            virtual_body(
                "base_x",
                None,
                JointModel::Prismatic(Vector3::x_axis()),
                Placement::identity(),
            ),
            virtual_body(
                "base_y",
                Some(0),
                JointModel::Prismatic(Vector3::y_axis()),
                Placement::identity(),
            ),
            virtual_body(
                &d.links[d.root].name,
                Some(1),
                JointModel::Revolute(Vector3::z_axis()),
                Placement::from_translation(Vector3::new(0.0, 0.0, base_height)),
            ),
        ];
        let mut coordinate_names: Vec<String> =
            vec!["base_x".into(), "base_y".into(), "base_yaw".into()];
        let mut effort_limits = vec![f64::INFINITY; FIRST_JOINT];
        let mut position_limits = vec![(f64::NEG_INFINITY, f64::INFINITY); FIRST_JOINT];
        let mut joint_damping = vec![0.0; FIRST_JOINT];
        let mut joint_friction = vec![0.0; FIRST_JOINT];
        let mut body_of_link = vec![None; d.links.len()];
        body_of_link[d.root] = Some(PLATFORM_BODY);
        let mut joint_coordinate = vec![None; d.joints.len()];
        let poses = d.zero_poses();
        for link in d.topological_links() {
            let Some(j) = d.parent_joint(link) else {
                continue;
            };
            let joint = &d.joints[j];
            let joint_model = match joint.kind {
                JointKind::Revolute { axis, .. } | JointKind::Continuous { axis } => {
                    JointModel::Revolute(axis)
                }
                JointKind::Prismatic { axis, .. } => JointModel::Prismatic(axis),
                JointKind::Fixed => continue,
            };
            if d.roles.locked_joints.contains(&j) {
                continue;
            }
            let owner = d.rigid_owner(joint.parent);
            let Some(parent_body) = body_of_link[owner] else {
                continue;
            };
            let tree_placement = poses[owner]
                .inverse()
                .compose(&poses[joint.parent])
                .compose(&joint.origin);
            body_of_link[link] = Some(bodies.len());
            joint_coordinate[j] = Some(bodies.len());
            bodies.push(Body {
                name: d.links[link].name.clone(),
                parent: Some(parent_body),
                joint: joint_model,
                tree_placement,
                inertia: RigidInertia::zero(),
            });
            coordinate_names.push(joint.name.clone());
            effort_limits.push(joint.effort_limit);
            position_limits.push(match joint.kind {
                JointKind::Revolute { lower, upper, .. }
                | JointKind::Prismatic { lower, upper, .. }
                    if lower < upper =>
                {
                    (lower, upper)
                }
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            });
            joint_damping.push(joint.damping.max(0.0));
            joint_friction.push(joint.friction.max(0.0));
        }
        Tree {
            bodies,
            coordinate_names,
            effort_limits,
            position_limits,
            joint_damping,
            joint_friction,
            body_of_link,
            joint_coordinate,
        }
    }

    /// Merges every link's inertia into the body that carries it and makes the link frames.
    fn merge_links(d: &Description, tree: &mut Tree) -> Vec<Frame> {
        let poses = d.zero_poses();
        let mut frames = Vec::with_capacity(d.links.len());
        for (i, link) in d.links.iter().enumerate() {
            let owner = d.rigid_owner(i);
            let body = tree.body_of_link[owner].unwrap_or(PLATFORM_BODY);
            let placement = poses[owner].inverse().compose(&poses[i]);
            tree.bodies[body].inertia = tree.bodies[body]
                .inertia
                .add(&link.inertia.to_parent(&placement));
            frames.push(Frame {
                name: link.name.clone(),
                body,
                placement,
            });
        }
        frames
    }

    /// The driven wheels (right, left) and the unit axle direction in the root frame.
    fn wheel_models(d: &Description, tree: &Tree) -> ([WheelModel; 2], Vector3<f64>) {
        let roles = &d.roles;
        let mut axle = roles.left_wheel.center - roles.right_wheel.center;
        axle.z = 0.0;
        let axle_direction = axle.normalize();
        let wheel = |w: &crate::description::Wheel| WheelModel {
            name: d.joints[w.joint].name.clone(),
            // The description checked that both wheels are continuous joints on the platform.
            coordinate: tree.joint_coordinate[w.joint].unwrap_or(PLATFORM_BODY),
            radius: w.radius,
            center: w.center,
            forward_sign: w.axis.dot(&axle_direction).signum(),
        };
        (
            [wheel(&roles.right_wheel), wheel(&roles.left_wheel)],
            axle_direction,
        )
    }

    /// How each joint coordinate follows `ν`: its own column, or its mimic master's (chains
    /// resolved; the parser rejected unknown masters).
    fn reduced_map(d: &Description, tree: &Tree, reduced_coordinates: &[usize]) -> Vec<ReducedMap> {
        let none = ReducedMap {
            column: None,
            factor: 0.0,
            offset: 0.0,
        };
        let mut map = vec![none; tree.bodies.len() - FIRST_JOINT];
        for (column, &c) in reduced_coordinates.iter().enumerate() {
            map[c - FIRST_JOINT] = ReducedMap {
                column: Some(column),
                factor: 1.0,
                offset: 0.0,
            };
        }
        for _ in 0..d.joints.len() {
            for (j, joint) in d.joints.iter().enumerate() {
                let (Some(m), Some(c)) = (&joint.mimic, tree.joint_coordinate[j]) else {
                    continue;
                };
                let Some(mc) = d
                    .joint_index(&m.joint)
                    .and_then(|k| tree.joint_coordinate[k])
                else {
                    continue;
                };
                let master = map[mc - FIRST_JOINT];
                if master.column.is_none() {
                    continue;
                }
                map[c - FIRST_JOINT] = ReducedMap {
                    column: master.column,
                    factor: m.multiplier * master.factor,
                    offset: m.multiplier * master.offset + m.offset,
                };
            }
        }
        map
    }

    /// The generalized force with which joint `i`'s `<dynamics>` resists its rate `v` in the
    /// controllers' nominal model: `d v + f tanh(v / ε)` ([`FRICTION_VELOCITY`] ε), to be
    /// subtracted from the applied force.
    ///
    /// Without friction (`f = +0`) the `tanh` is not evaluated: `d v + 0 · tanh(v / ε)` has the
    /// bits of `d v` (the zero term carries the sign of `v`, as `d v` does when `d = 0`), so this
    /// saves the most expensive function of the reduced dynamics at no change of any result.
    #[inline]
    pub fn joint_resistance(&self, i: usize, v: f64) -> f64 {
        let friction = self.joint_friction[i];
        if friction == 0.0 && friction.is_sign_positive() {
            return self.joint_damping[i] * v;
        }
        self.joint_damping[i] * v + friction * (v / FRICTION_VELOCITY).tanh()
    }

    /// Whether any joint has `<dynamics>` damping or friction.
    pub fn has_joint_resistance(&self) -> bool {
        self.joint_damping
            .iter()
            .chain(&self.joint_friction)
            .any(|&x| x > 0.0)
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

    /// Whether the coordinate `coordinate` is a length (the base's x and y, a prismatic joint)
    /// rather than an angle.
    pub fn is_linear(&self, coordinate: usize) -> bool {
        matches!(
            self.bodies.get(coordinate).map(|b| &b.joint),
            Some(JointModel::Prismatic(_))
        )
    }

    /// The units of the coordinate `coordinate`: its position, its rate and its effort
    /// (`m`, `m/s`, `N` for a length; `rad`, `rad/s`, `N m` for an angle).
    pub fn units(&self, coordinate: usize) -> CoordinateUnits {
        if self.is_linear(coordinate) {
            CoordinateUnits {
                position: "m",
                rate: "m/s",
                effort: "N",
            }
        } else {
            CoordinateUnits {
                position: "rad",
                rate: "rad/s",
                effort: "N m",
            }
        }
    }

    /// The units of the coordinate named `name` (an angle's if no coordinate has that name).
    pub fn units_of(&self, name: &str) -> CoordinateUnits {
        self.coordinate_index(name)
            .map_or_else(|| self.units(usize::MAX), |c| self.units(c))
    }

    /// The joint coordinates a scenario table's key names: a role (`wheels`: both driven
    /// wheels, `arm`: every arm joint; then `false`) or one joint's own name (then `true`, its
    /// entry winning over its role's); `Err` with the message's tail naming the closest joint
    /// and every joint (`, did you mean '…'?; give a joint's name (one of …) or a role`).
    pub fn joints_named(&self, key: &str) -> Result<(Vec<usize>, bool), String> {
        match key {
            "wheels" => Ok((self.wheels.iter().map(|w| w.coordinate).collect(), false)),
            "arm" => Ok((self.arm.clone(), false)),
            name => match self.coordinate_index(name) {
                Some(c) if c >= FIRST_JOINT => Ok((vec![c], true)),
                _ => {
                    let joints = &self.coordinate_names[FIRST_JOINT..];
                    let names = joints.iter().map(String::as_str);
                    Err(format!(
                        "{}; give a joint's name (one of {}) or a role (`wheels`, `arm`)",
                        crate::diagnostics::closest(name, names.chain(["wheels", "arm"])),
                        joints.join(", ")
                    ))
                }
            },
        }
    }

    /// Column of `ν` of the coordinate `coordinate`, if it has its own.
    pub fn reduced_column(&self, coordinate: usize) -> Option<usize> {
        self.reduced_coordinates
            .iter()
            .position(|&c| c == coordinate)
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
            q[i + FIRST_JOINT] = m.offset;
        }
        q
    }

    /// Sets every mimic joint of `q` from its master, `q_i = factor · q_master + offset`.
    pub fn apply_mimic(&self, q: &mut DVector<f64>) {
        for (i, m) in self.reduced_map.iter().enumerate() {
            if let Some(column) = m.column {
                if m.factor != 1.0 || m.offset != 0.0 {
                    q[i + FIRST_JOINT] = m.factor * q[self.reduced_coordinates[column]] + m.offset;
                }
            }
        }
    }

    /// Adds a point mass (kg) at the origin of `frame` to the body that carries it (a payload).
    pub fn add_point_mass(&mut self, frame: usize, mass: f64) {
        let f = &self.frames[frame];
        let point =
            RigidInertia::from_com(mass, f.placement.translation, nalgebra::Matrix3::zeros());
        let body = f.body;
        self.bodies[body].inertia = self.bodies[body].inertia.add(&point);
    }

    /// Half the axle width `d1` (distance from the axle midpoint to each wheel centre), m.
    pub fn half_axle_width(&self) -> f64 {
        let d = self.wheels[1].center - self.wheels[0].center;
        0.5 * (d.x * d.x + d.y * d.y).sqrt()
    }

    /// The size of the robot, m: the largest distance of a link frame or wheel rim from the
    /// root frame at the zero configuration (at least the wheel radius). Divergence bounds are
    /// derived from it.
    pub fn characteristic_length(&self) -> f64 {
        let mut data = Data::new(self);
        forward_kinematics(self, &mut data, &self.neutral());
        let root = data.world[PLATFORM_BODY].translation;
        let radius = self.wheels[0].radius.max(self.wheels[1].radius);
        self.frames
            .iter()
            .map(|f| (data.world[f.body].compose(&f.placement).translation - root).norm())
            .chain(self.wheels.iter().map(|w| w.center.norm() + w.radius))
            .fold(radius, f64::max)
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
    /// Scratch space for no model (no allocation): a placeholder while a `Data` is lent out.
    pub fn empty() -> Self {
        Self {
            placements: Vec::new(),
            world: Vec::new(),
            velocities: Vec::new(),
            accelerations: Vec::new(),
            forces: Vec::new(),
            composite: Vec::new(),
            mass_matrix: DMatrix::zeros(0, 0),
            tau: DVector::zeros(0),
            coriolis: DMatrix::zeros(0, 0),
            jacobian: DMatrix::zeros(6, 0),
            work: [DVector::zeros(0), DVector::zeros(0), DVector::zeros(0)],
        }
    }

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
