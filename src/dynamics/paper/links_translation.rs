//! Translation of the fixed-length links (section 3.3, eqs. 42–55).
//!
//! The centre of mass of link i is ᴮp_Li = x_(pos) + ᴮR_P p_i − (b_cm/L_i) a_i (eq. 42); its
//! velocity is J_Bi [v; ω] (eq. 46) with (eq. 47, derived from eq. 45, d_i = z_B in the paper)
//! J_Bi = (1 − b_cm/L_i) [𝟙, −\[ᴮR_P p_i\]×] + (b_cm/L_i) d_i (row i of J_C).
//! Each link's equivalent virtual platform is I_Li(tra)|E = m_L Tᵀ J_Biᵀ J_Bi T (eq. 54) and
//! V_Li(tra)|E = m_L Tᵀ J_Biᵀ d/dt(J_Bi T) (eq. 55).

use nalgebra::{Matrix3x6, Matrix6, RowVector6};

use super::{GroupMatrices, PaperModel};
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::linalg::skew;
use crate::scalar::Real;

/// d_i c: the rail direction times a row of J_C (or of J̇_C).
fn rail_times_row<S: Real>(pm: &PaperModel, i: usize, row: RowVector6<S>) -> Matrix3x6<S> {
    pm.legs[i].rail.map(S::constant) * row
}

/// J_Bi (eq. 47): ᴮṗ_Li = J_Bi [ᴮv_P; ᴮω_P].
pub fn com_jacobian<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, i: usize) -> Matrix3x6<S> {
    let k = S::constant(pm.legs[i].link.k);
    let one_minus_k = S::one() - k;
    let mut j = Matrix3x6::zeros();
    for d in 0..3 {
        j[(d, d)] = one_minus_k;
    }
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&pk.b_p_i[i]) * (-one_minus_k)));
    j + rail_times_row(pm, i, pk.j_c.row(i).into_owned()) * k
}

/// J̇_Bi = (1 − b_cm/L_i) [0, −[ω × ᴮR_P p_i]×] + (b_cm/L_i) d_i (row i of J̇_C).
pub fn com_jacobian_dot<S: Real>(pm: &PaperModel, rk: &RateKinematics<S>, i: usize) -> Matrix3x6<S> {
    let k = S::constant(pm.legs[i].link.k);
    let mut j = Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&rk.b_p_i_dot[i]) * (k - S::one())));
    j + rail_times_row(pm, i, rk.j_c_dot.row(i).into_owned()) * k
}

/// I_Li(tra)|E = m_L Tᵀ J_Biᵀ J_Bi T (eq. 54), for link i.
pub fn link_inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, i: usize) -> Matrix6<S> {
    let j_bt = com_jacobian(pm, pk, i) * pk.t();
    j_bt.transpose() * j_bt * S::constant(pm.legs[i].link.mass)
}

/// V_Li(tra)|E = m_L Tᵀ J_Biᵀ d/dt(J_Bi T), d/dt(J_Bi T) = J̇_Bi T + J_Bi Ṫ (eq. 55), for link i.
pub fn link_coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> Matrix6<S> {
    let t = pk.t();
    let j_b = com_jacobian(pm, pk, i);
    let j_bt_dot = com_jacobian_dot(pm, rk, i) * t + j_b * rk.t_dot();
    (j_b * t).transpose() * j_bt_dot * S::constant(pm.legs[i].link.mass)
}

/// Σ_i I_Li(tra)|E over the six links (eq. 54).
pub fn inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> Matrix6<S> {
    (0..6).fold(Matrix6::zeros(), |acc, i| acc + link_inertia_matrix(pm, pk, i))
}

/// Σ_i V_Li(tra)|E over the six links (eq. 55).
pub fn coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> Matrix6<S> {
    (0..6).fold(Matrix6::zeros(), |acc, i| acc + link_coriolis_matrix(pm, pk, rk, i))
}

/// Σ_i I_Li(tra)|E (eq. 54) and Σ_i V_Li(tra)|E (eq. 55) over the six links.
pub fn equivalent_platform<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(pm, pk), v_e: coriolis_matrix(pm, pk, rk) }
}
