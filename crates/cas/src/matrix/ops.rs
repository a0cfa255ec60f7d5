//! Matrix arithmetic: sums, products, transpose, scaling, stacking, and entry-wise maps
//! (substitution, differentiation, expansion) that share one memo across all entries.
//!
//! Operations with a shape condition are methods returning `Result`; only negation, which
//! cannot fail, is also an operator (`-&m`, `-m`).

use std::ops::Neg;

use crate::diff::diff_all;
use crate::error::CasError;
use crate::matrix::{Matrix, shape};
use crate::store::Expr;
use crate::subs::subs_all;

fn mismatch(op: &'static str, a: &Matrix, b: &Matrix) -> CasError {
    CasError::Dimension { op, detail: format!("{} and {}", shape(a.rows, a.cols), shape(b.rows, b.cols)) }
}

/// `Σₖ aₖ·bₖ`, skipping structural zeros.
fn dot(a: impl Iterator<Item = Expr>, b: impl Iterator<Item = Expr>) -> Expr {
    Expr::add_all(a.zip(b).filter(|(x, y)| !x.is_zero() && !y.is_zero()).map(|(x, y)| x * y))
}

impl Matrix {
    /// `self + other`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the shapes differ.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let s = Matrix::identity(2).add(&Matrix::diagonal(&[x, x])).unwrap();
    /// assert_eq!(s[(0, 0)], x + 1);
    /// ```
    pub fn add(&self, other: &Matrix) -> Result<Matrix, CasError> {
        self.zip_with("Matrix::add", other, |a, b| a + b)
    }

    /// `self - other`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the shapes differ.
    pub fn sub(&self, other: &Matrix) -> Result<Matrix, CasError> {
        self.zip_with("Matrix::sub", other, |a, b| a - b)
    }

    fn zip_with(
        &self,
        op: &'static str,
        other: &Matrix,
        f: impl Fn(Expr, Expr) -> Expr,
    ) -> Result<Matrix, CasError> {
        if self.shape() != other.shape() {
            return Err(mismatch(op, self, other));
        }
        let data = self.data.iter().zip(&other.data).map(|(a, b)| f(*a, *b)).collect();
        Ok(Matrix { rows: self.rows, cols: self.cols, data })
    }

    /// The matrix product `self · other`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `self.cols() != other.rows()`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let r = Matrix::row(&[x, Expr::one()]);
    /// let c = Matrix::column(&[x, Expr::int(2)]);
    /// assert_eq!(r.mul(&c).unwrap()[(0, 0)], x.powi(2) + 2);
    /// assert!(r.mul(&r).is_err());
    /// ```
    pub fn mul(&self, other: &Matrix) -> Result<Matrix, CasError> {
        if self.cols != other.rows {
            return Err(mismatch("Matrix::mul", self, other));
        }
        let n = self.cols;
        Ok(Matrix::from_fn(self.rows, other.cols, |i, j| {
            dot((0..n).map(|k| self.at(i, k)), (0..n).map(|k| other.at(k, j)))
        }))
    }

    /// The product `self · v` with a vector given as a slice.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `v.len() != self.cols()`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// assert_eq!(Matrix::diagonal(&[x, x]).mul_vec(&[Expr::one(), x]).unwrap(), vec![x, x.powi(2)]);
    /// ```
    pub fn mul_vec(&self, v: &[Expr]) -> Result<Vec<Expr>, CasError> {
        if self.cols != v.len() {
            return Err(CasError::Dimension {
                op: "Matrix::mul_vec",
                detail: format!("{} and a vector of length {}", shape(self.rows, self.cols), v.len()),
            });
        }
        Ok((0..self.rows)
            .map(|i| dot(self.data[i * self.cols..].iter().copied(), v.iter().copied()))
            .collect())
    }

    /// The transpose.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let t = Matrix::row(&Expr::symbols("x", 2)).transpose();
    /// assert_eq!(t.shape(), (2, 1));
    /// ```
    pub fn transpose(&self) -> Matrix {
        Matrix::from_fn(self.cols, self.rows, |i, j| self.at(j, i))
    }

    /// Every entry multiplied by `k`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// assert_eq!(Matrix::identity(2).scale(x)[(1, 1)], x);
    /// ```
    pub fn scale(&self, k: Expr) -> Matrix {
        self.map(|e| k * e)
    }

    /// The matrix `f(e)` entry by entry.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// assert_eq!(Matrix::column(&[x]).map(Expr::sin)[(0, 0)], x.sin());
    /// ```
    pub fn map(&self, f: impl FnMut(Expr) -> Expr) -> Matrix {
        Matrix { rows: self.rows, cols: self.cols, data: self.data.iter().copied().map(f).collect() }
    }

    /// `[self other]`: the columns of `other` to the right of those of `self`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the numbers of rows differ.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let m = Matrix::identity(2).hstack(&Matrix::zeros(2, 1)).unwrap();
    /// assert_eq!(m.shape(), (2, 3));
    /// ```
    pub fn hstack(&self, other: &Matrix) -> Result<Matrix, CasError> {
        if self.rows != other.rows {
            return Err(mismatch("Matrix::hstack", self, other));
        }
        let cols =
            self.cols.checked_add(other.cols).ok_or_else(|| mismatch("Matrix::hstack", self, other))?;
        Ok(Matrix::from_fn(self.rows, cols, |i, j| {
            if j < self.cols { self.at(i, j) } else { other.at(i, j - self.cols) }
        }))
    }

    /// `[self; other]`: the rows of `other` below those of `self`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the numbers of columns differ.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let m = Matrix::identity(2).vstack(&Matrix::zeros(1, 2)).unwrap();
    /// assert_eq!(m.shape(), (3, 2));
    /// ```
    pub fn vstack(&self, other: &Matrix) -> Result<Matrix, CasError> {
        if self.cols != other.cols {
            return Err(mismatch("Matrix::vstack", self, other));
        }
        let data = self.data.iter().chain(&other.data).copied().collect();
        let rows =
            self.rows.checked_add(other.rows).ok_or_else(|| mismatch("Matrix::vstack", self, other))?;
        Ok(Matrix { rows, cols: self.cols, data })
    }

    /// Simultaneous substitution into every entry, with one memo shared by all entries.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert_eq!(Matrix::row(&[x, x + y]).subs(&[(x, y)]), Matrix::row(&[y, 2 * y]));
    /// ```
    pub fn subs(&self, pairs: &[(Expr, Expr)]) -> Matrix {
        Matrix { rows: self.rows, cols: self.cols, data: subs_all(&self.data, pairs) }
    }

    /// `∂/∂x` of every entry, with one differentiation memo shared by all entries.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// assert_eq!(Matrix::row(&[x.powi(2), x.sin()]).diff(x), Matrix::row(&[2 * x, x.cos()]));
    /// ```
    pub fn diff(&self, x: Expr) -> Matrix {
        Matrix { rows: self.rows, cols: self.cols, data: diff_all(&self.data, x) }
    }

    /// Every entry expanded ([`Expr::expand`]).
    pub fn expand(&self) -> Matrix {
        self.map(Expr::expand)
    }

    /// Every entry simplified ([`Expr::simplify`]).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let m = Matrix::row(&[x.sin().powi(2) + x.cos().powi(2), (x.powi(2) - 1) / (x - 1)]);
    /// assert_eq!(m.simplify(), Matrix::row(&[Expr::one(), x + 1]));
    /// ```
    pub fn simplify(&self) -> Matrix {
        self.map(Expr::simplify)
    }

    /// Every entry in trigonometric normal form ([`Expr::trig_normal`] with the same `limit`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let t = Expr::symbol("t");
    /// let m = Matrix::row(&[t.sin().powi(2) + t.cos().powi(2), t.sin()]);
    /// assert_eq!(m.trig_normal(400), Matrix::row(&[Expr::one(), t.sin()]));
    /// ```
    pub fn trig_normal(&self, limit: usize) -> Matrix {
        self.map(|e| e.trig_normal(limit))
    }
}

impl Neg for &Matrix {
    type Output = Matrix;
    fn neg(self) -> Matrix {
        self.map(|e| -e)
    }
}

impl Neg for Matrix {
    type Output = Matrix;
    fn neg(self) -> Matrix {
        -&self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_errors_name_both_shapes() {
        let (a, b) = (Matrix::zeros(2, 3), Matrix::zeros(2, 2));
        let msg = |r: Result<Matrix, CasError>| r.unwrap_err().to_string();
        assert_eq!(msg(a.add(&b)), "dimension mismatch in Matrix::add: 2x3 and 2x2");
        assert_eq!(msg(a.sub(&b)), "dimension mismatch in Matrix::sub: 2x3 and 2x2");
        assert_eq!(msg(a.mul(&b)), "dimension mismatch in Matrix::mul: 2x3 and 2x2");
        assert_eq!(msg(a.vstack(&b)), "dimension mismatch in Matrix::vstack: 2x3 and 2x2");
        assert!(a.hstack(&b).is_ok());
        assert!(a.hstack(&Matrix::zeros(1, 1)).is_err());
        assert!(a.mul_vec(&[Expr::one(); 2]).is_err());
    }

    #[test]
    fn negation_and_empty_products() {
        let x = Expr::symbol("x");
        let m = Matrix::row(&[x, -x]);
        assert_eq!(-&m, Matrix::row(&[-x, x]));
        assert_eq!(-(-m.clone()), m);
        // A 2x0 times 0x3 product is the 2x3 zero matrix.
        assert_eq!(Matrix::zeros(2, 0).mul(&Matrix::zeros(0, 3)).unwrap(), Matrix::zeros(2, 3));
    }

    #[test]
    fn expand_maps_entries() {
        let x = Expr::symbol("x");
        let m = Matrix::row(&[(x + 1).powi(2)]).expand();
        assert_eq!(m[(0, 0)], x.powi(2) + 2 * x + 1);
    }
}
