//! Dynamics by the generalized momentum approach (section 3 of the paper): the core's fast path
//! and breakdown by body group ([`pardyn_core::dynamics`]), and beside them
//! - [`paper`]: the paper's matrix form, I_E and V_E per body group with its equation numbers,
//!   for 6-PUS;
//! - [`batch`]: many states on all cores.

pub use pardyn_core::dynamics::*;

pub mod batch;
pub mod paper;
