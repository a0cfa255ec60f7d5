//! The C99 printer, and the infix fold it shares with the MATLAB printer.
//!
//! The fold handles sums, products and calls the same way for both languages (negative terms
//! as subtraction, negative powers in a denominator); a [`Dialect`] decides how numbers,
//! constants, names and powers are spelled.

use crate::error::CasError;
use crate::function::Function;
use crate::number::Number;
use crate::print::plain::{Prec, split_fraction};
use crate::store::{Constant, Expr, Node};

/// C definitions that code printed by [`to_c`] relies on besides `<math.h>`: the sign
/// function `poincare_sign` (−1, 0 or 1; NaN for NaN, as the engine's `sign`). Emit it once
/// before the generated functions.
pub const C_PRELUDE: &str = "\
#include <math.h>

/* Sign of x: -1.0, 0.0 or 1.0 (NaN stays NaN). */
static inline double poincare_sign(double x) {
    return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : x);
}
";

/// Integer powers up to this exponent are written as repeated multiplication.
const MAX_UNROLLED_POWER: i64 = 64;

/// Prints as a C99 `double` expression (functions from `<math.h>` and [`C_PRELUDE`]).
///
/// Integer powers become multiplications (`x*x*x`, `1.0/(x*x)`), `^(1/2)` becomes `sqrt`,
/// other powers `pow(a, b)`; every literal is a `double` literal, so no integer division can
/// happen.
///
/// # Errors
/// [`CasError::Unprintable`] for an undefined function, a derivative node, or a symbol that is
/// not a C identifier.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, to_c};
/// let x = Expr::symbol("x");
/// assert_eq!(to_c(x.powi(3) / 3 - x.abs()).unwrap(), "-fabs(x) + x*x*x/3.0");
/// ```
pub fn to_c(e: Expr) -> Result<String, CasError> {
    infix(&C, e).map(|p| p.text)
}

/// Printed text with the binding strength of its outermost operator.
pub(super) struct Printed {
    pub(super) text: String,
    pub(super) prec: Prec,
}

impl Printed {
    pub(super) fn new(text: impl Into<String>, prec: Prec) -> Self {
        Printed { text: text.into(), prec }
    }

    /// The text, parenthesized when it binds more loosely than `min`.
    pub(super) fn at_least(self, min: Prec) -> String {
        if self.prec < min { format!("({})", self.text) } else { self.text }
    }
}

/// How a language spells the parts the shared fold does not decide.
pub(super) trait Dialect {
    /// Language name, for error messages.
    const TARGET: &'static str;
    /// A number (possibly negative).
    fn number(&self, n: &Number) -> Printed;
    /// A named constant.
    fn constant(&self, c: Constant) -> Printed;
    /// Whether `name` can be used as a variable name.
    fn is_identifier(&self, name: &str) -> bool;
    /// The spelling of a registered function.
    fn function_name(&self, f: &'static Function) -> &'static str;
    /// `b ^ p`.
    fn power(&self, b: Expr, p: Expr) -> Result<Printed, CasError>;
}

/// The shared fold: prints `e` in dialect `d`.
pub(super) fn infix<D: Dialect>(d: &D, e: Expr) -> Result<Printed, CasError> {
    match e.node() {
        Node::Num(n) => Ok(d.number(n)),
        Node::Const(c) => Ok(d.constant(*c)),
        Node::Sym(name) if d.is_identifier(name) => Ok(Printed::new(&**name, Prec::Atom)),
        Node::Sym(name) => Err(unprintable::<D>(format!("symbol `{name}`"))),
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
                let magnitude = Expr::linear_combination([(if neg { k.neg() } else { k.clone() }, *t)]);
                s.push_str(&infix(d, magnitude)?.at_least(Prec::Product));
            }
            if !(c.is_zero() && c.is_exact()) {
                s.push_str(if c.is_negative() { " - " } else { " + " });
                s.push_str(
                    &d.number(&if c.is_negative() { c.neg() } else { c.clone() }).at_least(Prec::Product),
                );
            }
            Ok(Printed::new(s, Prec::Sum))
        }
        Node::Mul(c, fs) => product(d, c, fs),
        Node::Pow(b, p) => d.power(*b, *p),
        Node::Func(id, args) => call(d, d.function_name(id.get()), args),
        Node::Undef(name, _) => Err(unprintable::<D>(format!("undefined function `{name}`"))),
        Node::Deriv(name, _, _) => Err(unprintable::<D>(format!("derivative of `{name}`"))),
    }
}

pub(super) fn unprintable<D: Dialect>(what: String) -> CasError {
    CasError::Unprintable { target: D::TARGET, what }
}

/// `name(a, b)`.
pub(super) fn call<D: Dialect>(d: &D, name: &str, args: &[Expr]) -> Result<Printed, CasError> {
    let args: Vec<String> = args.iter().map(|a| infix(d, *a).map(|p| p.text)).collect::<Result<_, _>>()?;
    Ok(Printed::new(format!("{name}({})", args.join(", ")), Prec::Atom))
}

/// `c·Π fᵢ` as `-p*f1*f2/(q*g1)`: the sign first, then the numerator (with the coefficient's
/// numerator), then the denominator (negative powers, the coefficient's denominator).
fn product<D: Dialect>(d: &D, c: &Number, fs: &[Expr]) -> Result<Printed, CasError> {
    let (num, den) = split_fraction(fs);
    let magnitude = if c.is_negative() { c.neg() } else { c.clone() };
    let (cn, cd) = match magnitude.numer_denom() {
        Some((n, q)) => (Number::from_bigint(n), Number::from_bigint(q)),
        None => (magnitude, Number::ONE),
    };
    let mut top: Vec<String> = Vec::new();
    if !cn.is_one() || num.is_empty() {
        top.push(d.number(&cn).at_least(Prec::Product));
    }
    for f in &num {
        top.push(infix(d, *f)?.at_least(Prec::Product));
    }
    let mut bottom: Vec<Printed> = Vec::new();
    if !cd.is_one() {
        bottom.push(d.number(&cd));
    }
    for f in &den {
        bottom.push(infix(d, *f)?);
    }
    let mut s = String::new();
    if c.is_negative() {
        s.push('-');
    }
    s.push_str(&top.join("*"));
    match bottom.len() {
        0 => {}
        1 => {
            s.push('/');
            s.extend(bottom.pop().map(|p| p.at_least(Prec::Power)));
        }
        _ => {
            let parts: Vec<String> = bottom.into_iter().map(|p| p.at_least(Prec::Product)).collect();
            s.push_str(&format!("/({})", parts.join("*")));
        }
    }
    // Canonical products have a coefficient other than one or at least two factors, so the
    // text always has an operator.
    Ok(Printed::new(s, Prec::Product))
}

struct C;

/// `{:?}` of an `f64` reads back to the same double and always has a `.` or an exponent.
fn c_double(x: f64) -> Printed {
    let text = if x.is_nan() {
        "NAN".to_string()
    } else if x.is_infinite() {
        if x < 0.0 { "-INFINITY" } else { "INFINITY" }.to_string()
    } else {
        format!("{x:?}")
    };
    let prec = if text.starts_with('-') { Prec::Product } else { Prec::Atom };
    Printed::new(text, prec)
}

impl Dialect for C {
    const TARGET: &'static str = "C";

    fn number(&self, n: &Number) -> Printed {
        match (n, n.numer_denom()) {
            (Number::Float(x), _) => c_double(*x),
            (_, Some((p, _))) if n.is_integer() => {
                let prec = if n.is_negative() { Prec::Product } else { Prec::Atom };
                Printed::new(format!("{p}.0"), prec)
            }
            (_, Some((p, q))) => Printed::new(format!("({p}.0/{q}.0)"), Prec::Atom),
            (_, None) => c_double(n.to_f64()),
        }
    }

    fn constant(&self, c: Constant) -> Printed {
        c_double(c.value())
    }

    fn is_identifier(&self, name: &str) -> bool {
        let mut chars = name.chars();
        chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    }

    fn function_name(&self, f: &'static Function) -> &'static str {
        f.c_name
    }

    fn power(&self, b: Expr, p: Expr) -> Result<Printed, CasError> {
        if *b.node() == Node::Const(Constant::E) {
            return call(self, "exp", &[p]);
        }
        let exp = p.as_number();
        if let Some(k) = exp.and_then(Number::as_i64).filter(|k| k.abs() <= MAX_UNROLLED_POWER) {
            let factor = infix(self, b)?.at_least(Prec::Atom);
            let chain = vec![factor; k.unsigned_abs() as usize].join("*");
            return Ok(match (k < 0, k.abs() > 1) {
                (false, _) => Printed::new(chain, Prec::Product),
                (true, false) => Printed::new(format!("1.0/{chain}"), Prec::Product),
                (true, true) => Printed::new(format!("1.0/({chain})"), Prec::Product),
            });
        }
        let half = Number::rational(1, 2);
        if exp.is_some_and(|n| Some(n) == half.as_ref()) {
            return call(self, "sqrt", &[b]);
        }
        if exp.is_some_and(|n| Some(n.neg()) == half) {
            return Ok(Printed::new(format!("1.0/{}", call(self, "sqrt", &[b])?.text), Prec::Product));
        }
        let args = [infix(self, b)?.text, infix(self, p)?.text];
        Ok(Printed::new(format!("pow({}, {})", args[0], args[1]), Prec::Atom))
    }
}
