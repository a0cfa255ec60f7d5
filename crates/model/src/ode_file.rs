//! ODE model files: `[[state]]` tables with a right-hand side each, `[parameters]` and
//! `[inputs]` with their values, an optional `[mass]` block and a `[simulate]` table
//! (docs/simulate-format.md), read into an [`OdeModel`].

use std::path::{Path, PathBuf};

use poincare_cas::{CasError, Expr, Matrix, parse};
use serde::Deserialize;
use serde::de::DeserializeOwned;
use thiserror::Error;

use crate::error::ModelError;
use crate::model::{MassBlock, OdeModel, resolve_values};

/// The file as TOML gives it, `[simulate]` as `S`; the field order is the order TOML's
/// "expected one of" lists.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, bound(deserialize = "S: Deserialize<'de> + Default"))]
struct ModelFile<S> {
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
    simulate: S,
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

/// Why an ODE model file does not read; each variant names the key or value at fault.
/// (The file itself is named by the caller, except by [`OdeFileError::Io`].)
#[derive(Debug, Error)]
pub enum OdeFileError {
    /// The file cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The text is not TOML, or not the tables of an ODE file: a syntax error, an unknown key
    /// (`unknown field …, expected one of …`), a missing or mistyped entry.
    #[error("{}{}", position_prefix(line.zip(*column)), source.message())]
    Toml {
        /// The line of the error (from 1), when TOML locates it.
        line: Option<usize>,
        /// The column of the error (from 1, in bytes), when TOML locates it.
        column: Option<usize>,
        /// TOML's error.
        source: toml::de::Error,
    },
    /// The file has no `[[state]]` entries.
    #[error("the model has no [[state]] entries")]
    NoStates,
    /// A state, parameter, input or time name that does not parse.
    #[error("{role}: {source}")]
    NameSyntax {
        /// `state name`, `parameter name`, `input name` or `time`.
        role: &'static str,
        /// The name as written.
        name: String,
        /// The parser's error.
        source: CasError,
    },
    /// A state, parameter, input or time name that parses but is not a plain name (`2*x`).
    #[error("`{name}`: {role} must be a plain name")]
    NotAName {
        /// `state name`, `parameter name`, `input name` or `time`.
        role: &'static str,
        /// The name as written.
        name: String,
    },
    /// The right-hand side of a state does not parse.
    #[error("rhs of {state}: {source}")]
    Rhs {
        /// The state's name.
        state: String,
        /// The parser's error.
        source: CasError,
    },
    /// An entry of `mass.matrix` does not parse.
    #[error("mass matrix entry (row {row}, column {column}): {source}")]
    MassEntry {
        /// The row, from 1.
        row: usize,
        /// The column, from 1.
        column: usize,
        /// The parser's error.
        source: CasError,
    },
    /// The rows of `mass.matrix` do not make a matrix (their lengths differ).
    #[error("mass matrix: {source}")]
    MassMatrix {
        /// The matrix error.
        source: CasError,
    },
    /// `mass.first` names no state.
    #[error("mass.first = {name}: not a state")]
    MassFirst {
        /// The name given.
        name: String,
    },
    /// A parameter or input value that is not a number.
    #[error("{role} {name}: expected a number, found `{found}`")]
    NotANumber {
        /// `parameter` or `input`.
        role: &'static str,
        /// The key.
        name: String,
        /// The value as TOML prints it.
        found: String,
    },
    /// The equations do not make a model (a symbol of no role, a name declared twice, a mass
    /// block that does not fit).
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// `line L, column C: ` for a known position (as [`toml_position`] gives it), nothing
/// otherwise: the prefix of a message located in a file.
///
/// ```
/// assert_eq!(poincare_model::position_prefix(Some((3, 7))), "line 3, column 7: ");
/// assert_eq!(poincare_model::position_prefix(None), "");
/// ```
pub fn position_prefix(position: Option<(usize, usize)>) -> String {
    position.map(|(line, column)| format!("line {line}, column {column}: ")).unwrap_or_default()
}

/// Where TOML's error `source` of `text` is: its line and column, both from 1 (the column
/// counted in bytes), when TOML gives the span of the error.
///
/// ```
/// let text = "a = 1\nb = = 2\n";
/// let e = toml::from_str::<toml::Table>(text).unwrap_err();
/// assert_eq!(poincare_model::toml_position(text, &e), Some((2, 5)));
/// ```
pub fn toml_position(text: &str, source: &toml::de::Error) -> Option<(usize, usize)> {
    source.span().map(|s| {
        let before = &text[..s.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        (line, column)
    })
}

/// TOML's error located in `text`.
fn toml_error(text: &str, source: toml::de::Error) -> OdeFileError {
    let (line, column) = toml_position(text, &source).unzip();
    OdeFileError::Toml { line, column, source }
}

/// A plain name in `role`.
fn symbol(name: &str, role: &'static str) -> Result<Expr, OdeFileError> {
    let e =
        parse(name).map_err(|source| OdeFileError::NameSyntax { role, name: name.to_string(), source })?;
    if e.as_symbol().is_none() {
        return Err(OdeFileError::NotAName { role, name: name.to_string() });
    }
    Ok(e)
}

/// The number under `key` (an integer is read as a float).
fn number(table: &toml::Table, key: &str, role: &'static str) -> Result<f64, OdeFileError> {
    match &table[key] {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(OdeFileError::NotANumber { role, name: key.to_string(), found: other.to_string() }),
    }
}

/// An ODE model file read and validated (docs/simulate-format.md): the [`OdeModel`] (named by
/// the file's `name`, default `model`; its time by `time`, default `t`; each state with its
/// initial value, each parameter with its value as default), the values of its inputs in the
/// model's input order, and the `[simulate]` table, which the front end interprets: as a
/// [`toml::Table`] ([`OdeFile::parse`]), or read into its own serde type `S` in the same pass
/// ([`OdeFile::parse_with`]), so that an error there is an [`OdeFileError::Toml`] at its line
/// like any other and the file's first error is the one reported.
///
/// # Example
/// ```
/// use poincare_model::{OdeFile, OdeFileError};
///
/// let file = OdeFile::parse(
///     r#"
///     name = "ball"
///     [[state]]
///     name = "h"
///     initial = 10.0
///     rhs = "v"
///     [[state]]
///     name = "v"
///     initial = 0.0
///     rhs = "-g + u"
///     [parameters]
///     g = 9.81
///     [inputs]
///     u = 0.5
///     [simulate]
///     tf = 1.0
///     "#,
/// )
/// .unwrap();
/// assert_eq!(file.model().name(), "ball");
/// assert_eq!(file.model().initial_values(), &[Some(10.0), Some(0.0)]);
/// assert_eq!(file.model().parameter_defaults(), &[Some(9.81)]);
/// assert_eq!(file.inputs(), &[0.5]);
/// assert_eq!(file.simulate()["tf"].as_float(), Some(1.0));
///
/// let err = OdeFile::parse("[[state]]\nname = \"x\"\ninitial = 0\nrhs = \"1 +\"\n").unwrap_err();
/// assert!(matches!(err, OdeFileError::Rhs { ref state, .. } if state == "x"));
///
/// // A front end's own reading of [simulate].
/// #[derive(serde::Deserialize, Default, Debug)]
/// #[serde(deny_unknown_fields)]
/// struct Settings {
///     tf: Option<f64>,
/// }
/// let text = "[[state]]\nname = \"x\"\ninitial = 1\nrhs = \"-x\"\n[simulate]\ntf = 2\nrtol = 1\n";
/// let err = OdeFile::<Settings>::parse_with(text).unwrap_err();
/// assert!(err.to_string().starts_with("line 7, column 1: unknown field `rtol`"), "{err}");
/// let file = OdeFile::<Settings>::parse_with(&text.replace("rtol = 1\n", "")).unwrap();
/// assert_eq!(file.simulate().tf, Some(2.0));
/// ```
#[derive(Debug, Clone)]
pub struct OdeFile<S = toml::Table> {
    model: OdeModel,
    inputs: Vec<f64>,
    simulate: S,
}

impl OdeFile {
    /// Whether the top table of a TOML file is an ODE model file: it has `[[state]]` entries,
    /// which no dynamics model file or control-system file has. This is how `poincare
    /// simulate`, `poincare codegen` and Python's `load_model` tell the kinds of file apart.
    ///
    /// ```
    /// use poincare_model::OdeFile;
    ///
    /// let ode: toml::Table = toml::from_str("[[state]]\nname = \"x\"\ninitial = 1\nrhs = \"-x\"\n").unwrap();
    /// assert!(OdeFile::is_ode_table(&ode));
    /// let dynamics: toml::Table = toml::from_str("[[bodies]]\nname = \"link\"\n").unwrap();
    /// assert!(!OdeFile::is_ode_table(&dynamics));
    /// ```
    pub fn is_ode_table(top: &toml::Table) -> bool {
        top.contains_key("state")
    }

    /// Reads the ODE model file at `path`, its `[simulate]` table as written.
    ///
    /// # Errors
    /// [`OdeFileError::Io`] naming the file when it cannot be read; otherwise those of
    /// [`OdeFile::parse`].
    pub fn read(path: &Path) -> Result<OdeFile, OdeFileError> {
        OdeFile::read_with(path)
    }

    /// Reads the text of an ODE model file, its `[simulate]` table as written (empty without
    /// one).
    ///
    /// # Errors
    /// Those of [`OdeFile::parse_with`].
    pub fn parse(text: &str) -> Result<OdeFile, OdeFileError> {
        OdeFile::parse_with(text)
    }
}

impl<S: DeserializeOwned + Default> OdeFile<S> {
    /// Reads the ODE model file at `path`, its `[simulate]` table as `S`.
    ///
    /// # Errors
    /// [`OdeFileError::Io`] naming the file when it cannot be read; otherwise those of
    /// [`OdeFile::parse_with`].
    pub fn read_with(path: &Path) -> Result<OdeFile<S>, OdeFileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| OdeFileError::Io { path: path.to_path_buf(), source })?;
        OdeFile::parse_with(&text)
    }

    /// Reads the text of an ODE model file, its `[simulate]` table as `S` (`S::default()`
    /// without one). The checks run in this order: the TOML (`[simulate]` included), the
    /// states (the time name, then each state's name and right-hand side), the parameters, the
    /// inputs, the mass block, and last the model as a whole.
    ///
    /// # Errors
    /// [`OdeFileError::Toml`] (with its line and column) for text that is no TOML, an unknown
    /// key or a missing or mistyped entry (in `[simulate]` too, as `S` reads it);
    /// [`OdeFileError::NoStates`];
    /// [`OdeFileError::NameSyntax`] and [`OdeFileError::NotAName`] for a name that is not a
    /// plain name; [`OdeFileError::Rhs`], [`OdeFileError::MassEntry`] and
    /// [`OdeFileError::MassMatrix`] for expressions that do not parse or fit;
    /// [`OdeFileError::MassFirst`] for a mass block starting at no state;
    /// [`OdeFileError::NotANumber`] for a parameter or input value; [`OdeFileError::Model`]
    /// for equations that do not make a model.
    pub fn parse_with(text: &str) -> Result<OdeFile<S>, OdeFileError> {
        let file: ModelFile<S> = toml::from_str(text).map_err(|e| toml_error(text, e))?;
        if file.state.is_empty() {
            return Err(OdeFileError::NoStates);
        }
        let t = symbol(file.time.as_deref().unwrap_or("t"), "time")?;
        let mut b = OdeModel::builder(t).name(file.name.as_deref().unwrap_or("model"));
        for s in &file.state {
            let x = symbol(&s.name, "state name")?;
            let rhs = parse(&s.rhs).map_err(|source| OdeFileError::Rhs { state: s.name.clone(), source })?;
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
                .ok_or_else(|| OdeFileError::MassFirst { name: m.first.clone() })?;
            let rows = m
                .matrix
                .iter()
                .enumerate()
                .map(|(i, row)| {
                    row.iter()
                        .enumerate()
                        .map(|(j, e)| {
                            parse(e).map_err(|source| OdeFileError::MassEntry {
                                row: i + 1,
                                column: j + 1,
                                source,
                            })
                        })
                        .collect()
                })
                .collect::<Result<Vec<Vec<Expr>>, OdeFileError>>()?;
            let matrix = Matrix::from_rows(rows).map_err(|source| OdeFileError::MassMatrix { source })?;
            b = b.mass_block(MassBlock::new(first, matrix));
        }
        let model = b.build()?;
        Ok(OdeFile { model, inputs, simulate: file.simulate })
    }
}

impl<S> OdeFile<S> {
    /// The model.
    pub fn model(&self) -> &OdeModel {
        &self.model
    }

    /// The values of the `[inputs]`, in the order of [`OdeModel::inputs`].
    pub fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    /// The `[simulate]` table.
    pub fn simulate(&self) -> &S {
        &self.simulate
    }

    /// The model, the input values and the `[simulate]` table.
    pub fn into_parts(self) -> (OdeModel, Vec<f64>, S) {
        (self.model, self.inputs, self.simulate)
    }

    /// The model a simulation integrates: its inputs held at their values as parameters. The
    /// inputs follow the parameters, each with its value from `[inputs]` as default, so that
    /// one parameter vector sets both and a stop condition may name an input like a parameter
    /// (the model has no inputs left). `overrides` replace values by name (a parameter's or an
    /// input's). Generated code keeps the inputs as inputs: see [`OdeFile::for_code`].
    ///
    /// # Errors
    /// [`ModelError::NotDeclared`] (role `parameter or input`) for an override that names
    /// neither a parameter nor an input.
    pub fn with_constant_inputs(&self, overrides: &[(&str, f64)]) -> Result<OdeModel, ModelError> {
        let (names, values) = self.values(overrides)?;
        self.rebuild(self.model.initial_values(), &[], names.into_iter().zip(values))
    }

    /// The model generated code takes, its inputs kept as inputs, with `overrides` (by name, a
    /// state's, a parameter's or an input's) replacing the initial values, the parameters'
    /// defaults and the inputs' values; returns the model and the inputs' values, the generated
    /// drivers' constant inputs (`CodegenOptions::inputs`). Without overrides it is
    /// [`OdeFile::model`] and [`OdeFile::inputs`].
    ///
    /// # Example
    /// ```
    /// use poincare_model::OdeFile;
    ///
    /// let text = "[[state]]\nname = \"h\"\ninitial = 1.0\nrhs = \"u - g\"\n[parameters]\ng = 9.81\n[inputs]\nu = 1.0\n";
    /// let file = OdeFile::parse(text).unwrap();
    /// let (model, inputs) = file.for_code(&[("u", 2.0), ("g", 1.62), ("h", 3.0)]).unwrap();
    /// assert_eq!(model.n_inputs(), 1);
    /// assert_eq!(inputs, [2.0]);
    /// assert_eq!(model.parameter_values(&[]).unwrap(), [1.62]);
    /// assert_eq!(model.initial_state(&[]).unwrap(), [3.0]);
    /// ```
    ///
    /// # Errors
    /// [`ModelError::NotDeclared`] (role `parameter or input`) for an override that names
    /// neither a state, a parameter nor an input.
    pub fn for_code(&self, overrides: &[(&str, f64)]) -> Result<(OdeModel, Vec<f64>), ModelError> {
        let (states, others): (Vec<_>, Vec<_>) =
            overrides.iter().copied().partition(|(n, _)| self.model.state_index(n).is_some());
        let (names, mut values) = self.values(&others)?;
        let inputs = values.split_off(self.model.n_parameters());
        let initial: Vec<Option<f64>> = self.model.initial_state(&states)?.into_iter().map(Some).collect();
        let model = self.rebuild(&initial, self.model.inputs(), names.into_iter().zip(values))?;
        Ok((model, inputs))
    }

    /// The parameters then the inputs, and their values: the defaults and `[inputs]` values
    /// with `overrides` applied.
    fn values(&self, overrides: &[(&str, f64)]) -> Result<(Vec<Expr>, Vec<f64>), ModelError> {
        let m = &self.model;
        let names: Vec<Expr> = m.parameters().iter().chain(m.inputs()).copied().collect();
        let defaults: Vec<Option<f64>> =
            m.parameter_defaults().iter().copied().chain(self.inputs.iter().map(|v| Some(*v))).collect();
        let values = resolve_values(&names, &defaults, overrides, "parameter or input")?;
        Ok((names, values))
    }

    /// The file's model with these initial values, inputs and parameters (with their values).
    fn rebuild(
        &self,
        initial: &[Option<f64>],
        inputs: &[Expr],
        parameters: impl IntoIterator<Item = (Expr, f64)>,
    ) -> Result<OdeModel, ModelError> {
        let m = &self.model;
        let mut b = OdeModel::builder(m.time()).name(m.name()).states(m.states(), m.rhs());
        for (&x, v) in m.states().iter().zip(initial) {
            if let Some(v) = v {
                b = b.initial(x, *v);
            }
        }
        for &u in inputs {
            b = b.input(u);
        }
        for (p, v) in parameters {
            b = b.parameter(p, Some(v));
        }
        if let Some(mass) = m.mass() {
            b = b.mass_block(mass.clone());
        }
        b.build()
    }
}
