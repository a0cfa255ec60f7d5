//! Numeric values by name for dynamics and control-system files: initial states (zero by
//! default) and parameters (a value is required unless a default exists).

use poincare_cas::Expr;
use poincare_model::{ModelError, NamedValue, ValueError, ValueSource};

use super::settings::{ModelSimulate, bad, set_values};
use crate::error::CliError;

/// The values of `[simulate.initial]`, `[simulate.parameters]` and `--set`, in that order (a
/// later one wins).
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

/// Initial state and parameter values, in the order of the symbols given to [`resolve`].
pub(crate) struct Values {
    /// One value per state.
    pub x0: Vec<f64>,
    /// Every parameter with its value.
    pub params: Vec<(Expr, f64)>,
}

/// Values given by name, with where each list came from (for messages).
pub(crate) struct Given<'a> {
    /// `[simulate.initial]`: states only.
    pub initial: &'a [(String, f64)],
    /// `[simulate.parameters]`: parameters only.
    pub parameters: &'a [(String, f64)],
    /// `--set`: states or parameters; wins over the file.
    pub set: &'a [(String, f64)],
}

fn position(symbols: &[Expr], name: &str) -> Option<usize> {
    symbols.iter().position(|s| s.as_symbol() == Some(name))
}

/// Assigns the given values; states without one start at zero, parameters without one take
/// their default or are an error naming them.
pub(crate) fn resolve(
    file: &str,
    states: &[Expr],
    params: &[(Expr, Option<f64>)],
    given: &Given<'_>,
) -> Result<Values, CliError> {
    let names: Vec<Expr> = params.iter().map(|p| p.0).collect();
    let mut x0 = vec![0.0; states.len()];
    let mut values: Vec<Option<f64>> = params.iter().map(|p| p.1).collect();
    for (name, v) in given.initial {
        let i = position(states, name)
            .ok_or_else(|| bad(format!("{file} [simulate.initial] {name}"), "not a state of the model"))?;
        x0[i] = *v;
    }
    for (name, v) in given.parameters {
        let i = position(&names, name).ok_or_else(|| {
            bad(format!("{file} [simulate.parameters] {name}"), "not a parameter of the model")
        })?;
        values[i] = Some(*v);
    }
    for (name, v) in given.set {
        if let Some(i) = position(states, name) {
            x0[i] = *v;
        } else if let Some(i) = position(&names, name) {
            values[i] = Some(*v);
        } else {
            return Err(bad(
                format!("--set {name}={v}"),
                format!("`{name}` is neither a parameter, an input nor a state of the model"),
            ));
        }
    }
    let params = names
        .iter()
        .zip(values)
        .map(|(s, v)| {
            v.map(|v| (*s, v)).ok_or_else(|| CliError::Jit {
                file: file.to_string(),
                source: Box::new(ModelError::MissingValue { name: s.to_string(), role: "parameter" }.into()),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(Values { x0, params })
}
