//! The controlled Van der Pol oscillator of the paper:
//! `x1' = x2`, `x2' = 2 ω ξ (1 − μ x1²) x2 − ω² x1 + u`, `y = x1`.

use poincare_cas::{Expr, Matrix};

use crate::error::NlError;
use crate::system::{System, make_system};

/// The oscillator with symbolic constants `omega`, `xi`, `mu`.
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the validating builder.
///
/// # Example
/// ```
/// let sys = poincare_nlcontrol::models::vanderpol::system().unwrap();
/// assert_eq!((sys.n(), sys.m()), (2, 1));
/// ```
pub fn system() -> Result<System, NlError> {
    let [x1, x2, u, omega, xi, mu] = ["x1", "x2", "u", "omega", "xi", "mu"].map(Expr::symbol);
    let f = [x2, 2 * omega * xi * (1 - mu * x1.powi(2)) * x2 - omega.powi(2) * x1];
    make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .constants(&[omega, xi, mu])
        .f(&f)
        .g(Matrix::column(&[Expr::zero(), Expr::one()]))
        .h(&[x1])
        .build()
}
