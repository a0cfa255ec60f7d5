//! Designs beyond input–output linearization: Singh's and Hirschorn's inversion, dynamic
//! extension, exact state linearization, normal coordinates, the plugin registry.

use poincare_cas::{Expr, Matrix, eval_all};
use poincare_nlcontrol::{
    Analysis, DesignOptions, Generic, NlError, PseudoInverse, ZeroTest, apply_design, design_names,
    dynamic_extension, hirschorn, io_linearize, make_system, normal_coordinates, singh, state_linearize,
};
use rustc_hash::FxHashMap;

/// `x1' = u1`, `x2' = u1 + x3`, `x3' = u2`, `y = (x1, x2)`: the decoupling matrix `[[1, 0], [1, 0]]`
/// is singular, but the system is invertible (`u1 = y1'`, `u2 = y2'' − y1''`).
fn singular_system() -> poincare_nlcontrol::System {
    let x = Expr::symbols("x", 3);
    let u = Expr::symbols("u", 2);
    make_system().states(&x).inputs(&u).full_f(&[u[0], u[0] + x[2], u[1]]).h(&[x[0], x[1]]).build().unwrap()
}

#[test]
fn singh_row_reduces_and_differentiates_further() {
    let sys = singular_system();
    let res = singh(&sys, &Generic::default()).unwrap();
    assert_eq!(res.method, "singh");
    assert_eq!(res.D.shape(), (2, 2));
    assert!(res.unresolved.is_empty());
    assert_eq!(res.row_outputs, vec!["y1".to_string(), "y2".to_string()]);
    assert_eq!(res.inverse, PseudoInverse::Inverse);
    let [y1d1, y1d2, y2d2] = ["y1_d1", "y1_d2", "y2_d2"].map(Expr::symbol);
    assert_eq!(res.z, vec![y1d1, y2d2 - y1d2]);
    assert_eq!(res.y_derivatives, vec![y1d1, y1d2, y2d2]);
    assert_eq!(
        res.K,
        Matrix::from_rows(vec![
            vec![Expr::one(), Expr::zero(), Expr::zero()],
            vec![Expr::zero(), -Expr::one(), Expr::one()]
        ])
        .unwrap()
    );
    // The inverse: u1 = y1', u2 = y2'' − y1'' (checked numerically).
    let law = res.law.unwrap();
    let vals: FxHashMap<Expr, f64> = [(y1d1, 0.3), (y1d2, -1.1), (y2d2, 2.5)].into_iter().collect();
    let u = eval_all(&law, &vals).unwrap();
    assert!((u[0] - 0.3).abs() < 1e-12 && (u[1] - 3.6).abs() < 1e-12, "{u:?}");
}

#[test]
fn hirschorn_and_io_linearization_refuse_the_singular_case_naming_outputs() {
    let sys = singular_system();
    let e = io_linearize(&sys, &Generic::default()).unwrap_err();
    assert!(
        matches!(&e, NlError::SingularDecoupling { rank: 1, outputs: 2, involved } if involved == &["y1", "y2"])
    );
    let text = e.to_string();
    assert!(
        text.contains("[\"y1\", \"y2\"]") && text.contains("singh") && text.contains("dynamic_extension"),
        "{text}"
    );
    assert!(matches!(hirschorn(&sys, &Generic::default()), Err(NlError::SingularDecoupling { .. })));
}

#[test]
fn hirschorn_agrees_with_io_linearization_when_regular() {
    let sys = poincare_nlcontrol::models::vanderpol::system().unwrap();
    let g = Generic::default();
    let h = hirschorn(&sys, &g).unwrap();
    let io = io_linearize(&sys, &g).unwrap();
    assert_eq!(h.D, io.D);
    assert!(g.is_zero(h.c[0] - io.c[0]));
    assert_eq!(h.z, vec![Expr::symbol("y1_d2")]);
}

#[test]
fn dynamic_extension_makes_the_decoupling_matrix_regular() {
    let sys = singular_system();
    let ext = dynamic_extension(&sys, &Generic::default()).unwrap();
    assert_eq!(ext.delayed_inputs, vec![Expr::symbol("u1")]);
    assert_eq!(ext.r, vec![2, 2]);
    let dec = ext.extended.decoupling(&Generic::default()).unwrap();
    assert_eq!(dec.rank, 2);
    assert!(io_linearize(&ext.extended, &Generic::default()).is_ok());
}

#[test]
fn state_linearization_finds_a_linearizing_output() {
    // x1' = x2 + x1³, x2' = x3 + sin(x1), x3' = u with output x3 (relative degree 1): the
    // linearizing output is x1.
    let x = Expr::symbols("x", 3);
    let u = Expr::symbol("u");
    let sys = make_system()
        .states(&x)
        .inputs(&[u])
        .full_f(&[x[1] + x[0].powi(3), x[2] + x[0].sin(), u])
        .h(&[x[2]])
        .build()
        .unwrap();
    let g = Generic::default();
    let sl = state_linearize(&sys, &g).unwrap();
    assert_eq!(sl.output, x[0]);
    assert_eq!(sl.transform.len(), 3);
    // Closed loop: with u = law, z3' = L_f z3 + L_g z3 u must equal v; check numerically.
    let closed_z3dot = sys.lie_derivative(sl.transform[2], 1) + sys.lg_row(sl.transform[2])[0] * sl.law;
    assert!(g.is_zero(closed_z3dot - sl.v));
    // and z1' = z2, z2' = z3 by construction (no input in them).
    assert!(sys.lg_row(sl.transform[1]).iter().all(|&e| g.is_zero(e)));
}

#[test]
fn normal_coordinates_form_a_local_diffeomorphism() {
    let sys = poincare_nlcontrol::models::vehicle::system(true).unwrap();
    let opts = DesignOptions { point: vec![(Expr::symbol("vx"), Expr::symbol("Vd"))], ..Default::default() };
    let nc = normal_coordinates(&sys, &opts, &Generic::default()).unwrap();
    assert_eq!(nc.xi.len(), 2);
    assert_eq!(nc.eta, ["delta", "vy", "wdel"].map(Expr::symbol).to_vec());
    assert!(nc.local_diffeomorphism);
    // A bad completion is detected: vx together with y1 at vy = 0 is singular.
    let bad = DesignOptions { eta: ["delta", "vx", "wdel"].map(Expr::symbol).to_vec(), ..opts };
    let nc = normal_coordinates(&sys, &bad, &Generic::default()).unwrap();
    assert!(!nc.local_diffeomorphism);
    assert_eq!(nc.jacobian_rank, 4);
}

#[test]
fn plugins_are_listed_and_results_stored_by_name() {
    let names = design_names();
    for n in [
        "dynamic_extension",
        "hirschorn",
        "io_linearize",
        "local_zero_dynamics",
        "normal_coordinates",
        "singh",
        "state_linearize",
        "zero_dynamics",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    let mut sys = singular_system();
    let e = apply_design(&mut sys, "nope", &DesignOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), format!("unknown design method `nope` (known: {})", names.join(", ")));
    apply_design(&mut sys, "singh", &DesignOptions::default()).unwrap();
    assert!(matches!(sys.get_results("singh"), Ok(Analysis::Inversion(r)) if r.method == "singh"));
    let json = sys.to_json().unwrap();
    let back = poincare_nlcontrol::System::from_json(&json).unwrap();
    assert_eq!(back, sys);
    let _ = Matrix::zeros(0, 0);
}
