//! Tabulated trajectories (`trajectory::Table`, what a CSV trajectory becomes) against their
//! definitions: with rates and accelerations, the quintic Hermite interpolant is exact on quintic
//! motions; with poses alone, the natural cubic spline is the piecewise cubic that passes through
//! the rows, is C² at every knot and has no acceleration at its ends.

use nalgebra::Vector6;
use pardyn::trajectory::{Table, Trajectory};
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// The Hermite interpolant of a quintic is the quintic itself: what differs is rounding, of the
/// coefficients' sums (about 1e-15 of the motion's size) divided by h and h² for the rates
/// (h ≥ 0.05 s here): 1e-11 of each derivative's scale leaves a factor of a hundred.
const QUINTIC_EXACT: f64 = 1e-11;

/// Rows of the spline reproduced: to rounding (1e-15 of the poses' size).
const THROUGH_ROWS: f64 = 1e-13;

/// One-sided limits at a knot sampled ε = 1e-9 s before it: the left piece's value differs from
/// its limit by ε times the next derivative (at most about 1e3 here), 1e-6 of the scales.
const KNOT_SIDE: f64 = 1e-9;
const ONE_SIDED: f64 = 1e-5;

/// Central differences with h = 1e-5 s: truncation h² x''' / 6 ≈ 1e-9 of the scale, rounding
/// 1e-16 / 1e-5.
const DIFFERENCE_STEP: f64 = 1e-5;
const DIFFERENCED: f64 = 1e-6;

/// Times from 0 with uneven steps of 0.05–0.3 s.
fn uneven_times(rng: &mut StdRng, n: usize) -> Vec<f64> {
    let mut t = vec![0.0];
    for _ in 1..n {
        let last = *t.last().unwrap();
        t.push(last + rng.random_range(0.05..0.3));
    }
    t
}

/// A quintic per coordinate, its value and first two derivatives.
struct Quintic([[f64; 6]; 6]);

impl Quintic {
    fn at(&self, t: f64) -> [Vector6<f64>; 3] {
        let mut out = [Vector6::zeros(); 3];
        for (j, c) in self.0.iter().enumerate() {
            for (k, &ck) in c.iter().enumerate() {
                let k = k as i32;
                out[0][j] += ck * t.powi(k);
                if k >= 1 {
                    out[1][j] += ck * k as f64 * t.powi(k - 1);
                }
                if k >= 2 {
                    out[2][j] += ck * (k * (k - 1)) as f64 * t.powi(k - 2);
                }
            }
        }
        out
    }
}

fn scale(v: &[Vector6<f64>]) -> f64 {
    v.iter().map(|x| x.amax()).fold(0.0, f64::max)
}

#[test]
fn a_table_with_rates_and_accelerations_is_exact_on_a_quintic() {
    let mut rng = StdRng::seed_from_u64(51);
    let quintic = Quintic(std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0))));
    let t = uneven_times(&mut rng, 9);
    let rows: Vec<[Vector6<f64>; 3]> = t.iter().map(|&t| quintic.at(t)).collect();
    let column = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    let table = Table::new(t.clone(), column(0), Some((column(1), column(2)))).unwrap();
    let end = *t.last().unwrap();
    let samples: Vec<f64> = (0..=400).map(|k| end * k as f64 / 400.0).chain(t.iter().copied()).collect();
    let truth: Vec<[Vector6<f64>; 3]> = samples.iter().map(|&s| quintic.at(s)).collect();
    let scales: [f64; 3] = std::array::from_fn(|k| scale(&truth.iter().map(|r| r[k]).collect::<Vec<_>>()));
    for (&s, exact) in samples.iter().zip(&truth) {
        let got = table.sample(s);
        for (k, v) in [got.x, got.x_dot, got.x_ddot].iter().enumerate() {
            assert!(
                (v - exact[k]).amax() <= QUINTIC_EXACT * scales[k],
                "t = {s}, derivative {k}: {v} vs {}",
                exact[k]
            );
        }
    }
    // Beyond its ends the table holds its first and last rows.
    assert_eq!(table.sample(-1.0), table.sample(0.0));
    assert_eq!(table.sample(end + 1.0), table.sample(end));
    assert_eq!(table.duration(), end);
}

#[test]
fn a_table_of_poses_is_the_natural_cubic_spline_through_them() {
    let mut rng = StdRng::seed_from_u64(52);
    let t = uneven_times(&mut rng, 8);
    let x: Vec<Vector6<f64>> =
        t.iter().map(|_| Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0))).collect();
    let table = Table::new(t.clone(), x.clone(), None).unwrap();
    let end = *t.last().unwrap();
    let fine: Vec<_> = (0..=800).map(|k| table.sample(end * k as f64 / 800.0)).collect();
    let [sx, sv, sa] = [
        scale(&fine.iter().map(|s| s.x).collect::<Vec<_>>()),
        scale(&fine.iter().map(|s| s.x_dot).collect::<Vec<_>>()),
        scale(&fine.iter().map(|s| s.x_ddot).collect::<Vec<_>>()),
    ];
    // Through every row.
    for (tk, xk) in t.iter().zip(&x) {
        assert!((table.sample(*tk).x - xk).amax() <= THROUGH_ROWS * sx, "t = {tk}");
    }
    // No acceleration at the ends.
    assert!(table.sample(0.0).x_ddot.amax() <= THROUGH_ROWS * sa);
    assert!(table.sample(end).x_ddot.amax() <= THROUGH_ROWS * sa);
    // C² at every interior knot: the piece before it ends where the piece after it starts.
    for &tk in &t[1..t.len() - 1] {
        let (before, at) = (table.sample(tk - KNOT_SIDE), table.sample(tk));
        assert!((before.x - at.x).amax() <= ONE_SIDED * sx, "x at the knot {tk}");
        assert!((before.x_dot - at.x_dot).amax() <= ONE_SIDED * sv, "ẋ at the knot {tk}");
        assert!((before.x_ddot - at.x_ddot).amax() <= ONE_SIDED * sa, "ẍ at the knot {tk}");
    }
    // Inside each piece: a cubic (ẍ linear, so its midpoint value the mean of its ends'), its
    // rate and acceleration the derivatives of its pose.
    for w in t.windows(2) {
        let (a, b) = (table.sample(w[0]).x_ddot, table.sample(w[1] - KNOT_SIDE).x_ddot);
        let mid = 0.5 * (w[0] + w[1]);
        assert!((table.sample(mid).x_ddot - (a + b) * 0.5).amax() <= ONE_SIDED * sa, "cubic on {w:?}");
        for s in [0.3, 0.5, 0.7].map(|f| w[0] + f * (w[1] - w[0])) {
            let (lo, at, hi) =
                (table.sample(s - DIFFERENCE_STEP), table.sample(s), table.sample(s + DIFFERENCE_STEP));
            let v = (hi.x - lo.x) / (2.0 * DIFFERENCE_STEP);
            let acc = (hi.x_dot - lo.x_dot) / (2.0 * DIFFERENCE_STEP);
            assert!((v - at.x_dot).amax() <= DIFFERENCED * sv, "ẋ at {s}: {v} vs {}", at.x_dot);
            assert!((acc - at.x_ddot).amax() <= DIFFERENCED * sa, "ẍ at {s}: {acc} vs {}", at.x_ddot);
        }
    }
    // The spline moves: a table whose rows lie on a line has no acceleration anywhere.
    assert!(sa > 1.0, "accelerations of {sa}");
    let line: Vec<Vector6<f64>> =
        t.iter().map(|&s| Vector6::repeat(1.0) + Vector6::repeat(0.3) * s).collect();
    let straight = Table::new(t.clone(), line, None).unwrap();
    for k in 0..=50 {
        let s = straight.sample(end * k as f64 / 50.0);
        assert!(s.x_ddot.amax() <= THROUGH_ROWS && (s.x_dot - Vector6::repeat(0.3)).amax() <= THROUGH_ROWS);
    }
}
