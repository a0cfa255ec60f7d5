//! The conical magnetic bearing of the benchmark: vector relative degree (3, 3, 3, 3, 3) and the
//! 5×8 decoupling matrix, of rank 5 at the equilibrium; the linearizing law keeps `D` and `c`
//! symbolic with the pseudoinverse evaluated numerically at run time.
//!
//! `cargo run --release -p poincare-nlcontrol --example magbear`

use std::time::Instant;

use poincare_cas::Expr;
use poincare_nlcontrol::models::magbear;
use poincare_nlcontrol::{Generic, NlError, io_linearize, numeric_rank};

fn main() -> Result<(), NlError> {
    let t0 = Instant::now();
    let sys = magbear::system()?;
    let zt = Generic::default();
    let io = io_linearize(&sys, &zt)?;
    let elapsed = t0.elapsed();
    println!("vector relative degree: {:?}", io.r);
    println!("decoupling matrix: {}x{}, inverse: {:?}", io.D.rows(), io.D.cols(), io.inverse);
    let d_eq = io.D.eval_nalgebra(&magbear::equilibrium(1.0e4))?;
    println!("rank at the equilibrium: {}", numeric_rank(&d_eq, 1e-9));
    println!("D at the equilibrium:\n{d_eq:.4e}");
    let mut exprs: Vec<Expr> = io.D.as_slice().to_vec();
    exprs.extend(&io.c);
    let printed: usize = exprs.iter().map(|e| e.to_string().len()).sum();
    println!(
        "D and c: {} DAG nodes, {} bytes printed; derived in {:.1} ms",
        Expr::dag_size_all(&exprs),
        printed,
        elapsed.as_secs_f64() * 1e3
    );
    Ok(())
}
