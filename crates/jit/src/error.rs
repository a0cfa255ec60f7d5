//! The error type of `poincare-jit`.

use std::sync::Arc;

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
    /// Cranelift refused the generated code (a bug of this crate, reported with its error).
    #[error("code generation failed: {source}")]
    Codegen {
        /// Cranelift's error.
        source: CraneliftError,
    },
    /// The host CPU is not supported by Cranelift, or refused the code generator's settings.
    #[error("native target unavailable: {source}")]
    Target {
        /// Cranelift's error.
        source: CraneliftError,
    },
}

/// An error of Cranelift (its code generator, module or target lookup), shared so that
/// [`JitError`] stays `Clone`. It prints and chains as the error it holds; two are equal when
/// their messages are.
///
/// # Example
/// ```
/// use poincare_jit::CraneliftError;
///
/// let e = CraneliftError::new(std::fmt::Error);
/// assert_eq!(e.to_string(), std::fmt::Error.to_string());
/// assert_eq!(e.clone(), e);
/// ```
#[derive(Debug, Clone, Error)]
#[error(transparent)]
pub struct CraneliftError(Arc<dyn std::error::Error + Send + Sync>);

impl CraneliftError {
    /// Wraps `e`.
    pub fn new(e: impl std::error::Error + Send + Sync + 'static) -> CraneliftError {
        CraneliftError(Arc::new(e))
    }

    /// The error itself.
    pub fn get(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl PartialEq for CraneliftError {
    fn eq(&self, other: &CraneliftError) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}

impl From<CasError> for JitError {
    fn from(e: CasError) -> JitError {
        JitError::Model(ModelError::Cas(e))
    }
}
