//! The rank of the decoupling matrix on the zero-output manifold `{ξ(x) = 0}` and at an
//! operating point: where it drops, `u* = −D⁻¹ c` divides by zero and the zero dynamics are not
//! defined.
//!
//! On the manifold the test is numeric: points of `{ξ = 0}` are found by least-norm Newton
//! steps `x ← x − Jᵀ (J Jᵀ)⁻¹ ξ(x)` from seeded random starts (parameters and constants drawn
//! in `[0.5, 1.5]`), and `D` is evaluated there with its rows scaled by their size off the
//! manifold. The matrix is singular on the manifold when it is rank deficient at every point
//! found; one point of full rank shows that it is not (it may still drop rank on a thinner set,
//! as any analytic matrix may). When no point of the manifold is found the test says nothing.

use nalgebra::DMatrix;
use poincare_cas::{Expr, Matrix, eval_all, free_symbols_all};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

use crate::system::System;
use crate::zero_test::ZeroTest;

/// Random starts tried.
const STARTS: usize = 16;
/// Manifold points after which a rank deficiency at all of them is conclusive.
const POINTS: usize = 4;
/// Newton steps per start.
const STEPS: usize = 60;
/// Relative size of a singular value of the row-scaled `D` that counts as zero.
const RANK_TOL: f64 = 1e-8;

/// Where the decoupling matrix is rank deficient.
pub(crate) struct RankDrop {
    /// The largest rank found.
    pub rank: usize,
    /// Indices of the outputs whose rows vanish or depend on the others there.
    pub involved: Vec<usize>,
    /// A point where it happens (states, then the other symbols), printed.
    pub point: String,
}

/// Whether `D` is rank deficient at every point of `{ξ = 0}` found (see the module docs);
/// `None` when it has full row rank at one of them, or when no point is found.
pub(crate) fn singular_on_manifold(sys: &System, xi: &[Expr], d: &Matrix) -> Option<RankDrop> {
    let (p, m) = d.shape();
    if p == 0 {
        return None;
    }
    let x = sys.x();
    let flat = d.as_slice();
    let mut all: Vec<Expr> = xi.to_vec();
    all.extend_from_slice(flat);
    let others: Vec<Expr> = free_symbols_all(&all).into_iter().filter(|s| !x.contains(s)).collect();
    let jac: Vec<Expr> = Matrix::jacobian(xi, x).into_vec();
    let mut rng = StdRng::seed_from_u64(0x2e40_d1a6);
    let mut found: Vec<(DMatrix<f64>, FxHashMap<Expr, f64>)> = Vec::new();
    for _ in 0..STARTS {
        let mut vals: FxHashMap<Expr, f64> =
            others.iter().map(|&s| (s, rng.random_range(0.5..1.5))).collect();
        for &s in x {
            vals.insert(s, rng.random_range(-1.0..1.0));
        }
        let Ok(d_off) = eval_all(flat, &vals) else { continue };
        if !on_manifold(xi, &jac, x, &mut vals) {
            continue;
        }
        let Ok(d_on) = eval_all(flat, &vals) else { continue };
        if d_on.iter().chain(&d_off).any(|v| !v.is_finite()) {
            continue;
        }
        let mut dm = DMatrix::from_row_slice(p, m, &d_on);
        for i in 0..p {
            let off = (0..m).map(|j| d_off[i * m + j].powi(2)).sum::<f64>().sqrt();
            let on = dm.row(i).norm();
            let scale = off.max(on).max(f64::MIN_POSITIVE);
            dm.row_mut(i).scale_mut(1.0 / scale);
        }
        if rank(&dm) == p {
            return None;
        }
        found.push((dm, vals));
        if found.len() == POINTS {
            break;
        }
    }
    let (dm, vals) = found.iter().max_by_key(|(dm, _)| rank(dm))?;
    let r = rank(dm);
    let involved = (0..p).filter(|&i| rank(&dm.clone().remove_row(i)) == r).collect();
    let mut names: Vec<Expr> = x.to_vec();
    names.extend(&others);
    let point = names.iter().map(|s| format!("{s} = {:.6}", vals[s])).collect::<Vec<_>>().join(", ");
    Some(RankDrop { rank: r, involved, point })
}

/// Least-norm Newton iteration onto `{ξ = 0}` from the states in `vals`; `true` on
/// convergence, with the point in `vals`.
fn on_manifold(xi: &[Expr], jac: &[Expr], x: &[Expr], vals: &mut FxHashMap<Expr, f64>) -> bool {
    let (k, n) = (xi.len(), x.len());
    if k == 0 {
        return true;
    }
    let Ok(r0) = eval_all(xi, vals) else { return false };
    let tol = 1e-12 * (1.0 + r0.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    for _ in 0..STEPS {
        let Ok(r) = eval_all(xi, vals) else { return false };
        let size = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !size.is_finite() {
            return false;
        }
        if size <= tol {
            return true;
        }
        let Ok(j) = eval_all(jac, vals) else { return false };
        let j = DMatrix::from_row_slice(k, n, &j);
        let Some(w) = (&j * j.transpose()).lu().solve(&nalgebra::DVector::from_vec(r)) else { return false };
        let step = j.transpose() * w;
        for (i, s) in x.iter().enumerate() {
            *vals.get_mut(s).expect("every state has a value") -= step[i];
        }
    }
    false
}

/// Numeric rank of a row-scaled matrix (rows of norm at most 1): singular values above
/// [`RANK_TOL`].
fn rank(m: &DMatrix<f64>) -> usize {
    if m.nrows() == 0 || m.ncols() == 0 {
        return 0;
    }
    m.clone().svd(false, false).singular_values.iter().filter(|&&v| v > RANK_TOL).count()
}

/// The rank of `D` at the operating point (symbolically substituted, decided by `zt`), with the
/// outputs whose rows vanish or depend on the others there; `None` at full row rank.
pub(crate) fn singular_at_point(
    d: &Matrix,
    at: &[(Expr, Expr)],
    zt: &dyn ZeroTest,
) -> Option<(usize, Vec<usize>)> {
    let p = d.rows();
    let d0 = d.subs(at);
    let r = zt.rank(&d0);
    if r == p {
        return None;
    }
    Some((r, (0..p).filter(|&i| zt.rank(&d0.without_row(i)) == r).collect()))
}
