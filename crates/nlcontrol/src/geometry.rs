//! Differential-geometric tools on vector fields given as expression lists over the state
//! symbols `x`: gradients, Lie derivatives and brackets, `ad` powers, distributions (matrices
//! whose columns are the fields) and codistributions (rows) and the tests built on them
//! (controllability, observability, involutivity, feedback linearizability by the
//! Hunt–Su–Meyer conditions).

use poincare_cas::{Expr, Matrix};

use crate::error::NlError;
use crate::zero_test::ZeroTest;

/// The gradient `∂h/∂x` of a scalar.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// assert_eq!(poincare_nlcontrol::gradient(x1 * x2, &[x1, x2]), vec![x2, x1]);
/// ```
pub fn gradient(h: Expr, x: &[Expr]) -> Vec<Expr> {
    x.iter().map(|&v| h.diff(v)).collect()
}

/// `L_f h = Σ_k ∂h/∂x_k f_k`, one term per state that `f` has an entry for.
fn lie_step(f: &[Expr], h: Expr, x: &[Expr]) -> Expr {
    Expr::add_all(x.iter().zip(f).map(|(&xk, &fk)| h.diff(xk) * fk))
}

/// The Lie derivative `L_f^k h`: `L_f^0 h = h`, `L_f^{k} h = ∂(L_f^{k-1} h)/∂x · f` (`f` has
/// one entry per state).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// let f = [x2, -x1];
/// assert_eq!(poincare_nlcontrol::lie_derivative(&f, x1, &[x1, x2], 2), -x1);
/// ```
pub fn lie_derivative(f: &[Expr], h: Expr, x: &[Expr], k: usize) -> Expr {
    (0..k).fold(h, |acc, _| lie_step(f, acc, x))
}

/// All Lie derivatives `L_f^0 h, …, L_f^k h`.
pub fn lie_derivatives(f: &[Expr], h: Expr, x: &[Expr], k: usize) -> Vec<Expr> {
    let mut out = vec![h];
    for _ in 0..k {
        let last = out[out.len() - 1];
        out.push(lie_step(f, last, x));
    }
    out
}

/// The Lie bracket `[f, g] = (∂g/∂x) f − (∂f/∂x) g`.
///
/// # Errors
/// [`NlError::Cas`] (a dimension mismatch) when `f` or `g` has not one entry per state.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// let b = poincare_nlcontrol::lie_bracket(&[x2, Expr::zero()], &[Expr::zero(), Expr::one()], &[x1, x2]).unwrap();
/// assert_eq!(b, vec![-Expr::one(), Expr::zero()]);
/// assert!(poincare_nlcontrol::lie_bracket(&[x2], &[x1, x2], &[x1, x2]).is_err());
/// ```
pub fn lie_bracket(f: &[Expr], g: &[Expr], x: &[Expr]) -> Result<Vec<Expr>, NlError> {
    let a = Matrix::jacobian(g, x).mul_vec(f)?;
    let b = Matrix::jacobian(f, x).mul_vec(g)?;
    Ok(a.into_iter().zip(b).map(|(p, q)| p - q).collect())
}

/// `ad_f^k g`: `ad_f^0 g = g`, `ad_f^k g = [f, ad_f^{k-1} g]`.
///
/// # Errors
/// As [`lie_bracket`] (for `k > 0`).
pub fn ad(f: &[Expr], g: &[Expr], x: &[Expr], k: usize) -> Result<Vec<Expr>, NlError> {
    (0..k).try_fold(g.to_vec(), |acc, _| lie_bracket(f, &acc, x))
}

/// `[f, v]` for every column `v` of `fields`, as the columns of the result.
fn bracket_columns(f: &[Expr], fields: &Matrix, x: &[Expr]) -> Result<Matrix, NlError> {
    let cols = (0..fields.cols())
        .map(|j| lie_bracket(f, &fields.col_vec(j).unwrap_or_default(), x))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Matrix::from_fn(fields.rows(), cols.len(), |i, j| cols[j][i]))
}

/// The rank of the span of the columns of `fields`, ranked as rows: the sampled fallback of
/// [`crate::Generic`] scales each row, so each field, to unit size.
fn field_rank(fields: &Matrix, zt: &dyn ZeroTest) -> usize {
    zt.rank(&fields.transpose())
}

/// Refuses an input matrix without one row per state.
fn check_fields(g: &Matrix, x: &[Expr]) -> Result<(), NlError> {
    if g.rows() != x.len() {
        return Err(NlError::Dimension {
            what: "rows of the input matrix (one per state)".into(),
            expected: x.len(),
            got: g.rows(),
        });
    }
    Ok(())
}

/// The controllability distribution: the columns `ad_f^k g_j` (`k = 0..n−1`, `j = 1..m`),
/// ordered by `k` then `j`, of an `n × nm` matrix (the paper's `ControllabilityDistribution`,
/// extended to several inputs; `g` is the `n × m` input matrix).
///
/// # Errors
/// [`NlError::Dimension`] when `g` has not one row per state; as [`lie_bracket`].
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, Matrix};
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// let g = Matrix::column(&[Expr::zero(), Expr::one()]);
/// let d = poincare_nlcontrol::controllability_distribution(&[x2, Expr::zero()], &g, &[x1, x2]).unwrap();
/// assert_eq!(d, Matrix::from_rows(vec![vec![Expr::zero(), -Expr::one()], vec![Expr::one(), Expr::zero()]]).unwrap());
/// ```
pub fn controllability_distribution(f: &[Expr], g: &Matrix, x: &[Expr]) -> Result<Matrix, NlError> {
    check_fields(g, x)?;
    let mut out = Matrix::zeros(x.len(), 0);
    let mut level = g.clone();
    for k in 0..x.len() {
        out = out.hstack(&level)?;
        if k + 1 < x.len() {
            level = bracket_columns(f, &level, x)?;
        }
    }
    Ok(out)
}

/// The generic rank of the controllability distribution, and its columns up to the level where
/// the rank is reached: levels `ad_f^k g` are added while the rank grows and is below `n`.
/// Once a level adds no rank the distribution is stationary (each further `ad_f` stays in
/// it), so the brackets of higher levels, whose size grows with every level, are not formed.
///
/// # Errors
/// As [`controllability_distribution`].
pub fn controllability_rank(
    f: &[Expr],
    g: &Matrix,
    x: &[Expr],
    zt: &dyn ZeroTest,
) -> Result<(usize, Matrix), NlError> {
    check_fields(g, x)?;
    let mut out = Matrix::zeros(x.len(), 0);
    let mut rank = 0;
    let mut level = g.clone();
    for k in 0..x.len() {
        out = out.hstack(&level)?;
        let next = field_rank(&out, zt);
        if next == x.len() || (k > 0 && next == rank) {
            return Ok((next, out));
        }
        rank = next;
        if k + 1 < x.len() {
            level = bracket_columns(f, &level, x)?;
        }
    }
    Ok((rank, out))
}

/// The generic rank of the observability codistribution, adding the derivatives `L_f^k h`
/// order by order while the rank grows and is below `n` (as [`controllability_rank`]: a
/// stationary codistribution stays so).
pub fn observability_rank(f: &[Expr], h: &[Expr], x: &[Expr], zt: &dyn ZeroTest) -> usize {
    let mut rows = Matrix::zeros(0, x.len());
    let mut rank = 0;
    let mut level: Vec<Expr> = h.to_vec();
    for k in 0..x.len() {
        // Both have x.len() columns, so the stacking cannot fail.
        let Ok(more) = rows.vstack(&Matrix::jacobian(&level, x)) else { return rank };
        rows = more;
        let next = zt.rank(&rows);
        if next == x.len() || (k > 0 && next == rank) {
            return next;
        }
        rank = next;
        if k + 1 < x.len() {
            level = level.iter().map(|&l| lie_step(f, l, x)).collect();
        }
    }
    rank
}

/// The observability codistribution `{d L_f^k h_i : k = 0..n−1}`: one gradient row per
/// derivative, output by output.
pub fn observability_codistribution(f: &[Expr], h: &[Expr], x: &[Expr]) -> Matrix {
    let all: Vec<Expr> =
        h.iter().flat_map(|&hi| lie_derivatives(f, hi, x, x.len().saturating_sub(1))).collect();
    Matrix::jacobian(&all, x)
}

/// Whether the span of the columns of `fields` is involutive: adding all pairwise brackets
/// does not raise the generic rank.
///
/// # Errors
/// [`NlError::Dimension`] when `fields` has not one row per state.
pub fn involutive(fields: &Matrix, x: &[Expr], zt: &dyn ZeroTest) -> Result<bool, NlError> {
    check_fields(fields, x)?;
    let base = field_rank(fields, zt);
    // A distribution of full rank holds every bracket.
    if base == x.len() {
        return Ok(true);
    }
    let cols: Vec<Vec<Expr>> = (0..fields.cols()).map(|j| fields.col_vec(j).unwrap_or_default()).collect();
    let mut all = fields.clone();
    for i in 0..cols.len() {
        for j in i + 1..cols.len() {
            all = all.hstack(&Matrix::column(&lie_bracket(&cols[i], &cols[j], x)?))?;
        }
    }
    Ok(field_rank(&all, zt) == base)
}

/// Whether the distribution has full rank `n` (the Lie-algebraic rank test of
/// controllability used by the paper's `Controllable`; local, generic).
///
/// # Errors
/// As [`controllability_distribution`].
pub fn controllable(f: &[Expr], g: &Matrix, x: &[Expr], zt: &dyn ZeroTest) -> Result<bool, NlError> {
    Ok(controllability_rank(f, g, x, zt)?.0 == x.len())
}

/// Whether the observability codistribution has full rank `n` (local observability, generic).
pub fn observable(f: &[Expr], h: &[Expr], x: &[Expr], zt: &dyn ZeroTest) -> bool {
    observability_rank(f, h, x, zt) == x.len()
}

/// Hunt–Su–Meyer: a single-input system is feedback linearizable iff
/// `{g, ad_f g, …, ad_f^{n−1} g}` has rank `n` and `{g, …, ad_f^{n−2} g}` is involutive. For
/// several inputs the conditions on the nested distributions `G_i` are checked (Isidori 5.2).
///
/// # Errors
/// As [`controllability_distribution`].
pub fn feedback_linearizable(f: &[Expr], g: &Matrix, x: &[Expr], zt: &dyn ZeroTest) -> Result<bool, NlError> {
    let n = x.len();
    let m = g.cols();
    if m == 0 {
        return Ok(false);
    }
    let (rank, dist) = controllability_rank(f, g, x, zt)?;
    if rank != n {
        return Ok(false);
    }
    // G_i = span{ad_f^k g_j : k ≤ i} must be involutive for i = 0..n−2; the levels past those
    // formed have full rank, as the last formed one, and are involutive.
    for i in 0..n.saturating_sub(1) {
        if dist.cols() >= (i + 1) * m && !involutive(&dist.columns(0, (i + 1) * m)?, x, zt)? {
            return Ok(false);
        }
    }
    Ok(true)
}
