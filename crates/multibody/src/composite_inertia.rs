//! The inertia matrix by composite bodies (Featherstone's CRBA, in body frames).
//!
//! With every body twist written as `J_b p = Σ_{a ≤ b} Ad_{a→b} E_a p` over the links `a` from
//! the base down to `b` (`E_a` the columns a link adds), `Σ_b J_bᵀ M_b J_b` regroups into
//! `E_aᵀ Iᶜ_a Ad_{a'→a} E_{a'}` for `a'` at or above `a`, where `Iᶜ_a` is the inertia of the
//! subtree below `a` seen at `a`'s frame. Each such entry is one wrench carried up the tree,
//! so M costs O(n²) small steps instead of O(n³) products of long Jacobians. Flexible bodies
//! add their deformation blocks `M_xx` and the couplings `M_Vx` carried up the same way.

use std::collections::BTreeMap;

use poincare_cas::{Expr, Matrix};
use rustc_hash::FxHashMap;

use crate::body::BodyKind;
use crate::error::MultibodyError;
use crate::se3::dot6;
use crate::simplify::{simplify, simplify_small};
use crate::system::MultibodySystem;
use crate::system_kinematics::SystemKinematics;

/// Sums collected per entry, added once at the end (repeated `+` would intern every partial sum).
/// Only the entries that get terms are stored: M of a tree is sparse (an entry is nonzero only
/// for two joints of which one is at or above the other).
struct Accumulator {
    n: usize,
    terms: FxHashMap<(usize, usize), Vec<Expr>>,
}

impl Accumulator {
    fn new(n: usize) -> Accumulator {
        Accumulator { n, terms: FxHashMap::default() }
    }

    fn add(&mut self, i: usize, j: usize, e: Expr) {
        if !e.is_zero() {
            self.terms.entry((i, j)).or_default().push(e);
        }
    }

    /// Adds `e` at (i, j) and at (j, i).
    fn add_sym(&mut self, i: usize, j: usize, e: Expr) {
        self.add(i, j, e);
        self.add(j, i, e);
    }

    fn finish(self) -> Matrix {
        let mut m = Matrix::zeros(self.n, self.n);
        for ((i, j), t) in self.terms {
            m[(i, j)] = Expr::add_all(t);
        }
        m
    }
}

/// The 6×6 inertia of body `b` over its frame twist (ω; v) at the frame origin.
fn frame_inertia(sys: &MultibodySystem, b: u32) -> Result<Matrix, MultibodyError> {
    let body = &sys.bodies[&b];
    match &body.kind {
        BodyKind::Rigid { com, inertia } => {
            // u_com = T (ω; v) with v_com = v + ω × c = v − ĉ ω.
            let c = com;
            let t = Matrix::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
                (true, true) | (false, false) if i % 3 == j % 3 => Expr::one(),
                (false, true) => -poincare_cas::fixed::skew(c)[i - 3][j],
                _ => Expr::zero(),
            });
            let m = body.mass;
            let mc = Matrix::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
                (true, true) => inertia[i][j],
                (false, false) if i == j => m,
                _ => Expr::zero(),
            });
            Ok(t.transpose().mul(&mc)?.mul(&t)?.map(simplify))
        }
        BodyKind::Flexible { m, .. } => Ok(Matrix::from_fn(6, 6, |i, j| m[(i, j)])),
    }
}

/// `Ad_{g⁻¹}ᵀ I Ad_{g⁻¹}`: a child's inertia seen from its parent's frame.
fn to_parent(g: &crate::se3::Transform, inertia: &Matrix) -> Matrix {
    let mut out = Matrix::zeros(6, 6);
    for k in 0..6 {
        let unit: [Expr; 6] = std::array::from_fn(|i| if i == k { Expr::one() } else { Expr::zero() });
        let col = g.ad_inv(&unit);
        let wrench: [Expr; 6] =
            std::array::from_fn(|i| Expr::add_all((0..6).map(|j| inertia[(i, j)] * col[j])));
        for (i, e) in g.wrench_to_parent(&wrench).into_iter().enumerate() {
            out[(i, k)] = simplify_small(e);
        }
    }
    out
}

/// Carries wrench `f` from body `from` up to the base, adding `eᵀ f` at (col, i) and (i, col)
/// for every local column (i, e) of each strict ancestor.
fn carry_up(kin: &SystemKinematics, acc: &mut Accumulator, from: u32, col: usize, mut f: [Expr; 6]) {
    let mut cur = from;
    loop {
        let link = &kin.links[&cur];
        if link.parent == 0 {
            return;
        }
        f = link.g.wrench_to_parent(&f).map(simplify_small);
        cur = link.parent;
        for (i, e) in &kin.links[&cur].local {
            acc.add_sym(*i, col, dot6(e, &f));
        }
    }
}

/// M(q) of the whole tree.
pub(crate) fn mass_matrix(sys: &MultibodySystem, kin: &SystemKinematics) -> Result<Matrix, MultibodyError> {
    let np = kin.p.len();
    let mut composite: BTreeMap<u32, Matrix> =
        sys.order.iter().map(|b| Ok((*b, frame_inertia(sys, *b)?))).collect::<Result<_, MultibodyError>>()?;
    for b in sys.order.iter().rev() {
        let link = &kin.links[b];
        if link.parent != 0 {
            let seen = to_parent(&link.g, &composite[b]);
            let p = composite.get_mut(&link.parent).expect("parent precedes child in the body order");
            *p = p.add(&seen)?;
        }
    }
    let mut acc = Accumulator::new(np);
    for b in &sys.order {
        let link = &kin.links[b];
        let ic = &composite[b];
        for (i, e) in &link.local {
            let f: [Expr; 6] =
                std::array::from_fn(|r| Expr::add_all((0..6).map(|k| ic[(r, k)] * e[k]))).map(simplify_small);
            for (i2, e2) in &link.local {
                acc.add(*i2, *i, dot6(e2, &f));
            }
            carry_up(kin, &mut acc, *b, *i, f);
        }
        let (j, _) = sys.parent[b];
        let off = kin.joint_offset[&j];
        for (k, a) in sys.joints[&j].armature.iter().enumerate() {
            acc.add(off + k, off + k, *a);
        }
        if let BodyKind::Flexible { m, x, .. } = &sys.bodies[b].kind {
            let off = kin.body_offset[b];
            for k in 0..x.len() {
                let w: [Expr; 6] = std::array::from_fn(|r| m[(r, 6 + k)]);
                for (i, e) in &link.local {
                    acc.add_sym(*i, off + k, dot6(e, &w));
                }
                carry_up(kin, &mut acc, *b, off + k, w);
                for l in 0..x.len() {
                    acc.add(off + k, off + l, m[(6 + k, 6 + l)]);
                }
            }
        }
    }
    Ok(acc.finish())
}
