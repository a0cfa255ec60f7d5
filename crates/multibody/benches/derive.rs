//! Derivation time of the worked examples: `cargo bench -p poincare-multibody --bench derive`.
//!
//! The expression store interns nodes for the life of the process, so iterations after the
//! first find their nodes already built: this measures the warm derivation. The examples
//! (`--example tracked_vehicle`, `--example pendulum_chain`) report the cold, first-time figure.

use criterion::{Criterion, criterion_group, criterion_main};
use poincare_multibody::{create_model_sim, models};

fn derive(c: &mut Criterion) {
    let mut g = c.benchmark_group("create_model_sim");
    g.sample_size(10);
    let vehicle = models::steering_vehicle().unwrap();
    g.bench_function("steering_vehicle", |b| b.iter(|| create_model_sim(&vehicle).unwrap()));
    let tracked = models::tracked_vehicle().unwrap();
    g.bench_function("tracked_vehicle_13dof", |b| b.iter(|| create_model_sim(&tracked).unwrap()));
    for n in [4, 8] {
        let chain = models::pendulum_chain(n).unwrap();
        g.bench_function(format!("pendulum_chain_{n}"), |b| b.iter(|| create_model_sim(&chain).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, derive);
criterion_main!(benches);
