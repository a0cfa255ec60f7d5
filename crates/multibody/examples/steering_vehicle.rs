//! The paper's steering vehicle: prints V, M, C p, F and Q, then the simplified matrices for
//! m2 = 0 and s = 0 that the paper prints.
//!
//! `cargo run --release -p poincare-multibody --example steering_vehicle`

use poincare_cas::{Expr, subs_all};
use poincare_multibody::{Emit, EquationsReport, create_model_sim, models, simplify};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = models::steering_vehicle()?;
    let eq = create_model_sim(&sys)?;
    println!("{}", EquationsReport::new(&eq, &[]).render(Emit::Text));
    let pairs = [(Expr::symbol("m2"), Expr::zero()), (Expr::symbol("s"), Expr::zero())];
    let small = |v: &[Expr]| -> Vec<String> {
        subs_all(v, &pairs).into_iter().map(|e| simplify(e).to_string()).collect()
    };
    println!("\nwith m2 = 0, s = 0:");
    for i in 0..eq.v.rows() {
        let row: Vec<Expr> = (0..eq.v.cols()).map(|j| eq.v[(i, j)]).collect();
        println!("V[{i}] = [{}]", small(&row).join(", "));
    }
    for i in 0..eq.m.rows() {
        let row: Vec<Expr> = (0..eq.m.cols()).map(|j| eq.m[(i, j)]).collect();
        println!("M[{i}] = [{}]", small(&row).join(", "));
    }
    println!("C p = [{}]", small(&eq.cp).join(", "));
    println!("F = [{}]", small(&eq.f).join(", "));
    println!("Q = [{}]", small(&eq.q_forces).join(", "));
    Ok(())
}
