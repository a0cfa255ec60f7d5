//! The cheap simplification the derivations need, and probabilistic identity tests.
//!
//! [`simplify`] brings an expression to a normal form of polynomials in `sin`/`cos`: expand,
//! rewrite `sin(a)^k` (k ≥ 2) as `sin(a)^(k mod 2)·(1 − cos(a)²)^(k div 2)`, expand again. For
//! polynomials in the sines and cosines of independent angles this is the remainder modulo the
//! Gröbner basis `{sin(aᵢ)² + cos(aᵢ)² − 1}`, hence unique: `cos²θ + sin²θ` becomes `1` and
//! rotation products collapse to the entries one writes by hand. It is skipped on large
//! expressions (where expansion could swell) and never returns something much larger than
//! its input (then the input is kept).
//!
//! Inside the recursive derivations [`simplify_small`] is used instead: it normalizes only
//! entries of a few dozen nodes (joint-level quantities, the frames of the first links).
//! Expanding larger entries, such as products of many rotations, would trade a shared
//! recursive DAG for an exponential number of monomials.

use poincare_cas::{Expr, Node};
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// Above this many DAG nodes an expression is left as it is.
const SIZE_LIMIT: usize = 400;

/// The limit of [`simplify_small`].
const SMALL_LIMIT: usize = 40;

/// Expressions whose expansion could reach this many monomials in some node are left as they
/// are: a small DAG (a product of many rotations) can stand for an exponential expansion.
const TERM_LIMIT: u64 = 400;

/// Trigonometric normal form of `e` (see the module docs); `e` itself when that is not cheap.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let t = Expr::symbol("t");
/// assert_eq!(poincare_multibody::simplify(t.sin().powi(2) + t.cos().powi(2)), Expr::one());
/// ```
pub fn simplify(e: Expr) -> Expr {
    simplify_below(e, SIZE_LIMIT)
}

/// [`simplify`] restricted to expressions of at most [`SMALL_LIMIT`] nodes, for the
/// intermediate quantities of the recursive derivations.
pub(crate) fn simplify_small(e: Expr) -> Expr {
    simplify_below(e, SMALL_LIMIT)
}

fn simplify_below(e: Expr, limit: usize) -> Expr {
    if matches!(e.node(), Node::Num(_) | Node::Sym(_) | Node::Const(_)) {
        return e;
    }
    let Some(size) = dag_size_at_most(e, limit) else {
        return e;
    };
    if !expansion_is_small(e) {
        return e;
    }
    let x = e.expand();
    let y = reduce_sin_squares(x);
    let r = if y == x { x } else { y.expand() };
    // Keep the normal form only when it is no larger: it is then both canonical and cheaper.
    if r.dag_size() > size { e } else { r }
}

/// The number of DAG nodes of `e` when it is at most `limit` (the walk stops early on large
/// shared DAGs, whose full size would cost as much as the derivation itself).
fn dag_size_at_most(e: Expr, limit: usize) -> Option<usize> {
    let mut seen = rustc_hash::FxHashSet::default();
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

/// Random points for the identity tests: every free symbol of `exprs` gets a value in
/// `[0.3, 1.3)` (away from the usual singular points 0 and ±π/2), fixed seed so that results
/// are reproducible.
pub(crate) fn random_points(exprs: &[Expr], count: usize) -> Vec<FxHashMap<Expr, f64>> {
    let syms = poincare_cas::free_symbols_all(exprs);
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x5eed_d1ce);
    (0..count).map(|_| syms.iter().map(|s| (*s, rng.random_range(0.3..1.3))).collect()).collect()
}

/// Whether `e` vanishes identically: the CAS's generic zero test (exact evaluation at random
/// points; see `Expr::is_zero_generic`).
pub(crate) fn is_identically_zero(e: Expr) -> bool {
    e.is_zero() || e.is_zero_generic()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pythagoras_and_rotation_products() {
        let t = Expr::symbol("t");
        assert_eq!(simplify(t.sin().powi(2) + t.cos().powi(2)), Expr::one());
        let (c, s) = (t.cos(), t.sin());
        // The (0,0) entry of Rz(t)ᵀ Rz(t).
        assert_eq!(simplify(c * c + s * s), Expr::one());
        assert_eq!(simplify(c * (c * 3) + 3 * s.powi(2) - 3), Expr::zero());
    }

    #[test]
    fn identity_test_tells_zero_from_nonzero() {
        let s = Expr::symbol("s");
        let n2 = s.powi(2) / (1 + s.powi(2)) + 1 / (1 + s.powi(2));
        assert!(is_identically_zero(n2 - 1));
        assert!(!is_identically_zero(n2 - 2));
    }
}
