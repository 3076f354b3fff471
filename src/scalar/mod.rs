//! The one narrow scalar trait the model code is generic over ([`Real`], from the core), and the
//! std crate's instrumented scalars:
//! - [`Counted`], which tallies the operations performed (`pardyn ops`);
//! - [`Jet`], forward-mode derivatives over any scalar (the Lagrange baseline on `Counted`).
//!
//! `f64` and the dual numbers of [`num_dual`] implement [`Real`] in the core.

mod counted;
mod jet;

pub use counted::{Counted, OpCounts, Tally, count};
pub use jet::Jet;
pub use pardyn_core::scalar::*;

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn dual_numbers_carry_exact_derivatives_through_the_trait() {
        // d/dx sqrt(x) sin(x) at x = 0.7, by the trait methods only.
        fn f<S: Real>(x: S) -> S {
            x.sqrt() * x.sin_cos().0
        }
        let x = 0.7_f64;
        let y = f(Dual64::new(x, 1.0));
        let expected = 0.5 / x.sqrt() * x.sin() + x.sqrt() * x.cos();
        assert_eq!(y.value(), f(x));
        assert!((y.eps - expected).abs() < 1e-15);
    }
}
