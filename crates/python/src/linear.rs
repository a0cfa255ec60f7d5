//! `poincare.lqr`: the continuous-time LQR of `poincare-nlcontrol` on NumPy matrices.

use nalgebra::DMatrix;
use poincare_nlcontrol::{eigenvalues, lqr as solve_lqr};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyComplex;

use crate::errors::{control, detached};
use crate::system::numpy_of;

/// A dense matrix from its rows, checked rectangular and finite, named `what` in errors.
fn dense(rows: &[Vec<f64>], what: &str) -> PyResult<DMatrix<f64>> {
    let ncols = rows.first().map_or(0, Vec::len);
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != ncols) {
        return Err(PyValueError::new_err(format!(
            "{what}: row {i} has {} entries, row 0 has {ncols}",
            r.len()
        )));
    }
    if let Some(x) = rows.iter().flatten().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what}: {x} is not a finite number")));
    }
    Ok(DMatrix::from_fn(rows.len(), ncols, |i, j| rows[i][j]))
}

/// Checks that `m` is `rows × cols`.
fn shape(m: &DMatrix<f64>, rows: usize, cols: usize, what: &str) -> PyResult<()> {
    if m.shape() != (rows, cols) {
        return Err(PyValueError::new_err(format!(
            "{what}: expected a {rows} × {cols} matrix, got {} × {}",
            m.nrows(),
            m.ncols()
        )));
    }
    Ok(())
}

/// The LQR of `x' = A x + B u` with the cost `∫ xᵀQx + uᵀRu dt` (rows of floats; the Python
/// wrapper `poincare.lqr` converts arrays): `(K, P, E)` with the gain `K = R⁻¹BᵀP` of
/// `u = −K x`, the stabilizing solution `P` of `AᵀP + PA − PBR⁻¹BᵀP + Q = 0` and the
/// closed-loop eigenvalues `E` of `A − BK` (sorted by real part).
#[pyfunction(name = "lqr")]
#[allow(non_snake_case)]
pub fn lqr(
    py: Python<'_>,
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    Q: Vec<Vec<f64>>,
    R: Vec<Vec<f64>>,
) -> PyResult<(Py<PyAny>, Py<PyAny>, Py<PyAny>)> {
    let (a, b, q, r) = (dense(&A, "A")?, dense(&B, "B")?, dense(&Q, "Q")?, dense(&R, "R")?);
    let n = a.nrows();
    shape(&a, n, n, "A")?;
    let m = b.ncols();
    shape(&b, n, m, "B")?;
    shape(&q, n, n, "Q")?;
    shape(&r, m, m, "R")?;
    let (s, poles) = detached(py, move || {
        let s = solve_lqr(&a, &b, &q, &r).map_err(control)?;
        let poles = eigenvalues(&(&a - &b * &s.K));
        Ok((s, poles))
    })?;
    let poles: Vec<Bound<'_, PyComplex>> =
        poles.iter().map(|z| PyComplex::from_doubles(py, z.re, z.im)).collect();
    let e = py.import("numpy")?.call_method1("array", (poles, "complex128"))?.unbind();
    Ok((numpy_of(py, &s.K)?, numpy_of(py, &s.P)?, e))
}
