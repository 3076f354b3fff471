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

/// The joint's bend at one pose: p = n·y (n the unit leg axis, y the joint's first axis) and
/// 1/D = 1/(1 − p²) = 1/|n × y|², the two scalars every spin term divides or scales by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bend<S: Real> {
    /// p = n·y.
    pub p: S,
    /// 1/D = 1/(1 − p²).
    pub inv_d: S,
}

impl<S: Real> Bend<S> {
    /// The bend of a leg along a = ℓ n (`inv_l` = 1/ℓ) on the axis `y`, unchecked (the pose
    /// checked the lock, [`Bend::checked`]).
    #[inline(always)]
    pub fn of(a: &Vector3<S>, inv_l: S, y: &Vector3<S>) -> Self {
        let p = a.dot(y) * inv_l;
        Bend { p, inv_d: S::one() / (S::one() - p * p) }
    }

    /// The bend at p = n·y for leg `leg`, refused where the leg is locked on its universal joint:
    /// |n × y| ≥ [`JOINT_LOCK_MEASURE`] (tested as 1 − p² against its square, the root taken only
    /// for the error's report).
    #[inline(always)]
    pub fn checked(leg: usize, p: S) -> Result<Self> {
        let d = S::one() - p * p;
        if d.value() >= JOINT_LOCK_MEASURE * JOINT_LOCK_MEASURE {
            Ok(Bend { p, inv_d: S::one() / d })
        } else {
            Err(Error::JointLock { leg, measure: d.value().max(0.0).sqrt(), limit: JOINT_LOCK_MEASURE })
        }
    }

    /// The bend as the leg pose keeps it for a joint whose first axis is fixed
    /// ([`crate::legs::LegPose::y`]): (p, 1/D, 0).
    #[inline(always)]
    pub fn stored(self) -> Vector3<S> {
        Vector3::new(self.p, self.inv_d, S::zero())
    }

    /// [`Bend::stored`]'s inverse.
    #[inline(always)]
    pub fn from_stored(v: &Vector3<S>) -> Self {
        Bend { p: v.x, inv_d: v.y }
    }
}

/// The spin's Jacobian for a leg along a = ℓ n (`inv_l` = 1/ℓ; ℓ = 1 with a = n) on a joint
/// whose first axis is the unit vector `y`, bent by `bend`, on a body turning about the unit axis
/// k (`turn` = (k, y·k); `None`: fixed), all in {B}: scalars and one cross product, neither n
/// nor Σ_Ω formed.
#[inline(always)]
pub fn jacobian<S: Real>(
    a: &Vector3<S>,
    inv_l: S,
    y: &Vector3<S>,
    bend: Bend<S>,
    turn: Option<(&Vector3<f64>, f64)>,
) -> SpinJacobian<S> {
    let Bend { p, inv_d } = bend;
    SpinJacobian {
        a: y.cross(a) * (p * inv_d * inv_l * inv_l),
        turn: turn
            .map_or(S::zero(), |(k, g)| (k.map(S::constant).dot(a) * inv_l - p * S::constant(g)) * inv_d),
    }
}

/// The motion of the body the joint's first axis stands on, where it turns about a fixed axis
/// (a 6-RUS crank): Ω = q̇ k, Ω̇ = q̈ k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseTurn<'a, S: Real> {
    /// k, the unit axis it turns about.
    pub axis: &'a Vector3<f64>,
    /// g = y·k, the joint's first axis on k (a constant of a body that turns with the axis).
    pub axis_dot_y: f64,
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
/// whose first axis is `y` (unit, in {B}), bent by `bend`, fixed (`turn` = `None`) or turning
/// with its body.
///
/// On a fixed base, with m = (y × n)·ṅ and ṗ = ṅ·y (and (y × ṅ)·ṅ = 0):
/// σ = (p/D) m,  σ̇ = ṗ (1 + p²)/D² m + (p/D) (y × n)·n̈.
///
/// On a turning base (Ω = q̇ k, Ω̇ = q̈ k, y turning with it: ẏ = q̇ k × y, g = y·k constant),
/// σ = N/D with N = p m + q̇ e, e = (n − p y)·k = κ − p g (κ = k·n, m = (y × n)·ṅ), and
/// σ̇ = (Ṅ + 2 p ṗ σ)/D with, from (a × b)·c rules and n·ṅ = 0,
/// ṗ = ṅ·y + q̇ k·(y × n),  ṁ = (y × n)·n̈ + q̇ (κ ṅ·y − p k·ṅ),  ė = k·ṅ − ṗ g,
/// Ṅ = ṗ m + p ṁ + q̈ e + q̇ ė: seven dot products and no vector formed for the turning base. The
/// virtual spin is δσ = Σ_n·δn + δΩ·(n − p y)/D, so the load on δΩ = δq k is σ̇ e/D = σ̇ Σ_Ω·k.
/// With q̇ = q̈ = 0 this is the fixed base's rate above.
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
    bend: Bend<S>,
    turn: Option<&BaseTurn<'_, S>>,
) -> SpinLoad<S> {
    let inv_l2 = inv_l * inv_l;
    let Bend { p, inv_d } = bend;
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
            let (k, q_dot, q_ddot, g) =
                (t.axis.map(S::constant), t.q_dot, t.q_ddot, S::constant(t.axis_dot_y));
            // κ = k·n, k·ṅ, k·(y × n)
            let (kappa, k_n_dot, k_yn) = (k.dot(a) * inv_l, k.dot(a_dot) * inv_l, k.dot(&y_a) * inv_l);
            let p_rate = p_dot + q_dot * k_yn;
            let m_rate = yn_n_ddot + q_dot * (kappa * p_dot - p * k_n_dot);
            let e = kappa - p * g;
            let sigma = (p * m + q_dot * e) * inv_d;
            let n_rate = p_rate * m + p * m_rate + q_ddot * e + q_dot * (k_n_dot - p_rate * g);
            let sigma_dot = (n_rate + (p + p) * p_rate * sigma) * inv_d;
            (sigma, sigma_dot, sigma_dot * e * inv_d)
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
