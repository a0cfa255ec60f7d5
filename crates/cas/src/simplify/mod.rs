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

    /// [`Expr::simplify`] over a shared DAG: every node used more than once (an intermediate of
    /// the printed document) and every root is simplified once, bottom up, after its children,
    /// so that an intermediate that simplifies to a small form (`cos(δ)`) is replaced wherever
    /// it is used and the roots are simplified over the smaller forms. Each simplification keeps
    /// the size guard of [`Expr::simplify`]; a simplified form, which shares nothing with the
    /// rest of the DAG, replaces a node only when it has at most 8 nodes or half the node's
    /// size, so that the whole does not grow by losing what was shared, and only when it has
    /// the node's values at three points. Nodes of more than 200 DAG nodes are only rebuilt.
    /// Should the result still have more DAG nodes than the input, the input is returned.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let [d, s, m, x] = ["d", "s", "m", "x"].map(Expr::symbol);
    /// // The steering vehicle's intermediate that is cos(d), used by two roots.
    /// let q = Expr::one() / (s.powi(2) + 1);
    /// let b = -q + q * d.cos() - s.powi(2) * q + s.powi(2) * q * d.cos() + 1;
    /// assert_eq!(Expr::simplify_shared(&[m * b, x * b]), vec![m * d.cos(), x * d.cos()]);
    /// ```
    pub fn simplify_shared(roots: &[Expr]) -> Vec<Expr> {
        /// A simplified form of at most this many DAG nodes is always taken.
        const SMALL_FORM: usize = 8;
        /// Nodes larger than this are left as they are (rebuilt over simplified children): the
        /// passes cost more than linear time in a node's size, and a large robot has thousands
        /// of shared nodes.
        const NODE_LIMIT: usize = 200;
        let order = Expr::postorder(roots);
        let mut uses: rustc_hash::FxHashMap<Expr, u32> = rustc_hash::FxHashMap::default();
        for &e in &order {
            e.node().for_each_child(|c| *uses.entry(c).or_default() += 1);
        }
        for &r in roots {
            *uses.entry(r).or_default() += 2;
        }
        let mut done: rustc_hash::FxHashMap<Expr, Expr> = rustc_hash::FxHashMap::default();
        for &e in &order {
            // A rebuild that would divide by an exact zero keeps the node as it is.
            let rebuilt = e.map_children(|c| done.get(&c).copied().unwrap_or(c)).unwrap_or(e);
            let compound = !matches!(e.node(), Node::Num(_) | Node::Const(_) | Node::Sym(_));
            let mut out = rebuilt;
            if compound && uses.get(&e).copied().unwrap_or(0) > 1 && rebuilt.dag_size() <= NODE_LIMIT {
                // A simplified form shares nothing with the rest of the DAG, so it is taken only
                // when it is small or at most half the size: a slightly smaller expansion of a
                // node whose parts are shared would make the whole larger.
                let (before, s) = (rebuilt.dag_size(), rebuilt.simplify());
                let after = s.dag_size();
                if (after <= SMALL_FORM || 2 * after <= before) && same_values(rebuilt, s) {
                    out = s;
                }
            }
            done.insert(e, out);
        }
        let out: Vec<Expr> = roots.iter().map(|r| done[r]).collect();
        // Forms that share less can still add up to more nodes: then nothing is gained.
        if Expr::postorder(&out).len() > order.len() { roots.to_vec() } else { out }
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

/// Whether `a` and `b` agree at three points of their symbols (values in [0.3, 1.7], the same
/// for every call): a guard of [`Expr::simplify_shared`] against a rewrite that changes the
/// value (the rational passes are not exact with square roots of sums, such as the steering
/// vehicle's `sqrt(s^2 + 1)`). An expression that does not evaluate (an undefined function)
/// counts as changed.
fn same_values(a: Expr, b: Expr) -> bool {
    let symbols = a.free_symbols();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..3).all(|_| {
        let at: Vec<(Expr, f64)> = symbols
            .iter()
            .map(|s| {
                seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                (*s, 0.3 + 1.4 * ((seed >> 11) as f64 / (1u64 << 53) as f64))
            })
            .collect();
        match (a.eval(&at), b.eval(&at)) {
            (Ok(x), Ok(y)) => x.is_finite() && (x - y).abs() <= 1e-9 * x.abs().max(1.0),
            _ => false,
        }
    })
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
