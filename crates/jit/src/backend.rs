//! [`Jit`]: native code as a `poincare_model` [`Backend`], and the JIT instantiations of the
//! model crate's compiled models and closed loops.

use poincare_cas::Expr;
use poincare_model::{Backend, Evaluate, ModelError};

use crate::error::JitError;
use crate::jit::{JitEvaluator, JitFunction};

/// Cranelift-compiled native code as a [`Backend`]: models compile once (in parallel chunks
/// for large tapes) and then evaluate with the interpreter's numbers bit for bit.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_model::{Backend, Evaluate};
/// # use poincare_jit::Jit;
/// let x = Expr::symbol("x");
/// let mut f = Jit::compile(&[x.exp() - 1], &[x]).unwrap();
/// let mut out = [1.0];
/// f.eval(&[0.0], &mut out).unwrap();
/// assert_eq!(out[0], 0.0);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Jit;

impl Evaluate for JitEvaluator {
    fn eval(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        JitEvaluator::eval(self, inputs, out)
    }
}

impl Backend for Jit {
    type Evaluator = JitEvaluator;
    type Error = JitError;

    fn compile(outputs: &[Expr], inputs: &[Expr]) -> Result<JitEvaluator, JitError> {
        Ok(JitEvaluator::new(JitFunction::from_exprs(outputs, inputs)?))
    }
}

/// An [`OdeModel`](poincare_model::OdeModel) compiled to native code.
pub type CompiledModel = poincare_model::CompiledModel<Jit>;

/// A [`CompiledModel`] with its input and parameter values bound.
pub type ModelSystem = poincare_model::ModelSystem<Jit>;

/// A [`ClosedLoopSpec`](poincare_model::ClosedLoopSpec) compiled to native code.
pub type ClosedLoop = poincare_model::ClosedLoop<Jit>;
