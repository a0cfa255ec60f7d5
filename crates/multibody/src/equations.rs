//! Poincaré's equations `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q` (the seed's
//! `CreateModelSim`) and `M(q) p' + F(q,p) = Q` (the seed's `CreateModel`).
//!
//! In Kane form: with uᵦ = Ĵᵦ(q) p the velocity of body b in its own terms (the com twist
//! (ω; v) of a rigid body with inertia diag(I, mE); the frame twist and deformation rates
//! (ω; v; x') of a flexible body with mass matrix M(x)),
//! M = Σ Ĵᵦᵀ Mᵦ Ĵᵦ and C p = Σ Ĵᵦᵀ (Mᵦ J̇ᵦ p + Ṁᵦ uᵦ + [ω×h_ω + v×h_v; ω×h_v; −½ uᵀ∂Mᵦ/∂x u]),
//! h = Mᵦ u (for a rigid body the bias is [ω×Iω; m ω×v]). Because C p is homogeneous
//! quadratic in p, the matrix C = ½ ∂(C p)/∂p (Euler's theorem). F = Vᵀ ∂U/∂q + ∂D/∂p with U
//! gravity + user potential + strain ½xᵀKx and D the dissipation ½vᵀBv; Q collects the
//! generalized forces.

use std::collections::BTreeMap;

use poincare_cas::{Expr, Matrix, subs_all};

use crate::body::BodyKind;
use crate::error::MultibodyError;
use crate::linalg::{Mat, V3, add3, cross, dot};
use crate::simplify::simplify;
use crate::system::{Force, MultibodySystem};
use crate::system_kinematics::SystemKinematics;

/// The equations of motion in the seed's `CreateModelSim` form.
#[derive(Clone, Debug, PartialEq)]
pub struct Equations {
    /// Configuration coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// V(q) per simple joint (and an identity per flexible body), the seed's list form.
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

/// The equations in the seed's `CreateModel` form, `M p' + F = Q` (velocity products in F).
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

/// `M p' + F = Q` (the seed's `CreateModel`).
///
/// # Errors
/// As [`create_model_sim`].
pub fn create_model(sys: &MultibodySystem) -> Result<Model, MultibodyError> {
    let e = create_model_sim(sys)?;
    let f = e.cp.iter().zip(&e.f).map(|(a, b)| simplify(*a + *b)).collect();
    Ok(Model { q: e.q, p: e.p, v: e.v, m: e.m, f, q_forces: e.q_forces })
}

/// `M p' + C p + F = Q` with C separated and V kept per joint (the seed's `CreateModelSim`).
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
    let kin = SystemKinematics::new(sys)?;
    equations_from(sys, &kin)
}

/// Per-body inertial data: Ĵ (p ↦ u), Mᵦ, and which u components are deformation rates.
struct BodyInertia {
    jhat: Mat,
    mb: Mat,
    x: Vec<Expr>,
}

fn body_inertia(sys: &MultibodySystem, kin: &SystemKinematics, b: u32) -> BodyInertia {
    let body = &sys.bodies[&b];
    let jac = &kin.jac[&b];
    let np = kin.p.len();
    match &body.kind {
        BodyKind::Rigid { com, inertia } => {
            // com twist: v_c = v + ω × c.
            let mut jhat = jac.clone();
            for col in 0..np {
                let w: V3 = [jac.at(0, col), jac.at(1, col), jac.at(2, col)];
                let wc = cross(&w, com);
                for (k, wck) in wc.iter().enumerate() {
                    jhat.set(3 + k, col, simplify(jac.at(3 + k, col) + *wck));
                }
            }
            let m = body.mass;
            let mb = Mat::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
                (true, true) => inertia[i][j],
                (false, false) if i == j => m,
                _ => Expr::zero(),
            });
            BodyInertia { jhat, mb, x: Vec::new() }
        }
        BodyKind::Flexible { m, x, .. } => {
            let n = x.len();
            let off = kin.body_offset[&b];
            let sel = Mat::from_fn(n, np, |i, j| if j == off + i { Expr::one() } else { Expr::zero() });
            let jhat = Mat::from_fn(6 + n, np, |i, j| if i < 6 { jac.at(i, j) } else { sel.at(i - 6, j) });
            BodyInertia { jhat, mb: m.clone(), x: x.clone() }
        }
    }
}

pub(crate) fn equations_from(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
) -> Result<Equations, MultibodyError> {
    let (q, p) = (kin.q.clone(), kin.p.clone());
    let np = p.len();
    let vmat = kin.v_mat();
    let qdot = vmat.mul_vec(&p);
    let mut m = Mat::zeros(np, np);
    let mut cp = vec![Expr::zero(); np];
    let mut ke = Vec::new();
    let mut u_grav = Vec::new();
    for &b in &sys.order {
        let bi = body_inertia(sys, kin, b);
        let jt = bi.jhat.transpose();
        m = m.add(&jt.mul(&bi.mb).mul(&bi.jhat));
        let u = bi.jhat.mul_vec(&p);
        let h = bi.mb.mul_vec(&u);
        ke.push(Expr::add_all(u.iter().zip(&h).map(|(a, b)| *a * *b)) / 2);
        // J̇ p with p' = 0: differentiate u along q' = V p.
        let a: Vec<Expr> = u.iter().map(|ui| time_derivative(*ui, &q, &qdot)).collect();
        // Ṁᵦ u (zero for rigid bodies, whose Mᵦ is constant).
        let mdot_u = bi.mb.map(|e| time_derivative(*e, &q, &qdot)).mul_vec(&u);
        let mut force: Vec<Expr> = bi.mb.mul_vec(&a).iter().zip(&mdot_u).map(|(x, y)| *x + *y).collect();
        let w: V3 = [u[0], u[1], u[2]];
        let v: V3 = [u[3], u[4], u[5]];
        let hw: V3 = [h[0], h[1], h[2]];
        let hv: V3 = [h[3], h[4], h[5]];
        let bw = add3(&cross(&w, &hw), &cross(&v, &hv));
        let bv = cross(&w, &hv);
        for k in 0..3 {
            force[k] = force[k] + bw[k];
            force[3 + k] = force[3 + k] + bv[k];
        }
        for (i, xi) in bi.x.iter().enumerate() {
            let dm = bi.mb.map(|e| e.diff(*xi));
            let quad = Expr::add_all(dm.mul_vec(&u).iter().zip(&u).map(|(a, b)| *a * *b));
            force[6 + i] = force[6 + i] - quad / 2;
        }
        for (ci, fi) in cp.iter_mut().zip(jt.mul_vec(&force)) {
            *ci = *ci + fi;
        }
        let body = &sys.bodies[&b];
        let com = kin.frames[&b].apply(&body.com());
        u_grav.push(-(body.mass * dot(&sys.gravity, &com)));
    }
    let m = m.map(|e| simplify(*e));
    let cp: Vec<Expr> = cp.into_iter().map(simplify).collect();
    let c = Mat::from_fn(np, np, |i, j| simplify(cp[i].diff(p[j]) / 2));
    // Potential and dissipation.
    let (mut strain, mut diss) = (Vec::new(), Vec::new());
    for &b in &sys.order {
        if let BodyKind::Flexible { k, b: bm, x, v, .. } = &sys.bodies[&b].kind {
            strain.push(quadratic(k, x) / 2);
            diss.push(quadratic(bm, v) / 2);
        }
    }
    let pot = simplify(Expr::add_all(u_grav.into_iter().chain([sys.potential]).chain(strain)));
    let dissipation = Expr::add_all(diss);
    let grad: Vec<Expr> = q.iter().map(|qi| pot.diff(*qi)).collect();
    let f: Vec<Expr> = vmat
        .transpose()
        .mul_vec(&grad)
        .iter()
        .zip(&p)
        .map(|(g, pi)| simplify(*g + dissipation.diff(*pi)))
        .collect();
    let q_forces = generalized_forces(sys, kin)?;
    let kinetic_energy = simplify(Expr::add_all(ke));
    Ok(Equations {
        q,
        p,
        v_blocks: kin.v_blocks(),
        v: vmat.to_matrix(),
        x: kin.joints.iter().map(|(n, j)| (*n, j.x())).collect(),
        h: kin.joints.iter().map(|(n, j)| (*n, j.h())).collect(),
        m: m.to_matrix(),
        c: c.to_matrix(),
        cp,
        f,
        q_forces,
        kinetic_energy,
        potential_energy: pot,
        dissipation,
    })
}

fn quadratic(k: &Mat, x: &[Expr]) -> Expr {
    Expr::add_all(k.mul_vec(x).iter().zip(x).map(|(a, b)| *a * *b))
}

/// d/dt of `e(q, p)` along q' with p held fixed.
pub(crate) fn time_derivative(e: Expr, q: &[Expr], qdot: &[Expr]) -> Expr {
    Expr::add_all(q.iter().zip(qdot).map(|(qi, di)| e.diff(*qi) * *di))
}

/// The seed's `GeneralizedForce`: one force as generalized forces in p coordinates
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
            let tw: Vec<Expr> = jac.mul_vec(&kin.p).into_iter().map(simplify).collect();
            let w: Vec<Expr> = match velocity_names {
                Some(names) => {
                    let pairs: Vec<(Expr, Expr)> = names.iter().copied().zip(tw.iter().copied()).collect();
                    subs_all(wrench, &pairs)
                }
                None => wrench.to_vec(),
            };
            for (o, e) in out.iter_mut().zip(jac.transpose().mul_vec(&w)) {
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
