//! The compile-run-read-back loop for the C driver.

use poincare_model::{ClosedLoopSpec, OdeModel, Trajectory};

use crate::c_source::{CSource, emit_c};
use crate::error::CodegenError;
use crate::options::CodegenOptions;
use crate::run::{compile, read_text, read_trajectory, run_program, temp_dir, write_text};

/// The numeric values of one run, checked against the model's dimensions.
pub(crate) struct RunValues {
    pub x0: Vec<f64>,
    pub params: Vec<f64>,
    pub inputs: Vec<f64>,
    pub tf: f64,
    pub times: Vec<f64>,
}

impl RunValues {
    pub fn new(
        model: &OdeModel,
        x0: &[f64],
        params: &[f64],
        tf: f64,
        opts: &CodegenOptions,
    ) -> Result<Self, CodegenError> {
        let dims = [model.n_states(), model.n_parameters(), model.n_inputs()];
        Self::with_dims(dims, x0, params, tf, opts)
    }

    /// The values of a closed-loop run: the states and estimates from `z0`, the spec's
    /// parameter values, no inputs.
    pub fn closed_loop(
        spec: &ClosedLoopSpec,
        z0: &[f64],
        tf: f64,
        opts: &CodegenOptions,
    ) -> Result<Self, CodegenError> {
        let params: Vec<f64> = spec.parameters.iter().map(|p| p.1).collect();
        let dims = [spec.states.len() + spec.estimates.len(), params.len(), 0];
        Self::with_dims(dims, z0, &params, tf, opts)
    }

    /// The same for a system of `[states, parameters, inputs]` sizes.
    pub fn with_dims(
        [nx, np, nu]: [usize; 3],
        x0: &[f64],
        params: &[f64],
        tf: f64,
        opts: &CodegenOptions,
    ) -> Result<Self, CodegenError> {
        opts.validate()?;
        let dim = |what, expected, got| {
            if expected == got { Ok(()) } else { Err(CodegenError::Dimension { what, expected, got }) }
        };
        dim("initial state", nx, x0.len())?;
        dim("parameters", np, params.len())?;
        let inputs = if opts.inputs.is_empty() { vec![0.0; nu] } else { opts.inputs.clone() };
        dim("inputs", nu, inputs.len())?;
        if !(tf.is_finite() && tf >= 0.0) {
            return Err(CodegenError::InvalidOption {
                name: "tf",
                detail: format!("{tf} is not a finite time >= 0"),
            });
        }
        let times = match &opts.output_times {
            Some(t) => t.clone(),
            None => {
                let n = opts.n_output;
                (0..=n).map(|k| if k == n { tf } else { tf * k as f64 / n as f64 }).collect()
            }
        };
        Ok(RunValues { x0: x0.to_vec(), params: params.to_vec(), inputs, tf, times })
    }
}

fn joined(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",")
}

/// Generates the C driver for `model`, compiles it with `cc -O2 -Wall -Werror -std=c99 -lm`
/// (the compiler from [`CodegenOptions::c_compiler`]) in a temporary directory, runs it from
/// `t = 0` to `tf` with initial state `x0` and parameter vector `params` (model order), and
/// reads the CSV back. Output times are [`CodegenOptions::output_times`] or
/// [`CodegenOptions::n_output`] equal intervals; inputs are [`CodegenOptions::inputs`].
///
/// # Errors
/// [`CodegenError::Dimension`] for vectors of the wrong length,
/// [`CodegenError::CompileFailed`] with the compiler's message,
/// [`CodegenError::RunFailed`] with the program's message (for example an integration
/// failure), [`CodegenError::CompilerMissing`], [`CodegenError::Io`].
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_codegen_c::{CodegenOptions, simulate_c};
/// use poincare_model::OdeModel;
///
/// let (t, x, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("k"));
/// let model = OdeModel::builder(t).state(x, -k * x).parameter(k, Some(1.0)).build().unwrap();
/// let tr = simulate_c(&model, &[1.0], &[2.0], 1.0, &CodegenOptions::new().n_output(4)).unwrap();
/// assert_eq!(tr.len(), 5);
/// assert!((tr.state(4).unwrap()[0] - (-2.0f64).exp()).abs() < 1e-7);
/// ```
pub fn simulate_c(
    model: &OdeModel,
    x0: &[f64],
    params: &[f64],
    tf: f64,
    opts: &CodegenOptions,
) -> Result<Trajectory, CodegenError> {
    let values = RunValues::new(model, x0, params, tf, opts)?;
    let src = emit_c(model, opts)?;
    compile_and_run(&src, &values, opts, "simulate_c")
}

/// Compiles a generated driver `src` with `cc -O2 -Wall -Werror -std=c99 -lm` in a temporary
/// directory, runs it with `values` through an input file, and reads the CSV back.
pub(crate) fn compile_and_run(
    src: &CSource,
    values: &RunValues,
    opts: &CodegenOptions,
    caller: &str,
) -> Result<Trajectory, CodegenError> {
    let dir = temp_dir()?;
    let c_file = src.write_to(dir.path())?;
    let c_name = c_file.file_name().and_then(|n| n.to_str()).unwrap_or("model.c").to_string();
    compile(
        &opts.c_compiler,
        &["-O2", "-Wall", "-Werror", "-std=c99", &c_name, "-o", "model", "-lm"],
        dir.path(),
    )?;
    let mut input = format!("# written by {caller}\n");
    input.push_str(&format!("t0=0\ntf={:e}\nrtol={:e}\natol={:e}\n", values.tf, opts.rtol, opts.atol));
    if !values.x0.is_empty() {
        input.push_str(&format!("x0={}\n", joined(&values.x0)));
    }
    if !values.params.is_empty() {
        input.push_str(&format!("p={}\n", joined(&values.params)));
    }
    if !values.inputs.is_empty() {
        input.push_str(&format!("u={}\n", joined(&values.inputs)));
    }
    // Long time lists are spread over several `times=` lines (each appends).
    for chunk in values.times.chunks(64) {
        input.push_str(&format!("times={}\n", joined(chunk)));
    }
    input.push_str("out=trajectory.csv\n");
    write_text(&dir.path().join("input.txt"), &input)?;
    run_program(&dir.path().join("model"), &["file=input.txt"], dir.path())?;
    read_trajectory(&read_text(&dir.path().join("trajectory.csv"))?)
}
