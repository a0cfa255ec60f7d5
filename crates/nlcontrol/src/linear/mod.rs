//! Linear tools: Jacobian linearization at an operating point (symbolic or numeric),
//! controllability and observability matrices, eigenvalues and characteristic polynomials, pole
//! placement and the continuous-time LQR.

mod lqr;
mod matrices;
mod poles;

use nalgebra::DMatrix;
use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::error::NlError;
use crate::system::System;

pub use lqr::{Lqr, care_residual, lqr};
pub use matrices::{controllability_matrix, eigenvalues, observability_matrix, rank};
pub use poles::{ackermann, characteristic_polynomial, place};

/// `x' = A x + B u`, `y = C x + D u` (deviations from the operating point), symbolic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct LinearModel {
    /// `∂(f + g u)/∂x`.
    pub A: Matrix,
    /// `∂(f + g u)/∂u`.
    pub B: Matrix,
    /// `∂h/∂x`.
    pub C: Matrix,
    /// `∂h/∂u` (zero for `y = h(x)`).
    pub D: Matrix,
    /// The operating point `(symbol, value)` for states and inputs.
    pub point: Vec<(Expr, Expr)>,
}

/// The numeric `A, B, C, D`.
#[derive(Clone, Debug, PartialEq)]
#[allow(non_snake_case)]
pub struct NumericLinearModel {
    /// State matrix.
    pub A: DMatrix<f64>,
    /// Input matrix.
    pub B: DMatrix<f64>,
    /// Output matrix.
    pub C: DMatrix<f64>,
    /// Feedthrough.
    pub D: DMatrix<f64>,
}

/// Linearizes at `point` (states and inputs not listed are 0), symbolically.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_nlcontrol::{linearize, make_system};
/// let [x, u] = ["x", "u"].map(Expr::symbol);
/// let sys = make_system().states(&[x]).inputs(&[u]).full_f(&[x.sin() + u]).h(&[x]).build().unwrap();
/// let lin = linearize(&sys, &[]);
/// assert_eq!(lin.A[(0, 0)], Expr::one());
/// ```
pub fn linearize(sys: &System, point: &[(Expr, Expr)]) -> LinearModel {
    let at: Vec<(Expr, Expr)> = sys
        .x()
        .iter()
        .chain(sys.u())
        .map(|&s| (s, point.iter().find(|(k, _)| *k == s).map_or(Expr::zero(), |(_, v)| *v)))
        .collect();
    let rhs = sys.rhs();
    let sub = |m: Matrix| m.map(|e| e.subs(&at).expand());
    let (p, m) = (sys.h().len(), sys.m());
    LinearModel {
        A: sub(Matrix::jacobian(&rhs, sys.x())),
        B: sub(Matrix::jacobian(&rhs, sys.u())),
        C: sub(Matrix::jacobian(sys.h(), sys.x())),
        D: Matrix::zeros(p, m),
        point: at,
    }
}

impl LinearModel {
    /// The numeric matrices with every remaining symbol given a value.
    ///
    /// # Errors
    /// [`NlError::Cas`] naming an unbound symbol.
    pub fn numeric(&self, values: &[(Expr, f64)]) -> Result<NumericLinearModel, NlError> {
        let ev = |m: &Matrix| -> Result<DMatrix<f64>, NlError> { Ok(m.eval_nalgebra(values)?) };
        Ok(NumericLinearModel { A: ev(&self.A)?, B: ev(&self.B)?, C: ev(&self.C)?, D: ev(&self.D)? })
    }
}
