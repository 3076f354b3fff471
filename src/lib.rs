//! # pardyn
//!
//! Kinematics and dynamics of the RCID family of 6-dof parallel manipulators, following
//! Lopes & Almeida (2008), "Dynamic Model of a 6-dof Parallel Manipulator Using the Generalized
//! Momentum Approach". Six vertical linear actuators fixed to the base carry, through universal
//! joints, six fixed-length links that hold the payload platform by spherical joints.
//!
//! ## Layout
//! The kinematics and dynamics are the `no_std` core's ([`pardyn_core`]), re-exported here under
//! the same paths; this crate adds the model files, the analysis, identification, simulation,
//! the control loop and the command line.
//! - [`model`]: the validated, immutable [`Model`] and its TOML description [`ModelSpec`].
//! - [`kinematics`]: rotation (eq. 4), J_A (eq. 9), inverse and forward kinematics, J_C and J_E
//!   (eqs. 5–6) and their exact time derivatives.
//! - [`dynamics`]: one module per body group (platform, actuators, link translation, link
//!   rotation) and gravity, each giving its equivalent virtual platform; [`inverse_dynamics`]
//!   (eq. 27) and [`forward_dynamics`]. Scratch lives in a [`Workspace`]; the algorithms are free
//!   functions `f(&model, &mut workspace, state…)`.
//! - [`lagrange`]: an independent formulation (energies and Euler–Lagrange equations by automatic
//!   differentiation) used to verify the generalized-momentum model.
//! - [`scalar::Real`]: every model function is generic over it (f64, dual numbers).
//!
//! ## Notation
//! | code | paper | meaning |
//! |---|---|---|
//! | `x` | ᴮx_P\|_B\|E | pose [x, y, z, ψ, θ, φ]: position of P in {B} (m) and Euler angles (rad) |
//! | `x_dot`, `x_ddot` | ẋ, ẍ | its first and second time derivatives |
//! | `b_r_p` | ᴮR_P | rotation of {P} in {B}, R_z(ψ) R_y(θ) R_x(φ) (eq. 4) |
//! | `j_a` | J_A | Euler rates → angular velocity in {B} (eq. 9) |
//! | `t()` | T | diag(𝟙, J_A) (eq. 23) |
//! | `b_p_i[i]` | ᴾp_i\|_B | platform joint point relative to P, in {B} |
//! | `b_a_i[i]` | a_i | link vector, universal → spherical joint, in {B}, \|a_i\| = L |
//! | `l` | l | actuator positions (m) |
//! | `j_c`, `j_e` | J_C, J_E | l̇ = J_C [v; ω] = J_E ẋ (eqs. 5–6) |
//! | `b_v_p`, `b_w_p` | ᴮv_P, ᴮω_P | platform linear and angular velocity in {B} |
//! | `i_e`, `v_e`, `g_e` | I_E, V_E, G_E | inertia, Coriolis/centripetal matrices, gravity (Euler system) |
//! | `tau` | τ | actuator forces along +z_B (N) |
//!
//! Frames: {B} at the base centroid, z_B towards the platform; {P} at the platform centroid,
//! z_P away from the base. Legs are numbered 1..6 in messages and indexed 0..5 in arrays.
//! All quantities are SI (m, kg, s, rad, N).
//!
//! ## Example
//! ```
//! use nalgebra::Vector6;
//! use pardyn::{Model, Workspace, inverse_dynamics};
//!
//! let model = Model::rcid();
//! let mut ws = Workspace::<f64>::new(&model);
//! let x = model.home_pose();
//! let zero = Vector6::zeros();
//! let forces = inverse_dynamics(&model, &mut ws, &x, &zero, &zero, None).unwrap();
//! // At rest at home each actuator carries one sixth of the moving weight: 2.943 N.
//! assert!((forces.tau[0] - 2.943).abs() < 1e-9);
//! ```

#![warn(missing_docs)]
// `!(x >= limit)` is how the checks reject NaN along with values below the limit.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use pardyn_core::{friction, legs, linalg, math, platform, with_legs};

pub mod analysis;
pub mod control_loop;
pub mod drive;
pub mod dynamics;
pub mod effort;
pub mod error;
pub mod identification;
pub mod kinematics;
pub mod lagrange;
pub mod mjcf;
pub mod model;
pub mod number;
pub mod plant;
pub mod protocol;
pub mod realtime;
pub mod scalar;
pub mod scene;
pub mod setpoint;
pub mod simulate;
pub mod task_space;
pub mod trajectory;
pub mod udp;

pub use dynamics::paper::{EquationOfMotion, equation_of_motion};
pub use dynamics::{
    ActuatorForces, Workspace, forward_dynamics, forward_dynamics_fast, inverse_dynamics,
    inverse_dynamics_fast,
};
pub use error::{Error, Result};
pub use kinematics::{PoseKinematics, RateKinematics, forward_kinematics, inverse_kinematics};
pub use legs::{Leg, LegKind};
pub use model::{Model, ModelSpec};
pub use scalar::Real;
