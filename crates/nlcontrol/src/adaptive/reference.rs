//! The design with the desired trajectory substituted: `y_d(t)` differentiated in place of the
//! reference symbols, ready for a closed-loop simulation.

use poincare_cas::{Expr, Matrix};

use crate::adaptive::tracking::AdaptiveTracking;
use crate::error::NlError;

impl AdaptiveTracking {
    /// The desired trajectory substituted: `y_d,i(t)` given as expressions of the time `t`
    /// are differentiated `r_i` times and put in place of the `y_d` symbols. The result is in
    /// `t`, `x`, `θ̂` and `u`, ready for a closed-loop simulation.
    ///
    /// # Errors
    /// [`NlError::Dimension`] when `y_d` has not one entry per output.
    pub fn with_reference(&self, yd: &[Expr], t: Expr) -> Result<TrackingLaw, NlError> {
        let rules = reference_rules(&self.y_desired, yd, t)?;
        let sub = |v: &[Expr]| poincare_cas::subs_all(v, &rules);
        Ok(TrackingLaw {
            estimates: self.estimates.clone(),
            decoupling: self.D.clone(),
            drift: self.c.clone(),
            reference: sub(&self.v),
            update: sub(&self.update),
            errors: self.errors.iter().map(|e| sub(e)).collect(),
        })
    }
}

/// `y_d,i^(j) ↦ d^j y_d,i(t)/dt^j`.
pub(crate) fn reference_rules(
    symbols: &[Vec<Expr>],
    yd: &[Expr],
    t: Expr,
) -> Result<Vec<(Expr, Expr)>, NlError> {
    if yd.len() != symbols.len() {
        return Err(NlError::Dimension {
            what: "desired outputs".into(),
            expected: symbols.len(),
            got: yd.len(),
        });
    }
    let mut rules = Vec::new();
    for (syms, &y) in symbols.iter().zip(yd) {
        let mut d = y;
        for &s in syms {
            rules.push((s, d));
            d = d.diff(t);
        }
    }
    Ok(rules)
}

/// The law with the reference substituted (see [`AdaptiveTracking::with_reference`]): `u =
/// decoupling⁺ (reference − drift)`, `θ̂' = update`.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingLaw {
    /// The estimate symbols (the extra states of the closed loop).
    pub estimates: Vec<Expr>,
    /// `D(x, θ̂)`.
    pub decoupling: Matrix,
    /// `c(x, θ̂)`.
    pub drift: Vec<Expr>,
    /// `v(t, x, θ̂)`.
    pub reference: Vec<Expr>,
    /// `θ̂'(t, x, θ̂, u)`.
    pub update: Vec<Expr>,
    /// The tracking errors `e_i^(j)(t, x, θ̂)`.
    pub errors: Vec<Vec<Expr>>,
}
