//! The inspect report (`mobman inspect`, Python's `Robot.inspect`): what loading found in a
//! URDF and every choice it made, as a typed report printed as text or JSON.

use crate::description::{Description, RoleSource};
use crate::model::{center_of_mass, Data, Model};
use serde::Serialize;

/// A role and where it came from.
#[derive(Clone, Debug, Serialize)]
pub struct JointRoleReport {
    /// The joint.
    pub joint: String,
    /// Detected, a sidecar, a scenario or a flag.
    pub source: String,
}

/// The wheel radius and where it came from.
#[derive(Clone, Debug, Serialize)]
pub struct RadiusReport {
    /// The right wheel's radius, m.
    pub value: f64,
    /// The left wheel's radius, m.
    pub left: f64,
    /// Where it came from.
    pub source: String,
}

/// The casters and where they came from.
#[derive(Clone, Debug, Serialize)]
pub struct CastersReport {
    /// The caster links.
    pub links: Vec<String>,
    /// Where they came from.
    pub source: String,
}

/// The end effector and where it came from.
#[derive(Clone, Debug, Serialize)]
pub struct EndEffectorReport {
    /// The link, if the robot has an arm.
    pub link: Option<String>,
    /// Where it came from.
    pub source: String,
}

/// A mimic joint: `joint = multiplier · follows + offset`.
#[derive(Clone, Debug, Serialize)]
pub struct MimicReport {
    /// The mimicking joint.
    pub joint: String,
    /// The joint it follows.
    pub follows: String,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// How many coordinates.
#[derive(Clone, Debug, Serialize)]
pub struct DofsReport {
    /// Generalized coordinates.
    pub coordinates: usize,
    /// Reduced coordinates ν.
    pub reduced: usize,
}

/// What `mobman inspect` prints.
#[derive(Clone, Debug, Serialize)]
pub struct InspectReport {
    /// The robot's name.
    pub robot: String,
    /// The URDF file.
    pub file: String,
    /// The root link.
    pub root_link: String,
    /// The right driven wheel.
    pub right_wheel: JointRoleReport,
    /// The left driven wheel.
    pub left_wheel: JointRoleReport,
    /// The wheel radius.
    pub wheel_radius: RadiusReport,
    /// The distance between the wheels' contact points, m.
    pub axle_width: f64,
    /// The root link frame's height above the ground, m.
    pub base_height: f64,
    /// The casters.
    pub casters: CastersReport,
    /// Joints locked (caster swivels and wheels).
    pub locked_joints: Vec<String>,
    /// The arm's joints.
    pub arm: Vec<String>,
    /// The end effector.
    pub end_effector: EndEffectorReport,
    /// Joints outside the arm.
    pub other_joints: Vec<String>,
    /// Mimic joints.
    pub mimic: Vec<MimicReport>,
    /// Generalized coordinates, in order.
    pub coordinates: Vec<String>,
    /// Reduced coordinates, in order.
    pub reduced_coordinates: Vec<String>,
    /// Their numbers.
    pub dofs: DofsReport,
    /// Total mass, kg.
    pub total_mass: f64,
    /// Centre of mass at the zero configuration (world frame, root above the origin), m.
    pub center_of_mass: [f64; 3],
    /// The end effector's position at the zero configuration (world frame), m, if there is an
    /// arm (`mobman pose` gives it at any configuration).
    pub end_effector_position: Option<[f64; 3]>,
    /// What loading decided, repaired or could not use.
    pub notes: Vec<String>,
}

impl InspectReport {
    /// The report of a loaded description.
    pub fn of(d: &Description) -> Self {
        let model = Model::new(d);
        let mut data = Data::new(&model);
        let r = &d.roles;
        let com = center_of_mass(&model, &mut data, &model.neutral());
        let end_effector_position = model.end_effector.map(|frame| {
            let p = crate::model::frame_placement(&model, &mut data, &model.neutral(), frame)
                .translation;
            [p.x, p.y, p.z]
        });
        let names = |joints: &[usize]| -> Vec<String> {
            joints.iter().map(|&j| d.joints[j].name.clone()).collect()
        };
        let source = |s: &RoleSource| s.to_string();
        Self {
            robot: d.robot_name.clone(),
            file: d.source.clone(),
            root_link: d.links[d.root].name.clone(),
            right_wheel: JointRoleReport {
                joint: d.joints[r.right_wheel.joint].name.clone(),
                source: source(&r.right_wheel_source),
            },
            left_wheel: JointRoleReport {
                joint: d.joints[r.left_wheel.joint].name.clone(),
                source: source(&r.left_wheel_source),
            },
            wheel_radius: RadiusReport {
                value: r.right_wheel.radius,
                left: r.left_wheel.radius,
                source: source(&r.radius_source),
            },
            axle_width: 2.0 * model.half_axle_width(),
            base_height: if model.base_height.abs() < 1e-12 {
                0.0
            } else {
                model.base_height
            },
            casters: CastersReport {
                links: r.casters.iter().map(|&l| d.links[l].name.clone()).collect(),
                source: source(&r.casters_source),
            },
            locked_joints: names(&r.locked_joints),
            arm: names(&r.arm),
            end_effector: EndEffectorReport {
                link: r.end_effector.map(|l| d.links[l].name.clone()),
                source: source(&r.end_effector_source),
            },
            other_joints: names(&r.other_joints),
            mimic: d
                .joints
                .iter()
                .filter_map(|j| {
                    j.mimic.as_ref().map(|m| MimicReport {
                        joint: j.name.clone(),
                        follows: m.joint.clone(),
                        multiplier: m.multiplier,
                        offset: m.offset,
                    })
                })
                .collect(),
            coordinates: model.coordinate_names.clone(),
            reduced_coordinates: model.reduced_names.clone(),
            dofs: DofsReport {
                coordinates: model.nv(),
                reduced: model.nu(),
            },
            total_mass: model.total_mass(),
            center_of_mass: [com.x, com.y, com.z],
            end_effector_position,
            notes: d.notes.iter().map(|n| n.text.clone()).collect(),
        }
    }

    /// The report as text.
    pub fn text(&self) -> String {
        let list = |v: &[String]| {
            if v.is_empty() {
                "-".to_string()
            } else {
                v.join(", ")
            }
        };
        let mimic: Vec<String> = self
            .mimic
            .iter()
            .map(|m| {
                format!(
                    "{} = {:?}·{} + {:?}",
                    m.joint, m.multiplier, m.follows, m.offset
                )
            })
            .collect();
        let com = &self.center_of_mass;
        let mut out = String::new();
        out += &format!("robot {} ({})\n", self.robot, self.file);
        out += &format!("  root link       {}\n", self.root_link);
        out += &format!(
            "  right wheel     {}  ({})\n",
            self.right_wheel.joint, self.right_wheel.source
        );
        out += &format!(
            "  left wheel      {}  ({})\n",
            self.left_wheel.joint, self.left_wheel.source
        );
        out += &format!(
            "  wheel radius    {:.4} m  ({})\n",
            self.wheel_radius.value, self.wheel_radius.source
        );
        out += &format!(
            "  axle width      {:.4} m  (d1 = {:.4} m)\n",
            self.axle_width,
            0.5 * self.axle_width
        );
        out += &format!(
            "  base height     {:.4} m  (root link frame above the ground)\n",
            self.base_height
        );
        out += &format!(
            "  casters         {}  ({})\n",
            list(&self.casters.links),
            self.casters.source
        );
        out += &format!("  locked joints   {}\n", list(&self.locked_joints));
        out += &format!("  arm             {}\n", list(&self.arm));
        out += &format!(
            "  end effector    {}  ({})\n",
            self.end_effector.link.as_deref().unwrap_or("-"),
            self.end_effector.source
        );
        out += &format!("  other joints    {}\n", list(&self.other_joints));
        out += &format!(
            "  mimic           {}\n",
            if mimic.is_empty() {
                "-".to_string()
            } else {
                mimic.join("; ")
            }
        );
        out += &format!(
            "  coordinates     {} : {}\n",
            self.dofs.coordinates,
            list(&self.coordinates)
        );
        out += &format!(
            "  reduced (ν)     {} : {}\n",
            self.dofs.reduced,
            list(&self.reduced_coordinates)
        );
        out += &format!("  total mass      {:.4} kg\n", self.total_mass);
        out += &format!(
            "  centre of mass  ({:.4}, {:.4}, {:.4}) m  (zero configuration, world frame, root above the origin)\n",
            com[0], com[1], com[2]
        );
        if let Some(p) = &self.end_effector_position {
            out += &format!(
                "  end effector at ({:.4}, {:.4}, {:.4}) m  (zero configuration; `mobman pose` for any other)\n",
                p[0], p[1], p[2]
            );
        }
        if !self.notes.is_empty() {
            out += "notes (what loading decided, repaired or could not use)\n";
            for n in &self.notes {
                out += &format!("  - {n}\n");
            }
        }
        out
    }
}
