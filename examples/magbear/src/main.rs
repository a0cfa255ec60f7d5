//! `cargo run --release -p magbear`: derives the adaptive design for the conical magnetic
//! bearing, runs the benchmark's closed loop, writes the figures and sweeps the spin.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use magbear::{RunOptions, SWEEP, assess, design, simulate_bearing, sweep, write_figures};

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, magbear::MagbearError> {
    let d = design()?;
    println!("{}", d.tracking.summary());
    println!("derivation: {:.1} ms", d.derivation.as_secs_f64() * 1e3);
    let o = RunOptions::default();
    let start = Instant::now();
    let tr = simulate_bearing(&d, &o)?;
    let wall = start.elapsed();
    let v = assess(&d, &tr, o.p)?;
    println!(
        "closed loop, t in [0, {}] s, rtol = atol = {:e}: {:.1} ms wall, {} steps, {} rhs calls",
        o.tf,
        o.tol,
        wall.as_secs_f64() * 1e3,
        tr.stats.steps,
        tr.stats.rhs_evals
    );
    println!("{}", v.line());
    let dir = Path::new("target/magbear");
    for f in write_figures(&d, &o, &tr, dir)? {
        println!("wrote {f}");
    }
    let start = Instant::now();
    let verdicts = sweep(&d, &SWEEP, &o);
    println!("sweep of p over {} values: {:.1} ms wall", SWEEP.len(), start.elapsed().as_secs_f64() * 1e3);
    let mut ok = v.passed();
    for (p, r) in SWEEP.iter().zip(verdicts) {
        match r {
            Ok(v) => {
                ok &= v.passed();
                println!("  {}", v.line());
            }
            Err(e) => {
                ok = false;
                println!("  p = {p:>9.3e}: FAILS ({e})");
            }
        }
    }
    Ok(ok)
}
