//! System model files (TOML, described in `docs/system-format.md`) and the one-call analysis
//! report behind `poincare control analyze`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Complex;
use poincare_cas::{Expr, Matrix, parse};
use serde::{Deserialize, Serialize};

use crate::adaptive::{AdaptiveOptions, one_or_many, pole_lists};
use crate::analysis::Analysis;
use crate::design::{DesignOptions, ZeroDynamics, zero_dynamics};
use crate::error::NlError;
use crate::from_dynamics::{DynamicsSpec, system_from_model_file};
use crate::relative_degree::{RelativeDegrees, Structure};
use crate::system::{System, make_system};
use crate::zero_test::ZeroTest;

/// The contents of a system file: names and CAS-syntax strings.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    /// State names (absent when the system comes from a `dynamics` model).
    #[serde(default)]
    pub states: Vec<String>,
    /// A multibody model file (relative to this file) whose equations of motion give the states
    /// `(q, p)` and `f`; then `states`, `f`, `full_f` and `g` are not given.
    #[serde(default)]
    pub dynamics: Option<String>,
    /// Substitutions applied to the dynamics model first, e.g. `m2 = 0` (numbers or CAS syntax).
    #[serde(default)]
    pub substitutions: BTreeMap<String, toml::Value>,
    /// Configuration coordinates of the dynamics model left out of the state.
    #[serde(default)]
    pub ignore: Vec<String>,
    /// Input names.
    #[serde(default)]
    pub inputs: Vec<String>,
    /// Output labels (default `y1, y2, …`).
    #[serde(default)]
    pub outputs: Vec<String>,
    /// Uncertain parameters.
    #[serde(default)]
    pub parameters: Vec<String>,
    /// Known constants.
    #[serde(default)]
    pub constants: Vec<String>,
    /// Drift `f(x)` (with `g`), one string per state.
    #[serde(default)]
    pub f: Option<Vec<String>>,
    /// Full right-hand side `f(x, u)`, affine in the inputs.
    #[serde(default)]
    pub full_f: Option<Vec<String>>,
    /// Input matrix, one row (list of `m` strings) per state.
    #[serde(default)]
    pub g: Option<Vec<Vec<String>>>,
    /// Outputs `h(x)`.
    pub h: Vec<String>,
    /// Operating point: state name → value (a number, or an expression in CAS syntax);
    /// unlisted states are 0.
    #[serde(default, deserialize_with = "numbers_or_text")]
    pub point: BTreeMap<String, String>,
    /// Complementary normal-form coordinates (state names); chosen automatically when absent.
    #[serde(default)]
    pub eta: Vec<String>,
    /// The design `poincare control design` runs and its options (command-line flags override
    /// them).
    #[serde(default)]
    pub design: Option<DesignTable>,
    /// The `[simulate]` table: read by `poincare simulate` (solver, initial state, values,
    /// inputs or control law), kept here as it is written and not interpreted.
    #[serde(default)]
    pub simulate: Option<toml::Value>,
    /// The directory `dynamics` is relative to (set by [`SystemFile::load`]; the working
    /// directory otherwise).
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// A table of values written as numbers or as expressions (`x1 = 0.5`, `vx = "Vd"`), read as
/// the expressions' text (numbers printed exactly, as Rust prints `f64`).
fn numbers_or_text<'de, D: serde::Deserializer<'de>>(d: D) -> Result<BTreeMap<String, String>, D::Error> {
    let table = BTreeMap::<String, toml::Value>::deserialize(d)?;
    table
        .into_iter()
        .map(|(k, v)| {
            let text = match v {
                toml::Value::String(t) => t,
                toml::Value::Integer(n) => n.to_string(),
                toml::Value::Float(x) => format!("{x:?}"),
                other => {
                    return Err(serde::de::Error::custom(format!(
                        "point value `{k}` is a {}: give a number or an expression in quotes",
                        other.type_str()
                    )));
                }
            };
            Ok((k, text))
        })
        .collect()
}

/// The `[design]` table of a system file: a method and the options of [`DesignOptions`], the
/// adaptive parameters written next to the others (`poles`, not `adaptive.poles`), and any
/// other key in [`DesignTable::own`] for a design's own options (refused by the designs that
/// do not read them, see [`DesignOptions::check_own_options`]).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(default)]
pub struct DesignTable {
    /// The registered design name (`poincare control methods`).
    pub method: Option<String>,
    /// Series order for local designs.
    pub order: Option<usize>,
    /// Operating point: state name → value (a number or an expression); not together with the
    /// top-level `point`.
    #[serde(deserialize_with = "numbers_or_text")]
    pub point: BTreeMap<String, String>,
    /// Complementary normal-form coordinates; not together with the top-level `eta`.
    pub eta: Vec<String>,
    /// Error-dynamics poles, as [`AdaptiveOptions::poles`].
    #[serde(with = "pole_lists")]
    pub poles: Vec<Vec<Complex<f64>>>,
    /// Observer poles, as [`AdaptiveOptions::observer_poles`].
    #[serde(with = "pole_lists")]
    pub observer_poles: Vec<Vec<Complex<f64>>>,
    /// Adaptation gain, as [`AdaptiveOptions::gain`].
    #[serde(deserialize_with = "one_or_many")]
    pub gain: Vec<f64>,
    /// Backstepping gains, as [`AdaptiveOptions::step_gains`].
    pub step_gains: Vec<f64>,
    /// The other keys: a plugin design's own options ([`DesignOptions::own`]).
    #[serde(flatten)]
    pub own: BTreeMap<String, toml::Value>,
    /// The line of each key of the table in its file (set by [`SystemFile::from_toml`]).
    #[serde(skip)]
    pub lines: BTreeMap<String, usize>,
}

impl DesignTable {
    /// The adaptive parameters of the table.
    pub fn adaptive(&self) -> AdaptiveOptions {
        AdaptiveOptions {
            poles: self.poles.clone(),
            observer_poles: self.observer_poles.clone(),
            gain: self.gain.clone(),
            step_gains: self.step_gains.clone(),
        }
    }
}

/// The 1-based line of each `key = …` of the table `[name]` of a TOML text (bare or quoted
/// keys; what TOML reads is checked by the parser, this only locates keys for messages).
fn table_key_lines(text: &str, name: &str) -> BTreeMap<String, usize> {
    let mut lines = BTreeMap::new();
    let mut inside = false;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.starts_with('[') {
            inside = line.trim_start_matches('[').trim_end_matches(']').trim() == name;
        } else if inside && let Some((key, _)) = line.split_once('=') {
            let key = key.trim().trim_matches('"');
            lines.entry(key.to_string()).or_insert(i + 1);
        }
    }
    lines
}

fn parse_at(src: &str, key: &str) -> Result<Expr, NlError> {
    parse(src).map_err(|source| NlError::Expression { key: key.to_string(), source })
}

fn parse_list(list: &[String], key: &str) -> Result<Vec<Expr>, NlError> {
    list.iter().enumerate().map(|(i, s)| parse_at(s, &format!("{key}[{i}]"))).collect()
}

impl SystemFile {
    /// Reads the TOML text.
    ///
    /// # Errors
    /// [`NlError::Toml`] with the TOML reader's error.
    ///
    /// # Example
    /// ```
    /// let file = poincare_nlcontrol::SystemFile::from_toml(
    ///     "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"-x + u\"]\nh = [\"x\"]",
    /// ).unwrap();
    /// assert_eq!(file.system().unwrap().n(), 1);
    /// ```
    pub fn from_toml(text: &str) -> Result<SystemFile, NlError> {
        let mut file: SystemFile = toml::from_str(text).map_err(|source| NlError::Toml {
            position: poincare_model::toml_position(text, &source),
            source,
        })?;
        if let Some(design) = file.design.as_mut() {
            design.lines = table_key_lines(text, "design");
        }
        Ok(file)
    }

    /// Reads a system file; a `dynamics` path in it is then relative to the file's directory.
    ///
    /// # Errors
    /// [`NlError::Io`] naming the file when it cannot be read, and every error of
    /// [`SystemFile::from_toml`].
    pub fn load(path: &Path) -> Result<SystemFile, NlError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| NlError::Io { path: path.to_path_buf(), source: e.into() })?;
        let mut file = SystemFile::from_toml(&text)?;
        file.base_dir = path.parent().map(Path::to_path_buf);
        Ok(file)
    }

    /// Builds and validates the system.
    ///
    /// # Errors
    /// [`NlError::Expression`] for an unreadable expression, [`NlError::ModelFile`] for a
    /// `dynamics` file given together with `states`, `f`, `full_f` or `g` or a substitution that
    /// is neither a number nor an expression, and every error of [`crate::SystemBuilder::build`]
    /// and of [`crate::system_from_dynamics`].
    pub fn system(&self) -> Result<System, NlError> {
        if let Some(model) = &self.dynamics {
            return self.dynamics_system(model);
        }
        let syms = |v: &[String], key: &str| parse_list(v, key);
        let x = syms(&self.states, "states")?;
        let u = syms(&self.inputs, "inputs")?;
        let mut b = make_system()
            .states(&x)
            .inputs(&u)
            .parameters(&syms(&self.parameters, "parameters")?)
            .constants(&syms(&self.constants, "constants")?)
            .h(&parse_list(&self.h, "h")?);
        if !self.outputs.is_empty() {
            b = b.output_names(&self.outputs.iter().map(String::as_str).collect::<Vec<_>>());
        }
        if let Some(f) = &self.f {
            b = b.f(&parse_list(f, "f")?);
        }
        if let Some(f) = &self.full_f {
            b = b.full_f(&parse_list(f, "full_f")?);
        }
        if let Some(g) = &self.g {
            let rows = g
                .iter()
                .enumerate()
                .map(|(i, r)| parse_list(r, &format!("g[{i}]")))
                .collect::<Result<Vec<_>, _>>()?;
            b = b.g(Matrix::from_rows(rows)?);
        }
        b.build()
    }

    /// For a `dynamics` file whose model has position constraints (closed loops, holonomic
    /// rows), their residuals `φ(q)` by row name (with the file's substitutions): the
    /// manifold the system's coordinates must start on. Empty otherwise.
    ///
    /// # Errors
    /// [`NlError::DynamicsModel`] when the model cannot be read or derived.
    pub fn constraint_residuals(&self) -> Result<Vec<(String, Expr)>, NlError> {
        let Some(model) = &self.dynamics else { return Ok(Vec::new()) };
        let path = self.model_path(model);
        let located = |source| NlError::DynamicsModel { path: path.clone(), source };
        let (mb, _) = poincare_multibody::load_model(&path).map_err(located)?;
        if mb.constraints().is_empty() {
            return Ok(Vec::new());
        }
        let eq = poincare_multibody::create_model_sim(&mb).map_err(located)?;
        let mult = poincare_multibody::multiplier_form(&mb, &eq).map_err(located)?;
        let subs = self.substitution_pairs()?;
        Ok(mult.names.into_iter().zip(mult.phi).filter_map(|(n, f)| f.map(|f| (n, f.subs(&subs)))).collect())
    }

    /// The `[substitutions]` table as pairs.
    fn substitution_pairs(&self) -> Result<Vec<(Expr, Expr)>, NlError> {
        let mut substitutions = Vec::new();
        for (k, v) in &self.substitutions {
            let key = format!("substitutions.{k}");
            let value = match v {
                toml::Value::String(text) => parse_at(text, &key)?,
                toml::Value::Integer(i) => Expr::int(*i),
                toml::Value::Float(x) => Expr::float(*x),
                other => {
                    return Err(NlError::ModelFile {
                        detail: format!(
                            "{key}: expected a number or an expression, found {}",
                            other.type_str()
                        ),
                    });
                }
            };
            substitutions.push((Expr::symbol(k), value));
        }
        Ok(substitutions)
    }

    fn dynamics_system(&self, model: &str) -> Result<System, NlError> {
        if !self.states.is_empty() || self.f.is_some() || self.full_f.is_some() || self.g.is_some() {
            return Err(NlError::ModelFile {
                detail: "with `dynamics` the states and f come from the model; drop states, f, full_f and g"
                    .into(),
            });
        }
        let substitutions = self.substitution_pairs()?;
        let spec = DynamicsSpec {
            outputs: parse_list(&self.h, "h")?,
            output_names: self.outputs.clone(),
            inputs: parse_list(&self.inputs, "inputs")?,
            parameters: parse_list(&self.parameters, "parameters")?,
            substitutions,
            ignore: parse_list(&self.ignore, "ignore")?,
        };
        system_from_model_file(&self.model_path(model), &spec)
    }

    /// The `dynamics` model's path: relative to the system file's folder when it was loaded.
    fn model_path(&self, model: &str) -> PathBuf {
        match &self.base_dir {
            Some(dir) => dir.join(model),
            None => PathBuf::from(model),
        }
    }

    /// The method named by the `[design]` table, if any.
    pub fn design_method(&self) -> Option<&str> {
        self.design.as_ref().and_then(|d| d.method.as_deref())
    }

    /// The design options of the file: the operating point and complementary coordinates (at
    /// the top level or in `[design]`) and the rest of the `[design]` table; `order`, when
    /// given, replaces the table's.
    ///
    /// # Errors
    /// [`NlError::Expression`] for an unreadable value, [`NlError::ModelFile`] for
    /// `point`/`eta` given both at the top level and in `[design]`, [`NlError::Json`] for a
    /// `[design]` value that has no JSON form, [`NlError::UnknownSymbol`] for a point or `eta`
    /// entry that is not a state; with `dynamics`, every error of [`SystemFile::system`].
    ///
    /// # Example
    /// ```
    /// let file = poincare_nlcontrol::SystemFile::from_toml(
    ///     "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"-x + u\"]\nh = [\"x\"]\n\
    ///      [design]\nmethod = \"io_linearize\"\norder = 2\ngain = 5\n",
    /// ).unwrap();
    /// assert_eq!(file.design_method(), Some("io_linearize"));
    /// let opts = file.design_options(None).unwrap();
    /// assert_eq!((opts.order, opts.adaptive.gain), (Some(2), vec![5.0]));
    /// assert_eq!(file.design_options(Some(4)).unwrap().order, Some(4));
    /// ```
    pub fn design_options(&self, order: Option<usize>) -> Result<DesignOptions, NlError> {
        let table = self.design.clone().unwrap_or_default();
        let (point_key, point_src) = one_of("point", &self.point, &table.point, BTreeMap::is_empty)?;
        let (eta_key, eta_src) = one_of("eta", &self.eta, &table.eta, Vec::is_empty)?;
        // With `dynamics` the states are known only once the model is read.
        let states: Vec<String> = match self.dynamics {
            Some(_) => self.system()?.x().iter().map(Expr::to_string).collect(),
            None => self.states.clone(),
        };
        let mut point = Vec::new();
        for (k, v) in point_src {
            if !states.contains(k) {
                return Err(NlError::UnknownSymbol {
                    symbol: k.clone(),
                    location: format!("{point_key} (not a state)"),
                });
            }
            point.push((Expr::symbol(k), parse_at(v, &format!("{point_key}.{k}"))?));
        }
        // Complementary coordinates are expressions of the states (often just state names).
        let mut eta = Vec::new();
        for (i, src) in eta_src.iter().enumerate() {
            let e = parse_at(src, &format!("{eta_key}[{i}]"))?;
            if let Some(bad) = e.free_symbols().into_iter().find(|s| !states.contains(&s.to_string())) {
                return Err(NlError::UnknownSymbol {
                    symbol: bad.to_string(),
                    location: format!("{eta_key}[{i}] (not a state)"),
                });
            }
            eta.push(e);
        }
        let own = table
            .own
            .iter()
            .map(|(k, v)| {
                serde_json::to_value(v).map(|v| (k.clone(), v)).map_err(NlError::json(format!("design.{k}")))
            })
            .collect::<Result<_, _>>()?;
        let own_lines = table.lines.clone();
        Ok(DesignOptions {
            order: order.or(table.order),
            point,
            eta,
            adaptive: table.adaptive(),
            own,
            own_lines,
        })
    }
}

/// The top-level value of `key` or the `[design]` table's, with the key as written; both given
/// is an error.
fn one_of<'a, T>(
    key: &str,
    top: &'a T,
    design: &'a T,
    is_empty: impl Fn(&T) -> bool,
) -> Result<(String, &'a T), NlError> {
    match (is_empty(top), is_empty(design)) {
        (false, false) => Err(NlError::ModelFile {
            detail: format!("`{key}` is given both at the top level and in [design]; keep one"),
        }),
        (true, false) => Ok((format!("design.{key}"), design)),
        _ => Ok((key.to_string(), top)),
    }
}

/// What `poincare control analyze` reports. Its JSON ([`AnalysisReport::to_json`]) writes the
/// reason for absent zero dynamics as its message; it is not read back, since the error it
/// holds cannot be rebuilt from that text.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnalysisReport {
    /// Relative degree of every output.
    pub relative_degrees: RelativeDegrees,
    /// Generic rank of the decoupling matrix (absent when a relative degree is infinite).
    pub decoupling_rank: Option<usize>,
    /// Controllability, observability, involutivity, feedback linearizability.
    pub structure: Structure,
    /// The zero dynamics, when the decoupling matrix allows them.
    pub zero_dynamics: Option<ZeroDynamics>,
    /// Why the zero dynamics are absent: the error of [`crate::zero_dynamics`].
    #[serde(serialize_with = "message")]
    pub zero_dynamics_error: Option<NlError>,
    /// What looks like a mistake in the system rather than a property of it: no inputs, an
    /// output that depends on no state (a misspelled name becomes a new constant).
    pub notes: Vec<String>,
}

/// The notes of [`AnalysisReport::notes`] for `sys`.
fn notes(sys: &System) -> Vec<String> {
    let mut notes = Vec::new();
    if sys.u().is_empty() {
        notes.push(
            "the system has no inputs (`inputs` names none): every symbol that is not a state is held \
             constant, so nothing is controllable"
                .to_string(),
        );
    }
    for (i, (label, h)) in sys.y().iter().zip(sys.h()).enumerate() {
        let free = h.free_symbols();
        if !free.iter().any(|s| sys.x().contains(s)) {
            let what = if free.is_empty() { "a number" } else { "held constant" };
            notes.push(format!(
                "output {label} (h[{i}] = {h}) depends on no state: it is {what}; is a state's name misspelled?"
            ));
        }
    }
    notes
}

/// An error as its message (what the report's JSON holds).
fn message<S: serde::Serializer>(e: &Option<NlError>, s: S) -> Result<S::Ok, S::Error> {
    match e {
        Some(e) => s.serialize_some(&e.to_string()),
        None => s.serialize_none(),
    }
}

/// Runs the standard analyses, stores them on `sys` and returns the report.
pub fn analyze(sys: &mut System, opts: &DesignOptions, zt: &dyn ZeroTest) -> AnalysisReport {
    let relative_degrees = sys.vector_relative_degree(zt);
    let dec = sys.decoupling(zt).ok();
    let structure = sys.structure(zt);
    let (zero_dynamics, zero_dynamics_error) = match zero_dynamics(sys, opts, zt) {
        Ok(z) => (Some(z), None),
        Err(e) => (None, Some(e)),
    };
    sys.store("vector_relative_degree", Analysis::VectorRelativeDegree(relative_degrees.clone()));
    sys.store("structure", Analysis::Structure(structure.clone()));
    if let Some(d) = &dec {
        sys.store("decoupling", Analysis::Decoupling(d.clone()));
    }
    if let Some(z) = &zero_dynamics {
        sys.store("zero_dynamics", Analysis::ZeroDynamics(z.clone()));
    }
    AnalysisReport {
        relative_degrees,
        decoupling_rank: dec.map(|d| d.rank),
        structure,
        zero_dynamics,
        zero_dynamics_error,
        notes: notes(sys),
    }
}

impl AnalysisReport {
    /// JSON of the report, expressions over shared intermediates
    /// (see [`poincare_cas::to_shared_json_pretty`]).
    ///
    /// # Errors
    /// [`NlError::Json`] if serialization fails.
    pub fn to_json(&self) -> Result<String, NlError> {
        poincare_cas::to_shared_json_pretty(self).map_err(NlError::json("the analysis report"))
    }

    /// A readable summary, one fact per line.
    pub fn summary(&self) -> String {
        let yes = |b: bool| if b { "yes" } else { "no" };
        let rd = &self.relative_degrees;
        let degrees: Vec<String> = rd
            .outputs
            .iter()
            .zip(&rd.degrees)
            .map(|(y, d)| format!("{y} = {}", d.map_or("none (infinite)".to_string(), |r| r.to_string())))
            .collect();
        let s = &self.structure;
        let mut lines = vec![
            format!("relative degrees: {} (zero test: {})", degrees.join(", "), rd.zero_test),
            match self.decoupling_rank {
                Some(r) => format!("decoupling matrix: rank {r} for {} outputs", rd.outputs.len()),
                None => "decoupling matrix: undefined (an output has no finite relative degree)".into(),
            },
            format!("controllable: {} (distribution rank {})", yes(s.controllable), s.controllability_rank),
            format!("observable: {} (codistribution rank {})", yes(s.observable), s.observability_rank),
            format!("input distribution involutive: {}", yes(s.input_distribution_involutive)),
            format!("feedback linearizable: {}", yes(s.feedback_linearizable)),
        ];
        match (&self.zero_dynamics, &self.zero_dynamics_error) {
            (Some(z), _) => {
                let eta: Vec<String> = z.eta.iter().map(Expr::to_string).collect();
                lines.push(format!("zero dynamics: {} states (eta = {})", z.eta.len(), eta.join(", ")));
                if z.u_star_numeric {
                    let u: Vec<String> = z.u_star.iter().map(Expr::to_string).collect();
                    lines.push(format!(
                        "  ({}) = u*: the least-norm solution of D(x) u* = -c(x), solved numerically at each state",
                        u.join(", ")
                    ));
                }
                for (e, d) in z.eta.iter().zip(&z.eta_dot) {
                    lines.push(format!("  {e}' = {d}"));
                }
            }
            (None, Some(err)) => lines.push(format!("zero dynamics: not computed ({err})")),
            (None, None) => lines.push("zero dynamics: not computed".into()),
        }
        lines.extend(self.notes.iter().map(|n| format!("note: {n}")));
        lines.join("\n")
    }
}
