//! `poincare simulate MODEL`: integrate an ODE model file and write, plot or print the
//! trajectory. The file format is described in `docs/simulate-format.md`.

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use poincare_cas::{Expr, Matrix, parse};
use poincare_jit::{
    CompiledModel, JitError, MassBlock, Method, OdeModel, OutputTimes, SolverOptions, Trajectory, simulate,
};
use serde::Deserialize;

use crate::error::CliError;

/// Options of `poincare simulate`; those given override the model file's `[simulate]` table.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The model file (TOML; see docs/simulate-format.md).
    pub model: PathBuf,
    /// Start time.
    #[arg(long)]
    pub t0: Option<f64>,
    /// End time.
    #[arg(long)]
    pub tf: Option<f64>,
    /// Relative tolerance.
    #[arg(long)]
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    #[arg(long)]
    pub atol: Option<f64>,
    /// Integration method.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Record at this many equal intervals (by dense output) instead of at every step.
    #[arg(long)]
    pub points: Option<usize>,
    /// Override a parameter or an initial state: `--set g=9.81 --set theta=0.3`.
    #[arg(long = "set")]
    pub set: Vec<String>,
    /// Write the trajectory to this file (`.csv` or `.json`); without it the CSV is printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot to this file (`.png` or `.svg`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Variables to plot, comma separated (default: all states).
    #[arg(long, value_delimiter = ',')]
    pub vars: Vec<String>,
    /// Show a progress bar on standard error.
    #[arg(long)]
    pub progress: bool,
}

/// Integration methods on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodArg {
    /// Dormand–Prince 5(4) (non-stiff; like ode45).
    Dopri5,
    /// Rosenbrock 2(3) (stiff; like ode23s).
    Rosenbrock,
}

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

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulateEntry {
    t0: Option<f64>,
    pub(crate) tf: Option<f64>,
    pub(crate) rtol: Option<f64>,
    pub(crate) atol: Option<f64>,
    method: Option<MethodArg>,
    pub(crate) points: Option<usize>,
    plot: Option<Vec<String>>,
}

fn bad(arg: impl Into<String>, why: impl std::fmt::Display) -> CliError {
    CliError::BadArgument { arg: arg.into(), why: why.to_string() }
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

/// The model, its input values and the file's simulation settings.
/// A model file read and validated: the model, its input values and `[simulate]` settings.
pub(crate) struct Loaded {
    pub(crate) model: OdeModel,
    pub(crate) inputs: Vec<f64>,
    pub(crate) settings: SimulateEntry,
}

/// Reads an ODE model file (docs/simulate-format.md).
pub(crate) fn load(path: &Path) -> Result<Loaded, CliError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| bad(&shown, e))?;
    let file: ModelFile = toml::from_str(&text).map_err(|e| bad(&shown, e.to_string().trim_end()))?;
    if file.state.is_empty() {
        return Err(bad(&shown, "the model has no [[state]] entries"));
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
    let model = b.build().map_err(|e| bad(&shown, e))?;
    Ok(Loaded { model, inputs, settings: file.simulate })
}

/// Values given by name.
type Named = Vec<(String, f64)>;

/// `name=value` overrides, split into parameters and initial states.
fn overrides(model: &OdeModel, set: &[String]) -> Result<(Named, Named), CliError> {
    let (mut params, mut states) = (Vec::new(), Vec::new());
    for item in set {
        let (name, value) = item.split_once('=').ok_or_else(|| bad(item, "expected name=value"))?;
        let (name, value) = (name.trim(), value.trim());
        let v = parse(value).and_then(|e| e.eval(&[])).map_err(CliError::cas(format!("value of {name}")))?;
        if model.state_index(name).is_some() {
            states.push((name.to_string(), v));
        } else if model.parameters().iter().any(|p| p.as_symbol() == Some(name)) {
            params.push((name.to_string(), v));
        } else {
            return Err(bad(item, format!("`{name}` is neither a parameter nor a state of the model")));
        }
    }
    Ok((params, states))
}

fn pairs(v: &[(String, f64)]) -> Vec<(&str, f64)> {
    v.iter().map(|(n, x)| (n.as_str(), *x)).collect()
}

fn write_outputs(
    tr: &Trajectory,
    args: &SimulateArgs,
    plot_vars: &[String],
) -> Result<Vec<String>, CliError> {
    let mut notes = Vec::new();
    if let Some(out) = &args.out {
        tr.write(out).map_err(|e| bad(out.display().to_string(), e))?;
        notes.push(format!("wrote {}", out.display()));
    }
    if let Some(plot) = &args.plot {
        let vars: Vec<&str> = plot_vars.iter().map(String::as_str).collect();
        tr.plot(&vars, plot, (1000, 600)).map_err(|e| bad(plot.display().to_string(), e))?;
        notes.push(format!("wrote {}", plot.display()));
    }
    Ok(notes)
}

/// Runs `poincare simulate`: the CSV trajectory when `--out` is not given, else a summary.
///
/// # Errors
/// [`CliError::Cas`] for an expression that does not parse, [`CliError::BadArgument`] for a
/// malformed model file, option or override, and for a failed simulation (after writing the
/// partial trajectory to `--out`/`--plot`).
pub fn run(args: SimulateArgs) -> Result<String, CliError> {
    let shown = args.model.display().to_string();
    let Loaded { model, inputs, settings } = load(&args.model)?;
    let (params, states) = overrides(&model, &args.set)?;
    let theta = model.parameter_values(&pairs(&params)).map_err(|e| bad(&shown, e))?;
    let x0 = model.initial_state(&pairs(&states)).map_err(|e| bad(&shown, e))?;
    let t0 = args.t0.or(settings.t0).unwrap_or(0.0);
    let tf = args.tf.or(settings.tf).ok_or_else(|| bad("--tf", "no end time (give --tf or simulate.tf)"))?;
    let method = match args.method.or(settings.method).unwrap_or(MethodArg::Dopri5) {
        MethodArg::Dopri5 => Method::Dopri5,
        MethodArg::Rosenbrock => Method::Rosenbrock23,
    };
    let mut opts = SolverOptions::default();
    opts.rtol = args.rtol.or(settings.rtol).unwrap_or(opts.rtol);
    opts.atol = args.atol.or(settings.atol).unwrap_or(opts.atol);
    if let Some(n) = args.points.or(settings.points) {
        opts.output = OutputTimes::linspace(t0, tf, n);
    }
    let plot_vars: Vec<String> = if !args.vars.is_empty() {
        args.vars.clone()
    } else if let Some(v) = &settings.plot {
        v.clone()
    } else {
        model.states().iter().map(|s| s.to_string()).collect()
    };
    for v in &plot_vars {
        if model.state_index(v).is_none() {
            return Err(bad(format!("--vars {v}"), "not a state of the model"));
        }
    }
    let compiled = CompiledModel::new(&model, method == Method::Rosenbrock23).map_err(|e| bad(&shown, e))?;
    let mut sys = compiled.bind(&inputs, &theta).map_err(|e| bad(&shown, e))?;

    let bar = args.progress.then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% t = {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let mut report = |t: f64| {
        if let Some(b) = &bar {
            b.set_position(((t - t0) / (tf - t0) * 1000.0) as u64);
            b.set_message(format!("{t:.4}"));
        }
    };
    let result = simulate(&mut sys, method, t0, &x0, tf, &opts, Some(&mut report));
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    match result {
        Ok(tr) => {
            let notes = write_outputs(&tr, &args, &plot_vars)?;
            if args.out.is_none() {
                return Ok(tr.to_csv().trim_end().to_string());
            }
            Ok(summary(model.name(), &tr, method, &notes))
        }
        Err(e) => {
            let partial = match &e {
                JitError::NonFinite { partial, .. }
                | JitError::BlowUp { partial, .. }
                | JitError::StepSizeTooSmall { partial, .. }
                | JitError::TooManySteps { partial, .. } => Some(partial),
                _ => None,
            };
            let mut why = format!("simulation failed: {e}");
            if let Some(p) = partial.filter(|p| !p.is_empty()) {
                for n in write_outputs(p, &args, &plot_vars)? {
                    why.push_str(&format!("; partial trajectory: {n}"));
                }
            }
            Err(bad(&shown, why))
        }
    }
}

fn summary(name: &str, tr: &Trajectory, method: Method, notes: &[String]) -> String {
    let s = &tr.stats;
    let mut out = format!(
        "{name}: {method:?} to t = {}, {} steps ({} rejected), {} rhs evaluations, {} points",
        tr.last().map(|l| l.0).unwrap_or(f64::NAN),
        s.steps,
        s.rejected,
        s.rhs_evals,
        tr.len()
    );
    if let Some((_, x)) = tr.last() {
        let finals: Vec<String> = tr.names().iter().zip(x).map(|(n, v)| format!("{n} = {v:.10e}")).collect();
        out.push_str(&format!("\nfinal: {}", finals.join(", ")));
    }
    for n in notes {
        out.push('\n');
        out.push_str(n);
    }
    out
}
