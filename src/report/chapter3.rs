//! Chapter 3's one-link mobile manipulator in closed form: the reduced model (3.23)
//! `M(q) q_u'' + N(q, q') + G(q) = τ_u`, `q_u = (q1, q2, q3)`, as corrected in docs/ERRATA.md, and the
//! end-effector output (3.30) and Jacobian with the joint offset d3.
//!
//! One generalisation of ERRATA's form: the link's axial inertia `I_a` (zero for the report's
//! slender rod) is kept, so that the closed form is exact for a URDF whose link inertia is
//! positive definite. With `F(q3) = I_m cos² q3 + I_a sin² q3 + 2 m_m d3 L_c3 cos q3` in the yaw
//! inertia, `S = −F'(q3) = (I_m − I_a) sin 2q3 + 2 m_m d3 L_c3 sin q3`; `I_a = 0` gives ERRATA's.

use nalgebra::{Matrix3, Vector3};

/// Parameters of the Chapter 3 robot (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// Platform mass `m_p`.
    pub platform_mass: f64,
    /// Mass of each driven wheel `m_w`.
    pub wheel_mass: f64,
    /// Link mass `m_m`.
    pub link_mass: f64,
    /// Platform yaw inertia about its own centre of mass (`I_p` about P_w is this + m_p d2²).
    pub platform_inertia: f64,
    /// Wheel inertia about its axle `I_w`.
    pub wheel_inertia: f64,
    /// Wheel inertia about a diameter `I_d`.
    pub wheel_diametral_inertia: f64,
    /// Link transverse inertia about the joint `I_m`.
    pub link_inertia: f64,
    /// Link axial inertia `I_a` (0 for the report's slender rod).
    pub link_axial_inertia: f64,
    /// Half the axle width `d1`.
    pub d1: f64,
    /// Platform centre of mass ahead of P_w, `d2`.
    pub d2: f64,
    /// Joint ahead of P_w, `d3`.
    pub d3: f64,
    /// Wheel radius `r_w`.
    pub wheel_radius: f64,
    /// Link centre of mass from the joint, `L_c3`.
    pub link_com: f64,
    /// Link length `L3` (the end effector is its tip).
    pub link_length: f64,
    /// Joint height above the ground, `r_c + e + L0`.
    pub joint_height: f64,
    /// Gravity `g`, m/s².
    pub gravity: f64,
}

impl Parameters {
    /// The values of `urdf/report_ch3.urdf` (the report's masses and inertias; geometry chosen
    /// there) with the report's g = 9.8.
    pub fn report() -> Self {
        Self {
            platform_mass: 100.0,
            wheel_mass: 8.0,
            link_mass: 10.0,
            platform_inertia: 8.0,
            wheel_inertia: 0.1,
            wheel_diametral_inertia: 0.05,
            link_inertia: 0.2,
            link_axial_inertia: 1e-4,
            d1: 0.2,
            d2: 0.1,
            d3: 0.1,
            wheel_radius: 0.075,
            link_com: 0.1,
            link_length: 0.3,
            joint_height: 0.25,
            gravity: 9.8,
        }
    }

    /// `h = r_w / (2 d1)`: heading per unit wheel-angle difference, θ = h (q1 − q2) (3.4).
    pub fn h(&self) -> f64 {
        self.wheel_radius / (2.0 * self.d1)
    }

    /// The reduced model at joint angle `q3` and rates `qd = (q1', q2', q3')`:
    /// returns `(M, N, G)` of (3.23), ERRATA's corrected form.
    pub fn reduced_model(
        &self,
        q3: f64,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let (mp, mw, mm) = (self.platform_mass, self.wheel_mass, self.link_mass);
        let (d1, d2, d3, lc) = (self.d1, self.d2, self.d3, self.link_com);
        let (im, ia, iw, id) = (
            self.link_inertia,
            self.link_axial_inertia,
            self.wheel_inertia,
            self.wheel_diametral_inertia,
        );
        let ip = self.platform_inertia + mp * d2 * d2; // about P_w
        let h = self.h();
        let (s3, c3) = q3.sin_cos();
        let yaw_link = im * c3 * c3 + ia * s3 * s3 + 2.0 * mm * d3 * lc * c3 + mm * d3 * d3;
        let m11 = iw + h * h * (ip + 2.0 * id + (mp + 4.0 * mw + mm) * d1 * d1 + yaw_link);
        let m12 = h * h * ((mp + mm) * d1 * d1 - ip - 2.0 * id - yaw_link);
        let m13 = -mm * d1 * h * lc * s3;
        let m = Matrix3::new(m11, m12, m13, m12, m11, m13, m13, m13, im);
        let (q1d, q2d, q3d) = (qd[0], qd[1], qd[2]);
        let theta_d = h * (q1d - q2d);
        let k = mp * d2 + mm * d3 + mm * lc * c3;
        let s = (im - ia) * (2.0 * q3).sin() + 2.0 * mm * d3 * lc * s3;
        let n = Vector3::new(
            2.0 * d1 * h * h * k * theta_d * q2d
                - h * s * theta_d * q3d
                - mm * d1 * h * lc * c3 * q3d * q3d,
            -2.0 * d1 * h * h * k * theta_d * q1d + h * s * theta_d * q3d
                - mm * d1 * h * lc * c3 * q3d * q3d,
            0.5 * s * theta_d * theta_d,
        );
        let g = Vector3::new(0.0, 0.0, mm * self.gravity * lc * c3);
        (m, n, g)
    }

    /// End-effector position (3.30) with the joint offset d3 (ERRATA): with `ℓ = d3 + L3 cos q3`,
    /// `y = (x_w + ℓ cos θ, y_w + ℓ sin θ, r_c + e + L0 + L3 sin q3)`.
    pub fn end_effector(&self, x_w: f64, y_w: f64, theta: f64, q3: f64) -> Vector3<f64> {
        let l = self.d3 + self.link_length * q3.cos();
        Vector3::new(
            x_w + l * theta.cos(),
            y_w + l * theta.sin(),
            self.joint_height + self.link_length * q3.sin(),
        )
    }

    /// End-effector Jacobian `y' = J q_u'` (ERRATA's corrected J).
    pub fn end_effector_jacobian(&self, theta: f64, q3: f64) -> Matrix3<f64> {
        let h = self.h();
        let (s, c) = theta.sin_cos();
        let l = self.d3 + self.link_length * q3.cos();
        let l3 = self.link_length;
        Matrix3::new(
            h * (self.d1 * c - l * s),
            h * (self.d1 * c + l * s),
            -l3 * q3.sin() * c,
            h * (self.d1 * s + l * c),
            h * (self.d1 * s - l * c),
            -l3 * q3.sin() * s,
            0.0,
            0.0,
            l3 * q3.cos(),
        )
    }
}
