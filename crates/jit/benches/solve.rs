//! One second of simulated time by DOPRI5 through the JIT:
//! `cargo bench -p poincare-jit --bench solve`.
//!
//! The pendulum and a 10-mass spring chain with a sine nonlinearity (20 states), compiled
//! once outside the timed loop; each iteration integrates `[0, 1]` at `rtol = 1e-8`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use poincare_cas::Expr;
use poincare_jit::CompiledModel;
use poincare_model::{Method, OdeModel, SolverOptions, simulate};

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
        .unwrap()
}

/// `n` masses joined by springs with a sine nonlinearity and damping, ends fixed.
fn spring_chain(n: usize) -> OdeModel {
    let q = Expr::symbols("q", n);
    let v = Expr::symbols("v", n);
    let (k, c) = (Expr::symbol("k"), Expr::symbol("c"));
    let mut b = OdeModel::builder(Expr::symbol("t")).name("chain");
    for i in 0..n {
        b = b.state(q[i], v[i]).initial(q[i], (i as f64 * 0.7).sin() * 0.3);
    }
    for i in 0..n {
        let left = if i == 0 { q[i] } else { q[i] - q[i - 1] };
        let right = if i + 1 == n { -q[i] } else { q[i + 1] - q[i] };
        b = b.state(v[i], k * (right.sin() - left.sin()) - c * v[i]).initial(v[i], 0.0);
    }
    b.parameter(k, Some(4.0)).parameter(c, Some(0.1)).build().unwrap()
}

fn solve(c: &mut Criterion) {
    let mut g = c.benchmark_group("dopri5_1s");
    let opts = SolverOptions { rtol: 1e-8, atol: 1e-10, ..SolverOptions::default() };
    for model in [pendulum(), spring_chain(10)] {
        let compiled = CompiledModel::new(&model, false).unwrap();
        let x0 = model.initial_state(&[]).unwrap();
        let p = model.parameter_values(&[]).unwrap();
        let mut sys = compiled.bind(&[], &p).unwrap();
        g.bench_function(model.name(), |b| {
            b.iter(|| black_box(simulate(&mut sys, Method::Dopri5, 0.0, &x0, 1.0, &opts, None).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);
