//! Jacobians, gradients and Hessians. One [`Differentiator`] per variable is shared by all
//! rows, so a sub-expression common to several rows is differentiated once per variable, and
//! rows that do not contain the variable are not visited.

use crate::diff::Differentiator;
use crate::matrix::Matrix;
use crate::store::Expr;

impl Matrix {
    /// The Jacobian `∂fᵢ/∂xⱼ` (`fs.len() × xs.len()`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let j = Matrix::jacobian(&[x * y, x.sin()], &[x, y]);
    /// assert_eq!(j, Matrix::from_rows(vec![vec![y, x], vec![x.cos(), Expr::zero()]]).unwrap());
    /// ```
    pub fn jacobian(fs: &[Expr], xs: &[Expr]) -> Matrix {
        let (rows, cols) = (fs.len(), xs.len());
        // The nodes of each row, sorted by id: a row whose DAG does not contain x has a zero
        // derivative, which skips the (sparse) majority of entries of a typical model Jacobian.
        let nodes: Vec<Vec<Expr>> = fs.iter().map(|f| Expr::postorder(&[*f])).collect();
        let mut data = vec![Expr::zero(); rows * cols];
        for (j, x) in xs.iter().enumerate() {
            let mut d = Differentiator::new(*x);
            for (i, f) in fs.iter().enumerate() {
                if nodes[i].binary_search(x).is_ok() {
                    data[i * cols + j] = d.diff(*f);
                }
            }
        }
        Matrix { rows, cols, data }
    }

    /// The gradient of `f` as a column (`xs.len() × 1`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert_eq!(Matrix::gradient(x * y, &[x, y]), Matrix::column(&[y, x]));
    /// ```
    pub fn gradient(f: Expr, xs: &[Expr]) -> Matrix {
        Self::jacobian(&[f], xs).transpose()
    }

    /// The Hessian `∂²f/∂xᵢ∂xⱼ` (`xs.len() × xs.len()`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let h = Matrix::hessian(x.powi(2) * y, &[x, y]);
    /// assert_eq!(h, Matrix::from_rows(vec![vec![2 * y, 2 * x], vec![2 * x, Expr::zero()]]).unwrap());
    /// ```
    pub fn hessian(f: Expr, xs: &[Expr]) -> Matrix {
        Self::jacobian(Self::gradient(f, xs).as_slice(), xs)
    }

    /// The Jacobian of this matrix's entries (read row-major as a vector) with respect to `xs`.
    pub fn jacobian_wrt(&self, xs: &[Expr]) -> Matrix {
        Self::jacobian(&self.data, xs)
    }
}
