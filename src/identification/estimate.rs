//! From a robot's log to its parameters: forward kinematics per sample, zero-phase filtering and
//! differentiation, the stacked base regressor, weighted least squares with the standard
//! deviation of every base parameter, and a physically consistent model as close to the nominal
//! one as the data allow.
//!
//! 1. **Motion.** The encoder positions q_k give the pose x_k by forward kinematics (each sample
//!    from the one before). x is filtered by a zero-phase Butterworth low-pass (forwards and
//!    backwards, the `butterworth` crate's `filtfilt`) and ẋ, ẍ are central differences of the
//!    filtered x. The forces are not filtered: the Coulomb term jumps where an actuator reverses,
//!    and a filtered τ no longer equals Y π at the filtered motion (filtering both sides biased
//!    the friction estimates by 5–15 % in the tests); their noise is on the output side of the
//!    least squares, where it leaves the estimate unbiased. A digital controller's command is
//!    held between samples, so the force over the central difference's window is the mean of two
//!    consecutive commands ([`ForceTiming::Held`]; taking the command itself biased the link
//!    parameters by 5 % in the tests). The first and last two cutoff periods
//!    (the filter's start-up) are dropped, as are the samples where an actuator is near a
//!    reversal (its speed below a fraction of its RMS speed, [`Settings::reversal_band`]: the
//!    Coulomb jump kinks the motion there), and a log longer than [`MAX_SAMPLES`] is decimated.
//! 2. **Base parameters** ([`super::base`]): structural, from the nominal model's regressors
//!    over its workspace.
//! 3. **Weighted least squares**: an ordinary fit gives each actuator's residual standard
//!    deviation σ_i; rows are weighted by 1/σ_i and the fit repeated. The covariance of the base
//!    parameters is s² (W̃ᵀW̃)⁻¹ (s² the weighted residual variance): their standard deviations.
//!    A base parameter whose relative standard deviation exceeds [`UNDETERMINED_RELATIVE_STD`] is
//!    reported as not determined by the data.
//! 4. **A physical model** (the `physical` module): the full π minimizing
//!    ‖W̃ π − τ̃‖² + ε ‖D⁻¹ (π − π_nom)‖² (D the parameters' scales, ε [`REGULARIZATION`] of the
//!    data's curvature) over the parameters a rigid body has (positive masses, inertias obeying
//!    the triangle inequality, centres of mass on their links) with friction ≥ 0. Directions the
//!    data determine follow the data; the others stay at the nominal values.

use nalgebra::{DMatrix, DVector, Vector6};

use super::base::{BaseParameters, base_parameters};
use super::parameters::{Typical, names, standard_parameters, unit};
use super::physical::{Physical, fit};
use super::regressor::regressor;
use crate::effort::sample_states;
use crate::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};
use crate::model::Model;

/// Relative standard deviation above which a base parameter counts as not determined by the data.
pub const UNDETERMINED_RELATIVE_STD: f64 = 0.1;
/// The pull towards the nominal parameters, ε relative to the mean squared column norm of the
/// scaled, weighted regressor: small enough that every determined direction follows the data,
/// and enough to fix the directions the data leave free.
pub const REGULARIZATION: f64 = 1e-9;
/// A friction coefficient below this fraction of its scale counts as held at zero.
const AT_ZERO: f64 = 1e-6;
/// Relative spread of the sample interval accepted (the filter needs a uniform rate).
pub const SAMPLE_INTERVAL_SPREAD: f64 = 0.01;
/// The most samples the fit uses (a longer log is decimated evenly): 20 000 samples make a
/// stacked regressor of 120 000 rows, about 30 MB.
pub const MAX_SAMPLES: usize = 20_000;
/// States over the workspace used to find the structural base parameters.
const BASE_STATES: usize = 60;

/// What can go wrong in an identification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentificationError {
    /// Too few samples for the filter and the fit.
    #[error(
        "{samples} samples are too few: the filter and the fit of {parameters} base parameters need {needed}"
    )]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Base parameters.
        parameters: usize,
        /// Samples needed.
        needed: usize,
    },
    /// The sampling is not uniform.
    #[error(
        "sample {sample} (t = {t} s): the interval {dt} s differs from the log's {expected} s by more than 1 %"
    )]
    NonUniform {
        /// Sample index, 1-based.
        sample: usize,
        /// Its time, s.
        t: f64,
        /// Its interval, s.
        dt: f64,
        /// The log's median interval, s.
        expected: f64,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// The nominal model's regressors over its workspace could not be formed.
    #[error("the nominal model's base parameters: {0}")]
    Model(crate::Error),
    /// The identified parameters make no valid model (a rounding at the edge of the physical set).
    #[error("the identified parameters: {0}")]
    Physical(crate::Error),
    /// Forward kinematics failed at a sample.
    #[error("sample {sample} (t = {t} s): {error}")]
    Kinematics {
        /// Sample index, 1-based.
        sample: usize,
        /// Its time, s.
        t: f64,
        /// The failure (names the leg).
        error: crate::Error,
    },
}

/// A robot's log: times, encoder positions, actuator forces and optionally the wrench a
/// force/torque sensor measured on the platform ([F; M] in {B} at P).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Log {
    /// t, s, uniformly sampled.
    pub t: Vec<f64>,
    /// q (m, or rad for 6-RUS).
    pub q: Vec<Vector6<f64>>,
    /// τ (N, or N·m).
    pub tau: Vec<Vector6<f64>>,
    /// The external wrench, if measured.
    pub wrench: Option<Vec<Vector6<f64>>>,
}

/// What the log's force at t_k is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceTiming {
    /// The command of a digital controller, held from t_k until t_{k+1} (as `pardyn simulate`
    /// records it): the force over the window [t_{k−1}, t_{k+1}] of the central difference is
    /// (τ_{k−1} + τ_k)/2, which is what the fit uses.
    #[default]
    Held,
    /// A measurement at the instant t_k (a load cell, a current sensor sampled with the encoders).
    Sampled,
}

/// Settings of an identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Cutoff of the zero-phase low-pass, Hz.
    pub cutoff: f64,
    /// Order of the Butterworth filter (each pass).
    pub order: usize,
    /// What the log's forces are.
    pub forces: ForceTiming,
    /// Samples where an actuator's speed is below this fraction of its RMS speed are left out.
    pub reversal_band: f64,
}

impl Default for Settings {
    /// A 20 Hz, fourth-order low-pass (far above the harmonics of an exciting trajectory, a few
    /// hertz, and low enough that 1 µm encoders twice differentiated do not bias the inertial
    /// parameters: at 40 Hz the hexaglide's mass combination came out 4 % high), forces held
    /// between samples, and the samples where an actuator moves at less than 15 % of its RMS
    /// speed left out (there the Coulomb jump puts a kink in the motion that a 20 Hz filter
    /// smears: with them the friction estimates were 3–4σ off).
    fn default() -> Self {
        Settings { cutoff: 20.0, order: 4, forces: ForceTiming::Held, reversal_band: 0.15 }
    }
}

/// The motion and forces the fit uses, after filtering, differentiation and decimation.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// t, s.
    pub t: Vec<f64>,
    /// (x, ẋ, ẍ).
    pub states: Vec<(Vector6<f64>, Vector6<f64>, Vector6<f64>)>,
    /// τ at those samples (the mean of two held commands, or the sampled value).
    pub tau: Vec<Vector6<f64>>,
    /// The measured wrench at those samples.
    pub wrench: Option<Vec<Vector6<f64>>>,
    /// Over how many consecutive samples the errors of the filtered motion stay correlated
    /// (two cutoff periods): the lag window of the standard deviations.
    pub correlation: usize,
}

/// One base parameter's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseEstimate {
    /// Its expression in the standard parameters.
    pub expression: String,
    /// The unit of its leading parameter.
    pub unit: &'static str,
    /// Its value in the nominal model.
    pub nominal: f64,
    /// The least-squares estimate.
    pub estimate: f64,
    /// Its standard deviation.
    pub std: f64,
    /// Whether the data determine it (relative standard deviation ≤ [`UNDETERMINED_RELATIVE_STD`]).
    pub determined: bool,
}

/// The result of an identification.
#[derive(Debug, Clone)]
pub struct Identification {
    /// The base parameters.
    pub base: BaseParameters,
    /// Their estimates, in the order of `base.independent`.
    pub estimates: Vec<BaseEstimate>,
    /// The standard parameters of the nominal model.
    pub nominal: DVector<f64>,
    /// The identified standard parameters (those of `model`).
    pub identified: DVector<f64>,
    /// The identified, physically consistent model.
    pub model: Model,
    /// Friction coefficients that an unconstrained fit makes negative and the physical fit holds
    /// at zero (names).
    pub clamped: Vec<String>,
    /// The samples the fit used.
    pub samples: Samples,
    /// Forces the identified model predicts at those samples.
    pub predicted: Vec<Vector6<f64>>,
    /// RMS of measured − predicted per actuator (N, or N·m).
    pub residual_rms: Vector6<f64>,
}

fn median_interval(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// Step 1: the motion and forces of the log, filtered, differentiated, trimmed and decimated.
pub fn prepare(model: &Model, log: &Log, settings: &Settings) -> Result<Samples, IdentificationError> {
    let n = log.t.len();
    if !(settings.cutoff.is_finite() && settings.cutoff > 0.0) || settings.order == 0 {
        return Err(IdentificationError::Setting(format!(
            "the filter needs a positive cutoff and order, got {} Hz, order {}",
            settings.cutoff, settings.order
        )));
    }
    if n < 16 {
        return Err(IdentificationError::TooFewSamples { samples: n, parameters: 0, needed: 16 });
    }
    let dt = median_interval(&log.t);
    for (k, w) in log.t.windows(2).enumerate() {
        let d = w[1] - w[0];
        if !((d - dt).abs() <= SAMPLE_INTERVAL_SPREAD * dt) {
            return Err(IdentificationError::NonUniform { sample: k + 2, t: w[1], dt: d, expected: dt });
        }
    }
    let rate = 1.0 / dt;
    if settings.cutoff >= 0.25 * rate {
        return Err(IdentificationError::Setting(format!(
            "the cutoff {} Hz must be below a quarter of the sample rate ({} Hz)",
            settings.cutoff, rate
        )));
    }
    // Forward kinematics, each sample from the one before.
    let options = ForwardKinematicsOptions::default();
    let mut x = Vec::with_capacity(n);
    let mut guess = model.home_pose();
    for (k, q) in log.q.iter().enumerate() {
        let xk = forward_kinematics_from(model, q, &guess, &options)
            .map_err(|error| IdentificationError::Kinematics { sample: k + 1, t: log.t[k], error })?;
        x.push(xk);
        guess = xk;
    }
    let trim = (2.0 * rate / settings.cutoff).ceil() as usize;
    // Every step-th sample: at most MAX_SAMPLES of the n (n / MAX_SAMPLES rounded down kept up to
    // twice as many).
    let step = n.div_ceil(MAX_SAMPLES).max(1);
    if n <= 2 * trim + 2 {
        return Err(IdentificationError::TooFewSamples { samples: n, parameters: 0, needed: 2 * trim + 3 });
    }
    let filter =
        butterworth::Filter::new(settings.order, rate, butterworth::Cutoff::LowPass(settings.cutoff))
            .map_err(|e| IdentificationError::Setting(format!("the low-pass filter: {e}")))?;
    let smooth = |series: &[Vector6<f64>]| -> Result<Vec<Vector6<f64>>, IdentificationError> {
        let mut out = vec![Vector6::zeros(); series.len()];
        for c in 0..6 {
            let column: Vec<f64> = series.iter().map(|v| v[c]).collect();
            let filtered = filter
                .bidirectional(&column)
                .map_err(|e| IdentificationError::Setting(format!("the low-pass filter: {e}")))?;
            for (o, f) in out.iter_mut().zip(filtered) {
                o[c] = f;
            }
        }
        Ok(out)
    };
    let xf = smooth(&x)?;
    let correlation = ((2.0 * rate / settings.cutoff) / step as f64).ceil() as usize;
    let mut samples = Samples {
        t: vec![],
        states: vec![],
        tau: vec![],
        wrench: log.wrench.as_ref().map(|_| vec![]),
        correlation,
    };
    // Actuator rates from the filtered motion, to leave out the samples near a reversal.
    let rates: Vec<Vector6<f64>> = (trim..n - trim)
        .map(|k| {
            let xd = (xf[k + 1] - xf[k - 1]) / (2.0 * dt);
            crate::kinematics::PoseKinematics::new(model, &xf[k]).map_or(Vector6::zeros(), |pk| pk.j_e() * xd)
        })
        .collect();
    let rms = (rates.iter().fold(Vector6::zeros(), |s, r| s + r.component_mul(r)) / rates.len() as f64)
        .map(f64::sqrt);
    let mut k = trim;
    while k < n - trim {
        if (0..6).any(|i| rates[k - trim][i].abs() < settings.reversal_band * rms[i]) {
            k += step;
            continue;
        }
        let xd = (xf[k + 1] - xf[k - 1]) / (2.0 * dt);
        let xdd = (xf[k + 1] - xf[k] * 2.0 + xf[k - 1]) / (dt * dt);
        samples.t.push(log.t[k]);
        samples.states.push((xf[k], xd, xdd));
        samples.tau.push(match settings.forces {
            ForceTiming::Held => (log.tau[k - 1] + log.tau[k]) * 0.5,
            ForceTiming::Sampled => log.tau[k],
        });
        if let (Some(out), Some(w)) = (samples.wrench.as_mut(), log.wrench.as_ref()) {
            out.push(w[k]);
        }
        k += step;
    }
    Ok(samples)
}

/// The scale of each parameter for the regularization: its nominal magnitude, or where that is
/// small a hundredth of what the model's size makes typical for its unit.
pub(super) fn scales(model: &Model, nominal: &DVector<f64>) -> DVector<f64> {
    let typical = Typical::of(model);
    let names = names(model.kind());
    DVector::from_fn(nominal.len(), |j, _| {
        let name = &names[j];
        let typical = if name.starts_with("friction.viscous") {
            typical.viscous
        } else if name.starts_with("friction.") {
            typical.force
        } else {
            match unit(name, model.kind()) {
                "kg" => typical.mass,
                "kg·m" => typical.mass * typical.length,
                _ => typical.mass * typical.length * typical.length,
            }
        };
        nominal[j].abs().max(0.01 * typical)
    })
}

/// Steps 2–4: the base parameters, their weighted least-squares estimates and the identified model.
pub fn identify(nominal: &Model, samples: Samples) -> Result<Identification, IdentificationError> {
    let base =
        base_parameters(nominal, &sample_states(nominal, BASE_STATES)).map_err(IdentificationError::Model)?;
    let n_rows = samples.states.len();
    let r = base.len();
    if 6 * n_rows < 2 * r + 12 {
        return Err(IdentificationError::TooFewSamples {
            samples: n_rows,
            parameters: r,
            needed: (2 * r + 12) / 6 + 1,
        });
    }
    let n = base.names.len();
    let mut w = DMatrix::zeros(6 * n_rows, n);
    let mut y = DVector::zeros(6 * n_rows);
    for (k, (x, xd, xdd)) in samples.states.iter().enumerate() {
        let wrench = samples.wrench.as_ref().map(|w| &w[k]);
        let reg = regressor(nominal, x, xd, xdd, wrench)
            .map_err(|error| IdentificationError::Kinematics { sample: k + 1, t: samples.t[k], error })?;
        w.view_mut((6 * k, 0), (6, n)).copy_from(&reg.y);
        for i in 0..6 {
            y[6 * k + i] = samples.tau[k][i] - reg.tau_wrench[i];
        }
    }
    let wb = base.columns(&w);
    // Ordinary least squares, then each actuator's residual standard deviation.
    let ols = solve(&wb, &y);
    let res = &y - &wb * &ols;
    let dof = (6 * n_rows - r) as f64 / 6.0;
    let sigma = Vector6::from_fn(|i, _| {
        let s2: f64 = (0..n_rows).map(|k| res[6 * k + i].powi(2)).sum::<f64>() / dof;
        s2.sqrt().max(f64::MIN_POSITIVE)
    });
    let weight =
        |m: &DMatrix<f64>| DMatrix::from_fn(m.nrows(), m.ncols(), |row, c| m[(row, c)] / sigma[row % 6]);
    let (wbw, yw) = (weight(&wb), DVector::from_fn(y.len(), |row, _| y[row] / sigma[row % 6]));
    let estimate = solve(&wbw, &yw);
    let rw = &yw - &wbw * &estimate;
    let covariance = hac_covariance(&wbw, &rw, samples.correlation);
    let pi_nom = standard_parameters(nominal);
    let nominal_base = base.of(&pi_nom);
    let estimates = (0..r)
        .map(|j| {
            let std = covariance[(j, j)].max(0.0).sqrt();
            BaseEstimate {
                expression: base.expression(j),
                unit: unit(&base.names[base.independent[j]], nominal.kind()),
                nominal: nominal_base[j],
                estimate: estimate[j],
                std,
                determined: std <= UNDETERMINED_RELATIVE_STD * estimate[j].abs(),
            }
        })
        .collect();
    // The physical model: the fit over physically consistent parameters (super::physical),
    // pulled towards the nominal by ε ‖D⁻¹ (π − π_nom)‖² in the directions the data leave free.
    // W̃ enters only through its QR factor: ‖W̃ π − τ̃‖² = ‖R π − z‖² + const, R n × n.
    let qr = weight(&w).qr();
    let mut z = yw;
    qr.q_tr_mul(&mut z);
    let r_factor = qr.r();
    let z = z.rows(0, r_factor.nrows()).into_owned();
    // In the scaled coordinates u = D⁻¹ (π − π_nom): A = R D, ε relative to A's mean squared
    // column norm, and the unconstrained regularized solution, which starts the fit.
    let d = scales(nominal, &pi_nom);
    let a = DMatrix::from_fn(r_factor.nrows(), n, |row, c| r_factor[(row, c)] * d[c]);
    let ata = a.transpose() * &a;
    let epsilon = REGULARIZATION * ata.trace() / n as f64;
    let start = (ata + DMatrix::identity(n, n) * epsilon)
        .cholesky()
        .map(|c| &pi_nom + c.solve(&(a.transpose() * (&z - &r_factor * &pi_nom))).component_mul(&d))
        .unwrap_or_else(|| pi_nom.clone());
    let physical = Physical::new(nominal);
    let identified = fit(&physical, &r_factor, &z, epsilon, &d, &pi_nom, &start);
    let model = super::parameters::model_with_parameters(nominal, identified.as_slice())
        .map_err(IdentificationError::Physical)?;
    let names_all = names(nominal.kind());
    let clamped = physical
        .bounded()
        .into_iter()
        .filter(|&j| start[j] < 0.0 && identified[j] <= AT_ZERO * d[j])
        .map(|j| names_all[j].clone())
        .collect();
    let predicted_all = &w * &identified;
    let predicted: Vec<Vector6<f64>> = (0..n_rows)
        .map(|k| {
            let reg_wrench = Vector6::from_fn(|i, _| samples.tau[k][i] - y[6 * k + i]);
            Vector6::from_fn(|i, _| predicted_all[6 * k + i]) + reg_wrench
        })
        .collect();
    let residual_rms = Vector6::from_fn(|i, _| {
        ((0..n_rows).map(|k| (samples.tau[k][i] - predicted[k][i]).powi(2)).sum::<f64>() / n_rows as f64)
            .sqrt()
    });
    Ok(Identification {
        base,
        estimates,
        nominal: pi_nom,
        identified,
        model,
        clamped,
        samples,
        predicted,
        residual_rms,
    })
}

/// The covariance of a least-squares estimate whose residuals are correlated in time: the
/// sandwich (W̃ᵀW̃)⁻¹ S (W̃ᵀW̃)⁻¹ with S the Newey–West sum of the samples' scores
/// g_k = W̃_kᵀ r̃_k (the six rows of sample k) over lags up to `lags`, with Bartlett weights.
/// The force noise is white, but the errors of the filtered, differentiated motion (the
/// encoders' quantization through two derivatives) are correlated over the filter's memory; the
/// white-noise formula s² (W̃ᵀW̃)⁻¹ leaves them out and states deviations too small.
///
/// The Bartlett weights 1 − |l|/(L + 1) are the overlap of two windows of L + 1 samples, so
/// S = Σ_k g_k g_kᵀ + Σ_{l=1..L} (1 − l/(L + 1)) (g_k g_{k+l}ᵀ + g_{k+l} g_kᵀ) is
/// (1/(L + 1)) Σ_m B_m B_mᵀ over every window sum B_m = Σ_{j=m−L..m} g_j that overlaps the
/// samples (the scores zero outside): one sliding sum and one outer product per window,
/// (n + L) r² operations instead of n L r².
fn hac_covariance(w: &DMatrix<f64>, res: &DVector<f64>, lags: usize) -> DMatrix<f64> {
    let (rows, r) = (w.nrows() / 6, w.ncols());
    let scores: Vec<DVector<f64>> =
        (0..rows).map(|k| w.rows(6 * k, 6).transpose() * res.rows(6 * k, 6)).collect();
    let mut s = DMatrix::zeros(r, r);
    let mut window = DVector::zeros(r);
    for m in 0..rows + lags {
        if let Some(g) = scores.get(m) {
            window += g;
        }
        if let Some(old) = m.checked_sub(lags + 1).and_then(|j| scores.get(j)) {
            window -= old;
        }
        s.ger(1.0, &window, &window, 1.0);
    }
    s /= (lags + 1) as f64;
    let dof = (6 * rows) as f64 / (6 * rows - r) as f64;
    match (w.transpose() * w).try_inverse() {
        Some(inv) => &inv * s * &inv * dof,
        None => DMatrix::from_element(r, r, f64::INFINITY),
    }
}

/// Least squares by SVD (W has full column rank for a base regressor over an exciting motion).
fn solve(w: &DMatrix<f64>, y: &DVector<f64>) -> DVector<f64> {
    w.clone().svd(true, true).solve(y, 0.0).expect("the SVD was computed with both factors")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sliding window's rounding: sums of 40 scores of unit size, 1e-12 of S's entries.
    const WINDOW_ROUNDING: f64 = 1e-12;

    /// The sliding-window form of the Newey–West sum is its definition, the double sum over
    /// samples and lags with Bartlett weights written here, for lags shorter and longer than the
    /// record and none.
    #[test]
    fn the_window_sums_are_the_bartlett_weighted_lags() {
        let (rows, r) = (37, 4);
        // Deterministic, irregular numbers.
        let w = DMatrix::from_fn(6 * rows, r, |i, j| ((i * 7 + j * 13) as f64 * 0.37).sin());
        let res = DVector::from_fn(6 * rows, |i, _| ((i * 11) as f64 * 0.23).cos());
        for lags in [0, 1, 5, 36, 50] {
            let g: Vec<DVector<f64>> =
                (0..rows).map(|k| w.rows(6 * k, 6).transpose() * res.rows(6 * k, 6)).collect();
            let mut s = DMatrix::zeros(r, r);
            for k in 0..rows {
                for j in 0..rows {
                    let l = k.abs_diff(j);
                    if l <= lags {
                        s += &g[k] * g[j].transpose() * (1.0 - l as f64 / (lags + 1) as f64);
                    }
                }
            }
            let inv = (w.transpose() * &w).try_inverse().unwrap();
            let expected = &inv * s * &inv * ((6 * rows) as f64 / (6 * rows - r) as f64);
            let got = hac_covariance(&w, &res, lags);
            let scale = expected.amax();
            assert!((got - &expected).amax() <= WINDOW_ROUNDING * scale, "lags {lags}");
        }
    }
}
