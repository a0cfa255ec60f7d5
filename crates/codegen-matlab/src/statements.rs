//! The CSE'd tape as MATLAB statements over a slot vector `s`, split into sub-functions and
//! files when large.

use std::fmt::Write;

use poincare_cas::{Instr, Tape};

use crate::files::MatlabFiles;

/// Instructions per sub-function: keeps each function small enough for MATLAB's parser and JIT.
pub(crate) const CHUNK: usize = 2000;
/// Sub-functions kept as local functions of the main file; later ones go to files of their own.
pub(crate) const LOCAL_PARTS: usize = 25;

/// The statements computing a tape, ready to be placed in a function body.
pub(crate) struct TapeCode {
    /// Lines of the main function body (allocation of `s`, inline statements or part calls).
    pub body: String,
    /// Local functions to append to the main file.
    pub local_functions: String,
    /// Files of their own for parts beyond [`LOCAL_PARTS`].
    pub extra_files: MatlabFiles,
}

fn number(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "Inf".into() } else { "-Inf".into() }
    } else {
        format!("{x:?}")
    }
}

fn statement(i: &Instr) -> String {
    let s = |k: u32| format!("s({})", k + 1);
    let rhs = match *i {
        Instr::Const { value, .. } => number(value),
        Instr::Input { index, .. } => format!("in({})", index + 1),
        Instr::Add { a, b, .. } => format!("{} + {}", s(a), s(b)),
        Instr::Sub { a, b, .. } => format!("{} - {}", s(a), s(b)),
        Instr::Mul { a, b, .. } => format!("{} * {}", s(a), s(b)),
        Instr::Div { a, b, .. } => format!("{} / {}", s(a), s(b)),
        Instr::Neg { a, .. } => format!("-{}", s(a)),
        Instr::Square { a, .. } => format!("{0} * {0}", s(a)),
        Instr::Powi { a, n, .. } => format!("{}^({n})", s(a)),
        Instr::Pow { a, b, .. } => format!("{}^{}", s(a), s(b)),
        Instr::Sqrt { a, .. } => format!("sqrt({})", s(a)),
        Instr::Call1 { f, a, .. } => format!("{}({})", f.get().matlab_name, s(a)),
        Instr::Call2 { f, a, b, .. } => format!("{}({}, {})", f.get().matlab_name, s(a), s(b)),
    };
    format!("{} = {rhs};\n", s(i.dst()))
}

/// Writes `tape` for a function named `fname` whose input vector is the variable `in`.
pub(crate) fn tape_code(tape: &Tape, fname: &str) -> TapeCode {
    let mut body = format!("s = zeros({}, 1);\n", tape.scratch_len().max(1));
    let mut local_functions = String::new();
    let mut extra_files = MatlabFiles::default();
    let instrs = tape.instrs();
    if instrs.len() <= CHUNK {
        instrs.iter().for_each(|i| body.push_str(&statement(i)));
        return TapeCode { body, local_functions, extra_files };
    }
    for (k, chunk) in instrs.chunks(CHUNK).enumerate() {
        let part = format!("{fname}_part{}", k + 1);
        let _ = writeln!(body, "s = {part}(s, in);");
        let mut f = format!(
            "function s = {part}(s, in)\n% Part {} of {fname}: tape instructions {}..{}.\n",
            k + 1,
            k * CHUNK + 1,
            k * CHUNK + chunk.len()
        );
        chunk.iter().for_each(|i| f.push_str(&statement(i)));
        f.push_str("end\n");
        if k < LOCAL_PARTS {
            local_functions.push('\n');
            local_functions.push_str(&f);
        } else {
            extra_files.push(format!("{part}.m"), f);
        }
    }
    TapeCode { body, local_functions, extra_files }
}
