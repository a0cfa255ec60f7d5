//! Poincaré's equations `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q` (the paper's
//! `CreateModelSim`) and `M(q) p' + F(q,p) = Q` (the paper's `CreateModel`).
//!
//! In Kane form: with uᵦ = Ĵᵦ(q) p the velocity of body b in its own terms (the com twist
//! (ω; v) of a rigid body with inertia diag(I, mE); the frame twist and deformation rates
//! (ω; v; x') of a flexible body with mass matrix M(x)),
//! M = Σ Ĵᵦᵀ Mᵦ Ĵᵦ and C p = Σ Ĵᵦᵀ (Mᵦ J̇ᵦ p + Ṁᵦ uᵦ + [ω×h_ω + v×h_v; ω×h_v; −½ uᵀ∂Mᵦ/∂x u]),
//! h = Mᵦ u (for a rigid body the bias is [ω×Iω; m ω×v]). The sums are evaluated
//! recursively, so that the expressions share their subterms and grow polynomially along a
//! chain: uᵦ and J̇ᵦ p by the forward pass of `body_motion`, M by composite bodies
//! (`composite_inertia`), and C p by carrying every body's terms to its parent (the backward
//! pass of Newton–Euler). Because C p is homogeneous quadratic in p, the matrix
//! C = ½ ∂(C p)/∂p (Euler's theorem). F = Vᵀ ∂U/∂q + ∂D/∂p with U gravity + user potential +
//! strain ½xᵀKx and D the dissipation ½vᵀBv; Q collects the generalized forces.

use std::collections::BTreeMap;

use poincare_cas::fixed::{Vec3, add3, cross, dot, mat3_transpose, mat3_vec, scale3};
use poincare_cas::{Differentiator, Expr, Matrix, subs_all};
use rustc_hash::FxHashSet;

use crate::body::BodyKind;
use crate::body_motion::{BodyMotion, body_motions};
use crate::composite_inertia::mass_matrix;
use crate::error::MultibodyError;
use crate::se3::{add6, dot6};
use crate::simplify::{simplify, simplify_small};
use crate::system::{Force, MultibodySystem};
use crate::system_kinematics::SystemKinematics;

/// The equations of motion in the paper's `CreateModelSim` form.
#[derive(Clone, Debug, PartialEq)]
pub struct Equations {
    /// Configuration coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// V(q) per simple joint (and an identity per flexible body), the paper's list form.
    pub v_blocks: Vec<Matrix>,
    /// V(q) of the system: q' = V p.
    pub v: Matrix,
    /// X(q) of every joint in the tree.
    pub x: BTreeMap<u32, Matrix>,
    /// H(q) of every joint in the tree.
    pub h: BTreeMap<u32, Matrix>,
    /// The inertia matrix M(q).
    pub m: Matrix,
    /// C(q, p) with C p the velocity-product terms.
    pub c: Matrix,
    /// The velocity-product terms C(q, p) p.
    pub cp: Vec<Expr>,
    /// F(q, p): gravity, potential, strain and dissipation terms.
    pub f: Vec<Expr>,
    /// Generalized forces Q in p coordinates.
    pub q_forces: Vec<Expr>,
    /// Kinetic energy ½ pᵀ M p.
    pub kinetic_energy: Expr,
    /// Potential energy: gravity + user terms + strain.
    pub potential_energy: Expr,
    /// Dissipation function ½ Σ vᵀ B v.
    pub dissipation: Expr,
}

/// The equations in the paper's `CreateModel` form, `M p' + F = Q` (velocity products in F).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// q' = V p.
    pub v: Matrix,
    /// Inertia matrix.
    pub m: Matrix,
    /// All non-inertial terms: C p + F.
    pub f: Vec<Expr>,
    /// Generalized forces.
    pub q_forces: Vec<Expr>,
}

/// `M p' + F = Q` (the paper's `CreateModel`).
///
/// # Errors
/// As [`create_model_sim`].
pub fn create_model(sys: &MultibodySystem) -> Result<Model, MultibodyError> {
    let e = create_model_sim(sys)?;
    let f = e.cp.iter().zip(&e.f).map(|(a, b)| simplify(*a + *b)).collect();
    Ok(Model { q: e.q, p: e.p, v: e.v, m: e.m, f, q_forces: e.q_forces })
}

/// `M p' + C p + F = Q` with C separated and V kept per joint (the paper's `CreateModelSim`).
///
/// # Errors
/// Joint kinematics errors and unknown nodes in forces.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_multibody::{Body, Joint, MultibodySystem, create_model_sim};
/// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
/// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let b = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder().joint(j).body(b).chain(&[(1, 1)]).gravity([0.into(), -g, 0.into()]).build().unwrap();
/// let eq = create_model_sim(&sys).unwrap();
/// assert_eq!(eq.m[(0, 0)], m * l.powi(2));
/// assert_eq!(eq.f[0], g * l * m * Expr::symbol("a").cos());
/// ```
pub fn create_model_sim(sys: &MultibodySystem) -> Result<Equations, MultibodyError> {
    create_model_sim_with(sys, EquationsOptions::default())
}

/// What [`create_model_sim_with`] derives besides `q' = V p`, M, C p, F and Q.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EquationsOptions {
    /// Form the matrix C(q, p) (true by default). Simulation needs only C p; without C,
    /// [`Equations::c`] is the 0×0 matrix, and a long chain derives and prints much faster.
    pub matrix_c: bool,
}

impl Default for EquationsOptions {
    fn default() -> EquationsOptions {
        EquationsOptions { matrix_c: true }
    }
}

/// [`create_model_sim`] with a choice of what to derive.
///
/// # Errors
/// As [`create_model_sim`].
///
/// # Example
/// ```
/// # use poincare_multibody::{EquationsOptions, create_model_sim, create_model_sim_with, models};
/// let sys = models::pendulum_chain(3).unwrap();
/// let eq = create_model_sim_with(&sys, EquationsOptions { matrix_c: false }).unwrap();
/// assert_eq!((eq.c.rows(), eq.c.cols()), (0, 0));
/// assert_eq!(eq.cp, create_model_sim(&sys).unwrap().cp);
/// ```
pub fn create_model_sim_with(
    sys: &MultibodySystem,
    options: EquationsOptions,
) -> Result<Equations, MultibodyError> {
    let kin = SystemKinematics::new(sys)?;
    equations_with(sys, &kin, options)
}

/// The velocity-product part of body `b`'s own equations, `Ĵᵦᵀ(Mᵦ J̇ᵦ p + Ṁᵦ uᵦ + bias)`, split
/// into the wrench at the body frame's origin (body axes) and the forces on its deformation
/// coordinates; and its kinetic energy.
struct BodyTerms {
    wrench: [Expr; 6],
    deformation: Vec<Expr>,
    kinetic: Expr,
}

fn body_terms(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    b: u32,
    mo: &BodyMotion,
    qdot: &[Expr],
) -> Result<BodyTerms, MultibodyError> {
    let body = &sys.bodies[&b];
    let (u, a) = (&mo.twist, &mo.bias);
    let w: Vec3 = [u[0], u[1], u[2]];
    let aw: Vec3 = [a[0], a[1], a[2]];
    match &body.kind {
        BodyKind::Rigid { com, inertia } => {
            // At the com: v_c = v + ω × c, a_c = a_v + a_ω × c (c is fixed in the body).
            let m = body.mass;
            let vc = add3(&[u[3], u[4], u[5]], &cross(&w, com));
            let avc = add3(&[a[3], a[4], a[5]], &cross(&aw, com));
            let hw = mat3_vec(inertia, &w);
            // τ_c = I a_ω + ω × Iω, f = m a_c + ω × m v_c (v_c × m v_c vanishes).
            let tau = add3(&mat3_vec(inertia, &aw), &cross(&w, &hw));
            let f = add3(&scale3(&avc, m), &cross(&w, &scale3(&vc, m)));
            let t0 = add3(&tau, &cross(com, &f));
            let kinetic = (dot(&w, &hw) + m * dot(&vc, &vc)) / 2;
            Ok(BodyTerms {
                wrench: [t0[0], t0[1], t0[2], f[0], f[1], f[2]],
                deformation: Vec::new(),
                kinetic,
            })
        }
        BodyKind::Flexible { m: mb, x, .. } => {
            let n = x.len();
            let off = kin.body_offset[&b];
            let uf: Vec<Expr> = u.iter().copied().chain(kin.p[off..off + n].iter().copied()).collect();
            let af: Vec<Expr> = a.iter().copied().chain(std::iter::repeat_n(Expr::zero(), n)).collect();
            let h = mb.mul_vec(&uf)?;
            let mdot_u = mb.map(|e| time_derivative(e, &kin.q, qdot)).mul_vec(&uf)?;
            let mut force: Vec<Expr> = mb.mul_vec(&af)?.iter().zip(&mdot_u).map(|(x, y)| *x + *y).collect();
            let v: Vec3 = [u[3], u[4], u[5]];
            let hw: Vec3 = [h[0], h[1], h[2]];
            let hv: Vec3 = [h[3], h[4], h[5]];
            let bw = add3(&cross(&w, &hw), &cross(&v, &hv));
            let bv = cross(&w, &hv);
            for k in 0..3 {
                force[k] = force[k] + bw[k];
                force[3 + k] = force[3 + k] + bv[k];
            }
            for (i, xi) in x.iter().enumerate() {
                let dm = mb.map(|e| e.diff(*xi));
                let quad = Expr::add_all(dm.mul_vec(&uf)?.iter().zip(&uf).map(|(a, b)| *a * *b));
                force[6 + i] = force[6 + i] - quad / 2;
            }
            let kinetic = Expr::add_all(uf.iter().zip(&h).map(|(a, b)| *a * *b)) / 2;
            Ok(BodyTerms {
                wrench: std::array::from_fn(|i| force[i]),
                deformation: force[6..].to_vec(),
                kinetic,
            })
        }
    }
}

/// C(q, p) p by the backward pass: every body's own terms plus its children's, carried to its
/// frame, projected on the columns its link adds.
fn velocity_products(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    terms: &BTreeMap<u32, BodyTerms>,
) -> Vec<Expr> {
    let mut parts: Vec<Vec<Expr>> = vec![Vec::new(); kin.p.len()];
    let mut total: BTreeMap<u32, [Expr; 6]> = terms.iter().map(|(b, t)| (*b, t.wrench)).collect();
    for b in sys.order.iter().rev() {
        let link = &kin.links[b];
        let wr = total[b];
        for (i, e) in &link.local {
            parts[*i].push(dot6(e, &wr));
        }
        let off = kin.body_offset[b];
        for (k, d) in terms[b].deformation.iter().enumerate() {
            parts[off + k].push(*d);
        }
        if link.parent != 0 {
            let up = link.g.wrench_to_parent(&wr).map(simplify_small);
            let p = total.get_mut(&link.parent).expect("parent precedes child in the body order");
            *p = add6(p, &up);
        }
    }
    parts.into_iter().map(Expr::add_all).collect()
}

/// C = ½ ∂(C p)/∂p (Euler's theorem: C p is homogeneous quadratic in p), one memoized
/// differentiator per p_j over all rows; a row is differentiated only by the p_j it holds (in
/// a tree most rows hold few of them).
fn matrix_c(p: &[Expr], cp: &[Expr]) -> Matrix {
    let np = p.len();
    let all: FxHashSet<Expr> = p.iter().copied().collect();
    let held: Vec<FxHashSet<Expr>> =
        cp.iter().map(|e| Expr::postorder(&[*e]).into_iter().filter(|n| all.contains(n)).collect()).collect();
    let mut c = Matrix::zeros(cp.len(), np);
    for (j, pj) in p.iter().enumerate() {
        let mut d = Differentiator::new(*pj);
        for (i, cpi) in cp.iter().enumerate() {
            if held[i].contains(pj) {
                c[(i, j)] = simplify(d.diff(*cpi) / 2);
            }
        }
    }
    c
}

/// The gravity part of F of a tree of rigid bodies, `Σ_b J_bᵀ w_b` with `w_b` the wrench that
/// body b's weight `m g` exerts against the motion at its frame origin, `(−c × m g_b, −m g_b)`
/// in its axes (`g_b = R_bᵀ g`, carried down the tree link by link): the wrenches are summed up
/// the tree as in the backward pass of Newton–Euler and projected on each link's columns.
fn gravity_forces(sys: &MultibodySystem, kin: &SystemKinematics) -> Vec<Expr> {
    let mut down: BTreeMap<u32, Vec3> = BTreeMap::new();
    let mut total: BTreeMap<u32, [Expr; 6]> = BTreeMap::new();
    for b in &sys.order {
        let link = &kin.links[b];
        let g_parent = down.get(&link.parent).copied().unwrap_or(sys.gravity);
        let gb = mat3_vec(&mat3_transpose(&link.g.r), &g_parent).map(simplify_small);
        let body = &sys.bodies[b];
        let f = scale3(&gb, -body.mass);
        let tau = cross(&body.com(), &f);
        total.insert(*b, [tau[0], tau[1], tau[2], f[0], f[1], f[2]]);
        down.insert(*b, gb);
    }
    let mut parts: Vec<Vec<Expr>> = vec![Vec::new(); kin.p.len()];
    for b in sys.order.iter().rev() {
        let link = &kin.links[b];
        let wr = total[b];
        for (i, e) in &link.local {
            parts[*i].push(dot6(e, &wr));
        }
        if link.parent != 0 {
            let up = link.g.wrench_to_parent(&wr).map(simplify_small);
            let p = total.get_mut(&link.parent).expect("parent precedes child in the body order");
            *p = add6(p, &up);
        }
    }
    parts.into_iter().map(Expr::add_all).collect()
}

fn equations_with(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    options: EquationsOptions,
) -> Result<Equations, MultibodyError> {
    let (q, p) = (kin.q.clone(), kin.p.clone());
    let np = p.len();
    let vmat = kin.v_mat();
    let qdot = vmat.mul_vec(&p)?;
    let motions = body_motions(sys, kin, &qdot);
    let terms: BTreeMap<u32, BodyTerms> = sys
        .order
        .iter()
        .map(|b| Ok((*b, body_terms(sys, kin, *b, &motions[b], &qdot)?)))
        .collect::<Result<_, MultibodyError>>()?;
    let raw = mass_matrix(sys, kin)?;
    // M is symmetric; with float data its two triangles can differ by rounding (the sums are
    // accumulated in different orders), so the upper one is the lower one's mirror.
    let mut m = Matrix::zeros(np, np);
    for i in 0..np {
        for j in 0..=i {
            m[(i, j)] = simplify(raw[(i, j)]);
            m[(j, i)] = m[(i, j)];
        }
    }
    let cp: Vec<Expr> = velocity_products(sys, kin, &terms).into_iter().map(simplify).collect();
    let c = if options.matrix_c { matrix_c(&p, &cp) } else { Matrix::zeros(0, 0) };
    let u_grav: Vec<Expr> = sys
        .order
        .iter()
        .map(|b| {
            let body = &sys.bodies[b];
            -(body.mass * dot(&sys.gravity, &kin.frames[b].apply(&body.com())))
        })
        .collect();
    let mut ke: Vec<Expr> = terms.values().map(|t| t.kinetic).collect();
    // Rotor inertias (armature): ½ aᵢ pᵢ² on each quasi-velocity of their joint.
    for (j, joint) in &sys.joints {
        if let Some(&off) = kin.joint_offset.get(j) {
            ke.extend(joint.armature.iter().enumerate().map(|(k, a)| *a * p[off + k].powi(2) / 2));
        }
    }
    // Potential and dissipation.
    let (mut strain, mut diss) = (Vec::new(), Vec::new());
    for &b in &sys.order {
        if let BodyKind::Flexible { k, b: bm, x, v, .. } = &sys.bodies[&b].kind {
            strain.push(quadratic(k, x)? / 2);
            diss.push(quadratic(bm, v)? / 2);
        }
    }
    let pot = simplify(Expr::add_all(u_grav.into_iter().chain([sys.potential]).chain(strain)));
    let dissipation = Expr::add_all(diss);
    let rigid = sys.bodies.values().all(|b| matches!(b.kind, BodyKind::Rigid { .. }));
    // Vᵀ ∂U/∂q: for rigid bodies the gravity part by the backward pass (O(n) along a chain,
    // where the gradient of U would hold every body's height in every row), the user's
    // potential by its gradient; with flexible bodies the gradient of all of U.
    let (grad, gravity): (Vec<Expr>, Vec<Expr>) = if rigid {
        let grad = q.iter().map(|qi| simplify(sys.potential).diff(*qi)).collect();
        (grad, gravity_forces(sys, kin))
    } else {
        (q.iter().map(|qi| pot.diff(*qi)).collect(), vec![Expr::zero(); np])
    };
    let f: Vec<Expr> = vmat
        .transpose()
        .mul_vec(&grad)?
        .iter()
        .zip(&gravity)
        .zip(&p)
        .map(|((g, w), pi)| simplify(*w + *g + dissipation.diff(*pi)))
        .collect();
    let q_forces = generalized_forces(sys, kin)?;
    let kinetic_energy = simplify(Expr::add_all(ke));
    Ok(Equations {
        q,
        p,
        v_blocks: kin.v_blocks(),
        v: vmat,
        x: kin.joints.iter().map(|(n, j)| (*n, j.x())).collect(),
        h: kin.joints.iter().map(|(n, j)| (*n, j.h())).collect(),
        m,
        c,
        cp,
        f,
        q_forces,
        kinetic_energy,
        potential_energy: pot,
        dissipation,
    })
}

fn quadratic(k: &Matrix, x: &[Expr]) -> Result<Expr, MultibodyError> {
    Ok(Expr::add_all(k.mul_vec(x)?.iter().zip(x).map(|(a, b)| *a * *b)))
}

/// d/dt of `e(q, p)` along q' with p held fixed; only the coordinates that occur in `e` are
/// differentiated.
pub(crate) fn time_derivative(e: Expr, q: &[Expr], qdot: &[Expr]) -> Expr {
    if e.is_number() {
        return Expr::zero();
    }
    let nodes = Expr::postorder(&[e]);
    Expr::add_all(
        q.iter()
            .zip(qdot)
            .filter(|(qi, _)| nodes.binary_search(qi).is_ok())
            .map(|(qi, di)| e.diff(*qi) * *di),
    )
}

/// The paper's `GeneralizedForce`: one force as generalized forces in p coordinates
/// (`Jₙᵀ · wrench` for a wrench at a node, with its velocity names replaced by the node's
/// twist; the values themselves for joint actuator forces).
///
/// # Errors
/// [`MultibodyError::UnknownNode`] or [`MultibodyError::UnknownJoint`].
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_multibody::{Force, SystemKinematics, generalized_force, models};
/// let sys = models::steering_vehicle().unwrap();
/// let kin = SystemKinematics::new(&sys).unwrap();
/// let q = generalized_force(&sys, &kin, &Force::Joint { joint: 2, values: vec![Expr::symbol("T")] }).unwrap();
/// assert_eq!(q[3], Expr::symbol("T"));
/// ```
pub fn generalized_force(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    force: &Force,
) -> Result<Vec<Expr>, MultibodyError> {
    let np = kin.p.len();
    let mut out = vec![Expr::zero(); np];
    match force {
        Force::Wrench { node, wrench, velocity_names } => {
            let (_, jac) = kin.node_frame(sys, *node)?;
            let tw: Vec<Expr> = jac.mul_vec(&kin.p)?.into_iter().map(simplify).collect();
            let w: Vec<Expr> = match velocity_names {
                Some(names) => {
                    let pairs: Vec<(Expr, Expr)> = names.iter().copied().zip(tw.iter().copied()).collect();
                    subs_all(wrench, &pairs)
                }
                None => wrench.to_vec(),
            };
            for (o, e) in out.iter_mut().zip(jac.transpose().mul_vec(&w)?) {
                *o = *o + e;
            }
        }
        Force::Joint { joint, values } => {
            let off = *kin.joint_offset.get(joint).ok_or(MultibodyError::UnknownJoint { joint: *joint })?;
            for (i, v) in values.iter().enumerate().take(np.saturating_sub(off)) {
                out[off + i] = out[off + i] + *v;
            }
        }
    }
    Ok(out.into_iter().map(simplify).collect())
}

fn generalized_forces(sys: &MultibodySystem, kin: &SystemKinematics) -> Result<Vec<Expr>, MultibodyError> {
    let mut out = vec![Expr::zero(); kin.p.len()];
    for f in &sys.forces {
        for (o, e) in out.iter_mut().zip(generalized_force(sys, kin, f)?) {
            *o = *o + e;
        }
    }
    Ok(out.into_iter().map(simplify).collect())
}
