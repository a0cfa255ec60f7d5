//! FMI 2.0 Model Exchange FMUs of a closed loop.

use std::path::{Path, PathBuf};

use poincare_model::ClosedLoopSpec;

use crate::closed_loop::{CLOSED_LOOP_IDENT, PreparedLoop, c_closed_loop_core};
use crate::error::CodegenError;
use crate::fmu::{FmuSources, FmuVariables, fmu_sources, package_fmu};
use crate::options::CodegenOptions;

/// Generates the model description and the C source of an FMI 2.0 Model Exchange FMU of the
/// closed loop `spec` (model identifier `closed_loop`), around the C of
/// [`crate::emit_closed_loop_c`].
///
/// Variables: the continuous states `z = [x; θ̂]` (start values `z0`) and their derivatives,
/// the spec's parameters (`causality="parameter"`, `variability="fixed"`, start values the
/// spec's values), and the plant inputs `u` as outputs (`causality="output"`), computed with
/// the derivatives. A rank loss of `D` makes `fmi2GetDerivatives` (and `fmi2GetReal` of a
/// derivative or an output) return `fmi2Error`, logging the reason.
///
/// # Errors
/// [`CodegenError::Dimension`] when `z0` does not have one value per state and estimate, and
/// the errors of [`crate::emit_closed_loop_c`].
///
/// # Example
/// ```
/// use poincare_cas::{Expr, Matrix};
/// use poincare_codegen_c::{CodegenOptions, emit_closed_loop_fmu_sources};
/// use poincare_model::ClosedLoopSpec;
///
/// let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
/// let spec = ClosedLoopSpec {
///     time: t, states: vec![x], estimates: vec![], inputs: vec![u1, u2], parameters: vec![],
///     plant: vec![u1 + u2], decoupling: Matrix::row(&[Expr::one(), Expr::one()]),
///     drift: vec![Expr::zero()], reference: vec![-x], update: vec![],
/// };
/// let fmu = emit_closed_loop_fmu_sources(&spec, &[1.0], &CodegenOptions::new()).unwrap();
/// assert!(fmu.model_description.contains(r#"name="u2" valueReference="3" causality="output""#));
/// assert!(fmu.source.code.contains("closed_loop_rhs_u"));
/// ```
pub fn emit_closed_loop_fmu_sources(
    spec: &ClosedLoopSpec,
    z0: &[f64],
    opts: &CodegenOptions,
) -> Result<FmuSources, CodegenError> {
    let prep = PreparedLoop::new(spec, opts)?;
    if z0.len() != prep.nz() {
        return Err(CodegenError::Dimension { what: "initial state z0", expected: prep.nz(), got: z0.len() });
    }
    let mut core = c_closed_loop_core(&prep, true);
    core.push_str(&format!(
        "\n#define POINCARE_NY {}\n\
         #define POINCARE_RHS_Y(t, x, u, p, dx, y) closed_loop_rhs_u(t, x, p, dx, y)\n\
         #define POINCARE_RHS_MESSAGE(status) closed_loop_status_message(status)\n",
        prep.nu()
    ));
    let p0 = prep.param_values();
    let vars = FmuVariables {
        model_name: CLOSED_LOOP_IDENT,
        ident: CLOSED_LOOP_IDENT,
        states: &prep.states,
        x0: z0,
        params: &prep.params,
        p0: &p0,
        inputs: &[],
        u0: &[],
        outputs: &prep.inputs,
    };
    Ok(fmu_sources(&vars, &core, opts))
}

/// Builds `<out_dir>/closed_loop.fmu` from [`emit_closed_loop_fmu_sources`] the way
/// [`crate::build_fmu`] builds a model's FMU (`cc -shared -fPIC -O2 -Wall -Werror -std=c99`),
/// and returns the archive's path.
///
/// # Errors
/// The errors of [`emit_closed_loop_fmu_sources`], [`CodegenError::CompileFailed`] with the
/// compiler's message, [`CodegenError::Io`] and [`CodegenError::Archive`].
///
/// # Example
/// ```
/// use poincare_cas::{Expr, Matrix};
/// use poincare_codegen_c::{CodegenOptions, build_closed_loop_fmu};
/// use poincare_model::ClosedLoopSpec;
///
/// let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
/// let spec = ClosedLoopSpec {
///     time: t, states: vec![x], estimates: vec![], inputs: vec![u1, u2], parameters: vec![],
///     plant: vec![u1 + u2], decoupling: Matrix::row(&[Expr::one(), Expr::one()]),
///     drift: vec![Expr::zero()], reference: vec![-x], update: vec![],
/// };
/// let dir = tempfile::tempdir().unwrap();
/// let fmu = build_closed_loop_fmu(&spec, &[1.0], &CodegenOptions::new(), dir.path()).unwrap();
/// assert!(fmu.ends_with("closed_loop.fmu"));
/// ```
pub fn build_closed_loop_fmu(
    spec: &ClosedLoopSpec,
    z0: &[f64],
    opts: &CodegenOptions,
    out_dir: &Path,
) -> Result<PathBuf, CodegenError> {
    package_fmu(&emit_closed_loop_fmu_sources(spec, z0, opts)?, opts, out_dir)
}
