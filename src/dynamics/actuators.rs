//! The six actuators (section 3.2, eqs. 34–41): point masses moving along z_B.
//!
//! Their momenta are q_A = m_A l̇ = m_A J_E ẋ (eqs. 35–36), so the equivalent virtual platform is
//! I_A|E = m_A J_Eᵀ J_E (eq. 40) and V_A|E = m_A J_Eᵀ J̇_E (eq. 41).

use nalgebra::Matrix6;

use super::GroupMatrices;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::model::Model;
use crate::scalar::Real;

/// I_A|E = m_A J_Eᵀ J_E (eq. 40).
pub fn inertia_matrix<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix6<S> {
    pk.j_e.transpose() * pk.j_e * S::constant(model.actuator_mass)
}

/// V_A|E = m_A J_Eᵀ J̇_E (eq. 41).
pub fn coriolis_matrix<S: Real>(model: &Model, pk: &PoseKinematics<S>, rk: &RateKinematics<S>) -> Matrix6<S> {
    pk.j_e.transpose() * rk.j_e_dot * S::constant(model.actuator_mass)
}

/// I_A|E (eq. 40) and V_A|E (eq. 41).
pub fn equivalent_platform<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(model, pk), v_e: coriolis_matrix(model, pk, rk) }
}
