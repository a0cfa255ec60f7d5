//! `poincare.Expr`: a handle to a hash-consed expression of `poincare-cas`.

use poincare_cas::{Expr, known_functions, parse, to_latex, to_plain};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pyclass::CompareOp;
use pyo3::types::{PyDict, PyFloat, PyInt, PyString, PyTuple};

use crate::errors::{ExprError, cas, guard};

/// A symbolic expression. Equal expressions are the same node of the store, so `==` and
/// `hash` are those of the node; arithmetic mixes with `int` and `float`.
#[pyclass(name = "Expr", module = "poincare", frozen)]
#[derive(Clone, Copy)]
pub struct PyExpr {
    /// The expression.
    pub e: Expr,
}

impl From<Expr> for PyExpr {
    fn from(e: Expr) -> Self {
        PyExpr { e }
    }
}

/// Converts an `Expr`, `int` or `float`; `None` for any other type.
pub(crate) fn try_expr(obj: &Bound<'_, PyAny>) -> PyResult<Option<Expr>> {
    if let Ok(e) = obj.cast::<PyExpr>() {
        return Ok(Some(e.get().e));
    }
    if obj.is_instance_of::<PyInt>() || (obj.hasattr("__index__")? && !obj.is_instance_of::<PyString>()) {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Some(Expr::int(i)));
        }
        if obj.is_instance_of::<PyInt>() {
            let text = obj.str()?.to_string();
            return parse(&text).map(Some).map_err(cas);
        }
    }
    if obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!("{x} is not a finite number")));
        }
        return Ok(Some(Expr::float(x)));
    }
    Ok(None)
}

/// Converts an `Expr`, `int` or `float`, raising `TypeError` for any other type.
pub(crate) fn to_expr(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Expr> {
    try_expr(obj)?.ok_or_else(|| {
        let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!("{what}: expected an Expr, int or float, got {ty}"))
    })
}

/// Converts a sequence of expressions.
pub(crate) fn to_exprs(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Expr>> {
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{what}: expected a sequence of expressions, got str")));
    }
    let mut out = Vec::new();
    for item in obj.try_iter().map_err(|_| PyTypeError::new_err(format!("{what}: expected a sequence")))? {
        out.push(to_expr(&item?, what)?);
    }
    Ok(out)
}

/// Converts a sequence of symbols.
pub(crate) fn to_symbols(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Expr>> {
    let v = to_exprs(obj, what)?;
    if let Some(e) = v.iter().find(|e| e.as_symbol().is_none()) {
        return Err(PyValueError::new_err(format!("{what}: `{e}` is not a symbol")));
    }
    Ok(v)
}

/// Reads a substitution: a dict `{old: new}` or a sequence of pairs.
pub(crate) fn to_pairs(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<(Expr, Expr)>> {
    let mut out = Vec::new();
    if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            out.push((key_expr(&k, what)?, to_expr(&v, what)?));
        }
        return Ok(out);
    }
    for item in obj.try_iter().map_err(|_| PyTypeError::new_err(format!("{what}: expected a dict")))? {
        let item = item?;
        let pair =
            item.cast::<PyTuple>().map_err(|_| PyTypeError::new_err(format!("{what}: expected pairs")))?;
        if pair.len() != 2 {
            return Err(PyTypeError::new_err(format!("{what}: expected pairs")));
        }
        out.push((key_expr(&pair.get_item(0)?, what)?, to_expr(&pair.get_item(1)?, what)?));
    }
    Ok(out)
}

/// A key of a value dict: an `Expr` or a symbol's name.
pub(crate) fn key_expr(k: &Bound<'_, PyAny>, what: &str) -> PyResult<Expr> {
    if let Ok(s) = k.cast::<PyString>() {
        return Ok(Expr::symbol(&s.to_cow()?));
    }
    to_expr(k, what)
}

/// Reads numeric values: a dict `{symbol or name: float}`.
pub(crate) fn to_values(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<(Expr, f64)>> {
    let Some(obj) = obj else { return Ok(Vec::new()) };
    if obj.is_none() {
        return Ok(Vec::new());
    }
    let d = obj.cast::<PyDict>().map_err(|_| PyTypeError::new_err(format!("{what}: expected a dict")))?;
    let mut out = Vec::new();
    for (k, v) in d.iter() {
        let key = key_expr(&k, what)?;
        let x: f64 = v
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{what}: the value of `{key}` is not a number")))?;
        out.push((key, x));
    }
    Ok(out)
}

fn binary(
    a: Expr,
    other: &Bound<'_, PyAny>,
    f: impl FnOnce(Expr, Expr) -> Result<Expr, poincare_cas::CasError>,
) -> PyResult<Py<PyAny>> {
    let py = other.py();
    match try_expr(other)? {
        Some(b) => {
            guard(|| Ok(PyExpr::from(f(a, b).map_err(cas)?))).and_then(|e| Ok(Py::new(py, e)?.into_any()))
        }
        None => Ok(py.NotImplemented()),
    }
}

#[pymethods]
impl PyExpr {
    /// An expression from an `Expr`, `int`, `float` or the text of an expression.
    #[new]
    fn new(value: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        if let Ok(s) = value.cast::<PyString>() {
            let text = s.to_cow()?;
            return guard(|| parse(&text).map(PyExpr::from).map_err(cas));
        }
        to_expr(value, "Expr").map(PyExpr::from)
    }

    fn __add__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(a + b))
    }
    fn __radd__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(b + a))
    }
    fn __sub__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(a - b))
    }
    fn __rsub__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(b - a))
    }
    fn __mul__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(a * b))
    }
    fn __rmul__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| Ok(b * a))
    }
    fn __truediv__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, Expr::try_div)
    }
    fn __rtruediv__(&self, o: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        binary(self.e, o, |a, b| b.try_div(a))
    }
    fn __pow__(&self, o: &Bound<'_, PyAny>, modulo: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        if modulo.is_some_and(|m| !m.is_none()) {
            return Err(PyTypeError::new_err("pow() with a modulus is not defined for expressions"));
        }
        binary(self.e, o, Expr::try_pow)
    }
    fn __rpow__(&self, o: &Bound<'_, PyAny>, modulo: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        if modulo.is_some_and(|m| !m.is_none()) {
            return Err(PyTypeError::new_err("pow() with a modulus is not defined for expressions"));
        }
        binary(self.e, o, |a, b| b.try_pow(a))
    }
    fn __neg__(&self) -> PyExpr {
        (-self.e).into()
    }
    fn __pos__(&self) -> PyExpr {
        *self
    }

    fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(o) = other.cast::<PyExpr>() else { return Ok(py.NotImplemented()) };
        let same = o.get().e == self.e;
        match op {
            CompareOp::Eq => Ok(same.into_pyobject(py)?.to_owned().into_any().unbind()),
            CompareOp::Ne => Ok((!same).into_pyobject(py)?.to_owned().into_any().unbind()),
            _ => Ok(py.NotImplemented()),
        }
    }

    fn __hash__(&self) -> u64 {
        self.e.shash()
    }

    fn __str__(&self) -> String {
        to_plain(self.e)
    }

    fn __repr__(&self) -> String {
        to_plain(self.e)
    }

    /// LaTeX for notebooks.
    fn _repr_latex_(&self) -> String {
        format!("${}$", to_latex(self.e))
    }

    /// The LaTeX text of the expression.
    fn latex(&self) -> String {
        to_latex(self.e)
    }

    /// The value of an expression without symbols; `TypeError` otherwise.
    fn __float__(&self) -> PyResult<f64> {
        let free = self.e.free_symbols();
        if !free.is_empty() {
            let names: Vec<String> = free.iter().map(|s| s.to_string()).collect();
            return Err(PyTypeError::new_err(format!(
                "cannot convert an expression with symbols to float: {}",
                names.join(", ")
            )));
        }
        guard(|| self.e.eval(&[]).map_err(cas))
    }

    /// The value with the given symbols' values: `e.evaluate({x: 1.0, "y": 2.0})`.
    #[pyo3(signature = (values = None))]
    fn evaluate(&self, values: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let v = to_values(values, "evaluate")?;
        let missing: Vec<String> = self
            .e
            .free_symbols()
            .into_iter()
            .filter(|s| v.iter().all(|(k, _)| k != s))
            .map(|s| s.to_string())
            .collect();
        if !missing.is_empty() {
            return Err(ExprError::new_err(format!("no value for {}", missing.join(", "))));
        }
        guard(|| self.e.eval(&v).map_err(cas))
    }

    /// The derivative `d^n e / dx^n`.
    #[pyo3(signature = (x, n = 1))]
    fn diff(&self, py: Python<'_>, x: &Bound<'_, PyAny>, n: usize) -> PyResult<PyExpr> {
        let x = to_expr(x, "diff")?;
        if x.as_symbol().is_none() {
            return Err(PyValueError::new_err(format!("diff: `{x}` is not a symbol")));
        }
        let e = self.e;
        crate::errors::detached(py, move || Ok(e.diff_n(x, n).into()))
    }

    /// Substitutes `{old: new}` (a dict or a list of pairs) simultaneously.
    fn subs(&self, py: Python<'_>, pairs: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        let pairs = to_pairs(pairs, "subs")?;
        let e = self.e;
        crate::errors::detached(py, move || e.try_subs(&pairs).map(PyExpr::from).map_err(cas))
    }

    /// The simplified expression.
    fn simplify(&self, py: Python<'_>) -> PyResult<PyExpr> {
        let e = self.e;
        crate::errors::detached(py, move || Ok(e.simplify().into()))
    }

    /// The expanded expression (products and integer powers of sums multiplied out).
    fn expand(&self, py: Python<'_>) -> PyResult<PyExpr> {
        let e = self.e;
        crate::errors::detached(py, move || Ok(e.expand().into()))
    }

    /// The Taylor polynomial in `vars` (a symbol or a list) about `point` up to total degree
    /// `order`: `exp(x).series(x, 0, 3)` is `1 + x + x^2/2 + x^3/6`.
    fn series(
        &self,
        py: Python<'_>,
        vars: &Bound<'_, PyAny>,
        point: &Bound<'_, PyAny>,
        order: usize,
    ) -> PyResult<PyExpr> {
        let vars = one_or_many(vars, "series")?;
        let point = one_or_many(point, "series")?;
        let e = self.e;
        crate::errors::detached(py, move || e.series(&vars, &point, order).map(PyExpr::from).map_err(cas))
    }

    /// The symbols of the expression, as a set.
    #[getter]
    fn free_symbols(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let set = pyo3::types::PySet::empty(py)?;
        for s in self.e.free_symbols() {
            set.add(Py::new(py, PyExpr::from(s))?)?;
        }
        Ok(set.into_any().unbind())
    }

    /// The name of a symbol, else `None`.
    #[getter]
    fn name(&self) -> Option<&'static str> {
        self.e.as_symbol()
    }

    /// Whether the expression is a number.
    #[getter]
    fn is_number(&self) -> bool {
        self.e.is_number()
    }

    /// Whether the expression is a symbol.
    #[getter]
    fn is_symbol(&self) -> bool {
        self.e.as_symbol().is_some()
    }

    /// The SymPy expression (needs SymPy).
    fn to_sympy(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        let py = slf.py();
        Ok(py.import("poincare._sympy")?.call_method1("to_sympy", (slf,))?.unbind())
    }

    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(Py<PyAny>, (String,))> {
        let py = slf.py();
        Ok((py.import("poincare")?.getattr("parse")?.unbind(), (to_plain(slf.get().e),)))
    }
}

fn one_or_many(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Expr>> {
    match try_expr(obj)? {
        Some(e) => Ok(vec![e]),
        None => to_exprs(obj, what),
    }
}

/// Reads an expression in the CAS syntax (`x^2*sin(y)`, `**` for powers too).
#[pyfunction]
pub fn parse_expr(text: &str) -> PyResult<PyExpr> {
    guard(|| parse(text).map(PyExpr::from).map_err(cas))
}

/// Symbols from names separated by spaces or commas: `x, y = symbols("x y")`. One name gives
/// one symbol; more give a tuple.
#[pyfunction]
pub fn symbols(py: Python<'_>, names: &str) -> PyResult<Py<PyAny>> {
    let list: Vec<&str> =
        names.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).collect();
    if list.is_empty() {
        return Err(PyValueError::new_err("symbols: no names given"));
    }
    let mut out = Vec::new();
    for n in &list {
        let e = guard(|| parse(n).map_err(cas))?;
        if e.as_symbol() != Some(n) {
            return Err(PyValueError::new_err(format!("symbols: `{n}` is not a symbol name")));
        }
        out.push(Py::new(py, PyExpr::from(e))?);
    }
    if out.len() == 1 {
        return Ok(out.remove(0).into_any());
    }
    Ok(PyTuple::new(py, out)?.into_any().unbind())
}

/// A registered function applied to arguments: `call("sin", x)`.
#[pyfunction]
#[pyo3(signature = (name, *args))]
pub fn call(name: &str, args: &Bound<'_, PyTuple>) -> PyResult<PyExpr> {
    let args = to_exprs(args.as_any(), name)?;
    guard(|| Expr::call(name, &args).map(PyExpr::from).map_err(cas))
}

/// The names of the registered functions.
#[pyfunction]
pub fn functions() -> Vec<&'static str> {
    known_functions()
}

/// π.
#[pyfunction]
pub fn pi() -> PyExpr {
    Expr::pi().into()
}

/// Euler's number e.
#[pyfunction]
pub fn e() -> PyExpr {
    Expr::e().into()
}
