//! ODE model files (`[[state]]` tables; docs/simulate-format.md), also read by
//! `poincare codegen`. [`OdeFile`] reads them, the `[simulate]` table as the solver
//! settings; here its errors get the command's wording.

use std::path::Path;

use poincare_model::{OdeFile, OdeFileError};

use super::settings::{SimulateEntry, bad};
use crate::error::CliError;

/// Reads an ODE model file (docs/simulate-format.md): the model, its input values and its
/// `[simulate]` settings.
pub(crate) fn load(path: &Path) -> Result<OdeFile<SimulateEntry>, CliError> {
    let shown = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|source| CliError::Io { path: shown.clone(), source })?;
    parse_ode_file(&shown, &text)
}

/// Parses the text of an ODE model file named `shown`.
pub(crate) fn parse_ode_file(shown: &str, text: &str) -> Result<OdeFile<SimulateEntry>, CliError> {
    OdeFile::<SimulateEntry>::parse_with(text).map_err(|e| worded(shown, e))
}

/// The command's message for an error of the file `shown`.
fn worded(shown: &str, e: OdeFileError) -> CliError {
    match e {
        OdeFileError::Io { source, .. } => CliError::Io { path: shown.to_string(), source },
        OdeFileError::Toml { line, column, source } => {
            CliError::Toml { arg: shown.to_string(), position: line.zip(column), source: Box::new(source) }
        }
        OdeFileError::NoStates => bad(shown, "the model has no [[state]] entries"),
        OdeFileError::NameSyntax { role, source, .. } => CliError::cas(role)(source),
        OdeFileError::NotAName { role, name } => bad(name, format!("{role} must be a plain name")),
        OdeFileError::Rhs { state, source } => CliError::cas(format!("rhs of {state}"))(source),
        OdeFileError::MassEntry { source, .. } => CliError::cas("mass matrix entry")(source),
        OdeFileError::MassMatrix { source } => CliError::cas("mass matrix")(source),
        OdeFileError::MassFirst { name } => bad(format!("mass.first = {name}"), "not a state"),
        OdeFileError::NotANumber { role, name, found } => {
            bad(format!("{role} {name}"), format!("expected a number, found `{found}`"))
        }
        OdeFileError::Model(e) => CliError::jit(shown)(e),
    }
}
