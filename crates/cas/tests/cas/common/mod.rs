//! Shared test support: a proptest strategy for random expressions over `x`, `y`, `z`, and
//! helpers to evaluate them at a point and compare values.
//!
//! Use it from an integration test with `mod common;`. The generator only builds through the
//! public constructors, so every value it yields is in canonical form.

#![allow(dead_code)]

use poincare_cas::Expr;
use proptest::prelude::*;

/// The symbols the generator uses, in the order of a point's coordinates.
pub const SYMBOLS: [&str; 3] = ["x", "y", "z"];

/// The symbols as expressions.
pub fn symbols() -> [Expr; 3] {
    SYMBOLS.map(Expr::symbol)
}

/// Leaves: the symbols, small integers and small exact rationals.
pub fn leaf() -> impl Strategy<Value = Expr> + Clone {
    prop_oneof![
        3 => (0..SYMBOLS.len()).prop_map(|i| Expr::symbol(SYMBOLS[i])),
        1 => (-9i64..=9).prop_map(Expr::int),
        1 => (-9i64..=9, 1i64..=7).prop_map(|(n, d)| Expr::rational(n, d).unwrap_or_else(|_| Expr::int(n))),
    ]
}

/// Leaves plus finite floats (for printers and parsers that must round-trip floats exactly).
pub fn leaf_with_floats() -> impl Strategy<Value = Expr> + Clone {
    prop_oneof![
        4 => leaf(),
        1 => (-1.0e3f64..1.0e3).prop_map(Expr::float),
    ]
}

/// Random expressions of bounded depth over the given leaves: sums, differences, products,
/// quotients, integer powers (including negative ones), rational powers, and the unary
/// elementary functions (plus `atan2`).
///
/// Values may be non-finite at a given point (`log` of a negative number, a pole): callers
/// comparing values should skip points where the reference value is not finite.
pub fn expr_from<S>(leaves: S) -> impl Strategy<Value = Expr>
where
    S: Strategy<Value = Expr> + Clone + 'static,
{
    leaves.prop_recursive(4, 48, 3, |inner| {
        prop_oneof![
            3 => (inner.clone(), inner.clone()).prop_map(|(a, b)| a + b),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| a - b),
            3 => (inner.clone(), inner.clone()).prop_map(|(a, b)| a * b),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| a / b),
            2 => (inner.clone(), -3i64..=4).prop_map(|(a, k)| a.powi(k)),
            1 => (inner.clone(), -3i64..=3, 2i64..=3).prop_map(|(a, p, q)| {
                a.pow(Expr::rational(p, q).unwrap_or_else(|_| Expr::one()))
            }),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| a.atan2(b)),
            3 => (inner, 0..UNARY.len()).prop_map(|(a, i)| (UNARY[i].1)(a)),
        ]
    })
}

/// Random expressions over [`leaf`].
pub fn expr() -> impl Strategy<Value = Expr> {
    expr_from(leaf())
}

/// Random expressions over [`leaf_with_floats`].
pub fn expr_with_floats() -> impl Strategy<Value = Expr> {
    expr_from(leaf_with_floats())
}

/// A unary function of the generator: its name and its `Expr` method.
pub type Unary = (&'static str, fn(Expr) -> Expr);

/// The unary functions the generator applies, by name.
pub const UNARY: [Unary; 14] = [
    ("sin", Expr::sin),
    ("cos", Expr::cos),
    ("tan", Expr::tan),
    ("asin", Expr::asin),
    ("acos", Expr::acos),
    ("atan", Expr::atan),
    ("exp", Expr::exp),
    ("log", Expr::log),
    ("sqrt", Expr::sqrt),
    ("abs", Expr::abs),
    ("sign", Expr::sign),
    ("sinh", Expr::sinh),
    ("cosh", Expr::cosh),
    ("tanh", Expr::tanh),
];

/// A random point `(x, y, z)` with coordinates in `[-2, 2]`.
pub fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0]
}

/// Evaluates `e` with `x, y, z` bound to the coordinates of `p`.
///
/// # Panics
/// When `e` contains another symbol or an undefined function (a bug in the calling test).
/// Whether `e` and every subexpression of it are finite at `p`. With an infinity inside
/// (`log(0)`, `1/0`), algebraically equal forms need not agree in IEEE arithmetic
/// (`1/(inf + x)` is 0, a rewritten form may give `inf/inf`), so value comparisons there say
/// nothing about a rewrite.
pub fn finite_throughout(e: Expr, p: [f64; 3]) -> bool {
    Expr::postorder(&[e]).into_iter().all(|s| eval_at(s, p).is_finite())
}

pub fn eval_at(e: Expr, p: [f64; 3]) -> f64 {
    let [x, y, z] = symbols();
    match e.eval(&[(x, p[0]), (y, p[1]), (z, p[2])]) {
        Ok(v) => v,
        Err(err) => panic!("cannot evaluate {e}: {err}"),
    }
}

/// Whether two values agree to a relative tolerance `tol` (absolute near zero). Two NaNs and
/// two equal infinities agree.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    if a.is_infinite() || b.is_infinite() {
        return a == b;
    }
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}
