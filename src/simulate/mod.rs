//! Forward simulation of the manipulator: the state (x, ẋ) integrated from the forward dynamics.

pub mod integrators;

pub use integrators::{State, rk4_step};
