//! `cargo run --release -p magbear`: derives the adaptive design for the conical magnetic
//! bearing; runs the paper's Figs. 10 and 11 (spins 1e5 and 1e4, initial gaps up to 0.45 mm) and
//! writes them; sweeps the spin from 10 to 1e5 from the same gaps; and runs the identification
//! experiment (an exciting whirl reference against regulation), writing the estimate's figure.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use magbear::{
    FIGURE_GAP, FIGURE_SPINS, IdentifyOptions, RunOptions, SWEEP, assess, assess_identification, design,
    identifier_gain, simulate_bearing, simulate_identification, sweep, write_figures,
    write_identification_figure,
};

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
    let dir = Path::new("target/magbear");
    let mut ok = true;
    println!("Figs. 10 and 11: initial gaps uniform in ±{:.2} mm, θ̂(0) = 1.1 θ", FIGURE_GAP * 1e3);
    for p in FIGURE_SPINS {
        let o = RunOptions::figure(p);
        let start = Instant::now();
        let tr = simulate_bearing(&d, &o)?;
        let wall = start.elapsed();
        let v = assess(&d, &tr, o.p)?;
        ok &= v.passed();
        println!(
            "closed loop, t in [0, {}] s, rtol = atol = {:e}: {:.1} ms wall, {} steps, {} rhs calls",
            o.tf,
            o.tol,
            wall.as_secs_f64() * 1e3,
            tr.stats.steps,
            tr.stats.rhs_evals
        );
        println!("{}", v.line());
        let est = tr.column(&d.law.estimates[0].to_string()).unwrap_or_default();
        if let (Some(first), Some(last)) = (est.first(), est.last()) {
            println!(
                "  estimate of p: {first} -> {last} (|p̂/p − 1| = {:.4} at the end)",
                (last / p - 1.0).abs()
            );
        }
        for f in write_figures(&d, &o, &tr, dir)? {
            println!("wrote {f}");
        }
    }
    let start = Instant::now();
    let verdicts = sweep(&d, &SWEEP, &RunOptions::figure(1.0));
    println!(
        "sweep of p over {} values from gaps up to {:.2} mm: {:.1} ms wall",
        SWEEP.len(),
        FIGURE_GAP * 1e3,
        start.elapsed().as_secs_f64() * 1e3
    );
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
    println!(
        "identification: conical whirl on the tilt outputs against regulation, series-parallel identifier"
    );
    for p in FIGURE_SPINS {
        let excite = IdentifyOptions { p, ..IdentifyOptions::default() };
        let regulate = IdentifyOptions { excite: false, ..excite.clone() };
        println!(
            "  whirl a = {:.2} mm, ω = {} rad/s; observer L = {} 1/s; gain γ = r L / ⟨|F|²⟩ = {:.3e} (r = {} 1/s)",
            excite.amplitude * 1e3,
            excite.omega,
            excite.observer_gain,
            identifier_gain(&d, &excite)?,
            excite.rate
        );
        let a = simulate_identification(&d, &excite)?;
        let va = assess_identification(&d, &excite, &a)?;
        ok &= va.final_error < 0.01;
        println!("  {}", va.line());
        let b = simulate_identification(&d, &regulate)?;
        println!("  {}", assess_identification(&d, &regulate, &b)?.line());
        for f in write_identification_figure(p, &a, &b, dir)? {
            println!("wrote {f}");
        }
    }
    Ok(ok)
}
