//! The Fortran 90 program, compiled with gfortran when installed.

mod common;

use poincare_cas::{Expr, Function, Matrix};
use poincare_codegen_c::{
    CodegenError, CodegenOptions, emit_fortran, fortran_available, simulate_c, simulate_fortran,
};
use poincare_model::{MassBlock, OdeModel};

fn gfortran() -> Option<CodegenOptions> {
    let opts = CodegenOptions::new();
    poincare_testkit::available(fortran_available(&opts), "gfortran", "apt-get install gfortran")
        .then_some(opts)
}

#[test]
fn fortran_pendulum_matches_small_angle_closed_form() {
    let Some(opts) = gfortran() else { return };
    let (g, l, q0) = (9.81, 1.3, 1e-3);
    let opts = opts.rtol(1e-11).atol(1e-15).n_output(40);
    let tr = simulate_fortran(&common::pendulum(), &[q0, 0.0], &[g, l], 4.0, &opts).unwrap();
    assert_eq!(tr.names(), ["q", "p"]);
    assert_eq!(tr.len(), 41);
    let w = (g / l).sqrt();
    for (t, x) in tr.rows() {
        assert!((x[0] - q0 * (w * t).cos()).abs() < 2e-9, "t={t}");
    }
}

#[test]
fn fortran_and_c_agree_on_a_mass_matrix_model_with_every_function() {
    let Some(opts) = gfortran() else { return };
    let [t, q, v, w, m, u] = ["t", "q", "v", "w", "m", "u"].map(Expr::symbol);
    let mm = Matrix::from_rows(vec![vec![m + q.cos().powi(2), q.sin()], vec![q.sin(), m + 1]]).unwrap();
    let f1 = -q.sin() + u.tanh() - (v.abs() + 1).pow(Expr::rational(3, 2).unwrap()) + (v * w).atan2(m);
    let f2 = -(w * 0.5) * (q * q + 1).sqrt() + (q.cosh() - q.sinh()).log() + (v - 0.1).sign() * 0.01;
    let model = OdeModel::builder(t)
        .states(&[q, v, w], &[v + (t * 0.1).exp() * 0.01, f1, f2])
        .input(u)
        .parameter(m, Some(2.0))
        .mass_block(MassBlock::new(1, mm))
        .build()
        .unwrap();
    let opts = opts.rtol(1e-10).atol(1e-12).n_output(20).inputs(vec![0.3]);
    let x0 = [0.4, 0.0, 0.2];
    let f = simulate_fortran(&model, &x0, &[1.5], 3.0, &opts).unwrap();
    let c = simulate_c(&model, &x0, &[1.5], 3.0, &opts).unwrap();
    assert_eq!(f.len(), c.len());
    for (xf, xc) in f.rows().map(|r| r.1).zip(c.rows().map(|r| r.1)) {
        for (a, b) in xf.iter().zip(xc) {
            // Same method and step control: only rounding (and libm) separates the two.
            assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        }
    }
}

fn odd_deriv(_: &[Expr], _: usize) -> Expr {
    Expr::int(1)
}

poincare_cas::register_function!(Function::new("fortranless", 1, |a| a[0], odd_deriv));

#[test]
fn functions_without_fortran_spelling_are_errors() {
    let [t, x] = ["t", "x"].map(Expr::symbol);
    let model = OdeModel::builder(t).state(x, Expr::call("fortranless", &[x]).unwrap()).build().unwrap();
    let err = emit_fortran(&model, &CodegenOptions::new()).unwrap_err();
    assert!(
        matches!(err, CodegenError::UnsupportedFunction { ref name, language: "Fortran" } if name == "fortranless")
    );
}
