//! An independent formulation of the same dynamics: Lagrange's equations from the energies.
//!
//! Nothing here uses the Jacobians of the generalized-momentum model (J_C, J_E, J_Bi, J_Di, T).
//! The energies are written from body *positions* only (closed-form inverse kinematics, eq. 4 and
//! eq. 42); every velocity is the exact time derivative of a position, obtained by evaluating the
//! positions on a dual number x + ε ẋ. The Euler–Lagrange equations
//!
//! f = d/dt(∂ℒ/∂ẋ) − ∂ℒ/∂x = (∂²ℒ/∂ẋ²) ẍ + (∂²ℒ/∂ẋ∂x) ẋ − ∂ℒ/∂x,  ℒ = K − U,
//!
//! are then evaluated with second-order dual numbers (the gradient and Hessian of ℒ in the 12
//! variables [x; ẋ]), and ∂²ℒ/∂ẋ² is the inertia matrix I_E.
//!
//! The link's angular velocity is the paper's (eq. 64), ω_Li = a_i × ȧ_i / L² (no spin about the
//! link axis), and its inertia in {B} is eq. 57 with the link frame of eqs. 58–61, written out
//! with the frame itself (not pardyn's axisymmetric closed form).

pub mod koditschek;

use nalgebra::{Const, Matrix3, Matrix6, SVector, Vector3, Vector6};
use num_dual::{Dual, Dual2Vec, DualNum, hessian};

use crate::error::{Error, Result};
use crate::kinematics::orientation::rotation;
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

/// K and U at (x, ẋ) for any dual-number scalar `S` (or `f64`).
pub fn energies<S>(model: &Model, x: &Vector6<S>, x_dot: &Vector6<S>) -> Result<Energies<S>>
where
    S: Real + DualNum<Primitive = f64>,
{
    // q(ε) = x + ε ẋ: evaluating a position on q gives the position (re) and its velocity (eps).
    let q: Vector6<Dual<S>> = Vector6::from_fn(|k, _| Dual::new(x[k], x_dot[k]));
    let c = |v: f64| Dual::<S>::constant(v);
    let half = S::constant(0.5);
    let big_l = model.link_length;

    // Platform: position and ᴮR_P (eq. 4); ω from [ω]× = Ṙ Rᵀ.
    let r = rotation(q[3], q[4], q[5]);
    let r_val = r.map(|e| e.re);
    let r_dot = r.map(|e| e.eps);
    let omega = vee(&(r_dot * r_val.transpose()));
    let omega_p = r_val.transpose() * omega;
    let v = Vector3::new(x_dot[0], x_dot[1], x_dot[2]);
    let i_p = model.platform_inertia;
    let mut kinetic = half * S::constant(model.platform_mass) * v.dot(&v);
    for k in 0..3 {
        kinetic += half * S::constant(i_p[k]) * omega_p[k] * omega_p[k];
    }
    let g = model.gravity;
    let pos = Vector3::new(q[0], q[1], q[2]);
    let mut potential = -(pos.map(|e| e.re)).dot(&g.map(S::constant)) * S::constant(model.platform_mass);

    let k_cm = model.link_com_offset / big_l;
    for i in 0..6 {
        let p = model.p_p_i[i];
        let b = model.b_b_i[i];
        // Spherical joint s_i = x_(pos) + R p_i; universal joint u_i = b_i + l_i z_B, |s_i − u_i| = L.
        let s = pos + r * Vector3::new(c(p.x), c(p.y), c(p.z));
        let (dx, dy) = (s.x - c(b.x), s.y - c(b.y));
        let h2 = c(big_l * big_l) - dx * dx - dy * dy;
        if h2.re.value() <= 0.0 {
            let distance = dx.re.value().hypot(dy.re.value());
            return Err(Error::Unreachable {
                leg: i + 1,
                distance,
                link_length: big_l,
                excess: distance - big_l,
            });
        }
        let a = Vector3::new(dx, dy, Real::sqrt(h2));
        let l = s.z - a.z;
        // Actuator: a point mass at height l_i.
        kinetic += half * S::constant(model.actuator_mass) * l.eps * l.eps;
        potential -= S::constant(model.actuator_mass * g.z) * l.re;
        // Link centre of mass (eq. 42).
        let p_l = s - a * c(k_cm);
        let v_l = p_l.map(|e| e.eps);
        kinetic += half * S::constant(model.link_mass) * v_l.dot(&v_l);
        potential -= p_l.map(|e| e.re).dot(&g.map(S::constant)) * S::constant(model.link_mass);
        // Link rotation: ω_L = a × ȧ / L² (eq. 64); inertia from the frame of eqs. 58–61.
        let a_val = a.map(|e| e.re);
        let a_dot = a.map(|e| e.eps);
        let omega_l = a_val.cross(&a_dot) / S::constant(big_l * big_l);
        let x_l = a_val / S::constant(big_l);
        let horizontal = Real::sqrt(a_val.x * a_val.x + a_val.y * a_val.y);
        let y_l = Vector3::new(-a_val.y / horizontal, a_val.x / horizontal, S::zero());
        let z_l = x_l.cross(&y_l);
        let i_l = model.link_inertia;
        for (axis, moment) in [(x_l, i_l.x), (y_l, i_l.y), (z_l, i_l.z)] {
            let w = axis.dot(&omega_l);
            kinetic += half * S::constant(moment) * w * w;
        }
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
