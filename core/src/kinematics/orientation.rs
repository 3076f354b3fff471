//! Orientation of the platform: the Euler-angle system of eq. 4 and its rate map J_A (eq. 9).
//!
//! x_(o) = [ψ, θ, φ]: ψ about z, θ about the new y, φ about the new x, i.e.
//! ᴮR_P = R_z(ψ) · R_y(θ) · R_x(φ).

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::scalar::Real;

/// Sines and cosines of the Euler angles, computed once per pose and shared by eq. 4, eq. 9 and
/// their derivatives and inverses.
#[derive(Debug, Clone, Copy)]
pub struct EulerTrig<S: Real> {
    /// sin ψ.
    pub s_psi: S,
    /// cos ψ.
    pub c_psi: S,
    /// sin θ.
    pub s_theta: S,
    /// cos θ.
    pub c_theta: S,
    /// sin φ.
    pub s_phi: S,
    /// cos φ.
    pub c_phi: S,
}

impl<S: Real> EulerTrig<S> {
    /// The sines and cosines of ψ, θ, φ.
    pub fn new(psi: S, theta: S, phi: S) -> Self {
        let (s_psi, c_psi) = psi.sin_cos();
        let (s_theta, c_theta) = theta.sin_cos();
        let (s_phi, c_phi) = phi.sin_cos();
        EulerTrig { s_psi, c_psi, s_theta, c_theta, s_phi, c_phi }
    }

    /// ᴮR_P = R_z(ψ) R_y(θ) R_x(φ) (eq. 4).
    pub fn rotation(&self) -> Matrix3<S> {
        let (sps, cps, sth, cth, sph, cph) =
            (self.s_psi, self.c_psi, self.s_theta, self.c_theta, self.s_phi, self.c_phi);
        Matrix3::new(
            cps * cth,
            cps * sth * sph - sps * cph,
            cps * sth * cph + sps * sph,
            sps * cth,
            sps * sth * sph + cps * cph,
            sps * sth * cph - cps * sph,
            -sth,
            cth * sph,
            cth * cph,
        )
    }

    /// J_A (eq. 9). Its columns are z_B, R_z(ψ)·y and R_z(ψ)R_y(θ)·x.
    pub fn euler_rate_jacobian(&self) -> Matrix3<S> {
        let (sps, cps, sth, cth) = (self.s_psi, self.c_psi, self.s_theta, self.c_theta);
        let (z, o) = (S::zero(), S::one());
        Matrix3::new(z, -sps, cth * cps, z, cps, cth * sps, o, z, -sth)
    }

    /// J̇_A at Euler rates ψ̇, θ̇ (analytic).
    pub fn euler_rate_jacobian_dot(&self, dpsi: S, dtheta: S) -> Matrix3<S> {
        let (sps, cps, sth, cth) = (self.s_psi, self.c_psi, self.s_theta, self.c_theta);
        let z = S::zero();
        Matrix3::new(
            z,
            -cps * dpsi,
            -sth * cps * dtheta - cth * sps * dpsi,
            z,
            -sps * dpsi,
            -sth * sps * dtheta + cth * cps * dpsi,
            z,
            z,
            -cth * dtheta,
        )
    }

    /// ω = J_A ė in closed form: ω = [cψ cθ φ̇ − sψ θ̇, sψ cθ φ̇ + cψ θ̇, ψ̇ − sθ φ̇] (eq. 8;
    /// the product with the matrix multiplies its three zeros and its one too).
    #[inline(always)]
    pub fn angular_velocity(&self, e_dot: &Vector3<S>) -> Vector3<S> {
        let (sps, cps) = (self.s_psi, self.c_psi);
        let (dpsi, dtheta, dphi) = (e_dot.x, e_dot.y, e_dot.z);
        let a = self.c_theta * dphi;
        Vector3::new(cps * a - sps * dtheta, sps * a + cps * dtheta, dpsi - self.s_theta * dphi)
    }

    /// J̇_A ė in closed form: with u = ψ̇ θ̇ + sθ θ̇ φ̇ and v = cθ ψ̇ φ̇,
    /// J̇_A ė = [−cψ u − sψ v, −sψ u + cψ v, −cθ θ̇ φ̇] ([`EulerTrig::euler_rate_jacobian_dot`]'s
    /// columns times θ̇ and φ̇).
    #[inline(always)]
    pub fn angular_velocity_bias(&self, e_dot: &Vector3<S>) -> Vector3<S> {
        let (sps, cps) = (self.s_psi, self.c_psi);
        let (dpsi, dtheta, dphi) = (e_dot.x, e_dot.y, e_dot.z);
        let u = dpsi * dtheta + self.s_theta * dtheta * dphi;
        let v = self.c_theta * dpsi * dphi;
        Vector3::new(-(cps * u) - sps * v, cps * v - sps * u, -(self.c_theta * dtheta * dphi))
    }

    /// [ψ̇, θ̇, φ̇] = J_A⁻¹ ω, in closed form (det J_A = −cos θ; the caller keeps θ away from
    /// ±90°): θ̇ = −sψ ω_x + cψ ω_y, φ̇ = (cψ ω_x + sψ ω_y)/cθ, ψ̇ = ω_z + sθ φ̇.
    pub fn euler_rates(&self, omega: &Vector3<S>) -> Vector3<S> {
        let (sps, cps) = (self.s_psi, self.c_psi);
        let phi_dot = (cps * omega.x + sps * omega.y) / self.c_theta;
        Vector3::new(omega.z + self.s_theta * phi_dot, cps * omega.y - sps * omega.x, phi_dot)
    }

    /// The moment M (in {B}) whose Euler-system generalized torque J_Aᵀ M is `m_e`: M = J_A⁻ᵀ m_e
    /// (the transformation of eq. 79), in closed form.
    pub fn moment_from_euler_torque(&self, m_e: &Vector3<S>) -> Vector3<S> {
        let (sps, cps) = (self.s_psi, self.c_psi);
        // Rows of J_Aᵀ M = m_e: M_z = m_ψ; −sψ M_x + cψ M_y = m_θ; cθ(cψ M_x + sψ M_y) − sθ M_z = m_φ.
        let q = (m_e.z + self.s_theta * m_e.x) / self.c_theta;
        Vector3::new(cps * q - sps * m_e.y, sps * q + cps * m_e.y, m_e.x)
    }
}

/// ᴮR_P, the rotation of {P} in {B} (eq. 4).
pub fn rotation<S: Real>(psi: S, theta: S, phi: S) -> Matrix3<S> {
    EulerTrig::new(psi, theta, phi).rotation()
}

/// J_A (eq. 9): ᴮω_P = J_A · [ψ̇, θ̇, φ̇]ᵀ.
pub fn euler_rate_jacobian<S: Real>(psi: S, theta: S) -> Matrix3<S> {
    EulerTrig::new(psi, theta, S::zero()).euler_rate_jacobian()
}

/// J̇_A, the time derivative of eq. 9 (analytic).
pub fn euler_rate_jacobian_dot<S: Real>(psi: S, theta: S, dpsi: S, dtheta: S) -> Matrix3<S> {
    EulerTrig::new(psi, theta, S::zero()).euler_rate_jacobian_dot(dpsi, dtheta)
}

/// T = diag(𝟙, J_A) (eq. 23): [ᴮv_P; ᴮω_P] = T · ẋ.
pub fn twist_map<S: Real>(j_a: &Matrix3<S>) -> Matrix6<S> {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(j_a);
    t
}

/// Ṫ = diag(0, J̇_A).
pub fn twist_map_dot<S: Real>(j_a_dot: &Matrix3<S>) -> Matrix6<S> {
    let mut t = Matrix6::zeros();
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(j_a_dot);
    t
}

/// The Euler angles [ψ, θ, φ] of a rotation matrix (the inverse of [`rotation`]), with
/// θ ∈ [−π/2, π/2] and ψ, φ ∈ (−π, π]. At θ = ±90° the split between ψ and φ is arbitrary
/// (φ = 0 is returned).
pub fn euler_angles(b_r_p: &Matrix3<f64>) -> Vector3<f64> {
    let theta = crate::math::asin((-b_r_p[(2, 0)]).clamp(-1.0, 1.0));
    if crate::math::hypot(b_r_p[(2, 1)], b_r_p[(2, 2)]) < 1e-12 {
        // Gimbal lock: only ψ ∓ φ is defined.
        let psi = (-b_r_p[(0, 1)]).atan2(b_r_p[(1, 1)]);
        return Vector3::new(psi, theta, 0.0);
    }
    let psi = b_r_p[(1, 0)].atan2(b_r_p[(0, 0)]);
    let phi = b_r_p[(2, 1)].atan2(b_r_p[(2, 2)]);
    Vector3::new(psi, theta, phi)
}
