//! `poincare codegen c|fortran|mex|fmu|matlab FILE -o DIR`: generate code for an ODE model file
//! (the format of `poincare simulate`, docs/simulate-format.md), or for the closed loop of a
//! control-system file under a control law (docs/system-format.md, "Generating code").

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::ValueEnum;
use poincare_codegen_c::{
    CodegenOptions, build_closed_loop_fmu, build_fmu, emit_c, emit_closed_loop_c, emit_closed_loop_fortran,
    emit_closed_loop_mex, emit_fortran, emit_mex, fortran_input,
};
use poincare_codegen_matlab::{
    DriverSettings, MatlabFiles, MatlabOptions, closed_loop_driver, closed_loop_function, driver_script_with,
    ode_function, simulink_closed_loop_files, simulink_files,
};

use poincare_model::{ModelError, OdeFile};

use crate::error::CliError;
use crate::law_args::LawArgs;
use crate::simulate::settings::{SimulateEntry, toml_error};
use crate::simulate::system_file::{ClosedLoopFile, LoopOptions, closed_loop_spec};
use crate::simulate_cmd::load;

/// What `poincare codegen` writes.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum CodegenTarget {
    /// A self-contained C99 file: `rhs`, a Numerical Recipes `derivs` wrapper and an adaptive
    /// Dormand–Prince driver writing CSV (`cc -O2 -std=c99 MODEL.c -o MODEL -lm`); for a closed
    /// loop, `closed_loop.c` and the driver's argument file `closed_loop.args`.
    C,
    /// A Fortran 90 module with `rhs` and a Dormand–Prince driver program; for a closed loop,
    /// `closed_loop.f90` and the driver's input file `closed_loop.input`.
    Fortran,
    /// A MATLAB MEX gateway (`mex MODEL_mex.c` in MATLAB; `dx = MODEL_mex(t, x, u, p)`); for
    /// a closed loop, `closed_loop_mex.c` (`[dz, u] = closed_loop_mex(t, z, p)`) and the
    /// values `closed_loop_values.m`.
    Mex,
    /// An FMI 2.0 Model Exchange FMU with a binary for this platform.
    Fmu,
    /// A MATLAB/Octave function `xdot = MODEL(t, x, params)` for ode45 and a driver script
    /// (with `--simulink`, also a level-2 C S-function and a script building a model around it).
    Matlab,
}

/// Options of `poincare codegen`.
#[derive(clap::Args, Debug, Clone)]
pub struct CodegenArgs {
    /// What to generate.
    #[arg(value_enum)]
    pub target: CodegenTarget,
    /// The file: an ODE model (docs/simulate-format.md), a multibody model
    /// (docs/model-format.md, TOML, `.urdf`, `.sdf` or MJCF `.xml`) or a control system
    /// (docs/system-format.md, with a control law).
    pub model: PathBuf,
    /// A robot's loop closures: a loops file (TOML `[[loops]]` whose ends name links).
    #[arg(long)]
    pub loops: Option<PathBuf>,
    /// MJCF only: refuse a file with elements that are read past (contacts, joint limits, sites,
    /// …), listing them.
    #[arg(long)]
    pub strict: bool,
    /// The output directory (created when missing).
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
    /// Largest number of tape operations per generated function (larger models are split).
    #[arg(long, default_value_t = 2000)]
    pub max_ops: usize,
    /// With `matlab`: also write a Simulink S-function and a model-building script.
    #[arg(long)]
    pub simulink: bool,
    /// The control law and its options.
    #[command(flatten)]
    pub control: LawArgs,
    /// Give a parameter, an initial state or (ODE model files) a constant input's value, the
    /// defaults of the generated code: `--set mu=1 --set x1=0.5`.
    #[arg(long = "set")]
    pub set: Vec<String>,
}

/// A file of ours that cannot be created or written.
fn unwritable(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
    move |source| CliError::Unwritable { path: path.display().to_string(), source }
}

/// The C generator's error, charged to the model file.
fn codegen_error(model: &Path) -> impl Fn(poincare_codegen_c::CodegenError) -> CliError + Copy + '_ {
    move |source| CliError::CodegenArgument { arg: model.display().to_string(), source: Box::new(source) }
}

/// The MATLAB generator's error, charged to the model file.
fn matlab_error(model: &Path) -> impl Fn(poincare_codegen_matlab::MatlabError) -> CliError + Copy + '_ {
    move |source| CliError::MatlabArgument { arg: model.display().to_string(), source: Box::new(source) }
}

/// The generator options from a file's `[simulate]` settings (defaults where absent).
pub(crate) fn codegen_options(settings: &SimulateEntry, max_ops: usize) -> CodegenOptions {
    let defaults = CodegenOptions::new();
    CodegenOptions::new()
        .max_ops_per_function(max_ops)
        .tf(settings.tf.unwrap_or(defaults.tf))
        .rtol(settings.rtol.unwrap_or(defaults.rtol))
        .atol(settings.atol.unwrap_or(defaults.atol))
        .n_output(settings.points.unwrap_or(defaults.n_output))
}

/// Runs `poincare codegen`: writes the files into the output directory and returns one line
/// per file written (with how to build it).
///
/// The file's `[simulate]` settings (`tf`, `rtol`, `atol`, `points`) become the defaults of
/// the generated drivers and the FMU's default experiment; an ODE model's `[inputs]` values
/// are its constant inputs, and a control-system file's initial state and values (with
/// `--set`) are those of its closed loop, as `poincare simulate` builds it.
///
/// # Errors
/// [`CliError::Io`] for a file that cannot be read, [`CliError::Cas`] for an expression that
/// does not parse, [`CliError::Toml`] for a model file that is not valid TOML or lacks the
/// fields it must have, [`CliError::BadArgument`] for a malformed model file or options that
/// do not fit the file or the target, [`CliError::CodegenArgument`] and [`CliError::MatlabArgument`]
/// for code that cannot be generated or written or a compiler failure (FMU),
/// [`CliError::Unwritable`] for an output directory or file that cannot be written, and the
/// errors of `poincare simulate` for a closed loop that cannot be formed.
pub fn run(args: CodegenArgs) -> Result<String, CliError> {
    let file = args.model.display().to_string();
    if poincare_multibody::is_robot_file(&args.model) {
        return crate::codegen_model::run(&args, None);
    }
    if args.strict {
        return Err(crate::simulate::settings::bad("--strict", "applies to MJCF files (.xml)"));
    }
    if args.loops.is_some() {
        return Err(crate::simulate::settings::bad(
            "--loops",
            "applies to robot descriptions (.urdf, .sdf, MJCF .xml); a model file states its [[loops]]",
        ));
    }
    let text =
        std::fs::read_to_string(&args.model).map_err(|source| CliError::Io { path: file.clone(), source })?;
    let top: toml::Table = toml::from_str(&text).map_err(|e| toml_error(&file, &text, e))?;
    if crate::codegen_model::is_model(&top) {
        return crate::codegen_model::run(&args, Some((&text, &top)));
    }
    if top.contains_key("h") {
        return closed_loop(&args, &file, &text, &top);
    }
    if let Some(flag) = args.control.first_given() {
        return Err(CliError::BadArgument {
            arg: flag.to_string(),
            why: "applies to control-system files (docs/system-format.md)".to_string(),
        });
    }
    ode_model(&args, load(&args.model)?)
}

/// Code for an ODE model file, its inputs kept as inputs, with the `--set` values
/// ([`OdeFile::for_code`]).
fn ode_model(args: &CodegenArgs, loaded: OdeFile<SimulateEntry>) -> Result<String, CliError> {
    let set = crate::simulate::settings::set_values(&args.set)?;
    let overrides: Vec<(&str, f64)> = set.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let (model, inputs) = loaded.for_code(&overrides).map_err(|e| match e {
        ModelError::NotDeclared { name, .. } => {
            let v = set.iter().find(|(n, _)| *n == name).map_or(f64::NAN, |(_, v)| *v);
            CliError::BadArgument {
                arg: format!("--set {name}={v}"),
                why: format!("`{name}` is neither a parameter, an input nor a state of the model"),
            }
        }
        other => CliError::jit(&args.model.display().to_string())(other),
    })?;
    let model = &model;
    let opts = codegen_options(loaded.simulate(), args.max_ops).inputs(inputs);
    std::fs::create_dir_all(&args.out).map_err(unwritable(&args.out))?;
    let model_err = codegen_error(&args.model);
    let written = match args.target {
        CodegenTarget::C => {
            let src = emit_c(model, &opts).map_err(model_err)?;
            let path = src.write_to(&args.out).map_err(model_err)?;
            let exe = src.file_name.trim_end_matches(".c");
            format!("wrote {} (build: cc -O2 -std=c99 {} -o {exe} -lm)", path.display(), src.file_name)
        }
        CodegenTarget::Mex => {
            let src = emit_mex(model, &opts).map_err(model_err)?;
            let path = src.write_to(&args.out).map_err(model_err)?;
            format!("wrote {} (build in MATLAB: mex {})", path.display(), src.file_name)
        }
        CodegenTarget::Fortran => {
            let src = emit_fortran(model, &opts).map_err(model_err)?;
            let path = args.out.join(&src.file_name);
            std::fs::write(&path, &src.code).map_err(unwritable(&path))?;
            let exe = src.file_name.trim_end_matches(".f90");
            format!("wrote {} (build: gfortran -O2 {} -o {exe})", path.display(), src.file_name)
        }
        CodegenTarget::Fmu => {
            let path = build_fmu(model, &opts, &args.out).map_err(model_err)?;
            format!("wrote {}", path.display())
        }
        CodegenTarget::Matlab => {
            let mut files =
                ode_function(model, &MatlabOptions::default()).map_err(matlab_error(&args.model))?;
            // `points` counts intervals; the driver takes the number of output times.
            let settings =
                DriverSettings { tf: opts.tf, rtol: opts.rtol, atol: opts.atol, n_out: opts.n_output + 1 };
            let script = driver_script_with(model, &settings).map_err(matlab_error(&args.model))?;
            files.push(format!("{}_run.m", files.files()[0].name.trim_end_matches(".m")), script);
            if args.simulink {
                files.extend(simulink_files(model, opts.tf, opts.rtol).map_err(matlab_error(&args.model))?);
            }
            write_matlab(&files, args)?
        }
    };
    Ok(written)
}

/// Writes MATLAB files and says which.
fn write_matlab(files: &MatlabFiles, args: &CodegenArgs) -> Result<String, CliError> {
    files.write_to(&args.out).map_err(matlab_error(&args.model))?;
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    Ok(format!(
        "wrote {} in {} (run the *_run.m script in MATLAB or Octave)",
        names.join(", "),
        args.out.display()
    ))
}

/// Code for the closed loop of a control-system file.
fn closed_loop(args: &CodegenArgs, file: &str, text: &str, top: &toml::Table) -> Result<String, CliError> {
    let loop_opts = LoopOptions { control: &args.control, set: &args.set, input: &[] };
    let ClosedLoopFile { spec, z0, settings } = closed_loop_spec(&args.model, file, text, top, &loop_opts)?;
    let opts = codegen_options(&settings, args.max_ops);
    let t0 = settings.t0.unwrap_or(0.0);
    if t0 != 0.0 && matches!(args.target, CodegenTarget::Fmu | CodegenTarget::Matlab) {
        return Err(CliError::BadArgument {
            arg: args.model.display().to_string(),
            why: format!("[simulate] t0 = {t0}: the closed-loop FMU and MATLAB driver start at t = 0"),
        });
    }
    std::fs::create_dir_all(&args.out).map_err(unwritable(&args.out))?;
    let spec_err = codegen_error(&args.model);
    match args.target {
        CodegenTarget::C => {
            let src = emit_closed_loop_c(&spec, &opts).map_err(spec_err)?;
            let path = src.write_to(&args.out).map_err(spec_err)?;
            let exe = src.file_name.trim_end_matches(".c");
            let args_name = format!("{exe}.args");
            let args_path = args.out.join(&args_name);
            std::fs::write(&args_path, driver_arguments(file, exe, &args_name, &z0, settings.t0))
                .map_err(unwritable(&args_path))?;
            Ok(format!(
                "wrote {} and {} (build: cc -O2 -std=c99 {} -o {exe} -lm; run: ./{exe} file={args_name})",
                path.display(),
                args_path.display(),
                src.file_name
            ))
        }
        CodegenTarget::Fortran => {
            let src = emit_closed_loop_fortran(&spec, &opts).map_err(spec_err)?;
            let path = args.out.join(&src.file_name);
            std::fs::write(&path, &src.code).map_err(unwritable(&path))?;
            let exe = src.file_name.trim_end_matches(".f90");
            let input_name = format!("{exe}.input");
            let input_path = args.out.join(&input_name);
            let times: Vec<f64> =
                (0..=opts.n_output).map(|k| t0 + (opts.tf - t0) * k as f64 / opts.n_output as f64).collect();
            let params: Vec<f64> = spec.parameters.iter().map(|p| p.1).collect();
            let input = fortran_input(t0, opts.tf, &times, &z0, &params, &opts);
            std::fs::write(&input_path, input).map_err(unwritable(&input_path))?;
            Ok(format!(
                "wrote {} and {} (build: gfortran -O2 {} -o {exe}; run: ./{exe} {input_name} {exe}.csv)",
                path.display(),
                input_path.display(),
                src.file_name
            ))
        }
        CodegenTarget::Mex => {
            let src = emit_closed_loop_mex(&spec, &opts).map_err(spec_err)?;
            let path = src.write_to(&args.out).map_err(spec_err)?;
            let values_path = args.out.join("closed_loop_values.m");
            std::fs::write(&values_path, mex_values(file, &spec, &z0, t0, &opts))
                .map_err(unwritable(&values_path))?;
            Ok(format!(
                "wrote {} and {} (build: mex {} in MATLAB or mkoctfile --mex {} in Octave; then \
                 closed_loop_values; [t, z] = ode45(@(t, z) closed_loop_mex(t, z, p), [t0 tf], z0))",
                path.display(),
                values_path.display(),
                src.file_name,
                src.file_name
            ))
        }
        CodegenTarget::Fmu => {
            let path = build_closed_loop_fmu(&spec, &z0, &opts, &args.out).map_err(spec_err)?;
            Ok(format!("wrote {}", path.display()))
        }
        CodegenTarget::Matlab => {
            let name = args.model.file_stem().and_then(|s| s.to_str()).unwrap_or("closed_loop");
            let matlab_err = matlab_error(&args.model);
            let mut files = closed_loop_function(&spec, name).map_err(matlab_err)?;
            // `points` counts intervals; the driver takes the number of output times.
            let script = closed_loop_driver(&spec, name, &z0, opts.tf, opts.rtol, opts.n_output + 1)
                .map_err(matlab_err)?;
            files.push(format!("{}_run.m", files.files()[0].name.trim_end_matches(".m")), script);
            if args.simulink {
                files.extend(simulink_closed_loop_files(&spec, &z0, opts.tf, opts.rtol).map_err(matlab_err)?);
            }
            write_matlab(&files, args)
        }
    }
}

/// The values of a closed loop's MEX function as a MATLAB/Octave script: `p` (the parameters),
/// `z0` (the initial state), `t0`, `tf`, `rtol`, `atol` and the names of `z` in `names`.
fn mex_values(
    file: &str,
    spec: &poincare_model::ClosedLoopSpec,
    z0: &[f64],
    t0: f64,
    opts: &CodegenOptions,
) -> String {
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join("; ");
    let params: Vec<f64> = spec.parameters.iter().map(|p| p.1).collect();
    let mut s = format!("% The values of the closed loop of {file} for closed_loop_mex(t, z, p).\n");
    let param_names: Vec<String> = spec.parameters.iter().map(|p| p.0.to_string()).collect();
    let _ = writeln!(s, "% p = [{}]", param_names.join("; "));
    let _ = writeln!(s, "p = [{}];", list(&params));
    let _ = writeln!(s, "z0 = [{}];", list(z0));
    let names: Vec<String> = spec
        .states
        .iter()
        .chain(&spec.estimates)
        .map(|e| format!("'{}'", e.to_string().replace('\'', "''")))
        .collect();
    let _ = writeln!(s, "names = {{{}}};", names.join(", "));
    let _ =
        writeln!(s, "t0 = {t0:?};\ntf = {:?};\nrtol = {:?};\natol = {:?};", opts.tf, opts.rtol, opts.atol);
    s
}

/// The closed-loop driver's argument file: the initial state (which the C file leaves to the
/// command line) and the start time when the file gives one.
fn driver_arguments(file: &str, exe: &str, name: &str, z0: &[f64], t0: Option<f64>) -> String {
    let mut s = format!("# The closed loop of {file}: ./{exe} file={name} [key=value ...]\n");
    let values: Vec<String> = z0.iter().map(|v| format!("{v:?}")).collect();
    let _ = writeln!(s, "x0={}", values.join(","));
    if let Some(t0) = t0 {
        let _ = writeln!(s, "t0={t0:?}");
    }
    s
}
