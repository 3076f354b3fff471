//! The gravitational component (section 3.4, eqs. 75–79).
//!
//! With U the potential energy of all moving bodies, G_E = ∂U/∂x in the Euler system
//! (eqs. 76–78). Since U = −Σ m_c g · p_c and ∂p_c/∂x = (velocity Jacobian of p_c) · T:
//! - platform: G_P|E = −[m_P g; 0] (P is its centre of mass, and the first block of T is 𝟙);
//! - actuators: G_A|E = −m_A g_z J_Eᵀ 𝟙 (only the height l_i of an actuator changes);
//! - links: G_L|E = −m_L Σ_i (J_Bi T)ᵀ g.
//!
//! The transformation of eq. 79 converts these to {B}-frame moments; it must not be applied when
//! G_E enters the Euler-system equation of motion, and it is not.

use nalgebra::Vector6;

use super::links_translation::com_jacobian;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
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
pub fn generalized_gravity<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Gravity<S> {
    let g = model.gravity.map(S::constant);
    let m_p = S::constant(model.platform_mass);
    let platform = Vector6::new(-m_p * g.x, -m_p * g.y, -m_p * g.z, S::zero(), S::zero(), S::zero());
    let mut col_sum = Vector6::zeros();
    for i in 0..6 {
        col_sum += pk.j_e.row(i).transpose();
    }
    let actuators = col_sum * (-S::constant(model.actuator_mass) * g.z);
    let t = pk.t();
    let mut links = Vector6::zeros();
    for i in 0..6 {
        links += (com_jacobian(model, pk, i) * t).transpose() * g;
    }
    let links = links * (-S::constant(model.link_mass));
    Gravity { platform, actuators, links }
}
