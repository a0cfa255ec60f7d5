//! The steering vehicle's design options and numeric values, shared by the tests that analyse
//! its zero dynamics (hand-written and derived from the Dynamics crate).
#![allow(dead_code)]

use poincare_cas::Expr;
use poincare_nlcontrol::DesignOptions;

/// Shorthand for a symbol.
pub fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// Local zero dynamics at `vx = Vd` to `order`, with `η = (δ, ω_δ, v_y)`.
pub fn options(order: usize) -> DesignOptions {
    DesignOptions {
        order: Some(order),
        point: vec![(sym("vx"), sym("Vd"))],
        eta: vec![sym("delta"), sym("wdel"), sym("vy")],
        ..Default::default()
    }
}

/// Parameter values with axle distances `a`, `b`.
pub fn params(a: f64, b: f64) -> Vec<(Expr, f64)> {
    vec![
        (sym("a"), a),
        (sym("b"), b),
        (sym("m1"), 1200.0),
        (sym("Izz"), 0.8),
        (sym("Jzz"), 1500.0),
        (sym("kappa"), 4.0e4),
        (sym("Vd"), 20.0),
    ]
}
