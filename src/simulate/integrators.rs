//! Time integration of ẍ = FD(x, ẋ, τ, w) with τ and w held over a step (zero-order hold).

use nalgebra::Vector6;

use crate::dynamics::forward_dynamics_fast;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Real;

/// The mechanical state: pose and pose rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<S: Real = f64> {
    /// x = [x, y, z, ψ, θ, φ] (m, rad).
    pub x: Vector6<S>,
    /// ẋ (m/s, rad/s).
    pub x_dot: Vector6<S>,
}

/// One classical fourth-order Runge–Kutta step of length `dt` (s) under constant actuator forces
/// `tau` and wrench `wrench`, on the fast forward dynamics. Does not allocate. An error (the
/// state leaving the reachable set, the stroke, or meeting a singularity at any stage) is
/// returned as it is, and the state is not advanced.
pub fn rk4_step<S: Real>(
    model: &Model,
    state: &State<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
    dt: S,
) -> Result<State<S>> {
    let half = dt * S::constant(0.5);
    let acc = |x: &Vector6<S>, xd: &Vector6<S>| forward_dynamics_fast(model, x, xd, tau, wrench);
    let (x0, v0) = (state.x, state.x_dot);
    let a1 = acc(&x0, &v0)?;
    let (x2, v2) = (x0 + v0 * half, v0 + a1 * half);
    let a2 = acc(&x2, &v2)?;
    let (x3, v3) = (x0 + v2 * half, v0 + a2 * half);
    let a3 = acc(&x3, &v3)?;
    let (x4, v4) = (x0 + v3 * dt, v0 + a3 * dt);
    let a4 = acc(&x4, &v4)?;
    let sixth = dt * S::constant(1.0 / 6.0);
    let two = S::constant(2.0);
    Ok(State {
        x: x0 + (v0 + v2 * two + v3 * two + v4) * sixth,
        x_dot: v0 + (a1 + a2 * two + a3 * two + a4) * sixth,
    })
}
