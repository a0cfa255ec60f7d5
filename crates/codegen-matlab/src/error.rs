//! Errors of the MATLAB back end.

use thiserror::Error;

/// What can go wrong when writing MATLAB code.
#[derive(Debug, Error)]
pub enum MatlabError {
    /// The expression engine refused (an unbound symbol or an undefined function, named).
    #[error(transparent)]
    Cas(#[from] poincare_cas::CasError),
    /// A fixed parameter value was requested for a parameter with no value.
    #[error("parameter `{name}` has no value to fix")]
    MissingParameter {
        /// The parameter.
        name: String,
    },
    /// An initial value is missing for the driver script.
    #[error("state `{name}` has no initial value")]
    MissingInitial {
        /// The state.
        name: String,
    },
    /// A value the model cannot supply: an override naming no parameter of the model.
    #[error(transparent)]
    Model(poincare_model::ModelError),
    /// The C back end refused (for the Simulink S-function).
    #[error(transparent)]
    Codegen(#[from] poincare_codegen_c::CodegenError),
    /// Writing the files failed.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
}

impl From<poincare_model::ModelError> for MatlabError {
    /// A missing initial value or parameter value becomes [`MatlabError::MissingInitial`] or
    /// [`MatlabError::MissingParameter`] naming the state or parameter; other errors of the
    /// model stay as they are ([`MatlabError::Model`]).
    fn from(e: poincare_model::ModelError) -> MatlabError {
        match e {
            poincare_model::ModelError::MissingValue { name, role: "initial state" } => {
                MatlabError::MissingInitial { name }
            }
            poincare_model::ModelError::MissingValue { name, role: "parameter" } => {
                MatlabError::MissingParameter { name }
            }
            e => MatlabError::Model(e),
        }
    }
}
