//! An `f64` that counts the arithmetic performed on it: the instrument behind `pardyn ops`.
//!
//! Running the model code with `S = Counted` tallies every addition (and subtraction),
//! multiplication, division, negation, square root, sine and cosine that the code executes.
//! Each operation is also classified as *trivial* when constant folding removes it (see
//! [`Counted`]): such operations come from the model's constants and from the structural zeros
//! and units of the generic fixed-size matrix code (e.g. the zero blocks of T), which a
//! computer-algebra system would have simplified away, so the non-trivial counts are the ones
//! to compare with the paper's Maple counts. The tally is per thread.

use std::cell::Cell;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

use super::Real;

/// Operation counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: u64,
    /// Multiplications.
    pub mul: u64,
    /// Divisions.
    pub div: u64,
    /// Negations (sign changes).
    pub neg: u64,
    /// Square roots.
    pub sqrt: u64,
    /// Sines.
    pub sin: u64,
    /// Cosines.
    pub cos: u64,
    /// Four-quadrant arctangents.
    pub atan2: u64,
    /// Hyperbolic tangents (friction).
    pub tanh: u64,
}

impl OpCounts {
    /// Component-wise sum.
    pub fn plus(self, o: OpCounts) -> OpCounts {
        OpCounts {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            neg: self.neg + o.neg,
            sqrt: self.sqrt + o.sqrt,
            sin: self.sin + o.sin,
            cos: self.cos + o.cos,
            atan2: self.atan2 + o.atan2,
            tanh: self.tanh + o.tanh,
        }
    }
    /// Component-wise `self · k`.
    pub fn times(self, k: u64) -> OpCounts {
        OpCounts {
            add: self.add * k,
            mul: self.mul * k,
            div: self.div * k,
            neg: self.neg * k,
            sqrt: self.sqrt * k,
            sin: self.sin * k,
            cos: self.cos * k,
            atan2: self.atan2 * k,
            tanh: self.tanh * k,
        }
    }
}

/// All operations executed, and the non-trivial ones among them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// Every operation executed.
    pub executed: OpCounts,
    /// Operations that constant folding does not remove (see [`Counted`]).
    pub nontrivial: OpCounts,
}

impl Tally {
    /// Component-wise sum.
    pub fn plus(self, o: Tally) -> Tally {
        Tally { executed: self.executed.plus(o.executed), nontrivial: self.nontrivial.plus(o.nontrivial) }
    }
    /// Component-wise `self · k`.
    pub fn times(self, k: u64) -> Tally {
        Tally { executed: self.executed.times(k), nontrivial: self.nontrivial.times(k) }
    }
}

thread_local! {
    static TALLY: Cell<Tally> = const { Cell::new(Tally {
        executed: OpCounts { add: 0, mul: 0, div: 0, neg: 0, sqrt: 0, sin: 0, cos: 0, atan2: 0, tanh: 0 },
        nontrivial: OpCounts { add: 0, mul: 0, div: 0, neg: 0, sqrt: 0, sin: 0, cos: 0, atan2: 0, tanh: 0 },
    }) };
}

fn record(trivial: bool, f: impl Fn(&mut OpCounts)) {
    TALLY.with(|t| {
        let mut v = t.get();
        f(&mut v.executed);
        if !trivial {
            f(&mut v.nontrivial);
        }
        t.set(v);
    });
}

/// Runs `f` and returns its result with the operations it performed on [`Counted`] values
/// (on this thread). Nested calls each see their own operations.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, Tally) {
    let before = TALLY.with(Cell::get);
    TALLY.with(|t| t.set(Tally::default()));
    let r = f();
    let inside = TALLY.with(Cell::get);
    TALLY.with(|t| t.set(before.plus(inside)));
    (r, inside)
}

/// An `f64` whose arithmetic is counted (see the module docs).
///
/// A value is *fixed* when it is known without the inputs: a constant of the model, 0 or 1 of the
/// matrix code, or the result of operations on fixed values only. An operation is trivial when
/// constant folding would remove it: all its operands are fixed, or one is a fixed 0 (or a fixed
/// ±1 for a product or the divisor of a quotient). The classification is therefore structural:
/// the same for every state, whatever values the inputs take.
#[derive(Clone, Copy, Default)]
pub struct Counted {
    v: f64,
    fixed: bool,
}

impl Counted {
    /// An input (a variable): its operations are counted as non-trivial.
    pub fn var(v: f64) -> Self {
        Counted { v, fixed: false }
    }
    /// The value.
    pub fn get(self) -> f64 {
        self.v
    }
    fn is_fixed(self, c: f64) -> bool {
        self.fixed && self.v == c
    }
    fn is_fixed_unit(self) -> bool {
        self.is_fixed(1.0) || self.is_fixed(-1.0)
    }
}

impl PartialEq for Counted {
    fn eq(&self, o: &Self) -> bool {
        self.v == o.v
    }
}

impl PartialOrd for Counted {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        self.v.partial_cmp(&o.v)
    }
}

impl fmt::Debug for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.v.fmt(f)
    }
}

impl Add for Counted {
    type Output = Counted;
    #[inline]
    fn add(self, o: Counted) -> Counted {
        let both = self.fixed && o.fixed;
        record(both || self.is_fixed(0.0) || o.is_fixed(0.0), |c| c.add += 1);
        let fixed = both || (self.is_fixed(0.0) && o.fixed) || (o.is_fixed(0.0) && self.fixed);
        Counted { v: self.v + o.v, fixed }
    }
}
impl Sub for Counted {
    type Output = Counted;
    #[inline]
    fn sub(self, o: Counted) -> Counted {
        let both = self.fixed && o.fixed;
        record(both || self.is_fixed(0.0) || o.is_fixed(0.0), |c| c.add += 1);
        Counted { v: self.v - o.v, fixed: both }
    }
}
impl Mul for Counted {
    type Output = Counted;
    #[inline]
    fn mul(self, o: Counted) -> Counted {
        let zero = self.is_fixed(0.0) || o.is_fixed(0.0);
        let trivial = (self.fixed && o.fixed) || zero || self.is_fixed_unit() || o.is_fixed_unit();
        record(trivial, |c| c.mul += 1);
        Counted { v: self.v * o.v, fixed: (self.fixed && o.fixed) || zero }
    }
}
impl Div for Counted {
    type Output = Counted;
    #[inline]
    fn div(self, o: Counted) -> Counted {
        let zero = self.is_fixed(0.0);
        record((self.fixed && o.fixed) || zero || o.is_fixed_unit(), |c| c.div += 1);
        Counted { v: self.v / o.v, fixed: (self.fixed && o.fixed) || zero }
    }
}
impl Neg for Counted {
    type Output = Counted;
    #[inline]
    fn neg(self) -> Counted {
        record(self.fixed, |c| c.neg += 1);
        Counted { v: -self.v, fixed: self.fixed }
    }
}
impl AddAssign for Counted {
    #[inline]
    fn add_assign(&mut self, o: Counted) {
        *self = *self + o;
    }
}
impl SubAssign for Counted {
    #[inline]
    fn sub_assign(&mut self, o: Counted) {
        *self = *self - o;
    }
}
impl MulAssign for Counted {
    #[inline]
    fn mul_assign(&mut self, o: Counted) {
        *self = *self * o;
    }
}
impl DivAssign for Counted {
    #[inline]
    fn div_assign(&mut self, o: Counted) {
        *self = *self / o;
    }
}
impl Zero for Counted {
    fn zero() -> Self {
        Counted { v: 0.0, fixed: true }
    }
    fn is_zero(&self) -> bool {
        self.v == 0.0
    }
}
impl One for Counted {
    fn one() -> Self {
        Counted { v: 1.0, fixed: true }
    }
}

impl Real for Counted {
    #[inline]
    fn constant(value: f64) -> Self {
        Counted { v: value, fixed: true }
    }
    #[inline]
    fn value(&self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        record(self.fixed, |c| c.sqrt += 1);
        Counted { v: self.v.sqrt(), fixed: self.fixed }
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        record(self.fixed, |c| {
            c.sin += 1;
            c.cos += 1;
        });
        let (s, c) = self.v.sin_cos();
        (Counted { v: s, fixed: self.fixed }, Counted { v: c, fixed: self.fixed })
    }
    fn atan2(self, x: Self) -> Self {
        let fixed = self.fixed && x.fixed;
        record(fixed, |c| c.atan2 += 1);
        Counted { v: self.v.atan2(x.v), fixed }
    }
    fn tanh(self) -> Self {
        record(self.fixed, |c| c.tanh += 1);
        Counted { v: self.v.tanh(), fixed: self.fixed }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_what_runs_and_flags_trivial_operands() {
        let (r, t) = count(|| {
            let (a, b) = (Counted::var(2.0), Counted::var(3.0));
            let c = a * b + Counted::zero(); // 1 mul, 1 trivial add
            let d = c / Counted::one() - a; // 1 trivial div, 1 sub
            let e = Counted::constant(2.0) * Counted::constant(0.5); // folded: trivial
            (d.sqrt() * e, -d)
        });
        assert_eq!(r.0.get(), 2.0);
        assert_eq!(
            t.executed,
            OpCounts {
                add: 2,
                mul: 3, // d.sqrt() * e is trivial: e is a fixed 1
                div: 1,
                neg: 1,
                sqrt: 1,
                sin: 0,
                cos: 0,
                atan2: 0,
                tanh: 0
            }
        );
        assert_eq!(
            t.nontrivial,
            OpCounts { add: 1, mul: 1, div: 0, neg: 1, sqrt: 1, sin: 0, cos: 0, atan2: 0, tanh: 0 }
        );
        // Outside `count` the tally of the enclosing scope includes the inner one.
        let (_, outer) = count(|| {
            let (_, inner) = count(|| Counted::var(1.5) * Counted::var(2.5));
            assert_eq!(inner.executed.mul, 1);
            Counted::var(1.5) + Counted::var(2.5)
        });
        assert_eq!((outer.executed.mul, outer.executed.add), (1, 1));
    }
}
