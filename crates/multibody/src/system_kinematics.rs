//! Kinematics of the whole tree: body and node configurations in the base frame, body twists
//! and their Jacobians with respect to the quasi-velocities p, and q' = V(q) p for the system.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use poincare_cas::fixed::{
    Vec3, add3, cross, mat3_add, mat3_identity, mat3_mul, mat3_transpose, mat3_vec, skew,
};
use poincare_cas::{Expr, Matrix};

use crate::body::{Body, Outboard};
use crate::error::MultibodyError;
use crate::joint_kinematics::{JointKinematics, joint_kinematics};
use crate::se3::Transform;
use crate::simplify::{simplify, simplify_small};
use crate::system::MultibodySystem;

/// How a body hangs from its parent: the motion parent frame → body frame and the columns of
/// the body twist that this joint adds (the joint's H(q), and for a flexible parent the
/// placement's deformation rates seen through X).
#[derive(Clone, Debug)]
pub(crate) struct Link {
    /// The parent body (0 for the base).
    pub parent: u32,
    /// `L·X(q)`: the body frame in the parent frame.
    pub g: Transform,
    /// The twist of the body relative to its parent is `Σ e·p[i]` over these `(i, e)`.
    pub local: Vec<(usize, [Expr; 6])>,
}

/// Kinematics of a [`MultibodySystem`].
#[derive(Clone, Debug)]
pub struct SystemKinematics {
    pub(crate) q: Vec<Expr>,
    pub(crate) p: Vec<Expr>,
    pub(crate) joints: BTreeMap<u32, JointKinematics>,
    /// Body frame in the base frame.
    pub(crate) frames: BTreeMap<u32, Transform>,
    /// Body twist (body frame, at its origin) = jac · p, formed on first use (see
    /// [`SystemKinematics::jacobians`]).
    jac: OnceLock<BTreeMap<u32, Matrix>>,
    /// First index in p of each joint's quasi-velocities.
    pub(crate) joint_offset: BTreeMap<u32, usize>,
    /// First index in p of each body's deformation rates.
    pub(crate) body_offset: BTreeMap<u32, usize>,
    /// V blocks in the order of q (joints, and identities for deformation coordinates).
    pub(crate) v_blocks: Vec<Matrix>,
    /// Every body's link to its parent.
    pub(crate) links: BTreeMap<u32, Link>,
    /// The bodies, parents first.
    order: Vec<u32>,
}

impl SystemKinematics {
    /// Derives the kinematics of every joint and body.
    ///
    /// # Errors
    /// Joint errors ([`MultibodyError::NotSimple`], [`MultibodyError::SingularJoint`]).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::{Body, Joint, MultibodySystem, SystemKinematics};
    /// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let b = Body::rigid(1).mass(Expr::symbol("m")).outboard(9, [Expr::symbol("l"), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(j).body(b).chain(&[(1, 1)]).build().unwrap();
    /// let kin = SystemKinematics::new(&sys).unwrap();
    /// let tip = kin.node_position(&sys, 9).unwrap();
    /// assert_eq!(tip[1], Expr::symbol("l") * Expr::symbol("a").sin());
    /// ```
    pub fn new(sys: &MultibodySystem) -> Result<SystemKinematics, MultibodyError> {
        let (q, p) = (sys.q(), sys.p());
        let np = p.len();
        let mut joints = BTreeMap::new();
        let (mut joint_offset, mut body_offset) = (BTreeMap::new(), BTreeMap::new());
        let mut v_blocks = Vec::new();
        let mut at = 0;
        for b in &sys.order {
            let (j, _) = sys.parent[b];
            let jk = joint_kinematics(&sys.joints[&j])?;
            joint_offset.insert(j, at);
            at += sys.joints[&j].dof();
            v_blocks.extend(jk.v.iter().cloned());
            joints.insert(j, jk);
            body_offset.insert(*b, at);
            let n = sys.bodies[b].deformation_dof();
            if n > 0 {
                v_blocks.push(Matrix::identity(n));
            }
            at += n;
        }
        let mut kin = SystemKinematics {
            q,
            p,
            joints,
            frames: BTreeMap::new(),
            jac: OnceLock::new(),
            joint_offset,
            body_offset,
            v_blocks,
            links: BTreeMap::new(),
            order: Vec::new(),
        };
        for b in &sys.order {
            let (j, parent) = sys.parent[b];
            let jk = &kin.joints[&j];
            let (g_parent, place) = if parent == 0 {
                let place = sys.base_outboard.iter().find(|o| o.number == j);
                let l = place.map_or_else(|| Ok(Transform::identity()), |o| placement(o, &[Expr::one()]))?;
                (Transform::identity(), (l, Matrix::zeros(6, np)))
            } else {
                let pb = &sys.bodies[&parent];
                let o =
                    pb.find_outboard(j).ok_or(MultibodyError::JointNotOnBody { joint: j, body: parent })?;
                (kin.frames[&parent].clone(), kin.placement_with_rate(pb, o, np)?)
            };
            let (l, l_rate) = place;
            let lx = l.compose(&jk.x).map_entries(simplify_small);
            // Intermediate frames and twists stay in shared recursive form: normalizing them
            // would expand products of rotations (see `simplify_small`).
            let frame = g_parent.compose(&lx).map_entries(simplify_small);
            // Relative twist: L's own rate through X, then the joint's H(q) p. Only the joint's
            // columns and a flexible parent's deformation rates can be nonzero.
            let off = kin.joint_offset[&j];
            let mut columns: Vec<usize> = (off..off + jk.h.cols()).collect();
            if parent != 0 {
                let n = sys.bodies[&parent].deformation_dof();
                let at = kin.body_offset[&parent];
                columns.extend(at..at + n);
            }
            columns.sort_unstable();
            columns.dedup();
            let local: Vec<(usize, [Expr; 6])> = columns
                .into_iter()
                .filter_map(|c| {
                    let rate: [Expr; 6] = std::array::from_fn(|r| l_rate[(r, c)]);
                    let mut e = if rate.iter().all(|x| x.is_zero()) { rate } else { jk.x.ad_inv(&rate) };
                    if (off..off + jk.h.cols()).contains(&c) {
                        for (r, x) in e.iter_mut().enumerate() {
                            *x = *x + jk.h[(r, c - off)];
                        }
                    }
                    let e = e.map(simplify_small);
                    e.iter().any(|x| !x.is_zero()).then_some((c, e))
                })
                .collect();
            kin.frames.insert(*b, frame);
            kin.links.insert(*b, Link { parent, g: lx, local });
        }
        kin.order.clone_from(&sys.order);
        Ok(kin)
    }

    /// The 6×n Jacobian of every body's twist (body frame, at its origin) in p: the parent's
    /// columns carried down by the link, plus the link's own. Formed on first use: the
    /// equations of motion do not need them (they are O(n·d) entries along a chain).
    pub(crate) fn jacobians(&self) -> &BTreeMap<u32, Matrix> {
        self.jac.get_or_init(|| {
            let np = self.p.len();
            let mut out: BTreeMap<u32, Matrix> = BTreeMap::new();
            for b in &self.order {
                let link = &self.links[b];
                let mut jac = match out.get(&link.parent) {
                    Some(parent) => link.g.ad_inv_mat(parent).map(simplify_small),
                    None => Matrix::zeros(6, np),
                };
                for (c, e) in &link.local {
                    for (r, x) in e.iter().enumerate() {
                        jac[(r, *c)] = jac[(r, *c)] + *x;
                    }
                }
                out.insert(*b, jac);
            }
            out
        })
    }

    /// The frame of outboard entry `o` of body `b` in the body frame, and the Jacobian of its
    /// own motion relative to the body (from deformation rates), in its frame.
    fn placement_with_rate(
        &self,
        b: &Body,
        o: &Outboard,
        np: usize,
    ) -> Result<(Transform, Matrix), MultibodyError> {
        let arg = b.affine_arg();
        let l = placement(o, &arg)?;
        let mut rate = Matrix::zeros(6, np);
        let n = b.deformation_dof();
        if n > 0 {
            let off = self.body_offset[&b.number];
            let rt = mat3_transpose(&l.r);
            let r0 = o.orientation.unwrap_or_else(mat3_identity);
            for i in 0..n {
                let th: Vec3 = [o.rot[(0, 1 + i)], o.rot[(1, 1 + i)], o.rot[(2, 1 + i)]];
                let dl: Vec3 = [o.loc[(0, 1 + i)], o.loc[(1, 1 + i)], o.loc[(2, 1 + i)]];
                let w = mat3_vec(&rt, &mat3_vec(&r0, &th));
                let v = mat3_vec(&rt, &dl);
                for k in 0..3 {
                    rate[(k, off + i)] = w[k];
                    rate[(3 + k, off + i)] = v[k];
                }
            }
        }
        Ok((l, rate))
    }

    /// Coordinates q.
    pub fn q(&self) -> &[Expr] {
        &self.q
    }

    /// Quasi-velocities p.
    pub fn p(&self) -> &[Expr] {
        &self.p
    }

    /// The kinematics of joint `number` (if it is in the tree).
    pub fn joint(&self, number: u32) -> Option<&JointKinematics> {
        self.joints.get(&number)
    }

    /// V(q) of the whole system (block diagonal, q' = V p).
    pub fn v(&self) -> Matrix {
        self.v_mat()
    }

    pub(crate) fn v_mat(&self) -> Matrix {
        Matrix::block_diagonal(&self.v_blocks)
    }

    /// The V blocks, one per simple joint and one identity per flexible body.
    pub fn v_blocks(&self) -> Vec<Matrix> {
        self.v_blocks.clone()
    }

    /// Configuration of body `body` in the base frame, 4×4.
    pub fn body_configuration(&self, body: u32) -> Option<Matrix> {
        self.frames.get(&body).map(|g| g.simplified().homogeneous())
    }

    /// The 6×n Jacobian of body `body`'s twist (body frame, at the body origin) in p.
    pub fn body_jacobian(&self, body: u32) -> Option<Matrix> {
        self.jacobians().get(&body).map(|j| j.map(simplify))
    }

    /// Position in the base frame of the point `point` (body coordinates) of `body`.
    pub fn point_position(&self, body: u32, point: [Expr; 3]) -> Option<[Expr; 3]> {
        self.frames.get(&body).map(|g| g.apply(&point).map(simplify))
    }

    /// Velocity in the base frame of the point `point` (body coordinates) of `body`.
    pub fn point_velocity(&self, body: u32, point: [Expr; 3]) -> Option<[Expr; 3]> {
        let g = self.frames.get(&body)?;
        let tw = self.jacobians()[&body].mul_vec(&self.p).ok()?;
        let (w, v) = ([tw[0], tw[1], tw[2]], [tw[3], tw[4], tw[5]]);
        Some(mat3_vec(&g.r, &add3(&v, &cross(&w, &point))).map(simplify))
    }

    /// The 3×n Jacobian in p of the base-frame velocity of the point `point` (body
    /// coordinates) of `body`: velocity = J p.
    pub fn point_jacobian(&self, body: u32, point: [Expr; 3]) -> Option<Matrix> {
        let g = self.frames.get(&body)?;
        let jac = &self.jacobians()[&body];
        let cols: Vec<[Expr; 3]> = (0..jac.cols())
            .map(|c| {
                let (w, v) =
                    ([jac[(0, c)], jac[(1, c)], jac[(2, c)]], [jac[(3, c)], jac[(4, c)], jac[(5, c)]]);
                mat3_vec(&g.r, &add3(&v, &cross(&w, &point))).map(simplify)
            })
            .collect();
        Some(Matrix::from_fn(3, jac.cols(), |r, c| cols[c][r]))
    }

    /// The frame of terminal node (or outboard joint) `node` in the base frame and the 6×n
    /// Jacobian of its twist (node frame) in p.
    pub(crate) fn node_frame(
        &self,
        sys: &MultibodySystem,
        node: u32,
    ) -> Result<(Transform, Matrix), MultibodyError> {
        let (body, o) = sys.find_node(node)?;
        let np = self.p.len();
        let Some(b) = body else {
            return Ok((placement(o, &[Expr::one()])?, Matrix::zeros(6, np)));
        };
        let bd = &sys.bodies[&b];
        let (l, rate) = self.placement_with_rate(bd, o, np)?;
        let g = self.frames[&b].compose(&l).simplified();
        let jac = l.ad_inv_mat(&self.jacobians()[&b]).add(&rate)?.map(simplify);
        Ok((g, jac))
    }

    /// Position of node `node` in the base frame (end effectors, contact points).
    ///
    /// # Errors
    /// [`MultibodyError::UnknownNode`].
    pub fn node_position(&self, sys: &MultibodySystem, node: u32) -> Result<[Expr; 3], MultibodyError> {
        Ok(self.node_frame(sys, node)?.0.d)
    }

    /// Configuration of node `node` in the base frame, 4×4.
    ///
    /// # Errors
    /// [`MultibodyError::UnknownNode`].
    pub fn node_configuration(&self, sys: &MultibodySystem, node: u32) -> Result<Matrix, MultibodyError> {
        Ok(self.node_frame(sys, node)?.0.homogeneous())
    }

    /// The 6×n Jacobian of node `node`'s twist (in the node frame) in p.
    ///
    /// # Errors
    /// [`MultibodyError::UnknownNode`].
    pub fn node_jacobian(&self, sys: &MultibodySystem, node: u32) -> Result<Matrix, MultibodyError> {
        Ok(self.node_frame(sys, node)?.1)
    }

    /// The twist `(ω; v)` of node `node` in its own frame, as expressions in q and p.
    ///
    /// # Errors
    /// [`MultibodyError::UnknownNode`].
    pub fn node_twist(&self, sys: &MultibodySystem, node: u32) -> Result<Vec<Expr>, MultibodyError> {
        Ok(self.node_frame(sys, node)?.1.mul_vec(&self.p)?.into_iter().map(simplify).collect())
    }
}

/// `L(x) = (R₀ (I + θ̂(x)), d(x))` for an outboard entry, at the affine argument `[1; x]`.
pub(crate) fn placement(o: &Outboard, arg: &[Expr]) -> Result<Transform, MultibodyError> {
    let d = o.loc.mul_vec(arg)?;
    let th = o.rot.mul_vec(arg)?;
    let small = mat3_add(&mat3_identity(), &skew(&[th[0], th[1], th[2]]));
    let r = match &o.orientation {
        Some(r0) => mat3_mul(r0, &small),
        None => small,
    };
    Ok(Transform { r, d: [d[0], d[1], d[2]] })
}
