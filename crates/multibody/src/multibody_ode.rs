//! The equations of motion as the ODE that integrators and code generators take: states
//! `(q, p)`, `q' = V p` and `M p' = Q − C p − F` with `M` a mass block (solved numerically at
//! every step), every parameter bound to a value. Symbols of `Q` the model does not declare
//! as parameters are inputs: zero unless given, and any symbol of `Q` may be replaced by an
//! expression of `t`, `q`, `p` and the parameters.
//!
//! A model with constraints (loops, holonomic and Pfaffian rows) keeps them in the multiplier
//! form: the mass block carries the rows `A p' = −Ȧ p − 2α A p − α² φ` and their
//! multipliers (`M p' = Q − C p − F + Aᵀ λ`), solved at run time with `M`, never inverted
//! symbolically; `α` is the parameter [`BAUMGARTE`] (Baumgarte's stabilization, default
//! [`BAUMGARTE_DEFAULT`] per second), which pulls drift back in generated code whose solver
//! does not project; the position residuals `φ` of holonomic rows and loops are the model's
//! invariants. The initial state is assembled onto the constraints: the coordinates and
//! velocities given a value are held, the others move (Newton steps of least norm), starting
//! from their guesses ([`ValueSource::Guess`]) or zero.

use poincare_cas::{Expr, free_symbols_all};
use poincare_model::{
    ConstraintRows, InterpretedModel, MassBlock, ModelError, NamedValue, OdeModel, ValueError, ValueSource,
    resolve_values,
};
use thiserror::Error;

use crate::constraints::{MultiplierEquations, multiplier_form};
use crate::equations::{Equations, create_model_sim};
use crate::error::MultibodyError;
use crate::first_order::FirstOrder;
use crate::system::{DependentRows, MultibodySystem};

/// What the ODE of a multibody model is made of besides its equations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OdeSpec {
    /// The model's name (the ODE's name).
    pub name: String,
    /// The parameters the model declares: symbols of `Q` among them need a value like every
    /// other parameter, the other symbols of `Q` are inputs that default to zero.
    pub declared: Vec<Expr>,
    /// Symbols of `Q` replaced by expressions of `t`, the coordinates, the velocities and the
    /// parameters, by name.
    pub inputs: Vec<(String, Expr)>,
    /// Initial states and parameter values by name. A parameter value (or an override) for a
    /// declared parameter that the equations do not use is accepted and has no effect. For a
    /// model with constraints the given initial states are held where the constraints allow
    /// (see the module docs).
    pub values: Vec<NamedValue>,
}

/// The ODE of a multibody model with its values.
#[derive(Clone, Debug, PartialEq)]
pub struct MultibodyOde {
    /// `q' = V p`, `M p' = Q − C p − F`, every state's initial value and every parameter's value
    /// its default.
    pub model: OdeModel,
    /// The states, `q` then `p`.
    pub states: Vec<Expr>,
    /// The initial state (zero where not given).
    pub x0: Vec<f64>,
    /// Every parameter with its value, in the model's order.
    pub parameters: Vec<(Expr, f64)>,
    /// The inputs replaced by expressions: each symbol and its expression.
    pub inputs: Vec<(Expr, Expr)>,
    /// The states whose given initial values the assembly onto the constraints changed (a
    /// given value of a dependent coordinate is a starting guess); empty without constraints.
    pub moved: Vec<String>,
    /// The constraint rows left out because they depend on the others (with
    /// [`DependentRows::Drop`]; refused otherwise), generically or at the initial state.
    pub dropped: Vec<String>,
    /// Why `x0` is not on the constraints, when no initial value was given and the zero state
    /// did not assemble (`x0` is then zero): a front end that needs a consistent initial state
    /// (a simulation, generated code's defaults) reports it; one that does not (a compiled
    /// right-hand side) may go on.
    pub unassembled: Option<ModelError>,
}

/// The name of the parameter `α` of Baumgarte's stabilization in the ODE of a constrained
/// model (see the module docs).
pub const BAUMGARTE: &str = "baumgarte";

/// The default of [`BAUMGARTE`], per second: drift decays with a time constant of 0.1 s,
/// slow enough not to stiffen the equations of mechanisms that move on the scale of seconds.
pub const BAUMGARTE_DEFAULT: f64 = 10.0;

/// Why a multibody model does not make an ODE.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum OdeError {
    /// The initial state cannot be assembled onto the constraints (a loop that does not close
    /// from the given values, or too many values held).
    #[error("the initial state does not meet the constraints: {0}")]
    Assembly(ModelError),
    /// A model without coordinates.
    #[error("the model has no coordinates to simulate")]
    NoCoordinates,
    /// An input given for a name that is no symbol of the generalized forces.
    #[error("input `{name}`: not a symbol of the generalized forces (known: {})", known.join(", "))]
    NotAForce {
        /// The name given.
        name: String,
        /// The symbols of `Q`.
        known: Vec<String>,
    },
    /// An input expression with a symbol that is not the time, a state or a parameter.
    #[error(
        "input `{name}`: unknown symbol `{symbol}` (allowed: t, the coordinates, the velocities and the parameters)"
    )]
    InputSymbol {
        /// The input.
        name: String,
        /// The stranger.
        symbol: String,
    },
    /// A value that names nothing it may name, or a parameter without a value.
    #[error(transparent)]
    Values(#[from] ValueError),
    /// Equations that do not derive.
    #[error(transparent)]
    Derive(#[from] MultibodyError),
    /// An ODE that does not validate.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Derives the equations of `sys` and forms its ODE: [`equations_ode`] after
/// [`create_model_sim`].
///
/// # Errors
/// [`OdeError::Derive`] for equations that do not derive, and those of [`equations_ode`].
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_model::{NamedValue, ValueError, ValueSource};
/// use poincare_multibody::{Body, Joint, MultibodySystem, OdeError, OdeSpec, multibody_ode};
///
/// // A pendulum in the x-y plane under gravity -g·y: q' = w, m l² w' = -g l m cos(a).
/// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()]).build().unwrap();
///
/// let mut spec = OdeSpec { name: "pendulum".into(), ..OdeSpec::default() };
/// let Err(OdeError::Values(ValueError::Missing { names })) = multibody_ode(&sys, &spec) else { panic!() };
/// assert_eq!(names, ["g", "l", "m"]);
///
/// for (name, v) in [("g", 9.81), ("l", 2.0), ("m", 1.0)] {
///     spec.values.push(NamedValue::new(name, v, ValueSource::Parameters));
/// }
/// spec.values.push(NamedValue::new("a", 0.5, ValueSource::Initial));
/// let ode = multibody_ode(&sys, &spec).unwrap();
/// assert_eq!(ode.states, [Expr::symbol("a"), Expr::symbol("w")]);
/// assert_eq!(ode.x0, [0.5, 0.0]);
/// assert_eq!(ode.model.mass().map(|b| b.range()), Some(1..2));
/// ```
pub fn multibody_ode(sys: &MultibodySystem, spec: &OdeSpec) -> Result<MultibodyOde, OdeError> {
    let eq = create_model_sim(sys)?;
    equations_ode(sys, &eq, spec)
}

/// The ODE of the equations `eq` of `sys` (derived by [`create_model_sim`]) with the inputs
/// and values of `spec`.
///
/// # Errors
/// [`OdeError::NoCoordinates`], [`OdeError::NotAForce`] and
/// [`OdeError::InputSymbol`] naming the input, [`OdeError::Values`] naming a value that fits
/// nothing or the parameters without a value, and [`OdeError::Model`] when the ODE does not
/// validate; [`OdeError::Assembly`] when the initial state cannot be assembled onto the
/// constraints.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_model::{NamedValue, ValueSource};
/// use poincare_multibody::{OdeSpec, create_model_sim, equations_ode, models};
///
/// // Equations derived once serve several ODEs, here for two values of the gravity.
/// let sys = models::pendulum_chain(1).unwrap();
/// let eq = create_model_sim(&sys).unwrap();
/// for g in [9.81, 1.62] {
///     let mut values: Vec<NamedValue> = ["m1", "l1", "Iy1"]
///         .iter()
///         .map(|n| NamedValue::new(*n, 1.0, ValueSource::Override))
///         .collect();
///     values.push(NamedValue::new("g", g, ValueSource::Parameters));
///     let spec = OdeSpec { name: "pendulum".into(), values, ..OdeSpec::default() };
///     let ode = equations_ode(&sys, &eq, &spec).unwrap();
///     assert!(ode.parameters.contains(&(Expr::symbol("g"), g)));
/// }
/// ```
pub fn equations_ode(
    sys: &MultibodySystem,
    eq: &Equations,
    spec: &OdeSpec,
) -> Result<MultibodyOde, OdeError> {
    if eq.q.is_empty() {
        return Err(OdeError::NoCoordinates);
    }
    let mult = if sys.constraints().is_empty() { None } else { Some(multiplier_form(sys, eq)?) };
    let fo = FirstOrder::new(eq);
    let t = Expr::symbol("t");
    let states: Vec<Expr> = fo.q.iter().chain(&fo.p).copied().collect();
    let free = |exprs: &[Expr]| -> Vec<Expr> {
        free_symbols_all(exprs).into_iter().filter(|s| !states.contains(s) && *s != t).collect()
    };
    let forces = free(&eq.q_forces);
    let mut all = fo.q_dot.clone();
    all.extend_from_slice(&fo.rhs);
    all.extend_from_slice(fo.m.as_slice());
    let rows = mult.as_ref().map(|m| constraint_rows(m, &fo.p));
    if let Some(r) = &rows {
        all.extend_from_slice(r.a().as_slice());
        all.extend_from_slice(r.b());
    }
    let baumgarte = Expr::symbol(BAUMGARTE);
    let symbols: Vec<Expr> = free(&all).into_iter().filter(|s| *s != baumgarte).collect();

    for (name, _) in &spec.inputs {
        if !forces.contains(&Expr::symbol(name)) {
            let known = forces.iter().map(Expr::to_string).collect();
            return Err(OdeError::NotAForce { name: name.clone(), known });
        }
    }
    let replaced = |s: &Expr| spec.inputs.iter().any(|(n, _)| s.as_symbol() == Some(n.as_str()));
    // Every remaining symbol is a parameter; undeclared symbols of Q default to zero.
    let mut parameters: Vec<(Expr, Option<f64>)> = symbols
        .iter()
        .filter(|s| !replaced(s))
        .map(|s| (*s, (forces.contains(s) && !spec.declared.contains(s)).then_some(0.0)))
        .collect();
    if rows.is_some() {
        parameters.push((baumgarte, Some(BAUMGARTE_DEFAULT)));
    }
    let mut allowed = vec![t];
    allowed.extend_from_slice(&states);
    allowed.extend(parameters.iter().map(|p| p.0));
    let mut inputs = Vec::new();
    for (name, e) in &spec.inputs {
        if let Some(s) = e.free_symbols().into_iter().find(|s| !allowed.contains(s)) {
            return Err(OdeError::InputSymbol { name: name.clone(), symbol: s.to_string() });
        }
        inputs.push((Expr::symbol(name), *e));
    }

    // A declared parameter the equations do not use takes any value without effect.
    let unused = |v: &NamedValue| {
        let s = Expr::symbol(&v.name);
        v.source != ValueSource::Initial
            && spec.declared.contains(&s)
            && !symbols.contains(&s)
            && s != baumgarte
    };
    let given: Vec<NamedValue> = spec.values.iter().filter(|v| !unused(v)).cloned().collect();
    let values = resolve_values(&states, &parameters, &given)?;

    let q_dot: Vec<Expr> = fo.q_dot.iter().map(|e| e.subs(&inputs)).collect();
    let rhs: Vec<Expr> = fo.rhs.iter().map(|e| e.subs(&inputs)).collect();
    let m = fo.m.subs(&inputs);
    // The model with the constraint rows of `mult`, without its initial state.
    let builder = |mult: Option<&MultiplierEquations>| {
        let mut b = OdeModel::builder(t).name(&spec.name).states(&fo.q, &q_dot).states(&fo.p, &rhs);
        let mut block = MassBlock::new(fo.q.len(), m.clone());
        if let Some(mult) = mult {
            block = block.with_constraints(constraint_rows(mult, &fo.p));
            for (name, phi) in mult.names.iter().zip(&mult.phi) {
                if let Some(phi) = phi {
                    b = b.invariant(name, *phi);
                }
            }
        }
        b = b.mass_block(block);
        for (s, v) in &values.parameters {
            b = b.parameter(*s, Some(*v));
        }
        b
    };
    let mut b = builder(mult.as_ref());
    let mut x0 = values.x0.clone();
    let (mut moved, mut dropped, mut unassembled) = (Vec::new(), Vec::new(), None);
    if let Some(mult) = &mult {
        // The last value given for a state decides whether it is held (a guess is not).
        let given: Vec<bool> = states
            .iter()
            .map(|s| {
                spec.values
                    .iter()
                    .rev()
                    .find(|v| v.source != ValueSource::Parameters && Some(v.name.as_str()) == s.as_symbol())
                    .is_some_and(|v| v.source.holds())
            })
            .collect();
        let theta: Vec<f64> = values.parameters.iter().map(|p| p.1).collect();
        let mut bound = InterpretedModel::new(&b.clone().build()?, false)?.bind(&[], &theta)?;
        let named = spec.values.iter().any(|v| {
            v.source != ValueSource::Parameters
                && states.iter().any(|s| s.as_symbol() == Some(v.name.as_str()))
        });
        match bound.assemble(0.0, &mut x0, &given) {
            Ok(changed) => {
                moved = changed.into_iter().map(|i| states[i].to_string()).collect();
                dropped.clone_from(&mult.dropped);
                // Rows can depend on the others only on the constrained configurations (a planar
                // loop closed by a ball joint), which the test at a random point in
                // `multiplier_form` does not see: they are judged again at the assembled state.
                let dependent = bound.dependent_constraints(0.0, &x0).map_err(OdeError::Assembly)?;
                if !dependent.is_empty() {
                    let rows: Vec<String> = dependent.iter().map(|&i| mult.names[i].clone()).collect();
                    if sys.dependent_rows() == DependentRows::Refuse {
                        return Err(OdeError::Assembly(ModelError::ConstraintRank { time: 0.0, rows }));
                    }
                    let kept = mult.without(&dependent);
                    dropped.extend(rows);
                    b = builder(Some(&kept));
                }
            }
            // With no initial value given, the zero state was only a guess: the model stands,
            // without a consistent initial state (a front end that needs one reports this).
            Err(e) if !named => {
                x0.fill(0.0);
                unassembled = Some(e);
            }
            Err(e) => return Err(OdeError::Assembly(e)),
        }
    }
    // The model's initial state is the assembled one, so that generated code starts there.
    for (s, v) in states.iter().zip(&x0) {
        b = b.initial(*s, *v);
    }
    let model = b.build()?;
    Ok(MultibodyOde { model, states, x0, parameters: values.parameters, inputs, moved, dropped, unassembled })
}

/// The constraint rows of the mass block: `A p' = −Ȧ p − 2α A p − α² φ` with `α` the parameter
/// [`BAUMGARTE`].
fn constraint_rows(mult: &MultiplierEquations, p: &[Expr]) -> ConstraintRows {
    let alpha = Expr::symbol(BAUMGARTE);
    let ap = mult.a.mul_vec(p).unwrap_or_default();
    let b: Vec<Expr> = mult
        .a_dot_p
        .iter()
        .zip(&ap)
        .zip(&mult.phi)
        .map(|((adp, ap), phi)| {
            let drift = 2 * alpha * *ap + phi.map_or_else(Expr::zero, |f| alpha.powi(2) * f);
            -*adp - drift
        })
        .collect();
    ConstraintRows::new(mult.a.clone(), b, mult.names.clone()).expect("one right-hand side and name per row")
}
