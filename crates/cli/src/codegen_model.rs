//! `poincare codegen c|fortran|mex|fmu|matlab MODEL.toml|robot.urdf -o DIR` for multibody
//! models (docs/model-format.md): the ODE `q' = V p`, `M p' = Q − C p − F` that
//! `poincare simulate` integrates, with the file's `[simulate]` values (initial state,
//! parameters, inputs) and settings (`tf`, `rtol`, `atol`, `points`) as the defaults of the
//! generated drivers. Every target solves the mass block numerically at every call.

use std::path::{Path, PathBuf};

use poincare_codegen_c::{CodegenOptions, build_fmu, emit_c, emit_fortran, emit_mex};
use poincare_codegen_matlab::{
    DriverSettings, MatlabFiles, MatlabOptions, driver_script_with, mex_driver_script, ode_function,
    simulink_files,
};
use poincare_model::OdeModel;

use crate::codegen_cmd::{CodegenArgs, CodegenTarget, codegen_options};
use crate::error::CliError;
use crate::simulate::dynamics_file::{DynamicsOde, DynamicsSource, dynamics_ode, read_robot, read_toml};

/// Whether a parsed TOML file is a multibody model (`[[joints]]`, `[[bodies]]`, `[tree]`).
pub(crate) fn is_model(top: &toml::Table) -> bool {
    !poincare_model::OdeFile::is_ode_table(top)
        && !top.contains_key("h")
        && ["joints", "bodies", "tree"].iter().any(|k| top.contains_key(*k))
}

/// An option that does not fit a model file, with our reason.
fn bad(arg: impl std::fmt::Display, why: impl Into<String>) -> CliError {
    CliError::BadArgument { arg: arg.to_string(), why: why.into() }
}

/// Writes the code of a multibody model: a TOML file (its text and parsed table) or, with
/// `toml` absent, the URDF file `args.model`. Returns one line saying what was written and how
/// to build and run it.
///
/// # Errors
/// [`CliError::BadArgument`] for options that do not apply to a model file (a control law and
/// its options, `--simulink` with a target other than `matlab`) or a start time other than 0;
/// [`CliError::CodegenArgument`] for `[simulate]` settings the generator refuses and, with
/// [`CliError::MatlabArgument`], for code that cannot be generated or written;
/// [`CliError::Unwritable`] for an output directory that cannot be created; the errors of
/// `poincare simulate` for a model that does not read, derive or take its values.
pub(crate) fn run(args: &CodegenArgs, toml: Option<(&str, &toml::Table)>) -> Result<String, CliError> {
    let file = args.model.display().to_string();
    if let Some(flag) = args.control.first_given() {
        return Err(bad(
            flag,
            "a control law needs a control-system file (docs/system-format.md) with outputs; a multibody model \
             file is generated as it is simulated",
        ));
    }
    if args.simulink && args.target != CodegenTarget::Matlab {
        return Err(bad("--simulink", "applies to the matlab target"));
    }
    let source: DynamicsSource = match toml {
        Some((text, top)) => read_toml(&file, text, top)?,
        None => read_robot(&args.model, args.loops.as_deref(), args.strict)?,
    };
    let DynamicsOde { model, settings, .. } = dynamics_ode(&file, &source, &args.set, &[])?;
    if let Some(t0) = settings.t0.filter(|t0| *t0 != 0.0) {
        return Err(bad(
            format!("{file} [simulate] t0 = {t0}"),
            "the generated drivers start at t = 0 (shift the time in the model instead)",
        ));
    }
    let opts = codegen_options(&settings, args.max_ops);
    opts.validate().map_err(|source| CliError::CodegenArgument {
        arg: format!("{file} [simulate]"),
        source: Box::new(source),
    })?;
    std::fs::create_dir_all(&args.out)
        .map_err(|source| CliError::Unwritable { path: args.out.display().to_string(), source })?;
    let gen_err = |source| CliError::CodegenArgument { arg: file.clone(), source: Box::new(source) };
    let matlab_err = |source| CliError::MatlabArgument { arg: file.clone(), source: Box::new(source) };
    let driver = DriverSettings { tf: opts.tf, rtol: opts.rtol, atol: opts.atol, n_out: opts.n_output + 1 };
    match args.target {
        CodegenTarget::C => {
            let src = emit_c(&model, &opts).map_err(gen_err)?;
            let path = src.write_to(&args.out).map_err(gen_err)?;
            let exe = src.file_name.trim_end_matches(".c");
            Ok(format!(
                "wrote {} (build: cc -O2 -std=c99 {} -o {exe} -lm; run: ./{exe} [tf=… x.NAME=… p.NAME=… out=traj.csv])",
                path.display(),
                src.file_name
            ))
        }
        CodegenTarget::Fortran => {
            let src = emit_fortran(&model, &opts).map_err(gen_err)?;
            let exe = src.file_name.trim_end_matches(".f90").to_string();
            let path = write(&args.out, &src.file_name, &src.code)?;
            let input_name = format!("{exe}_input.txt");
            let input = write(&args.out, &input_name, &fortran_input(&model, &opts)?)?;
            Ok(format!(
                "wrote {} and {} (build: gfortran -O2 {} -o {exe}; run: ./{exe} {input_name} {exe}.csv)",
                path.display(),
                input.display(),
                src.file_name
            ))
        }
        CodegenTarget::Mex => {
            let src = emit_mex(&model, &opts).map_err(gen_err)?;
            let path = src.write_to(&args.out).map_err(gen_err)?;
            let gateway = src.file_name.trim_end_matches(".c");
            let script = mex_driver_script(&model, gateway, &driver).map_err(matlab_err)?;
            let script_name = format!("{gateway}_run.m");
            let script_path = write(&args.out, &script_name, &script)?;
            Ok(format!(
                "wrote {} and {} (build: mex {} in MATLAB or mkoctfile --mex {} in Octave; run: {})",
                path.display(),
                script_path.display(),
                src.file_name,
                src.file_name,
                script_name.trim_end_matches(".m")
            ))
        }
        CodegenTarget::Fmu => {
            let path = build_fmu(&model, &opts, &args.out).map_err(gen_err)?;
            Ok(format!("wrote {} (FMI 2.0 Model Exchange)", path.display()))
        }
        CodegenTarget::Matlab => {
            let mut files = ode_function(&model, &MatlabOptions::default()).map_err(matlab_err)?;
            let script = driver_script_with(&model, &driver).map_err(matlab_err)?;
            let function = files.files()[0].name.trim_end_matches(".m").to_string();
            files.push(format!("{function}_run.m"), script);
            if args.simulink {
                files.extend(simulink_files(&model, opts.tf, opts.rtol).map_err(matlab_err)?);
            }
            write_matlab(&files, &args.out, &file)
        }
    }
}

/// Writes `name` into `dir` and returns its path.
fn write(dir: &Path, name: &str, contents: &str) -> Result<PathBuf, CliError> {
    let path = dir.join(name);
    std::fs::write(&path, contents)
        .map_err(|source| CliError::Io { path: path.display().to_string(), source })?;
    Ok(path)
}

/// The Fortran driver's input file with the model's defaults: `t0 tf rtol atol`, the number of
/// output times, the times (equal intervals on `[0, tf]`), the initial state and the
/// parameters (the model has no inputs: they are substituted or parameters).
fn fortran_input(model: &OdeModel, opts: &CodegenOptions) -> Result<String, CliError> {
    let x0 = model.initial_state(&[]).map_err(CliError::jit(model.name()))?;
    let p = model.parameter_values(&[]).map_err(CliError::jit(model.name()))?;
    let n = opts.n_output;
    let times: Vec<f64> =
        (0..=n).map(|k| if k == n { opts.tf } else { opts.tf * k as f64 / n as f64 }).collect();
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(" ");
    let mut s =
        format!("0 {:e} {:e} {:e}\n{}\n{}\n", opts.tf, opts.rtol, opts.atol, times.len(), list(&times));
    for part in [list(&x0), list(&p)] {
        if !part.is_empty() {
            s.push_str(&part);
            s.push('\n');
        }
    }
    Ok(s)
}

/// Writes MATLAB files and says which.
fn write_matlab(files: &MatlabFiles, out: &Path, file: &str) -> Result<String, CliError> {
    files
        .write_to(out)
        .map_err(|source| CliError::MatlabArgument { arg: file.to_string(), source: Box::new(source) })?;
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    Ok(format!(
        "wrote {} in {} (run the *_run.m script in MATLAB or Octave)",
        names.join(", "),
        out.display()
    ))
}
