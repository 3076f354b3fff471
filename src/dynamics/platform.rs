//! The mobile platform (section 3.1, eqs. 13–33).
//!
//! Its generalized momentum in {B} is q_P = I_P|B · T · ẋ (eq. 22) with
//! I_P|B = diag(m_P 𝟙, ᴮR_P I_P|P ᴮR_Pᵀ) (eqs. 14, 17, 19). In the Euler system its equivalent
//! virtual platform is I_P|E = Tᵀ I_P|B T (eq. 32) and V_P|E = Tᵀ d/dt(I_P|B T) (eq. 33).

use nalgebra::{Matrix3, Matrix6};

use super::GroupMatrices;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::linalg::skew;
use crate::model::Model;
use crate::scalar::Real;

/// I_P(rot)|B = ᴮR_P · I_P(rot)|P · ᴮR_Pᵀ (eq. 17).
pub fn rotational_inertia<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix3<S> {
    let d = model.platform_inertia.map(S::constant);
    let r = &pk.b_r_p;
    Matrix3::from_fn(|i, j| {
        let mut s = S::zero();
        for k in 0..3 {
            s += r[(i, k)] * d[k] * r[(j, k)];
        }
        s
    })
}

/// I_P|B = diag(m_P 𝟙, I_P(rot)|B) (eq. 19).
pub fn inertia_in_base<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix6<S> {
    let mut i_pb = Matrix6::zeros();
    let m = S::constant(model.platform_mass);
    for k in 0..3 {
        i_pb[(k, k)] = m;
    }
    i_pb.fixed_view_mut::<3, 3>(3, 3).copy_from(&rotational_inertia(model, pk));
    i_pb
}

/// d/dt I_P|B = diag(0, \[ω\]× I_P(rot)|B − I_P(rot)|B \[ω\]×).
pub fn inertia_in_base_dot<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> Matrix6<S> {
    let i_rot = rotational_inertia(model, pk);
    let w = skew(&rk.b_w_p);
    let mut i_pb_dot = Matrix6::zeros();
    i_pb_dot.fixed_view_mut::<3, 3>(3, 3).copy_from(&(w * i_rot - i_rot * w));
    i_pb_dot
}

/// I_P|E = Tᵀ · I_P|B · T (eq. 32).
pub fn inertia_matrix<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix6<S> {
    let t = pk.t();
    t.transpose() * inertia_in_base(model, pk) * t
}

/// V_P|E = Tᵀ · d/dt(I_P|B · T) = Tᵀ · (İ_P|B T + I_P|B Ṫ) (eq. 33).
pub fn coriolis_matrix<S: Real>(model: &Model, pk: &PoseKinematics<S>, rk: &RateKinematics<S>) -> Matrix6<S> {
    let t = pk.t();
    let i_pb = inertia_in_base(model, pk);
    let i_pb_dot = inertia_in_base_dot(model, pk, rk);
    t.transpose() * (i_pb_dot * t + i_pb * rk.t_dot())
}

/// I_P|E (eq. 32) and V_P|E (eq. 33).
pub fn equivalent_platform<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
) -> GroupMatrices<S> {
    GroupMatrices { i_e: inertia_matrix(model, pk), v_e: coriolis_matrix(model, pk, rk) }
}
