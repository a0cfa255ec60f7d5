//! Control-system files (docs/system-format.md): the open loop with inputs given as
//! expressions of `t` and `x`, or the closed loop under a control law (`--law`), built by
//! `poincare_nlcontrol::closed_loop` from the law's options (flags, `[simulate]`, `[design]`).
//! Outputs `y`, references and inputs `u` are recorded next to the states and estimates. The
//! closed loop is also what `poincare codegen` generates code for ([`closed_loop_spec`]).

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, CompiledModel};
use poincare_model::{ClosedLoopSpec, Method, OdeModel};
use poincare_nlcontrol::adaptive::{parse_numbers, parse_pole_lists};
use poincare_nlcontrol::{
    ClosedLoopDesign, ControlLaw, DesignOptions, NlError, System, SystemFile, closed_loop,
};

use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, SimulateEntry, bad, check_symbols, expressions, set_values};
use super::values::{Given, Values, resolve};
use crate::error::CliError;
use crate::law_args::LawArgs;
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
    pub spec: ClosedLoopSpec,
    /// The initial state `[x(0); θ̂(0)]`.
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
    /// The file's design options (`[design]`, top-level `point` and `eta`).
    design: DesignOptions,
    t: Expr,
    /// The parameters, then the constants.
    param_symbols: Vec<Expr>,
    values: Values,
    /// Initial values of names that are neither states nor parameters (estimates of a closed
    /// loop), with where each was given.
    extra_initial: Vec<(String, f64, String)>,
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
    let sf = system_file(path, file, text)?;
    let sys = sf.system().map_err(CliError::system(file))?;
    let design = sf.design_options(None).map_err(CliError::system(file))?;
    let mut param_symbols = sys.theta().to_vec();
    param_symbols.extend_from_slice(sys.constants());
    let params: Vec<(Expr, Option<f64>)> = param_symbols.iter().map(|s| (*s, None)).collect();

    // `--set` on an input holds it at that value.
    let is_input = |n: &str| sys.u().iter().any(|u| u.as_symbol() == Some(n));
    let known = |n: &str| sys.x().iter().chain(&param_symbols).any(|s| s.as_symbol() == Some(n));
    let mut set = set_values(opts.set)?;
    let held: Vec<String> =
        set.iter().filter(|(n, _)| is_input(n)).map(|(n, v)| format!("{n}={v:?}")).collect();
    set.retain(|(n, _)| !is_input(n));
    let mut input_items = opts.input.to_vec();
    input_items.extend(held);
    let mut initial = ModelSimulate::table_values(&settings.initial, file, "initial")?;
    // Names that are no state or parameter may be estimates of a closed loop: kept for later.
    let mut extra_initial: Vec<(String, f64, String)> = initial
        .iter()
        .filter(|(n, _)| !known(n))
        .map(|(n, v)| (n.clone(), *v, format!("{file} [simulate.initial] {n}")))
        .collect();
    initial.retain(|(n, _)| known(n));
    for (n, v) in set.iter().filter(|(n, _)| !known(n)) {
        extra_initial.retain(|(m, _, _)| m != n);
        extra_initial.push((n.clone(), *v, format!("--set {n}={v}")));
    }
    set.retain(|(n, _)| known(n));
    let parameters = ModelSimulate::table_values(&settings.parameters, file, "parameters")?;
    let given = Given { initial: &initial, parameters: &parameters, set: &set };
    let values = resolve(file, sys.x(), &params, &given)?;
    Ok(Prepared {
        settings,
        sys,
        design,
        t: Expr::symbol("t"),
        param_symbols,
        values,
        extra_initial,
        input_items,
    })
}

/// The names of the laws, for messages.
fn law_names() -> String {
    ControlLaw::names().join(", ")
}

impl Prepared {
    /// The control law (`--law` or the file's `law`), `None` for the open loop; unknown laws
    /// are refused.
    fn law(&self, opts: &LoopOptions<'_>) -> Result<Option<ControlLaw>, CliError> {
        match opts.control.law.as_deref().or(self.settings.law.as_deref()) {
            None => Ok(None),
            Some(name) => ControlLaw::from_name(name)
                .map(Some)
                .ok_or_else(|| CliError::UnknownLaw { name: name.to_string(), known: law_names() }),
        }
    }

    /// The time and the parameters (what references may use).
    fn time_and_params(&self) -> Vec<Expr> {
        let mut v = vec![self.t];
        v.extend_from_slice(&self.param_symbols);
        v
    }

    /// Column names: the output labels, then `extra`, each made distinct from `states`.
    fn column_names(&self, states: &[Expr], extra: impl IntoIterator<Item = String>) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let mut taken: Vec<String> = states.iter().map(Expr::to_string).collect();
        for label in self.sys.y().iter().cloned().chain(extra) {
            let n = unique_name(&label, &taken);
            taken.push(n.clone());
            names.push(n);
        }
        names
    }

    /// Initial values given for names that are no state or parameter, refused in open loop.
    fn no_extra_initial(&self) -> Result<(), CliError> {
        match self.extra_initial.first() {
            None => Ok(()),
            Some((name, _, what)) if what.starts_with("--set") => {
                Err(bad(what, format!("`{name}` is neither a parameter, an input nor a state of the model")))
            }
            Some((_, _, what)) => Err(bad(what, "not a state of the model")),
        }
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
    let ((system, columns), x0) = match p.law(&opts)? {
        Some(law) => closed(&p, file, &opts, law)?,
        None => {
            p.no_extra_initial()?;
            let (system, columns) = open_loop(&p, file, &opts, method)?;
            ((system, columns), p.values.x0.clone())
        }
    };
    let name = Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or("system").to_string();
    Ok(Plan { name, system, method, x0, settings: solver, columns: Some(columns) })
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
    let Some(law) = p.law(opts)? else {
        return Err(bad(
            "--law",
            format!(
                "{file} is a control-system file: give a control law ({}) or `law` in [simulate]",
                law_names()
            ),
        ));
    };
    let (design, _) = design_loop(&p, file, opts, law)?;
    let z0 = initial_state(&p, &design)?;
    Ok(ClosedLoopFile { spec: design.spec, z0, settings: p.settings.solver() })
}

type Loop = (Box<dyn poincare_model::OdeSystem>, Columns);

/// `x' = f + g u(t, x)` with the given input expressions (zero for inputs not given).
fn open_loop(p: &Prepared, file: &str, opts: &LoopOptions<'_>, method: Method) -> Result<Loop, CliError> {
    let (sys, settings) = (&p.sys, &p.settings);
    let law_flags = [
        ("--poles", !opts.control.poles.is_empty() || !settings.poles.is_empty()),
        ("--observer-poles", opts.control.observer_poles.is_some()),
        ("--gain", opts.control.gain.is_some()),
        ("--step-gains", opts.control.step_gains.is_some()),
    ];
    if let Some((flag, _)) = law_flags.iter().find(|(_, given)| *given) {
        return Err(bad(*flag, format!("{} need a control law (--law {})", &flag[2..], law_names())));
    }
    if !opts.control.reference.is_empty() || !settings.reference.is_empty() {
        return Err(bad("--reference", format!("a reference needs a control law (--law {})", law_names())));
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
    let names = p.column_names(sys.x(), u_values.iter().map(|(u, _)| u.to_string()));
    let mut exprs = sys.h().to_vec();
    exprs.extend(u_values.iter().map(|(_, e)| *e));
    let columns = Columns::new(names, &exprs, p.t, sys.x(), params, None).map_err(CliError::jit(file))?;
    Ok((Box::new(system), columns))
}

/// The closed loop under `law`, recording `y`, the references and `u` after the states and
/// estimates; with its initial state.
fn closed(
    p: &Prepared,
    file: &str,
    opts: &LoopOptions<'_>,
    law: ControlLaw,
) -> Result<(Loop, Vec<f64>), CliError> {
    let sys = &p.sys;
    let (design, references) = design_loop(p, file, opts, law)?;
    let z0 = initial_state(p, &design)?;
    let spec = &design.spec;
    let compiled = ClosedLoop::new(spec).map_err(CliError::jit(file))?;
    let mut extra = Vec::new();
    let mut exprs = sys.h().to_vec();
    for (label, r) in sys.y().iter().zip(&references) {
        if let Some(r) = r {
            extra.push(format!("{label}_ref"));
            exprs.push(*r);
        }
    }
    extra.extend(sys.u().iter().map(Expr::to_string));
    let mut z: Vec<Expr> = spec.states.clone();
    z.extend_from_slice(&spec.estimates);
    let names = p.column_names(&z, extra);
    let columns = Columns::new(names, &exprs, p.t, &z, &p.values.params, Some(compiled.clone()))
        .map_err(CliError::jit(file))?;
    Ok(((Box::new(compiled), columns), z0))
}

/// The design options of the loop: the file's `[design]` table with `[simulate] poles` and
/// the flags replacing its entries.
fn loop_options(p: &Prepared, opts: &LoopOptions<'_>) -> Result<DesignOptions, CliError> {
    let mut d = p.design.clone();
    let flag = |f: &'static str| move |e: NlError| bad(f, e.to_string());
    if !opts.control.poles.is_empty() {
        d.adaptive.poles =
            parse_pole_lists(&opts.control.poles.join(","), "poles").map_err(flag("--poles"))?;
    } else if !p.settings.poles.is_empty() {
        let text: Vec<String> = p.settings.poles.iter().map(f64::to_string).collect();
        d.adaptive.poles = parse_pole_lists(&text.join(","), "poles").map_err(flag("--poles"))?;
    }
    if let Some(t) = opts.control.observer_poles.as_deref() {
        d.adaptive.observer_poles =
            parse_pole_lists(t, "observer_poles").map_err(flag("--observer-poles"))?;
    }
    if let Some(t) = opts.control.gain.as_deref() {
        d.adaptive.gain = parse_numbers(t, "gain").map_err(flag("--gain"))?;
    }
    if let Some(t) = opts.control.step_gains.as_deref() {
        d.adaptive.step_gains = parse_numbers(t, "step_gains").map_err(flag("--step-gains"))?;
    }
    Ok(d)
}

/// The closed loop of the library under `law` and the reference of each output.
fn design_loop(
    p: &Prepared,
    file: &str,
    opts: &LoopOptions<'_>,
    law: ControlLaw,
) -> Result<(ClosedLoopDesign, Vec<Option<Expr>>), CliError> {
    if !p.input_items.is_empty() || !p.settings.inputs.is_empty() {
        return Err(bad("--input", "the inputs are set by the control law; drop --input"));
    }
    let design_opts = loop_options(p, opts)?;
    let references = references(p, opts, file)?;
    let yd: Vec<Expr> = references.iter().map(|r| r.unwrap_or_else(Expr::zero)).collect();
    let design = closed_loop(&p.sys, law, &design_opts, &yd, p.t, &p.values.params).map_err(|e| match e {
        NlError::MissingOption { ref option, .. } => {
            bad(format!("--{}", option.replace('_', "-")), e.to_string())
        }
        NlError::InvalidOption { option, value, .. } if option == "poles" => CliError::Pole { pole: value },
        NlError::NotApplicable { reason, .. } => {
            CliError::Law { file: file.to_string(), law: law.name().into(), why: reason }
        }
        other => CliError::system(file)(other),
    })?;
    Ok((design, references))
}

/// `[x(0); θ̂(0)]`: the plant's initial state, then the estimates given by name (zero otherwise).
fn initial_state(p: &Prepared, design: &ClosedLoopDesign) -> Result<Vec<f64>, CliError> {
    let estimates = &design.spec.estimates;
    let mut given = Vec::new();
    for (name, v, what) in &p.extra_initial {
        let Some(e) = estimates.iter().find(|e| e.as_symbol() == Some(name.as_str())) else {
            let known: Vec<String> = estimates.iter().map(Expr::to_string).collect();
            let known = if known.is_empty() { "none".to_string() } else { known.join(", ") };
            return Err(bad(
                what,
                format!(
                    "`{name}` is neither a parameter, a state nor an estimate of the loop (estimates: {known})"
                ),
            ));
        };
        given.push((*e, *v));
    }
    design.initial_state(&p.values.x0, &given).map_err(CliError::system("initial state"))
}

/// The reference of each output (by label), from `--reference` and `[simulate.reference]`.
fn references(p: &Prepared, opts: &LoopOptions<'_>, file: &str) -> Result<Vec<Option<Expr>>, CliError> {
    let (sys, allowed) = (&p.sys, p.time_and_params());
    let given =
        expressions(&opts.control.reference, &p.settings.reference, "--reference", file, "reference")?;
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
