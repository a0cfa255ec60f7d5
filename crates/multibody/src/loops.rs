//! Loop closures: a constraint between two frames of the tree, each fixed on a body (or on
//! the base), that closes a kinematic loop (a four-bar's coupler meeting its rocker, a
//! parallel arm's two branches meeting at the end effector, a rod's ball joint).
//!
//! With frame `a` (rotation `Rₐ`, origin `oₐ`) and frame `b` in the base frame and
//! `Rₐᵦ = Rₐᵀ R_b`, every row is expressed along frame `a`'s axes:
//!
//! | kind | rows | position residual φ | velocity rows (`A p`) |
//! |---|---|---|---|
//! | `point` | 3 | `Rₐᵀ (o_b − oₐ)` | `Rₐᵀ (v_b − vₐ)` (the origins' velocities) |
//! | `planar` | 2 | the x, y rows of `point` | the x, y rows of `point` |
//! | `revolute` | 5 | `point`, then `(−Rₐᵦ[1,2], Rₐᵦ[0,2])` (b's z axis along a's) | `point`, then the x, y rows of `Rₐᵀ (ω_b − ωₐ)` |
//! | `weld` | 6 | `point`, then `vee(Rₐᵦ − Rₐᵦᵀ)/2` | `point`, then `Rₐᵀ (ω_b − ωₐ)` |
//!
//! `planar` closes a planar mechanism whose motion is in frame `a`'s x-y plane: its third
//! `point` row vanishes identically there (it would make the constraints dependent), so it
//! is left out. On the closed configuration (φ = 0) the velocity rows are the time derivative
//! of φ, so the flow keeps φ = 0; their multipliers are the force (and torque) on body `b`
//! at frame `b`'s origin, along frame `a`'s axes (the opposite acts on body `a`).

use std::collections::BTreeMap;

use poincare_cas::fixed::{Mat3, Vec3, add3, cross, mat3_identity, mat3_mul, mat3_transpose, mat3_vec};
use poincare_cas::{Expr, Matrix};

use crate::body::BodyKind;
use crate::body_motion::BodyMotion;
use crate::data_checks::not_a_rotation;
use crate::error::MultibodyError;
use crate::se3::Transform;
use crate::simplify::simplify_small;
use crate::system::MultibodySystem;
use crate::system_kinematics::SystemKinematics;

/// What a loop closure holds together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopKind {
    /// The two origins coincide (3 rows): a spherical (ball) joint closing the loop.
    Point,
    /// The two origins coincide in frame `a`'s x-y plane (2 rows): a revolute joint closing a
    /// planar mechanism that moves in that plane.
    Planar,
    /// The origins coincide and the z axes are aligned (5 rows): a revolute joint closing a
    /// spatial loop.
    Revolute,
    /// The two frames coincide (6 rows).
    Weld,
}

impl LoopKind {
    /// Every kind, in the order the docs list them.
    pub const ALL: [LoopKind; 4] = [LoopKind::Point, LoopKind::Planar, LoopKind::Revolute, LoopKind::Weld];

    /// The name a model file uses.
    pub fn name(self) -> &'static str {
        match self {
            LoopKind::Point => "point",
            LoopKind::Planar => "planar",
            LoopKind::Revolute => "revolute",
            LoopKind::Weld => "weld",
        }
    }

    /// The kind of a name, `None` for an unknown one.
    ///
    /// # Example
    /// ```
    /// # use poincare_multibody::LoopKind;
    /// assert_eq!(LoopKind::from_name("weld"), Some(LoopKind::Weld));
    /// assert_eq!(LoopKind::from_name("ball"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<LoopKind> {
        LoopKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The number of constraint rows.
    pub fn rows(self) -> usize {
        match self {
            LoopKind::Point => 3,
            LoopKind::Planar => 2,
            LoopKind::Revolute => 5,
            LoopKind::Weld => 6,
        }
    }

    /// The suffixes of the rows' names.
    fn row_suffixes(self) -> &'static [&'static str] {
        match self {
            LoopKind::Point => &["x", "y", "z"],
            LoopKind::Planar => &["x", "y"],
            LoopKind::Revolute => &["x", "y", "z", "rx", "ry"],
            LoopKind::Weld => &["x", "y", "z", "rx", "ry", "rz"],
        }
    }
}

/// One side of a loop closure: a frame fixed on a body (body 0 is the base).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopEnd {
    /// The body carrying the frame (0 for the base).
    pub body: u32,
    /// The frame's origin in the body frame.
    pub location: [Expr; 3],
    /// The frame's axes as columns, in the body frame (`None`: the body's axes).
    pub orientation: Option<Mat3>,
}

impl LoopEnd {
    /// A frame at `location` on `body`, with the body's axes.
    pub fn at(body: u32, location: [Expr; 3]) -> LoopEnd {
        LoopEnd { body, location, orientation: None }
    }

    fn placement(&self) -> Transform {
        Transform { r: self.orientation.unwrap_or_else(mat3_identity), d: self.location }
    }
}

/// A loop closure between frame `a` and frame `b` (see the module docs for its rows).
#[derive(Clone, Debug, PartialEq)]
pub struct Loop {
    /// The loop's name: rows are named `<name>_x`, `<name>_y`, … (and their multipliers
    /// `lambda_<name>_x`, …).
    pub name: String,
    /// What the closure holds together.
    pub kind: LoopKind,
    /// The frame the rows are expressed in.
    pub a: LoopEnd,
    /// The other frame.
    pub b: LoopEnd,
}

impl Loop {
    /// A closure of `kind` between `a` and `b`.
    ///
    /// # Example
    /// ```
    /// use poincare_cas::Expr;
    /// use poincare_multibody::{Loop, LoopEnd, LoopKind};
    ///
    /// // The tip of body 3 (at x = l3 in its frame) pinned to the ground at (d, 0, 0).
    /// let [l3, d] = ["l3", "d"].map(Expr::symbol);
    /// let closure = Loop::new(
    ///     "rocker",
    ///     LoopKind::Planar,
    ///     LoopEnd::at(0, [d, 0.into(), 0.into()]),
    ///     LoopEnd::at(3, [l3, 0.into(), 0.into()]),
    /// );
    /// assert_eq!(closure.row_names(), ["rocker_x", "rocker_y"]);
    /// ```
    pub fn new(name: &str, kind: LoopKind, a: LoopEnd, b: LoopEnd) -> Loop {
        Loop { name: name.to_string(), kind, a, b }
    }

    /// The names of the loop's rows.
    pub fn row_names(&self) -> Vec<String> {
        self.kind.row_suffixes().iter().map(|s| format!("{}_{s}", self.name)).collect()
    }
}

/// The rows of one loop: position residuals, the velocity rows `A` over p, and `Ȧ p`.
pub(crate) struct LoopRows {
    pub names: Vec<String>,
    pub phi: Vec<Expr>,
    pub a: Matrix,
    pub a_dot_p: Vec<Expr>,
}

/// Frame, and the 6×n Jacobian of its twist (in its own axes) over p, of one loop end.
fn end_frame(kin: &SystemKinematics, end: &LoopEnd) -> (Transform, Matrix) {
    let place = end.placement();
    let np = kin.p.len();
    if end.body == 0 {
        return (place, Matrix::zeros(6, np));
    }
    let frame = kin.frames[&end.body].compose(&place).map_entries(simplify_small);
    let jac = place.ad_inv_mat(&kin.jacobians()[&end.body]).map(simplify_small);
    (frame, jac)
}

/// Checks a loop against the system: its bodies exist and are rigid, and its two ends are on
/// different bodies.
pub(crate) fn check_loop(sys: &MultibodySystem, l: &Loop) -> Result<(), MultibodyError> {
    let bad = |detail: String| MultibodyError::Loop { name: l.name.clone(), detail };
    if l.name.is_empty() || !l.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(bad(
            "a loop's name is letters, digits and `_` (it names the multipliers' columns)".into()
        ));
    }
    for (side, end) in [("a", &l.a), ("b", &l.b)] {
        if let Some(why) = end.orientation.as_ref().and_then(not_a_rotation) {
            return Err(bad(format!("end {side}: the orientation is not a rotation: {why}")));
        }
        if end.body == 0 {
            continue;
        }
        match sys.bodies.get(&end.body) {
            None => return Err(bad(format!("end {side}: body {} does not exist", end.body))),
            Some(b) if matches!(b.kind, BodyKind::Flexible { .. }) => {
                return Err(bad(format!(
                    "end {side}: body {} is flexible; loops close between rigid bodies",
                    end.body
                )));
            }
            Some(_) => {}
        }
    }
    if l.a.body == l.b.body {
        return Err(bad(format!("both ends are on body {}", l.a.body)));
    }
    Ok(())
}

/// The twist of a loop end's frame and its rate at `p' = 0`, both in the frame's own axes
/// (zero on the base): the body's from the recursive forward pass, moved to the frame.
fn end_motion(motions: &BTreeMap<u32, BodyMotion>, end: &LoopEnd) -> ([Expr; 6], [Expr; 6]) {
    match motions.get(&end.body) {
        Some(m) => {
            let place = end.placement();
            (place.ad_inv(&m.twist).map(simplify_small), place.ad_inv(&m.bias).map(simplify_small))
        }
        None => ([Expr::zero(); 6], [Expr::zero(); 6]),
    }
}

/// The rows of loop `l` (see the module docs), `Ȧ p` from the bodies' bias accelerations
/// `motions` (the derivative of the rows' velocity at p' = 0, so that no row of `A` is
/// differentiated symbolically: with ρ = Rₐᵦ v_b − vₐ and σ = Rₐᵦ ω_b − ωₐ, the frames'
/// velocities in their own axes, `ρ' = Rₐᵦ (ω_b × v_b + a_b) − ωₐ × Rₐᵦ v_b − aₐ` and
/// `σ' = Rₐᵦ α_b − ωₐ × Rₐᵦ ω_b − αₐ`).
pub(crate) fn loop_rows(kin: &SystemKinematics, motions: &BTreeMap<u32, BodyMotion>, l: &Loop) -> LoopRows {
    let (fa, ja) = end_frame(kin, &l.a);
    let (fb, jb) = end_frame(kin, &l.b);
    let rat = mat3_transpose(&fa.r);
    let rab = mat3_mul(&rat, &fb.r).map(|row| row.map(simplify_small));
    let diff: Vec3 = std::array::from_fn(|i| fb.d[i] - fa.d[i]);
    let pos = mat3_vec(&rat, &diff).map(simplify_small);
    let np = kin.p.len();
    // Column c of the relative twist rows: R_ab (ω_b, v_b)_c − (ω_a, v_a)_c.
    let rel = |offset: usize| -> [Vec<Expr>; 3] {
        std::array::from_fn(|i| {
            (0..np)
                .map(|c| {
                    let wb: Vec3 = std::array::from_fn(|r| jb[(offset + r, c)]);
                    simplify_small(mat3_vec(&rab, &wb)[i] - ja[(offset + i, c)])
                })
                .collect()
        })
    };
    let lin = rel(3);
    let (mut phi, mut rows) = (Vec::new(), Vec::new());
    let planar = l.kind == LoopKind::Planar;
    for i in 0..if planar { 2 } else { 3 } {
        phi.push(pos[i]);
        rows.push(lin[i].clone());
    }
    match l.kind {
        LoopKind::Point | LoopKind::Planar => {}
        LoopKind::Revolute => {
            let ang = rel(0);
            phi.push(-rab[1][2]);
            phi.push(rab[0][2]);
            rows.push(ang[0].clone());
            rows.push(ang[1].clone());
        }
        LoopKind::Weld => {
            let ang = rel(0);
            phi.push((rab[2][1] - rab[1][2]) / 2);
            phi.push((rab[0][2] - rab[2][0]) / 2);
            phi.push((rab[1][0] - rab[0][1]) / 2);
            rows.extend(ang);
        }
    }
    let a = Matrix::from_fn(rows.len(), np, |r, c| rows[r][c]);
    let (ua, ca) = end_motion(motions, &l.a);
    let (ub, cb) = end_motion(motions, &l.b);
    let v3 = |t: &[Expr; 6], o: usize| -> Vec3 { [t[o], t[o + 1], t[o + 2]] };
    let (wa, alpha_a, acc_a) = (v3(&ua, 0), v3(&ca, 0), v3(&ca, 3));
    let (wb, vb, alpha_b, acc_b) = (v3(&ub, 0), v3(&ub, 3), v3(&cb, 0), v3(&cb, 3));
    let rv = |x: &Vec3| mat3_vec(&rab, x);
    let minus = |x: Vec3, y: Vec3| -> Vec3 { std::array::from_fn(|i| x[i] - y[i]) };
    let rho_dot = minus(minus(rv(&add3(&cross(&wb, &vb), &acc_b)), cross(&wa, &rv(&vb))), acc_a);
    let sigma_dot = minus(minus(rv(&alpha_b), cross(&wa, &rv(&wb))), alpha_a);
    let mut a_dot_p: Vec<Expr> = rho_dot[..if planar { 2 } else { 3 }].to_vec();
    match l.kind {
        LoopKind::Point | LoopKind::Planar => {}
        LoopKind::Revolute => a_dot_p.extend_from_slice(&sigma_dot[..2]),
        LoopKind::Weld => a_dot_p.extend_from_slice(&sigma_dot),
    }
    LoopRows { names: l.row_names(), phi, a, a_dot_p: a_dot_p.into_iter().map(simplify_small).collect() }
}
