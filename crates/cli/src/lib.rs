//! The `poincare` command as a library: [`run`] parses the arguments, runs the command and
//! prints, as the `poincare` binary does.
//!
//! A user mistake prints one line on standard error and exits with code 2.
//!
//! [`run`] lets a user build their own `poincare` that links extra plugin crates (joint kinds,
//! functions, designs): reference each plugin crate so the linker keeps its registrations, and
//! hand the arguments on.
//!
//! ```no_run
//! // use my_designs as _;
//! fn main() -> std::process::ExitCode {
//!     poincare_cli::run(std::env::args_os())
//! }
//! ```

mod codegen_cmd;
mod codegen_model;
mod control_cmd;
mod dynamics_cmd;
mod error;
mod expr_cmd;
mod law_args;
mod simulate;
mod simulate_cmd;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::CliError;

/// Integrated modeling and nonlinear control design.
#[derive(Parser)]
#[command(name = "poincare", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Try the expression engine: simplify, expand, differentiate, expand in series, evaluate, print.
    #[command(subcommand)]
    Expr(expr_cmd::ExprCommand),
    /// Derive a multibody model's Poincaré equations from a model file.
    Dynamics(dynamics_cmd::DynamicsArgs),
    /// Analyze a control system or design a control law for it.
    #[command(subcommand)]
    Control(control_cmd::ControlCommand),
    /// Simulate an ODE model, a dynamics model or a control system (open or closed loop) and
    /// write the trajectory (CSV/JSON) and plots.
    Simulate(simulate_cmd::SimulateArgs),
    /// Generate code (C, Fortran, MEX, FMU, MATLAB/Simulink) for a model file, or for a control
    /// system in closed loop (`--law io_linearize`).
    Codegen(codegen_cmd::CodegenArgs),
}

fn dispatch(cli: Cli) -> Result<String, CliError> {
    match cli.command {
        Command::Expr(cmd) => expr_cmd::run(cmd),
        Command::Dynamics(args) => dynamics_cmd::run(args),
        Command::Control(cmd) => control_cmd::run(cmd),
        Command::Simulate(args) => simulate_cmd::run(args),
        Command::Codegen(args) => codegen_cmd::run(args),
    }
}

/// Clap's message on one line: everything before the usage text (the message and the
/// arguments it names, which clap puts on the following lines), without tips.
fn argument_error(text: &str) -> String {
    let message = text.split("\n\nUsage:").next().unwrap_or(text);
    let parts: Vec<&str> = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("tip:") && !l.starts_with("For more information"))
        .collect();
    let joined = parts.join(" ");
    joined.trim_start_matches("error: ").to_string()
}

/// Runs the `poincare` command line `args` (the program name first, as
/// [`std::env::args_os`] gives it): prints the result on standard output, or one line on
/// standard error for a user mistake, and returns the exit code (0, or 2 after an error).
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            // `poincare` or `poincare control` alone asks for the list of commands.
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                print!("{}", e.render());
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {} (see `poincare --help`)", argument_error(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    match dispatch(cli) {
        Ok(out) => {
            use std::io::Write;
            if out.is_empty() {
                return ExitCode::SUCCESS;
            }
            // A closed pipe (`| head`) ends the output quietly; a full disk is an error.
            match writeln!(std::io::stdout().lock(), "{out}") {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: cannot write the output: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Err(e) => {
            // One line, whatever the message: a multi-line cause is joined.
            let text = e.to_string();
            let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
            eprintln!("error: {}", lines.join(" "));
            ExitCode::from(2)
        }
    }
}
