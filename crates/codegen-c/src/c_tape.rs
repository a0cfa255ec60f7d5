//! Printing a lowered tape as C99: one `const double` statement per operation, one function
//! per chunk.

use std::fmt::Write as _;

use crate::lower::{Chunk, Lowered, Op, Operand, PowTerm, powi_plan};

/// A C literal for `v` that reads back as exactly `v` (shortest round-trip digits).
pub(crate) fn c_literal(v: f64) -> String {
    if v.is_nan() {
        "NAN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "INFINITY".to_string() } else { "(-INFINITY)".to_string() }
    } else if v.is_sign_negative() {
        format!("({v:e})")
    } else {
        format!("{v:e}")
    }
}

/// How the tape's inputs and the surrounding function look in the generated C.
pub(crate) struct CFunctionShape<'a> {
    /// Prefix of the generated function names (`<prefix>_part<k>`, and `<prefix>` itself).
    pub name: &'a str,
    /// The parameters before `out`, such as `double t, const double *x`.
    pub params: &'a str,
    /// The same parameters as call arguments, such as `t, x`.
    pub args: &'a str,
    /// The C expression of tape input `i`.
    pub input: &'a dyn Fn(u32) -> String,
}

/// Prints `static void <name>(<params>, double *out)` computing every output of the tape,
/// preceded by one `static void <name>_part<k>` per chunk when there is more than one.
pub(crate) fn print_function(lowered: &Lowered, shape: &CFunctionShape<'_>) -> String {
    let mut s = String::new();
    if lowered.chunks.len() == 1 {
        let _ = writeln!(s, "static void {}({}, double *out)\n{{", shape.name, shape.params);
        print_chunk(&mut s, &lowered.chunks[0], shape);
        s.push_str("}\n");
        return s;
    }
    for (k, chunk) in lowered.chunks.iter().enumerate() {
        let _ =
            writeln!(s, "static void {}_part{k}({}, double *w, double *out)\n{{", shape.name, shape.params);
        print_chunk(&mut s, chunk, shape);
        s.push_str("}\n\n");
    }
    let _ = writeln!(s, "static void {}({}, double *out)\n{{", shape.name, shape.params);
    // The shared buffer lives on the stack of the caller of all parts: reentrant, and sized
    // by the number of values crossing a cut, not by the tape.
    let _ = writeln!(s, "    double w[{}];", lowered.n_shared.max(1));
    for k in 0..lowered.chunks.len() {
        let _ = writeln!(s, "    {}_part{k}({}, w, out);", shape.name, shape.args);
    }
    s.push_str("}\n");
    s
}

fn print_chunk(s: &mut String, chunk: &Chunk, shape: &CFunctionShape<'_>) {
    let operand = |o: Operand| match o {
        Operand::Const(v) => c_literal(v),
        Operand::Input(i) => (shape.input)(i),
        Operand::Local(k) => format!("t{k}"),
        Operand::Shared(i) => format!("w[{i}]"),
    };
    for st in &chunk.stmts {
        let t = format!("t{}", st.id);
        if let Op::Powi(a, n) = st.op {
            print_powi(s, &t, &operand(a), n);
        } else {
            let _ = writeln!(s, "    const double {t} = {};", op_expr(st.op, &operand));
        }
        if let Some(i) = st.shared {
            let _ = writeln!(s, "    w[{i}] = {t};");
        }
    }
    for o in &chunk.outputs {
        let _ = writeln!(s, "    out[{}] = {};", o.index, operand(o.value));
    }
}

/// The C expression of one operation. Integer powers are printed as products by
/// [`print_powi`]; here they fall back to the equivalent run-time helper.
fn op_expr(op: Op, operand: &impl Fn(Operand) -> String) -> String {
    match op {
        Op::Add(a, b) => format!("{} + {}", operand(a), operand(b)),
        Op::Sub(a, b) => format!("{} - {}", operand(a), operand(b)),
        Op::Mul(a, b) => format!("{} * {}", operand(a), operand(b)),
        Op::Div(a, b) => format!("{} / {}", operand(a), operand(b)),
        Op::Neg(a) => format!("-{}", operand(a)),
        Op::Square(a) => {
            let a = operand(a);
            format!("{a} * {a}")
        }
        Op::Powi(a, n) => format!("poincare_powi({}, {n})", operand(a)),
        Op::Pow(a, b) => format!("poincare_pow({}, {})", operand(a), operand(b)),
        Op::Sqrt(a) => format!("sqrt({})", operand(a)),
        Op::Call1(f, a) => format!("{}({})", f.get().c_name, operand(a)),
        Op::Call2(f, a, b) => format!("{}({}, {})", f.get().c_name, operand(a), operand(b)),
    }
}

/// Prints `a^n` as the products of binary powering (the exact operation sequence of the tape
/// interpreter), one statement each, the last one named `t`.
fn print_powi(s: &mut String, t: &str, base: &str, n: i32) {
    let (steps, result) = powi_plan(n);
    let (mut n_sq, mut n_part) = (0usize, 0usize);
    let name = |term: PowTerm| match term {
        PowTerm::Base => base.to_string(),
        PowTerm::Square(i) => format!("{t}_s{i}"),
        PowTerm::Partial(i) => format!("{t}_r{i}"),
    };
    for step in &steps {
        let dst = if step.is_square {
            n_sq += 1;
            name(PowTerm::Square(n_sq - 1))
        } else {
            n_part += 1;
            name(PowTerm::Partial(n_part - 1))
        };
        let _ = writeln!(s, "    const double {dst} = {} * {};", name(step.lhs), name(step.rhs));
    }
    let r = name(result);
    if n < 0 {
        let _ = writeln!(s, "    const double {t} = 1.0 / {r};");
    } else {
        let _ = writeln!(s, "    const double {t} = {r};");
    }
}
