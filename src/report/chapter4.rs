//! Chapter 4's three-link arm (yaw q3, pitch q4, pitch q5) in closed form, on a fixed base:
//! `M(q) q'' + C(q, q') q' + G(q) = τ`, and the linear-in-parameters regressor
//! `Y(q, q', q_r', q_r'') a = M q_r'' + C(q, q') q_r' + G` (4.47)–(4.48), as corrected in docs/ERRATA.md,
//! with `C` from Christoffel symbols (so that `M' − 2C` is skew-symmetric, as Slotine–Li needs).
//!
//! Parameters `a = (I1, I2, I3, m3 L2², m3 L2 L_c3, m2 L_c2 g, m3 L2 g, m3 L_c3 g, I_a2, I_a3)`:
//! the report's eight, then the axial inertias of links 2 and 3 (zero for the report's slender
//! links; kept so that the regressor is exact for a URDF with positive-definite link inertias).
//! Each `I_i` is about its own joint; `I_ai` about the link's own axis.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Number of parameters in `a`.
pub const PARAMETER_COUNT: usize = 10;

/// Parameter vector `a`.
pub type ArmParameters = SVector<f64, PARAMETER_COUNT>;
/// Regressor `Y`, 3 × 10.
pub type Regressor = SMatrix<f64, 3, PARAMETER_COUNT>;

/// The physical parameters of the Chapter 4 arm (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    /// Link masses m1, m2, m3.
    pub mass: [f64; 3],
    /// Link inertias I1 (about the vertical axis), I2, I3 (transverse, about their joints).
    pub inertia: [f64; 3],
    /// Axial inertias of links 2 and 3.
    pub axial_inertia: [f64; 2],
    /// Link lengths L1, L2, L3.
    pub length: [f64; 3],
    /// Centre-of-mass distances L_c1, L_c2, L_c3 from each link's joint.
    pub com: [f64; 3],
    /// Gravity g, m/s².
    pub gravity: f64,
}

impl Arm {
    /// The values of `urdf/report_ch4.urdf` (the report's) with g = 9.8.
    pub fn report() -> Self {
        Self {
            mass: [2.0, 5.0, 5.0],
            inertia: [0.15, 0.25, 0.25],
            axial_inertia: [1e-4, 1e-4],
            length: [0.4, 0.4, 0.4],
            com: [0.2, 0.2, 0.2],
            gravity: 9.8,
        }
    }

    /// The parameter vector `a`. For [`Arm::report`] with zero axial inertias this is the
    /// report's `(0.15, 0.25, 0.25, 0.8, 0.4, 9.8, 19.6, 9.8)`.
    pub fn parameters(&self) -> ArmParameters {
        let [_, m2, m3] = self.mass;
        let [_, l2, _] = self.length;
        let [_, lc2, lc3] = self.com;
        let g = self.gravity;
        ArmParameters::from_column_slice(&[
            self.inertia[0],
            self.inertia[1],
            self.inertia[2],
            m3 * l2 * l2,
            m3 * l2 * lc3,
            m2 * lc2 * g,
            m3 * l2 * g,
            m3 * lc3 * g,
            self.axial_inertia[0],
            self.axial_inertia[1],
        ])
    }

    /// The regressor `Y(q, q', q_r', q_r'')` with `Y a = M q_r'' + C(q, q') q_r' + G`
    /// (ERRATA's true regressor, plus the two axial-inertia columns). `q = (q3, q4, q5)`.
    pub fn regressor(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qr_d: &Vector3<f64>,
        qr_dd: &Vector3<f64>,
    ) -> Regressor {
        let (q4, q5) = (q[1], q[2]);
        let (s4, c4) = q4.sin_cos();
        let (s5, c5) = q5.sin_cos();
        let (s45, c45) = (q4 + q5).sin_cos();
        let (d3, d4, d5) = (qd[0], qd[1], qd[2]);
        let (r3, r4, r5) = (qr_d[0], qr_d[1], qr_d[2]);
        let (a3, a4, a5) = (qr_dd[0], qr_dd[1], qr_dd[2]);
        let sin2_4 = (2.0 * q4).sin();
        let sin2_45 = (2.0 * (q4 + q5)).sin();
        let sin_2q4_q5 = (2.0 * q4 + q5).sin();
        let mut y = Regressor::zeros();
        // Row 1 (joint q3, yaw).
        y[(0, 0)] = a3;
        y[(0, 1)] = a3 * c4 * c4 - 0.5 * sin2_4 * (d4 * r3 + d3 * r4);
        y[(0, 2)] = a3 * c45 * c45 - 0.5 * sin2_45 * ((d4 + d5) * r3 + d3 * (r4 + r5));
        y[(0, 3)] = y[(0, 1)];
        y[(0, 4)] =
            2.0 * c4 * c45 * a3 - sin_2q4_q5 * (d4 * r3 + d3 * r4) - c4 * s45 * (d5 * r3 + d3 * r5);
        y[(0, 8)] = a3 * s4 * s4 + 0.5 * sin2_4 * (d4 * r3 + d3 * r4);
        y[(0, 9)] = a3 * s45 * s45 + 0.5 * sin2_45 * ((d4 + d5) * r3 + d3 * (r4 + r5));
        // Row 2 (joint q4, shoulder pitch).
        y[(1, 1)] = a4 + 0.5 * sin2_4 * d3 * r3;
        y[(1, 2)] = a4 + a5 + 0.5 * sin2_45 * d3 * r3;
        y[(1, 3)] = y[(1, 1)];
        y[(1, 4)] =
            (2.0 * a4 + a5) * c5 - s5 * (d5 * r4 + d4 * r5 + d5 * r5) + sin_2q4_q5 * d3 * r3;
        y[(1, 5)] = c4;
        y[(1, 6)] = c4;
        y[(1, 7)] = c45;
        y[(1, 8)] = -0.5 * sin2_4 * d3 * r3;
        y[(1, 9)] = -0.5 * sin2_45 * d3 * r3;
        // Row 3 (joint q5, elbow pitch).
        y[(2, 2)] = y[(1, 2)];
        y[(2, 4)] = a4 * c5 + s5 * d4 * r4 + c4 * s45 * d3 * r3;
        y[(2, 7)] = c45;
        y[(2, 9)] = -0.5 * sin2_45 * d3 * r3;
        y
    }

    /// The regressor as a free function of the state (it does not depend on the parameters).
    pub fn regressor_at(
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        qr_d: &Vector3<f64>,
        qr_dd: &Vector3<f64>,
    ) -> Regressor {
        Self::report().regressor(q, qd, qr_d, qr_dd)
    }

    /// Mass matrix `M(q)` (ERRATA, with the axial inertias).
    pub fn mass_matrix(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let a = self.parameters();
        let (s4, c4) = q[1].sin_cos();
        let c5 = q[2].cos();
        let (s45, c45) = (q[1] + q[2]).sin_cos();
        let m33 = a[0]
            + (a[1] + a[3]) * c4 * c4
            + a[2] * c45 * c45
            + 2.0 * a[4] * c4 * c45
            + a[8] * s4 * s4
            + a[9] * s45 * s45;
        let m44 = a[1] + a[2] + a[3] + 2.0 * a[4] * c5;
        let m45 = a[2] + a[4] * c5;
        Matrix3::new(m33, 0.0, 0.0, 0.0, m44, m45, 0.0, m45, a[2])
    }

    /// Gravity torques `G(q)`.
    pub fn gravity_torque(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let a = self.parameters();
        let c4 = q[1].cos();
        let c45 = (q[1] + q[2]).cos();
        Vector3::new(0.0, (a[5] + a[6]) * c4 + a[7] * c45, a[7] * c45)
    }
}
