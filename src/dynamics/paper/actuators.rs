//! The six actuators (section 3.2, eqs. 34–41): point masses moving along their rails d_i
//! (z_B in the paper).
//!
//! Their momenta are m_A q̇_i d_i, of magnitude q_A = m_A l̇ = m_A J_E ẋ (eqs. 35–36), so the equivalent virtual platform is
//! I_A|E = m_A J_Eᵀ J_E (eq. 40) and V_A|E = m_A J_Eᵀ J̇_E (eq. 41).
//!
//! The drives' rotors ([`crate::drive`]) are bodies of the same kind: each turns with the
//! actuator coordinate alone, its momentum J_r,i q̇_i with J_r = diag(J_r,i) the reflected
//! inertias, so I_R|E = J_Eᵀ J_r J_E and V_R|E = J_Eᵀ J_r J̇_E ([`rotors`]).

use nalgebra::Matrix6;

use super::{GroupMatrices, PaperModel};
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::scalar::Real;

/// I_A|E = m_A J_Eᵀ J_E (eq. 40).
pub fn inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> Matrix6<S> {
    pk.j_e().transpose() * pk.j_e() * S::constant(pm.slider_mass())
}

/// V_A|E = m_A J_Eᵀ J̇_E (eq. 41).
pub fn coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> Matrix6<S> {
    pk.j_e().transpose() * rk.j_e_dot * S::constant(pm.slider_mass())
}

/// I_A|E (eq. 40) and V_A|E (eq. 41).
pub fn equivalent_platform<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(pm, pk), v_e: coriolis_matrix(pm, pk, rk) }
}

/// The drives' rotors: I_R|E = J_Eᵀ J_r J_E and V_R|E = J_Eᵀ J_r J̇_E with J_r = diag(r_i² J_m,i)
/// (zero without a drive).
pub fn rotors<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, rk: &RateKinematics<S>) -> GroupMatrices<S> {
    let mut scaled = pk.j_e();
    let mut scaled_dot = rk.j_e_dot;
    for i in 0..6 {
        let j = S::constant(pm.rotors[i]);
        for c in 0..6 {
            scaled[(i, c)] *= j;
            scaled_dot[(i, c)] *= j;
        }
    }
    GroupMatrices { i_e: pk.j_e().transpose() * scaled, v_e: pk.j_e().transpose() * scaled_dot }
}
