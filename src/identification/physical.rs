//! Physically consistent parameters: a map θ ↦ π(θ) from unconstrained coordinates onto the
//! standard parameters of the models a rigid body can have, and the fit over it.
//!
//! The physical π form a convex set: positive masses, inertias obeying the triangle
//! inequality, centres of mass on their links, friction ≥ 0. A least-squares fit in π leaves
//! it as soon as a direction is weakly determined (the servo hexapod's crank inertia came out
//! negative), and pulling the whole fit towards the nominal until it is physical again spoils
//! the directions the data do determine (held-out forces 3× the noise instead of 1×). Instead
//! the fit runs over θ, where every point is physical:
//! - the platform: m = M e^θ₀, c = ℓ (θ₁, θ₂, θ₃), and the second moments about the centre of
//!   mass Σ = ∫ r rᵀ dm = m ℓ² L Lᵀ with L lower triangular, its diagonal e^θ (a log-Cholesky
//!   factor); the inertia I_c = tr(Σ) 𝟙 − Σ then obeys the triangle inequality (Σ ≻ 0 is
//!   exactly that), and I_P = I_c + m (|c|² 𝟙 − c cᵀ);
//! - a link: m = M e^a, its centre of mass e = R σ(b) on the shortest link (σ the logistic
//!   function, R that link's length), I⊥ = m ℓ² e^c, and its axial moment I_xx = 2 I⊥ σ(d)
//!   (the triangle inequality 0 ≤ I_xx ≤ 2 I⊥ of an axisymmetric body); π = (m, m e, I⊥ + m e²,
//!   I_xx);
//! - a piston: the same with e = ℓ e^b (its centre of mass anywhere beyond its joint);
//! - a cylinder, whose mass π leaves at the nominal m₀: e = ℓ e^a, I⊥ = m₀ ℓ² e^b; the 6-UPS
//!   leg's axial moment (cylinder and piston together, which spin together) is
//!   I_xx = 2 (I⊥c + I⊥p) σ(d);
//! - a crank, whose centre-of-mass offset e_c π leaves at the nominal: m_c e_c = M e_c e^a and
//!   J = m_c e_c² + M ℓ² e^b (J about the motor axis is at least the parallel-axis term);
//! - an actuator's slider: m = M e^a;
//! - the drives' reflected rotor inertias: J θ; friction: V θ for the viscous terms, C θ for the
//!   Coulomb terms and the offsets. They enter π linearly; the bounds of the rotor inertias and
//!   of the viscous and Coulomb terms (≥ 0) are kept by an active set ([`fit`]).
//!
//! M is the moving mass, ℓ the characteristic length, J a typical reflected inertia (M, or M ℓ²
//! for a 6-RUS), V and C an actuator's typical viscous and Coulomb scales: they only make θ of order one. The fit minimizes
//! ‖W̃ π(θ) − τ̃‖² + ε ‖D⁻¹ (π(θ) − π_nom)‖² by Levenberg–Marquardt (the `levenberg-marquardt`
//! crate, MINPACK's algorithm); W̃ enters through the R of its QR factorization, so each step
//! costs a problem of twice the size of π whatever the length of the log. The objective is
//! convex in π and the map is onto the interior of the bodies' physical set, so the minimum
//! found is the constrained minimum in π.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Matrix3};
use nalgebra_lm as lm;
use num_dual::{Dual64, DualNum};

use super::parameters::{Held, Typical, held};
use crate::legs::LegKind;
use crate::model::Model;

/// Relative floor that moves a parameter on the boundary of the physical set (a massless crank,
/// a flat platform, a centre of mass at a link's end) just inside it, where θ is finite; far
/// below any parameter's uncertainty.
const INTERIOR: f64 = 1e-9;

/// The residual of a trial point whose π is not finite: large enough that no real cost is
/// near it, small enough that its sum of squares stays finite.
const REJECTED_RESIDUAL: f64 = 1e100;

/// At most this many rounds of the friction bounds' active set (each frees or holds at least
/// one of the twelve viscous and Coulomb terms; a handful suffice).
const ACTIVE_SET_ROUNDS: usize = 40;

/// The map θ ↦ π for one model's type and sizes.
#[derive(Debug, Clone)]
pub(crate) struct Physical {
    kind: LegKind,
    /// M, ℓ, V and C.
    typical: Typical,
    held: Held,
}

fn logistic<T: DualNum<Primitive = f64> + Copy>(b: T) -> T {
    ((-b).exp() + 1.0).recip()
}

/// d with I_xx = 2 I⊥ σ(d) (moved just inside (0, 2 I⊥) on its ends); none outside [0, 2 I⊥].
fn axial_theta(axial: f64, perp: f64) -> Option<f64> {
    let bound = 2.0 * perp;
    if !(bound > 0.0 && (-INTERIOR * bound..=bound * (1.0 + INTERIOR)).contains(&axial)) {
        return None;
    }
    let u = (axial / bound).clamp(INTERIOR, 1.0 - INTERIOR);
    Some((u / (1.0 - u)).ln())
}

impl Physical {
    pub(crate) fn new(nominal: &Model) -> Self {
        Physical { kind: nominal.kind(), typical: Typical::of(nominal), held: held(nominal.spec()) }
    }

    /// The coordinates of the rotor inertias and the viscous and Coulomb terms, the ones bounded
    /// below by zero (θ and π share their indices).
    pub(crate) fn bounded(&self) -> Vec<usize> {
        let start = 10 + super::parameters::leg_parameters(self.kind).len();
        (start..start + 12).chain(start + 18..start + 24).collect()
    }

    /// J, the typical reflected inertia.
    fn rotor_scale(&self) -> f64 {
        let m = self.typical.mass;
        if self.kind == LegKind::Rus { m * self.typical.length * self.typical.length } else { m }
    }

    /// π(θ), for f64 or a dual number (θ of the viscous and Coulomb terms ≥ 0: [`fit`] keeps
    /// them there).
    pub(crate) fn pi<T: DualNum<Primitive = f64> + Copy>(&self, theta: &[T]) -> Vec<T> {
        let (m_s, ell) = (self.typical.mass, self.typical.length);
        let mut out = Vec::with_capacity(theta.len());
        // The platform.
        let t = &theta[..10];
        let m = t[0].exp() * m_s;
        let c = [t[1] * ell, t[2] * ell, t[3] * ell];
        let (l00, l10, l11, l20, l21, l22) = (t[4].exp(), t[5], t[6].exp(), t[7], t[8], t[9].exp());
        let k = m * (ell * ell);
        let s00 = l00 * l00 * k;
        let s01 = l00 * l10 * k;
        let s02 = l00 * l20 * k;
        let s11 = (l10 * l10 + l11 * l11) * k;
        let s12 = (l10 * l20 + l11 * l21) * k;
        let s22 = (l20 * l20 + l21 * l21 + l22 * l22) * k;
        out.extend([m, m * c[0], m * c[1], m * c[2]]);
        out.extend([
            s11 + s22 + m * (c[1] * c[1] + c[2] * c[2]),
            s00 + s22 + m * (c[0] * c[0] + c[2] * c[2]),
            s00 + s11 + m * (c[0] * c[0] + c[1] * c[1]),
            -s01 - m * c[0] * c[1],
            -s02 - m * c[0] * c[2],
            -s12 - m * c[1] * c[2],
        ]);
        // The leg bodies, from (mass, offset, I⊥).
        let body = |m: T, e: T, perp: T| [m, m * e, perp + m * e * e];
        let link = |t: &[T]| {
            let m = t[0].exp() * m_s;
            let perp = m * (ell * ell) * t[2].exp();
            let [m, h, j] = body(m, logistic(t[1]) * self.held.link_reach, perp);
            [m, h, j, perp * 2.0 * logistic(t[3])]
        };
        let t = &theta[10..];
        let used = match self.kind {
            LegKind::Pus => {
                out.push(t[0].exp() * m_s);
                out.extend(link(&t[1..5]));
                5
            }
            LegKind::Rus => {
                let e_c = self.held.crank_offset;
                let h = t[0].exp() * (m_s * e_c);
                out.extend([h * e_c + t[1].exp() * (m_s * ell * ell), h]);
                out.extend(link(&t[2..6]));
                6
            }
            LegKind::Ups => {
                let m0 = self.held.cylinder_mass;
                let perp_c = t[1].exp() * (m0 * ell * ell);
                let [_, h, j] = body(T::from(m0), t[0].exp() * ell, perp_c);
                out.extend([h, j]);
                let m = t[2].exp() * m_s;
                let perp_p = m * (ell * ell) * t[4].exp();
                out.extend(body(m, t[3].exp() * ell, perp_p));
                out.push((perp_c + perp_p) * 2.0 * logistic(t[5]));
                6
            }
        };
        let f = &t[used..];
        out.extend(f[..6].iter().map(|&s| s * self.typical.viscous));
        out.extend(f[6..18].iter().map(|&s| s * self.typical.force));
        out.extend(f[18..24].iter().map(|&s| s * self.rotor_scale()));
        out
    }

    /// dπ/dθ at θ, exact (forward-mode dual numbers, one direction per column).
    pub(crate) fn jacobian(&self, theta: &[f64]) -> DMatrix<f64> {
        let n = theta.len();
        let mut out = DMatrix::zeros(n, n);
        for j in 0..n {
            let seeded: Vec<Dual64> = theta
                .iter()
                .enumerate()
                .map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 }))
                .collect();
            for (i, p) in self.pi(&seeded).iter().enumerate() {
                out[(i, j)] = p.eps;
            }
        }
        out
    }

    /// θ with π(θ) = π, body by body (moved just inside the physical set where π is on its
    /// boundary); where a body of π is no rigid body's, that body's θ from `fallback`, a
    /// physical π (the nominal model's).
    pub(crate) fn theta(&self, pi: &[f64], fallback: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(pi.len());
        let pick = |block: std::ops::Range<usize>, f: &dyn Fn(&[f64]) -> Option<Vec<f64>>| {
            f(&pi[block.clone()])
                .or_else(|| f(&fallback[block.clone()]))
                .expect("the nominal model's bodies are rigid bodies")
        };
        out.extend(pick(0..10, &|p| self.platform_theta(p)));
        let link = |p: &[f64]| {
            let mut t = self.body_theta(&p[..3], Some(self.held.link_reach))?;
            let perp = p[2] - p[1] * p[1] / p[0];
            t.push(axial_theta(p[3], perp)?);
            Some(t)
        };
        let used = match self.kind {
            LegKind::Pus => {
                out.extend(pick(10..11, &|p| Some(vec![self.log(p[0], self.typical.mass)?])));
                out.extend(pick(11..15, &link));
                5
            }
            LegKind::Rus => {
                let e_c = self.held.crank_offset;
                out.extend(pick(10..12, &|p| {
                    let (j, h) = (p[0], p[1]);
                    let scale = self.typical.mass * e_c;
                    let a = self.log(h, scale)?;
                    let h = scale * a.exp();
                    Some(vec![
                        a,
                        self.log(j - h * e_c, self.typical.mass * self.typical.length * self.typical.length)?,
                    ])
                }));
                out.extend(pick(12..16, &link));
                6
            }
            LegKind::Ups => {
                let m0 = self.held.cylinder_mass;
                // Cylinder, piston and the leg's axial moment in one block: the axial moment's
                // bound is the two bodies' I⊥.
                out.extend(pick(10..16, &|p| {
                    let t = self.body_theta(&[m0, p[0], p[1]], None)?;
                    let piston = self.body_theta(&p[2..5], None)?;
                    let perp = (p[1] - p[0] * p[0] / m0) + (p[4] - p[3] * p[3] / p[2]);
                    // The cylinder's mass is held: its coordinate is dropped, and I⊥ is relative to m₀.
                    let mut out = vec![t[1], t[2]];
                    out.extend(piston);
                    out.push(axial_theta(p[5], perp)?);
                    Some(out)
                }));
                6
            }
        };
        let f = &pi[10 + used..];
        out.extend(f[..6].iter().map(|&v| v / self.typical.viscous));
        out.extend(f[6..18].iter().map(|&v| v / self.typical.force));
        out.extend(f[18..24].iter().map(|&v| v / self.rotor_scale()));
        out
    }

    /// ln(v / scale), v floored at [`INTERIOR`]·scale; none for a negative v.
    fn log(&self, v: f64, scale: f64) -> Option<f64> {
        (v >= 0.0 && v.is_finite()).then(|| (v / scale).max(INTERIOR).ln())
    }

    fn platform_theta(&self, p: &[f64]) -> Option<Vec<f64>> {
        let m = p[0];
        if !(m > 0.0) {
            return None;
        }
        let c = nalgebra::Vector3::new(p[1], p[2], p[3]) / m;
        let i_p = Matrix3::new(p[4], p[7], p[8], p[7], p[5], p[9], p[8], p[9], p[6]);
        let i_c = i_p - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        let sigma = Matrix3::identity() * (0.5 * i_c.trace()) - i_c;
        let k = m * self.typical.length * self.typical.length;
        // On the boundary (a flat platform) Σ is singular: moved inside by the floor.
        let floor = Matrix3::identity() * (INTERIOR * sigma.trace().abs().max(f64::MIN_POSITIVE));
        let l = (sigma / k).cholesky().or_else(|| ((sigma + floor) / k).cholesky())?.l();
        let mut out = vec![
            (m / self.typical.mass).ln(),
            c.x / self.typical.length,
            c.y / self.typical.length,
            c.z / self.typical.length,
        ];
        out.extend([l[(0, 0)].ln(), l[(1, 0)], l[(1, 1)].ln(), l[(2, 0)], l[(2, 1)], l[(2, 2)].ln()]);
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// θ = (a, b, c) of a body (m, h, J): the offset on a link of length `reach`, or beyond the
    /// joint without one.
    fn body_theta(&self, p: &[f64], reach: Option<f64>) -> Option<Vec<f64>> {
        let (m, h, j) = (p[0], p[1], p[2]);
        if !(m > 0.0) {
            return None;
        }
        let e = h / m;
        let b = match reach {
            Some(r) => {
                if !(-INTERIOR * r..=r * (1.0 + INTERIOR)).contains(&e) {
                    return None;
                }
                let u = (e / r).clamp(INTERIOR, 1.0 - INTERIOR);
                (u / (1.0 - u)).ln()
            }
            None => self.log(e, self.typical.length)?,
        };
        let e = match reach {
            Some(r) => r * logistic(b),
            None => self.typical.length * b.exp(),
        };
        let k = m * self.typical.length * self.typical.length;
        Some(vec![(m / self.typical.mass).ln(), b, self.log(j - m * e * e, k)?])
    }
}

/// The physical π closest to the data: minimizes ‖R π − z‖² + ε ‖D⁻¹ (π − π_nom)‖² over
/// π = π(θ) with the viscous and Coulomb terms ≥ 0, from the θ of `start` (a body of it that is
/// not physical starts at the nominal's). R and z are the QR-reduced weighted regressor and
/// forces (‖W̃ π − τ̃‖² = ‖R π − z‖² + const).
///
/// The friction terms enter π linearly and their bounds are handled by an active set: the terms
/// a fit makes negative are held at zero and the fit repeated; a held term whose gradient says
/// the objective falls as it grows is freed again; until neither happens (the KKT conditions of
/// the bounds). A smooth map onto [0, ∞) instead (s², eˢ) has no slope where the bound is
/// active, and the fit then crawls.
pub(crate) fn fit(
    physical: &Physical,
    r: &DMatrix<f64>,
    z: &DVector<f64>,
    epsilon: f64,
    scale: &DVector<f64>,
    nominal: &DVector<f64>,
    start: &DVector<f64>,
) -> DVector<f64> {
    let theta = physical.theta(start.as_slice(), nominal.as_slice());
    let n = theta.len();
    let bounded = physical.bounded();
    let mut problem = Fit {
        physical,
        r,
        z,
        pull: scale.map(|d| epsilon.sqrt() / d),
        nominal,
        theta: lm::DVector::from_vec(theta),
        held: vec![false; n],
    };
    for _ in 0..ACTIVE_SET_ROUNDS {
        for &j in &bounded {
            if problem.held[j] || problem.theta[j] < 0.0 {
                problem.held[j] = true;
                problem.theta[j] = 0.0;
            }
        }
        problem = LevenbergMarquardt::new().minimize(problem).0;
        let negative = bounded.iter().any(|&j| problem.theta[j] < 0.0);
        // ∂f/∂θ_j of the held terms: negative where growing the term would lower f.
        let (Some(res), Some(jac)) = (problem.residuals_at(), problem.jacobian_at(&[])) else { break };
        let gradient = jac.transpose() * res;
        let release = bounded
            .iter()
            .copied()
            .filter(|&j| problem.held[j])
            .min_by(|&a, &b| gradient[a].total_cmp(&gradient[b]));
        match release {
            Some(j) if !negative && gradient[j] < 0.0 => problem.held[j] = false,
            _ if negative => {}
            _ => break,
        }
    }
    for j in bounded {
        problem.theta[j] = problem.theta[j].max(0.0);
    }
    DVector::from_vec(physical.pi(problem.theta.as_slice()))
}

/// The least-squares problem of [`fit`] in the form `levenberg-marquardt` takes (its vectors
/// are those of its own nalgebra version, copied at this boundary).
struct Fit<'a> {
    physical: &'a Physical,
    r: &'a DMatrix<f64>,
    z: &'a DVector<f64>,
    /// √ε / D.
    pull: DVector<f64>,
    nominal: &'a DVector<f64>,
    theta: lm::DVector<f64>,
    /// Coordinates held where they are (friction terms at their bound).
    held: Vec<bool>,
}

impl Fit<'_> {
    /// The residuals at θ.
    fn residuals_at(&self) -> Option<lm::DVector<f64>> {
        let pi = DVector::from_vec(self.physical.pi(self.theta.as_slice()));
        let data = self.r * &pi - self.z;
        let pull = (&pi - self.nominal).component_mul(&self.pull);
        let out: Vec<f64> = data.iter().chain(pull.iter()).copied().collect();
        out.iter().all(|v| v.is_finite()).then(|| lm::DVector::from_vec(out))
    }

    /// The Jacobian at θ, with the columns of the `held` coordinates zero.
    fn jacobian_at(&self, held: &[bool]) -> Option<lm::DMatrix<f64>> {
        let d = self.physical.jacobian(self.theta.as_slice());
        let data = self.r * &d;
        let pull = DMatrix::from_diagonal(&self.pull) * &d;
        let n = d.ncols();
        let out = lm::DMatrix::from_fn(data.nrows() + n, n, |i, j| {
            if held.get(j).copied().unwrap_or(false) {
                0.0
            } else if i < data.nrows() {
                data[(i, j)]
            } else {
                pull[(i - data.nrows(), j)]
            }
        });
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}

impl LeastSquaresProblem<f64, lm::Dyn, lm::Dyn> for Fit<'_> {
    type ResidualStorage = lm::VecStorage<f64, lm::Dyn, lm::U1>;
    type JacobianStorage = lm::VecStorage<f64, lm::Dyn, lm::Dyn>;
    type ParameterStorage = lm::VecStorage<f64, lm::Dyn, lm::U1>;

    fn set_params(&mut self, theta: &lm::DVector<f64>) {
        self.theta.copy_from(theta);
    }

    fn params(&self) -> lm::DVector<f64> {
        self.theta.clone()
    }

    /// A trial θ whose π overflows (a step too long along a log coordinate) gets residuals far
    /// above any real one instead of none, so that Levenberg–Marquardt rejects the step and
    /// shortens it: `None` would end the fit at that trial point.
    fn residuals(&self) -> Option<lm::DVector<f64>> {
        self.residuals_at()
            .or_else(|| Some(lm::DVector::from_element(self.r.nrows() + self.theta.len(), REJECTED_RESIDUAL)))
    }

    fn jacobian(&self) -> Option<lm::DMatrix<f64>> {
        self.jacobian_at(&self.held)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identification::parameters::{model_with_parameters, standard_parameters};

    /// dπ/dθ against central differences: their truncation error at a step of 1e-6 on θ of
    /// order one is about 1e-12, their rounding 1e-10, both relative to the column.
    const FINITE_DIFFERENCE: f64 = 1e-6;
    const DIFFERENCE_AGREEMENT: f64 = 1e-6;
    /// The nominal π comes back moved inside the physical set by the floors, [`INTERIOR`] of a
    /// body's own scale: within a hundred times that of the parameter's scale (a hundredth of
    /// its unit's typical value, or its nominal magnitude).
    const NOMINAL_MOVED: f64 = 100.0 * INTERIOR;
    /// π(θ(π)) = π up to the rounding of exp/ln and a Cholesky factorization.
    const ROUND_TRIP: f64 = 1e-11;

    /// θ moved by `offset(j)` in each coordinate j, its bounded friction terms kept ≥ 0.
    fn moved(physical: &Physical, theta: &[f64], mut offset: impl FnMut(usize) -> f64) -> Vec<f64> {
        let bounded = physical.bounded();
        theta
            .iter()
            .enumerate()
            .map(|(j, t)| {
                let v = t + offset(j);
                if bounded.contains(&j) { v.abs() } else { v }
            })
            .collect()
    }

    #[test]
    fn every_theta_makes_a_model_and_the_nominal_is_found_again() {
        for preset in ["rcid", "gough-stewart", "servo-hexapod", "hexaglide"] {
            let nominal = Model::preset(preset).unwrap();
            let physical = Physical::new(&nominal);
            let pi_nom = standard_parameters(&nominal);
            let theta = physical.theta(pi_nom.as_slice(), pi_nom.as_slice());
            let back = physical.pi(&theta);
            let scale = crate::identification::estimate::scales(&nominal, &pi_nom);
            for (j, (a, b)) in back.iter().zip(pi_nom.iter()).enumerate() {
                assert!((a - b).abs() <= NOMINAL_MOVED * scale[j], "{preset} π[{j}]: {a} vs {b}");
            }
            // Far-off coordinates still make rigid bodies that the model file accepts.
            let mut rng = 0x9e37_79b9_7f4a_7c15u64;
            for _ in 0..200 {
                let wild = moved(&physical, &theta, |_| {
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    6.0 * ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                });
                let pi = physical.pi(&wild);
                model_with_parameters(&nominal, &pi).unwrap_or_else(|e| panic!("{preset}: {e}"));
                // And θ(π(θ)) = θ.
                let again = physical.theta(&pi, pi_nom.as_slice());
                let round = physical.pi(&again);
                for (a, b) in round.iter().zip(&pi) {
                    assert!((a - b).abs() <= ROUND_TRIP * b.abs().max(INTERIOR), "{preset}: {a} vs {b}");
                }
            }
            // The exact Jacobian against finite differences.
            let d = physical.jacobian(&theta);
            for j in 0..theta.len() {
                let at = |s: f64| {
                    let mut t = theta.clone();
                    t[j] += s;
                    physical.pi(&t)
                };
                let (plus, minus) = (at(FINITE_DIFFERENCE), at(-FINITE_DIFFERENCE));
                for i in 0..theta.len() {
                    let fd = (plus[i] - minus[i]) / (2.0 * FINITE_DIFFERENCE);
                    let scale = d.column(j).amax().max(f64::MIN_POSITIVE);
                    assert!(
                        (fd - d[(i, j)]).abs() <= DIFFERENCE_AGREEMENT * scale,
                        "{preset} ∂π{i}/∂θ{j}: {fd} vs {}",
                        d[(i, j)]
                    );
                }
            }
        }
    }

    /// An axisymmetric body's axial moment ranges over the whole of the triangle inequality
    /// 0 ≤ I_xx ≤ 2 I⊥ (a flat disc at the top): just inside it, at 1.9 I⊥, π survives the round
    /// trip through θ; beyond it, at 2.1 I⊥, θ falls back to the nominal's. I⊥ from the
    /// definitions: J − h²/m about the centre of mass (the 6-UPS leg's cylinder and piston
    /// together, the cylinder's mass that of the model file).
    #[test]
    fn the_axial_moment_ranges_over_the_whole_triangle_inequality() {
        for preset in ["rcid", "gough-stewart", "servo-hexapod", "hexaglide"] {
            let nominal = Model::preset(preset).unwrap();
            let physical = Physical::new(&nominal);
            let pi_nom = standard_parameters(&nominal);
            let names = crate::identification::names(nominal.kind());
            let at = |name: &str| names.iter().position(|s| s == name).unwrap();
            let about_com = |m: f64, h: f64, j: f64| j - h * h / m;
            let (axial, perp) = match nominal.kind() {
                LegKind::Ups => {
                    let m_c = nominal.spec().cylinder.as_ref().unwrap().mass.unwrap();
                    let p = |n: &str| pi_nom[at(n)];
                    let perp = about_com(m_c, p("cylinder.first_moment"), p("cylinder.inertia_about_joint"))
                        + about_com(
                            p("piston.mass"),
                            p("piston.first_moment"),
                            p("piston.inertia_about_joint"),
                        );
                    (at("leg.axial_inertia"), perp)
                }
                _ => {
                    let p = |n: &str| pi_nom[at(n)];
                    (
                        at("link.axial_inertia"),
                        about_com(p("link.mass"), p("link.first_moment"), p("link.inertia_about_joint")),
                    )
                }
            };
            assert!(perp > 0.0, "{preset}: I⊥ = {perp}");
            let with_axial = |v: f64| {
                let mut pi = pi_nom.clone();
                pi[axial] = v;
                physical.pi(&physical.theta(pi.as_slice(), pi_nom.as_slice()))[axial]
            };
            let inside = with_axial(1.9 * perp);
            assert!(
                (inside - 1.9 * perp).abs() <= ROUND_TRIP * perp,
                "{preset}: 1.9 I⊥ came back as {inside}"
            );
            let beyond = with_axial(2.1 * perp);
            assert!(
                (beyond - pi_nom[axial]).abs() <= NOMINAL_MOVED * perp,
                "{preset}: 2.1 I⊥ came back as {beyond}, not the nominal {}",
                pi_nom[axial]
            );
        }
    }

    /// Levenberg–Marquardt stops when a step would lower f = ‖r‖² by less than 30 ε relative,
    /// so each weighted coordinate ends within about √(30 ε f_min) of the minimum (8e-8 √f_min);
    /// with f_min = 0, to rounding. Both with a factor of ten to spare.
    const STOP_RELATIVE: f64 = 1e-6;
    const STOP_ABSOLUTE: f64 = 1e-10;

    /// With a diagonal R the problem separates: each coordinate's minimum is its target, a
    /// friction coefficient whose target is negative is held at zero (the bound's closed form),
    /// and a crank inertia below the parallel-axis term m_c e_c² goes to the nearest point of
    /// J = e_c (m_c e_c) (a projection onto a line in the scaled coordinates).
    #[test]
    fn the_fit_finds_the_constrained_minimum() {
        for preset in ["rcid", "gough-stewart", "servo-hexapod", "hexaglide"] {
            let nominal = Model::preset(preset).unwrap();
            let physical = Physical::new(&nominal);
            let pi_nom = standard_parameters(&nominal);
            let n = pi_nom.len();
            let names = crate::identification::names(nominal.kind());
            // A physical target away from the nominal.
            let theta = physical.theta(pi_nom.as_slice(), pi_nom.as_slice());
            let shifted = moved(&physical, &theta, |j| 0.3 * ((j % 5) as f64 - 2.0));
            let physical_target = DVector::from_vec(physical.pi(&shifted));
            // The same with negative viscous and Coulomb terms on two actuators.
            let viscous2 = names.iter().position(|s| s == "friction.viscous2").unwrap();
            let coulomb5 = names.iter().position(|s| s == "friction.coulomb5").unwrap();
            let mut beyond = physical_target.clone();
            beyond[viscous2] = -0.2 * physical.typical.viscous;
            beyond[coulomb5] = -0.1 * physical.typical.force;
            // R = diag(1 / scale), so that every coordinate weighs alike; the pull negligible.
            let scale = crate::identification::estimate::scales(&nominal, &pi_nom);
            let r = DMatrix::from_diagonal(&scale.map(|s| 1.0 / s));
            // An offset, of either sign, is free.
            let offset3 = names.iter().position(|s| s == "friction.offset3").unwrap();
            beyond[offset3] = -0.3 * physical.typical.force;
            let mut held = beyond.clone();
            held[viscous2] = 0.0;
            held[coulomb5] = 0.0;
            let mut cases = vec![
                (r.clone(), physical_target.clone(), physical_target.clone()),
                (r.clone(), beyond.clone(), held),
            ];
            // Two coupled terms, both negative unconstrained (u = π/scale = (−1, −0.1)) with
            // rows u₁ − u₂ and 0.3 u₂: holding both at zero, the gradient frees the second,
            // whose minimum with u₁ = 0 is u₂ = −0.1 + 1/1.09.
            let (p, q) = (names.iter().position(|s| s == "friction.viscous1").unwrap(), viscous2 + 4);
            let mut coupled = r.clone();
            coupled[(p, q)] = -1.0 / scale[q];
            coupled[(q, q)] = 0.3 / scale[q];
            let mut target = physical_target.clone();
            target[p] = -scale[p];
            target[q] = -0.1 * scale[q];
            let mut expected = target.clone();
            expected[p] = 0.0;
            expected[q] = (-0.1 + 1.0 / 1.09) * scale[q];
            cases.push((coupled, target, expected));
            if nominal.kind() == LegKind::Rus {
                // π = (…, J, m_c e_c, …) at 10, 11; J = e_c h on the boundary.
                let (mut target, e_c) = (physical_target.clone(), physical.held.crank_offset);
                target[10] = 0.3 * e_c * target[11];
                let k = e_c * scale[11] / scale[10];
                let t = (k * target[10] / scale[10] + target[11] / scale[11]) / (k * k + 1.0);
                let mut expected = target.clone();
                expected[10] = scale[10] * k * t;
                expected[11] = scale[11] * t;
                cases.push((r.clone(), target, expected));
            }
            for (r, target, expected) in &cases {
                let f_min = (r * (expected - target)).norm_squared();
                let found = fit(&physical, r, &(r * target), 1e-16, &scale, &pi_nom, &pi_nom);
                for j in 0..n {
                    let off = ((found[j] - expected[j]) / scale[j]).abs();
                    assert!(
                        off <= STOP_ABSOLUTE + STOP_RELATIVE * f_min.sqrt(),
                        "{preset} {}: {} vs {} (f_min {f_min})",
                        names[j],
                        found[j],
                        expected[j]
                    );
                }
            }
        }
    }
}
