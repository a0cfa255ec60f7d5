//! Numeric values by name for dynamics and control-system files (`[simulate.initial]`,
//! `[simulate.parameters]`, `--set`) as the libraries take them, and their messages.

use poincare_model::{ModelError, NamedValue, ValueError, ValueSource};

use super::settings::{ModelSimulate, bad, set_values};
use crate::error::CliError;

/// The values of `[simulate.initial]`, `[simulate.guess]`, `[simulate.parameters]` and
/// `--set`, in that order (a later one wins).
pub(crate) fn given_values(
    file: &str,
    settings: &ModelSimulate,
    set: &[String],
) -> Result<Vec<NamedValue>, CliError> {
    let named =
        |v: Vec<(String, f64)>, source| v.into_iter().map(move |(n, x)| NamedValue::new(n, x, source));
    let mut values: Vec<NamedValue> =
        named(ModelSimulate::table_values(&settings.initial, file, "initial")?, ValueSource::Initial)
            .collect();
    values.extend(named(ModelSimulate::table_values(&settings.guess, file, "guess")?, ValueSource::Guess));
    values.extend(named(
        ModelSimulate::table_values(&settings.parameters, file, "parameters")?,
        ValueSource::Parameters,
    ));
    values.extend(named(set_values(set)?, ValueSource::Override));
    Ok(values)
}

/// The command line's message for a value that does not fit, naming where it was given.
pub(crate) fn value_error(file: &str, e: ValueError) -> CliError {
    match e {
        ValueError::NotAState { name } => {
            bad(format!("{file} [simulate.initial] {name}"), "not a state of the model")
        }
        ValueError::NotAParameter { name, .. } => {
            bad(format!("{file} [simulate.parameters] {name}"), "not a parameter of the model")
        }
        ValueError::Unknown { name, value } => bad(
            format!("--set {name}={value}"),
            format!("`{name}` is neither a parameter, an input nor a state of the model"),
        ),
        ValueError::Missing { names } => CliError::Jit {
            file: file.to_string(),
            source: Box::new(
                ModelError::MissingValue {
                    name: names.into_iter().next().unwrap_or_default(),
                    role: "parameter",
                }
                .into(),
            ),
        },
    }
}
