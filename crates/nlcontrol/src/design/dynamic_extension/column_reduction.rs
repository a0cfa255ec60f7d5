//! Column reduction of the decoupling matrix: a regular `β(x)` (unit-determinant column
//! operations and column swaps) with `D β = [L | 0]`, where each of the first `ρ` columns has a
//! pivot row in which it is the only nonzero entry, and the last `m − ρ` columns vanish. The
//! zero test decides the pivots.

use poincare_cas::Expr;

use crate::zero_test::ZeroTest;

/// The result of [`reduce_columns`].
pub(super) struct ColumnReduction {
    /// `β`, `m × m`, rows then columns.
    pub beta: Vec<Vec<Expr>>,
    /// `D β`, `p × m`.
    pub reduced: Vec<Vec<Expr>>,
    /// The pivot row of each of the first `ρ` columns.
    pub pivot_rows: Vec<usize>,
}

impl ColumnReduction {
    /// Whether `β` only permutes columns: `Some(π)` with column `k` of `β` the unit vector
    /// `e_{π(k)}`.
    pub fn permutation(&self) -> Option<Vec<usize>> {
        let m = self.beta.len();
        (0..m)
            .map(|k| {
                let col: Vec<Expr> = self.beta.iter().map(|r| r[k]).collect();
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
fn sub_col(m: &mut [Vec<Expr>], j: usize, k: usize, c: Expr) {
    for row in m.iter_mut() {
        if !row[k].is_zero() {
            row[j] = normalize(row[j] - c * row[k]);
        }
    }
}

/// Column-reduces `d` (`p × m`), rows visited in order.
pub(super) fn reduce_columns(d: &[Vec<Expr>], m: usize, zt: &dyn ZeroTest) -> ColumnReduction {
    let mut reduced: Vec<Vec<Expr>> = d.to_vec();
    let mut beta: Vec<Vec<Expr>> =
        (0..m).map(|i| (0..m).map(|j| if i == j { Expr::one() } else { Expr::zero() }).collect()).collect();
    let mut pivot_rows = Vec::new();
    for i in 0..reduced.len() {
        let k = pivot_rows.len();
        let Some(j) = (k..m).find(|&j| !zt.is_zero(reduced[i][j])) else { continue };
        for row in reduced.iter_mut().chain(beta.iter_mut()) {
            row.swap(j, k);
        }
        let pivot = reduced[i][k];
        for j in (0..m).filter(|&j| j != k) {
            let e = reduced[i][j];
            if e.is_zero() {
                continue;
            }
            let Ok(c) = e.try_div(pivot) else { continue };
            let c = normalize(c);
            sub_col(&mut reduced, j, k, c);
            sub_col(&mut beta, j, k, c);
            // The pivot row's entry is exactly zero now, whatever the canonical form says.
            reduced[i][j] = Expr::zero();
        }
        pivot_rows.push(i);
        if pivot_rows.len() == m {
            break;
        }
    }
    ColumnReduction { beta, reduced, pivot_rows }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zero_test::Generic;

    #[test]
    fn dependent_rows_keep_only_pivot_columns() {
        let x = Expr::symbol("x");
        let d = vec![vec![Expr::one(), x], vec![2 * x, 2 * x.powi(2)]];
        let r = reduce_columns(&d, 2, &Generic::default());
        assert_eq!(r.pivot_rows, vec![0]);
        assert_eq!(r.beta, vec![vec![Expr::one(), -x], vec![Expr::zero(), Expr::one()]]);
        assert_eq!(r.reduced, vec![vec![Expr::one(), Expr::zero()], vec![2 * x, Expr::zero()]]);
        assert_eq!(r.permutation(), None);
    }

    #[test]
    fn a_swap_is_a_permutation() {
        let x = Expr::symbol("x");
        let d = vec![vec![Expr::zero(), x], vec![Expr::zero(), Expr::int(3)]];
        let r = reduce_columns(&d, 2, &Generic::default());
        assert_eq!(r.pivot_rows, vec![0]);
        assert_eq!(r.permutation(), Some(vec![1, 0]));
    }
}
