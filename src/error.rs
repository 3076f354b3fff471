//! Typed errors of the library: the core's [`Error`] (every variant names the leg, the field,
//! the residual), whose text-carrying variants the std crate makes, and [`with_prefix`].

pub use pardyn_core::error::*;
pub use pardyn_core::number::WithPrefix;

/// `value` with an SI prefix chosen for its size (`5.2 µm`, `0.3 mrad`), six digits at most.
pub fn with_prefix(value: f64, unit: &str) -> String {
    WithPrefix(value, unit).to_string()
}
