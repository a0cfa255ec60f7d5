//! ODE model files (`[[state]]` tables; docs/simulate-format.md), also read by
//! `poincare codegen`.

use std::path::Path;

use poincare_cas::{Expr, Matrix, parse};
use poincare_model::{MassBlock, OdeModel};
use serde::Deserialize;

use super::settings::{SimulateEntry, bad, toml_error};
use crate::error::CliError;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    name: Option<String>,
    time: Option<String>,
    #[serde(default)]
    state: Vec<StateEntry>,
    #[serde(default)]
    parameters: toml::Table,
    #[serde(default)]
    inputs: toml::Table,
    mass: Option<MassEntry>,
    #[serde(default)]
    simulate: SimulateEntry,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateEntry {
    name: String,
    initial: f64,
    rhs: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MassEntry {
    first: String,
    matrix: Vec<Vec<String>>,
}

fn number(table: &toml::Table, key: &str, what: &str) -> Result<f64, CliError> {
    match &table[key] {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(bad(format!("{what} {key}"), format!("expected a number, found `{other}`"))),
    }
}

fn symbol(name: &str, what: &str) -> Result<Expr, CliError> {
    let e = parse(name).map_err(CliError::cas(what))?;
    if e.as_symbol().is_none() {
        return Err(bad(name, format!("{what} must be a plain name")));
    }
    Ok(e)
}

/// An ODE model file read and validated: the model, its input values and `[simulate]` settings.
pub(crate) struct Loaded {
    pub(crate) model: OdeModel,
    pub(crate) inputs: Vec<f64>,
    pub(crate) settings: SimulateEntry,
}

/// Reads an ODE model file (docs/simulate-format.md).
pub(crate) fn load(path: &Path) -> Result<Loaded, CliError> {
    let shown = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|source| CliError::Io { path: shown.clone(), source })?;
    parse_ode_file(&shown, &text)
}

/// Parses the text of an ODE model file named `shown`.
pub(crate) fn parse_ode_file(shown: &str, text: &str) -> Result<Loaded, CliError> {
    let file: ModelFile = toml::from_str(text).map_err(|e| toml_error(shown, text, e))?;
    if file.state.is_empty() {
        return Err(bad(shown, "the model has no [[state]] entries"));
    }
    let t = symbol(file.time.as_deref().unwrap_or("t"), "time")?;
    let mut b = OdeModel::builder(t).name(file.name.as_deref().unwrap_or("model"));
    for s in &file.state {
        let x = symbol(&s.name, "state name")?;
        let rhs = parse(&s.rhs).map_err(CliError::cas(format!("rhs of {}", s.name)))?;
        b = b.state(x, rhs).initial(x, s.initial);
    }
    for key in file.parameters.keys() {
        let v = number(&file.parameters, key, "parameter")?;
        b = b.parameter(symbol(key, "parameter name")?, Some(v));
    }
    let mut inputs = Vec::new();
    for key in file.inputs.keys() {
        inputs.push(number(&file.inputs, key, "input")?);
        b = b.input(symbol(key, "input name")?);
    }
    if let Some(m) = &file.mass {
        let first = file
            .state
            .iter()
            .position(|s| s.name == m.first)
            .ok_or_else(|| bad(format!("mass.first = {}", m.first), "not a state"))?;
        let rows = m
            .matrix
            .iter()
            .map(|row| row.iter().map(|e| parse(e).map_err(CliError::cas("mass matrix entry"))).collect())
            .collect::<Result<Vec<Vec<Expr>>, CliError>>()?;
        let matrix = Matrix::from_rows(rows).map_err(CliError::cas("mass matrix"))?;
        b = b.mass_block(MassBlock::new(first, matrix));
    }
    let model = b.build().map_err(CliError::jit(shown))?;
    Ok(Loaded { model, inputs, settings: file.simulate })
}
