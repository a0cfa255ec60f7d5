//! The controlled Van der Pol oscillator of the paper: relative degree 2 and its linearizing law,
//! checked by evaluating the closed loop.

use approx::assert_relative_eq;
use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::models::vanderpol;
use poincare_nlcontrol::{Analysis, Generic, PseudoInverse, apply_design, io_linearize, lie_derivative};
use rustc_hash::FxHashMap;

#[test]
fn relative_degree_is_two() {
    let sys = vanderpol::system().unwrap();
    let rd = sys.vector_relative_degree(&Generic::default());
    assert_eq!(rd.degrees, vec![Some(2)]);
    assert_eq!(rd.zero_test, "generic");
}

#[test]
fn linearizing_law_gives_y_double_dot_equal_v() {
    let sys = vanderpol::system().unwrap();
    let io = io_linearize(&sys, &Generic::default()).unwrap();
    assert_eq!(io.inverse, PseudoInverse::Inverse);
    let law = io.law.clone().unwrap();
    let [x1, x2, omega, xi, mu] = ["x1", "x2", "omega", "xi", "mu"].map(Expr::symbol);
    let v = io.v[0];
    // Independent check: y'' = x2' along the closed loop, written out by hand.
    for (i, &(a, b, w, z, m, vv)) in
        [(0.3, -1.2, 2.0, 0.1, 0.7, 0.5), (-1.1, 0.4, 1.3, 0.9, 1.5, -2.0), (2.0, 2.0, 0.5, 0.3, 0.2, 3.0)]
            .iter()
            .enumerate()
    {
        let vals: FxHashMap<Expr, f64> =
            [(x1, a), (x2, b), (omega, w), (xi, z), (mu, m), (v, vv)].into_iter().collect();
        let u = eval_all(&law, &vals).unwrap()[0];
        let x2dot = 2.0 * w * z * (1.0 - m * a * a) * b - w * w * a + u;
        assert_relative_eq!(x2dot, vv, epsilon = 1e-10, max_relative = 1e-10);
        // The symbolic second Lie derivative agrees with the hand computation too.
        let l2 = lie_derivative(sys.f(), x1, sys.x(), 2);
        let l2v = eval_all(&[l2], &vals).unwrap()[0];
        assert_relative_eq!(l2v, x2dot - u, epsilon = 1e-10);
        let _ = i;
    }
}

#[test]
fn results_are_stored_and_fetched_by_name() {
    let mut sys = vanderpol::system().unwrap();
    apply_design(&mut sys, "io_linearize", &Default::default()).unwrap();
    assert!(matches!(sys.get_results("io_linearize"), Ok(Analysis::IoLinearization(_))));
    let err = sys.get_results("singh").unwrap_err().to_string();
    assert_eq!(err, "no results named `singh` (stored: io_linearize)");
    assert!(sys.show().contains("analyses: io_linearize"));
    let back = poincare_nlcontrol::System::from_json(&sys.to_json().unwrap()).unwrap();
    assert_eq!(back, sys);
}
