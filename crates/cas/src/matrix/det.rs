//! Determinant, adjugate, inverse and linear solve for small matrices (`n ≤ 8`).
//!
//! The determinant is the Laplace expansion along rows with every minor memoized by its
//! (row set, column set): division-free and exact, the result a polynomial in the entries,
//! at most `n·2ⁿ` products (2 048 for `n = 8`), and structural zeros are skipped. Fraction-free
//! elimination (Bareiss) would need exact polynomial division to stay a polynomial; without
//! it the quotients do not cancel and the result has removable singularities where a pivot
//! vanishes, which this route avoids. Cofactors share the same memo, so the adjugate costs
//! `O(n²·2ⁿ)` products at worst.
//!
//! Larger systems belong to the numeric route: evaluate with [`Matrix::eval_nalgebra`] or
//! `Matrix::eval_faer` (feature `faer`) and factor there.

use rustc_hash::FxHashMap;

use crate::error::CasError;
use crate::matrix::{Matrix, shape};
use crate::store::Expr;

/// Largest size handled symbolically.
const MAX_SYMBOLIC: usize = 8;

/// Memoized minors of one square matrix, keyed by (row set, column set) bit masks.
struct Minors<'a> {
    m: &'a Matrix,
    memo: FxHashMap<(u16, u16), Expr>,
}

impl Minors<'_> {
    /// The determinant of the submatrix on `rows × cols` (equal sizes), by expansion along its
    /// first row.
    fn minor(&mut self, rows: u16, cols: u16) -> Expr {
        if rows == 0 {
            return Expr::one();
        }
        if let Some(d) = self.memo.get(&(rows, cols)) {
            return *d;
        }
        let r = rows.trailing_zeros() as usize;
        let rest = rows & (rows - 1);
        let mut terms = Vec::new();
        let mut position = 0;
        for j in 0..self.m.cols {
            if cols & (1 << j) == 0 {
                continue;
            }
            let a = self.m.at(r, j);
            if !a.is_zero() {
                let sub = self.minor(rest, cols & !(1 << j));
                let term = a * sub;
                terms.push(if position % 2 == 0 { term } else { -term });
            }
            position += 1;
        }
        let d = Expr::add_all(terms);
        self.memo.insert((rows, cols), d);
        d
    }

    fn full(&self) -> u16 {
        ((1u32 << self.m.rows) - 1) as u16
    }

    /// The cofactor `(−1)^(i+j) · M_ij`.
    fn cofactor(&mut self, i: usize, j: usize) -> Expr {
        let full = self.full();
        let m = self.minor(full & !(1 << i), full & !(1 << j));
        if (i + j).is_multiple_of(2) { m } else { -m }
    }
}

impl Matrix {
    fn check_small_square(&self, op: &'static str) -> Result<(), CasError> {
        if !self.is_square() {
            return Err(CasError::Dimension {
                op,
                detail: format!("{} is not square", shape(self.rows, self.cols)),
            });
        }
        if self.rows > MAX_SYMBOLIC {
            return Err(CasError::TooLarge {
                op,
                detail: format!(
                    "symbolic {op} is limited to {MAX_SYMBOLIC}x{MAX_SYMBOLIC} (got {}); evaluate with \
                     eval_nalgebra or eval_faer and use a numeric factorization",
                    shape(self.rows, self.cols)
                ),
            });
        }
        Ok(())
    }

    fn minors(&self) -> Minors<'_> {
        Minors { m: self, memo: FxHashMap::default() }
    }

    /// The determinant (exact, division-free; see the module documentation).
    ///
    /// # Errors
    /// [`CasError::Dimension`] for a non-square matrix, [`CasError::TooLarge`] above `8x8`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (a, b) = (Expr::symbol("a"), Expr::symbol("b"));
    /// let m = Matrix::from_rows(vec![vec![a, b], vec![b, a]]).unwrap();
    /// assert_eq!(m.det().unwrap(), a.powi(2) - b.powi(2));
    /// ```
    pub fn det(&self) -> Result<Expr, CasError> {
        self.check_small_square("Matrix::det")?;
        let mut minors = self.minors();
        let full = minors.full();
        Ok(minors.minor(full, full))
    }

    /// The adjugate (transposed cofactor matrix): `A · adj(A) = det(A) · I`.
    ///
    /// # Errors
    /// As [`Matrix::det`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (a, b) = (Expr::symbol("a"), Expr::symbol("b"));
    /// let m = Matrix::from_rows(vec![vec![a, b], vec![Expr::zero(), a]]).unwrap();
    /// assert_eq!(m.adjugate().unwrap(), Matrix::from_rows(vec![vec![a, -b], vec![Expr::zero(), a]]).unwrap());
    /// ```
    pub fn adjugate(&self) -> Result<Matrix, CasError> {
        self.check_small_square("Matrix::adjugate")?;
        if self.rows == 0 {
            return Ok(Matrix::zeros(0, 0));
        }
        let mut minors = self.minors();
        Ok(Matrix::from_fn(self.rows, self.cols, |i, j| minors.cofactor(j, i)))
    }

    /// The inverse `adj(A) / det(A)`.
    ///
    /// # Errors
    /// [`CasError::Singular`] when the determinant is zero (identically, as decided by
    /// [`Expr::is_zero_generic`]); otherwise as [`Matrix::det`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let m = Matrix::from_rows(vec![vec![x.cos(), -x.sin()], vec![x.sin(), x.cos()]]).unwrap();
    /// let inv = m.inverse().unwrap();
    /// let at = inv.eval_nalgebra(&[(x, 0.3)]).unwrap();
    /// assert!((at[(0, 1)] - 0.3f64.sin()).abs() < 1e-15);
    /// assert!(Matrix::zeros(2, 2).inverse().is_err());
    /// ```
    pub fn inverse(&self) -> Result<Matrix, CasError> {
        self.inverse_checked("Matrix::inverse", Expr::is_zero_generic)
    }

    /// The inverse `adj(A) / det(A)`, with the caller's test `is_zero` deciding whether the
    /// determinant vanishes (an exact canonical form, a sampled test with its own seed, …).
    ///
    /// # Errors
    /// [`CasError::Singular`] when `is_zero(det(A))`; otherwise as [`Matrix::det`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let m = Matrix::from_rows(vec![vec![Expr::one(), x], vec![Expr::zero(), Expr::int(2)]]).unwrap();
    /// let inv = m.inverse_with(|d| d.simplify().is_zero()).unwrap();
    /// assert_eq!(inv[(0, 1)].eval(&[(x, 3.0)]).unwrap(), -1.5);
    /// // The determinant sin(x)² + cos(x)² − 1 is zero only for a test that knows the identity.
    /// let one = x.sin().powi(2) + x.cos().powi(2);
    /// let s = Matrix::from_rows(vec![vec![one, Expr::one()], vec![Expr::one(), Expr::one()]]).unwrap();
    /// assert!(s.inverse_with(|d| d.is_zero()).is_ok());
    /// assert!(s.inverse_with(|d| d.simplify().is_zero()).is_err());
    /// ```
    pub fn inverse_with(&self, is_zero: impl Fn(Expr) -> bool) -> Result<Matrix, CasError> {
        self.inverse_checked("Matrix::inverse_with", is_zero)
    }

    /// Determinant and adjugate from one memo of minors, the determinant checked by `is_zero`.
    fn inverse_checked(&self, op: &'static str, is_zero: impl Fn(Expr) -> bool) -> Result<Matrix, CasError> {
        let (det, adj) = self.det_and_adjugate(op)?;
        if is_zero(det) {
            return Err(CasError::Singular { op });
        }
        let inv_det = det.try_pow(Expr::int(-1)).map_err(|_| CasError::Singular { op })?;
        Ok(adj.scale(inv_det))
    }

    /// `(det A, adj A)`: the cofactors are minors of the determinant's expansion, so one memo
    /// serves both.
    fn det_and_adjugate(&self, op: &'static str) -> Result<(Expr, Matrix), CasError> {
        self.check_small_square(op)?;
        let mut minors = self.minors();
        let full = minors.full();
        let det = minors.minor(full, full);
        let adj = if self.rows == 0 {
            Matrix::zeros(0, 0)
        } else {
            Matrix::from_fn(self.rows, self.cols, |i, j| minors.cofactor(j, i))
        };
        Ok((det, adj))
    }

    /// Solves `A · X = B` for `X` (`B` with as many rows as `A`, any number of columns), as
    /// `adj(A) · B / det(A)`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `B` has the wrong number of rows, [`CasError::Singular`]
    /// when `A` is singular; otherwise as [`Matrix::det`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (a, b) = (Expr::symbol("a"), Expr::symbol("b"));
    /// let m = Matrix::diagonal(&[a, b]);
    /// let x = m.solve(&Matrix::column(&[Expr::one(), b])).unwrap();
    /// assert_eq!(x, Matrix::column(&[a.powi(-1), Expr::one()]));
    /// ```
    pub fn solve(&self, b: &Matrix) -> Result<Matrix, CasError> {
        const OP: &str = "Matrix::solve";
        self.check_small_square(OP)?;
        if b.rows != self.rows {
            return Err(CasError::Dimension {
                op: OP,
                detail: format!("{} and {}", shape(self.rows, self.cols), shape(b.rows, b.cols)),
            });
        }
        let (det, adj) = self.det_and_adjugate(OP)?;
        if det.is_zero_generic() {
            return Err(CasError::Singular { op: OP });
        }
        let inv_det = det.try_pow(Expr::int(-1)).map_err(|_| CasError::Singular { op: OP })?;
        Ok(adj.mul(b)?.scale(inv_det))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_determinants() {
        let s = Expr::symbols("a", 9);
        assert_eq!(Matrix::zeros(0, 0).det().unwrap(), Expr::one());
        assert_eq!(Matrix::column(&s[..1]).det().unwrap(), s[0]);
        let m3 = Matrix::new(3, 3, s.clone()).unwrap();
        let (a, b, c, d, e, f, g, h, i) = (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8]);
        let rule_of_sarrus = a * e * i + b * f * g + c * d * h - c * e * g - b * d * i - a * f * h;
        assert_eq!(m3.det().unwrap().expand(), rule_of_sarrus.expand());
        assert_eq!(Matrix::identity(8).det().unwrap(), Expr::one());
    }

    #[test]
    fn size_and_shape_errors() {
        assert!(matches!(Matrix::identity(9).det(), Err(CasError::TooLarge { .. })));
        assert!(matches!(Matrix::zeros(2, 3).det(), Err(CasError::Dimension { .. })));
        assert!(matches!(Matrix::identity(2).solve(&Matrix::zeros(3, 1)), Err(CasError::Dimension { .. })));
        let msg = Matrix::identity(9).inverse().unwrap_err().to_string();
        assert!(msg.contains("eval_nalgebra"), "{msg}");
    }

    #[test]
    fn singular_matrices_are_refused() {
        let x = Expr::symbol("x");
        // Rows dependent only through a trigonometric identity.
        let one = x.sin().powi(2) + x.cos().powi(2);
        let m = Matrix::from_rows(vec![vec![one, Expr::one()], vec![Expr::int(2), Expr::int(2)]]).unwrap();
        assert!(!m.det().unwrap().is_zero());
        assert_eq!(m.inverse(), Err(CasError::Singular { op: "Matrix::inverse" }));
        assert_eq!(m.solve(&Matrix::column(&[x, x])), Err(CasError::Singular { op: "Matrix::solve" }));
    }
}
