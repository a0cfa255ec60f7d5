//! `cargo xtask bench-jit`: the tape interpreter, the Cranelift JIT and the generated C.
//!
//! Five tables: nanoseconds per right-hand-side call (pendulum, a 10-mass spring chain, the
//! steering vehicle, 5- and 10-link pendulum chains with their mass-matrix solve, the
//! magnetic-bearing plant) by the interpreter, the JIT and `cc -O2` ([`rhs`]); the chains'
//! forward dynamics against Pinocchio's `aba` ([`pinocchio`]); JIT compile time against tape
//! size (1e3 … 1e6 instructions, which should grow linearly); compile options; and a whole
//! simulation through the JIT against the generated C (build included) and SciPy `solve_ivp`
//! on SymPy `lambdify` ([`sim`]).

use std::hint::black_box;
use std::time::Instant;

use poincare_cas::{Expr, Tape};
use poincare_jit::{JitFunction, JitOptions};

use crate::timing::{fmt_secs, median, median_secs};

mod models;
pub(crate) mod pinocchio;
mod rhs;
mod sim;

use models::{magbear_plant, pendulum, spring_chain};

/// Median over 5 batches of the time per call, each batch about 0.1 s.
pub(crate) fn ns_per_call(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut calib = 0u64;
    while start.elapsed().as_secs_f64() < 0.02 {
        f();
        calib += 1;
    }
    let per = start.elapsed().as_secs_f64() / calib as f64;
    let n = ((0.1 / per) as u64).max(1);
    let mut v: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64 * 1e9
        })
        .collect();
    median(&mut v)
}

/// Interpreted and JIT ns per call of `tape` at `inputs`.
fn both(tape: &Tape, f: &JitFunction, inputs: &[f64]) -> (f64, f64) {
    let mut scratch = vec![0.0; tape.scratch_len()];
    let mut out = vec![0.0; tape.n_outputs()];
    let interp = ns_per_call(|| {
        tape.eval(black_box(inputs), &mut scratch, &mut out).expect("lengths");
        black_box(&out);
    });
    let mut jscratch = vec![0.0; f.scratch_len()];
    let jit = ns_per_call(|| {
        f.call(black_box(inputs), &mut out, &mut jscratch).expect("lengths");
        black_box(&out);
    });
    (interp, jit)
}

/// A random expression DAG of about `n` nodes over `inputs` (a fixed linear congruential
/// sequence, so every run measures the same tape).
fn random_dag(inputs: &[Expr], n: usize) -> Vec<Expr> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move |k: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % k
    };
    let mut nodes = inputs.to_vec();
    let mut outputs = Vec::new();
    for i in 0..n {
        let len = nodes.len() as u64;
        let a = nodes[(len - 1 - next(len.min(64))) as usize];
        let b = nodes[(len - 1 - next(len.min(64))) as usize];
        let c = Expr::float(next(1000) as f64 / 250.0 - 2.0);
        let e = match next(10) {
            0 | 1 => a + b,
            2 => a - b,
            3 | 4 => a * b,
            5 => a * c + b,
            6 => a.sin(),
            7 => a.cos() * b,
            8 => a / (b * b + 1),
            _ => a.tanh(),
        };
        nodes.push(e);
        if i % 101 == 100 {
            outputs.push(e);
        }
    }
    outputs.extend(nodes.last().copied());
    outputs
}

fn compile_table() -> Result<(), String> {
    println!("## JIT compile time against tape size (chunks of 8192 instructions)\n");
    println!(
        "Default options (`JitOptions::for_tape`: the single-pass register allocator above {} instructions); \
         the last compile column forces the backtracking allocator.\n",
        JitOptions::LARGE_TAPE
    );
    println!(
        "| instrs | ops | chunks | allocator | compile, parallel | compile, 1 thread | per 1k instrs (1 thread) | compile, backtracking, parallel | interpreted | JIT | JIT ops/ns |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let vars = Expr::symbols("w", 8);
    let inputs: Vec<f64> = (0..8).map(|i| (i as f64 * 0.37).sin()).collect();
    for target in [1_000usize, 10_000, 100_000, 1_000_000] {
        let outputs = random_dag(&vars, target * 10 / 11);
        let tape = Tape::compile(&outputs, &vars).map_err(|e| e.to_string())?;
        let reps = if target >= 1_000_000 { 1 } else { 3 };
        let defaults = JitOptions::for_tape(&tape);
        let mut f = None;
        let par = median_secs(reps, || f = JitFunction::compile(&tape).ok());
        let f = f.ok_or("JIT compile failed")?;
        let serial_opts = JitOptions { parallel: false, ..defaults.clone() };
        let serial = median_secs(reps, || drop(black_box(JitFunction::compile_with(&tape, &serial_opts))));
        let backtracking = JitOptions { optimize: true, ..defaults.clone() };
        let bt = median_secs(reps, || drop(black_box(JitFunction::compile_with(&tape, &backtracking))));
        let (i, j) = both(&tape, &f, &inputs);
        let k = tape.instrs().len();
        println!(
            "| {k} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            tape.op_count(),
            f.n_chunks(),
            allocator(defaults.optimize),
            fmt_secs(par),
            fmt_secs(serial),
            fmt_secs(serial / k as f64 * 1000.0),
            fmt_secs(bt),
            fmt_secs(i * 1e-9),
            fmt_secs(j * 1e-9),
            tape.op_count() as f64 / j
        );
    }
    println!();
    Ok(())
}

/// The register allocator `JitOptions::optimize` selects.
fn allocator(optimize: bool) -> &'static str {
    if optimize { "backtracking" } else { "single-pass" }
}

fn variants_table() -> Result<(), String> {
    println!("## Compile options on one tape of about 1e5 instructions\n");
    println!("| chunk size | register allocator | chunks | compile (parallel) | JIT ns per call |");
    println!("|---|---|---|---|---|");
    let vars = Expr::symbols("w", 8);
    let inputs: Vec<f64> = (0..8).map(|i| (i as f64 * 0.37).sin()).collect();
    let tape = Tape::compile(&random_dag(&vars, 90_000), &vars).map_err(|e| e.to_string())?;
    for (chunk_size, optimize) in [(512, true), (1024, true), (4096, true), (16384, true), (4096, false)] {
        let opts = JitOptions { chunk_size, optimize, parallel: true };
        let mut f = None;
        let secs = median_secs(3, || f = JitFunction::compile_with(&tape, &opts).ok());
        let f = f.ok_or("JIT compile failed")?;
        let (_, j) = both(&tape, &f, &inputs);
        let opt = allocator(optimize);
        println!("| {chunk_size} | {opt} | {} | {} | {} |", f.n_chunks(), fmt_secs(secs), fmt_secs(j * 1e-9));
    }
    println!();
    Ok(())
}

/// Runs the benchmark and prints the tables.
///
/// # Errors
/// A message when a model fails to build, compile or evaluate.
pub fn run() -> Result<(), String> {
    println!("# bench-jit ({} threads in the rayon pool)\n", rayon_threads());
    let chains = [(5, models::pendulum_chain(5)?), (10, models::pendulum_chain(10)?)];
    let mut rhs_models = vec![pendulum(), spring_chain(10), models::steering_vehicle()?];
    rhs_models.extend(chains.iter().map(|(_, m)| m.clone()));
    rhs_models.push(magbear_plant());
    let jit = rhs::rhs_table(&rhs_models)?;
    let chain_refs: Vec<(usize, &poincare_model::OdeModel)> = chains.iter().map(|(n, m)| (*n, m)).collect();
    pinocchio::pinocchio_table(&chain_refs, &jit)?;
    compile_table()?;
    variants_table()?;
    sim::sim_table(&[
        (pendulum(), 100.0),
        (spring_chain(10), 100.0),
        (magbear_plant(), 1e-3),
        (models::steering_vehicle()?, 2.0),
        (chains[0].1.clone(), 10.0),
    ])
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}
