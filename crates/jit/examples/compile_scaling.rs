//! JIT compile time against tape size:
//! `cargo run --release -p poincare-jit --example compile_scaling [-- OPTIONS]`.
//!
//! Builds random expression DAGs of about 1e3, 1e4, 1e5 and 1e6 tape instructions (the
//! workload of `cargo xtask bench-jit`) and prints, per size, the chunk count, the compile
//! time on the rayon pool and on one thread (median of 3 runs up to 1e5 instructions, one run
//! above), the one-thread time per 1000 instructions, and the nanoseconds per call of the
//! compiled function and of the tape interpreter (best of 5 batches). Every compiled function
//! is first checked against the interpreter bit for bit.
//!
//! Options: `--sizes 1000,10000` (instruction counts), `--chunk N` (instructions per chunk),
//! `--optimize true|false` (default: `JitOptions::for_tape` of each tape), `--serial false`
//! (skip the one-thread compile).

use std::hint::black_box;
use std::time::Instant;

use poincare_cas::{Expr, Tape};
use poincare_jit::{JitFunction, JitOptions};

/// A random expression DAG of about `n` nodes over `inputs` (a fixed linear congruential
/// sequence, so every run measures the same tape; the node mix of `cargo xtask bench-jit`).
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

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 { xs[n / 2] } else { (xs[n / 2 - 1] + xs[n / 2]) / 2.0 }
}

fn median_secs(reps: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..reps.max(1))
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// Nanoseconds per call of `f`: the best of 5 batches of about 0.1 s (the least disturbed by
/// other work on the machine).
fn ns_per_call(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut calib = 0u64;
    while start.elapsed().as_secs_f64() < 0.02 {
        f();
        calib += 1;
    }
    let per = start.elapsed().as_secs_f64() / calib as f64;
    let n = ((0.1 / per) as u64).max(1);
    (0..5)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64 * 1e9
        })
        .fold(f64::INFINITY, f64::min)
}

struct Args {
    sizes: Vec<usize>,
    chunk_size: Option<usize>,
    optimize: Option<bool>,
    serial: bool,
}

fn parse_args() -> Result<Args, String> {
    let sizes = vec![1_000, 10_000, 100_000, 1_000_000];
    let mut args = Args { sizes, chunk_size: None, optimize: None, serial: true };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let bad = |e: &dyn std::fmt::Display| format!("{flag} {value}: {e}");
        match flag.as_str() {
            "--sizes" => {
                args.sizes =
                    value.split(',').map(|s| s.parse().map_err(|e| bad(&e))).collect::<Result<_, _>>()?
            }
            "--chunk" => args.chunk_size = Some(value.parse().map_err(|e| bad(&e))?),
            "--optimize" => args.optimize = Some(value.parse().map_err(|e| bad(&e))?),
            "--serial" => args.serial = value.parse().map_err(|e| bad(&e))?,
            _ => return Err(format!("unknown option {flag}")),
        }
    }
    Ok(args)
}

/// A tape of about `target` instructions (the node count scaled from trial tapes).
fn tape_of_size(vars: &[Expr], target: usize) -> Result<Tape, String> {
    let build = |nodes: usize| Tape::compile(&random_dag(vars, nodes), vars).map_err(|e| e.to_string());
    let mut nodes = target.min(2_000);
    let mut tape = build(nodes)?;
    for _ in 0..2 {
        let per_node = tape.instrs().len() as f64 / nodes as f64;
        nodes = ((target as f64 / per_node).round() as usize).max(1);
        tape = build(nodes)?;
    }
    Ok(tape)
}

/// Checks `f` against the interpreter bit for bit, then times both.
fn ns_per_call_checked(tape: &Tape, f: &JitFunction, inputs: &[f64]) -> Result<(f64, f64), String> {
    let mut scratch = vec![0.0; tape.scratch_len()];
    let mut expected = vec![0.0; tape.n_outputs()];
    tape.eval(inputs, &mut scratch, &mut expected).map_err(|e| e.to_string())?;
    let mut jscratch = vec![0.0; f.scratch_len()];
    let mut out = vec![0.0; tape.n_outputs()];
    f.call(inputs, &mut out, &mut jscratch).map_err(|e| e.to_string())?;
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    if let Some(k) = (0..out.len()).find(|&k| !same(out[k], expected[k])) {
        return Err(format!("output {k}: interpreter {:e}, JIT {:e}", expected[k], out[k]));
    }
    let jit = ns_per_call(|| {
        f.call(black_box(inputs), &mut out, &mut jscratch).expect("lengths");
        black_box(&out);
    });
    let interp = ns_per_call(|| {
        tape.eval(black_box(inputs), &mut scratch, &mut out).expect("lengths");
        black_box(&out);
    });
    Ok((jit, interp))
}

fn main() -> Result<(), String> {
    let args = parse_args()?;
    let threads = rayon::current_num_threads();
    println!("# JIT compile time against tape size ({threads} threads in the rayon pool)\n");
    println!(
        "| instrs | chunks | optimize | compile, parallel | compile, 1 thread | per 1k instrs (1 thread) | JIT ns/call | interpreter ns/call |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let vars = Expr::symbols("w", 8);
    let inputs: Vec<f64> = (0..8).map(|i| (i as f64 * 0.37).sin()).collect();
    for &target in &args.sizes {
        let tape = tape_of_size(&vars, target)?;
        let mut options = JitOptions::for_tape(&tape);
        options.chunk_size = args.chunk_size.unwrap_or(options.chunk_size);
        options.optimize = args.optimize.unwrap_or(options.optimize);
        let reps = if target > 100_000 { 1 } else { 3 };
        let mut compiled = None;
        let par = median_secs(reps, || compiled = Some(JitFunction::compile_with(&tape, &options)));
        let f = compiled.ok_or("no compile run")?.map_err(|e| e.to_string())?;
        let serial = args.serial.then(|| {
            let serial_opts = JitOptions { parallel: false, ..options.clone() };
            median_secs(reps, || drop(black_box(JitFunction::compile_with(&tape, &serial_opts))))
        });
        let (jit, interp) = ns_per_call_checked(&tape, &f, &inputs)?;
        let k = tape.instrs().len();
        let (serial, per_1k) = match serial {
            Some(t) => (format!("{t:.3} s"), format!("{:.2} ms", t / k as f64 * 1e6)),
            None => ("-".into(), "-".into()),
        };
        println!(
            "| {k} | {} | {} | {par:.3} s | {serial} | {per_1k} | {jit:.0} | {interp:.0} |",
            f.n_chunks(),
            options.optimize,
        );
    }
    Ok(())
}
