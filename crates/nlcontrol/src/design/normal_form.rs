//! Normal coordinates (the paper's `NormalCoordinates`): the output derivatives
//! `ξ = (h_i, L_f h_i, …, L_f^{r_i−1} h_i)` completed by coordinates `η` so that `x ↦ (ξ, η)`
//! is a local diffeomorphism, checked by the rank of its Jacobian at the operating point. `η`
//! is given (state symbols or any expressions of the states, parameters and constants) or
//! chosen among the state coordinates.

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions};
use crate::error::NlError;
use crate::geometry::lie_derivatives;
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

/// The coordinate change `x ↦ (ξ, η)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NormalCoordinates {
    /// Vector relative degree.
    pub r: Vec<usize>,
    /// Output coordinates, grouped by output.
    pub xi: Vec<Expr>,
    /// Complementary coordinates.
    pub eta: Vec<Expr>,
    /// Operating point at which the Jacobian rank was checked (states not listed: 0); empty
    /// when it was checked at a generic state.
    pub point: Vec<(Expr, Expr)>,
    /// Rank of `∂(ξ, η)/∂x` there (generic in the remaining symbols).
    pub jacobian_rank: usize,
    /// Whether the rank is `n`.
    pub local_diffeomorphism: bool,
}

/// The state at the operating point: listed states take their value, the others 0.
pub(crate) fn point_subs(sys: &System, point: &[(Expr, Expr)]) -> Vec<(Expr, Expr)> {
    sys.x()
        .iter()
        .map(|&s| (s, point.iter().find(|(k, _)| *k == s).map_or(Expr::zero(), |(_, v)| *v)))
        .collect()
}

/// Rank of `∂map/∂x` at the operating point; symbols left (parameters) are sampled.
fn rank_at(map: &[Expr], sys: &System, at: &[(Expr, Expr)]) -> usize {
    Generic::default().rank(&Matrix::jacobian(map, sys.x()).subs(at))
}

/// Every symbol of the given `η` must be a state, a parameter or a constant.
fn check_eta(sys: &System, eta: &[Expr]) -> Result<(), NlError> {
    let known: Vec<Expr> = sys.x().iter().chain(sys.theta()).chain(sys.constants()).copied().collect();
    for (i, e) in eta.iter().enumerate() {
        if let Some(s) = e.free_symbols().into_iter().find(|s| !known.contains(s)) {
            return Err(NlError::UnknownSymbol { symbol: s.to_string(), location: format!("eta[{i}]") });
        }
    }
    Ok(())
}

/// Normal coordinates with `η` from `opts.eta` or, when empty, the first state coordinates
/// (in order) that keep the Jacobian at the operating point of full rank (without a given
/// point: at the origin, or at a generic state where the origin admits no completion; the
/// result's `point` is then empty).
///
/// # Errors
/// [`NlError::NoRelativeDegree`]; [`NlError::UnknownSymbol`] when a given `η_i` contains a
/// symbol that is not a state, parameter or constant (an input, say); [`NlError::NotApplicable`]
/// when `Σ r_i > n`, when the given `η` has the wrong size, or when no completion of full rank
/// exists.
pub fn normal_coordinates(
    sys: &System,
    opts: &DesignOptions,
    zt: &dyn ZeroTest,
) -> Result<NormalCoordinates, NlError> {
    let rd = sys.vector_relative_degree(zt);
    let mut r = Vec::new();
    let mut xi = Vec::new();
    for (i, d) in rd.degrees.iter().enumerate() {
        let ri = d.ok_or_else(|| NlError::NoRelativeDegree { output: sys.y()[i].clone(), bound: sys.n() })?;
        xi.extend(lie_derivatives(sys.f(), sys.h()[i], sys.x(), ri - 1));
        r.push(ri);
    }
    let n = sys.n();
    let na = |reason: String| NlError::NotApplicable { method: "normal_coordinates".into(), reason };
    if xi.len() > n {
        return Err(na(format!("the relative degrees add up to {} > n = {n}", xi.len())));
    }
    let mut at = point_subs(sys, &opts.point);
    let eta = if opts.eta.is_empty() {
        let complete = |at: &[(Expr, Expr)]| {
            let mut chosen: Vec<Expr> = Vec::new();
            let mut map = xi.clone();
            for &s in sys.x() {
                if chosen.len() == n - xi.len() {
                    break;
                }
                map.push(s);
                if rank_at(&map, sys, at) == map.len() {
                    chosen.push(s);
                } else {
                    map.pop();
                }
            }
            chosen
        };
        let chosen = complete(&at);
        if chosen.len() == n - xi.len() || !opts.point.is_empty() {
            chosen
        } else {
            // No point was given and the origin is singular for ξ (the bearing's magnetic
            // forces are quadratic in its currents, so their derivatives vanish at zero
            // current): complete at a generic state instead, the coordinates then valid
            // wherever the Jacobian keeps its generic rank.
            at.clear();
            complete(&at)
        }
    } else {
        check_eta(sys, &opts.eta)?;
        opts.eta.clone()
    };
    if eta.len() != n - xi.len() {
        return Err(na(format!("{} complementary coordinates for n - Σr = {}", eta.len(), n - xi.len())));
    }
    let map: Vec<Expr> = xi.iter().chain(&eta).copied().collect();
    let jacobian_rank = rank_at(&map, sys, &at);
    Ok(NormalCoordinates { r, xi, eta, point: at, jacobian_rank, local_diffeomorphism: jacobian_rank == n })
}

struct Normal;

impl Design for Normal {
    fn name(&self) -> &'static str {
        "normal_coordinates"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["point", "eta"])
    }
    fn description(&self) -> &'static str {
        "normal coordinates: output derivatives plus complementary coordinates eta(x) (local diffeomorphism checked)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        normal_coordinates(sys, opts, zt).map(Analysis::NormalCoordinates)
    }
}

crate::register_design!(Normal);
