//! A predictor–corrector path tracker for square polynomial systems over ℂ⁸, and the two
//! homotopies the assembly modes use: total degree (from x_k² = 1) and parameter (from a generic
//! instance whose 40 solutions are known).
//!
//! No crate offers homotopy continuation for Rust (the field's tools are Bertini, HomotopyContinuation.jl
//! and PHCpack, none callable from here), so the tracker is written for this one job: a fourth-order
//! Runge–Kutta predictor on dx/ds = −H_x⁻¹ H_s, Newton correctors, a step halved on failure and
//! doubled after three successes.

use nalgebra::{Complex, SMatrix, SVector};

/// ℂ.
pub type C = Complex<f64>;
/// A point of ℂ⁸.
pub type Point = SVector<C, 8>;
/// An 8 × 8 complex matrix.
pub type Jac = SMatrix<C, 8, 8>;

/// A homotopy H(x, s), s ∈ [0, 1]: its value, its Jacobian in x, and ∂H/∂s.
pub trait Homotopy {
    /// (H, H_x, H_s) at (x, s).
    fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point);
}

/// The largest step in s.
const MAX_STEP: f64 = 0.3;
/// The first step in s.
const FIRST_STEP: f64 = 0.1;
/// The smallest step in s before a path is given up.
const MIN_STEP: f64 = 1e-11;
/// Newton iterations of a corrector.
const CORRECTOR_ITERATIONS: usize = 3;
/// A corrector converges when its step is below this fraction of 1 + |x|. Along the path this
/// only keeps the point near the path (the ends are refined to the rounding level afterwards):
/// from 1e-8, the correctors' third Newton iteration was mostly spent below 1e-6, and 1e-6 gives
/// the same real modes on 550 random instances and the presets, for 19 % fewer instructions.
const CORRECTOR_TOLERANCE: f64 = 1e-6;
/// A path whose point grows past this norm in the end game ([`END_GAME`]) is diverging (a
/// solution at infinity).
const DIVERGENCE: f64 = 1e7;
/// Newton iterations at s = 1.
const FINAL_ITERATIONS: usize = 12;

/// Where a path ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// At a finite point at s = 1.
    Finite(Point),
    /// It went to infinity, or its step collapsed within [`END_ZONE`] of s = 1 (a solution at
    /// infinity or a multiple root of a special instance), or within [`END_GAME`] of it with
    /// its norm growing at least like (1 − s)^(−[`DIVERGING_POWER`]) (on its way to infinity).
    Infinite,
    /// Its step collapsed before the end zone (it came too near another path).
    Failed,
}

/// The last stretch of s where a collapsing step means the path's end is at infinity or
/// singular, not a tracking failure.
pub const END_ZONE: f64 = 1e-4;

/// The last stretch of s where a path's growth is watched: a path to a finite end barely moves
/// there (its point is a convergent series in 1 − s), one to infinity grows like (1 − s)^(−k).
pub const END_GAME: f64 = 1e-2;

/// The power p of a path whose step collapses in the end game, |x| ∝ (1 − s)^(−p) between its
/// entry and the collapse, from which it counts as going to infinity. A path to a finite end,
/// even a multiple one, has p → 0; one to infinity has p = k/c ≥ 1/c (c its winding number).
/// The symmetric presets' paths to infinity collapse at 1 − s ≈ 3e-4 to 3e-3 with p ≈ 1 to 1.5;
/// a path with a smaller p is not called infinite here, only tracked again.
pub const DIVERGING_POWER: f64 = 0.5;

/// The factor by which 1 − s must have shrunk since the end game's entry for the power to be
/// estimated.
const POWER_SPAN: f64 = 2.0;

/// Whether a path whose step collapsed at (s, |x|) after entering the end game at (s₀, |x₀|)
/// grows like a path to infinity: log(|x| / |x₀|) ≥ p log((1 − s₀) / (1 − s)).
fn diverging(entry: Option<(f64, f64)>, s: f64, n: f64) -> bool {
    entry.is_some_and(|(s0, n0)| {
        let span = (1.0 - s0) / (1.0 - s);
        span >= POWER_SPAN && (n / n0).ln() >= DIVERGING_POWER * span.ln()
    })
}

/// The LU factors of a Jacobian, P J = L U, by Gaussian elimination with partial pivoting on
/// |re| + |im| (nalgebra's LU pivots on the modulus, a square root per candidate, and its
/// checked indexing costs twice as much here): one factorization serves the tangent and the
/// Newton step at a point.
#[derive(Debug, Clone, Copy)]
struct Lu {
    /// Row-major: U on and above the diagonal, L's multipliers below it (unit diagonal).
    a: [[C; 8]; 8],
    /// Row k of the factors is row `perm[k]` of J.
    perm: [usize; 8],
}

/// |re| + |im|, the pivoting size.
fn size(c: C) -> f64 {
    c.re.abs() + c.im.abs()
}

impl Lu {
    /// The factors, or `None` when a pivot is below 1e-15 of J's largest entry (singular to
    /// working precision).
    fn of(j: &Jac) -> Option<Lu> {
        let mut a = [[C::from(0.0); 8]; 8];
        let mut scale = 0.0f64;
        for (r, row) in a.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = j[(r, c)];
                scale = scale.max(size(*v));
            }
        }
        let mut perm = [0, 1, 2, 3, 4, 5, 6, 7];
        for k in 0..8 {
            let mut p = k;
            for r in k + 1..8 {
                if size(a[r][k]) > size(a[p][k]) {
                    p = r;
                }
            }
            if !(size(a[p][k]) > 1e-300 + 1e-15 * scale) {
                return None;
            }
            a.swap(p, k);
            perm.swap(p, k);
            let (top, rest) = a.split_at_mut(k + 1);
            let pivot = &top[k];
            let inv = C::from(1.0) / pivot[k];
            for row in rest.iter_mut() {
                let f = row[k] * inv;
                row[k] = f;
                for (v, p) in row[k + 1..].iter_mut().zip(&pivot[k + 1..]) {
                    *v -= f * p;
                }
            }
        }
        Some(Lu { a, perm })
    }

    /// J⁻¹ b.
    fn solve(&self, b: &Point) -> Point {
        let mut x = [C::from(0.0); 8];
        for k in 0..8 {
            let row = &self.a[k];
            x[k] = (0..k).fold(b[self.perm[k]], |v, c| v - row[c] * x[c]);
        }
        for k in (0..8).rev() {
            let row = &self.a[k];
            x[k] = (k + 1..8).fold(x[k], |v, c| v - row[c] * x[c]) / row[k];
        }
        Point::from(x)
    }
}

/// J⁻¹ b, or `None` when J is singular to working precision.
#[cfg(test)]
fn solve(j: &Jac, b: &Point) -> Option<Point> {
    Lu::of(j).map(|lu| lu.solve(b))
}

fn norm(x: &Point) -> f64 {
    x.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt()
}

/// The tangent dx/ds = −H_x⁻¹ H_s.
fn tangent(h: &impl Homotopy, x: &Point, s: f64) -> Option<Point> {
    let (_, j, hs) = h.eval(x, s);
    Lu::of(&j).map(|lu| -lu.solve(&hs))
}

/// Newton at fixed s: the corrected point, if it converges within `iterations`, and the tangent
/// there (from the last iteration's factors, at a point within `tolerance` of it).
fn correct(
    h: &impl Homotopy,
    x: &Point,
    s: f64,
    iterations: usize,
    tolerance: f64,
) -> Option<(Point, Point)> {
    let mut x = *x;
    for _ in 0..iterations {
        let (f, j, hs) = h.eval(&x, s);
        let lu = Lu::of(&j)?;
        let dx = lu.solve(&f);
        x -= dx;
        if norm(&dx) <= tolerance * (1.0 + norm(&x)) {
            return Some((x, -lu.solve(&hs)));
        }
    }
    None
}

/// The classical fourth-order Runge–Kutta step of dx/ds = −H_x⁻¹ H_s from (x, s) over `step`,
/// with `k1` the tangent at (x, s): its error is O(step⁵), which the correctors then remove.
fn predict(h: &impl Homotopy, x: &Point, k1: &Point, s: f64, step: f64) -> Option<Point> {
    let k2 = tangent(h, &(x + k1 * C::from(step / 2.0)), s + step / 2.0)?;
    let k3 = tangent(h, &(x + k2 * C::from(step / 2.0)), s + step / 2.0)?;
    let k4 = tangent(h, &(x + k3 * C::from(step)), s + step)?;
    Some(x + (k1 + k2 * C::from(2.0) + k3 * C::from(2.0) + k4) * C::from(step / 6.0))
}

/// Tracks the path of H from `start` at s = 0 to s = 1, with at most `max_step` in s.
pub fn track(h: &impl Homotopy, start: &Point, max_step: f64) -> End {
    let mut x = *start;
    let Some(mut k1) = tangent(h, &x, 0.0) else { return End::Failed };
    let mut s = 0.0;
    let mut ds = FIRST_STEP.min(max_step);
    let mut successes = 0;
    // Where the path entered the end game, (s, |x|).
    let mut entry: Option<(f64, f64)> = None;
    while s < 1.0 {
        let step = ds.min(1.0 - s);
        let predicted = predict(h, &x, &k1, s, step);
        match predicted.and_then(|p| correct(h, &p, s + step, CORRECTOR_ITERATIONS, CORRECTOR_TOLERANCE)) {
            Some((next, tangent)) => {
                x = next;
                k1 = tangent;
                s += step;
                successes += 1;
                if successes >= 3 {
                    ds = (ds * 2.0).min(max_step);
                    successes = 0;
                }
                // Past DIVERGENCE in the end game, the path goes to infinity. Before it, the point
                // may only pass near the chart's a·e = 0: it is tracked on, and if its step
                // collapses there it is lost and tracked again in another chart.
                if s >= 1.0 - END_GAME {
                    let n = norm(&x);
                    if n > DIVERGENCE {
                        return End::Infinite;
                    }
                    entry.get_or_insert((s, n));
                }
            }
            None => {
                ds /= 2.0;
                successes = 0;
                if ds < MIN_STEP {
                    let diverging = diverging(entry, s, norm(&x));
                    return if s > 1.0 - END_ZONE || diverging { End::Infinite } else { End::Failed };
                }
            }
        }
    }
    // Where the last Newton iterations stall (a near-singular end), the tracked point stands and
    // the caller's refinement and certification decide.
    End::Finite(correct(h, &x, 1.0, FINAL_ITERATIONS, 1e-14).map_or(x, |c| c.0))
}

/// The default largest step in s.
pub fn default_max_step() -> f64 {
    MAX_STEP
}

#[cfg(test)]
mod tests {
    use super::*;

    /// H(x, s) = x_k² − (1 + k s²): its path from x = 1 is x_k = √(1 + k s²), known in closed
    /// form, and its tangent k s / x_k depends on s itself, as a parameter homotopy's does.
    struct Roots;

    impl Homotopy for Roots {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            let k = |i: usize| C::from(i as f64 + 1.0);
            let f = Point::from_fn(|i, _| x[i] * x[i] - (C::from(1.0) + k(i) * s * s));
            let j = Jac::from_fn(|r, c| if r == c { x[r] * 2.0 } else { C::from(0.0) });
            (f, j, Point::from_fn(|i, _| -k(i) * 2.0 * s))
        }
    }

    fn on_path(s: f64) -> Point {
        Point::from_fn(|i, _| C::from((1.0 + (i as f64 + 1.0) * s * s).sqrt()))
    }

    /// One step's error against the path: O(step⁵), so halving the step divides it by 2⁵ = 32
    /// up to the next term; below 20, the predictor is of lower order.
    const FIFTH_ORDER_RATIO: f64 = 20.0;

    #[test]
    fn solve_gives_the_solution_and_refuses_a_matrix_singular_to_working_precision() {
        // Diagonally dominant once its rows are reversed: elimination must swap every row.
        let j = Jac::from_fn(|r, c| {
            let r = 7 - r;
            C::new(if r == c { 3.0 } else { 0.2 * (r as f64 - c as f64) }, 0.1 * r as f64)
        });
        let b = Point::from_fn(|i, _| C::new(1.0 + i as f64, -0.5));
        let x = solve(&j, &b).expect("a regular matrix");
        assert!((j * x - b).iter().all(|c| c.norm() < 1e-13), "J x = b");
        // Row 7 a combination of rows 0 and 1 up to 1e-17 of the matrix's size.
        let mut s = j;
        let row = j.row(0) * C::from(0.5) + j.row(1) * C::new(0.0, 2.0);
        s.set_row(7, &row);
        s[(7, 7)] += C::from(1e-17);
        assert_eq!(solve(&s, &b), None);
    }

    #[test]
    fn the_predictor_is_fourth_order() {
        let s0 = 0.3;
        let error = |step: f64| {
            let k1 = tangent(&Roots, &on_path(s0), s0).expect("a regular path");
            let p = predict(&Roots, &on_path(s0), &k1, s0, step).expect("a regular path");
            (p - on_path(s0 + step)).iter().map(|c| c.norm()).fold(0.0, f64::max)
        };
        let (coarse, fine) = (error(0.02), error(0.01));
        assert!(coarse > 0.0 && coarse / fine > FIFTH_ORDER_RATIO, "errors {coarse:e} and {fine:e}");
        // And a whole track lands on the path's end, √(1 + k), to the final Newton iterations' level.
        let End::Finite(x) = track(&Roots, &on_path(0.0), default_max_step()) else {
            panic!("the path ends")
        };
        for i in 0..8 {
            assert!((x[i] - C::from((2.0 + i as f64).sqrt())).norm() < 1e-14, "{i}: {}", x[i]);
        }
    }

    /// [`Roots`] that records every s it is evaluated at.
    struct Logged(std::cell::RefCell<Vec<f64>>);

    impl Homotopy for Logged {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            self.0.borrow_mut().push(s);
            Roots.eval(x, s)
        }
    }

    /// No step is longer than the largest step: the predictor's stages stand at s, s + h/2 and
    /// s + h, so between any two points a track evaluates there is at most half of it, however
    /// often the step has doubled along the smooth path (a step doubled past the bound passes the
    /// accuracy tests on smooth paths and jumps between paths on real instances).
    #[test]
    fn the_step_never_exceeds_the_largest_step() {
        for max_step in [0.05, default_max_step()] {
            let logged = Logged(Default::default());
            let End::Finite(_) = track(&logged, &on_path(0.0), max_step) else { panic!("the path ends") };
            let mut s = logged.0.into_inner();
            s.sort_by(f64::total_cmp);
            s.dedup();
            let gap = s.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            assert!(
                gap <= max_step / 2.0 + 1e-12,
                "a gap of {gap} between evaluations at max_step {max_step}"
            );
            assert_eq!(s.last(), Some(&1.0));
        }
    }

    /// The end game's power test on closed-form norms from the entry at 1 − s = 1e-2 to a
    /// collapse at 1e-3: a path to infinity like 1/(1 − s) (p = 1) or like (1 − s)^(−1/2) (the
    /// smallest power counted) diverges; a path converging to a finite end, or to a multiple one
    /// as √(1 − s), does not; nor does anything over too short a span, or before the end game.
    #[test]
    fn the_end_game_tells_a_path_to_infinity_from_a_finite_one() {
        let entry = Some((1.0 - 1e-2, 3.0));
        let at = |one_minus_s: f64, n: f64| diverging(entry, 1.0 - one_minus_s, n);
        assert!(at(1e-3, 30.0), "1/(1 - s)");
        assert!(at(1e-3, 3.0 * 10f64.sqrt() * (1.0 + 1e-9)), "(1 - s)^(-1/2)");
        assert!(!at(1e-3, 3.0 * 10f64.sqrt() * (1.0 - 1e-9)), "just below the power");
        assert!(!at(1e-3, 3.0 * (1.0 + 0.05)), "a finite end");
        assert!(!at(1e-3, 3.0 * (1.0 + (1e-3f64).sqrt())), "a multiple root");
        assert!(!at(0.6e-2, 300.0), "a span shorter than POWER_SPAN");
        assert!(!diverging(None, 1.0 - 1e-3, 300.0), "no entry into the end game");
    }

    /// H(x, s) = x − (1 + r s) with H_x singular beyond s = `at`: the path x = 1 + r s is
    /// smooth, but every step that reaches past the wall fails, so the step collapses just
    /// before it.
    struct Wall {
        at: f64,
        rate: f64,
    }

    /// A wall at `at` on the path x = 1 + s.
    fn wall_at(at: f64) -> Wall {
        Wall { at, rate: 1.0 }
    }

    impl Homotopy for Wall {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            let j = if s > self.at { Jac::zeros() } else { Jac::identity() };
            (
                x - Point::from_element(C::from(1.0 + self.rate * s)),
                j,
                Point::from_element(C::from(-self.rate)),
            )
        }
    }

    /// H(x, s) = x − 1/(1 − s) with H_x singular beyond s = `.0`: a path to infinity whose
    /// step collapses at the wall.
    struct Pole(f64);

    impl Homotopy for Pole {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            let j = if s > self.0 { Jac::zeros() } else { Jac::identity() };
            let r = 1.0 / (1.0 - s);
            (x - Point::from_element(C::from(r)), j, Point::from_element(C::from(-r * r)))
        }
    }

    /// A path growing like 1/(1 − s) whose step collapses in the end game but before the end
    /// zone goes to infinity: its growth since the end game's entry tells it (a path that does
    /// not grow and collapses there is a failure, below).
    #[test]
    fn a_path_growing_through_the_end_game_goes_to_infinity() {
        let wall = 1.0 - 10.0 * END_ZONE;
        assert!(wall < 1.0 - END_ZONE && wall > 1.0 - END_GAME / POWER_SPAN);
        let start = Point::from_element(C::from(1.0));
        assert_eq!(track(&Pole(wall), &start, default_max_step()), End::Infinite);
        assert_eq!(track(&wall_at(wall), &start, default_max_step()), End::Failed);
    }

    /// H(x, s) = x − r(s) with r = A / ((s − 1/2)² + w²), w = 0.05, peaking at 1e8 at s = 1/2
    /// and above [`DIVERGENCE`] for |s − 1/2| < 0.15, wider than the largest step: a path that
    /// passes a chart's a·e = 0 mid-path grows so and comes back.
    struct Bump;

    impl Bump {
        const W2: f64 = 0.05 * 0.05;
        const A: f64 = 1e8 * Self::W2;
        fn r(s: f64) -> f64 {
            Self::A / ((s - 0.5).powi(2) + Self::W2)
        }
    }

    impl Homotopy for Bump {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            let d = (s - 0.5).powi(2) + Self::W2;
            let r_s = -2.0 * Self::A * (s - 0.5) / (d * d);
            (
                x - Point::from_element(C::from(Self::r(s))),
                Jac::identity(),
                Point::from_element(C::from(-r_s)),
            )
        }
    }

    /// Growth past [`DIVERGENCE`] means infinity only in the end game: the bump is tracked
    /// through to its finite end (it was taken for a path to infinity, and a finite solution
    /// lost, when any point past the norm was), and a pole at s = 1 with no wall before it is
    /// a path to infinity.
    #[test]
    fn only_growth_in_the_end_game_is_a_path_to_infinity() {
        let start = Point::from_element(C::from(Bump::r(0.0)));
        assert!(norm(&start) < DIVERGENCE && norm(&start) * 100.0 > DIVERGENCE);
        match track(&Bump, &start, default_max_step()) {
            End::Finite(x) => {
                let end = Point::from_element(C::from(Bump::r(1.0)));
                assert!((x - end).norm() <= 1e-12 * end.norm(), "{x}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(track(&Pole(2.0), &Point::from_element(C::from(1.0)), default_max_step()), End::Infinite);
    }

    /// A collapse within the end zone is a path's end at infinity or at a singular root (lost,
    /// not failed, and not tracked again in every attempt), even where the point does not grow;
    /// one before it is a failure; with no wall the path ends where it should.
    #[test]
    fn a_collapse_in_the_end_zone_is_an_end_and_one_before_it_a_failure() {
        let start = Point::from_element(C::from(1.0));
        assert_eq!(track(&wall_at(1.0 - END_ZONE / 2.0), &start, default_max_step()), End::Infinite);
        assert_eq!(track(&wall_at(1.0 - 2.0 * END_ZONE), &start, default_max_step()), End::Failed);
        assert_eq!(track(&wall_at(0.5), &start, default_max_step()), End::Failed);
        // Growing fourfold between the first step and a collapse at s = 0.8, before the end
        // game: a failure, not a path to infinity (only growth within the end game counts).
        assert_eq!(track(&Wall { at: 0.8, rate: 9.0 }, &start, default_max_step()), End::Failed);
        match track(&wall_at(2.0), &start, default_max_step()) {
            End::Finite(x) => assert!((x - Point::from_element(C::from(2.0))).norm() < 1e-12, "{x}"),
            other => panic!("{other:?}"),
        }
    }

    /// H(x, s) = x + x³ − (1 − s) at s = 1: the root is the origin, where the corrector's
    /// tolerance is absolute ([`CORRECTOR_TOLERANCE`] of 1 + |x|); one Newton step from 1e-9
    /// moves by 1e-9, within it, and is accepted, where a purely relative test (of |x|, about 0
    /// after the step) would ask for another.
    struct Cubic;

    impl Homotopy for Cubic {
        fn eval(&self, x: &Point, s: f64) -> (Point, Jac, Point) {
            let f = Point::from_fn(|i, _| x[i] + x[i] * x[i] * x[i] - C::from(1.0 - s));
            let j = Jac::from_fn(|r, c| if r == c { C::from(1.0) + x[r] * x[r] * 3.0 } else { C::from(0.0) });
            (f, j, Point::from_element(C::from(1.0)))
        }
    }

    #[test]
    fn the_corrector_stops_near_the_origin_on_its_absolute_tolerance() {
        let (x, _) = correct(&Cubic, &Point::from_element(C::from(1e-9)), 1.0, 1, CORRECTOR_TOLERANCE)
            .expect("converged at the first step");
        assert!(x.norm() < 1e-25, "{x}");
        let far = correct(&Cubic, &Point::from_element(C::from(0.5)), 1.0, 1, CORRECTOR_TOLERANCE);
        assert!(far.is_none(), "one step from 0.5 is not converged");
    }
}
