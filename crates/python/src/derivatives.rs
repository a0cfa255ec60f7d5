//! `Model.derivatives`, `Model.inverse_dynamics` and `Model.inverse_dynamics_derivatives`: the
//! derivatives of a multibody model's forward dynamics and its recursive Newton–Euler inverse
//! dynamics with their derivatives, derived and compiled to native code on first use and kept
//! with the model.

use std::sync::{Mutex, OnceLock};

use poincare_cas::Expr;
use poincare_jit::Jit;
use poincare_multibody::{
    CompiledDerivatives, CompiledInverseDerivatives, CompiledInverseDynamics, MultibodyError,
    derivative_factors, inverse_dynamics, inverse_dynamics_derivatives,
};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{detached, jit, model};
use crate::expr::to_values;
use crate::matrix::numpy_array;
use crate::model::{PyModel, state_values};

/// A model's compiled derivatives (in the coordinates and in the tangent space) and inverse
/// dynamics, each made on first use.
#[derive(Default)]
pub(crate) struct Cache {
    derivatives: [OnceLock<Mutex<CompiledDerivatives<Jit>>>; 2],
    inverse: OnceLock<Mutex<CompiledInverseDynamics<Jit>>>,
    inverse_derivatives: [OnceLock<Mutex<CompiledInverseDerivatives<Jit>>>; 2],
}

/// `f` of the cell's value, made by `make` (without the GIL) if it is not yet there.
fn with_cell<T: Send, R>(
    py: Python<'_>,
    cell: &OnceLock<Mutex<T>>,
    make: impl FnOnce() -> PyResult<T> + Send,
    f: impl FnOnce(&mut T) -> PyResult<R>,
) -> PyResult<R> {
    if cell.get().is_none() {
        let made = detached(py, make)?;
        let _ = cell.set(Mutex::new(made));
    }
    let mut guard = cell.get().expect("set above").lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    f(&mut guard)
}

/// The values of `names` from `params` (a dict by symbol or name): given ones, 0 for inputs,
/// and an error naming the declared parameters without a value.
fn parameter_values(names: &[Expr], params: &[(Expr, f64)], declared: &[Expr]) -> PyResult<Vec<f64>> {
    let mut missing = Vec::new();
    let values = names
        .iter()
        .map(|s| match params.iter().find(|(k, _)| k == s) {
            Some((_, v)) => *v,
            None => {
                if declared.contains(s) {
                    missing.push(s.to_string());
                }
                0.0
            }
        })
        .collect();
    if missing.is_empty() {
        Ok(values)
    } else {
        missing.sort();
        Err(model(MultibodyError::MissingValues { names: missing }))
    }
}

/// A column-major `rows × cols` block as a 2-D NumPy array in Fortran order.
fn fortran(py: Python<'_>, data: &[f64], rows: usize, cols: usize) -> PyResult<Py<PyAny>> {
    let a = numpy_array(py, data, &[cols, rows])?;
    Ok(a.bind(py).getattr("T")?.unbind())
}

/// `(dpdot_dq, dpdot_dv, dpdot_dtau)` of the model's articulated-body forward dynamics at
/// `(q, v, tau)` (`tau` added to the model's forces, its inputs 0 unless `params` gives them),
/// compiled from [`derivative_factors`]: `∂p'/∂x = −M⁻¹ ∂τ/∂x` with the products in numbers.
#[pyfunction(name = "_model_derivatives")]
#[pyo3(signature = (m, q, v, tau, params = None, tangent = false))]
pub fn model_derivatives<'py>(
    py: Python<'py>,
    m: PyRef<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
    tangent: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let (system, declared, cache) = m.multibody()?;
    let given = to_values(params, "params")?;
    let make = || -> PyResult<CompiledDerivatives<Jit>> {
        let f = derivative_factors(system).map_err(model)?;
        CompiledDerivatives::<Jit>::from_factors(&f, tangent).map_err(jit)
    };
    let (qn, pn) = (system.q(), system.p());
    let qv = state_values(Some(q), &qn, "q")?;
    let pv = state_values(Some(v), &pn, "v")?;
    let tv = state_values(Some(tau), &pn, "tau")?;
    let (n, nq) = (pn.len(), qn.len());
    let out = with_cell(py, &cache.derivatives[usize::from(tangent)], make, |f| {
        let theta = parameter_values(f.parameters(), &given, declared)?;
        let mut out = f.values();
        f.eval(&qv, &pv, &tv, &theta, &mut out).map_err(model)?;
        Ok(out)
    })?;
    let cols = if tangent { n } else { nq };
    let items = [
        fortran(py, &out.dpdot_dq, n, cols)?,
        fortran(py, &out.dpdot_dp, n, n)?,
        fortran(py, &out.dpdot_dtau, n, n)?,
    ];
    PyTuple::new(py, items)
}

/// `τ(q, v, a)` of the model's recursive Newton–Euler inverse dynamics: the generalized forces
/// that, added to the model's (its inputs 0 unless `params` gives them), make `p' = a`.
#[pyfunction(name = "_model_inverse_dynamics")]
#[pyo3(signature = (m, q, v, a, params = None))]
pub fn model_inverse_dynamics<'py>(
    py: Python<'py>,
    m: PyRef<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let (system, declared, cache) = m.multibody()?;
    let given = to_values(params, "params")?;
    let make = || -> PyResult<CompiledInverseDynamics<Jit>> {
        let id = inverse_dynamics(system).map_err(model)?;
        CompiledInverseDynamics::<Jit>::new(&id).map_err(jit)
    };
    let (qn, pn) = (system.q(), system.p());
    let qv = state_values(Some(q), &qn, "q")?;
    let pv = state_values(Some(v), &pn, "v")?;
    let av = state_values(Some(a), &pn, "a")?;
    let tau = with_cell(py, &cache.inverse, make, |f| {
        let theta = parameter_values(f.parameters(), &given, declared)?;
        let mut tau = vec![0.0; pv.len()];
        f.eval(&qv, &pv, &av, &theta, &mut tau).map_err(model)?;
        Ok(tau)
    })?;
    let n = tau.len();
    numpy_array(py, &tau, &[n])
}

/// `(dtau_dq, dtau_dv, dtau_da)` of the model's recursive Newton–Euler inverse dynamics at
/// `(q, v, a)`.
#[pyfunction(name = "_model_inverse_dynamics_derivatives")]
#[pyo3(signature = (m, q, v, a, params = None, tangent = false))]
pub fn model_inverse_dynamics_derivatives<'py>(
    py: Python<'py>,
    m: PyRef<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
    tangent: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let (system, declared, cache) = m.multibody()?;
    let given = to_values(params, "params")?;
    let make = || -> PyResult<CompiledInverseDerivatives<Jit>> {
        let d = inverse_dynamics_derivatives(system).map_err(model)?;
        CompiledInverseDerivatives::<Jit>::new(&d, tangent).map_err(jit)
    };
    let (qn, pn) = (system.q(), system.p());
    let qv = state_values(Some(q), &qn, "q")?;
    let pv = state_values(Some(v), &pn, "v")?;
    let av = state_values(Some(a), &pn, "a")?;
    let (n, nq) = (pn.len(), qn.len());
    let out = with_cell(py, &cache.inverse_derivatives[usize::from(tangent)], make, |f| {
        let theta = parameter_values(f.parameters(), &given, declared)?;
        let mut out = f.values();
        f.eval(&qv, &pv, &av, &theta, &mut out).map_err(model)?;
        Ok(out)
    })?;
    let cols = if tangent { n } else { nq };
    let items = [
        fortran(py, &out.dtau_dq, n, cols)?,
        fortran(py, &out.dtau_dp, n, n)?,
        fortran(py, &out.dtau_da, n, n)?,
    ];
    PyTuple::new(py, items)
}
