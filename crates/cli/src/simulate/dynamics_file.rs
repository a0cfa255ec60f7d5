//! Dynamics model files (docs/model-format.md, TOML or URDF) as ODEs in the states `(q, p)`:
//! `q' = V p`, `M p' = Q − C p − F` with `M` solved numerically at every step. The same ODE
//! is what `poincare simulate` integrates and what `poincare codegen` writes out.

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::CompiledModel;
use poincare_model::OdeModel;
use poincare_multibody::{
    MultibodySystem, OdeError, OdeSpec, UrdfOptions, load_robot, multibody_ode, parse_model,
};

use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, SimulateEntry, bad, expressions};
use super::values::{given_values, value_error};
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
    /// What the set-up notes: initial values moved onto the constraints, dependent
    /// constraint rows left out.
    pub notes: Vec<String>,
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

/// Reads a TOML model file (already parsed as `top`) with its `[simulate]` table; a control
/// law in that table is refused (it needs a control-system file).
pub(crate) fn read_toml(file: &str, text: &str, top: &toml::Table) -> Result<DynamicsSource, CliError> {
    let settings = ModelSimulate::from_table(file, text, top)?;
    if settings.law.is_some() || !settings.poles.is_empty() || !settings.reference.is_empty() {
        return Err(law_needs_system(file));
    }
    let (system, declared) = parse_model(text).map_err(CliError::model(file))?;
    let name = top.get("name").and_then(toml::Value::as_str).unwrap_or("model").to_string();
    Ok(DynamicsSource { system, declared, settings, name })
}

/// Reads a robot description, URDF, SDF or MJCF (fixed base, as `poincare dynamics` reads it
/// without options; `strict` for MJCF), with the loop closures of `loops`: no `[simulate]`
/// table, so every value comes from the command line or its default, except that an MJCF
/// model starts from its reference configuration (`qpos0`: as initial values, or as the
/// assembly's guesses when it has loops).
pub(crate) fn read_robot(
    path: &Path,
    loops: Option<&Path>,
    strict: bool,
) -> Result<DynamicsSource, CliError> {
    let file = path.display().to_string();
    let options = UrdfOptions { strict, ..UrdfOptions::default() };
    let m = load_robot(path, &options, loops).map_err(CliError::model(&file))?;
    let mut settings = ModelSimulate::default();
    let table = if m.system.constraints().is_empty() { &mut settings.initial } else { &mut settings.guess };
    for (q, v) in &m.initial {
        table.insert(q.to_string(), toml::Value::Float(*v));
    }
    let name = if m.name.is_empty() {
        path.file_stem().and_then(|s| s.to_str()).unwrap_or("model").to_string()
    } else {
        m.name
    };
    Ok(DynamicsSource { system: m.system, declared: m.parameters, settings, name })
}

/// Derives the equations of a dynamics model and forms the ODE with the given values
/// ([`poincare_multibody::multibody_ode`]).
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
    let DynamicsSource { system, declared, settings, name } = source;
    let inputs = expressions(input, &settings.inputs, "--input", file, "inputs")?;
    let spec = OdeSpec {
        name: name.clone(),
        declared: declared.clone(),
        inputs: inputs.iter().map(|(n, _, e)| (n.clone(), *e)).collect(),
        values: given_values(file, settings, set)?,
    };
    let mut ode = multibody_ode(system, &spec).map_err(|e| ode_error(file, &inputs, e))?;
    // Simulations and generated code start from the initial state: it must be consistent.
    if let Some(e) = ode.unassembled.take() {
        return Err(ode_error(file, &inputs, OdeError::Assembly(e)));
    }
    let input_columns = ode.inputs.iter().map(|(s, e)| (s.to_string(), *e)).collect();
    Ok(DynamicsOde {
        model: ode.model,
        states: ode.states,
        x0: ode.x0,
        settings: settings.solver(),
        params: ode.parameters,
        input_columns,
        notes: constraint_notes(&ode.moved, &ode.dropped),
    })
}

/// The command line's message for a model that does not make an ODE.
fn ode_error(file: &str, inputs: &[(String, String, Expr)], e: OdeError) -> CliError {
    let what = |name: &str| {
        inputs.iter().find(|(n, _, _)| n == name).map_or_else(|| file.to_string(), |(_, w, _)| w.clone())
    };
    match e {
        OdeError::Assembly(_) | OdeError::NoCoordinates => {
            CliError::Ode { file: file.to_string(), source: Box::new(e) }
        }
        OdeError::NotAForce { name, known } => bad(
            what(&name),
            format!("`{name}` is not a symbol of the generalized forces (known: {})", known.join(", ")),
        ),
        OdeError::InputSymbol { name, symbol } => bad(
            what(&name),
            format!(
                "unknown symbol `{symbol}` (allowed: t, the coordinates, the velocities and the parameters)"
            ),
        ),
        OdeError::Values(v) => value_error(file, v),
        OdeError::Derive(m) => CliError::model(file)(m),
        OdeError::Model(m) => CliError::jit(file)(m),
    }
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
        None => read_robot(path, args.loops.as_deref(), args.strict)?,
    };
    let DynamicsOde { model, states, x0, params, input_columns, settings: solver, notes } =
        dynamics_ode(file, &source, &args.set, &args.input)?;
    let method = method(args, &solver);
    let compiled = CompiledModel::new(&model, method.uses_jacobian()).map_err(CliError::jit(file))?;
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
    Ok(Plan {
        name: source.name.clone(),
        system: Box::new(system),
        method,
        x0,
        settings: solver,
        parameters: params,
        columns,
        notes,
    })
}

/// The notes of a constrained model's set-up: initial values that the assembly moved onto the
/// constraints, and constraint rows left out because they depend on the others.
fn constraint_notes(moved: &[String], dropped: &[String]) -> Vec<String> {
    let mut notes = Vec::new();
    if !moved.is_empty() {
        notes.push(format!("the initial values of {} were moved onto the constraints", moved.join(", ")));
    }
    if !dropped.is_empty() {
        notes.push(format!(
            "the constraint rows {} depend on the others and are left out (their multipliers are zero)",
            dropped.join(", ")
        ));
    }
    notes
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
