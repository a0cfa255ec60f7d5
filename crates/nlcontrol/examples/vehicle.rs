//! The steering vehicle of the paper: vector relative degree (1, 1), three-dimensional local zero
//! dynamics around the straight path at speed `Vd`, their linearization, and for `a = b` the
//! eigenvalues `−2κ/(m1 Vd)` and `±√(aκ/Izz)`.
//!
//! `cargo run --release -p poincare-nlcontrol --example vehicle`

use poincare_cas::Expr;
use poincare_nlcontrol::models::vehicle;
use poincare_nlcontrol::{DesignOptions, Generic, NlError, eigenvalues, local_zero_dynamics};

fn main() -> Result<(), NlError> {
    let sys = vehicle::system(true)?;
    let zt = Generic::default();
    println!("vector relative degree: {:?}", sys.vector_relative_degree(&zt).degrees);
    let s = Expr::symbol;
    let opts = DesignOptions {
        order: Some(3),
        point: vec![(s("vx"), s("Vd"))],
        eta: vec![s("delta"), s("wdel"), s("vy")],
        ..Default::default()
    };
    let lz = local_zero_dynamics(&sys, &opts, &zt)?;
    println!("zero dynamics to order {} in w = (delta, wdel, vy - 0):", lz.order);
    for (w, d) in lz.w.iter().zip(&lz.w_dot) {
        println!("  {w}' = {d}");
    }
    println!("linearization:\n{}", lz.linear);
    let (a, k, m1, izz, vd) = (1.3, 4.0e4, 1200.0, 0.8, 20.0);
    let vals = [
        (s("a"), a),
        (s("b"), a),
        (s("m1"), m1),
        (s("Izz"), izz),
        (s("Jzz"), 1500.0),
        (s("kappa"), k),
        (s("Vd"), vd),
    ];
    let lin = lz.linear.eval_nalgebra(&vals)?;
    println!("eigenvalues for a = b = {a}: {:?}", eigenvalues(&lin));
    println!("expected: {}, ±{}", -2.0 * k / (m1 * vd), (a * k / izz).sqrt());
    Ok(())
}
