//! The paper's `BuildSubRules[sys, vectorrelativedegree, thetarule]`: substitution rules that
//! write the outputs and their derivatives below the relative degree as functions of the state,
//! with the uncertain parameters replaced by their estimates. The adaptive designs build the
//! same expressions for their tracking errors ([`crate::adaptive::AdaptiveTracking::y_derivatives`]).

use poincare_cas::Expr;

use crate::adaptive::parameters::{Monomial, split_monomials};
use crate::adaptive::tracking::AdaptiveTracking;
use crate::error::NlError;
use crate::geometry::lie_derivatives;
use crate::system::System;

const METHOD: &str = "build_sub_rules";

/// Substitution rules `y_i^(j) ↦ L_f^j h_i(x; θ)` for `j = 0..r_i−1` (the paper's
/// `BuildSubRules`), with the parameter rules `theta_rule` applied (the paper's
/// `thetarule = Thread[{p, p^2} -> {thetabar1, thetabar2}]`).
///
/// The symbol of `y_i^(j)` is `<output>_d<j>` (`y1_d0`, `y1_d1`, …, as in the inversion
/// results), with `_` appended to the output name while it would clash with a symbol of the
/// system. `L_f^j h_i` is `y_i^(j)` along every input when `L_g L_f^k h_i = 0` for `k < j`, so
/// for `r` at most the vector relative degree the rules are exact; for a robust relative degree
/// (approximate tracking) they are the derivatives with the neglected input terms dropped,
/// which is how [`crate::adaptive::approximate_adaptive_tracking`] uses them.
///
/// Each rule of `theta_rule` maps a monomial of the system's parameters (`p`, `p^2`, `p*q`) to
/// its replacement. Every derivative is split into parameter monomials (the parameters must
/// enter polynomially when rules are given); a monomial with a rule of its own takes it, as in
/// the paper where `p^2 → thetabar2` wins over `p → thetabar1`; otherwise a monomial all of whose
/// parameters have rules of their own becomes the product of their replacements (`p^3 ↦
/// thetabar1^3`); any other monomial stays as it is. Without rules the derivatives are returned
/// unchanged, and the parameters may enter in any way.
///
/// # Errors
/// [`NlError::Dimension`] when `r` has not one entry per output; [`NlError::NotApplicable`] for
/// an entry of `r` that is zero or above the state dimension, for a rule whose left-hand side is
/// not a monomial of the parameters, and (with rules) for a parameter that enters a derivative
/// other than polynomially (naming it and the term).
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::make_system;
/// use poincare_nlcontrol::adaptive::build_sub_rules;
/// // x1' = x2 + p x1, x2' = p^2 x2 + u, y = x1: y' = x2 + p x1.
/// let [x1, x2, u, p, tb1, tb2] = ["x1", "x2", "u", "p", "thetabar1", "thetabar2"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[p])
///     .full_f(&[x2 + p * x1, p.powi(2) * x2 + u]).h(&[x1]).build().unwrap();
/// let rules = build_sub_rules(&sys, &[2], &[(p, tb1), (p.powi(2), tb2)]).unwrap();
/// assert_eq!(rules, vec![(Expr::symbol("y1_d0"), x1), (Expr::symbol("y1_d1"), x2 + tb1 * x1)]);
/// ```
pub fn build_sub_rules(
    sys: &System,
    r: &[usize],
    theta_rule: &[(Expr, Expr)],
) -> Result<Vec<(Expr, Expr)>, NlError> {
    let p = sys.h().len();
    if r.len() != p {
        return Err(NlError::Dimension {
            what: "relative degrees (one per output)".into(),
            expected: p,
            got: r.len(),
        });
    }
    let na = |reason: String| NlError::NotApplicable { method: METHOD.into(), reason };
    let theta = sys.theta();
    let rules: Vec<(Monomial, Expr)> = theta_rule
        .iter()
        .map(|&(lhs, rhs)| match monomial_of(lhs, theta) {
            Some(a) => Ok((a, rhs)),
            None => Err(na(format!("the rule's left-hand side `{lhs}` is not a monomial of the parameters"))),
        })
        .collect::<Result<_, _>>()?;
    let used: Vec<String> =
        sys.x().iter().chain(sys.u()).chain(theta).chain(sys.constants()).map(Expr::to_string).collect();
    let mut out = Vec::new();
    for (i, (&h, &ri)) in sys.h().iter().zip(r).enumerate() {
        let name = &sys.y()[i];
        if ri == 0 || ri > sys.n() {
            return Err(na(format!(
                "the relative degree {ri} of output {name} is not between 1 and the state dimension {}",
                sys.n()
            )));
        }
        let mut base = name.clone();
        while (0..ri).any(|j| used.contains(&format!("{base}_d{j}"))) {
            base.push('_');
        }
        let chain = lie_derivatives(sys.f(), h, sys.x(), ri - 1);
        for (j, &d) in chain.iter().enumerate() {
            let value = if rules.is_empty() {
                d
            } else {
                let split = split_monomials(d, theta, METHOD, &format!("derivative {j} of output {name}"))?;
                Expr::add_all(split.iter().map(|(a, &c)| c * replacement(a, &rules, theta)))
            };
            out.push((Expr::symbol(&format!("{base}_d{j}")), value));
        }
    }
    Ok(out)
}

/// The exponent vector of `e` when it is a monomial `θ^α` (coefficient 1, `α ≠ 0`).
fn monomial_of(e: Expr, theta: &[Expr]) -> Option<Monomial> {
    let split = split_monomials(e, theta, METHOD, "a rule").ok()?;
    let mut it = split.into_iter();
    let (a, c) = it.next()?;
    (it.next().is_none() && c == Expr::one() && a.iter().any(|&k| k > 0)).then_some(a)
}

/// What `θ^α` becomes under the rules (see [`build_sub_rules`]).
fn replacement(a: &Monomial, rules: &[(Monomial, Expr)], theta: &[Expr]) -> Expr {
    if let Some((_, rhs)) = rules.iter().find(|(m, _)| m == a) {
        return *rhs;
    }
    let single = |k: usize| {
        rules
            .iter()
            .find(|(m, _)| m.iter().enumerate().all(|(l, &e)| e == u32::from(l == k)))
            .map(|(_, r)| *r)
    };
    let factors: Option<Vec<Expr>> = a
        .iter()
        .enumerate()
        .filter(|&(_, &e)| e > 0)
        .map(|(k, &e)| single(k).map(|r| r.powi(i64::from(e))))
        .collect();
    factors.map_or_else(
        || Expr::mul_all(theta.iter().zip(a).filter(|(_, e)| **e > 0).map(|(&t, &e)| t.powi(i64::from(e)))),
        Expr::mul_all,
    )
}

impl AdaptiveTracking {
    /// The parameter rules of the design, `θ_k ↦ θ̂_k` for every unknown (monomial) `θ_k`: the
    /// paper's `thetarule`, to pass to [`build_sub_rules`].
    pub fn theta_rule(&self) -> Vec<(Expr, Expr)> {
        self.theta.iter().copied().zip(self.estimates.iter().copied()).collect()
    }
}
