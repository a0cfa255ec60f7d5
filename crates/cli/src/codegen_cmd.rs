//! `poincare codegen c|fortran|mex|fmu|matlab MODEL -o DIR`: generate code for an ODE model file
//! (the format of `poincare simulate`, docs/simulate-format.md).

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use poincare_codegen_c::{CodegenOptions, build_fmu, emit_c, emit_fortran, emit_mex};
use poincare_codegen_matlab::{MatlabOptions, driver_script, ode_function, simulink_files};

use crate::error::CliError;
use crate::simulate_cmd::load;

/// What `poincare codegen` writes.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum CodegenTarget {
    /// A self-contained C99 file: `rhs`, a Numerical Recipes `derivs` wrapper and an adaptive
    /// Dormand–Prince driver writing CSV (`cc -O2 -std=c99 MODEL.c -o MODEL -lm`).
    C,
    /// A Fortran 90 module with `rhs` and a Dormand–Prince driver program.
    Fortran,
    /// A MATLAB MEX gateway (`mex MODEL_mex.c` in MATLAB; `dx = MODEL_mex(t, x, u, p)`).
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
    /// The model file (TOML; see docs/simulate-format.md).
    pub model: PathBuf,
    /// The output directory (created when missing).
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
    /// Largest number of tape operations per generated function (larger models are split).
    #[arg(long, default_value_t = 2000)]
    pub max_ops: usize,
    /// With `matlab`: also write a Simulink S-function and a model-building script.
    #[arg(long)]
    pub simulink: bool,
}

fn bad(arg: &Path, why: impl std::fmt::Display) -> CliError {
    CliError::BadArgument { arg: arg.display().to_string(), why: why.to_string() }
}

/// Runs `poincare codegen`: writes the files into the output directory and returns one line
/// per file written (with how to build it).
///
/// The model file's `[simulate]` settings (`tf`, `rtol`, `atol`, `points`) and `[inputs]`
/// values become the defaults of the generated drivers and the FMU's default experiment.
///
/// # Errors
/// [`CliError::Cas`] for an expression that does not parse, [`CliError::BadArgument`] for a
/// malformed model file, a file that cannot be written, or a compiler failure (FMU).
pub fn run(args: CodegenArgs) -> Result<String, CliError> {
    let loaded = load(&args.model)?;
    let model = &loaded.model;
    let settings = &loaded.settings;
    let defaults = CodegenOptions::new();
    let opts = CodegenOptions::new()
        .max_ops_per_function(args.max_ops)
        .tf(settings.tf.unwrap_or(defaults.tf))
        .rtol(settings.rtol.unwrap_or(defaults.rtol))
        .atol(settings.atol.unwrap_or(defaults.atol))
        .n_output(settings.points.unwrap_or(defaults.n_output))
        .inputs(loaded.inputs.clone());
    std::fs::create_dir_all(&args.out).map_err(|e| bad(&args.out, e))?;
    let model_err = |e| bad(&args.model, e);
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
            std::fs::write(&path, &src.code).map_err(|e| bad(&path, e))?;
            let exe = src.file_name.trim_end_matches(".f90");
            format!("wrote {} (build: gfortran -O2 {} -o {exe})", path.display(), src.file_name)
        }
        CodegenTarget::Fmu => {
            let path = build_fmu(model, &opts, &args.out).map_err(model_err)?;
            format!("wrote {}", path.display())
        }
        CodegenTarget::Matlab => {
            let mut files =
                ode_function(model, &MatlabOptions::default()).map_err(|e| bad(&args.model, e))?;
            let script =
                driver_script(model, opts.tf, opts.rtol, opts.n_output).map_err(|e| bad(&args.model, e))?;
            files.push(format!("{}_run.m", files.files()[0].name.trim_end_matches(".m")), script);
            if args.simulink {
                files.extend(simulink_files(model, opts.tf, opts.rtol).map_err(|e| bad(&args.model, e))?);
            }
            files.write_to(&args.out).map_err(|e| bad(&args.model, e))?;
            let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
            format!(
                "wrote {} in {} (run the *_run.m script in MATLAB or Octave)",
                names.join(", "),
                args.out.display()
            )
        }
    };
    Ok(written)
}
