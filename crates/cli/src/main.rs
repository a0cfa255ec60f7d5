//! The `poincare` command: the toolkit from model files and expressions, without writing Rust.
//!
//! A user mistake prints one line on standard error and exits with code 2.

use std::process::ExitCode;

fn main() -> ExitCode {
    poincare_cli::run(std::env::args_os())
}
