//! The regressor: τ = Y(x, ẋ, ẍ) π + τ_w, exact, for every leg type.
//!
//! Every body's momentum rate less its weight is linear in its inertial parameters, and each
//! reaches the actuators through the same projections as on the fast path ([`crate::dynamics::fast`]):
//! a load [F; M] on the platform's twist gives J_C⁻ᵀ [F; M], a leg load (f_i at the spherical
//! joint, τ_i^direct along row i of J_C) gives J_C⁻ᵀ [f_i; r_i × f_i] + τ_i^direct e_i. So column k
//! of Y is the actuator force that parameter k produces per unit:
//! - the platform (about P, in {P}; u = [v; ω] its twist in {B}, ρ = ᴮR_P e_j,
//!   I = ᴮR_P E ᴮR_Pᵀ for the tensor basis E): m gives [v̇ − g; 0], the first moment m·c_j gives
//!   [ω̇ × ρ + ω × (ω × ρ); ρ × (v̇ − g)], an inertia entry gives [0; I ω̇ + ω × I ω];
//! - the leg bodies: [`crate::legs::Leg::regressor_loads`], summed over the six legs;
//! - friction: q̇_i, tanh(q̇_i / v_s) and 1 in row i;
//! - the drives' reflected rotor inertias: q̈_i in row i.
//!
//! τ_w = −J_C⁻ᵀ w is the share of a measured external wrench w (zero without one).

use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

use super::parameters::{FRICTION_PARAMETERS, PLATFORM_PARAMETERS, ROTOR_PARAMETERS};
use crate::dynamics::fast::{head, leg_motions, stack, tail, twist_and_bias, twist_rate};
use crate::error::Result;
use crate::friction::Friction;
use crate::kinematics::{PoseKinematics, check_inputs, finite_result, overflow_of};
use crate::legs::{Leg, MAX_LEG_PARAMETERS};
use crate::model::{FRICTION_VELOCITY_SCALE, Model};
use crate::with_legs;

/// Y at one state, and the wrench's share: τ = Y π + τ_w.
#[derive(Debug, Clone, PartialEq)]
pub struct Regression {
    /// Y, 6 × the number of parameters ([`super::parameters::names`]).
    pub y: Matrix6xX<f64>,
    /// τ_w = −J_C⁻ᵀ w (N, or N·m), zero without an external wrench.
    pub tau_wrench: Vector6<f64>,
}

/// The regressor of `model` at (x, ẋ, ẍ) under the external wrench `wrench` ([F; M] on the
/// platform at P, in {B}). The friction columns use the model's velocity scale (the default of
/// [`FRICTION_VELOCITY_SCALE`] without a `[friction]` section). Fails as the inverse dynamics
/// does: an unreachable or singular pose, a stroke exceeded, non-finite input.
pub fn regressor(
    model: &Model,
    x: &Vector6<f64>,
    x_dot: &Vector6<f64>,
    x_ddot: &Vector6<f64>,
    wrench: Option<&Vector6<f64>>,
) -> Result<Regression> {
    with_legs!(&model.mechanism().legs, legs => regressor_of(model, legs, x, x_dot, x_ddot, wrench))
}

fn regressor_of<L: Leg>(
    model: &Model,
    legs: &[L; 6],
    x: &Vector6<f64>,
    x_dot: &Vector6<f64>,
    x_ddot: &Vector6<f64>,
    wrench: Option<&Vector6<f64>>,
) -> Result<Regression> {
    check_inputs(&[("velocity", x_dot), ("acceleration", x_ddot)], wrench)?;
    let pk = PoseKinematics::of_legs(model.mechanism(), legs, x, true)?;
    let (u, bias) = twist_and_bias(&pk, x_dot);
    let u_dot = twist_rate(&pk, &bias, x_ddot);
    let g = model.gravity();
    let n_leg = L::PARAMETERS.len();
    let n_platform = PLATFORM_PARAMETERS.len();
    let mut y = Matrix6xX::zeros(n_platform + n_leg + ROTOR_PARAMETERS + FRICTION_PARAMETERS);
    for (k, load) in platform_loads(&pk.b_r_p, &tail(&u), &head(&u_dot), &tail(&u_dot), &g).iter().enumerate()
    {
        y.set_column(k, &pk.actuator_forces_from_wrench(load));
    }
    let mut loads = [Vector6::zeros(); MAX_LEG_PARAMETERS];
    let mut direct = [Vector6::<f64>::zeros(); MAX_LEG_PARAMETERS];
    let mut q_dot = Vector6::zeros();
    let mut q_ddot = Vector6::zeros();
    leg_motions(legs, &pk, &u, &u_dot, |i, leg, m, s_ddot| {
        q_dot[i] = m.q_dot;
        q_ddot[i] = m.q_ddot;
        let r = &pk.b_p_i[i];
        for (k, load) in leg.regressor_loads(&pk.legs[i], m, s_ddot, &g).iter().enumerate().take(n_leg) {
            loads[k] += stack(&load.f, &r.cross(&load.f));
            direct[k][i] += load.tau;
        }
    });
    for k in 0..n_leg {
        y.set_column(n_platform + k, &(pk.actuator_forces_from_wrench(&loads[k]) + direct[k]));
    }
    let scale = model.friction().map_or(FRICTION_VELOCITY_SCALE, |f| f.velocity_scale);
    let friction = Friction::none(scale);
    let first = n_platform + n_leg;
    let rotors = first + FRICTION_PARAMETERS;
    for i in 0..6 {
        y[(i, rotors + i)] = q_ddot[i];
        for (term, value) in friction.basis(q_dot[i]).into_iter().enumerate() {
            y[(i, first + 6 * term + i)] = value;
        }
    }
    // A column that overflowed (velocity products of huge rates) is refused like τ would be.
    if let Some(column) = y.column_iter().find(|c| !finite_result(&c.into_owned())) {
        let column: Vector6<f64> = column.into_owned();
        let inputs = [("pose", x), ("velocity", x_dot), ("acceleration", x_ddot)];
        return Err(overflow_of("regressor column", &column, &inputs));
    }
    let tau_wrench = wrench.map_or_else(Vector6::zeros, |w| -pk.actuator_forces_from_wrench(w));
    Ok(Regression { y, tau_wrench })
}

/// The platform's load [F; M_P] per unit of each of its ten parameters (module docs), at
/// angular velocity ω, acceleration v̇ and angular acceleration ω̇ (all in {B}), under gravity g.
fn platform_loads(
    b_r_p: &Matrix3<f64>,
    w: &Vector3<f64>,
    v_dot: &Vector3<f64>,
    w_dot: &Vector3<f64>,
    g: &Vector3<f64>,
) -> [Vector6<f64>; 10] {
    let acc = v_dot - g;
    let z = Vector3::zeros();
    let first = |j: usize| {
        let rho = b_r_p.column(j).into_owned();
        stack(&(w_dot.cross(&rho) + w.cross(&w.cross(&rho))), &rho.cross(&acc))
    };
    // E for [xx, yy, zz, xy, xz, yz]: the symmetric tensor basis in {P}.
    let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    let rotation = |k: usize| {
        let (a, b) = pairs[k];
        let mut e = Matrix3::zeros();
        e[(a, b)] = 1.0;
        e[(b, a)] = 1.0;
        let i = b_r_p * e * b_r_p.transpose();
        stack(&z, &(i * w_dot + w.cross(&(i * w))))
    };
    [
        stack(&acc, &z),
        first(0),
        first(1),
        first(2),
        rotation(0),
        rotation(1),
        rotation(2),
        rotation(3),
        rotation(4),
        rotation(5),
    ]
}
