//! `poincare simulate FILE`: integrate an ODE model file, a dynamics model file or a
//! control-system file (open loop, or closed loop under a control law) and write, plot or print
//! the trajectory. The formats are described in `docs/simulate-format.md`,
//! `docs/model-format.md` and `docs/system-format.md`.

use std::path::PathBuf;

pub(crate) use crate::simulate::ode_file::load;
pub use crate::simulate::settings::{DirectionArg, MethodArg};
use crate::simulate::settings::{bad, toml_error};
use crate::simulate::{dynamics_file, ode_file, run, system_file};
use poincare_model::ModelError;

use crate::error::CliError;
use crate::law_args::LawArgs;
use poincare_multibody::is_robot_file;

/// Options of `poincare simulate`; those given override the file's `[simulate]` table.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The file: an ODE model, a dynamics model or a control system (TOML), or a robot (`.urdf`,
    /// `.sdf`, MJCF `.xml`).
    pub model: PathBuf,
    /// A robot's loop closures: a loops file (TOML `[[loops]]` whose ends name links, see
    /// docs/model-format.md).
    #[arg(long)]
    pub loops: Option<PathBuf>,
    /// MJCF only: refuse a file with elements that are read past (contacts, joint limits, sites,
    /// …), listing them.
    #[arg(long)]
    pub strict: bool,
    /// Start time.
    #[arg(long, allow_negative_numbers = true)]
    pub t0: Option<f64>,
    /// End time.
    #[arg(long, allow_negative_numbers = true)]
    pub tf: Option<f64>,
    /// Relative tolerance.
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Integration method.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Stop at the zero crossing of this expression of the time, the states, the parameters
    /// and constant inputs (their values after `--set`) and the recorded outputs (located on the dense output; the
    /// last row is the event).
    #[arg(long, allow_hyphen_values = true)]
    pub stop_when: Option<String>,
    /// Which crossings of `--stop-when` count (default either).
    #[arg(long, value_enum)]
    pub stop_direction: Option<DirectionArg>,
    /// Record at this many equal intervals (by dense output) instead of at every step.
    #[arg(long, allow_negative_numbers = true)]
    pub points: Option<usize>,
    /// Give a parameter, an initial state or a constant input: `--set g=9.81 --set theta=0.3`.
    #[arg(long = "set")]
    pub set: Vec<String>,
    /// An input as an expression of t, the states and the parameters: `--input u="-x1"`.
    #[arg(long = "input", allow_hyphen_values = true)]
    pub input: Vec<String>,
    /// The control law and its options.
    #[command(flatten)]
    pub control: LawArgs,
    /// Write the trajectory to this file (`.csv` or `.json`); without it the CSV is printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot to this file (`.png` or `.svg`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Variables to plot, comma separated (default: all recorded variables).
    #[arg(long, value_delimiter = ',')]
    pub vars: Vec<String>,
    /// Show a progress bar on standard error.
    #[arg(long)]
    pub progress: bool,
}

/// The kinds of file `poincare simulate` reads, told apart by their keys.
enum FileKind {
    /// `[[state]]` tables.
    Ode,
    /// `[[joints]]`, `[[bodies]]`, `[tree]`.
    Dynamics,
    /// `h` (outputs), with `states` or `dynamics`.
    System,
}

fn kind(file: &str, top: &toml::Table) -> Result<FileKind, CliError> {
    if poincare_model::OdeFile::is_ode_table(top) {
        Ok(FileKind::Ode)
    } else if top.contains_key("h") {
        Ok(FileKind::System)
    } else if ["joints", "bodies", "tree"].iter().any(|k| top.contains_key(*k)) {
        Ok(FileKind::Dynamics)
    } else {
        Err(bad(
            file,
            "not a model file: expected [[state]] entries (an ODE), [[joints]]/[[bodies]]/[tree] \
             (a dynamics model) or `h` (a control system)",
        ))
    }
}

/// Runs `poincare simulate`: the CSV trajectory when `--out` is not given, else a summary.
///
/// # Errors
/// [`CliError::Io`] for a file that cannot be read or written, [`CliError::Cas`] for an
/// expression that does not parse, [`CliError::Toml`] for a file (or its `[simulate]` table)
/// that is not valid TOML or lacks the fields it must have, [`CliError::Model`],
/// [`CliError::System`] and [`CliError::Jit`] for files that do not read, derive or compile,
/// [`CliError::BadArgument`] for malformed options, [`CliError::UnknownLaw`], [`CliError::Pole`] and [`CliError::Law`]
/// for control laws that do not apply, and [`CliError::Simulation`] for a failed run (after
/// writing the partial trajectory to `--out`/`--plot`).
pub fn run(args: SimulateArgs) -> Result<String, CliError> {
    let file = args.model.display().to_string();
    if is_robot_file(&args.model) {
        let plan = dynamics_file::plan(&args.model, "", None, &args)?;
        return run::execute(&file, plan, &args);
    }
    if args.strict {
        return Err(bad("--strict", "applies to MJCF files (.xml)"));
    }
    if args.loops.is_some() {
        return Err(bad(
            "--loops",
            "applies to robot descriptions (.urdf, .sdf, MJCF .xml); a model file states its [[loops]]",
        ));
    }
    let text =
        std::fs::read_to_string(&args.model).map_err(|source| CliError::Io { path: file.clone(), source })?;
    let top: toml::Table = toml::from_str(&text).map_err(|e| toml_error(&file, &text, e))?;
    let plan = match kind(&file, &top)? {
        FileKind::Ode => {
            if args.control.first_given().is_some() {
                return Err(bad(
                    "--law",
                    "a control law needs a control-system file (docs/system-format.md)",
                ));
            }
            if !args.input.is_empty() {
                return Err(bad(
                    "--input",
                    "ODE model files take constant inputs from [inputs] (--set overrides them)",
                ));
            }
            ode_plan(&file, &text, &args)?
        }
        FileKind::Dynamics => dynamics_file::plan(&args.model, &text, Some(&top), &args)?,
        FileKind::System => system_file::plan(&args.model, &file, &text, &top, &args)?,
    };
    run::execute(&file, plan, &args)
}

fn pairs(v: &[(String, f64)]) -> Vec<(&str, f64)> {
    v.iter().map(|(n, x)| (n.as_str(), *x)).collect()
}

/// An ODE model file compiled with its values and the `--set` overrides: its inputs are held
/// at their `[inputs]` values as parameters ([`poincare_model::OdeFile::with_constant_inputs`]),
/// so `--set` gives a parameter, an input or an initial state, and a stop condition may name
/// any of them.
fn ode_plan(file: &str, text: &str, args: &SimulateArgs) -> Result<run::Plan, CliError> {
    let ode = ode_file::parse_ode_file(file, text)?;
    let (mut held, mut states) = (Vec::new(), Vec::new());
    for (name, v) in crate::simulate::settings::set_values(&args.set)? {
        if ode.model().state_index(&name).is_some() {
            states.push((name, v));
        } else {
            held.push((name, v));
        }
    }
    let model = ode.with_constant_inputs(&pairs(&held)).map_err(|e| match e {
        ModelError::NotDeclared { name, .. } => {
            let v = held.iter().find(|(n, _)| *n == name).map_or(f64::NAN, |(_, v)| *v);
            bad(
                format!("--set {name}={v}"),
                format!("`{name}` is neither a parameter, an input nor a state of the model"),
            )
        }
        other => CliError::jit(file)(other),
    })?;
    let mut settings = ode.into_parts().2;
    settings.time = Some(model.time().to_string());
    let theta = model.parameter_values(&[]).map_err(CliError::jit(file))?;
    let x0 = model.initial_state(&pairs(&states)).map_err(CliError::jit(file))?;
    let method = run::method(args, &settings);
    let compiled =
        poincare_jit::CompiledModel::new(&model, method.uses_jacobian()).map_err(CliError::jit(file))?;
    let system = compiled.bind(&[], &theta).map_err(CliError::jit(file))?;
    Ok(run::Plan {
        name: model.name().to_string(),
        system: Box::new(system),
        method,
        x0,
        settings,
        parameters: model.parameters().iter().copied().zip(theta).collect(),
        columns: None,
        notes: Vec::new(),
    })
}
