//! The gravitational component (section 3.4, eqs. 75–79).
//!
//! With U the potential energy of all moving bodies, G_E = ∂U/∂x in the Euler system
//! (eqs. 76–78). Since U = −Σ m_c g · p_c and ∂p_c/∂x = (velocity Jacobian of p_c) · T:
//! - platform: G_P|E = −Tᵀ [m_P g; m_P ρ × g] (ρ = ᴮR_P c; with the centre of mass at P, as in the
//!   paper, only the first block remains, and T's first block is 𝟙);
//! - actuators: G_A|E = −m_A Σ_i (g·d_i) (row i of J_E)ᵀ (a slider moves along d_i; g_z J_Eᵀ 𝟙
//!   for vertical rails);
//! - links: G_L|E = −m_L Σ_i (J_Bi T)ᵀ g.
//!
//! The transformation of eq. 79 converts these to {B}-frame moments; it must not be applied when
//! G_E enters the Euler-system equation of motion, and it is not.

use nalgebra::{Vector3, Vector6};

use super::PaperModel;
use super::links_translation::com_jacobian;
use crate::kinematics::PoseKinematics;
use crate::scalar::Real;

/// G_E split by body group; `total()` is their sum.
#[derive(Debug, Clone, Copy)]
pub struct Gravity<S: Real> {
    /// Mobile platform (eq. 76).
    pub platform: Vector6<S>,
    /// The six actuators (eq. 77).
    pub actuators: Vector6<S>,
    /// The six links (eq. 78).
    pub links: Vector6<S>,
}

impl<S: Real> Gravity<S> {
    /// G_E.
    pub fn total(&self) -> Vector6<S> {
        self.platform + self.actuators + self.links
    }
}

/// G_E = ∂U/∂x (eqs. 76–78).
pub fn generalized_gravity<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> Gravity<S> {
    let g = pm.gravity.map(S::constant);
    let m_p = S::constant(pm.platform.mass);
    let rho = pk.b_r_p * pm.platform.com.map(S::constant);
    let moment: Vector3<S> = rho.cross(&g) * m_p;
    let weight = Vector6::new(g.x * m_p, g.y * m_p, g.z * m_p, moment.x, moment.y, moment.z);
    let platform = -(pk.t().transpose() * weight);
    let mut actuators = Vector6::zeros();
    for (i, leg) in pm.legs.iter().enumerate() {
        actuators += pk.j_e().row(i).transpose() * leg.rail.map(S::constant).dot(&g);
    }
    let actuators = actuators * (-S::constant(pm.slider_mass()));
    let t = pk.t();
    let mut links = Vector6::zeros();
    for (i, leg) in pm.legs.iter().enumerate() {
        links += (com_jacobian(pm, pk, i) * t).transpose() * g * S::constant(-leg.link.mass);
    }
    Gravity { platform, actuators, links }
}
