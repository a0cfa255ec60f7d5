//! Numeric values given by name for a model's states and parameters, as model files and
//! command lines give them: an initial-state table, a parameter table and overrides that may
//! name either. [`resolve_values`] assigns them; a name that fits nowhere and a parameter
//! without a value are errors naming them.

use poincare_cas::Expr;
use thiserror::Error;

/// Where a value given by name came from, which decides what it may name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueSource {
    /// An initial-state table: states only.
    Initial,
    /// A parameter table: parameters only.
    Parameters,
    /// An override (a command-line `--set`): a state or a parameter.
    Override,
    /// A starting guess for a state that a constrained model's assembly solves for (a
    /// `[simulate.guess]` table): states only; unlike the other sources, the state is not held
    /// where the constraints need it to move.
    Guess,
}

impl ValueSource {
    /// Whether a value of this source holds its state during the assembly of a constrained
    /// model (every source but [`ValueSource::Guess`]).
    pub fn holds(self) -> bool {
        self != ValueSource::Guess
    }
}

/// A value given by name.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedValue {
    /// The symbol's name.
    pub name: String,
    /// The value.
    pub value: f64,
    /// Where it was given.
    pub source: ValueSource,
}

impl NamedValue {
    /// A value with its source.
    pub fn new(name: impl Into<String>, value: f64, source: ValueSource) -> NamedValue {
        NamedValue { name: name.into(), value, source }
    }
}

/// The initial state and the parameter values of a model.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResolvedValues {
    /// One value per state, in the order of the states (zero where none was given).
    pub x0: Vec<f64>,
    /// Every parameter with its value, in the order of the parameters.
    pub parameters: Vec<(Expr, f64)>,
}

/// A value given by name that does not fit the model.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ValueError {
    /// An initial value for a name that is no state.
    #[error("initial value of `{name}`: not a state of the model")]
    NotAState {
        /// The name as given.
        name: String,
    },
    /// A parameter value for a name that is no parameter.
    #[error("parameter value of `{name}`: not a parameter of the model (parameters: {})", known.join(", "))]
    NotAParameter {
        /// The name as given.
        name: String,
        /// The model's parameters.
        known: Vec<String>,
    },
    /// An override for a name that is neither a state nor a parameter.
    #[error("`{name}` is neither a parameter nor a state of the model")]
    Unknown {
        /// The name as given.
        name: String,
        /// The value given for it.
        value: f64,
    },
    /// Parameters that need a value and have none.
    #[error("no value for parameter {}", names.join(", "))]
    Missing {
        /// The parameters without a value, in the model's order.
        names: Vec<String>,
    },
}

fn position(symbols: &[Expr], name: &str) -> Option<usize> {
    symbols.iter().position(|s| s.as_symbol() == Some(name))
}

/// Assigns `given` in order (a later value for a name replaces an earlier one): states without
/// a value start at zero, parameters without one take their default (the `Option` of
/// `parameters`) or are an error.
///
/// # Errors
/// [`ValueError::NotAState`], [`ValueError::NotAParameter`] and [`ValueError::Unknown`] for
/// the first value that names nothing its source may name; [`ValueError::Missing`] naming
/// every parameter left without a value.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_model::{NamedValue, ValueError, ValueSource, resolve_values};
///
/// let [x, v, g, k] = ["x", "v", "g", "k"].map(Expr::symbol);
/// let given = [
///     NamedValue::new("x", 1.0, ValueSource::Initial),
///     NamedValue::new("g", 9.81, ValueSource::Parameters),
///     NamedValue::new("x", 2.0, ValueSource::Override),
/// ];
/// let values = resolve_values(&[x, v], &[(g, None), (k, Some(0.5))], &given).unwrap();
/// assert_eq!(values.x0, vec![2.0, 0.0]);
/// assert_eq!(values.parameters, vec![(g, 9.81), (k, 0.5)]);
///
/// let err = resolve_values(&[x, v], &[(g, None)], &[]).unwrap_err();
/// assert_eq!(err, ValueError::Missing { names: vec!["g".into()] });
/// ```
pub fn resolve_values(
    states: &[Expr],
    parameters: &[(Expr, Option<f64>)],
    given: &[NamedValue],
) -> Result<ResolvedValues, ValueError> {
    let names: Vec<Expr> = parameters.iter().map(|p| p.0).collect();
    let mut x0 = vec![0.0; states.len()];
    let mut values: Vec<Option<f64>> = parameters.iter().map(|p| p.1).collect();
    for g in given {
        let (state, parameter) = (position(states, &g.name), position(&names, &g.name));
        match (g.source, state, parameter) {
            (ValueSource::Initial | ValueSource::Guess | ValueSource::Override, Some(i), _) => {
                x0[i] = g.value
            }
            (ValueSource::Parameters | ValueSource::Override, _, Some(i)) => values[i] = Some(g.value),
            (ValueSource::Initial | ValueSource::Guess, None, _) => {
                return Err(ValueError::NotAState { name: g.name.clone() });
            }
            (ValueSource::Parameters, _, None) => {
                let known = names.iter().map(Expr::to_string).collect();
                return Err(ValueError::NotAParameter { name: g.name.clone(), known });
            }
            (ValueSource::Override, None, None) => {
                return Err(ValueError::Unknown { name: g.name.clone(), value: g.value });
            }
        }
    }
    let missing: Vec<String> =
        names.iter().zip(&values).filter(|(_, v)| v.is_none()).map(|(s, _)| s.to_string()).collect();
    if !missing.is_empty() {
        return Err(ValueError::Missing { names: missing });
    }
    let parameters = names.into_iter().zip(values.into_iter().flatten()).collect();
    Ok(ResolvedValues { x0, parameters })
}
