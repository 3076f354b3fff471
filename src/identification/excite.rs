//! Exciting trajectories: a finite Fourier series per pose coordinate ([`Fourier`]) whose stacked
//! base regressor is well conditioned, inside the task workspace, the strokes and given speed and
//! force limits.
//!
//! The series is centred on home and the coefficients of each coordinate are bounded so that its
//! excursion from home stays within
//! a fraction of the task workspace ([`crate::task_space::task_workspace`]: radius/√3 per axis
//! and angle/√3 per Euler angle, so that the position stays in the ball and the rotation within
//! the angle). Candidates are drawn at random within those bounds and each is checked at
//! [`CHECK_SAMPLES`] points per period: every pose reachable, regular and within the strokes, the
//! actuator speeds and the nominal model's forces under the limits. Of the feasible ones the one
//! whose stacked base regressor (columns scaled to unit norm) has the smallest condition number
//! is kept (each candidate that would become the best is checked again at [`DENSE_SAMPLES`]
//! points, so that no peak between the check points breaks a limit), then improved by random
//! perturbations (a simple stochastic search: the objective is cheap, non-smooth at the
//! constraints, and a few hundred evaluations reach a condition number within a few percent of
//! what longer searches find).

use nalgebra::{DMatrix, Vector6};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::base::{BaseParameters, base_parameters};
use super::regressor::regressor;
use crate::dynamics::inverse_dynamics_fast;
use crate::effort::sample_states;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::task_space::task_workspace;
use crate::trajectory::Fourier;

/// Points per period at which a candidate is checked and its regressor stacked.
pub const CHECK_SAMPLES: usize = 200;

/// Points per period at which a candidate that would become the search's best is checked again.
/// Between N equally spaced points a trigonometric polynomial of degree n can peak up to about
/// (π n / N)²/2 above its largest sample (Bernstein's inequality on its second derivative): 0.3 %
/// for 5 harmonics at [`CHECK_SAMPLES`], which a search pressed against a limit would find and
/// keep; at eight times as many points, 5e-5 (the actuators' speeds and forces are smooth
/// functions of such polynomials: about as much). The trajectory kept, and the peaks reported,
/// are those of this check.
pub const DENSE_SAMPLES: usize = 8 * CHECK_SAMPLES;

/// Settings of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExciteSettings {
    /// The period, s.
    pub period: f64,
    /// Harmonics per coordinate.
    pub harmonics: usize,
    /// Fraction of the task workspace the excursions may use, in (0, 1].
    pub amplitude: f64,
    /// Largest actuator speed, m/s (rad/s for 6-RUS), if any.
    pub speed_limit: Option<f64>,
    /// Largest actuator force of the nominal model, N (N·m), if any.
    pub force_limit: Option<f64>,
    /// Random candidates drawn.
    pub candidates: usize,
    /// Perturbations of the best one tried.
    pub refinements: usize,
    /// Seed of the random search (the same seed gives the same trajectory).
    pub seed: u64,
}

impl Default for ExciteSettings {
    fn default() -> Self {
        ExciteSettings {
            period: 10.0,
            harmonics: 5,
            amplitude: 0.8,
            speed_limit: None,
            force_limit: None,
            candidates: 100,
            refinements: 200,
            seed: 1,
        }
    }
}

/// The exciting trajectory found, with its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// One period of the series (repeat it by setting its duration).
    pub trajectory: Fourier,
    /// The condition number of the scaled, stacked base regressor.
    pub condition: f64,
    /// The largest actuator speed along it.
    pub peak_speed: f64,
    /// The largest nominal actuator force along it.
    pub peak_force: f64,
    /// Candidates that met every limit at the [`CHECK_SAMPLES`] points (the one kept met them at
    /// the [`DENSE_SAMPLES`] points too).
    pub feasible: usize,
}

/// Why no exciting trajectory was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExciteError {
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// No candidate met the limits.
    #[error(
        "none of {candidates} candidates stays within the workspace, the strokes and the limits: lower --amplitude or raise the limits"
    )]
    Infeasible {
        /// Candidates tried.
        candidates: usize,
    },
}

/// The largest actuator speed and force over `samples` points of a period of `f`, or `None` if a
/// pose there is unreachable, singular or outside the strokes, or a peak breaks a limit.
fn peaks(model: &Model, f: &Fourier, s: &ExciteSettings, samples: usize) -> Option<(f64, f64)> {
    let (mut speed, mut force) = (0.0_f64, 0.0_f64);
    for k in 0..samples {
        let p = f.at(k as f64 * f.period / samples as f64);
        let pk = PoseKinematics::new(model, &p.x).ok()?;
        speed = speed.max((pk.j_e() * p.x_dot).abs().max());
        let tau = inverse_dynamics_fast(model, &p.x, &p.x_dot, &p.x_ddot, None).ok()?;
        force = force.max(tau.abs().max());
    }
    let broken = s.speed_limit.is_some_and(|l| speed > l) || s.force_limit.is_some_and(|l| force > l);
    (!broken).then_some((speed, force))
}

/// The figures of one candidate at the [`CHECK_SAMPLES`] points (condition number, peak speed,
/// peak force), or `None` if it breaks a limit there.
fn evaluate(
    model: &Model,
    base: &BaseParameters,
    f: &Fourier,
    s: &ExciteSettings,
) -> Option<(f64, f64, f64)> {
    let (speed, force) = peaks(model, f, s, CHECK_SAMPLES)?;
    let n = base.names.len();
    let mut w = DMatrix::zeros(6 * CHECK_SAMPLES, n);
    for k in 0..CHECK_SAMPLES {
        let p = f.at(k as f64 * f.period / CHECK_SAMPLES as f64);
        let r = regressor(model, &p.x, &p.x_dot, &p.x_ddot, None).ok()?;
        w.view_mut((6 * k, 0), (6, n)).copy_from(&r.y);
    }
    let mut wb = base.columns(&w);
    for mut c in wb.column_iter_mut() {
        let norm = c.norm();
        if norm > 0.0 {
            c /= norm;
        }
    }
    let sv = wb.singular_values();
    let (max, min) = (sv.max(), sv.min());
    (min > 0.0).then_some((max / min, speed, force))
}

/// A candidate's figures `fig` with the peaks of a check at [`DENSE_SAMPLES`] points, or `None`
/// if it breaks a limit there (between the search's check points).
fn checked_densely(
    model: &Model,
    f: &Fourier,
    s: &ExciteSettings,
    (condition, ..): (f64, f64, f64),
) -> Option<(f64, f64, f64)> {
    let (speed, force) = peaks(model, f, s, DENSE_SAMPLES)?;
    Some((condition, speed, force))
}

/// Random coefficients within the excursion bounds: Σ_k (|a_jk| + |b_jk|)/(k ω) ≤ bound_j.
fn draw(
    rng: &mut StdRng,
    bound: &Vector6<f64>,
    harmonics: usize,
    w: f64,
) -> (Vec<Vector6<f64>>, Vec<Vector6<f64>>) {
    let mut a = vec![];
    let mut b = vec![];
    for k in 1..=harmonics {
        let kw = k as f64 * w;
        let mut coef = || {
            Vector6::from_fn(|j, _| bound[j] * kw * rng.random_range(-1.0..1.0) / (2.0 * harmonics as f64))
        };
        a.push(coef());
        b.push(coef());
    }
    (a, b)
}

/// The most harmonics and candidates a search takes unless the caller allows more
/// (`--allow-large`, `allow_large=True`): 100 harmonics × 10 000 candidates is an hour of search.
pub const LARGE_HARMONICS: usize = 100;
/// See [`LARGE_HARMONICS`].
pub const LARGE_CANDIDATES: usize = 10_000;

/// Refuses a search of more than [`LARGE_HARMONICS`] harmonics or [`LARGE_CANDIDATES`]
/// candidates unless `allow_large`: its time grows with harmonics × candidates.
pub fn check_search_size(harmonics: usize, candidates: usize, allow_large: bool) -> Result<(), ExciteError> {
    if !allow_large && (harmonics > LARGE_HARMONICS || candidates > LARGE_CANDIDATES) {
        return Err(ExciteError::Setting(format!(
            "{harmonics} harmonics and {candidates} candidates: the search evaluates each of 3 × {candidates} \
             candidates at {CHECK_SAMPLES} samples with the regressor; above {LARGE_HARMONICS} harmonics or \
             {LARGE_CANDIDATES} candidates it runs for hours: give fewer, or allow a large search \
             (--allow-large, allow_large=True)"
        )));
    }
    Ok(())
}

/// Searches an exciting trajectory for `model` (see the module docs).
pub fn excite(model: &Model, s: &ExciteSettings) -> Result<Excitation, ExciteError> {
    if !(s.period.is_finite() && s.period > 0.0)
        || s.harmonics == 0
        || !(s.amplitude > 0.0 && s.amplitude <= 1.0)
    {
        return Err(ExciteError::Setting(format!(
            "the period must be positive, the harmonics at least one and the amplitude in (0, 1]; got {} s, {}, {}",
            s.period, s.harmonics, s.amplitude
        )));
    }
    let base =
        base_parameters(model, &sample_states(model, 60)).map_err(|e| ExciteError::Setting(e.to_string()))?;
    let [radius, angle] = task_workspace(model);
    let bound = Vector6::new(radius, radius, radius, angle, angle, angle) * (s.amplitude / 3f64.sqrt());
    let w = std::f64::consts::TAU / s.period;
    let home = model.home_pose();
    let mut rng = StdRng::seed_from_u64(s.seed);
    let mut best: Option<(Fourier, (f64, f64, f64))> = None;
    let mut feasible = 0;
    for _ in 0..s.candidates {
        let (a, b) = draw(&mut rng, &bound, s.harmonics, w);
        let f = Fourier { centre: home, period: s.period, a, b, duration: s.period };
        if let Some(fig) = evaluate(model, &base, &f, s) {
            feasible += 1;
            if best.as_ref().is_none_or(|(_, b)| fig.0 < b.0)
                && let Some(fig) = checked_densely(model, &f, s, fig)
            {
                best = Some((f, fig));
            }
        }
    }
    let Some((mut f, mut fig)) = best else {
        return Err(ExciteError::Infeasible { candidates: s.candidates });
    };
    for i in 0..s.refinements {
        // Steps shrinking from a quarter of the bound to a fiftieth.
        let scale = 0.25 * (0.08_f64).powf(i as f64 / s.refinements.max(1) as f64);
        let (da, db) = draw(&mut rng, &bound, s.harmonics, w);
        let a: Vec<Vector6<f64>> = f.a.iter().zip(&da).map(|(x, d)| x + d * scale).collect();
        let b: Vec<Vector6<f64>> = f.b.iter().zip(&db).map(|(x, d)| x + d * scale).collect();
        // Keep the excursion bound: rescale a coordinate whose bound the step broke.
        let mut excursion = Vector6::zeros();
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            excursion += (x.abs() + y.abs()) / ((k + 1) as f64 * w);
        }
        let shrink =
            Vector6::from_fn(|j, _| if excursion[j] > bound[j] { bound[j] / excursion[j] } else { 1.0 });
        let a = a.iter().map(|x| x.component_mul(&shrink)).collect();
        let b = b.iter().map(|x| x.component_mul(&shrink)).collect();
        let candidate = Fourier { centre: home, period: s.period, a, b, duration: s.period };
        if let Some(c) = evaluate(model, &base, &candidate, s)
            && c.0 < fig.0
            && let Some(c) = checked_densely(model, &candidate, s, c)
        {
            f = candidate;
            fig = c;
        }
    }
    Ok(Excitation { trajectory: f, condition: fig.0, peak_speed: fig.1, peak_force: fig.2, feasible })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A candidate whose speed peaks between the search's check points, under a limit set between
    /// its peak at those points and its peak at the dense ones: the search's check passes it, the
    /// dense check refuses it (with the limit above both, both pass it).
    #[test]
    fn a_peak_between_the_check_points_is_refused() {
        let model = Model::preset("gough-stewart").unwrap();
        let [radius, angle] = task_workspace(&model);
        let bound = Vector6::new(radius, radius, radius, angle, angle, angle) * 0.3;
        let (period, harmonics) = (4.0, 5);
        let mut rng = StdRng::seed_from_u64(5);
        let (a, b) = draw(&mut rng, &bound, harmonics, std::f64::consts::TAU / period);
        let f = Fourier { centre: model.home_pose(), period, a, b, duration: period };
        let base = base_parameters(&model, &sample_states(&model, 60)).unwrap();
        let free = ExciteSettings { period, harmonics, ..ExciteSettings::default() };
        let (sampled, _) = peaks(&model, &f, &free, CHECK_SAMPLES).unwrap();
        let (dense, _) = peaks(&model, &f, &free, DENSE_SAMPLES).unwrap();
        assert!(dense > sampled, "the dense check finds the higher peak: {dense} against {sampled}");
        let between = ExciteSettings { speed_limit: Some(0.5 * (sampled + dense)), ..free };
        let fig = evaluate(&model, &base, &f, &between).expect("the check points pass it");
        assert_eq!(checked_densely(&model, &f, &between, fig), None);
        let above = ExciteSettings { speed_limit: Some(dense * 1.001), ..free };
        let fig = evaluate(&model, &base, &f, &above).unwrap();
        assert_eq!(checked_densely(&model, &f, &above, fig).map(|c| c.1), Some(dense));
    }
}
