//! Exact state linearization of a single-input system (Isidori §4.2): an output `λ(x)` of
//! relative degree `n` exists iff `{g, ad_f g, …, ad_f^{n−1} g}` has rank `n` and
//! `Δ = span{g, …, ad_f^{n−2} g}` is involutive; `dλ` then annihilates `Δ`. The candidates
//! tried for `λ` are the system's outputs and the state coordinates; `dλ·Δ ≡ 0` and
//! `dλ·ad_f^{n−1} g ≢ 0` are checked for each, so a returned `λ` is always correct. When
//! the conditions hold but `λ` is none of the candidates (it then solves a PDE the candidates
//! do not cover), the error says so.

use poincare_cas::Expr;
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions, DesignRegistration, fresh_symbols};
use crate::error::NlError;
use crate::geometry::{controllability_distribution, feedback_linearizable, gradient, lie_derivatives};
use crate::symbolic::dot;
use crate::system::System;
use crate::zero_test::ZeroTest;

/// The linearizing output, coordinates and law: with `z = T(x)`, `u = (v − a)/b` gives the
/// chain of integrators `z_1' = z_2, …, z_n' = v`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateLinearization {
    /// The linearizing output `λ(x)`.
    pub output: Expr,
    /// `T(x) = (λ, L_f λ, …, L_f^{n−1} λ)`.
    pub transform: Vec<Expr>,
    /// `a = L_f^n λ`.
    pub a: Expr,
    /// `b = L_g L_f^{n−1} λ`.
    pub b: Expr,
    /// The new input.
    pub v: Expr,
    /// `u = (v − a)/b`.
    pub law: Expr,
}

/// Finds a linearizing output and the linearizing law.
///
/// # Errors
/// [`NlError::NotApplicable`] for several inputs, when the Hunt–Su–Meyer conditions fail, or
/// when no candidate output works.
pub fn state_linearize(sys: &System, zt: &dyn ZeroTest) -> Result<StateLinearization, NlError> {
    let na =
        |reason: &str| NlError::NotApplicable { method: "state_linearize".into(), reason: reason.into() };
    if sys.m() != 1 {
        return Err(na("exact state linearization is implemented for single-input systems"));
    }
    let (f, x, g) = (sys.f(), sys.x(), sys.g_columns());
    if !feedback_linearizable(f, &g, x, zt) {
        return Err(na("the controllability distribution is not of rank n with an involutive (n-1)-part"));
    }
    let n = sys.n();
    let dist = controllability_distribution(f, &g, x);
    let candidates = sys.h().iter().chain(x.iter()).copied();
    for lambda in candidates {
        let d = gradient(lambda, x);
        let annihilates = dist[..n - 1].iter().all(|v| zt.is_zero(dot(&d, v)));
        if !annihilates || zt.is_zero(dot(&d, &dist[n - 1])) {
            continue;
        }
        let transform = lie_derivatives(f, lambda, x, n);
        let a = transform[n];
        let b = dot(&gradient(transform[n - 1], x), &g[0]);
        let v = fresh_symbols(sys, "v", 1)[0];
        let law = (v - a).try_div(b)?;
        return Ok(StateLinearization { output: lambda, transform: transform[..n].to_vec(), a, b, v, law });
    }
    Err(na("the system is feedback linearizable but no output or state coordinate is a linearizing output"))
}

struct StateLin;

impl Design for StateLin {
    fn name(&self) -> &'static str {
        "state_linearize"
    }
    fn description(&self) -> &'static str {
        "exact state linearization of a single-input system via the controllability distribution"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        state_linearize(sys, zt).map(Analysis::StateLinearization)
    }
}

inventory::submit! { DesignRegistration { name: "state_linearize", constructor: || Box::new(StateLin) } }
