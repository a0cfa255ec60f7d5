//! Numeric tapes: expressions compiled to straight-line code over `f64` slots.
//!
//! [`Tape::compile`] lowers the expression DAG of several outputs to one list of [`Instr`]s
//! with common subexpressions computed once, then assigns the values to a small number of
//! scratch slots by liveness. [`Tape::eval`] interprets the list; a JIT can translate it
//! one instruction at a time. The format below is stable.
//!
//! The semantics of the instructions are given with [`Instr`].
//!
//! # Example
//! ```
//! use poincare_cas::{Expr, Tape};
//!
//! let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
//! let s = (x * y).sin();
//! let tape = Tape::compile(&[s + x, s * y], &[x, y]).unwrap();
//! let mut scratch = vec![0.0; tape.scratch_len()];
//! let mut out = [0.0; 2];
//! tape.eval(&[1.0, 2.0], &mut scratch, &mut out).unwrap();
//! assert_eq!(out, [2f64.sin() + 1.0, 2f64.sin() * 2.0]);
//! ```

mod build;
mod interp;

pub use interp::powi_f64;

use crate::error::CasError;
use crate::function::FuncId;
use crate::store::Expr;

/// One tape instruction. Every instruction writes slot `dst`; the other `u32` fields are the
/// slots of its operands.
///
/// # Semantics
///
/// Every instruction writes the slot `dst`; operands name slots written earlier. Reading all
/// operands before writing `dst` is required (a `dst` may equal an operand).
///
/// - `Add`, `Sub`, `Mul`, `Div`, `Neg`, `Sqrt`: the IEEE-754 operations; `Square` is `a * a`.
/// - `Powi { n }` is [`powi_f64`]: binary powering from the lowest bit (`r = 1; p = a; for each
///   bit of |n| from the lowest: if set, r = r * p; if higher bits remain, p = p * p`), then
///   `1 / r` when `n < 0`. This is the rule of `f64::powi` at run time (and so of
///   [`crate::pow_f64`] for integer exponents up to 64); a JIT must emit the same sequence.
/// - `Pow` is [`crate::pow_f64`] (the exponent is only known at run time).
/// - `Call1`/`Call2` call the registered function's `eval`.
///
/// NaN and infinities propagate as in IEEE arithmetic; evaluation never panics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    /// `dst = value`.
    Const {
        /// Destination slot.
        dst: u32,
        /// The constant.
        value: f64,
    },
    /// `dst = inputs[index]`.
    Input {
        /// Destination slot.
        dst: u32,
        /// Position in the input vector (and in [`Tape::inputs`]).
        index: u32,
    },
    /// `dst = a + b`.
    Add {
        /// Destination slot.
        dst: u32,
        /// Left operand slot.
        a: u32,
        /// Right operand slot.
        b: u32,
    },
    /// `dst = a - b`.
    Sub {
        /// Destination slot.
        dst: u32,
        /// Left operand slot.
        a: u32,
        /// Right operand slot.
        b: u32,
    },
    /// `dst = a * b`.
    Mul {
        /// Destination slot.
        dst: u32,
        /// Left operand slot.
        a: u32,
        /// Right operand slot.
        b: u32,
    },
    /// `dst = a / b`.
    Div {
        /// Destination slot.
        dst: u32,
        /// Numerator slot.
        a: u32,
        /// Denominator slot.
        b: u32,
    },
    /// `dst = -a`.
    Neg {
        /// Destination slot.
        dst: u32,
        /// Operand slot.
        a: u32,
    },
    /// `dst = a * a`.
    Square {
        /// Destination slot.
        dst: u32,
        /// Operand slot.
        a: u32,
    },
    /// `dst = a ^ n` by [`powi_f64`].
    Powi {
        /// Destination slot.
        dst: u32,
        /// Base slot.
        a: u32,
        /// The integer exponent (never 0, 1 or 2; `|n| <= 64`).
        n: i32,
    },
    /// `dst = a ^ b` by [`crate::pow_f64`].
    Pow {
        /// Destination slot.
        dst: u32,
        /// Base slot.
        a: u32,
        /// Exponent slot.
        b: u32,
    },
    /// `dst = sqrt(a)`.
    Sqrt {
        /// Destination slot.
        dst: u32,
        /// Operand slot.
        a: u32,
    },
    /// `dst = f(a)` for a registered one-argument function.
    Call1 {
        /// Destination slot.
        dst: u32,
        /// The function.
        f: FuncId,
        /// Argument slot.
        a: u32,
    },
    /// `dst = f(a, b)` for a registered two-argument function.
    Call2 {
        /// Destination slot.
        dst: u32,
        /// The function.
        f: FuncId,
        /// First argument slot.
        a: u32,
        /// Second argument slot.
        b: u32,
    },
}

impl Instr {
    /// The slot the instruction writes.
    pub fn dst(&self) -> u32 {
        let mut copy = *self;
        *copy.dst_mut()
    }

    /// The destination slot, for rewriting.
    pub(crate) fn dst_mut(&mut self) -> &mut u32 {
        match self {
            Instr::Const { dst, .. }
            | Instr::Input { dst, .. }
            | Instr::Add { dst, .. }
            | Instr::Sub { dst, .. }
            | Instr::Mul { dst, .. }
            | Instr::Div { dst, .. }
            | Instr::Neg { dst, .. }
            | Instr::Square { dst, .. }
            | Instr::Powi { dst, .. }
            | Instr::Pow { dst, .. }
            | Instr::Sqrt { dst, .. }
            | Instr::Call1 { dst, .. }
            | Instr::Call2 { dst, .. } => dst,
        }
    }

    /// The operand slots, in order (none for `Const` and `Input`).
    pub fn operands(&self) -> impl Iterator<Item = u32> + use<> {
        let (ops, n) = match *self {
            Instr::Const { .. } | Instr::Input { .. } => ([0, 0], 0),
            Instr::Neg { a, .. }
            | Instr::Square { a, .. }
            | Instr::Powi { a, .. }
            | Instr::Sqrt { a, .. }
            | Instr::Call1 { a, .. } => ([a, 0], 1),
            Instr::Add { a, b, .. }
            | Instr::Sub { a, b, .. }
            | Instr::Mul { a, b, .. }
            | Instr::Div { a, b, .. }
            | Instr::Pow { a, b, .. }
            | Instr::Call2 { a, b, .. } => ([a, b], 2),
        };
        ops.into_iter().take(n)
    }

    /// Whether this is an arithmetic or function instruction (not `Const` or `Input`).
    pub fn is_op(&self) -> bool {
        !matches!(self, Instr::Const { .. } | Instr::Input { .. })
    }

    /// The same instruction with `dst` and every operand renamed by `f`.
    pub(crate) fn map_slots(self, mut f: impl FnMut(u32) -> u32) -> Instr {
        match self {
            Instr::Const { dst, value } => Instr::Const { dst: f(dst), value },
            Instr::Input { dst, index } => Instr::Input { dst: f(dst), index },
            Instr::Add { dst, a, b } => Instr::Add { dst: f(dst), a: f(a), b: f(b) },
            Instr::Sub { dst, a, b } => Instr::Sub { dst: f(dst), a: f(a), b: f(b) },
            Instr::Mul { dst, a, b } => Instr::Mul { dst: f(dst), a: f(a), b: f(b) },
            Instr::Div { dst, a, b } => Instr::Div { dst: f(dst), a: f(a), b: f(b) },
            Instr::Neg { dst, a } => Instr::Neg { dst: f(dst), a: f(a) },
            Instr::Square { dst, a } => Instr::Square { dst: f(dst), a: f(a) },
            Instr::Powi { dst, a, n } => Instr::Powi { dst: f(dst), a: f(a), n },
            Instr::Pow { dst, a, b } => Instr::Pow { dst: f(dst), a: f(a), b: f(b) },
            Instr::Sqrt { dst, a } => Instr::Sqrt { dst: f(dst), a: f(a) },
            Instr::Call1 { dst, f: g, a } => Instr::Call1 { dst: f(dst), f: g, a: f(a) },
            Instr::Call2 { dst, f: g, a, b } => Instr::Call2 { dst: f(dst), f: g, a: f(a), b: f(b) },
        }
    }
}

/// A compiled list of expressions: straight-line code over `f64` slots.
///
/// Invariants (relied on by [`Tape::eval`] and by JITs): every slot is below
/// [`Tape::scratch_len`], every operand slot was written by an earlier instruction, every
/// `Input` index is below [`Tape::n_inputs`], and the output slots hold the outputs after the
/// last instruction.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    inputs: Vec<Expr>,
    instrs: Vec<Instr>,
    outputs: Vec<u32>,
    n_slots: u32,
    op_count: usize,
}

impl Tape {
    /// Compiles `outputs` as functions of `inputs` (symbols, or any subexpressions to be
    /// treated as given values, such as `x1(t)`; a repeated input uses its first position).
    ///
    /// # Errors
    /// [`CasError::UnboundSymbol`] naming a symbol that is not an input,
    /// [`CasError::UndefinedFunction`] naming an undefined function that is not an input,
    /// [`CasError::NotCompilable`] for a registered function of more than two arguments.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{CasError, Expr, Tape};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert!(Tape::compile(&[x + 1], &[x]).is_ok());
    /// let err = Tape::compile(&[x + y], &[x]).unwrap_err();
    /// assert_eq!(err, CasError::UnboundSymbol { name: "y".into() });
    /// ```
    pub fn compile(outputs: &[Expr], inputs: &[Expr]) -> Result<Tape, CasError> {
        build::compile(outputs, inputs)
    }

    /// Evaluates the tape: `inputs` in the order of [`Tape::inputs`], `scratch` of at least
    /// [`Tape::scratch_len`] entries (its contents are overwritten), `out` of exactly
    /// [`Tape::n_outputs`] entries. Allocation-free.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when a length is wrong.
    pub fn eval(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) -> Result<(), CasError> {
        self.check_lengths(inputs.len(), scratch.len(), out.len())?;
        interp::run(&self.instrs, inputs, scratch);
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = scratch.get(s as usize).copied().unwrap_or(f64::NAN);
        }
        Ok(())
    }

    fn check_lengths(&self, inputs: usize, scratch: usize, out: usize) -> Result<(), CasError> {
        let fail = |detail: String| Err(CasError::Dimension { op: "Tape::eval", detail });
        if inputs != self.inputs.len() {
            return fail(format!("{inputs} inputs given, the tape takes {}", self.inputs.len()));
        }
        if scratch < self.scratch_len() {
            return fail(format!("scratch has {scratch} entries, the tape needs {}", self.scratch_len()));
        }
        if out != self.outputs.len() {
            return fail(format!("room for {out} outputs given, the tape has {}", self.outputs.len()));
        }
        Ok(())
    }

    /// Number of scratch slots [`Tape::eval`] needs.
    pub fn scratch_len(&self) -> usize {
        self.n_slots as usize
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The instructions, in execution order.
    pub fn instrs(&self) -> &[Instr] {
        &self.instrs
    }

    /// The slot holding each output after the last instruction (outputs with equal values may
    /// share a slot).
    pub fn output_slots(&self) -> &[u32] {
        &self.outputs
    }

    /// The input expressions, in the order [`Tape::eval`] expects their values.
    pub fn inputs(&self) -> &[Expr] {
        &self.inputs
    }

    /// Number of arithmetic and function instructions (everything but `Input` and `Const`).
    pub fn op_count(&self) -> usize {
        self.op_count
    }
}

/// A [`Tape`] together with its scratch space, for repeated allocation-free evaluation.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, Tape, TapeEvaluator};
/// let x = Expr::symbol("x");
/// let mut ev = TapeEvaluator::new(Tape::compile(&[x.powi(3)], &[x]).unwrap());
/// let mut out = [0.0];
/// ev.eval(&[2.0], &mut out).unwrap();
/// assert_eq!(out[0], 8.0);
/// ```
#[derive(Clone, Debug)]
pub struct TapeEvaluator {
    tape: Tape,
    scratch: Vec<f64>,
}

impl TapeEvaluator {
    /// Takes ownership of `tape` and allocates its scratch once.
    pub fn new(tape: Tape) -> Self {
        let scratch = vec![0.0; tape.scratch_len()];
        TapeEvaluator { tape, scratch }
    }

    /// Evaluates into `out` (see [`Tape::eval`]).
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `inputs` or `out` has the wrong length.
    pub fn eval(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), CasError> {
        self.tape.eval(inputs, &mut self.scratch, out)
    }

    /// The tape.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Gives the tape back.
    pub fn into_tape(self) -> Tape {
        self.tape
    }
}
