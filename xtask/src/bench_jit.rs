//! `cargo xtask bench-jit`: the tape interpreter against the Cranelift JIT.
//!
//! Three tables: nanoseconds per right-hand-side call (pendulum, a 10-mass chain, the
//! magnetic-bearing plant), JIT compile time against tape size (1e3 … 1e6 instructions, which
//! should grow linearly), and a whole simulation through the JIT against the generated C
//! (`poincare-codegen-c`, compiled with `cc -O2`; its time includes the C compile).

use std::hint::black_box;
use std::time::Instant;

use poincare_cas::{Expr, Tape};
use poincare_jit::{
    CompiledModel, JitFunction, JitOptions, Method, OdeModel, OutputTimes, SolverOptions, simulate,
};
use poincare_nlcontrol::models::magbear;

use crate::timing::{fmt_secs, median, median_secs};

fn pendulum() -> OdeModel {
    let (t, th, w) = (Expr::symbol("t"), Expr::symbol("theta"), Expr::symbol("omega"));
    let (g, l) = (Expr::symbol("g"), Expr::symbol("L"));
    OdeModel::builder(t)
        .name("pendulum")
        .state(th, w)
        .state(w, -(g / l) * th.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .initial(th, 1.0)
        .initial(w, 0.0)
        .build()
        .expect("pendulum model")
}

/// `n` masses joined by springs with a sine nonlinearity and damping, ends fixed.
fn chain(n: usize) -> OdeModel {
    let t = Expr::symbol("t");
    let q = Expr::symbols("q", n);
    let v = Expr::symbols("v", n);
    let (k, c) = (Expr::symbol("k"), Expr::symbol("c"));
    let mut b = OdeModel::builder(t).name("chain");
    for i in 0..n {
        b = b.state(q[i], v[i]).initial(q[i], (i as f64 * 0.7).sin() * 0.3);
    }
    for i in 0..n {
        let left = if i == 0 { q[i] } else { q[i] - q[i - 1] };
        let right = if i + 1 == n { -q[i] } else { q[i + 1] - q[i] };
        b = b.state(v[i], k * (right.sin() - left.sin()) - c * v[i]).initial(v[i], 0.0);
    }
    b.parameter(k, Some(4.0)).parameter(c, Some(0.1)).build().expect("chain model")
}

fn magbear_plant() -> OdeModel {
    let t = Expr::symbol("t");
    let x = magbear::states();
    let rhs = magbear::rhs(&magbear::Params::default());
    let mut b = OdeModel::builder(t).name("magbear").states(&x, &rhs);
    for u in magbear::inputs() {
        b = b.input(u);
    }
    for (i, s) in x.iter().enumerate() {
        let v = if i >= 10 {
            magbear::FLUX_EQ[i - 10]
        } else if i < 5 {
            1e-5 * (i as f64 + 1.0)
        } else {
            0.0
        };
        b = b.initial(*s, v);
    }
    b.parameter(Expr::symbol("p"), Some(1.0e4)).build().expect("magbear model")
}

/// Median over 5 batches of the time per call, each batch about 0.1 s.
fn ns_per_call(mut f: impl FnMut()) -> f64 {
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

fn model_inputs(m: &OdeModel) -> Result<Vec<f64>, String> {
    let mut v = vec![0.0];
    v.extend(m.initial_state(&[]).map_err(|e| e.to_string())?);
    v.extend(vec![0.0; m.n_inputs()]);
    v.extend(m.parameter_values(&[]).map_err(|e| e.to_string())?);
    Ok(v)
}

fn rhs_table() -> Result<(), String> {
    println!("## RHS evaluation (ns per call, median of 5 batches)\n");
    println!("| model | states | tape instrs | ops | interpreted | JIT | speedup | JIT compile |");
    println!("|---|---|---|---|---|---|---|---|");
    for m in [pendulum(), chain(10), magbear_plant()] {
        let tape = Tape::compile(m.rhs(), &m.input_layout()).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let f = JitFunction::compile(&tape).map_err(|e| e.to_string())?;
        let compile = t.elapsed().as_secs_f64();
        let (i, j) = both(&tape, &f, &model_inputs(&m)?);
        println!(
            "| {} | {} | {} | {} | {i:.1} | {j:.1} | {:.1}x | {} |",
            m.name(),
            m.n_states(),
            tape.instrs().len(),
            tape.op_count(),
            i / j,
            fmt_secs(compile)
        );
    }
    println!();
    Ok(())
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
    println!("## JIT compile time against tape size (chunks of 4096 instructions)\n");
    println!(
        "| instrs | ops | chunks | compile, parallel | compile, 1 thread | per 1k instrs | interpreted | JIT | JIT ops/ns |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let vars = Expr::symbols("w", 8);
    let inputs: Vec<f64> = (0..8).map(|i| (i as f64 * 0.37).sin()).collect();
    for target in [1_000usize, 10_000, 100_000, 1_000_000] {
        let outputs = random_dag(&vars, target * 10 / 11);
        let tape = Tape::compile(&outputs, &vars).map_err(|e| e.to_string())?;
        let reps = if target >= 1_000_000 { 1 } else { 3 };
        let mut f = None;
        let par = median_secs(reps, || f = JitFunction::compile(&tape).ok());
        let f = f.ok_or("JIT compile failed")?;
        let serial_opts = JitOptions { parallel: false, ..JitOptions::default() };
        let serial = median_secs(reps, || drop(black_box(JitFunction::compile_with(&tape, &serial_opts))));
        let (i, j) = both(&tape, &f, &inputs);
        let k = tape.instrs().len();
        println!(
            "| {k} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            tape.op_count(),
            f.n_chunks(),
            fmt_secs(par),
            fmt_secs(serial),
            fmt_secs(serial / k as f64 * 1000.0),
            fmt_secs(i * 1e-9),
            fmt_secs(j * 1e-9),
            tape.op_count() as f64 / j
        );
    }
    println!();
    Ok(())
}

fn c_table() -> Result<(), String> {
    println!("## Whole simulation: JIT (compile + DOPRI5) against generated C (cc -O2 + its solver)\n");
    println!(
        "| model | tf | rtol | JIT compile | JIT run | JIT steps | C build + run | final state max diff |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (m, tf) in [(pendulum(), 100.0), (chain(10), 100.0), (magbear_plant(), 1e-3)] {
        let x0 = m.initial_state(&[]).map_err(|e| e.to_string())?;
        let p = m.parameter_values(&[]).map_err(|e| e.to_string())?;
        let rtol = 1e-7;
        let t = Instant::now();
        let compiled = CompiledModel::new(&m, false).map_err(|e| e.to_string())?;
        let compile = t.elapsed().as_secs_f64();
        let u = vec![0.0; m.n_inputs()];
        let opts = SolverOptions {
            rtol,
            atol: 1e-7,
            output: OutputTimes::linspace(0.0, tf, 100),
            ..SolverOptions::default()
        };
        let mut sys = compiled.bind(&u, &p).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let result = simulate(&mut sys, Method::Dopri5, 0.0, &x0, tf, &opts, None);
        let run = t.elapsed().as_secs_f64();
        let tr = match result {
            Ok(tr) => tr,
            Err(e) => {
                println!(
                    "| {} | {tf} | {rtol:e} | {} | failed: {e} | - | - | - |",
                    m.name(),
                    fmt_secs(compile)
                );
                continue;
            }
        };
        let copts =
            poincare_codegen_c::CodegenOptions::new().rtol(rtol).atol(1e-7).n_output(100).inputs(u.clone());
        let t = Instant::now();
        let c = poincare_codegen_c::simulate_c(&m, &x0, &p, tf, &copts);
        let c_time = t.elapsed().as_secs_f64();
        let (c_cell, diff) = match c {
            Ok(ct) => {
                let last_c = ct.x.last().cloned().unwrap_or_default();
                let last_j = tr.last().map(|l| l.1.to_vec()).unwrap_or_default();
                let d = last_c.iter().zip(&last_j).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                (fmt_secs(c_time), format!("{d:.1e}"))
            }
            Err(e) => (format!("C unavailable: {e}"), "-".into()),
        };
        println!(
            "| {} | {tf} | {rtol:e} | {} | {} | {} | {c_cell} | {diff} |",
            m.name(),
            fmt_secs(compile),
            fmt_secs(run),
            tr.stats.steps
        );
    }
    println!();
    Ok(())
}

fn variants_table() -> Result<(), String> {
    println!("## Compile options on one tape of about 1e5 instructions\n");
    println!("| chunk size | optimizer | chunks | compile (parallel) | JIT ns per call |");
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
        let opt = if optimize { "speed" } else { "none" };
        println!("| {chunk_size} | {opt} | {} | {} | {} |", f.n_chunks(), fmt_secs(secs), fmt_secs(j * 1e-9));
    }
    println!();
    Ok(())
}

/// Runs the benchmark and prints the tables.
pub fn run() -> Result<(), String> {
    println!("# bench-jit ({} threads in the rayon pool)\n", rayon_threads());
    rhs_table()?;
    compile_table()?;
    variants_table()?;
    c_table()
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}
