//! `poincare.Model`: a multibody model read from a TOML or URDF file, with its equations, or
//! an ODE model file (`[[state]]` tables, docs/simulate-format.md).

use std::sync::OnceLock;

use poincare_cas::Expr;
use poincare_model::{NamedValue, OdeFile, OdeModel, ValueError, ValueSource};
use poincare_multibody::{
    Equations, MultibodyError, MultibodySystem, OdeError, OdeSpec, UrdfOptions, create_model_sim,
    equations_ode, is_robot_file, parse_mjcf, parse_model, parse_sdf_model, parse_urdf_model,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::defaults::FileDefaults;
use crate::errors::{ModelError, detached, jit, model};
use crate::expr::{PyExpr, to_values};
use crate::matrix::{PyMatrix, check_len, column, numpy_array};

/// Reads a sequence of floats (a list, a tuple or a 1-D NumPy array).
pub(crate) fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{what}: expected a sequence of numbers, got str")));
    }
    if let Ok(nd) = obj.getattr(pyo3::intern!(obj.py(), "ndim")) {
        let nd: usize = nd.extract().unwrap_or(1);
        if nd != 1 {
            return Err(PyValueError::new_err(format!("{what}: expected a 1-D array, got {nd} dimensions")));
        }
        // A float64 array: its bytes in one call.
        let dtype = obj.getattr(pyo3::intern!(obj.py(), "dtype"))?;
        let native_f64 = dtype.is(crate::matrix::float64_dtype(obj.py())?);
        if !native_f64 {
            let kind: String = dtype.getattr(pyo3::intern!(obj.py(), "kind"))?.extract()?;
            if !matches!(kind.as_str(), "f" | "i" | "u") {
                let name = dtype.str()?.to_string();
                return Err(PyTypeError::new_err(format!(
                    "{what}: expected a number, got an array of {name}"
                )));
            }
        }
        if native_f64 {
            let bytes = obj.call_method0(pyo3::intern!(obj.py(), "tobytes"))?;
            let bytes = bytes.cast::<pyo3::types::PyBytes>()?.as_bytes();
            return Ok(bytes
                .chunks_exact(8)
                .map(|c| f64::from_ne_bytes(c.try_into().expect("chunks of 8")))
                .collect());
        }
    }
    let iter = obj
        .try_iter()
        .map_err(|_| PyTypeError::new_err(format!("{what}: expected a sequence of numbers")))?;
    let mut out = Vec::new();
    for (i, item) in iter.enumerate() {
        let item = item?;
        if item.is_instance_of::<PyString>() {
            return Err(PyTypeError::new_err(format!("{what}[{i}]: expected a number, got str")));
        }
        if item.is_instance_of::<pyo3::types::PyComplex>() {
            return Err(PyTypeError::new_err(format!("{what}[{i}]: expected a real number, got complex")));
        }
        let x: f64 =
            item.extract().map_err(|_| PyTypeError::new_err(format!("{what}[{i}]: expected a number")))?;
        out.push(x);
    }
    Ok(out)
}

/// A state vector: a sequence of `n` floats (a list, a tuple or a 1-D NumPy array, in the
/// order of `names`), or a dict by name (missing names are 0). A sequence of the wrong length
/// is refused naming the states in order.
pub(crate) fn state_values(obj: Option<&Bound<'_, PyAny>>, names: &[Expr], what: &str) -> PyResult<Vec<f64>> {
    vector_values(obj, names, what, "state")
}

/// [`state_values`] for any vector whose entries are `names` (`noun`s: states, inputs).
pub(crate) fn vector_values(
    obj: Option<&Bound<'_, PyAny>>,
    names: &[Expr],
    what: &str,
    noun: &str,
) -> PyResult<Vec<f64>> {
    let n = names.len();
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(vec![0.0; n]) };
    if obj.cast::<PyDict>().is_ok() {
        let given = to_values(Some(obj), what)?;
        let mut x = vec![0.0; n];
        for (k, v) in given {
            let i = names.iter().position(|s| *s == k).ok_or_else(|| {
                let known: Vec<String> = names.iter().map(|s| s.to_string()).collect();
                PyValueError::new_err(format!("{what}: `{k}` is not one of {}", known.join(", ")))
            })?;
            x[i] = v;
        }
        check_len(&x, n, what)?;
        return Ok(x);
    }
    let x = floats(obj, what)?;
    if x.len() != n {
        return Err(wrong_length(what, names, x.len(), noun));
    }
    check_len(&x, n, what)?;
    Ok(x)
}

/// A vector of `got` values where one per `noun` of `names` is expected, as a `ValueError`
/// naming them in order (the first 20 of a long list).
pub(crate) fn wrong_length(what: &str, names: &[Expr], got: usize, noun: &str) -> PyErr {
    let n = names.len();
    let mut shown: Vec<String> = names.iter().take(20).map(|s| s.to_string()).collect();
    if n > 20 {
        shown.push(format!("… ({} more)", n - 20));
    }
    let order = if n == 0 {
        format!("no {noun}s")
    } else {
        format!("one per {noun}, in the order {}", shown.join(", "))
    };
    PyValueError::new_err(format!("{what}: expected {n} values, got {got} ({order})"))
}

/// Which of `names` an `x0` argument gives a value: the keys of a dict, every state for a
/// sequence, none for `None` (a constrained model's assembly holds the given ones).
pub(crate) fn given_states(obj: Option<&Bound<'_, PyAny>>, names: &[Expr]) -> PyResult<Vec<bool>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(vec![false; names.len()]) };
    if obj.cast::<PyDict>().is_ok() {
        let given = to_values(Some(obj), "x0")?;
        return Ok(names.iter().map(|s| given.iter().any(|(k, _)| k == s)).collect());
    }
    Ok(vec![true; names.len()])
}

/// A model read from a file: `poincare.load_model("robot.toml")` (a multibody model, a `.urdf`
/// or `.sdf` robot, with the loops of a loops file) or an ODE model file.
#[pyclass(name = "Model", module = "poincare", frozen)]
pub struct PyModel {
    /// The file's text, its format and the loops file's text, for pickling.
    source: Source,
    kind: Kind,
    name: String,
    /// The file's `[simulate]` table.
    file: FileDefaults,
}

/// The text a model was read from: what pickling stores.
#[derive(Clone)]
struct Source {
    text: String,
    /// `toml`, `urdf`, `sdf` or `xml` (MJCF).
    format: String,
    /// The loops file's name and text, for a robot description.
    loops: Option<(String, String)>,
    /// The file it was read from: MJCF's `<include>`s are found from it.
    path: Option<String>,
}

impl Source {
    fn robot(&self) -> bool {
        self.format != "toml"
    }
}

/// What a model file holds.
enum Kind {
    /// A multibody model.
    Multibody(Box<Multibody>),
    /// An ODE model file.
    Ode(Box<OdeFile>),
}

/// A multibody system, its declared parameters and its equations once derived.
struct Multibody {
    system: MultibodySystem,
    declared: Vec<Expr>,
    equations: OnceLock<Equations>,
    /// The compiled derivatives and inverse dynamics, made on first use.
    derivatives: crate::derivatives::Cache,
}

/// Whether a text is an ODE model file ([`OdeFile::is_ode_table`], as `poincare simulate`
/// tells them).
fn is_ode_text(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| OdeFile::is_ode_table(&t))
}

/// The model of an ODE model file's text; errors name `file`.
fn ode_model(text: String, file: &str) -> PyResult<PyModel> {
    let ode = OdeFile::parse(&text).map_err(|e| ModelError::new_err(format!("{file}: {e}")))?;
    let defaults = FileDefaults::of_model_text(&text, false);
    Ok(PyModel {
        source: Source { text, format: "toml".into(), loops: None, path: None },
        name: ode.model().name().to_string(),
        kind: Kind::Ode(Box::new(ode)),
        file: defaults,
    })
}

/// An ODE made from a model or a system, with the values of its parameters.
pub(crate) struct Ode {
    /// The model, every parameter with its value as default.
    pub model: OdeModel,
    /// The parameter values in the model's order.
    pub theta: Vec<f64>,
}

impl PyModel {
    /// The equations, derived once (without the GIL); an ODE model file has none.
    pub(crate) fn eqs(&self, py: Python<'_>) -> PyResult<&Equations> {
        let Kind::Multibody(m) = &self.kind else {
            return Err(PyTypeError::new_err(format!(
                "model {:?} is an ODE model file: it has no multibody equations (q, p, equations, evaluate, \
                 forward_dynamics)",
                self.name
            )));
        };
        if let Some(e) = m.equations.get() {
            return Ok(e);
        }
        let eq = detached(py, || create_model_sim(&m.system).map_err(model))?;
        let _ = m.equations.set(eq);
        Ok(m.equations.get().expect("set above"))
    }

    /// The multibody system, its declared parameters and its compiled derivatives; an ODE
    /// model file has none.
    pub(crate) fn multibody(&self) -> PyResult<(&MultibodySystem, &[Expr], &crate::derivatives::Cache)> {
        match &self.kind {
            Kind::Multibody(m) => Ok((&m.system, &m.declared, &m.derivatives)),
            Kind::Ode(_) => Err(PyTypeError::new_err(format!(
                "model {:?} is an ODE model file: it has no multibody dynamics to differentiate",
                self.name
            ))),
        }
    }

    /// The ODE model file this model was read from, if it was one.
    pub(crate) fn ode_file(&self) -> Option<&OdeFile> {
        match &self.kind {
            Kind::Ode(f) => Some(f),
            Kind::Multibody(_) => None,
        }
    }

    /// The states: `q` then `p`, or an ODE file's `[[state]]` names in order.
    pub(crate) fn states(&self, py: Python<'_>) -> PyResult<Vec<Expr>> {
        if let Kind::Ode(f) = &self.kind {
            return Ok(f.model().states().to_vec());
        }
        let eq = self.eqs(py)?;
        Ok(eq.q.iter().chain(&eq.p).copied().collect())
    }

    /// `q' = V p`, `M p' = Q − C p − F` as an ODE in `(q, p)` ([`equations_ode`]); every other
    /// symbol is a parameter taken from `params`, except that symbols of `Q` the file does not
    /// declare as parameters (inputs) are 0 unless given, as `poincare simulate` reads them.
    ///
    /// An ODE model file's model holds its inputs at their `[inputs]` values as parameters
    /// ([`OdeFile::with_constant_inputs`]); `params` replaces values of either.
    pub(crate) fn ode(&self, py: Python<'_>, params: &[(Expr, f64)]) -> PyResult<Ode> {
        let (system, declared) = match &self.kind {
            Kind::Ode(f) => return ode_of_file(f, params),
            Kind::Multibody(m) => (&m.system, &m.declared),
        };
        let eq = self.eqs(py)?;
        let spec = OdeSpec {
            name: self.name.clone(),
            declared: declared.clone(),
            inputs: Vec::new(),
            values: params
                .iter()
                .map(|(k, v)| NamedValue::new(k.to_string(), *v, ValueSource::Parameters))
                .collect(),
        };
        let ode = detached(py, move || equations_ode(system, eq, &spec).map_err(ode_error))?;
        let theta = ode.parameters.iter().map(|p| p.1).collect();
        Ok(Ode { model: ode.model, theta })
    }
}

/// The ODE of an ODE model file with `params` over its parameters' and inputs' values.
fn ode_of_file(f: &OdeFile, params: &[(Expr, f64)]) -> PyResult<Ode> {
    let model = with_overrides(f, params, OdeFile::with_constant_inputs)?;
    let theta = model.parameter_values(&[]).map_err(jit)?;
    Ok(Ode { model, theta })
}

/// What generated code takes of an ODE model file: its model with the inputs kept as inputs and
/// `params` over its parameters' defaults, and its inputs' values ([`OdeFile::for_code`]), as
/// `poincare codegen` writes them.
pub(crate) fn ode_file_for_code(f: &OdeFile, params: &[(Expr, f64)]) -> PyResult<(OdeModel, Vec<f64>)> {
    with_overrides(f, params, OdeFile::for_code)
}

/// `make(f, overrides)` with `params` as overrides by name; an unknown name raises ValueError
/// listing the parameters and inputs.
fn with_overrides<T>(
    f: &OdeFile,
    params: &[(Expr, f64)],
    make: impl Fn(&OdeFile, &[(&str, f64)]) -> Result<T, poincare_model::ModelError>,
) -> PyResult<T> {
    let names: Vec<String> = params.iter().map(|(k, _)| k.to_string()).collect();
    let overrides: Vec<(&str, f64)> =
        names.iter().map(String::as_str).zip(params.iter().map(|p| p.1)).collect();
    make(f, &overrides).map_err(|e| match e {
        poincare_model::ModelError::NotDeclared { name, .. } => {
            let m = f.model();
            let known: Vec<String> = m.parameters().iter().chain(m.inputs()).map(|p| p.to_string()).collect();
            PyValueError::new_err(format!(
                "params: `{name}` is not a parameter of the model (known: {})",
                known.join(", ")
            ))
        }
        other => jit(other),
    })
}

/// The Python exception for a model that does not make an ODE.
fn ode_error(e: OdeError) -> PyErr {
    match e {
        OdeError::Values(ValueError::NotAParameter { name, known }) => PyValueError::new_err(format!(
            "params: `{name}` is not a parameter of the model (known: {})",
            known.join(", ")
        )),
        OdeError::Derive(e) => model(e),
        OdeError::Model(e) => jit(e),
        other => ModelError::new_err(other.to_string()),
    }
}

/// Reads a model file: TOML (docs/model-format.md), a robot description (URDF, SDF or MJCF by
/// the `.urdf`, `.sdf` or `.xml` extension, fixed base; `loops` a loops file closing its loops)
/// or an ODE model file (TOML with `[[state]]` entries, docs/simulate-format.md). The files are
/// read once; their text is what is parsed (and pickled; an MJCF file's `<include>`s are read
/// again from beside it when unpickled).
#[pyfunction]
#[pyo3(signature = (path, loops=None))]
pub fn load_model_file(
    py: Python<'_>,
    path: std::path::PathBuf,
    loops: Option<std::path::PathBuf>,
) -> PyResult<PyModel> {
    detached(py, move || {
        let file = path.display().to_string();
        let read = |p: &std::path::Path| {
            std::fs::read_to_string(p).map_err(|e| ModelError::new_err(format!("{}: {e}", p.display())))
        };
        let text = read(&path)?;
        let format = if is_robot_file(&path) {
            path.extension().and_then(|e| e.to_str()).unwrap_or("urdf").to_ascii_lowercase()
        } else {
            "toml".to_string()
        };
        let loops_text = match &loops {
            Some(l) if format == "toml" => {
                return Err(PyValueError::new_err(format!(
                    "loops: {} applies to robot descriptions (.urdf, .sdf); a model file states its [[loops]]",
                    l.display()
                )));
            }
            Some(l) => Some((l.display().to_string(), read(l)?)),
            None => None,
        };
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("model").to_string();
        let error = |e: MultibodyError| ModelError::new_err(format!("{file}: {e}"));
        let origin = std::path::absolute(&path).unwrap_or_else(|_| path.clone());
        let source = Source { text, format, loops: loops_text, path: Some(origin.display().to_string()) };
        model_of_text(source, stem, &file, &error)
    })
}

/// A model from the text of a file (what pickling stores).
#[pyfunction(name = "_model_from_text")]
#[pyo3(signature = (text, format, name, loops=None, path=None))]
pub fn model_from_text(
    py: Python<'_>,
    text: String,
    format: String,
    name: String,
    loops: Option<(String, String)>,
    path: Option<String>,
) -> PyResult<PyModel> {
    detached(py, move || {
        let shown = name.clone();
        model_of_text(Source { text, format, loops, path }, name, &shown, &model)
    })
}

/// The model of a file's text: a robot description (with its loops) when the source says so,
/// else an ODE model file or a multibody model file. It is named `name` unless the file names
/// it (a robot's or an ODE file's `name`); an ODE file's errors name `shown`, a multibody
/// reader's are worded by `error`.
fn model_of_text(
    source: Source,
    name: String,
    shown: &str,
    error: &dyn Fn(MultibodyError) -> PyErr,
) -> PyResult<PyModel> {
    if !source.robot() && is_ode_text(&source.text) {
        return ode_model(source.text, shown);
    }
    let mut initial = Vec::new();
    let (system, declared, name) = if source.robot() {
        let options = UrdfOptions::default();
        let mut m = match source.format.as_str() {
            "sdf" => parse_sdf_model(&source.text, &options),
            "xml" => {
                let path = std::path::PathBuf::from(source.path.as_deref().unwrap_or("model.xml"));
                parse_mjcf(&source.text, &path, &options)
            }
            _ => parse_urdf_model(&source.text, &options),
        }
        .map_err(error)?;
        if let Some((file, loops)) = &source.loops {
            let located = |e| MultibodyError::LoopsFile { path: file.into(), source: Box::new(e) };
            m = m.close_loops(loops).map_err(|e| error(located(e)))?;
        }
        let name = if m.name.is_empty() { name } else { m.name };
        initial = m.initial;
        (m.system, m.parameters, name)
    } else {
        let (s, d) = parse_model(&source.text).map_err(error)?;
        (s, d, name)
    };
    let mut file = FileDefaults::of_model_text(&source.text, source.robot());
    if !initial.is_empty() {
        // An MJCF model starts from its reference configuration (qpos0), which is on its loops.
        let values: serde_json::Map<String, serde_json::Value> =
            initial.iter().map(|(q, v)| (q.to_string(), serde_json::json!(v))).collect();
        file.simulate = Some(serde_json::json!({ "initial": values }).to_string());
    }
    let kind = Kind::Multibody(Box::new(Multibody {
        system,
        declared,
        equations: OnceLock::new(),
        derivatives: crate::derivatives::Cache::default(),
    }));
    Ok(PyModel { source, kind, name, file })
}

#[pymethods]
impl PyModel {
    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The generalized coordinates `q`.
    #[getter]
    fn q(&self, py: Python<'_>) -> PyResult<Vec<PyExpr>> {
        Ok(self.eqs(py)?.q.iter().map(|e| PyExpr::from(*e)).collect())
    }

    /// The velocities `p`.
    #[getter]
    fn p(&self, py: Python<'_>) -> PyResult<Vec<PyExpr>> {
        Ok(self.eqs(py)?.p.iter().map(|e| PyExpr::from(*e)).collect())
    }

    /// The parameter symbols the file declares (an ODE model file's parameters, then its
    /// inputs, which simulations hold at their values as parameters).
    #[getter]
    fn parameters(&self) -> Vec<PyExpr> {
        match &self.kind {
            Kind::Multibody(m) => m.declared.iter().map(|e| PyExpr::from(*e)).collect(),
            Kind::Ode(f) => {
                let m = f.model();
                m.parameters().iter().chain(m.inputs()).map(|e| PyExpr::from(*e)).collect()
            }
        }
    }

    /// The initial state the file gives by state name: an ODE model file's `[[state]]`
    /// `initial` values, the defaults of `x0` in `poincare.simulate`, `sweep` and `codegen`
    /// (`None` for a multibody model, whose `[simulate]` table gives them).
    #[getter]
    fn initial_state<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Kind::Ode(f) = &self.kind else { return Ok(None) };
        let d = PyDict::new(py);
        for (s, v) in f.model().states().iter().zip(f.model().initial_values()) {
            if let Some(v) = v {
                d.set_item(s.to_string(), *v)?;
            }
        }
        Ok(Some(d))
    }

    /// The file's `[simulate]` table as a dict (`None` for URDF or a file without one): the
    /// defaults of `poincare.simulate`, `sweep` and `codegen`.
    #[getter]
    fn simulate_table(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.file.simulate_table(py)
    }

    /// The state names of a simulation: `q` then `p` (an ODE model file's states in order).
    #[getter]
    fn state_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(self.states(py)?.iter().map(|s| s.to_string()).collect())
    }

    /// The equations `q' = V p`, `M p' + C p + F = Q` as a dict of matrices: `M`, `C`, `Cp`,
    /// `F`, `Q` (columns) and `V`.
    fn equations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let eq = self.eqs(py)?;
        let d = PyDict::new(py);
        d.set_item("M", PyMatrix::from(eq.m.clone()))?;
        d.set_item("C", PyMatrix::from(eq.c.clone()))?;
        d.set_item("Cp", column(&eq.cp))?;
        d.set_item("F", column(&eq.f))?;
        d.set_item("Q", column(&eq.q_forces))?;
        d.set_item("V", PyMatrix::from(eq.v.clone()))?;
        Ok(d)
    }

    /// `M`, `Cp`, `F`, `Q` and `pdot` as NumPy arrays at `(q, p)` with `params` (a dict by
    /// symbol or name); every symbol needs a value.
    #[pyo3(signature = (q, p, params = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let eq = self.eqs(py)?;
        let qv = state_values(Some(q), &eq.q, "q")?;
        let pv = state_values(Some(p), &eq.p, "p")?;
        let mut values = to_values(params, "params")?;
        values.retain(|(k, _)| !eq.q.contains(k) && !eq.p.contains(k));
        values.extend(eq.q.iter().copied().zip(qv));
        values.extend(eq.p.iter().copied().zip(pv));
        let at = detached(py, move || eq.at_point(&values).map_err(model))?;
        let n = eq.p.len();
        let d = PyDict::new(py);
        let m: Vec<f64> = at.M.iter().flatten().copied().collect();
        d.set_item("M", numpy_array(py, &m, &[n, n])?)?;
        d.set_item("Cp", numpy_array(py, &at.Cp, &[n])?)?;
        d.set_item("F", numpy_array(py, &at.F, &[n])?)?;
        d.set_item("Q", numpy_array(py, &at.Q, &[n])?)?;
        d.set_item("pdot", numpy_array(py, &at.pdot, &[n])?)?;
        Ok(d)
    }

    /// The forward dynamics `p' = M⁻¹ (Q − C p − F)` at `(q, p)` as a NumPy array.
    #[pyo3(signature = (q, p, params = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = self.evaluate(py, q, p, params)?;
        d.get_item("pdot")?.ok_or_else(|| ModelError::new_err("no pdot"))
    }

    /// The right-hand side `x' = f(t, x)` of the ODE in `x = (q, p)` (or an ODE model file's
    /// states), compiled to native code with the parameter values bound:
    /// `f = model.compile(params); f(0.0, x)`.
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

    fn __repr__(&self) -> String {
        format!("Model({:?})", self.name)
    }

    /// Pickles as the file's text (read again on unpickling; compiled code is never sent).
    #[allow(clippy::type_complexity)]
    fn __reduce__(
        &self,
        py: Python<'_>,
    ) -> PyResult<(Py<PyAny>, (String, String, String, Option<(String, String)>, Option<String>))> {
        let f = py.import("poincare._core")?.getattr("_model_from_text")?.unbind();
        let s = &self.source;
        Ok((f, (s.text.clone(), s.format.clone(), self.name.clone(), s.loops.clone(), s.path.clone())))
    }
}
