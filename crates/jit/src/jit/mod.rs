//! [`JitFunction`]: a [`Tape`] compiled to native code with Cranelift.
//!
//! The compiled function has the C signature
//! `extern "C" fn(inputs: *const f64, out: *mut f64, scratch: *mut f64)`; the safe wrappers
//! check every slice length. A large tape is split into chunk functions (see
//! [`JitOptions::chunk_size`]) that share the scratch buffer; the IR of each chunk is built
//! and compiled to machine code in parallel on the rayon pool when [`JitOptions::parallel`] is
//! set, and only the final linking is sequential.

mod lower;
mod module;
mod plan;
mod symbols;

use std::sync::Arc;

use poincare_cas::{Expr, Tape};

use poincare_model::ModelError;

use crate::error::JitError;
pub use module::RawFn;
use module::{Owner, compile_tape};
pub use symbols::poincare_sign;

/// Options of [`JitFunction::compile_with`].
///
/// Compile time is linear in the tape length; `cargo xtask bench-jit` measures it from 1e3 to
/// 1e6 instructions, and the run time of the code, for both settings of
/// [`JitOptions::optimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct JitOptions {
    /// Largest number of tape instructions per generated function (default 8192). Values
    /// crossing a chunk boundary pass through the scratch buffer. Measured on 2 cores: the
    /// robots' forward dynamics of `cargo xtask bench-robots` (6k to 23k instructions) ran
    /// about 15 % faster in chunks of 16384 than of 4096, the magnetic bearing's closed loop of
    /// `cargo xtask bench-magbear` about 20 % slower; 8192 is in between.
    pub chunk_size: usize,
    /// Build and compile the chunks on the rayon pool (default `true`).
    pub parallel: bool,
    /// Spend compile time on faster code (default `true`): Cranelift's backtracking register
    /// allocator. `false` selects its single-pass allocator, which makes the whole compile
    /// about three times faster and the code about 10–20 % slower (more spills). Both use the
    /// `speed` optimizer and give the interpreter's numbers bit for bit.
    pub optimize: bool,
}

impl Default for JitOptions {
    fn default() -> Self {
        JitOptions { chunk_size: 8192, parallel: true, optimize: true }
    }
}

impl JitOptions {
    /// Tapes longer than this compile with `optimize: false` under [`JitOptions::for_tape`].
    /// With `optimize: true` a tape of this length already takes most of a second to compile
    /// on one core, and a million instructions take several seconds.
    pub const LARGE_TAPE: usize = 100_000;

    /// The options [`JitFunction::compile`] uses for `tape`: the defaults, with `optimize`
    /// off for tapes of more than [`JitOptions::LARGE_TAPE`] instructions, whose compile time
    /// would otherwise dominate.
    ///
    /// # Example
    /// ```
    /// use poincare_cas::{Expr, Tape};
    /// use poincare_jit::JitOptions;
    ///
    /// let x = Expr::symbol("x");
    /// let tape = Tape::compile(&[x.sin()], &[x]).unwrap();
    /// assert_eq!(JitOptions::for_tape(&tape), JitOptions::default());
    /// ```
    pub fn for_tape(tape: &Tape) -> JitOptions {
        JitOptions { optimize: tape.instrs().len() <= JitOptions::LARGE_TAPE, ..JitOptions::default() }
    }
}

/// A tape compiled to native code. Cheap to clone (the code is shared) and safe to call from
/// several threads at once, each with its own scratch buffer. The machine code is freed when
/// the last clone is dropped.
#[derive(Clone)]
pub struct JitFunction {
    raw: RawFn,
    n_inputs: usize,
    n_outputs: usize,
    scratch_len: usize,
    n_chunks: usize,
    _owner: Arc<Owner>,
}

impl std::fmt::Debug for JitFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JitFunction")
            .field("n_inputs", &self.n_inputs)
            .field("n_outputs", &self.n_outputs)
            .field("scratch_len", &self.scratch_len)
            .field("n_chunks", &self.n_chunks)
            .finish()
    }
}

impl JitFunction {
    /// Compiles `tape` with [`JitOptions::for_tape`].
    ///
    /// # Errors
    /// [`JitError::Target`] when the host CPU is not supported, [`JitError::Codegen`] when
    /// Cranelift rejects the generated code.
    ///
    /// # Example
    /// ```
    /// use poincare_cas::{Expr, Tape};
    /// use poincare_jit::JitFunction;
    ///
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let tape = Tape::compile(&[x * y.sin(), x + y], &[x, y]).unwrap();
    /// let f = JitFunction::compile(&tape).unwrap();
    /// let mut scratch = vec![0.0; f.scratch_len()];
    /// let mut out = [0.0; 2];
    /// f.call(&[2.0, 0.5], &mut out, &mut scratch).unwrap();
    /// assert_eq!(out, [2.0 * 0.5f64.sin(), 2.5]);
    /// ```
    pub fn compile(tape: &Tape) -> Result<JitFunction, JitError> {
        JitFunction::compile_with(tape, &JitOptions::for_tape(tape))
    }

    /// Compiles `tape` with `options`.
    ///
    /// # Errors
    /// As [`JitFunction::compile`].
    pub fn compile_with(tape: &Tape, options: &JitOptions) -> Result<JitFunction, JitError> {
        let compiled = compile_tape(tape, options)?;
        Ok(JitFunction {
            raw: compiled.raw,
            n_inputs: tape.n_inputs(),
            n_outputs: tape.n_outputs(),
            // The plan is cheap next to the compile; recomputing it gives its scratch size.
            scratch_len: if compiled.n_chunks > 1 {
                plan::plan(tape, options.chunk_size).scratch_len
            } else {
                0
            },
            n_chunks: compiled.n_chunks,
            _owner: Arc::new(compiled.owner),
        })
    }

    /// Compiles `outputs` as functions of `inputs` (a [`Tape`] in between).
    ///
    /// # Errors
    /// [`ModelError::Cas`] (as [`JitError::Model`]) from [`Tape::compile`] (for example a symbol that is not an input),
    /// then as [`JitFunction::compile`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_jit::JitFunction;
    /// let x = Expr::symbol("x");
    /// let f = JitFunction::from_exprs(&[x.exp() - 1], &[x]).unwrap();
    /// let mut out = [0.0];
    /// f.call(&[0.0], &mut out, &mut []).unwrap();
    /// assert_eq!(out[0], 0.0);
    /// ```
    pub fn from_exprs(outputs: &[Expr], inputs: &[Expr]) -> Result<JitFunction, JitError> {
        JitFunction::compile(&Tape::compile(outputs, inputs)?)
    }

    /// Evaluates: `inputs` in the tape's input order, `out` of exactly
    /// [`JitFunction::n_outputs`] entries, `scratch` of at least [`JitFunction::scratch_len`]
    /// entries (overwritten). Allocation-free.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when a length is wrong.
    #[inline]
    pub fn call(&self, inputs: &[f64], out: &mut [f64], scratch: &mut [f64]) -> Result<(), ModelError> {
        let dim = |what: &str, expected: usize, got: usize| {
            Err(ModelError::Dimension { what: what.to_string(), expected, got })
        };
        if inputs.len() != self.n_inputs {
            return dim("JIT function inputs", self.n_inputs, inputs.len());
        }
        if out.len() != self.n_outputs {
            return dim("JIT function outputs", self.n_outputs, out.len());
        }
        if scratch.len() < self.scratch_len {
            return dim("JIT function scratch", self.scratch_len, scratch.len());
        }
        // SAFETY: the lengths match what the code reads and writes; the code is alive while
        // `self` holds the owner.
        unsafe { (self.raw)(inputs.as_ptr(), out.as_mut_ptr(), scratch.as_mut_ptr()) };
        Ok(())
    }

    /// The raw entry point.
    ///
    /// # Safety
    /// The caller must pass `inputs` with [`JitFunction::n_inputs`] readable values, `out` with
    /// room for [`JitFunction::n_outputs`] values and `scratch` with room for
    /// [`JitFunction::scratch_len`] values, and must not call the pointer after the last clone
    /// of this `JitFunction` is dropped.
    pub unsafe fn raw(&self) -> RawFn {
        self.raw
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    /// Scratch entries [`JitFunction::call`] needs (0 for a tape compiled as one function).
    pub fn scratch_len(&self) -> usize {
        self.scratch_len
    }

    /// Number of generated chunk functions.
    pub fn n_chunks(&self) -> usize {
        self.n_chunks
    }
}

/// A [`JitFunction`] with its own scratch buffer, for repeated calls from one thread.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_jit::{JitEvaluator, JitFunction};
/// let x = Expr::symbol("x");
/// let mut ev = JitEvaluator::new(JitFunction::from_exprs(&[x.powi(3)], &[x]).unwrap());
/// let mut out = [0.0];
/// ev.eval(&[2.0], &mut out).unwrap();
/// assert_eq!(out[0], 8.0);
/// ```
#[derive(Clone, Debug)]
pub struct JitEvaluator {
    f: JitFunction,
    scratch: Vec<f64>,
}

impl JitEvaluator {
    /// Wraps `f` with a scratch buffer of the size it needs.
    pub fn new(f: JitFunction) -> JitEvaluator {
        let scratch = vec![0.0; f.scratch_len()];
        JitEvaluator { f, scratch }
    }

    /// Evaluates into `out` (see [`JitFunction::call`]).
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when `inputs` or `out` has the wrong length.
    #[inline]
    pub fn eval(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        self.f.call(inputs, out, &mut self.scratch)
    }

    /// The compiled function.
    pub fn function(&self) -> &JitFunction {
        &self.f
    }
}
