//! Trigonometric simplification of polynomials in `sin` and `cos`.
//!
//! On the expanded form, `sin(u)^(2k)` is rewritten as `(1 − cos(u)²)^k` (or the other way
//! round) and re-expanded. For each argument `u` where both `sin(u)` and `cos(u)` occur this
//! gives the normal form with degree at most one in `sin(u)`, which is zero exactly when the
//! polynomial is identically zero (for algebraically independent arguments). Then pairs of
//! terms `R·sin(a)·cos(b) ± R·cos(a)·sin(b)` and `R·cos(a)·cos(b) ∓ R·sin(a)·sin(b)` are
//! contracted to `R·sin(a ± b)` and `R·cos(a ± b)`. The smallest of the original and the
//! candidates (by DAG size) is returned.

use rustc_hash::FxHashMap;

use super::rational::{DAG_LIMIT, TERM_LIMIT};
use crate::expand::{Atoms, Mono, Poly, expand_limited, mono_mul};
use crate::number::Number;
use crate::store::{Expr, Node};

impl Expr {
    /// Trigonometric simplification: `sin(u)² + cos(u)² → 1` (also with cofactors and inside
    /// larger sums and function arguments) and angle-sum contraction
    /// `sin(a)cos(b) + cos(a)sin(b) → sin(a + b)`. Expressions above an internal size limit
    /// (4000 DAG nodes or 2000 expanded terms) are returned unchanged.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (t, a, b) = (Expr::symbol("t"), Expr::symbol("a"), Expr::symbol("b"));
    /// let e = a * t.sin().powi(2) + a * t.cos().powi(2) + b;
    /// assert_eq!(e.trigsimp(), a + b);
    /// ```
    pub fn trigsimp(self) -> Expr {
        if self.dag_size() > DAG_LIMIT {
            return self;
        }
        let inner = simplify_arguments(self);
        let best = reduce(inner);
        if best.dag_size() < self.dag_size() { best } else { self }
    }
}

/// Applies [`reduce`] to every function argument, bottom-up.
fn simplify_arguments(e: Expr) -> Expr {
    let mut memo: FxHashMap<Expr, Expr> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let m = |c: Expr| memo.get(&c).copied().unwrap_or(c);
        let new = match n.node() {
            Node::Num(_) | Node::Const(_) | Node::Sym(_) => n,
            Node::Func(..) | Node::Undef(..) | Node::Deriv(..) => {
                n.map_children(|c| reduce(m(c))).unwrap_or(n)
            }
            _ => n.map_children(m).unwrap_or(n),
        };
        memo.insert(n, new);
    }
    memo.get(&e).copied().unwrap_or(e)
}

/// Which squares are rewritten.
#[derive(Clone, Copy)]
enum Square {
    /// `sin² → 1 − cos²`.
    Sin,
    /// `cos² → 1 − sin²`.
    Cos,
}

/// The smallest of `e` and its reduced, contracted forms.
fn reduce(e: Expr) -> Expr {
    let Some(ex) = expand_limited(e, TERM_LIMIT) else { return e };
    let mut atoms = Atoms::default();
    let p = Poly::from_expr(ex, &mut atoms);
    let pairs = trig_pairs(&p, &atoms);
    let mut best = e;
    let mut consider = |c: Expr| {
        if c.dag_size() < best.dag_size() {
            best = c;
        }
    };
    consider(contract(p.clone(), &mut atoms));
    if !pairs.is_empty() {
        for which in [Square::Sin, Square::Cos] {
            if let Some(r) = rewrite_squares(&p, &pairs, which) {
                consider(contract(r, &mut atoms));
            }
        }
    }
    best
}

/// `(sin(u) index, cos(u) index)` for every `u` whose sine and cosine both occur.
fn trig_pairs(p: &Poly, atoms: &Atoms) -> Vec<(u32, u32)> {
    let mut sin: FxHashMap<Expr, u32> = FxHashMap::default();
    let mut cos: FxHashMap<Expr, u32> = FxHashMap::default();
    let mut seen: Vec<u32> = p.terms.keys().flat_map(|m| m.iter().map(|(a, _)| *a)).collect();
    seen.sort_unstable();
    seen.dedup();
    for a in seen {
        if let Some((name, u)) = trig_call(atoms.get(a)) {
            if name == "sin" {
                sin.insert(u, a);
            } else {
                cos.insert(u, a);
            }
        }
    }
    let mut out: Vec<(u32, u32)> = sin.iter().filter_map(|(u, s)| cos.get(u).map(|c| (*s, *c))).collect();
    out.sort_unstable();
    out
}

/// `("sin" | "cos", argument)` for a sine or cosine call.
fn trig_call(e: Expr) -> Option<(&'static str, Expr)> {
    match e.node() {
        Node::Func(id, args) if args.len() == 1 && matches!(id.name(), "sin" | "cos") => {
            Some((id.name(), args[0]))
        }
        _ => None,
    }
}

fn exponent(m: &[(u32, i64)], a: u32) -> i64 {
    m.iter().find(|(b, _)| *b == a).map_or(0, |(_, e)| *e)
}

/// Rewrites even powers of one of each `(sin, cos)` pair; `None` past the term limit.
fn rewrite_squares(p: &Poly, pairs: &[(u32, u32)], which: Square) -> Option<Poly> {
    let mut cur = p.clone();
    for &(s, c) in pairs {
        let (from, to) = match which {
            Square::Sin => (s, c),
            Square::Cos => (c, s),
        };
        let mut next = Poly::default();
        for (m, k) in &cur.terms {
            let e = exponent(m, from);
            if e < 2 {
                next.add_scaled(
                    &Poly { terms: [(m.clone(), k.clone())].into_iter().collect() },
                    &Number::ONE,
                );
                continue;
            }
            // from^e = from^(e mod 2) · (1 − to²)^(e div 2).
            let (half, rest) = (e / 2, e % 2);
            let base: Mono = mono_mul(m, &[(from, rest - e)]);
            let mut binom = Number::ONE;
            for i in 0..=half {
                let sign = if i % 2 == 0 { Number::ONE } else { Number::MINUS_ONE };
                let term = mono_mul(&base, &[(to, 2 * i)]);
                let coef = k.mul(&binom).mul(&sign);
                next.add_scaled(&Poly { terms: [(term, coef)].into_iter().collect() }, &Number::ONE);
                // binom(half, i + 1) from binom(half, i).
                binom = binom.mul(&Number::int(half - i)).div(&Number::int(i + 1)).unwrap_or(Number::ONE);
            }
            if next.terms.len() > TERM_LIMIT {
                return None;
            }
        }
        cur = next;
    }
    Some(cur)
}

/// Angle-sum contraction of term pairs; returns the resulting expression.
fn contract(mut p: Poly, atoms: &mut Atoms) -> Expr {
    let mut keys: Vec<Mono> = p.terms.keys().cloned().collect();
    keys.sort_unstable();
    for m in keys {
        let Some(k) = p.terms.get(&m).cloned() else { continue };
        let trig: Vec<(u32, &'static str, Expr)> = m
            .iter()
            .filter(|(_, e)| *e > 0)
            .filter_map(|(a, _)| trig_call(atoms.get(*a)).map(|(n, u)| (*a, n, u)))
            .collect();
        'search: for (i, &(a1, n1, u1)) in trig.iter().enumerate() {
            for &(a2, n2, u2) in trig.iter().skip(i + 1) {
                if u1 == u2 {
                    continue;
                }
                // The partner swaps sin and cos on both arguments.
                let (Some(p1), Some(p2)) = (partner(atoms, n1, u1), partner(atoms, n2, u2)) else { continue };
                let rest = mono_mul(&m, &[(a1, -1), (a2, -1)]);
                let other = mono_mul(&rest, &[(p1.min(p2), 1), (p1.max(p2), 1)]);
                let Some(k2) = p.terms.get(&other).cloned() else { continue };
                let same = k2 == k;
                if !same && k2 != k.neg() {
                    continue;
                }
                let (sum, diff) = (u1 + u2, u1 - u2);
                let arg = if same { sum } else { diff };
                let (atom, cf) = match (n1, n2) {
                    // R·(sin(a)cos(b) ± cos(a)sin(b)) = R·sin(a ± b), R being the first coefficient.
                    ("sin", "cos") => (arg.sin(), k.clone()),
                    ("cos", "sin") => (arg.sin(), k2.clone()),
                    // R·(cos(a)cos(b) ∓ sin(a)sin(b)) = R·cos(a ± b), R the cos·cos coefficient.
                    ("cos", "cos") => ((if same { diff } else { sum }).cos(), k.clone()),
                    ("sin", "sin") => ((if same { diff } else { sum }).cos(), k2.clone()),
                    _ => continue,
                };
                p.terms.remove(&m);
                p.terms.remove(&other);
                let t = mono_mul(&rest, &[(atoms.id(atom), 1)]);
                p.add_scaled(&Poly { terms: [(t, cf)].into_iter().collect() }, &Number::ONE);
                break 'search;
            }
        }
    }
    p.to_expr(atoms)
}

/// The index of `cos(u)` for `sin`, of `sin(u)` for `cos`, if that atom is known.
fn partner(atoms: &Atoms, name: &str, u: Expr) -> Option<u32> {
    let e = if name == "sin" { u.cos() } else { u.sin() };
    atoms.lookup(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pythagoras_with_cofactors_is_zero() {
        let (p, q) = (Expr::symbol("p"), Expr::symbol("q"));
        let e = q.sin().powi(2) * p.cos() + q.cos().powi(2) * p.cos() - p.cos();
        assert_eq!(e.trigsimp(), Expr::zero());
        let f = q.sin().powi(4) - q.cos().powi(4) - q.sin().powi(2) + q.cos().powi(2);
        assert_eq!(f.trigsimp(), Expr::zero());
    }

    #[test]
    fn angle_sums_contract() {
        let (a, b, r) = (Expr::symbol("a"), Expr::symbol("b"), Expr::symbol("r"));
        assert_eq!((a.sin() * b.cos() + a.cos() * b.sin()).trigsimp(), (a + b).sin());
        assert_eq!((a.sin() * b.cos() - a.cos() * b.sin()).trigsimp(), (a - b).sin());
        assert_eq!((a.cos() * b.cos() - a.sin() * b.sin()).trigsimp(), (a + b).cos());
        assert_eq!((r * a.cos() * b.cos() + r * a.sin() * b.sin()).trigsimp(), r * (a - b).cos());
    }
}
