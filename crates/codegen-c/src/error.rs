//! The error type of `poincare-codegen-c`.

use std::path::PathBuf;

use poincare_cas::CasError;
use poincare_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong while generating, compiling, running or packaging code.
/// User mistakes (bad values, unsupported functions) are values, never panics.
#[derive(Debug, Error)]
pub enum CodegenError {
    /// An error of the symbolic core (tape compilation).
    #[error(transparent)]
    Cas(#[from] CasError),
    /// An error of the model layer (initial values, parameter values).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A vector given for the model has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Dimension {
        /// Which vector.
        what: &'static str,
        /// Its required length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An option value is out of range.
    #[error("invalid option {name}: {detail}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What is wrong with it.
        detail: String,
    },
    /// A function has no spelling in the target language.
    #[error("function `{name}` has no {language} equivalent")]
    UnsupportedFunction {
        /// The function.
        name: String,
        /// The target language.
        language: &'static str,
    },
    /// A file or directory could not be written or read.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done (`write`, `read`, `create directory`).
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The compiler could not be started (not installed, not on `PATH`).
    #[error("cannot run the compiler `{compiler}`: {source}")]
    CompilerMissing {
        /// The compiler command.
        compiler: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// The compiler rejected the generated source.
    #[error("`{command}` failed:\n{stderr}")]
    CompileFailed {
        /// The full command line.
        command: String,
        /// The compiler's diagnostics.
        stderr: String,
    },
    /// The compiled program failed (bad arguments, integration failure).
    #[error("the compiled program exited with {status}:\n{stderr}")]
    RunFailed {
        /// Its exit status.
        status: std::process::ExitStatus,
        /// Its standard error.
        stderr: String,
    },
    /// The program's CSV output could not be read back.
    #[error("malformed output at line {line}: {detail}")]
    BadOutput {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        detail: String,
    },
    /// Writing the FMU archive failed.
    #[error("cannot write the FMU archive {}: {source}", path.display())]
    Archive {
        /// The archive path.
        path: PathBuf,
        /// The archive writer's error.
        source: zip::result::ZipError,
    },
}

impl CodegenError {
    /// An [`CodegenError::Io`] for `path`.
    pub(crate) fn io(action: &'static str, path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.to_path_buf();
        move |source| CodegenError::Io { action, path, source }
    }
}
