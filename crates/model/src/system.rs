//! [`OdeSystem`]: the right-hand side the solvers integrate. Models and closed loops
//! compiled by any [`Backend`](crate::Backend) implement it, and so can hand-written systems.

use crate::error::ModelError;
use crate::trajectory::Trajectory;

/// An explicit ODE `x' = f(t, x)` as the solvers see it.
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;

    /// Writes `f(t, x)` into `dx`.
    ///
    /// # Errors
    /// Whatever the evaluation reports (a singular mass matrix, a rank-deficient law, …).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError>;

    /// Writes `∂f/∂x` (row-major, `dim²`) and `∂f/∂t` (`dim`) and returns `true`, or returns
    /// `false` when no analytic Jacobian is available (the stiff solver then uses finite
    /// differences).
    ///
    /// # Errors
    /// As [`OdeSystem::rhs`].
    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dfdx: &mut [f64],
        dfdt: &mut [f64],
    ) -> Result<bool, ModelError> {
        let _ = (t, x, dfdx, dfdt);
        Ok(false)
    }

    /// Names of the states, for messages and output files.
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }

    /// Moves `x` back onto the system's constraints (closed loops, rolling), if it has any,
    /// and returns whether `x` changed. The solvers call it after every accepted step (and
    /// evaluate the derivative again where it did); a system without constraints leaves `x`
    /// alone.
    ///
    /// # Errors
    /// A projection that fails (constraints that lost rank), with its cause.
    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, ModelError> {
        let _ = (t, x);
        Ok(false)
    }

    /// Names of the quantities [`OdeSystem::outputs`] computes besides the states (a
    /// constrained system's multipliers and constraint residuals); none by default.
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Writes the quantities named by [`OdeSystem::output_names`] at `(t, x)` into `out`.
    ///
    /// # Errors
    /// As [`OdeSystem::rhs`].
    fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        let _ = (t, x, out);
        Ok(())
    }
}

/// `tr` with the columns of [`OdeSystem::outputs`] appended, evaluated at every recorded
/// point; `tr` itself when the system has none.
///
/// # Errors
/// An evaluation failure at a recorded point.
pub fn with_outputs(sys: &mut dyn OdeSystem, tr: &Trajectory) -> Result<Trajectory, ModelError> {
    let extra = sys.output_names();
    if extra.is_empty() {
        return Ok(tr.clone());
    }
    let mut names = tr.names().to_vec();
    names.extend(extra.iter().cloned());
    let mut out = Trajectory::new(names);
    let n = tr.names().len();
    let mut row = vec![0.0; n + extra.len()];
    for k in 0..tr.len() {
        let x = tr.state(k).unwrap_or(&[]);
        row[..n].copy_from_slice(x);
        sys.outputs(tr.times()[k], x, &mut row[n..])?;
        out.push(tr.times()[k], &row);
    }
    out.stats = tr.stats.clone();
    out.event = tr.event.clone();
    Ok(out)
}
