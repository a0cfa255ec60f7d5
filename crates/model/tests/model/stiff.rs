//! The stiff methods (BDF and ESDIRK3(4) of diffsol, the Rosenbrock pair) on the Robertson and
//! HIRES problems against the reference values of Hairer and Wanner's test set, and against
//! each other on a stiff closed loop.

use poincare_cas::Expr;
use poincare_model::{InterpretedModel, Interpreter, ModelSystem, OdeSystem};
use poincare_model::{Method, OdeModel, SolverOptions, simulate};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

fn c(v: f64) -> Expr {
    Expr::float(v)
}

fn bind(model: &OdeModel, jac: bool) -> ModelSystem<Interpreter> {
    InterpretedModel::new(model, jac).unwrap().bind(&[], &model.parameter_values(&[]).unwrap()).unwrap()
}

/// Robertson's chemical kinetics (Hairer & Wanner, Solving ODEs II, §IV.1).
fn robertson() -> OdeModel {
    let (t, y1, y2, y3) = (sym("t"), sym("y1"), sym("y2"), sym("y3"));
    OdeModel::builder(t)
        .state(y1, c(-0.04) * y1 + c(1e4) * y2 * y3)
        .state(y2, c(0.04) * y1 - c(1e4) * y2 * y3 - c(3e7) * y2 * y2)
        .state(y3, c(3e7) * y2 * y2)
        .build()
        .unwrap()
}

/// HIRES (Schäfer 1975; the test set's `hires.f`).
fn hires() -> OdeModel {
    let y: Vec<Expr> = (1..=8).map(|i| sym(&format!("y{i}"))).collect();
    let rhs = [
        c(-1.71) * y[0] + c(0.43) * y[1] + c(8.32) * y[2] + c(0.0007),
        c(1.71) * y[0] - c(8.75) * y[1],
        c(-10.03) * y[2] + c(0.43) * y[3] + c(0.035) * y[4],
        c(8.32) * y[1] + c(1.71) * y[2] - c(1.12) * y[3],
        c(-1.745) * y[4] + c(0.43) * y[5] + c(0.43) * y[6],
        c(-280.0) * y[5] * y[7] + c(0.69) * y[3] + c(1.71) * y[4] - c(0.43) * y[5] + c(0.69) * y[6],
        c(280.0) * y[5] * y[7] - c(1.81) * y[6],
        c(-280.0) * y[5] * y[7] + c(1.81) * y[6],
    ];
    OdeModel::builder(sym("t")).states(&y, &rhs).build().unwrap()
}

const HIRES_X0: [f64; 8] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057];
/// The test set's reference solution at t = 321.8122 (RADAU5 at tol = 1.1e-18).
const HIRES_REF: [f64; 8] = [
    0.7371312573325668e-3,
    0.1442485726316185e-3,
    0.5888729740967575e-4,
    0.1175651343283149e-2,
    0.2386356198831331e-2,
    0.6238968252742796e-2,
    0.2849998395185769e-2,
    0.2850001604814231e-2,
];

/// Hairer & Wanner's values at t = 40 (Table IV.1 context, ten digits).
const ROBERTSON_40: [f64; 3] = [0.7158270687, 9.185534764e-6, 0.2841637457];

fn max_rel(x: &[f64], reference: &[f64]) -> f64 {
    x.iter().zip(reference).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max)
}

#[test]
fn robertson_at_40_matches_the_reference_with_every_stiff_method() {
    let model = robertson();
    for (method, rtol, bound) in
        [(Method::Bdf, 1e-8, 1e-6), (Method::Sdirk, 1e-8, 1e-6), (Method::Rosenbrock23, 1e-7, 1e-5)]
    {
        for jac in [true, false] {
            let mut sys = bind(&model, jac);
            let opts = SolverOptions { rtol, atol: 1e-14, ..SolverOptions::default() };
            let tr = simulate(&mut sys, method, 0.0, &[1.0, 0.0, 0.0], 40.0, &opts, None).unwrap();
            let (tf, x) = tr.last().unwrap();
            assert_eq!(tf, 40.0);
            // The reference has ten significant digits.
            let err = max_rel(x, &ROBERTSON_40);
            assert!(
                err < bound,
                "{method:?} (analytic Jacobian: {jac}): relative error {err:e}, {:?}",
                tr.stats
            );
            assert!(tr.stats.jacobian_evals > 0, "{method:?} uses the Jacobian");
            // A stiff method takes few steps where DOPRI5 needs tens of thousands.
            assert!(tr.stats.steps < 5000, "{method:?}: {} steps", tr.stats.steps);
        }
    }
}

#[test]
fn hires_at_321_matches_the_test_set_reference() {
    let model = hires();
    for method in [Method::Bdf, Method::Sdirk, Method::Rosenbrock23] {
        let mut sys = bind(&model, true);
        let rtol = if method == Method::Rosenbrock23 { 1e-9 } else { 1e-10 };
        let opts = SolverOptions { rtol, atol: 1e-14, ..SolverOptions::default() };
        let tr = simulate(&mut sys, method, 0.0, &HIRES_X0, 321.8122, &opts, None).unwrap();
        let err = max_rel(tr.last().unwrap().1, &HIRES_REF);
        assert!(err < 1e-5, "{method:?}: relative error {err:e}");
    }
}

#[test]
fn the_analytic_jacobian_is_used_and_finite_differences_cost_rhs_evaluations() {
    let model = hires();
    let opts = SolverOptions { rtol: 1e-8, atol: 1e-12, ..SolverOptions::default() };
    for method in [Method::Bdf, Method::Sdirk] {
        let with = simulate(&mut bind(&model, true), method, 0.0, &HIRES_X0, 321.8122, &opts, None).unwrap();
        let without =
            simulate(&mut bind(&model, false), method, 0.0, &HIRES_X0, 321.8122, &opts, None).unwrap();
        // Each finite-difference Jacobian costs n + 2 = 10 right-hand sides; the analytic
        // one none.
        let (w, wo) = (&with.stats, &without.stats);
        assert!(wo.rhs_evals > 10 * wo.jacobian_evals, "{method:?}: {wo:?}");
        assert!(w.rhs_evals + 5 * wo.jacobian_evals < wo.rhs_evals, "{method:?}: {w:?} vs {wo:?}");
        let diff = max_rel(with.last().unwrap().1, without.last().unwrap().1);
        assert!(diff < 1e-5, "{method:?}: {diff:e}");
    }
}

/// A pendulum under a high-gain tracking law with error poles −1 and −1e4: stiff.
fn stiff_loop() -> OdeModel {
    let (t, q, w, g) = (sym("t"), sym("q"), sym("w"), sym("g"));
    let (r, dr, ddr) = (t.sin(), t.cos(), -t.sin());
    let u = g * q.sin() + ddr - c(1e4) * (q - r) - c(10001.0) * (w - dr);
    OdeModel::builder(t).state(q, w).state(w, -g * q.sin() + u).parameter(g, Some(9.81)).build().unwrap()
}

#[test]
fn bdf_and_sdirk_agree_with_rosenbrock_on_a_stiff_closed_loop() {
    let model = stiff_loop();
    let x0 = [0.5, 0.0];
    let run = |method, rtol| {
        let opts = SolverOptions { rtol, atol: 1e-13, ..SolverOptions::default() };
        simulate(&mut bind(&model, true), method, 0.0, &x0, 5.0, &opts, None).unwrap()
    };
    let reference = run(Method::Rosenbrock23, 1e-11);
    let xr = reference.last().unwrap().1;
    // After the fast transient the loop tracks sin t: the closed form of the slow mode.
    let slow = (5f64).sin() + 0.5 * (-5f64).exp() * 10000.0 / 9999.0;
    assert!((xr[0] - slow).abs() < 1e-6, "{} vs {slow}", xr[0]);
    for method in [Method::Bdf, Method::Sdirk] {
        let tr = run(method, 1e-10);
        let x = tr.last().unwrap().1;
        for i in 0..2 {
            assert!((x[i] - xr[i]).abs() < 1e-7, "{method:?} state {i}: {} vs {}", x[i], xr[i]);
        }
    }
}

/// A system whose right-hand side fails past t = 1.
struct FailsLate;

impl OdeSystem for FailsLate {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) -> Result<(), poincare_model::ModelError> {
        if t > 1.0 {
            return Err(poincare_model::ModelError::Singular { op: "test", time: t });
        }
        dx[0] = -1.0;
        Ok(())
    }
}

#[test]
fn a_failing_right_hand_side_stops_the_implicit_methods_with_the_cause_and_the_partial_run() {
    for method in [Method::Bdf, Method::Sdirk] {
        let err =
            simulate(&mut FailsLate, method, 0.0, &[1.0], 2.0, &SolverOptions::default(), None).unwrap_err();
        match err {
            poincare_model::ModelError::RhsFailed { time, source, partial, .. } => {
                assert!(time <= 1.0, "{method:?}: {time}");
                assert!(matches!(*source, poincare_model::ModelError::Singular { .. }));
                assert!(!partial.is_empty());
            }
            other => panic!("{method:?}: {other}"),
        }
    }
}

#[test]
fn the_implicit_methods_keep_the_largest_step() {
    let model = robertson();
    for method in [Method::Bdf, Method::Sdirk] {
        let opts = SolverOptions { rtol: 1e-6, atol: 1e-10, h_max: 0.5, ..SolverOptions::default() };
        let tr = simulate(&mut bind(&model, true), method, 0.0, &[1.0, 0.0, 0.0], 40.0, &opts, None).unwrap();
        let widest = tr.times().windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(widest <= 0.5 * (1.0 + 1e-12), "{method:?}: step {widest}");
        assert!(tr.stats.steps >= 80, "{method:?}: {} steps", tr.stats.steps);
        assert_eq!(tr.last().unwrap().0, 40.0);
        assert!(max_rel(tr.last().unwrap().1, &ROBERTSON_40) < 1e-4, "{method:?}");
    }
}

#[test]
fn a_solver_that_gives_up_keeps_diffsols_error_as_the_source() {
    // x' = x², x(0) = 1 blows up at t = 1: the steps shrink below diffsol's floor before x
    // overflows (near t = 1, the error estimate lets SDIRK step just past it), and the error
    // keeps diffsol's own error with the trajectory so far.
    let (t, x) = (sym("t"), sym("x"));
    let model = OdeModel::builder(t).state(x, x * x).initial(x, 1.0).build().unwrap();
    for method in [Method::Bdf, Method::Sdirk] {
        let mut sys = bind(&model, true);
        let e = simulate(&mut sys, method, 0.0, &[1.0], 2.0, &SolverOptions::default(), None).unwrap_err();
        match &e {
            poincare_model::ModelError::SolverFailed { method: name, time, partial, .. } => {
                assert_eq!(*name, method.name());
                assert!((*time - 1.0).abs() < 1e-2, "{e}");
                assert!(partial.last().is_some_and(|(tl, _)| (tl - time).abs() < 1e-12), "{e}");
            }
            other => panic!("{method:?}: expected SolverFailed, got {other}"),
        }
        let source = std::error::Error::source(&e).expect("diffsol's error as source");
        let external = source.downcast_ref::<poincare_model::ExternalError>().expect("an ExternalError");
        let diffsol = external.get().downcast_ref::<diffsol::DiffsolError>().expect("diffsol's own error");
        assert!(
            matches!(
                diffsol,
                diffsol::DiffsolError::OdeSolverError(
                    diffsol::error::OdeSolverError::StepSizeTooSmall { .. }
                )
            ),
            "{diffsol:?}"
        );
        assert!(e.to_string().ends_with(&external.to_string()), "{e}");
    }
}
