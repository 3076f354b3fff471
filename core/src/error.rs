//! Typed errors of the library.
//!
//! Every variant names what failed: the leg (numbered 1..6 as in the paper), the field, the residual.
//! Values are reported as `f64` whatever the scalar type of the computation, so the error type is
//! free of the scalar. The messages are written without an allocator; the three variants that
//! carry a text of their own ([`Error::InvalidModel`], [`Error::ModelFile`],
//! [`Error::InvalidInput`]: made by the std crate's model files and analysis) exist only with the
//! `std` feature: without it their [`Message`] has no values, and the core never makes them.

use core::fmt;

use thiserror::Error;

use crate::math;
use crate::number::{Readable, WithPrefix};

/// The text of the errors that carry one: a `String` with the `std` feature.
#[cfg(feature = "std")]
pub type Message = std::string::String;

/// The text of the errors that carry one: without the `std` feature there is none, and the
/// variants holding a `Message` cannot be made.
#[cfg(not(feature = "std"))]
#[derive(Debug, Clone, PartialEq)]
pub enum Message {}

#[cfg(not(feature = "std"))]
impl fmt::Display for Message {
    fn fmt(&self, _: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {}
    }
}

/// `leg 1: q = 0.0700052 m, 5.2 µm above the stroke [0, 0.07] m`.
struct StrokeMessage {
    leg: usize,
    q: f64,
    min: f64,
    max: f64,
    angular: bool,
}

impl fmt::Display for StrokeMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let StrokeMessage { leg, q, min, max, angular } = *self;
        let unit = if angular { "rad" } else { "m" };
        let (excess, side) = if q > max { (q - max, "above") } else { (min - q, "below") };
        write!(
            f,
            "pose outside the stroke: leg {leg}: q = {} {unit}, {} {side} the stroke [{}, {}] {unit} \
             (limits are met within {:e} of the span)",
            Readable(q),
            WithPrefix(excess, unit),
            Readable(min),
            Readable(max),
            crate::kinematics::STROKE_RELATIVE_TOLERANCE
        )
    }
}

/// Result alias of the library.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// What can go wrong in pardyn. Legs are numbered 1..6.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A model parameter is out of its physical range.
    #[error("invalid model: `{field}`: {reason}")]
    InvalidModel {
        /// The TOML key, e.g. `geometry.link_length` or `legs[3].rail` (leg 3).
        field: Message,
        /// Why it is invalid, with the value.
        reason: Message,
    },

    /// The model file is not valid TOML or does not fit the schema (unknown key, wrong type).
    #[error("invalid model file: {0}")]
    ModelFile(Message),

    /// An input value is NaN or infinite.
    #[error("`{field}` is not finite ({value})")]
    NonFinite {
        /// The input, e.g. `pose[3]` or `tau[2]`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },

    /// The link of a leg cannot close it: no position of the actuated joint lies at the link
    /// length L from the spherical joint, so inverse kinematics has no real root (6-PUS, 6-RUS).
    #[error(
        "pose unreachable: leg {leg}: the link (L = {} m) misses the path of its actuated joint by {} \
         (the platform joint is {} m from that path)",
        Readable(*link_length), WithPrefix(*excess, "m"), Readable(*distance)
    )]
    Unreachable {
        /// Leg 1..6.
        leg: usize,
        /// 6-PUS: the distance of s_i from the rail's line; 6-RUS: from the nearest point of the
        /// crank circle (or the farthest, when every point is nearer than L), m.
        distance: f64,
        /// L, m.
        link_length: f64,
        /// By how much L misses, m (positive).
        excess: f64,
    },

    /// A leg is at (or within a hair of) a leg singularity, where row i of J_C blows up: the link
    /// normal to the rail (6-PUS), the two crank solutions merging (6-RUS), the leg length → 0
    /// (6-UPS).
    #[error(
        "leg singularity: leg {leg}: the singularity measure is {elevation:.3e} < {limit:.1e} \
         (6-PUS: sine of the link's angle to the plane normal to the rail; 6-RUS: of the link's angle \
         to the plane of the crank and the motor axis; 6-UPS: leg length over the stroke end)"
    )]
    LegSingular {
        /// Leg 1..6.
        leg: usize,
        /// The leg's singularity measure (for the RCID a_iz / L, the sine of the link elevation).
        elevation: f64,
        /// The smallest a_iz / L accepted.
        limit: f64,
    },

    /// A leg's universal joint is locked: the leg lies (nearly) along the joint's first axis, where
    /// the spin it imposes on the leg (`leg_spin = "exact"`) has no finite rate.
    #[error(
        "universal-joint lock: leg {leg}: the leg is {:.3} deg from the joint's first axis \
         (|n x y| = {measure:.3e} < {limit:.1e})",
        math::to_degrees(math::asin(*measure))
    )]
    JointLock {
        /// Leg 1..6.
        leg: usize,
        /// |n × y|, the sine of the angle between the leg axis n and the joint's first axis y.
        measure: f64,
        /// The smallest measure accepted.
        limit: f64,
    },

    /// The platform is on the other side of the base plane from home: a mirror image that the
    /// legs cannot reach.
    #[error(
        "pose on the wrong side of the base: the platform centre is at z = {} m, home at z = {} m (the \
         base plane z_B = 0 lies between them: the legs would pass through the base)",
        Readable(*z), Readable(*home)
    )]
    BelowBase {
        /// z of the platform centre in {B}, m.
        z: f64,
        /// z of the home pose, m.
        home: f64,
    },

    /// A leg's actuator coordinate falls outside the stroke.
    #[error("{}", StrokeMessage { leg: *leg, q: *length, min: *min, max: *max, angular: *angular })]
    OutsideStroke {
        /// Leg 1..6.
        leg: usize,
        /// The coordinate is an angle (6-RUS: rad), else a length (m).
        angular: bool,
        /// q_i (m, or rad for 6-RUS).
        length: f64,
        /// Stroke start, m.
        min: f64,
        /// Stroke end, m.
        max: f64,
    },

    /// θ = ±90°: the Euler-angle representation (eq. 4) is singular and J_A (eq. 9) has no inverse.
    #[error("Euler-angle singularity: theta = {theta:.6} rad (|cos theta| = {cos_theta:.3e} < {limit:.1e})")]
    EulerSingular {
        /// θ, rad.
        theta: f64,
        /// |cos θ|.
        cos_theta: f64,
        /// The smallest |cos θ| accepted.
        limit: f64,
    },

    /// J_C (and so J_E) is (nearly) singular: a platform (forward-kinematic) singularity.
    #[error(
        "platform singularity: the Jacobian J_C is ill-conditioned (pivot ratio {pivot_ratio:.3e} < {limit:.1e}, \
         condition number of the scaled J_C {condition:.3e})"
    )]
    PlatformSingular {
        /// Smallest over largest LU pivot of the scaled J_C.
        pivot_ratio: f64,
        /// The smallest pivot ratio accepted.
        limit: f64,
        /// 2-norm condition number of J_C with its angular columns divided by r_P.
        condition: f64,
    },

    /// The pose is ill-conditioned: its conditioning index κ exceeds the bound asked for (the
    /// row commands' `--max-condition`, the analysis's 1000 by default). Near a platform
    /// singularity the actuator forces and the platform's accelerations are amplified by κ.
    #[error(
        "ill-conditioned pose: the conditioning index is {} > {} (near a platform singularity, forces and \
         accelerations are amplified by it; --max-condition raises the bound, inf removes it)",
        Readable(*condition), Readable(*limit)
    )]
    IllConditioned {
        /// κ, the 2-norm condition number of J_C with its angular columns divided by ℓ.
        condition: f64,
        /// The bound.
        limit: f64,
    },

    /// The inertia matrix is not numerically positive definite (forward dynamics).
    #[error("the inertia matrix is not positive definite (Cholesky pivot ratio {pivot_ratio:.3e})")]
    SingularInertia {
        /// The failing Cholesky pivot over its diagonal entry.
        pivot_ratio: f64,
    },

    /// The algorithm exists for another leg type only (the paper's matrix form is written for 6-PUS).
    #[error("{what} is written for {supported} models; this model is a {kind}")]
    Unsupported {
        /// The algorithm.
        what: &'static str,
        /// The types it supports.
        supported: &'static str,
        /// The model's type.
        kind: &'static str,
    },

    /// A quantity of the computation overflows f64 (an input far beyond any mechanism's size).
    #[error("overflow: leg {leg}: {quantity} is {value} (an input is too large for the computation in f64)")]
    Overflow {
        /// Leg 1..6.
        leg: usize,
        /// What overflowed.
        quantity: &'static str,
        /// Its value (infinite or NaN).
        value: f64,
    },

    /// A result came out NaN or infinite from finite inputs: a product of them overflowed f64
    /// (a rate of 1e200 squared). Names the result and the input of largest magnitude.
    #[error(
        "`{output}[{index}]` came out as {value}: the inputs overflow f64 (the largest is `{input}[{input_index}]` = {largest:e})"
    )]
    ResultOverflow {
        /// The result, e.g. `tau` or `acceleration`.
        output: &'static str,
        /// Its component, 0-based.
        index: usize,
        /// Its value (infinite or NaN).
        value: f64,
        /// The input holding the value of largest magnitude, e.g. `velocity`.
        input: &'static str,
        /// That value's component, 0-based.
        input_index: usize,
        /// That value.
        largest: f64,
    },

    /// An argument of a computation is out of its range (a grid of no cells, a step that is not a
    /// length).
    #[error("`{name}`: {reason}")]
    InvalidInput {
        /// The argument, as the caller names it (`cells`, `step`).
        name: &'static str,
        /// What is wrong, with the value.
        reason: Message,
    },

    /// Forward kinematics did not converge.
    #[error(
        "forward kinematics did not converge in {iterations} iterations: residual max|q(x) - q| = {residual:.3e} m \
         (tolerance {tolerance:.1e} m)"
    )]
    NotConverged {
        /// Newton iterations performed.
        iterations: usize,
        /// Infinity norm of the leg-length residual at the last iterate, m.
        residual: f64,
        /// The residual asked for, m.
        tolerance: f64,
    },
}
