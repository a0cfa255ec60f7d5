//! Developer commands: `cargo xtask <command>`.
//!
//! - `bench-cas`: the CAS benchmarks (W1–W4) against SymPy and SymEngine, as one table.
//! - `bench-dynamics [--derive-only | --long-chains]`: multibody derivations (tracked vehicle,
//!   pendulum and rotated chains) against SymPy, long URDF chains and a 2000-joint star (DAG
//!   nodes, JSON bytes, time, peak memory, fitted exponents), and the tracked vehicle's 4 s run;
//!   `--derive-only` prints the derivation tables alone, `--long-chains` the long-chain table.
//! - `bench-robots [--constrained-only | --mjcf-only | --derivatives-only]`: example-robot-data
//!   URDFs and rotated chains, derivation to forward dynamics, against Pinocchio in C++; then
//!   the JIT-compiled derivatives of the forward dynamics against Pinocchio's
//!   `computeABADerivatives` (`--derivatives-only`: that table alone); then closed-loop
//!   mechanisms (four-bar, delta robot, Cassie, knee leg), constrained forward dynamics against
//!   Pinocchio's `constraintDynamics` (`--constrained-only`: that table alone); then MuJoCo
//!   models (dm_control's humanoid, Gymnasium's ant, walker2d, half_cheetah) read by
//!   `load_mjcf`, forward dynamics against MuJoCo's `mj_forward` and `mj_fwdAcceleration` in C
//!   (`--mjcf-only`: that table alone).
//! - `bench-stiff`: stiff solvers on Robertson, HIRES and the tracked vehicle against SciPy's
//!   BDF/Radau and FMPy's CVode.

mod bench_cas;
mod bench_constrained;
mod bench_derivatives;
mod bench_dynamics;
mod bench_jit;
mod bench_magbear;
mod bench_mjcf;
mod bench_robots;
mod bench_stiff;
mod c_timing;
mod cas_workloads;
mod magbear;
mod peers;
mod timing;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("bench-cas") => bench_cas::run(),
        Some("bench-dynamics") => bench_dynamics::run(&args[1..]),
        Some("bench-jit") => bench_jit::run(),
        Some("bench-magbear") => bench_magbear::run(),
        Some("bench-robots") => bench_robots::run(&args[1..]),
        Some("bench-stiff") => bench_stiff::run(),
        Some(bench_cas::COLD_COMMAND) => bench_cas::run_cold(args.get(1).map(String::as_str)),
        _ => Err(format!(
            "usage: cargo xtask <command>\ncommands:\n  bench-cas   {}\n  bench-dynamics {}\n  bench-stiff {}",
            bench_cas::ABOUT,
            bench_dynamics::ABOUT,
            bench_stiff::ABOUT
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}
