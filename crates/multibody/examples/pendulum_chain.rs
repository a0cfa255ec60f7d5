//! Derives n-link spatial pendulum chains and reports derivation time and model size, the
//! scaling workload. `cargo run --release -p poincare-multibody --example pendulum_chain -- 12`
//! (default: 2, 4, 8). Printed bytes are counted over the DAG (`printed_len_all`), since the
//! tree form of long chains is far too large to print.

use std::time::Instant;

use poincare_cas::Expr;
use poincare_multibody::{create_model_sim, models, printed_len_all};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sizes: Vec<usize> = match std::env::args().nth(1) {
        Some(n) => vec![n.parse()?],
        None => vec![2, 4, 8],
    };
    println!("{:>6} {:>12} {:>12} {:>14}", "links", "seconds", "DAG nodes", "printed bytes");
    for n in sizes {
        let t0 = Instant::now();
        let eq = create_model_sim(&models::pendulum_chain(n)?)?;
        let dt = t0.elapsed().as_secs_f64();
        let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
        all.extend(&eq.cp);
        all.extend(&eq.f);
        let bytes = printed_len_all(&all);
        println!("{n:>6} {dt:>12.3} {:>12} {bytes:>14}", Expr::dag_size_all(&all));
    }
    Ok(())
}
