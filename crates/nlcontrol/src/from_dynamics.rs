//! Control systems from multibody equations of motion: with `x = (q, p)`,
//! `q' = V(q) p` and `p' = M⁻¹(Q − C p − F)`, the named inputs split off by coefficient and the
//! outputs given as expressions in `q`, `p` and the model's symbols. A model with constraints
//! (closed loops, rolling) is reduced to its independent quasi-velocities first
//! ([`system_from_constrained`]).
//!
//! The inverse of `M` is symbolic ([`poincare_cas::Matrix::inverse`], adjugate over determinant), which is
//! only sensible for small inertia matrices: beyond [`DYNAMICS_INVERSE_LIMIT`] quasi-velocities
//! the conversion refuses with [`NlError::NotApplicable`] instead of producing entries of
//! unmanageable size.

use std::path::Path;

use poincare_cas::{Expr, Matrix, subs_all};
use poincare_multibody::{
    Equations, MultibodySystem, ReducedEquations, create_model_sim, load_model, reduce_constraints,
};

use crate::error::NlError;
use crate::system::{System, make_system};

/// The largest inertia matrix (number of quasi-velocities) inverted symbolically.
pub const DYNAMICS_INVERSE_LIMIT: usize = 4;

const METHOD: &str = "system_from_dynamics";

/// What to make of the equations of motion: outputs, inputs, uncertain parameters,
/// substitutions and configuration coordinates to leave out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DynamicsSpec {
    /// Outputs `h(q, p)`.
    pub outputs: Vec<Expr>,
    /// Output labels (default `y1, y2, …`).
    pub output_names: Vec<String>,
    /// Input symbols among the model's symbols (forces and torques in `Q`); `f` must be affine
    /// in them.
    pub inputs: Vec<Expr>,
    /// Uncertain parameters; every other free symbol becomes a known constant.
    pub parameters: Vec<Expr>,
    /// Substitutions applied to the equations before anything else, e.g. `m2 = 0`, `s = 0`.
    pub substitutions: Vec<(Expr, Expr)>,
    /// Configuration coordinates left out of the state (cyclic ones such as a heading or a
    /// position); neither the remaining right-hand side nor the outputs may depend on them.
    pub ignore: Vec<Expr>,
}

/// The control system of equations of motion `q' = V p`, `M p' + C p + F = Q`.
///
/// # Errors
/// [`NlError::NotApplicable`] when `M` has more than [`DYNAMICS_INVERSE_LIMIT`] rows, when an
/// ignored symbol is not a coordinate or is still needed; [`NlError::Cas`] when `M` is
/// singular; [`NlError::NotAffine`] naming the term when the equations are not affine in an
/// input; every error of [`crate::SystemBuilder::build`].
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Force, Joint, MultibodySystem, create_model_sim};
/// use poincare_nlcontrol::{DynamicsSpec, system_from_dynamics};
///
/// let [m, l, g, tau] = ["m", "l", "g", "tau"].map(Expr::symbol);
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let mb = MultibodySystem::builder()
///     .joint(joint)
///     .body(body)
///     .chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()])
///     .force(Force::Joint { joint: 1, values: vec![tau] })
///     .build()
///     .unwrap();
/// let spec = DynamicsSpec { outputs: vec![Expr::symbol("a")], inputs: vec![tau], ..Default::default() };
/// let sys = system_from_dynamics(&create_model_sim(&mb).unwrap(), &spec).unwrap();
/// assert_eq!((sys.n(), sys.m()), (2, 1));
/// ```
pub fn system_from_dynamics(eq: &Equations, spec: &DynamicsSpec) -> Result<System, NlError> {
    let net: Vec<Expr> = eq.q_forces.iter().zip(&eq.cp).zip(&eq.f).map(|((q, c), f)| *q - *c - *f).collect();
    system_from_parts(&Motion { q: &eq.q, p: &eq.p, v: &eq.v, m: &eq.m, net: &net }, spec)
}

/// The equations a control system is made of: `q' = V p`, `M p' = net` (net: the generalized
/// forces less the velocity products and `F`).
struct Motion<'a> {
    q: &'a [Expr],
    p: &'a [Expr],
    v: &'a Matrix,
    m: &'a Matrix,
    net: &'a [Expr],
}

/// The control system of a model with constraints, from its equations reduced to independent
/// quasi-velocities ([`reduce_constraints`]): `x = (q, p_ind)`, `q' = V S p_ind` and
/// `(Sᵀ M S) p_ind' = Sᵀ (Q − M Ṡ p_ind − C p − F)`, the reduced inertia inverted symbolically
/// (at most [`DYNAMICS_INVERSE_LIMIT`] independent quasi-velocities). The coordinates stay all
/// of `q`: a holonomic constraint keeps them on its manifold, which the flow preserves.
///
/// # Errors
/// [`NlError::Multibody`] when the constraints do not reduce (see [`reduce_constraints`]), and
/// every error of [`system_from_dynamics`].
pub fn system_from_constrained(
    mb: &MultibodySystem,
    eq: &Equations,
    spec: &DynamicsSpec,
) -> Result<System, NlError> {
    system_from_reduced(eq, &reduce_constraints(mb, eq)?, spec)
}

fn system_from_reduced(
    eq: &Equations,
    red: &ReducedEquations,
    spec: &DynamicsSpec,
) -> Result<System, NlError> {
    let net: Vec<Expr> = red.q_forces.iter().zip(&red.f).map(|(q, f)| *q - *f).collect();
    system_from_parts(&Motion { q: &eq.q, p: &red.p_independent, v: &red.v, m: &red.m, net: &net }, spec)
}

fn system_from_parts(eq: &Motion<'_>, spec: &DynamicsSpec) -> Result<System, NlError> {
    let np = eq.p.len();
    if np > DYNAMICS_INVERSE_LIMIT {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: format!(
                "the model is too large for a symbolic inverse: M is {np}×{np} \
                 (at most {DYNAMICS_INVERSE_LIMIT}×{DYNAMICS_INVERSE_LIMIT})"
            ),
        });
    }
    let subs = &spec.substitutions;
    let m = eq.m.subs(subs).simplify();
    let v = eq.v.subs(subs).simplify();
    let forces = subs_all(eq.net, subs);
    // Cancelling the determinant in M⁻¹ keeps every later derivative small.
    let pdot = m.inverse()?.simplify().mul_vec(&forces)?;
    let qdot = v.mul_vec(eq.p)?;
    let mut states = Vec::new();
    let mut rhs = Vec::new();
    for (&s, &d) in eq.q.iter().chain(eq.p).zip(qdot.iter().chain(&pdot)) {
        if !spec.ignore.contains(&s) {
            states.push(s);
            rhs.push(d);
        }
    }
    check_ignored(eq.q, &spec.ignore, &rhs, &spec.outputs)?;
    let constants = constants_of(&rhs, &spec.outputs, &states, spec);
    let mut b = make_system()
        .states(&states)
        .inputs(&spec.inputs)
        .parameters(&spec.parameters)
        .constants(&constants)
        .full_f(&rhs)
        .h(&spec.outputs);
    if !spec.output_names.is_empty() {
        b = b.output_names(&spec.output_names.iter().map(String::as_str).collect::<Vec<_>>());
    }
    b.build()
}

/// [`system_from_dynamics`] of the equations derived from a multibody system.
///
/// # Errors
/// [`NlError::Multibody`] when the equations cannot be derived, and every error of
/// [`system_from_dynamics`].
pub fn system_from_multibody(mb: &MultibodySystem, spec: &DynamicsSpec) -> Result<System, NlError> {
    let eq = create_model_sim(mb)?;
    if mb.constraints().is_empty() {
        system_from_dynamics(&eq, spec)
    } else {
        system_from_constrained(mb, &eq, spec)
    }
}

/// [`system_from_dynamics`] of the model in a multibody model file (`docs/model-format.md`).
///
/// # Errors
/// [`NlError::DynamicsModel`] naming the file when it cannot be read or derived, and every error of
/// [`system_from_dynamics`].
pub fn system_from_model_file(path: &Path, spec: &DynamicsSpec) -> Result<System, NlError> {
    let located = |source: poincare_multibody::MultibodyError| NlError::DynamicsModel {
        path: path.to_path_buf(),
        source,
    };
    let (mb, _) = load_model(path).map_err(located)?;
    let eq = create_model_sim(&mb).map_err(located)?;
    if mb.constraints().is_empty() {
        return system_from_dynamics(&eq, spec);
    }
    let red = reduce_constraints(&mb, &eq).map_err(located)?;
    system_from_reduced(&eq, &red, spec)
}

/// Ignored symbols must be coordinates that nothing kept depends on.
fn check_ignored(q: &[Expr], ignore: &[Expr], rhs: &[Expr], h: &[Expr]) -> Result<(), NlError> {
    for &s in ignore {
        if !q.contains(&s) {
            return Err(NlError::NotApplicable {
                method: METHOD.into(),
                reason: format!("`{s}` is ignored but is not a configuration coordinate"),
            });
        }
        let uses = |list: &[Expr], what: &str| {
            list.iter().position(|e| e.depends_on(s)).map(|i| format!("{what}[{i}]"))
        };
        if let Some(place) = uses(rhs, "f").or_else(|| uses(h, "h")) {
            return Err(NlError::NotApplicable {
                method: METHOD.into(),
                reason: format!("`{s}` is ignored but {place} depends on it"),
            });
        }
    }
    Ok(())
}

/// Every free symbol that is not a state, input or parameter, sorted by name.
fn constants_of(rhs: &[Expr], h: &[Expr], states: &[Expr], spec: &DynamicsSpec) -> Vec<Expr> {
    let mut names: Vec<String> = rhs
        .iter()
        .chain(h)
        .flat_map(|e| e.free_symbols())
        .filter(|s| !states.contains(s) && !spec.inputs.contains(s) && !spec.parameters.contains(s))
        .map(|s| s.to_string())
        .collect();
    names.sort();
    names.dedup();
    names.iter().map(|n| Expr::symbol(n)).collect()
}
