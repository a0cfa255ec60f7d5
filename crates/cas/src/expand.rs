//! Expansion: products distributed over sums and nonnegative integer powers of sums multiplied
//! out, memoized over the DAG.
//!
//! The work is done on a sparse polynomial over "atoms" (everything that is not a number, sum or
//! product, with integer powers folded into exponents), so that large products are accumulated
//! in a hash map and the canonical sum is built once at the end instead of re-sorted at every
//! step. The same representation serves coefficient extraction and rational simplification.

use rustc_hash::FxHashMap;

use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

/// A monomial: `(atom index, exponent)` pairs sorted by atom index, exponents nonzero.
pub(crate) type Mono = Vec<(u32, i64)>;

/// The atoms of a family of polynomials, numbered in order of first appearance.
#[derive(Default)]
pub(crate) struct Atoms {
    list: Vec<Expr>,
    index: FxHashMap<Expr, u32>,
}

impl Atoms {
    /// The index of `e`, assigning a new one on first sight.
    pub(crate) fn id(&mut self, e: Expr) -> u32 {
        if let Some(i) = self.index.get(&e) {
            return *i;
        }
        let i = self.list.len() as u32;
        self.list.push(e);
        self.index.insert(e, i);
        i
    }

    /// The index of `e` if it is known.
    pub(crate) fn lookup(&self, e: Expr) -> Option<u32> {
        self.index.get(&e).copied()
    }

    /// The atom with index `i`.
    pub(crate) fn get(&self, i: u32) -> Expr {
        self.list.get(i as usize).copied().unwrap_or_else(Expr::nan)
    }
}

/// A sparse Laurent polynomial with [`Number`] coefficients over [`Atoms`].
#[derive(Clone, Default, Debug, PartialEq)]
pub(crate) struct Poly {
    pub(crate) terms: FxHashMap<Mono, Number>,
}

/// The product of two monomials.
pub(crate) fn mono_mul(a: &[(u32, i64)], b: &[(u32, i64)]) -> Mono {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let (x, y) = (a[i], b[j]);
        match x.0.cmp(&y.0) {
            std::cmp::Ordering::Less => {
                out.push(x);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(y);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                let e = x.1.saturating_add(y.1);
                if e != 0 {
                    out.push((x.0, e));
                }
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

fn add_into(map: &mut FxHashMap<Mono, Number>, m: Mono, k: Number) {
    match map.entry(m) {
        std::collections::hash_map::Entry::Occupied(mut o) => {
            let s = o.get().add(&k);
            *o.get_mut() = s;
        }
        std::collections::hash_map::Entry::Vacant(v) => {
            v.insert(k);
        }
    }
}

impl Poly {
    /// The constant polynomial `k`.
    pub(crate) fn constant(k: Number) -> Poly {
        let mut terms = FxHashMap::default();
        if !(k.is_exact() && k.is_zero()) {
            terms.insert(Vec::new(), k);
        }
        Poly { terms }
    }

    /// Reads an expression as a polynomial: sums and products are split, integer powers become
    /// exponents, everything else is an atom. Nothing is expanded.
    pub(crate) fn from_expr(e: Expr, atoms: &mut Atoms) -> Poly {
        let mut terms = FxHashMap::default();
        match e.node() {
            Node::Add(c, ts) => {
                if !c.is_zero() {
                    terms.insert(Vec::new(), c.clone());
                }
                for (k, t) in ts.iter() {
                    if matches!(t.node(), Node::Add(..)) {
                        // A float-scaled sum kept whole (`build::NEST_TERMS`): its terms.
                        for (m, k2) in Poly::from_expr(*t, atoms).terms {
                            add_into(&mut terms, m, k.mul(&k2));
                        }
                    } else {
                        let (k2, m) = term_mono(*t, atoms);
                        add_into(&mut terms, m, k.mul(&k2));
                    }
                }
            }
            _ => {
                let (k, m) = term_mono(e, atoms);
                if !(k.is_exact() && k.is_zero()) {
                    terms.insert(m, k);
                }
            }
        }
        Poly { terms }
    }

    /// The canonical expression.
    pub(crate) fn to_expr(&self, atoms: &Atoms) -> Expr {
        // Atom powers recur across terms; build each once.
        let mut powers: FxHashMap<(u32, i64), Expr> = FxHashMap::default();
        let mut power = |a: u32, e: i64| *powers.entry((a, e)).or_insert_with(|| atoms.get(a).powi(e));
        let terms: Vec<(Number, Expr)> = self
            .terms
            .iter()
            .map(|(m, k)| {
                let t = match m.as_slice() {
                    [] => Expr::one(),
                    [(a, e)] => power(*a, *e),
                    _ => Expr::mul_all(m.iter().map(|(a, e)| power(*a, *e)).collect::<Vec<_>>()),
                };
                (k.clone(), t)
            })
            .collect();
        Expr::linear_combination_flat(terms)
    }

    /// Whether every coefficient is exact.
    pub(crate) fn is_exact(&self) -> bool {
        self.terms.values().all(Number::is_exact)
    }

    /// Whether the polynomial is zero.
    pub(crate) fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The product, or `None` when it would have more than `limit` terms.
    pub(crate) fn mul(&self, other: &Poly, limit: usize) -> Option<Poly> {
        let mut terms: FxHashMap<Mono, Number> = FxHashMap::default();
        terms.reserve(self.terms.len().saturating_mul(other.terms.len()).min(limit.min(1 << 20)));
        for (ma, ka) in &self.terms {
            for (mb, kb) in &other.terms {
                add_into(&mut terms, mono_mul(ma, mb), ka.mul(kb));
            }
            if terms.len() > limit {
                return None;
            }
        }
        terms.retain(|_, k| !(k.is_exact() && k.is_zero()));
        Some(Poly { terms })
    }

    /// `self^k` by repeated multiplication (cheaper than squaring for sparse sums), or `None`
    /// past `limit` terms.
    pub(crate) fn pow(&self, k: u64, limit: usize) -> Option<Poly> {
        if let Some(p) = self.pow_packed(k, limit) {
            return p;
        }
        let mut acc = Poly::constant(Number::ONE);
        for _ in 0..k {
            acc = acc.mul(self, limit)?;
        }
        Some(acc)
    }

    /// [`Poly::pow`] with monomials packed into one `u128` (8 bits per atom), when the base has
    /// at most 16 atoms with nonnegative exponents and the result's exponents fit; `None` when
    /// that packing does not apply.
    fn pow_packed(&self, k: u64, limit: usize) -> Option<Option<Poly>> {
        let mut atoms: Vec<u32> = self.terms.keys().flat_map(|m| m.iter().map(|(a, _)| *a)).collect();
        atoms.sort_unstable();
        atoms.dedup();
        let max_exp = self.terms.keys().flat_map(|m| m.iter().map(|(_, e)| *e)).max().unwrap_or(0);
        let min_exp = self.terms.keys().flat_map(|m| m.iter().map(|(_, e)| *e)).min().unwrap_or(0);
        if atoms.len() > 16 || min_exp < 0 || (max_exp as u64).checked_mul(k)? > 255 {
            return None;
        }
        let slot = |a: u32| atoms.binary_search(&a).unwrap_or(0) as u32 * 8;
        let base: Vec<(u128, Number)> = self
            .terms
            .iter()
            .map(|(m, c)| (m.iter().map(|(a, e)| (*e as u128) << slot(*a)).sum(), c.clone()))
            .collect();
        let mut acc: FxHashMap<u128, Number> = FxHashMap::default();
        acc.insert(0, Number::ONE);
        for _ in 0..k {
            let mut next: FxHashMap<u128, Number> = FxHashMap::default();
            next.reserve(acc.len().saturating_mul(2));
            for (ma, ka) in &acc {
                for (mb, kb) in &base {
                    let prod = ka.mul(kb);
                    match next.entry(ma + mb) {
                        std::collections::hash_map::Entry::Occupied(mut o) => {
                            let s = o.get().add(&prod);
                            *o.get_mut() = s;
                        }
                        std::collections::hash_map::Entry::Vacant(v) => {
                            v.insert(prod);
                        }
                    }
                }
                if next.len() > limit {
                    return Some(None);
                }
            }
            next.retain(|_, c| !(c.is_exact() && c.is_zero()));
            acc = next;
        }
        let unpack = |key: u128| -> Mono {
            atoms
                .iter()
                .enumerate()
                .filter_map(|(i, a)| {
                    let e = ((key >> (8 * i)) & 0xff) as i64;
                    (e != 0).then_some((*a, e))
                })
                .collect()
        };
        Some(Some(Poly { terms: acc.into_iter().map(|(m, c)| (unpack(m), c)).collect() }))
    }

    /// `self + k·other`.
    pub(crate) fn add_scaled(&mut self, other: &Poly, k: &Number) {
        for (m, c) in &other.terms {
            add_into(&mut self.terms, m.clone(), c.mul(k));
        }
        self.terms.retain(|_, k| !(k.is_exact() && k.is_zero()));
    }
}

/// Splits a term into its numeric coefficient and monomial.
fn term_mono(t: Expr, atoms: &mut Atoms) -> (Number, Mono) {
    let (k, rest) = t.as_coeff_term();
    let mut m: Vec<(u32, i64)> = Vec::new();
    let mut push = |f: Expr, atoms: &mut Atoms| {
        let (b, e) = f.as_base_exp();
        match e.as_number().and_then(Number::as_i64) {
            Some(n) => m.push((atoms.id(b), n)),
            None => m.push((atoms.id(f), 1)),
        }
    };
    match rest.node() {
        Node::Num(_) => {}
        Node::Mul(_, fs) => fs.iter().for_each(|f| push(*f, atoms)),
        _ => push(rest, atoms),
    }
    m.sort_unstable();
    // Distinct canonical factors can share an atom index only through `b` vs `b^n`; merge them.
    let mut merged: Mono = Vec::with_capacity(m.len());
    for (a, e) in m {
        match merged.last_mut() {
            Some((a0, e0)) if *a0 == a => *e0 += e,
            _ => merged.push((a, e)),
        }
    }
    merged.retain(|(_, e)| *e != 0);
    (k, merged)
}

impl Expr {
    /// Distributes products over sums and multiplies out nonnegative integer powers of sums,
    /// everywhere in the expression (also inside function arguments). Negative powers of sums
    /// keep their exponent, with the base expanded.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert_eq!((x + y).powi(2).expand(), x.powi(2) + 2 * x * y + y.powi(2));
    /// assert_eq!((x * (y + 1)).sin().expand(), (x * y + x).sin());
    /// ```
    pub fn expand(self) -> Expr {
        expand_limited(self, usize::MAX).unwrap_or(self)
    }

    /// [`Expr::expand`], refusing when some sum of the expansion (the result or an
    /// intermediate) would have more than `max_terms` terms, before doing that work.
    ///
    /// # Errors
    /// [`CasError::TooLarge`] naming the limit.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y, z) = (Expr::symbol("x"), Expr::symbol("y"), Expr::symbol("z"));
    /// assert!((x + 1).powi(3).try_expand(10).is_ok());
    /// assert!((x + y + z + 1).powi(30).try_expand(1000).is_err());
    /// ```
    pub fn try_expand(self, max_terms: usize) -> Result<Expr, CasError> {
        expand_limited(self, max_terms).ok_or_else(|| CasError::TooLarge {
            op: "expand",
            detail: format!("the expansion has more than {max_terms} terms"),
        })
    }
}

/// Expansion that gives up (`None`) when some intermediate sum would exceed `limit` terms.
pub(crate) fn expand_limited(e: Expr, limit: usize) -> Option<Expr> {
    let mut memo: FxHashMap<Expr, Expr> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let r = expand_node(n, &memo, limit)?;
        memo.insert(n, r);
    }
    memo.get(&e).copied()
}

fn is_add(e: Expr) -> bool {
    matches!(e.node(), Node::Add(..))
}

/// Whether canonical rebuilding produced a positive integer power of a sum (only possible
/// when fractional powers of one sum combine), which needs another pass.
fn has_unexpanded_power(e: Expr) -> bool {
    let bad = |f: Expr| match f.node() {
        Node::Pow(b, p) => is_add(*b) && p.as_number().and_then(Number::as_i64).is_some_and(|k| k > 0),
        _ => false,
    };
    match e.node() {
        Node::Mul(_, fs) => fs.iter().any(|f| bad(*f)),
        _ => bad(e),
    }
}

fn expand_node(n: Expr, memo: &FxHashMap<Expr, Expr>, limit: usize) -> Option<Expr> {
    let m = |c: Expr| memo.get(&c).copied().unwrap_or(c);
    let out = match n.node() {
        Node::Num(_) | Node::Const(_) | Node::Sym(_) => return Some(n),
        Node::Add(c, terms) => Expr::linear_combination_flat(
            std::iter::once((c.clone(), Expr::one())).chain(terms.iter().map(|(k, t)| (k.clone(), m(*t)))),
        ),
        Node::Mul(c, fs) => {
            let fs2: Vec<Expr> = fs.iter().map(|f| m(*f)).collect();
            if fs2.iter().any(|f| is_add(*f)) {
                let mut atoms = Atoms::default();
                let mut acc = Poly::constant(c.clone());
                for f in fs2 {
                    acc = acc.mul(&Poly::from_expr(f, &mut atoms), limit)?;
                }
                acc.to_expr(&atoms)
            } else {
                Expr::mul_all(std::iter::once(Expr::num(c.clone())).chain(fs2))
            }
        }
        Node::Pow(b, p) => {
            let (b2, p2) = (m(*b), m(*p));
            match p2.as_number().and_then(Number::as_i64) {
                Some(k) if k > 1 && is_add(b2) => {
                    let mut atoms = Atoms::default();
                    Poly::from_expr(b2, &mut atoms).pow(k as u64, limit)?.to_expr(&atoms)
                }
                _ => b2.pow(p2),
            }
        }
        Node::Func(..) | Node::Undef(..) | Node::Deriv(..) => n.map_children(m).unwrap_or(n),
    };
    if has_unexpanded_power(out) { expand_limited(out, limit) } else { Some(out) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomial_and_distribution() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        assert_eq!((x + 1).powi(3).expand(), x.powi(3) + 3 * x.powi(2) + 3 * x + 1);
        assert_eq!(((x + y) * (x - y)).expand(), x.powi(2) - y.powi(2));
        assert_eq!((x * (x.powi(-1) + 1)).expand(), 1 + x);
    }

    #[test]
    fn negative_powers_keep_their_exponent() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let e = ((x + 1) * (y + 1) + 1).powi(-2);
        assert_eq!(e.expand(), (x * y + x + y + 2).powi(-2));
    }

    #[test]
    fn multinomial_term_count() {
        let v = Expr::symbols("v", 4);
        let s = Expr::add_all(v.iter().copied()) + 1;
        match s.powi(15).expand().node() {
            Node::Add(_, ts) => assert_eq!(ts.len() + 1, 3876),
            other => panic!("not a sum: {other:?}"),
        }
    }

    #[test]
    fn limit_gives_up() {
        let v = Expr::symbols("v", 4);
        let s = Expr::add_all(v.iter().copied()) + 1;
        assert!(expand_limited(s.powi(15), 100).is_none());
    }
}
