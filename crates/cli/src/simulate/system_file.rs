//! Control-system files (docs/system-format.md): the open loop with inputs given as
//! expressions of `t` and `x`, or the closed loop under `--law io_linearize`. Outputs `y` and
//! inputs `u` are recorded next to the states. The closed loop is also what `poincare codegen`
//! generates code for ([`closed_loop_spec`]).

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, ClosedLoopSpec, CompiledModel, Method, OdeModel};
use poincare_nlcontrol::{Generic, System, SystemFile};

use super::law::{LAWS, new_inputs, parse_poles};
use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, SimulateEntry, bad, check_symbols, expressions, set_values};
use super::values::{Given, Values, resolve};
use crate::error::CliError;
use crate::simulate_cmd::SimulateArgs;

/// The command-line options that choose and shape the loop (the file's `[simulate]` table
/// fills in what is not given), shared by `poincare simulate` and `poincare codegen`.
pub(crate) struct LoopOptions<'a> {
    /// `--law`.
    pub law: Option<&'a str>,
    /// `--poles`, as given.
    pub poles: &'a [String],
    /// `--reference` items `label=expression`.
    pub reference: &'a [String],
    /// `--set` items `name=value`.
    pub set: &'a [String],
    /// `--input` items `name=expression` (open loop only).
    pub input: &'a [String],
}

impl<'a> LoopOptions<'a> {
    /// The loop options of `poincare simulate`.
    pub(crate) fn of_simulate(args: &'a SimulateArgs) -> Self {
        LoopOptions {
            law: args.law.as_deref(),
            poles: &args.poles,
            reference: &args.reference,
            set: &args.set,
            input: &args.input,
        }
    }
}

/// The closed loop of a control-system file under its control law.
pub(crate) struct ClosedLoopFile {
    /// The loop: plant, decoupling matrix, drift and new inputs, parameters with values.
    pub spec: ClosedLoopSpec,
    /// The initial state (the plant has no estimates).
    pub z0: Vec<f64>,
    /// The file's solver settings.
    pub settings: SimulateEntry,
}

/// Reads the system file (its `[simulate]` table is kept by `SystemFile` as written).
fn system_file(path: &Path, file: &str, text: &str) -> Result<SystemFile, CliError> {
    let mut sf = SystemFile::from_toml(text).map_err(CliError::system(file))?;
    sf.base_dir = path.parent().map(Path::to_path_buf);
    Ok(sf)
}

/// The system of a file with its values and the `[simulate]` table.
struct Prepared {
    settings: ModelSimulate,
    sys: System,
    t: Expr,
    /// The parameters, then the constants.
    param_symbols: Vec<Expr>,
    values: Values,
    /// `--input` items, then `--set` items that hold an input.
    input_items: Vec<String>,
}

fn prepare(
    path: &Path,
    file: &str,
    text: &str,
    top: &toml::Table,
    opts: &LoopOptions<'_>,
) -> Result<Prepared, CliError> {
    let settings = ModelSimulate::from_table(file, top)?;
    let sys = system_file(path, file, text)?.system().map_err(CliError::system(file))?;
    let mut param_symbols = sys.theta().to_vec();
    param_symbols.extend_from_slice(sys.constants());
    let params: Vec<(Expr, Option<f64>)> = param_symbols.iter().map(|s| (*s, None)).collect();

    // `--set` on an input holds it at that value.
    let is_input = |n: &str| sys.u().iter().any(|u| u.as_symbol() == Some(n));
    let mut set = set_values(opts.set)?;
    let held: Vec<String> =
        set.iter().filter(|(n, _)| is_input(n)).map(|(n, v)| format!("{n}={v:?}")).collect();
    set.retain(|(n, _)| !is_input(n));
    let mut input_items = opts.input.to_vec();
    input_items.extend(held);
    let initial = ModelSimulate::table_values(&settings.initial, file, "initial")?;
    let parameters = ModelSimulate::table_values(&settings.parameters, file, "parameters")?;
    let given = Given { initial: &initial, parameters: &parameters, set: &set };
    let values = resolve(file, sys.x(), &params, &given)?;
    Ok(Prepared { settings, sys, t: Expr::symbol("t"), param_symbols, values, input_items })
}

impl Prepared {
    /// Whether the loop is closed (`--law` or the file's `law`), refusing unknown laws.
    fn closes_the_loop(&self, opts: &LoopOptions<'_>) -> Result<bool, CliError> {
        match opts.law.or(self.settings.law.as_deref()) {
            None => Ok(false),
            Some("io_linearize") => Ok(true),
            Some(other) => Err(CliError::UnknownLaw { name: other.to_string(), known: LAWS.join(", ") }),
        }
    }

    /// The time and the parameters (what references may use).
    fn time_and_params(&self) -> Vec<Expr> {
        let mut v = vec![self.t];
        v.extend_from_slice(&self.param_symbols);
        v
    }

    /// Column names: the output labels, then `extra`, each made distinct from the states.
    fn column_names(&self, extra: impl IntoIterator<Item = String>) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let mut taken: Vec<String> = self.sys.x().iter().map(Expr::to_string).collect();
        for label in self.sys.y().iter().cloned().chain(extra) {
            let n = unique_name(&label, &taken);
            taken.push(n.clone());
            names.push(n);
        }
        names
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
    let opts = LoopOptions::of_simulate(args);
    let p = prepare(path, file, text, top, &opts)?;
    let solver = p.settings.solver();
    let method = method(args, &solver);
    let (system, columns) = if p.closes_the_loop(&opts)? {
        io_linearized(&p, file, &opts)?
    } else {
        open_loop(&p, file, &opts, method)?
    };
    let name = Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("system").to_string();
    Ok(Plan { name, system, method, x0: p.values.x0, settings: solver, columns: Some(columns) })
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
    let p = prepare(path, file, text, top, opts)?;
    if !p.closes_the_loop(opts)? {
        return Err(bad(
            "--law",
            format!(
                "{file} is a control-system file: give a control law ({}) or `law` in [simulate]",
                LAWS.join(", ")
            ),
        ));
    }
    let (spec, _) = io_linearized_spec(&p, file, opts)?;
    Ok(ClosedLoopFile { spec, z0: p.values.x0, settings: p.settings.solver() })
}

type Loop = (Box<dyn poincare_jit::OdeSystem>, Columns);

/// `x' = f + g u(t, x)` with the given input expressions (zero for inputs not given).
fn open_loop(p: &Prepared, file: &str, opts: &LoopOptions<'_>, method: Method) -> Result<Loop, CliError> {
    let (sys, settings) = (&p.sys, &p.settings);
    if !opts.poles.is_empty() || !settings.poles.is_empty() {
        return Err(bad("--poles", "poles need a control law (--law io_linearize)"));
    }
    if !opts.reference.is_empty() || !settings.reference.is_empty() {
        return Err(bad("--reference", "a reference needs a control law (--law io_linearize)"));
    }
    let inputs = expressions(&p.input_items, &settings.inputs, "--input", file, "inputs")?;
    if let Some((name, what, _)) =
        inputs.iter().find(|(n, _, _)| sys.u().iter().all(|u| u.as_symbol() != Some(n)))
    {
        let known: Vec<String> = sys.u().iter().map(Expr::to_string).collect();
        return Err(bad(what, format!("`{name}` is not an input (inputs: {})", known.join(", "))));
    }
    let mut allowed = p.time_and_params();
    allowed.extend_from_slice(sys.x());
    let mut u_values = Vec::new();
    for u in sys.u() {
        let e = match inputs.iter().find(|(n, _, _)| u.as_symbol() == Some(n.as_str())) {
            Some((_, what, e)) => {
                check_symbols(*e, &allowed, what, "t, the states and the parameters")?;
                *e
            }
            None => Expr::zero(),
        };
        u_values.push((*u, e));
    }
    let rhs: Vec<Expr> = sys.rhs().iter().map(|e| e.subs(&u_values)).collect();
    let params = &p.values.params;
    let mut b = OdeModel::builder(p.t).name("system").states(sys.x(), &rhs);
    for (s, v) in params {
        b = b.parameter(*s, Some(*v));
    }
    let model = b.build().map_err(CliError::jit(file))?;
    let compiled = CompiledModel::new(&model, method == Method::Rosenbrock23).map_err(CliError::jit(file))?;
    let theta: Vec<f64> = params.iter().map(|p| p.1).collect();
    let system = compiled.bind(&[], &theta).map_err(CliError::jit(file))?;
    let names = p.column_names(u_values.iter().map(|(u, _)| u.to_string()));
    let mut exprs = sys.h().to_vec();
    exprs.extend(u_values.iter().map(|(_, e)| *e));
    let columns = Columns::new(names, &exprs, p.t, sys.x(), params, None).map_err(CliError::jit(file))?;
    Ok((Box::new(system), columns))
}

/// The closed loop under the input–output linearizing law, recording `y`, the references
/// and `u`.
fn io_linearized(p: &Prepared, file: &str, opts: &LoopOptions<'_>) -> Result<Loop, CliError> {
    let sys = &p.sys;
    let (spec, references) = io_linearized_spec(p, file, opts)?;
    let law = ClosedLoop::new(&spec).map_err(CliError::jit(file))?;
    let mut extra = Vec::new();
    let mut exprs = sys.h().to_vec();
    for (label, r) in sys.y().iter().zip(&references) {
        if let Some(r) = r {
            extra.push(format!("{label}_ref"));
            exprs.push(*r);
        }
    }
    extra.extend(sys.u().iter().map(Expr::to_string));
    let names = p.column_names(extra);
    let columns = Columns::new(names, &exprs, p.t, sys.x(), &p.values.params, Some(law.clone()))
        .map_err(CliError::jit(file))?;
    Ok((Box::new(law), columns))
}

/// The spec of the input–output linearizing loop and the reference of each output.
fn io_linearized_spec(
    p: &Prepared,
    file: &str,
    opts: &LoopOptions<'_>,
) -> Result<(ClosedLoopSpec, Vec<Option<Expr>>), CliError> {
    let (sys, settings) = (&p.sys, &p.settings);
    if !p.input_items.is_empty() || !settings.inputs.is_empty() {
        return Err(bad("--input", "the inputs are set by the control law; drop --input"));
    }
    let given: Vec<String> = if opts.poles.is_empty() {
        settings.poles.iter().map(|p| p.to_string()).collect()
    } else {
        opts.poles.to_vec()
    };
    let poles = parse_poles(&given)?;
    let references = references(p, opts, file)?;
    let spec = closed_loop(sys, file, &poles, &references, p.t, &p.values.params)?;
    Ok((spec, references))
}

/// The reference of each output (by label), from `--reference` and `[simulate.reference]`.
fn references(p: &Prepared, opts: &LoopOptions<'_>, file: &str) -> Result<Vec<Option<Expr>>, CliError> {
    let (sys, allowed) = (&p.sys, p.time_and_params());
    let given = expressions(opts.reference, &p.settings.reference, "--reference", file, "reference")?;
    let mut out = vec![None; sys.y().len()];
    for (label, what, e) in given {
        let i = sys.y().iter().position(|y| *y == label).ok_or_else(|| {
            bad(&what, format!("`{label}` is not an output (outputs: {})", sys.y().join(", ")))
        })?;
        check_symbols(e, &allowed, &what, "t and the parameters")?;
        out[i] = Some(e);
    }
    Ok(out)
}

/// The closed loop `x' = f + g u`, `u = D⁺ (v − c)` of the input–output linearizing law.
fn closed_loop(
    sys: &System,
    file: &str,
    poles: &[f64],
    references: &[Option<Expr>],
    t: Expr,
    params: &[(Expr, f64)],
) -> Result<ClosedLoopSpec, CliError> {
    let law_error = |why: String| CliError::Law { file: file.to_string(), law: "io_linearize".into(), why };
    let d = sys.decoupling(&Generic::default()).map_err(CliError::system(file))?;
    if d.rank < d.r.len() {
        return Err(law_error(format!(
            "the decoupling matrix has generic rank {} for {} outputs (try `poincare control design --method \
             singh`)",
            d.rank,
            d.r.len()
        )));
    }
    let needed = d.r.iter().copied().max().unwrap_or(0);
    if poles.len() < needed {
        let degrees: Vec<String> = sys.y().iter().zip(&d.r).map(|(y, r)| format!("{y}: {r}")).collect();
        return Err(law_error(format!(
            "{} poles given, {needed} needed (relative degrees {}); each output takes the first r poles",
            poles.len(),
            degrees.join(", ")
        )));
    }
    let reference = new_inputs(sys, &d, poles, references, t);
    Ok(ClosedLoopSpec {
        time: t,
        states: sys.x().to_vec(),
        estimates: Vec::new(),
        inputs: sys.u().to_vec(),
        parameters: params.to_vec(),
        plant: sys.rhs(),
        decoupling: d.D.clone(),
        drift: d.c.clone(),
        reference,
        update: Vec::new(),
    })
}
