//! Dynamics model files (docs/model-format.md) as ODEs in the states `(q, p)`:
//! `q' = V p`, `M p' = Q − C p − F` with `M` solved numerically at every step.

use poincare_cas::{Expr, free_symbols_all};
use poincare_jit::{CompiledModel, MassBlock, OdeModel};
use poincare_multibody::{FirstOrder, create_model_sim, parse_model};

use super::run::{Columns, Plan, method, unique_name};
use super::settings::{ModelSimulate, check_symbols, expressions, set_values};
use super::values::{Given, resolve};
use crate::error::CliError;
use crate::simulate_cmd::SimulateArgs;

/// Derives the equations of a model file and compiles them with the given values.
///
/// Symbols of the generalized forces `Q` that the file does not list in `parameters` are
/// inputs: zero unless given (`--set T=1`, or an expression of `t`, `q` and `p` by
/// `--input T=…`, which may also replace a listed symbol of `Q`). Every other symbol is a
/// parameter and needs a value.
pub(crate) fn plan(file: &str, text: &str, top: &toml::Table, args: &SimulateArgs) -> Result<Plan, CliError> {
    let settings = ModelSimulate::from_table(file, top)?;
    if settings.law.is_some() || !settings.poles.is_empty() || !settings.reference.is_empty() {
        return Err(law_needs_system(file));
    }
    if args.law.is_some() || !args.poles.is_empty() || !args.reference.is_empty() {
        return Err(law_needs_system(file));
    }
    let (sys, declared) = parse_model(text).map_err(CliError::model(file))?;
    if !sys.constraints().is_empty() {
        return Err(CliError::Unsupported {
            file: file.to_string(),
            what: "models with constraints are not simulated (reduce them to independent coordinates first)"
                .into(),
        });
    }
    let eq = create_model_sim(&sys).map_err(CliError::model(file))?;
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
    let inputs = expressions(&args.input, &settings.inputs, "--input", file, "inputs")?;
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
    let mut set = set_values(&args.set)?;
    set.retain(|(n, _)| {
        let s = Expr::symbol(n);
        !declared.contains(&s) || symbols.contains(&s)
    });
    let given = Given { initial: &initial, parameters: &parameters, set: &set };
    let values = resolve(file, &states, &params, &given)?;

    let q_dot: Vec<Expr> = fo.q_dot.iter().map(|e| e.subs(&substitution)).collect();
    let rhs: Vec<Expr> = fo.rhs.iter().map(|e| e.subs(&substitution)).collect();
    let m = fo.m.subs(&substitution);
    let name = top.get("name").and_then(toml::Value::as_str).unwrap_or("model");
    let mut b = OdeModel::builder(t).name(name).states(&fo.q, &q_dot).states(&fo.p, &rhs);
    b = b.mass_block(MassBlock::new(fo.q.len(), m));
    for (s, v) in &values.params {
        b = b.parameter(*s, Some(*v));
    }
    let model = b.build().map_err(CliError::jit(file))?;
    let solver = settings.solver();
    let method = method(args, &solver);
    let compiled = CompiledModel::new(&model, method == poincare_jit::Method::Rosenbrock23)
        .map_err(CliError::jit(file))?;
    let theta: Vec<f64> = values.params.iter().map(|p| p.1).collect();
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
        Some(Columns::new(names, &exprs, t, &states, &values.params, None).map_err(CliError::jit(file))?)
    };
    Ok(Plan {
        name: name.to_string(),
        system: Box::new(system),
        method,
        x0: values.x0,
        settings: solver,
        columns,
    })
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
