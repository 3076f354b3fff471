//! A trajectory given as a table of samples (from CSV), interpolated with exact derivatives.

use nalgebra::Vector6;

use super::{Sample, Trajectory};

/// Rates and accelerations of every row of a table.
pub type Derivatives = (Vec<Vector6<f64>>, Vec<Vector6<f64>>);

/// Interpolation of tabulated poses: with rates and accelerations given, piecewise quintic
/// Hermite (matches x, ẋ, ẍ at every row, C² overall); with poses only, a natural cubic spline
/// per coordinate (C², zero ẍ at both ends). Derivatives are those of the interpolant, exact.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    t: Vec<f64>,
    x: Vec<Vector6<f64>>,
    x_dot: Vec<Vector6<f64>>,
    x_ddot: Vec<Vector6<f64>>,
    /// True when rates and accelerations came with the table.
    hermite: bool,
}

impl Table {
    /// A table from its rows. `derivatives`, if given, holds ẋ and ẍ of every row.
    pub fn new(t: Vec<f64>, x: Vec<Vector6<f64>>, derivatives: Option<Derivatives>) -> Result<Self, String> {
        if t.len() < 2 || x.len() != t.len() {
            return Err(format!(
                "a trajectory table needs at least two rows of t and pose (got {})",
                t.len()
            ));
        }
        if t[0] != 0.0 {
            return Err(format!("the trajectory must start at t = 0, got t = {}", t[0]));
        }
        if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1] || t[k].is_nan()) {
            return Err(format!(
                "times must increase: row {} has t = {} after t = {}",
                k + 1,
                t[k],
                t[k - 1]
            ));
        }
        match derivatives {
            Some((xd, xdd)) => {
                if xd.len() != t.len() || xdd.len() != t.len() {
                    return Err("rates and accelerations must be given for every row".into());
                }
                Ok(Table { t, x, x_dot: xd, x_ddot: xdd, hermite: true })
            }
            None => {
                let m = natural_spline_second_derivatives(&t, &x);
                let n = t.len();
                Ok(Table { t, x, x_dot: vec![Vector6::zeros(); n], x_ddot: m, hermite: false })
            }
        }
    }
}

/// M_i = x''(t_i) of the natural cubic spline through (t_i, x_i), by the tridiagonal
/// (Thomas) algorithm, M_0 = M_{n−1} = 0.
fn natural_spline_second_derivatives(t: &[f64], x: &[Vector6<f64>]) -> Vec<Vector6<f64>> {
    let n = t.len();
    let mut m = vec![Vector6::zeros(); n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    // Interior equations: h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6 (Δ_i − Δ_{i−1}).
    let mut c_prime = vec![0.0; n];
    let mut d_prime = vec![Vector6::zeros(); n];
    for i in 1..n - 1 {
        let rhs = ((x[i + 1] - x[i]) / h[i] - (x[i] - x[i - 1]) / h[i - 1]) * 6.0;
        let diag = 2.0 * (h[i - 1] + h[i]) - h[i - 1] * c_prime[i - 1];
        c_prime[i] = h[i] / diag;
        d_prime[i] = (rhs - d_prime[i - 1] * h[i - 1]) / diag;
    }
    for i in (1..n - 1).rev() {
        m[i] = d_prime[i] - m[i + 1] * c_prime[i];
    }
    m
}

impl Trajectory for Table {
    fn duration(&self) -> f64 {
        *self.t.last().expect("at least two rows")
    }

    fn sample(&self, t: f64) -> Sample {
        let t = t.clamp(0.0, self.duration());
        let i = (self.t.partition_point(|&tk| tk <= t).max(1) - 1).min(self.t.len() - 2);
        let (t0, t1) = (self.t[i], self.t[i + 1]);
        let h = t1 - t0;
        let s = (t - t0) / h;
        let (p0, p1) = (self.x[i], self.x[i + 1]);
        if self.hermite {
            let (v0, v1) = (self.x_dot[i] * h, self.x_dot[i + 1] * h);
            let (a0, a1) = (self.x_ddot[i] * (h * h), self.x_ddot[i + 1] * (h * h));
            let d = p1 - p0;
            let c3 = d * 10.0 - v0 * 6.0 - v1 * 4.0 - (a0 * 3.0 - a1) * 0.5;
            let c4 = d * -15.0 + v0 * 8.0 + v1 * 7.0 + (a0 * 3.0 - a1 * 2.0) * 0.5;
            let c5 = d * 6.0 - (v0 + v1) * 3.0 - (a0 - a1) * 0.5;
            let c2 = a0 * 0.5;
            let x = p0 + (v0 + (c2 + (c3 + (c4 + c5 * s) * s) * s) * s) * s;
            let ds = v0 + (c2 * 2.0 + (c3 * 3.0 + (c4 * 4.0 + c5 * (5.0 * s)) * s) * s) * s;
            let dds = c2 * 2.0 + (c3 * 6.0 + (c4 * 12.0 + c5 * (20.0 * s)) * s) * s;
            Sample { x, x_dot: ds / h, x_ddot: dds / (h * h) }
        } else {
            // Cubic spline on [t0, t1] with end second derivatives m0, m1.
            let (m0, m1) = (self.x_ddot[i], self.x_ddot[i + 1]);
            let (a, b) = (1.0 - s, s);
            let x = p0 * a + p1 * b + (m0 * (a * a * a - a) + m1 * (b * b * b - b)) * (h * h / 6.0);
            let x_dot = (p1 - p0) / h + (m1 * (3.0 * b * b - 1.0) - m0 * (3.0 * a * a - 1.0)) * (h / 6.0);
            let x_ddot = m0 * a + m1 * b;
            Sample { x, x_dot, x_ddot }
        }
    }
}
