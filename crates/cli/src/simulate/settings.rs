//! The `[simulate]` tables of the three file kinds, and values and expressions given by name
//! on the command line (`--set`, `--input`, `--reference`).

use poincare_cas::{Expr, parse};
use serde::Deserialize;

use crate::error::CliError;

/// Integration methods on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodArg {
    /// Dormand–Prince 5(4) (non-stiff; like ode45).
    Dopri5,
    /// Rosenbrock 2(3) (stiff; like ode23s).
    Rosenbrock,
    /// Variable-order BDF of diffsol (stiff; like ode15s or CVODE).
    Bdf,
    /// ESDIRK3(4) of diffsol (stiff, L-stable, one-step).
    Sdirk,
}

/// Which zero crossings of `--stop-when` count.
#[derive(Clone, Copy, Debug, clap::ValueEnum, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DirectionArg {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either way.
    Either,
}

/// Solver settings of a `[simulate]` table (the ODE file's whole table).
#[derive(Deserialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulateEntry {
    pub(crate) t0: Option<f64>,
    pub(crate) tf: Option<f64>,
    pub(crate) rtol: Option<f64>,
    pub(crate) atol: Option<f64>,
    pub(crate) method: Option<MethodArg>,
    pub(crate) points: Option<usize>,
    pub(crate) plot: Option<Vec<String>>,
    /// Stop at the zero crossing of this expression of the time, the states, the parameters
    /// and the recorded outputs.
    pub(crate) stop_when: Option<String>,
    /// Which crossings of `stop_when` count (default either).
    pub(crate) stop_direction: Option<DirectionArg>,
    /// The time symbol's name when the file renames it (ODE files' `time`), for `stop_when`.
    #[serde(skip)]
    pub(crate) time: Option<String>,
}

/// The `[simulate]` table of a dynamics model file or a control-system file: the solver
/// settings, plus values and expressions by name.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelSimulate {
    t0: Option<f64>,
    tf: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<MethodArg>,
    points: Option<usize>,
    plot: Option<Vec<String>>,
    stop_when: Option<String>,
    stop_direction: Option<DirectionArg>,
    /// A control law (`io_linearize`) for control-system files.
    pub(crate) law: Option<String>,
    /// Closed-loop poles.
    #[serde(default)]
    pub(crate) poles: Vec<f64>,
    /// Initial states by name (numbers or constant expressions).
    #[serde(default)]
    pub(crate) initial: toml::Table,
    /// Starting guesses for the states a constrained model's assembly solves for.
    #[serde(default)]
    pub(crate) guess: toml::Table,
    /// Parameter (and constant) values by name.
    #[serde(default)]
    pub(crate) parameters: toml::Table,
    /// Inputs by name: expressions of the time, the states and the parameters.
    #[serde(default)]
    pub(crate) inputs: toml::Table,
    /// Output references by output label: expressions of the time.
    #[serde(default)]
    pub(crate) reference: toml::Table,
}

impl ModelSimulate {
    /// Reads the `simulate` entry of a file (`text`, parsed as `top`; absent: all defaults).
    pub(crate) fn from_table(file: &str, text: &str, top: &toml::Table) -> Result<ModelSimulate, CliError> {
        /// The file seen through its `[simulate]` table only, so that the reader's error
        /// carries the position in the text.
        #[derive(Deserialize)]
        struct Only {
            #[allow(dead_code, reason = "read for the error alone")]
            simulate: ModelSimulate,
        }
        match top.get("simulate") {
            None => Ok(ModelSimulate::default()),
            Some(v) => v.clone().try_into().map_err(|source: toml::de::Error| {
                let source = toml::from_str::<Only>(text).err().unwrap_or(source);
                CliError::Toml {
                    arg: format!("{file} [simulate]"),
                    position: poincare_model::toml_position(text, &source),
                    source: Box::new(source),
                }
            }),
        }
    }

    /// The solver settings.
    pub(crate) fn solver(&self) -> SimulateEntry {
        SimulateEntry {
            t0: self.t0,
            tf: self.tf,
            rtol: self.rtol,
            atol: self.atol,
            method: self.method,
            points: self.points,
            plot: self.plot.clone(),
            stop_when: self.stop_when.clone(),
            stop_direction: self.stop_direction,
            time: None,
        }
    }

    /// The entries of one of the value tables (`initial`, `parameters`) as `(name, value)`.
    pub(crate) fn table_values(
        table: &toml::Table,
        file: &str,
        section: &str,
    ) -> Result<Vec<(String, f64)>, CliError> {
        table
            .iter()
            .map(|(name, v)| {
                Ok((name.clone(), toml_number(v, &format!("{file} [simulate.{section}] {name}"))?))
            })
            .collect()
    }
}

/// A TOML number, or a string holding a constant expression (`"pi/4"`).
fn toml_number(v: &toml::Value, what: &str) -> Result<f64, CliError> {
    match v {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::String(s) => constant(s, what),
        other => Err(bad(what, format!("expected a number, found `{other}`"))),
    }
}

/// A TOML number or a string, as an expression.
pub(crate) fn toml_expr(v: &toml::Value, what: &str) -> Result<Expr, CliError> {
    match v {
        toml::Value::Float(x) => Ok(Expr::float(*x)),
        toml::Value::Integer(i) => Ok(Expr::float(*i as f64)),
        toml::Value::String(s) => parse(s).map_err(CliError::cas(what)),
        other => Err(bad(what, format!("expected an expression, found `{other}`"))),
    }
}

/// The value of a constant expression.
pub(crate) fn constant(text: &str, what: &str) -> Result<f64, CliError> {
    parse(text).and_then(|e| e.eval(&[])).map_err(CliError::cas(what))
}

/// A TOML error of `file` (whose text is `text`) as [`CliError::Toml`], with the line and
/// column where the reader stopped: `file: line L, column C: message`.
pub(crate) fn toml_error(file: &str, text: &str, source: toml::de::Error) -> CliError {
    let position = poincare_model::toml_position(text, &source);
    CliError::Toml { arg: file.to_string(), position, source: Box::new(source) }
}

/// A bad argument `arg`, and `why` in our own words (an error of a library has its own
/// variant, which keeps it as the source).
pub(crate) fn bad(arg: impl Into<String>, why: impl Into<String>) -> CliError {
    CliError::BadArgument { arg: arg.into(), why: why.into() }
}

/// Splits `name=value`.
pub(crate) fn split_binding(item: &str) -> Result<(&str, &str), CliError> {
    let (name, value) = item.split_once('=').ok_or_else(|| bad(item, "expected name=value"))?;
    Ok((name.trim(), value.trim()))
}

/// `--set name=value` items, each value a constant expression.
pub(crate) fn set_values(set: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    set.iter()
        .map(|item| {
            let (name, value) = split_binding(item)?;
            Ok((name.to_string(), constant(value, &format!("value of {name}"))?))
        })
        .collect()
}

/// `name=expression` items (`--input`, `--reference`) followed by the file's table entries
/// (a name given on the command line wins).
pub(crate) fn expressions(
    items: &[String],
    table: &toml::Table,
    option: &str,
    file: &str,
    section: &str,
) -> Result<Vec<(String, String, Expr)>, CliError> {
    let mut out: Vec<(String, String, Expr)> = Vec::new();
    for item in items {
        let (name, value) = split_binding(item)?;
        let e = parse(value).map_err(CliError::cas(format!("{option} {name}")))?;
        out.push((name.to_string(), format!("{option} {item}"), e));
    }
    for (name, v) in table {
        if out.iter().all(|(n, _, _)| n != name) {
            let what = format!("{file} [simulate.{section}] {name}");
            out.push((name.clone(), what.clone(), toml_expr(v, &what)?));
        }
    }
    Ok(out)
}
