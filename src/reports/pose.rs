//! The pose report (`mobman pose`, Python's `Robot.pose`): every link frame, the end effector's position and orientation, and its
//! Jacobians `J` (6 × nv, over the generalized velocities) and `J S` (6 × nν, over the reduced
//! rates) at one configuration: what a scenario's trajectory starts from.

use crate::model::{forward_kinematics, frame_jacobian, Data, Model};
use crate::nonholonomic::constraint_basis;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3};
use serde::Serialize;

/// One frame's pose in the world.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FramePose {
    /// The link (frame) name.
    pub name: String,
    /// Its origin, m.
    pub position: [f64; 3],
    /// Its orientation as URDF roll, pitch, yaw (x, y, z fixed axes), rad.
    pub rpy: [f64; 3],
}

/// The pose report of a robot at one configuration.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PoseReport {
    /// The robot.
    pub robot: String,
    /// The generalized coordinates' names.
    pub coordinates: Vec<String>,
    /// The configuration, in that order.
    pub q: Vec<f64>,
    /// Every link frame, in the model's order.
    pub links: Vec<FramePose>,
    /// The end effector's frame, if the robot has an arm.
    pub end_effector: Option<FramePose>,
    /// Its rotation matrix (rows), world from end effector.
    pub end_effector_rotation: Option<[[f64; 3]; 3]>,
    /// `J`: rows `[linear; angular]` in world axes, one column per generalized velocity.
    pub jacobian: Option<Vec<Vec<f64>>>,
    /// The reduced rates' names.
    pub reduced_coordinates: Vec<String>,
    /// `J S`: one column per reduced rate (right wheel, left wheel, arm, other joints), so that
    /// `[p'; ω] = J S ν` with rolling.
    pub reduced_jacobian: Option<Vec<Vec<f64>>>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn pose(name: &str, rotation: &Matrix3<f64>, position: &nalgebra::Vector3<f64>) -> FramePose {
    let (r, p, y) = Rotation3::from_matrix_unchecked(*rotation).euler_angles();
    FramePose {
        name: name.to_string(),
        position: [position.x, position.y, position.z],
        rpy: [r, p, y],
    }
}

impl PoseReport {
    /// The report of `model` at `q`.
    pub fn of(model: &Model, q: &DVector<f64>) -> Self {
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, q);
        let links = model
            .frames
            .iter()
            .map(|f| {
                let x = data.world[f.body].compose(&f.placement);
                pose(&f.name, &x.rotation, &x.translation)
            })
            .collect();
        let (mut end_effector, mut rotation, mut jacobian, mut reduced) = (None, None, None, None);
        if let Some(frame) = model.end_effector {
            let f = &model.frames[frame];
            let x = data.world[f.body].compose(&f.placement);
            end_effector = Some(pose(&f.name, &x.rotation, &x.translation));
            rotation = Some(std::array::from_fn(|i| {
                std::array::from_fn(|j| x.rotation[(i, j)])
            }));
            let j = frame_jacobian(model, &mut data, q, frame).clone();
            let s = constraint_basis(model, q);
            reduced = Some(rows(&(&j * s)));
            jacobian = Some(rows(&j));
        }
        Self {
            robot: model.name.clone(),
            coordinates: model.coordinate_names.clone(),
            q: q.iter().copied().collect(),
            links,
            end_effector,
            end_effector_rotation: rotation,
            jacobian,
            reduced_coordinates: model.reduced_names.clone(),
            reduced_jacobian: reduced,
        }
    }

    /// The report as text.
    pub fn text(&self) -> String {
        let v = |x: &[f64; 3]| format!("({:.4}, {:.4}, {:.4})", x[0], x[1], x[2]);
        let mut out = format!("pose of {} at q = ", self.robot);
        let named: Vec<String> = self
            .coordinates
            .iter()
            .zip(&self.q)
            .map(|(n, q)| format!("{n}={q}"))
            .collect();
        out += &named.join(", ");
        out += "\n";
        match &self.end_effector {
            Some(ee) => {
                out += &format!(
                    "  end effector {}: position {} m, rpy {} rad\n",
                    ee.name,
                    v(&ee.position),
                    v(&ee.rpy)
                );
                out += &format!(
                    "  (a scenario's trajectory starts there: constants x = {:.6}, y = {:.6}, z = \
                     {:.6}, or [trajectory] relative = true)\n",
                    ee.position[0], ee.position[1], ee.position[2]
                );
            }
            None => out += "  no end effector (no arm)\n",
        }
        if let Some(j) = &self.reduced_jacobian {
            out += &format!(
                "  J S (rows x y z wx wy wz; columns {}):\n",
                self.reduced_coordinates.join(", ")
            );
            for row in j {
                let cells: Vec<String> = row.iter().map(|x| format!("{x:9.4}")).collect();
                out += &format!("    {}\n", cells.join(" "));
            }
        }
        out += "  link frames (position m, rpy rad):\n";
        for l in &self.links {
            out += &format!("    {:<28} {} {}\n", l.name, v(&l.position), v(&l.rpy));
        }
        out
    }
}
