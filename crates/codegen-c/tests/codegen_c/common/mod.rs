//! Models shared by the integration tests.
#![allow(dead_code)]

use poincare_cas::Expr;
use poincare_model::OdeModel;

/// q' = p, p' = -(g/l) sin q.
pub fn pendulum() -> OdeModel {
    let [t, q, p, g, l] = ["t", "q", "p", "g", "l"].map(Expr::symbol);
    OdeModel::builder(t)
        .name("pendulum")
        .state(q, p)
        .state(p, -(g / l) * q.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .initial(q, 0.001)
        .initial(p, 0.0)
        .build()
        .unwrap()
}

/// A model exercising every operation and function of the tape, with an input.
pub fn kitchen_sink() -> OdeModel {
    let [t, x, y, z, u, a, b] = ["t", "x", "y", "z", "u", "a", "b"].map(Expr::symbol);
    let s = (x * y).sin();
    let rhs = [
        s + x.cos() * y.powi(3) - z.powi(-2) + (a * t).exp(),
        y.atan2(x) + (x * x + 1).sqrt() + (z - 1).sign() * s,
        (x.abs() + 2).pow(b) + (y * y + 1).log() / (z + 3) + u.tanh() * x.powi(7) + y.atan() * x.powi(-5) * s,
    ];
    OdeModel::builder(t)
        .name("kitchen sink")
        .states(&[x, y, z], &rhs)
        .input(u)
        .parameter(a, Some(0.3))
        .parameter(b, Some(1.7))
        .build()
        .unwrap()
}
