//! `poincare codegen c|fortran|mex|fmu MODEL -o DIR`: generate code for an ODE model file
//! (the format of `poincare simulate`, docs/simulate-format.md).

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use poincare_cas::{Expr, Matrix, parse};
use poincare_codegen_c::{CodegenOptions, build_fmu, emit_c, emit_fortran, emit_mex};
use poincare_jit::{MassBlock, OdeModel};
use serde::Deserialize;

use crate::error::CliError;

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
}

fn bad(arg: &Path, why: impl std::fmt::Display) -> CliError {
    CliError::BadArgument { arg: arg.display().to_string(), why: why.to_string() }
}

// The model file of docs/simulate-format.md. `simulate_cmd` reads the same format; its loader
// is private to that module, so the few lines that build the `OdeModel` are repeated here
// (the `[simulate]` table is read for the settings code generation uses; the other keys
// are accepted and ignored).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    name: Option<String>,
    time: Option<String>,
    #[serde(default)]
    state: Vec<StateEntry>,
    #[serde(default)]
    parameters: toml::Table,
    #[serde(default)]
    inputs: toml::Table,
    mass: Option<MassEntry>,
    #[serde(default)]
    simulate: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateEntry {
    name: String,
    initial: f64,
    rhs: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MassEntry {
    first: String,
    matrix: Vec<Vec<String>>,
}

fn number(value: &toml::Value, what: &str) -> Result<f64, CliError> {
    match value {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(CliError::BadArgument {
            arg: what.to_string(),
            why: format!("expected a number, found `{other}`"),
        }),
    }
}

fn symbol(name: &str, what: &str) -> Result<Expr, CliError> {
    let e = parse(name).map_err(CliError::cas(what))?;
    if e.as_symbol().is_none() {
        return Err(CliError::BadArgument {
            arg: name.to_string(),
            why: format!("{what} must be a plain name"),
        });
    }
    Ok(e)
}

/// The model, its input values and the `[simulate]` table.
fn load(path: &Path) -> Result<(OdeModel, Vec<f64>, toml::Table), CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| bad(path, e))?;
    let file: ModelFile = toml::from_str(&text).map_err(|e| bad(path, e.to_string().trim_end()))?;
    if file.state.is_empty() {
        return Err(bad(path, "the model has no [[state]] entries"));
    }
    let t = symbol(file.time.as_deref().unwrap_or("t"), "time")?;
    let mut b = OdeModel::builder(t).name(file.name.as_deref().unwrap_or("model"));
    for s in &file.state {
        let x = symbol(&s.name, "state name")?;
        let rhs = parse(&s.rhs).map_err(CliError::cas(format!("rhs of {}", s.name)))?;
        b = b.state(x, rhs).initial(x, s.initial);
    }
    for (key, value) in &file.parameters {
        let v = number(value, &format!("parameter {key}"))?;
        b = b.parameter(symbol(key, "parameter name")?, Some(v));
    }
    let mut inputs = Vec::new();
    for (key, value) in &file.inputs {
        inputs.push(number(value, &format!("input {key}"))?);
        b = b.input(symbol(key, "input name")?);
    }
    if let Some(m) = &file.mass {
        let first = file.state.iter().position(|s| s.name == m.first).ok_or_else(|| {
            CliError::BadArgument { arg: format!("mass.first = {}", m.first), why: "not a state".to_string() }
        })?;
        let rows = m
            .matrix
            .iter()
            .map(|row| row.iter().map(|e| parse(e).map_err(CliError::cas("mass matrix entry"))).collect())
            .collect::<Result<Vec<Vec<Expr>>, CliError>>()?;
        let matrix = Matrix::from_rows(rows).map_err(CliError::cas("mass matrix"))?;
        b = b.mass_block(MassBlock::new(first, matrix));
    }
    let model = b.build().map_err(|e| bad(path, e))?;
    Ok((model, inputs, file.simulate))
}

/// A number of the `[simulate]` table, if present.
fn setting(table: &toml::Table, key: &str) -> Result<Option<f64>, CliError> {
    table.get(key).map(|v| number(v, &format!("simulate.{key}"))).transpose()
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
    let (model, inputs, settings) = load(&args.model)?;
    let model = &model;
    let defaults = CodegenOptions::new();
    let points = setting(&settings, "points")?.map(|n| n.max(1.0) as usize);
    let opts = CodegenOptions::new()
        .max_ops_per_function(args.max_ops)
        .tf(setting(&settings, "tf")?.unwrap_or(defaults.tf))
        .rtol(setting(&settings, "rtol")?.unwrap_or(defaults.rtol))
        .atol(setting(&settings, "atol")?.unwrap_or(defaults.atol))
        .n_output(points.unwrap_or(defaults.n_output))
        .inputs(inputs);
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
    };
    Ok(written)
}
