//! The error type of the example.

use thiserror::Error;

/// Everything that can fail in the bearing example.
#[derive(Debug, Error)]
pub enum MagbearError {
    /// The design (boxed: the design error is several times larger than the others).
    #[error(transparent)]
    Design(Box<poincare_nlcontrol::NlError>),
    /// Native compilation.
    #[error(transparent)]
    Jit(#[from] poincare_jit::JitError),
    /// Simulation and output of trajectories.
    #[error(transparent)]
    Model(#[from] poincare_model::ModelError),
    /// The expression engine.
    #[error(transparent)]
    Cas(#[from] poincare_cas::CasError),
    /// C code generation.
    #[error(transparent)]
    Codegen(#[from] poincare_codegen_c::CodegenError),
    /// Writing results.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// A structural result differs from the benchmark's expectation.
    #[error("unexpected structure: {what}")]
    Structure {
        /// What differs.
        what: String,
    },
}

impl From<poincare_nlcontrol::NlError> for MagbearError {
    fn from(e: poincare_nlcontrol::NlError) -> MagbearError {
        MagbearError::Design(Box::new(e))
    }
}
