//! The CAS benchmark workloads on the magnetic bearing model (see `magbear`), shared by
//! `cargo xtask bench-cas` and the criterion benches of `poincare-cas`.
//!
//! - W1: the Jacobian of the right-hand side with respect to the 18 states;
//! - W2: `L_f h`, `L_f² h`, `L_f³ h` for the 5 outputs and the 5x8 matrix `L_g L_f² h`, with
//!   `f` the right-hand side at `u = 0` and `gᵢ = ∂rhs/∂uᵢ` (exact: the model is affine in `u`);
//! - W3: `expand((x+y+z+w+1)^15)` and its derivative in `x`;
//! - W4: one evaluation of W2's 55 results from their common tape.

use poincare_cas::{CasError, Differentiator, Expr, Matrix, Tape, subs_all};

use super::magbear::Model;

/// W1: the 18x18 Jacobian, row-major.
pub fn jacobian(m: &Model) -> Vec<Expr> {
    Matrix::jacobian(&m.rhs, &m.states).into_vec()
}

/// `L_v h = Σₖ ∂h/∂xₖ vₖ` for each `h`, one differentiator per state shared by all `hs`.
pub fn lie_derivatives(hs: &[Expr], v: &[Expr], xs: &[Expr]) -> Vec<Expr> {
    let mut terms: Vec<Vec<Expr>> = vec![Vec::new(); hs.len()];
    for (x, vk) in xs.iter().zip(v) {
        if vk.is_zero() {
            continue;
        }
        let mut d = Differentiator::new(*x);
        for (t, h) in terms.iter_mut().zip(hs) {
            let dh = d.diff(*h);
            if !dh.is_zero() {
                t.push(dh * *vk);
            }
        }
    }
    terms.into_iter().map(Expr::add_all).collect()
}

/// W2: `[L_f h (5), L_f² h (5), L_f³ h (5), L_g L_f² h (5x8, row-major)]`, 55 expressions.
pub fn lie_workload(m: &Model) -> Vec<Expr> {
    let zero_u: Vec<(Expr, Expr)> = m.inputs.iter().map(|u| (*u, Expr::zero())).collect();
    let f = subs_all(&m.rhs, &zero_u);
    let lf1 = lie_derivatives(&m.outputs, &f, &m.states);
    let lf2 = lie_derivatives(&lf1, &f, &m.states);
    let lf3 = lie_derivatives(&lf2, &f, &m.states);
    let mut out: Vec<Expr> = [lf1, lf2.clone(), lf3].concat();
    let lg: Vec<Vec<Expr>> = m
        .inputs
        .iter()
        .map(|u| {
            let g: Vec<Expr> = m.rhs.iter().map(|e| e.diff(*u)).collect();
            lie_derivatives(&lf2, &g, &m.states)
        })
        .collect();
    for j in 0..m.outputs.len() {
        out.extend(lg.iter().map(|col| col[j]));
    }
    out
}

/// W3's input: the base `x + y + z + w + 1`, the power 15, and `x`.
pub fn expand_input() -> (Expr, i64, Expr) {
    let v: Vec<Expr> = ["x", "y", "z", "w"].iter().map(|n| Expr::symbol(n)).collect();
    (Expr::add_all(v.iter().copied()) + 1, 15, v[0])
}

/// W3: `[expand(base^power), d/dx of it]`.
pub fn expand_workload(base: Expr, power: i64, x: Expr) -> Vec<Expr> {
    let e = base.powi(power).expand();
    vec![e, e.diff(x)]
}

/// The input order of W4's tape: states, then parameters (W2's results contain no `u`).
pub fn tape_inputs(m: &Model) -> Vec<Expr> {
    [m.states.clone(), m.params.clone()].concat()
}

/// W4's tape: W2's results over [`tape_inputs`].
///
/// # Errors
/// When a result contains a symbol that is not an input (a bug in the model).
pub fn lie_tape(m: &Model, results: &[Expr]) -> Result<Tape, CasError> {
    Tape::compile(results, &tape_inputs(m))
}
