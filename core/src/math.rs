//! The float functions the model uses, from the standard library when the `std` feature is on
//! (the std crate's build) and from `libm` without it (firmware). `abs`, `min`, `max`,
//! `signum` and `copysign` are `core`'s own methods of `f64`.
//!
//! The two that the fast path calls on every pose, [`sin_cos`] (the Euler angles) and [`atan2`]
//! (a 6-RUS crank angle), are `libm`'s in every build: the C library's pick a variant by the
//! host's processor at run time (glibc's FMA or SSE2 code), so their cost and their last bit
//! would depend on the machine, and they are dearer (counted with valgrind: 123 and 150
//! instructions against libm's 87 and 109). With them the firmware and the std crate compute
//! the same numbers bit for bit.

#[cfg(feature = "std")]
mod imp {
    /// Square root.
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    /// Arcsine.
    #[inline(always)]
    pub fn asin(x: f64) -> f64 {
        x.asin()
    }
    /// Hyperbolic tangent.
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        x.tanh()
    }
    /// Base-10 logarithm.
    #[inline(always)]
    pub fn log10(x: f64) -> f64 {
        x.log10()
    }
    /// The largest integer not above x.
    #[inline(always)]
    pub fn floor(x: f64) -> f64 {
        x.floor()
    }
    /// √(x² + y²) without overflow.
    #[inline(always)]
    pub fn hypot(x: f64, y: f64) -> f64 {
        x.hypot(y)
    }
}

#[cfg(not(feature = "std"))]
mod imp {
    /// Square root.
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
    /// Arcsine.
    #[inline(always)]
    pub fn asin(x: f64) -> f64 {
        libm::asin(x)
    }
    /// Hyperbolic tangent.
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        libm::tanh(x)
    }
    /// Base-10 logarithm.
    #[inline(always)]
    pub fn log10(x: f64) -> f64 {
        libm::log10(x)
    }
    /// The largest integer not above x.
    #[inline(always)]
    pub fn floor(x: f64) -> f64 {
        libm::floor(x)
    }
    /// √(x² + y²) without overflow.
    #[inline(always)]
    pub fn hypot(x: f64, y: f64) -> f64 {
        libm::hypot(x, y)
    }
}

pub use imp::*;

/// Sine and cosine (libm's in every build: see the module's note).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The four-quadrant arctangent of y / x (libm's in every build: see the module's note).
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// Radians to degrees.
#[inline(always)]
pub fn to_degrees(x: f64) -> f64 {
    x.to_degrees()
}
