//! Multivariate Taylor polynomials.
//!
//! With `h = x − a`, the Taylor polynomial of `f` to total order `n` is `Σₖ g⁽ᵏ⁾(0)/k!` for
//! `g(t) = f(a + t·h)`: the `k`-th derivative of `g` at `t = 0` is the homogeneous part of
//! degree `k` in `h`. Derivatives are taken with one shared [`Differentiator`] in `t`.

use rustc_hash::FxHashMap;

use crate::diff::Differentiator;
use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

/// The largest total order [`Expr::series`] and [`Expr::taylor_coefficients`] accept: the
/// work grows with the number of derivatives, and higher orders are not a meaningful request
/// for the symbolic polynomial.
pub const MAX_SERIES_ORDER: usize = 100;

fn check_order(order: usize) -> Result<(), CasError> {
    if order > MAX_SERIES_ORDER {
        return Err(CasError::TooLarge {
            op: "series",
            detail: format!("order {order} is above the limit of {MAX_SERIES_ORDER}"),
        });
    }
    Ok(())
}

fn print_point(vars: &[Expr], point: &[Expr]) -> String {
    vars.iter().zip(point).map(|(x, a)| format!("{x} = {a}")).collect::<Vec<_>>().join(", ")
}

/// Whether `b^e` is smooth at numeric `b`, `e`: nonnegative integer powers everywhere, other
/// integer powers away from 0, other exponents for positive bases.
fn power_smooth(b: f64, e: f64) -> bool {
    if e.fract() == 0.0 && e >= 0.0 {
        true
    } else if e.fract() == 0.0 {
        b != 0.0
    } else {
        b > 0.0
    }
}

/// Refuses expansion points where `e` is not smooth: a point coordinate that is not finite, or
/// a function or power of the variables whose numeric arguments there are outside its smooth
/// domain (`abs` at 0, `tan` at π/2, `atan2` at the origin, `1/x` or `sqrt(x)` at 0). Point
/// coordinates that are not numbers (`x = a`) leave the subexpressions that use them unchecked.
fn check_smooth(e: Expr, vars: &[Expr], point: &[Expr]) -> Result<(), CasError> {
    let at = || print_point(vars, point);
    let mut value: FxHashMap<Expr, Option<f64>> = FxHashMap::default();
    let mut depends: FxHashMap<Expr, bool> = FxHashMap::default();
    for (x, a) in vars.iter().zip(point) {
        let v = if a.free_symbols().is_empty() { a.eval(&[]).ok() } else { None };
        if v.is_some_and(|v| !v.is_finite()) {
            return Err(CasError::NotSmooth {
                op: "series",
                what: format!("`{x}` is not finite"),
                point: at(),
            });
        }
        value.insert(*x, v);
        depends.insert(*x, true);
    }
    for n in Expr::postorder(&[e]) {
        if value.contains_key(&n) {
            continue;
        }
        let mut kids = Vec::new();
        n.node().for_each_child(|c| kids.push(c));
        let dep = kids.iter().any(|c| depends[c]);
        let args: Option<Vec<f64>> = kids.iter().map(|c| value[c]).collect();
        let smooth = match (n.node(), &args) {
            _ if !dep => true,
            (Node::Func(id, _), Some(a)) => id.get().is_smooth_at(a),
            (Node::Pow(..), Some(a)) => power_smooth(a[0], a[1]),
            _ => true,
        };
        if !smooth {
            return Err(CasError::NotSmooth {
                op: "series",
                what: format!("`{n}` is not smooth"),
                point: at(),
            });
        }
        // The node's value from its children's, rebuilt on numbers (symbols have none).
        let v = match (n.node(), args) {
            (Node::Sym(_), _) | (_, None) => None,
            _ => n.map_children(|c| value[&c].map_or(c, Expr::float)).ok().and_then(|m| m.eval(&[]).ok()),
        };
        value.insert(n, v);
        depends.insert(n, dep);
    }
    Ok(())
}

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
    /// [`CasError::NotSmooth`] when the expression is not smooth at the point (or the point is
    /// not finite); [`CasError::TooLarge`] above [`MAX_SERIES_ORDER`];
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
    /// As [`Expr::series`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// let c = (x.powi(3)).taylor_coefficients(x, Expr::one(), 3).unwrap();
    /// assert_eq!(c, vec![Expr::int(1), Expr::int(3), Expr::int(3), Expr::int(1)]);
    /// ```
    pub fn taylor_coefficients(self, x: Expr, a: Expr, order: usize) -> Result<Vec<Expr>, CasError> {
        check_order(order)?;
        check_smooth(self, &[x], &[a])?;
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
        check_order(order)?;
        check_smooth(self, vars, point)?;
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
        assert!(matches!(x.powi(-1).series(&[x], &[Expr::zero()], 2), Err(CasError::NotSmooth { .. })));
    }
}
