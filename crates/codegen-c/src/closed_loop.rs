//! C99 for a closed loop ([`ClosedLoopSpec`]): the law pieces from one tape, a Cholesky
//! least-norm solve, the plant and update law from a second tape, and the driver.

use std::fmt::Write as _;

use poincare_cas::{Expr, Tape};
use poincare_model::{ClosedLoopSpec, Trajectory};

use crate::c_source::{CSource, DRIVER, DriverTables, c_prologue, driver_tables};
use crate::c_tape::{CFunctionShape, print_function};
use crate::error::CodegenError;
use crate::lower::{Lowered, lower};
use crate::options::CodegenOptions;
use crate::simulate::{RunValues, compile_and_run};

const LEAST_NORM: &str = include_str!("c/least_norm.c");
const CLOSED_LOOP: &str = include_str!("c/closed_loop.c");
const CLOSED_LOOP_API: &str = include_str!("c/closed_loop_api.c");

/// The identifier of every closed-loop file (`closed_loop.c`, `closed_loop.fmu`, ...).
pub(crate) const CLOSED_LOOP_IDENT: &str = "closed_loop";

/// A closed loop ready for printing.
///
/// The law tape maps `[t, z..., params...]` to `[D (row-major), c, v]`; the dynamics tape maps
/// `[t, z..., u..., params...]` to `[f, g]`, where `z = [x; θ̂]`.
pub(crate) struct PreparedLoop<'s> {
    pub spec: &'s ClosedLoopSpec,
    /// Names of `z`: the plant states, then the estimates.
    pub states: Vec<String>,
    /// Names of the plant inputs `u`.
    pub inputs: Vec<String>,
    /// Names of the fixed parameters.
    pub params: Vec<String>,
    /// The law's tape, lowered.
    pub law: Lowered,
    /// The dynamics' tape, lowered.
    pub dynamics: Lowered,
}

impl<'s> PreparedLoop<'s> {
    /// Checks the dimensions and compiles both tapes.
    pub fn new(spec: &'s ClosedLoopSpec, opts: &CodegenOptions) -> Result<Self, CodegenError> {
        opts.validate()?;
        let (n_x, n_th, n_u) = (spec.states.len(), spec.estimates.len(), spec.inputs.len());
        let m = spec.decoupling.rows();
        let dim = |what, expected, got| {
            if expected == got { Ok(()) } else { Err(CodegenError::Dimension { what, expected, got }) }
        };
        dim("plant right-hand sides (states)", n_x, spec.plant.len())?;
        dim("decoupling matrix columns (inputs)", n_u, spec.decoupling.cols())?;
        dim("drift terms (rows of D)", m, spec.drift.len())?;
        dim("reference terms (rows of D)", m, spec.reference.len())?;
        dim("update laws (estimates)", n_th, spec.update.len())?;
        let params: Vec<Expr> = spec.parameters.iter().map(|p| p.0).collect();
        // The law may not read u (it computes it): u is absent from its layout, so a law that
        // uses it fails to compile with the symbol named.
        let mut law_layout = vec![spec.time];
        law_layout.extend(spec.states.iter().chain(&spec.estimates).chain(&params));
        let mut dyn_layout = vec![spec.time];
        dyn_layout.extend(spec.states.iter().chain(&spec.estimates).chain(&spec.inputs).chain(&params));
        let mut law_out = spec.decoupling.as_slice().to_vec();
        law_out.extend(spec.drift.iter().chain(&spec.reference));
        let dyn_out: Vec<Expr> = spec.plant.iter().chain(&spec.update).copied().collect();
        let law = lower(&Tape::compile(&law_out, &law_layout)?, opts.max_ops_per_function);
        let dynamics = lower(&Tape::compile(&dyn_out, &dyn_layout)?, opts.max_ops_per_function);
        Ok(PreparedLoop {
            spec,
            states: names(spec.states.iter().chain(&spec.estimates)),
            inputs: names(spec.inputs.iter()),
            params: names(params.iter()),
            law,
            dynamics,
        })
    }

    /// Length of `z`.
    pub fn nz(&self) -> usize {
        self.states.len()
    }

    /// Number of plant inputs.
    pub fn nu(&self) -> usize {
        self.inputs.len()
    }

    /// The parameter values of the spec, in order.
    pub fn param_values(&self) -> Vec<f64> {
        self.spec.parameters.iter().map(|p| p.1).collect()
    }
}

fn names<'a>(symbols: impl Iterator<Item = &'a Expr>) -> Vec<String> {
    symbols.map(|s| s.as_symbol().map_or_else(|| s.to_string(), str::to_string)).collect()
}

/// Includes, dimension macros, both tape functions, the least-norm solve and
/// `closed_loop_rhs_u` / `closed_loop_status_message` (with internal linkage when `internal`,
/// for a shared library that exports only its interface; otherwise also `closed_loop_rhs` and
/// `closed_loop_last_input`).
///
/// Dimensions: `POINCARE_NX` = length of `z`, `POINCARE_NU` = 0 (a closed loop has no external
/// inputs), `POINCARE_NP`, and `POINCARE_CL_NX`, `POINCARE_CL_NTH`, `POINCARE_CL_NU`,
/// `POINCARE_CL_M` (plant states, estimates, plant inputs, rows of `D`).
pub(crate) fn c_closed_loop_core(prep: &PreparedLoop<'_>, internal: bool) -> String {
    let spec = prep.spec;
    let (nz, np, m) = (prep.nz(), prep.params.len(), spec.decoupling.rows());
    let mut s = c_prologue(&[
        ("NX", nz),
        ("NU", 0),
        ("NP", np),
        ("CL_NX", spec.states.len()),
        ("CL_NTH", spec.estimates.len()),
        ("CL_NU", prep.nu()),
        ("CL_M", m),
    ]);
    s.push_str("/* z = [x; th]:");
    for (i, name) in prep.states.iter().enumerate() {
        let _ = write!(s, "{}z[{i}] = {}", if i % 6 == 0 { "\n *   " } else { ", " }, comment(name));
    }
    s.push_str("\n * u:");
    for (i, name) in prep.inputs.iter().enumerate() {
        let _ = write!(s, "{}u[{i}] = {}", if i % 6 == 0 { "\n *   " } else { ", " }, comment(name));
    }
    s.push_str("\n * params:");
    for (i, name) in prep.params.iter().enumerate() {
        let _ = write!(s, "{}params[{i}] = {}", if i % 6 == 0 { "\n *   " } else { ", " }, comment(name));
    }
    s.push_str(" */\n\n");
    let law_input = |i: u32| {
        let i = i as usize;
        if i == 0 {
            "t".to_string()
        } else if i <= nz {
            format!("z[{}]", i - 1)
        } else {
            format!("params[{}]", i - 1 - nz)
        }
    };
    let nu = prep.nu();
    let dyn_input = |i: u32| {
        let i = i as usize;
        if i == 0 {
            "t".to_string()
        } else if i <= nz {
            format!("z[{}]", i - 1)
        } else if i <= nz + nu {
            format!("u[{}]", i - 1 - nz)
        } else {
            format!("params[{}]", i - 1 - nz - nu)
        }
    };
    let _ = writeln!(
        s,
        "/* The law's tape: out[0..{d}] = D (row-major, {m} x {nu}), out[{d}..{c}] = c, out[{c}..{v}] = v. */",
        d = m * nu,
        c = m * nu + m,
        v = m * nu + 2 * m
    );
    s.push_str(&print_function(
        &prep.law,
        &CFunctionShape {
            name: "poincare_cl_law",
            params: "double t, const double *z, const double *params",
            args: "t, z, params",
            input: &law_input,
        },
    ));
    let _ = writeln!(
        s,
        "\n/* The dynamics' tape: out[0..{n_x}] = f(t, x, u), out[{n_x}..{nz}] = g(t, x, th, u). */",
        n_x = spec.states.len()
    );
    s.push_str(&print_function(
        &prep.dynamics,
        &CFunctionShape {
            name: "poincare_cl_dynamics",
            params: "double t, const double *z, const double *u, const double *params",
            args: "t, z, u, params",
            input: &dyn_input,
        },
    ));
    s.push('\n');
    s.push_str(LEAST_NORM);
    s.push('\n');
    let _ = writeln!(s, "#define POINCARE_CL_API{}", if internal { " static" } else { "" });
    s.push_str(CLOSED_LOOP);
    if !internal {
        s.push('\n');
        s.push_str(CLOSED_LOOP_API);
    }
    s
}

/// `name` safe inside a C block comment.
fn comment(name: &str) -> String {
    name.replace("*/", "* /")
}

/// Generates one self-contained C99 file for the closed loop `spec` (see
/// [`ClosedLoopSpec`]) on `z = [x; θ̂]`:
///
/// - `int closed_loop_rhs(double t, const double *z, const double *params, double *dz)`:
///   the law pieces `D`, `c`, `v` from one common-subexpression-eliminated tape function, the
///   least-norm solve `u = Dᵀ(DDᵀ)⁻¹(v − c)` by Cholesky (`(DᵀD)⁻¹Dᵀ(v − c)` when `D` has more
///   rows than columns), then the plant `f` and the update law `g` from a second tape function
///   with `u` known (so an update law may use `u`). It returns `CLOSED_LOOP_OK` (0), or
///   `CLOSED_LOOP_RANK_LOSS` when a Cholesky pivot falls below `POINCARE_PIVOT_RTOL` (default
///   `1e-12`, settable with `-D`) times its diagonal entry — a row of `D` within a relative
///   `1e-6` of the span of the others — with `dz` set to NaN;
///   `closed_loop_status_message(status)` says what a status means;
/// - `const double *closed_loop_last_input(void)`: the `u` of the last call;
/// - `int closed_loop_rhs_u(t, z, params, dz, u)`: the same, reentrant, `u` into the caller's
///   buffer;
/// - a `main` (left out when compiled with `-DPOINCARE_NO_MAIN`): the adaptive Dormand–Prince
///   driver of [`crate::emit_c`], with the same `key=value` arguments (`x0=` is `z(0)`, `p=`
///   the parameters, defaulting to the spec's values), writing CSV `t,<states>,<estimates>`
///   and stopping with exit status 3 and a message naming the rank loss, the time and the
///   state when `closed_loop_rhs` fails.
///
/// The law may not use the inputs `u` (it computes them).
///
/// # Errors
/// [`CodegenError::Dimension`] for pieces of the wrong size, [`CodegenError::Cas`] naming a
/// symbol that is none of the declared ones (or an input used by the law),
/// [`CodegenError::InvalidOption`].
///
/// # Example
/// ```
/// use poincare_cas::{Expr, Matrix};
/// use poincare_codegen_c::{CodegenOptions, emit_closed_loop_c};
/// use poincare_model::ClosedLoopSpec;
///
/// // x' = u1 + u2 driven to 0 by v = -x.
/// let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
/// let spec = ClosedLoopSpec {
///     time: t, states: vec![x], estimates: vec![], inputs: vec![u1, u2], parameters: vec![],
///     plant: vec![u1 + u2], decoupling: Matrix::row(&[Expr::one(), Expr::one()]),
///     drift: vec![Expr::zero()], reference: vec![-x], update: vec![],
/// };
/// let src = emit_closed_loop_c(&spec, &CodegenOptions::new()).unwrap();
/// assert_eq!(src.file_name, "closed_loop.c");
/// assert!(src.code.contains("int closed_loop_rhs(double t, const double *z"));
/// ```
pub fn emit_closed_loop_c(spec: &ClosedLoopSpec, opts: &CodegenOptions) -> Result<CSource, CodegenError> {
    let prep = PreparedLoop::new(spec, opts)?;
    let mut code =
        String::from("/* closed_loop: generated by poincare from a closed-loop specification. */\n");
    code.push_str(&c_closed_loop_core(&prep, false));
    code.push_str("\n#ifndef POINCARE_NO_MAIN\n");
    let x0 = vec![None; prep.nz()];
    let p0: Vec<Option<f64>> = prep.param_values().into_iter().map(Some).collect();
    code.push_str(&driver_tables(
        &DriverTables { states: &prep.states, inputs: &[], params: &prep.params, x0: &x0, p0: &p0, u0: &[] },
        opts,
    ));
    code.push_str(
        "#define POINCARE_RHS(t, x, u, p, dx) closed_loop_rhs(t, x, p, dx)\n\
         #define POINCARE_RHS_MESSAGE(status) closed_loop_status_message(status)\n",
    );
    code.push_str(DRIVER);
    code.push_str("#endif /* POINCARE_NO_MAIN */\n");
    Ok(CSource { file_name: format!("{CLOSED_LOOP_IDENT}.c"), code })
}

/// Generates the closed-loop C file of [`emit_closed_loop_c`], compiles it with
/// `cc -O2 -Wall -Werror -std=c99 -lm` (the compiler of [`CodegenOptions::c_compiler`]) in a
/// temporary directory, runs it from `t = 0` to `tf` from `z0 = [x(0); θ̂(0)]` with the
/// spec's parameter values, and reads the CSV back (columns: the states, then the estimates).
/// Output times are [`CodegenOptions::output_times`] or [`CodegenOptions::n_output`] equal
/// intervals.
///
/// # Errors
/// [`CodegenError::Dimension`] for a `z0` of the wrong length,
/// [`CodegenError::CompileFailed`] with the compiler's message, [`CodegenError::RunFailed`]
/// with the program's message (a rank loss of `D` is reported there with its time and state),
/// [`CodegenError::CompilerMissing`], [`CodegenError::Io`], and the errors of
/// [`emit_closed_loop_c`].
///
/// # Example
/// ```
/// use poincare_cas::{Expr, Matrix};
/// use poincare_codegen_c::{CodegenOptions, simulate_closed_loop_c};
/// use poincare_model::ClosedLoopSpec;
///
/// let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
/// let spec = ClosedLoopSpec {
///     time: t, states: vec![x], estimates: vec![], inputs: vec![u1, u2], parameters: vec![],
///     plant: vec![u1 + u2], decoupling: Matrix::row(&[Expr::one(), Expr::one()]),
///     drift: vec![Expr::zero()], reference: vec![-x], update: vec![],
/// };
/// let tr = simulate_closed_loop_c(&spec, &[2.0], 1.0, &CodegenOptions::new().n_output(2)).unwrap();
/// assert!((tr.state(2).unwrap()[0] - 2.0 * (-1.0f64).exp()).abs() < 1e-7);
/// ```
pub fn simulate_closed_loop_c(
    spec: &ClosedLoopSpec,
    z0: &[f64],
    tf: f64,
    opts: &CodegenOptions,
) -> Result<Trajectory, CodegenError> {
    let values = RunValues::closed_loop(spec, z0, tf, opts)?;
    let src = emit_closed_loop_c(spec, opts)?;
    compile_and_run(&src, &values, opts, "simulate_closed_loop_c")
}
