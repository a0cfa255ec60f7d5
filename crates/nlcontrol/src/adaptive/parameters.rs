//! Splitting expressions polynomial in the uncertain parameters into monomials: every product
//! of parameter powers (`p`, `p²`, `p q`, …) becomes one linearly entering unknown, as the
//! paper's `thetarule = {p, p²} → {θ̄1, θ̄2}` does for the magnetic bearing.
//!
//! The coefficient of `θ^α` is the Taylor coefficient `∂^α e / α! ` at `θ = 0`, computed by
//! differentiation, so large model expressions are never expanded.

use std::collections::BTreeMap;

use poincare_cas::{Expr, Node, Number};

use crate::error::NlError;

/// Highest power of a single parameter accepted in one expression.
pub const MAX_PARAMETER_DEGREE: usize = 8;

/// An exponent vector over the parameters (`[1, 0]` is `p`, `[2, 0]` is `p²`).
pub type Monomial = Vec<u32>;

/// `e = Σ_α coefficient_α · θ^α` with parameter-free coefficients (the constant term under the
/// all-zero exponent).
pub type Split = BTreeMap<Monomial, Expr>;

/// Splits `e` into parameter monomials.
///
/// # Errors
/// [`NlError::NotApplicable`] naming the parameter and the summand of `e` in which it does not
/// enter polynomially (`sin(p)`, `1/p`, a power above [`MAX_PARAMETER_DEGREE`]).
pub fn split_monomials(e: Expr, theta: &[Expr], method: &str, location: &str) -> Result<Split, NlError> {
    let mut out = Split::new();
    split_rec(e, theta, 0, &mut vec![0; theta.len()], &mut out, method, location, e)?;
    out.retain(|_, c| !c.is_zero());
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn split_rec(
    e: Expr,
    theta: &[Expr],
    k: usize,
    exps: &mut Vec<u32>,
    out: &mut Split,
    method: &str,
    location: &str,
    whole: Expr,
) -> Result<(), NlError> {
    if e.is_zero() {
        return Ok(());
    }
    if k == theta.len() {
        let slot = out.entry(exps.clone()).or_insert_with(Expr::zero);
        *slot = *slot + e;
        return Ok(());
    }
    let p = theta[k];
    let mut d = e;
    let mut fact = 1.0f64;
    for deg in 0..=MAX_PARAMETER_DEGREE {
        if d.is_zero() {
            return Ok(());
        }
        if deg > 0 {
            fact *= deg as f64;
        }
        let coeff = if d.depends_on(p) {
            d.try_subs(&[(p, Expr::zero())]).map_err(|_| not_polynomial(whole, p, method, location))?
        } else {
            d
        };
        let coeff = if deg > 1 {
            coeff.scale(&Number::rational(1, fact as i64).unwrap_or(Number::ONE))
        } else {
            coeff
        };
        exps[k] = deg as u32;
        split_rec(coeff, theta, k + 1, exps, out, method, location, whole)?;
        exps[k] = 0;
        if !d.depends_on(p) {
            return Ok(());
        }
        d = d.diff(p);
    }
    Err(not_polynomial(whole, p, method, location))
}

/// The error naming the first summand of `e` in which `p` is not polynomial.
fn not_polynomial(e: Expr, p: Expr, method: &str, location: &str) -> NlError {
    let term = summands(e).into_iter().find(|t| !t.is_polynomial_in(&[p])).unwrap_or(e);
    NlError::NotApplicable {
        method: method.into(),
        reason: format!(
            "parameter `{p}` does not enter {location} polynomially (term `{term}`), so it cannot be made \
             linear by naming its monomials"
        ),
    }
}

/// The summands of a sum, or the expression itself.
pub(crate) fn summands(e: Expr) -> Vec<Expr> {
    match e.node() {
        Node::Add(c, terms) => {
            let mut v: Vec<Expr> = terms.iter().map(|(k, t)| Expr::num(k.clone()) * *t).collect();
            if !c.is_zero() {
                v.push(Expr::num(c.clone()));
            }
            v
        }
        _ => vec![e],
    }
}

/// `θ^α` as an expression.
pub fn monomial_expr(theta: &[Expr], alpha: &[u32]) -> Expr {
    Expr::mul_all(theta.iter().zip(alpha).filter(|(_, a)| **a > 0).map(|(&t, &a)| t.powi(i64::from(a))))
}

/// A readable name of `θ^α` (`p`, `p^2`, `p*q`).
pub fn monomial_name(theta: &[Expr], alpha: &[u32]) -> String {
    monomial_expr(theta, alpha).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_powers_and_products() {
        let [x, p, q] = ["x", "p", "q"].map(Expr::symbol);
        let e = x.sin() + 3 * p * x + p.powi(2) * x.cos() + p * q;
        let s = split_monomials(e, &[p, q], "t", "c").unwrap();
        assert_eq!(s[&vec![0, 0]], x.sin());
        assert_eq!(s[&vec![1, 0]], 3 * x);
        assert_eq!(s[&vec![2, 0]], x.cos());
        assert_eq!(s[&vec![1, 1]], Expr::one());
        assert_eq!(s.len(), 4);
    }

    #[test]
    fn names_the_nonpolynomial_term() {
        let [x, p] = ["x", "p"].map(Expr::symbol);
        let err = split_monomials(x + (p * x).sin(), &[p], "adaptive tracking", "c[0]").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("`p`") && msg.contains("sin(p*x)") && msg.contains("c[0]"), "{msg}");
    }
}
