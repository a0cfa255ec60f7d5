//! `poincare.codegen(target, model_or_system, out)`: the generators of `poincare codegen`
//! (`poincare-codegen-c`, `poincare-codegen-matlab`) on a `poincare.Model`, an open-loop
//! `poincare.System` or a system's closed loop under a control law.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use poincare_codegen_c::{
    CodegenOptions, build_closed_loop_fmu, build_fmu, emit_c, emit_closed_loop_c, emit_closed_loop_fortran,
    emit_closed_loop_mex, emit_fortran, emit_mex, fortran_input,
};
use poincare_codegen_matlab::{
    DriverSettings, MatlabFiles, MatlabOptions, closed_loop_driver, closed_loop_function, driver_script_with,
    mex_driver_script, ode_function, simulink_closed_loop_files, simulink_files,
};
use poincare_jit::JitError;
use poincare_model::{ClosedLoopSpec, InterpretedModel, OdeModel};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{CodegenError, detached, jit};
use crate::expr::to_values;
use crate::model::{PyModel, given_states, ode_file_for_code, state_values};
use crate::sim::{LoopGiven, design_loop};
use crate::system::PySystem;

/// What is generated: the targets of `poincare codegen`.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Target {
    C,
    Fortran,
    Mex,
    Fmu,
    Matlab,
}

impl Target {
    const NAMES: &'static str = "c, fortran, mex, fmu, matlab, simulink";

    /// The target and whether Simulink files are added.
    fn of(name: &str) -> PyResult<(Target, bool)> {
        Ok(match name {
            "c" => (Target::C, false),
            "fortran" => (Target::Fortran, false),
            "mex" => (Target::Mex, false),
            "fmu" => (Target::Fmu, false),
            "matlab" => (Target::Matlab, false),
            "simulink" => (Target::Matlab, true),
            other => {
                return Err(PyValueError::new_err(format!(
                    "target: `{other}` is not one of {}",
                    Self::NAMES
                )));
            }
        })
    }
}

/// The driver settings given in Python (`None` keeps the generator's default).
#[derive(Clone, Copy)]
pub(crate) struct Settings {
    /// End time.
    pub tf: Option<f64>,
    /// Relative tolerance.
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    pub atol: Option<f64>,
    /// Number of output intervals.
    pub points: Option<usize>,
    /// Largest number of tape operations per generated function.
    pub max_ops: usize,
}

impl Settings {
    fn options(&self) -> PyResult<CodegenOptions> {
        let d = CodegenOptions::new();
        let opts = CodegenOptions::new()
            .max_ops_per_function(self.max_ops)
            .tf(self.tf.unwrap_or(d.tf))
            .rtol(self.rtol.unwrap_or(d.rtol))
            .atol(self.atol.unwrap_or(d.atol))
            .n_output(self.points.unwrap_or(d.n_output));
        opts.validate().map_err(gen_err)?;
        Ok(opts)
    }
}

fn gen_err(e: impl std::fmt::Display) -> PyErr {
    CodegenError::new_err(e.to_string())
}

/// Writes `contents` to `dir/name`.
fn write(dir: &Path, name: &str, contents: &str) -> PyResult<PathBuf> {
    let path = dir.join(name);
    std::fs::write(&path, contents).map_err(|e| gen_err(format!("{}: {e}", path.display())))?;
    Ok(path)
}

/// Writes MATLAB files and returns their paths.
fn write_matlab(files: &MatlabFiles, dir: &Path) -> PyResult<Vec<PathBuf>> {
    files.write_to(dir).map_err(gen_err)?;
    Ok(files.files().iter().map(|f| dir.join(&f.name)).collect())
}

/// `model` with the initial state `x0` as the defaults of its generated drivers (and renamed
/// when `name` is given: the name of the generated files and functions).
fn with_initial(model: &OdeModel, name: Option<&str>, x0: &[f64]) -> Result<OdeModel, JitError> {
    Ok(model.with_initial_state(name.unwrap_or(model.name()), x0)?)
}

/// Code for an ODE (a model's or an open-loop system's) with its values as defaults.
fn ode_code(
    model: &OdeModel,
    target: Target,
    simulink: bool,
    opts: &CodegenOptions,
    out: &Path,
) -> PyResult<Vec<PathBuf>> {
    let driver = DriverSettings { tf: opts.tf, rtol: opts.rtol, atol: opts.atol, n_out: opts.n_output + 1 };
    Ok(match target {
        Target::C => vec![emit_c(model, opts).map_err(gen_err)?.write_to(out).map_err(gen_err)?],
        Target::Fortran => {
            let src = emit_fortran(model, opts).map_err(gen_err)?;
            let exe = src.file_name.trim_end_matches(".f90").to_string();
            let x0 = model.initial_state(&[]).map_err(jit)?;
            let p = model.parameter_values(&[]).map_err(jit)?;
            let n = opts.n_output;
            let times: Vec<f64> =
                (0..=n).map(|k| if k == n { opts.tf } else { opts.tf * k as f64 / n as f64 }).collect();
            let input = fortran_input(0.0, opts.tf, &times, &x0, &p, opts);
            vec![write(out, &src.file_name, &src.code)?, write(out, &format!("{exe}_input.txt"), &input)?]
        }
        Target::Mex => {
            let src = emit_mex(model, opts).map_err(gen_err)?;
            let gateway = src.file_name.trim_end_matches(".c").to_string();
            let script = mex_driver_script(model, &gateway, &driver).map_err(gen_err)?;
            vec![src.write_to(out).map_err(gen_err)?, write(out, &format!("{gateway}_run.m"), &script)?]
        }
        Target::Fmu => vec![build_fmu(model, opts, out).map_err(gen_err)?],
        Target::Matlab => {
            let mut files = ode_function(model, &MatlabOptions::default()).map_err(gen_err)?;
            let script = driver_script_with(model, &driver).map_err(gen_err)?;
            let function = files.files()[0].name.trim_end_matches(".m").to_string();
            files.push(format!("{function}_run.m"), script);
            if simulink {
                files.extend(simulink_files(model, opts.tf, opts.rtol).map_err(gen_err)?);
            }
            write_matlab(&files, out)?
        }
    })
}

/// Code for a closed loop `z = [x; θ̂]` starting at `z0`; `name` names the MATLAB function.
fn closed_loop_code(
    spec: &ClosedLoopSpec,
    z0: &[f64],
    name: &str,
    target: Target,
    simulink: bool,
    opts: &CodegenOptions,
    out: &Path,
) -> PyResult<Vec<PathBuf>> {
    let list = |v: &[f64], sep: &str| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(sep);
    let params: Vec<f64> = spec.parameters.iter().map(|p| p.1).collect();
    Ok(match target {
        Target::C => {
            let src = emit_closed_loop_c(spec, opts).map_err(gen_err)?;
            let exe = src.file_name.trim_end_matches(".c").to_string();
            let args = format!("# ./{exe} file={exe}.args [key=value ...]\nx0={}\n", list(z0, ","));
            vec![src.write_to(out).map_err(gen_err)?, write(out, &format!("{exe}.args"), &args)?]
        }
        Target::Fortran => {
            let src = emit_closed_loop_fortran(spec, opts).map_err(gen_err)?;
            let exe = src.file_name.trim_end_matches(".f90").to_string();
            let n = opts.n_output;
            let times: Vec<f64> = (0..=n).map(|k| opts.tf * k as f64 / n as f64).collect();
            let input = fortran_input(0.0, opts.tf, &times, z0, &params, opts);
            vec![write(out, &src.file_name, &src.code)?, write(out, &format!("{exe}.input"), &input)?]
        }
        Target::Mex => {
            let src = emit_closed_loop_mex(spec, opts).map_err(gen_err)?;
            let names: Vec<String> = spec
                .states
                .iter()
                .chain(&spec.estimates)
                .map(|e| format!("'{}'", e.to_string().replace('\'', "''")))
                .collect();
            let mut s = String::from("% The values of the closed loop for closed_loop_mex(t, z, p).\n");
            let param_names: Vec<String> = spec.parameters.iter().map(|p| p.0.to_string()).collect();
            let _ = writeln!(s, "% p = [{}]", param_names.join("; "));
            let _ = writeln!(s, "p = [{}];\nz0 = [{}];", list(&params, "; "), list(z0, "; "));
            let _ = writeln!(s, "names = {{{}}};", names.join(", "));
            let _ = writeln!(
                s,
                "t0 = 0.0;\ntf = {:?};\nrtol = {:?};\natol = {:?};",
                opts.tf, opts.rtol, opts.atol
            );
            vec![src.write_to(out).map_err(gen_err)?, write(out, "closed_loop_values.m", &s)?]
        }
        Target::Fmu => vec![build_closed_loop_fmu(spec, z0, opts, out).map_err(gen_err)?],
        Target::Matlab => {
            let mut files = closed_loop_function(spec, name).map_err(gen_err)?;
            let script =
                closed_loop_driver(spec, name, z0, opts.tf, opts.rtol, opts.n_output + 1).map_err(gen_err)?;
            files.push(format!("{}_run.m", files.files()[0].name.trim_end_matches(".m")), script);
            if simulink {
                files.extend(simulink_closed_loop_files(spec, z0, opts.tf, opts.rtol).map_err(gen_err)?);
            }
            write_matlab(&files, out)?
        }
    })
}

/// Writes the code of `target` for a model, an open-loop system or (with `law`) a system's
/// closed loop into `out` (created when missing), as `poincare codegen` does; returns the
/// paths written. `x0` and `params` are the drivers' default initial state and parameter
/// values (the estimates' initial values in `estimates`), `tf`, `rtol`, `atol` and `points`
/// their settings.
#[pyfunction]
#[pyo3(signature = (target, model, out, x0 = None, params = None, law = None, reference = None, estimates = None, options = None, tf = None, rtol = None, atol = None, points = None, max_ops = 2000, simulink = false, name = None))]
#[allow(clippy::too_many_arguments)]
pub fn codegen(
    py: Python<'_>,
    target: &str,
    model: &Bound<'_, PyAny>,
    out: PathBuf,
    x0: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyAny>>,
    law: Option<&str>,
    reference: Option<&Bound<'_, PyAny>>,
    estimates: Option<&Bound<'_, PyAny>>,
    options: Option<&Bound<'_, PyDict>>,
    tf: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    points: Option<usize>,
    max_ops: usize,
    simulink: bool,
    name: Option<String>,
) -> PyResult<Vec<PathBuf>> {
    let (target, simulink_target) = Target::of(target)?;
    if simulink && target != Target::Matlab {
        return Err(PyValueError::new_err("simulink: applies to the matlab target"));
    }
    let simulink = simulink || simulink_target;
    let opts = Settings { tf, rtol, atol, points, max_ops }.options()?;
    let values = to_values(params, "params")?;
    if law.is_none() && (options.is_some_and(|o| !o.is_empty()) || reference.is_some() || estimates.is_some())
    {
        return Err(PyValueError::new_err(
            "reference, estimates and design options need a control law (law=...)",
        ));
    }
    std::fs::create_dir_all(&out).map_err(|e| gen_err(format!("{}: {e}", out.display())))?;
    if let Some(law) = law {
        let given = LoopGiven { law, options, reference, x0, estimates };
        let (spec, z0, _) = design_loop(py, model, "codegen", &given, &values)?;
        let name = name.unwrap_or_else(|| "closed_loop".to_string());
        return detached(py, || closed_loop_code(&spec, &z0, &name, target, simulink, &opts, &out));
    }
    // An ODE model file's inputs stay inputs of the generated code, at their values.
    let (ode, states, opts) = if let Ok(m) = model.cast::<PyModel>() {
        let m = m.get();
        let states = m.states(py)?;
        match m.ode_file() {
            Some(f) => {
                let (model, inputs) = ode_file_for_code(f, &values)?;
                (model, states, opts.inputs(inputs))
            }
            None => (m.ode(py, &values)?.model, states, opts),
        }
    } else if let Ok(s) = model.cast::<PySystem>() {
        let s = s.get();
        (s.ode(py, &values)?.model, s.sys.x().to_vec(), opts)
    } else {
        return Err(PyTypeError::new_err("codegen: expected a poincare.Model or poincare.System"));
    };
    let given = given_states(x0, &states)?;
    let mut x0 = state_values(x0, &states, "x0")?;
    detached(py, || {
        // A constrained model's generated code starts on its constraints.
        if ode.constraints().is_some() || !ode.invariants().is_empty() {
            let theta = ode.parameter_values(&[]).map_err(jit)?;
            let mut sys = InterpretedModel::new(&ode, false).map_err(jit)?.bind(&[], &theta).map_err(jit)?;
            sys.assemble(0.0, &mut x0, &given).map_err(jit)?;
        }
        let model = with_initial(&ode, name.as_deref(), &x0).map_err(jit)?;
        ode_code(&model, target, simulink, &opts, &out)
    })
}
