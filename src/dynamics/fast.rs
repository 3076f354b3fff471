//! The fast path: inverse and forward dynamics without forming the 6×6 matrices of the paper.
//!
//! The generalized-momentum approach gives each body's inertial force as the rate of its
//! momentum, projected onto the platform through the body's Jacobian (eqs. 24, 38, 51, 69). In
//! {B}-frame twist coordinates u = [v; ω] = T ẋ the projections are cheap, and the
//! Euler-system matrices are never needed:
//!
//! J_Cᵀ τ = Σ_bodies J_bodyᵀ (momentum rate − weight) − w,
//!
//! with, for the platform, [m_P (v̇ − g); I_P|B ω̇ + ω × I_P|B ω]; for actuator i the scalar
//! m_A (l̈_i − g_z) along row i of J_C; for link i the force f_Li = m_L (p̈_Li − g) through
//! J_Bi = (1 − k)[𝟙, −\[r_i\]×] + k z_B c_i (k = b_cm/L); and for its rotation the rate of
//! angular momentum Ḣ_Li through J_Di. Two facts make this short:
//! - J_C⁻ᵀ c_iᵀ = e_i, so every term along a row c_i of J_C adds directly to τ_i;
//! - J_Diᵀ Ḣ = [g_i; r_i × g_i] − c_iᵀ g_iz with g_i = Ḣ × a_i / L², and for the axisymmetric link
//!   (I_Lyy = I_Lzz = I_L⊥, required by the model) Ḣ × a_i = I_L⊥ ω̇_Li × a_i exactly, so
//!   g_i = (I_L⊥/L²) (ä_i − a_i (a_i · ä_i)/L²): I_Lxx drops out, as it does in the matrix form.
//!
//! So each leg reduces to one equivalent force at its spherical joint plus a scalar on its actuator,
//! and one solve with J_C gives τ. The accelerations come from differentiating |a_i| = L twice:
//! l̇_i = a_i·ṡ_i / a_iz and l̈_i = (a_i·s̈_i + |ȧ_i|²) / a_iz.
//!
//! The forward dynamics uses the same projections: J_Cᵀ τ + w = M u̇ + b, where b is the force at
//! u̇ = 0 and M the twist-space inertia (M = T⁻ᵀ I_E T⁻¹), assembled per leg in closed form;
//! u̇ comes from a Cholesky solve and ẍ from u̇ = T ẍ + Ṫ ẋ.
//!
//! Both functions agree with the matrix form ([`super::inverse_dynamics`],
//! [`super::forward_dynamics`]) to rounding, run every check of the pose, and do not allocate.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::INERTIA_SINGULARITY_PIVOT_RATIO;
use crate::error::{Error, Result};
use crate::kinematics::{PoseKinematics, check_inputs};
use crate::linalg::{cholesky_solve, skew};
use crate::model::Model;
use crate::scalar::Real;

fn head<S: Real>(v: &Vector6<S>) -> Vector3<S> {
    Vector3::new(v[0], v[1], v[2])
}

fn tail<S: Real>(v: &Vector6<S>) -> Vector3<S> {
    Vector3::new(v[3], v[4], v[5])
}

fn stack<S: Real>(a: &Vector3<S>, b: &Vector3<S>) -> Vector6<S> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Constants of the link terms: k = b_cm/L, 1/L² and β = I_L⊥/L².
struct LinkConstants<S: Real> {
    k: f64,
    inv_l2: S,
    beta: S,
}

impl<S: Real> LinkConstants<S> {
    fn new(model: &Model) -> Self {
        let inv_l2 = 1.0 / (model.link_length * model.link_length);
        LinkConstants {
            k: model.link_com_offset / model.link_length,
            inv_l2: S::constant(inv_l2),
            beta: S::constant(model.link_inertia_perp() * inv_l2),
        }
    }
}

/// The projected forces of every body at twist u and twist rate u̇, gravity included:
/// (f_B, τ_direct) with J_Cᵀ τ = f_B + J_Cᵀ τ_direct for free motion.
fn projected_forces<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    u: &Vector6<S>,
    u_dot: &Vector6<S>,
) -> (Vector6<S>, Vector6<S>) {
    let g = model.gravity.map(S::constant);
    let (v, w) = (head(u), tail(u));
    let (v_dot, w_dot) = (head(u_dot), tail(u_dot));

    // Platform: F = m_P (v̇ − g); M = I ω̇ + ω × I ω, evaluated in {P} where I is diagonal.
    let r = &pk.b_r_p;
    let (w_p, w_dot_p) = (r.tr_mul(&w), r.tr_mul(&w_dot));
    let i_p = model.platform_inertia.map(S::constant);
    let h_p = i_p.component_mul(&w_p);
    let moment = r * (i_p.component_mul(&w_dot_p) + w_p.cross(&h_p));
    let force = (v_dot - g) * S::constant(model.platform_mass);
    let mut f_b = stack(&force, &moment);

    let LinkConstants { k, inv_l2, beta } = LinkConstants::<S>::new(model);
    let (k_s, one_minus_k) = (S::constant(k), S::constant(1.0 - k));
    let m_a = S::constant(model.actuator_mass);
    let m_l = S::constant(model.link_mass);
    let mut tau_direct = Vector6::zeros();
    for i in 0..6 {
        let (ri, a) = (&pk.b_p_i[i], &pk.b_a_i[i]);
        let inv_az = S::one() / a.z;
        // Velocities and accelerations of the leg, from |a_i| = L.
        let r_dot = w.cross(ri);
        let s_dot = v + r_dot;
        let l_dot = a.dot(&s_dot) * inv_az;
        let mut a_dot = s_dot;
        a_dot.z -= l_dot;
        let s_ddot = v_dot + w_dot.cross(ri) + w.cross(&r_dot);
        let l_ddot = (a.dot(&s_ddot) + a_dot.dot(&a_dot)) * inv_az;
        let mut a_ddot = s_ddot;
        a_ddot.z -= l_ddot;
        // Link centre of mass p_L = (1 − k) s + k u: p̈_L = (1 − k) s̈ + k l̈ z_B; f_L = m_L (p̈_L − g).
        let mut p_ddot = s_ddot * one_minus_k;
        p_ddot.z += k_s * l_ddot;
        let f_l = (p_ddot - g) * m_l;
        // Link rotation: g_i = (I_L⊥/L²)(ä − a (a·ä)/L²).
        let q = (a_ddot - a * (a.dot(&a_ddot) * inv_l2)) * beta;
        // Equivalent force at the spherical joint, and the scalars along row i of J_C.
        let f_joint = f_l * one_minus_k + q;
        f_b += stack(&f_joint, &ri.cross(&f_joint));
        tau_direct[i] = m_a * (l_ddot - g.z) + k_s * f_l.z - q.z;
    }
    (f_b, tau_direct)
}

/// u = T ẋ, and the part Ṫ ẋ of u̇ = T ẍ + Ṫ ẋ.
fn twist_and_bias<S: Real>(pk: &PoseKinematics<S>, x_dot: &Vector6<S>) -> (Vector6<S>, Vector3<S>) {
    let e_dot = tail(x_dot);
    let w = pk.j_a * e_dot;
    let j_a_dot = pk.trig.euler_rate_jacobian_dot(x_dot[3], x_dot[4]);
    (stack(&head(x_dot), &w), j_a_dot * e_dot)
}

/// Inverse dynamics on the fast path: τ at (x, ẋ, ẍ) under the external wrench `wrench`
/// ([F; M] on the platform, in {B}, at P), equal to [`super::inverse_dynamics`] without the
/// per-group breakdown. Does not allocate.
pub fn inverse_dynamics_fast<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("velocity", x_dot), ("acceleration", x_ddot)], wrench)?;
    let pk = PoseKinematics::new(model, x)?;
    let (u, bias) = twist_and_bias(&pk, x_dot);
    // u̇ = T ẍ + Ṫ ẋ
    let w_dot = pk.j_a * tail(x_ddot) + bias;
    let u_dot = stack(&head(x_ddot), &w_dot);
    let (mut f_b, tau_direct) = projected_forces(model, &pk, &u, &u_dot);
    if let Some(w) = wrench {
        f_b -= w;
    }
    Ok(pk.actuator_forces_from_wrench(&f_b) + tau_direct)
}

/// M = T⁻ᵀ I_E T⁻¹, the inertia in twist coordinates: J_Cᵀ τ + w = M u̇ + b. Per leg, with
/// A_i = [𝟙, −\[r_i\]×], P⊥ = 𝟙 − a_i a_iᵀ/L² and β = I_L⊥/L²:
/// m_A c cᵀ + m_L J_Bᵀ J_B + β (A − z cᵀ)ᵀ P⊥ (A − z cᵀ)
/// = Aᵀ Q A + Aᵀ q cᵀ + c qᵀ A + γ c cᵀ, where Q = m_L (1 − k)² 𝟙 + β P⊥,
/// q = m_L k (1 − k) z_B − β P⊥ z_B and γ = m_A + m_L k² + β z_Bᵀ P⊥ z_B.
pub fn twist_space_inertia<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix6<S> {
    let mut m = Matrix6::zeros();
    let m_p = S::constant(model.platform_mass);
    for d in 0..3 {
        m[(d, d)] = m_p;
    }
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&super::platform::rotational_inertia(model, pk));

    let LinkConstants { k, inv_l2, beta } = LinkConstants::<S>::new(model);
    let m_l = model.link_mass;
    let q_diag = S::constant(m_l * (1.0 - k) * (1.0 - k));
    let q_z = S::constant(m_l * k * (1.0 - k));
    let gamma0 = S::constant(model.actuator_mass + m_l * k * k);
    for i in 0..6 {
        let (ri, a) = (&pk.b_p_i[i], &pk.b_a_i[i]);
        let c = pk.j_c.row(i).transpose();
        // β P⊥ = β (𝟙 − a aᵀ/L²)
        let bp = (Matrix3::identity() - a * a.transpose() * inv_l2) * beta;
        let q_mat = bp + Matrix3::from_diagonal_element(q_diag);
        let mut q = -bp.column(2).into_owned();
        q.z += q_z;
        let gamma = gamma0 + bp[(2, 2)];
        // Aᵀ Q A = [[Q, −Q[r]×], [[r]×Q, −[r]×Q[r]×]]
        let rx = skew(ri);
        let q_rx = q_mat * rx;
        let mut block = Matrix6::zeros();
        block.fixed_view_mut::<3, 3>(0, 0).copy_from(&q_mat);
        block.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-q_rx));
        block.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-q_rx.transpose()));
        block.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-(rx * q_rx)));
        // Aᵀ q = [q; r × q]
        let aq = stack(&q, &ri.cross(&q));
        let cross_terms = aq * c.transpose();
        m += block + cross_terms + cross_terms.transpose() + c * c.transpose() * gamma;
    }
    m
}

/// Forward dynamics on the fast path: ẍ at (x, ẋ) under actuator forces τ and the external
/// wrench, equal to [`super::forward_dynamics`]. Does not allocate.
pub fn forward_dynamics_fast<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("velocity", x_dot), ("actuator forces", tau)], wrench)?;
    let pk = PoseKinematics::new(model, x)?;
    let (u, bias) = twist_and_bias(&pk, x_dot);
    // b: the projected forces at u̇ = 0 (velocity products and gravity).
    let (f0, tau0) = projected_forces(model, &pk, &u, &Vector6::zeros());
    let mut rhs = pk.j_c.tr_mul(&(tau - tau0)) - f0;
    if let Some(w) = wrench {
        rhs += w;
    }
    let m = twist_space_inertia(model, &pk);
    let u_dot = cholesky_solve(&m, &rhs, INERTIA_SINGULARITY_PIVOT_RATIO)
        .map_err(|pivot_ratio| Error::SingularInertia { pivot_ratio })?;
    // ẍ: v̇ as is; ë = J_A⁻¹ (ω̇ − J̇_A ė).
    let e_ddot = pk.trig.euler_rates(&(tail(&u_dot) - bias));
    Ok(stack(&head(&u_dot), &e_ddot))
}
