//! Inverse dynamics by the recursive Newton–Euler algorithm, traced over expressions.
//!
//! [`inverse_dynamics`] runs the recursive Newton–Euler algorithm (RNEA) once on expressions,
//! in body frames and with the model's data folded in as [`forward_dynamics`] does, and returns
//! the generalized forces `τ(q, p, a) = M(q) a + C(q, p) p + F(q, p) − Q(q, p, inputs)` that,
//! added to the model's own forces `Q`, give `p' = a`, as one shared DAG:
//!
//! 1. outward: body twists `vᵢ = Ad vₚ + Sᵢ pᵢ`, accelerations
//!    `aᵢ = Ad aₚ + Sᵢ aᵢ + [vᵢ, Sᵢ pᵢ] + Ṡᵢ pᵢ` from the base acceleration `−g`, and body
//!    forces `fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ − fᵢᵉˣᵗ` (external wrenches at nodes);
//! 2. inward: `τᵢ = Sᵢᵀ fᵢ + armatureᵢ aᵢ − Qᵢ`, the parent receiving `Adᵀ fᵢ`.
//!
//! Its cost is linear in the number of bodies; `∂τ/∂a` is the mass matrix `M`.
//!
//! [`forward_dynamics`]: crate::forward_dynamics

use std::collections::BTreeMap;

use poincare_cas::{Expr, subs_all};

use crate::articulated::{
    force_cross, joint_forces, m6_vec, rigid_inertia, rigid_momentum, snap, snap_rows, snap_transform,
    to_child,
};
use crate::body::BodyKind;
use crate::equations::time_derivative;
use crate::error::MultibodyError;
use crate::se3::{Transform, add6, bracket, twist_columns};
use crate::system::{Force, MultibodySystem};
use crate::system_kinematics::{SystemKinematics, placement};

/// A spatial vector `(ω; v)` or `(τ; f)`.
type V6 = [Expr; 6];

/// The inverse dynamics of a tree of rigid bodies as explicit expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseDynamics {
    /// Configuration coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// The symbols standing for `p'`, one per quasi-velocity (named `<p>_dot`, with `_`
    /// appended while a name is taken by a symbol of the model).
    pub a: Vec<Expr>,
    /// `τ = M a + C p + F − Q`: the generalized forces on the quasi-velocities that, added to
    /// the model's own forces (actuators at their inputs, the potential, wrenches), make
    /// `p' = a`.
    pub tau: Vec<Expr>,
}

/// Refuses what the recursive algorithms do not cover: constraints and flexible bodies.
pub(crate) fn refuse_uncovered(sys: &MultibodySystem, what: &str) -> Result<(), MultibodyError> {
    if !sys.constraints.is_empty() {
        return Err(MultibodyError::Constraint {
            detail: format!("the {what} do not take constraints (use reduce_constraints or multiplier_form)"),
        });
    }
    if let Some(b) = sys.order.iter().find(|b| matches!(sys.bodies[*b].kind, BodyKind::Flexible { .. })) {
        return Err(MultibodyError::BodyData {
            body: *b,
            detail: format!("a flexible body: the {what} cover rigid bodies only (use FirstOrder's M solve)"),
        });
    }
    Ok(())
}

/// Symbols named `<name><suffix>` for each of `names`, with `_` appended while a name is
/// among `taken`.
pub(crate) fn fresh_symbols(names: &[Expr], prefix: &str, suffix: &str, taken: &[Expr]) -> Vec<Expr> {
    let taken: std::collections::HashSet<String> = taken.iter().map(|e| e.to_string()).collect();
    names
        .iter()
        .map(|p| {
            let mut name = format!("{prefix}{p}{suffix}");
            while taken.contains(&name) {
                name.push('_');
            }
            Expr::symbol(&name)
        })
        .collect()
}

/// The joint's placement on its parent body (or on the base), with rounding residue cleared.
pub(crate) fn joint_placement(
    sys: &MultibodySystem,
    joint: u32,
    parent: u32,
) -> Result<Transform, MultibodyError> {
    let place = if parent == 0 {
        sys.base_outboard
            .iter()
            .find(|o| o.number == joint)
            .map_or_else(|| Ok(Transform::identity()), |o| placement(o, &[Expr::one()]))?
    } else {
        let pb = &sys.bodies[&parent];
        let o = pb.find_outboard(joint).ok_or(MultibodyError::JointNotOnBody { joint, body: parent })?;
        placement(o, &[Expr::one()])?
    };
    Ok(snap_transform(&place))
}

/// The inverse dynamics `τ(q, p, a)` of `sys` by the recursive Newton–Euler algorithm, traced
/// over expressions into one shared DAG (see the module docs of
/// [`forward_dynamics`](crate::forward_dynamics) for how the data are folded in).
///
/// # Errors
/// [`MultibodyError::BodyData`] for a flexible body and [`MultibodyError::Constraint`] for a
/// system with constraints (not covered), and the kinematics' errors.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Joint, MultibodySystem, inverse_dynamics};
///
/// // A pendulum swinging in the x-y plane under gravity -g·y.
/// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder()
///     .joint(joint)
///     .body(body)
///     .chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()])
///     .build()
///     .unwrap();
/// let id = inverse_dynamics(&sys).unwrap();
/// assert_eq!(id.a[0], Expr::symbol("w_dot"));
/// // τ = m l² a'' + m g l cos a
/// let (a, w, wd) = (Expr::symbol("a"), Expr::symbol("w"), id.a[0]);
/// let at = [(a, 0.3), (w, 2.0), (wd, -1.2), (m, 1.5), (l, 0.7), (g, 9.81)];
/// let tau = id.tau[0].eval(&at).unwrap();
/// let expected = 1.5 * 0.7 * 0.7 * -1.2 + 1.5 * 9.81 * 0.7 * 0.3f64.cos();
/// assert!((tau - expected).abs() < 1e-12);
/// ```
pub fn inverse_dynamics(sys: &MultibodySystem) -> Result<InverseDynamics, MultibodyError> {
    refuse_uncovered(sys, "recursive Newton–Euler inverse dynamics")?;
    let kin = SystemKinematics::new(sys)?;
    let np = kin.p.len();
    let vmat = kin.v_mat();
    let q_dot: Vec<Expr> =
        (0..kin.q.len()).map(|r| Expr::add_all((0..np).map(|c| vmat[(r, c)] * kin.p[c]))).collect();
    let forces = joint_forces(sys, &kin, &vmat)?;
    let mut taken: Vec<Expr> = poincare_cas::free_symbols_all(&forces);
    taken.extend(kin.q.iter().chain(&kin.p).copied());
    let a_sym = fresh_symbols(&kin.p, "", "_dot", &taken);

    let g = sys.gravity;
    let a_base: V6 = [Expr::zero(), Expr::zero(), Expr::zero(), -g[0], -g[1], -g[2]];
    let zero6: V6 = [Expr::zero(); 6];
    // Pass 1: twists, accelerations and body forces, parents first.
    struct Body {
        parent: u32,
        place: Transform,
        x: Transform,
        off: usize,
        s: Vec<V6>,
        v: V6,
        f: V6,
    }
    let mut bodies: BTreeMap<u32, Body> = BTreeMap::new();
    let mut acc: BTreeMap<u32, V6> = BTreeMap::new();
    for b in &sys.order {
        let (j, parent) = sys.parent[b];
        let jk = &kin.joints[&j];
        let place = joint_placement(sys, j, parent)?;
        let off = kin.joint_offset[&j];
        let s: Vec<V6> = twist_columns(&jk.h).into_iter().map(snap).collect();
        let mut rel = zero6;
        let mut rate = zero6;
        let mut sa = zero6;
        for (c, col) in s.iter().enumerate() {
            let (pc, ac) = (kin.p[off + c], a_sym[off + c]);
            for r in 0..6 {
                rel[r] = rel[r] + col[r] * pc;
                rate[r] = rate[r] + time_derivative(col[r], &kin.q, &q_dot) * pc;
                sa[r] = sa[r] + col[r] * ac;
            }
        }
        let v_parent = bodies.get(&parent).map_or(zero6, |t| t.v);
        let v = add6(&to_child(&place, &jk.x, &v_parent), &rel);
        let c = if parent == 0 { rate } else { add6(&bracket(&v, &rel), &rate) };
        let a_parent = if parent == 0 { a_base } else { acc[&parent] };
        let a = add6(&add6(&to_child(&place, &jk.x, &a_parent), &c), &sa);
        let BodyKind::Rigid { com, inertia } = &sys.bodies[b].kind else {
            unreachable!("flexible bodies are refused above")
        };
        let mass = sys.bodies[b].mass;
        let (com, inertia) = (&snap(*com), &snap_rows(inertia));
        let h = rigid_momentum(mass, com, inertia, &v);
        let f = add6(&m6_vec(&rigid_inertia(mass, com, inertia), &a), &force_cross(&v, &h));
        acc.insert(*b, a);
        bodies.insert(*b, Body { parent, place, x: jk.x.clone(), off, s, v, f });
    }
    // External wrenches at nodes, moved to their bodies' frames.
    for force in &sys.forces {
        if let Force::Wrench { node, wrench, velocity_names } = force {
            let (Some(b), o) = sys.find_node(*node)? else { continue };
            let l = snap_transform(&placement(o, &[Expr::one()])?);
            let t = bodies.get_mut(&b).expect("every body was traced");
            let w: Vec<Expr> = match velocity_names {
                Some(names) => {
                    let tw = l.ad_inv(&t.v);
                    let pairs: Vec<(Expr, Expr)> = names.iter().copied().zip(tw).collect();
                    subs_all(wrench, &pairs)
                }
                None => wrench.to_vec(),
            };
            let w: V6 = std::array::from_fn(|i| w[i]);
            let at_body = l.wrench_to_parent(&w);
            t.f = std::array::from_fn(|i| t.f[i] - at_body[i]);
        }
    }
    // Pass 2: joint forces, leaves first.
    let mut tau = vec![Expr::zero(); np];
    for b in sys.order.iter().rev() {
        let t = &bodies[b];
        let armature = &sys.joints[&sys.parent[b].0].armature;
        for (i, s) in t.s.iter().enumerate() {
            let k = t.off + i;
            let mut e = Expr::add_all((0..6).map(|r| s[r] * t.f[r]));
            if let Some(arm) = armature.get(i) {
                e = e + *arm * a_sym[k];
            }
            tau[k] = e - forces[k];
        }
        if t.parent != 0 {
            let up = t.place.wrench_to_parent(&t.x.wrench_to_parent(&t.f));
            let parent = t.parent;
            let tp = bodies.get_mut(&parent).expect("parent precedes child in the body order");
            tp.f = add6(&tp.f, &up);
        }
    }
    Ok(InverseDynamics { q: kin.q.clone(), p: kin.p.clone(), a: a_sym, tau })
}
