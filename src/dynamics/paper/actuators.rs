//! The six actuators (section 3.2, eqs. 34–41): point masses moving along their rails d_i
//! (z_B in the paper).
//!
//! Their momenta are m_A q̇_i d_i, of magnitude q_A = m_A l̇ = m_A J_E ẋ (eqs. 35–36), so the equivalent virtual platform is
//! I_A|E = m_A J_Eᵀ J_E (eq. 40) and V_A|E = m_A J_Eᵀ J̇_E (eq. 41).

use nalgebra::Matrix6;

use super::{GroupMatrices, PaperModel};
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::scalar::Real;

/// I_A|E = m_A J_Eᵀ J_E (eq. 40).
pub fn inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> Matrix6<S> {
    pk.j_e.transpose() * pk.j_e * S::constant(pm.slider_mass())
}

/// V_A|E = m_A J_Eᵀ J̇_E (eq. 41).
pub fn coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> Matrix6<S> {
    pk.j_e.transpose() * rk.j_e_dot * S::constant(pm.slider_mass())
}

/// I_A|E (eq. 40) and V_A|E (eq. 41).
pub fn equivalent_platform<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(pm, pk), v_e: coriolis_matrix(pm, pk, rk) }
}
