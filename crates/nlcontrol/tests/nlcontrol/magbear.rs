//! The conical magnetic bearing of the benchmark: vector relative degree (3, 3, 3, 3, 3) and a
//! 5×8 decoupling matrix of rank 5 at the equilibrium.

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::models::magbear;
use poincare_nlcontrol::{Generic, PseudoInverse, io_linearize, numeric_rank};
use rustc_hash::FxHashMap;

#[test]
fn equilibrium_is_an_equilibrium() {
    let sys = magbear::system().unwrap();
    let mut point = magbear::equilibrium(1.0e4).into_iter().collect::<FxHashMap<Expr, f64>>();
    for &u in sys.u() {
        point.insert(u, 0.0);
    }
    let r = eval_all(&sys.rhs(), &point).unwrap();
    assert!(r.iter().all(|v| v.abs() < 2e-9), "{r:?}");
}

#[test]
fn vector_relative_degree_and_decoupling_rank() {
    let sys = magbear::system().unwrap();
    let g = Generic::default();
    let dec = sys.decoupling(&g).unwrap();
    assert_eq!(dec.r, vec![3; 5]);
    assert_eq!(dec.D.shape(), (5, 8));
    assert_eq!(dec.rank, 5);
    let d_eq = dec.D.eval_nalgebra(&magbear::equilibrium(1.0e4)).unwrap();
    assert_eq!(numeric_rank(&d_eq, 1e-9), 5);
    // Row i of D at the equilibrium by finite differences of x_i''' in the inputs: x_i''' is
    // d/dt of the (affine-in-flux) x_i'' along f + g u, so ∂x_i'''/∂u_j = Σ_k ∂x_i''/∂x_k g_kj,
    // and only fluxes carry g = 1/N.
    let rhs = magbear::rhs(&magbear::Params::default());
    let x = magbear::states();
    let eq = magbear::equilibrium(1.0e4).into_iter().collect::<FxHashMap<Expr, f64>>();
    for i in 0..5 {
        let acc = rhs[5 + i];
        for j in 0..8 {
            let flux = x[10 + j];
            let h = 1e-9;
            let mut plus = eq.clone();
            plus.insert(flux, eq[&flux] + h);
            let mut minus = eq.clone();
            minus.insert(flux, eq[&flux] - h);
            let fd = (eval_all(&[acc], &plus).unwrap()[0] - eval_all(&[acc], &minus).unwrap()[0])
                / (2.0 * h)
                / 200.0;
            let d = d_eq[(i, j)];
            assert!((fd - d).abs() <= 1e-5 * (1.0 + d.abs()), "D[{i},{j}] = {d}, fd {fd}");
        }
    }
}

#[test]
fn large_decoupling_matrix_keeps_the_inverse_numeric() {
    let sys = magbear::system().unwrap();
    let io = io_linearize(&sys, &Generic::default()).unwrap();
    assert_eq!(io.inverse, PseudoInverse::NumericAtRunTime);
    assert!(io.law.is_none());
    // The radial third derivatives carry the gyroscopic spin p; the axial one does not.
    let p = Expr::symbol("p");
    assert!(io.c[..4].iter().all(|c| c.depends_on(p)));
    assert!(!io.c[4].depends_on(p));
}
