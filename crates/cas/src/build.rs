//! Canonical construction: every way of making an expression goes through these functions,
//! which flatten, sort, combine like terms and powers, and fold exact numbers.
//!
//! # Floats
//!
//! Model data are floats (URDF files, measured inertias), so float literals fold where that
//! is exact: a float equal to 0, 1 or −1 acts as that exact number wherever it is a
//! coefficient, a sum's constant, an exponent or a power's base (`0.0*x → 0`, `1.0*x → x`,
//! `-1.0*x → -x`, `x + 0.0 → x`, `x^1.0 → x`, `x^0.0 → 1`). A float standing alone stays a
//! float (so `1/0.0` is `inf` and `sin(1.0)` evaluates). Arithmetic between floats, or a
//! float and a rational, folds to a float (a sum that cancels to rounding noise is `0.0`, see
//! `Number::add`), and functions of float arguments evaluate at once. NaN and the infinities
//! never fold away: they absorb every coefficient they meet (`0.0*nan` is `nan`) and are never
//! taken for 0 or 1. A sum of [`NEST_TERMS`] or more terms scaled by a float other than ±1
//! stays one term `k·(sum)`, shared rather than copied; expansion spreads it.

use crate::error::CasError;
use crate::function::FuncId;
use crate::number::Number;
use crate::store::{Constant, Expr, Node, intern};

impl Expr {
    /// A number.
    pub fn num(n: Number) -> Expr {
        // One NaN: every NaN bit pattern prints as `nan` and must read back as the same node.
        match n {
            Number::Float(x) if x.is_nan() => intern(Node::Num(Number::Float(f64::NAN))),
            n => intern(Node::Num(n)),
        }
    }

    /// An integer.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// assert_eq!(Expr::int(2) + 3, Expr::int(5));
    /// ```
    pub fn int(n: i64) -> Expr {
        Self::num(Number::int(n))
    }

    /// The exact rational `n/d`.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] when `d == 0`.
    pub fn rational(n: i64, d: i64) -> Result<Expr, CasError> {
        Number::rational(n, d).map(Self::num).ok_or(CasError::DivisionByZero { column: None })
    }

    /// A float.
    pub fn float(x: f64) -> Expr {
        Self::num(Number::Float(x))
    }

    /// A symbol.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// assert_eq!(x, Expr::symbol("x"));
    /// ```
    pub fn symbol(name: &str) -> Expr {
        intern(Node::Sym(name.into()))
    }

    /// A list of symbols `prefix1 … prefixN`.
    pub fn symbols(prefix: &str, n: usize) -> Vec<Expr> {
        (1..=n).map(|i| Self::symbol(&format!("{prefix}{i}"))).collect()
    }

    /// π.
    pub fn pi() -> Expr {
        intern(Node::Const(Constant::Pi))
    }

    /// Euler's number.
    pub fn e() -> Expr {
        intern(Node::Const(Constant::E))
    }

    /// Zero.
    pub fn zero() -> Expr {
        Self::int(0)
    }

    /// One.
    pub fn one() -> Expr {
        Self::int(1)
    }

    /// Not a number: the value of an exact division by zero built through operators.
    pub fn nan() -> Expr {
        Self::float(f64::NAN)
    }

    /// The sum of the operands, in canonical form.
    pub fn add_all(items: impl IntoIterator<Item = Expr>) -> Expr {
        let mut c = Number::ZERO;
        let mut terms: Vec<(Number, Expr)> = Vec::new();
        for e in items {
            push_term(e, &Number::ONE, &mut c, &mut terms, false);
        }
        make_add(c, terms, false)
    }

    /// The sum `Σ kᵢ·eᵢ`.
    pub fn linear_combination(items: impl IntoIterator<Item = (Number, Expr)>) -> Expr {
        let mut c = Number::ZERO;
        let mut terms = Vec::new();
        for (k, e) in items {
            push_term(e, &k, &mut c, &mut terms, false);
        }
        make_add(c, terms, false)
    }

    /// [`Expr::linear_combination`] with every sum spread into its terms, float-scaled ones
    /// included (what expansion returns: one flat sum of monomials).
    pub(crate) fn linear_combination_flat(items: impl IntoIterator<Item = (Number, Expr)>) -> Expr {
        let mut c = Number::ZERO;
        let mut terms = Vec::new();
        for (k, e) in items {
            push_term(e, &k, &mut c, &mut terms, true);
        }
        make_add(c, terms, true)
    }

    /// The product of the operands, in canonical form.
    pub fn mul_all(items: impl IntoIterator<Item = Expr>) -> Expr {
        let mut c = Number::ONE;
        let mut factors: Vec<(Expr, Expr)> = Vec::new();
        for e in items {
            push_factor(e, &mut c, &mut factors);
        }
        make_mul(c, factors)
    }

    /// `self` times a number.
    pub fn scale(self, k: &Number) -> Expr {
        Self::linear_combination([(k.clone(), self)])
    }

    /// `self ^ exp`, in canonical form. `0^-k` gives NaN; use [`Expr::try_pow`] to get an error.
    pub fn pow(self, exp: Expr) -> Expr {
        self.try_pow(exp).unwrap_or_else(|_| Self::nan())
    }

    /// `self ^ exp`.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] for an exact zero raised to a negative power.
    pub fn try_pow(self, exp: Expr) -> Result<Expr, CasError> {
        make_pow(self, exp)
    }

    /// `self ^ k` for an integer `k`.
    pub fn powi(self, k: i64) -> Expr {
        self.pow(Self::int(k))
    }

    /// `self / other`.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] when `other` is an exact zero.
    pub fn try_div(self, other: Expr) -> Result<Expr, CasError> {
        Ok(self * make_pow(other, Self::int(-1))?)
    }

    /// Calls a registered function by name.
    ///
    /// # Errors
    /// Unknown name or wrong number of arguments.
    pub fn call(name: &str, args: &[Expr]) -> Result<Expr, CasError> {
        Self::apply(FuncId::lookup(name)?, args)
    }

    /// Applies a registered function.
    ///
    /// # Errors
    /// [`CasError::Arity`] when the number of arguments is wrong.
    pub fn apply(f: FuncId, args: &[Expr]) -> Result<Expr, CasError> {
        let def = f.get();
        if def.arity != args.len() {
            return Err(CasError::Arity { name: def.name.into(), expected: def.arity, got: args.len() });
        }
        if let Some(folded) = (def.fold)(args) {
            return Ok(folded);
        }
        // Calls on inexact numbers evaluate at once.
        let nums: Option<Vec<&Number>> = args.iter().map(|a| a.as_number()).collect();
        if let Some(nums) = nums
            && nums.iter().any(|n| !n.is_exact())
        {
            let vals: Vec<f64> = nums.iter().map(|n| n.to_f64()).collect();
            return Ok(Self::float((def.eval)(&vals)));
        }
        Ok(intern(Node::Func(f, args.into())))
    }

    /// An undefined function `name(args…)` (desired trajectories, unknown inputs).
    pub fn undefined_function(name: &str, args: &[Expr]) -> Expr {
        intern(Node::Undef(name.into(), args.into()))
    }

    /// The derivative node `∂^orders name (args)`; all-zero orders give the function itself.
    pub fn derivative_node(name: &str, args: &[Expr], orders: &[u32]) -> Expr {
        if orders.iter().all(|&k| k == 0) {
            return Self::undefined_function(name, args);
        }
        intern(Node::Deriv(name.into(), args.into(), orders.into()))
    }

    /// The number, if this is one.
    pub fn as_number(self) -> Option<&'static Number> {
        match self.node() {
            Node::Num(n) => Some(n),
            _ => None,
        }
    }

    /// The name, if this is a symbol.
    pub fn as_symbol(self) -> Option<&'static str> {
        match self.node() {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    /// Whether this is a number.
    pub fn is_number(self) -> bool {
        self.as_number().is_some()
    }

    /// Whether this is the exact zero.
    pub fn is_zero(self) -> bool {
        self.as_number().is_some_and(|n| n.is_exact() && n.is_zero())
    }

    /// Whether this is the exact one.
    pub fn is_one(self) -> bool {
        self.as_number().is_some_and(Number::is_one)
    }

    /// Splits off the numeric coefficient: `self = k · rest`.
    pub fn as_coeff_term(self) -> (Number, Expr) {
        match self.node() {
            Node::Num(n) => (n.clone(), Self::one()),
            Node::Mul(c, fs) if !c.is_one() => {
                let rest = if fs.len() == 1 { fs[0] } else { intern(Node::Mul(Number::ONE, fs.clone())) };
                (c.clone(), rest)
            }
            _ => (Number::ONE, self),
        }
    }

    /// Splits into `base ^ exponent` (an exponent of one for non-powers).
    pub fn as_base_exp(self) -> (Expr, Expr) {
        match self.node() {
            Node::Pow(b, e) => (*b, *e),
            _ => (self, Self::one()),
        }
    }

    /// Whether a minus sign can be pulled out: a negative number, a negative coefficient, or a
    /// sum whose first term (terms are ordered independently of their coefficients; NaN
    /// coefficients are skipped, and with no term left the constant decides) is negative. For every nonzero `a` exactly one of `a` and `-a` has it, so the odd and even
    /// functions' sign rules (`sin(-a) = -sin(a)`) give one form however a value was built.
    pub fn has_negative_sign(self) -> bool {
        match self.node() {
            Node::Num(n) => n.is_negative(),
            Node::Mul(c, _) => c.is_negative(),
            // A NaN coefficient has no sign: the first term with one decides, else the constant.
            Node::Add(c, terms) => terms
                .iter()
                .find(|(k, _)| !matches!(k, Number::Float(x) if x.is_nan()))
                .map_or(c.is_negative(), |(k, _)| k.is_negative()),
            _ => false,
        }
    }
}

/// The exact number a float stands for in construction: `±0.0`, `1.0` and `-1.0` become exact
/// (the products and sums they take part in are then exact too); every other number, NaN and
/// the infinities included, is kept.
fn unit(n: Number) -> Number {
    match n {
        // Float patterns compare with `==`, so `0.0` matches `-0.0` too.
        Number::Float(0.0) => Number::ZERO,
        Number::Float(1.0) => Number::ONE,
        Number::Float(-1.0) => Number::ONE.neg(),
        n => n,
    }
}

/// [`unit`] for `±1.0` only: a float zero factor or coefficient keeps its sign until
/// construction knows whether it multiplies something symbolic.
fn unit_one(n: Number) -> Number {
    match n {
        Number::Float(0.0) => n,
        n => unit(n),
    }
}

/// Sums of at least this many terms scaled by a float (not ±1) stay whole, as one term
/// `k·(sum)`, instead of being distributed: model data are floats, and distributing every
/// numeric rotation entry into the sums it multiplies would copy those sums at each link of a
/// chain, where keeping them keeps the DAG shared.
pub(crate) const NEST_TERMS: usize = 4;

/// Whether `k·sum` with `len` terms stays one term (see [`NEST_TERMS`]).
fn nests(k: &Number, len: usize) -> bool {
    !k.is_exact() && len >= NEST_TERMS
}

fn push_term(e: Expr, k: &Number, c: &mut Number, terms: &mut Vec<(Number, Expr)>, flat: bool) {
    let k = &unit_one(k.clone());
    // A zero coefficient drops a symbolic term; numbers go through `Number` arithmetic, which
    // keeps float zeros' signs and turns `0·inf` into NaN.
    if k.is_zero() && !e.is_number() {
        return;
    }
    match e.node() {
        Node::Num(n) if n.is_zero() => {}
        Node::Num(n) => *c = c.add(&n.mul(k)),
        Node::Add(_, ts) if !flat && nests(k, ts.len()) => terms.push((k.clone(), e)),
        Node::Add(c2, ts) => {
            *c = c.add(&c2.mul(k));
            for (k2, t) in ts.iter() {
                push_term(*t, &k2.mul(k), c, terms, flat);
            }
        }
        Node::Mul(c2, _) if !c2.is_one() => {
            let (k2, rest) = e.as_coeff_term();
            if matches!(rest.node(), Node::Add(..)) {
                push_term(rest, &k2.mul(k), c, terms, flat);
            } else {
                terms.push((k2.mul(k), rest));
            }
        }
        _ => terms.push((k.clone(), e)),
    }
}

fn make_add(c: Number, mut terms: Vec<(Number, Expr)>, flat: bool) -> Expr {
    terms.sort_by(|a, b| a.1.canonical_cmp(b.1));
    let mut merged: Vec<(Number, Expr)> = Vec::with_capacity(terms.len());
    for (k, t) in terms {
        match merged.last_mut() {
            Some((k0, t0)) if *t0 == t => *k0 = k0.add(&k),
            _ => merged.push((k, t)),
        }
    }
    let mut merged: Vec<(Number, Expr)> =
        merged.into_iter().map(|(k, t)| (unit(k), t)).filter(|(k, _)| !k.is_zero()).collect();
    // Like nested sums whose coefficients merged into one that no longer nests are spread out.
    let spread =
        |(k, t): &(Number, Expr)| matches!(t.node(), Node::Add(_, ts) if flat || !nests(k, ts.len()));
    if merged.iter().any(spread) {
        let mut c2 = c;
        let mut terms = Vec::with_capacity(merged.len());
        for (k, t) in merged {
            push_term(t, &k, &mut c2, &mut terms, flat);
        }
        return make_add(c2, terms, flat);
    }
    let c = if merged.is_empty() { c } else { unit(c) };
    match (merged.len(), c.is_zero()) {
        (0, _) => Expr::num(c),
        (1, true) => {
            let (k, t) = merged.pop().unwrap_or_default();
            if k.is_one() { t } else { scaled(k, t) }
        }
        _ => intern(Node::Add(c, merged.into())),
    }
}

/// `k · t` for a term `t` that is not a number, sum or coefficient-carrying product.
fn scaled(k: Number, t: Expr) -> Expr {
    match t.node() {
        Node::Mul(_, fs) => intern(Node::Mul(k, fs.clone())),
        _ => intern(Node::Mul(k, Box::new([t]))),
    }
}

impl Default for Expr {
    fn default() -> Self {
        Expr::zero()
    }
}

fn push_factor(e: Expr, c: &mut Number, factors: &mut Vec<(Expr, Expr)>) {
    match e.node() {
        Node::Num(n) => *c = c.mul(&unit_one(n.clone())),
        Node::Mul(c2, fs) => {
            *c = c.mul(c2);
            factors.extend(fs.iter().map(|f| f.as_base_exp()));
        }
        _ => factors.push(e.as_base_exp()),
    }
}

fn make_mul(c: Number, mut factors: Vec<(Expr, Expr)>) -> Expr {
    // A float zero annihilates symbolic factors; a product of numbers alone keeps its float.
    if c.is_zero() && (c.is_exact() || !factors.is_empty()) {
        return Expr::zero();
    }
    factors.sort_by(|a, b| a.0.canonical_cmp(b.0));
    let mut merged: Vec<(Expr, Vec<Expr>)> = Vec::with_capacity(factors.len());
    for (b, e) in factors {
        match merged.last_mut() {
            Some((b0, es)) if *b0 == b => es.push(e),
            _ => merged.push((b, vec![e])),
        }
    }
    let mut c = c;
    let mut out: Vec<Expr> = Vec::with_capacity(merged.len());
    let mut again = false;
    for (b, es) in merged {
        let e = if es.len() == 1 { es[0] } else { Expr::add_all(es) };
        let p = b.pow(e);
        match p.node() {
            Node::Num(n) => c = c.mul(n),
            Node::Mul(..) => {
                again = true;
                out.push(p);
            }
            _ => out.push(p),
        }
    }
    if again {
        let mut factors = Vec::new();
        for f in out {
            push_factor(f, &mut c, &mut factors);
        }
        return make_mul(c, factors);
    }
    if c.is_zero() && (c.is_exact() || !out.is_empty()) {
        return Expr::zero();
    }
    let c = if out.is_empty() { c } else { unit(c) };
    match out.len() {
        0 => Expr::num(c),
        1 if c.is_one() => out[0],
        1 if matches!(out[0].node(), Node::Add(..)) => Expr::linear_combination([(c, out[0])]),
        _ => {
            out.sort_by(|a, b| a.canonical_cmp(*b));
            intern(Node::Mul(c, out.into()))
        }
    }
}

/// Exact integer powers whose result would exceed this many bits stay unevaluated (`2^(10^9)`),
/// so that no construction can hang or exhaust memory.
const MAX_EXACT_POWER_BITS: u64 = 1 << 20;

fn make_pow(b: Expr, e: Expr) -> Result<Expr, CasError> {
    // Float exponents 0, ±1 and bases ±1 act as exact; a float zero base stays (`1/0.0 = inf`).
    let unit_expr = |x: Expr, zero_too: bool| match x.as_number() {
        Some(n @ Number::Float(v)) if zero_too || *v != 0.0 => Expr::num(unit(n.clone())),
        _ => x,
    };
    let (b, e) = (unit_expr(b, false), unit_expr(e, true));
    if let Some(en) = e.as_number() {
        if en.is_exact() && en.is_zero() {
            return Ok(Expr::one());
        }
        if en.is_one() {
            return Ok(b);
        }
    }
    if b.is_one() {
        return Ok(b);
    }
    match (b.node(), e.node()) {
        (Node::Num(bn), Node::Num(en)) => {
            if let Some(k) = en.as_i64()
                && (!bn.is_exact()
                    || bn.bits() <= 1
                    || bn.bits().saturating_mul(k.unsigned_abs()) <= MAX_EXACT_POWER_BITS)
            {
                return bn.powi(k).map(Expr::num).ok_or(CasError::DivisionByZero { column: None });
            }
            if !bn.is_exact() || !en.is_exact() {
                return Ok(Expr::float(bn.to_f64().powf(en.to_f64())));
            }
            if bn.is_zero() {
                return if en.is_negative() { Err(CasError::DivisionByZero { column: None }) } else { Ok(b) };
            }
            // Exact rational power p/q of a positive rational: fold when the root is exact.
            if let (Some((p, q)), false) = (en.numer_denom(), bn.is_negative()) {
                use num_traits::ToPrimitive;
                if let (Some(p), Some(q)) = (p.to_i64(), q.to_u32())
                    && let Some(r) = bn.exact_root(q)
                {
                    return r.powi(p).map(Expr::num).ok_or(CasError::DivisionByZero { column: None });
                }
            }
        }
        (Node::Num(bn), _) if bn.is_exact() && bn.is_zero() => {
            if let Some(en) = e.as_number() {
                return if en.is_negative() { Err(CasError::DivisionByZero { column: None }) } else { Ok(b) };
            }
        }
        (Node::Pow(b2, e2), Node::Num(en)) if en.is_integer() => {
            return make_pow(*b2, *e2 * e);
        }
        (Node::Mul(c, fs), Node::Num(en)) if en.is_integer() => {
            let k = en.as_i64().unwrap_or(i64::MAX);
            let cc = c.powi(k).ok_or(CasError::DivisionByZero { column: None })?;
            let mut parts = vec![Expr::num(cc)];
            for f in fs.iter() {
                parts.push(make_pow(*f, e)?);
            }
            return Ok(Expr::mul_all(parts));
        }
        (Node::Func(id, args), Node::Num(en)) if id.name() == "sqrt" => {
            if let Some(k) = en.as_i64()
                && k.abs() >= 2
            {
                let (half, rest) = (k.div_euclid(2), k.rem_euclid(2));
                let base = make_pow(args[0], Expr::int(half))?;
                return Ok(if rest == 0 { base } else { base * b });
            }
        }
        _ => {}
    }
    Ok(intern(Node::Pow(b, e)))
}
