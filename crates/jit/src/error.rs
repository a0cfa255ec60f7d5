//! The error type of `poincare-jit`.

use poincare_cas::CasError;
use poincare_model::ModelError;
use thiserror::Error;

/// What native compilation can fail with, next to every [`ModelError`] of the models it
/// compiles (validation, evaluation, numeric solves, simulation).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum JitError {
    /// An error of the model runtime or of the symbolic core (a tape that does not compile).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Cranelift refused the generated code (a bug of this crate, reported with its message).
    #[error("code generation failed: {message}")]
    Codegen {
        /// Cranelift's message.
        message: String,
    },
    /// The host CPU is not supported by Cranelift.
    #[error("native target unavailable: {message}")]
    Target {
        /// Why.
        message: String,
    },
}

impl From<CasError> for JitError {
    fn from(e: CasError) -> JitError {
        JitError::Model(ModelError::Cas(e))
    }
}
