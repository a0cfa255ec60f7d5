//! Right inversion by Singh's algorithm (an extension of Hirschorn's): outputs are
//! differentiated until an input appears; rows of the decoupling matrix that depend on the rows
//! already kept are row-reduced away, and the resulting input-free combinations are
//! differentiated further. The result is the seed's `SinghResults[D, c, K, z]`: `z = c + D u`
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
use crate::symbolic::{dot, inverse, mat_mul, mat_vec, matrix_of, transpose};
use crate::system::System;
use crate::zero_test::ZeroTest;

/// The seed's `SinghResults[D, c, K, z]` plus the symbols and the law.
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
fn differentiate(sys: &System, ys: &YSymbols, zeta: Expr, phi: Expr, output: usize) -> Relation {
    let (x, f, gcols) = (sys.x(), sys.f(), sys.g_columns());
    let dphi: Vec<Expr> = Matrix::jacobian(&[phi], x).into_vec();
    let dzeta: Vec<Expr> = Matrix::jacobian(&[zeta], x).into_vec();
    let diff: Vec<Expr> = dphi.iter().zip(&dzeta).map(|(&a, &b)| a - b).collect();
    Relation {
        zeta: ys.time_derivative(zeta),
        phi: dot(&diff, f) + ys.time_derivative(phi),
        d: gcols.iter().map(|g| dot(&diff, g)).collect(),
        output,
    }
}

/// Solves `kᵀ S = d` for a row `d` in the row space of `S` (`S` of full row rank):
/// `kᵀ = d Sᵀ (S Sᵀ)⁻¹`.
fn combination(sel: &[Vec<Expr>], d: &[Expr], zt: &dyn ZeroTest) -> Result<Vec<Expr>, NlError> {
    let m = d.len();
    let sst = mat_mul(sel, &transpose(sel, m));
    let inv = inverse(&sst, zt)?;
    let ds: Vec<Expr> = sel.iter().map(|row| dot(d, row)).collect();
    Ok(mat_vec(&transpose(&inv, sel.len()), &ds))
}

fn invert(sys: &System, zt: &dyn ZeroTest, allow_reduction: bool) -> Result<InversionResults, NlError> {
    let n = sys.n();
    let ys = YSymbols::new(sys, n + 1);
    let mut pending: Vec<(Expr, Expr, usize)> =
        sys.h().iter().enumerate().map(|(i, &h)| (ys.table[i][0], h, i)).collect();
    let mut kept: Vec<Relation> = Vec::new();
    for _step in 0..n {
        if pending.is_empty() {
            break;
        }
        let mut next = Vec::new();
        for (zeta, phi, out) in pending.drain(..) {
            let rel = differentiate(sys, &ys, zeta, phi, out);
            if rel.d.iter().all(|&e| zt.is_zero(e)) {
                next.push((rel.zeta, rel.phi, out));
                continue;
            }
            let mut rows: Vec<Vec<Expr>> = kept.iter().map(|r| r.d.clone()).collect();
            rows.push(rel.d.clone());
            if zt.rank(&rows) == rows.len() {
                kept.push(rel);
                continue;
            }
            if !allow_reduction {
                let mut involved: Vec<String> = kept.iter().map(|r| sys.y()[r.output].clone()).collect();
                involved.push(sys.y()[out].clone());
                return Err(NlError::SingularDecoupling {
                    rank: rows.len() - 1,
                    outputs: sys.h().len(),
                    involved,
                });
            }
            // Row-reduce: the dependent combination is input-free and is differentiated again.
            let sel: Vec<Vec<Expr>> = kept.iter().map(|r| r.d.clone()).collect();
            let k = combination(&sel, &rel.d, zt)?;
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
    let m = sys.m();
    let d_rows: Vec<Vec<Expr>> = kept.iter().map(|r| r.d.clone()).collect();
    let c: Vec<Expr> = kept.iter().map(|r| r.phi).collect();
    let z: Vec<Expr> = kept.iter().map(|r| r.zeta).collect();
    let yall = ys.all();
    let used: Vec<Expr> = yall.iter().copied().filter(|s| z.iter().any(|e| e.depends_on(*s))).collect();
    let k = Matrix::jacobian(&z, &used);
    let rhs: Vec<Expr> = z.iter().zip(&c).map(|(&a, &b)| a - b).collect();
    let (kind, law) = if q == 0 || q > SYMBOLIC_INVERSE_LIMIT {
        (PseudoInverse::NumericAtRunTime, None)
    } else if q == m {
        (PseudoInverse::Inverse, Some(mat_vec(&inverse(&d_rows, zt)?, &rhs)))
    } else {
        let dt = transpose(&d_rows, m);
        let pinv = mat_mul(&dt, &inverse(&mat_mul(&d_rows, &dt), zt)?);
        (PseudoInverse::LeastNorm, Some(mat_vec(&pinv, &rhs)))
    };
    Ok(InversionResults {
        method: if allow_reduction { "singh" } else { "hirschorn" }.into(),
        D: matrix_of(&d_rows, m),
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
    fn description(&self) -> &'static str {
        "Hirschorn's right inverse (decoupling matrix of full row rank at the relative degrees)"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        hirschorn(sys, zt).map(Analysis::Inversion)
    }
}

crate::register_design!(Singh);
crate::register_design!(Hirschorn);
