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

/// The LU factorization's size: J_C is 6 × 6.
pub const LU_SIZE: usize = 6;

/// LU factorization with partial (row) pivoting of a 6 × 6 matrix, P·A = L·U, made in place:
/// the rows are written ([`Lu::rows_mut`]) and then factorized ([`Lu::factor`]), so that the
/// kinematics builds J_C straight into its factorization without a copy.
#[derive(Debug, Clone, Copy)]
pub struct Lu<S: Real> {
    /// Row-major: L (unit diagonal, strictly below) and U (on and above the diagonal), rows in
    /// pivot order.
    lu: [[S; LU_SIZE]; LU_SIZE],
    /// Row k of P·A is row `perm[k]` of A.
    perm: [usize; LU_SIZE],
    /// 1 / u_kk (0 where u_kk = 0), so that solves multiply instead of divide.
    inv_diag: [S; LU_SIZE],
    /// min |u_kk| / max |u_kk|, a cheap estimate of the reciprocal condition number.
    pivot_ratio: f64,
}

/// The running min and max of |u_kk| over the elimination steps.
struct PivotRange {
    min: f64,
    max: f64,
}

impl<S: Real> Lu<S> {
    /// The factorization of the identity (scratch that [`Lu::factor`] overwrites).
    #[inline(always)]
    pub fn identity() -> Self {
        let mut lu = [[S::zero(); LU_SIZE]; LU_SIZE];
        for (k, row) in lu.iter_mut().enumerate() {
            row[k] = S::one();
        }
        Lu { lu, perm: [0, 1, 2, 3, 4, 5], inv_diag: [S::one(); LU_SIZE], pivot_ratio: 1.0 }
    }

    /// Factorizes `a`. Never fails: an exactly singular matrix gets `pivot_ratio() == 0`, and
    /// callers decide what ratio they accept before solving.
    pub fn new(a: &SMatrix<S, LU_SIZE, LU_SIZE>) -> Self {
        let mut lu = Self::identity();
        for (r, row) in lu.rows_mut().iter_mut().enumerate() {
            *row = core::array::from_fn(|c| a[(r, c)]);
        }
        lu.factor();
        lu
    }

    /// The matrix's rows, to be written before [`Lu::factor`] (after it they hold L and U).
    #[inline(always)]
    pub fn rows_mut(&mut self) -> &mut [[S; LU_SIZE]; LU_SIZE] {
        &mut self.lu
    }

    /// Factorizes the rows in place. Each elimination step is its own instance of
    /// `Lu::eliminate`, whose loops have constant bounds and unroll: a third of the
    /// instructions of one loop over the steps (measured: about 480 against 1,460 per 6 × 6).
    #[inline(always)]
    pub fn factor(&mut self) {
        self.perm = core::array::from_fn(|k| k);
        let mut range = PivotRange { min: f64::INFINITY, max: 0.0 };
        self.eliminate::<0>(&mut range);
        self.eliminate::<1>(&mut range);
        self.eliminate::<2>(&mut range);
        self.eliminate::<3>(&mut range);
        self.eliminate::<4>(&mut range);
        self.eliminate::<5>(&mut range);
        // 0 for a matrix with an infinite pivot too (a column scaled by infinity), which no solve
        // can use.
        self.pivot_ratio =
            if range.max > 0.0 && range.max < f64::INFINITY { range.min / range.max } else { 0.0 };
    }

    /// Step K of the elimination: the pivot of column K (largest magnitude on or below the
    /// diagonal), the multipliers of the rows below it, and their update.
    #[inline(always)]
    fn eliminate<const K: usize>(&mut self, range: &mut PivotRange) {
        let lu = &mut self.lu;
        let mut p = K;
        let mut best = lu[K][K].value().abs();
        for (r, row) in lu.iter().enumerate().skip(K + 1) {
            let m = row[K].value().abs();
            if m > best {
                best = m;
                p = r;
            }
        }
        if p != K {
            lu.swap(p, K);
            self.perm.swap(p, K);
        }
        // A NaN pivot (a column scaled by infinity) makes the matrix unusable: ratio 0.
        range.min = if best >= 0.0 { range.min.min(best) } else { 0.0 };
        range.max = range.max.max(best);
        if best == 0.0 {
            self.inv_diag[K] = S::zero();
            return;
        }
        let inv = S::one() / lu[K][K];
        self.inv_diag[K] = inv;
        let pivot_row = lu[K];
        for row in lu.iter_mut().skip(K + 1) {
            let f = row[K] * inv;
            for c in K + 1..LU_SIZE {
                row[c] -= f * pivot_row[c];
            }
            row[K] = f;
        }
    }

    /// min |u_kk| / max |u_kk| (0 for a singular matrix).
    pub fn pivot_ratio(&self) -> f64 {
        self.pivot_ratio
    }

    /// Solves A x = b. The caller has checked `pivot_ratio() > 0`.
    #[inline]
    pub fn solve(&self, b: &SVector<S, LU_SIZE>) -> SVector<S, LU_SIZE> {
        let mut x: [S; LU_SIZE] = core::array::from_fn(|k| b[self.perm[k]]);
        for k in 0..LU_SIZE {
            let row = &self.lu[k];
            let mut v = x[k];
            for c in 0..k {
                v -= row[c] * x[c];
            }
            x[k] = v;
        }
        for k in (0..LU_SIZE).rev() {
            let row = &self.lu[k];
            let mut v = x[k];
            for c in k + 1..LU_SIZE {
                v -= row[c] * x[c];
            }
            x[k] = v * self.inv_diag[k];
        }
        SVector::from(x)
    }

    /// Solves Aᵀ x = b with the same factorization (Aᵀ = Uᵀ Lᵀ P).
    #[inline]
    pub fn solve_transpose(&self, b: &SVector<S, LU_SIZE>) -> SVector<S, LU_SIZE> {
        let mut y: [S; LU_SIZE] = core::array::from_fn(|k| b[k]);
        for k in 0..LU_SIZE {
            let mut v = y[k];
            for (row, yc) in self.lu[..k].iter().zip(&y[..k]) {
                v -= row[k] * *yc;
            }
            y[k] = v * self.inv_diag[k];
        }
        for k in (0..LU_SIZE).rev() {
            let mut v = y[k];
            for (row, yc) in self.lu[k + 1..].iter().zip(&y[k + 1..]) {
                v -= row[k] * *yc;
            }
            y[k] = v;
        }
        let mut x = SVector::<S, LU_SIZE>::zeros();
        for k in 0..LU_SIZE {
            x[self.perm[k]] = y[k];
        }
        x
    }
}

/// The Cholesky factor's size: the inertia matrices are 6 × 6.
pub const CHOLESKY_SIZE: usize = 6;

/// Solves A x = b for a symmetric positive definite 6 × 6 A by Cholesky (A = L Lᵀ), reading only
/// the lower triangle. Fails with the offending ratio d_k / a_kk when a pivot d_k (the k-th
/// Schur complement) is not above `min_pivot_ratio · a_kk`: A is not (numerically) positive
/// definite. Each column of the factor is its own instance of `cholesky_column`, whose loops
/// have constant bounds and unroll.
#[inline]
pub fn cholesky_solve<S: Real>(
    a: &SMatrix<S, CHOLESKY_SIZE, CHOLESKY_SIZE>,
    b: &SVector<S, CHOLESKY_SIZE>,
    min_pivot_ratio: f64,
) -> Result<SVector<S, CHOLESKY_SIZE>, f64> {
    let mut factor = CholeskyFactor {
        l: [[S::zero(); CHOLESKY_SIZE]; CHOLESKY_SIZE],
        inv_diag: [S::zero(); CHOLESKY_SIZE],
    };
    cholesky_column::<S, 0>(a, &mut factor, min_pivot_ratio)?;
    cholesky_column::<S, 1>(a, &mut factor, min_pivot_ratio)?;
    cholesky_column::<S, 2>(a, &mut factor, min_pivot_ratio)?;
    cholesky_column::<S, 3>(a, &mut factor, min_pivot_ratio)?;
    cholesky_column::<S, 4>(a, &mut factor, min_pivot_ratio)?;
    cholesky_column::<S, 5>(a, &mut factor, min_pivot_ratio)?;
    let CholeskyFactor { l, inv_diag } = &factor;
    // L y = b, then Lᵀ x = y.
    let mut y: [S; CHOLESKY_SIZE] = core::array::from_fn(|i| b[i]);
    for i in 0..CHOLESKY_SIZE {
        let mut v = y[i];
        for k in 0..i {
            v -= l[i][k] * y[k];
        }
        y[i] = v * inv_diag[i];
    }
    for i in (0..CHOLESKY_SIZE).rev() {
        let mut v = y[i];
        for k in i + 1..CHOLESKY_SIZE {
            v -= l[k][i] * y[k];
        }
        y[i] = v * inv_diag[i];
    }
    Ok(SVector::from(y))
}

/// L (row-major, on and below the diagonal) and 1 / l_jj.
struct CholeskyFactor<S: Real> {
    l: [[S; CHOLESKY_SIZE]; CHOLESKY_SIZE],
    inv_diag: [S; CHOLESKY_SIZE],
}

/// Column J of the Cholesky factor from A's lower triangle and the columns before it.
#[inline(always)]
fn cholesky_column<S: Real, const J: usize>(
    a: &SMatrix<S, CHOLESKY_SIZE, CHOLESKY_SIZE>,
    factor: &mut CholeskyFactor<S>,
    min_pivot_ratio: f64,
) -> Result<(), f64> {
    let l = &mut factor.l;
    let mut d = a[(J, J)];
    for v in &l[J][..J] {
        d -= *v * *v;
    }
    // Written to refuse NaN as well as a small or negative pivot.
    let accepted = d.value() > min_pivot_ratio * a[(J, J)].value().abs();
    if !accepted {
        return Err(d.value() / a[(J, J)].value().abs());
    }
    let ljj = d.sqrt();
    l[J][J] = ljj;
    let inv = S::one() / ljj;
    factor.inv_diag[J] = inv;
    for i in J + 1..CHOLESKY_SIZE {
        let mut s = a[(i, J)];
        for (lik, ljk) in l[i][..J].iter().zip(&l[J][..J]) {
            s -= *lik * *ljk;
        }
        l[i][J] = s * inv;
    }
    Ok(())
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

    /// A positive definite system: Mᵀ M + 𝟙 of the sample matrix, and a right-hand side.
    fn positive_definite_system() -> (Matrix6<f64>, Vector6<f64>) {
        let m = sample();
        (m.transpose() * m + Matrix6::identity(), Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 2.5))
    }

    #[test]
    fn cholesky_solves_a_positive_definite_system_and_refuses_an_indefinite_one() {
        let (a, b) = positive_definite_system();
        let x = cholesky_solve(&a, &b, 1e-12).unwrap();
        assert!((a * x - b).amax() < SOLVE_TOLERANCE * 10.0);
        let mut indefinite = a;
        indefinite[(3, 3)] = -1.0;
        assert!(cholesky_solve(&indefinite, &b, 1e-12).is_err());
    }

    /// The pivot test is relative to the diagonal, so it does not depend on the units: the same
    /// positive definite system scaled by 1e-15 (a tiny robot's inertia in kg·m²) or 1e12 is
    /// solved, and a matrix whose last pivot is 1e-14 of its diagonal is refused at either scale
    /// (an absolute threshold takes the first for singular and the second for regular).
    #[test]
    fn the_cholesky_pivot_test_is_relative_to_the_diagonal() {
        let (a, b) = positive_definite_system();
        let x = cholesky_solve(&a, &b, 1e-12).unwrap();
        // Rank five plus 1e-14 of the diagonal's size along the sixth direction.
        let v = Vector6::new(0.3, -0.2, 0.5, 0.1, -0.4, 0.6).normalize();
        let p = Matrix6::identity() - v * v.transpose();
        let nearly = p * a * p + v * v.transpose() * (1e-14 * a.diagonal().max());
        for scale in [1e-15, 1.0, 1e12] {
            let xs = cholesky_solve(&(a * scale), &(b * scale), 1e-12).unwrap();
            assert!((xs - x).amax() < SOLVE_TOLERANCE * 10.0, "scale {scale}");
            assert!(cholesky_solve(&(nearly * scale), &b, 1e-12).is_err(), "scale {scale}");
        }
    }

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&a) * b - a.cross(&b)).amax() < 1e-15);
    }
}
