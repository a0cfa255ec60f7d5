//! The controlled Van der Pol oscillator of the paper: relative degree 2 and the linearizing law
//! `u = v − L_f² h`, checked at a few states.
//!
//! `cargo run --release -p poincare-nlcontrol --example vanderpol`

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::models::vanderpol;
use poincare_nlcontrol::{Generic, NlError, io_linearize};
use rustc_hash::FxHashMap;

fn main() -> Result<(), NlError> {
    let sys = vanderpol::system()?;
    println!("{}", sys.show());
    let zt = Generic::default();
    let rd = sys.vector_relative_degree(&zt);
    println!("relative degree: {:?} (zero test {})", rd.degrees, rd.zero_test);
    let io = io_linearize(&sys, &zt)?;
    let law = io.law.clone().unwrap_or_default();
    println!("linearizing law: u = {}", law.first().map_or(String::new(), Expr::to_string));
    // Closed loop at a few states: x2' under the law equals v.
    let [x1, x2, omega, xi, mu] = ["x1", "x2", "omega", "xi", "mu"].map(Expr::symbol);
    for (a, b) in [(0.5, -1.0), (-2.0, 0.3), (1.5, 1.5)] {
        let vals: FxHashMap<Expr, f64> =
            [(x1, a), (x2, b), (omega, 2.0), (xi, 0.3), (mu, 1.0), (io.v[0], 0.7)].into_iter().collect();
        let u = eval_all(&law, &vals)?[0];
        let x2dot = 2.0 * 2.0 * 0.3 * (1.0 - a * a) * b - 4.0 * a + u;
        println!("x = ({a}, {b}): u = {u:.6}, y'' = {x2dot:.6} (v = 0.7)");
    }
    Ok(())
}
