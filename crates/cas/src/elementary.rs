//! The elementary functions, each registered as a [`Function`] plugin, and the convenience
//! methods `x.sin()`, `x.exp()`, ….

use crate::function::{Function, builtin};
use crate::number::Number;
use crate::store::{Constant, Expr, Node};

fn call1(name: &'static str, a: Expr) -> Expr {
    // The builtins have arity one; `apply` cannot fail here.
    Expr::apply(builtin(name), &[a]).unwrap_or_else(|_| Expr::nan())
}

macro_rules! unary_methods {
    ($($(#[$m:meta])* $name:ident),*) => {
        impl Expr {
            $(
                $(#[$m])*
                pub fn $name(self) -> Expr {
                    call1(stringify!($name), self)
                }
            )*
        }
    };
}

unary_methods!(
    /// `sin(self)`.
    sin,
    /// `cos(self)`.
    cos,
    /// `tan(self)`.
    tan,
    /// `asin(self)`.
    asin,
    /// `acos(self)`.
    acos,
    /// `atan(self)`.
    atan,
    /// `exp(self)`.
    exp,
    /// `log(self)` (natural).
    log,
    /// `sqrt(self)`.
    sqrt,
    /// `abs(self)`.
    abs,
    /// `sign(self)`.
    sign,
    /// `sinh(self)`.
    sinh,
    /// `cosh(self)`.
    cosh,
    /// `tanh(self)`.
    tanh
);

impl Expr {
    /// `atan2(self, x)`: the angle of the point `(x, self)`.
    pub fn atan2(self, x: Expr) -> Expr {
        Expr::apply(builtin("atan2"), &[self, x]).unwrap_or_else(|_| Expr::nan())
    }
}

fn neg_arg(a: Expr) -> Option<Expr> {
    a.has_negative_sign().then(|| -a)
}

/// Integer multiple of π, when the argument is `k·π`.
fn pi_multiple(a: Expr) -> Option<Number> {
    match a.node() {
        Node::Const(Constant::Pi) => Some(Number::ONE),
        Node::Mul(c, fs) if fs.len() == 1 && *fs[0].node() == Node::Const(Constant::Pi) => Some(c.clone()),
        _ => None,
    }
}

fn fold_sin(a: &[Expr]) -> Option<Expr> {
    if a[0].is_zero() {
        return Some(Expr::zero());
    }
    if pi_multiple(a[0]).is_some_and(|k| k.is_integer()) {
        return Some(Expr::zero());
    }
    neg_arg(a[0]).map(|m| -m.sin())
}

fn fold_cos(a: &[Expr]) -> Option<Expr> {
    if a[0].is_zero() {
        return Some(Expr::one());
    }
    if let Some(k) = pi_multiple(a[0]).and_then(|k| k.as_i64()) {
        return Some(Expr::int(if k % 2 == 0 { 1 } else { -1 }));
    }
    neg_arg(a[0]).map(Expr::cos)
}

fn fold_odd(name: &'static str) -> impl Fn(&[Expr]) -> Option<Expr> {
    move |a: &[Expr]| {
        if a[0].is_zero() {
            return Some(Expr::zero());
        }
        neg_arg(a[0]).map(|m| -call1(name, m))
    }
}

fn fold_tan(a: &[Expr]) -> Option<Expr> {
    fold_odd("tan")(a)
}
fn fold_asin(a: &[Expr]) -> Option<Expr> {
    fold_odd("asin")(a)
}
fn fold_atan(a: &[Expr]) -> Option<Expr> {
    fold_odd("atan")(a)
}
/// `atan2(y, x)` on the axes, for exact numbers: `atan2(0, x > 0) = 0`, `atan2(0, x < 0) = π`,
/// `atan2(y ≷ 0, 0) = ±π/2`; the origin stays unevaluated.
fn fold_atan2(a: &[Expr]) -> Option<Expr> {
    let (y, x) = (a[0].as_number()?, a[1].as_number()?);
    if !(y.is_exact() && x.is_exact()) {
        return None;
    }
    let sign = |n: &Number| n.to_f64().partial_cmp(&0.0);
    use std::cmp::Ordering::{Equal, Greater, Less};
    match (sign(y)?, sign(x)?) {
        (Equal, Greater) => Some(Expr::zero()),
        (Equal, Less) => Some(Expr::pi()),
        (Greater, Equal) => Some(Expr::pi() / 2),
        (Less, Equal) => Some(-Expr::pi() / 2),
        _ => None,
    }
}
fn fold_sinh(a: &[Expr]) -> Option<Expr> {
    fold_odd("sinh")(a)
}
fn fold_tanh(a: &[Expr]) -> Option<Expr> {
    fold_odd("tanh")(a)
}
fn fold_cosh(a: &[Expr]) -> Option<Expr> {
    if a[0].is_zero() {
        return Some(Expr::one());
    }
    neg_arg(a[0]).map(Expr::cosh)
}
fn fold_exp(a: &[Expr]) -> Option<Expr> {
    if a[0].is_zero() {
        return Some(Expr::one());
    }
    match a[0].node() {
        Node::Func(id, args) if id.name() == "log" => Some(args[0]),
        _ => None,
    }
}
fn fold_log(a: &[Expr]) -> Option<Expr> {
    if a[0].is_one() {
        return Some(Expr::zero());
    }
    match a[0].node() {
        Node::Const(Constant::E) => Some(Expr::one()),
        _ => None,
    }
}
fn fold_sqrt(a: &[Expr]) -> Option<Expr> {
    let n = a[0].as_number()?;
    if !n.is_exact() {
        return None;
    }
    n.exact_root(2).map(Expr::num)
}
fn fold_abs(a: &[Expr]) -> Option<Expr> {
    match a[0].node() {
        Node::Num(n) if n.is_exact() => Some(Expr::num(if n.is_negative() { n.neg() } else { n.clone() })),
        Node::Func(id, _) if id.name() == "abs" => Some(a[0]),
        _ => neg_arg(a[0]).map(Expr::abs),
    }
}
fn fold_sign(a: &[Expr]) -> Option<Expr> {
    match a[0].node() {
        Node::Num(n) if n.is_exact() => Some(Expr::int(if n.is_zero() {
            0
        } else if n.is_negative() {
            -1
        } else {
            1
        })),
        _ => neg_arg(a[0]).map(|m| -m.sign()),
    }
}

fn d_sin(a: &[Expr], _: usize) -> Expr {
    a[0].cos()
}
fn d_cos(a: &[Expr], _: usize) -> Expr {
    -a[0].sin()
}
fn d_tan(a: &[Expr], _: usize) -> Expr {
    1 + a[0].tan().powi(2)
}
fn d_asin(a: &[Expr], _: usize) -> Expr {
    (1 - a[0].powi(2)).sqrt().powi(-1)
}
fn d_acos(a: &[Expr], _: usize) -> Expr {
    -(1 - a[0].powi(2)).sqrt().powi(-1)
}
fn d_atan(a: &[Expr], _: usize) -> Expr {
    (1 + a[0].powi(2)).powi(-1)
}
fn d_atan2(a: &[Expr], i: usize) -> Expr {
    // atan2(y, x): ∂/∂y = x/(x²+y²), ∂/∂x = −y/(x²+y²).
    let r2 = (a[0].powi(2) + a[1].powi(2)).powi(-1);
    if i == 0 { a[1] * r2 } else { -a[0] * r2 }
}
fn d_exp(a: &[Expr], _: usize) -> Expr {
    a[0].exp()
}
fn d_log(a: &[Expr], _: usize) -> Expr {
    a[0].powi(-1)
}
fn d_sqrt(a: &[Expr], _: usize) -> Expr {
    a[0].sqrt().powi(-1) / 2
}
fn d_abs(a: &[Expr], _: usize) -> Expr {
    a[0].sign()
}
fn d_sign(_: &[Expr], _: usize) -> Expr {
    // Zero almost everywhere (the distributional delta at 0 is not represented).
    Expr::zero()
}
fn d_sinh(a: &[Expr], _: usize) -> Expr {
    a[0].cosh()
}
fn d_cosh(a: &[Expr], _: usize) -> Expr {
    a[0].sinh()
}
fn d_tanh(a: &[Expr], _: usize) -> Expr {
    1 - a[0].tanh().powi(2)
}

fn sign_f64(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// `tan` is singular where `cos` vanishes (relative to the argument's rounding).
fn tan_smooth(a: &[f64]) -> bool {
    a[0].cos().abs() > 1e-12 * a[0].abs().max(1.0)
}

/// `asin`, `acos`: real and smooth strictly inside (−1, 1).
fn inside_unit(a: &[f64]) -> bool {
    a[0].abs() < 1.0
}

/// `atan2(y, x)`: singular at the origin, discontinuous on its branch cut (`y = 0`, `x < 0`).
fn atan2_smooth(a: &[f64]) -> bool {
    a[0] != 0.0 || a[1] > 0.0
}

/// `log`, `sqrt`: real and smooth for positive arguments.
fn positive(a: &[f64]) -> bool {
    a[0] > 0.0
}

/// `abs`, `sign`: kinked or discontinuous at 0.
fn nonzero(a: &[f64]) -> bool {
    a[0] != 0.0
}

crate::register_function!(Function::new("sin", 1, |a| a[0].sin(), d_sin).fold(fold_sin).latex_name("\\sin"));
crate::register_function!(Function::new("cos", 1, |a| a[0].cos(), d_cos).fold(fold_cos).latex_name("\\cos"));
crate::register_function!(
    Function::new("tan", 1, |a| a[0].tan(), d_tan).fold(fold_tan).latex_name("\\tan").smooth(tan_smooth)
);
crate::register_function!(
    Function::new("asin", 1, |a| a[0].asin(), d_asin)
        .fold(fold_asin)
        .latex_name("\\arcsin")
        .smooth(inside_unit)
);
crate::register_function!(
    Function::new("acos", 1, |a| a[0].acos(), d_acos).latex_name("\\arccos").smooth(inside_unit)
);
crate::register_function!(
    Function::new("atan", 1, |a| a[0].atan(), d_atan).fold(fold_atan).latex_name("\\arctan")
);
crate::register_function!(
    Function::new("atan2", 2, |a| a[0].atan2(a[1]), d_atan2)
        .fold(fold_atan2)
        .latex_name("\\operatorname{atan2}")
        .smooth(atan2_smooth)
);
crate::register_function!(Function::new("exp", 1, |a| a[0].exp(), d_exp).fold(fold_exp).latex_name("\\exp"));
crate::register_function!(
    Function::new("log", 1, |a| a[0].ln(), d_log).fold(fold_log).latex_name("\\log").smooth(positive)
);
crate::register_function!(
    Function::new("sqrt", 1, |a| a[0].sqrt(), d_sqrt).fold(fold_sqrt).latex_name("\\sqrt").smooth(positive)
);
crate::register_function!(
    Function::new("abs", 1, |a| a[0].abs(), d_abs)
        .c_name("fabs")
        .fold(fold_abs)
        .latex_name("\\left|")
        .smooth(nonzero)
);
crate::register_function!(
    Function::new("sign", 1, |a| sign_f64(a[0]), d_sign)
        .c_name("poincare_sign")
        .fold(fold_sign)
        .latex_name("\\operatorname{sign}")
        .smooth(nonzero)
);
crate::register_function!(
    Function::new("sinh", 1, |a| a[0].sinh(), d_sinh).fold(fold_sinh).latex_name("\\sinh")
);
crate::register_function!(
    Function::new("cosh", 1, |a| a[0].cosh(), d_cosh).fold(fold_cosh).latex_name("\\cosh")
);
crate::register_function!(
    Function::new("tanh", 1, |a| a[0].tanh(), d_tanh).fold(fold_tanh).latex_name("\\tanh")
);
