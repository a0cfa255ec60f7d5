//! The `poincare.Error` hierarchy and the guard that keeps Rust panics out of Python.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    poincare,
    Error,
    PyException,
    "Every error of poincare; the message is the library's one line."
);
create_exception!(poincare, ExprError, Error, "An expression could not be read, built or evaluated.");
create_exception!(poincare, ModelError, Error, "A multibody model file or its equations are wrong.");
create_exception!(poincare, ControlError, Error, "A control system or a control design failed.");
create_exception!(poincare, SimulationError, Error, "Compilation or integration failed.");
create_exception!(poincare, CodegenError, Error, "Code could not be generated, written or built.");
create_exception!(
    poincare,
    InternalError,
    Error,
    "A bug inside poincare (a Rust panic), caught before it reached Python."
);

/// A CAS error as [`ExprError`].
pub(crate) fn cas(e: poincare_cas::CasError) -> PyErr {
    ExprError::new_err(e.to_string())
}

/// A multibody error as [`ModelError`].
pub(crate) fn model(e: poincare_multibody::MultibodyError) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// A control error as [`ControlError`].
pub(crate) fn control(e: poincare_nlcontrol::NlError) -> PyErr {
    ControlError::new_err(e.to_string())
}

/// A JIT or solver error as [`SimulationError`].
pub(crate) fn jit(e: impl Into<poincare_jit::JitError>) -> PyErr {
    let e: poincare_jit::JitError = e.into();
    SimulationError::new_err(e.to_string())
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    InternalError::new_err(format!("internal error: {text}"))
}

/// Runs `f`, turning a panic into [`InternalError`].
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(panic_message(p)))
}

/// Runs `f` without the GIL, turning a panic into [`InternalError`].
pub(crate) fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T, PyErr> + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f))).unwrap_or_else(|p| Err(panic_message(p)))
}

/// Registers the exception classes on the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ExprError", py.get_type::<ExprError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("CodegenError", py.get_type::<CodegenError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}
