//! Control-system files (docs/system-format.md): the open loop with inputs given as
//! expressions of `t` and `x`, or the closed loop under `--law io_linearize`. Outputs `y` and
//! inputs `u` are recorded next to the states.

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, ClosedLoopSpec, CompiledModel, Method, OdeModel};
use poincare_nlcontrol::{Generic, System, SystemFile};

use super::law::{LAWS, new_inputs, parse_poles};
use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, bad, check_symbols, expressions, set_values};
use super::values::{Given, resolve};
use crate::error::CliError;
use crate::simulate_cmd::SimulateArgs;

/// Reads the system file (its `[simulate]` table is the command's, not the system's).
fn system_file(path: &Path, file: &str, text: &str, top: &toml::Table) -> Result<SystemFile, CliError> {
    let mut sf = if top.contains_key("simulate") {
        let mut rest = top.clone();
        rest.remove("simulate");
        let text = toml::to_string(&rest).map_err(|e| bad(file, e))?;
        SystemFile::from_toml(&text)
    } else {
        SystemFile::from_toml(text)
    }
    .map_err(CliError::system(file))?;
    sf.base_dir = path.parent().map(Path::to_path_buf);
    Ok(sf)
}

/// The system of the file compiled with the given values, in open or closed loop.
pub(crate) fn plan(
    path: &Path,
    file: &str,
    text: &str,
    top: &toml::Table,
    args: &SimulateArgs,
) -> Result<Plan, CliError> {
    let settings = ModelSimulate::from_table(file, top)?;
    let sys = system_file(path, file, text, top)?.system().map_err(CliError::system(file))?;
    let t = Expr::symbol("t");
    let states = sys.x().to_vec();
    let mut param_symbols = sys.theta().to_vec();
    param_symbols.extend_from_slice(sys.constants());
    let params: Vec<(Expr, Option<f64>)> = param_symbols.iter().map(|s| (*s, None)).collect();

    // `--set` on an input holds it at that value.
    let is_input = |n: &str| sys.u().iter().any(|u| u.as_symbol() == Some(n));
    let mut set = set_values(&args.set)?;
    let held: Vec<String> =
        set.iter().filter(|(n, _)| is_input(n)).map(|(n, v)| format!("{n}={v:?}")).collect();
    set.retain(|(n, _)| !is_input(n));
    let mut input_items = args.input.clone();
    input_items.extend(held);
    let initial = ModelSimulate::table_values(&settings.initial, file, "initial")?;
    let parameters = ModelSimulate::table_values(&settings.parameters, file, "parameters")?;
    let given = Given { initial: &initial, parameters: &parameters, set: &set };
    let values = resolve(file, &states, &params, &given)?;

    let solver = settings.solver();
    let setup = Setup {
        sys: &sys,
        file,
        t,
        states: &states,
        params: &values.params,
        param_symbols: &param_symbols,
        method: method(args, &solver),
    };
    let (system, columns) = match args.law.clone().or(settings.law.clone()).as_deref() {
        None => open_loop(&setup, args, &settings, &input_items)?,
        Some("io_linearize") => {
            if !input_items.is_empty() || !settings.inputs.is_empty() {
                return Err(bad("--input", "the inputs are set by the control law; drop --input"));
            }
            io_linearized(&setup, args, &settings)?
        }
        Some(other) => return Err(CliError::UnknownLaw { name: other.to_string(), known: LAWS.join(", ") }),
    };
    let name = Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("system").to_string();
    Ok(Plan { name, system, method: setup.method, x0: values.x0, settings: solver, columns: Some(columns) })
}

/// What both loops need: the system, its symbols and values, and the method.
struct Setup<'a> {
    sys: &'a System,
    file: &'a str,
    t: Expr,
    states: &'a [Expr],
    params: &'a [(Expr, f64)],
    param_symbols: &'a [Expr],
    method: Method,
}

impl Setup<'_> {
    /// The time and the parameters (what references may use).
    fn time_and_params(&self) -> Vec<Expr> {
        let mut v = vec![self.t];
        v.extend_from_slice(self.param_symbols);
        v
    }

    /// Column names: the output labels, then `extra`, each made distinct from the states.
    fn column_names(&self, extra: impl IntoIterator<Item = String>) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let mut taken: Vec<String> = self.states.iter().map(Expr::to_string).collect();
        for label in self.sys.y().iter().cloned().chain(extra) {
            let n = unique_name(&label, &taken);
            taken.push(n.clone());
            names.push(n);
        }
        names
    }
}

type Loop = (Box<dyn poincare_jit::OdeSystem>, Columns);

/// `x' = f + g u(t, x)` with the given input expressions (zero for inputs not given).
fn open_loop(
    s: &Setup<'_>,
    args: &SimulateArgs,
    settings: &ModelSimulate,
    items: &[String],
) -> Result<Loop, CliError> {
    let (sys, file) = (s.sys, s.file);
    if !args.poles.is_empty() || !settings.poles.is_empty() {
        return Err(bad("--poles", "poles need a control law (--law io_linearize)"));
    }
    if !args.reference.is_empty() || !settings.reference.is_empty() {
        return Err(bad("--reference", "a reference needs a control law (--law io_linearize)"));
    }
    let inputs = expressions(items, &settings.inputs, "--input", file, "inputs")?;
    if let Some((name, what, _)) =
        inputs.iter().find(|(n, _, _)| sys.u().iter().all(|u| u.as_symbol() != Some(n)))
    {
        let known: Vec<String> = sys.u().iter().map(Expr::to_string).collect();
        return Err(bad(what, format!("`{name}` is not an input (inputs: {})", known.join(", "))));
    }
    let mut allowed = s.time_and_params();
    allowed.extend_from_slice(s.states);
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
    let mut b = OdeModel::builder(s.t).name("system").states(s.states, &rhs);
    for (p, v) in s.params {
        b = b.parameter(*p, Some(*v));
    }
    let model = b.build().map_err(CliError::jit(file))?;
    let compiled =
        CompiledModel::new(&model, s.method == Method::Rosenbrock23).map_err(CliError::jit(file))?;
    let theta: Vec<f64> = s.params.iter().map(|p| p.1).collect();
    let system = compiled.bind(&[], &theta).map_err(CliError::jit(file))?;
    let names = s.column_names(u_values.iter().map(|(u, _)| u.to_string()));
    let mut exprs = sys.h().to_vec();
    exprs.extend(u_values.iter().map(|(_, e)| *e));
    let columns = Columns::new(names, &exprs, s.t, s.states, s.params, None).map_err(CliError::jit(file))?;
    Ok((Box::new(system), columns))
}

/// The closed loop under the input–output linearizing law, recording `y`, the references
/// and `u`.
fn io_linearized(s: &Setup<'_>, args: &SimulateArgs, settings: &ModelSimulate) -> Result<Loop, CliError> {
    let (sys, file) = (s.sys, s.file);
    let given: Vec<String> = if args.poles.is_empty() {
        settings.poles.iter().map(|p| p.to_string()).collect()
    } else {
        args.poles.clone()
    };
    let poles = parse_poles(&given)?;
    let references = references(sys, args, settings, file, &s.time_and_params())?;
    let spec = closed_loop(sys, file, &poles, &references, s.t, s.params)?;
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
    let names = s.column_names(extra);
    let columns = Columns::new(names, &exprs, s.t, s.states, s.params, Some(law.clone()))
        .map_err(CliError::jit(file))?;
    Ok((Box::new(law), columns))
}

/// The reference of each output (by label), from `--reference` and `[simulate.reference]`.
fn references(
    sys: &System,
    args: &SimulateArgs,
    settings: &ModelSimulate,
    file: &str,
    allowed: &[Expr],
) -> Result<Vec<Option<Expr>>, CliError> {
    let given = expressions(&args.reference, &settings.reference, "--reference", file, "reference")?;
    let mut out = vec![None; sys.y().len()];
    for (label, what, e) in given {
        let i = sys.y().iter().position(|y| *y == label).ok_or_else(|| {
            bad(&what, format!("`{label}` is not an output (outputs: {})", sys.y().join(", ")))
        })?;
        check_symbols(e, allowed, &what, "t and the parameters")?;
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
