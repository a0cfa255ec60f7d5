//! Constraints: holonomic `φ(q) = 0` (differentiated to `(∂φ/∂q) V p = 0`), loop closures
//! between two frames of the tree (rows from the frames' relative twist, see `loops`) and
//! nonholonomic Pfaffian `A(q) p = 0` (rolling). Two forms:
//!
//! - reduced: p = S(q) p_ind with A S = 0, and
//!   `Sᵀ M S p_ind' + Sᵀ (M Ṡ p_ind + C p + F) = Sᵀ Q` evaluated at p = S p_ind;
//! - multipliers: `M p' + C p + F = Q + Aᵀ λ`, `A p' + Ȧ p = 0`.

use poincare_cas::{Expr, Matrix, subs_all};

use crate::body_motion::body_motions;
use crate::equations::{Equations, time_derivative};
use crate::error::MultibodyError;
use crate::loops::{LoopKind, loop_rows};
use crate::simplify::{eval_finite, random_points, simplify};
use crate::system::{Constraint, DependentRows, MultibodySystem};
use crate::system_kinematics::SystemKinematics;

/// The most constraint rows [`reduce_constraints`] solves for symbolically (the dependent
/// block of A is inverted by blocks); more are refused, pointing at [`multiplier_form`],
/// whose solve is numeric.
pub const REDUCE_LIMIT: usize = 6;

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

/// The constraints of a system at the velocity level, with Lagrange multipliers: the
/// equations are `M p' + C p + F = Q + Aᵀ λ` and `A p' + Ȧ p = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiplierEquations {
    /// A(q), constraints × quasi-velocities.
    pub a: Matrix,
    /// Ȧ p, so that the acceleration constraint reads A p' + Ȧ p = 0.
    pub a_dot_p: Vec<Expr>,
    /// One name per row: `c<i>` (`c<i>_<j>` for a constraint of several rows) for the file's
    /// i-th holonomic or Pfaffian constraint, `<loop>_x`, `<loop>_rx`, … for a loop.
    pub names: Vec<String>,
    /// The multipliers, `lambda_<name>` per row.
    pub lambda: Vec<Expr>,
    /// Per row, the position residual `φ(q)` whose time derivative the row is (holonomic
    /// constraints and loops), `None` for a nonholonomic (Pfaffian) row.
    pub phi: Vec<Option<Expr>>,
    /// The rows left out because they depend on the others (with
    /// [`DependentRows::Drop`](crate::DependentRows::Drop); refused otherwise).
    pub dropped: Vec<String>,
}

impl MultiplierEquations {
    /// The equations without the rows `drop` (indices), which are recorded in `dropped`.
    pub(crate) fn without(&self, drop: &[usize]) -> MultiplierEquations {
        let keep: Vec<usize> = (0..self.names.len()).filter(|i| !drop.contains(i)).collect();
        let cols: Vec<usize> = (0..self.a.cols()).collect();
        let pick = |v: &[Expr]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        let mut dropped = self.dropped.clone();
        dropped.extend(drop.iter().map(|&i| self.names[i].clone()));
        MultiplierEquations {
            a: self.a.select(&keep, &cols).unwrap_or_else(|_| self.a.clone()),
            a_dot_p: pick(&self.a_dot_p),
            names: keep.iter().map(|&i| self.names[i].clone()).collect(),
            lambda: pick(&self.lambda),
            phi: keep.iter().map(|&i| self.phi[i]).collect(),
            dropped,
        }
    }
}

/// The rows of every constraint of a system.
struct Rows {
    names: Vec<String>,
    a: Matrix,
    phi: Vec<Option<Expr>>,
    /// `Ȧ p` of the rows that have it from the recursion (loops); the others are
    /// differentiated symbolically.
    a_dot_p: Vec<Option<Expr>>,
    dropped: Vec<String>,
}

/// The rows of every constraint of the system: names, A(q) and the position residuals.
fn constraint_rows(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    eq: &Equations,
) -> Result<Rows, MultibodyError> {
    let np = eq.p.len();
    let v = &eq.v;
    let (mut names, mut phi, mut entries, mut adp) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let qdot = eq.v.mul_vec(&eq.p)?;
    let mut motions = None;
    let label =
        |i: usize, n: usize, j: usize| if n == 1 { format!("c{i}") } else { format!("c{i}_{}", j + 1) };
    let mut index = 0;
    for c in &sys.constraints {
        match c {
            Constraint::Pfaffian(a) => {
                index += 1;
                if a.rows() > 0 && a.cols() != np {
                    return Err(MultibodyError::Constraint {
                        detail: format!(
                            "a Pfaffian row has {} entries, the system has {np} quasi-velocities",
                            a.cols()
                        ),
                    });
                }
                for j in 0..a.rows() {
                    names.push(label(index, a.rows(), j));
                    phi.push(None);
                    adp.push(None);
                }
                entries.extend_from_slice(a.as_slice());
            }
            Constraint::Holonomic(list) => {
                index += 1;
                for (j, f) in list.iter().enumerate() {
                    let grad = Matrix::from_fn(1, np, |_, k| f.diff(eq.q[k]));
                    names.push(label(index, list.len(), j));
                    phi.push(Some(*f));
                    adp.push(None);
                    entries.extend(grad.mul(v)?.into_vec().into_iter().map(simplify));
                }
            }
            Constraint::NoSlip { node, axis } => {
                index += 1;
                let (_, jac) = kin.node_frame(sys, *node)?;
                names.push(label(index, 1, 0));
                phi.push(None);
                adp.push(None);
                entries.extend(
                    (0..np).map(|c| simplify(Expr::add_all((0..3).map(|i| axis[i] * jac[(3 + i, c)])))),
                );
            }
            Constraint::Loop(l) => {
                let motions = motions.get_or_insert_with(|| body_motions(sys, kin, &qdot));
                let rows = loop_rows(kin, motions, l);
                names.extend(rows.names);
                phi.extend(rows.phi.into_iter().map(Some));
                adp.extend(rows.a_dot_p.into_iter().map(Some));
                entries.extend_from_slice(rows.a.as_slice());
            }
        }
    }
    if names.is_empty() {
        return Err(MultibodyError::Constraint { detail: "the system has no constraints".into() });
    }
    let a = Matrix::new(names.len(), np, entries)?;
    let dependent = dependent_rows(&a);
    if dependent.is_empty() {
        return Ok(Rows { names, a, phi, a_dot_p: adp, dropped: Vec::new() });
    }
    let rows: Vec<&str> = dependent.iter().map(|&i| names[i].as_str()).collect();
    if sys.dependent_rows == DependentRows::Refuse {
        let hint =
            if sys.constraints.iter().any(|c| matches!(c, Constraint::Loop(l) if l.kind != LoopKind::Planar))
            {
                " (a planar mechanism closes its loops with kind = \"planar\")"
            } else {
                ""
            };
        return Err(MultibodyError::Constraint {
            detail: format!("the constraint rows {} depend on the others{hint}", rows.join(", ")),
        });
    }
    let dropped = rows.iter().map(|s| s.to_string()).collect();
    let keep: Vec<usize> = (0..names.len()).filter(|i| !dependent.contains(i)).collect();
    let a = a.select(&keep, &(0..np).collect::<Vec<_>>())?;
    let names = keep.iter().map(|&i| names[i].clone()).collect();
    let phi = keep.iter().map(|&i| phi[i]).collect();
    let a_dot_p = keep.iter().map(|&i| adp[i]).collect();
    Ok(Rows { names, a, phi, a_dot_p, dropped })
}

/// The rows of `a` that depend on the rows before them at a random point (all rows when it
/// does not evaluate there).
fn dependent_rows(a: &Matrix) -> Vec<usize> {
    let Some(pt) = random_points(a.as_slice(), 1).pop() else { return Vec::new() };
    let Some(num) = eval_finite(a, &pt) else { return (0..a.rows()).collect() };
    let (k, n) = (num.nrows(), num.ncols());
    let scale = num.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(f64::MIN_POSITIVE);
    let mut basis: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut dependent = Vec::new();
    for i in 0..k {
        let mut r: Vec<f64> = (0..n).map(|j| num[(i, j)]).collect();
        for (p, b) in &basis {
            let f = r[*p] / b[*p];
            for (x, y) in r.iter_mut().zip(b) {
                *x -= f * y;
            }
        }
        let (p, v) =
            r.iter().enumerate().fold((0, 0.0f64), |b, (j, x)| if x.abs() > b.1 { (j, x.abs()) } else { b });
        if v <= 1e-9 * scale {
            dependent.push(i);
        } else {
            basis.push((p, r));
        }
    }
    dependent
}

/// The constraint matrix A(q) of all constraints of the system.
fn constraint_matrix(sys: &MultibodySystem, eq: &Equations) -> Result<Matrix, MultibodyError> {
    let kin = SystemKinematics::new(sys)?;
    Ok(constraint_rows(sys, &kin, eq)?.a)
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
/// [`MultibodyError::Constraint`] when there are no constraints, they are dependent (naming
/// the rows), there are more than [`REDUCE_LIMIT`] rows, or the dependent block cannot be
/// inverted.
pub fn reduce_constraints(sys: &MultibodySystem, eq: &Equations) -> Result<ReducedEquations, MultibodyError> {
    let a = constraint_matrix(sys, eq)?;
    if a.rows() > REDUCE_LIMIT {
        return Err(MultibodyError::Constraint {
            detail: format!(
                "{} constraint rows are too many to solve for symbolically (at most {REDUCE_LIMIT}): use the \
                 multiplier form, whose solve is numeric",
                a.rows()
            ),
        });
    }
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

/// The multiplier form of the constrained equations: `A`, `Ȧ p`, the rows' names, their
/// multipliers and position residuals.
///
/// # Errors
/// As [`reduce_constraints`] for missing or dependent constraints.
pub fn multiplier_form(sys: &MultibodySystem, eq: &Equations) -> Result<MultiplierEquations, MultibodyError> {
    let kin = SystemKinematics::new(sys)?;
    let Rows { names, a, phi, a_dot_p, dropped } = constraint_rows(sys, &kin, eq)?;
    let qdot = eq.v.mul_vec(&eq.p)?;
    let ap = a.mul_vec(&eq.p)?;
    let a_dot_p = a_dot_p
        .into_iter()
        .zip(ap)
        .map(|(recursive, e)| recursive.unwrap_or_else(|| simplify(time_derivative(e, &eq.q, &qdot))))
        .collect();
    let lambda = names.iter().map(|n| Expr::symbol(&format!("lambda_{n}"))).collect();
    Ok(MultiplierEquations { a, a_dot_p, names, lambda, phi, dropped })
}
