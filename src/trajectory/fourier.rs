//! A finite Fourier series per pose coordinate: the periodic exciting trajectory of
//! identification (Swevers et al. 1997). With ω = 2π / period and H harmonics,
//!
//! x_j(t) = c_j + Σ_{k=1..H} (a_jk / (k ω)) sin(k ω t) − (b_jk / (k ω)) cos(k ω t),
//!
//! so ẋ_j = Σ a_jk cos(k ω t) + b_jk sin(k ω t) and ẍ_j = Σ k ω (b_jk cos(k ω t) − a_jk sin(k ω t)):
//! every derivative is exact and the motion repeats with the period, so a log of whole periods
//! can be averaged and differentiated without end effects.

use std::f64::consts::TAU;

use nalgebra::Vector6;

use super::{Sample, Trajectory};

/// A Fourier-series trajectory over a whole number of periods.
#[derive(Debug, Clone, PartialEq)]
pub struct Fourier {
    /// The offset c (m, rad).
    pub centre: Vector6<f64>,
    /// The period, s.
    pub period: f64,
    /// a_jk per harmonic k (index k − 1), per coordinate j: the cosine coefficients of ẋ (m/s,
    /// rad/s).
    pub a: Vec<Vector6<f64>>,
    /// b_jk likewise: the sine coefficients of ẋ.
    pub b: Vec<Vector6<f64>>,
    /// Length, s (whole periods in practice).
    pub duration: f64,
}

impl Fourier {
    /// A series that starts at `start` (x(0) = start): the centre is chosen so.
    pub fn through(
        start: Vector6<f64>,
        period: f64,
        a: Vec<Vector6<f64>>,
        b: Vec<Vector6<f64>>,
        duration: f64,
    ) -> Self {
        let mut f = Fourier { centre: Vector6::zeros(), period, a, b, duration };
        let x0 = f.at(0.0).x;
        f.centre = start - x0;
        f
    }

    /// x, ẋ, ẍ at any time (not clamped).
    pub fn at(&self, t: f64) -> Sample {
        let w = TAU / self.period;
        let (mut x, mut x_dot, mut x_ddot) = (self.centre, Vector6::zeros(), Vector6::zeros());
        for (k, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let kw = (k + 1) as f64 * w;
            let (s, c) = (kw * t).sin_cos();
            x += (a * s - b * c) / kw;
            x_dot += a * c + b * s;
            x_ddot += (b * c - a * s) * kw;
        }
        Sample { x, x_dot, x_ddot }
    }
}

impl Trajectory for Fourier {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Sample {
        self.at(t.clamp(0.0, self.duration))
    }
}
