//! Printing a lowered tape as Fortran 90 subroutines (the analogue of [`crate::c_tape`]).

use std::fmt::Write as _;

use poincare_cas::FuncId;

use crate::error::CodegenError;
use crate::lower::{Chunk, Lowered, Op, Operand, PowTerm, powi_plan};

/// A double-precision Fortran literal for `v` with round-trip digits (`1.5d0`).
pub(crate) fn f90_literal(v: f64) -> String {
    if v.is_nan() {
        "ieee_value(0.0_dp, ieee_quiet_nan)".to_string()
    } else if v.is_infinite() {
        let which = if v > 0.0 { "ieee_positive_inf" } else { "ieee_negative_inf" };
        format!("ieee_value(0.0_dp, {which})")
    } else {
        let s = format!("{v:e}").replace('e', "d");
        if v.is_sign_negative() { format!("({s})") } else { s }
    }
}

/// The Fortran spelling of a registered function, or an error for one with none.
fn f90_function(f: FuncId) -> Result<&'static str, CodegenError> {
    let name = f.name();
    Ok(match name {
        "sin" | "cos" | "tan" | "asin" | "acos" | "atan" | "atan2" | "exp" | "log" | "sqrt" | "abs"
        | "sinh" | "cosh" | "tanh" => name,
        "sign" => "poincare_sign",
        _ => return Err(CodegenError::UnsupportedFunction { name: name.to_string(), language: "Fortran" }),
    })
}

/// How tape inputs look inside the generated subroutines.
pub(crate) struct F90Shape<'a> {
    /// Name of the subroutine computing all outputs (parts are `<name>_part<k>`).
    pub name: &'a str,
    /// Dummy arguments before `out`, such as `t, x, u, p`.
    pub args: &'a str,
    /// Their declarations, one per line.
    pub decls: &'a str,
    /// The Fortran expression of tape input `i`.
    pub input: &'a dyn Fn(u32) -> String,
}

/// Prints `subroutine <name>(<args>, out)` (and its parts when the tape was split).
pub(crate) fn print_subroutines(lowered: &Lowered, shape: &F90Shape<'_>) -> Result<String, CodegenError> {
    let mut s = String::new();
    let single = lowered.chunks.len() == 1;
    if !single {
        for (k, chunk) in lowered.chunks.iter().enumerate() {
            let _ = writeln!(s, "  subroutine {}_part{k}({}, w, out)", shape.name, shape.args);
            s.push_str(shape.decls);
            s.push_str("    real(dp), intent(inout) :: w(*)\n");
            s.push_str("    real(dp), intent(inout) :: out(*)\n");
            print_chunk(&mut s, chunk, shape)?;
            let _ = writeln!(s, "  end subroutine {}_part{k}\n", shape.name);
        }
    }
    let _ = writeln!(s, "  subroutine {}({}, out)", shape.name, shape.args);
    s.push_str(shape.decls);
    s.push_str("    real(dp), intent(inout) :: out(*)\n");
    if single {
        print_chunk(&mut s, &lowered.chunks[0], shape)?;
    } else {
        let _ = writeln!(s, "    real(dp) :: w({})", lowered.n_shared.max(1));
        for k in 0..lowered.chunks.len() {
            let _ = writeln!(s, "    call {}_part{k}({}, w, out)", shape.name, shape.args);
        }
    }
    let _ = writeln!(s, "  end subroutine {}", shape.name);
    Ok(s)
}

fn print_chunk(s: &mut String, chunk: &Chunk, shape: &F90Shape<'_>) -> Result<(), CodegenError> {
    let operand = |o: Operand| match o {
        Operand::Const(v) => f90_literal(v),
        Operand::Input(i) => (shape.input)(i),
        Operand::Local(k) => format!("t{k}"),
        Operand::Shared(i) => format!("w({})", i + 1),
    };
    let mut locals: Vec<String> = Vec::new();
    let mut body = String::new();
    for st in &chunk.stmts {
        let t = format!("t{}", st.id);
        if let Op::Powi(a, n) = st.op {
            print_powi(&mut body, &mut locals, &t, &operand(a), n);
        } else {
            let rhs = match st.op {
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
                Op::Call1(f, a) => format!("{}({})", f90_function(f)?, operand(a)),
                Op::Call2(f, a, b) => format!("{}({}, {})", f90_function(f)?, operand(a), operand(b)),
            };
            let _ = writeln!(body, "    {t} = {rhs}");
            locals.push(t.clone());
        }
        if let Some(i) = st.shared {
            let _ = writeln!(body, "    w({}) = {t}", i + 1);
        }
    }
    for o in &chunk.outputs {
        let _ = writeln!(body, "    out({}) = {}", o.index + 1, operand(o.value));
    }
    // Declarations come first in Fortran; a few names per line keeps lines short.
    for names in locals.chunks(8) {
        let _ = writeln!(s, "    real(dp) :: {}", names.join(", "));
    }
    s.push_str(&body);
    Ok(())
}

fn print_powi(s: &mut String, locals: &mut Vec<String>, t: &str, base: &str, n: i32) {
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
        let _ = writeln!(s, "    {dst} = {} * {}", name(step.lhs), name(step.rhs));
        locals.push(dst);
    }
    let r = name(result);
    if n < 0 {
        let _ = writeln!(s, "    {t} = 1.0_dp / {r}");
    } else {
        let _ = writeln!(s, "    {t} = {r}");
    }
    locals.push(t.to_string());
}
