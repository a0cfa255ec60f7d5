//! The inverse of a sparse square matrix block by block, with every entry brought to a normal
//! form: the Jacobian-to-velocity maps of joints are mostly block diagonal after a permutation,
//! and each block is small (at most 6×6), so adjugate over determinant with cofactor
//! expansion along the sparsest row keeps the entries short.

use crate::error::CasError;
use crate::matrix::{Matrix, shape};
use crate::store::Expr;

impl Matrix {
    /// The inverse of a square matrix, computed on the connected blocks of its nonzero
    /// pattern (`(P A Q)⁻¹ = Qᵀ A⁻¹ Pᵀ`), each by adjugate over determinant, with `normal`
    /// applied to every determinant, cofactor and entry (for instance
    /// `|e| e.trig_normal(400)`).
    ///
    /// # Errors
    /// [`CasError::Dimension`] for a non-square matrix; [`CasError::Singular`] when a block is
    /// not square or the normal form of a block's determinant is zero.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let (a, t) = (Expr::symbol("a"), Expr::symbol("t"));
    /// let m = Matrix::from_rows(vec![
    ///     vec![t.cos(), Expr::zero(), -t.sin()],
    ///     vec![Expr::zero(), a, Expr::zero()],
    ///     vec![t.sin(), Expr::zero(), t.cos()],
    /// ])
    /// .unwrap();
    /// let inv = m.inverse_by_blocks(|e| e.trig_normal(400)).unwrap();
    /// assert_eq!(inv[(0, 2)], t.sin());
    /// assert_eq!(inv[(1, 1)], a.powi(-1));
    /// assert!(Matrix::zeros(2, 2).inverse_by_blocks(|e| e).is_err());
    /// ```
    pub fn inverse_by_blocks(&self, normal: impl Fn(Expr) -> Expr) -> Result<Matrix, CasError> {
        const OP: &str = "Matrix::inverse_by_blocks";
        if !self.is_square() {
            return Err(CasError::Dimension {
                op: OP,
                detail: format!("{} is not square", shape(self.rows, self.cols)),
            });
        }
        let n = self.rows;
        let mut out = Matrix::zeros(n, n);
        for (rows, cols) in self.square_blocks().ok_or(CasError::Singular { op: OP })? {
            let b = Matrix::from_fn(rows.len(), cols.len(), |i, j| self.at(rows[i], cols[j]));
            let inv = b.inverse_dense(&normal).ok_or(CasError::Singular { op: OP })?;
            // The block's columns become the inverse's rows.
            for (a, &cj) in cols.iter().enumerate() {
                for (c, &ri) in rows.iter().enumerate() {
                    out.data[cj * n + ri] = inv.at(a, c);
                }
            }
        }
        Ok(out)
    }

    /// Connected components of the bipartite row/column graph of nonzero entries; `None` when
    /// a component is not square (then the matrix is singular).
    fn square_blocks(&self) -> Option<Vec<(Vec<usize>, Vec<usize>)>> {
        let n = self.rows;
        let mut row_seen = vec![false; n];
        let mut col_seen = vec![false; n];
        let mut blocks = Vec::new();
        for start in 0..n {
            if row_seen[start] {
                continue;
            }
            let (mut rows, mut cols) = (vec![start], Vec::new());
            row_seen[start] = true;
            let mut k = 0;
            while k < rows.len() {
                let i = rows[k];
                for (j, cs) in col_seen.iter_mut().enumerate() {
                    if !*cs && !self.at(i, j).is_zero() {
                        *cs = true;
                        cols.push(j);
                        for (i2, rs) in row_seen.iter_mut().enumerate() {
                            if !*rs && !self.at(i2, j).is_zero() {
                                *rs = true;
                                rows.push(i2);
                            }
                        }
                    }
                }
                k += 1;
            }
            if rows.len() != cols.len() {
                return None;
            }
            rows.sort_unstable();
            cols.sort_unstable();
            blocks.push((rows, cols));
        }
        Some(blocks)
    }

    /// Adjugate over determinant of a square block, every cofactor and entry in normal form.
    fn inverse_dense(&self, normal: &impl Fn(Expr) -> Expr) -> Option<Matrix> {
        let n = self.rows;
        let det = normal(self.sparse_row_det());
        if det.is_zero() {
            return None;
        }
        if n == 1 {
            return Some(Matrix::column(&[normal(Expr::one().try_div(det).ok()?)]));
        }
        let mut out = Matrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let minor = self.drop_row_col(i, j);
                let cof =
                    normal(if (i + j) % 2 == 0 { minor.sparse_row_det() } else { -minor.sparse_row_det() });
                out.data[j * n + i] = normal(cof.try_div(det).ok()?);
            }
        }
        Some(out)
    }

    fn drop_row_col(&self, r: usize, c: usize) -> Matrix {
        let n = self.rows;
        Matrix::from_fn(n - 1, n - 1, |i, j| {
            self.at(if i < r { i } else { i + 1 }, if j < c { j } else { j + 1 })
        })
    }

    /// Determinant of a small square block by cofactor expansion along its sparsest row.
    fn sparse_row_det(&self) -> Expr {
        let n = self.rows;
        match n {
            0 => Expr::one(),
            1 => self.at(0, 0),
            2 => self.at(0, 0) * self.at(1, 1) - self.at(0, 1) * self.at(1, 0),
            _ => {
                let row =
                    (0..n).max_by_key(|&i| (0..n).filter(|&j| self.at(i, j).is_zero()).count()).unwrap_or(0);
                Expr::add_all((0..n).filter(|&j| !self.at(row, j).is_zero()).map(|j| {
                    let t = self.at(row, j) * self.drop_row_col(row, j).sparse_row_det();
                    if (row + j) % 2 == 0 { t } else { -t }
                }))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permuted_blocks_invert_and_errors_name_the_operation() {
        let x = Expr::symbols("x", 3);
        // Column 0 pairs with row 1, columns 1 and 2 with rows 0 and 2.
        let m = Matrix::from_rows(vec![
            vec![Expr::zero(), x[0], x[1]],
            vec![x[2], Expr::zero(), Expr::zero()],
            vec![Expr::zero(), Expr::one(), x[0]],
        ])
        .unwrap();
        let inv = m.inverse_by_blocks(|e| e.expand()).unwrap();
        let prod = m.mul(&inv).unwrap().map(|e| e.simplify());
        assert_eq!(prod, Matrix::identity(3));
        let e = Matrix::zeros(2, 3).inverse_by_blocks(|e| e).unwrap_err().to_string();
        assert_eq!(e, "dimension mismatch in Matrix::inverse_by_blocks: 2x3 is not square");
        let one_row = Matrix::from_rows(vec![vec![x[0], x[1]], vec![Expr::zero(), Expr::zero()]]).unwrap();
        assert_eq!(
            one_row.inverse_by_blocks(|e| e),
            Err(CasError::Singular { op: "Matrix::inverse_by_blocks" })
        );
    }
}
