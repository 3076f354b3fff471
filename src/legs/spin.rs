//! The spin of a leg body about its own axis, as its universal joint makes it
//! (`[mechanism] leg_spin = "exact"`, `family-model.md`, "Leg spin").
//!
//! A universal joint has two axes: the first, y, fixed in the body it stands on (the base of a
//! 6-UPS, the slider of a 6-PUS, the crank of a 6-RUS whose link has a universal joint at the crank
//! end); the second, z_b, fixed in the leg body and always normal to y and to the leg axis n, so
//! z_b = (n × y)/|n × y|. The leg body's frame (n, z_b × n, z_b) is then a function of n and y,
//! and its angular velocity ω = n × ṅ + σ n has, besides the paper's no-spin part n × ṅ
//! (eq. 64), the spin σ = ω·n. With the joint angles θ1 about y and θ2 about z_b, σ = θ̇1 sin θ2.
//! In terms of n, y and the angular velocity Ω of the body y stands on (Ω = 0 on a fixed base
//! or a slider, Ω = q̇ k on a crank), with p = n·y and D = 1 − p² = |n × y|²:
//!
//! σ = Σ_n·ṅ + Σ_Ω·Ω,   Σ_n = (p/D) (y × n),   Σ_Ω = (n − p y)/D.
//!
//! D → 0 is the joint's lock (the leg along its first axis, θ2 = ±90°), reported as an error.
//!
//! **Dynamics.** For an axisymmetric body (I_xx about n, I⊥ normal to it) the angular momentum
//! about the centre of mass is H = I⊥ n × ṅ + I_xx σ n, so Ḣ = I⊥ n × n̈ + I_xx (σ̇ n + σ ṅ).
//! Its virtual power on a virtual motion δω = n × δn + δσ n is
//!
//! Ḣ·δω = I⊥ n̈·δn + I_xx [σ (ṅ × n)·δn + σ̇ δσ],
//!
//! the first term the paper's (eq. 69, [`super::link`]), the bracket what the spin adds: a
//! gyroscopic load σ (ṅ × n) on the axis, and the rate of the spin momentum σ̇ along the spin's
//! Jacobian (δσ = Σ_n·δn + Σ_Ω·δΩ). [`load`] gives both per unit I_xx, and each leg type maps δn
//! and δΩ onto its ports (the spherical joint and the actuator). The kinetic energy adds
//! ½ I_xx σ², a rank-one term in the leg's rates ([`jacobian`]).
//!
//! A 6-RUS link with ball joints at both ends has a free spin that nothing drives (its spin
//! momentum is conserved and zero): it has no universal joint here and no spin term.

use nalgebra::Vector3;

use crate::scalar::Real;

/// The joint's lock measure below which a spinning leg is refused: |n × y| = |cos θ2|, the sine of
/// the angle between the leg and the joint's first axis. Σ_n and Σ_Ω divide by its square, so
/// below 10⁻³ the spin terms grow past 10⁶ times their size at an unbent joint.
pub const JOINT_LOCK_MEASURE: f64 = 1e-3;

/// The spin's Jacobian at one configuration: σ = Σ_n·ṅ + Σ_Ω·Ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinJacobian<S: Real> {
    /// Σ_n = (p/D) (y × n).
    pub n: Vector3<S>,
    /// Σ_Ω = (n − p y)/D.
    pub omega: Vector3<S>,
}

/// The spin's Jacobian for a leg along the unit vector `n` on a joint whose first axis is the
/// unit vector `y` (both in {B}).
#[inline(always)]
pub fn jacobian<S: Real>(n: &Vector3<S>, y: &Vector3<S>) -> SpinJacobian<S> {
    let p = n.dot(y);
    let inv_d = S::one() / (S::one() - p * p);
    SpinJacobian { n: y.cross(n) * (p * inv_d), omega: (n - y * p) * inv_d }
}

/// The lock measure |n × y| (see [`JOINT_LOCK_MEASURE`]) as `f64`.
#[inline(always)]
pub fn lock_measure<S: Real>(n: &Vector3<S>, y: &Vector3<S>) -> f64 {
    let p = n.dot(y).value();
    (1.0 - p * p).max(0.0).sqrt()
}

/// The motion of the body the joint's first axis stands on, where it turns (a 6-RUS crank):
/// its angular velocity Ω = q̇ k and acceleration Ω̇ = q̈ k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseTurn<S: Real> {
    /// Ω, rad/s.
    pub omega: Vector3<S>,
    /// Ω̇, rad/s².
    pub omega_dot: Vector3<S>,
}

/// The spin's loads per unit I_xx: Ḣ's spin part does the virtual power
/// `on_axis`·δn + `on_base`·δΩ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinLoad<S: Real> {
    /// σ (ṅ × n) + σ̇ Σ_n, the load on δn (normal to n), 1/s².
    pub on_axis: Vector3<S>,
    /// σ̇ Σ_Ω, the load on the base body's virtual rotation δΩ (zero where the base does not
    /// turn), 1/s².
    pub on_base: Vector3<S>,
    /// σ, the spin rate, rad/s.
    pub sigma: S,
}

/// The spin's loads per unit I_xx for a leg along `n` (unit) with rates ṅ, n̈, on a joint whose
/// first axis is `y` (unit, in {B}), fixed (`turn` = `None`) or turning with its body.
///
/// With ṗ = ṅ·y + n·ẏ and ẏ = Ω × y:
/// Σ̇_n = (ṗ (1 + p²)/D²) (y × n) + (p/D)(ẏ × n + y × ṅ),
/// Σ̇_Ω = (ṅ − ṗ y − p ẏ)/D + (2 p ṗ/D) Σ_Ω,
/// σ̇ = Σ̇_n·ṅ + Σ_n·n̈ + Σ̇_Ω·Ω + Σ_Ω·Ω̇.
#[inline(always)]
pub fn load<S: Real>(
    n: &Vector3<S>,
    n_dot: &Vector3<S>,
    n_ddot: &Vector3<S>,
    y: &Vector3<S>,
    turn: Option<&BaseTurn<S>>,
) -> SpinLoad<S> {
    let p = n.dot(y);
    let inv_d = S::one() / (S::one() - p * p);
    let c = p * inv_d;
    let y_n = y.cross(n);
    let sigma_n = y_n * c;
    let gyro = n_dot.cross(n);
    match turn {
        None => {
            // Ω = 0: σ = c (y × n)·ṅ and, since (y × ṅ)·ṅ = 0,
            // σ̇ = ṗ (1 + p²)/D² (y × n)·ṅ + c (y × n)·n̈.
            let m = y_n.dot(n_dot);
            let p_dot = n_dot.dot(y);
            let sigma = c * m;
            let sigma_dot = p_dot * (S::one() + p * p) * inv_d * inv_d * m + sigma_n.dot(n_ddot);
            SpinLoad { on_axis: gyro * sigma + sigma_n * sigma_dot, on_base: Vector3::zeros(), sigma }
        }
        Some(t) => {
            let sigma_omega = (n - y * p) * inv_d;
            let sigma = sigma_n.dot(n_dot) + sigma_omega.dot(&t.omega);
            let y_dot = t.omega.cross(y);
            let p_dot = n_dot.dot(y) + n.dot(&y_dot);
            let c_dot = p_dot * (S::one() + p * p) * inv_d * inv_d;
            let sigma_n_dot = y_n * c_dot + (y_dot.cross(n) + y.cross(n_dot)) * c;
            let sigma_omega_dot =
                (n_dot - y * p_dot - y_dot * p) * inv_d + sigma_omega * ((p + p) * p_dot * inv_d);
            let sigma_dot = sigma_n_dot.dot(n_dot)
                + sigma_n.dot(n_ddot)
                + sigma_omega_dot.dot(&t.omega)
                + sigma_omega.dot(&t.omega_dot);
            SpinLoad { on_axis: gyro * sigma + sigma_n * sigma_dot, on_base: sigma_omega * sigma_dot, sigma }
        }
    }
}

/// The first axis of a leg's universal joint at home, y0 = normalize(z_B × x0), for a leg along
/// the unit vector `x0` at the home pose; `None` where the leg is along z_B (the axis must then be
/// given, `[[legs]] u_axis`).
pub fn default_axis(x0: &Vector3<f64>) -> Option<Vector3<f64>> {
    let y = Vector3::z().cross(x0);
    let n = y.norm();
    (n > 1e-9).then(|| y / n)
}
