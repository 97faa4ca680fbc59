//! Wheel odometry: the platform pose a real robot integrates from its wheel encoders
//! (docs/sensors.md, "Odometry").
//!
//! Over a control period the wheels turn by `Δφ = (Δφ_r, Δφ_l)` (the encoders' counts); the
//! rolling constraints give the platform's displacement in its own frame, `d = K Δφ`
//! (`Model::base_from_wheels`: `(Δx, Δy, Δθ)`), and the pose is advanced along the constant
//! twist that displaces it so (the exponential map of SE(2)):
//!
//! `p⁺ = p + R(θ) V(Δθ) (Δx, Δy)`, `θ⁺ = θ + Δθ`, `V(Δθ) = [[s, −c], [c, s]]`,
//! `s = sin Δθ / Δθ`, `c = (1 − cos Δθ) / Δθ`,
//!
//! exact while the twist is constant over the period. The heading `θ = θ₀ + (K Δφ_total)_θ`
//! telescopes over the counts, so it is off by at most the quantization of the two encoders;
//! where a wheel slides, odometry drifts from the truth by the slip.

use crate::model::Model;
use nalgebra::{Matrix3x2, Vector2};

/// The odometry pose `(x, y, θ)` of the platform's root frame, integrated from wheel angles.
#[derive(Clone, Debug)]
pub(crate) struct Odometry {
    base_from_wheels: Matrix3x2<f64>,
    /// The wheels' coordinates (right, left).
    wheels: [usize; 2],
    pub(crate) pose: [f64; 3],
    last: Option<Vector2<f64>>,
}

impl Odometry {
    /// Odometry of `model`'s platform, starting at `pose`.
    pub(crate) fn new(model: &Model, pose: [f64; 3]) -> Self {
        Self {
            base_from_wheels: model.base_from_wheels,
            wheels: [model.wheels[0].coordinate, model.wheels[1].coordinate],
            pose,
            last: None,
        }
    }

    /// The wheels' coordinates, right then left.
    pub(crate) fn wheels(&self) -> [usize; 2] {
        self.wheels
    }

    /// Advances the pose by the wheels' turn since the last call (`angles`: the encoders'
    /// wheel angles now); the first call only records them.
    pub(crate) fn update(&mut self, angles: Vector2<f64>) {
        let Some(last) = self.last.replace(angles) else {
            return;
        };
        let d = self.base_from_wheels * (angles - last);
        let (dx, dy, dtheta) = (d[0], d[1], d[2]);
        let (s, c) = if dtheta.abs() < 1e-9 {
            (1.0 - dtheta * dtheta / 6.0, dtheta / 2.0)
        } else {
            (dtheta.sin() / dtheta, (1.0 - dtheta.cos()) / dtheta)
        };
        let (local_x, local_y) = (s * dx - c * dy, c * dx + s * dy);
        let (sin, cos) = self.pose[2].sin_cos();
        self.pose[0] += cos * local_x - sin * local_y;
        self.pose[1] += sin * local_x + cos * local_y;
        self.pose[2] += dtheta;
    }
}
