//! Right-hand-side evaluation, tape interpreter against the JIT:
//! `cargo bench -p poincare-jit --bench rhs`.
//!
//! The pendulum (a handful of operations, so call overhead dominates) and the open-loop
//! magnetic-bearing plant of `docs/benchmarks/magbear.md` (18 states, 8 inputs) at its
//! equilibrium; `cargo xtask bench-jit` has the full table with the generated C.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use poincare_cas::{Expr, Tape};
use poincare_jit::JitFunction;

#[path = "../../../xtask/src/magbear.rs"]
#[allow(dead_code)]
mod magbear;

/// The pendulum's right-hand side, its inputs `[t, θ, ω, g, L]` and their values.
fn pendulum() -> (Vec<Expr>, Vec<Expr>, Vec<f64>) {
    let (t, th, w) = (Expr::symbol("t"), Expr::symbol("theta"), Expr::symbol("omega"));
    let (g, l) = (Expr::symbol("g"), Expr::symbol("L"));
    (vec![w, -(g / l) * th.sin()], vec![t, th, w, g, l], vec![0.0, 1.0, 0.0, 9.81, 1.0])
}

/// The bearing plant's right-hand side, its inputs `[t, x, u, θ]` and their values.
fn bearing() -> (Vec<Expr>, Vec<Expr>, Vec<f64>) {
    let m = magbear::model();
    let mut layout = vec![Expr::symbol("t")];
    layout.extend(&m.states);
    layout.extend(&m.inputs);
    layout.extend(&m.params);
    let mut values = vec![0.0];
    values.extend(magbear::equilibrium());
    values.extend(vec![0.0; m.inputs.len()]);
    values.extend(magbear::nominal_values());
    (m.rhs, layout, values)
}

fn rhs(c: &mut Criterion) {
    for (name, (outputs, layout, values)) in [("pendulum", pendulum()), ("magbear", bearing())] {
        let tape = Tape::compile(&outputs, &layout).unwrap();
        let jit = JitFunction::compile(&tape).unwrap();
        let mut g = c.benchmark_group(format!("rhs/{name}"));
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = vec![0.0; tape.n_outputs()];
        g.bench_function("interpreted", |b| {
            b.iter(|| {
                tape.eval(black_box(&values), &mut scratch, &mut out).unwrap();
                black_box(&out);
            })
        });
        let mut jscratch = vec![0.0; jit.scratch_len()];
        g.bench_function("jit", |b| {
            b.iter(|| {
                jit.call(black_box(&values), &mut out, &mut jscratch).unwrap();
                black_box(&out);
            })
        });
        g.finish();
    }
}

criterion_group!(benches, rhs);
criterion_main!(benches);
