//! Typed errors of the library.
//!
//! Every variant names what failed: the leg (numbered 1..6 as in the paper), the field, the residual.
//! Values are reported as `f64` whatever the scalar type of the computation, so the error type is
//! free of the scalar.

use thiserror::Error;

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can go wrong in pardyn. Legs are numbered 1..6.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A model parameter is out of its physical range.
    #[error("invalid model: `{field}`: {reason}")]
    InvalidModel {
        /// The TOML key, e.g. `geometry.link_length`.
        field: &'static str,
        /// Why it is invalid, with the value.
        reason: String,
    },

    /// The model file is not valid TOML or does not fit the schema (unknown key, wrong type).
    #[error("invalid model file: {0}")]
    ModelFile(String),

    /// An input value is NaN or infinite.
    #[error("`{field}` is not finite ({value})")]
    NonFinite {
        /// The input, e.g. `pose[3]` or `tau[2]`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },

    /// The spherical joint of a leg is farther (horizontally) from its actuator axis than the link
    /// length L: inverse kinematics has no real root.
    #[error(
        "pose unreachable: leg {leg}: the platform joint is {excess:.6} m beyond the reach of the link \
         (horizontal distance to the actuator axis {distance:.6} m > L = {link_length:.6} m)"
    )]
    Unreachable {
        /// Leg 1..6.
        leg: usize,
        /// Horizontal distance of s_i from the actuator axis, m.
        distance: f64,
        /// L, m.
        link_length: f64,
        /// distance − L, m.
        excess: f64,
    },

    /// The link of a leg is (nearly) horizontal, a_iz → 0: row i of J_C blows up (leg singularity).
    #[error(
        "leg singularity: leg {leg}: the link is within {elevation:.3e} rad of the base plane \
         (a_iz/L = {elevation:.3e} < {limit:.1e})"
    )]
    LegSingular {
        /// Leg 1..6.
        leg: usize,
        /// a_iz / L (the sine of the link elevation).
        elevation: f64,
        /// The smallest a_iz / L accepted.
        limit: f64,
    },

    /// A leg's actuator position falls outside the stroke.
    #[error("pose outside the stroke: leg {leg}: l = {length:.6} m is outside [{min:.6}, {max:.6}] m")]
    OutsideStroke {
        /// Leg 1..6.
        leg: usize,
        /// l_i, m.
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

    /// The inertia matrix is not numerically positive definite (forward dynamics).
    #[error("the inertia matrix is not positive definite (Cholesky pivot ratio {pivot_ratio:.3e})")]
    SingularInertia {
        /// The failing Cholesky pivot over its diagonal entry.
        pivot_ratio: f64,
    },

    /// Forward kinematics did not converge.
    #[error(
        "forward kinematics did not converge in {iterations} iterations: residual max|l(x) - l| = {residual:.3e} m \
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
