//! The size of expressions as printed, computed over the DAG without printing.
//!
//! Shared recursive forms (the equations of long chains) print as trees whose length grows
//! exponentially while their DAG grows polynomially; printing a 40-link chain is out of reach,
//! but its length is a sum over the DAG. The rules below follow the plain printer of
//! `poincare_cas` (`Expr`'s `Display`) term by term; the tests compare the two.

use poincare_cas::{Constant, Expr, Node, Number};
use rustc_hash::FxHashMap;

/// Binding strength of a printed expression, as the plain printer decides parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

fn prec(e: Expr) -> Prec {
    match e.node() {
        Node::Add(..) => Prec::Sum,
        Node::Mul(..) => Prec::Product,
        Node::Num(n) if n.is_negative() || (n.is_exact() && !n.is_integer()) => Prec::Product,
        Node::Pow(_, p) if p.as_number().is_some_and(Number::is_negative) => Prec::Product,
        Node::Pow(..) => Prec::Power,
        _ => Prec::Atom,
    }
}

/// The number of bytes of `e.to_string()` summed over `exprs` (saturating at `u128::MAX`).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
/// let e = (x + y).powi(2) * x.sin() - 3 * y / 2;
/// assert_eq!(poincare_multibody::printed_len_all(&[e]), e.to_string().len() as u128);
/// ```
pub fn printed_len_all(exprs: &[Expr]) -> u128 {
    let mut sizes = Sizes { memo: FxHashMap::default() };
    for n in Expr::postorder(exprs) {
        sizes.len(n);
    }
    exprs.iter().fold(0u128, |acc, e| acc.saturating_add(sizes.len(*e)))
}

struct Sizes {
    memo: FxHashMap<Expr, u128>,
}

fn number_len(n: &Number) -> u128 {
    Expr::num(n.clone()).to_string().len() as u128
}

impl Sizes {
    /// The printed length of `e`; nodes the printer builds on the fly (scaled terms,
    /// reciprocal powers) sit one level above known ones.
    fn len(&mut self, e: Expr) -> u128 {
        if let Some(l) = self.memo.get(&e) {
            return *l;
        }
        let l = self.node_len(e);
        self.memo.insert(e, l);
        l
    }

    fn wrapped(&mut self, e: Expr, min: Prec) -> u128 {
        self.len(e).saturating_add(if prec(e) < min { 2 } else { 0 })
    }

    fn node_len(&mut self, e: Expr) -> u128 {
        match e.node() {
            Node::Num(n) => number_len(n),
            Node::Const(Constant::Pi) => 2,
            Node::Const(_) => 1,
            Node::Sym(name) => name.len() as u128,
            Node::Add(c, terms) => {
                let mut total = 0u128;
                for (i, (k, t)) in terms.iter().enumerate() {
                    let neg = k.is_negative();
                    let sign = if i > 0 { 3 } else { u128::from(neg) };
                    let kk = if neg { k.neg() } else { k.clone() };
                    let term = Expr::linear_combination([(kk, *t)]);
                    total = total.saturating_add(sign).saturating_add(self.len(term));
                }
                if !(c.is_zero() && c.is_exact()) {
                    let abs = if c.is_negative() { c.neg() } else { c.clone() };
                    total = total.saturating_add(3 + number_len(&abs));
                }
                total
            }
            Node::Mul(c, fs) => self.product_len(c, fs),
            Node::Pow(b, p) => {
                if let Some(n) = p.as_number().filter(|n| n.is_negative()) {
                    let inv = b.pow(Expr::num(n.neg()));
                    return self.wrapped(inv, Prec::Power).saturating_add(2);
                }
                let lb = self.wrapped(*b, Prec::Atom);
                lb.saturating_add(1).saturating_add(self.wrapped(*p, Prec::Atom))
            }
            Node::Func(id, args) => self.call_len(id.name(), args),
            Node::Undef(name, args) => self.call_len(name, args),
            // Derivative nodes print their arguments in several places; they are small.
            Node::Deriv(..) => e.to_string().len() as u128,
        }
    }

    fn call_len(&mut self, name: &str, args: &[Expr]) -> u128 {
        let seps = 2 * args.len().saturating_sub(1) as u128;
        let inner = args.iter().fold(0u128, |acc, a| acc.saturating_add(self.len(*a)));
        (name.len() as u128 + 2 + seps).saturating_add(inner)
    }

    fn product_len(&mut self, c: &Number, fs: &[Expr]) -> u128 {
        let (mut num, mut den) = (Vec::new(), Vec::new());
        for f in fs {
            match f.node() {
                Node::Pow(b, p) if p.as_number().is_some_and(Number::is_negative) => {
                    let k = p.as_number().map(Number::neg).unwrap_or_default();
                    den.push(b.pow(Expr::num(k)));
                }
                _ => num.push(*f),
            }
        }
        let mut total = u128::from(c.is_negative());
        let c = if c.is_negative() { c.neg() } else { c.clone() };
        let (cn, cd) = match c.numer_denom() {
            Some((n, d)) => (Number::from_bigint(n), Number::from_bigint(d)),
            None => (c, Number::ONE),
        };
        let mut first = true;
        if !cn.is_one() || num.is_empty() {
            total += number_len(&cn);
            first = false;
        }
        for f in num {
            total = total.saturating_add(u128::from(!first)).saturating_add(self.wrapped(f, Prec::Power));
            first = false;
        }
        let den_count = den.len() + usize::from(!cd.is_one());
        if den_count > 0 {
            total += 1 + if den_count > 1 { 2 } else { 0 };
            let mut first = true;
            if !cd.is_one() {
                total += number_len(&cd);
                first = false;
            }
            for f in den {
                total = total.saturating_add(u128::from(!first)).saturating_add(self.wrapped(f, Prec::Power));
                first = false;
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{create_model_sim, models};

    fn printed(exprs: &[Expr]) -> u128 {
        exprs.iter().map(|e| e.to_string().len() as u128).sum()
    }

    #[test]
    fn matches_the_printer_on_assorted_forms() {
        let (x, y, z) = (Expr::symbol("x"), Expr::symbol("y"), Expr::symbol("zeta"));
        let cases = [
            -(x * y) / 3 + 2.5 * x.powi(-2) - (x + y).sqrt() / (y * (1 + x)),
            (x.powi(3) - 1).atan() * Expr::pi() - Expr::e() + Expr::float(-0.125),
            Expr::undefined_function("zeta", &[x + y]).diff(x) * z - (x / y).powi(-3),
            Expr::int(-7) * x.cos().powi(2) * (y - z).powi(-1) + Expr::rational(-5, 6).unwrap(),
        ];
        for e in cases {
            assert_eq!(printed_len_all(&[e]), printed(&[e]), "{e}");
        }
    }

    #[test]
    fn matches_the_printer_on_derived_equations() {
        for sys in [models::steering_vehicle().unwrap(), models::pendulum_chain(5).unwrap()] {
            let eq = create_model_sim(&sys).unwrap();
            let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
            all.extend(&eq.cp);
            all.extend(&eq.f);
            all.extend(&eq.q_forces);
            all.extend(eq.c.as_slice());
            assert_eq!(printed_len_all(&all), printed(&all));
        }
    }
}
