//! The right-hand-side table: nanoseconds per call of each model's RHS (with its mass-matrix
//! solve) by the tape interpreter, the JIT and the generated C (`cc -O2`), the JIT/C ratio
//! against the 1.5x target, and operations per nanosecond.

use std::hint::black_box;
use std::time::Instant;

use poincare_cas::Tape;
use poincare_jit::{CompiledModel, JitFunction};
use poincare_model::{Lu, OdeModel, OdeSystem};

use super::models::model_inputs;
use super::ns_per_call;
use crate::c_timing::{c_rhs_per_call, max_rel_diff, perturbation};
use crate::timing::fmt_secs;

/// JIT/C per call the JIT should stay within.
const TARGET_RATIO: f64 = 1.5;

/// Measured JIT time per RHS call of one model.
pub struct JitRhs {
    /// The model's name.
    pub name: String,
    /// Nanoseconds per call of the compiled model's RHS, the mass solve included.
    pub ns: f64,
}

/// The RHS as one tape of the right-hand sides and the mass entries, evaluated by `eval`,
/// then the LU solve of the block (as the generated C does it).
fn one_tape_ns(
    m: &OdeModel,
    n_outputs: usize,
    args: &[f64],
    mut eval: impl FnMut(&[f64], &mut [f64]) -> bool,
) -> Result<f64, String> {
    let n = m.n_states();
    let mut args = args.to_vec();
    let x0 = args[1];
    let mut out = vec![0.0; n_outputs];
    let mut dx = vec![0.0; n];
    let mut block = m.mass().map(|b| (b.range(), Lu::new(b.size())));
    let mut ok = true;
    let mut i = 0u64;
    let ns = ns_per_call(|| {
        i += 1;
        args[1] = x0 + perturbation(i);
        ok &= eval(black_box(&args), &mut out);
        dx.copy_from_slice(&out[..n]);
        if let Some((range, lu)) = &mut block {
            ok &= lu.factor(&out[n..], "mass matrix", 0.0).is_ok();
            lu.solve(&mut dx[range.clone()]);
        }
        black_box(&dx);
    });
    if ok { Ok(ns) } else { Err(format!("{}: RHS evaluation failed", m.name())) }
}

/// Prints the table and returns the JIT figures (for the Pinocchio comparison).
///
/// # Errors
/// A message when a model fails to compile or to evaluate.
pub fn rhs_table(models: &[OdeModel]) -> Result<Vec<JitRhs>, String> {
    println!("## RHS evaluation (ns per call, median of 5 batches; the mass-matrix LU solve included)\n");
    println!(
        "| model | states | M | tape instrs | ops | interpreted | JIT | JIT, one tape | C -O2 | JIT/C | ≤ {TARGET_RATIO}x | JIT ops/ns | JIT compile | C vs JIT |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut measured = Vec::new();
    for m in models {
        let n = m.n_states();
        let mut outs = m.rhs().to_vec();
        if let Some(b) = m.mass() {
            outs.extend_from_slice(b.matrix().as_slice());
        }
        let tape = Tape::compile(&outs, &m.input_layout()).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let compiled = CompiledModel::new(m, false).map_err(|e| e.to_string())?;
        let compile = t.elapsed().as_secs_f64();
        let args = model_inputs(m)?;
        let (u, p) = (&args[1 + n..1 + n + m.n_inputs()], &args[1 + n + m.n_inputs()..]);
        let mut sys = compiled.bind(u, p).map_err(|e| e.to_string())?;
        let mut x = args[1..1 + n].to_vec();
        let mut dx_jit = vec![0.0; n];
        sys.rhs(0.0, &x, &mut dx_jit).map_err(|e| e.to_string())?;
        let mut scratch = vec![0.0; tape.scratch_len()];
        let interp =
            one_tape_ns(m, tape.n_outputs(), &args, |a, out| tape.eval(a, &mut scratch, out).is_ok())?;
        let one = JitFunction::compile(&tape).map_err(|e| e.to_string())?;
        let mut jscratch = vec![0.0; one.scratch_len()];
        let jit_one =
            one_tape_ns(m, tape.n_outputs(), &args, |a, out| one.call(a, out, &mut jscratch).is_ok())?;
        let mut dx = vec![0.0; n];
        let (x0, mut i, mut ok) = (x[0], 0u64, true);
        let jit = ns_per_call(|| {
            i += 1;
            x[0] = x0 + perturbation(i);
            ok &= sys.rhs(0.0, black_box(&x), &mut dx).is_ok();
            black_box(&dx);
        });
        if !ok {
            return Err(format!("{}: JIT RHS failed", m.name()));
        }
        let (c_cell, ratio_cell, verdict, diff_cell) = match c_rhs_per_call(m, &args, 0) {
            Ok(c) => {
                let r = jit / c.ns_per_call;
                let verdict = if r <= TARGET_RATIO { "yes" } else { "no" };
                let diff = max_rel_diff(&c.dx, &dx_jit);
                (format!("{:.1}", c.ns_per_call), format!("{r:.2}"), verdict, format!("{diff:.1e}"))
            }
            Err(e) => (format!("C unavailable: {e}"), "-".into(), "-", "-".into()),
        };
        println!(
            "| {} | {n} | {} | {} | {} | {interp:.1} | {jit:.1} | {jit_one:.1} | {c_cell} | {ratio_cell} | {verdict} | {:.2} | {} | {diff_cell} |",
            m.name(),
            m.mass().map_or("-".to_string(), |b| format!("{0}×{0}", b.size())),
            tape.instrs().len(),
            tape.op_count(),
            tape.op_count() as f64 / jit,
            fmt_secs(compile),
        );
        measured.push(JitRhs { name: m.name().to_string(), ns: jit });
    }
    println!(
        "\nJIT: the compiled model's RHS as the solvers call it (`ModelSystem::rhs`: the right-hand sides and the \
         mass matrix as two functions, then the LU solve). Interpreted, JIT one tape and C: one tape of the \
         right-hand sides and the mass entries, then the LU solve (C: its in-file LU). JIT/C and ops/ns use the \
         JIT column. C vs JIT: largest difference of the derivatives at the unperturbed point, relative to the \
         largest derivative.\n"
    );
    Ok(measured)
}
