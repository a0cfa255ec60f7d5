//! `poincare control …`: nonlinear analysis and design on a system file (TOML, see
//! `docs/system-format.md`).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use poincare_nlcontrol::adaptive::{AdaptiveOptions, parse_numbers, parse_pole_lists};
use poincare_nlcontrol::{
    ControlLaw, Design, Exact, Generic, NlError, SystemFile, ZeroTest, analyze, design_by_name, design_names,
};

use crate::error::CliError;
use crate::law_args::flag_of;

/// Analyses and designs on a control-affine system.
#[derive(Subcommand)]
pub enum ControlCommand {
    /// Relative degrees, decoupling rank, controllability, observability, involutivity and zero dynamics.
    Analyze {
        /// The system file (TOML).
        file: PathBuf,
        /// How vanishing coefficients are decided.
        #[arg(long, value_enum, default_value_t = ZeroTestKind::Generic)]
        zero_test: ZeroTestKind,
        /// Print the report as JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Apply a design method and print its result as JSON (expressions in plain syntax).
    ///
    /// The method and its options may come from the file's `[design]` table; flags override it.
    Design {
        /// The system file (TOML).
        file: PathBuf,
        /// Design method (see `poincare control methods`); default: `method` of `[design]`.
        #[arg(long)]
        method: Option<String>,
        /// Series order for local methods.
        #[arg(long)]
        order: Option<usize>,
        /// How vanishing coefficients are decided.
        #[arg(long, value_enum, default_value_t = ZeroTestKind::Generic)]
        zero_test: ZeroTestKind,
        #[command(flatten)]
        adaptive: AdaptiveArgs,
    },
    /// List the design methods.
    Methods,
}

/// Parameters of the adaptive designs (`poincare_nlcontrol::adaptive::AdaptiveOptions`).
#[derive(Args)]
pub struct AdaptiveArgs {
    /// Error-dynamics poles: `-1,-2,-3` (all outputs in order) or `-1,-2;-3` (`;` between
    /// outputs); complex poles as `-1+2i,-1-2i`.
    #[arg(long, allow_hyphen_values = true)]
    poles: Option<String>,
    /// Poles of the error observer of `approximate_adaptive_tracking`, written as `--poles`.
    #[arg(long, allow_hyphen_values = true)]
    observer_poles: Option<String>,
    /// Adaptation gain: one value, or one per unknown (`1,10`).
    #[arg(long, allow_hyphen_values = true)]
    gain: Option<String>,
    /// The gains c_i of `adaptive_backstepping`, one per state (`1,2,3`).
    #[arg(long, allow_hyphen_values = true)]
    step_gains: Option<String>,
}

impl AdaptiveArgs {
    /// Replaces the parameters the flags give, keeping the others (from the system file).
    fn apply_to(&self, o: &mut AdaptiveOptions) -> Result<(), CliError> {
        if let Some(p) = parsed(&self.poles, "--poles", |t| parse_pole_lists(t, "poles"))? {
            o.poles = p;
        }
        let observer =
            parsed(&self.observer_poles, "--observer-poles", |t| parse_pole_lists(t, "observer_poles"))?;
        if let Some(p) = observer {
            o.observer_poles = p;
        }
        if let Some(g) = parsed(&self.gain, "--gain", |t| parse_numbers(t, "gain"))? {
            o.gain = g;
        }
        if let Some(c) = parsed(&self.step_gains, "--step-gains", |t| parse_numbers(t, "step_gains"))? {
            o.step_gains = c;
        }
        Ok(())
    }
}

impl AdaptiveArgs {
    /// The options these flags give, by their option names (`poles`, `gain`, …).
    fn given(&self) -> Vec<&'static str> {
        [
            ("poles", self.poles.is_some()),
            ("observer_poles", self.observer_poles.is_some()),
            ("gain", self.gain.is_some()),
            ("step_gains", self.step_gains.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, given)| given.then_some(name))
        .collect()
    }
}

/// Refuses a flag (`given`: option names) that `design` declares it does not read, rather than
/// ignore it.
fn refuse_unread(design: &dyn Design, given: &[&str]) -> Result<(), CliError> {
    let Some(reads) = design.reads() else { return Ok(()) };
    match given.iter().find(|o| !reads.contains(o)) {
        None => Ok(()),
        Some(option) => {
            let read = if reads.is_empty() {
                "none of the design options".to_string()
            } else {
                reads.iter().map(|r| flag_of(r)).collect::<Vec<_>>().join(", ")
            };
            // The law of the same name may read it where the symbolic design does not.
            let law = ControlLaw::from_name(design.name()).filter(|l| l.reads().contains(option));
            let hint = law.map_or_else(String::new, |l| {
                format!("; the closed loop of `poincare simulate --law {l}` reads it")
            });
            Err(CliError::BadArgument {
                arg: flag_of(option),
                why: format!("`{}` does not read it (it reads {read}){hint}", design.name()),
            })
        }
    }
}

/// The value of an optional flag read by `parse` (`None` when the flag is absent).
fn parsed<T>(
    text: &Option<String>,
    flag: &str,
    parse: impl Fn(&str) -> Result<T, NlError>,
) -> Result<Option<T>, CliError> {
    text.as_deref().map(|t| parse(t).map_err(CliError::system_argument(flag))).transpose()
}

/// A design's error; a missing option (in neither the flags nor `[design]`) is charged to its flag.
fn design_error(file: &Path) -> impl Fn(NlError) -> CliError + '_ {
    move |e| match &e {
        NlError::MissingOption { option, .. } => CliError::system_argument(flag_of(option))(e),
        _ => control_error(file)(e),
    }
}

/// The zero tests selectable from the command line.
#[derive(Clone, Copy, ValueEnum)]
pub enum ZeroTestKind {
    /// Evaluation at random points.
    Generic,
    /// Simplification to zero.
    Exact,
}

fn zero_test(kind: ZeroTestKind) -> Box<dyn ZeroTest> {
    match kind {
        ZeroTestKind::Generic => Box::new(Generic::default()),
        ZeroTestKind::Exact => Box::new(Exact),
    }
}

/// A control error, charged to the system file.
fn control_error(file: &Path) -> impl FnOnce(NlError) -> CliError {
    CliError::system_argument(file.display().to_string())
}

/// Reads a system file; a `dynamics = "…"` path in it is relative to the file.
fn read_system_file(path: &Path) -> Result<SystemFile, CliError> {
    SystemFile::load(path).map_err(control_error(path))
}

/// Runs one `control` subcommand and returns what to print.
///
/// # Errors
/// An unreadable file, a malformed system or a design that does not apply, as
/// [`CliError::SystemArgument`] naming the file (or the flag of a missing or unreadable
/// option, or the unknown method); [`CliError::BadArgument`] without a design method.
pub fn run(cmd: ControlCommand) -> Result<String, CliError> {
    match cmd {
        ControlCommand::Methods => {
            let names = design_names();
            let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
            let lines: Vec<String> = names
                .iter()
                .map(|n| {
                    let d = design_by_name(n).map(|d| d.description()).unwrap_or_default();
                    format!("{n:<width$}  {d}")
                })
                .collect();
            Ok(lines.join("\n"))
        }
        ControlCommand::Analyze { file, zero_test: zt, json } => {
            let sf = read_system_file(&file)?;
            let mut sys = sf.system().map_err(control_error(&file))?;
            let opts = sf.design_options(None).map_err(control_error(&file))?;
            // The table's keys beyond the shared ones must be options of its method.
            let method = sf.design_method().and_then(|m| design_by_name(m).ok());
            opts.check_own_options(method).map_err(control_error(&file))?;
            let report = analyze(&mut sys, &opts, zero_test(zt).as_ref());
            if json { report.to_json().map_err(control_error(&file)) } else { Ok(report.summary()) }
        }
        ControlCommand::Design { file, method, order, zero_test: zt, adaptive } => {
            let sf = read_system_file(&file)?;
            let method = method.or_else(|| sf.design_method().map(str::to_string)).ok_or_else(|| {
                CliError::BadArgument {
                    arg: "--method".into(),
                    why: format!(
                        "no design method: give --method or `method` in the [design] table of {}",
                        file.display()
                    ),
                }
            })?;
            let sys = sf.system().map_err(control_error(&file))?;
            let mut opts = sf.design_options(order).map_err(control_error(&file))?;
            adaptive.apply_to(&mut opts.adaptive)?;
            let design = design_by_name(&method).map_err(CliError::system_argument(method.as_str()))?;
            opts.check_own_options(Some(design)).map_err(control_error(&file))?;
            let mut given = adaptive.given();
            if order.is_some() {
                given.push("order");
            }
            refuse_unread(design, &given)?;
            let result = design.run(&sys, &opts, zero_test(zt).as_ref()).map_err(design_error(&file))?;
            result.to_design_json(&method).map_err(control_error(&file))
        }
    }
}
