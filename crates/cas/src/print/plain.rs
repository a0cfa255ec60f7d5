//! The plain printer: conventional syntax that [`crate::parse`] reads back to the same
//! expression, and that SymPy's `parse_expr(..., transformations=convert_xor)` reads.

use std::fmt::{self, Write};

use crate::number::{Number, write_float};
use crate::store::{Constant, Expr, Node};

/// Binding strength of what was printed, to decide parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Prec {
    Sum = 1,
    Product = 2,
    Power = 3,
    Atom = 4,
}

/// Prints in plain syntax.
pub fn to_plain(e: Expr) -> String {
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = write_expr(&mut s, e);
    s
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        write_expr(&mut s, *self)?;
        f.write_str(&s)
    }
}

pub(crate) fn prec_of(e: Expr) -> Prec {
    match e.node() {
        Node::Add(..) => Prec::Sum,
        Node::Mul(..) => Prec::Product,
        Node::Num(n) => {
            if n.is_negative() || (n.is_exact() && !n.is_integer()) {
                Prec::Product
            } else {
                Prec::Atom
            }
        }
        Node::Pow(_, p) => {
            if p.as_number().is_some_and(|n| n.is_negative()) {
                Prec::Product
            } else {
                Prec::Power
            }
        }
        _ => Prec::Atom,
    }
}

fn write_wrapped(s: &mut String, e: Expr, min: Prec) -> fmt::Result {
    if prec_of(e) < min {
        s.push('(');
        write_expr(s, e)?;
        s.push(')');
        Ok(())
    } else {
        write_expr(s, e)
    }
}

fn write_expr(s: &mut String, e: Expr) -> fmt::Result {
    match e.node() {
        Node::Num(n) => write_number(s, n),
        Node::Const(Constant::Pi) => s.write_str("pi"),
        Node::Const(Constant::E) => s.write_str("E"),
        Node::Sym(name) => s.write_str(name),
        Node::Add(c, terms) => {
            for (i, (k, t)) in terms.iter().enumerate() {
                let neg = k.is_negative();
                if i > 0 {
                    s.push_str(if neg { " - " } else { " + " });
                } else if neg {
                    s.push('-');
                }
                let kk = if neg { k.neg() } else { k.clone() };
                write_expr(s, Expr::linear_combination([(kk, *t)]))?;
            }
            if !(c.is_zero() && c.is_exact()) {
                s.push_str(if c.is_negative() { " - " } else { " + " });
                write_number(s, &if c.is_negative() { c.neg() } else { c.clone() })?;
            }
            Ok(())
        }
        Node::Mul(c, fs) => write_product(s, c, fs),
        Node::Pow(b, p) => {
            if let Some(n) = p.as_number().filter(|n| n.is_negative()) {
                s.push_str("1/");
                let inv = b.pow(Expr::num(n.neg()));
                return write_wrapped(s, inv, Prec::Power);
            }
            write_wrapped(s, *b, Prec::Atom)?;
            s.push('^');
            write_wrapped(s, *p, Prec::Atom)
        }
        Node::Func(id, args) => write_call(s, id.name(), args),
        Node::Undef(name, args) => write_call(s, name, args),
        Node::Deriv(name, args, orders) => write_derivative(s, name, args, orders),
    }
}

fn write_number(s: &mut String, n: &Number) -> fmt::Result {
    match n {
        Number::Float(x) => write_float(s, *x),
        _ => write!(s, "{n}"),
    }
}

fn write_call(s: &mut String, name: &str, args: &[Expr]) -> fmt::Result {
    s.push_str(name);
    s.push('(');
    for (i, a) in args.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        write_expr(s, *a)?;
    }
    s.push(')');
    Ok(())
}

/// `Derivative(f(t), t, t)` when the arguments are distinct symbols (SymPy's form); otherwise
/// `Subs(Derivative(f(_a1, _a2), _a1), (_a1, _a2), (args…))`.
fn write_derivative(s: &mut String, name: &str, args: &[Expr], orders: &[u32]) -> fmt::Result {
    let distinct_symbols = args.iter().all(|a| a.as_symbol().is_some()) && {
        let mut v = args.to_vec();
        v.sort();
        v.dedup();
        v.len() == args.len()
    };
    let vars: Vec<String> = if distinct_symbols {
        args.iter().map(|a| a.to_string()).collect()
    } else {
        (1..=args.len()).map(|i| format!("_a{i}")).collect()
    };
    if !distinct_symbols {
        s.push_str("Subs(");
    }
    write!(s, "Derivative({name}({})", vars.join(", "))?;
    for (v, k) in vars.iter().zip(orders) {
        for _ in 0..*k {
            write!(s, ", {v}")?;
        }
    }
    s.push(')');
    if !distinct_symbols {
        write!(s, ", ({},), (", vars.join(", "))?;
        for (i, a) in args.iter().enumerate() {
            if i > 0 {
                s.push_str(", ");
            }
            write_expr(s, *a)?;
        }
        s.push_str(",))");
    }
    Ok(())
}

/// Splits a product into numerator and denominator factor lists (negative exponents below).
pub(crate) fn split_fraction(fs: &[Expr]) -> (Vec<Expr>, Vec<Expr>) {
    let mut num = Vec::new();
    let mut den = Vec::new();
    for f in fs {
        match f.node() {
            Node::Pow(b, p) if p.as_number().is_some_and(|n| n.is_negative()) => {
                let n = p.as_number().map(|n| n.neg()).unwrap_or_default();
                den.push(b.pow(Expr::num(n)));
            }
            _ => num.push(*f),
        }
    }
    (num, den)
}

fn write_product(s: &mut String, c: &Number, fs: &[Expr]) -> fmt::Result {
    let (num, den) = split_fraction(fs);
    let mut c = c.clone();
    if c.is_negative() {
        s.push('-');
        c = c.neg();
    }
    // Exact rational coefficient p/q: p joins the numerator, q the denominator.
    let (cn, cd) = match c.numer_denom() {
        Some((n, d)) => (Number::from_bigint(n), Number::from_bigint(d)),
        None => (c.clone(), Number::ONE),
    };
    let mut first = true;
    if !cn.is_one() || num.is_empty() {
        write_number(s, &cn)?;
        first = false;
    }
    for f in &num {
        if !first {
            s.push('*');
        }
        first = false;
        write_wrapped(s, *f, Prec::Power)?;
    }
    let den_count = den.len() + usize::from(!cd.is_one());
    if den_count > 0 {
        s.push('/');
        if den_count > 1 {
            s.push('(');
        }
        let mut first = true;
        if !cd.is_one() {
            write_number(s, &cd)?;
            first = false;
        }
        for f in &den {
            if !first {
                s.push('*');
            }
            first = false;
            write_wrapped(s, *f, Prec::Power)?;
        }
        if den_count > 1 {
            s.push(')');
        }
    }
    Ok(())
}
