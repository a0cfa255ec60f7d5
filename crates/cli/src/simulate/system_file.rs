//! Control-system files (docs/system-format.md): the open loop with inputs given as
//! expressions of `t` and `x`, or the closed loop under a control law (`--law`), both built
//! by `poincare_nlcontrol::loop_from_file` from the file, its `[simulate]` table and the
//! options. Outputs `y`, references and inputs `u` are recorded next to the states and
//! estimates. The closed loop is also what `poincare codegen` generates code for
//! ([`closed_loop_spec`]).

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, CompiledModel};
use poincare_model::{Method, ValueSource};
use poincare_nlcontrol::{
    ClosedLoopRun, ControlLaw, FileLoop, LoopError, LoopRequest, NlError, OpenLoopRun, System, SystemFile,
    SystemLoop, loop_from_file,
};

use super::law_options::law_options;
use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, SimulateEntry, bad, expressions};
use super::values::{given_values, value_error};
use crate::error::CliError;
use crate::law_args::{LawArgs, flag_of};
use crate::simulate_cmd::SimulateArgs;

/// The command-line options that choose and shape the loop (the file's `[simulate]` table
/// fills in what is not given), shared by `poincare simulate` and `poincare codegen`.
pub(crate) struct LoopOptions<'a> {
    /// `--law` and its options.
    pub control: &'a LawArgs,
    /// `--set` items `name=value`.
    pub set: &'a [String],
    /// `--input` items `name=expression` (open loop only).
    pub input: &'a [String],
}

impl<'a> LoopOptions<'a> {
    /// The loop options of `poincare simulate`.
    pub(crate) fn of_simulate(args: &'a SimulateArgs) -> Self {
        LoopOptions { control: &args.control, set: &args.set, input: &args.input }
    }
}

/// The closed loop of a control-system file under its control law.
pub(crate) struct ClosedLoopFile {
    /// The loop: plant, decoupling matrix, drift and new inputs, parameters with values.
    pub spec: poincare_model::ClosedLoopSpec,
    /// The initial state `[x(0); θ̂(0)]`.
    pub z0: Vec<f64>,
    /// The file's solver settings.
    pub settings: SimulateEntry,
}

/// Where each input and reference was given (`--input u=…`, `FILE [simulate.inputs] u`), by
/// name, for messages.
struct Origins {
    inputs: Vec<(String, String)>,
    references: Vec<(String, String)>,
}

impl Origins {
    fn of<'a>(list: &'a [(String, String)], name: &str, file: &'a str) -> &'a str {
        list.iter().find(|(n, _)| n == name).map_or(file, |(_, what)| what)
    }
}

/// The file's system and loop with its `[simulate]` table.
struct Built {
    settings: ModelSimulate,
    built: FileLoop,
}

/// Reads the file and the options and builds the loop.
fn build(
    path: &Path,
    file: &str,
    text: &str,
    top: &toml::Table,
    opts: &LoopOptions<'_>,
) -> Result<Built, CliError> {
    let settings = ModelSimulate::from_table(file, text, top)?;
    let mut sf = SystemFile::from_toml(text).map_err(CliError::system(file))?;
    sf.base_dir = path.parent().map(Path::to_path_buf);
    let law = match opts.control.law.as_deref().or(settings.law.as_deref()) {
        None => None,
        Some(name) => Some(
            ControlLaw::from_name(name)
                .ok_or_else(|| CliError::UnknownLaw { name: name.to_string(), known: law_names() })?,
        ),
    };
    let inputs = expressions(opts.input, &settings.inputs, "--input", file, "inputs")?;
    let references =
        expressions(&opts.control.reference, &settings.reference, "--reference", file, "reference")?;
    let request = LoopRequest {
        law,
        options: law_options(opts.control, &settings.poles)?,
        values: given_values(file, &settings, opts.set)?,
        estimates: Vec::new(),
        inputs: inputs.iter().map(|(n, _, e)| (n.clone(), *e)).collect(),
        references: references.iter().map(|(n, _, e)| (n.clone(), *e)).collect(),
    };
    let origins = Origins {
        inputs: inputs.into_iter().map(|(n, w, _)| (n, w)).collect(),
        references: references.into_iter().map(|(n, w, _)| (n, w)).collect(),
    };
    let built = loop_from_file(&sf, &request).map_err(|e| loop_error(file, &origins, e))?;
    Ok(Built { settings, built })
}

/// The names of the laws, for messages.
fn law_names() -> String {
    ControlLaw::names().join(", ")
}

/// The command line's message for a loop that cannot be built, naming the flag or the entry.
fn loop_error(file: &str, origins: &Origins, e: LoopError) -> CliError {
    let input = |name: &str| Origins::of(&origins.inputs, name, file).to_string();
    let reference = |name: &str| Origins::of(&origins.references, name, file).to_string();
    match e {
        LoopError::System(e) => CliError::system(file)(e),
        LoopError::Values(v) => value_error(file, v),
        LoopError::NotAnInput { name, inputs } => {
            bad(input(&name), format!("`{name}` is not an input (inputs: {})", inputs.join(", ")))
        }
        LoopError::InputSymbol { name, symbol } => bad(
            input(&name),
            format!("unknown symbol `{symbol}` (allowed: t, the states and the parameters)"),
        ),
        LoopError::NotAnOutput { label, outputs } => {
            bad(reference(&label), format!("`{label}` is not an output (outputs: {})", outputs.join(", ")))
        }
        LoopError::ReferenceSymbol { output, symbol } => {
            bad(reference(&output), format!("unknown symbol `{symbol}` (allowed: t and the parameters)"))
        }
        LoopError::OptionWithoutLaw { option } => {
            let flag = flag_of(option);
            bad(&flag, format!("{} need a control law (--law {})", &flag[2..], law_names()))
        }
        LoopError::OptionNotRead { option, law, reads } => {
            let read = if reads.is_empty() {
                "none".to_string()
            } else {
                reads.iter().map(|o| flag_of(o)).collect::<Vec<_>>().join(", ")
            };
            bad(flag_of(option), format!("`{law}` does not read it (it reads {read})"))
        }
        LoopError::ReferenceWithoutLaw { .. } => {
            bad("--reference", format!("a reference needs a control law (--law {})", law_names()))
        }
        LoopError::InputWithLaw { .. } => {
            bad("--input", "the inputs are set by the control law; drop --input")
        }
        LoopError::NotAnEstimate { name, value, origin, estimates } => {
            let what = match origin {
                Some(ValueSource::Initial) => format!("{file} [simulate.initial] {name}"),
                _ => format!("--set {name}={value}"),
            };
            let known = if estimates.is_empty() { "none".to_string() } else { estimates.join(", ") };
            bad(
                what,
                format!(
                    "`{name}` is neither a parameter, a state nor an estimate of the loop (estimates: {known})"
                ),
            )
        }
        LoopError::Design { law, source } => match source {
            NlError::MissingOption { ref option, .. } => CliError::system_argument(flag_of(option))(source),
            NlError::InvalidOption { option, value, .. } if option == "poles" => {
                CliError::Pole { pole: value }
            }
            NlError::NotApplicable { reason, .. } => {
                CliError::Law { file: file.to_string(), law: law.name().into(), why: reason }
            }
            other => CliError::system(file)(other),
        },
        LoopError::Model(m) => CliError::jit(file)(m),
    }
}

/// The system of the file compiled with the given values, in open or closed loop.
pub(crate) fn plan(
    path: &Path,
    file: &str,
    text: &str,
    top: &toml::Table,
    args: &SimulateArgs,
) -> Result<Plan, CliError> {
    let Built { settings, built } = build(path, file, text, top, &LoopOptions::of_simulate(args))?;
    let solver = settings.solver();
    let method = method(args, &solver);
    let ((system, columns), x0, parameters) = match &built.run {
        SystemLoop::Closed(run) => {
            (closed(&built.system, file, run)?, run.z0.clone(), run.design.spec.parameters.clone())
        }
        SystemLoop::Open(run) => {
            (open(&built.system, file, run, method)?, run.x0.clone(), run.parameters.clone())
        }
    };
    let name = Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("system").to_string();
    Ok(Plan {
        name,
        system,
        method,
        x0,
        settings: solver,
        parameters,
        columns: Some(columns),
        notes: Vec::new(),
    })
}

/// The closed loop of a control-system file under its control law (`--law` or the file's
/// `law`), with the values of the file and of `--set`: what `poincare simulate` integrates.
///
/// # Errors
/// Those of `poincare simulate` for the file and the options, and [`CliError::BadArgument`]
/// when no control law is given.
pub(crate) fn closed_loop_spec(
    path: &Path,
    file: &str,
    text: &str,
    top: &toml::Table,
    opts: &LoopOptions<'_>,
) -> Result<ClosedLoopFile, CliError> {
    let no_law = || {
        bad(
            "--law",
            format!(
                "{file} is a control-system file: give a control law ({}) or `law` in [simulate]",
                law_names()
            ),
        )
    };
    let settings = ModelSimulate::from_table(file, text, top)?;
    if opts.control.law.is_none() && settings.law.is_none() {
        return Err(no_law());
    }
    let Built { settings, built } = build(path, file, text, top, opts)?;
    let SystemLoop::Closed(run) = built.run else { return Err(no_law()) };
    Ok(ClosedLoopFile { spec: run.design.spec, z0: run.z0, settings: settings.solver() })
}

type Loop = (Box<dyn poincare_model::OdeSystem>, Columns);

/// Column names: the output labels, then `extra`, each made distinct from `states`.
fn column_names(sys: &System, states: &[Expr], extra: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    let mut taken: Vec<String> = states.iter().map(Expr::to_string).collect();
    for label in sys.y().iter().cloned().chain(extra) {
        let n = unique_name(&label, &taken);
        taken.push(n.clone());
        names.push(n);
    }
    names
}

/// `x' = f + g u(t, x)` compiled, recording `y` and `u` after the states.
fn open(sys: &System, file: &str, run: &OpenLoopRun, method: Method) -> Result<Loop, CliError> {
    let compiled = CompiledModel::new(&run.model, method.uses_jacobian()).map_err(CliError::jit(file))?;
    let theta: Vec<f64> = run.parameters.iter().map(|p| p.1).collect();
    let system = compiled.bind(&[], &theta).map_err(CliError::jit(file))?;
    let names = column_names(sys, sys.x(), run.inputs.iter().map(|(u, _)| u.to_string()));
    let mut exprs = sys.h().to_vec();
    exprs.extend(run.inputs.iter().map(|(_, e)| *e));
    let t = Expr::symbol("t");
    let columns =
        Columns::new(names, &exprs, t, sys.x(), &run.parameters, None).map_err(CliError::jit(file))?;
    Ok((Box::new(system), columns))
}

/// The closed loop compiled, recording `y`, the references and `u` after the states and
/// estimates.
fn closed(sys: &System, file: &str, run: &ClosedLoopRun) -> Result<Loop, CliError> {
    let spec = &run.design.spec;
    let compiled = ClosedLoop::new(spec).map_err(CliError::jit(file))?;
    let mut extra = Vec::new();
    let mut exprs = sys.h().to_vec();
    for (label, r) in sys.y().iter().zip(&run.references) {
        if let Some(r) = r {
            extra.push(format!("{label}_ref"));
            exprs.push(*r);
        }
    }
    extra.extend(sys.u().iter().map(Expr::to_string));
    let mut z: Vec<Expr> = spec.states.clone();
    z.extend_from_slice(&spec.estimates);
    let names = column_names(sys, &z, extra);
    let columns = Columns::new(names, &exprs, spec.time, &z, &spec.parameters, Some(compiled.clone()))
        .map_err(CliError::jit(file))?;
    Ok((Box::new(compiled), columns))
}
