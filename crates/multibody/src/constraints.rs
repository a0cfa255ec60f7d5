//! Constraints: holonomic `φ(q) = 0` (closed loops, differentiated to `(∂φ/∂q) V p = 0`) and
//! nonholonomic Pfaffian `A(q) p = 0` (rolling). Two forms:
//!
//! - reduced: p = S(q) p_ind with A S = 0, and
//!   `Sᵀ M S p_ind' + Sᵀ (M Ṡ p_ind + C p + F) = Sᵀ Q` evaluated at p = S p_ind;
//! - multipliers: `M p' + C p + F = Q + Aᵀ λ`, `A p' + Ȧ p = 0`.

use poincare_cas::{Expr, Matrix, subs_all};

use crate::equations::{Equations, time_derivative};
use crate::error::MultibodyError;
use crate::joint::generic_rank;
use crate::simplify::{eval_finite, random_points, simplify};
use crate::system::{Constraint, MultibodySystem};

/// Equations reduced to independent quasi-velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedEquations {
    /// Independent quasi-velocities.
    pub p_independent: Vec<Expr>,
    /// Dependent quasi-velocities, p_dep = (rows of S) p_ind.
    pub p_dependent: Vec<Expr>,
    /// S(q): p = S p_ind (rows in the order of the full p).
    pub s: Matrix,
    /// q' = V S p_ind.
    pub v: Matrix,
    /// Sᵀ M S.
    pub m: Matrix,
    /// Sᵀ (M Ṡ p_ind + C p + F) at p = S p_ind.
    pub f: Vec<Expr>,
    /// Sᵀ Q at p = S p_ind.
    pub q_forces: Vec<Expr>,
}

/// Equations with Lagrange multipliers.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiplierEquations {
    /// A(q), constraints × quasi-velocities.
    pub a: Matrix,
    /// Ȧ p, so that the acceleration constraint reads A p' + Ȧ p = 0.
    pub a_dot_p: Vec<Expr>,
    /// Multiplier names `lambda1 …`: the equations are M p' + C p + F = Q + Aᵀ λ.
    pub lambda: Vec<Expr>,
}

/// The constraint matrix A(q) of all constraints of the system.
fn constraint_matrix(sys: &MultibodySystem, eq: &Equations) -> Result<Matrix, MultibodyError> {
    let np = eq.p.len();
    let v = &eq.v;
    // A, row-major: the rows of every constraint in turn.
    let (mut n, mut entries) = (0, Vec::new());
    for c in &sys.constraints {
        match c {
            Constraint::Pfaffian(a) => {
                if a.rows() > 0 && a.cols() != np {
                    return Err(MultibodyError::Constraint {
                        detail: format!(
                            "a Pfaffian row has {} entries, the system has {np} quasi-velocities",
                            a.cols()
                        ),
                    });
                }
                n += a.rows();
                entries.extend_from_slice(a.as_slice());
            }
            Constraint::Holonomic(phi) => {
                for f in phi {
                    let grad = Matrix::from_fn(1, np, |_, j| f.diff(eq.q[j]));
                    n += 1;
                    entries.extend(grad.mul(v)?.into_vec().into_iter().map(simplify));
                }
            }
        }
    }
    if n == 0 {
        return Err(MultibodyError::Constraint { detail: "the system has no constraints".into() });
    }
    let a = Matrix::new(n, np, entries)?;
    if generic_rank(&a) < a.rows() {
        return Err(MultibodyError::Constraint {
            detail: format!("the {} constraints are not independent", a.rows()),
        });
    }
    Ok(a)
}

/// Dependent columns: pivots of a numeric elimination at a random point, scanning columns
/// from the last (so the first quasi-velocities stay independent, as one usually orders them).
fn dependent_columns(a: &Matrix) -> Option<Vec<usize>> {
    let pt = random_points(a.as_slice(), 1).pop()?;
    let mut num = eval_finite(a, &pt)?;
    let (m, n) = (num.nrows(), num.ncols());
    let mut cols = Vec::new();
    let mut row = 0;
    for j in (0..n).rev() {
        if row == m {
            break;
        }
        let (piv, val) =
            (row..m).map(|i| (i, num[(i, j)].abs())).fold((row, 0.0), |b, x| if x.1 > b.1 { x } else { b });
        if val < 1e-9 {
            continue;
        }
        num.swap_rows(row, piv);
        for i in 0..m {
            if i != row {
                let f = num[(i, j)] / num[(row, j)];
                for k in 0..n {
                    num[(i, k)] -= f * num[(row, k)];
                }
            }
        }
        cols.push(j);
        row += 1;
    }
    (row == m).then(|| {
        cols.sort_unstable();
        cols
    })
}

/// Reduces the equations to independent quasi-velocities.
///
/// # Errors
/// [`MultibodyError::Constraint`] when there are no constraints, they are dependent, or the
/// dependent block cannot be inverted.
pub fn reduce_constraints(sys: &MultibodySystem, eq: &Equations) -> Result<ReducedEquations, MultibodyError> {
    let a = constraint_matrix(sys, eq)?;
    let np = eq.p.len();
    let singular = || MultibodyError::Constraint { detail: "the dependent block of A is singular".into() };
    let dep = dependent_columns(&a).ok_or_else(singular)?;
    let ind: Vec<usize> = (0..np).filter(|j| !dep.contains(j)).collect();
    let all_rows: Vec<usize> = (0..a.rows()).collect();
    let ad = a.select(&all_rows, &dep)?;
    let ai = a.select(&all_rows, &ind)?;
    let sd = ad.inverse_by_blocks(simplify).map_err(|_| singular())?.mul(&ai)?.map(|e| simplify(-e));
    let mut s = Matrix::zeros(np, ind.len());
    for (k, &j) in ind.iter().enumerate() {
        s[(j, k)] = Expr::one();
    }
    for (r, &j) in dep.iter().enumerate() {
        for k in 0..ind.len() {
            s[(j, k)] = sd[(r, k)];
        }
    }
    let p_ind: Vec<Expr> = ind.iter().map(|&j| eq.p[j]).collect();
    let p_dep: Vec<Expr> = dep.iter().map(|&j| eq.p[j]).collect();
    let p_of_ind = s.mul_vec(&p_ind)?;
    let pairs: Vec<(Expr, Expr)> =
        p_dep.iter().map(|&pd| (pd, p_of_ind[eq.p.iter().position(|x| *x == pd).unwrap_or(0)])).collect();
    let vs = eq.v.mul(&s)?.map(simplify);
    let qdot = vs.mul_vec(&p_ind)?;
    let m = &eq.m;
    let st = s.transpose();
    let mr = st.mul(m)?.mul(&s)?.map(simplify);
    let sdot_p: Vec<Expr> = p_of_ind.iter().map(|e| time_derivative(*e, &eq.q, &qdot)).collect();
    let rest: Vec<Expr> = eq.cp.iter().zip(&eq.f).map(|(c, f)| *c + *f).collect();
    let rest = subs_all(&rest, &pairs);
    let inner: Vec<Expr> = m.mul_vec(&sdot_p)?.iter().zip(&rest).map(|(a, b)| *a + *b).collect();
    let f = st.mul_vec(&inner)?.into_iter().map(simplify).collect();
    let qf = st.mul_vec(&subs_all(&eq.q_forces, &pairs))?.into_iter().map(simplify).collect();
    Ok(ReducedEquations { p_independent: p_ind, p_dependent: p_dep, s, v: vs, m: mr, f, q_forces: qf })
}

/// The multiplier form of the constrained equations.
///
/// # Errors
/// As [`reduce_constraints`] for missing or dependent constraints.
pub fn multiplier_form(sys: &MultibodySystem, eq: &Equations) -> Result<MultiplierEquations, MultibodyError> {
    let a = constraint_matrix(sys, eq)?;
    let qdot = eq.v.mul_vec(&eq.p)?;
    let a_dot_p = a.mul_vec(&eq.p)?.iter().map(|e| simplify(time_derivative(*e, &eq.q, &qdot))).collect();
    let lambda = Expr::symbols("lambda", a.rows());
    Ok(MultiplierEquations { a, a_dot_p, lambda })
}
