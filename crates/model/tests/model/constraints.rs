//! Constraint rows of a mass block at run time: the Schur-complement solve against a dense
//! solve of the KKT system, the multipliers and residuals as outputs, the projection back onto
//! the constraints, the assembly of an initial state, and a run that reaches a singular
//! configuration.

use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, Matrix};
use poincare_model::{
    ConstraintRows, InterpretedModel, MassBlock, Method, ModelError, OdeModel, OdeSystem, SolverOptions,
    simulate, with_outputs,
};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// A point of mass m on the circle x² + y² = l² under gravity −g y, in Cartesian
/// coordinates: states (x, y, u, v), M = m I, one row (x, y)·(u, v)' = −(u² + v²) (the
/// derivative of x u + y v = 0), the invariant x² + y² − l² and the row `rod`.
fn pendulum() -> OdeModel {
    let [t, x, y, u, v, m, g, l] = ["t", "x", "y", "u", "v", "m", "g", "l"].map(sym);
    let rows = ConstraintRows::new(Matrix::row(&[x, y]), vec![-(u.powi(2) + v.powi(2))], vec!["rod".into()])
        .unwrap();
    OdeModel::builder(t)
        .name("cartesian_pendulum")
        .state(x, u)
        .state(y, v)
        .state(u, Expr::zero())
        .state(v, -(m * g))
        .mass_block(MassBlock::new(2, Matrix::diagonal(&[m, m])).with_constraints(rows))
        .invariant("rod", (x.powi(2) + y.powi(2) - l.powi(2)) / 2)
        .parameter(m, Some(2.0))
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.5))
        .build()
        .unwrap()
}

fn bound(model: &OdeModel) -> poincare_model::ModelSystem<poincare_model::Interpreter> {
    let theta = model.parameter_values(&[]).unwrap();
    InterpretedModel::new(model, false).unwrap().bind(&[], &theta).unwrap()
}

#[test]
fn the_schur_solve_equals_the_dense_kkt_solve_and_reports_the_multiplier() {
    let model = pendulum();
    let mut sys = bound(&model);
    let (m, g) = (2.0, 9.81);
    let x = [0.9, -1.2, 0.8, 0.6];
    let mut dx = [0.0; 4];
    sys.rhs(0.0, &x, &mut dx).unwrap();
    // [m I a; aᵀ 0] [p'; −λ] = [(0, −m g); −|p|²] with a = (x, y).
    let kkt = DMatrix::from_row_slice(3, 3, &[m, 0.0, x[0], 0.0, m, x[1], x[0], x[1], 0.0]);
    let z = kkt.lu().solve(&DVector::from_row_slice(&[0.0, -m * g, -(x[2] * x[2] + x[3] * x[3])])).unwrap();
    assert!((dx[2] - z[0]).abs() < 1e-14 && (dx[3] - z[1]).abs() < 1e-14, "{dx:?} {z:?}");
    assert_eq!(dx[..2], x[2..]);
    assert_eq!(sys.output_names(), ["lambda_rod", "phi_norm", "Ap_norm"]);
    let mut out = [0.0; 3];
    sys.outputs(0.0, &x, &mut out).unwrap();
    assert!((out[0] + z[2]).abs() < 1e-13, "λ = {}, −z = {}", out[0], -z[2]);
    // |φ| = |(x² + y² − l²)/2|, |A p| = |x u + y v|.
    assert!((out[1] - (0.81 + 1.44 - 2.25f64).abs() / 2.0).abs() < 1e-15);
    assert!((out[2] - (0.9f64 * 0.8 - 1.2 * 0.6).abs()).abs() < 1e-15);
}

#[test]
fn projection_keeps_the_rod_length_and_the_energy() {
    let model = pendulum();
    let mut sys = bound(&model);
    let mut x0 = [1.5, 0.0, 0.0, 0.0];
    assert!(sys.assemble(0.0, &mut x0, &[true, false, false, false]).unwrap().is_empty());
    let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &x0, 20.0, &opts, None).unwrap();
    let tr = with_outputs(&mut sys, &tr).unwrap();
    let worst = |k: usize| (0..tr.len()).map(|i| tr.state(i).unwrap()[k].abs()).fold(0.0, f64::max);
    let energy = |s: &[f64]| 0.5 * 2.0 * (s[2] * s[2] + s[3] * s[3]) + 2.0 * 9.81 * s[1];
    let e0 = energy(tr.state(0).unwrap());
    let drift = (0..tr.len()).map(|i| (energy(tr.state(i).unwrap()) - e0).abs()).fold(0.0, f64::max);
    assert!(worst(5) < 1e-12 && worst(6) < 1e-12, "|φ| {}, |A p| {}", worst(5), worst(6));
    // Relative to the energy scale m g l.
    assert!(drift / (2.0 * 9.81 * 1.5) < 1e-8, "energy drift {drift}");
    // The period of the half-swing from horizontal: the pendulum is back at x = 1.5 at some
    // point (no decay), and never leaves the circle.
    assert!((0..tr.len()).any(|i| tr.state(i).unwrap()[0] > 1.4999));
}

#[test]
fn assembly_holds_the_given_values_and_starts_from_the_guesses() {
    let model = pendulum();
    let mut sys = bound(&model);
    // x held at 0.9, y from its guess −1 onto −1.2; u held, v solved from x u + y v = 0.
    let mut x0 = [0.9, -1.0, 0.8, 0.0];
    let moved = sys.assemble(0.0, &mut x0, &[true, false, true, false]).unwrap();
    assert!(moved.is_empty());
    assert!((x0[1] + 1.2).abs() < 1e-12 && (x0[3] - 0.6).abs() < 1e-12, "{x0:?}");
    // A rod that cannot reach: l = 1.5 from x = 2 held.
    let mut far = [2.0, -1.0, 0.0, 0.0];
    let err = sys.assemble(0.0, &mut far, &[true, false, false, false]).unwrap_err();
    assert!(matches!(&err, ModelError::NotAssembled { constraint, .. } if constraint == "rod"), "{err}");
}

#[test]
fn a_run_into_a_singular_configuration_stops_naming_the_rows() {
    // Two rows over (y1, y2) that become parallel as x → 1 (x' = 1 − x): (1, 0) and (1, 1 − x).
    let [t, x, y1, y2] = ["t", "x", "y1", "y2"].map(sym);
    let a = Matrix::from_rows(vec![vec![Expr::one(), Expr::zero()], vec![Expr::one(), 1 - x]]).unwrap();
    let rows =
        ConstraintRows::new(a, vec![Expr::zero(), Expr::zero()], vec!["first".into(), "second".into()])
            .unwrap();
    let model = OdeModel::builder(t)
        .state(x, 1 - x)
        .state(y1, Expr::zero())
        .state(y2, Expr::zero())
        .mass_block(MassBlock::new(1, Matrix::identity(2)).with_constraints(rows))
        .build()
        .unwrap();
    let mut sys = bound(&model);
    let opts = SolverOptions { rtol: 1e-8, atol: 1e-10, ..SolverOptions::default() };
    let err = simulate(&mut sys, Method::Dopri5, 0.0, &[0.0, 0.0, 0.0], 30.0, &opts, None).unwrap_err();
    let ModelError::RhsFailed { time, source, partial, .. } = &err else { panic!("{err}") };
    assert!(
        matches!(source.as_ref(), ModelError::ConstraintRank { rows, .. } if rows == &["second"]),
        "{source}"
    );
    // The rows are within 1e-5 of parallel, 1 − x = e^(−t): about t = 11.5.
    assert!((10.0..12.5).contains(time), "stopped at {time}");
    assert!(!partial.is_empty());
}
