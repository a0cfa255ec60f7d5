//! [`Backend`]: how a list of expressions becomes a numeric function. The tape
//! [`Interpreter`] is here; `poincare-jit` adds native code. Models and closed loops are
//! compiled by a backend and then run by the same solvers.

use std::fmt::Debug;

use poincare_cas::{Expr, Tape, TapeEvaluator};

use crate::error::ModelError;

/// A compiled list of expressions with its own scratch space, evaluated many times from one
/// thread.
pub trait Evaluate {
    /// Writes the outputs at `inputs` (in the order the function was compiled with) into
    /// `out`. Allocation-free.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] (or [`ModelError::Cas`]) when a length is wrong.
    fn eval(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), ModelError>;
}

/// A way to compile expressions into an [`Evaluate`]: the tape [`Interpreter`] or native code
/// (`poincare_jit::Jit`).
pub trait Backend: Clone + Debug {
    /// The compiled function with its scratch. Clones must be cheap enough to make one per
    /// bound system.
    type Evaluator: Evaluate + Clone + Debug;
    /// What compilation can fail with; it holds every [`ModelError`].
    type Error: From<ModelError> + std::error::Error;

    /// Compiles `outputs` as functions of `inputs` (which must be symbols).
    ///
    /// # Errors
    /// A symbol in `outputs` that is not among `inputs`, an undefined function, or a failure
    /// of the backend's own compiler.
    fn compile(outputs: &[Expr], inputs: &[Expr]) -> Result<Self::Evaluator, Self::Error>;
}

/// The tape interpreter of `poincare-cas` as a [`Backend`]: no code generation, so models
/// are ready at once; slower per call than native code, with the same numbers.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_model::{Backend, Evaluate, Interpreter};
/// let x = Expr::symbol("x");
/// let mut f = Interpreter::compile(&[x.powi(2) + 1], &[x]).unwrap();
/// let mut out = [0.0];
/// f.eval(&[3.0], &mut out).unwrap();
/// assert_eq!(out[0], 10.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Interpreter;

impl Evaluate for TapeEvaluator {
    fn eval(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        Ok(TapeEvaluator::eval(self, inputs, out)?)
    }
}

impl Backend for Interpreter {
    type Evaluator = TapeEvaluator;
    type Error = ModelError;

    fn compile(outputs: &[Expr], inputs: &[Expr]) -> Result<TapeEvaluator, ModelError> {
        Ok(TapeEvaluator::new(Tape::compile(outputs, inputs)?))
    }
}
