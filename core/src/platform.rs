//! The mobile platform as a rigid body: mass m, centre of mass c (in {P}, relative to P) and the
//! inertia tensor I_c about the centre of mass in the axes of {P} (section 3.1 of the paper, with
//! the centre of mass anywhere and products of inertia allowed).
//!
//! In {B}-frame twist coordinates at P, u = [v; ω], with ρ = ᴮR_P c and I = ᴮR_P I_c ᴮR_Pᵀ:
//! - the momentum rate less the weight is the load [F; M_P] with
//!   F = m (v̇ + ω̇ × ρ + ω × (ω × ρ) − g) and M_P = I ω̇ + ω × I ω + ρ × F;
//! - the kinetic energy is ½ uᵀ M u with M = [[m 𝟙, −m \[ρ\]×], [m \[ρ\]×, I − m \[ρ\]×\[ρ\]×]].
//!
//! With c = 0 and a diagonal I_c these are the paper's eqs. 14–22.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::kinematics::PoseKinematics;
use crate::linalg::skew;
use crate::scalar::Real;

/// The platform's inertial parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    /// m, kg.
    pub mass: f64,
    /// c, the centre of mass in {P}, m.
    pub com: Vector3<f64>,
    /// I_c, the inertia tensor about the centre of mass in the axes of {P}, kg·m².
    pub inertia: Matrix3<f64>,
}

impl Platform {
    /// Whether the centre of mass is at P (the paper's platform): the offset terms are skipped.
    pub fn centred(&self) -> bool {
        self.com == Vector3::zeros()
    }

    /// ᴮR_P I_c ᴮR_Pᵀ, kg·m².
    pub fn inertia_in_base<S: Real>(&self, b_r_p: &Matrix3<S>) -> Matrix3<S> {
        b_r_p * self.inertia.map(S::constant) * b_r_p.transpose()
    }

    /// The momentum rate less the weight, [F; M_P] in {B} (moment about P), at twist u and its
    /// rate u̇, under gravity g.
    #[inline(always)]
    pub fn forces<S: Real>(
        &self,
        b_r_p: &Matrix3<S>,
        w: &Vector3<S>,
        v_dot: &Vector3<S>,
        w_dot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> Vector6<S> {
        // The rotational part in {P}, where I_c is constant: I ω̇ + ω × I ω.
        let i_c = self.inertia.map(S::constant);
        let (w_p, w_dot_p) = (b_r_p.tr_mul(w), b_r_p.tr_mul(w_dot));
        let mut moment = b_r_p * (i_c * w_dot_p + w_p.cross(&(i_c * w_p)));
        let mut acc = v_dot - g;
        if !self.centred() {
            let rho = b_r_p * self.com.map(S::constant);
            acc += w_dot.cross(&rho) + w.cross(&w.cross(&rho));
            let force = acc * S::constant(self.mass);
            moment += rho.cross(&force);
            return Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z);
        }
        let force = acc * S::constant(self.mass);
        Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
    }

    /// M, the twist-space inertia at P.
    pub fn twist_inertia<S: Real>(&self, pk: &PoseKinematics<S>) -> Matrix6<S> {
        let m = S::constant(self.mass);
        let mut out = Matrix6::zeros();
        for d in 0..3 {
            out[(d, d)] = m;
        }
        let mut rot = self.inertia_in_base(&pk.b_r_p);
        if !self.centred() {
            let rx = skew(&(pk.b_r_p * self.com.map(S::constant))) * m;
            out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx));
            out.fixed_view_mut::<3, 3>(3, 0).copy_from(&rx);
            rot -= rx * skew(&(pk.b_r_p * self.com.map(S::constant)));
        }
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&rot);
        out
    }
}
