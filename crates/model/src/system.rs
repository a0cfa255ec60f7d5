//! [`OdeSystem`]: the right-hand side the solvers integrate. Models and closed loops
//! compiled by any [`Backend`](crate::Backend) implement it, and so can hand-written systems.

use crate::error::ModelError;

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
}
