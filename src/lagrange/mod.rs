//! An independent formulation of the same dynamics: Lagrange's equations from the energies, for
//! every leg type.
//!
//! Nothing here uses the Jacobians or the momentum rates of the generalized-momentum model (J_C,
//! J_E, J_Bi, J_Di, T, the legs' rates, forces and inertias). The energies are written from body
//! *positions* only: the platform pose (eq. 4), the joint positions of each leg from its
//! position-level inverse kinematics ([`Leg::pose`]: q_i, u_i, a_i), and each body's centre of mass
//! and axis from those. Every velocity is the exact time derivative of a position, obtained by
//! evaluating the positions on a dual number x + ε ẋ. The Euler–Lagrange equations
//!
//! f = d/dt(∂ℒ/∂ẋ) − ∂ℒ/∂x = (∂²ℒ/∂ẋ²) ẍ + (∂²ℒ/∂ẋ∂x) ẋ − ∂ℒ/∂x,  ℒ = K − U,
//!
//! are then evaluated with second-order dual numbers (the gradient and Hessian of ℒ in the 12
//! variables [x; ẋ]), and ∂²ℒ/∂ẋ² is the inertia matrix I_E.
//!
//! A drive's rotor ([`crate::drive`]) turns at ω_m = r_i q̇_i and adds ½ J_m ω_m².
//!
//! Leg bodies turn as the model says (`leg_spin`):
//! - without spin about their axes (the paper's eq. 64): the link's ω = a × ȧ / L², a 6-UPS leg's
//!   ω = n × ṅ, with the inertia in {B} written in the body frame of eqs. 58–61 (x along the
//!   axis, y horizontal), not with the axisymmetric closed form of the momentum model;
//! - with `leg_spin = "exact"`, as the universal joint holds them: the body frame is the joint's,
//!   (n, z_b × n, z_b) with z_b = (n × y)/|n × y| the joint's second axis, from the leg direction n
//!   and the joint's first axis y at the configuration (fixed in {B} on a base or a slider; on a
//!   6-RUS crank, the home axis turned about the motor axis by q − q_home); ω is read from the
//!   frame's time derivative, \[ω\]× = Ṙ Rᵀ, so nothing of the momentum model's spin formula
//!   ([`crate::legs::spin`]) is used.

pub mod koditschek;

use nalgebra::{Const, Matrix3, Matrix6, SVector, Vector3, Vector6};
use num_dual::{Dual, Dual2Vec, DualNum, hessian};

use crate::error::Result;
use crate::kinematics::orientation::rotation;
use crate::legs::{Leg, Legs};
use crate::model::Model;
use crate::scalar::Real;

/// Kinetic and potential energy of all moving bodies, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energies<S> {
    /// K: kinetic energy.
    pub kinetic: S,
    /// U: potential energy, zero with every body at the base origin's height.
    pub potential: S,
}

/// Vee of a skew-symmetric matrix: the ω of \[ω\]×.
fn vee<S: Real>(w: &Matrix3<S>) -> Vector3<S> {
    let h = S::constant(0.5);
    Vector3::new((w[(2, 1)] - w[(1, 2)]) * h, (w[(0, 2)] - w[(2, 0)]) * h, (w[(1, 0)] - w[(0, 1)]) * h)
}

/// The energies of a body part: ½ m |ṗ|² − m g·p for a point p on a dual number.
fn point_mass<S: Real + DualNum<Primitive = f64>>(p: &Vector3<Dual<S>>, m: f64, g: &Vector3<f64>) -> (S, S) {
    let v = p.map(|e| e.eps);
    let half = S::constant(0.5);
    (half * S::constant(m) * v.dot(&v), -(p.map(|e| e.re)).dot(&g.map(S::constant)) * S::constant(m))
}

/// ½ Σ I_k (e_k·ω)² over the body frame of eqs. 58–61 (x along `axis`, y horizontal, z = x × y),
/// with ω = x × ẋ (no spin about the axis).
fn axial_body_rotation<S: Real + DualNum<Primitive = f64>>(axis: &Vector3<Dual<S>>, moments: [f64; 3]) -> S {
    let x = axis.map(|e| e.re);
    let len = Real::sqrt(x.dot(&x));
    let x = x / len;
    let x_dot = axis.map(|e| e.eps) / len;
    let x_dot = x_dot - x * x.dot(&x_dot);
    let omega = x.cross(&x_dot);
    let horizontal = Real::sqrt(x.x * x.x + x.y * x.y);
    let y = Vector3::new(-x.y / horizontal, x.x / horizontal, S::zero());
    let z = x.cross(&y);
    let half = S::constant(0.5);
    [(x, moments[0]), (y, moments[1]), (z, moments[2])]
        .iter()
        .fold(S::zero(), |k, (e, i)| k + half * S::constant(*i) * e.dot(&omega) * e.dot(&omega))
}

/// ½ ωᵀ I ω of a leg body along `axis` held by a universal joint whose first axis is `y` (both
/// on a dual number, in {B}), with `moments` [I_xx, I_yy, I_zz] in the joint's frame
/// (n, z_b × n, z_b), z_b = (n × y)/|n × y|: ω from [ω]× = Ṙ Rᵀ.
fn jointed_body_rotation<S: Real + DualNum<Primitive = f64>>(
    axis: &Vector3<Dual<S>>,
    y: &Vector3<Dual<S>>,
    moments: [f64; 3],
) -> S {
    let unit = |v: Vector3<Dual<S>>| v / Real::sqrt(v.dot(&v));
    let n = unit(*axis);
    let z = unit(n.cross(y));
    let frame = Matrix3::from_columns(&[n, z.cross(&n), z]);
    let (r, r_dot) = (frame.map(|e| e.re), frame.map(|e| e.eps));
    let omega = vee(&(r_dot * r.transpose()));
    let half = S::constant(0.5);
    (0..3).fold(S::zero(), |k, c| {
        let w = r.column(c).dot(&omega);
        k + half * S::constant(moments[c]) * w * w
    })
}

/// The first axis of leg `i`'s universal joint at the configuration where the leg pose is `lp`,
/// where the leg spins as that joint makes it: fixed in {B} (6-PUS slider, 6-UPS base), or turned
/// with the crank (6-RUS with `rus_lower_joint = "universal"`).
fn joint_axis<S>(model: &Model, i: usize, q: Option<Dual<S>>) -> Option<Vector3<Dual<S>>>
where
    S: Real + DualNum<Primitive = f64>,
{
    if model.leg_spin() != crate::model::LegSpin::Exact {
        return None;
    }
    let c = |v: f64| Dual::<S>::constant(v);
    let y0 = model.mechanism().joint_axes[i];
    match (&model.mechanism().legs, q) {
        (Legs::Rus(legs), Some(q)) => {
            let universal = model.spec().mechanism.as_ref().and_then(|m| m.rus_lower_joint)
                == Some(crate::model::RusLowerJoint::Universal);
            if !universal {
                return None;
            }
            // Rodrigues: y0 turned about k by q − q_home.
            let leg = &legs[i];
            let home = crate::kinematics::PoseKinematics::new(model, &model.home_pose()).ok()?;
            let (sin, cos) = (q - c(home.legs[i].q)).sin_cos();
            let k = leg.axis;
            let y0 = y0.map(c);
            let kd = k.map(c);
            Some(
                y0 * cos
                    + kd.cross(&y0) * sin
                    + kd * (c(k.dot(&model.mechanism().joint_axes[i])) * (c(1.0) - cos)),
            )
        }
        (Legs::Rus(_), None) => None,
        _ => Some(y0.map(c)),
    }
}

/// A part of the mechanism whose energy [`energies_of`] gives: the whole, or one body group as
/// the inverse dynamics' breakdown names them ([`crate::dynamics::ActuatorForces`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Every body.
    All,
    /// The mobile platform.
    Platform,
    /// Leg body group `k` of the type ([`crate::legs::Mechanism::groups`]): 6-PUS sliders, links'
    /// translation, links' rotation; 6-UPS cylinders, pistons; 6-RUS cranks, links' translation,
    /// links' rotation.
    Group(usize),
    /// The drives' rotors.
    Rotors,
}

/// K and U at (x, ẋ) for any dual-number scalar `S` (or `f64`).
pub fn energies<S>(model: &Model, x: &Vector6<S>, x_dot: &Vector6<S>) -> Result<Energies<S>>
where
    S: Real + DualNum<Primitive = f64>,
{
    energies_of(model, x, x_dot, Part::All)
}

/// K and U of one part of the mechanism at (x, ẋ).
pub fn energies_of<S>(model: &Model, x: &Vector6<S>, x_dot: &Vector6<S>, part: Part) -> Result<Energies<S>>
where
    S: Real + DualNum<Primitive = f64>,
{
    let has = |p: Part| part == Part::All || part == p;
    // q(ε) = x + ε ẋ: evaluating a position on q gives the position (re) and its velocity (eps).
    let q: Vector6<Dual<S>> = Vector6::from_fn(|k, _| Dual::new(x[k], x_dot[k]));
    let c = |v: f64| Dual::<S>::constant(v);
    let half = S::constant(0.5);
    let g = model.gravity();

    // Platform: centre of mass and ᴮR_P (eq. 4); ω from [ω]× = Ṙ Rᵀ, its rotational energy in {P}.
    let r = rotation(q[3], q[4], q[5]);
    let r_val = r.map(|e| e.re);
    let omega = vee(&(r.map(|e| e.eps) * r_val.transpose()));
    let omega_p = r_val.transpose() * omega;
    let pos = Vector3::new(q[0], q[1], q[2]);
    let p = model.platform();
    let (mut kinetic, mut potential) = point_mass(&(pos + r * p.com.map(c)), p.mass, &g);
    kinetic += half * omega_p.dot(&(p.inertia.map(S::constant) * omega_p));
    if !has(Part::Platform) {
        (kinetic, potential) = (S::zero(), S::zero());
    }
    // A leg body's energies where it belongs to the part asked for.
    let pick =
        |group: usize, (k, u): (S, S)| if has(Part::Group(group)) { (k, u) } else { (S::zero(), S::zero()) };

    let spec = model.spec();
    for i in 0..6 {
        let s = pos + r * model.platform_point(i).map(c);
        let (k, u, q_i) = match &model.mechanism().legs {
            Legs::Pus(legs) => {
                let leg = &legs[i];
                let lp = leg.pose(i + 1, &s)?;
                let link = spec.link.as_ref().and_then(|l| l.inertia).unwrap_or([0.0; 3]);
                let (k1, u1) = pick(0, point_mass(&lp.u, leg.slider_mass, &g));
                let (k2, u2) = pick(1, point_mass(&(s - lp.a * c(leg.link.k)), leg.link.mass, &g));
                let rotation = match joint_axis(model, i, None) {
                    Some(y) => jointed_body_rotation(&lp.a, &y, link),
                    None => axial_body_rotation(&lp.a, link),
                };
                let (rotation, _) = pick(2, (rotation, S::zero()));
                (k1 + k2 + rotation, u1 + u2, lp.q)
            }
            Legs::Rus(legs) => {
                let leg = &legs[i];
                let lp = leg.pose(i + 1, &s)?;
                let link = spec.link.as_ref().and_then(|l| l.inertia).unwrap_or([0.0; 3]);
                // The crank: ½ J q̇², and its weight at e_c along the crank.
                let crank = (lp.u - leg.base.map(c)) * c(leg.crank_com_offset / leg.crank_length);
                let (_, u0) = point_mass(&(leg.base.map(c) + crank), leg.crank_mass, &g);
                let k0 = half * S::constant(leg.crank_inertia) * lp.q.eps * lp.q.eps;
                let (k0, u0) = pick(0, (k0, u0));
                let (k2, u2) = pick(1, point_mass(&(s - lp.a * c(leg.link.k)), leg.link.mass, &g));
                let rotation = match joint_axis(model, i, Some(lp.q)) {
                    Some(y) => jointed_body_rotation(&lp.a, &y, link),
                    None => axial_body_rotation(&lp.a, link),
                };
                let (rotation, _) = pick(2, (rotation, S::zero()));
                (k0 + k2 + rotation, u0 + u2, lp.q)
            }
            Legs::Ups(legs) => {
                let leg = &legs[i];
                let a = s - leg.base.map(c);
                let length = Real::sqrt(a.dot(&a));
                let n = a / length;
                let (cyl, pis) = (spec.cylinder.as_ref(), spec.piston.as_ref());
                let moments =
                    |b: Option<&crate::model::LegBodySpec>| b.and_then(|b| b.inertia).unwrap_or([0.0; 3]);
                let (mc, mp) = (moments(cyl), moments(pis));
                // Cylinder and piston turn together: each body's rotation with its own moments.
                let rotation = |moments: [f64; 3]| match joint_axis(model, i, None) {
                    Some(y) => jointed_body_rotation(&a, &y, moments),
                    None => axial_body_rotation(&a, moments),
                };
                let (k1, u1) =
                    point_mass(&(leg.base.map(c) + n * c(leg.cylinder.com_offset)), leg.cylinder.mass, &g);
                let (k1, u1) = pick(0, (k1 + rotation(mc), u1));
                let (k2, u2) = point_mass(&(s - n * c(leg.piston.com_offset)), leg.piston.mass, &g);
                let (k2, u2) = pick(1, (k2 + rotation(mp), u2));
                (k1 + k2, u1 + u2, length)
            }
        };
        // The drive's rotor turns at r q̇_i: ½ J_m (r q̇_i)².
        if let Some(d) = model.drive().filter(|_| has(Part::Rotors)) {
            let omega = q_i.eps * S::constant(d.ratio[i]);
            kinetic += half * S::constant(d.rotor_inertia[i]) * omega * omega;
        }
        kinetic += k;
        potential += u;
    }
    Ok(Energies { kinetic, potential })
}

/// The Lagrange result at one state.
#[derive(Debug, Clone, Copy)]
pub struct LagrangeDynamics {
    /// f = d/dt(∂ℒ/∂ẋ) − ∂ℒ/∂x: the generalized force (Euler system) the actuators and any external
    /// wrench must supply, i.e. I_E ẍ + V_E ẋ + G_E.
    pub force: Vector6<f64>,
    /// ∂²K/∂ẋ²: the inertia matrix I_E.
    pub inertia: Matrix6<f64>,
    /// ∂U/∂x: the gravity vector G_E.
    pub gravity: Vector6<f64>,
    /// K + U, J.
    pub energy: f64,
}

/// The inertial generalized force of one part of the mechanism at (x, ẋ, ẍ), by Lagrange's
/// equations of its kinetic energy alone: (∂²K/∂ẋ²) ẍ + (∂²K/∂ẋ∂x) ẋ − ∂K/∂x (Euler system).
/// Mapped to the actuators, J_E⁻ᵀ of it is that part's inertial share of τ, an independent check of
/// each share of the inverse dynamics' breakdown.
pub fn inertial_force_of(
    model: &Model,
    x: &Vector6<f64>,
    x_dot: &Vector6<f64>,
    x_ddot: &Vector6<f64>,
    part: Part,
) -> Result<Vector6<f64>> {
    type D2 = Dual2Vec<f64, Const<12>>;
    let z = SVector::<f64, 12>::from_fn(|k, _| if k < 6 { x[k] } else { x_dot[k - 6] });
    let (_, grad, hess) = hessian(
        |z: SVector<D2, 12>| {
            let (q, qd) = (Vector6::from_fn(|k, _| z[k]), Vector6::from_fn(|k, _| z[k + 6]));
            energies_of(model, &q, &qd, part).map(|e| e.kinetic)
        },
        &z,
    )?;
    let inertia = Matrix6::from_fn(|r, c| hess[(6 + r, 6 + c)]);
    let mixed = Matrix6::from_fn(|r, c| hess[(6 + r, c)]);
    Ok(inertia * x_ddot + mixed * x_dot - Vector6::from_fn(|r, _| grad[r]))
}

/// The Euler–Lagrange equations at (x, ẋ, ẍ), by second-order automatic differentiation of
/// ℒ = K − U in the 12 variables [x; ẋ].
pub fn dynamics(
    model: &Model,
    x: &Vector6<f64>,
    x_dot: &Vector6<f64>,
    x_ddot: &Vector6<f64>,
) -> Result<LagrangeDynamics> {
    type D2 = Dual2Vec<f64, Const<12>>;
    let z = SVector::<f64, 12>::from_fn(|k, _| if k < 6 { x[k] } else { x_dot[k - 6] });
    let split = |z: &SVector<D2, 12>| (Vector6::from_fn(|k, _| z[k]), Vector6::from_fn(|k, _| z[k + 6]));
    let (kin, kin_grad, kin_hess) = hessian(
        |z: SVector<D2, 12>| {
            let (q, qd) = split(&z);
            energies(model, &q, &qd).map(|e| e.kinetic)
        },
        &z,
    )?;
    let (pot, pot_grad, _) = hessian(
        |z: SVector<D2, 12>| {
            let (q, qd) = split(&z);
            energies(model, &q, &qd).map(|e| e.potential)
        },
        &z,
    )?;
    let inertia = Matrix6::from_fn(|r, c| kin_hess[(6 + r, 6 + c)]);
    let mixed = Matrix6::from_fn(|r, c| kin_hess[(6 + r, c)]);
    let dk_dx = Vector6::from_fn(|r, _| kin_grad[r]);
    let gravity = Vector6::from_fn(|r, _| pot_grad[r]);
    let force = inertia * x_ddot + mixed * x_dot - dk_dx + gravity;
    Ok(LagrangeDynamics { force, inertia, gravity, energy: kin + pot })
}
