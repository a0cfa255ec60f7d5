//! The adaptive designs as [`Design`] plugins: `adaptive_tracking`,
//! `approximate_adaptive_tracking`, `approximate_adaptive_regulation` and
//! `adaptive_backstepping`. Their parameters come from
//! [`DesignOptions::adaptive`]; without them they report the first missing option.

use poincare_cas::Expr;

use crate::adaptive::{approximate, backstepping, regulation, tracking};
use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions};
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::ZeroTest;

struct Tracking;
struct Approximate;
struct Regulation;
struct Backstepping;

const TRACKING: &str = "adaptive_tracking";
const APPROXIMATE: &str = "approximate_adaptive_tracking";
const REGULATION: &str = "approximate_adaptive_regulation";
const BACKSTEPPING: &str = "adaptive_backstepping";

impl Design for Tracking {
    fn name(&self) -> &'static str {
        TRACKING
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["poles", "gain"])
    }
    fn description(&self) -> &'static str {
        "Ghanadan-Blankenship adaptive tracking: certainty-equivalence law and Lyapunov update (poles, gain)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let adaptive = &opts.adaptive;
        let poles = adaptive.poles_for(TRACKING)?;
        let gain = adaptive.gain_for(TRACKING)?;
        Ok(Analysis::AdaptiveTracking(Box::new(tracking::design(sys, poles, &gain, zt)?)))
    }
}

impl Design for Approximate {
    fn name(&self) -> &'static str {
        APPROXIMATE
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["poles", "observer_poles", "gain", "point"])
    }
    fn description(&self) -> &'static str {
        "adaptive tracking on a robust relative degree with an error observer (poles, observer poles, gain, point)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let adaptive = &opts.adaptive;
        let poles = adaptive.poles_for(APPROXIMATE)?;
        let observer = adaptive.observer_poles_for(APPROXIMATE)?;
        let gain = adaptive.gain_for(APPROXIMATE)?;
        let point = numeric_point(&opts.point, APPROXIMATE)?;
        let d = approximate::design(sys, poles, observer, &gain, &point, zt)?;
        Ok(Analysis::ApproximateAdaptiveTracking(Box::new(d)))
    }
}

impl Design for Regulation {
    fn name(&self) -> &'static str {
        REGULATION
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["poles", "observer_poles", "gain", "point"])
    }
    fn description(&self) -> &'static str {
        "approximate adaptive regulation to y = 0, parameters entering in any smooth way (poles, observer poles, gain, point)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let adaptive = &opts.adaptive;
        let poles = adaptive.poles_for(REGULATION)?;
        let observer = adaptive.observer_poles_for(REGULATION)?;
        let gain = adaptive.gain_for(REGULATION)?;
        let point = numeric_point(&opts.point, REGULATION)?;
        let d = regulation::design(sys, poles, observer, &gain, &point, zt)?;
        Ok(Analysis::ApproximateAdaptiveRegulation(Box::new(d)))
    }
}

impl Design for Backstepping {
    fn name(&self) -> &'static str {
        BACKSTEPPING
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["step_gains", "gain"])
    }
    fn description(&self) -> &'static str {
        "Kanellakopoulos-Kokotovic-Morse adaptive backstepping for parametric strict feedback (step gains, gain)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let adaptive = &opts.adaptive;
        let c = adaptive.step_gains_for(BACKSTEPPING)?;
        let gain = adaptive.gain_for(BACKSTEPPING)?;
        Ok(Analysis::AdaptiveBackstepping(Box::new(backstepping::design(sys, c, &gain, zt)?)))
    }
}

/// The operating point with numeric values (the robust relative degree compares at numbers).
fn numeric_point(point: &[(Expr, Expr)], method: &str) -> Result<Vec<(Expr, f64)>, NlError> {
    point
        .iter()
        .map(|&(s, v)| {
            v.eval(&[]).map(|x| (s, x)).map_err(|source| NlError::NonNumericPoint {
                method: method.to_string(),
                symbol: s,
                value: v,
                source,
            })
        })
        .collect()
}

crate::register_design!(Tracking);
crate::register_design!(Approximate);
crate::register_design!(Regulation);
crate::register_design!(Backstepping);
