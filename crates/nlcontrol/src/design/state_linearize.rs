//! Exact state linearization of a single-input system (Isidori §4.2): an output `λ(x)` of
//! relative degree `n` exists iff `{g, ad_f g, …, ad_f^{n−1} g}` has rank `n` and
//! `Δ = span{g, …, ad_f^{n−2} g}` is involutive; `dλ` then annihilates `Δ`, and
//! `u = (v − L_f^n λ)/(L_g L_f^{n−1} λ)` turns `z = (λ, L_f λ, …, L_f^{n−1} λ)` into a chain
//! of integrators.
//!
//! Those conditions decide existence first. `λ` is then searched for: the system's outputs and
//! the state coordinates are tried, then a polynomial ansatz `λ = Σ c_α x^α` of total degree
//! `1, 2, …, d` in the states (`d` from [`DesignOptions::order`], default
//! [`DEFAULT_ANSATZ_DEGREE`]), then the same with the function terms of the states in `f` and
//! `g` added (`sin(x2)`, …); the conditions `L_{ad_f^k g} λ ≡ 0` (`k ≤ n − 2`) are linear
//! equations in the `c_α` solved exactly (see the `ansatz` module for terms that are not
//! polynomial in the states). Every candidate is checked with the zero test,
//! `dλ·Δ ≡ 0` and `dλ·ad_f^{n−1} g ≢ 0`, so a returned `λ` is always correct; when none is
//! found the error says which search was done.

mod ansatz;

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions, fresh_symbols};
use crate::error::NlError;
use crate::geometry::{controllability_distribution, feedback_linearizable, lie_derivative, lie_derivatives};
use crate::system::System;
use crate::zero_test::ZeroTest;

/// Highest total degree of the polynomial ansatz when [`DesignOptions::order`] is not set.
pub const DEFAULT_ANSATZ_DEGREE: usize = 4;

/// Largest number of unknown coefficients the ansatz is allowed; higher degrees are skipped.
pub const MAX_ANSATZ_TERMS: usize = 400;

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
    /// How `λ` was found: `"output y1"`, `"state x2"`, `"polynomial ansatz of degree 2 (9
    /// terms)"` or `"ansatz of degree 1 with sin(x2), cos(x2) (4 terms)"` (function terms of `f`
    /// and `g` added to the monomials).
    #[serde(default)]
    pub found_by: String,
}

/// Finds a linearizing output and the linearizing law, the polynomial ansatz going up to
/// [`DEFAULT_ANSATZ_DEGREE`].
///
/// # Errors
/// As [`state_linearize_with_degree`].
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, Matrix};
/// use poincare_nlcontrol::{Generic, make_system, state_linearize};
/// // z = (x1 + x2², x2) turns this system into z1' = z2, z2' = u.
/// let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2 - 2 * x2 * u, u]).build().unwrap();
/// let sl = state_linearize(&sys, &Generic::default()).unwrap();
/// assert_eq!(sl.output, x1 + x2.powi(2));
/// ```
pub fn state_linearize(sys: &System, zt: &dyn ZeroTest) -> Result<StateLinearization, NlError> {
    state_linearize_with_degree(sys, DEFAULT_ANSATZ_DEGREE, zt)
}

/// Finds a linearizing output and the linearizing law; the polynomial ansatz goes up to total
/// degree `max_degree` in the states (at most [`MAX_ANSATZ_TERMS`] coefficients).
///
/// # Errors
/// [`NlError::NotApplicable`] for several inputs, when the Hunt–Su–Meyer conditions fail, or
/// when neither an output, a state nor a polynomial of degree `≤ max_degree` works (the reason
/// names the search done); [`NlError::Cas`] when `b` is zero in the canonical form.
pub fn state_linearize_with_degree(
    sys: &System,
    max_degree: usize,
    zt: &dyn ZeroTest,
) -> Result<StateLinearization, NlError> {
    let na = |reason: String| NlError::NotApplicable { method: "state_linearize".into(), reason };
    if sys.m() != 1 {
        return Err(na("exact state linearization is implemented for single-input systems".into()));
    }
    let (f, x, g) = (sys.f(), sys.x(), sys.g());
    if !feedback_linearizable(f, g, x, zt)? {
        return Err(na(
            "the controllability distribution is not of rank n with an involutive (n-1)-part".into()
        ));
    }
    let n = sys.n();
    let dist = controllability_distribution(f, g, x)?;
    // dλ along every field: zero along Δ (the first n − 1 columns), not along ad_f^{n−1} g.
    let works = |lambda: Expr| {
        let Ok(along) = Matrix::jacobian(&[lambda], x).mul(&dist) else { return false };
        let Some((last, delta)) = along.as_slice().split_last() else { return false };
        delta.iter().all(|&e| zt.is_zero(e)) && !zt.is_zero(*last)
    };
    let delta = dist.columns(0, n.saturating_sub(1))?;
    let named = sys.y().iter().map(|y| format!("output {y}")).zip(sys.h().iter().copied());
    let states = x.iter().map(|s| (format!("state {s}"), *s));
    if let Some((how, lambda)) = named.chain(states).find(|&(_, l)| works(l)) {
        return law(sys, lambda, how);
    }
    let mut fg: Vec<Expr> = f.to_vec();
    fg.extend(g.as_slice());
    let functions = ansatz::function_terms(&fg, x);
    let listed: Vec<String> = functions.iter().map(Expr::to_string).collect();
    // Polynomials first, so that polynomial outputs are preferred; then with function terms.
    let mut tried = 0;
    for (pass, extra) in [&[][..], &functions[..]].into_iter().enumerate() {
        if pass == 1 && extra.is_empty() {
            continue;
        }
        for degree in 1..=max_degree {
            let terms = ansatz::monomial_count(n, degree) + extra.len();
            if terms > MAX_ANSATZ_TERMS {
                break;
            }
            tried = tried.max(degree);
            let mut basis = ansatz::monomials(x, degree);
            basis.extend(extra);
            for lambda in ansatz::annihilating_combinations(&basis, &delta, x, zt)? {
                if works(lambda) {
                    let how = if extra.is_empty() {
                        format!("polynomial ansatz of degree {degree} ({terms} terms)")
                    } else {
                        format!("ansatz of degree {degree} with {} ({terms} terms)", listed.join(", "))
                    };
                    return law(sys, lambda, how);
                }
            }
        }
    }
    let skipped = if tried < max_degree {
        format!(" (degree {} and above skipped: more than {MAX_ANSATZ_TERMS} coefficients)", tried + 1)
    } else {
        String::new()
    };
    let plus = if listed.is_empty() {
        String::new()
    } else {
        format!(" plus a combination of {}", listed.join(", "))
    };
    Err(na(format!(
        "the system is feedback linearizable, but neither an output, a state coordinate nor a polynomial \
         in the states of total degree <= {tried}{skipped}{plus} satisfies L_(ad_f^k g) lambda = 0 for \
         k <= n-2 with L_(ad_f^(n-1) g) lambda != 0 (terms not polynomial in the states were treated as \
         independent monomials); a larger degree bound (DesignOptions::order) may find one"
    )))
}

/// The coordinates and the law for a linearizing output `λ`.
fn law(sys: &System, lambda: Expr, found_by: String) -> Result<StateLinearization, NlError> {
    let (n, x, f) = (sys.n(), sys.x(), sys.f());
    let transform = lie_derivatives(f, lambda, x, n);
    let a = transform[n];
    let b = lie_derivative(&sys.g().col_vec(0).unwrap_or_default(), transform[n - 1], x, 1);
    let v = fresh_symbols(sys, "v", 1)[0];
    let law = (v - a).try_div(b)?;
    Ok(StateLinearization { output: lambda, transform: transform[..n].to_vec(), a, b, v, law, found_by })
}

struct StateLin;

impl Design for StateLin {
    fn name(&self) -> &'static str {
        "state_linearize"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["order"])
    }
    fn description(&self) -> &'static str {
        "exact state linearization of a single-input system via the controllability distribution"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        state_linearize_with_degree(sys, opts.order.unwrap_or(DEFAULT_ANSATZ_DEGREE), zt)
            .map(Analysis::StateLinearization)
    }
}

crate::register_design!(StateLin);
