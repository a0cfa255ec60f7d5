//! Column reduction of the decoupling matrix: a regular `β(x)` (unit-determinant column
//! operations and column swaps) with `D β = [L | 0]`, where each of the first `ρ` columns has a
//! pivot row in which it is the only nonzero entry, and the last `m − ρ` columns vanish. The
//! zero test decides the pivots.

use poincare_cas::{CasError, Expr, Matrix};

use crate::zero_test::ZeroTest;

/// The result of [`reduce_columns`].
pub(super) struct ColumnReduction {
    /// `β`, `m × m`.
    pub beta: Matrix,
    /// `D β`, `p × m`.
    pub reduced: Matrix,
    /// The pivot row of each of the first `ρ` columns.
    pub pivot_rows: Vec<usize>,
}

impl ColumnReduction {
    /// Whether `β` only permutes columns: `Some(π)` with column `k` of `β` the unit vector
    /// `e_{π(k)}`.
    pub fn permutation(&self) -> Option<Vec<usize>> {
        (0..self.beta.cols())
            .map(|k| {
                let col = self.beta.col_vec(k)?;
                let one = col.iter().position(|e| e.is_one())?;
                col.iter().enumerate().all(|(i, e)| i == one || e.is_zero()).then_some(one)
            })
            .collect()
    }
}

/// Simplifies entries that are not numbers, so that exact cancellations are seen.
fn normalize(e: Expr) -> Expr {
    if e.is_number() { e } else { e.simplify() }
}

/// `col_j ← col_j − c · col_k` in every row.
fn sub_col(m: &mut Matrix, j: usize, k: usize, c: Expr) {
    for i in 0..m.rows() {
        if !m[(i, k)].is_zero() {
            m[(i, j)] = normalize(m[(i, j)] - c * m[(i, k)]);
        }
    }
}

/// Column-reduces `d` (`p × m`), rows visited in order.
///
/// # Errors
/// [`CasError::Dimension`] only for a column exchange out of range, which the loop bounds
/// (`k ≤ j < m`) rule out.
pub(super) fn reduce_columns(d: &Matrix, zt: &dyn ZeroTest) -> Result<ColumnReduction, CasError> {
    let (p, m) = d.shape();
    let mut reduced = d.clone();
    let mut beta = Matrix::identity(m);
    let mut pivot_rows = Vec::new();
    for i in 0..p {
        let k = pivot_rows.len();
        let Some(j) = (k..m).find(|&j| !zt.is_zero(reduced[(i, j)])) else { continue };
        reduced.swap_columns(j, k)?;
        beta.swap_columns(j, k)?;
        let pivot = reduced[(i, k)];
        for j in (0..m).filter(|&j| j != k) {
            let e = reduced[(i, j)];
            if e.is_zero() {
                continue;
            }
            let Ok(c) = e.try_div(pivot) else { continue };
            let c = normalize(c);
            sub_col(&mut reduced, j, k, c);
            sub_col(&mut beta, j, k, c);
            // The pivot row's entry is exactly zero now, whatever the canonical form says.
            reduced[(i, j)] = Expr::zero();
        }
        pivot_rows.push(i);
        if pivot_rows.len() == m {
            break;
        }
    }
    Ok(ColumnReduction { beta, reduced, pivot_rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zero_test::Generic;

    #[test]
    fn dependent_rows_keep_only_pivot_columns() {
        let x = Expr::symbol("x");
        let d = Matrix::from_rows(vec![vec![Expr::one(), x], vec![2 * x, 2 * x.powi(2)]]).unwrap();
        let r = reduce_columns(&d, &Generic::default()).unwrap();
        assert_eq!(r.pivot_rows, vec![0]);
        assert_eq!(
            r.beta,
            Matrix::from_rows(vec![vec![Expr::one(), -x], vec![Expr::zero(), Expr::one()]]).unwrap()
        );
        assert_eq!(
            r.reduced,
            Matrix::from_rows(vec![vec![Expr::one(), Expr::zero()], vec![2 * x, Expr::zero()]]).unwrap()
        );
        assert_eq!(r.permutation(), None);
    }

    #[test]
    fn a_swap_is_a_permutation() {
        let x = Expr::symbol("x");
        let d = Matrix::from_rows(vec![vec![Expr::zero(), x], vec![Expr::zero(), Expr::int(3)]]).unwrap();
        let r = reduce_columns(&d, &Generic::default()).unwrap();
        assert_eq!(r.pivot_rows, vec![0]);
        assert_eq!(r.permutation(), Some(vec![1, 0]));
    }
}
