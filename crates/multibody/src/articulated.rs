//! Forward dynamics by the articulated-body algorithm, traced over expressions.
//!
//! [`forward_dynamics`] runs Featherstone's articulated-body algorithm (ABA) once on
//! expressions instead of numbers, in body frames and with the model's data folded in (zero
//! entries of inertias, placements, joint axes and rotations vanish as the expressions are
//! built), and returns `p' = f(q, p, inputs)` as one shared DAG, ready to be compiled or
//! emitted as straight-line code with no solve at run time:
//!
//! 1. outward: body twists `vᵢ = Ad vₚ + Sᵢ pᵢ`, bias accelerations
//!    `cᵢ = [vᵢ, Sᵢ pᵢ] + Ṡᵢ pᵢ` (`Ṡᵢ pᵢ` for joints whose motion subspace Sᵢ(q) depends on
//!    q), bias forces `pᴬᵢ = vᵢ ×* Iᵢ vᵢ − fᵢ` (external wrenches fᵢ) and `Iᴬᵢ = Iᵢ`;
//! 2. inward: `Uᵢ = Iᴬᵢ Sᵢ`, `Dᵢ = Sᵢᵀ Uᵢ`, `uᵢ = τᵢ − Sᵢᵀ pᴬᵢ`; the parent receives
//!    `Adᵀ (Iᴬᵢ − Uᵢ Dᵢ⁻¹ Uᵢᵀ) Ad` and `Adᵀ (pᴬᵢ + Iᵃᵢ cᵢ + Uᵢ Dᵢ⁻¹ uᵢ)`;
//! 3. outward: `aᵢ = Ad aₚ + cᵢ` from the base acceleration `−g`, `pᵢ' = Dᵢ⁻¹ (uᵢ − Uᵢᵀ aᵢ)`,
//!    `aᵢ += Sᵢ pᵢ'`.
//!
//! Float data are taken as given except for rounding residue: an entry of a placement,
//! centre of mass, inertia or joint axis smaller than 1e-10 times the largest entry of its
//! vector or matrix is taken as zero (robot descriptions write right angles as rounded
//! radians, which leaves entries such as `4.9e-12` in their rotations).
//!
//! `Dᵢ` is 1×1 for one-degree-of-freedom joints and is solved by a symbolic `LDLᵀ` for joints
//! with more (6×6 for a free joint). When every body's mass and inertia are numbers forming a
//! positive semidefinite spatial inertia (URDF robots), the pivots `dᵢ` are nonnegative and
//! their reciprocals are written `|1/dᵢ|`: a power `dᵢ⁻¹` among the factors of a product is
//! lowered to a division of that product, so each of the dozens of products that scale by it
//! would divide, while the absolute value is computed once and multiplied. With symbolic (or
//! indefinite) data the reciprocals stay `1/dᵢ`. The result is the solution of `M p' = Q − C p − F` of
//! [`create_model_sim`](crate::create_model_sim) (tests compare the two, and Pinocchio's
//! `aba`), at a cost linear in the number of bodies.
//!
//! Covered: trees of rigid bodies with any joints (built-in kinds and plugins), gravity, the
//! user potential, actuator forces on joints and wrenches at nodes. Not covered, and refused
//! with an error: flexible bodies and constraints; their forward dynamics stay the M solve of
//! [`FirstOrder`](crate::FirstOrder) (or the constrained forms of
//! [`reduce_constraints`](crate::reduce_constraints) and
//! [`multiplier_form`](crate::multiplier_form)).

use std::collections::BTreeMap;

use poincare_cas::fixed::{Mat3, Vec3, add3, cross, mat3_mul, mat3_transpose, mat3_vec, scale3, skew};
use poincare_cas::{Expr, Matrix, subs_all};

use crate::body::BodyKind;
use crate::equations::time_derivative;
use crate::error::MultibodyError;
use crate::se3::{Transform, add6, bracket, twist_columns};
use crate::system::{Force, MultibodySystem};
use crate::system_kinematics::{SystemKinematics, placement};

/// A spatial vector: a twist `(ω; v)` or a wrench `(τ; f)`.
type V6 = [Expr; 6];
/// A 6×6 matrix over `(ω; v)` (spatial inertias).
type M6 = [[Expr; 6]; 6];

/// The forward dynamics of a tree of rigid bodies as explicit expressions:
/// `q' = V(q) p` and `p' = f(q, p, inputs)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardDynamics {
    /// Configuration coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// `q'` as functions of `q` and `p` (the rows of `V p`).
    pub q_dot: Vec<Expr>,
    /// `p'`: the solution of `M p' = Q − C p − F`, one expression per quasi-velocity.
    pub p_dot: Vec<Expr>,
}

impl ForwardDynamics {
    /// Every expression: `q_dot` then `p_dot` (the right-hand side in the states `(q, p)`).
    pub fn rhs(&self) -> Vec<Expr> {
        self.q_dot.iter().chain(&self.p_dot).copied().collect()
    }
}

/// The forward dynamics `p' = f(q, p, inputs)` of `sys` by the articulated-body algorithm,
/// traced over expressions into one shared DAG: Featherstone's outward pass (twists, bias
/// accelerations and forces), inward pass (articulated inertias, `Dᵢ = Sᵢᵀ Iᴬᵢ Sᵢ`) and
/// outward pass (accelerations), in body frames, with the model's data folded in so that zero
/// entries of inertias, placements and axes vanish as the expressions are built.
///
/// # Errors
/// [`MultibodyError::BodyData`] for a flexible body and [`MultibodyError::Constraint`] for a
/// system with constraints (both not covered: use [`FirstOrder`](crate::FirstOrder)), and the
/// kinematics' errors.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Joint, MultibodySystem, forward_dynamics};
///
/// // A pendulum swinging in the x-y plane under gravity -g·y, torque T at the pivot.
/// let (m, l, g, t) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"), Expr::symbol("T"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder()
///     .joint(joint)
///     .body(body)
///     .chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()])
///     .force(poincare_multibody::Force::Joint { joint: 1, values: vec![t] })
///     .build()
///     .unwrap();
/// let fd = forward_dynamics(&sys).unwrap();
/// // m l² a'' = T − m g l cos a
/// let (a, w) = (Expr::symbol("a"), Expr::symbol("w"));
/// let at = [(a, 0.3), (w, 2.0), (m, 1.5), (l, 0.7), (g, 9.81), (t, 0.4)];
/// let pdot = fd.p_dot[0].eval(&at).unwrap();
/// let expected = (0.4 - 1.5 * 9.81 * 0.7 * 0.3f64.cos()) / (1.5 * 0.7 * 0.7);
/// assert!((pdot - expected).abs() < 1e-12);
/// assert_eq!(fd.q_dot[0], w);
/// ```
pub fn forward_dynamics(sys: &MultibodySystem) -> Result<ForwardDynamics, MultibodyError> {
    if !sys.constraints.is_empty() {
        return Err(MultibodyError::Constraint {
            detail: "the articulated-body forward dynamics do not take constraints (use reduce_constraints \
                     or multiplier_form)"
                .into(),
        });
    }
    if let Some(b) = sys.order.iter().find(|b| matches!(sys.bodies[*b].kind, BodyKind::Flexible { .. })) {
        return Err(MultibodyError::BodyData {
            body: *b,
            detail: "a flexible body: the articulated-body forward dynamics cover rigid bodies only (use \
                     FirstOrder's M solve)"
                .into(),
        });
    }
    let kin = SystemKinematics::new(sys)?;
    let np = kin.p.len();
    let vmat = kin.v_mat();
    let q_dot: Vec<Expr> =
        (0..kin.q.len()).map(|r| Expr::add_all((0..np).map(|c| vmat[(r, c)] * kin.p[c]))).collect();

    let tau = joint_forces(sys, &kin, &vmat)?;

    let positive = sys.order.iter().all(|b| numerically_psd(&sys.bodies[b]));
    let zero6: V6 = [Expr::zero(); 6];
    let mut bodies: BTreeMap<u32, Trace> = BTreeMap::new();
    // Pass 1: velocities, bias accelerations, rigid-body inertias and bias forces.
    for b in &sys.order {
        let (j, parent) = sys.parent[b];
        let jk = &kin.joints[&j];
        let place = if parent == 0 {
            sys.base_outboard
                .iter()
                .find(|o| o.number == j)
                .map_or_else(|| Ok(Transform::identity()), |o| placement(o, &[Expr::one()]))?
        } else {
            let pb = &sys.bodies[&parent];
            let o = pb.find_outboard(j).ok_or(MultibodyError::JointNotOnBody { joint: j, body: parent })?;
            placement(o, &[Expr::one()])?
        };
        let place = snap_transform(&place);
        let off = kin.joint_offset[&j];
        let s: Vec<V6> = twist_columns(&jk.h).into_iter().map(snap).collect();
        let mut rel = zero6;
        let mut rate = zero6;
        for (c, col) in s.iter().enumerate() {
            let pc = kin.p[off + c];
            for r in 0..6 {
                rel[r] = rel[r] + col[r] * pc;
                rate[r] = rate[r] + time_derivative(col[r], &kin.q, &q_dot) * pc;
            }
        }
        let v_parent = bodies.get(&parent).map_or(zero6, |t| t.v);
        let v = add6(&to_child(&place, &jk.x, &v_parent), &rel);
        let c = if parent == 0 { rate } else { add6(&bracket(&v, &rel), &rate) };
        let BodyKind::Rigid { com, inertia } = &sys.bodies[b].kind else {
            unreachable!("flexible bodies are refused above")
        };
        let mass = sys.bodies[b].mass;
        let (com, inertia) = (&snap(*com), &snap_rows(inertia));
        let h = rigid_momentum(mass, com, inertia, &v);
        let bias = force_cross(&v, &h);
        bodies.insert(
            *b,
            Trace {
                parent,
                place,
                x: jk.x.clone(),
                off,
                s,
                v,
                c,
                ia: rigid_inertia(mass, com, inertia),
                pa: bias,
                u_mat: Vec::new(),
                d_ldl: None,
                u: Vec::new(),
            },
        );
    }
    // External wrenches at nodes, moved to their bodies' frames.
    for f in &sys.forces {
        if let Force::Wrench { node, wrench, velocity_names } = f {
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
            t.pa = std::array::from_fn(|i| t.pa[i] - at_body[i]);
        }
    }
    // Pass 2: articulated inertias and bias forces, leaves first.
    for b in sys.order.iter().rev() {
        let t = bodies.get_mut(b).expect("every body was traced");
        let k = t.s.len();
        let u_mat: Vec<V6> = t.s.iter().map(|s| m6_vec(&t.ia, s)).collect();
        // The joint's rotor inertias (armature) add to its articulated inertia Sᵀ Iᴬ S.
        let armature = &sys.joints[&sys.parent[b].0].armature;
        let d = Matrix::from_fn(k, k, |i, j| {
            let e = dot6(&t.s[i], &u_mat[j]);
            if i == j && i < armature.len() { e + armature[i] } else { e }
        });
        let u: Vec<Expr> = (0..k).map(|i| tau[t.off + i] - dot6(&t.s[i], &t.pa)).collect();
        let ldl = Ldl::new(&d, positive);
        if t.parent != 0 {
            // W = U D⁻¹ (6×k), U with the columns u_mat.
            let w = ldl.right_solve(&Matrix::from_fn(6, k, |r, c| u_mat[c][r]));
            let mut ia = t.ia;
            for r in 0..6 {
                for c in r..6 {
                    let e = ia[r][c] - Expr::add_all((0..k).map(|m| w[(r, m)] * u_mat[m][c]));
                    ia[r][c] = e;
                    ia[c][r] = e;
                }
            }
            let ia_c = m6_vec(&ia, &t.c);
            let pa: V6 =
                std::array::from_fn(|r| t.pa[r] + ia_c[r] + Expr::add_all((0..k).map(|m| w[(r, m)] * u[m])));
            let (parent, place, x) = (t.parent, t.place.clone(), t.x.clone());
            let ia_up = inertia_to_parent(&place, &inertia_to_parent(&x, &ia));
            let pa_up = place.wrench_to_parent(&x.wrench_to_parent(&pa));
            let t = bodies.get_mut(b).expect("every body was traced");
            t.u_mat = u_mat;
            t.d_ldl = Some(ldl);
            t.u = u;
            let tp = bodies.get_mut(&parent).expect("parent precedes child in the body order");
            for (row, up) in tp.ia.iter_mut().zip(&ia_up) {
                for (e, u) in row.iter_mut().zip(up) {
                    *e = *e + *u;
                }
            }
            for (e, u) in tp.pa.iter_mut().zip(&pa_up) {
                *e = *e + *u;
            }
        } else {
            t.u_mat = u_mat;
            t.d_ldl = Some(ldl);
            t.u = u;
        }
    }
    // Pass 3: accelerations, from the base acceleration −g.
    let g = sys.gravity;
    let a_base: V6 = [Expr::zero(), Expr::zero(), Expr::zero(), -g[0], -g[1], -g[2]];
    let mut acc: BTreeMap<u32, V6> = BTreeMap::new();
    let mut p_dot = vec![Expr::zero(); np];
    for b in &sys.order {
        let t = &bodies[b];
        let a_parent = if t.parent == 0 { a_base } else { acc[&t.parent] };
        let a = add6(&to_child(&t.place, &t.x, &a_parent), &t.c);
        let k = t.s.len();
        let rhs: Vec<Expr> = (0..k).map(|i| t.u[i] - dot6(&t.u_mat[i], &a)).collect();
        let pd = t.d_ldl.as_ref().map_or_else(Vec::new, |l| l.solve(&rhs));
        let mut a = a;
        for (i, e) in pd.iter().enumerate() {
            p_dot[t.off + i] = *e;
            for (ar, sr) in a.iter_mut().zip(&t.s[i]) {
                *ar = *ar + *sr * *e;
            }
        }
        acc.insert(*b, a);
    }
    Ok(ForwardDynamics { q: kin.q.clone(), p: kin.p.clone(), q_dot, p_dot })
}

/// The generalized forces on the quasi-velocities: actuators, minus the user potential's
/// gradient `F = Vᵀ ∂U/∂q` (gravity enters the recursions as the base acceleration), each
/// quasi-velocity's terms (as many as there are sources) added once.
pub(crate) fn joint_forces(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    vmat: &Matrix,
) -> Result<Vec<Expr>, MultibodyError> {
    let np = kin.p.len();
    let mut tau: Vec<Vec<Expr>> = vec![Vec::new(); np];
    if !sys.potential.is_zero() {
        let grad: Vec<Expr> = kin.q.iter().map(|qi| sys.potential.diff(*qi)).collect();
        for (c, t) in tau.iter_mut().enumerate() {
            t.push(-Expr::add_all((0..kin.q.len()).map(|r| vmat[(r, c)] * grad[r])));
        }
    }
    for f in &sys.forces {
        if let Force::Joint { joint, values } = f {
            let off = *kin.joint_offset.get(joint).ok_or(MultibodyError::UnknownJoint { joint: *joint })?;
            for (i, v) in values.iter().enumerate().take(np.saturating_sub(off)) {
                tau[off + i].push(*v);
            }
        }
    }
    Ok(tau.into_iter().map(Expr::add_all).collect())
}

/// Whether the body's mass and inertia are numbers making a positive semidefinite spatial
/// inertia (mass ≥ 0, every principal minor of the inertia about the com ≥ 0). When every body's
/// is, the articulated inertias are too, and the pivots `Sᵀ Iᴬ S` are nonnegative.
fn numerically_psd(body: &crate::body::Body) -> bool {
    let BodyKind::Rigid { inertia, .. } = &body.kind else { return false };
    let num = |e: Expr| e.as_number().map(|n| n.to_f64()).filter(|v| v.is_finite());
    let Some(m) = num(body.mass) else { return false };
    let mut i = [[0.0; 3]; 3];
    for (r, row) in inertia.iter().enumerate() {
        for (c, e) in row.iter().enumerate() {
            let Some(v) = num(*e) else { return false };
            i[r][c] = v;
        }
    }
    let minor = |a: usize, b: usize| i[a][a] * i[b][b] - i[a][b] * i[b][a];
    let det = i[0][0] * minor(1, 2) - i[0][1] * (i[1][0] * i[2][2] - i[1][2] * i[2][0])
        + i[0][2] * (i[1][0] * i[2][1] - i[1][1] * i[2][0]);
    m >= 0.0
        && (0..3).all(|k| i[k][k] >= 0.0)
        && minor(0, 1) >= 0.0
        && minor(0, 2) >= 0.0
        && minor(1, 2) >= 0.0
        && det >= 0.0
}

/// What the passes keep per body.
struct Trace {
    parent: u32,
    /// The joint's placement on the parent (constant).
    place: Transform,
    /// The joint's motion X(q).
    x: Transform,
    /// First index of the joint's quasi-velocities in p.
    off: usize,
    /// Motion subspace: the columns of H(q), in the body frame.
    s: Vec<V6>,
    v: V6,
    c: V6,
    ia: M6,
    pa: V6,
    u_mat: Vec<V6>,
    d_ldl: Option<Ldl>,
    u: Vec<Expr>,
}

/// Float entries smaller than this fraction of the largest magnitude of their vector or
/// matrix are taken as zero (see [`snap`]).
const SNAP: f64 = 1e-10;

/// `v` with the rounding residue of float data cleared: float entries of magnitude at most
/// [`SNAP`] times the largest numeric magnitude in `v` become exact zeros. Robot descriptions
/// write right angles as rounded radians, so their rotations carry entries such as
/// `4.9e-12` where the exact value is 0; clearing them changes the data by less than their own
/// rounding and lets the zeros fold, which halves the work on such robots.
pub(crate) fn snap<const N: usize>(v: [Expr; N]) -> [Expr; N] {
    let mag = |e: &Expr| e.as_number().map_or(0.0, |n| n.to_f64().abs());
    let scale = v.iter().map(mag).fold(0.0, f64::max);
    v.map(|e| match e.as_number() {
        Some(n) if !n.is_exact() && n.to_f64().abs() <= SNAP * scale => Expr::zero(),
        _ => e,
    })
}

/// [`snap`] over a 3×3 matrix as a whole.
pub(crate) fn snap_rows(m: &Mat3) -> Mat3 {
    let flat = snap([m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]]);
    std::array::from_fn(|r| std::array::from_fn(|c| flat[3 * r + c]))
}

/// [`snap`] over the rotation and the translation of a placement.
pub(crate) fn snap_transform(t: &Transform) -> Transform {
    Transform { r: snap_rows(&t.r), d: snap(t.d) }
}

/// A twist of the parent frame seen in the body frame `L·X`: `Ad_{X⁻¹} Ad_{L⁻¹}`.
pub(crate) fn to_child(place: &Transform, x: &Transform, tw: &V6) -> V6 {
    x.ad_inv(&place.ad_inv(tw))
}

pub(crate) fn dot6(a: &V6, b: &V6) -> Expr {
    Expr::add_all((0..6).map(|i| a[i] * b[i]))
}

pub(crate) fn m6_vec(m: &M6, v: &V6) -> V6 {
    std::array::from_fn(|r| Expr::add_all((0..6).map(|c| m[r][c] * v[c])))
}

/// `v ×* h = (ω × h_ω + v × h_v; ω × h_v)` for a twist `v = (ω; v)`.
pub(crate) fn force_cross(v: &V6, h: &V6) -> V6 {
    let (w, lin) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    let (hw, hv) = ([h[0], h[1], h[2]], [h[3], h[4], h[5]]);
    let t = add3(&cross(&w, &hw), &cross(&lin, &hv));
    let f = cross(&w, &hv);
    [t[0], t[1], t[2], f[0], f[1], f[2]]
}

/// The momentum `I v` of a rigid body (mass m, com c, inertia Ic about the com) for the frame
/// twist `v = (ω; v)`: `h_v = m (v + ω × c)`, `h_ω = Ic ω + c × h_v`.
pub(crate) fn rigid_momentum(m: Expr, c: &Vec3, ic: &Mat3, v: &V6) -> V6 {
    let w = [v[0], v[1], v[2]];
    let vc = add3(&[v[3], v[4], v[5]], &cross(&w, c));
    let hv = scale3(&vc, m);
    let hw = add3(&mat3_vec(ic, &w), &cross(c, &hv));
    [hw[0], hw[1], hw[2], hv[0], hv[1], hv[2]]
}

/// The 6×6 inertia of a rigid body over its frame twist:
/// `[Ic − m ĉĉ, m ĉ; −m ĉ, m 1]`.
pub(crate) fn rigid_inertia(m: Expr, c: &Vec3, ic: &Mat3) -> M6 {
    let cx = skew(c);
    let cc = mat3_mul(&cx, &cx);
    let mut out = [[Expr::zero(); 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = ic[i][j] - m * cc[i][j];
            out[i][3 + j] = m * cx[i][j];
            out[3 + i][j] = -(m * cx[i][j]);
        }
        out[3 + i][3 + i] = m;
    }
    out
}

/// `R A Rᵀ` for 3×3 matrices.
fn rotate(r: &Mat3, a: &Mat3) -> Mat3 {
    mat3_mul(&mat3_mul(r, a), &mat3_transpose(r))
}

/// `Ad_{t⁻¹}ᵀ I Ad_{t⁻¹}`: a symmetric inertia of the child frame `t` seen from its parent.
/// With `I = [A B; Bᵀ C]` rotated to `[A' B'; B'ᵀ C']` and `d̃` the cross-product matrix of
/// the child origin: `[A' + d̃B'ᵀ − B'd̃ − d̃C'd̃, B' + d̃C'; ·, C']`.
fn inertia_to_parent(t: &Transform, i: &M6) -> M6 {
    let block = |r0: usize, c0: usize| -> Mat3 {
        std::array::from_fn(|r| std::array::from_fn(|c| i[r0 + r][c0 + c]))
    };
    let identity =
        t.r.iter().enumerate().all(|(r, row)| {
            row.iter().enumerate().all(|(c, e)| if r == c { e.is_one() } else { e.is_zero() })
        });
    let (a, b, cm) = if identity {
        (block(0, 0), block(0, 3), block(3, 3))
    } else {
        (rotate(&t.r, &block(0, 0)), rotate(&t.r, &block(0, 3)), rotate(&t.r, &block(3, 3)))
    };
    let mut out = [[Expr::zero(); 6]; 6];
    let shifted = !t.d.iter().all(|e| e.is_zero());
    let (tl, tr) = if shifted {
        let dx = skew(&t.d);
        let bt = mat3_transpose(&b);
        let e = mat3_mul(&dx, &bt);
        let dc = mat3_mul(&dx, &cm);
        let dcd = mat3_mul(&dc, &dx);
        let tl: Mat3 =
            std::array::from_fn(|r| std::array::from_fn(|c| a[r][c] + e[r][c] + e[c][r] - dcd[r][c]));
        let tr: Mat3 = std::array::from_fn(|r| std::array::from_fn(|c| b[r][c] + dc[r][c]));
        (tl, tr)
    } else {
        (a, b)
    };
    for r in 0..3 {
        for c in 0..3 {
            if c >= r {
                out[r][c] = tl[r][c];
                out[c][r] = tl[r][c];
                out[3 + r][3 + c] = cm[r][c];
                out[3 + c][3 + r] = cm[r][c];
            }
            out[r][3 + c] = tr[r][c];
            out[3 + c][r] = tr[r][c];
        }
    }
    out
}

/// A symbolic `LDLᵀ` factorization of a small symmetric matrix (no pivoting: the joint-space
/// articulated inertias `D = Sᵀ Iᴬ S` are positive definite).
struct Ldl {
    /// The unit lower factor; only its strictly lower part is used.
    l: Matrix,
    /// `|1 / dᵢ|` (see the module docs).
    dinv: Vec<Expr>,
}

impl Ldl {
    /// Factors `a`; with `positive` (pivots known to be positive) the reciprocals are written
    /// `|1/dᵢ|`.
    fn new(a: &Matrix, positive: bool) -> Ldl {
        let n = a.rows();
        let mut l = Matrix::zeros(n, n);
        let mut d = vec![Expr::zero(); n];
        let mut dinv = vec![Expr::zero(); n];
        for j in 0..n {
            d[j] = a[(j, j)] - Expr::add_all((0..j).map(|k| l[(j, k)] * l[(j, k)] * d[k]));
            dinv[j] = if positive { (1 / d[j]).abs() } else { 1 / d[j] };
            for i in j + 1..n {
                let s = a[(i, j)] - Expr::add_all((0..j).map(|k| l[(i, k)] * l[(j, k)] * d[k]));
                l[(i, j)] = s * dinv[j];
            }
        }
        Ldl { l, dinv }
    }

    /// `x` with `D x = b`.
    fn solve(&self, b: &[Expr]) -> Vec<Expr> {
        let n = b.len();
        let mut y = b.to_vec();
        for i in 0..n {
            y[i] = y[i] - Expr::add_all((0..i).map(|k| self.l[(i, k)] * y[k]));
        }
        for (yi, di) in y.iter_mut().zip(&self.dinv) {
            *yi = *yi * *di;
        }
        for i in (0..n).rev() {
            y[i] = y[i] - Expr::add_all((i + 1..n).map(|k| self.l[(k, i)] * y[k]));
        }
        y
    }

    /// `B D⁻¹` (`D` is symmetric), row by row: `D wᵣ = bᵣ` for each row `bᵣ` of `b`.
    fn right_solve(&self, b: &Matrix) -> Matrix {
        let mut w = Matrix::zeros(b.rows(), b.cols());
        for r in 0..b.rows() {
            for (c, e) in self.solve(b.row_vec(r).unwrap_or_default()).into_iter().enumerate() {
                w[(r, c)] = e;
            }
        }
        w
    }
}
