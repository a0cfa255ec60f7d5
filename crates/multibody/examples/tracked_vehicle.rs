//! Derives the 13-DOF tracked vehicle of `docs/benchmarks/tracked-vehicle.md` and reports the
//! derivation time and the size of the model (DAG nodes, printed bytes).
//!
//! `cargo run --release -p poincare-multibody --example tracked_vehicle`

use std::time::Instant;

use poincare_cas::Expr;
use poincare_multibody::{create_model_sim, models};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = Instant::now();
    let sys = models::tracked_vehicle()?;
    let eq = create_model_sim(&sys)?;
    let dt = t0.elapsed();
    let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
    all.extend(&eq.cp);
    all.extend(&eq.f);
    all.extend(&eq.q_forces);
    all.extend(eq.v.as_slice());
    let bytes: usize = all.iter().map(|e| e.to_string().len()).sum();
    println!(
        "tracked vehicle: {} coordinates: {:?}",
        eq.q.len(),
        eq.q.iter().map(|e| e.to_string()).collect::<Vec<_>>()
    );
    println!("derivation time: {:.3} s", dt.as_secs_f64());
    println!("model size (V, M, C p, F, Q): {} DAG nodes, {} printed bytes", Expr::dag_size_all(&all), bytes);
    println!("M[0][0] = {}", eq.m[(0, 0)]);
    println!("F[0] = {}", eq.f[0]);
    Ok(())
}
