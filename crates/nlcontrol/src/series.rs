//! Multivariate Taylor polynomials by differentiation, used for local zero dynamics (the CAS
//! series module is not relied on here: truncation must be exact in the total degree in the
//! chosen variables only, with every other symbol kept as a parameter).

use poincare_cas::{Expr, Number};
use rustc_hash::FxHashMap;

/// The Taylor polynomial of `e` in the variables `w` at `w = 0`, through total degree `order`:
/// `Σ_{|α| ≤ order} ∂^α e(0) / α! · w^α`. Coefficients are expanded.
///
/// # Errors
/// [`poincare_cas::CasError::DivisionByZero`] when a derivative is singular at the origin.
pub fn taylor(e: Expr, w: &[Expr], order: usize) -> Result<Expr, poincare_cas::CasError> {
    let zero: Vec<(Expr, Expr)> = w.iter().map(|&s| (s, Expr::zero())).collect();
    // Derivatives indexed by multi-index; each is the derivative of its parent obtained by
    // lowering the last nonzero exponent, so every derivative is taken once.
    let mut derivs: FxHashMap<Vec<usize>, Expr> = FxHashMap::default();
    let mut level: Vec<Vec<usize>> = vec![vec![0; w.len()]];
    derivs.insert(vec![0; w.len()], e);
    let mut terms = Vec::new();
    for deg in 0..=order {
        let mut next = Vec::new();
        for alpha in &level {
            let d = derivs[alpha];
            let c = d.try_subs(&zero)?.expand();
            if !c.is_zero() {
                let fact: i64 = alpha.iter().map(|&k| (1..=k as i64).product::<i64>()).product();
                let mono = Expr::mul_all(w.iter().zip(alpha).map(|(&s, &k)| s.powi(k as i64)));
                terms.push(c.scale(&Number::rational(1, fact).unwrap_or(Number::ONE)) * mono);
            }
            if deg < order {
                let last = alpha.iter().rposition(|&k| k > 0).unwrap_or(0);
                for i in last..w.len() {
                    let mut beta = alpha.clone();
                    beta[i] += 1;
                    let db = d.diff(w[i]);
                    derivs.insert(beta.clone(), db);
                    next.push(beta);
                }
            }
        }
        level = next;
    }
    Ok(Expr::add_all(terms))
}
