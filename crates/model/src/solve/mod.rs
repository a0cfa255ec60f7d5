//! ODE solvers: Dormand–Prince 5(4) with dense output (as `ode45`), the stiff Rosenbrock 2(3)
//! method of `ode23s`, and (feature `stiff`) diffsol's variable-order BDF and ESDIRK3(4),
//! sharing options, output handling, event location and failure checks.
//!
//! A run stops with an error on a NaN or infinity that step reduction does not cure, on a
//! state beyond [`SolverOptions::max_abs`], on a collapsed step size or an exhausted step
//! budget; the error carries the time, the offending state and the trajectory so far. With
//! [`SolverOptions::stop_when`] it also stops, successfully, at the zero crossing of an
//! expression of the time and the states ([`StopWhen::resolve`] writes one from the names of
//! parameters and outputs).
//!
//! Dormand–Prince and Rosenbrock move every accepted point of a constrained system back onto
//! its constraints ([`OdeSystem::project`]) before going on; BDF and ESDIRK do not (their
//! history would no longer fit the state), so drift there is held only by whatever
//! stabilization the model's equations carry.

mod dopri5;
mod event;
#[cfg(feature = "stiff")]
mod implicit;
mod record;
mod rosenbrock;
mod stop;

use poincare_cas::Expr;

use crate::error::ModelError;
use crate::system::OdeSystem;
use crate::trajectory::Trajectory;

pub use stop::{StopError, StopNames};

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand–Prince 5(4), explicit, with 4th-order dense output.
    #[default]
    Dopri5,
    /// The linearly implicit Rosenbrock 2(3) pair of `ode23s` (L-stable), for stiff systems;
    /// uses the system's Jacobian or finite differences.
    Rosenbrock23,
    /// diffsol's variable-order (1–5) BDF with Newton iterations on the system's Jacobian (or
    /// finite differences), for stiff systems. Needs the `stiff` feature.
    Bdf,
    /// diffsol's singly diagonally implicit Runge–Kutta method ESDIRK3(4) (L-stable, order 4
    /// with an embedded order-3 estimate), for stiff systems. Needs the `stiff` feature.
    Sdirk,
}

impl Method {
    /// Whether the method uses `∂f/∂x`: compile models with their Jacobian for these.
    pub fn uses_jacobian(self) -> bool {
        !matches!(self, Method::Dopri5)
    }

    /// The method's name as the command line spells it (`dopri5`, `rosenbrock`, `bdf`, `sdirk`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Rosenbrock23 => "rosenbrock",
            Method::Bdf => "bdf",
            Method::Sdirk => "sdirk",
        }
    }
}

/// Which zero crossings of a stop condition count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Crossing {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either way.
    #[default]
    Either,
}

/// Stop the run where `expr`, an expression of the time and the states, crosses zero.
///
/// The sign of `expr` is checked after every accepted step; a crossing is located on the
/// method's dense output to within `tol` in time, the trajectory ends there and records the
/// event in [`Trajectory::event`]. A zero at the initial time does not count.
///
/// A condition written with the names of parameters or outputs (`h - h_stop`, `y1 - 0.5`)
/// becomes one of the time and the states by [`StopWhen::resolve`].
#[derive(Clone, Debug, PartialEq)]
pub struct StopWhen {
    /// The condition `g(t, x)`; its symbols are the time and the states (by their names;
    /// [`StopWhen::resolve`] replaces parameters and outputs).
    pub expr: Expr,
    /// The time symbol of `expr` (`t` by default).
    pub time: Expr,
    /// Which crossings count.
    pub direction: Crossing,
    /// Width of the final bracket in time (default 1e-12).
    pub tol: f64,
}

impl StopWhen {
    /// Stop where `expr` crosses zero in `direction`, time named `t`, tolerance 1e-12.
    pub fn new(expr: Expr, direction: Crossing) -> StopWhen {
        StopWhen { expr, time: Expr::symbol("t"), direction, tol: 1e-12 }
    }
}

/// Where the trajectory is recorded.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum OutputTimes {
    /// At the initial time and after every accepted step.
    #[default]
    Steps,
    /// At these increasing times (by dense output); times outside `[t0, tf]` are skipped.
    Grid(Vec<f64>),
}

impl OutputTimes {
    /// `n + 1` equally spaced times from `t0` to `tf`.
    pub fn linspace(t0: f64, tf: f64, n: usize) -> OutputTimes {
        let n = n.max(1);
        OutputTimes::Grid((0..=n).map(|k| t0 + (tf - t0) * k as f64 / n as f64).collect())
    }
}

/// Solver settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// First step (chosen automatically when `None`).
    pub h0: Option<f64>,
    /// Largest step.
    pub h_max: f64,
    /// Step budget.
    pub max_steps: usize,
    /// Blow-up bound on `|x_i|`.
    pub max_abs: f64,
    /// Output times.
    pub output: OutputTimes,
    /// Stop at the zero crossing of an expression (none by default).
    pub stop_when: Option<StopWhen>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            rtol: 1e-6,
            atol: 1e-9,
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            max_abs: 1e15,
            output: OutputTimes::Steps,
            stop_when: None,
        }
    }
}

impl SolverOptions {
    fn check(&self, t0: f64, tf: f64) -> Result<(), ModelError> {
        let bad = |name, detail: String| Err(ModelError::InvalidOption { name, detail });
        // A relative tolerance of 1 or more accepts any step: nothing would be computed.
        let rtol_ok = self.rtol > 0.0 && self.rtol < 1.0;
        let atol_ok = self.atol >= 0.0 && self.atol.is_finite();
        if !rtol_ok || !atol_ok {
            return bad(
                "tolerance",
                format!("rtol = {}, atol = {} (need 0 < rtol < 1, finite atol ≥ 0)", self.rtol, self.atol),
            );
        }
        if tf <= t0 || !t0.is_finite() || !tf.is_finite() {
            return bad("time span", format!("[{t0}, {tf}] (need finite t0 < tf)"));
        }
        let bad_step = |h: f64| h.is_nan() || h <= 0.0;
        if bad_step(self.h_max) || self.h0.is_some_and(bad_step) {
            return bad("step", "h0 and h_max must be positive".into());
        }
        Ok(())
    }
}

/// A progress callback: called with the current time after accepted steps.
pub type Progress<'a> = &'a mut dyn FnMut(f64);

/// Integrates `sys` from `(t0, x0)` to `tf`.
///
/// # Errors
/// [`ModelError::InvalidOption`], [`ModelError::Dimension`] for a wrong `x0`,
/// [`ModelError::UnknownSymbol`] for a stop condition naming neither the time nor a state, the
/// failures of the module docs (each carrying the partial trajectory), plus evaluation errors
/// of `sys`.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_model::{InterpretedModel, Method, OdeModel, SolverOptions, simulate};
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let model = OdeModel::builder(t).state(x, -x).build().unwrap();
/// let mut sys = InterpretedModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
/// let opts = SolverOptions { rtol: 1e-9, atol: 1e-12, ..SolverOptions::default() };
/// let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[1.0], 1.0, &opts, None).unwrap();
/// let (tf, xf) = tr.last().unwrap();
/// assert_eq!(tf, 1.0);
/// assert!((xf[0] - (-1f64).exp()).abs() < 1e-9);
/// ```
pub fn simulate(
    sys: &mut dyn OdeSystem,
    method: Method,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
    progress: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    opts.check(t0, tf)?;
    if x0.len() != sys.dim() {
        return Err(ModelError::Dimension {
            what: "initial state".into(),
            expected: sys.dim(),
            got: x0.len(),
        });
    }
    match method {
        Method::Dopri5 => dopri5::run(sys, t0, x0, tf, opts, progress),
        Method::Rosenbrock23 => rosenbrock::run(sys, t0, x0, tf, opts, progress),
        Method::Bdf | Method::Sdirk => stiff(sys, method, t0, x0, tf, opts, progress),
    }
}

#[cfg(feature = "stiff")]
fn stiff(
    sys: &mut dyn OdeSystem,
    method: Method,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
    progress: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    implicit::run(sys, method, t0, x0, tf, opts, progress)
}

#[cfg(not(feature = "stiff"))]
fn stiff(
    _: &mut dyn OdeSystem,
    method: Method,
    _: f64,
    _: &[f64],
    _: f64,
    _: &SolverOptions,
    _: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    Err(ModelError::InvalidOption {
        name: "method",
        detail: format!("`{}` needs poincare-model built with the `stiff` feature", method.name()),
    })
}

/// The scaled RMS norm of an error vector.
fn error_norm(err: &[f64], y: &[f64], ynew: &[f64], opts: &SolverOptions) -> (f64, usize) {
    let mut sum = 0.0;
    let (mut worst, mut worst_i) = (-1.0, 0);
    for i in 0..err.len() {
        let sc = opts.atol + opts.rtol * y[i].abs().max(ynew[i].abs());
        let r = err[i] / sc;
        let r2 = if r.is_nan() { f64::INFINITY } else { r * r };
        if r2 > worst {
            (worst, worst_i) = (r2, i);
        }
        sum += r2;
    }
    ((sum / err.len().max(1) as f64).sqrt(), worst_i)
}

/// Hairer's starting step for a method of order `order`.
/// The first derivative evaluation (checked) and the initial step size of a run.
#[allow(clippy::too_many_arguments)]
fn start(
    sys: &mut dyn OdeSystem,
    rec: &mut record::Recorder,
    t0: f64,
    y: &[f64],
    f0: &mut [f64],
    tf: f64,
    order: i32,
    opts: &SolverOptions,
) -> Result<f64, ModelError> {
    sys.rhs(t0, y, f0).map_err(|e| rec.rhs_failed(t0, y, e))?;
    rec.stats().rhs_evals += 1;
    if let Some(i) = record::first_non_finite(f0) {
        return Err(rec.non_finite(t0, i));
    }
    let h = initial_step(sys, t0, y, f0, tf, order, opts).map_err(|e| rec.rhs_failed(t0, y, e))?;
    rec.stats().rhs_evals += 1;
    Ok(h)
}

/// The step to try from `t`: within the step budget and `h_max`, landing exactly on `tf`.
fn next_step(
    rec: &mut record::Recorder,
    t: f64,
    h: f64,
    tf: f64,
    opts: &SolverOptions,
) -> Result<f64, ModelError> {
    if rec.stats().steps >= opts.max_steps {
        return Err(rec.too_many(t));
    }
    let h = h.min(opts.h_max);
    Ok(if t + 1.01 * h >= tf { tf - t } else { h })
}

fn initial_step(
    sys: &mut dyn OdeSystem,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    tf: f64,
    order: i32,
    opts: &SolverOptions,
) -> Result<f64, ModelError> {
    if let Some(h) = opts.h0 {
        return Ok(h.min(tf - t0).min(opts.h_max));
    }
    let n = y0.len();
    let sc: Vec<f64> = y0.iter().map(|y| opts.atol + opts.rtol * y.abs()).collect();
    let rms = |v: &mut dyn Iterator<Item = f64>| (v.map(|x| x * x).sum::<f64>() / n.max(1) as f64).sqrt();
    let d0 = rms(&mut y0.iter().zip(&sc).map(|(y, s)| y / s));
    let d1 = rms(&mut f0.iter().zip(&sc).map(|(f, s)| f / s));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let h0 = h0.min(tf - t0);
    let y1: Vec<f64> = y0.iter().zip(f0).map(|(y, f)| y + h0 * f).collect();
    let mut f1 = vec![0.0; n];
    sys.rhs(t0 + h0, &y1, &mut f1)?;
    let d2 = rms(&mut f1.iter().zip(f0).zip(&sc).map(|((a, b), s)| (a - b) / s)) / h0;
    let dm = d1.max(d2);
    let h1 = if dm.is_nan() || dm <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dm).powf(1.0 / f64::from(order + 1))
    };
    Ok((100.0 * h0).min(h1).min(tf - t0).min(opts.h_max))
}

/// The smallest step the arithmetic resolves at time `t`.
fn h_floor(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1.0)
}
