//! The one narrow scalar trait the model code is generic over.
//!
//! Every kinematic and dynamic function of pardyn takes `S: Real`, so the same code runs with
//! - `f64`, the production scalar;
//! - the dual numbers of [`num_dual`] (`Dual64`, `Dual2SVec64<N>`, nested duals), which carry exact
//!   derivatives through the computation (used to verify the analytic time derivatives and by the
//!   Lagrange formulation in [`crate::lagrange`]);
//! - [`Counted`], which tallies the operations performed (`pardyn ops`);
//! - [`Jet`], forward-mode derivatives over any of these (the Lagrange baseline on `Counted`).
//!
//! The bound is what nalgebra's fixed-size products need (`Scalar + Zero + One` and the closed
//! arithmetic operators) plus the handful of functions the model uses. It deliberately does not
//! require `nalgebra::RealField`, which a counting type would have to implement in full.

mod counted;
mod jet;

pub use counted::{Counted, OpCounts, Tally, count};
pub use jet::Jet;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::DualNum;
use num_traits::{One, Zero};

/// A real scalar: `f64`, a dual number over `f64`, or an instrumented `f64`.
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Debug
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + 'static
{
    /// A constant (its derivative parts, if any, are zero).
    fn constant(value: f64) -> Self;
    /// The value part as an `f64`: used for branch decisions (pivoting, error checks) and to
    /// report values in errors, which are therefore free of the scalar type.
    fn value(&self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// The four-quadrant arctangent of `self / x` (the angle of the point (x, self)), in (−π, π].
    fn atan2(self, x: Self) -> Self;
    /// Hyperbolic tangent (the smoothed Coulomb friction, [`crate::friction`]).
    fn tanh(self) -> Self;
}

/// `f64` directly through std (so the production path needs no cross-crate inlining).
impl Real for f64 {
    #[inline(always)]
    fn constant(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn value(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
}

/// The dual numbers of num-dual used by pardyn, over any inner dual number on `f64`.
macro_rules! real_for_dual {
    ($($ty:ty => [$($gen:tt)*]),* $(,)?) => {$(
        impl<$($gen)*> Real for $ty {
            #[inline(always)]
            fn constant(value: f64) -> Self {
                <$ty>::from(value)
            }
            #[inline(always)]
            fn value(&self) -> f64 {
                num_dual::DualStruct::re(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                DualNum::sqrt(&self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                DualNum::sin_cos(&self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                DualNum::atan2(&self, x)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                DualNum::tanh(&self)
            }
        }
    )*};
}

real_for_dual!(
    num_dual::Dual<T> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy],
    num_dual::Dual2Vec<T, nalgebra::Const<N>> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy, const N: usize],
    num_dual::DualVec<T, nalgebra::Const<N>> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy, const N: usize],
);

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
