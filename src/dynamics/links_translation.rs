//! Translation of the fixed-length links (section 3.3, eqs. 42–55).
//!
//! The centre of mass of link i is ᴮp_Li = x_(pos) + ᴮR_P p_i − (b_cm/L) a_i (eq. 42); its
//! velocity is J_Bi [v; ω] (eq. 46) with (eq. 47, derived from eq. 45)
//! J_Bi = (1 − b_cm/L) [𝟙, −\[ᴮR_P p_i\]×] + (b_cm/L) z_B (row i of J_C).
//! Each link's equivalent virtual platform is I_Li(tra)|E = m_L Tᵀ J_Biᵀ J_Bi T (eq. 54) and
//! V_Li(tra)|E = m_L Tᵀ J_Biᵀ d/dt(J_Bi T) (eq. 55).

use nalgebra::{Matrix3x6, Matrix6};

use super::GroupMatrices;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::linalg::skew;
use crate::model::Model;
use crate::scalar::Real;

/// J_Bi (eq. 47): ᴮṗ_Li = J_Bi [ᴮv_P; ᴮω_P].
pub fn com_jacobian<S: Real>(model: &Model, pk: &PoseKinematics<S>, i: usize) -> Matrix3x6<S> {
    let k = S::constant(model.link_com_offset / model.link_length);
    let one_minus_k = S::one() - k;
    let mut j = Matrix3x6::zeros();
    for d in 0..3 {
        j[(d, d)] = one_minus_k;
    }
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(skew(&pk.b_p_i[i]) * (-one_minus_k)));
    for c in 0..6 {
        j[(2, c)] += k * pk.j_c[(i, c)];
    }
    j
}

/// J̇_Bi = (1 − b_cm/L) [0, −[ω × ᴮR_P p_i]×] + (b_cm/L) z_B (row i of J̇_C).
pub fn com_jacobian_dot<S: Real>(model: &Model, rk: &RateKinematics<S>, i: usize) -> Matrix3x6<S> {
    let k = S::constant(model.link_com_offset / model.link_length);
    let mut j = Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(skew(&rk.b_p_i_dot[i]) * (k - S::one())));
    for c in 0..6 {
        j[(2, c)] += k * rk.j_c_dot[(i, c)];
    }
    j
}

/// Σ_i I_Li(tra)|E (eq. 54) and Σ_i V_Li(tra)|E (eq. 55) over the six links.
pub fn equivalent_platform<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    let m_l = S::constant(model.link_mass);
    let t = pk.t();
    let t_dot = rk.t_dot();
    let mut i_e = Matrix6::zeros();
    let mut v_e = Matrix6::zeros();
    for i in 0..6 {
        let j_b = com_jacobian(model, pk, i);
        // J_Bi T and d/dt(J_Bi T) = J̇_Bi T + J_Bi Ṫ
        let j_bt = j_b * t;
        let j_bt_dot = com_jacobian_dot(model, rk, i) * t + j_b * t_dot;
        let j_bt_tr_m = j_bt.transpose() * m_l;
        i_e += j_bt_tr_m * j_bt;
        v_e += j_bt_tr_m * j_bt_dot;
    }
    GroupMatrices { i_e, v_e }
}
