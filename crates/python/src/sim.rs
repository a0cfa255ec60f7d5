//! Compiled right-hand sides and `poincare.simulate`.

use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, CompiledModel, Interruptible, JitError, ModelSystem, SweepCase, sweep_with};
use poincare_model::{
    ClosedLoopSpec, Crossing, Method, ModelError, OdeSystem, OutputTimes, SolverOptions, StopNames, StopWhen,
    simulate, with_outputs,
};
use poincare_model::{NamedValue, ValueSource};
use poincare_nlcontrol::{
    ClosedLoopRun, ControlLaw, DesignOptions, LoopRequest, System, SystemLoop, assemble_state, system_loop,
};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::columns::{Columns, given_references};
use crate::errors::{SimulationError, detached, jit};
use crate::expr::to_values;
use crate::interrupt::{raised, until_interrupted};
use crate::matrix::{check_len, numpy_array};
use crate::model::{Ode, PyModel, floats, given_states, state_values};
use crate::system::PySystem;

/// A right-hand side `f(t, x)` compiled to native code: call it with a time and a state
/// (a sequence or 1-D NumPy array) to get `x'` as a NumPy array.
#[pyclass(name = "CompiledRhs", module = "poincare", frozen)]
pub struct CompiledRhs {
    sys: Mutex<ModelSystem>,
    names: Vec<String>,
}

impl CompiledRhs {
    /// Compiles an ODE with its parameter values.
    pub(crate) fn new(py: Python<'_>, ode: &Ode) -> PyResult<CompiledRhs> {
        let sys = bind(py, ode, Method::Dopri5)?;
        let names = ode.model.states().iter().map(|s| s.to_string()).collect();
        Ok(CompiledRhs { sys: Mutex::new(sys), names })
    }
}

fn bind(py: Python<'_>, ode: &Ode, method: Method) -> PyResult<ModelSystem> {
    detached(py, || {
        let c = CompiledModel::new(&ode.model, method.uses_jacobian()).map_err(jit)?;
        c.bind(&[], &ode.theta).map_err(jit)
    })
}

#[pymethods]
impl CompiledRhs {
    /// `x' = f(t, x)`.
    fn __call__(&self, py: Python<'_>, t: f64, x: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let x = floats(x, "x")?;
        check_len(&x, self.names.len(), "x")?;
        let mut dx = vec![0.0; x.len()];
        {
            let mut sys =
                self.sys.lock().map_err(|_| SimulationError::new_err("the compiled function is poisoned"))?;
            crate::errors::guard(|| sys.rhs(t, &x, &mut dx).map_err(jit))?;
        }
        numpy_array(py, &dx, &[dx.len()])
    }

    /// The state names, in the order of `x`.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The number of states.
    fn __len__(&self) -> usize {
        self.names.len()
    }
}

/// A simulated trajectory: `t` (NumPy, length N), `x` (NumPy, N × n), `names` of the columns
/// of `x`, for a system's run `outputs` (N × k: the outputs, the references given and the
/// inputs, as `poincare simulate` records them) with `output_names`, `result["name"]` for one
/// column of either, `to_pandas()`, `plot()`.
#[pyclass(name = "SimulationResult", module = "poincare", frozen)]
pub struct SimulationResult {
    times: Vec<f64>,
    data: Vec<f64>,
    names: Vec<String>,
    steps: usize,
    rejected: usize,
    rhs_evals: usize,
    extra_names: Vec<String>,
    extra: Vec<f64>,
    /// The time of the zero crossing the run stopped at (`stop_when`), if it stopped there.
    event: Option<f64>,
}

impl SimulationResult {
    /// Appends the columns `columns` computes at every recorded point (without the GIL).
    fn add_columns(
        &mut self,
        py: Python<'_>,
        columns: impl FnOnce() -> Result<Columns, JitError> + Send,
    ) -> PyResult<()> {
        let (times, data, n) = (&self.times, &self.data, self.names.len());
        let (names, extra) = detached(py, || {
            let mut c = columns().map_err(jit)?;
            let table = c.table(times, data, n).map_err(jit)?;
            Ok((c.names.clone(), table))
        })?;
        self.extra_names = names;
        self.extra = extra;
        Ok(())
    }

    /// The result with the columns `columns` computes at every recorded point.
    fn with_columns(mut self, columns: &mut Columns) -> Result<Self, JitError> {
        self.extra = columns.table(&self.times, &self.data, self.names.len())?;
        self.extra_names = columns.names.clone();
        Ok(self)
    }

    /// Column `j` of the row-major table `data` of `width` columns.
    fn column(py: Python<'_>, data: &[f64], width: usize, j: usize) -> PyResult<Py<PyAny>> {
        let col: Vec<f64> = data.chunks_exact(width).map(|row| row[j]).collect();
        numpy_array(py, &col, &[col.len()])
    }
}

#[pymethods]
impl SimulationResult {
    /// The recorded times.
    #[getter]
    fn t(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        numpy_array(py, &self.times, &[self.times.len()])
    }

    /// The states, one row per recorded time.
    #[getter]
    fn x(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        numpy_array(py, &self.data, &[self.times.len(), self.names.len()])
    }

    /// The names of the columns of `x`.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The recorded outputs, references and inputs of a system's run, one row per recorded
    /// time (no columns for a model's run).
    #[getter]
    fn outputs(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        numpy_array(py, &self.extra, &[self.times.len(), self.extra_names.len()])
    }

    /// The names of the columns of `outputs`: output labels, `<label>_ref`, input names.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.extra_names.clone()
    }

    /// The time where the run stopped at the zero crossing of `stop_when` (its state is the
    /// last row), or `None`.
    #[getter]
    fn event_time(&self) -> Option<f64> {
        self.event
    }

    /// Solver statistics: accepted and rejected steps, right-hand side evaluations.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("steps", self.steps)?;
        d.set_item("rejected", self.rejected)?;
        d.set_item("rhs_evals", self.rhs_evals)?;
        Ok(d)
    }

    /// One column of `x` or of `outputs` by name (or `"t"`).
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        if name == "t" {
            return self.t(py);
        }
        if let Some(j) = self.names.iter().position(|n| n == name) {
            return Self::column(py, &self.data, self.names.len(), j);
        }
        if let Some(j) = self.extra_names.iter().position(|n| n == name) {
            return Self::column(py, &self.extra, self.extra_names.len(), j);
        }
        let all: Vec<&str> = self.names.iter().chain(&self.extra_names).map(String::as_str).collect();
        Err(PyKeyError::new_err(format!("no column `{name}` (columns: {})", all.join(", "))))
    }

    fn __len__(&self) -> usize {
        self.times.len()
    }

    /// Pickles the numbers (results come back from other processes, e.g. Dask workers).
    #[allow(clippy::type_complexity)]
    fn __reduce__(
        &self,
        py: Python<'_>,
    ) -> PyResult<(
        Py<PyAny>,
        (Vec<f64>, Vec<f64>, Vec<String>, [usize; 3], Vec<String>, Vec<f64>, Option<f64>),
    )> {
        let f = py.import("poincare._core")?.getattr("_result_from")?.unbind();
        Ok((
            f,
            (
                self.times.clone(),
                self.data.clone(),
                self.names.clone(),
                [self.steps, self.rejected, self.rhs_evals],
                self.extra_names.clone(),
                self.extra.clone(),
                self.event,
            ),
        ))
    }

    /// A `pandas.DataFrame` with the columns `t`, `names` and `output_names` (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let pd = py.import("pandas")?;
        let d = PyDict::new(py);
        d.set_item("t", self.t(py)?)?;
        for name in self.names.iter().chain(&self.extra_names) {
            d.set_item(name, self.__getitem__(py, name)?)?;
        }
        Ok(pd.call_method1("DataFrame", (d,))?.unbind())
    }

    /// Plots columns against `t` with matplotlib (needs matplotlib): `columns` (default the
    /// states; any of `names` and `output_names`),
    /// on the axes `ax` (default a new figure), saved to `path` when given. Returns the axes.
    #[pyo3(signature = (columns=None, ax=None, path=None))]
    fn plot(
        &self,
        py: Python<'_>,
        columns: Option<Vec<String>>,
        ax: Option<Py<PyAny>>,
        path: Option<std::path::PathBuf>,
    ) -> PyResult<Py<PyAny>> {
        let ax = match ax {
            Some(ax) => ax.into_bound(py),
            None => py.import("matplotlib.pyplot")?.call_method0("subplots")?.get_item(1)?,
        };
        let t = self.t(py)?;
        for name in columns.unwrap_or_else(|| self.names.clone()) {
            let kwargs = PyDict::new(py);
            kwargs.set_item("label", &name)?;
            ax.call_method("plot", (&t, self.__getitem__(py, &name)?), Some(&kwargs))?;
        }
        ax.call_method1("set_xlabel", ("t",))?;
        ax.call_method0("legend")?;
        if let Some(path) = path {
            ax.call_method0("get_figure")?.call_method1("savefig", (path,))?;
        }
        Ok(ax.unbind())
    }

    fn __repr__(&self) -> String {
        format!(
            "SimulationResult({} points, t = {} … {}, columns {})",
            self.times.len(),
            self.times.first().copied().unwrap_or(f64::NAN),
            self.times.last().copied().unwrap_or(f64::NAN),
            self.names.iter().chain(&self.extra_names).cloned().collect::<Vec<_>>().join(", ")
        )
    }
}

/// Integrates a model (states `q` then `p`) or a system (open loop, constant inputs) from `t0`
/// to `tf`. `x0` is a sequence or a dict by name (missing states 0); `params` a dict of the
/// parameter values (inputs of a system too); `method` `"dopri5"`, `"rosenbrock"`, `"bdf"` or
/// `"sdirk"`; `points`
/// records at that many equal intervals instead of every step; `stop_when` ends the run at the
/// zero crossing of an expression of `t`, the states, the parameters (at their values) and a
/// system's outputs (`stop_direction` `"rising"`, `"falling"` or `"either"`).
#[pyfunction]
#[pyo3(signature = (model, tf, x0 = None, params = None, t0 = 0.0, rtol = None, atol = None, method = "dopri5", points = None, law = None, reference = None, estimates = None, options = None, stop_when = None, stop_direction = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_model(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    tf: f64,
    x0: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyAny>>,
    t0: f64,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    points: Option<usize>,
    law: Option<&str>,
    reference: Option<&Bound<'_, PyAny>>,
    estimates: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
    stop_when: Option<&str>,
    stop_direction: Option<&str>,
) -> PyResult<SimulationResult> {
    let method = method_of(method)?;
    let stop = StopGiven::new(stop_when, stop_direction)?;
    let values = to_values(params, "params")?;
    if law.is_none() && (reference.is_some_and(|r| !r.is_none()) || estimates.is_some_and(|e| !e.is_none())) {
        return Err(PyValueError::new_err("reference and estimates need a control law (law=...)"));
    }
    if law.is_none() && options.is_some_and(|o| !o.is_empty()) {
        return Err(PyValueError::new_err("design options need a control law (law=...)"));
    }
    let mut opts = solver_options(t0, tf, rtol, atol, points)?;
    if let Some(law) = law {
        let given = LoopGiven { law, options, reference, x0, estimates };
        let (spec, z0, references) = design_loop(py, model, "simulate", &given, &values)?;
        let sys = &model.cast::<PySystem>()?.get().sys;
        opts.stop_when = stop.condition(spec.time, &loop_states(&spec), Some(sys), &spec.parameters)?;
        let mut cl = detached(py, || ClosedLoop::new(&spec).map_err(jit))?;
        let mut r = run(py, &mut cl, method, t0, &z0, tf, &opts)?;
        let recorded = given_references(sys.y(), reference)?;
        r.add_columns(py, || Columns::closed_loop(sys, &spec, &references, &recorded, cl.clone()))?;
        return Ok(r);
    }
    let (ode, states) = if let Ok(m) = model.cast::<PyModel>() {
        let m = m.get();
        (m.ode(py, &values)?, m.states(py)?)
    } else if let Ok(s) = model.cast::<PySystem>() {
        let s = s.get();
        (s.ode(py, &values)?, s.sys.x().to_vec())
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "simulate: expected a poincare.Model or poincare.System",
        ));
    };
    let given = given_states(x0, &states)?;
    let mut x0 = state_values(x0, &states, "x0")?;
    let params: Vec<(Expr, f64)> =
        ode.model.parameters().iter().copied().zip(ode.theta.iter().copied()).collect();
    let system = model.cast::<PySystem>().ok();
    let sys = system.as_ref().map(|s| &s.get().sys);
    opts.stop_when = stop.condition(ode.model.time(), &states, sys, &params)?;
    let mut sys = bind(py, &ode, method)?;
    // A constrained model starts on its constraints: the given values are held where they can be.
    sys.assemble(t0, &mut x0, &given).map_err(jit)?;
    if let Some(s) = system.as_ref().map(|s| s.get()).filter(|s| !s.file.constraints.is_empty()) {
        assemble_state(&s.sys, &mut x0, &params, &s.file.constraints, &given).map_err(jit)?;
    }
    let mut r = run(py, &mut sys, method, t0, &x0, tf, &opts)?;
    if let Some(s) = system {
        let sys = &s.get().sys;
        r.add_columns(py, || Columns::open_loop(sys, &params))?;
    }
    Ok(r)
}

/// What a closed loop is built from: the law's name, the design options, the references, the
/// initial state and the initial estimates, as Python gave them.
pub(crate) struct LoopGiven<'a, 'py> {
    /// The law's name (`poincare simulate --law`).
    pub law: &'a str,
    /// The design options by keyword.
    pub options: Option<&'a Bound<'py, PyDict>>,
    /// One reference per output (a list or a dict by label).
    pub reference: Option<&'a Bound<'py, PyAny>>,
    /// The plant's initial state (a sequence or a dict by name).
    pub x0: Option<&'a Bound<'py, PyAny>>,
    /// The initial estimates by name.
    pub estimates: Option<&'a Bound<'py, PyAny>>,
}

/// Designs the closed loop of a `poincare.System` under a law (without the GIL): its spec and
/// initial state `[x(0); θ̂(0)]`, with the references of the outputs. `caller` names the Python function in a type error.
pub(crate) fn design_loop(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    caller: &str,
    given: &LoopGiven<'_, '_>,
    values: &[(Expr, f64)],
) -> PyResult<(ClosedLoopSpec, Vec<f64>, Vec<Expr>)> {
    let s = model.cast::<PySystem>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!("{caller}: a control law needs a poincare.System"))
    })?;
    let s = s.get();
    let law = ControlLaw::from_name(given.law).ok_or_else(|| {
        PyValueError::new_err(format!(
            "law: `{}` is not one of {}",
            given.law,
            ControlLaw::names().join(", ")
        ))
    })?;
    let opts_design = crate::system::design_options(py, s.sys.x(), &s.file.design, given.options)?;
    let references = crate::system::references(s, given.reference)?;
    let held = given_states(given.x0, s.sys.x())?;
    let x0 = state_values(given.x0, s.sys.x(), "x0")?;
    let estimates = to_values(given.estimates, "estimates")?;
    let request = crate::system::loop_request(&s.sys, law, &x0, &estimates, &references, values);
    let sys = &s.sys;
    let mut run = detached(py, move || closed_run(sys, &opts_design, &request))?;
    // A system from a constrained model starts on its loops.
    if !s.file.constraints.is_empty() {
        let n = s.sys.x().len();
        assemble_state(&s.sys, &mut run.z0[..n], &run.design.spec.parameters, &s.file.constraints, &held)
            .map_err(jit)?;
    }
    Ok((run.design.spec, run.z0, references))
}

/// The closed loop of `request` on `sys`.
fn closed_run(sys: &System, design: &DesignOptions, request: &LoopRequest) -> PyResult<ClosedLoopRun> {
    match system_loop(sys, design, request).map_err(crate::system::loop_error)? {
        SystemLoop::Closed(run) => Ok(run),
        SystemLoop::Open(_) => Err(PyValueError::new_err("a closed loop needs a control law (law=...)")),
    }
}

/// `stop_when` and `stop_direction` as given, checked before anything is compiled.
struct StopGiven {
    expr: Option<Expr>,
    direction: Crossing,
}

impl StopGiven {
    fn new(text: Option<&str>, direction: Option<&str>) -> PyResult<StopGiven> {
        let direction = match direction {
            None | Some("either") => Crossing::Either,
            Some("rising") => Crossing::Rising,
            Some("falling") => Crossing::Falling,
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "stop_direction: `{other}` is not rising, falling or either"
                )));
            }
        };
        let expr = text
            .map(|t| poincare_cas::parse(t).map_err(|e| PyValueError::new_err(format!("stop_when {t}: {e}"))))
            .transpose()?;
        if expr.is_none() && direction != Crossing::Either {
            return Err(PyValueError::new_err("stop_direction needs stop_when"));
        }
        Ok(StopGiven { expr, direction })
    }

    /// The condition over the time `time` and `states`, with the parameters at the values of
    /// `params` and a system's outputs by label ([`StopWhen::resolve`]); an unknown name is a
    /// `SimulationError` listing the names allowed.
    fn condition(
        &self,
        time: Expr,
        states: &[Expr],
        sys: Option<&System>,
        params: &[(Expr, f64)],
    ) -> PyResult<Option<StopWhen>> {
        let Some(expr) = self.expr else { return Ok(None) };
        let outputs = outputs_of(sys);
        let names = StopNames { states, parameters: params, outputs: &outputs };
        let stop = StopWhen { time, ..StopWhen::new(expr, self.direction) };
        let stop = stop.resolve(&names).map_err(|e| SimulationError::new_err(e.to_string()))?;
        Ok(Some(stop))
    }

    /// The condition over the time `time` with a system's outputs replaced by their
    /// expressions and the parameters left by name, for [`sweep_with`] to give each case its
    /// values (the names are checked by [`StopGiven::condition`]).
    fn with_outputs(&self, time: Expr, sys: Option<&System>) -> Option<StopWhen> {
        let expr = self.expr?.subs(&outputs_of(sys));
        Some(StopWhen { time, ..StopWhen::new(expr, self.direction) })
    }
}

/// A system's outputs by label, with their expressions (none for a model).
fn outputs_of(sys: Option<&System>) -> Vec<(Expr, Expr)> {
    sys.map(|sys| sys.y().iter().zip(sys.h()).map(|(y, h)| (Expr::symbol(y), *h)).collect())
        .unwrap_or_default()
}

/// The states of a closed loop: the plant's, then the estimates.
fn loop_states(spec: &ClosedLoopSpec) -> Vec<Expr> {
    spec.states.iter().chain(&spec.estimates).copied().collect()
}

fn solver_options(
    t0: f64,
    tf: f64,
    rtol: Option<f64>,
    atol: Option<f64>,
    points: Option<usize>,
) -> PyResult<SolverOptions> {
    let mut opts = SolverOptions::default();
    if let Some(r) = rtol {
        opts.rtol = r;
    }
    if let Some(a) = atol {
        opts.atol = a;
    }
    if let Some(k) = points {
        if k == 0 {
            return Err(PyValueError::new_err("points: must be at least 1"));
        }
        opts.output = OutputTimes::Grid((0..=k).map(|i| t0 + (tf - t0) * i as f64 / k as f64).collect());
    }
    Ok(opts)
}

/// Integrates without the GIL, stopping on Ctrl-C.
fn run(
    py: Python<'_>,
    sys: &mut (dyn OdeSystem + Send),
    method: Method,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
) -> PyResult<SimulationResult> {
    let stop = AtomicBool::new(false);
    let tr = until_interrupted(py, &stop, || {
        let mut run = Interruptible { inner: sys, stop: &raised(&stop) };
        simulate(&mut run, method, t0, x0, tf, opts, None)
    })?;
    let tr = with_outputs(sys, &tr.map_err(jit)?).map_err(jit)?;
    Ok(result_of(&tr))
}

fn result_of(tr: &poincare_model::Trajectory) -> SimulationResult {
    let names = tr.names().to_vec();
    let n = names.len();
    let mut data = Vec::with_capacity(tr.len() * n);
    for k in 0..tr.len() {
        data.extend_from_slice(tr.state(k).unwrap_or(&[]));
    }
    SimulationResult {
        times: tr.times().to_vec(),
        data,
        names,
        steps: tr.stats.steps,
        rejected: tr.stats.rejected,
        rhs_evals: tr.stats.rhs_evals,
        extra_names: Vec::new(),
        extra: Vec::new(),
        event: tr.event.as_ref().map(|e| e.time),
    }
}

/// Runs every case of a sweep in parallel on Rust threads (without the GIL), one compilation
/// of the model for all (`poincare_jit::sweep_with`, stopped by Ctrl-C): `cases` is a list of
/// dicts giving states and parameters by name over `x0` and `params`. `stop_when` and
/// `stop_direction` are those of `simulate`: each case stops at its own crossing, with its own
/// parameter values, and its result's `event_time` is that time. A system's results record
/// the columns of `simulate` (its outputs and inputs at the case's values; in closed loop the
/// references given too). Returns one `SimulationResult` per case in order, or the
/// `poincare.Error` of a case that failed (not raised: the other cases are kept; a stop
/// condition naming an unknown symbol is raised before any case runs, except in closed loop,
/// where each case reports it).
#[pyfunction]
#[pyo3(signature = (model, cases, tf, x0 = None, params = None, t0 = 0.0, rtol = None, atol = None, method = "dopri5", points = None, law = None, reference = None, estimates = None, options = None, stop_when = None, stop_direction = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_cases(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    cases: &Bound<'_, PyAny>,
    tf: f64,
    x0: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyAny>>,
    t0: f64,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    points: Option<usize>,
    law: Option<&str>,
    reference: Option<&Bound<'_, PyAny>>,
    estimates: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
    stop_when: Option<&str>,
    stop_direction: Option<&str>,
) -> PyResult<Vec<Py<PyAny>>> {
    let method = method_of(method)?;
    let stop = StopGiven::new(stop_when, stop_direction)?;
    let base = to_values(params, "params")?;
    let cases: Vec<Vec<(Expr, f64)>> = cases
        .try_iter()
        .map_err(|_| pyo3::exceptions::PyTypeError::new_err("cases: expected a list of dicts"))?
        .enumerate()
        .map(|(i, c)| to_values(Some(&c?), &format!("cases[{i}]")))
        .collect::<PyResult<_>>()?;
    if let Some(law) = law {
        let opts = solver_options(t0, tf, rtol, atol, points)?;
        let given = LoopGiven { law, options, reference, x0, estimates };
        return closed_loop_sweep(py, model, &cases, &base, &given, &stop, method, t0, tf, &opts);
    }
    let first: Vec<(Expr, f64)> = base.iter().chain(cases.first().into_iter().flatten()).copied().collect();
    let (ode, states, sys) = if let Ok(m) = model.cast::<PyModel>() {
        let m = m.get();
        let states = m.states(py)?;
        let first: Vec<(Expr, f64)> = first.into_iter().filter(|(k, _)| !states.contains(k)).collect();
        (m.ode(py, &first)?, states, None)
    } else if let Ok(s) = model.cast::<PySystem>() {
        let s = s.get();
        let states = s.sys.x().to_vec();
        let first: Vec<(Expr, f64)> = first.into_iter().filter(|(k, _)| !states.contains(k)).collect();
        (s.ode(py, &first)?, states, Some(&s.sys))
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "sweep: expected a poincare.Model or poincare.System",
        ));
    };
    let x_base = state_values(x0, &states, "x0")?;
    let names = ode.model.parameters().to_vec();
    let mut runs = Vec::with_capacity(cases.len());
    for (i, case) in cases.iter().enumerate() {
        let mut initial = x_base.clone();
        let mut parameters = ode.theta.clone();
        for (k, v) in case {
            if let Some(j) = states.iter().position(|s| s == k) {
                initial[j] = *v;
            } else if let Some(j) = names.iter().position(|s| s == k) {
                parameters[j] = *v;
            } else {
                return Err(PyValueError::new_err(format!(
                    "cases[{i}]: `{k}` is neither a state nor a parameter of the model"
                )));
            }
        }
        check_len(&initial, states.len(), &format!("cases[{i}] initial state"))?;
        runs.push(SweepCase { parameters, initial });
    }
    let opts = solver_options(t0, tf, rtol, atol, points)?;
    let time = ode.model.time();
    let values = |case: &SweepCase| -> Vec<(Expr, f64)> {
        names.iter().copied().zip(case.parameters.iter().copied()).collect()
    };
    // A name the condition may not use is the caller's mistake, raised once.
    if let Some(case) = runs.first() {
        stop.condition(time, &states, sys, &values(case))?;
    }
    // The outputs written out; `sweep_with` gives each case its own parameter values.
    let opts = SolverOptions { stop_when: stop.with_outputs(time, sys), ..opts };
    let interrupt = AtomicBool::new(false);
    let results = until_interrupted(py, &interrupt, || -> PyResult<Vec<PyResult<SimulationResult>>> {
        use rayon::prelude::*;
        let compiled = CompiledModel::new(&ode.model, method.uses_jacobian()).map_err(jit)?;
        let trajectories = sweep_with(&compiled, &[], &runs, method, t0, tf, &opts, &raised(&interrupt));
        // A system's results record the columns of `simulate`: its outputs and inputs.
        Ok(runs
            .par_iter()
            .zip(trajectories)
            .map(|(case, tr)| {
                let r = result_of(&tr.map_err(jit)?);
                let Some(sys) = sys else { return Ok(r) };
                let mut columns = Columns::open_loop(sys, &values(case)).map_err(jit)?;
                r.with_columns(&mut columns).map_err(jit)
            })
            .collect())
    })??;
    results
        .into_iter()
        .map(|r| match r {
            Ok(r) => Ok(Py::new(py, r)?.into_any()),
            Err(e) => Ok(e.into_value(py).into_any()),
        })
        .collect()
}

fn method_of(method: &str) -> PyResult<Method> {
    match method {
        "dopri5" => Ok(Method::Dopri5),
        "rosenbrock" | "rosenbrock23" => Ok(Method::Rosenbrock23),
        "bdf" => Ok(Method::Bdf),
        "sdirk" => Ok(Method::Sdirk),
        other => {
            Err(PyValueError::new_err(format!("method: `{other}` is not dopri5, rosenbrock, bdf or sdirk")))
        }
    }
}

/// A result from pickled numbers.
#[pyfunction(name = "_result_from")]
#[pyo3(signature = (times, data, names, stats, extra_names = Vec::new(), extra = Vec::new(), event = None))]
pub fn result_from(
    times: Vec<f64>,
    data: Vec<f64>,
    names: Vec<String>,
    stats: [usize; 3],
    extra_names: Vec<String>,
    extra: Vec<f64>,
    event: Option<f64>,
) -> PyResult<SimulationResult> {
    if data.len() != times.len() * names.len() || extra.len() != times.len() * extra_names.len() {
        return Err(PyValueError::new_err("a simulation result of inconsistent size"));
    }
    let [steps, rejected, rhs_evals] = stats;
    Ok(SimulationResult { times, data, names, steps, rejected, rhs_evals, extra_names, extra, event })
}

/// A sweep of closed loops: every case designs, compiles and runs its own loop (the plant's
/// true parameter values enter the loop), in parallel on Rust threads; each result records
/// the columns of `simulate` (outputs, references given, inputs). Ctrl-C stops it as it stops
/// `sweep_with`: `stop` is checked before each case designs its law and again before it
/// compiles (a case not started reports `ModelError::Interrupted` at `t0`), and at every
/// right-hand-side evaluation of the cases running ([`Interruptible`]).
#[allow(clippy::too_many_arguments)]
fn closed_loop_sweep(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    cases: &[Vec<(Expr, f64)>],
    base: &[(Expr, f64)],
    given: &LoopGiven<'_, '_>,
    stop_given: &StopGiven,
    method: Method,
    t0: f64,
    tf: f64,
    opts: &SolverOptions,
) -> PyResult<Vec<Py<PyAny>>> {
    use rayon::prelude::*;
    let s = model.cast::<PySystem>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err("sweep: a control law needs a poincare.System")
    })?;
    let s = s.get();
    let (law, options, reference) = (given.law, given.options, given.reference);
    let (x0, estimates) = (given.x0, given.estimates);
    let law = ControlLaw::from_name(law).ok_or_else(|| {
        PyValueError::new_err(format!("law: `{law}` is not one of {}", ControlLaw::names().join(", ")))
    })?;
    let design_opts = crate::system::design_options(py, s.sys.x(), &s.file.design, options)?;
    let references = crate::system::references(s, reference)?;
    let x_base = state_values(x0, s.sys.x(), "x0")?;
    let est_base = to_values(estimates, "estimates")?;
    let base = crate::system::loop_request(&s.sys, law, &x_base, &est_base, &references, base);
    // Each case's values override the base: states, parameters or estimates by name.
    let runs: Vec<LoopRequest> = cases
        .iter()
        .map(|case| {
            let mut r = base.clone();
            r.values
                .extend(case.iter().map(|(k, v)| NamedValue::new(k.to_string(), *v, ValueSource::Override)));
            r
        })
        .collect();
    let sys = &s.sys;
    let given = given_references(sys.y(), reference)?;
    let stop = AtomicBool::new(false);
    let results: Vec<Result<SimulationResult, PyErr>> = until_interrupted(py, &stop, || {
        let stopped = raised(&stop);
        runs.par_iter()
            .map(|request| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    // Once Ctrl-C has raised `stop`, a case not yet designed or compiled does
                    // not start, as in `sweep_with`.
                    let started =
                        || if stopped() { Err(jit(ModelError::Interrupted { time: t0 })) } else { Ok(()) };
                    started()?;
                    let ClosedLoopRun { design, z0, .. } = closed_run(sys, &design_opts, request)?;
                    let spec = &design.spec;
                    // The case's stop condition, with the loop's states and parameter values.
                    let stop_when =
                        stop_given.condition(spec.time, &loop_states(spec), Some(sys), &spec.parameters)?;
                    let opts = SolverOptions { stop_when, ..opts.clone() };
                    started()?;
                    let mut cl = ClosedLoop::new(spec).map_err(jit)?;
                    let mut run = Interruptible { inner: &mut cl, stop: &stopped };
                    let tr = simulate(&mut run, method, t0, &z0, tf, &opts, None).map_err(jit)?;
                    // The columns `simulate` records: outputs, references given, inputs.
                    let mut c = Columns::closed_loop(sys, &design.spec, &references, &given, cl.clone())
                        .map_err(jit)?;
                    result_of(&tr).with_columns(&mut c).map_err(jit)
                }))
                .unwrap_or_else(|_| {
                    Err(crate::errors::InternalError::new_err("internal error: a sweep case panicked"))
                })
            })
            .collect()
    })?;
    results
        .into_iter()
        .map(|r| match r {
            Ok(r) => Ok(Py::new(py, r)?.into_any()),
            Err(e) => Ok(e.into_value(py).into_any()),
        })
        .collect()
}
