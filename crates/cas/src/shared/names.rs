//! What is worth a name in shared output, and how long a rewritten node prints.
//!
//! The lengths are estimates of the plain printing (operators, separators, parentheses around
//! sums), computed from the children's lengths so that a whole document costs one pass.

use rustc_hash::FxHashMap;

use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

/// Bytes a definition adds beyond its name and form: `["", ""],` in JSON, ` = ` and a line
/// break in text.
const DEFINITION_BYTES: u64 = 7;

/// Whether naming a form of `form_len` bytes used `uses` times, with a name of `name_len`
/// bytes, makes the document shorter.
pub(super) fn worth_a_name(uses: u32, form_len: u64, name_len: u64) -> bool {
    let u = u64::from(uses);
    u >= 2 && (u - 1) * form_len > (u + 1) * name_len + DEFINITION_BYTES
}

/// Base-36 digits of `n`.
pub(super) fn digits(n: usize) -> usize {
    n.checked_ilog(36).map_or(1, |d| d as usize + 1)
}

/// The `k`-th name: `prefix` and `k` in base 36 (`0-9a-z`).
pub(super) fn serial_name(prefix: &str, mut k: usize) -> Expr {
    let mut digits = Vec::new();
    loop {
        digits.push(char::from_digit((k % 36) as u32, 36).unwrap_or('0'));
        k /= 36;
        if k == 0 {
            break;
        }
    }
    Expr::symbol(&format!("{prefix}{}", digits.iter().rev().collect::<String>()))
}

/// Printed length of a number, a constant or a symbol.
pub(super) fn atom_len(e: Expr) -> u64 {
    match e.node() {
        Node::Sym(s) => s.len() as u64,
        Node::Num(n) => number_len(n),
        _ => e.to_string().len() as u64,
    }
}

fn number_len(n: &Number) -> u64 {
    n.to_string().len() as u64
}

/// A float's name: the symbol and its printed length.
#[derive(Clone, Copy)]
pub(super) struct FloatName {
    symbol: Expr,
    pub(super) len: u64,
}

impl FloatName {
    /// The name, negated for a negative float (names stand for magnitudes).
    pub(super) fn signed(self, negative: bool) -> Expr {
        if negative { -self.symbol } else { self.symbol }
    }
}

/// The floats of a DAG that are printed often enough to be named, by magnitude.
pub(super) struct FloatNames {
    names: FxHashMap<u64, FloatName>,
}

impl FloatNames {
    /// Counts every float of `order` (coefficients of sums and products, and float nodes by
    /// their uses), names those worth it and pushes their definitions onto `intermediates`,
    /// in order of first appearance.
    pub(super) fn new(
        order: &[Expr],
        uses: &FxHashMap<Expr, u32>,
        prefix: &str,
        intermediates: &mut Vec<(Expr, Expr)>,
    ) -> FloatNames {
        let mut counts: FxHashMap<u64, u32> = FxHashMap::default();
        let mut first: Vec<f64> = Vec::new();
        let mut count = |n: &Number, k: u32| {
            if let Number::Float(x) = n
                && x.is_finite()
                && *x != 0.0
            {
                let c = counts.entry(x.abs().to_bits()).or_default();
                if *c == 0 {
                    first.push(x.abs());
                }
                *c += k;
            }
        };
        for &e in order {
            match e.node() {
                Node::Num(n) => count(n, uses.get(&e).copied().unwrap_or(0)),
                Node::Mul(c, _) => count(c, 1),
                Node::Add(c, terms) => {
                    count(c, 1);
                    terms.iter().for_each(|(k, _)| count(k, 1));
                }
                _ => {}
            }
        }
        let mut names = FxHashMap::default();
        for x in first {
            let name_len = (prefix.len() + digits(intermediates.len() + 1)) as u64;
            let form_len = number_len(&Number::Float(x));
            if worth_a_name(counts[&x.to_bits()], form_len, name_len) {
                let symbol = serial_name(prefix, intermediates.len() + 1);
                intermediates.push((symbol, Expr::float(x)));
                names.insert(x.to_bits(), FloatName { symbol, len: name_len });
            }
        }
        FloatNames { names }
    }

    /// The name of the float `x`, when it has one.
    pub(super) fn name(&self, x: f64) -> Option<FloatName> {
        if self.names.is_empty() || !x.is_finite() {
            return None;
        }
        self.names.get(&x.abs().to_bits()).copied()
    }

    fn coefficient(&self, n: &Number) -> Option<Expr> {
        match n {
            Number::Float(x) => self.name(*x).map(|name| name.signed(*x < 0.0)),
            _ => None,
        }
    }

    /// `e` rebuilt with its children mapped by `f` and its named coefficients written as
    /// their names, through the canonical constructors.
    pub(super) fn rebuild(&self, e: Expr, f: impl Fn(Expr) -> Expr) -> Result<Expr, CasError> {
        let named = match e.node() {
            Node::Mul(c, fs) => self
                .coefficient(c)
                .map(|name| Expr::mul_all(std::iter::once(name).chain(fs.iter().map(|x| f(*x))))),
            Node::Add(c, terms)
                if self.coefficient(c).is_some()
                    || terms.iter().any(|(k, _)| self.coefficient(k).is_some()) =>
            {
                let term = |k: &Number, t: Expr| match self.coefficient(k) {
                    Some(name) => (Number::ONE, name * t),
                    None => (k.clone(), t),
                };
                let constant = term(c, Expr::one());
                let rest: Vec<(Number, Expr)> = terms.iter().map(|(k, t)| term(k, f(*t))).collect();
                Some(Expr::linear_combination(std::iter::once(constant).chain(rest)))
            }
            _ => None,
        };
        match named {
            Some(r) => Ok(r),
            None => e.map_children(f),
        }
    }

    /// Printed length of `e` rewritten, from the lengths `len` of what its children are
    /// written as.
    pub(super) fn form_len(&self, e: Expr, len: &FxHashMap<Expr, u64>) -> u64 {
        let of = |c: &Expr| len.get(c).copied().unwrap_or(1);
        // A sum inside a product, a power or a negation is parenthesized.
        let wrapped = |c: &Expr| of(c) + if matches!(c.node(), Node::Add(..)) { 2 } else { 0 };
        let coefficient = |k: &Number| -> u64 {
            if k.is_one() {
                0
            } else if let Some(name) = self.coefficient(k) {
                len_of_name(name) + 1
            } else if k.neg().is_one() {
                1
            } else {
                number_len(k) + 1
            }
        };
        match e.node() {
            Node::Num(_) | Node::Const(_) | Node::Sym(_) => atom_len(e),
            Node::Mul(c, fs) => coefficient(c) + fs.iter().map(wrapped).sum::<u64>() + fs.len() as u64 - 1,
            Node::Add(c, terms) => {
                let constant = if c.is_zero() { 0 } else { coefficient(c) + 2 };
                let terms_len: u64 = terms.iter().map(|(k, t)| coefficient(k) + wrapped(t)).sum();
                constant + terms_len + 3 * (terms.len() as u64 - 1)
            }
            Node::Pow(b, x) => wrapped(b) + wrapped(x) + 3,
            Node::Func(id, args) => id.name().len() as u64 + 2 + args_len(args, of),
            Node::Undef(name, args) => name.len() as u64 + 2 + args_len(args, of),
            Node::Deriv(name, args, orders) => {
                name.len() as u64 + 8 + args_len(args, of) + 2 * orders.len() as u64
            }
        }
    }
}

fn args_len(args: &[Expr], of: impl Fn(&Expr) -> u64) -> u64 {
    args.iter().map(of).sum::<u64>() + 2 * (args.len() as u64).saturating_sub(1)
}

/// Printed length of a (possibly negated) name.
fn len_of_name(name: Expr) -> u64 {
    match name.node() {
        Node::Sym(s) => s.len() as u64,
        _ => name.to_string().len() as u64,
    }
}
