//! Right inversion by Singh's algorithm (an extension of Hirschorn's): outputs are
//! differentiated until an input appears; rows of the decoupling matrix that depend on the rows
//! already kept are row-reduced away, and the resulting input-free combinations are
//! differentiated further. The result is the paper's `SinghResults[D, c, K, z]`: `z = c + D u`
//! with `z = K Y` linear in the output derivatives `Y`, and the tracking control is
//! `u = D^◇ (z − c)`.
//!
//! Every relation is carried as `ζ(x, Y) = φ(x, Y) + D(x, Y) u` along trajectories, where `Y`
//! are symbols for the output derivatives `y_i^{(k)}`; differentiating in time maps
//! `y_i^{(k)} ↦ y_i^{(k+1)}`.
//!
//! Hirschorn's algorithm is implemented as the special case in which no reduction is needed:
//! the decoupling matrix at the relative degrees already has full row rank (otherwise the error
//! names the dependent outputs and points to Singh's algorithm).

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::io_linearize::{PseudoInverse, SYMBOLIC_INVERSE_LIMIT};
use crate::design::{Design, DesignOptions};
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::ZeroTest;

/// The paper's `SinghResults[D, c, K, z]` plus the symbols and the law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct InversionResults {
    /// `"singh"` or `"hirschorn"`.
    pub method: String,
    /// The final decoupling matrix (full row rank).
    pub D: Matrix,
    /// Drift terms.
    pub c: Vec<Expr>,
    /// `z = K Y`, `K = ∂z/∂Y`.
    pub K: Matrix,
    /// The left-hand sides `z`, in the output-derivative symbols.
    pub z: Vec<Expr>,
    /// The output-derivative symbols `Y` (columns of `K`), named `<output>_d<k>`.
    pub y_derivatives: Vec<Expr>,
    /// The output each row of `D` came from.
    pub row_outputs: Vec<String>,
    /// Outputs that could not be resolved within `n` differentiations (the system is not
    /// right-invertible with respect to them).
    pub unresolved: Vec<String>,
    /// How the inverse enters `u`.
    pub inverse: PseudoInverse,
    /// `u = D^◇ (z − c)` when formed symbolically.
    pub law: Option<Vec<Expr>>,
}

/// One relation `ζ = φ + D u`, remembered with the output it came from.
#[derive(Clone)]
struct Relation {
    zeta: Expr,
    phi: Expr,
    d: Vec<Expr>,
    output: usize,
}

/// The output-derivative symbols `y_i^{(k)}`, created on demand.
struct YSymbols {
    table: Vec<Vec<Expr>>,
}

impl YSymbols {
    fn new(sys: &System, depth: usize) -> YSymbols {
        let taken: Vec<String> = sys
            .x()
            .iter()
            .chain(sys.u())
            .chain(sys.theta())
            .chain(sys.constants())
            .map(|e| e.to_string())
            .collect();
        let mut names: Vec<String> = sys.y().to_vec();
        for nm in &mut names {
            while (0..=depth).any(|k| taken.contains(&format!("{nm}_d{k}"))) {
                nm.push('_');
            }
        }
        let table = names
            .iter()
            .map(|nm| (0..=depth).map(|k| Expr::symbol(&format!("{nm}_d{k}"))).collect())
            .collect();
        YSymbols { table }
    }

    fn all(&self) -> Vec<Expr> {
        self.table.iter().flatten().copied().collect()
    }

    /// `d/dt` of the `Y`-dependence: `Σ ∂e/∂y_i^{(k)} · y_i^{(k+1)}`.
    fn time_derivative(&self, e: Expr) -> Expr {
        let mut terms = Vec::new();
        for row in &self.table {
            for k in 0..row.len() - 1 {
                let d = e.diff(row[k]);
                if !d.is_zero() {
                    terms.push(d * row[k + 1]);
                }
            }
        }
        Expr::add_all(terms)
    }
}

/// Differentiates an input-free relation `ζ = φ`.
fn differentiate(
    sys: &System,
    ys: &YSymbols,
    zeta: Expr,
    phi: Expr,
    output: usize,
) -> Result<Relation, NlError> {
    let x = sys.x();
    // ∂(φ − ζ)/∂x as a row, times f (its one entry) and times g (the new row of D).
    let diff = Matrix::jacobian(&[phi], x).sub(&Matrix::jacobian(&[zeta], x))?;
    let along_f = Expr::add_all(diff.mul_vec(sys.f())?);
    Ok(Relation {
        zeta: ys.time_derivative(zeta),
        phi: along_f + ys.time_derivative(phi),
        d: diff.mul(sys.g())?.into_vec(),
        output,
    })
}

/// Solves `kᵀ S = d` for a row `d` in the row space of `S` (`S` of full row rank):
/// `kᵀ = d Sᵀ (S Sᵀ)⁻¹`.
fn combination(sel: &Matrix, d: &[Expr], zt: &dyn ZeroTest) -> Result<Vec<Expr>, NlError> {
    let inv = sel.mul(&sel.transpose())?.inverse_with(|e| zt.is_zero(e))?;
    let ds = sel.mul_vec(d)?;
    Ok(inv.transpose().mul_vec(&ds)?)
}

fn invert(sys: &System, zt: &dyn ZeroTest, allow_reduction: bool) -> Result<InversionResults, NlError> {
    let n = sys.n();
    let ys = YSymbols::new(sys, n + 1);
    let mut pending: Vec<(Expr, Expr, usize)> =
        sys.h().iter().enumerate().map(|(i, &h)| (ys.table[i][0], h, i)).collect();
    let m = sys.m();
    let mut kept: Vec<Relation> = Vec::new();
    // The rows `d` of `kept`, as the decoupling matrix so far.
    let mut kept_d = Matrix::zeros(0, m);
    for _step in 0..n {
        if pending.is_empty() {
            break;
        }
        let mut next = Vec::new();
        for (zeta, phi, out) in pending.drain(..) {
            let rel = differentiate(sys, &ys, zeta, phi, out)?;
            if rel.d.iter().all(|&e| zt.is_zero(e)) {
                next.push((rel.zeta, rel.phi, out));
                continue;
            }
            let rows = kept_d.vstack(&Matrix::row(&rel.d))?;
            if zt.rank(&rows) == rows.rows() {
                kept.push(rel);
                kept_d = rows;
                continue;
            }
            if !allow_reduction {
                let mut involved: Vec<String> = kept.iter().map(|r| sys.y()[r.output].clone()).collect();
                involved.push(sys.y()[out].clone());
                return Err(NlError::SingularDecoupling {
                    rank: kept_d.rows(),
                    outputs: sys.h().len(),
                    involved,
                });
            }
            // Row-reduce: the dependent combination is input-free and is differentiated again.
            let k = combination(&kept_d, &rel.d, zt)?;
            let zeta = rel.zeta - Expr::add_all(k.iter().zip(&kept).map(|(&ki, r)| ki * r.zeta));
            let phi = rel.phi - Expr::add_all(k.iter().zip(&kept).map(|(&ki, r)| ki * r.phi));
            if zt.is_zero(zeta - phi) {
                continue;
            }
            next.push((zeta, phi, out));
        }
        pending = next;
    }
    let unresolved: Vec<String> = pending.iter().map(|(_, _, o)| sys.y()[*o].clone()).collect();
    let q = kept.len();
    let c: Vec<Expr> = kept.iter().map(|r| r.phi).collect();
    let z: Vec<Expr> = kept.iter().map(|r| r.zeta).collect();
    let yall = ys.all();
    let used: Vec<Expr> = yall.iter().copied().filter(|s| z.iter().any(|e| e.depends_on(*s))).collect();
    let k = Matrix::jacobian(&z, &used);
    let rhs: Vec<Expr> = z.iter().zip(&c).map(|(&a, &b)| a - b).collect();
    let is_zero = |e: Expr| zt.is_zero(e);
    let (kind, law) = if q == 0 || q > SYMBOLIC_INVERSE_LIMIT {
        (PseudoInverse::NumericAtRunTime, None)
    } else if q == m {
        (PseudoInverse::Inverse, Some(kept_d.inverse_with(is_zero)?.mul_vec(&rhs)?))
    } else {
        let dt = kept_d.transpose();
        let pinv = dt.mul(&kept_d.mul(&dt)?.inverse_with(is_zero)?)?;
        (PseudoInverse::LeastNorm, Some(pinv.mul_vec(&rhs)?))
    };
    Ok(InversionResults {
        method: if allow_reduction { "singh" } else { "hirschorn" }.into(),
        D: kept_d,
        c,
        K: k,
        z,
        y_derivatives: used,
        row_outputs: kept.iter().map(|r| sys.y()[r.output].clone()).collect(),
        unresolved,
        inverse: kind,
        law,
    })
}

/// Singh's inversion algorithm.
///
/// # Errors
/// [`NlError::Numeric`] if a symbolic inverse fails.
pub fn singh(sys: &System, zt: &dyn ZeroTest) -> Result<InversionResults, NlError> {
    invert(sys, zt, true)
}

/// Hirschorn's inversion (no row reduction).
///
/// # Errors
/// [`NlError::SingularDecoupling`] when a reduction would be needed.
pub fn hirschorn(sys: &System, zt: &dyn ZeroTest) -> Result<InversionResults, NlError> {
    invert(sys, zt, false)
}

struct Singh;
struct Hirschorn;

impl Design for Singh {
    fn name(&self) -> &'static str {
        "singh"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&[])
    }
    fn description(&self) -> &'static str {
        "Singh's right inverse: row-reduces a singular decoupling matrix and differentiates further"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        singh(sys, zt).map(Analysis::Inversion)
    }
}

impl Design for Hirschorn {
    fn name(&self) -> &'static str {
        "hirschorn"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&[])
    }
    fn description(&self) -> &'static str {
        "Hirschorn's right inverse (decoupling matrix of full row rank at the relative degrees)"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        hirschorn(sys, zt).map(Analysis::Inversion)
    }
}

crate::register_design!(Singh);
crate::register_design!(Hirschorn);
