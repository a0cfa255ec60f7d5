//! The bearing model and its adaptive tracking design.

use std::time::{Duration, Instant};

use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    AdaptiveTracking, TrackingLaw, TrackingOptions, adaptive_tracking, real_poles,
};
use poincare_nlcontrol::models::magbear;
use poincare_nlcontrol::{Generic, System};

use crate::error::MagbearError;

/// Every error pole of the benchmark.
pub const POLE: f64 = -1000.0;

/// The adaptation gain of the benchmark.
pub const ADAPTATION_GAIN: f64 = 1.0e4;

/// The bearing, its design and the law with `y_d ≡ 0` substituted.
#[derive(Clone, Debug)]
pub struct Design {
    /// The plant (built with `make_system` from the full `f(x, u)`).
    pub system: System,
    /// The adaptive tracking design.
    pub tracking: AdaptiveTracking,
    /// The law for `y_d ≡ 0`.
    pub law: TrackingLaw,
    /// The time symbol.
    pub time: Expr,
    /// Wall time of the symbolic derivation (relative degree, `c`, `D`, regressor, update law).
    pub derivation: Duration,
}

/// Builds the model and derives the design; checks the structure the benchmark expects
/// (relative degree (3, 3, 3, 3, 3), `θ = (p, p²)`).
///
/// # Errors
/// [`MagbearError::Design`] from the design, [`MagbearError::Structure`] when the structure
/// differs.
///
/// # Example
/// ```no_run
/// let d = magbear::design().unwrap();
/// assert_eq!(d.tracking.r, vec![3; 5]);
/// ```
pub fn design() -> Result<Design, MagbearError> {
    let system = magbear::system()?;
    let start = Instant::now();
    let poles = real_poles(&vec![vec![POLE; 3]; 5]);
    let opts =
        TrackingOptions { zero_test: Some(Box::new(Generic::default())), ..TrackingOptions::default() };
    let tracking = adaptive_tracking(&system, &poles, ADAPTATION_GAIN.into(), opts)?.into_results();
    let time = Expr::symbol("t");
    let law = tracking.with_reference(&[Expr::zero(); 5], time)?;
    let derivation = start.elapsed();
    let rd = system.vector_relative_degree(&Generic::default());
    if rd.degrees != vec![Some(3); 5] || tracking.r != vec![3; 5] {
        return Err(MagbearError::Structure {
            what: format!("relative degree {:?}, expected (3, 3, 3, 3, 3)", rd.degrees),
        });
    }
    let p = Expr::symbol("p");
    if tracking.theta != vec![p, p.powi(2)] {
        return Err(MagbearError::Structure {
            what: format!("unknowns {:?}, expected (p, p^2)", tracking.theta_names()),
        });
    }
    Ok(Design { system, tracking, law, time, derivation })
}

/// The law's pieces as one output list `[D (row-major), c, v, θ̂']` and the input layout
/// `[t, x, θ̂, u]` they are evaluated on.
pub fn law_outputs(d: &Design) -> (Vec<Expr>, Vec<Expr>) {
    let mut out = d.law.decoupling.as_slice().to_vec();
    out.extend_from_slice(&d.law.drift);
    out.extend_from_slice(&d.law.reference);
    out.extend_from_slice(&d.law.update);
    let mut layout = vec![d.time];
    layout.extend_from_slice(d.system.x());
    layout.extend_from_slice(&d.law.estimates);
    layout.extend_from_slice(d.system.u());
    (out, layout)
}
