//! Rational simplification: one fraction `num/den` ([`Expr::together`]) and removal of common
//! factors of numerator and denominator ([`Expr::cancel`]).
//!
//! Cancellation works on the expanded numerator and denominator as polynomials over atoms
//! (symbols, function calls such as `sin(t)`, fractional powers): it removes the common
//! monomial factor, then every sum that occurs as a factor of the unexpanded numerator or
//! denominator and divides both exactly (exact multivariate division in lexicographic order),
//! then, when numerator and denominator are polynomials in one and the same atom, their GCD
//! (Euclid over the rationals), and finally normalizes the leading coefficient of the
//! denominator to one. There is no multivariate GCD, so a common factor of several atoms that
//! appears in neither unexpanded form is kept.

use rustc_hash::FxHashMap;

use crate::expand::{Atoms, Mono, Poly, expand_limited, mono_mul};
use crate::number::Number;
use crate::store::{Expr, Node};

/// Sums larger than this (in terms) are not expanded by [`Expr::cancel`].
pub(crate) const TERM_LIMIT: usize = 2000;

/// Expressions larger than this (in DAG nodes) are left alone by the polynomial passes.
pub(crate) const DAG_LIMIT: usize = 4000;

impl Expr {
    /// Combines the expression into one fraction `num/den` over a common denominator (the
    /// least common multiple of the denominators' factors), without expanding.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert_eq!((x.powi(-1) + y.powi(-1)).together(), (x + y) / (x * y));
    /// ```
    pub fn together(self) -> Expr {
        let (n, d) = together_parts(self);
        n / d
    }

    /// Cancels common factors of numerator and denominator: `(x² − 1)/(x − 1) → x + 1`,
    /// `(a·b + a·c)/(a·d) → (b + c)/d`. Inexact coefficients and very large expressions are only
    /// combined with [`Expr::together`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// assert_eq!(((x.powi(2) - 1) / (x - 1)).cancel(), x + 1);
    /// ```
    pub fn cancel(self) -> Expr {
        let (n, d) = together_parts(self);
        cancel_parts(n, d)
    }
}

/// `num/den` with the common factors removed.
pub(crate) fn cancel_parts(n: Expr, d: Expr) -> Expr {
    cancel_polys(n, d).unwrap_or_else(|| n / d)
}

fn cancel_polys(n: Expr, d: Expr) -> Option<Expr> {
    if d.is_one() || n.is_zero() {
        return Some(n);
    }
    if n.dag_size() + d.dag_size() > DAG_LIMIT {
        return None;
    }
    let mut atoms = Atoms::default();
    let mut num = Poly::from_expr(expand_limited(n, TERM_LIMIT)?, &mut atoms);
    let mut den = Poly::from_expr(expand_limited(d, TERM_LIMIT)?, &mut atoms);
    let nonneg = |p: &Poly| p.terms.keys().all(|m| m.iter().all(|(_, e)| *e > 0));
    if !num.is_exact() || !den.is_exact() || !nonneg(&num) || !nonneg(&den) || den.is_zero() {
        return None;
    }
    let g = monomial_gcd(&num, &den);
    if !g.is_empty() {
        num = divide_by_monomial(&num, &g);
        den = divide_by_monomial(&den, &g);
    }
    let mut candidates = Vec::new();
    sum_factors(n, &mut candidates);
    sum_factors(d, &mut candidates);
    for c in candidates {
        let Some(c) = expand_limited(c, TERM_LIMIT) else { continue };
        let cp = Poly::from_expr(c, &mut atoms);
        if cp.terms.len() < 2 {
            continue;
        }
        // A factor can occur with a multiplicity; stop at the first inexact division.
        for _ in 0..MAX_MULTIPLICITY {
            if den.terms.len() < cp.terms.len() || num.terms.len() < cp.terms.len() {
                break;
            }
            match (divide(&den, &cp), divide(&num, &cp)) {
                (Some(qd), Some(qn)) => {
                    den = qd;
                    num = qn;
                }
                _ => break,
            }
        }
    }
    if let Some(g) = univariate_gcd(&num, &den)
        && let (Some(qn), Some(qd)) = (divide(&num, &g), divide(&den, &g))
    {
        num = qn;
        den = qd;
    }
    let lead = leading(&den).map(|(_, k)| k.clone())?;
    let inv = lead.recip()?;
    let scale = |p: &Poly| {
        let mut out = Poly::default();
        out.add_scaled(p, &inv);
        out
    };
    let (num, den) = (scale(&num), scale(&den));
    Some(num.to_expr(&atoms) / den.to_expr(&atoms))
}

/// Degrees above this are not given to the univariate Euclidean algorithm.
const MAX_UNIVARIATE_DEGREE: usize = 200;

/// The monic GCD of two polynomials in the same single atom (Euclid over the rationals), when
/// it has positive degree; `None` otherwise or for several atoms.
fn univariate_gcd(a: &Poly, b: &Poly) -> Option<Poly> {
    let mut atom = None;
    for m in a.terms.keys().chain(b.terms.keys()) {
        match m.as_slice() {
            [] => {}
            [(x, _)] if atom.is_none_or(|y| y == *x) => atom = Some(*x),
            _ => return None,
        }
    }
    let atom = atom?;
    let dense = |p: &Poly| -> Option<Vec<Number>> {
        let deg = p.terms.keys().map(|m| m.first().map_or(0, |(_, e)| *e)).max()?;
        let deg = usize::try_from(deg).ok().filter(|d| *d <= MAX_UNIVARIATE_DEGREE)?;
        let mut v = vec![Number::ZERO; deg + 1];
        for (m, k) in &p.terms {
            let e = m.first().map_or(0, |(_, e)| *e) as usize;
            v[e] = k.clone();
        }
        Some(v)
    };
    let (mut x, mut y) = (dense(a)?, dense(b)?);
    while !y.is_empty() {
        let r = dense_rem(&x, &y)?;
        x = y;
        y = r;
    }
    if x.len() < 2 {
        return None;
    }
    let lead = x.last()?.recip()?;
    let mut g = Poly::default();
    for (e, k) in x.iter().enumerate() {
        if !k.is_zero() {
            let m = if e == 0 { Vec::new() } else { vec![(atom, e as i64)] };
            g.terms.insert(m, k.mul(&lead));
        }
    }
    Some(g)
}

/// The remainder of dense polynomials (coefficient of `x^i` at index `i`, no trailing zeros).
fn dense_rem(a: &[Number], b: &[Number]) -> Option<Vec<Number>> {
    let mut r = a.to_vec();
    let lb = b.last()?;
    while r.len() >= b.len() {
        let Some(lr) = r.last() else { break };
        let q = lr.div(lb)?;
        let shift = r.len() - b.len();
        for (i, bk) in b.iter().enumerate() {
            r[shift + i] = r[shift + i].sub(&q.mul(bk));
        }
        r.pop();
        while r.last().is_some_and(Number::is_zero) {
            r.pop();
        }
    }
    Some(r)
}

/// How many times one factor is tried.
const MAX_MULTIPLICITY: usize = 16;

/// Sums occurring as factor bases (with integer exponents) of `e`, and `e` itself if a sum.
fn sum_factors(e: Expr, out: &mut Vec<Expr>) {
    let mut push = |f: Expr| {
        let (b, p) = f.as_base_exp();
        if matches!(b.node(), Node::Add(..))
            && p.as_number().is_some_and(Number::is_integer)
            && !out.contains(&b)
        {
            out.push(b);
        }
    };
    match e.node() {
        Node::Mul(_, fs) => fs.iter().for_each(|f| push(*f)),
        _ => push(e),
    }
}

/// The largest monomial dividing every term of both polynomials.
fn monomial_gcd(a: &Poly, b: &Poly) -> Mono {
    let mut it = a.terms.keys().chain(b.terms.keys());
    let Some(first) = it.next() else { return Vec::new() };
    let mut g: FxHashMap<u32, i64> = first.iter().copied().collect();
    for m in it {
        let here: FxHashMap<u32, i64> = m.iter().copied().collect();
        g.retain(|a, e| match here.get(a) {
            Some(k) => {
                *e = (*e).min(*k);
                true
            }
            None => false,
        });
        if g.is_empty() {
            break;
        }
    }
    let mut g: Mono = g.into_iter().collect();
    g.sort_unstable();
    g
}

fn divide_by_monomial(p: &Poly, g: &[(u32, i64)]) -> Poly {
    let inv: Mono = g.iter().map(|(a, e)| (*a, -e)).collect();
    Poly { terms: p.terms.iter().map(|(m, k)| (mono_mul(m, &inv), k.clone())).collect() }
}

/// Lexicographic order of monomials, the smallest atom index deciding first.
fn lex_cmp(a: &[(u32, i64)], b: &[(u32, i64)]) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    let (mut i, mut j) = (0, 0);
    loop {
        match (a.get(i), b.get(j)) {
            (None, None) => return Ordering::Equal,
            (Some(x), None) => return x.1.cmp(&0),
            (None, Some(y)) => return 0.cmp(&y.1),
            (Some(x), Some(y)) => match x.0.cmp(&y.0) {
                Ordering::Less => return x.1.cmp(&0),
                Ordering::Greater => return 0.cmp(&y.1),
                Ordering::Equal => {
                    if x.1 != y.1 {
                        return x.1.cmp(&y.1);
                    }
                    i += 1;
                    j += 1;
                }
            },
        }
    }
}

fn leading(p: &Poly) -> Option<(&Mono, &Number)> {
    p.terms.iter().max_by(|a, b| lex_cmp(a.0, b.0))
}

/// `m / d` when it is a monomial with nonnegative exponents.
fn mono_div(m: &[(u32, i64)], d: &[(u32, i64)]) -> Option<Mono> {
    let inv: Mono = d.iter().map(|(a, e)| (*a, -e)).collect();
    let q = mono_mul(m, &inv);
    q.iter().all(|(_, e)| *e > 0).then_some(q)
}

/// The exact quotient `a / b` of polynomials with exact coefficients, or `None` when `b` does
/// not divide `a`.
pub(crate) fn divide(a: &Poly, b: &Poly) -> Option<Poly> {
    let (lm, lk) = leading(b)?;
    let (lm, lk) = (lm.clone(), lk.clone());
    let mut r = a.clone();
    let mut q = Poly::default();
    // Each step removes the leading term of the remainder, which strictly decreases.
    let max_steps = a.terms.len().saturating_mul(4).max(64) + TERM_LIMIT;
    for _ in 0..max_steps {
        let Some((rm, rk)) = leading(&r) else { return Some(q) };
        let m = mono_div(rm, &lm)?;
        let k = rk.div(&lk)?;
        let shifted = Poly { terms: b.terms.iter().map(|(bm, bk)| (mono_mul(bm, &m), bk.clone())).collect() };
        r.add_scaled(&shifted, &k.neg());
        q.terms.insert(m, k);
        if r.terms.len() > TERM_LIMIT.saturating_mul(4) {
            return None;
        }
    }
    None
}

/// Numerator and denominator of `e`, memoized over the DAG. Numbers stay in the numerator.
pub(crate) fn together_parts(e: Expr) -> (Expr, Expr) {
    let mut memo: FxHashMap<Expr, (Expr, Expr)> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let r = together_node(n, &memo);
        memo.insert(n, r);
    }
    memo.get(&e).copied().unwrap_or((e, Expr::one()))
}

/// Splits a denominator into its numeric coefficient and its `(base, integer exponent)` factors.
fn den_factors(d: Expr) -> (Number, Vec<(Expr, i64)>) {
    let (c, rest) = d.as_coeff_term();
    let one = |f: Expr| {
        let (b, p) = f.as_base_exp();
        match p.as_number().and_then(Number::as_i64) {
            Some(k) => (b, k),
            None => (f, 1),
        }
    };
    let fs = match rest.node() {
        Node::Num(_) => Vec::new(),
        Node::Mul(_, fs) => fs.iter().map(|f| one(*f)).collect(),
        _ => vec![one(rest)],
    };
    (c, fs)
}

fn together_node(n: Expr, memo: &FxHashMap<Expr, (Expr, Expr)>) -> (Expr, Expr) {
    let get = |c: Expr| memo.get(&c).copied().unwrap_or((c, Expr::one()));
    let whole = |c: Expr| {
        let (a, b) = get(c);
        a / b
    };
    match n.node() {
        Node::Num(_) | Node::Const(_) | Node::Sym(_) => (n, Expr::one()),
        Node::Add(c, terms) => {
            let mut fracs: Vec<(Expr, Vec<(Expr, i64)>)> = vec![(Expr::num(c.clone()), Vec::new())];
            for (k, t) in terms.iter() {
                let (tn, td) = get(*t);
                let (dc, dfs) = den_factors(td);
                let scale = k.div(&dc).unwrap_or(Number::Float(f64::NAN));
                fracs.push((tn.scale(&scale), dfs));
            }
            if fracs.iter().all(|(_, d)| d.is_empty()) {
                return (Expr::add_all(fracs.into_iter().map(|(t, _)| t)), Expr::one());
            }
            // Least common multiple of the denominators, factor by factor.
            let mut lcm: Vec<(Expr, i64)> = Vec::new();
            for (_, dfs) in &fracs {
                for (b, k) in dfs {
                    match lcm.iter_mut().find(|(b0, _)| b0 == b) {
                        Some((_, k0)) => *k0 = (*k0).max(*k),
                        None => lcm.push((*b, *k)),
                    }
                }
            }
            let num = Expr::add_all(fracs.iter().map(|(t, dfs)| {
                let missing = lcm.iter().map(|(b, k)| {
                    let have = dfs.iter().find(|(b0, _)| b0 == b).map_or(0, |(_, k0)| *k0);
                    b.powi(k - have)
                });
                Expr::mul_all(std::iter::once(*t).chain(missing))
            }));
            (num, Expr::mul_all(lcm.iter().map(|(b, k)| b.powi(*k))))
        }
        Node::Mul(c, fs) => {
            let mut nums = vec![Expr::num(c.clone())];
            let mut dens = Vec::new();
            for f in fs.iter() {
                let (a, b) = get(*f);
                nums.push(a);
                dens.push(b);
            }
            (Expr::mul_all(nums), Expr::mul_all(dens))
        }
        Node::Pow(b, p) => {
            let (bn, bd) = get(*b);
            match p.as_number() {
                Some(k) if k.is_integer() && !bn.is_zero() => match k.as_i64() {
                    Some(k) if k < 0 => (bd.powi(-k), bn.powi(-k)),
                    Some(k) => (bn.powi(k), bd.powi(k)),
                    None => (n, Expr::one()),
                },
                Some(k) if k.is_negative() => (Expr::one(), (bn / bd).pow(Expr::num(k.neg()))),
                _ => ((bn / bd).pow(whole(*p)), Expr::one()),
            }
        }
        Node::Func(..) | Node::Undef(..) | Node::Deriv(..) => {
            (n.map_children(whole).unwrap_or(n), Expr::one())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancels_monomials_and_sum_factors() {
        let [a, b, c, d, x] = ["a", "b", "c", "d", "x"].map(Expr::symbol);
        assert_eq!(((x.powi(2) - 1) / (x - 1)).cancel(), x + 1);
        assert_eq!(((a * b + a * c) / (a * d)).cancel(), (b + c) / d);
        assert_eq!(((x + 1) / (x.powi(2) - 1)).cancel(), (x - 1).powi(-1));
        let e = (x.powi(2) - 1) / (x.powi(2) + 2 * x + 1);
        assert_eq!(e.cancel(), (x - 1) / (x + 1));
        assert_eq!(((x.powi(4) - 1) / (x.powi(3) + x.powi(2) + x + 1)).cancel(), x - 1);
        let t = Expr::symbol("t");
        assert_eq!(((t.sin() * a + t.sin() * b) / t.sin()).cancel(), a + b);
    }

    #[test]
    fn exact_division() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let mut atoms = Atoms::default();
        let p = Poly::from_expr(((x + y) * (x - 2 * y + 1)).expand(), &mut atoms);
        let q = Poly::from_expr(x + y, &mut atoms);
        let r = divide(&p, &q).unwrap();
        assert_eq!(r.to_expr(&atoms), x - 2 * y + 1);
        let s = Poly::from_expr(x + 2 * y, &mut atoms);
        assert!(divide(&p, &s).is_none());
    }

    #[test]
    fn together_of_nested_fractions() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let e = (1 + x.powi(-1)).powi(-1) + y;
        let t = e.together();
        let v = [(x, 0.7), (y, -1.3)];
        assert!((t.eval(&v).unwrap() - e.eval(&v).unwrap()).abs() < 1e-12);
    }
}
