//! Checks of a system's numeric data that the builders cannot make one piece at a time: no
//! NaN or infinite number in body data or placements, placement orientations that are
//! rotations, Pfaffian rows as wide as the quasi-velocities. Each error names the body (0 for
//! the base) or the constraint.

use poincare_cas::{Expr, Node, Number};

use crate::body::{BodyKind, Outboard};
use crate::error::MultibodyError;
use crate::system::{Constraint, MultibodySystem};

/// Largest deviation of `RᵀR` from the identity accepted in a numeric orientation (data
/// typed with a few digits, as in URDF `rpy` converted by hand, is far inside it).
const ROTATION_TOLERANCE: f64 = 1e-6;

/// The first NaN or infinite number in `e`, if any.
fn non_finite(e: Expr) -> Option<f64> {
    let bad = |k: &Number| matches!(k, Number::Float(x) if !x.is_finite()).then(|| k.to_f64());
    Expr::postorder(&[e]).into_iter().find_map(|n| match n.node() {
        Node::Num(k) => bad(k),
        // Coefficients of sums and products are numbers inside the node.
        Node::Mul(k, _) => bad(k),
        Node::Add(c, terms) => bad(c).or_else(|| terms.iter().find_map(|(k, _)| bad(k))),
        _ => None,
    })
}

fn finite(body: u32, what: &str, exprs: impl IntoIterator<Item = Expr>) -> Result<(), MultibodyError> {
    for e in exprs {
        if let Some(x) = non_finite(e) {
            return Err(MultibodyError::BodyData { body, detail: format!("{what} contains the number {x}") });
        }
    }
    Ok(())
}

/// `R` as numbers, when every entry is a number.
fn numeric(r: &[[Expr; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = r[i][j].eval(&[]).ok()?;
        }
    }
    Some(out)
}

/// Why a numeric `R` is not a rotation, if it is not. Symbolic orientations are left to the
/// user (they hold for the parameter values of a run, which are not known here).
pub(crate) fn not_a_rotation(r: &[[Expr; 3]; 3]) -> Option<String> {
    let r = numeric(r)?;
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
            worst = worst.max((dot - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    if worst > ROTATION_TOLERANCE {
        Some(format!("its columns are not orthonormal (RᵀR differs from I by {worst:.3e})"))
    } else if det < 0.0 {
        Some("it is a reflection (determinant −1)".to_string())
    } else {
        None
    }
}

fn placements(body: u32, outboard: &[Outboard]) -> Result<(), MultibodyError> {
    for o in outboard {
        let what = format!("the placement of joint or node {}", o.number);
        finite(body, &what, o.loc.as_slice().iter().chain(o.rot.as_slice()).copied())?;
        if let Some(r) = &o.orientation {
            finite(body, &what, r.iter().flatten().copied())?;
            if let Some(why) = not_a_rotation(r) {
                return Err(MultibodyError::BodyData {
                    body,
                    detail: format!("{what}: the orientation is not a rotation: {why}"),
                });
            }
        }
    }
    Ok(())
}

/// Runs every check on a built system.
pub(crate) fn check_data(sys: &MultibodySystem) -> Result<(), MultibodyError> {
    placements(0, sys.base_outboard())?;
    for &n in sys.body_order() {
        let Some(b) = sys.body(n) else { continue };
        finite(n, "the mass", [b.mass])?;
        match &b.kind {
            BodyKind::Rigid { com, inertia } => {
                finite(n, "the centre of mass", com.iter().copied())?;
                finite(n, "the inertia", inertia.iter().flatten().copied())?;
            }
            BodyKind::Flexible { c_com, m, b: damping, k, .. } => {
                for (what, mat) in
                    [("Ccom", c_com), ("the mass matrix", m), ("the damping", damping), ("the stiffness", k)]
                {
                    finite(n, what, mat.as_slice().iter().copied())?;
                }
            }
        }
        placements(n, &b.outboard)?;
    }
    let np = sys.p().len();
    for (i, c) in sys.constraints().iter().enumerate() {
        if let Constraint::Pfaffian(a) = c
            && a.rows() > 0
            && a.cols() != np
        {
            return Err(MultibodyError::Constraint {
                detail: format!(
                    "constraint {}: a Pfaffian row has {} entries, the system has {np} quasi-velocities",
                    i + 1,
                    a.cols()
                ),
            });
        }
    }
    Ok(())
}
