//! Small fixed-size linear algebra generic over [`Real`].
//!
//! nalgebra's decompositions require `ComplexField`, which neither an operation-counting scalar
//! nor a lean scalar trait provides; a 6×6 LU with partial pivoting (for J_C) and a Cholesky solve
//! (for the inertia matrices) are a few lines each, so they are written here once, generic. Branches are
//! taken on the value part (`value()`), so a dual-number run follows the same path as the `f64`
//! run it differentiates.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVD, SVector, Vector3};

use crate::scalar::Real;

/// Sweeps of the SVD in [`condition_number`]: a 6×6 matrix converges in well under 20; the
/// bound stops one that does not (nalgebra's own default is no bound, and its SVD never ends
/// on some matrices with huge or tiny entries).
pub const SVD_MAX_ITERATIONS: usize = 500;

/// The 2-norm condition number σ_max / σ_min of a 6 × 6 matrix; infinite where it is singular,
/// has an entry that is not finite (the SVD is not attempted: it does not end on a NaN) or the
/// SVD does not converge in [`SVD_MAX_ITERATIONS`] sweeps.
pub fn condition_number(m: &Matrix6<f64>) -> f64 {
    if !m.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    // nalgebra's own tolerance (5 ε), so that the figures are those of `singular_values()`.
    match SVD::try_new(*m, false, false, 5.0 * f64::EPSILON, SVD_MAX_ITERATIONS) {
        Some(svd) => {
            let s = svd.singular_values;
            if s.min() > 0.0 { s.max() / s.min() } else { f64::INFINITY }
        }
        None => f64::INFINITY,
    }
}

/// The cross-product matrix: `skew(a) * b == a × b`.
#[inline(always)]
pub fn skew<S: Real>(a: &Vector3<S>) -> Matrix3<S> {
    let z = S::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// LU factorization with partial (row) pivoting of a square matrix, P·A = L·U.
#[derive(Debug, Clone, Copy)]
pub struct Lu<S: Real, const N: usize> {
    /// Row-major: L (unit diagonal, strictly below) and U (on and above the diagonal), rows in
    /// pivot order.
    lu: [[S; N]; N],
    /// Row k of P·A is row `perm[k]` of A.
    perm: [usize; N],
    /// 1 / u_kk (0 where u_kk = 0), so that solves multiply instead of divide.
    inv_diag: [S; N],
    /// min |u_kk| / max |u_kk|, a cheap estimate of the reciprocal condition number.
    pivot_ratio: f64,
}

impl<S: Real, const N: usize> Lu<S, N> {
    /// Factorizes `a`. Never fails: an exactly singular matrix gets `pivot_ratio() == 0`, and
    /// callers decide what ratio they accept before solving.
    #[inline]
    pub fn new(a: &SMatrix<S, N, N>) -> Self {
        let mut lu: [[S; N]; N] = core::array::from_fn(|r| core::array::from_fn(|c| a[(r, c)]));
        let mut perm: [usize; N] = core::array::from_fn(|k| k);
        let (mut min_pivot, mut max_pivot) = (f64::INFINITY, 0.0f64);
        let mut inv_diag = [S::zero(); N];
        for k in 0..N {
            let mut p = k;
            let mut best = lu[k][k].value().abs();
            for (r, row) in lu.iter().enumerate().skip(k + 1) {
                let m = row[k].value().abs();
                if m > best {
                    best = m;
                    p = r;
                }
            }
            if p != k {
                lu.swap(p, k);
                perm.swap(p, k);
            }
            // A NaN pivot (a column scaled by infinity) makes the matrix unusable: ratio 0.
            min_pivot = if best >= 0.0 { min_pivot.min(best) } else { 0.0 };
            max_pivot = max_pivot.max(best);
            if best == 0.0 {
                continue;
            }
            let inv = S::one() / lu[k][k];
            inv_diag[k] = inv;
            let pivot_row = lu[k];
            for row in lu.iter_mut().skip(k + 1) {
                let f = row[k] * inv;
                row[k] = f;
                for c in k + 1..N {
                    row[c] -= f * pivot_row[c];
                }
            }
        }
        // 0 for a matrix with an infinite pivot too (a column scaled by infinity), which no solve
        // can use.
        let pivot_ratio =
            if max_pivot > 0.0 && max_pivot < f64::INFINITY { min_pivot / max_pivot } else { 0.0 };
        Lu { lu, perm, inv_diag, pivot_ratio }
    }

    /// min |u_kk| / max |u_kk| (0 for a singular matrix).
    pub fn pivot_ratio(&self) -> f64 {
        self.pivot_ratio
    }

    /// Solves A x = b. The caller has checked `pivot_ratio() > 0`.
    #[inline]
    pub fn solve(&self, b: &SVector<S, N>) -> SVector<S, N> {
        let mut x: [S; N] = core::array::from_fn(|k| b[self.perm[k]]);
        for k in 0..N {
            let row = &self.lu[k];
            let mut v = x[k];
            for c in 0..k {
                v -= row[c] * x[c];
            }
            x[k] = v;
        }
        for k in (0..N).rev() {
            let row = &self.lu[k];
            let mut v = x[k];
            for c in k + 1..N {
                v -= row[c] * x[c];
            }
            x[k] = v * self.inv_diag[k];
        }
        SVector::from(x)
    }

    /// Solves Aᵀ x = b with the same factorization (Aᵀ = Uᵀ Lᵀ P).
    #[inline]
    pub fn solve_transpose(&self, b: &SVector<S, N>) -> SVector<S, N> {
        let mut y: [S; N] = core::array::from_fn(|k| b[k]);
        for k in 0..N {
            let mut v = y[k];
            for (row, yc) in self.lu[..k].iter().zip(&y[..k]) {
                v -= row[k] * *yc;
            }
            y[k] = v * self.inv_diag[k];
        }
        for k in (0..N).rev() {
            let mut v = y[k];
            for (row, yc) in self.lu[k + 1..].iter().zip(&y[k + 1..]) {
                v -= row[k] * *yc;
            }
            y[k] = v;
        }
        let mut x = SVector::<S, N>::zeros();
        for k in 0..N {
            x[self.perm[k]] = y[k];
        }
        x
    }
}

/// Solves A x = b for a symmetric positive definite A by Cholesky (A = L Lᵀ), reading only the
/// lower triangle. Fails with the offending ratio d_k / a_kk when a pivot d_k (the k-th
/// Schur complement) is not above `min_pivot_ratio · a_kk`: A is not (numerically) positive
/// definite.
pub fn cholesky_solve<S: Real, const N: usize>(
    a: &SMatrix<S, N, N>,
    b: &SVector<S, N>,
    min_pivot_ratio: f64,
) -> Result<SVector<S, N>, f64> {
    let mut l = SMatrix::<S, N, N>::zeros();
    for j in 0..N {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        // Written to refuse NaN as well as a small or negative pivot.
        let accepted = d.value() > min_pivot_ratio * a[(j, j)].value().abs();
        if !accepted {
            return Err(d.value() / a[(j, j)].value().abs());
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        let inv = S::one() / ljj;
        for i in j + 1..N {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s * inv;
        }
    }
    let mut y = *b;
    for i in 0..N {
        for k in 0..i {
            let yk = y[k];
            y[i] -= l[(i, k)] * yk;
        }
        y[i] /= l[(i, i)];
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            let yk = y[k];
            y[i] -= l[(k, i)] * yk;
        }
        y[i] /= l[(i, i)];
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Vector6};

    /// Residuals of a solve of a well-conditioned 6×6 system are a few ulps of its entries.
    const SOLVE_TOLERANCE: f64 = 1e-13;

    fn sample() -> Matrix6<f64> {
        // A fixed, well-conditioned matrix that needs pivoting (zero leading entry).
        Matrix6::from_fn(|r, c| if r == c { 0.0 } else { ((r * 7 + c * 3) % 11) as f64 / 5.0 - 1.0 })
            + Matrix6::from_fn(|r, c| {
                if r == 0 && c == 0 {
                    0.0
                } else if r == c {
                    4.0
                } else {
                    0.0
                }
            })
    }

    #[test]
    fn solves_and_transposed_solves_agree_with_the_matrix() {
        let a = sample();
        let lu = Lu::new(&a);
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 2.5);
        let x = lu.solve(&b);
        assert!((a * x - b).amax() < SOLVE_TOLERANCE);
        let y = lu.solve_transpose(&b);
        assert!((a.transpose() * y - b).amax() < SOLVE_TOLERANCE);
        assert!(lu.pivot_ratio() > 0.0);
    }

    #[test]
    fn singular_matrix_has_zero_pivot_ratio() {
        let mut a = sample();
        let row = a.row(1).into_owned();
        a.set_row(4, &(row * 2.0));
        assert!(Lu::new(&a).pivot_ratio() < 1e-15);
    }

    #[test]
    fn cholesky_solves_a_positive_definite_system_and_refuses_an_indefinite_one() {
        let m = sample();
        let a = m.transpose() * m + Matrix6::identity();
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 2.5);
        let x = cholesky_solve(&a, &b, 1e-12).unwrap();
        assert!((a * x - b).amax() < SOLVE_TOLERANCE * 10.0);
        let mut indefinite = a;
        indefinite[(3, 3)] = -1.0;
        assert!(cholesky_solve(&indefinite, &b, 1e-12).is_err());
    }

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&a) * b - a.cross(&b)).amax() < 1e-15);
    }
}
