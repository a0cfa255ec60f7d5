//! Input–output linearization: `u = D⁻¹(v − c)` for a square nonsingular decoupling matrix, the
//! least-norm right inverse `Dᵀ(DDᵀ)⁻¹(v − c)` for a wide one (the paper's `IOLinearize`).

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions, fresh_symbols};
use crate::error::NlError;
use crate::relative_degree::dependent_outputs;
use crate::system::System;
use crate::zero_test::ZeroTest;

/// Largest number of rows of `D` for which the (pseudo)inverse is formed symbolically; beyond,
/// the law keeps `D` and `c` and the inverse is computed numerically at run time (the paper's
/// magnetic-bearing pseudoinverse printed to 3.87 MB).
pub const SYMBOLIC_INVERSE_LIMIT: usize = 3;

/// How the inverse of the decoupling matrix enters the law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PseudoInverse {
    /// Square `D`, symbolic `D⁻¹`.
    Inverse,
    /// Wide `D`, symbolic `Dᵀ(DDᵀ)⁻¹`.
    LeastNorm,
    /// `D` too large: `u = pinv(D)(v − c)` is evaluated numerically at run time.
    NumericAtRunTime,
}

/// The linearizing law; with it, `y_i^{(r_i)} = v_i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct IoLinearization {
    /// Vector relative degree.
    pub r: Vec<usize>,
    /// Decoupling matrix.
    pub D: Matrix,
    /// Drift terms `L_f^{r_i} h_i`.
    pub c: Vec<Expr>,
    /// The new inputs `v`.
    pub v: Vec<Expr>,
    /// How the inverse is formed.
    pub inverse: PseudoInverse,
    /// `u(x, v)` when formed symbolically.
    pub law: Option<Vec<Expr>>,
    /// The zero test used.
    pub zero_test: String,
}

/// Computes the input–output linearizing law.
///
/// # Errors
/// [`NlError::NoRelativeDegree`]; [`NlError::SingularDecoupling`] naming the outputs whose rows
/// are dependent; [`NlError::NotApplicable`] when there are more outputs than inputs.
#[allow(non_snake_case)]
pub fn io_linearize(sys: &System, zt: &dyn ZeroTest) -> Result<IoLinearization, NlError> {
    let dec = sys.decoupling(zt)?;
    let (p, m) = (dec.D.rows(), dec.D.cols());
    if p > m {
        return Err(NlError::NotApplicable {
            method: "io_linearize".into(),
            reason: format!("{p} outputs but only {m} inputs"),
        });
    }
    if dec.rank < p {
        return Err(NlError::SingularDecoupling {
            rank: dec.rank,
            outputs: p,
            involved: dependent_outputs(sys, &dec, zt),
        });
    }
    let v = fresh_symbols(sys, "v", p);
    let rhs: Vec<Expr> = v.iter().zip(&dec.c).map(|(&vi, &ci)| vi - ci).collect();
    let D = &dec.D;
    let is_zero = |e: Expr| zt.is_zero(e);
    let (inverse_kind, law) = if p > SYMBOLIC_INVERSE_LIMIT {
        (PseudoInverse::NumericAtRunTime, None)
    } else if p == m {
        (PseudoInverse::Inverse, Some(D.inverse_with(is_zero)?.mul_vec(&rhs)?))
    } else {
        let Dt = D.transpose();
        let pinv = Dt.mul(&D.mul(&Dt)?.inverse_with(is_zero)?)?;
        (PseudoInverse::LeastNorm, Some(pinv.mul_vec(&rhs)?))
    };
    Ok(IoLinearization {
        r: dec.r,
        D: dec.D,
        c: dec.c,
        v,
        inverse: inverse_kind,
        law,
        zero_test: zt.name().into(),
    })
}

struct IoLinearize;

impl Design for IoLinearize {
    fn name(&self) -> &'static str {
        "io_linearize"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&[])
    }
    fn description(&self) -> &'static str {
        "input-output linearization u = D^-1 (v - c) (least-norm right inverse when D is wide)"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        io_linearize(sys, zt).map(Analysis::IoLinearization)
    }
}

crate::register_design!(IoLinearize);
