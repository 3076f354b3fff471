//! Forward-mode derivatives in N directions at once, over any [`Real`].
//!
//! num-dual's dual numbers are used wherever the scalar underneath is `f64`. Its `Dual<T>`
//! requires `T: DualNum`, a trait of some forty functions (exponentials, Bessel functions…) that
//! the operation counter does not and should not provide, so the Lagrange (Koditschek) baseline,
//! which must run on the counter to be counted, differentiates with this small type instead:
//! a value and N partial derivatives, with the usual rules.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

use super::Real;

/// `re + Σ_k eps[k] ε_k` with ε_j ε_k = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<S: Real, const N: usize> {
    /// Value.
    pub re: S,
    /// Partial derivatives.
    pub eps: [S; N],
}

impl<S: Real, const N: usize> Jet<S, N> {
    /// The variable `k`: value `re`, ∂/∂x_k = 1.
    pub fn variable(re: S, k: usize) -> Self {
        let mut eps = [S::zero(); N];
        eps[k] = S::one();
        Jet { re, eps }
    }
    /// A value with zero derivatives.
    pub fn from_value(re: S) -> Self {
        Jet { re, eps: [S::zero(); N] }
    }
    fn chain(self, re: S, d: S) -> Self {
        Jet { re, eps: self.eps.map(|e| e * d) }
    }
}

impl<S: Real, const N: usize> Add for Jet<S, N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(o.eps) {
            *e += oe;
        }
        Jet { re: self.re + o.re, eps }
    }
}
impl<S: Real, const N: usize> Sub for Jet<S, N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(o.eps) {
            *e -= oe;
        }
        Jet { re: self.re - o.re, eps }
    }
}
impl<S: Real, const N: usize> Mul for Jet<S, N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(o.eps) {
            *e = *e * o.re + self.re * oe;
        }
        Jet { re: self.re * o.re, eps }
    }
}
impl<S: Real, const N: usize> Div for Jet<S, N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let inv = S::one() / o.re;
        let q = self.re * inv;
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(o.eps) {
            *e = (*e - q * oe) * inv;
        }
        Jet { re: q, eps }
    }
}
impl<S: Real, const N: usize> Neg for Jet<S, N> {
    type Output = Self;
    fn neg(self) -> Self {
        Jet { re: -self.re, eps: self.eps.map(|e| -e) }
    }
}
impl<S: Real, const N: usize> AddAssign for Jet<S, N> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<S: Real, const N: usize> SubAssign for Jet<S, N> {
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<S: Real, const N: usize> MulAssign for Jet<S, N> {
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<S: Real, const N: usize> DivAssign for Jet<S, N> {
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}
impl<S: Real, const N: usize> Zero for Jet<S, N> {
    fn zero() -> Self {
        Self::from_value(S::zero())
    }
    fn is_zero(&self) -> bool {
        self.re.value() == 0.0 && self.eps.iter().all(|e| e.value() == 0.0)
    }
}
impl<S: Real, const N: usize> One for Jet<S, N> {
    fn one() -> Self {
        Self::from_value(S::one())
    }
}

impl<S: Real, const N: usize> Real for Jet<S, N> {
    fn constant(value: f64) -> Self {
        Self::from_value(S::constant(value))
    }
    fn value(&self) -> f64 {
        self.re.value()
    }
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, S::constant(0.5) / r)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        self.chain(t, S::one() - t * t)
    }
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy − y dx) / (x² + y²)
        let inv = S::one() / (x.re * x.re + self.re * self.re);
        let (a, b) = (x.re * inv, self.re * inv);
        let mut eps = self.eps;
        for (e, (dy, dx)) in eps.iter_mut().zip(self.eps.iter().zip(x.eps.iter())) {
            *e = a * *dy - b * *dx;
        }
        Jet { re: self.re.atan2(x.re), eps }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{DualNum, DualSVec64};

    #[test]
    fn partials_agree_with_num_dual() {
        // f(x, y) = sqrt(x) sin(y) / (x + y) − x y, against num-dual's vector dual numbers.
        fn f<S: Real>(x: S, y: S) -> S {
            x.sqrt() * y.sin_cos().0 / (x + y) - x * y
        }
        let (x, y) = (0.7, 1.9);
        let j = f(Jet::<f64, 2>::variable(x, 0), Jet::variable(y, 1));
        let xd = DualSVec64::<2>::from_re(x).derivative(0);
        let yd = DualSVec64::<2>::from_re(y).derivative(1);
        let r = xd.sqrt() * yd.sin() / (xd + yd) - xd * yd;
        let grad = r.eps.unwrap_generic(nalgebra::Const::<2>, nalgebra::U1);
        assert!((j.re - r.re).abs() < 1e-15);
        assert!((j.eps[0] - grad[0]).abs() < 1e-14 && (j.eps[1] - grad[1]).abs() < 1e-14);
    }
}
