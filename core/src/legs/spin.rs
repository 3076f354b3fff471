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

use crate::error::{Error, Result};
use crate::scalar::Real;

/// The joint's lock measure below which a spinning leg is refused: |n × y| = |cos θ2|, the sine of
/// the angle between the leg and the joint's first axis. Σ_n and Σ_Ω divide by its square, so
/// below 10⁻³ the spin terms grow past 10⁶ times their size at an unbent joint.
pub const JOINT_LOCK_MEASURE: f64 = 1e-3;

/// The spin's Jacobian at one configuration, σ = Σ_n·ṅ + Σ_Ω·Ω, for a leg along n = a/ℓ
/// (ṅ = ȧ/ℓ) whose joint's first axis stands on a body turning with Ω = q̇ k (or fixed):
/// σ = `a`·ȧ + `turn` q̇.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinJacobian<S: Real> {
    /// Σ_n/ℓ = (p/D) (y × a)/ℓ², with Σ_n = (p/D) (y × n).
    pub a: Vector3<S>,
    /// Σ_Ω·k = (n − p y)·k/D = (κ − p g)/D with κ = k·n, g = y·k; zero on a fixed base.
    pub turn: S,
}

/// The spin's Jacobian for a leg along a = ℓ n (`inv_l` = 1/ℓ; ℓ = 1 with a = n) on a joint
/// whose first axis is the unit vector `y`, on a body turning about the unit axis `k` (`None`:
/// fixed), all in {B}: scalars and one cross product, neither n nor Σ_Ω formed.
#[inline(always)]
pub fn jacobian<S: Real>(
    a: &Vector3<S>,
    inv_l: S,
    y: &Vector3<S>,
    k: Option<&Vector3<S>>,
) -> SpinJacobian<S> {
    let p = a.dot(y) * inv_l;
    let inv_d = S::one() / (S::one() - p * p);
    SpinJacobian {
        a: y.cross(a) * (p * inv_d * inv_l * inv_l),
        turn: k.map_or(S::zero(), |k| (k.dot(a) * inv_l - p * y.dot(k)) * inv_d),
    }
}

/// Checks that leg `leg` is not locked on its universal joint, given p = n·y (n the unit leg
/// axis, y the joint's first axis): |n × y| ≥ [`JOINT_LOCK_MEASURE`] (tested as 1 − p² against
/// its square, the root taken only for the error's report).
#[inline(always)]
pub fn check_lock<S: Real>(leg: usize, p: S) -> Result<()> {
    let p = p.value();
    let d = 1.0 - p * p;
    if d >= JOINT_LOCK_MEASURE * JOINT_LOCK_MEASURE {
        Ok(())
    } else {
        Err(Error::JointLock { leg, measure: d.max(0.0).sqrt(), limit: JOINT_LOCK_MEASURE })
    }
}

/// The motion of the body the joint's first axis stands on, where it turns about a fixed axis
/// (a 6-RUS crank): Ω = q̇ k, Ω̇ = q̈ k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseTurn<S: Real> {
    /// k, the unit axis it turns about.
    pub axis: Vector3<S>,
    /// q̇, rad/s.
    pub q_dot: S,
    /// q̈, rad/s².
    pub q_ddot: S,
}

/// The spin's loads per unit I_xx: Ḣ's spin part does the virtual power
/// `on_axis`·δa + `on_base` δq (δΩ = δq k where the base turns), for a leg along a = ℓ n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinLoad<S: Real> {
    /// (σ (ṅ × n) + σ̇ Σ_n)/ℓ, the load on δa (normal to n), 1/(m s²) (1/s² for ℓ = 1).
    pub on_axis: Vector3<S>,
    /// σ̇ Σ_Ω·k, the load on the base body's virtual turn δq (zero where the base does not
    /// turn), 1/s².
    pub on_base: S,
    /// σ, the spin rate, rad/s.
    pub sigma: S,
}

/// The spin's loads per unit I_xx for a leg along n = a/ℓ with ṅ = ȧ/ℓ and n̈ = ä/ℓ
/// (`inv_l` = 1/ℓ: a link of constant length ℓ, or ℓ = 1 with a = n and its rates), on a joint
/// whose first axis is `y` (unit, in {B}), fixed (`turn` = `None`) or turning with its body.
///
/// On a fixed base, with m = (y × n)·ṅ and ṗ = ṅ·y (and (y × ṅ)·ṅ = 0):
/// σ = (p/D) m,  σ̇ = ṗ (1 + p²)/D² m + (p/D) (y × n)·n̈.
///
/// On a turning base the same holds relative to it: with the rates of n seen from the base,
/// ṅ_r = ṅ − Ω × n and n̈_r = n̈ − 2 Ω × ṅ_r − Ω̇ × n − Ω × (Ω × n), the joint's own spin
/// σ_r = (p/D) (y × n)·ṅ_r has the rate above in ṅ_r, n̈_r (σ_r is a scalar, its rate is the same
/// in either frame), and σ = Ω·n + σ_r, σ̇ = Ω̇·n + Ω·ṅ + σ̇_r. The virtual spin is
/// δσ = δΩ·n + (p/D)(y × n)·(δn − δΩ × n), so the load on δΩ = δq k is
/// σ̇ (n − (p/D) (n × (y × n)))·k = σ̇ (n − p y)·k/D = σ̇ Σ_Ω·k.
///
/// ṅ_r and n̈_r enter only through dot products with y × n and y, which reduce to scalars
/// ((a × b)·(c × d) = (a·c)(b·d) − (a·d)(b·c), |n| = 1, n·ṅ = 0), with g = y·k and κ = k·n:
/// (y × n)·ṅ_r = m − q̇ (g − p κ), ṅ_r·y = ṗ + q̇ k·(y × n), and
/// (y × n)·n̈_r = (y × n)·n̈ + 2 q̇ κ ṅ_r·y − q̈ (g − p κ) − q̇² κ k·(y × n): no vector is formed
/// for the turning base (about half the operations of forming ṅ_r and n̈_r).
///
/// Every product is taken with a, ȧ, ä as they are and scaled by a power of 1/ℓ once, as a
/// scalar (y × n = (y × a)/ℓ, ṅ × n = (ȧ × a)/ℓ²), so that n, ṅ and n̈ are never formed.
#[inline(always)]
pub fn load<S: Real>(
    a: &Vector3<S>,
    a_dot: &Vector3<S>,
    a_ddot: &Vector3<S>,
    inv_l: S,
    y: &Vector3<S>,
    turn: Option<&BaseTurn<S>>,
) -> SpinLoad<S> {
    let inv_l2 = inv_l * inv_l;
    let p = a.dot(y) * inv_l;
    let inv_d = S::one() / (S::one() - p * p);
    let c = p * inv_d;
    // ℓ (y × n)
    let y_a = y.cross(a);
    // The joint's own spin and its rate from m_r = (y × n)·ṅ_r, ṗ_r = ṅ_r·y and
    // (y × n)·n̈_r: σ_r = c m_r, σ̇_r = ṗ_r (1 + p²)/D² m_r + c (y × n)·n̈_r.
    let own = |m_r: S, p_dot_r: S, yn_n_ddot_r: S| {
        (c * m_r, p_dot_r * (S::one() + p * p) * inv_d * inv_d * m_r + c * yn_n_ddot_r)
    };
    let (m, p_dot, yn_n_ddot) = (y_a.dot(a_dot) * inv_l2, a_dot.dot(y) * inv_l, y_a.dot(a_ddot) * inv_l2);
    let (sigma, sigma_dot, on_base) = match turn {
        None => {
            let (sigma, sigma_dot) = own(m, p_dot, yn_n_ddot);
            (sigma, sigma_dot, S::zero())
        }
        Some(t) => {
            // Ω = q̇ k, Ω̇ = q̈ k.
            let (k, q_dot, q_ddot) = (&t.axis, t.q_dot, t.q_ddot);
            let (g, kappa, k_yn) = (y.dot(k), k.dot(a) * inv_l, k.dot(&y_a) * inv_l);
            let g_p = g - p * kappa;
            let p_dot_r = p_dot + q_dot * k_yn;
            let yn_n_ddot_r =
                yn_n_ddot + (q_dot + q_dot) * kappa * p_dot_r - q_ddot * g_p - q_dot * q_dot * kappa * k_yn;
            let (sigma_r, sigma_r_dot) = own(m - q_dot * g_p, p_dot_r, yn_n_ddot_r);
            let sigma = q_dot * kappa + sigma_r;
            let sigma_dot = q_ddot * kappa + q_dot * k.dot(a_dot) * inv_l + sigma_r_dot;
            (sigma, sigma_dot, sigma_dot * (kappa - p * g) * inv_d)
        }
    };
    let on_axis = a_dot.cross(a) * (sigma * inv_l2 * inv_l) + y_a * (c * sigma_dot * inv_l2);
    SpinLoad { on_axis, on_base, sigma }
}

/// The first axis of a leg's universal joint at home, y0 = normalize(z_B × x0), for a leg along
/// the unit vector `x0` at the home pose; `None` where the leg is along z_B (the axis must then be
/// given, `[[legs]] u_axis`).
pub fn default_axis(x0: &Vector3<f64>) -> Option<Vector3<f64>> {
    let y = Vector3::z().cross(x0);
    let n = y.norm();
    (n > 1e-9).then(|| y / n)
}
