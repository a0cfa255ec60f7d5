//! The size-limited trigonometric normal form [`Expr::trig_normal`]: expand, rewrite
//! `sin(a)^k` (k ≥ 2) as `sin(a)^(k mod 2)·(1 − cos(a)²)^(k div 2)`, expand again.
//!
//! For polynomials in the sines and cosines of independent angles this is the remainder
//! modulo the Gröbner basis `{sin(aᵢ)² + cos(aᵢ)² − 1}`, hence unique: `cos²θ + sin²θ` becomes
//! `1` and rotation products collapse to the entries one writes by hand. Unlike
//! [`Expr::trigsimp`] it neither contracts angle sums nor compares candidates, so it is cheap
//! enough to run on every intermediate of a multibody derivation; it is bounded so that it
//! cannot swell: expressions of more than `limit` DAG nodes, or whose expansion could reach
//! 400 monomials in some node, are returned unchanged, and a normal form larger (in DAG
//! nodes) than the input is discarded.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::store::{Expr, Node};

/// Expressions whose expansion could reach this many monomials in some node are left as they
/// are: a small DAG (a product of many rotations) can stand for an exponential expansion.
const TERM_LIMIT: u64 = 400;

impl Expr {
    /// The trigonometric normal form of `self` (see the module documentation), or `self` when
    /// it has more than `limit` DAG nodes, when its expansion could swell, or when the normal
    /// form is larger.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let t = Expr::symbol("t");
    /// let (c, s) = (t.cos(), t.sin());
    /// assert_eq!((c * c + s * s).trig_normal(400), Expr::one());
    /// assert_eq!((3 * c * c + 3 * s.powi(2) - 3).trig_normal(400), Expr::zero());
    /// // Above the limit the input comes back unchanged.
    /// assert_eq!((c * c + s * s).trig_normal(2), c * c + s * s);
    /// ```
    pub fn trig_normal(self, limit: usize) -> Expr {
        if matches!(self.node(), Node::Num(_) | Node::Sym(_) | Node::Const(_)) {
            return self;
        }
        let Some(size) = dag_size_at_most(self, limit) else {
            return self;
        };
        if !expansion_is_small(self) {
            return self;
        }
        let x = self.expand();
        let y = reduce_sin_squares(x);
        let r = if y == x { x } else { y.expand() };
        if r.dag_size() > size { self } else { r }
    }
}

/// The number of DAG nodes of `e` when it is at most `limit` (the walk stops early on large
/// shared DAGs, whose full size would cost as much as the derivation itself).
fn dag_size_at_most(e: Expr, limit: usize) -> Option<usize> {
    let mut seen = FxHashSet::default();
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        if seen.insert(x) {
            if seen.len() > limit {
                return None;
            }
            x.node().for_each_child(|c| {
                if !seen.contains(&c) {
                    stack.push(c);
                }
            });
        }
    }
    Some(seen.len())
}

/// Whether no node of `e` expands to more than [`TERM_LIMIT`] monomials (an upper bound:
/// sums add, products multiply, positive integer powers of sums raise).
fn expansion_is_small(e: Expr) -> bool {
    let mut terms: FxHashMap<Expr, u64> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let t = |c: &Expr| terms.get(c).copied().unwrap_or(1);
        let count = match n.node() {
            Node::Add(c, ts) => {
                ts.iter().fold(u64::from(!c.is_zero()), |acc, (_, x)| acc.saturating_add(t(x)))
            }
            Node::Mul(_, fs) => fs.iter().fold(1u64, |acc, f| acc.saturating_mul(t(f))),
            Node::Pow(b, k) => match k.as_number().and_then(|k| k.as_i64()) {
                Some(k) if k > 1 => t(b).saturating_pow(u32::try_from(k).unwrap_or(u32::MAX)),
                _ => 1,
            },
            _ => 1,
        };
        if count > TERM_LIMIT {
            return false;
        }
        terms.insert(n, count);
    }
    true
}

/// Rewrites every `sin(a)^k`, `k ≥ 2`, through `sin² = 1 − cos²`.
fn reduce_sin_squares(e: Expr) -> Expr {
    let mut memo: FxHashMap<Expr, Expr> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let rebuilt = n.map_children(|c| memo.get(&c).copied().unwrap_or(c)).unwrap_or(n);
        let out = match rebuilt.node() {
            Node::Pow(b, k) => match (sin_arg(*b), k.as_number().and_then(|k| k.as_i64())) {
                (Some(a), Some(k)) if k >= 2 => {
                    (1 - a.cos().powi(2)).powi(k / 2) * if k % 2 == 1 { *b } else { Expr::one() }
                }
                _ => rebuilt,
            },
            _ => rebuilt,
        };
        memo.insert(n, out);
    }
    memo.get(&e).copied().unwrap_or(e)
}

fn sin_arg(e: Expr) -> Option<Expr> {
    match e.node() {
        Node::Func(id, args) if id.name() == "sin" && args.len() == 1 => Some(args[0]),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_powers_keep_one_sine_and_large_expansions_are_left_alone() {
        let t = Expr::symbol("t");
        let e = t.sin().powi(3) + t.sin() * t.cos().powi(2);
        assert_eq!(e.trig_normal(400), t.sin());
        // (sum of 10 terms)^3 could expand to 1000 monomials: left as it is.
        let xs = Expr::symbols("x", 10);
        let big = Expr::add_all(xs.iter().map(|x| x.sin())).powi(3);
        assert_eq!(big.trig_normal(10_000), big);
    }
}
