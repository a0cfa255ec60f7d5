//! The LaTeX printer (math mode): `\frac{}{}` for quotients, `x^{2}`, `\sin\left(x\right)`,
//! Greek letters and subscripts for symbol names, `\partial` for derivatives.

use num_bigint::BigInt;

use crate::number::Number;
use crate::print::plain::{Prec, prec_of, split_fraction};
use crate::store::{Constant, Expr, Node};

/// Prints as LaTeX math.
///
/// Names are typeset like `theta2` → `\theta_{2}`, `x12` → `x_{12}`, `x_dot` → `x_{dot}`;
/// other multi-letter names upright (`\mathrm{vel}`).
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, to_latex};
/// let (x, theta) = (Expr::symbol("x"), Expr::symbol("theta1"));
/// assert_eq!(to_latex(theta.sin() / x.powi(2)), "\\frac{\\sin\\left(\\theta_{1}\\right)}{x^{2}}");
/// ```
pub fn to_latex(e: Expr) -> String {
    match e.node() {
        Node::Num(n) => number(n),
        Node::Const(Constant::Pi) => "\\pi".into(),
        Node::Const(Constant::E) => "e".into(),
        Node::Sym(name) => symbol(name),
        Node::Add(c, terms) => {
            let mut s = String::new();
            for (i, (k, t)) in terms.iter().enumerate() {
                let neg = k.is_negative();
                s.push_str(match (i, neg) {
                    (0, false) => "",
                    (0, true) => "-",
                    (_, false) => " + ",
                    (_, true) => " - ",
                });
                s.push_str(&to_latex(Expr::linear_combination([(
                    if neg { k.neg() } else { k.clone() },
                    *t,
                )])));
            }
            if !(c.is_zero() && c.is_exact()) {
                s.push_str(if c.is_negative() { " - " } else { " + " });
                s.push_str(&number(&if c.is_negative() { c.neg() } else { c.clone() }));
            }
            s
        }
        Node::Mul(c, fs) => product(c, fs),
        Node::Pow(b, p) => power(*b, *p),
        Node::Func(id, args) => {
            let f = id.get();
            match f.name {
                "abs" => format!("\\left|{}\\right|", arguments(args)),
                "sqrt" => format!("\\sqrt{{{}}}", arguments(args)),
                _ if f.latex_name.starts_with('\\') => {
                    format!("{}\\left({}\\right)", f.latex_name, arguments(args))
                }
                _ => format!("\\operatorname{{{}}}\\left({}\\right)", f.latex_name, arguments(args)),
            }
        }
        Node::Undef(name, args) => format!("{}\\left({}\\right)", symbol(name), arguments(args)),
        Node::Deriv(name, args, orders) => derivative(name, args, orders),
    }
}

fn arguments(args: &[Expr]) -> String {
    args.iter().map(|a| to_latex(*a)).collect::<Vec<_>>().join(", ")
}

fn wrapped(e: Expr, min: Prec) -> String {
    if prec_of(e) < min { format!("\\left({}\\right)", to_latex(e)) } else { to_latex(e) }
}

fn number(n: &Number) -> String {
    match n {
        Number::Float(x) if x.is_nan() => "\\mathrm{NaN}".into(),
        Number::Float(x) if x.is_infinite() => if *x < 0.0 { "-\\infty" } else { "\\infty" }.into(),
        Number::Float(x) => {
            let s = format!("{x:?}");
            match s.split_once('e') {
                Some((mantissa, exp)) => format!("{mantissa} \\cdot 10^{{{exp}}}"),
                None => s,
            }
        }
        _ => match n.numer_denom() {
            Some((p, q)) if !n.is_integer() => {
                let sign = if n.is_negative() { "-" } else { "" };
                format!("{sign}\\frac{{{}}}{{{q}}}", p.magnitude())
            }
            _ => n.to_string(),
        },
    }
}

/// `-\frac{p·num}{q·den}`, or a plain product when nothing is in the denominator.
fn product(c: &Number, fs: &[Expr]) -> String {
    let (num, den) = split_fraction(fs);
    let magnitude = if c.is_negative() { c.neg() } else { c.clone() };
    let (cn, cd) = match magnitude.numer_denom() {
        Some((n, q)) => (Number::from_bigint(n), Number::from_bigint(q)),
        None => (magnitude, Number::ONE),
    };
    let is_fraction = !den.is_empty() || !cd.is_one();
    // Inside `\frac` a lone sum needs no parentheses.
    let part_min = |count: usize| if count > 1 || !is_fraction { Prec::Product } else { Prec::Sum };
    let mut top: Vec<String> = Vec::new();
    if !cn.is_one() || num.is_empty() {
        top.push(number(&cn));
    }
    let min = part_min(top.len() + num.len());
    top.extend(num.iter().map(|f| wrapped(*f, min)));
    let mut bottom: Vec<String> = Vec::new();
    if !cd.is_one() {
        bottom.push(number(&cd));
    }
    let min = part_min(bottom.len() + den.len());
    bottom.extend(den.iter().map(|f| wrapped(*f, min)));
    let sign = if c.is_negative() { "-" } else { "" };
    // A number after a factor would read as a continuation of it: separate with `\cdot`.
    let join = |parts: &[String]| {
        let mut s = String::new();
        for (i, p) in parts.iter().enumerate() {
            if i > 0 {
                s.push_str(if p.starts_with(|c: char| c.is_ascii_digit()) { " \\cdot " } else { " " });
            }
            s.push_str(p);
        }
        s
    };
    if bottom.is_empty() {
        format!("{sign}{}", join(&top))
    } else {
        format!("{sign}\\frac{{{}}}{{{}}}", join(&top), join(&bottom))
    }
}

fn power(b: Expr, p: Expr) -> String {
    let exp = p.as_number();
    if let Some(n) = exp.filter(|n| n.is_negative()) {
        return format!("\\frac{{1}}{{{}}}", to_latex(b.pow(Expr::num(n.neg()))));
    }
    if let Some(n) = exp.filter(|n| n.is_exact() && !n.is_integer()) {
        // x^(1/q) as a root, x^(p/q) as a root raised to p.
        if let Some((num, den)) = n.numer_denom() {
            let index = if den == BigInt::from(2) { String::new() } else { format!("[{den}]") };
            let root = format!("\\sqrt{index}{{{}}}", to_latex(b));
            return if num == BigInt::from(1) { root } else { format!("\\left({root}\\right)^{{{num}}}") };
        }
    }
    let base = match b.node() {
        // `\sin\left(x\right)^{2}` is unambiguous; so are symbols and numbers.
        Node::Func(..) | Node::Undef(..) => to_latex(b),
        _ => wrapped(b, Prec::Atom),
    };
    format!("{base}^{{{}}}", to_latex(p))
}

const GREEK: [&str; 40] = [
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "vartheta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "varpi",
    "rho",
    "varrho",
    "sigma",
    "varsigma",
    "tau",
    "upsilon",
    "phi",
    "varphi",
    "chi",
    "psi",
    "omega",
    "Gamma",
    "Delta",
    "Theta",
    "Lambda",
    "Xi",
    "Pi",
    "Sigma",
    "Upsilon",
    "Phi",
    "Psi",
    "Omega",
];

/// `theta12` → `\theta_{12}`, `x_dot` → `x_{dot}`, `vel` → `\mathrm{vel}`; the names of
/// shared intermediates (`_1f`, see [`crate::Shared`]) → `\underline{s}_{1f}`.
fn symbol(name: &str) -> String {
    let serial = name.trim_start_matches('_');
    if serial.len() < name.len()
        && !serial.is_empty()
        && serial.bytes().all(|b| b.is_ascii_digit() || b.is_ascii_lowercase())
    {
        return format!("\\underline{{s}}_{{{serial}}}");
    }
    if let Some((base, sub)) = name.split_once('_').filter(|(b, s)| !b.is_empty() && !s.is_empty()) {
        return format!("{}_{{{}}}", symbol(base), symbol(sub));
    }
    let digits_at = name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (base, digits) = name.split_at(digits_at);
    let base_tex = if GREEK.contains(&base) {
        format!("\\{base}")
    } else if base.chars().count() <= 1 {
        base.replace('_', "\\_")
    } else {
        format!("\\mathrm{{{}}}", base.replace('_', "\\_"))
    };
    match (base.is_empty(), digits.is_empty()) {
        (_, true) => base_tex,
        (true, false) => digits.to_string(),
        (false, false) => format!("{base_tex}_{{{digits}}}"),
    }
}

/// `\frac{\partial^{3}}{\partial t^{2} \partial s} u\left(t, s\right)` when the arguments are
/// distinct symbols; otherwise in numbered slots evaluated at the arguments,
/// `\left.\frac{\partial}{\partial \xi_{1}} f\left(\xi_{1}\right)\right|_{\xi_{1}=2 t}`.
fn derivative(name: &str, args: &[Expr], orders: &[u32]) -> String {
    let distinct_symbols = args.iter().all(|a| a.as_symbol().is_some())
        && args.iter().enumerate().all(|(i, a)| !args[..i].contains(a));
    let vars: Vec<String> = if distinct_symbols {
        args.iter().map(|a| to_latex(*a)).collect()
    } else {
        (1..=args.len()).map(|i| format!("\\xi_{{{i}}}")).collect()
    };
    let total: u32 = orders.iter().sum();
    let top = if total == 1 { "\\partial".to_string() } else { format!("\\partial^{{{total}}}") };
    let bottom: Vec<String> = vars
        .iter()
        .zip(orders)
        .filter(|(_, k)| **k > 0)
        .map(|(v, k)| if *k == 1 { format!("\\partial {v}") } else { format!("\\partial {v}^{{{k}}}") })
        .collect();
    let body =
        format!("\\frac{{{top}}}{{{}}} {}\\left({}\\right)", bottom.join(" "), symbol(name), vars.join(", "));
    if distinct_symbols {
        return body;
    }
    let at: Vec<String> = vars.iter().zip(args).map(|(v, a)| format!("{v}={}", to_latex(*a))).collect();
    format!("\\left.{body}\\right|_{{{}}}", at.join(", "))
}
