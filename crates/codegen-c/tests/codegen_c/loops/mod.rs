//! Closed loops shared by the integration tests, and poincare's own simulation of them.
#![allow(dead_code)]

use poincare_cas::{Expr, Matrix};
use poincare_model::InterpretedClosedLoop;
use poincare_model::{ClosedLoopSpec, Method, SolverOptions, Trajectory, simulate};
use poincare_nlcontrol::Generic;
use poincare_nlcontrol::adaptive::{TrackingOptions, adaptive_tracking, real_poles};
use poincare_nlcontrol::models::magbear;

/// A wide law: the output `x` of `x' = -a x + (1 + sin(x)/2) u1 + cos(x) u2` tracks `sin t`
/// with an estimate `â` of `a`, whose update law also reads `u`; `w' = u1 − u2` integrates
/// the inputs. `D = [1 + sin(x)/2, cos(x)]` is 1 × 2.
pub fn wide() -> ClosedLoopSpec {
    let [t, x, w, ah, u1, u2, a, k, g, e] =
        ["t", "x", "w", "ah", "u1", "u2", "a", "k", "gamma", "eps"].map(Expr::symbol);
    let (b1, b2) = (1 + x.sin() / 2, x.cos());
    let err = x - t.sin();
    ClosedLoopSpec {
        time: t,
        states: vec![x, w],
        estimates: vec![ah],
        inputs: vec![u1, u2],
        parameters: vec![(a, 0.7), (k, 3.0), (g, 2.0), (e, 0.1)],
        plant: vec![-a * x + b1 * u1 + b2 * u2, u1 - u2],
        decoupling: Matrix::row(&[b1, b2]),
        drift: vec![-ah * x],
        reference: vec![t.cos() - k * err],
        update: vec![-g * err * x + e * u1 * u2],
    }
}

/// `y' = u1 + u2` under `D = [[1, 1], [1, 1 + max(x, 0)]]` with `x = 1 − t`: `D` loses rank
/// at `t = 1` and stays singular.
pub fn losing_rank() -> ClosedLoopSpec {
    let [t, x, y, u1, u2] = ["t", "x", "y", "u1", "u2"].map(Expr::symbol);
    let relu = (x + x.abs()) / 2;
    ClosedLoopSpec {
        time: t,
        states: vec![x, y],
        estimates: vec![],
        inputs: vec![u1, u2],
        parameters: vec![],
        plant: vec![Expr::int(-1), u1 + u2],
        decoupling: Matrix::from_rows(vec![vec![Expr::one(), Expr::one()], vec![Expr::one(), 1 + relu]])
            .unwrap(),
        drift: vec![Expr::zero(), Expr::zero()],
        reference: vec![-y, -y],
        update: vec![],
    }
}

/// The conical magnetic bearing under adaptive tracking (18 states, 8 inputs, 5 outputs,
/// estimates of `(p, p²)`), as `examples/magbear` builds it, with the true spin `p`.
pub fn magbear(p: f64) -> ClosedLoopSpec {
    let system = magbear::system().unwrap();
    let poles = real_poles(&vec![vec![-1000.0; 3]; 5]);
    let opts =
        TrackingOptions { zero_test: Some(Box::new(Generic::default())), ..TrackingOptions::default() };
    let tracking = adaptive_tracking(&system, &poles, 1.0e4.into(), opts).unwrap().into_results();
    let time = Expr::symbol("t");
    let law = tracking.with_reference(&[Expr::zero(); 5], time).unwrap();
    ClosedLoopSpec {
        time,
        states: system.x().to_vec(),
        estimates: law.estimates.clone(),
        inputs: system.u().to_vec(),
        parameters: vec![(Expr::symbol("p"), p)],
        plant: system.rhs(),
        decoupling: law.decoupling.clone(),
        drift: law.drift.clone(),
        reference: law.reference.clone(),
        update: law.update.clone(),
    }
}

/// `[x; θ̂](0)` of the bearing: fixed gaps of order 1e-4, rates 0, fluxes at the equilibrium,
/// estimates 1.1 times `(p, p²)`.
pub fn magbear_z0(p: f64) -> Vec<f64> {
    let mut z = vec![6e-5, -4e-5, 2e-5, -8e-5, 5e-5];
    z.extend([0.0; 5]);
    z.extend(magbear::FLUX_EQ);
    z.extend([1.1 * p, 1.1 * p * p]);
    z
}

/// poincare's own run of `spec` (JIT, Dormand–Prince) from `z0` over `[0, tf]`.
pub fn jit_run(spec: &ClosedLoopSpec, z0: &[f64], tf: f64, rtol: f64, atol: f64) -> Trajectory {
    let mut cl = InterpretedClosedLoop::new(spec).unwrap();
    let opts = SolverOptions { rtol, atol, ..SolverOptions::default() };
    simulate(&mut cl, Method::Dopri5, 0.0, z0, tf, &opts, None).unwrap()
}

/// The largest `|a_i − b_i| / (|b_i| + scale_i)`.
pub fn worst_relative(a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
    a.iter().zip(b).zip(scale).map(|((a, b), s)| (a - b).abs() / (b.abs() + s)).fold(0.0, f64::max)
}
