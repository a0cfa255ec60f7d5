//! diffsol's BDF and ESDIRK3(4) over an [`OdeSystem`]: the system's right-hand side and its
//! Jacobian (analytic when the system has one, such as a model compiled with its symbolic
//! Jacobian; finite differences otherwise) feed diffsol's Newton iterations with dense
//! nalgebra matrices and LU. Output, events, blow-up checks and failures go through the same
//! recorder as the other methods.

use std::cell::RefCell;

use diffsol::{
    ConstantOp, DiffsolError, Matrix, NalgebraContext, NalgebraLU, NalgebraMat, NalgebraVec, NonLinearOp,
    NonLinearOpJacobian, OdeBuilder, OdeEquations, OdeEquationsRef, OdeSolverMethod, OdeSolverStopReason, Op,
    UnitCallable, Vector, VectorCommon, error::OdeSolverError,
};

use super::record::{Recorder, first_non_finite};
use super::rosenbrock::fd_jacobian;
use super::{Method, Progress, SolverOptions};
use crate::error::ModelError;
use crate::shared_error::ExternalError;
use crate::system::OdeSystem;
use crate::trajectory::Trajectory;

type M = NalgebraMat<f64>;
type V = NalgebraVec<f64>;
type LS = NalgebraLU<f64>;

/// The system and what the closures of diffsol cannot return: the first evaluation error,
/// counters, and the last non-finite derivative.
struct Core<'s> {
    sys: &'s mut dyn OdeSystem,
    n: usize,
    error: Option<ModelError>,
    non_finite: Option<usize>,
    rhs_evals: usize,
    jacobian_evals: usize,
    /// Row-major `∂f/∂x` at `jac_at`, for Jacobian-vector products.
    dfdx: Vec<f64>,
    dfdt: Vec<f64>,
    jac_at: Option<(f64, Vec<f64>)>,
    f0: Vec<f64>,
    tmp: Vec<f64>,
    y: Vec<f64>,
}

impl Core<'_> {
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        if self.error.is_some() {
            dx.fill(f64::NAN);
            return;
        }
        self.rhs_evals += 1;
        if let Err(e) = self.sys.rhs(t, x, dx) {
            // diffsol's closures cannot fail: remember the error, poison the step.
            self.error = Some(e);
            dx.fill(f64::NAN);
        } else if let Some(i) = first_non_finite(dx) {
            self.non_finite = Some(i);
        }
    }

    /// Evaluates `∂f/∂x` at `(t, x)` into `self.dfdx` unless it is there already.
    fn jacobian(&mut self, t: f64, x: &[f64]) {
        if self.jac_at.as_ref().is_some_and(|(tj, xj)| *tj == t && xj.as_slice() == x) {
            return;
        }
        if self.error.is_some() {
            self.dfdx.fill(f64::NAN);
            return;
        }
        self.jacobian_evals += 1;
        let analytic = match self.sys.jacobian(t, x, &mut self.dfdx, &mut self.dfdt) {
            Ok(a) => a,
            Err(e) => {
                self.error = Some(e);
                self.dfdx.fill(f64::NAN);
                return;
            }
        };
        if !analytic {
            self.y.copy_from_slice(x);
            let mut f0 = std::mem::take(&mut self.f0);
            self.rhs(t, x, &mut f0);
            let done = self.error.is_none()
                && match fd_jacobian(
                    self.sys,
                    t,
                    &mut self.y,
                    &f0,
                    &mut self.tmp,
                    &mut self.dfdx,
                    &mut self.dfdt,
                ) {
                    Ok(()) => true,
                    Err(e) => {
                        self.error = Some(e);
                        false
                    }
                };
            self.f0 = f0;
            self.rhs_evals += self.n + 1;
            if !done {
                self.dfdx.fill(f64::NAN);
                return;
            }
        }
        self.jac_at = Some((t, x.to_vec()));
    }
}

/// The equations as diffsol sees them: `x' = f(t, x)`, no mass matrix, no parameters.
struct Equations<'s> {
    core: RefCell<Core<'s>>,
    x0: Vec<f64>,
    ctx: NalgebraContext,
}

macro_rules! op_of_equations {
    ($ty:ty) => {
        impl Op for $ty {
            type T = f64;
            type V = V;
            type M = M;
            type C = NalgebraContext;
            fn context(&self) -> &NalgebraContext {
                &self.eq.ctx
            }
            fn nstates(&self) -> usize {
                self.eq.x0.len()
            }
            fn nout(&self) -> usize {
                self.eq.x0.len()
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}

/// `f(t, x)` and its Jacobian.
struct Rhs<'e, 's> {
    eq: &'e Equations<'s>,
}
op_of_equations!(Rhs<'_, '_>);

/// The initial state.
struct Init<'e, 's> {
    eq: &'e Equations<'s>,
}
op_of_equations!(Init<'_, '_>);

impl NonLinearOp for Rhs<'_, '_> {
    fn call_inplace(&self, x: &V, t: f64, y: &mut V) {
        let mut core = self.eq.core.borrow_mut();
        core.rhs(t, x.inner().as_slice(), y.inner_mut().as_mut_slice());
    }
}

impl NonLinearOpJacobian for Rhs<'_, '_> {
    fn jac_mul_inplace(&self, x: &V, t: f64, v: &V, y: &mut V) {
        let mut core = self.eq.core.borrow_mut();
        core.jacobian(t, x.inner().as_slice());
        let (n, v, y) = (core.n, v.inner().as_slice(), y.inner_mut().as_mut_slice());
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = core.dfdx[i * n..(i + 1) * n].iter().zip(v).map(|(a, b)| a * b).sum();
        }
    }

    fn jacobian_inplace(&self, x: &V, t: f64, y: &mut M) {
        let mut core = self.eq.core.borrow_mut();
        core.jacobian(t, x.inner().as_slice());
        let n = core.n;
        // nalgebra stores column-major; the system writes row-major.
        let data = y.inner_mut().as_mut_slice();
        for j in 0..n {
            for i in 0..n {
                data[j * n + i] = core.dfdx[i * n + j];
            }
        }
    }
}

impl ConstantOp for Init<'_, '_> {
    fn call_inplace(&self, _t: f64, y: &mut V) {
        y.inner_mut().as_mut_slice().copy_from_slice(&self.eq.x0);
    }
}

impl Op for Equations<'_> {
    type T = f64;
    type V = V;
    type M = M;
    type C = NalgebraContext;
    fn context(&self) -> &NalgebraContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.x0.len()
    }
    fn nout(&self) -> usize {
        self.x0.len()
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl<'e, 's> OdeEquationsRef<'e> for Equations<'s> {
    type Mass = UnitCallable<M>;
    type Rhs = Rhs<'e, 's>;
    type Root = UnitCallable<M>;
    type Init = Init<'e, 's>;
    type Out = UnitCallable<M>;
    type Reset = UnitCallable<M>;
}

impl OdeEquations for Equations<'_> {
    fn rhs(&self) -> <Self as OdeEquationsRef<'_>>::Rhs {
        Rhs { eq: self }
    }
    fn mass(&self) -> Option<<Self as OdeEquationsRef<'_>>::Mass> {
        None
    }
    fn init(&self) -> <Self as OdeEquationsRef<'_>>::Init {
        Init { eq: self }
    }
    fn set_params(&mut self, _p: &V) {}
    fn get_params(&self, _p: &mut V) {}
}

pub(super) fn run(
    sys: &mut dyn OdeSystem,
    method: Method,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
    mut progress: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    let n = x0.len();
    let rec = Recorder::new(sys.state_names(), t0, x0, opts)?;
    let core = Core {
        sys,
        n,
        error: None,
        non_finite: None,
        rhs_evals: 0,
        jacobian_evals: 0,
        dfdx: vec![0.0; n * n],
        dfdt: vec![0.0; n],
        jac_at: None,
        f0: vec![0.0; n],
        tmp: vec![0.0; n],
        y: vec![0.0; n],
    };
    let eq = Equations { core: RefCell::new(core), x0: x0.to_vec(), ctx: NalgebraContext::default() };
    let mut builder = OdeBuilder::<M>::new().t0(t0).rtol(opts.rtol).atol([opts.atol]);
    if let Some(h) = opts.h0 {
        builder = builder.h0(h);
    }
    let mut at = Progressed { rec, t: t0, y: x0.to_vec() };
    let mut problem = match builder.build_from_eqn(eq) {
        Ok(p) => p,
        Err(e) => return Err(at.rec.solver_failed(method.name(), t0, ExternalError::new(e))),
    };
    problem.ode_options.max_number_timesteps = opts.max_steps;
    let result = match method {
        Method::Bdf => problem
            .bdf::<LS>()
            .map_err(Stop::Diffsol)
            .and_then(|s| drive(s, &mut at, tf, opts.h_max, &mut progress)),
        _ => problem
            .esdirk34::<LS>()
            .map_err(Stop::Diffsol)
            .and_then(|s| drive(s, &mut at, tf, opts.h_max, &mut progress)),
    };
    let mut core = problem.eqn.core.borrow_mut();
    at.rec.stats().rhs_evals = core.rhs_evals;
    at.rec.stats().jacobian_evals = core.jacobian_evals;
    let Progressed { mut rec, t, y } = at;
    match result {
        Ok(()) => Ok(rec.finish()),
        Err(Stop::Model(e)) => Err(e),
        Err(Stop::Diffsol(e)) => Err(if let Some(source) = core.error.take() {
            rec.rhs_failed(t, &y, source)
        } else if let DiffsolError::OdeSolverError(OdeSolverError::TooManyTimesteps { .. }) = e {
            rec.too_many(t)
        } else if let Some(i) = core.non_finite {
            rec.non_finite(t, i)
        } else {
            rec.solver_failed(method.name(), t, ExternalError::new(e))
        }),
    }
}

/// The recorder and the last accepted point.
struct Progressed {
    rec: Recorder,
    t: f64,
    y: Vec<f64>,
}

/// Why stepping ended early: diffsol gave up, or the recorder or the system stopped the run
/// (an error that already carries the trajectory).
enum Stop {
    Diffsol(DiffsolError),
    Model(ModelError),
}

/// Steps `solver` to `tf`, recording every accepted step through the dense output. diffsol
/// has no largest step: `h_max` is kept by moving its stop time to `t + h_max` after every
/// step (a step ends at the stop time at the latest).
fn drive<'a, 's: 'a, S>(
    mut solver: S,
    at: &mut Progressed,
    tf: f64,
    h_max: f64,
    progress: &mut Option<Progress>,
) -> Result<(), Stop>
where
    S: OdeSolverMethod<'a, Equations<'s>>,
{
    let n = at.y.len();
    let mut y_new = vec![0.0; n];
    let mut buf = V::zeros(n, NalgebraContext::default());
    let stop_after = |t: f64| if t + h_max < tf { t + h_max } else { tf };
    solver.set_stop_time(stop_after(at.t)).map_err(Stop::Diffsol)?;
    loop {
        let reason = solver.step();
        {
            let mut core = solver.problem().eqn.core.borrow_mut();
            if let Some(e) = core.error.take() {
                return Err(Stop::Model(at.rec.rhs_failed(at.t, &at.y, e)));
            }
            if reason.is_ok() {
                core.non_finite = None;
            }
            let s = solver.get_statistics();
            let stats = at.rec.stats();
            stats.rejected = s.number_of_error_test_failures + s.number_of_nonlinear_solver_fails;
            stats.factorizations = s.number_of_linear_solver_setups;
            stats.rhs_evals = core.rhs_evals;
            stats.jacobian_evals = core.jacobian_evals;
        }
        let reason = reason.map_err(Stop::Diffsol)?;
        let state = solver.state();
        let (t_old, t_new) = (at.t, state.t);
        y_new.copy_from_slice(state.y.inner().as_slice());
        let mut interp = |th: f64, out: &mut [f64]| {
            let tt = if th >= 1.0 { t_new } else { t_old + th * (t_new - t_old) };
            match solver.interpolate_inplace(tt, &mut buf) {
                Ok(()) => out.copy_from_slice(buf.inner().as_slice()),
                Err(_) => out.fill(f64::NAN),
            }
        };
        let stopped = at.rec.step(t_old, t_new, &y_new, &mut interp).map_err(Stop::Model)?;
        at.rec.stats().steps += 1;
        if stopped {
            return Ok(());
        }
        at.t = t_new;
        std::mem::swap(&mut at.y, &mut y_new);
        at.rec.check_blow_up(at.t, &at.y).map_err(Stop::Model)?;
        if let Some(p) = progress.as_mut() {
            p(at.t);
        }
        if at.t >= tf {
            return Ok(());
        }
        if h_max.is_finite() || matches!(reason, OdeSolverStopReason::TstopReached) {
            solver.set_stop_time(stop_after(at.t)).map_err(Stop::Diffsol)?;
        }
    }
}
