//! Small symbolic linear algebra on row lists (`Vec<Vec<Expr>>`), the form the designs work in:
//! products, the inverse (the CAS's determinant and adjugate, with the caller's zero
//! test deciding singularity), and numeric evaluation into `nalgebra`.

use nalgebra::DMatrix;
use poincare_cas::{Expr, Matrix};
use rustc_hash::FxHashMap;

use crate::error::NlError;
use crate::zero_test::ZeroTest;

/// Row lists of a CAS matrix.
pub fn rows_of(m: &Matrix) -> Vec<Vec<Expr>> {
    (0..m.rows()).map(|i| m.row_vec(i).map(<[Expr]>::to_vec).unwrap_or_default()).collect()
}

/// A CAS matrix from rows of equal length (`cols` gives the width of an empty list).
pub fn matrix_of(rows: &[Vec<Expr>], cols: usize) -> Matrix {
    let r = rows.len();
    Matrix::from_fn(r, cols, |i, j| rows[i][j])
}

/// `Σ a[i] b[i]`.
pub fn dot(a: &[Expr], b: &[Expr]) -> Expr {
    Expr::add_all(a.iter().zip(b).map(|(&x, &y)| x * y))
}

/// Matrix times vector.
pub fn mat_vec(m: &[Vec<Expr>], v: &[Expr]) -> Vec<Expr> {
    m.iter().map(|row| dot(row, v)).collect()
}

/// Matrix product `a b` (`a` is `r × k`, `b` is `k × c`).
pub fn mat_mul(a: &[Vec<Expr>], b: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
    let c = b.first().map_or(0, Vec::len);
    a.iter()
        .map(|row| (0..c).map(|j| Expr::add_all(row.iter().zip(b).map(|(&x, br)| x * br[j]))).collect())
        .collect()
}

/// The transpose of an `r × c` row list.
pub fn transpose(m: &[Vec<Expr>], cols: usize) -> Vec<Vec<Expr>> {
    (0..cols).map(|j| m.iter().map(|r| r[j]).collect()).collect()
}

/// The inverse of a square matrix, `adj(A) / det(A)` by the CAS ([`Matrix::det`],
/// [`Matrix::adjugate`]: exact and division-free up to the one division by the determinant);
/// `zt` decides whether the determinant vanishes. Meant for small matrices (the CAS forms
/// symbolic determinants up to 8×8).
///
/// # Errors
/// [`NlError::Numeric`] when the matrix is singular for `zt`; [`NlError::Cas`] for a matrix
/// that is not square or too large.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::{Generic, inverse};
/// let x = Expr::symbol("x");
/// let inv = inverse(&[vec![Expr::one(), x], vec![Expr::zero(), Expr::int(2)]], &Generic::default()).unwrap();
/// assert_eq!(inv[0][1].eval(&[(x, 3.0)]).unwrap(), -1.5);
/// assert!(inverse(&[vec![x, x], vec![x, x]], &Generic::default()).is_err());
/// ```
pub fn inverse(m: &[Vec<Expr>], zt: &dyn ZeroTest) -> Result<Vec<Vec<Expr>>, NlError> {
    let a = Matrix::from_rows(m.to_vec())?;
    let det = a.det()?;
    if zt.is_zero(det) {
        return Err(NlError::Numeric { op: "symbolic inverse".into(), detail: "matrix is singular".into() });
    }
    let inv_det = Expr::one().try_div(det)?;
    Ok(rows_of(&a.adjugate()?.scale(inv_det)))
}

/// The numeric value of a row list at a point (every symbol must have a value).
///
/// # Errors
/// [`NlError::Cas`] for an unbound symbol.
pub fn eval_rows(m: &[Vec<Expr>], point: &FxHashMap<Expr, f64>) -> Result<DMatrix<f64>, NlError> {
    let cols = m.first().map_or(0, Vec::len);
    let flat: Vec<Expr> = m.iter().flatten().copied().collect();
    let vals = poincare_cas::eval_all(&flat, point)?;
    Ok(DMatrix::from_row_slice(m.len(), cols, &vals))
}

/// A point map from `(symbol, value)` pairs.
pub fn point_map(pairs: &[(Expr, f64)]) -> FxHashMap<Expr, f64> {
    pairs.iter().copied().collect()
}
