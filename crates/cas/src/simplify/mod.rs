//! Simplification: rational ([`Expr::together`], [`Expr::cancel`]), trigonometric
//! ([`Expr::trigsimp`]) and their combination [`Expr::simplify`].
//!
//! Every pass preserves the value (up to removable singularities that cancellation removes) and
//! is bounded: expressions larger than 4000 DAG nodes, or whose expansion would exceed 2000
//! terms, are left as they are by the polynomial passes, so simplification of large model
//! expressions stays fast.

mod rational;
mod trig;
mod trig_normal;

use crate::expand::expand_limited;
use crate::store::{Expr, Node};
use rational::{TERM_LIMIT, cancel_parts, together_parts};

impl Expr {
    /// Simplifies: writes `tan(u)` as `sin(u)/cos(u)`, combines into one fraction, applies
    /// [`Expr::trigsimp`] to numerator and denominator, cancels common factors
    /// ([`Expr::cancel`]), and returns the smallest (by DAG size) of the result, its expansion
    /// and the input, so the result is never larger than the input. An expression that is
    /// identically zero as a polynomial in sines, cosines and other atoms (over a nonzero
    /// denominator) becomes the exact zero.
    ///
    /// Size guard: inputs above 4000 DAG nodes are returned unchanged, and a pass whose
    /// expansion would exceed 2000 terms is skipped.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (p, q) = (Expr::symbol("p"), Expr::symbol("q"));
    /// let e = q.sin().powi(2) * p.cos() + q.cos().powi(2) * p.cos() - p.cos();
    /// assert!(e.simplify().is_zero());
    /// let x = Expr::symbol("x");
    /// assert_eq!(((x.powi(2) - 1) / (x - 1)).simplify(), x + 1);
    /// ```
    pub fn simplify(self) -> Expr {
        if self.dag_size() > rational::DAG_LIMIT {
            return self;
        }
        let (n, d) = together_parts(tan_as_quotient(self));
        let (n, d) = (n.trigsimp(), d.trigsimp());
        if d.is_zero() {
            return self;
        }
        if n.is_zero() {
            return n;
        }
        let c = cancel_parts(n, d);
        let mut best = self;
        for cand in [Some(c), expand_limited(c, TERM_LIMIT)].into_iter().flatten() {
            if cand.dag_size() < best.dag_size() {
                best = cand;
            }
        }
        best
    }

    /// Length in bytes of the plain printed form, a size measure that counts repeated
    /// subexpressions each time they occur (unlike [`Expr::dag_size`]).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// assert_eq!((Expr::symbol("x") + 1).printed_size(), "x + 1".len());
    /// ```
    pub fn printed_size(self) -> usize {
        self.to_string().len()
    }
}

/// Rewrites `tan(u)` as `sin(u)/cos(u)` so that tangents take part in the trigonometric and
/// rational passes (the smaller form is kept in the end).
fn tan_as_quotient(e: Expr) -> Expr {
    let pairs: Vec<(Expr, Expr)> = Expr::postorder(&[e])
        .into_iter()
        .filter_map(|n| match n.node() {
            Node::Func(id, args) if id.name() == "tan" && args.len() == 1 => {
                Some((n, args[0].sin() / args[0].cos()))
            }
            _ => None,
        })
        .collect();
    e.subs(&pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_and_trig_together() {
        let (t, m, n) = (Expr::symbol("t"), Expr::symbol("m"), Expr::symbol("n"));
        assert_eq!(((t.sin() * m + t.sin() * n) / t.sin()).simplify(), m + n);
        let x = Expr::symbol("x");
        assert_eq!((x / x).simplify(), Expr::one());
        let e = (t.sin().powi(2) + t.cos().powi(2)) / (x + 1) - (x + 1).powi(-1);
        assert!(e.simplify().is_zero());
        assert!((t.tan() * t.cos() - t.sin()).simplify().is_zero());
        assert_eq!(t.tan().simplify(), t.tan());
    }

    #[test]
    fn simplify_never_grows() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let e = (x + y).powi(5) * x.sin();
        assert!(e.simplify().dag_size() <= e.dag_size());
    }
}
