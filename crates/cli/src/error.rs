//! Errors of the command line: each prints as one line.

use thiserror::Error;

/// What went wrong, with the culprit named.
#[derive(Debug, Error)]
pub enum CliError {
    /// An error of the expression engine, with the argument it came from.
    #[error("{what}: {source}")]
    Cas {
        /// Which argument.
        what: String,
        /// The engine's error.
        source: poincare_cas::CasError,
    },
    /// A malformed `name=value` binding or list.
    #[error("bad argument `{arg}`: {why}")]
    BadArgument {
        /// The argument as given.
        arg: String,
        /// Why it is wrong.
        why: String,
    },
}

impl CliError {
    /// Wraps an engine error with the name of the argument it came from.
    pub fn cas(what: impl Into<String>) -> impl FnOnce(poincare_cas::CasError) -> CliError {
        let what = what.into();
        move |source| CliError::Cas { what, source }
    }
}
