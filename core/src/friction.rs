//! Actuator friction: the force an actuator spends on its own joint, per actuator i,
//!
//! τ_f,i = viscous_i q̇_i + coulomb_i tanh(q̇_i / v_s) + offset_i,
//!
//! so that the actuator force is τ_i = τ_rigid,i + τ_f,i: the inverse dynamics adds τ_f to what
//! the bodies need, and the forward dynamics drives the bodies with τ − τ_f. The Coulomb term is
//! smoothed by tanh over the velocity scale v_s (m/s, or rad/s for 6-RUS), which keeps the
//! dynamics smooth for the integrators and the identification; `offset` is a constant bias (a
//! sensor offset, a spring preload). The model file's `[friction]` section gives it; without one
//! the model has no friction and every result is the rigid-body one.
//!
//! τ_f is linear in (viscous_i, coulomb_i, offset_i) for a fixed v_s: these are the friction
//! parameters of the identification regressor.

use nalgebra::Vector6;

use crate::scalar::Real;

/// The friction of the six actuators (SI units: N·s/m and N, or N·m·s/rad and N·m for 6-RUS).
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    /// Viscous coefficient per actuator, ≥ 0.
    pub viscous: [f64; 6],
    /// Coulomb force per actuator, ≥ 0.
    pub coulomb: [f64; 6],
    /// Constant bias per actuator.
    pub offset: [f64; 6],
    /// v_s, the velocity over which the Coulomb term changes sign (m/s, or rad/s), > 0.
    pub velocity_scale: f64,
}

impl Friction {
    /// τ_f of actuator index `i` (0-based) at the rate `q_dot`.
    #[inline(always)]
    pub fn force<S: Real>(&self, i: usize, q_dot: S) -> S {
        let [v, c, o] = self.basis(q_dot);
        v * S::constant(self.viscous[i]) + c * S::constant(self.coulomb[i]) + o * S::constant(self.offset[i])
    }

    /// τ_f of all six actuators at the rates `q_dot`.
    pub fn forces<S: Real>(&self, q_dot: &Vector6<S>) -> Vector6<S> {
        Vector6::from_fn(|i, _| self.force(i, q_dot[i]))
    }

    /// The terms that multiply (viscous, coulomb, offset): [q̇, tanh(q̇ / v_s), 1].
    #[inline(always)]
    pub fn basis<S: Real>(&self, q_dot: S) -> [S; 3] {
        [q_dot, (q_dot * S::constant(1.0 / self.velocity_scale)).tanh(), S::one()]
    }

    /// No friction, with the velocity scale `velocity_scale` (the regressor's friction terms for
    /// a model without a `[friction]` section).
    pub fn none(velocity_scale: f64) -> Self {
        Friction { viscous: [0.0; 6], coulomb: [0.0; 6], offset: [0.0; 6], velocity_scale }
    }

    /// The power the friction takes from the actuators, Σ τ_f,i q̇_i, W (≥ 0 without offsets).
    pub fn power(&self, q_dot: &Vector6<f64>) -> f64 {
        self.forces(q_dot).dot(q_dot)
    }
}
