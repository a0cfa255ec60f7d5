//! Criterion benches of the CAS workloads W1–W4 on the magnetic bearing (the same code as
//! `cargo xtask bench-cas`, which adds the SymPy and SymEngine comparison).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use poincare_cas::TapeEvaluator;

#[allow(dead_code)]
#[path = "../../../xtask/src/magbear.rs"]
mod magbear;

#[allow(dead_code)]
#[path = "../../../xtask/src/cas_workloads.rs"]
mod cas_workloads;

fn workloads(c: &mut Criterion) {
    let m = magbear::model();
    c.bench_function("W1 jacobian 18x18", |b| b.iter(|| cas_workloads::jacobian(black_box(&m))));
    c.bench_function("W2 lie derivatives", |b| b.iter(|| cas_workloads::lie_workload(black_box(&m))));
    let (base, power, x) = cas_workloads::expand_input();
    let mut slow = c.benchmark_group("slow");
    slow.sample_size(10);
    slow.bench_function("W3 expand ^15 and d/dx", |b| {
        b.iter(|| cas_workloads::expand_workload(black_box(base), power, x))
    });
    slow.finish();

    let w2 = cas_workloads::lie_workload(&m);
    let tape = match cas_workloads::lie_tape(&m, &w2) {
        Ok(t) => t,
        Err(e) => panic!("W2 results do not compile: {e}"),
    };
    let mut inputs = magbear::equilibrium();
    inputs.extend(magbear::nominal_values());
    let mut ev = TapeEvaluator::new(tape);
    let mut out = vec![0.0; w2.len()];
    c.bench_function("W4 eval W2 tape", |b| b.iter(|| ev.eval(black_box(&inputs), black_box(&mut out))));
}

criterion_group!(benches, workloads);
criterion_main!(benches);
