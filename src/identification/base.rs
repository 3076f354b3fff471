//! The base parameters: the linear combinations of π that the actuator forces determine.
//!
//! Some parameters never change τ (the cylinder of a 6-UPS turns about a fixed point, so only
//! its first moment enters), others only in fixed combinations (a link's mass at its platform
//! joint acts as a point mass on the platform, so it adds to the platform's mass, first moments
//! and inertia). With W the regressors of many states stacked, the columns of W are taken in the
//! order of π and each one kept when it is independent of those kept before (its part orthogonal
//! to them, relative to its norm, above [`INDEPENDENCE`]): the kept parameters π₁ are the
//! leading terms of the base parameters and the others, π₂, have W₂ = W₁ K, so that
//! W π = W₁ (π₁ + K π₂) and π_b = π₁ + K π₂.

use nalgebra::{DMatrix, DVector, Vector6};

use super::parameters::names;
use super::regressor::regressor;
use crate::error::Result;
use crate::model::Model;

/// Smallest part of a regressor column orthogonal to the columns kept before it, relative to the
/// column's norm, for its parameter to be independent. Structural dependencies leave rounding,
/// ~1e-14; an identifiable parameter over a spread of states leaves ≳ 1e-4.
pub const INDEPENDENCE: f64 = 1e-8;

/// Coefficients of K below this (for unit regressor columns, relative to the largest that builds
/// the same dependent column, or to 1) are rounding of a zero and are set to zero.
pub const NEGLIGIBLE_COEFFICIENT: f64 = 1e-9;

/// The base parameters of a model: π_b = π₁ + K π₂.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    /// Names of π, in order.
    pub names: Vec<String>,
    /// Indices in π of the leading parameter of each base parameter (π₁), increasing.
    pub independent: Vec<usize>,
    /// Indices in π of the parameters that only enter through combinations (π₂), increasing.
    pub dependent: Vec<usize>,
    /// K: base parameter j is `π[independent[j]] + Σ_k K[(j, k)] π[dependent[k]]`.
    pub k: DMatrix<f64>,
}

impl BaseParameters {
    /// The number of base parameters.
    pub fn len(&self) -> usize {
        self.independent.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.independent.is_empty()
    }
    /// π_b from π.
    pub fn of(&self, pi: &DVector<f64>) -> DVector<f64> {
        let p1 = DVector::from_iterator(self.len(), self.independent.iter().map(|&i| pi[i]));
        let p2 = DVector::from_iterator(self.dependent.len(), self.dependent.iter().map(|&i| pi[i]));
        p1 + &self.k * p2
    }
    /// The columns of the base regressor from a full one: W₁ (rows of `y` kept as they are).
    pub fn columns<R: nalgebra::Dim, S: nalgebra::storage::Storage<f64, R, nalgebra::Dyn>>(
        &self,
        y: &nalgebra::Matrix<f64, R, nalgebra::Dyn, S>,
    ) -> DMatrix<f64> {
        DMatrix::from_fn(y.nrows(), self.len(), |r, c| y[(r, self.independent[c])])
    }
    /// The expression of base parameter `j` in the standard parameters, as the program prints it:
    /// `platform.mass + 6 link.mass + …`.
    pub fn expression(&self, j: usize) -> String {
        let mut out = self.names[self.independent[j]].clone();
        for (k, &c) in self.k.row(j).iter().enumerate() {
            if c == 0.0 {
                continue;
            }
            let sign = if c < 0.0 { '-' } else { '+' };
            let name = &self.names[self.dependent[k]];
            let mag = c.abs();
            if (mag - 1.0).abs() <= NEGLIGIBLE_COEFFICIENT {
                out += &format!(" {sign} {name}");
            } else {
                out += &format!(" {sign} {} {name}", crate::number::readable(mag));
            }
        }
        out
    }
}

/// The base parameters of `model` from its regressors at `states` ((x, ẋ, ẍ), spread over the
/// workspace: [`crate::effort::sample_states`] gives such a set).
pub fn base_parameters(
    model: &Model,
    states: &[(Vector6<f64>, Vector6<f64>, Vector6<f64>)],
) -> Result<BaseParameters> {
    let names = names(model.kind());
    let n = names.len();
    let mut w = DMatrix::zeros(6 * states.len(), n);
    for (s, (x, xd, xdd)) in states.iter().enumerate() {
        let r = regressor(model, x, xd, xdd, None)?;
        w.view_mut((6 * s, 0), (6, n)).copy_from(&r.y);
    }
    Ok(from_stacked(names, &w))
}

/// [`base_parameters`] from a stacked regressor W whose columns follow `names`.
pub fn from_stacked(names: Vec<String>, w: &DMatrix<f64>) -> BaseParameters {
    let n = w.ncols();
    // Sequential Gram–Schmidt (twice, for orthogonality to rounding) over the columns in order.
    let mut basis: Vec<DVector<f64>> = vec![];
    let (mut independent, mut dependent) = (vec![], vec![]);
    // Each column's norm (1 for a zero column), for the unit columns of the solve below.
    let mut norms = vec![1.0; n];
    for (c, column_norm) in norms.iter_mut().enumerate() {
        let col = w.column(c).into_owned();
        let norm = col.norm();
        if norm == 0.0 {
            dependent.push(c);
            continue;
        }
        *column_norm = norm;
        let mut v = col / norm;
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v -= b * d;
            }
        }
        let rest = v.norm();
        if rest > INDEPENDENCE {
            basis.push(v / rest);
            independent.push(c);
        } else {
            dependent.push(c);
        }
    }
    // K = argmin ‖W₁ K − W₂‖, exact where W₂ lies in the span of W₁. Solved with unit columns,
    // K = N₁ K̃ N₂⁻¹ (N = the columns' inverse norms), so that the parameters' units (columns of
    // 1e-9 beside 1e3) do not enter the solve's conditioning: K changes with the units as they do.
    let (n1, n2): (Vec<f64>, Vec<f64>) =
        (independent.iter().map(|&c| norms[c]).collect(), dependent.iter().map(|&c| norms[c]).collect());
    let w1 = DMatrix::from_fn(w.nrows(), independent.len(), |r, c| w[(r, independent[c])] / n1[c]);
    let w2 = DMatrix::from_fn(w.nrows(), dependent.len(), |r, c| w[(r, dependent[c])] / n2[c]);
    let k = if dependent.is_empty() {
        DMatrix::zeros(independent.len(), 0)
    } else {
        // W₁ has full column rank by construction: the SVD's least squares is the exact K.
        let mut unit = w1.svd(true, true).solve(&w2, 0.0).expect("the SVD was computed with both factors");
        // Coefficients that are rounding of a structural zero are zero (so that a base parameter
        // without contributions is exactly its leading parameter). Judged per dependent column in
        // the unit columns' dimensionless coefficients: a unit column w₂ₖ = Σⱼ K̃ⱼₖ w₁ⱼ, where a
        // coefficient below 1e-9 of the largest (or of 1) adds nothing to it, whatever the
        // parameters' units.
        for mut column in unit.column_iter_mut() {
            let largest = column.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for v in column.iter_mut() {
                if v.abs() <= NEGLIGIBLE_COEFFICIENT * largest {
                    *v = 0.0;
                }
            }
        }
        DMatrix::from_fn(independent.len(), dependent.len(), |j, k| unit[(j, k)] * n2[k] / n1[j])
    };
    BaseParameters { names, independent, dependent, k }
}
