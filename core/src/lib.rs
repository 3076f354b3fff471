//! # pardyn-core
//!
//! The kinematics and dynamics of the RCID family of 6-dof parallel manipulators (6-PUS, 6-UPS,
//! 6-RUS), after Lopes & Almeida (2008), without the standard library and without an allocator:
//! what runs inside a controller. The std crate `pardyn` (model files, analysis,
//! identification, simulation, the command line) is built on it; there is one implementation.
//!
//! - [`model::Model`]: the model as plain data; [`legs`] the leg family, [`platform`] the
//!   platform body, [`friction`] and [`drive`] the actuators'.
//! - [`kinematics`]: rotation (eq. 4), J_A (eq. 9), inverse kinematics, J_C and J_E (eqs. 5–6)
//!   and their rates, forward kinematics from a guess (Newton, at most
//!   `ForwardKinematicsOptions::max_iterations` steps).
//! - [`dynamics`]: inverse and forward dynamics on the fast path (each body's momentum rate
//!   projected through its Jacobian) and the breakdown by body group.
//! - [`control`]: one step of each feedback law (computed torque, actuator PD, impedance,
//!   feedforward), the one implementation that simulation, the control loop, Python and C call.
//! - [`scalar::Real`]: the one scalar trait every model function is generic over.
//!
//! Every function returns a [`Result`] whose [`Error`] names the leg and the value; none
//! allocates. Features: `std` (the standard library's float functions instead of `libm`'s, and
//! the error variants that carry a text), `num-dual` (the scalar trait for num-dual's dual
//! numbers).

#![no_std]
#![warn(missing_docs)]
// `!(x >= limit)` is how the checks reject NaN along with values below the limit.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "std")]
extern crate std;

pub mod control;
pub mod drive;
pub mod dynamics;
pub mod error;
pub mod friction;
pub mod kinematics;
pub mod legs;
pub mod linalg;
pub mod math;
pub mod model;
pub mod number;
pub mod platform;
pub mod scalar;

pub use dynamics::{forward_dynamics_fast, inverse_dynamics_fast};
pub use error::{Error, Result};
pub use kinematics::{PoseKinematics, RateKinematics, forward_kinematics, inverse_kinematics};
pub use legs::{Leg, LegKind};
pub use model::Model;
pub use scalar::Real;
