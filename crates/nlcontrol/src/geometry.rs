//! Differential-geometric tools on vector fields given as expression lists over the state
//! symbols `x`: gradients, Lie derivatives and brackets, `ad` powers, distributions and the
//! tests built on them (controllability, observability, involutivity, feedback linearizability
//! by the Hunt–Su–Meyer conditions).

use poincare_cas::{Expr, Matrix};

use crate::symbolic::{dot, mat_vec, rows_of};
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

/// The Lie derivative `L_f^k h`: `L_f^0 h = h`, `L_f^{k} h = ∂(L_f^{k-1} h)/∂x · f`.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// let f = [x2, -x1];
/// assert_eq!(poincare_nlcontrol::lie_derivative(&f, x1, &[x1, x2], 2), -x1);
/// ```
pub fn lie_derivative(f: &[Expr], h: Expr, x: &[Expr], k: usize) -> Expr {
    (0..k).fold(h, |acc, _| dot(&gradient(acc, x), f))
}

/// All Lie derivatives `L_f^0 h, …, L_f^k h`.
pub fn lie_derivatives(f: &[Expr], h: Expr, x: &[Expr], k: usize) -> Vec<Expr> {
    let mut out = vec![h];
    for _ in 0..k {
        let last = out[out.len() - 1];
        out.push(dot(&gradient(last, x), f));
    }
    out
}

/// The Lie bracket `[f, g] = (∂g/∂x) f − (∂f/∂x) g`.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
/// let b = poincare_nlcontrol::lie_bracket(&[x2, Expr::zero()], &[Expr::zero(), Expr::one()], &[x1, x2]);
/// assert_eq!(b, vec![-Expr::one(), Expr::zero()]);
/// ```
pub fn lie_bracket(f: &[Expr], g: &[Expr], x: &[Expr]) -> Vec<Expr> {
    let a = mat_vec(&rows_of(&Matrix::jacobian(g, x)), f);
    let b = mat_vec(&rows_of(&Matrix::jacobian(f, x)), g);
    a.into_iter().zip(b).map(|(p, q)| p - q).collect()
}

/// `ad_f^k g`: `ad_f^0 g = g`, `ad_f^k g = [f, ad_f^{k-1} g]`.
pub fn ad(f: &[Expr], g: &[Expr], x: &[Expr], k: usize) -> Vec<Expr> {
    (0..k).fold(g.to_vec(), |acc, _| lie_bracket(f, &acc, x))
}

/// The controllability distribution `{ad_f^k g_j : k = 0..n−1, j = 1..m}`, ordered by `k` then
/// `j` (the seed's `ControllabilityDistribution`, extended to several inputs).
pub fn controllability_distribution(f: &[Expr], g_cols: &[Vec<Expr>], x: &[Expr]) -> Vec<Vec<Expr>> {
    let mut out = Vec::new();
    let mut level: Vec<Vec<Expr>> = g_cols.to_vec();
    for _ in 0..x.len() {
        out.extend(level.iter().cloned());
        level = level.iter().map(|g| lie_bracket(f, g, x)).collect();
    }
    out
}

/// The generic rank of the controllability distribution, and its fields up to the level where
/// the rank is reached: levels `ad_f^k g` are added while the rank grows and is below `n`.
/// Once a level adds no rank the distribution is stationary (each further `ad_f` stays in
/// it), so the brackets of higher levels, whose size grows with every level, are not formed.
pub fn controllability_rank(
    f: &[Expr],
    g_cols: &[Vec<Expr>],
    x: &[Expr],
    zt: &dyn ZeroTest,
) -> (usize, Vec<Vec<Expr>>) {
    let mut out: Vec<Vec<Expr>> = Vec::new();
    let mut rank = 0;
    let mut level: Vec<Vec<Expr>> = g_cols.to_vec();
    for k in 0..x.len() {
        out.extend(level.iter().cloned());
        let next = zt.rank(&out);
        if next == x.len() || (k > 0 && next == rank) {
            return (next, out);
        }
        rank = next;
        if k + 1 < x.len() {
            level = level.iter().map(|g| lie_bracket(f, g, x)).collect();
        }
    }
    (rank, out)
}

/// The generic rank of the observability codistribution, adding the derivatives `L_f^k h`
/// order by order while the rank grows and is below `n` (as [`controllability_rank`]: a
/// stationary codistribution stays so).
pub fn observability_rank(f: &[Expr], h: &[Expr], x: &[Expr], zt: &dyn ZeroTest) -> usize {
    let mut rows: Vec<Vec<Expr>> = Vec::new();
    let mut rank = 0;
    let mut level: Vec<Expr> = h.to_vec();
    for k in 0..x.len() {
        rows.extend(level.iter().map(|&l| gradient(l, x)));
        let next = zt.rank(&rows);
        if next == x.len() || (k > 0 && next == rank) {
            return next;
        }
        rank = next;
        if k + 1 < x.len() {
            level = level.iter().map(|&l| dot(&gradient(l, x), f)).collect();
        }
    }
    rank
}

/// The observability codistribution `{d L_f^k h_i : k = 0..n−1}` as gradient rows.
pub fn observability_codistribution(f: &[Expr], h: &[Expr], x: &[Expr]) -> Vec<Vec<Expr>> {
    let mut out = Vec::new();
    for &hi in h {
        for l in lie_derivatives(f, hi, x, x.len().saturating_sub(1)) {
            out.push(gradient(l, x));
        }
    }
    out
}

/// Whether `span{vector fields}` is involutive: adding all pairwise brackets does not raise the
/// generic rank.
pub fn involutive(fields: &[Vec<Expr>], x: &[Expr], zt: &dyn ZeroTest) -> bool {
    let base = zt.rank(fields);
    // A distribution of full rank holds every bracket.
    if base == x.len() {
        return true;
    }
    let mut all = fields.to_vec();
    for i in 0..fields.len() {
        for j in i + 1..fields.len() {
            all.push(lie_bracket(&fields[i], &fields[j], x));
        }
    }
    zt.rank(&all) == base
}

/// Whether the distribution has full rank `n` (the Lie-algebraic rank test of
/// controllability used by the seed's `Controllable`; local, generic).
pub fn controllable(f: &[Expr], g_cols: &[Vec<Expr>], x: &[Expr], zt: &dyn ZeroTest) -> bool {
    controllability_rank(f, g_cols, x, zt).0 == x.len()
}

/// Whether the observability codistribution has full rank `n` (local observability, generic).
pub fn observable(f: &[Expr], h: &[Expr], x: &[Expr], zt: &dyn ZeroTest) -> bool {
    observability_rank(f, h, x, zt) == x.len()
}

/// Hunt–Su–Meyer: a single-input system is feedback linearizable iff
/// `{g, ad_f g, …, ad_f^{n−1} g}` has rank `n` and `{g, …, ad_f^{n−2} g}` is involutive. For
/// several inputs the conditions on the nested distributions `G_i` are checked (Isidori 5.2).
pub fn feedback_linearizable(f: &[Expr], g_cols: &[Vec<Expr>], x: &[Expr], zt: &dyn ZeroTest) -> bool {
    let n = x.len();
    let m = g_cols.len();
    if m == 0 {
        return false;
    }
    let (rank, dist) = controllability_rank(f, g_cols, x, zt);
    if rank != n {
        return false;
    }
    // G_i = span{ad_f^k g_j : k ≤ i} must be involutive for i = 0..n−2; the levels past those
    // formed have full rank, as the last formed one, and are involutive.
    (0..n.saturating_sub(1)).all(|i| dist.len() < (i + 1) * m || involutive(&dist[..(i + 1) * m], x, zt))
}
