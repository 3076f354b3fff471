//! What the platform can do at a pose, given the actuators' ratings.
//!
//! With J_C the Jacobian of the pose (q̇ = J_C [v; ω]), the actuators balance a wrench [F; M] on
//! the platform (force through P and moment about P, in {B}) with τ = J_C⁻ᵀ [F; M], and the
//! wrenches they can exert within |τ_i| ≤ τ_max,i form the zonotope J_Cᵀ τ. Dually, a twist
//! needs the actuator rates q̇ = J_C [v; ω] within |q̇_i| ≤ q̇_max,i. At a pose, in a direction u:
//! - **force**: the largest pure force F = α u (M = 0) is α(u) = min_i τ_max,i / |A_i · u|, with
//!   A the first three columns of J_C⁻ᵀ; its smallest value over the unit sphere is
//!   min_i τ_max,i / ‖A_i‖, reached along A_i: the **worst direction** and the actuator that
//!   limits it come in closed form. The **moment** is the same with the last three columns;
//! - **speed**: the largest pure translation v = α u is min_i q̇_max,i / |J_i · u| with J the first
//!   three columns of J_C, worst min_i q̇_max,i / ‖J_i‖; the angular speed likewise;
//! - **resolution**: the actuator errors |δq_i| ≤ r_i move the platform by J_C⁻¹ δq. The largest
//!   position (and orientation) error over that box is at one of its 64 vertices (32 up to sign),
//!   so it is exact.
//!
//! **Holding the robot's own weight** ([`ActuatorLimits::hold_weight`]): at rest the actuators
//! already spend τ₀, the gravity share of the inverse dynamics (eq. 27), which is all of it at
//! rest: every body's weight ([`gravity_forces`]). The force the platform can add is then bounded
//! by the shifted slabs |τ₀,i + A_i · F| ≤ τ_max,i: along u,
//! α(u) = min_i (τ_max,i − sgn(A_i · u) τ₀,i) / |A_i · u|. The polytope still contains the origin
//! when the weight is held, so its nearest face gives the worst value in closed form,
//! min_i (τ_max,i − |τ₀,i|) / ‖A_i‖, now along sgn(τ₀,i) A_i: a signed direction (its opposite is
//! better). The **payload** is the largest mass at P the platform holds at rest: the force
//! α(−ĝ) over |g|. A negative value means the actuators cannot hold the robot there at all.
//! Inertia and friction, which depend on the motion, are not taken off.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::dynamics::gravity_forces;
use crate::kinematics::PoseKinematics;
use crate::model::Model;

/// The actuators' ratings (each per actuator, in the actuators' units: N or N·m, m/s or rad/s,
/// m or rad). Any may be absent; the capabilities that need it are then not computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorLimits {
    /// τ_max,i, |τ_i| ≤ τ_max,i.
    pub force: Option<[f64; 6]>,
    /// q̇_max,i, |q̇_i| ≤ q̇_max,i.
    pub speed: Option<[f64; 6]>,
    /// r_i, the resolution of each actuator's position: |δq_i| ≤ r_i.
    pub resolution: Option<[f64; 6]>,
    /// Whether the force ratings first hold the robot's own weight at rest (the force, moment and
    /// payload are then what is left; see the module's documentation).
    pub hold_weight: bool,
}

impl ActuatorLimits {
    /// Whether [`capability`] gives `model` a payload: with a force rating, the weight held, and
    /// gravity.
    pub fn gives_payload(&self, model: &Model) -> bool {
        self.force.is_some() && self.hold_weight && model.gravity().norm() > 0.0
    }
}

/// The smallest, over all directions, of a largest achievable magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The magnitude in the worst direction (N, N·m, m/s or rad/s).
    pub value: f64,
    /// The worst direction, a unit vector in {B} (its opposite is as bad, unless the weight is
    /// held).
    pub direction: Vector3<f64>,
    /// The actuator (1..6) that saturates first in that direction.
    pub leg: usize,
}

/// What the platform can do at one pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Capability {
    /// The largest pure force (through P) in the worst direction, N.
    pub force: Option<Extreme>,
    /// The largest pure moment (about P) in the worst direction, N·m.
    pub moment: Option<Extreme>,
    /// The largest translation speed of P in the worst direction, m/s.
    pub speed: Option<Extreme>,
    /// The largest angular speed in the worst direction, rad/s.
    pub angular_speed: Option<Extreme>,
    /// The largest displacement of P from actuator errors within their resolution, m.
    pub position_error: Option<f64>,
    /// The largest rotation (angle of the small rotation vector) from the same errors, rad.
    pub orientation_error: Option<f64>,
    /// The largest mass at P the platform holds at rest with its own weight, kg, and the actuator
    /// that saturates (with a force rating and [`ActuatorLimits::hold_weight`], under gravity).
    pub payload: Option<(f64, usize)>,
}

/// J_C⁻ᵀ: column k is the actuator forces that balance the unit wrench e_k.
fn inverse_transpose(pk: &PoseKinematics<f64>) -> Matrix6<f64> {
    Matrix6::from_columns(&std::array::from_fn::<_, 6, _>(|k| {
        pk.actuator_forces_from_wrench(&Vector6::ith(k, 1.0))
    }))
}

/// J_C⁻¹: column k is the platform twist that unit rate of actuator k alone gives.
fn inverse(pk: &PoseKinematics<f64>) -> Matrix6<f64> {
    Matrix6::from_columns(&std::array::from_fn::<_, 6, _>(|k| {
        pk.twist_from_actuator_rates(&Vector6::ith(k, 1.0))
    }))
}

/// How far a unit of `need` (≥ 0) can go within `slack`: unbounded, either way, when nothing is
/// needed (never 0/0).
fn reach(slack: f64, need: f64) -> f64 {
    match need {
        0.0 if slack >= 0.0 => f64::INFINITY,
        0.0 => f64::NEG_INFINITY,
        n => slack / n,
    }
}

/// The largest α with |load_i + α (M d)_i| ≤ limit_i for every i, and the first i to saturate
/// (−∞ when a load alone exceeds its limit and d does not change it).
fn along(m: &Matrix6<f64>, limit: &[f64; 6], load: &Vector6<f64>, d: &Vector6<f64>) -> (f64, usize) {
    let need = m * d;
    (0..6)
        .map(|i| {
            let slack = if need[i] >= 0.0 { limit[i] - load[i] } else { limit[i] + load[i] };
            (reach(slack, need[i].abs()), i + 1)
        })
        .fold((f64::INFINITY, 0), |best, c| if c.0 < best.0 { c } else { best })
}

/// The largest α such that the actuators, within |τ_i| ≤ `force_limit`_i, exert the wrench α w
/// (w = [F; M] in {B}, force through P), and the actuator that limits it.
pub fn wrench_along(pk: &PoseKinematics<f64>, force_limit: &[f64; 6], w: &Vector6<f64>) -> (f64, usize) {
    wrench_along_under(pk, force_limit, &Vector6::zeros(), w)
}

/// As [`wrench_along`], with the actuators already spending `load` (N or N·m): the largest α with
/// |load_i + (J_C⁻ᵀ α w)_i| ≤ `force_limit`_i.
pub fn wrench_along_under(
    pk: &PoseKinematics<f64>,
    force_limit: &[f64; 6],
    load: &Vector6<f64>,
    w: &Vector6<f64>,
) -> (f64, usize) {
    along(&inverse_transpose(pk), force_limit, load, w)
}

/// The largest α such that the platform moves with the twist α t (t = [v; ω] in {B}) within
/// |q̇_i| ≤ `speed_limit`_i, and the actuator that limits it.
pub fn twist_along(pk: &PoseKinematics<f64>, speed_limit: &[f64; 6], t: &Vector6<f64>) -> (f64, usize) {
    along(&pk.j_c, speed_limit, &Vector6::zeros(), t)
}

/// min_i (limit_i − |load_i|) / ‖row_i(M[:, cols])‖ and the row's direction, signed as the load:
/// the worst direction of α(u) = min_i (limit_i − sgn(M_i[cols] · u) load_i) / |M_i[cols] · u|
/// over unit u (the nearest face of the polytope of the slabs |load_i + M_i[cols] · f| ≤ limit_i).
fn worst(m: &Matrix6<f64>, limit: &[f64; 6], load: &Vector6<f64>, first_column: usize) -> Extreme {
    (0..6)
        .map(|i| {
            let row = Vector3::new(m[(i, first_column)], m[(i, first_column + 1)], m[(i, first_column + 2)]);
            let norm = row.norm();
            let sign = if load[i] < 0.0 { -1.0 } else { 1.0 };
            let direction = if norm > 0.0 { row * (sign / norm) } else { Vector3::z() };
            Extreme { value: reach(limit[i] - load[i].abs(), norm), direction, leg: i + 1 }
        })
        .fold(None::<Extreme>, |best, e| match best {
            Some(b) if b.value <= e.value => Some(b),
            _ => Some(e),
        })
        .expect("six rows")
}

/// The largest norm of rows `first_row..first_row + 3` of Σ_k s_k r_k m[:, k] over the 64 sign
/// vectors s. The image of −s is the opposite of that of s, so the 32 with s_6 = −1 suffice.
fn box_image_radius(m: &Matrix6<f64>, r: &[f64; 6], first_row: usize) -> f64 {
    (0..32u32)
        .map(|signs| {
            let mut v = Vector3::zeros();
            for k in 0..6 {
                let s = if signs & (1 << k) != 0 { r[k] } else { -r[k] };
                v += Vector3::new(m[(first_row, k)], m[(first_row + 1, k)], m[(first_row + 2, k)]) * s;
            }
            v.norm()
        })
        .fold(0.0, f64::max)
}

/// The capabilities of `model` at the pose whose kinematics is `pk`, for the ratings `limits`
/// gives.
pub fn capability(model: &Model, pk: &PoseKinematics<f64>, limits: &ActuatorLimits) -> Capability {
    let mut out = Capability::default();
    if let Some(f) = &limits.force {
        let a = inverse_transpose(pk);
        let load = if limits.hold_weight { gravity_forces(model, pk) } else { Vector6::zeros() };
        out.force = Some(worst(&a, f, &load, 0));
        out.moment = Some(worst(&a, f, &load, 3));
        if limits.gives_payload(model) {
            let g = model.gravity();
            let up = -g.normalize();
            let (alpha, leg) = along(&a, f, &load, &Vector6::new(up.x, up.y, up.z, 0.0, 0.0, 0.0));
            out.payload = Some((alpha / g.norm(), leg));
        }
    }
    if let Some(s) = &limits.speed {
        out.speed = Some(worst(&pk.j_c, s, &Vector6::zeros(), 0));
        out.angular_speed = Some(worst(&pk.j_c, s, &Vector6::zeros(), 3));
    }
    if let Some(r) = &limits.resolution {
        let b = inverse(pk);
        out.position_error = Some(box_image_radius(&b, r, 0));
        out.orientation_error = Some(box_image_radius(&b, r, 3));
    }
    out
}
