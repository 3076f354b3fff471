//! The one narrow scalar trait the model code is generic over.
//!
//! Every kinematic and dynamic function of pardyn takes `S: Real`, so the same code runs with
//! - `f64`, the production scalar;
//! - the dual numbers of num-dual (`Dual64`, `Dual2SVec64<N>`, nested duals; the `num-dual`
//!   feature), which carry exact derivatives through the computation (used to verify the
//!   analytic time derivatives and by the std crate's Lagrange formulation);
//! - the std crate's `Counted`, which tallies the operations performed (`pardyn ops`), and its
//!   `Jet`, forward-mode derivatives over any of these.
//!
//! The bound is what nalgebra's fixed-size products need (`Scalar + Zero + One` and the closed
//! arithmetic operators) plus the handful of functions the model uses. It deliberately does not
//! require `nalgebra::RealField`, which a counting type would have to implement in full.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

#[cfg(feature = "num-dual")]
use num_dual::DualNum;
use num_traits::{One, Zero};

use crate::math;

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

/// `f64` through [`crate::math`]: the standard library's functions with the `std` feature,
/// `libm`'s without.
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
        math::sqrt(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        math::sin_cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        math::atan2(self, x)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        math::tanh(self)
    }
}

/// The dual numbers of num-dual used by pardyn, over any inner dual number on `f64`.
#[cfg(feature = "num-dual")]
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

#[cfg(feature = "num-dual")]
real_for_dual!(
    num_dual::Dual<T> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy],
    num_dual::Dual2Vec<T, nalgebra::Const<N>> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy, const N: usize],
    num_dual::DualVec<T, nalgebra::Const<N>> => [T: DualNum<Primitive = f64> + nalgebra::Scalar + Copy, const N: usize],
);
