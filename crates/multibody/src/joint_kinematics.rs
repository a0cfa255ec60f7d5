//! The paper's `Joints`: for every joint its configuration X(q), joint map H(q) and velocity
//! transformation V(q) with q' = V(q) p.
//!
//! Convention (reproduces the paper): a simple joint with constant H moves by its translation
//! columns first (in the inboard frame), then by its rotation (or screw) columns in column
//! order, X(q) = T(q_trans)·exp(ξ̂₁q₁)·exp(ξ̂₂q₂)…; its body twist is X⁻¹Ẋ = J(q) q', and
//! V = W⁻¹ with W = H⁺J. A compound joint X = X₁X₂…X_k has
//! H(q) = [Ad_{(X₂…X_k)⁻¹}H₁, …, H_k] and V = blockdiag(Vⱼ).

use poincare_cas::fixed::vec3_zero;
use poincare_cas::{Expr, Matrix};

use crate::error::MultibodyError;
use crate::joint::{Joint, generic_rank};
use crate::se3::{Transform, is_translation, twist_columns, twist_exp};
use crate::simplify::simplify;

/// The kinematics of one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct JointKinematics {
    pub(crate) x: Transform,
    pub(crate) h: Matrix,
    pub(crate) v: Vec<Matrix>,
}

impl JointKinematics {
    /// X(q), the 4×4 homogeneous configuration of the outboard frame in the inboard frame.
    pub fn x(&self) -> Matrix {
        self.x.homogeneous()
    }

    /// H(q), 6 × n: the outboard frame's body twist is H(q) p.
    pub fn h(&self) -> Matrix {
        self.h.clone()
    }

    /// V(q) of each simple joint (the paper's list form).
    pub fn v_blocks(&self) -> Vec<Matrix> {
        self.v.clone()
    }

    /// V(q) of the joint, block diagonal.
    pub fn v(&self) -> Matrix {
        Matrix::block_diagonal(&self.v)
    }
}

/// The kinematics of every joint of a list, in order (the paper's `{V, X, H} = Joints[JointLst]`).
///
/// # Errors
/// As [`joint_kinematics`].
pub fn joints(list: &[Joint]) -> Result<Vec<JointKinematics>, MultibodyError> {
    list.iter().map(joint_kinematics).collect()
}

/// X(q), H(q), V(q) of one joint.
///
/// # Errors
/// [`MultibodyError::NotSimple`] when a simple joint's twist leaves the span of its H, and
/// [`MultibodyError::SingularJoint`] when W = H⁺J is singular.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_multibody::{Joint, joint_kinematics};
/// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let k = joint_kinematics(&j).unwrap();
/// assert_eq!(k.x()[(0, 0)], Expr::symbol("a").cos());
/// ```
pub fn joint_kinematics(joint: &Joint) -> Result<JointKinematics, MultibodyError> {
    let offs = joint.offsets();
    let mut xs = Vec::new();
    let mut vs = Vec::new();
    let mut blocks = Vec::new();
    for (k, w) in offs.windows(2).enumerate() {
        let b = joint.h.columns(w[0], w[1] - w[0])?;
        let (x, v) = simple_joint(joint.number, k + 1, &b, &joint.q[w[0]..w[1]])?;
        xs.push(x);
        vs.push(v);
        blocks.push(b);
    }
    // H(q): block j seen from the outboard frame, through the joints after it.
    let mut h = Matrix::zeros(6, 0);
    for (j, b) in blocks.iter().enumerate() {
        let after = xs[j + 1..].iter().fold(Transform::identity(), |acc, x| acc.compose(x));
        let seen = if j + 1 == xs.len() { b.clone() } else { after.simplified().ad_inv_mat(b).map(simplify) };
        h = h.hstack(&seen)?;
    }
    let x = xs.iter().fold(Transform::identity(), |acc, x| acc.compose(x)).simplified();
    Ok(JointKinematics { x, h, v: vs })
}

/// X(q) and V(q) of one simple joint with constant map `b`.
fn simple_joint(
    joint: u32,
    simple: usize,
    b: &Matrix,
    q: &[Expr],
) -> Result<(Transform, Matrix), MultibodyError> {
    let r = b.cols();
    let cols = twist_columns(b);
    let rot_idx: Vec<usize> = (0..r).filter(|&j| !is_translation(&cols[j])).collect();
    // Translations first, in the inboard frame.
    let mut d = vec3_zero();
    for j in (0..r).filter(|j| !rot_idx.contains(j)) {
        for (i, di) in d.iter_mut().enumerate() {
            *di = *di + cols[j][3 + i] * q[j];
        }
    }
    let exps: Vec<Transform> = rot_idx.iter().map(|&j| twist_exp(&cols[j], q[j]).simplified()).collect();
    let tail =
        |from: usize| exps[from..].iter().fold(Transform::identity(), |acc, e| acc.compose(e)).simplified();
    let erot = tail(0);
    let x = Transform::translation(d).compose(&erot).simplified();
    // J(q): body twist columns.
    let mut jac = Matrix::zeros(6, r);
    for (j, col) in cols.iter().enumerate() {
        let c: [Expr; 6] = match rot_idx.iter().position(|&k| k == j) {
            Some(pos) => tail(pos + 1).ad_inv(col),
            None => erot.ad_inv(col),
        };
        for (i, e) in c.iter().enumerate() {
            jac[(i, j)] = simplify(*e);
        }
    }
    if generic_rank(&b.hstack(&jac)?) > r {
        return Err(MultibodyError::NotSimple { joint, simple });
    }
    let w = solve_in_span(b, &jac).ok_or(MultibodyError::SingularJoint { joint })?;
    let v = w.inverse_by_blocks(simplify).map_err(|_| MultibodyError::SingularJoint { joint })?;
    Ok((x, v))
}

/// W with b W = jac, for jac in the column span of b: columns equal to a column of b map to
/// unit vectors; the rest are solved through r rows of b chosen to be as numeric as possible.
fn solve_in_span(b: &Matrix, jac: &Matrix) -> Option<Matrix> {
    let r = b.cols();
    let mut w = Matrix::zeros(r, r);
    let mut sub_inv: Option<(Vec<usize>, Matrix)> = None;
    for j in 0..r {
        let c = jac.col_vec(j)?;
        if let Some(k) = (0..r).find(|&k| b.col_vec(k).as_ref() == Some(&c)) {
            w[(k, j)] = Expr::one();
            continue;
        }
        if sub_inv.is_none() {
            let rows = best_rows(b)?;
            let sub = Matrix::from_fn(r, r, |i, k| b[(rows[i], k)]);
            sub_inv = Some((rows, sub.inverse_by_blocks(simplify).ok()?));
        }
        let (rows, inv) = sub_inv.as_ref()?;
        let rhs: Vec<Expr> = rows.iter().map(|&i| c[i]).collect();
        for (i, e) in inv.mul_vec(&rhs).ok()?.into_iter().enumerate() {
            w[(i, j)] = simplify(e);
        }
    }
    Some(w)
}

/// The r rows of b with the fewest symbolic entries whose submatrix is nonsingular.
fn best_rows(b: &Matrix) -> Option<Vec<usize>> {
    let r = b.cols();
    let mut best: Option<(usize, Vec<usize>)> = None;
    for mask in 0u32..64 {
        if mask.count_ones() as usize != r {
            continue;
        }
        let rows: Vec<usize> = (0..6).filter(|i| mask & (1 << i) != 0).collect();
        let sub = Matrix::from_fn(r, r, |i, k| b[(rows[i], k)]);
        if generic_rank(&sub) < r {
            continue;
        }
        let score = sub.as_slice().iter().filter(|e| !e.is_number()).count();
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            best = Some((score, rows));
        }
    }
    best.map(|(_, rows)| rows)
}
