//! Coefficients, collection, degrees and affine splitting with respect to a variable.

use std::collections::BTreeMap;

use crate::diff::Differentiator;
use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

/// The terms `(k, t)` of a sum (a constant comes as `(c, 1)`), or the expression as one term.
fn terms_of(e: Expr) -> Vec<(Number, Expr)> {
    match e.node() {
        Node::Add(c, ts) => {
            let mut out: Vec<(Number, Expr)> = Vec::with_capacity(ts.len() + 1);
            if !(c.is_exact() && c.is_zero()) {
                out.push((c.clone(), Expr::one()));
            }
            out.extend(ts.iter().cloned());
            out
        }
        _ if e.is_zero() => Vec::new(),
        _ => vec![(Number::ONE, e)],
    }
}

/// Splits a term `t = rest · x^n` with an integer `n` and `rest` free of `x`; `None` when `x`
/// occurs otherwise (inside functions, with symbolic exponents, …).
fn split_power(t: Expr, x: Expr) -> Option<(i64, Expr)> {
    let exp_of = |f: Expr| -> Option<i64> {
        let (b, e) = f.as_base_exp();
        if b == x { e.as_number().and_then(Number::as_i64) } else { None }
    };
    if !t.depends_on(x) {
        return Some((0, t));
    }
    if let Some(n) = exp_of(t) {
        return Some((n, Expr::one()));
    }
    let Node::Mul(c, fs) = t.node() else { return None };
    let mut n = None;
    let mut rest = vec![Expr::num(c.clone())];
    for f in fs.iter() {
        match exp_of(*f) {
            Some(k) if n.is_none() => n = Some(k),
            _ if f.depends_on(x) => return None,
            _ => rest.push(*f),
        }
    }
    Some((n?, Expr::mul_all(rest)))
}

impl Expr {
    /// The coefficient of `x^k` in the expanded expression: the sum of the cofactors `c` of the
    /// terms `c·x^k` with `c` free of `x` (for `k = 0`, the terms free of `x`). Terms where `x`
    /// occurs otherwise (as in `sin(x)`) belong to no coefficient.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, a) = (Expr::symbol("x"), Expr::symbol("a"));
    /// let e = (a * x + 1).powi(2);
    /// assert_eq!(e.coefficient(x, 1), 2 * a);
    /// assert_eq!(e.coefficient(x, 0), Expr::one());
    /// ```
    pub fn coefficient(self, x: Expr, k: i64) -> Expr {
        let parts = terms_of(self.expand()).into_iter().filter_map(|(c, t)| match split_power(t, x) {
            Some((n, rest)) if n == k => Some((c, rest)),
            _ => None,
        });
        Expr::linear_combination(parts.collect::<Vec<_>>())
    }

    /// `Σ_k c_k·x^k` with each coefficient `c_k` gathered from the expanded expression and
    /// given a cheap trigonometric normalization when small. Terms where `x` occurs in other
    /// ways are kept as they are, so the value never changes.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, a, b) = (Expr::symbol("x"), Expr::symbol("a"), Expr::symbol("b"));
    /// let e = a * x + b * x + x.powi(2);
    /// assert_eq!(e.collect(x), (a + b) * x + x.powi(2));
    /// ```
    pub fn collect(self, x: Expr) -> Expr {
        let mut groups: BTreeMap<i64, Vec<(Number, Expr)>> = BTreeMap::new();
        let mut other: Vec<(Number, Expr)> = Vec::new();
        for (c, t) in terms_of(self.expand()) {
            match split_power(t, x) {
                Some((n, rest)) => groups.entry(n).or_default().push((c, rest)),
                None => other.push((c, t)),
            }
        }
        let mut parts: Vec<Expr> = groups
            .into_iter()
            .map(|(n, cs)| {
                let c = Expr::linear_combination(cs);
                let c = if c.dag_size() <= CHEAP_SIZE { c.trigsimp() } else { c };
                c * x.powi(n)
            })
            .collect();
        parts.push(Expr::linear_combination(other));
        Expr::add_all(parts)
    }

    /// The degree in `x` of the expanded expression; `None` when it is not a polynomial in `x`
    /// (negative or symbolic powers, `x` inside functions). The zero polynomial has degree 0.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// assert_eq!(((x + 1).powi(3) - x.powi(3)).degree(x), Some(2));
    /// assert_eq!((x.sin() + x).degree(x), None);
    /// ```
    pub fn degree(self, x: Expr) -> Option<i64> {
        degree_of_expanded(self.expand(), x)
    }

    /// Whether the expression is a polynomial in every one of `xs` (jointly).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert!((x * y + y.powi(3) * x.sin()).is_polynomial_in(&[y]));
    /// assert!(!(x * y + x.sin()).is_polynomial_in(&[x, y]));
    /// ```
    pub fn is_polynomial_in(self, xs: &[Expr]) -> bool {
        let e = self.expand();
        xs.iter().all(|x| degree_of_expanded(e, *x).is_some())
    }

    /// Splits an expression affine in `xs` as `Σ gᵢ·xᵢ + f`, returning `([g₁, …], f)`, with
    /// `gᵢ = ∂e/∂xᵢ` (which must be free of all `xs`) and `f = e(xs = 0)`. The expression is
    /// not expanded, so large model expressions keep their shape.
    ///
    /// # Errors
    /// [`CasError::NotAffine`] naming the variable and the offending term;
    /// [`CasError::DivisionByZero`] when setting `xs` to zero divides by zero.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, u) = (Expr::symbol("x"), Expr::symbol("u"));
    /// let (g, f) = (x.sin() + x.cos() * u).linear_coefficients(&[u]).unwrap();
    /// assert_eq!((g, f), (vec![x.cos()], x.sin()));
    /// assert!((x * u * u).linear_coefficients(&[u]).is_err());
    /// ```
    pub fn linear_coefficients(self, xs: &[Expr]) -> Result<(Vec<Expr>, Expr), CasError> {
        let mut gs = Vec::with_capacity(xs.len());
        for x in xs {
            let g = Differentiator::new(*x).diff(self);
            if g.depends_on_any(xs) {
                return Err(not_affine(self, *x, xs));
            }
            gs.push(g);
        }
        let zeros: Vec<(Expr, Expr)> = xs.iter().map(|x| (*x, Expr::zero())).collect();
        let f = self.try_subs(&zeros)?;
        Ok((gs, f))
    }
}

/// Coefficients at most this large (in DAG nodes) get a trigonometric normalization in
/// [`Expr::collect`].
const CHEAP_SIZE: usize = 64;

fn degree_of_expanded(e: Expr, x: Expr) -> Option<i64> {
    let mut deg = 0;
    for (_, t) in terms_of(e) {
        let (n, _) = split_power(t, x)?;
        if n < 0 {
            return None;
        }
        deg = deg.max(n);
    }
    Some(deg)
}

/// The error for `e` not affine in `x`, naming the first top-level term responsible.
fn not_affine(e: Expr, x: Expr, xs: &[Expr]) -> CasError {
    let term = terms_of(e)
        .into_iter()
        .map(|(k, t)| t.scale(&k))
        .find(|t| Differentiator::new(x).diff(*t).depends_on_any(xs))
        .unwrap_or(e);
    CasError::NotAffine { var: x.to_string(), term: term.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_of_a_binomial() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let e = (x + y).powi(3);
        assert_eq!(e.coefficient(x, 2), 3 * y);
        assert_eq!(e.coefficient(x, 3), Expr::one());
        assert_eq!(e.coefficient(x, 4), Expr::zero());
        assert_eq!(e.coefficient(x, 0), y.powi(3));
        assert_eq!(e.degree(x), Some(3));
        assert_eq!((x.powi(-1) + 1).degree(x), None);
    }

    #[test]
    fn not_affine_names_variable_and_term() {
        let (x, u, v) = (Expr::symbol("x"), Expr::symbol("u"), Expr::symbol("v"));
        let e = x + u * v + u;
        let err = e.linear_coefficients(&[u, v]).unwrap_err();
        assert_eq!(err, CasError::NotAffine { var: "u".into(), term: (u * v).to_string() });
        let (g, f) = (x.powi(2) + 3 * u - x * v).linear_coefficients(&[u, v]).unwrap();
        assert_eq!(g, vec![Expr::int(3), -x]);
        assert_eq!(f, x.powi(2));
    }

    #[test]
    fn collect_keeps_foreign_terms() {
        let (x, a) = (Expr::symbol("x"), Expr::symbol("a"));
        let e = a * x + x * x.sin() + x;
        assert_eq!(e.collect(x), (a + 1) * x + x * x.sin());
    }
}
