//! The robot's pose at a logged instant, as every picture of a run draws it (the GIF and the 3D
//! view): each body's world placement from the log's coordinates, with the platform's full pose
//! where the plant logs it.
//!
//! The planar plants keep the platform level at its URDF base height: forward kinematics of the
//! logged `q` places every body. The contact plant's platform is free in space and logs its roll
//! φ and pitch θ (`base_roll`, `base_pitch`: the ZYX angles of the root frame, yaw ψ being
//! `base_yaw`) and its root frame's height `base_z`. The root frame is then
//! `F = Trans(x, y, z) · Rz(ψ) · Ry(θ) · Rx(φ)`, and every body moves with it:
//! `X_W,b = F · X_W,root⁻¹ · X_W,b(q)`, the arm and wheels keeping their joint angles.

use crate::log::{Log, Schema, SignalKind, SlipDirection};
use crate::model::{forward_kinematics, Data, Model};
use crate::spatial::Placement;
use nalgebra::{DVector, Matrix3, Rotation3, Vector3};

/// The body of the platform's root link (`base_x`, `base_y`, `base_yaw` are its three planar
/// bodies; the yaw body carries the root link).
pub const ROOT_BODY: usize = 2;

/// The platform's pose beyond the planar one: roll, pitch (rad) and the root frame's height (m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseTilt {
    /// Roll about the platform's x axis, rad.
    pub roll: f64,
    /// Pitch about its y axis, rad.
    pub pitch: f64,
    /// Height of the root frame's origin above the ground, m (`None`: the model's).
    pub height: Option<f64>,
}

/// Every body's world placement for the configuration `q` with the platform at `tilt` (the
/// module's equation), into `data.world`.
pub fn body_poses<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &DVector<f64>,
    tilt: BaseTilt,
) -> &'a [Placement] {
    forward_kinematics(model, data, q);
    let level = data.world[ROOT_BODY];
    if tilt.roll == 0.0 && tilt.pitch == 0.0 && tilt.height.is_none() {
        return &data.world;
    }
    let rotation: Matrix3<f64> =
        *Rotation3::from_euler_angles(tilt.roll, tilt.pitch, q[ROOT_BODY]).matrix();
    let full = Placement {
        rotation,
        translation: Vector3::new(
            level.translation.x,
            level.translation.y,
            tilt.height.unwrap_or(level.translation.z),
        ),
    };
    let correction = full.compose(&level.inverse());
    for pose in &mut data.world {
        *pose = correction.compose(pose);
    }
    &data.world
}

/// The arm as a stick figure: its joints' origins, then the end effector, in the world, for
/// the body poses `world` (robots whose arm links carry no geometry are still seen).
pub fn stick_points(model: &Model, world: &[Placement]) -> Vec<Vector3<f64>> {
    let mut points: Vec<Vector3<f64>> = model.arm.iter().map(|&c| world[c].translation).collect();
    if let Some(f) = model.end_effector {
        let frame = &model.frames[f];
        points.push(world[frame.body].compose(&frame.placement).translation);
    }
    points
}

/// Per wheel with slip signals in `schema`: its coordinate (its body carries the wheel) and its
/// longitudinal and lateral slip columns.
pub fn wheel_slip_columns(model: &Model, schema: &Schema) -> Vec<(usize, usize, usize)> {
    model
        .wheels
        .iter()
        .filter_map(|w| {
            let find = |direction| {
                schema.index_of(&SignalKind::WheelSlip {
                    wheel: w.name.clone(),
                    direction,
                })
            };
            Some((
                w.coordinate,
                find(SlipDirection::Longitudinal)?,
                find(SlipDirection::Lateral)?,
            ))
        })
        .collect()
}

/// The poses of a logged run: which columns hold the coordinates and the platform's tilt.
#[derive(Clone, Debug)]
pub struct RunPoses {
    coordinates: Vec<usize>,
    roll: Option<usize>,
    pitch: Option<usize>,
    height: Option<usize>,
}

/// Why a log gives no poses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PosesError {
    /// A coordinate of the robot is not a column of the log.
    #[error("the log has no column '{0}'")]
    NoColumn(String),
    /// The log has only its header.
    #[error(
        "the log has no rows (only its header): the run stopped before its first step, so there \
         is nothing to draw"
    )]
    NoRows,
}

impl RunPoses {
    /// The poses of `log` (its `schema`) for `model`: an error names a coordinate the log lacks.
    pub fn new(model: &Model, log: &Log, schema: &Schema) -> Result<Self, PosesError> {
        let coordinates = model
            .coordinate_names
            .iter()
            .map(|n| {
                log.column_index(n)
                    .ok_or_else(|| PosesError::NoColumn(n.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if log.rows.is_empty() {
            return Err(PosesError::NoRows);
        }
        Ok(Self {
            coordinates,
            roll: schema.index_of(&SignalKind::BaseTilt { roll: true }),
            pitch: schema.index_of(&SignalKind::BaseTilt { roll: false }),
            height: schema.index_of(&SignalKind::BaseHeight),
        })
    }

    /// The configuration of row `row`.
    pub fn q(&self, log: &Log, row: usize) -> DVector<f64> {
        DVector::from_iterator(
            self.coordinates.len(),
            self.coordinates.iter().map(|&c| log.rows[row][c]),
        )
    }

    /// The platform's tilt at row `row` (level where the log has none, or NaN: Rapier before
    /// its first step).
    pub fn tilt(&self, log: &Log, row: usize) -> BaseTilt {
        let value = |c: Option<usize>| c.map(|c| log.rows[row][c]).filter(|v| v.is_finite());
        BaseTilt {
            roll: value(self.roll).unwrap_or(0.0),
            pitch: value(self.pitch).unwrap_or(0.0),
            height: value(self.height),
        }
    }

    /// Every body's world placement at row `row`, into `data.world`.
    pub fn at<'a>(
        &self,
        model: &Model,
        data: &'a mut Data,
        log: &Log,
        row: usize,
    ) -> &'a [Placement] {
        body_poses(model, data, &self.q(log, row), self.tilt(log, row))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::Description;
    use approx::assert_relative_eq;

    fn model() -> Model {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf");
        Model::new(&Description::from_urdf_file(path).expect("loads"))
    }

    #[test]
    fn level_poses_are_forward_kinematics() {
        let m = model();
        let mut q = m.neutral();
        for (i, x) in q.iter_mut().enumerate() {
            *x = 0.3 * i as f64 - 0.5;
        }
        let mut a = Data::new(&m);
        let mut b = Data::new(&m);
        let fk = forward_kinematics(&m, &mut a, &q).to_vec();
        let poses = body_poses(&m, &mut b, &q, BaseTilt::default());
        assert_eq!(fk, poses);
    }

    #[test]
    fn a_tilted_platform_carries_every_body_rigidly_about_its_root() {
        let m = model();
        let mut q = m.neutral();
        q[0] = 1.0;
        q[1] = -0.5;
        q[ROOT_BODY] = 0.7;
        q[m.arm[1]] = 0.4;
        let mut level = Data::new(&m);
        let mut tilted = Data::new(&m);
        let flat = body_poses(&m, &mut level, &q, BaseTilt::default()).to_vec();
        let tilt = BaseTilt {
            roll: 0.2,
            pitch: -0.3,
            height: Some(0.25),
        };
        let poses = body_poses(&m, &mut tilted, &q, tilt).to_vec();
        // The root: at (x, y, z) with the ZYX rotation of (yaw, pitch, roll).
        let root = poses[ROOT_BODY];
        assert_relative_eq!(
            root.translation,
            Vector3::new(1.0, -0.5, 0.25),
            epsilon = 1e-12
        );
        let r = Rotation3::from_matrix_unchecked(root.rotation);
        let (roll, pitch, yaw) = r.euler_angles();
        assert_relative_eq!(roll, 0.2, epsilon = 1e-12);
        assert_relative_eq!(pitch, -0.3, epsilon = 1e-12);
        assert_relative_eq!(yaw, 0.7, epsilon = 1e-12);
        // Every body keeps its placement relative to the root (the joints are unchanged).
        for (b, (p, f)) in poses.iter().zip(&flat).enumerate().skip(ROOT_BODY) {
            let relative = root.inverse().compose(p);
            let expected = flat[ROOT_BODY].inverse().compose(f);
            assert_relative_eq!(relative.translation, expected.translation, epsilon = 1e-12);
            assert_relative_eq!(relative.rotation, expected.rotation, epsilon = 1e-12);
            assert!(b >= ROOT_BODY);
        }
    }

    #[test]
    fn run_poses_read_the_tilt_columns_of_a_contact_run() {
        let m = model();
        let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ch4_sim1.toml");
        let mut s = crate::simulation::Scenario::load(scenario).expect("loads");
        s.config.simulation.duration = 0.05;
        let o = s.run(crate::plant::PlantKind::Rapier, false).expect("runs");
        let poses = RunPoses::new(&m, &o.log, &o.schema).expect("columns");
        let last = o.log.rows.len() - 1;
        let tilt = poses.tilt(&o.log, last);
        let z = o.log.column("base_z").expect("Rapier logs base_z")[last];
        assert_eq!(tilt.height, Some(z));
        let base_height = forward_kinematics(&m, &mut Data::new(&m), &m.neutral())[ROOT_BODY]
            .translation
            .z;
        assert!(
            (z - base_height).abs() < 1e-3,
            "the root frame stays at its height on its contacts: {z} against {base_height}"
        );
        let mut data = Data::new(&m);
        let root = poses.at(&m, &mut data, &o.log, last)[ROOT_BODY];
        assert_eq!(root.translation.z, z);
        assert_eq!(root.translation.x, o.log.column("base_x").expect("x")[last]);
    }
}
