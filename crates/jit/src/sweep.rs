//! Parameter and initial-condition sweeps, run in parallel on the rayon pool, and the
//! cancellation check that stops them (or any run) early.

use std::borrow::Cow;

use rayon::prelude::*;

use poincare_cas::Expr;
use poincare_model::{
    Method, ModelError, OdeSystem, SolverOptions, StopNames, Trajectory, simulate, with_outputs,
};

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
/// A stop condition in `opts.stop_when` may name the model's parameters besides the time and
/// the states: each case takes its own values ([`StopWhen::resolve`]), so each case stops at
/// its own crossing and its trajectory records that event ([`Trajectory::event`]). A symbol
/// that is none of these fails every case with [`ModelError::UnknownSymbol`].
///
/// [`StopWhen::resolve`]: poincare_model::StopWhen::resolve
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, parse};
/// # use poincare_jit::{CompiledModel, SweepCase, sweep};
/// # use poincare_model::{Crossing, Method, OdeModel, SolverOptions, StopWhen};
/// let (t, x, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("k"));
/// let model = OdeModel::builder(t).state(x, -k * x).parameter(k, None).build().unwrap();
/// let compiled = CompiledModel::new(&model, false).unwrap();
/// let cases: Vec<SweepCase> =
///     (1..=4).map(|i| SweepCase { parameters: vec![i as f64], initial: vec![1.0] }).collect();
/// let results = sweep(&compiled, &[], &cases, Method::Dopri5, 0.0, 1.0, &SolverOptions::default());
/// assert_eq!(results.len(), 4);
/// let x_end = results[1].as_ref().unwrap().last().unwrap().1[0];
/// assert!((x_end - (-2f64).exp()).abs() < 1e-5);
///
/// // Stop where x = e^{−kt} falls to 1/2 − k/10: each case at its own time.
/// let stop = StopWhen::new(parse("x - (0.5 - k/10)").unwrap(), Crossing::Falling);
/// let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, stop_when: Some(stop), ..SolverOptions::default() };
/// let results = sweep(&compiled, &[], &cases, Method::Dopri5, 0.0, 5.0, &opts);
/// for (case, r) in cases.iter().zip(&results) {
///     let k = case.parameters[0];
///     let event = r.as_ref().unwrap().event.as_ref().unwrap();
///     assert!((event.time + (0.5 - k / 10.0).ln() / k).abs() < 1e-8);
/// }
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
    sweep_with(model, inputs, cases, method, t0, tf, opts, &|| false)
}

/// [`sweep`] that stops early once `stop` returns `true` (for example on Ctrl-C): `stop` is
/// checked before each case starts and at every right-hand-side evaluation of the cases
/// running ([`Interruptible`]). The results stay one per case, in the order of `cases`: the
/// cases finished before are complete, the others report [`ModelError::Interrupted`] (with
/// the time they reached, `t0` for a case that never started).
///
/// # Example
/// ```
/// # use std::sync::atomic::{AtomicBool, Ordering};
/// # use poincare_cas::Expr;
/// # use poincare_jit::{CompiledModel, SweepCase, sweep_with};
/// # use poincare_model::{Method, ModelError, OdeModel, SolverOptions};
/// let (t, x, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("k"));
/// let model = OdeModel::builder(t).state(x, -k * x).parameter(k, None).build().unwrap();
/// let compiled = CompiledModel::new(&model, false).unwrap();
/// let cases: Vec<SweepCase> =
///     (1..=4).map(|i| SweepCase { parameters: vec![i as f64], initial: vec![1.0] }).collect();
/// let opts = SolverOptions::default();
///
/// // A flag raised before the sweep (as a Ctrl-C handler would raise it): no case runs.
/// let cancelled = AtomicBool::new(true);
/// let stop = || cancelled.load(Ordering::Relaxed);
/// let results = sweep_with(&compiled, &[], &cases, Method::Dopri5, 0.0, 1.0, &opts, &stop);
/// assert_eq!(results.len(), 4);
/// assert!(results.iter().all(|r| matches!(r, Err(ModelError::Interrupted { time: 0.0 }))));
///
/// // Never raised: the sweep of `sweep`.
/// cancelled.store(false, Ordering::Relaxed);
/// let results = sweep_with(&compiled, &[], &cases, Method::Dopri5, 0.0, 1.0, &opts, &stop);
/// assert!(results.iter().all(Result::is_ok));
/// ```
#[allow(clippy::too_many_arguments)]
pub fn sweep_with(
    model: &CompiledModel,
    inputs: &[f64],
    cases: &[SweepCase],
    method: Method,
    t0: f64,
    tf: f64,
    opts: &SolverOptions,
    stop: &(dyn Fn() -> bool + Sync),
) -> Vec<Result<Trajectory, ModelError>> {
    cases
        .par_iter()
        .map(|case| {
            if stop() {
                return Err(ModelError::Interrupted { time: t0 });
            }
            let mut sys = model.bind(inputs, &case.parameters)?;
            let opts = case_options(model, case, opts)?;
            // A constrained model's case starts on its constraints (dependent coordinates
            // moved from the last back, as `ModelSystem::assemble` does for given values).
            let mut x0 = case.initial.clone();
            let given = vec![true; x0.len()];
            sys.assemble(t0, &mut x0, &given)?;
            let mut run = Interruptible { inner: &mut sys, stop };
            let tr = simulate(&mut run, method, t0, &x0, tf, &opts, None).map_err(interrupted)?;
            if sys.output_names().is_empty() { Ok(tr) } else { with_outputs(&mut sys, &tr) }
        })
        .collect()
}

/// An [`OdeSystem`] that fails with [`ModelError::Interrupted`] as soon as `stop` returns
/// `true`, checked at every right-hand-side evaluation: [`simulate`] then ends the run there
/// ([`ModelError::RhsFailed`] with that cause). [`sweep_with`] stops its running cases so.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_jit::{CompiledModel, Interruptible};
/// # use poincare_model::{Method, ModelError, OdeModel, SolverOptions, simulate};
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let model = OdeModel::builder(t).state(x, -x).build().unwrap();
/// let mut sys = CompiledModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
/// let mut run = Interruptible { inner: &mut sys, stop: &|| true };
/// let err = simulate(&mut run, Method::Dopri5, 0.0, &[1.0], 1.0, &SolverOptions::default(), None)
///     .unwrap_err();
/// let ModelError::RhsFailed { source, .. } = err else { panic!("{err}") };
/// assert!(matches!(*source, ModelError::Interrupted { .. }));
/// ```
pub struct Interruptible<'a> {
    /// The system integrated.
    pub inner: &'a mut dyn OdeSystem,
    /// The cancellation check: `true` stops the run.
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

impl OdeSystem for Interruptible<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        if (self.stop)() {
            return Err(ModelError::Interrupted { time: t });
        }
        self.inner.rhs(t, x, dx)
    }

    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dfdx: &mut [f64],
        dfdt: &mut [f64],
    ) -> Result<bool, ModelError> {
        self.inner.jacobian(t, x, dfdx, dfdt)
    }

    fn state_names(&self) -> Vec<String> {
        self.inner.state_names()
    }

    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, ModelError> {
        self.inner.project(t, x)
    }

    fn output_names(&self) -> Vec<String> {
        self.inner.output_names()
    }

    fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        self.inner.outputs(t, x, out)
    }
}

/// A run that [`Interruptible`] ended, as [`ModelError::Interrupted`] at the last step it
/// accepted; any other error unchanged.
fn interrupted(e: ModelError) -> ModelError {
    match e {
        ModelError::RhsFailed { time, source, .. } if matches!(*source, ModelError::Interrupted { .. }) => {
            ModelError::Interrupted { time }
        }
        e => e,
    }
}

/// `opts` with its stop condition written for the parameter values of `case`.
fn case_options<'a>(
    model: &CompiledModel,
    case: &SweepCase,
    opts: &'a SolverOptions,
) -> Result<Cow<'a, SolverOptions>, ModelError> {
    let Some(stop) = &opts.stop_when else { return Ok(Cow::Borrowed(opts)) };
    let ode = model.model();
    let parameters: Vec<(Expr, f64)> =
        ode.parameters().iter().copied().zip(case.parameters.iter().copied()).collect();
    let names = StopNames { states: ode.states(), parameters: &parameters, outputs: &[] };
    let stop_when = Some(stop.resolve(&names)?);
    Ok(Cow::Owned(SolverOptions { stop_when, ..opts.clone() }))
}
