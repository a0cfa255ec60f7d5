//! Parameter and initial-condition sweeps, run in parallel on the rayon pool.

use rayon::prelude::*;

use poincare_model::{Method, ModelError, SolverOptions, Trajectory, simulate};

use crate::backend::CompiledModel;

/// One case of a sweep: parameter values and initial state (in the model's order).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCase {
    /// Parameter values.
    pub parameters: Vec<f64>,
    /// Initial state.
    pub initial: Vec<f64>,
}

/// Simulates every case from `t0` to `tf` in parallel (inputs fixed at `inputs`); the
/// results are in the order of `cases`, each its own `Result` (a failed case does not stop
/// the others).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_jit::{CompiledModel, SweepCase, sweep};
/// # use poincare_model::{Method, OdeModel, SolverOptions};
/// let (t, x, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("k"));
/// let model = OdeModel::builder(t).state(x, -k * x).parameter(k, None).build().unwrap();
/// let compiled = CompiledModel::new(&model, false).unwrap();
/// let cases: Vec<SweepCase> =
///     (1..=4).map(|i| SweepCase { parameters: vec![i as f64], initial: vec![1.0] }).collect();
/// let results = sweep(&compiled, &[], &cases, Method::Dopri5, 0.0, 1.0, &SolverOptions::default());
/// assert_eq!(results.len(), 4);
/// let x_end = results[1].as_ref().unwrap().last().unwrap().1[0];
/// assert!((x_end - (-2f64).exp()).abs() < 1e-5);
/// ```
pub fn sweep(
    model: &CompiledModel,
    inputs: &[f64],
    cases: &[SweepCase],
    method: Method,
    t0: f64,
    tf: f64,
    opts: &SolverOptions,
) -> Vec<Result<Trajectory, ModelError>> {
    cases
        .par_iter()
        .map(|case| {
            let mut sys = model.bind(inputs, &case.parameters)?;
            simulate(&mut sys, method, t0, &case.initial, tf, opts, None)
        })
        .collect()
}
