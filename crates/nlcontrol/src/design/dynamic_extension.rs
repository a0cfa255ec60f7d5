//! Dynamic extension: integrators are added on input channels until the decoupling matrix of
//! the extended system has full row rank, so that input–output linearization applies.
//!
//! The search places one integrator on each input of a subset (smallest subsets first, up to
//! `n` rounds) on the original input channels; an input transformation `u = β(x) ũ` before the
//! delay, which the general algorithm of Descusse and Moog may need, is not searched, and the
//! error says when no placement works.

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions, DesignRegistration, fresh_symbols};
use crate::error::NlError;
use crate::system::{System, make_system};
use crate::zero_test::ZeroTest;

/// The extended system and what was added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicExtension {
    /// Integrator states added (each equal to an original input).
    pub added_states: Vec<Expr>,
    /// Which original input each added state replaces.
    pub delayed_inputs: Vec<Expr>,
    /// The extended system (inputs: the new integrator inputs, then the undelayed originals).
    pub extended: Box<System>,
    /// Vector relative degree of the extended system.
    pub r: Vec<usize>,
}

/// One integrator on each input in `which`: `u_j = ζ_j`, `ζ_j' = w_j`.
fn extend(sys: &System, which: &[usize], round: usize) -> Result<(System, Vec<Expr>), NlError> {
    let zeta = fresh_symbols(sys, &format!("zeta{round}_"), which.len());
    let w = fresh_symbols(sys, &format!("w{round}_"), which.len());
    let n = sys.n();
    let g = sys.g_columns();
    let mut f: Vec<Expr> = sys.f().to_vec();
    for (k, &j) in which.iter().enumerate() {
        for (fi, gij) in f.iter_mut().zip(&g[j]) {
            *fi = *fi + *gij * zeta[k];
        }
    }
    f.extend(std::iter::repeat_n(Expr::zero(), which.len()));
    let ne = n + which.len();
    let mut cols: Vec<Vec<Expr>> = Vec::new();
    let mut inputs = Vec::new();
    for (k, _) in which.iter().enumerate() {
        let mut c = vec![Expr::zero(); ne];
        c[n + k] = Expr::one();
        cols.push(c);
        inputs.push(w[k]);
    }
    for (j, gj) in g.iter().enumerate() {
        if !which.contains(&j) {
            let mut c = gj.clone();
            c.extend(std::iter::repeat_n(Expr::zero(), which.len()));
            cols.push(c);
            inputs.push(sys.u()[j]);
        }
    }
    let gm = Matrix::from_fn(ne, cols.len(), |i, j| cols[j][i]);
    let mut x = sys.x().to_vec();
    x.extend(&zeta);
    let names: Vec<&str> = sys.y().iter().map(String::as_str).collect();
    let ext = make_system()
        .states(&x)
        .inputs(&inputs)
        .output_names(&names)
        .parameters(sys.theta())
        .constants(sys.constants())
        .f(&f)
        .g(gm)
        .h(sys.h())
        .build()?;
    Ok((ext, zeta))
}

/// All subsets of `0..m` with `k` elements, in lexicographic order.
fn subsets(m: usize, k: usize) -> Vec<Vec<usize>> {
    if k == 0 {
        return vec![vec![]];
    }
    if m < k {
        return vec![];
    }
    let mut out = subsets(m - 1, k);
    for mut s in subsets(m - 1, k - 1) {
        s.push(m - 1);
        out.push(s);
    }
    out.sort();
    out
}

/// Extends until the decoupling matrix has full row rank.
///
/// # Errors
/// [`NlError::NotApplicable`] when no integrator placement works within `n` rounds.
pub fn dynamic_extension(sys: &System, zt: &dyn ZeroTest) -> Result<DynamicExtension, NlError> {
    let mut current = sys.clone();
    let mut added = Vec::new();
    let mut delayed = Vec::new();
    for round in 0..=sys.n() {
        let dec = current.decoupling(zt);
        if let Ok(d) = &dec
            && d.rank == current.h().len()
        {
            if round == 0 {
                return Err(NlError::NotApplicable {
                    method: "dynamic_extension".into(),
                    reason: "the decoupling matrix already has full row rank".into(),
                });
            }
            return Ok(DynamicExtension {
                added_states: added,
                delayed_inputs: delayed,
                extended: Box::new(current),
                r: d.r.clone(),
            });
        }
        // Prefer placements after which the rank is full; otherwise the one raising it most.
        let m = current.m();
        let mut best: Option<(usize, System, Vec<Expr>, Vec<Expr>)> = None;
        'search: for k in 1..=m {
            for s in subsets(m, k) {
                let (ext, zeta) = extend(&current, &s, round)?;
                let rank = ext.decoupling(zt).map_or(0, |d| d.rank);
                if best.as_ref().is_none_or(|b| rank > b.0) {
                    let ins = s.iter().map(|&j| current.u()[j]).collect();
                    let full = rank == ext.h().len();
                    best = Some((rank, ext, zeta, ins));
                    if full {
                        break 'search;
                    }
                }
            }
        }
        let Some((_, ext, zeta, ins)) = best else { break };
        added.extend(zeta);
        delayed.extend(ins);
        current = ext;
    }
    Err(NlError::NotApplicable {
        method: "dynamic_extension".into(),
        reason: "no placement of integrators on the input channels gives a nonsingular decoupling matrix"
            .into(),
    })
}

struct DynExt;

impl Design for DynExt {
    fn name(&self) -> &'static str {
        "dynamic_extension"
    }
    fn description(&self) -> &'static str {
        "dynamic extension: integrators on input channels until the decoupling matrix has full rank"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        dynamic_extension(sys, zt).map(Analysis::DynamicExtension)
    }
}

inventory::submit! { DesignRegistration { name: "dynamic_extension", constructor: || Box::new(DynExt) } }
