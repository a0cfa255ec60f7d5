//! The MATLAB/Octave printer: scalar syntax, through the infix fold shared with C.

use crate::error::CasError;
use crate::function::Function;
use crate::number::Number;
use crate::print::c::{Dialect, Printed, call, infix};
use crate::print::plain::Prec;
use crate::store::{Constant, Expr, Node};

/// Prints as a scalar MATLAB/Octave expression (`x^2`, `sqrt(x)`, `abs(x)`, `pi`).
///
/// # Errors
/// [`CasError::Unprintable`] for an undefined function, a derivative node, or a symbol that is
/// not a MATLAB identifier (MATLAB names start with a letter).
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, to_matlab};
/// let x = Expr::symbol("x");
/// assert_eq!(to_matlab(x.powi(2) / 3 - Expr::pi() * x.sin()).unwrap(), "x^2/3 - pi*sin(x)");
/// ```
pub fn to_matlab(e: Expr) -> Result<String, CasError> {
    infix(&Matlab, e).map(|p| p.text)
}

struct Matlab;

fn double(x: f64) -> Printed {
    let text = if x.is_nan() {
        "NaN".to_string()
    } else if x.is_infinite() {
        if x < 0.0 { "-Inf" } else { "Inf" }.to_string()
    } else {
        // `{:?}` reads back to the same double: `0.1`, `1e-7`.
        format!("{x:?}")
    };
    let prec = if text.starts_with('-') { Prec::Product } else { Prec::Atom };
    Printed::new(text, prec)
}

impl Dialect for Matlab {
    const TARGET: &'static str = "MATLAB";

    fn number(&self, n: &Number) -> Printed {
        match n {
            Number::Float(x) => double(*x),
            // MATLAB numbers are doubles: `1/3` is the nearest double of one third.
            _ => {
                let prec = if n.is_negative() || !n.is_integer() { Prec::Product } else { Prec::Atom };
                Printed::new(n.to_string(), prec)
            }
        }
    }

    fn constant(&self, c: Constant) -> Printed {
        match c {
            Constant::Pi => Printed::new("pi", Prec::Atom),
            Constant::E => Printed::new("exp(1)", Prec::Atom),
        }
    }

    fn is_identifier(&self, name: &str) -> bool {
        let mut chars = name.chars();
        chars.next().is_some_and(|c| c.is_ascii_alphabetic())
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    }

    fn function_name(&self, f: &'static Function) -> &'static str {
        f.matlab_name
    }

    /// `^` is left-associative and binds tighter than unary minus in MATLAB, so the base and
    /// the exponent are parenthesized unless they are atoms.
    fn power(&self, b: Expr, p: Expr) -> Result<Printed, CasError> {
        let exp = p.as_number();
        if let Some(n) = exp.filter(|n| n.is_negative()) {
            let inverse = infix(self, b.pow(Expr::num(n.neg())))?.at_least(Prec::Power);
            return Ok(Printed::new(format!("1/{inverse}"), Prec::Product));
        }
        if exp.is_some_and(|n| Some(n) == Number::rational(1, 2).as_ref()) {
            return call(self, "sqrt", &[b]);
        }
        if *b.node() == Node::Const(Constant::E) {
            return call(self, "exp", &[p]);
        }
        let base = infix(self, b)?.at_least(Prec::Atom);
        let exponent = infix(self, p)?.at_least(Prec::Atom);
        Ok(Printed::new(format!("{base}^{exponent}"), Prec::Power))
    }
}
