//! Rotation of the fixed-length links (section 3.3, eqs. 56–74).
//!
//! The link's angular velocity is eq. 64, ᴮω_Li = a_i × (v + ω × ᴮR_P p_i − l̇_i z_B) / L², the one
//! with no component along the link (the paper's model of the universal joint), so
//! ᴮω_Li = J_Di [v; ω] (eq. 65) with (eq. 66, derived from eq. 64)
//! J_Di = (1/L²) \[a_i\]× ([𝟙, −\[ᴮR_P p_i\]×] − z_B (row i of J_C)).
//! The inertia in {B} is eq. 57, ᴮR_Li diag(I_Lxx, I_Lyy, I_Lzz) ᴮR_Liᵀ with the frame of eqs. 58–61.
//! pardyn requires I_Lyy = I_Lzz = I_L⊥, and then eq. 57 is exactly
//! I_Li(rot)|B = I_L⊥ 𝟙 + (I_Lxx − I_L⊥) x_Li x_Liᵀ, x_Li = a_i / L,
//! which needs no y_Li (eq. 60 is undefined for a vertical link) and gives the exact derivative
//! d/dt I_Li(rot)|B = (I_Lxx − I_L⊥)/L² (ȧ_i a_iᵀ + a_i ȧ_iᵀ).
//! Each link's equivalent virtual platform is I_Li(rot)|E = Tᵀ J_Diᵀ I_Li(rot)|B J_Di T (eq. 73) and
//! V_Li(rot)|E = Tᵀ J_Diᵀ d/dt(I_Li(rot)|B J_Di T) (eq. 74).

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3};

use super::GroupMatrices;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::linalg::skew;
use crate::model::Model;
use crate::scalar::Real;

/// [𝟙, −\[r\]×] − z_B c: the map from [v; ω] to ȧ_i (with r = ᴮR_P p_i and c = row i of J_C, or their
/// rates for its derivative, where the leading 𝟙 becomes 0).
fn link_rate_map<S: Real>(
    r: &Vector3<S>,
    c: impl Fn(usize) -> S,
    with_identity: bool,
) -> Matrix3x6<S> {
    let mut m = Matrix3x6::zeros();
    if with_identity {
        for d in 0..3 {
            m[(d, d)] = S::one();
        }
    }
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    for col in 0..6 {
        m[(2, col)] -= c(col);
    }
    m
}

/// J_Di (eq. 66): ᴮω_Li = J_Di [ᴮv_P; ᴮω_P].
pub fn angular_velocity_jacobian<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    i: usize,
) -> Matrix3x6<S> {
    let inv_l2 = S::constant(1.0 / (model.link_length * model.link_length));
    skew(&pk.b_a_i[i]) * link_rate_map(&pk.b_p_i[i], |c| pk.j_c[(i, c)], true) * inv_l2
}

/// J̇_Di = (1/L²) (\[ȧ_i\]× ([𝟙, −\[r\]×] − z_B c) + \[a_i\]× ([0, −\[ṙ\]×] − z_B ċ)).
pub fn angular_velocity_jacobian_dot<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> Matrix3x6<S> {
    let inv_l2 = S::constant(1.0 / (model.link_length * model.link_length));
    let m = link_rate_map(&pk.b_p_i[i], |c| pk.j_c[(i, c)], true);
    let m_dot = link_rate_map(&rk.b_p_i_dot[i], |c| rk.j_c_dot[(i, c)], false);
    (skew(&rk.b_a_i_dot[i]) * m + skew(&pk.b_a_i[i]) * m_dot) * inv_l2
}

/// I_Li(rot)|B (eq. 57, with I_Lyy = I_Lzz) and its time derivative.
pub fn inertia_in_base<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> (Matrix3<S>, Matrix3<S>) {
    let [i_xx, i_yy, i_zz] = [
        model.link_inertia.x,
        model.link_inertia.y,
        model.link_inertia.z,
    ];
    let i_perp = 0.5 * (i_yy + i_zz);
    let c = S::constant((i_xx - i_perp) / (model.link_length * model.link_length));
    let a = &pk.b_a_i[i];
    let a_dot = &rk.b_a_i_dot[i];
    let i_lb = Matrix3::from_diagonal_element(S::constant(i_perp)) + a * a.transpose() * c;
    let i_lb_dot = (a_dot * a.transpose() + a * a_dot.transpose()) * c;
    (i_lb, i_lb_dot)
}

/// Σ_i I_Li(rot)|E (eq. 73) and Σ_i V_Li(rot)|E (eq. 74) over the six links.
pub fn equivalent_platform<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    let t = pk.t();
    let t_dot = rk.t_dot();
    let mut i_e = Matrix6::zeros();
    let mut v_e = Matrix6::zeros();
    for i in 0..6 {
        let j_d = angular_velocity_jacobian(model, pk, i);
        let j_dt = j_d * t;
        let (i_lb, i_lb_dot) = inertia_in_base(model, pk, rk, i);
        // d/dt(I_L|B J_D T) = İ_L|B J_D T + I_L|B (J̇_D T + J_D Ṫ)
        let h_map_dot = i_lb_dot * j_dt
            + i_lb * (angular_velocity_jacobian_dot(model, pk, rk, i) * t + j_d * t_dot);
        let j_dt_tr = j_dt.transpose();
        i_e += j_dt_tr * (i_lb * j_dt);
        v_e += j_dt_tr * h_map_dot;
    }
    GroupMatrices { i_e, v_e }
}
