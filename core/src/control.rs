//! One step of each feedback law: actuator forces τ from the measured state, the reference and
//! the measured wrench at one control tick. These functions are the laws; `pardyn simulate`,
//! `pardyn control`, Python and the C ABI (the std crate's `simulate::control`) hold the gains
//! and call them, and firmware calls them directly. None allocates; an unreachable or singular
//! pose is an error for the caller's safe action, never a panic, and no law returns a value that
//! is not finite: every input is checked, and a result that overflows is an error.
//!
//! Every law but the actuator PD is model-based through the fast inverse dynamics
//! ([`crate::dynamics::fast`]): with a perfect model and no disturbance its error dynamics is
//! exactly the one stated.

use nalgebra::{Vector3, Vector6};

use crate::dynamics::fast::{head, inverse_dynamics_at, inverse_dynamics_fast, stack};
use crate::error::Result;
use crate::kinematics::orientation::EulerTrig;
use crate::kinematics::{PoseKinematics, check_finite, finite_result, overflow_of};
use crate::model::Model;

/// What a law sees at a tick: the measured pose and rate, the reference's pose, rate and
/// acceleration, and the wrench the environment applies to the platform ([F; M] in {B} at P,
/// as a force/torque sensor measures it; zeros without one).
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    /// Measured pose x (m, rad).
    pub x: &'a Vector6<f64>,
    /// Measured rate ẋ (m/s, rad/s).
    pub x_dot: &'a Vector6<f64>,
    /// Reference pose x_r.
    pub x_ref: &'a Vector6<f64>,
    /// Reference rate ẋ_r.
    pub x_dot_ref: &'a Vector6<f64>,
    /// Reference acceleration ẍ_r.
    pub x_ddot_ref: &'a Vector6<f64>,
    /// Measured wrench on the platform.
    pub wrench: &'a Vector6<f64>,
    /// The kinematics at x, or at x_r, where the caller has formed them already
    /// ([`PoseKinematics::new`]'s for the law's model: the control loop's forward kinematics
    /// leaves x's, its position mode forms x_r's for the positions it sends), so that the
    /// model-based laws do not form them again; `None` otherwise. A law uses them only where
    /// their pose is the one it evaluates (x for the feedback laws, x_r for the feedforward).
    pub kinematics: Option<&'a PoseKinematics<f64>>,
}

impl Tick<'_> {
    /// [`Tick::kinematics`] where they are `pose`'s (x's for the feedback laws, x_r's for the
    /// feedforward).
    fn kinematics_at(&self, pose: &Vector6<f64>) -> Option<&PoseKinematics<f64>> {
        self.kinematics.filter(|pk| pk.x == *pose)
    }

    /// The inverse dynamics at the measured state and wrench with the acceleration `x_ddot`, from
    /// [`Tick::kinematics`] where they are x's.
    fn inverse_dynamics(&self, model: &Model, x_ddot: &Vector6<f64>) -> Result<Vector6<f64>> {
        match self.kinematics_at(self.x) {
            Some(pk) => inverse_dynamics_at(model, pk, self.x_dot, x_ddot, Some(self.wrench)),
            None => inverse_dynamics_fast(model, self.x, self.x_dot, x_ddot, Some(self.wrench)),
        }
    }

    /// Every vector finite, else the error names the first that is not.
    fn check(&self) -> Result<()> {
        check_finite("pose", self.x)?;
        check_finite("velocity", self.x_dot)?;
        check_finite("reference pose", self.x_ref)?;
        check_finite("reference velocity", self.x_dot_ref)?;
        check_finite("reference acceleration", self.x_ddot_ref)?;
        check_finite("wrench", self.wrench)
    }

    /// `tau` if it is finite; else the overflow (a gain or a value so large that the law's
    /// arithmetic left the doubles), naming the largest input.
    fn finished(&self, tau: Vector6<f64>) -> Result<Vector6<f64>> {
        if finite_result(&tau) {
            return Ok(tau);
        }
        let inputs = [
            ("pose", self.x),
            ("velocity", self.x_dot),
            ("reference pose", self.x_ref),
            ("reference velocity", self.x_dot_ref),
        ];
        Err(overflow_of("tau", &tau, &inputs))
    }
}

/// The reference's inverse dynamics, open loop: τ = ID(x_r, ẋ_r, ẍ_r).
pub fn feedforward(model: &Model, tick: &Tick) -> Result<Vector6<f64>> {
    tick.check()?;
    match tick.kinematics_at(tick.x_ref) {
        Some(pk) => inverse_dynamics_at(model, pk, tick.x_dot_ref, tick.x_ddot_ref, None),
        None => inverse_dynamics_fast(model, tick.x_ref, tick.x_dot_ref, tick.x_ddot_ref, None),
    }
}

/// Computed-torque control in the task space: ẍ_c = ẍ_r + K_d (ẋ_r − ẋ) + K_p (x_r − x) and
/// τ = ID(x, ẋ, ẍ_c, w). With a perfect model each pose coordinate's error obeys
/// ë + k_d ė + k_p e = 0 (K_p in 1/s², K_d in 1/s, per coordinate).
pub fn computed_torque(
    model: &Model,
    kp: &Vector6<f64>,
    kd: &Vector6<f64>,
    tick: &Tick,
) -> Result<Vector6<f64>> {
    tick.check()?;
    let acc = tick.x_ddot_ref
        + kd.component_mul(&(tick.x_dot_ref - tick.x_dot))
        + kp.component_mul(&(tick.x_ref - tick.x));
    tick.inverse_dynamics(model, &acc)
}

/// PD control of each actuator about the reference's actuator positions, with gravity
/// compensation: τ = K_p (q_r − q) + K_d (q̇_r − q̇) + τ_g(x), where q, q̇ are the inverse
/// kinematics and its rate at the measured and the reference state, and τ_g the forces that
/// hold the platform at x (K_p in N/m, K_d in N·s/m; N·m/rad and N·m·s/rad for 6-RUS).
pub fn actuator_pd(model: &Model, kp: f64, kd: f64, tick: &Tick) -> Result<Vector6<f64>> {
    tick.check()?;
    let mut pk = PoseKinematics::zeroed();
    pk.set(model, tick.x_ref)?;
    let (q_ref, q_dot_ref) = (pk.l, pk.actuator_rates(tick.x_dot_ref));
    let pk = match tick.kinematics_at(tick.x) {
        Some(k) => k,
        None => {
            pk.set(model, tick.x)?;
            &pk
        }
    };
    let (q, q_dot) = (pk.l, pk.actuator_rates(tick.x_dot));
    let zero = Vector6::zeros();
    let gravity = inverse_dynamics_at(model, pk, &zero, &zero, None)?;
    tick.finished((q_ref - q) * kp + (q_dot_ref - q_dot) * kd + gravity)
}

/// Impedance control of the platform: the closed loop behaves as M_d ë + D_d ė + K_d e = Tᵀ w
/// (e = x − x_r, w the measured wrench, Tᵀ w = [F; J_Aᵀ M]) by
/// ẍ_c = ẍ_r + M_d⁻¹ (Tᵀ w − D_d ė − K_d e) and τ = ID(x, ẋ, ẍ_c, w). At rest against an
/// environment K_d e = Tᵀ w: the contact force is set by the stiffness and the commanded
/// penetration. Per pose coordinate: `mass` in kg (kg·m² for angles), `damping` in N·s/m
/// (N·m·s/rad), `stiffness` in N/m (N·m/rad). A zero `mass` makes ẍ_c infinite, which the
/// inverse dynamics refuses as an error.
pub fn impedance(
    model: &Model,
    mass: &Vector6<f64>,
    damping: &Vector6<f64>,
    stiffness: &Vector6<f64>,
    tick: &Tick,
) -> Result<Vector6<f64>> {
    tick.check()?;
    let (x, w) = (tick.x, tick.wrench);
    let trig = EulerTrig::new(x[3], x[4], x[5]);
    let moment = trig.euler_rate_jacobian().tr_mul(&Vector3::new(w[3], w[4], w[5]));
    let f_ext = stack(&head(w), &moment);
    let e = x - tick.x_ref;
    let e_dot = tick.x_dot - tick.x_dot_ref;
    let acc = tick.x_ddot_ref
        + (f_ext - damping.component_mul(&e_dot) - stiffness.component_mul(&e)).component_div(mass);
    tick.inverse_dynamics(model, &acc)
}
