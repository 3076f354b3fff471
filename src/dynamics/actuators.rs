//! The six actuators (section 3.2, eqs. 34–41): point masses moving along z_B.
//!
//! Their momenta are q_A = m_A l̇ = m_A J_E ẋ (eqs. 35–36), so the equivalent virtual platform is
//! I_A|E = m_A J_Eᵀ J_E (eq. 40) and V_A|E = m_A J_Eᵀ J̇_E (eq. 41).

use super::GroupMatrices;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::model::Model;
use crate::scalar::Real;

/// I_A|E (eq. 40) and V_A|E (eq. 41).
pub fn equivalent_platform<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    let m_a = S::constant(model.actuator_mass);
    let j_e_tr_m = pk.j_e.transpose() * m_a;
    GroupMatrices {
        i_e: j_e_tr_m * pk.j_e,
        v_e: j_e_tr_m * rk.j_e_dot,
    }
}
