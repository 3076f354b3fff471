//! The fast path: inverse and forward dynamics of every leg type without forming the 6×6
//! matrices of the paper, written once over the [`Leg`] trait.
//!
//! The generalized-momentum approach gives each body's inertial force as the rate of its
//! momentum, projected onto the platform through the body's Jacobian (eqs. 24, 38, 51, 69). In
//! {B}-frame twist coordinates u = [v; ω] = T ẋ the projections are cheap, and the
//! Euler-system matrices are never needed:
//!
//! J_Cᵀ τ = f_platform + Σ_legs (A_iᵀ f_i + c_iᵀ τ_i^direct) − w,  A_i = [𝟙, −\[r_i\]×],
//!
//! where f_platform is the platform's momentum rate less its weight ([`crate::platform`]), and
//! each leg reduces its bodies' momentum rates less their weights to a force f_i at its spherical
//! joint and a scalar τ_i^direct along row c_i of J_C ([`Leg::forces`]). Since J_C⁻ᵀ c_iᵀ = e_i,
//! every direct term adds to τ_i, and one solve with J_C gives τ.
//!
//! The forward dynamics uses the same projections: J_Cᵀ τ + w = M u̇ + b, where b is the load at
//! u̇ = 0 and M the twist-space inertia (M = T⁻ᵀ I_E T⁻¹): the platform's, plus per leg
//! G_iᵀ N_i G_i with G_i = [A_i; c_iᵀ] the map u ↦ (ṡ_i, q̇_i) and N_i the leg's kinetic energy in
//! those rates ([`Leg::inertia`], with a drive's reflected rotor inertia on q̇_i). u̇ comes from a Cholesky solve and ẍ from u̇ = T ẍ + Ṫ ẋ.
//!
//! Both agree with the paper's matrix form (the std crate's `pardyn::dynamics::paper`, 6-PUS) and with the
//! Lagrange formulation (`pardyn::lagrange`, every type) to rounding, run every check of the pose, and do
//! not allocate.

use nalgebra::{Matrix6, Vector3, Vector6};

use super::INERTIA_SINGULARITY_PIVOT_RATIO;
use crate::error::{Error, Result};
use crate::kinematics::{PoseKinematics, check_inputs, finite_result, overflow_of};
use crate::legs::{BodyForce, Leg, LegInertia, LegMotion};
use crate::linalg::cholesky_solve;
use crate::model::Model;
use crate::scalar::Real;
use crate::with_legs;

/// The linear part v of a twist (or the first three of six).
pub fn head<S: Real>(v: &Vector6<S>) -> Vector3<S> {
    Vector3::new(v[0], v[1], v[2])
}

/// The angular part ω of a twist (or the last three of six).
pub fn tail<S: Real>(v: &Vector6<S>) -> Vector3<S> {
    Vector3::new(v[3], v[4], v[5])
}

/// [a; b].
pub fn stack<S: Real>(a: &Vector3<S>, b: &Vector3<S>) -> Vector6<S> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Each leg's motion at twist u and twist rate u̇: `sink(leg index, leg, motion, s̈_i)` with the
/// leg's q̇_i, q̈_i, ȧ_i, ä_i and its platform joint's acceleration.
#[inline(always)]
pub fn leg_motions<S: Real, L: Leg>(
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
    u: &Vector6<S>,
    u_dot: &Vector6<S>,
    mut sink: impl FnMut(usize, &L, &LegMotion<S>, &Vector3<S>),
) {
    let (v, w) = (head(u), tail(u));
    let (v_dot, w_dot) = (head(u_dot), tail(u_dot));
    for (i, leg) in legs.iter().enumerate() {
        let r = &pk.b_p_i[i];
        let r_dot = w.cross(r);
        let s_dot = v + r_dot;
        let s_ddot = v_dot + w_dot.cross(r) + w.cross(&r_dot);
        let m = leg.motion(&pk.legs[i], &s_dot, &s_ddot);
        sink(i, leg, &m, &s_ddot);
    }
}

/// Each leg's body loads at twist u and twist rate u̇ under gravity g: `sink(leg, group, load,
/// motion)` for every leg and body group, with the leg's motion (q̇_i, q̈_i, …).
#[inline(always)]
pub fn leg_loads<S: Real, L: Leg>(
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
    u: &Vector6<S>,
    u_dot: &Vector6<S>,
    g: &Vector3<S>,
    mut sink: impl FnMut(usize, usize, &BodyForce<S>, &LegMotion<S>),
) {
    leg_motions(legs, pk, u, u_dot, |i, leg, m, s_ddot| {
        for (k, load) in leg.forces(&pk.legs[i], m, s_ddot, g).iter().enumerate().take(L::GROUPS.len()) {
            sink(i, k, load, m);
        }
    });
}

/// The load of every body at (u, u̇), gravity included: (f_B, τ_direct) with
/// J_Cᵀ τ = f_B + J_Cᵀ τ_direct for free motion; τ_direct includes the actuators' friction
/// ([`crate::friction`]), which depends on q̇ alone, and the drives' rotors J_r q̈
/// ([`crate::drive`]).
#[inline(always)]
fn projected_forces<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
    u: &Vector6<S>,
    u_dot: &Vector6<S>,
    mut on_motion: impl FnMut(usize, &LegMotion<S>),
) -> (Vector6<S>, Vector6<S>) {
    let g = model.gravity().map(S::constant);
    let mut f_b = model.platform().forces(&pk.b_r_p, &tail(u), &head(u_dot), &tail(u_dot), &g);
    let mut f_joint = [Vector3::zeros(); 6];
    let mut tau_direct = Vector6::zeros();
    let (friction, drive) = (model.friction(), model.drive());
    leg_loads(legs, pk, u, u_dot, &g, |i, k, load, m| {
        if k == 0 {
            on_motion(i, m);
            if let Some(f) = friction {
                tau_direct[i] += f.force(i, m.q_dot);
            }
            if let Some(d) = drive {
                tau_direct[i] += m.q_ddot * S::constant(d.reflected_inertia(i));
            }
        }
        f_joint[i] += load.f;
        tau_direct[i] += load.tau;
    });
    for (f, r) in f_joint.iter().zip(&pk.b_p_i) {
        f_b += stack(f, &r.cross(f));
    }
    (f_b, tau_direct)
}

/// u = T ẋ, and the part Ṫ ẋ of u̇ = T ẍ + Ṫ ẋ.
#[inline(always)]
pub fn twist_and_bias<S: Real>(pk: &PoseKinematics<S>, x_dot: &Vector6<S>) -> (Vector6<S>, Vector3<S>) {
    (pk.twist(x_dot), pk.trig.angular_velocity_bias(&tail(x_dot)))
}

/// u̇ = T ẍ + Ṫ ẋ.
#[inline(always)]
pub fn twist_rate<S: Real>(pk: &PoseKinematics<S>, bias: &Vector3<S>, x_ddot: &Vector6<S>) -> Vector6<S> {
    stack(&head(x_ddot), &(pk.trig.angular_velocity(&tail(x_ddot)) + bias))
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
    with_legs!(&model.mechanism().legs, legs => inverse_dynamics_of(model, legs, x, x_dot, x_ddot, wrench))
}

/// [`inverse_dynamics_fast`] for six legs of one type: the monomorphic core.
#[inline]
pub fn inverse_dynamics_of<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    inverse_dynamics_core(model, legs, x, x_dot, x_ddot, wrench, f64::INFINITY, |_, _, _| {})
}

/// The actuators' motion at a state: q, q̇, q̈ (m, m/s, m/s²; rad, rad/s, rad/s² for 6-RUS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorMotion<S: Real> {
    /// Actuator coordinates q_i.
    pub q: Vector6<S>,
    /// Their rates q̇_i.
    pub q_dot: Vector6<S>,
    /// Their accelerations q̈_i.
    pub q_ddot: Vector6<S>,
}

/// [`inverse_dynamics_fast`] that also gives the actuators' motion, which the fast path computes
/// on its way (each leg's q̇_i and q̈_i from its motion, eq. 21), and refuses a pose whose
/// conditioning index exceeds `max_condition` ([`PoseKinematics::check_condition`];
/// `f64::INFINITY` for none): the row commands' call.
pub fn inverse_dynamics_with_motion<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    max_condition: f64,
) -> Result<(Vector6<S>, ActuatorMotion<S>)> {
    let mut motion =
        ActuatorMotion { q: Vector6::zeros(), q_dot: Vector6::zeros(), q_ddot: Vector6::zeros() };
    let tau = with_legs!(&model.mechanism().legs, legs => inverse_dynamics_core(
        model, legs, x, x_dot, x_ddot, wrench, max_condition,
        |i, pk: &PoseKinematics<S>, m: &LegMotion<S>| {
            motion.q[i] = pk.l[i];
            motion.q_dot[i] = m.q_dot;
            motion.q_ddot[i] = m.q_ddot;
        }
    ))?;
    Ok((tau, motion))
}

/// The fast inverse dynamics, telling `on_motion(leg, pose, motion)` each leg's motion.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the state, the wrench, the bound and the sink, each once
fn inverse_dynamics_core<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    max_condition: f64,
    on_motion: impl FnMut(usize, &PoseKinematics<S>, &LegMotion<S>),
) -> Result<Vector6<S>> {
    check_inputs(&[("velocity", x_dot), ("acceleration", x_ddot)], wrench)?;
    let mut pk = PoseKinematics::zeroed();
    pk.set_of_legs(model.mechanism(), legs, x, true)?;
    pk.check_condition(max_condition)?;
    inverse_dynamics_of_pose(model, legs, &pk, x_dot, x_ddot, wrench, on_motion)
}

/// [`inverse_dynamics_fast`] at the pose whose kinematics `pk` the caller has already formed
/// (the control loop's forward kinematics leaves them): the pose stage is not formed again. `pk`
/// must be [`PoseKinematics::new`]'s for `model` at `pk.x` (every check passed); the rates are
/// checked here as there.
pub fn inverse_dynamics_at<S: Real>(
    model: &Model,
    pk: &PoseKinematics<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("velocity", x_dot), ("acceleration", x_ddot)], wrench)?;
    with_legs!(&model.mechanism().legs, legs => inverse_dynamics_of_pose(model, legs, pk, x_dot, x_ddot, wrench, |_, _, _| {}))
}

/// The fast inverse dynamics once the pose stage is formed (the rates checked), telling
/// `on_motion(leg, pose, motion)` each leg's motion.
#[inline(always)]
fn inverse_dynamics_of_pose<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    mut on_motion: impl FnMut(usize, &PoseKinematics<S>, &LegMotion<S>),
) -> Result<Vector6<S>> {
    let (u, bias) = twist_and_bias(pk, x_dot);
    let u_dot = twist_rate(pk, &bias, x_ddot);
    let (mut f_b, tau_direct) = projected_forces(model, legs, pk, &u, &u_dot, |i, lm| on_motion(i, pk, lm));
    if let Some(w) = wrench {
        f_b -= w;
    }
    let tau = pk.actuator_forces_from_wrench(&f_b) + tau_direct;
    if !finite_result(&tau) {
        return Err(overflow_of(
            "tau",
            &tau,
            &[("pose", &pk.x), ("velocity", x_dot), ("acceleration", x_ddot)],
        ));
    }
    Ok(tau)
}

/// M = T⁻ᵀ I_E T⁻¹, the inertia in twist coordinates: J_Cᵀ τ + w = M u̇ + b. Per leg, with
/// A_i = [𝟙, −\[r_i\]×] and the leg's quadratic form N_i = [[ss, sq], [sqᵀ, qq]] in (ṡ_i, q̇_i):
/// A_iᵀ ss A_i + A_iᵀ sq c_iᵀ + c_i sqᵀ A_i + qq c_i c_iᵀ, with the drive's reflected rotor
/// inertia J_r,i in qq (formed leg by leg as A_iᵀ N′ A_i, below).
pub fn twist_space_inertia<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Matrix6<S> {
    with_legs!(&model.mechanism().legs, legs => twist_space_inertia_of(model, legs, pk))
}

/// [`twist_space_inertia`] for six legs of one type.
#[inline]
pub fn twist_space_inertia_of<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
) -> Matrix6<S> {
    let mut m = Matrix6::zeros();
    twist_space_inertia_lower(model, legs, pk, &mut m);
    for c in 1..6 {
        for r in 0..c {
            m[(r, c)] = m[(c, r)];
        }
    }
    m
}

/// The lower triangle (diagonal included) of [`twist_space_inertia`] into `m`, whose upper
/// triangle is left as it is: all that the Cholesky solve reads.
#[inline(always)]
fn twist_space_inertia_lower<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    pk: &PoseKinematics<S>,
    m: &mut Matrix6<S>,
) {
    *m = model.platform().twist_inertia(pk);
    let drive = model.drive();
    for (i, leg) in legs.iter().enumerate() {
        let mut n = leg.inertia(&pk.legs[i]);
        if let Some(d) = drive {
            n.qq += S::constant(d.reflected_inertia(i));
        }
        add_leg_inertia(m, &n, &pk.b_p_i[i], &pk.legs[i].w);
    }
}

/// Adds a leg's share G_iᵀ N_i G_i to the lower triangle of `m`, G_i = [A_i; c_iᵀ]. Since
/// q̇_i = w_i·ṡ_i and c_i = A_iᵀ w_i, the leg's kinetic energy is a form in ṡ_i alone,
/// N′ = ss + sq w_iᵀ + w_i sqᵀ + qq w_i w_iᵀ = ss + e w_iᵀ + w_i eᵀ with e = sq + ½ qq w_i, and the
/// share is A_iᵀ N′ A_i = [[N′, Pᵀ], [P, Q]] with P = \[r\]× N′ and Q = −\[r\]× N′ \[r\]× = \[r\]× Pᵀ
/// (N′ is symmetric): column j of P is r × N′_j, column j of Q is r × (row j of P).
///
/// Only the entries on and below the diagonal are formed: about 105 operations per leg (the
/// 4 × 4 form through G_i takes about 180).
#[inline(always)]
fn add_leg_inertia<S: Real>(m: &mut Matrix6<S>, n: &LegInertia<S>, r: &Vector3<S>, w: &Vector3<S>) {
    let e = n.sq + w * (n.qq * S::constant(0.5));
    let mut n_s = n.ss;
    for col in 0..3 {
        for row in col..3 {
            n_s[(row, col)] += e[row] * w[col] + w[row] * e[col];
        }
    }
    for col in 0..3 {
        for row in 0..col {
            n_s[(row, col)] = n_s[(col, row)];
        }
    }
    let p: [Vector3<S>; 3] = core::array::from_fn(|j| r.cross(&n_s.column(j).into_owned()));
    let q: [Vector3<S>; 3] = core::array::from_fn(|j| r.cross(&Vector3::new(p[0][j], p[1][j], p[2][j])));
    for col in 0..3 {
        for row in col..3 {
            m[(row, col)] += n_s[(row, col)];
            m[(row + 3, col + 3)] += q[col][row];
        }
        for row in 0..3 {
            m[(row + 3, col)] += p[col][row];
        }
    }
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
    forward_dynamics_checked(model, x, x_dot, tau, wrench, f64::INFINITY)
}

/// [`forward_dynamics_fast`] that refuses a pose whose conditioning index exceeds
/// `max_condition` ([`PoseKinematics::check_condition`]): the row command's call.
pub fn forward_dynamics_checked<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    max_condition: f64,
) -> Result<Vector6<S>> {
    with_legs!(&model.mechanism().legs, legs => forward_dynamics_bounded(model, legs, x, x_dot, tau, wrench, max_condition))
}

/// [`forward_dynamics_fast`] for six legs of one type: the monomorphic core.
#[inline]
pub fn forward_dynamics_of<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    forward_dynamics_bounded(model, legs, x, x_dot, tau, wrench, f64::INFINITY)
}

#[inline(always)]
fn forward_dynamics_bounded<S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    max_condition: f64,
) -> Result<Vector6<S>> {
    check_inputs(&[("velocity", x_dot), ("actuator forces", tau)], wrench)?;
    let mut pk = PoseKinematics::zeroed();
    pk.set_of_legs(model.mechanism(), legs, x, true)?;
    pk.check_condition(max_condition)?;
    let (u, bias) = twist_and_bias(&pk, x_dot);
    // b: the projected forces at u̇ = 0 (velocity products and gravity).
    let (f0, tau0) = projected_forces(model, legs, &pk, &u, &Vector6::zeros(), |_, _| {});
    let mut rhs = pk.j_c.tr_mul(&(tau - tau0)) - f0;
    if let Some(w) = wrench {
        rhs += w;
    }
    let mut m = Matrix6::zeros();
    twist_space_inertia_lower(model, legs, &pk, &mut m);
    let u_dot = cholesky_solve(&m, &rhs, INERTIA_SINGULARITY_PIVOT_RATIO)
        .map_err(|pivot_ratio| Error::SingularInertia { pivot_ratio })?;
    // ẍ: v̇ as is; ë = J_A⁻¹ (ω̇ − J̇_A ė).
    let e_ddot = pk.trig.euler_rates(&(tail(&u_dot) - bias));
    let x_ddot = stack(&head(&u_dot), &e_ddot);
    if !finite_result(&x_ddot) {
        return Err(overflow_of(
            "acceleration",
            &x_ddot,
            &[("pose", x), ("velocity", x_dot), ("actuator forces", tau)],
        ));
    }
    Ok(x_ddot)
}
