//! A model's constraints at run time, besides the multiplier solve of `mass_solve`: the
//! projection back onto them after every accepted step, the assembly of an initial state
//! onto them from the values a user holds, and the multipliers and residuals as outputs.
//!
//! Positions move by Newton steps of least norm on the invariants `φ(t, x) = 0`
//! (`Δx = −Φ⁺ φ`, `Φ = ∂φ/∂x`); velocities by the `M`-orthogonal correction onto `A y = 0`
//! (the smallest change of kinetic energy), after the positions, since `A` depends on them.

use crate::backend::{Backend, Evaluate};
use crate::compiled::ModelSystem;
use crate::error::ModelError;
use crate::mass_solve::{DEPENDENT_RTOL, dependent_rows};
use crate::system::OdeSystem;

/// A residual `|φ|∞` at most this times `max(1, |x|∞)` counts as closed.
const POSITION_RTOL: f64 = 1e-13;
/// Newton steps of a projection after an accepted step (from a residual at the level of the
/// local error, one or two suffice).
const PROJECTION_STEPS: usize = 6;
/// Newton steps of an assembly from a user's guess.
const ASSEMBLY_STEPS: usize = 60;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |s, x| s.max(x.abs()))
}

impl<B: Backend> ModelSystem<B> {
    /// The number of invariants.
    fn n_invariants(&self) -> usize {
        self.invariants.as_ref().map_or(0, |i| i.names.len())
    }

    /// Evaluates `φ` and `∂φ/∂x` at `(t, x)`; returns `|φ|∞` and the tolerance it is held to.
    fn eval_invariants(&mut self, t: f64, x: &[f64]) -> Result<(f64, f64), ModelError> {
        self.load(t, x)?;
        let h = self.n_invariants();
        let Some(inv) = self.invariants.as_mut() else { return Ok((0.0, 0.0)) };
        inv.eval.eval(&self.args, &mut inv.buf)?;
        let res = max_abs(&inv.buf[..h]);
        let res = if res.is_nan() { f64::INFINITY } else { res };
        Ok((res, POSITION_RTOL * max_abs(x).max(1.0)))
    }

    /// The invariant with the largest residual in the last evaluation, and its residual.
    fn worst_invariant(&self) -> (String, f64) {
        let inv = self.invariants.as_ref().expect("invariants exist");
        let h = inv.names.len();
        let (i, v) = inv.buf[..h]
            .iter()
            .enumerate()
            .fold((0, -1.0f64), |b, (i, v)| if v.abs() > b.1 || v.is_nan() { (i, v.abs()) } else { b });
        (inv.names[i].clone(), v)
    }

    /// The invariants that depend on the others in the last evaluation of `∂φ/∂x`.
    fn dependent_invariants(&self) -> Vec<String> {
        let inv = self.invariants.as_ref().expect("invariants exist");
        let h = inv.names.len();
        dependent_rows(&inv.buf[h..], h, self.n, DEPENDENT_RTOL)
            .into_iter()
            .map(|i| inv.names[i].clone())
            .collect()
    }

    /// Newton steps of least norm over all states back onto `φ = 0`.
    fn project_positions(&mut self, t: f64, x: &mut [f64]) -> Result<bool, ModelError> {
        let h = self.n_invariants();
        let mut changed = false;
        let mut last = f64::INFINITY;
        for _ in 0..PROJECTION_STEPS {
            let (res, tol) = self.eval_invariants(t, x)?;
            if res <= tol {
                return Ok(changed);
            }
            if res >= last {
                break;
            }
            last = res;
            let inv = self.invariants.as_mut().expect("invariants exist");
            let (phi, jac) = inv.buf.split_at(h);
            let neg: Vec<f64> = phi.iter().map(|v| -v).collect();
            if inv.solver.solve(jac, &neg, &mut inv.step).is_err() {
                return Err(ModelError::ConstraintRank { time: t, rows: self.dependent_invariants() });
            }
            for (xi, d) in x.iter_mut().zip(&inv.step) {
                *xi += d;
            }
            changed = true;
        }
        let (res, tol) = self.eval_invariants(t, x)?;
        if res > 1e3 * tol {
            let (constraint, residual) = self.worst_invariant();
            return Err(ModelError::NotAssembled { constraint, residual, steps: PROJECTION_STEPS });
        }
        Ok(changed)
    }

    /// Evaluates the mass block (`M`, `A`, `b`) at `(t, x)`.
    fn eval_block(&mut self, t: f64, x: &[f64]) -> Result<(), ModelError> {
        self.load(t, x)?;
        if let (Some(mass), Some(block)) = (&mut self.mass, &mut self.block) {
            mass.eval(&self.args, &mut block.buf)?;
        }
        Ok(())
    }

    /// See [`OdeSystem::project`]: positions by Newton steps of least norm, then velocities
    /// by the `M`-orthogonal correction.
    pub(crate) fn project_onto_constraints(&mut self, t: f64, x: &mut [f64]) -> Result<bool, ModelError> {
        let mut changed = false;
        if self.invariants.is_some() {
            changed |= self.project_positions(t, x)?;
        }
        if self.block.as_ref().is_some_and(|b| b.rows() > 0) {
            self.eval_block(t, x)?;
            let block = self.block.as_mut().expect("checked above");
            let range = block.range.clone();
            changed |= block.project_velocity(&mut x[range], t)?;
        }
        Ok(changed)
    }

    /// Moves `x` onto the model's constraints and returns the states among `given` (the values
    /// a user gave) that had to move. Positions move by Newton steps of least norm on
    /// `φ(t, x) = 0` (halving a step that does not reduce the residual), velocities of the
    /// mass block by the least-norm solution of `A y = 0`; in both, the states without a given
    /// value move, and given ones only where those are not enough to meet the constraints
    /// (taken from the last state back, as the coordinates of a tree come parents first):
    /// a given value of a dependent coordinate is a starting guess.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for slices of the wrong length;
    /// [`ModelError::NotAssembled`] naming the constraint that does not close and its
    /// residual; [`ModelError::ConstraintRank`] when the constraints are not independent at
    /// the state (a singular configuration).
    ///
    /// # Example
    /// ```
    /// use poincare_cas::Expr;
    /// use poincare_model::{InterpretedModel, OdeModel};
    ///
    /// // A point on the unit circle: x² + y² = 1 kept by the flow (x, y)' = (−y, x).
    /// let [t, x, y] = ["t", "x", "y"].map(Expr::symbol);
    /// let model = OdeModel::builder(t)
    ///     .state(x, -y)
    ///     .state(y, x)
    ///     .invariant("circle", x.powi(2) + y.powi(2) - 1)
    ///     .build()
    ///     .unwrap();
    /// let mut sys = InterpretedModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
    /// let mut state = [0.6, 0.5];
    /// // x is given, y is a guess: y moves to 0.8.
    /// let moved = sys.assemble(0.0, &mut state, &[true, false]).unwrap();
    /// assert!(moved.is_empty());
    /// assert!((state[0] - 0.6).abs() < 1e-15 && (state[1] - 0.8).abs() < 1e-12);
    /// // Both given: the last one moves.
    /// let mut state = [0.6, 0.5];
    /// assert_eq!(sys.assemble(0.0, &mut state, &[true, true]).unwrap(), [1]);
    /// ```
    pub fn assemble(&mut self, t: f64, x: &mut [f64], given: &[bool]) -> Result<Vec<usize>, ModelError> {
        for (what, got) in [("state vector", x.len()), ("given flags", given.len())] {
            if got != self.n {
                return Err(ModelError::Dimension { what: what.into(), expected: self.n, got });
            }
        }
        let start = x.to_vec();
        if self.invariants.is_some() {
            self.assemble_positions(t, x, given)?;
        }
        if self.block.as_ref().is_some_and(|b| b.rows() > 0) {
            self.assemble_velocities(t, x, given)?;
        }
        Ok((0..self.n).filter(|&i| given[i] && x[i] != start[i]).collect())
    }

    fn assemble_positions(&mut self, t: f64, x: &mut [f64], given: &[bool]) -> Result<(), ModelError> {
        let (n, h) = (self.n, self.n_invariants());
        let (mut res, mut tol) = self.eval_invariants(t, x)?;
        if res <= tol {
            return Ok(());
        }
        let jac = self.invariants.as_ref().expect("invariants exist").buf[h..].to_vec();
        let Some(moving) = moving_columns(&jac, h, n, |j| given[j]) else {
            return Err(ModelError::ConstraintRank { time: t, rows: self.dependent_invariants() });
        };
        let (mut jac_m, mut trial) = (vec![0.0; h * moving.len()], x.to_vec());
        let mut steps = 0;
        while res > tol {
            if steps == ASSEMBLY_STEPS {
                let (constraint, residual) = self.worst_invariant();
                return Err(ModelError::NotAssembled { constraint, residual, steps });
            }
            steps += 1;
            let inv = self.invariants.as_ref().expect("invariants exist");
            for i in 0..h {
                for (c, &j) in moving.iter().enumerate() {
                    jac_m[i * moving.len() + c] = inv.buf[h + i * n + j];
                }
            }
            let neg: Vec<f64> = inv.buf[..h].iter().map(|v| -v).collect();
            let step = pseudo_solve(&jac_m, h, moving.len(), &neg);
            // Halve the step until the residual falls (the last, tiny one is taken anyway).
            let mut scale = 1.0;
            loop {
                trial.copy_from_slice(x);
                for (&j, d) in moving.iter().zip(&step) {
                    trial[j] += scale * d;
                }
                let (r, trial_tol) = self.eval_invariants(t, &trial)?;
                if r < res || scale < 1e-9 {
                    x.copy_from_slice(&trial);
                    (res, tol) = (r, trial_tol);
                    break;
                }
                scale *= 0.5;
            }
        }
        Ok(())
    }

    fn assemble_velocities(&mut self, t: f64, x: &mut [f64], given: &[bool]) -> Result<(), ModelError> {
        self.eval_block(t, x)?;
        let block = self.block.as_ref().expect("rows exist");
        let (range, k) = (block.range.clone(), block.rows());
        let m = range.len();
        let a = block.a().to_vec();
        let y = &x[range.clone()];
        let neg: Vec<f64> =
            (0..k).map(|i| -a[i * m..(i + 1) * m].iter().zip(y).map(|(p, q)| p * q).sum::<f64>()).collect();
        if max_abs(&neg) <= 1e-13 * max_abs(y).max(1.0) {
            return Ok(());
        }
        let rank_loss = || ModelError::ConstraintRank {
            time: t,
            rows: dependent_rows(&a, k, m, DEPENDENT_RTOL)
                .into_iter()
                .map(|i| block.row_names()[i].clone())
                .collect(),
        };
        let moving = moving_columns(&a, k, m, |j| given[range.start + j]).ok_or_else(rank_loss)?;
        let a_m: Vec<f64> =
            (0..k).flat_map(|i| moving.iter().map(|&j| a[i * m + j]).collect::<Vec<_>>()).collect();
        let step = pseudo_solve(&a_m, k, moving.len(), &neg);
        for (&j, d) in moving.iter().zip(&step) {
            x[range.start + j] += d;
        }
        Ok(())
    }

    /// The constraint rows of the mass block that depend on the others at `(t, x)` (each row
    /// reduced by the ones before it, dependent where less than 1e-9 of its length is left,
    /// which rounding alone gives): empty for independent
    /// constraints; where a model's rows are only dependent on the constrained configurations
    /// (a planar loop closed by a ball joint), this finds them at an assembled state.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for a state of the wrong length, and evaluation errors.
    pub fn dependent_constraints(&mut self, t: f64, x: &[f64]) -> Result<Vec<usize>, ModelError> {
        if self.block.as_ref().is_none_or(|b| b.rows() == 0) {
            return Ok(Vec::new());
        }
        self.eval_block(t, x)?;
        let block = self.block.as_ref().expect("checked above");
        Ok(dependent_rows(block.a(), block.rows(), block.range.len(), 1e-9))
    }

    /// See [`OdeSystem::output_names`]: `lambda_<row>` for every constraint row, then
    /// `phi_norm` (`|φ|₂` of the invariants) and `Ap_norm` (`|A y|₂` of the rows), where the
    /// model has them.
    pub(crate) fn constraint_output_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .block
            .as_ref()
            .map_or(&[][..], |b| b.row_names())
            .iter()
            .map(|r| format!("lambda_{r}"))
            .collect();
        if self.invariants.is_some() {
            names.push("phi_norm".into());
        }
        if self.block.as_ref().is_some_and(|b| b.rows() > 0) {
            names.push("Ap_norm".into());
        }
        names
    }

    /// See [`OdeSystem::outputs`].
    pub(crate) fn constraint_outputs(
        &mut self,
        t: f64,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let mut at = 0;
        let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
        if let Some(rows) = self.block.as_ref().map(|b| b.rows()).filter(|k| *k > 0) {
            let mut dx = vec![0.0; self.n];
            self.rhs(t, x, &mut dx)?;
            let block = self.block.as_ref().expect("checked above");
            out[..rows].copy_from_slice(block.multipliers());
            at = rows;
        }
        if self.invariants.is_some() {
            self.eval_invariants(t, x)?;
            let h = self.n_invariants();
            let inv = self.invariants.as_ref().expect("checked above");
            out[at] = norm(&mut inv.buf[..h].iter().copied());
            at += 1;
        }
        if let Some(block) = self.block.as_ref().filter(|b| b.rows() > 0) {
            let m = block.range.len();
            let a = block.a();
            let y = &x[block.range.clone()];
            out[at] = norm(
                &mut (0..block.rows()).map(|i| a[i * m..(i + 1) * m].iter().zip(y).map(|(p, q)| p * q).sum()),
            );
        }
        Ok(())
    }
}

/// The rank of the row-major `rows × n` matrix `a` (singular values above [`RANK_RTOL`] of
/// the largest).
fn rank(a: &[f64], rows: usize, n: usize) -> usize {
    let sv = nalgebra::DMatrix::from_row_slice(rows, n, a).singular_values();
    let smax = sv.iter().fold(0.0f64, |s, v| s.max(*v));
    sv.iter().filter(|v| **v > RANK_RTOL * smax).count()
}

/// Singular values below this fraction of the largest count as zero in an assembly: the
/// constraints may be redundant there (a planar loop closed by a ball joint).
const RANK_RTOL: f64 = 1e-10;

/// The least-norm least-squares solution of the row-major `rows × n` system `a x = b` by the
/// truncated pseudoinverse, so that redundant (but consistent) constraints are met too.
fn pseudo_solve(a: &[f64], rows: usize, n: usize, b: &[f64]) -> Vec<f64> {
    let svd = nalgebra::DMatrix::from_row_slice(rows, n, a).svd(true, true);
    let smax = svd.singular_values.iter().fold(0.0f64, |s, v| s.max(*v));
    let x = svd.solve(&nalgebra::DVector::from_column_slice(b), RANK_RTOL * smax);
    x.map_or_else(|_| vec![0.0; n], |x| x.as_slice().to_vec())
}

/// The columns of the row-major `rows × n` Jacobian `jac` that an assembly moves: every
/// column not `given`, and as many given ones (from the last back) as the constraints need to
/// reach the rank they have over all columns; `None` when that rank is zero.
fn moving_columns(jac: &[f64], rows: usize, n: usize, given: impl Fn(usize) -> bool) -> Option<Vec<usize>> {
    let full = rank(jac, rows, n);
    if full == 0 {
        return None;
    }
    let free: Vec<usize> = (0..n).filter(|&j| !given(j)).collect();
    let order: Vec<usize> = free.iter().rev().copied().chain((0..n).rev().filter(|&j| given(j))).collect();
    // Greedy column pivoting in that order: a column joins when it raises the rank.
    let scale = jac.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(f64::MIN_POSITIVE);
    let mut basis: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut pivots = Vec::new();
    for &j in &order {
        if basis.len() == full {
            break;
        }
        let mut c: Vec<f64> = (0..rows).map(|i| jac[i * n + j]).collect();
        for (p, b) in &basis {
            let f = c[*p] / b[*p];
            for (x, y) in c.iter_mut().zip(b) {
                *x -= f * y;
            }
        }
        let (p, v) =
            c.iter().enumerate().fold((0, 0.0f64), |b, (i, x)| if x.abs() > b.1 { (i, x.abs()) } else { b });
        if v > 1e-10 * scale {
            basis.push((p, c));
            pivots.push(j);
        }
    }
    let mut moving = free;
    moving.extend(pivots.into_iter().filter(|&j| given(j)));
    moving.sort_unstable();
    Some(moving)
}
