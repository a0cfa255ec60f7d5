//! The numeric route: evaluating a matrix of expressions into `nalgebra` or (with the `faer`
//! feature) `faer` matrices, in one pass that shares the common sub-expressions of all entries.

use rustc_hash::FxHashMap;

use crate::error::CasError;
use crate::eval::eval_all;
use crate::matrix::Matrix;
use crate::store::Expr;

impl Matrix {
    /// All entries evaluated, row-major, in one shared pass.
    fn eval_entries(&self, values: &[(Expr, f64)]) -> Result<Vec<f64>, CasError> {
        let map: FxHashMap<Expr, f64> = values.iter().copied().collect();
        eval_all(&self.data, &map)
    }

    /// Evaluates into an `nalgebra` matrix.
    ///
    /// # Errors
    /// [`CasError::UnboundSymbol`] naming a symbol without a value,
    /// [`CasError::UndefinedFunction`] for an undefined function.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let m = Matrix::diagonal(&[x, x * x]).eval_nalgebra(&[(x, 3.0)]).unwrap();
    /// assert_eq!(m[(1, 1)], 9.0);
    /// assert!(Matrix::column(&[x]).eval_nalgebra(&[]).is_err());
    /// ```
    pub fn eval_nalgebra(&self, values: &[(Expr, f64)]) -> Result<nalgebra::DMatrix<f64>, CasError> {
        let v = self.eval_entries(values)?;
        Ok(nalgebra::DMatrix::from_row_slice(self.rows, self.cols, &v))
    }

    /// Evaluates into a `faer` matrix (with the `faer` feature).
    ///
    /// # Errors
    /// As [`Matrix::eval_nalgebra`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let m = Matrix::row(&[x, x + 1]).eval_faer(&[(x, 2.0)]).unwrap();
    /// assert_eq!(m[(0, 1)], 3.0);
    /// ```
    #[cfg(feature = "faer")]
    pub fn eval_faer(&self, values: &[(Expr, f64)]) -> Result<faer::Mat<f64>, CasError> {
        let v = self.eval_entries(values)?;
        let cols = self.cols;
        Ok(faer::Mat::from_fn(self.rows, self.cols, |i, j| v[i * cols + j]))
    }

    /// A matrix of float constants from an `nalgebra` matrix.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let m = Matrix::from_nalgebra(&nalgebra::DMatrix::from_row_slice(1, 2, &[0.5, 2.0]));
    /// assert_eq!(m[(0, 0)], Expr::float(0.5));
    /// ```
    pub fn from_nalgebra(m: &nalgebra::DMatrix<f64>) -> Matrix {
        Matrix::from_fn(m.nrows(), m.ncols(), |i, j| Expr::float(m[(i, j)]))
    }
}
