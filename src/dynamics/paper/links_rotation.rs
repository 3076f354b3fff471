//! Rotation of the fixed-length links (section 3.3, eqs. 56–74).
//!
//! The link's angular velocity is eq. 64, ᴮω_Li = a_i × (v + ω × ᴮR_P p_i − l̇_i d_i) / L_i², the one
//! with no component along the link (the paper's model of the universal joint), so
//! ᴮω_Li = J_Di [v; ω] (eq. 65) with (eq. 66, derived from eq. 64)
//! J_Di = (1/L_i²) \[a_i\]× ([𝟙, −\[ᴮR_P p_i\]×] − d_i (row i of J_C)) (d_i = z_B in the paper).
//! The inertia in {B} is eq. 57, ᴮR_Li diag(I_Lxx, I_Lyy, I_Lzz) ᴮR_Liᵀ with the frame of eqs. 58–61.
//! pardyn requires I_Lyy = I_Lzz = I_L⊥, and then eq. 57 is exactly
//! I_Li(rot)|B = I_L⊥ 𝟙 + (I_Lxx − I_L⊥) x_Li x_Liᵀ, x_Li = a_i / L,
//! which needs no y_Li (eq. 60 is undefined for a vertical link) and gives the exact derivative
//! d/dt I_Li(rot)|B = (I_Lxx − I_L⊥)/L² (ȧ_i a_iᵀ + a_i ȧ_iᵀ).
//! Each link's equivalent virtual platform is I_Li(rot)|E = Tᵀ J_Diᵀ I_Li(rot)|B J_Di T (eq. 73) and
//! V_Li(rot)|E = Tᵀ J_Diᵀ d/dt(I_Li(rot)|B J_Di T) (eq. 74).
//!
//! With `leg_spin = "exact"` the universal joint on the slider makes the link spin about its axis
//! as well ([`crate::legs::spin`]): ω_Li = (eq. 64) + σ_i x_Li with σ_i = Σ_n·ȧ_i/L, Σ_n =
//! (p/D)(y_i × x_Li), p = x_Li·y_i, D = 1 − p² (the slider does not turn). The generalized
//! momentum approach then holds as it stands with J_Di replaced by
//! J_Di + x_Li (Σ_nᵀ/L) ([𝟙, −\[r\]×] − d c), and its rate by the rate of that; with I_Lxx = 0 the
//! added column changes nothing (I_Li(rot)|B x_Li = I_Lxx x_Li).

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3};

use super::{GroupMatrices, PaperModel};
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::linalg::skew;
use crate::scalar::Real;

/// [𝟙, −\[r\]×] − d c: the map from [v; ω] to ȧ_i (with r = ᴮR_P p_i, d the rail and c = row i of
/// J_C, or their rates for its derivative, where the leading 𝟙 becomes 0).
fn link_rate_map<S: Real>(
    r: &Vector3<S>,
    d: &Vector3<f64>,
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
        let c = c(col);
        for row in 0..3 {
            m[(row, col)] -= S::constant(d[row]) * c;
        }
    }
    m
}

/// J_Di (eq. 66): ᴮω_Li = J_Di [ᴮv_P; ᴮω_P]; with the exact spin, J_Di + x_Li (Σ_nᵀ/L) M_i.
pub fn angular_velocity_jacobian<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, i: usize) -> Matrix3x6<S> {
    let leg = &pm.legs[i];
    let inv_l2 = S::constant(leg.link.inv_l2);
    let m = link_rate_map(&pk.b_p_i[i], &leg.rail, |c| pk.j_c[(i, c)], true);
    let mut j = skew(&pk.legs[i].a) * m * inv_l2;
    if let Some(y) = &leg.joint_axis {
        let (n, sigma_n) = spin_terms(pk.legs[i].a, y.map(S::constant), leg.link.length);
        j += n * (sigma_n.transpose() * m);
    }
    j
}

/// x_Li and Σ_n/L of the spin: σ_i = (Σ_nᵀ/L) ȧ_i.
fn spin_terms<S: Real>(a: Vector3<S>, y: Vector3<S>, length: f64) -> (Vector3<S>, Vector3<S>) {
    let inv_l = S::constant(1.0 / length);
    (
        a * inv_l,
        crate::legs::spin::jacobian(&a, inv_l, &y, crate::legs::spin::Bend::of(&a, inv_l, &y), None).a,
    )
}

/// J̇_Di = (1/L²) (\[ȧ_i\]× ([𝟙, −\[r\]×] − z_B c) + \[a_i\]× ([0, −\[ṙ\]×] − z_B ċ)); with the exact
/// spin, plus ẋ_Li (Σ_nᵀ/L) M_i + x_Li (Σ̇_nᵀ/L) M_i + x_Li (Σ_nᵀ/L) Ṁ_i, where
/// Σ̇_n = (ṗ (1 + p²)/D²) (y × x) + (p/D) (y × ẋ) and ṗ = ẋ·y.
pub fn angular_velocity_jacobian_dot<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> Matrix3x6<S> {
    let leg = &pm.legs[i];
    let inv_l2 = S::constant(leg.link.inv_l2);
    let d = &leg.rail;
    let m = link_rate_map(&pk.b_p_i[i], d, |c| pk.j_c[(i, c)], true);
    let m_dot = link_rate_map(&rk.b_p_i_dot[i], d, |c| rk.j_c_dot[(i, c)], false);
    let mut j_dot = (skew(&rk.b_a_i_dot[i]) * m + skew(&pk.legs[i].a) * m_dot) * inv_l2;
    if let Some(y) = &leg.joint_axis {
        let y = y.map(S::constant);
        let inv_l = S::constant(1.0 / leg.link.length);
        let (n, sigma_n) = spin_terms(pk.legs[i].a, y, leg.link.length);
        let n_dot = rk.b_a_i_dot[i] * inv_l;
        let p = n.dot(&y);
        let inv_d = S::one() / (S::one() - p * p);
        let p_dot = n_dot.dot(&y);
        let sigma_n_dot = (y.cross(&n) * (p_dot * (S::one() + p * p) * inv_d * inv_d)
            + y.cross(&n_dot) * (p * inv_d))
            * inv_l;
        j_dot += n_dot * (sigma_n.transpose() * m)
            + n * (sigma_n_dot.transpose() * m)
            + n * (sigma_n.transpose() * m_dot);
    }
    j_dot
}

/// (I_Lxx − I_L⊥) / L_i², the coefficient of a_i a_iᵀ in I_Li(rot)|B.
fn axial_coefficient<S: Real>(pm: &PaperModel, i: usize) -> S {
    let link = &pm.legs[i].link;
    S::constant((link.inertia_axial - link.inertia_perp) * link.inv_l2)
}

/// I_Li(rot)|B = I_L⊥ 𝟙 + (I_Lxx − I_L⊥)/L² a_i a_iᵀ (eq. 57 with I_Lyy = I_Lzz).
pub fn inertia_in_base<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, i: usize) -> Matrix3<S> {
    let a = &pk.legs[i].a;
    Matrix3::from_diagonal_element(S::constant(pm.legs[i].link.inertia_perp))
        + a * a.transpose() * axial_coefficient::<S>(pm, i)
}

/// d/dt I_Li(rot)|B = (I_Lxx − I_L⊥)/L² (ȧ_i a_iᵀ + a_i ȧ_iᵀ).
pub fn inertia_in_base_dot<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> Matrix3<S> {
    let a = &pk.legs[i].a;
    let a_dot = &rk.b_a_i_dot[i];
    (a_dot * a.transpose() + a * a_dot.transpose()) * axial_coefficient::<S>(pm, i)
}

/// I_Li(rot)|E = Tᵀ J_Diᵀ I_Li(rot)|B J_Di T (eq. 73), for link i.
pub fn link_inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, i: usize) -> Matrix6<S> {
    let j_dt = angular_velocity_jacobian(pm, pk, i) * pk.t();
    j_dt.transpose() * (inertia_in_base(pm, pk, i) * j_dt)
}

/// V_Li(rot)|E = Tᵀ J_Diᵀ d/dt(I_Li(rot)|B J_Di T) (eq. 74), for link i, with
/// d/dt(I_L|B J_D T) = İ_L|B J_D T + I_L|B (J̇_D T + J_D Ṫ).
pub fn link_coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    i: usize,
) -> Matrix6<S> {
    let t = pk.t();
    let j_d = angular_velocity_jacobian(pm, pk, i);
    let j_dt = j_d * t;
    let j_dt_dot = angular_velocity_jacobian_dot(pm, pk, rk, i) * t + j_d * rk.t_dot();
    let h_map_dot = inertia_in_base_dot(pm, pk, rk, i) * j_dt + inertia_in_base(pm, pk, i) * j_dt_dot;
    j_dt.transpose() * h_map_dot
}

/// Σ_i I_Li(rot)|E over the six links (eq. 73).
pub fn inertia_matrix<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> Matrix6<S> {
    (0..6).fold(Matrix6::zeros(), |acc, i| acc + link_inertia_matrix(pm, pk, i))
}

/// Σ_i V_Li(rot)|E over the six links (eq. 74).
pub fn coriolis_matrix<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> Matrix6<S> {
    (0..6).fold(Matrix6::zeros(), |acc, i| acc + link_coriolis_matrix(pm, pk, rk, i))
}

/// Σ_i I_Li(rot)|E (eq. 73) and Σ_i V_Li(rot)|E (eq. 74) over the six links.
pub fn equivalent_platform<S: Real>(
    pm: &PaperModel,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(pm, pk), v_e: coriolis_matrix(pm, pk, rk) }
}
