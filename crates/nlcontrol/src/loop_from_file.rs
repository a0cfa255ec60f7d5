//! The runs of a control system: from a system (or a system file) and a [`LoopRequest`], the
//! closed loop under a control law with its initial state `[x(0); θ̂(0)]`, or the open loop
//! `x' = f + g u` with the inputs given as expressions or held at values. The values by name
//! are resolved here: which name is a state, a parameter or constant, a held input or an
//! estimate, and which value is missing.

use poincare_cas::Expr;
use poincare_model::{ModelError, NamedValue, OdeModel, ValueError, ValueSource, resolve_values};

use crate::closed_loop::{ControlLaw, closed_loop};
use crate::design::DesignOptions;
use crate::loop_request::{ClosedLoopRun, LoopError, LoopRequest, OpenLoopRun, SystemLoop};
use crate::model_file::SystemFile;
use crate::system::System;

/// The system of a file and its run.
#[derive(Clone, Debug)]
pub struct FileLoop {
    /// The file's system.
    pub system: System,
    /// The loop built on it.
    pub run: SystemLoop,
}

/// The system of `file` and its run under `request`, with the file's design options
/// (`[design]`, the top-level `point` and `eta`) under the law's.
///
/// # Errors
/// [`LoopError::System`] for a file that does not make a system or design options, and those
/// of [`system_loop`].
///
/// # Example
/// ```
/// use poincare_model::{NamedValue, ValueSource};
/// use poincare_nlcontrol::{ControlLaw, LoopRequest, SystemFile, SystemLoop, loop_from_file};
///
/// let file = SystemFile::from_toml(
///     "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
///      full_f = [\"x2\", \"th*x1^2 + u\"]\nh = [\"x1\"]\n\
///      [design]\npoles = [-1, -2]\ngain = 5\n",
/// ).unwrap();
/// let request = LoopRequest {
///     law: Some(ControlLaw::AdaptiveTracking),
///     values: vec![
///         NamedValue::new("th", 0.5, ValueSource::Parameters),
///         NamedValue::new("x1", 0.2, ValueSource::Initial),
///         NamedValue::new("thetabar1", 0.4, ValueSource::Initial),
///     ],
///     ..LoopRequest::default()
/// };
/// let SystemLoop::Closed(run) = loop_from_file(&file, &request).unwrap().run else { panic!() };
/// assert_eq!(run.z0, [0.2, 0.0, 0.4]);
/// assert_eq!(run.design.spec.parameters, [(poincare_cas::Expr::symbol("th"), 0.5)]);
/// ```
pub fn loop_from_file(file: &SystemFile, request: &LoopRequest) -> Result<FileLoop, LoopError> {
    let system = file.system()?;
    let design = file.design_options(None)?;
    let mut run = system_loop(&system, &design, request)?;
    let residuals = file.constraint_residuals()?;
    if !residuals.is_empty() {
        assemble_plant(&system, &mut run, &residuals, request)?;
    }
    Ok(FileLoop { system, run })
}

/// Moves the plant's initial coordinates onto the position constraints of a system from a
/// constrained model (the reduced velocities are independent, so only positions need it).
fn assemble_plant(
    sys: &System,
    run: &mut SystemLoop,
    residuals: &[(String, Expr)],
    request: &LoopRequest,
) -> Result<(), LoopError> {
    let n = sys.x().len();
    let (x0, parameters) = match run {
        SystemLoop::Closed(r) => (&mut r.z0[..n], r.design.spec.parameters.clone()),
        SystemLoop::Open(r) => (&mut r.x0[..], r.parameters.clone()),
    };
    let given: Vec<bool> = sys
        .x()
        .iter()
        .map(|s| {
            request
                .values
                .iter()
                .rev()
                .find(|v| v.source != ValueSource::Parameters && Some(v.name.as_str()) == s.as_symbol())
                .is_some_and(|v| v.source.holds())
        })
        .collect();
    assemble_state(sys, x0, &parameters, residuals, &given)?;
    Ok(())
}

/// Moves the state `x0` of `sys` onto the position constraints `residuals` (`φ(x) = 0` by name,
/// as [`SystemFile::constraint_residuals`] gives them for a system from a constrained model),
/// with `parameters` the values of every symbol of them: the states marked `given` are held
/// where the constraints allow, the others move (Newton steps of least norm, as
/// [`ModelSystem::assemble`](poincare_model::ModelSystem::assemble) does); returns the given
/// states that had to move.
///
/// # Errors
/// [`ModelError::NotAssembled`] naming the constraint that does not close,
/// [`ModelError::ConstraintRank`] at a singular configuration, and a model error for a symbol
/// without a value.
pub fn assemble_state(
    sys: &System,
    x0: &mut [f64],
    parameters: &[(Expr, f64)],
    residuals: &[(String, Expr)],
    given: &[bool],
) -> Result<Vec<usize>, ModelError> {
    let n = sys.x().len();
    let mut b = OdeModel::builder(Expr::symbol("t")).states(sys.x(), &vec![Expr::zero(); n]);
    for (name, phi) in residuals {
        b = b.invariant(name, *phi);
    }
    for (p, v) in parameters {
        b = b.parameter(*p, Some(*v));
    }
    let model = b.build()?;
    let theta = model.parameter_values(&[])?;
    poincare_model::InterpretedModel::new(&model, false)?.bind(&[], &theta)?.assemble(0.0, x0, given)
}

/// The run of `sys` under `request`: the closed loop of [`closed_loop`] under the request's
/// law (with `design` under the law's options) and its initial state, or the open loop.
///
/// The system's parameters and constants need values; states start at zero unless given.
/// The open loop substitutes the inputs given as expressions and keeps the others as
/// parameters, at the value given by an override (zero otherwise).
///
/// # Errors
/// [`LoopError::Values`] for a value that fits nothing (a state's in a parameter table, an
/// unknown name in the open loop) or missing values, naming them; [`LoopError::NotAnInput`],
/// [`LoopError::InputSymbol`], [`LoopError::NotAnOutput`] and [`LoopError::ReferenceSymbol`]
/// naming the input or output; [`LoopError::OptionWithoutLaw`] and
/// [`LoopError::ReferenceWithoutLaw`] for law options and references without a law,
/// [`LoopError::InputWithLaw`] for inputs with one; [`LoopError::Design`] when the law does
/// not apply (naming it and the design's reason); [`LoopError::NotAnEstimate`] for an initial
/// value that names nothing of the loop; [`LoopError::Model`] when the open loop's ODE does
/// not validate.
///
/// # Example
/// ```
/// use poincare_cas::{Expr, parse};
/// use poincare_model::{NamedValue, ValueSource};
/// use poincare_nlcontrol::{DesignOptions, LoopRequest, SystemLoop, make_system, system_loop};
///
/// // x' = -k x + u with u = -x given as an expression: x' = -(k + 1) x.
/// let [x, u, k] = ["x", "u", "k"].map(Expr::symbol);
/// let sys = make_system().states(&[x]).inputs(&[u]).constants(&[k]).full_f(&[-k * x + u]).h(&[x]).build().unwrap();
/// let request = LoopRequest {
///     values: vec![NamedValue::new("k", 2.0, ValueSource::Parameters)],
///     inputs: vec![("u".into(), parse("-x").unwrap())],
///     ..LoopRequest::default()
/// };
/// let SystemLoop::Open(run) = system_loop(&sys, &DesignOptions::default(), &request).unwrap() else { panic!() };
/// assert_eq!(run.model.rhs()[0].eval(&[(x, 1.0), (k, 2.0)]).unwrap(), -3.0);
/// assert_eq!(run.parameters, [(k, 2.0)]);
/// ```
pub fn system_loop(
    sys: &System,
    design: &DesignOptions,
    request: &LoopRequest,
) -> Result<SystemLoop, LoopError> {
    let values = Values::resolve(sys, request)?;
    match request.law {
        Some(law) => closed(sys, design, request, law, values).map(SystemLoop::Closed),
        None => open(sys, request, values).map(SystemLoop::Open),
    }
}

/// The resolved values, with the held inputs and the names left for the estimates.
struct Values {
    x0: Vec<f64>,
    /// The parameters, then the constants, with their values.
    parameters: Vec<(Expr, f64)>,
    /// Inputs given a value by an override.
    held: Vec<(Expr, f64)>,
    /// Values for names that are no state, parameter, constant or input (the last per name).
    rest: Vec<NamedValue>,
}

impl Values {
    fn resolve(sys: &System, request: &LoopRequest) -> Result<Values, LoopError> {
        let symbols: Vec<Expr> = sys.theta().iter().chain(sys.constants()).copied().collect();
        let named = |list: &[Expr], n: &str| list.iter().find(|s| s.as_symbol() == Some(n)).copied();
        let (mut known, mut held, mut rest) = (Vec::new(), Vec::new(), Vec::<NamedValue>::new());
        for v in &request.values {
            if named(sys.x(), &v.name).is_some() || named(&symbols, &v.name).is_some() {
                known.push(v.clone());
            } else if let (Some(u), ValueSource::Override) = (named(sys.u(), &v.name), v.source) {
                held.retain(|(s, _)| *s != u);
                held.push((u, v.value));
            } else if v.source == ValueSource::Parameters {
                known.push(v.clone());
            } else {
                rest.retain(|r| r.name != v.name);
                rest.push(v.clone());
            }
        }
        let parameters: Vec<(Expr, Option<f64>)> = symbols.iter().map(|s| (*s, None)).collect();
        let resolved = resolve_values(sys.x(), &parameters, &known)?;
        Ok(Values { x0: resolved.x0, parameters: resolved.parameters, held, rest })
    }
}

/// The time and the parameters and constants: what references may use.
fn time_and_parameters(sys: &System) -> Vec<Expr> {
    let mut v = vec![Expr::symbol("t")];
    v.extend(sys.theta().iter().chain(sys.constants()));
    v
}

fn strings(list: &[Expr]) -> Vec<String> {
    list.iter().map(Expr::to_string).collect()
}

/// `x' = f + g u` with the given inputs substituted and the others held.
fn open(sys: &System, request: &LoopRequest, values: Values) -> Result<OpenLoopRun, LoopError> {
    if let Some(v) = values.rest.first() {
        return Err(match v.source {
            ValueSource::Initial => ValueError::NotAState { name: v.name.clone() },
            _ => ValueError::Unknown { name: v.name.clone(), value: v.value },
        }
        .into());
    }
    if let Some((name, value)) = request.estimates.first() {
        return Err(ValueError::Unknown { name: name.clone(), value: *value }.into());
    }
    if let Some(option) = request.options.first_given() {
        return Err(LoopError::OptionWithoutLaw { option });
    }
    if let Some((label, _)) = request.references.first() {
        return Err(LoopError::ReferenceWithoutLaw { output: label.clone() });
    }
    for (name, _) in &request.inputs {
        if sys.u().iter().all(|u| u.as_symbol() != Some(name.as_str())) {
            return Err(LoopError::NotAnInput { name: name.clone(), inputs: strings(sys.u()) });
        }
    }
    let mut allowed = time_and_parameters(sys);
    allowed.extend_from_slice(sys.x());
    let mut inputs = Vec::new();
    let mut parameters = values.parameters;
    for u in sys.u() {
        let given = request.inputs.iter().find(|(n, _)| u.as_symbol() == Some(n.as_str()));
        match given {
            Some((name, e)) => {
                if let Some(s) = e.free_symbols().into_iter().find(|s| !allowed.contains(s)) {
                    return Err(LoopError::InputSymbol { name: name.clone(), symbol: s.to_string() });
                }
                inputs.push((*u, *e));
            }
            None => {
                let value = values.held.iter().find(|(s, _)| s == u).map_or(0.0, |h| h.1);
                parameters.push((*u, value));
                inputs.push((*u, *u));
            }
        }
    }
    let rhs: Vec<Expr> = sys.rhs().iter().map(|e| e.subs(&inputs)).collect();
    let mut b = OdeModel::builder(Expr::symbol("t")).name("system").states(sys.x(), &rhs);
    for (s, v) in &parameters {
        b = b.parameter(*s, Some(*v));
    }
    for (s, v) in sys.x().iter().zip(&values.x0) {
        b = b.initial(*s, *v);
    }
    Ok(OpenLoopRun { model: b.build()?, x0: values.x0, parameters, inputs })
}

/// The closed loop under `law` and its initial state.
fn closed(
    sys: &System,
    design: &DesignOptions,
    request: &LoopRequest,
    law: ControlLaw,
    values: Values,
) -> Result<ClosedLoopRun, LoopError> {
    let input = request.inputs.first().map(|i| i.0.clone());
    if let Some(name) = input.or_else(|| values.held.first().map(|h| h.0.to_string())) {
        return Err(LoopError::InputWithLaw { name });
    }
    if let Some(option) = request.options.given().into_iter().find(|o| !law.reads().contains(o)) {
        return Err(LoopError::OptionNotRead { option, law, reads: law.reads() });
    }
    let references = references(sys, &request.references)?;
    let yd: Vec<Expr> = references.iter().map(|r| r.unwrap_or_else(Expr::zero)).collect();
    let opts = request.options.over(design);
    let design = closed_loop(sys, law, &opts, &yd, Expr::symbol("t"), &values.parameters)
        .map_err(|source| LoopError::Design { law, source })?;
    let estimates = &design.spec.estimates;
    // The values by name come last and win over `estimates`.
    let given = request.estimates.iter().map(|(n, v)| (n.as_str(), *v, None));
    let given = given.chain(values.rest.iter().map(|v| (v.name.as_str(), v.value, Some(v.source))));
    let mut initial = Vec::new();
    for (name, value, origin) in given {
        let Some(e) = estimates.iter().find(|e| e.as_symbol() == Some(name)) else {
            let estimates = strings(estimates);
            return Err(LoopError::NotAnEstimate { name: name.to_string(), value, origin, estimates });
        };
        initial.push((*e, value));
    }
    let z0 = design.initial_state(&values.x0, &initial)?;
    Ok(ClosedLoopRun { design, z0, references })
}

/// The reference of each output by label.
fn references(sys: &System, given: &[(String, Expr)]) -> Result<Vec<Option<Expr>>, LoopError> {
    let allowed = time_and_parameters(sys);
    let mut out = vec![None; sys.y().len()];
    for (label, e) in given {
        let i = sys
            .y()
            .iter()
            .position(|y| y == label)
            .ok_or_else(|| LoopError::NotAnOutput { label: label.clone(), outputs: sys.y().to_vec() })?;
        if let Some(s) = e.free_symbols().into_iter().find(|s| !allowed.contains(s)) {
            return Err(LoopError::ReferenceSymbol { output: label.clone(), symbol: s.to_string() });
        }
        out[i] = Some(*e);
    }
    Ok(out)
}
