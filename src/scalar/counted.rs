//! An `f64` that counts the arithmetic performed on it: the instrument behind `pardyn ops`.
//!
//! Running the model code with `S = Counted` tallies every addition (and subtraction),
//! multiplication, division, negation, square root, sine and cosine that the code executes.
//! Each operation is also classified as *trivial* when an operand is exactly 0 (or ±1 for a
//! product or a quotient): such operations come from structural zeros and units of the generic
//! fixed-size matrix code (e.g. the zero blocks of T) and a computer-algebra system would have
//! simplified them away, so the non-trivial counts are the ones to compare with the paper's
//! Maple counts. The tally is per thread.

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
        }
    }
}

/// All operations executed, and the non-trivial ones among them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// Every operation executed.
    pub executed: OpCounts,
    /// Operations none of whose operands is exactly 0 (or ±1 for `*` and `/`).
    pub nontrivial: OpCounts,
}

impl Tally {
    /// Component-wise sum.
    pub fn plus(self, o: Tally) -> Tally {
        Tally {
            executed: self.executed.plus(o.executed),
            nontrivial: self.nontrivial.plus(o.nontrivial),
        }
    }
    /// Component-wise `self · k`.
    pub fn times(self, k: u64) -> Tally {
        Tally {
            executed: self.executed.times(k),
            nontrivial: self.nontrivial.times(k),
        }
    }
}

thread_local! {
    static TALLY: Cell<Tally> = const { Cell::new(Tally {
        executed: OpCounts { add: 0, mul: 0, div: 0, neg: 0, sqrt: 0, sin: 0, cos: 0 },
        nontrivial: OpCounts { add: 0, mul: 0, div: 0, neg: 0, sqrt: 0, sin: 0, cos: 0 },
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
#[derive(Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Counted(pub f64);

impl fmt::Debug for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

fn is_unit(x: f64) -> bool {
    x == 1.0 || x == -1.0
}

impl Add for Counted {
    type Output = Counted;
    #[inline]
    fn add(self, o: Counted) -> Counted {
        record(self.0 == 0.0 || o.0 == 0.0, |c| c.add += 1);
        Counted(self.0 + o.0)
    }
}
impl Sub for Counted {
    type Output = Counted;
    #[inline]
    fn sub(self, o: Counted) -> Counted {
        record(self.0 == 0.0 || o.0 == 0.0, |c| c.add += 1);
        Counted(self.0 - o.0)
    }
}
impl Mul for Counted {
    type Output = Counted;
    #[inline]
    fn mul(self, o: Counted) -> Counted {
        let trivial = self.0 == 0.0 || o.0 == 0.0 || is_unit(self.0) || is_unit(o.0);
        record(trivial, |c| c.mul += 1);
        Counted(self.0 * o.0)
    }
}
impl Div for Counted {
    type Output = Counted;
    #[inline]
    fn div(self, o: Counted) -> Counted {
        record(self.0 == 0.0 || is_unit(o.0), |c| c.div += 1);
        Counted(self.0 / o.0)
    }
}
impl Neg for Counted {
    type Output = Counted;
    #[inline]
    fn neg(self) -> Counted {
        record(self.0 == 0.0, |c| c.neg += 1);
        Counted(-self.0)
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
        Counted(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}
impl One for Counted {
    fn one() -> Self {
        Counted(1.0)
    }
}

impl Real for Counted {
    #[inline]
    fn constant(value: f64) -> Self {
        Counted(value)
    }
    #[inline]
    fn value(&self) -> f64 {
        self.0
    }
    #[inline]
    fn sqrt(self) -> Self {
        record(false, |c| c.sqrt += 1);
        Counted(self.0.sqrt())
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        record(false, |c| {
            c.sin += 1;
            c.cos += 1;
        });
        let (s, c) = self.0.sin_cos();
        (Counted(s), Counted(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_what_runs_and_flags_trivial_operands() {
        let (r, t) = count(|| {
            let (a, b) = (Counted(2.0), Counted(3.0));
            let c = a * b + Counted(0.0); // 1 mul, 1 trivial add
            let d = c / Counted(1.0) - a; // 1 trivial div, 1 sub
            (d.sqrt(), -d)
        });
        assert_eq!(r.0.0, 2.0);
        assert_eq!(
            t.executed,
            OpCounts {
                add: 2,
                mul: 1,
                div: 1,
                neg: 1,
                sqrt: 1,
                sin: 0,
                cos: 0
            }
        );
        assert_eq!(
            t.nontrivial,
            OpCounts {
                add: 1,
                mul: 1,
                div: 0,
                neg: 1,
                sqrt: 1,
                sin: 0,
                cos: 0
            }
        );
        // Outside `count` the tally of the enclosing scope includes the inner one.
        let (_, outer) = count(|| {
            let (_, inner) = count(|| Counted(1.5) * Counted(2.5));
            assert_eq!(inner.executed.mul, 1);
            Counted(1.5) + Counted(2.5)
        });
        assert_eq!((outer.executed.mul, outer.executed.add), (1, 1));
    }
}
