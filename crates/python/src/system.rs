//! `poincare.System`: a control-affine system `x' = f(x; θ) + g(x; θ) u`, `y = h(x)`.

use nalgebra::DMatrix;
use poincare_cas::{Expr, Matrix};
use poincare_model::{NamedValue, ValueError, ValueSource};
use poincare_nlcontrol::adaptive::AdaptiveOptions;
use poincare_nlcontrol::{
    ControlLaw, DesignOptions, Generic, LoopError, LoopRequest, System, SystemFile, SystemLoop,
    design_by_name, design_names, linearize, make_system, system_loop, zero_dynamics,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::defaults::FileDefaults;
use crate::errors::{ControlError, control, detached};
use crate::expr::{PyExpr, to_exprs, to_pairs, to_symbols, to_values};
use crate::matrix::{PyMatrix, numpy_array};
use crate::model::Ode;
use crate::model::{state_values, vector_values};
use crate::to_python::{to_py, to_value};

/// A control system. `System(states, inputs, f, g, h, params=())` with `g` an `n × m`
/// `Matrix` (or list of rows), or `poincare.load_system(path)` for a system file.
#[pyclass(name = "System", module = "poincare", frozen)]
pub struct PySystem {
    /// The system.
    pub sys: System,
    /// The file's `[simulate]` table and `[design]` options (empty when built in Python).
    pub(crate) file: FileDefaults,
}

fn exprs(v: &[Expr]) -> Vec<PyExpr> {
    v.iter().map(|e| PyExpr::from(*e)).collect()
}

/// A NumPy array of a dense matrix.
pub(crate) fn numpy_of(py: Python<'_>, m: &DMatrix<f64>) -> PyResult<Py<PyAny>> {
    let data: Vec<f64> = (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)])).collect();
    numpy_array(py, &data, &[m.nrows(), m.ncols()])
}

impl PySystem {
    /// The open loop `x' = f + g u` as an ODE ([`system_loop`] without a law): inputs and
    /// parameters take constant values from `values` (inputs default to 0).
    pub(crate) fn ode(&self, py: Python<'_>, values: &[(Expr, f64)]) -> PyResult<Ode> {
        let request = LoopRequest {
            values: values
                .iter()
                .map(|(k, v)| NamedValue::new(k.to_string(), *v, ValueSource::Override))
                .collect(),
            ..LoopRequest::default()
        };
        let sys = &self.sys;
        detached(py, move || {
            match system_loop(sys, &DesignOptions::default(), &request).map_err(loop_error)? {
                SystemLoop::Open(run) => {
                    Ok(Ode { model: run.model, theta: run.parameters.iter().map(|p| p.1).collect() })
                }
                SystemLoop::Closed(_) => {
                    Err(ControlError::new_err("the open loop of a system has no control law"))
                }
            }
        })
    }
}

/// The request of a closed loop under `law`: the plant's initial state `x0`, the initial
/// estimates, one reference per output and the parameters' values.
pub(crate) fn loop_request(
    sys: &System,
    law: ControlLaw,
    x0: &[f64],
    estimates: &[(Expr, f64)],
    references: &[Expr],
    values: &[(Expr, f64)],
) -> LoopRequest {
    let initial =
        sys.x().iter().zip(x0).map(|(s, v)| NamedValue::new(s.to_string(), *v, ValueSource::Initial));
    let parameters = values.iter().map(|(k, v)| NamedValue::new(k.to_string(), *v, ValueSource::Parameters));
    LoopRequest {
        law: Some(law),
        values: initial.chain(parameters).collect(),
        estimates: estimates.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        references: sys.y().iter().cloned().zip(references.iter().copied()).collect(),
        ..LoopRequest::default()
    }
}

/// The Python exception for a loop that cannot be built.
pub(crate) fn loop_error(e: LoopError) -> PyErr {
    match e {
        LoopError::Values(ValueError::NotAParameter { name, known }) => {
            pyo3::exceptions::PyValueError::new_err(format!(
                "params: `{name}` is not a parameter of the system (known: {})",
                known.join(", ")
            ))
        }
        LoopError::Values(ValueError::Unknown { name, .. }) => pyo3::exceptions::PyValueError::new_err(
            format!("`{name}` is neither a state nor a parameter of the system (nor one of its inputs)"),
        ),
        LoopError::System(e) | LoopError::Design { source: e, .. } => control(e),
        LoopError::Model(e) => crate::errors::jit(e),
        other => ControlError::new_err(other.to_string()),
    }
}

/// Reads a control-system file (docs/system-format.md).
#[pyfunction]
pub fn load_system(py: Python<'_>, path: std::path::PathBuf) -> PyResult<PySystem> {
    detached(py, move || {
        let file = path.display().to_string();
        let f = SystemFile::load(&path).map_err(|e| ControlError::new_err(format!("{file}: {e}")))?;
        let sys = f.system().map_err(|e| ControlError::new_err(format!("{file}: {e}")))?;
        Ok(PySystem { sys, file: FileDefaults::of_system_file(&f, &file)? })
    })
}

#[pymethods]
impl PySystem {
    /// `System(states, inputs, f, g, h, params=())`.
    #[new]
    #[pyo3(signature = (states, inputs, f, g, h, params = None))]
    fn new(
        py: Python<'_>,
        states: &Bound<'_, PyAny>,
        inputs: &Bound<'_, PyAny>,
        f: &Bound<'_, PyAny>,
        g: &Bound<'_, PyAny>,
        h: &Bound<'_, PyAny>,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySystem> {
        let x = to_symbols(states, "states")?;
        let u = to_symbols(inputs, "inputs")?;
        let f = to_exprs(f, "f")?;
        let g = match g.cast::<PyMatrix>() {
            Ok(m) => m.get().m.clone(),
            Err(_) => {
                let rows: Vec<Vec<Expr>> = g
                    .try_iter()
                    .map_err(|_| {
                        pyo3::exceptions::PyTypeError::new_err("g: expected a Matrix or a list of rows")
                    })?
                    .map(|r| to_exprs(&r?, "g"))
                    .collect::<PyResult<_>>()?;
                if rows.is_empty() {
                    Matrix::zeros(x.len(), 0)
                } else {
                    crate::errors::guard(|| Matrix::from_rows(rows).map_err(crate::errors::cas))?
                }
            }
        };
        let h = to_exprs(h, "h")?;
        let theta = match params {
            Some(p) if !p.is_none() => to_symbols(p, "params")?,
            _ => Vec::new(),
        };
        detached(py, move || {
            let sys = make_system()
                .states(&x)
                .inputs(&u)
                .parameters(&theta)
                .f(&f)
                .g(g)
                .h(&h)
                .build()
                .map_err(control)?;
            Ok(PySystem { sys, file: FileDefaults::default() })
        })
    }

    /// The states.
    #[getter]
    fn states(&self) -> Vec<PyExpr> {
        exprs(self.sys.x())
    }

    /// The inputs.
    #[getter]
    fn inputs(&self) -> Vec<PyExpr> {
        exprs(self.sys.u())
    }

    /// The unknown parameters θ.
    #[getter]
    fn params(&self) -> Vec<PyExpr> {
        exprs(self.sys.theta())
    }

    /// The output names.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.sys.y().to_vec()
    }

    /// The drift `f`.
    #[getter]
    fn f(&self) -> PyMatrix {
        crate::matrix::column(self.sys.f())
    }

    /// The input matrix `g` (`n × m`).
    #[getter]
    fn g(&self) -> PyMatrix {
        self.sys.g().clone().into()
    }

    /// The outputs `h`.
    #[getter]
    fn h(&self) -> PyMatrix {
        crate::matrix::column(self.sys.h())
    }

    /// The relative degree of each output (`None` when infinite), decided at random points.
    fn relative_degree(&self, py: Python<'_>) -> PyResult<Vec<Option<usize>>> {
        let sys = &self.sys;
        detached(py, move || Ok(sys.vector_relative_degree(&Generic::default()).degrees))
    }

    /// The decoupling matrix: a dict with `r` (relative degrees), `D` (`p × m` Matrix), `c`
    /// (a column: `y^(r) = c + D u`) and the generic `rank` of `D`.
    fn decoupling<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sys = &self.sys;
        let d = detached(py, move || sys.decoupling(&Generic::default()).map_err(control))?;
        let out = PyDict::new(py);
        out.set_item("r", d.r.clone())?;
        out.set_item("D", PyMatrix::from(d.D.clone()))?;
        out.set_item("c", crate::matrix::column(&d.c))?;
        out.set_item("rank", d.rank)?;
        Ok(out)
    }

    /// The zero dynamics: a dict with the `constraints` ξ(x) = 0, the complementary
    /// coordinates `eta`, the input `u_star` holding the outputs at zero and `eta_dot`.
    fn zero_dynamics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sys = &self.sys;
        let z = detached(py, move || {
            zero_dynamics(sys, &DesignOptions::default(), &Generic::default()).map_err(control)
        })?;
        let out = PyDict::new(py);
        out.set_item("constraints", exprs(&z.constraints))?;
        out.set_item("eta", exprs(&z.eta))?;
        out.set_item("u_star", exprs(&z.u_star))?;
        out.set_item("eta_dot", exprs(&z.eta_dot))?;
        // True where `u_star` holds symbols for the least-norm solution of D u* = -c, solved
        // numerically state by state (a decoupling matrix too large to invert symbolically).
        out.set_item("u_star_numeric", z.u_star_numeric)?;
        Ok(out)
    }

    /// The linearization at `point` with the parameters' values `params`: a
    /// `control.StateSpace` when python-control is installed (and `numpy` is false), else the
    /// NumPy arrays `(A, B, C, D)`. `point` is one value per state in state order (a NumPy
    /// array, a list or a tuple: python-control's `xeq`) or a dict of state and input values
    /// (by symbol or name; others 0); `u` the inputs in input order (`ueq`; 0 by default).
    #[pyo3(signature = (point = None, params = None, numpy = false, *, u = None))]
    fn linearize(
        &self,
        py: Python<'_>,
        point: Option<&Bound<'_, PyAny>>,
        params: Option<&Bound<'_, PyAny>>,
        numpy: bool,
        u: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let mut point = match point {
            Some(p) if !p.is_none() => state_point(p, self.sys.x(), "point")?,
            _ => Vec::new(),
        };
        let (states, inputs) = (self.sys.x(), self.sys.u());
        if let Some((k, _)) = point.iter().find(|(k, _)| !states.contains(k) && !inputs.contains(k)) {
            let list = |v: &[Expr]| v.iter().map(|e| e.to_string()).collect::<Vec<_>>().join(", ");
            return Err(PyValueError::new_err(format!(
                "point: `{k}` is neither a state ({}) nor an input ({}); parameters go in params",
                list(states),
                list(inputs)
            )));
        }
        if let Some(u) = u.filter(|u| !u.is_none()) {
            let values = vector_values(Some(u), inputs, "u", "input")?;
            if let Some((k, _)) = point.iter().find(|(k, _)| inputs.contains(k)) {
                return Err(PyValueError::new_err(format!("u: the input `{k}` is given in point too")));
            }
            point.extend(inputs.iter().copied().zip(values.into_iter().map(Expr::float)));
        }
        // python-control's `linearize(sys, xeq, ueq)` passes the inputs second: here that is
        // `params`, a dict.
        if let Some(p) = params.filter(|p| !p.is_none() && p.cast::<PyDict>().is_err()) {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "params: expected a dict of parameter values, got {}; the inputs in order go in u=",
                p.get_type().name()?
            )));
        }
        let values = to_values(params, "params")?;
        let sys = &self.sys;
        let lin = detached(py, move || linearize(sys, &point).numeric(&values).map_err(control))?;
        let abcd =
            (numpy_of(py, &lin.A)?, numpy_of(py, &lin.B)?, numpy_of(py, &lin.C)?, numpy_of(py, &lin.D)?);
        if !numpy && let Ok(ctl) = py.import("control") {
            return Ok(ctl.call_method1("ss", abcd)?.unbind());
        }
        Ok(PyTuple::new(py, [abcd.0, abcd.1, abcd.2, abcd.3])?.into_any().unbind())
    }

    /// Runs the registered design `method` (see `poincare.designs()`) and returns its result
    /// as a dict (expressions as `Expr`). Options: `order`, `point` (a dict of state values,
    /// or one number per state in state order),
    /// `eta` (complementary coordinates) and, for the adaptive designs, `poles` (one list, or
    /// one list per output; complex poles as Python complex numbers), `observer_poles`,
    /// `gain` (a number or one per unknown) and `step_gains`. A system read from a file takes
    /// the method and the options of its `[design]` table as defaults; keywords replace them
    /// key by key.
    #[pyo3(signature = (method = None, **options))]
    fn design(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Py<PyAny>> {
        let opts = design_options(py, self.sys.x(), &self.file.design, options)?;
        let sys = &self.sys;
        let name = match method.map(str::to_string).or_else(|| self.file.method.clone()) {
            Some(name) => name,
            None => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "design: no method given and the system has no [design] method",
                ));
            }
        };
        let value = detached(py, move || {
            let d = design_by_name(&name).map_err(control)?;
            let result = d.run(sys, &opts, &Generic::default()).map_err(control)?;
            to_value(&result).map_err(|e| ControlError::new_err(format!("{name}: {e}")))
        })?;
        to_py(py, value)
    }

    /// The open-loop right-hand side `x' = f + g u` compiled to native code, the inputs and
    /// parameters bound to constants from `params` (inputs default 0): `f(t, x)`.
    #[pyo3(signature = (params = None))]
    fn compile(
        &self,
        py: Python<'_>,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<crate::sim::CompiledRhs> {
        let values = to_values(params, "params")?;
        let ode = self.ode(py, &values)?;
        crate::sim::CompiledRhs::new(py, &ode)
    }

    /// The file's `[simulate]` table as a dict (`None` for a system built in Python or a
    /// file without one): the defaults of `poincare.simulate`, `sweep` and `codegen`.
    #[getter]
    fn simulate_table(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.file.simulate_table(py)
    }

    /// Pickles as the system's JSON and the file's defaults.
    fn __reduce__(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, (String, String))> {
        let f = py.import("poincare._core")?.getattr("_system_from_json")?.unbind();
        Ok((f, (self.sys.to_json().map_err(control)?, self.file.to_json()?)))
    }

    fn __repr__(&self) -> String {
        let names = |v: &[Expr]| v.iter().map(|e| e.to_string()).collect::<Vec<_>>().join(", ");
        format!(
            "System(states=[{}], inputs=[{}], outputs={:?})",
            names(self.sys.x()),
            names(self.sys.u()),
            self.sys.y()
        )
    }
}

/// The registered designs: a dict from name to a one-line description.
#[pyfunction]
pub fn designs(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for name in design_names() {
        let design = design_by_name(name).map_err(control)?;
        d.set_item(name, design.description())?;
    }
    Ok(d)
}

/// A point in state space: one number per state in state order (a list, a tuple or a 1-D
/// NumPy array: python-control's `xeq`, refused naming the states when its length is wrong),
/// or a dict `{state or input (or its name): value}` or a sequence of such pairs.
pub(crate) fn state_point(
    obj: &Bound<'_, PyAny>,
    states: &[Expr],
    what: &str,
) -> PyResult<Vec<(Expr, Expr)>> {
    let first_is_pair = (obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok())
        && obj.get_item(0).is_ok_and(|first| first.cast::<PyTuple>().is_ok());
    if obj.cast::<PyDict>().is_ok() || first_is_pair {
        return to_pairs(obj, what);
    }
    let x = state_values(Some(obj), states, what)?;
    Ok(states.iter().copied().zip(x.into_iter().map(Expr::float)).collect())
}

/// Design options from keyword arguments over `base` (a file's `[design]` options), key by
/// key: `order`, `point`, `eta`, and the adaptive options `poles`, `observer_poles`, `gain`,
/// `step_gains` (read as the library's `AdaptiveOptions`).
pub(crate) fn design_options(
    py: Python<'_>,
    s_states: &[Expr],
    base: &DesignOptions,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<DesignOptions> {
    let mut opts = base.clone();
    let Some(options) = options else { return Ok(opts) };
    let adaptive = PyDict::new(py);
    for (k, v) in options.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "order" => opts.order = Some(v.extract()?),
            "point" => opts.point = state_point(&v, s_states, "point")?,
            "eta" => opts.eta = to_exprs(&v, "eta")?,
            _ => adaptive.set_item(key, v)?,
        }
    }
    if !adaptive.is_empty() {
        let text: String =
            py.import("poincare._options")?.call_method1("adaptive_json", (adaptive,))?.extract()?;
        let read = |e: serde_json::Error| ControlError::new_err(format!("design options: {e}"));
        let mut merged = serde_json::to_value(&opts.adaptive).map_err(read)?;
        let given: serde_json::Value = serde_json::from_str(&text).map_err(read)?;
        if let (Some(m), serde_json::Value::Object(g)) = (merged.as_object_mut(), given) {
            m.extend(g);
        }
        opts.adaptive = serde_json::from_value::<AdaptiveOptions>(merged).map_err(read)?;
    }
    Ok(opts)
}

/// The reference of each output: `None` (all zero), a list with one expression (or text) per
/// output, or a dict by output label (missing outputs 0).
pub(crate) fn references(s: &PySystem, reference: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Expr>> {
    let labels = s.sys.y();
    let mut out = vec![Expr::zero(); labels.len()];
    let Some(r) = reference.filter(|r| !r.is_none()) else { return Ok(out) };
    let read = |v: &Bound<'_, PyAny>| -> PyResult<Expr> {
        if let Ok(text) = v.extract::<String>() {
            return crate::errors::guard(|| poincare_cas::parse(&text).map_err(crate::errors::cas));
        }
        crate::expr::to_expr(v, "reference")
    };
    if let Ok(d) = r.cast::<PyDict>() {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let i = labels.iter().position(|l| *l == k).ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "reference: `{k}` is not an output (outputs: {})",
                    labels.join(", ")
                ))
            })?;
            out[i] = read(&v)?;
        }
        return Ok(out);
    }
    let items: Vec<Bound<'_, PyAny>> = r.try_iter()?.collect::<PyResult<_>>()?;
    if items.len() != labels.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "reference: expected {} values (one per output), got {}",
            labels.len(),
            items.len()
        )));
    }
    for (o, v) in out.iter_mut().zip(&items) {
        *o = read(v)?;
    }
    Ok(out)
}

/// A system from its JSON and its file's defaults (what pickling stores).
#[pyfunction(name = "_system_from_json")]
#[pyo3(signature = (text, defaults = None))]
pub fn system_from_json(text: &str, defaults: Option<&str>) -> PyResult<PySystem> {
    let file = defaults.map(FileDefaults::from_json).transpose()?.unwrap_or_default();
    crate::errors::guard(|| Ok(PySystem { sys: System::from_json(text).map_err(control)?, file }))
}
