//! Local zero dynamics in complementary coordinates that are not states, against a closed form.
//!
//! The system is written in normal form `ξ' = a + b u`, `η' = q(ξ, η)` and carried to `x` by
//! the polynomial diffeomorphism `x1 = ξ`, `x3 = (η1 − η2)/2`, `x2 = (η1 + η2)/2 − x3² − ξ x3`,
//! whose inverse is `ξ = x1`, `η1 = x2 + x3² + x1 x3 + x3`, `η2 = x2 + x3² + x1 x3 − x3`. The
//! zero dynamics are then exactly `η' = q(0, η)`, to be matched by the series in
//! `w = η − η(x0)` up to terms of degree `order + 1`.

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::{
    Analysis, DesignOptions, Generic, NlError, System, design_by_name, local_zero_dynamics, make_system,
};
use rustc_hash::FxHashMap;

fn states() -> [Expr; 3] {
    ["x1", "x2", "x3"].map(Expr::symbol)
}

/// `η(x)`, neither entry a state coordinate.
fn eta_of_x() -> Vec<Expr> {
    let [x1, x2, x3] = states();
    let p = x2 + x3.powi(2) + x1 * x3;
    vec![p + x3, p - x3]
}

/// The exact zero dynamics `q(0, η)`.
fn q_on_manifold(eta: [f64; 2]) -> [f64; 2] {
    let [e1, e2] = eta;
    [-e1 + e2.sin(), -2.0 * e2 + e1 * e1.cos()]
}

/// The system in `x`: `x' = (∂Ψ/∂(ξ, η)) (ξ', η')` at `(ξ, η) = Φ(x)`.
fn system() -> System {
    let [xi, e1, e2, u] = ["xi", "e1", "e2", "u"].map(Expr::symbol);
    let x3 = (e1 - e2) / 2;
    let psi = [xi, (e1 + e2) / 2 - x3.powi(2) - xi * x3, x3];
    let xi_dot = e1 - xi * e2 + (1 + e1.powi(2)) * u;
    let q = [-e1 + e2.sin() + xi, -2 * e2 + e1 * e1.cos() + xi * e1];
    let back: Vec<(Expr, Expr)> = {
        let eta = eta_of_x();
        vec![(xi, states()[0]), (e1, eta[0]), (e2, eta[1])]
    };
    let rhs: Vec<Expr> = psi
        .iter()
        .map(|&p| (p.diff(xi) * xi_dot + p.diff(e1) * q[0] + p.diff(e2) * q[1]).subs(&back))
        .collect();
    make_system().states(&states()).inputs(&[u]).full_f(&rhs).h(&[states()[0]]).build().unwrap()
}

fn options(order: usize, eta: Vec<Expr>) -> DesignOptions {
    DesignOptions {
        order: Some(order),
        point: vec![(states()[2], Expr::rational(1, 2).unwrap())],
        eta,
        ..Default::default()
    }
}

/// The largest relative error of the series `w'` against `q(0, η0 + w)` at `w = eps · dir`.
fn series_error(lz: &poincare_nlcontrol::LocalZeroDynamics, eps: f64) -> f64 {
    let eta0 = [0.75, -0.25];
    let w = [0.8 * eps, -0.6 * eps];
    let vals: FxHashMap<Expr, f64> = lz.w.iter().copied().zip(w).collect();
    let series = eval_all(&lz.w_dot, &vals).unwrap();
    let exact = q_on_manifold([eta0[0] + w[0], eta0[1] + w[1]]);
    series.iter().zip(exact).map(|(s, e)| (s - e).abs()).fold(0.0, f64::max)
}

#[test]
fn the_system_has_relative_degree_one_and_the_coordinates_are_not_states() {
    let sys = system();
    assert_eq!(sys.vector_relative_degree(&Generic::default()).degrees, vec![Some(1)]);
    assert!(eta_of_x().iter().all(|e| !sys.x().contains(e)));
}

#[test]
fn series_error_has_the_truncation_order() {
    let sys = system();
    for order in [2, 3] {
        let lz = local_zero_dynamics(&sys, &options(order, eta_of_x()), &Generic::default()).unwrap();
        assert_eq!(lz.eta, eta_of_x());
        let e0: Vec<f64> = lz.eta_at_point.iter().map(|e| e.eval(&[]).unwrap()).collect();
        assert_eq!(e0, vec![0.75, -0.25]);
        let (e1, e2) = (series_error(&lz, 0.04), series_error(&lz, 0.02));
        let expected = 2f64.powi(order as i32 + 1);
        let ratio = e1 / e2;
        assert!(ratio > 0.7 * expected && ratio < 1.4 * expected, "order {order}: ratio {ratio}");
        assert!(e2 < 1e-4, "order {order}: error {e2}");
    }
}

#[test]
fn mixed_coordinates_one_state_one_expression() {
    // η = (η1(x), x3): on the manifold η2 = η1 − 2 x3, η1' = q1 and x3' = (q1 − q2)/2.
    let sys = system();
    let eta = vec![eta_of_x()[0], states()[2]];
    let lz = local_zero_dynamics(&sys, &options(3, eta), &Generic::default()).unwrap();
    let err = |eps: f64| {
        let w = [0.5 * eps, 0.9 * eps];
        let vals: FxHashMap<Expr, f64> = lz.w.iter().copied().zip(w).collect();
        let series = eval_all(&lz.w_dot, &vals).unwrap();
        let (e1, x3) = (0.75 + w[0], 0.5 + w[1]);
        let q = q_on_manifold([e1, e1 - 2.0 * x3]);
        let exact = [q[0], (q[0] - q[1]) / 2.0];
        series.iter().zip(exact).map(|(s, e)| (s - e).abs()).fold(0.0, f64::max)
    };
    let ratio = err(0.04) / err(0.02);
    assert!(ratio > 0.7 * 16.0 && ratio < 1.4 * 16.0, "ratio {ratio}");
}

#[test]
fn state_on_the_manifold_equals_the_inverse_map() {
    // Ψ is quadratic in η, so from order 2 on the series x(w) is exact.
    let sys = system();
    let lz = local_zero_dynamics(&sys, &options(3, eta_of_x()), &Generic::default()).unwrap();
    for w in [[0.1, -0.2], [-0.3, 0.05], [0.4, 0.4]] {
        let vals: FxHashMap<Expr, f64> = lz.w.iter().copied().zip(w).collect();
        let x = eval_all(&lz.x_of_w, &vals).unwrap();
        let (e1, e2) = (0.75 + w[0], -0.25 + w[1]);
        let x3 = (e1 - e2) / 2.0;
        let exact = [0.0, (e1 + e2) / 2.0 - x3 * x3, x3];
        for (a, b) in x.iter().zip(exact) {
            assert!((a - b).abs() < 1e-12, "{x:?} vs {exact:?}");
        }
    }
}

#[test]
fn linearization_matches_the_jacobian_of_the_closed_form() {
    let sys = system();
    let lz = local_zero_dynamics(&sys, &options(1, eta_of_x()), &Generic::default()).unwrap();
    let (e1, e2) = (0.75f64, -0.25f64);
    let exact = [[-1.0, e2.cos()], [e1.cos() - e1 * e1.sin(), -2.0]];
    for (i, row) in exact.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let got = lz.linear[(i, j)].eval(&[]).unwrap();
            assert!((got - v).abs() < 1e-12, "({i}, {j}): {got} vs {v}");
        }
    }
}

#[test]
fn registered_design_accepts_expressions_for_eta() {
    let sys = system();
    let d = design_by_name("local_zero_dynamics").unwrap();
    let res = d.run(&sys, &options(3, eta_of_x()), &Generic::default()).unwrap();
    let Analysis::LocalZeroDynamics(lz) = res else { panic!("wrong analysis kind") };
    assert!(series_error(&lz, 0.02) < 1e-4);
}

#[test]
fn bad_complementary_coordinates_are_refused() {
    let sys = system();
    let [x1, x2, x3] = states();
    // Both entries have the same differential on the manifold: the Jacobian is singular.
    let dependent = vec![x2 + x3.powi(2), x2 + x3.powi(2) + x1];
    let e = local_zero_dynamics(&sys, &options(2, dependent), &Generic::default()).unwrap_err();
    assert!(matches!(&e, NlError::NotApplicable { reason, .. } if reason.contains("rank 2 < n = 3")), "{e}");
    // An input inside eta is named.
    let with_input = vec![x2 + Expr::symbol("u"), x3];
    let e = local_zero_dynamics(&sys, &options(2, with_input), &Generic::default()).unwrap_err();
    assert_eq!(e, NlError::UnknownSymbol { symbol: "u".into(), location: "eta[0]".into() });
}
