//! The polynomial ansatz for a linearizing output: `λ = Σ c_α x^α` over the monomials of total
//! degree `1..=d` in the states; the conditions `L_{ad_f^k g} λ ≡ 0` are linear in the `c_α`
//! and become linear equations by coefficient extraction in the states; the solutions are the
//! nullspace of that system, computed exactly (rational arithmetic for numeric coefficients,
//! the zero test deciding pivots when parameters appear).
//!
//! The function terms of the states found in `f` and `g` (with `sin`/`cos` completed to pairs)
//! are added to the ansatz as terms of their own, so that outputs such as `x1 + sin(x2)` are
//! found too. In the conditions, terms that are not polynomial in the states (`sin(x1)`,
//! `1/(1 + x2)`, …) are split off as extra "monomials" of their own: the equations then ask each such term's coefficient to
//! vanish separately, which is sufficient for the conditions (identities among those terms,
//! such as `sin² + cos² = 1`, are not used, so solutions relying on them can be missed).

use std::collections::BTreeMap;

use poincare_cas::{Expr, Matrix, Node, Number};

use crate::error::NlError;
use crate::zero_test::ZeroTest;

/// A monomial in the states and in the non-polynomial terms: `(base, exponent)` pairs sorted
/// by base.
type MonomialKey = Vec<(Expr, i64)>;

/// The monomials `x^α` with `1 ≤ |α| ≤ degree`, ordered by total degree and, within a degree,
/// lexicographically.
pub(super) fn monomials(x: &[Expr], degree: usize) -> Vec<Expr> {
    let mut out = Vec::new();
    // Exponent vectors of total degree exactly d, built by recursion on the first variable.
    fn exps(n: usize, d: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return if d == 0 { vec![vec![]] } else { vec![] };
        }
        let mut v = Vec::new();
        for k in (0..=d).rev() {
            for mut rest in exps(n - 1, d - k) {
                rest.insert(0, k);
                v.push(rest);
            }
        }
        v
    }
    for d in 1..=degree {
        for alpha in exps(x.len(), d) {
            out.push(Expr::mul_all(x.iter().zip(&alpha).map(|(&s, &k)| s.powi(k as i64))));
        }
    }
    out
}

/// The function terms of the states in `exprs` (`sin(x2)`, `exp(x1 x3)`, …), each `sin(a)` or
/// `cos(a)` with its companion, so that the set is closed under differentiation for these;
/// sorted. They enter the ansatz as extra terms of degree one.
pub(super) fn function_terms(exprs: &[Expr], x: &[Expr]) -> Vec<Expr> {
    let mut out: Vec<Expr> = Vec::new();
    for e in Expr::postorder(exprs) {
        let Node::Func(id, args) = e.node() else { continue };
        if !e.depends_on_any(x) {
            continue;
        }
        match (id.name(), &args[..]) {
            ("sin" | "cos", &[a]) => out.extend([a.sin(), a.cos()]),
            _ => out.push(e),
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The number of monomials of total degree `1..=degree` in `n` variables: `C(n + d, d) − 1`.
pub(super) fn monomial_count(n: usize, degree: usize) -> usize {
    let mut c: u128 = 1;
    for i in 1..=degree as u128 {
        c = c * (n as u128 + i) / i;
    }
    usize::try_from(c - 1).unwrap_or(usize::MAX)
}

/// Splits the expanded `e` into `Σ coefficient · monomial`, the coefficients free of the
/// states.
fn split_monomials(e: Expr, x: &[Expr]) -> BTreeMap<MonomialKey, Expr> {
    let mut out: BTreeMap<MonomialKey, Vec<Expr>> = BTreeMap::new();
    let terms: Vec<(Number, Expr)> = match e.node() {
        Node::Add(c, ts) => {
            let mut v: Vec<(Number, Expr)> = ts.to_vec();
            if !c.is_zero() {
                v.push((c.clone(), Expr::one()));
            }
            v
        }
        _ if e.is_zero() => Vec::new(),
        _ => vec![(Number::ONE, e)],
    };
    for (k, t) in terms {
        let (c, factors): (Number, Vec<Expr>) = match t.node() {
            Node::Mul(c, fs) => (k.mul(c), fs.to_vec()),
            _ => (k, vec![t]),
        };
        let mut coeff = vec![Expr::num(c)];
        let mut key: MonomialKey = Vec::new();
        for f in factors {
            if !f.depends_on_any(x) {
                coeff.push(f);
                continue;
            }
            let (b, ex) = f.as_base_exp();
            match ex.as_number().and_then(Number::as_i64) {
                Some(n) => key.push((b, n)),
                None => key.push((f, 1)),
            }
        }
        key.sort();
        out.entry(key).or_default().push(Expr::mul_all(coeff));
    }
    out.into_iter().map(|(k, v)| (k, Expr::add_all(v))).collect()
}

/// Keeps an entry of the elimination in canonical form: numbers stay exact rationals, other
/// entries (with parameters) are simplified so that cancellations are seen.
fn normalize(e: Expr) -> Expr {
    if e.is_number() { e } else { e.simplify() }
}

/// A basis of the nullspace of `a`, by Gauss–Jordan elimination with pivots decided by `zt`.
/// The basis vector of a free column `j` has a 1 in column `j` and zeros in the other free
/// columns; its support lies in columns `≤ j`.
pub(super) fn nullspace(a: &Matrix, zt: &dyn ZeroTest) -> Result<Vec<Vec<Expr>>, NlError> {
    let mut a = a.clone();
    let (rows, cols) = a.shape();
    let mut pivots: Vec<usize> = Vec::new();
    let mut r = 0;
    for c in 0..cols {
        let Some(p) = (r..rows).find(|&i| !zt.is_zero(a[(i, c)])) else { continue };
        a.swap_rows(r, p)?;
        let Ok(inv) = Expr::one().try_div(a[(r, c)]) else { continue };
        for j in 0..cols {
            a[(r, j)] = normalize(a[(r, j)] * inv);
        }
        for i in 0..rows {
            if i == r || a[(i, c)].is_zero() {
                continue;
            }
            let k = a[(i, c)];
            for j in 0..cols {
                a[(i, j)] = normalize(a[(i, j)] - k * a[(r, j)]);
            }
        }
        pivots.push(c);
        r += 1;
        if r == rows {
            break;
        }
    }
    Ok((0..cols)
        .filter(|c| !pivots.contains(c))
        .map(|free| {
            let mut v = vec![Expr::zero(); cols];
            v[free] = Expr::one();
            for (row, &pc) in pivots.iter().enumerate() {
                v[pc] = normalize(-a[(row, free)]);
            }
            v
        })
        .collect())
}

/// The solutions `λ = Σ c_α m_α` (over `basis`) of `dλ · v ≡ 0` for every column `v` of
/// `fields`, as a nullspace basis ordered by the lowest monomial each one frees, each scaled so
/// that its first monomial has coefficient 1.
///
/// # Errors
/// [`NlError::Cas`] when `fields` has not one row per state.
pub(super) fn annihilating_combinations(
    basis: &[Expr],
    fields: &Matrix,
    x: &[Expr],
    zt: &dyn ZeroTest,
) -> Result<Vec<Expr>, NlError> {
    // One equation per (field, monomial of the expanded condition).
    let mut eqs: BTreeMap<(usize, MonomialKey), Vec<Expr>> = BTreeMap::new();
    let fields = fields.expand();
    for (a, &m) in basis.iter().enumerate() {
        // dm · v for every field v, as one row.
        let along = Matrix::jacobian(&[m], x).mul(&fields)?;
        for (k, &dv) in along.as_slice().iter().enumerate() {
            for (key, c) in split_monomials(dv.expand(), x) {
                let row = eqs.entry((k, key)).or_insert_with(|| vec![Expr::zero(); basis.len()]);
                row[a] = row[a] + c;
            }
        }
    }
    let rows: Vec<Vec<Expr>> = eqs.into_values().map(|r| r.into_iter().map(normalize).collect()).collect();
    let equations = if rows.is_empty() { Matrix::zeros(0, basis.len()) } else { Matrix::from_rows(rows)? };
    Ok(nullspace(&equations, zt)?
        .into_iter()
        .map(|c| {
            // Scaled so that the first monomial present has coefficient 1.
            let lead = c.iter().copied().find(|&ci| !zt.is_zero(ci)).unwrap_or(Expr::one());
            let scale = Expr::one().try_div(lead).unwrap_or(Expr::one());
            Expr::add_all(c.iter().zip(basis).map(|(&ci, &m)| normalize(ci * scale) * m))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zero_test::Exact;

    #[test]
    fn monomials_are_counted_and_ordered_by_degree() {
        let x = Expr::symbols("x", 3);
        let m = monomials(&x, 2);
        assert_eq!(m.len(), monomial_count(3, 2));
        assert_eq!(m.len(), 9);
        assert_eq!(&m[..3], &x[..]);
        assert_eq!(m[3], x[0].powi(2));
    }

    #[test]
    fn sin_and_cos_come_in_pairs() {
        let [x, y] = ["x", "y"].map(Expr::symbol);
        let t = function_terms(&[x * y.cos() + (2 * x).exp()], &[x, y]);
        let mut want = vec![y.sin(), y.cos(), (2 * x).exp()];
        want.sort();
        assert_eq!(t, want);
    }

    #[test]
    fn nullspace_of_a_rational_matrix() {
        // x + 2y − z = 0, 2x + 4y − 2z = 0: two free columns.
        let i = Expr::int;
        let rows = Matrix::from_rows(vec![vec![i(1), i(2), i(-1)], vec![i(2), i(4), i(-2)]]).unwrap();
        let ns = nullspace(&rows, &Exact).unwrap();
        assert_eq!(ns, vec![vec![i(-2), i(1), i(0)], vec![i(1), i(0), i(1)]]);
    }

    #[test]
    fn non_polynomial_terms_are_separate_monomials() {
        let [x, y, a] = ["x", "y", "a"].map(Expr::symbol);
        let parts = split_monomials((a * x * y.sin() + 3 * x * y.sin() + x.powi(2)).expand(), &[x, y]);
        assert_eq!(parts.len(), 2);
        let mut key = vec![(x, 1), (y.sin(), 1)];
        key.sort();
        assert_eq!(parts[&key], a + 3);
    }
}
