//! Dynamics model files (docs/model-format.md, TOML or URDF) as ODEs in the states `(q, p)`:
//! `q' = V p`, `M p' = Q − C p − F` with `M` solved numerically at every step. The same ODE
//! is what `poincare simulate` integrates and what `poincare codegen` writes out.

use std::path::Path;

use poincare_cas::{Expr, free_symbols_all};
use poincare_jit::CompiledModel;
use poincare_model::{MassBlock, OdeModel};
use poincare_multibody::{
    FirstOrder, MultibodySystem, UrdfOptions, create_model_sim, load_urdf_model, parse_model,
};

use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, SimulateEntry, check_symbols, expressions, set_values};
use super::values::{Given, resolve};
use crate::error::CliError;
use crate::simulate_cmd::SimulateArgs;

/// A dynamics model as an ODE in the states `(q, p)` with its mass block, every value bound:
/// what `poincare simulate` integrates and `poincare codegen` writes out.
pub(crate) struct DynamicsOde {
    /// `q' = V p`, `M p' = Q − C p − F`: the initial state and every parameter's value are the
    /// model's defaults.
    pub model: OdeModel,
    /// The states, `q` then `p`.
    pub states: Vec<Expr>,
    /// The initial state (zero where not given).
    pub x0: Vec<f64>,
    /// Every parameter with its value.
    pub params: Vec<(Expr, f64)>,
    /// The inputs given as expressions (recorded as trajectory columns by `simulate`).
    pub input_columns: Vec<(String, Expr)>,
    /// The solver settings of the file's `[simulate]` table.
    pub settings: SimulateEntry,
}

/// A dynamics model read from a file: the system, its declared parameters, the `[simulate]`
/// table (empty for URDF) and the model's name.
pub(crate) struct DynamicsSource {
    /// The validated system.
    pub system: MultibodySystem,
    /// The `parameters` list of a TOML file (empty for URDF).
    pub declared: Vec<Expr>,
    /// The `[simulate]` table.
    pub settings: ModelSimulate,
    /// The model's name (`name` of a TOML file, the robot's name of a URDF file).
    pub name: String,
}

/// Whether `path` names a URDF file (by its extension).
pub(crate) fn is_urdf(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// Reads a TOML model file (already parsed as `top`) with its `[simulate]` table; a control
/// law in that table is refused (it needs a control-system file).
pub(crate) fn read_toml(file: &str, text: &str, top: &toml::Table) -> Result<DynamicsSource, CliError> {
    let settings = ModelSimulate::from_table(file, top)?;
    if settings.law.is_some() || !settings.poles.is_empty() || !settings.reference.is_empty() {
        return Err(law_needs_system(file));
    }
    let (system, declared) = parse_model(text).map_err(CliError::model(file))?;
    let name = top.get("name").and_then(toml::Value::as_str).unwrap_or("model").to_string();
    Ok(DynamicsSource { system, declared, settings, name })
}

/// Reads a URDF file (fixed base, as `poincare dynamics` reads it without options): no
/// `[simulate]` table, so every value comes from the command line or its default.
pub(crate) fn read_urdf(path: &Path) -> Result<DynamicsSource, CliError> {
    let file = path.display().to_string();
    let m = load_urdf_model(path, &UrdfOptions::default()).map_err(CliError::model(&file))?;
    let name = if m.name.is_empty() {
        path.file_stem().and_then(|s| s.to_str()).unwrap_or("model").to_string()
    } else {
        m.name
    };
    Ok(DynamicsSource { system: m.system, declared: m.parameters, settings: ModelSimulate::default(), name })
}

/// Derives the equations of a dynamics model and forms the ODE with the given values.
///
/// Symbols of the generalized forces `Q` that the file does not list in `parameters` are
/// inputs: zero unless given (`--set T=1`, or an expression of `t`, `q` and `p` by
/// `--input T=…` or `[simulate.inputs]`, which may also replace a listed symbol of `Q`).
/// Every other symbol is a parameter and needs a value.
pub(crate) fn dynamics_ode(
    file: &str,
    source: &DynamicsSource,
    set: &[String],
    input: &[String],
) -> Result<DynamicsOde, CliError> {
    let DynamicsSource { system: sys, declared, settings, name } = source;
    if !sys.constraints().is_empty() {
        return Err(CliError::Unsupported {
            file: file.to_string(),
            what: "models with constraints are not simulated (reduce them to independent coordinates first)"
                .into(),
        });
    }
    let eq = create_model_sim(sys).map_err(CliError::model(file))?;
    if eq.q.is_empty() {
        return Err(super::settings::bad(file, "the model has no coordinates to simulate"));
    }
    let fo = FirstOrder::new(&eq);
    let t = Expr::symbol("t");
    let mut states = fo.q.clone();
    states.extend_from_slice(&fo.p);

    // Symbols of Q may be replaced by input expressions.
    let q_symbols: Vec<Expr> =
        free_symbols_all(&eq.q_forces).into_iter().filter(|s| !states.contains(s) && *s != t).collect();
    let inputs = expressions(input, &settings.inputs, "--input", file, "inputs")?;
    let mut all: Vec<Expr> = fo.q_dot.clone();
    all.extend_from_slice(&fo.rhs);
    all.extend_from_slice(fo.m.as_slice());
    let symbols: Vec<Expr> =
        free_symbols_all(&all).into_iter().filter(|s| !states.contains(s) && *s != t).collect();
    let mut substitution = Vec::new();
    let mut input_columns = Vec::new();
    for (name, what, _) in &inputs {
        let s = Expr::symbol(name);
        if !q_symbols.contains(&s) {
            let known: Vec<String> = q_symbols.iter().map(Expr::to_string).collect();
            return Err(super::settings::bad(
                what,
                format!("`{name}` is not a symbol of the generalized forces (known: {})", known.join(", ")),
            ));
        }
    }
    // Parameters: every remaining symbol; undeclared symbols of Q default to zero.
    let params: Vec<(Expr, Option<f64>)> = symbols
        .iter()
        .filter(|s| inputs.iter().all(|(n, _, _)| s.as_symbol() != Some(n.as_str())))
        .map(|s| (*s, (q_symbols.contains(s) && !declared.contains(s)).then_some(0.0)))
        .collect();
    let param_symbols: Vec<Expr> = params.iter().map(|p| p.0).collect();
    let mut allowed = vec![t];
    allowed.extend_from_slice(&states);
    allowed.extend_from_slice(&param_symbols);
    for (name, what, e) in &inputs {
        check_symbols(*e, &allowed, what, "t, the coordinates, the velocities and the parameters")?;
        substitution.push((Expr::symbol(name), *e));
        input_columns.push((name.clone(), *e));
    }

    let initial = ModelSimulate::table_values(&settings.initial, file, "initial")?;
    let parameters = ModelSimulate::table_values(&settings.parameters, file, "parameters")?;
    // A listed parameter the equations do not use takes any value without effect.
    let mut set = set_values(set)?;
    set.retain(|(n, _)| {
        let s = Expr::symbol(n);
        !declared.contains(&s) || symbols.contains(&s)
    });
    let given = Given { initial: &initial, parameters: &parameters, set: &set };
    let values = resolve(file, &states, &params, &given)?;

    let q_dot: Vec<Expr> = fo.q_dot.iter().map(|e| e.subs(&substitution)).collect();
    let rhs: Vec<Expr> = fo.rhs.iter().map(|e| e.subs(&substitution)).collect();
    let m = fo.m.subs(&substitution);
    let mut b = OdeModel::builder(t).name(name).states(&fo.q, &q_dot).states(&fo.p, &rhs);
    b = b.mass_block(MassBlock::new(fo.q.len(), m));
    for (s, v) in states.iter().zip(&values.x0) {
        b = b.initial(*s, *v);
    }
    for (s, v) in &values.params {
        b = b.parameter(*s, Some(*v));
    }
    let model = b.build().map_err(CliError::jit(file))?;
    Ok(DynamicsOde {
        model,
        states,
        x0: values.x0,
        params: values.params,
        input_columns,
        settings: settings.solver(),
    })
}

/// Derives the equations of a dynamics model (a TOML file parsed as `top`, or a URDF file)
/// and compiles them with the given values: see [`dynamics_ode`].
pub(crate) fn plan(
    path: &Path,
    text: &str,
    top: Option<&toml::Table>,
    args: &SimulateArgs,
) -> Result<Plan, CliError> {
    let file = path.display().to_string();
    let file = file.as_str();
    if args.control.first_given().is_some() {
        return Err(law_needs_system(file));
    }
    let source = match top {
        Some(top) => read_toml(file, text, top)?,
        None => read_urdf(path)?,
    };
    let DynamicsOde { model, states, x0, params, input_columns, settings: solver } =
        dynamics_ode(file, &source, &args.set, &args.input)?;
    let method = method(args, &solver);
    let compiled = CompiledModel::new(&model, method == poincare_model::Method::Rosenbrock23)
        .map_err(CliError::jit(file))?;
    let theta: Vec<f64> = params.iter().map(|p| p.1).collect();
    let system = compiled.bind(&[], &theta).map_err(CliError::jit(file))?;
    let columns = if input_columns.is_empty() {
        None
    } else {
        let mut taken: Vec<String> = states.iter().map(Expr::to_string).collect();
        let mut names = Vec::new();
        for (n, _) in &input_columns {
            let unique = unique_name(n, &taken);
            taken.push(unique.clone());
            names.push(unique);
        }
        let exprs: Vec<Expr> = input_columns.iter().map(|c| c.1).collect();
        Some(
            Columns::new(names, &exprs, Expr::symbol("t"), &states, &params, None)
                .map_err(CliError::jit(file))?,
        )
    };
    Ok(Plan { name: source.name.clone(), system: Box::new(system), method, x0, settings: solver, columns })
}

fn law_needs_system(file: &str) -> CliError {
    CliError::Unsupported {
        file: file.to_string(),
        what:
            "a control law (--law, --poles, --reference) needs a control-system file (docs/system-format.md) \
               with outputs; write one with `dynamics = \"…\"` pointing at this model"
                .into(),
    }
}
