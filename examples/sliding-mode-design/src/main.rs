//! The `poincare` command line with the sliding-mode design linked in:
//! `cargo run -p sliding-mode-design -- control design --method sliding_mode SYSTEM.toml`.

use std::process::ExitCode;

// Referenced so that the linker keeps the design's registration.
use sliding_mode_design as _;

fn main() -> ExitCode {
    poincare_cli::run(std::env::args_os())
}
