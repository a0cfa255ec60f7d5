//! Multivariate Taylor polynomials.
//!
//! With `h = x − a`, the Taylor polynomial of `f` to total order `n` is `Σₖ g⁽ᵏ⁾(0)/k!` for
//! `g(t) = f(a + t·h)`: the `k`-th derivative of `g` at `t = 0` is the homogeneous part of
//! degree `k` in `h`. Derivatives are taken with one shared [`Differentiator`] in `t`.

use crate::diff::Differentiator;
use crate::error::CasError;
use crate::number::Number;
use crate::store::Expr;

/// A symbol named `base` (with primes appended) that does not occur in `e`.
fn fresh_symbol(e: &[Expr], base: &str) -> Expr {
    let mut name = base.to_string();
    loop {
        let s = Expr::symbol(&name);
        if !e.iter().any(|x| x.depends_on(s)) {
            return s;
        }
        name.push('\'');
    }
}

impl Expr {
    /// The Taylor polynomial of total order `order` of the expression in `vars` about `point`,
    /// written in powers of `(xᵢ − aᵢ)` with expanded coefficients.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `vars` and `point` differ in length;
    /// [`CasError::DivisionByZero`] when a derivative is singular at the point.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// let s = x.exp().series(&[x], &[Expr::zero()], 3).unwrap();
    /// assert_eq!(s, 1 + x + x.powi(2) / 2 + x.powi(3) / 6);
    /// ```
    pub fn series(self, vars: &[Expr], point: &[Expr], order: usize) -> Result<Expr, CasError> {
        let parts = self.taylor_parts(vars, point, order)?;
        Ok(Expr::add_all(parts))
    }

    /// The univariate Taylor coefficients `f⁽ᵏ⁾(a)/k!` for `k = 0..=order`.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] when a derivative is singular at `a`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// let c = (x.powi(3)).taylor_coefficients(x, Expr::one(), 3).unwrap();
    /// assert_eq!(c, vec![Expr::int(1), Expr::int(3), Expr::int(3), Expr::int(1)]);
    /// ```
    pub fn taylor_coefficients(self, x: Expr, a: Expr, order: usize) -> Result<Vec<Expr>, CasError> {
        let mut d = Differentiator::new(x);
        let mut cur = self;
        let mut fact = Number::ONE;
        let mut out = Vec::with_capacity(order + 1);
        for k in 0..=order {
            if k > 0 {
                cur = d.diff(cur);
                fact = fact.mul(&Number::int(k as i64));
            }
            let at = cur.try_subs(&[(x, a)])?.expand();
            out.push(at.scale(&fact.recip().unwrap_or(Number::ONE)));
        }
        Ok(out)
    }

    /// The homogeneous parts of degree `0..=order` of the Taylor polynomial.
    fn taylor_parts(self, vars: &[Expr], point: &[Expr], order: usize) -> Result<Vec<Expr>, CasError> {
        if vars.len() != point.len() {
            return Err(CasError::Dimension {
                op: "series",
                detail: format!("{} variables but {} point coordinates", vars.len(), point.len()),
            });
        }
        let mut all = vec![self];
        all.extend_from_slice(vars);
        all.extend_from_slice(point);
        let t = fresh_symbol(&all, "t");
        // Increments h_i stand for (x_i − a_i) until the end, so the parts stay polynomial in h.
        let hs: Vec<Expr> = (0..vars.len()).map(|i| fresh_symbol(&all, &format!("h{i}"))).collect();
        let shifted: Vec<(Expr, Expr)> =
            vars.iter().zip(point).zip(&hs).map(|((x, a), h)| (*x, *a + t * *h)).collect();
        let g = self.subs(&shifted);
        let back: Vec<(Expr, Expr)> =
            vars.iter().zip(point).zip(&hs).map(|((x, a), h)| (*h, *x - *a)).collect();
        let mut d = Differentiator::new(t);
        let mut cur = g;
        let mut fact = Number::ONE;
        let mut parts = Vec::with_capacity(order + 1);
        for k in 0..=order {
            if k > 0 {
                cur = d.diff(cur);
                fact = fact.mul(&Number::int(k as i64));
            }
            let at = cur.try_subs(&[(t, Expr::zero())])?.expand();
            let part = at.scale(&fact.recip().unwrap_or(Number::ONE)).subs(&back);
            parts.push(part);
        }
        Ok(parts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bivariate_about_a_point() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let e = x * y.exp();
        let s = e.series(&[x, y], &[Expr::one(), Expr::zero()], 2).unwrap();
        // x·e^y ≈ 1 + (x − 1) + y + (x − 1)·y + y²/2.
        let expected = 1 + (x - 1) + y + (x - 1) * y + y.powi(2) / 2;
        for (px, py) in [(1.1, 0.2), (0.7, -0.3)] {
            let v = [(x, px), (y, py)];
            assert!((s.eval(&v).unwrap() - expected.eval(&v).unwrap()).abs() < 1e-12);
        }
    }

    #[test]
    fn errors() {
        let x = Expr::symbol("x");
        assert!(matches!(x.series(&[x], &[], 2), Err(CasError::Dimension { .. })));
        assert!(matches!(x.powi(-1).series(&[x], &[Expr::zero()], 2), Err(CasError::DivisionByZero { .. })));
    }
}
