//! Relative degrees, the decoupling matrix and the structural tests, as methods of [`System`].

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::error::NlError;
use crate::geometry;
use crate::system::System;
use crate::zero_test::ZeroTest;

/// Relative degree of every output (`None`: no input reaches that output within `n`
/// derivatives, so it has no finite relative degree).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RelativeDegrees {
    /// Output labels.
    pub outputs: Vec<String>,
    /// `r_i`, or `None` when infinite.
    pub degrees: Vec<Option<usize>>,
    /// The zero test that decided.
    pub zero_test: String,
}

/// The decoupling matrix `D_ij = L_{g_j} L_f^{r_i - 1} h_i` and the drift terms
/// `c_i = L_f^{r_i} h_i`, so that `y_i^{(r_i)} = c_i + D_i u`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct Decoupling {
    /// The vector relative degree.
    pub r: Vec<usize>,
    /// `D`, `p × m`.
    pub D: Matrix,
    /// `c`, length `p`.
    pub c: Vec<Expr>,
    /// Generic rank of `D`.
    pub rank: usize,
    /// The zero test that decided.
    pub zero_test: String,
}

/// The structural tests of the paper (`Controllable`, `Observable`, `Involutive`,
/// `FeedbackLinearizable`) with the ranks behind them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    /// Rank of the controllability distribution.
    pub controllability_rank: usize,
    /// Whether it equals `n`.
    pub controllable: bool,
    /// Rank of the observability codistribution.
    pub observability_rank: usize,
    /// Whether it equals `n`.
    pub observable: bool,
    /// Whether `span{g_1..g_m}` is involutive.
    pub input_distribution_involutive: bool,
    /// Hunt–Su–Meyer conditions.
    pub feedback_linearizable: bool,
    /// The zero test that decided.
    pub zero_test: String,
}

impl System {
    /// `L_f^k h` along the drift.
    pub fn lie_derivative(&self, h: Expr, k: usize) -> Expr {
        geometry::lie_derivative(self.f(), h, self.x(), k)
    }

    /// The row `L_g φ = (L_{g_1} φ, …, L_{g_m} φ)`.
    pub fn lg_row(&self, phi: Expr) -> Vec<Expr> {
        self.lg_rows(&[phi]).into_vec()
    }

    /// The matrix `L_g φ_i` (one row per `φ_i`): `∂φ/∂x · g`, `phis.len() × m`.
    pub fn lg_rows(&self, phis: &[Expr]) -> Matrix {
        // ∂φ/∂x has one column per state and g one row per state (checked by the builder).
        Matrix::jacobian(phis, self.x()).mul(self.g()).unwrap_or_else(|_| Matrix::zeros(phis.len(), self.m()))
    }

    /// Relative degree of the output `i` (0-based): the least `r ≤ n` with
    /// `L_g L_f^{r-1} h_i ≢ 0`, or `None`.
    ///
    /// # Errors
    /// [`NlError::Dimension`] when `i` is not an output index.
    pub fn relative_degree(&self, i: usize, zt: &dyn ZeroTest) -> Result<Option<usize>, NlError> {
        let &h = self.h().get(i).ok_or(NlError::Dimension {
            what: "output index".into(),
            expected: self.h().len(),
            got: i,
        })?;
        let mut phi = h;
        for k in 0..self.n() {
            if self.lg_row(phi).iter().any(|&e| !zt.is_zero(e)) {
                return Ok(Some(k + 1));
            }
            phi = self.lie_derivative(phi, 1);
        }
        Ok(None)
    }

    /// The vector relative degree (the paper's `VectorRelativeDegree`), search bounded by `n`.
    pub fn vector_relative_degree(&self, zt: &dyn ZeroTest) -> RelativeDegrees {
        let degrees = (0..self.h().len()).map(|i| self.relative_degree(i, zt).ok().flatten()).collect();
        RelativeDegrees { outputs: self.y().to_vec(), degrees, zero_test: zt.name().into() }
    }

    /// `D`, `c` and the rank of `D`.
    ///
    /// # Errors
    /// [`NlError::NoRelativeDegree`] naming the first output without a finite relative degree.
    #[allow(non_snake_case)]
    pub fn decoupling(&self, zt: &dyn ZeroTest) -> Result<Decoupling, NlError> {
        let rd = self.vector_relative_degree(zt);
        let mut r = Vec::new();
        let mut phis = Vec::new();
        let mut c = Vec::new();
        for (i, d) in rd.degrees.iter().enumerate() {
            let ri =
                d.ok_or_else(|| NlError::NoRelativeDegree { output: self.y()[i].clone(), bound: self.n() })?;
            let phi = self.lie_derivative(self.h()[i], ri - 1);
            phis.push(phi);
            c.push(self.lie_derivative(phi, 1));
            r.push(ri);
        }
        let D = self.lg_rows(&phis);
        let rank = zt.rank(&D);
        Ok(Decoupling { r, D, c, rank, zero_test: zt.name().into() })
    }

    /// The controllability/observability/involutivity report.
    pub fn structure(&self, zt: &dyn ZeroTest) -> Structure {
        let (f, x, g) = (self.f(), self.x(), self.g());
        // The builder checked the shapes (f and g have one row per state), so these cannot fail.
        let controllability_rank = geometry::controllability_rank(f, g, x, zt).map_or(0, |(r, _)| r);
        let observability_rank = geometry::observability_rank(f, self.h(), x, zt);
        Structure {
            controllability_rank,
            controllable: controllability_rank == self.n(),
            observability_rank,
            observable: observability_rank == self.n(),
            input_distribution_involutive: geometry::involutive(g, x, zt).unwrap_or(false),
            feedback_linearizable: geometry::feedback_linearizable(f, g, x, zt).unwrap_or(false),
            zero_test: zt.name().into(),
        }
    }
}

/// The outputs whose decoupling rows take part in a linear dependency: removing such a row
/// leaves the rank unchanged.
pub fn dependent_outputs(sys: &System, d: &Decoupling, zt: &dyn ZeroTest) -> Vec<String> {
    (0..d.D.rows())
        .filter(|&i| zt.rank(&d.D.without_row(i)) == d.rank)
        .filter_map(|i| sys.y().get(i).cloned())
        .collect()
}
