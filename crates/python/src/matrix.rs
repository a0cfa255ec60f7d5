//! `poincare.Matrix`: a dense matrix of expressions.

use poincare_cas::{Expr, Matrix, to_latex};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};

use crate::errors::{ExprError, cas, detached, guard};
use crate::expr::{PyExpr, to_exprs, to_pairs, to_symbols, to_values, try_expr};

/// A matrix of expressions: `Matrix([[a, b], [c, d]])`, or `Matrix([a, b])` for a column.
#[pyclass(name = "Matrix", module = "poincare", frozen)]
#[derive(Clone)]
pub struct PyMatrix {
    /// The matrix.
    pub m: Matrix,
}

impl From<Matrix> for PyMatrix {
    fn from(m: Matrix) -> Self {
        PyMatrix { m }
    }
}

/// A column of expressions as a matrix.
pub(crate) fn column(v: &[Expr]) -> PyMatrix {
    Matrix::column(v).into()
}

/// A flat row-major `Vec<f64>` as a NumPy array of the given shape.
pub(crate) fn numpy_array(py: Python<'_>, data: &[f64], shape: &[usize]) -> PyResult<Py<PyAny>> {
    static FROMBUFFER: pyo3::sync::PyOnceLock<Py<PyAny>> = pyo3::sync::PyOnceLock::new();
    let frombuffer = FROMBUFFER.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
        Ok(py.import("numpy")?.getattr("frombuffer")?.unbind())
    })?;
    let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_ne_bytes()).collect();
    // A bytearray is writable, so the array over it is too and owns its memory through it.
    let b = pyo3::types::PyByteArray::new(py, &bytes);
    let a = frombuffer.bind(py).call1((b, float64_dtype(py)?))?;
    if shape.len() == 1 {
        return Ok(a.unbind());
    }
    Ok(a.call_method1("reshape", (PyTuple::new(py, shape)?,))?.unbind())
}

/// NumPy's float64 dtype (native byte order), looked up once: passing the dtype object
/// instead of its name saves NumPy parsing the name at every call.
pub(crate) fn float64_dtype(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static DTYPE: pyo3::sync::PyOnceLock<Py<PyAny>> = pyo3::sync::PyOnceLock::new();
    let d = DTYPE.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
        Ok(py.import("numpy")?.call_method1("dtype", ("float64",))?.unbind())
    })?;
    Ok(d.bind(py))
}

fn matrix_from(obj: &Bound<'_, PyAny>) -> PyResult<Matrix> {
    if let Ok(m) = obj.cast::<PyMatrix>() {
        return Ok(m.get().m.clone());
    }
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err("Matrix: expected a list of rows, got str"));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| PyTypeError::new_err("Matrix: expected a list of rows or a list of expressions"))?
        .collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Ok(Matrix::zeros(0, 0));
    }
    if try_expr(&items[0])?.is_some() {
        let col = to_exprs(obj, "Matrix")?;
        return Ok(Matrix::column(&col));
    }
    let rows: Vec<Vec<Expr>> = items.iter().map(|r| to_exprs(r, "Matrix row")).collect::<PyResult<_>>()?;
    guard(|| Matrix::from_rows(rows).map_err(cas))
}

fn missing(m: &Matrix, values: &[(Expr, f64)]) -> PyResult<()> {
    let free = poincare_cas::free_symbols_all(m.as_slice());
    let missing: Vec<String> =
        free.iter().filter(|s| values.iter().all(|(k, _)| k != *s)).map(|s| s.to_string()).collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(ExprError::new_err(format!("no value for {}", missing.join(", "))))
    }
}

#[pymethods]
impl PyMatrix {
    /// A matrix from a list of rows, a list of expressions (a column) or a `Matrix`.
    #[new]
    fn new(rows: &Bound<'_, PyAny>) -> PyResult<PyMatrix> {
        matrix_from(rows).map(PyMatrix::from)
    }

    /// `(rows, cols)`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        self.m.shape()
    }

    fn __len__(&self) -> usize {
        self.m.rows()
    }

    /// `m[i, j]` is an entry; `m[i]` is row `i` as a list (an entry for a column or a row).
    fn __getitem__(&self, py: Python<'_>, key: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let (r, c) = self.m.shape();
        let fix = |i: isize, n: usize| -> PyResult<usize> {
            let k = if i < 0 { i + n as isize } else { i };
            if k < 0 || k as usize >= n {
                Err(PyIndexError::new_err(format!("index {i} out of range for size {n}")))
            } else {
                Ok(k as usize)
            }
        };
        if let Ok((i, j)) = key.extract::<(isize, isize)>() {
            let e = self.m[(fix(i, r)?, fix(j, c)?)];
            return Ok(Py::new(py, PyExpr::from(e))?.into_any());
        }
        let i: isize =
            key.extract().map_err(|_| PyTypeError::new_err("Matrix index: expected i or (i, j)"))?;
        if c == 1 || r == 1 {
            let k = fix(i, r * c)?;
            return Ok(Py::new(py, PyExpr::from(self.m.as_slice()[k]))?.into_any());
        }
        let row = self.m.row_vec(fix(i, r)?).unwrap_or(&[]);
        let list: Vec<PyExpr> = row.iter().map(|e| PyExpr::from(*e)).collect();
        Ok(PyList::new(py, list)?.into_any().unbind())
    }

    /// The entries as a list of rows.
    fn tolist(&self) -> Vec<Vec<PyExpr>> {
        (0..self.m.rows())
            .map(|i| self.m.row_vec(i).unwrap_or(&[]).iter().map(|e| PyExpr::from(*e)).collect())
            .collect()
    }

    /// The transpose.
    #[getter(T)]
    fn transpose(&self) -> PyMatrix {
        self.m.transpose().into()
    }

    /// The Jacobian `∂(entries)/∂vars` of the entries (read by rows) with respect to `vars`.
    fn jacobian(&self, py: Python<'_>, vars: &Bound<'_, PyAny>) -> PyResult<PyMatrix> {
        let xs = to_symbols(vars, "jacobian")?;
        let m = self.m.clone();
        detached(py, move || Ok(Matrix::jacobian(m.as_slice(), &xs).into()))
    }

    /// The determinant of a square matrix.
    fn det(&self, py: Python<'_>) -> PyResult<PyExpr> {
        let m = self.m.clone();
        detached(py, move || m.det().map(PyExpr::from).map_err(cas))
    }

    /// The inverse of a square matrix.
    fn inv(&self, py: Python<'_>) -> PyResult<PyMatrix> {
        let m = self.m.clone();
        detached(py, move || m.inverse().map(PyMatrix::from).map_err(cas))
    }

    /// Entries simplified.
    fn simplify(&self, py: Python<'_>) -> PyResult<PyMatrix> {
        let m = self.m.clone();
        detached(py, move || Ok(m.simplify().into()))
    }

    /// Entries expanded.
    fn expand(&self, py: Python<'_>) -> PyResult<PyMatrix> {
        let m = self.m.clone();
        detached(py, move || Ok(m.expand().into()))
    }

    /// Entries differentiated by a symbol.
    fn diff(&self, x: &Bound<'_, PyAny>) -> PyResult<PyMatrix> {
        let x = crate::expr::to_expr(x, "diff")?;
        guard(|| Ok(self.m.diff(x).into()))
    }

    /// Substitutes `{old: new}` in every entry.
    fn subs(&self, pairs: &Bound<'_, PyAny>) -> PyResult<PyMatrix> {
        let pairs = to_pairs(pairs, "subs")?;
        guard(|| Ok(self.m.subs(&pairs).into()))
    }

    /// The values as a NumPy array of floats, every symbol given a value in `values`.
    #[pyo3(signature = (values = None))]
    fn to_numpy(&self, py: Python<'_>, values: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        let v = to_values(values, "to_numpy")?;
        missing(&self.m, &v)?;
        let m = self.m.clone();
        let flat = detached(py, move || {
            let d = m.eval_nalgebra(&v).map_err(cas)?;
            Ok((0..d.nrows())
                .flat_map(|i| (0..d.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| d[(i, j)])
                .collect::<Vec<f64>>())
        })?;
        numpy_array(py, &flat, &[self.m.rows(), self.m.cols()])
    }

    fn __add__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = o.py();
        let Ok(b) = o.cast::<PyMatrix>() else { return Ok(py.NotImplemented()) };
        let r = guard(|| self.m.add(&b.get().m).map_err(cas))?;
        Ok(Py::new(py, PyMatrix::from(r))?.into_any())
    }

    fn __sub__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = o.py();
        let Ok(b) = o.cast::<PyMatrix>() else { return Ok(py.NotImplemented()) };
        let r = guard(|| self.m.sub(&b.get().m).map_err(cas))?;
        Ok(Py::new(py, PyMatrix::from(r))?.into_any())
    }

    fn __neg__(&self) -> PyMatrix {
        (-&self.m).into()
    }

    /// A matrix product with a matrix, or a scaling by an expression or number.
    fn __mul__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = o.py();
        if let Ok(b) = o.cast::<PyMatrix>() {
            let r = guard(|| self.m.mul(&b.get().m).map_err(cas))?;
            return Ok(Py::new(py, PyMatrix::from(r))?.into_any());
        }
        match try_expr(o)? {
            Some(k) => Ok(Py::new(py, PyMatrix::from(self.m.scale(k)))?.into_any()),
            None => Ok(py.NotImplemented()),
        }
    }

    fn __rmul__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = o.py();
        match try_expr(o)? {
            Some(k) => Ok(Py::new(py, PyMatrix::from(self.m.scale(k)))?.into_any()),
            None => Ok(py.NotImplemented()),
        }
    }

    fn __matmul__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let py = o.py();
        let Ok(b) = o.cast::<PyMatrix>() else { return Ok(py.NotImplemented()) };
        let r = guard(|| self.m.mul(&b.get().m).map_err(cas))?;
        Ok(Py::new(py, PyMatrix::from(r))?.into_any())
    }

    fn __eq__(&self, o: &Bound<'_, PyAny>) -> bool {
        o.cast::<PyMatrix>().is_ok_and(|b| b.get().m == self.m)
    }

    fn __hash__(&self) -> u64 {
        self.m.as_slice().iter().fold(self.m.rows() as u64, |h, e| h.wrapping_mul(1_000_003) ^ e.shash())
    }

    fn __str__(&self) -> String {
        self.m.to_string()
    }

    fn __repr__(&self) -> String {
        format!("Matrix({})", self.m)
    }

    /// LaTeX for notebooks.
    fn _repr_latex_(&self) -> String {
        let rows: Vec<String> = (0..self.m.rows())
            .map(|i| {
                self.m.row_vec(i).unwrap_or(&[]).iter().map(|e| to_latex(*e)).collect::<Vec<_>>().join(" & ")
            })
            .collect();
        format!("$\\begin{{pmatrix}}{}\\end{{pmatrix}}$", rows.join(" \\\\ "))
    }

    /// The SymPy matrix (needs SymPy).
    fn to_sympy(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        let py = slf.py();
        Ok(py.import("poincare._sympy")?.call_method1("to_sympy", (slf,))?.unbind())
    }
}

/// Checks a numeric vector's length.
pub(crate) fn check_len(v: &[f64], n: usize, what: &str) -> PyResult<()> {
    if v.len() != n {
        return Err(PyValueError::new_err(format!("{what}: expected {n} values, got {}", v.len())));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what}: {x} is not a finite number")));
    }
    Ok(())
}
