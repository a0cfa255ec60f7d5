//! Sub-matrices and block assembly: column ranges, selections of rows and columns, block
//! diagonals; entry, row and column exchanges.

use crate::error::CasError;
use crate::matrix::{Matrix, shape};
use crate::store::Expr;

impl Matrix {
    /// Columns `start..start + n`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the range runs past the last column.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Matrix;
    /// let m = Matrix::identity(3).columns(1, 2).unwrap();
    /// assert_eq!(m.shape(), (3, 2));
    /// assert!(Matrix::identity(3).columns(2, 2).is_err());
    /// ```
    pub fn columns(&self, start: usize, n: usize) -> Result<Matrix, CasError> {
        if start.checked_add(n).is_none_or(|end| end > self.cols) {
            return Err(CasError::Dimension {
                op: "Matrix::columns",
                detail: format!(
                    "columns {start}..{} of a {}",
                    start.saturating_add(n),
                    shape(self.rows, self.cols)
                ),
            });
        }
        Ok(Matrix::from_fn(self.rows, n, |i, j| self.at(i, start + j)))
    }

    /// The sub-matrix of the given rows and columns, in the order given (indices may repeat).
    ///
    /// # Errors
    /// [`CasError::Dimension`] naming the first index out of range.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbols("x", 4);
    /// let m = Matrix::new(2, 2, x.clone()).unwrap();
    /// assert_eq!(m.select(&[1], &[1, 0]).unwrap(), Matrix::row(&[x[3], x[2]]));
    /// assert!(m.select(&[2], &[0]).is_err());
    /// ```
    pub fn select(&self, rows: &[usize], cols: &[usize]) -> Result<Matrix, CasError> {
        let bad = |what: &str, k: usize| CasError::Dimension {
            op: "Matrix::select",
            detail: format!("{what} {k} of a {}", shape(self.rows, self.cols)),
        };
        if let Some(&i) = rows.iter().find(|&&i| i >= self.rows) {
            return Err(bad("row", i));
        }
        if let Some(&j) = cols.iter().find(|&&j| j >= self.cols) {
            return Err(bad("column", j));
        }
        Ok(Matrix::from_fn(rows.len(), cols.len(), |i, j| self.at(rows[i], cols[j])))
    }

    /// The block-diagonal matrix of `blocks` (square or not), zeros elsewhere.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let d = Matrix::block_diagonal(&[Matrix::identity(1), Matrix::row(&[x, x])]);
    /// assert_eq!(d.shape(), (2, 3));
    /// assert_eq!(d[(1, 2)], x);
    /// assert!(d[(0, 1)].is_zero());
    /// ```
    pub fn block_diagonal(blocks: &[Matrix]) -> Matrix {
        let (r, c) = blocks.iter().fold((0, 0), |(r, c), b| (r + b.rows, c + b.cols));
        let mut out = Matrix::zeros(r, c);
        let (mut r0, mut c0) = (0, 0);
        for b in blocks {
            for i in 0..b.rows {
                for j in 0..b.cols {
                    out.data[(r0 + i) * c + c0 + j] = b.at(i, j);
                }
            }
            r0 += b.rows;
            c0 += b.cols;
        }
        out
    }

    /// Replaces the entry at row `i`, column `j`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `(i, j)` is out of range.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let mut m = Matrix::zeros(2, 2);
    /// m.set(0, 1, Expr::one()).unwrap();
    /// assert_eq!(m[(0, 1)], Expr::one());
    /// assert!(m.set(2, 0, Expr::one()).is_err());
    /// ```
    pub fn set(&mut self, i: usize, j: usize, e: Expr) -> Result<(), CasError> {
        self.check_entry("Matrix::set", i, j)?;
        self.data[i * self.cols + j] = e;
        Ok(())
    }

    /// Exchanges rows `a` and `b` (the elimination step of a pivot search).
    ///
    /// # Errors
    /// [`CasError::Dimension`] when either row is out of range.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let mut m = Matrix::column(&[Expr::int(1), Expr::int(2)]);
    /// m.swap_rows(0, 1).unwrap();
    /// assert_eq!(m, Matrix::column(&[Expr::int(2), Expr::int(1)]));
    /// assert!(m.swap_rows(0, 2).is_err());
    /// ```
    pub fn swap_rows(&mut self, a: usize, b: usize) -> Result<(), CasError> {
        let bad = [a, b].into_iter().find(|&i| i >= self.rows);
        if let Some(i) = bad {
            return Err(CasError::Dimension {
                op: "Matrix::swap_rows",
                detail: format!("row {i} of a {}", shape(self.rows, self.cols)),
            });
        }
        for j in 0..self.cols {
            self.data.swap(a * self.cols + j, b * self.cols + j);
        }
        Ok(())
    }

    /// Exchanges columns `a` and `b`.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when either column is out of range.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let mut m = Matrix::row(&[Expr::int(1), Expr::int(2)]);
    /// m.swap_columns(0, 1).unwrap();
    /// assert_eq!(m, Matrix::row(&[Expr::int(2), Expr::int(1)]));
    /// assert!(m.swap_columns(2, 0).is_err());
    /// ```
    pub fn swap_columns(&mut self, a: usize, b: usize) -> Result<(), CasError> {
        let bad = [a, b].into_iter().find(|&j| j >= self.cols);
        if let Some(j) = bad {
            return Err(CasError::Dimension {
                op: "Matrix::swap_columns",
                detail: format!("column {j} of a {}", shape(self.rows, self.cols)),
            });
        }
        for i in 0..self.rows {
            self.data.swap(i * self.cols + a, i * self.cols + b);
        }
        Ok(())
    }

    /// The matrix without row `i` (`i` out of range leaves it whole).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let m = Matrix::identity(3).without_row(1);
    /// assert_eq!(m.shape(), (2, 3));
    /// assert_eq!(m[(1, 2)], Expr::one());
    /// ```
    pub fn without_row(&self, i: usize) -> Matrix {
        let rows = if i < self.rows { self.rows - 1 } else { self.rows };
        let keep = (0..self.rows).filter(|&k| k != i);
        let data = keep.flat_map(|k| self.data[k * self.cols..(k + 1) * self.cols].iter().copied()).collect();
        Matrix { rows, cols: self.cols, data }
    }

    fn check_entry(&self, op: &'static str, i: usize, j: usize) -> Result<(), CasError> {
        if i >= self.rows || j >= self.cols {
            return Err(CasError::Dimension {
                op,
                detail: format!("entry ({i}, {j}) of a {}", shape(self.rows, self.cols)),
            });
        }
        Ok(())
    }
}
