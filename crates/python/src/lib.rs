//! The native part of the `poincare` Python package (`poincare._core`): a front end over
//! `poincare-cas`, `poincare-multibody`, `poincare-nlcontrol`, `poincare-jit` and the code
//! generators `poincare-codegen-c` and `poincare-codegen-matlab`. The Python
//! layer in `python/poincare` adds SymPy conversion and the public names.

mod codegen;
mod columns;
mod defaults;
mod derivatives;
mod errors;
mod expr;
mod interrupt;
mod linear;
mod matrix;
mod model;
mod sim;
mod system;
mod to_python;

use pyo3::prelude::*;

/// Raises a Rust panic inside the panic guard, to check that it arrives as
/// `poincare.InternalError` and not as a crash.
#[pyfunction]
fn _check_panic_guard(message: &str) -> PyResult<()> {
    errors::guard(|| -> PyResult<()> { panic!("{message}") })
}

/// The module `poincare._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<expr::PyExpr>()?;
    m.add_class::<matrix::PyMatrix>()?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<system::PySystem>()?;
    m.add_class::<sim::CompiledRhs>()?;
    m.add_class::<sim::SimulationResult>()?;
    m.add_function(wrap_pyfunction!(expr::parse_expr, m)?)?;
    m.add_function(wrap_pyfunction!(expr::symbols, m)?)?;
    m.add_function(wrap_pyfunction!(expr::call, m)?)?;
    m.add_function(wrap_pyfunction!(expr::functions, m)?)?;
    m.add_function(wrap_pyfunction!(expr::pi, m)?)?;
    m.add_function(wrap_pyfunction!(expr::e, m)?)?;
    m.add_function(wrap_pyfunction!(model::load_model_file, m)?)?;
    m.add_function(wrap_pyfunction!(system::load_system, m)?)?;
    m.add_function(wrap_pyfunction!(system::designs, m)?)?;
    m.add_function(wrap_pyfunction!(linear::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(model::model_from_text, m)?)?;
    m.add_function(wrap_pyfunction!(system::system_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(sim::sweep_cases, m)?)?;
    m.add_function(wrap_pyfunction!(sim::result_from, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate_model, m)?)?;
    m.add_function(wrap_pyfunction!(codegen::codegen, m)?)?;
    m.add_function(wrap_pyfunction!(derivatives::model_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(derivatives::model_inverse_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(derivatives::model_inverse_dynamics_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(_check_panic_guard, m)?)?;
    Ok(())
}
