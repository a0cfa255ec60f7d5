//! Solvers against closed forms, matrix exponentials, energy, and each other.

use approx::assert_abs_diff_eq;
use nalgebra::Matrix3;
use poincare_cas::{Expr, Matrix};
use poincare_model::{InterpretedModel, Interpreter, ModelError, ModelSystem};
use poincare_model::{MassBlock, Method, OdeModel, OutputTimes, SolverOptions, simulate};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

fn pendulum() -> OdeModel {
    let (t, th, w, g, l) = (sym("t"), sym("theta"), sym("omega"), sym("g"), sym("L"));
    OdeModel::builder(t)
        .state(th, w)
        .state(w, -(g / l) * th.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .build()
        .unwrap()
}

fn bind(model: &OdeModel, jac: bool) -> ModelSystem<Interpreter> {
    InterpretedModel::new(model, jac).unwrap().bind(&[], &model.parameter_values(&[]).unwrap()).unwrap()
}

fn tight() -> SolverOptions {
    SolverOptions { rtol: 1e-11, atol: 1e-14, ..SolverOptions::default() }
}

#[test]
fn pendulum_small_angle_matches_the_harmonic_closed_form() {
    let mut sys = bind(&pendulum(), false);
    let th0 = 1e-3;
    let opts = SolverOptions { output: OutputTimes::linspace(0.0, 10.0, 200), ..tight() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[th0, 0.0], 10.0, &opts, None).unwrap();
    assert_eq!(tr.len(), 201);
    let w = 9.81f64.sqrt();
    for (k, &t) in tr.times().iter().enumerate() {
        let th = tr.state(k).unwrap()[0];
        // The anharmonic frequency shift th0²/16 moves the phase by ~2e-6 rad over 10 s.
        assert_abs_diff_eq!(th, th0 * (w * t).cos(), epsilon = 1e-8);
    }
}

#[test]
fn pendulum_conserves_energy_at_large_amplitude() {
    let mut sys = bind(&pendulum(), false);
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[2.0, 0.0], 20.0, &tight(), None).unwrap();
    let energy = |x: &[f64]| 0.5 * x[1] * x[1] - 9.81 * x[0].cos();
    let e0 = energy(tr.state(0).unwrap());
    for k in 0..tr.len() {
        assert_abs_diff_eq!(energy(tr.state(k).unwrap()), e0, epsilon = 1e-8);
    }
}

#[test]
fn dopri5_on_a_linear_system_matches_the_matrix_exponential() {
    let a = Matrix3::new(-0.5, 2.0, 0.0, -2.0, -0.5, 0.3, 0.1, 0.0, -1.0);
    let t = sym("t");
    let xs = Expr::symbols("x", 3);
    let rows: Vec<Expr> =
        (0..3).map(|i| Expr::add_all((0..3).map(|j| Expr::float(a[(i, j)]) * xs[j]))).collect();
    let model = OdeModel::builder(t).states(&xs, &rows).build().unwrap();
    let x0 = nalgebra::Vector3::new(1.0, -0.5, 2.0);
    for method in [Method::Dopri5, Method::Rosenbrock23, Method::Bdf, Method::Sdirk] {
        let mut sys = bind(&model, true);
        let opts = match method {
            Method::Dopri5 => SolverOptions { output: OutputTimes::linspace(0.0, 5.0, 37), ..tight() },
            _ => SolverOptions {
                rtol: 1e-8,
                atol: 1e-11,
                output: OutputTimes::linspace(0.0, 5.0, 37),
                ..SolverOptions::default()
            },
        };
        let tol = if method == Method::Dopri5 { 1e-9 } else { 2e-6 };
        let tr = simulate(&mut sys, method, 0.0, x0.as_slice(), 5.0, &opts, None).unwrap();
        for (k, &tk) in tr.times().iter().enumerate() {
            let exact = (a * tk).exp() * x0;
            for i in 0..3 {
                assert_abs_diff_eq!(tr.state(k).unwrap()[i], exact[i], epsilon = tol);
            }
        }
    }
}

fn robertson() -> OdeModel {
    let t = sym("t");
    let y = Expr::symbols("y", 3);
    let r1 = -0.04 * y[0] + 1e4 * y[1] * y[2];
    let r3 = 3e7 * y[1] * y[1];
    OdeModel::builder(t).states(&y, &[r1, -r1 - r3, r3]).build().unwrap()
}

#[test]
fn rosenbrock_solves_robertson_like_a_tight_dopri5_reference() {
    let model = robertson();
    let grid = OutputTimes::Grid(vec![0.0, 0.4, 4.0, 40.0]);
    let reference = {
        let mut sys = bind(&model, false);
        let opts =
            SolverOptions { rtol: 1e-10, atol: 1e-14, output: grid.clone(), ..SolverOptions::default() };
        simulate(&mut sys, Method::Dopri5, 0.0, &[1.0, 0.0, 0.0], 40.0, &opts, None).unwrap()
    };
    for analytic in [true, false] {
        let mut sys = bind(&model, analytic);
        let opts =
            SolverOptions { rtol: 1e-6, atol: 1e-10, output: grid.clone(), ..SolverOptions::default() };
        let tr = simulate(&mut sys, Method::Rosenbrock23, 0.0, &[1.0, 0.0, 0.0], 40.0, &opts, None).unwrap();
        // A stiff solver needs a tiny fraction of the explicit solver's steps.
        assert!(tr.stats.steps * 20 < reference.stats.steps, "{:?} vs {:?}", tr.stats, reference.stats);
        for k in 0..4 {
            let (a, b) = (tr.state(k).unwrap(), reference.state(k).unwrap());
            assert_abs_diff_eq!(a[0], b[0], epsilon = 1e-4);
            assert_abs_diff_eq!(a[2], b[2], epsilon = 1e-4);
            assert_abs_diff_eq!(a[1], b[1], epsilon = 1e-8);
        }
    }
}

#[test]
fn rosenbrock_crosses_van_der_pol_at_mu_1000() {
    let (t, x, v, mu) = (sym("t"), sym("x"), sym("v"), sym("mu"));
    let model = OdeModel::builder(t)
        .state(x, v)
        .state(v, mu * (1 - x * x) * v - x)
        .parameter(mu, Some(1000.0))
        .build()
        .unwrap();
    let mut sys = bind(&model, true);
    let opts = SolverOptions { rtol: 1e-5, atol: 1e-8, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Rosenbrock23, 0.0, &[2.0, 0.0], 3000.0, &opts, None).unwrap();
    // The relaxation oscillation has period ≈ (3 − 2 ln 2) μ ≈ 1614: starting from x = 2, x
    // changes sign after about half a period and then every half period.
    let xs = tr.column("x").unwrap();
    let flips: Vec<f64> = xs
        .windows(2)
        .zip(tr.times())
        .filter(|(w, _)| w[0].signum() != w[1].signum())
        .map(|(_, t)| *t)
        .collect();
    assert_eq!(flips.len(), 3, "{flips:?}");
    let half = (3.0 - 2.0 * 2f64.ln()) * 1000.0 / 2.0;
    for (k, t) in flips.iter().enumerate() {
        assert!((t / (half * (k + 1) as f64) - 1.0).abs() < 0.03, "{flips:?}");
    }
    assert!(tr.stats.steps < 20_000, "{:?}", tr.stats);
    assert!(xs.iter().all(|x| x.abs() < 2.1));
}

#[test]
fn blow_up_stops_with_the_partial_trajectory() {
    let (t, x) = (sym("t"), sym("x"));
    let model = OdeModel::builder(t).state(x, x * x).build().unwrap();
    for method in [Method::Dopri5, Method::Rosenbrock23] {
        let mut sys = bind(&model, true);
        let opts = SolverOptions { max_abs: 1e6, rtol: 1e-8, atol: 1e-10, ..SolverOptions::default() };
        let err = simulate(&mut sys, method, 0.0, &[1.0], 2.0, &opts, None).unwrap_err();
        let ModelError::BlowUp { time, state, value, partial } = err else { panic!("{err}") };
        assert_eq!(state, "x");
        assert!(value > 1e6 && time < 1.0 && time > 0.999, "{time} {value}");
        assert!(partial.len() > 5);
        let (tl, xl) = partial.last().unwrap();
        assert_eq!((tl, xl[0]), (time, value));
        // Up to the blow-up the trajectory is 1 / (1 − t).
        for k in (0..partial.len()).filter(|&k| partial.times()[k] < 0.99) {
            let exact = 1.0 / (1.0 - partial.times()[k]);
            let rel = (partial.state(k).unwrap()[0] / exact - 1.0).abs();
            assert!(rel < 1e-3, "{method:?} at t = {}: relative error {rel:e}", partial.times()[k]);
        }
    }
}

#[test]
fn nan_stops_with_the_partial_trajectory() {
    let (t, x) = (sym("t"), sym("x"));
    // x' = sqrt(x) − 2 reaches x = 0 in finite time; beyond it sqrt is NaN.
    let model = OdeModel::builder(t).state(x, x.sqrt() - 2).build().unwrap();
    for method in [Method::Dopri5, Method::Rosenbrock23] {
        let mut sys = bind(&model, true);
        let err = simulate(&mut sys, method, 0.0, &[1.0], 5.0, &SolverOptions::default(), None).unwrap_err();
        let ModelError::NonFinite { time, state, partial } = err else { panic!("{err}") };
        assert_eq!(state, "x");
        // x(t*) = 0 at t* = 1 − 2 ln 1.5 + ... : the exact time is 2·(1 − 2 ln(3/2))·... ; check the
        // trajectory instead: it ends where x is (nearly) 0 and all values are finite.
        let (tl, xl) = partial.last().unwrap();
        assert_eq!(tl, time);
        assert!(xl[0] >= 0.0 && xl[0] < 1e-3, "{}", xl[0]);
        assert!(partial.len() > 3);
    }
}

#[test]
fn mass_block_model_equals_its_explicit_form() {
    let (t, q, p, m, k) = (sym("t"), sym("q"), sym("p"), sym("m"), sym("k"));
    // (m + q²) p' = −k q, q' = p.
    let mass = MassBlock::new(1, Matrix::diagonal(&[m + q * q]));
    let implicit = OdeModel::builder(t)
        .state(q, p)
        .state(p, -k * q)
        .parameter(m, Some(2.0))
        .parameter(k, Some(3.0))
        .mass_block(mass)
        .build()
        .unwrap();
    let explicit = OdeModel::builder(t)
        .state(q, p)
        .state(p, -k * q / (m + q * q))
        .parameter(m, Some(2.0))
        .parameter(k, Some(3.0))
        .build()
        .unwrap();
    let opts = SolverOptions { output: OutputTimes::linspace(0.0, 4.0, 16), ..tight() };
    let a = simulate(&mut bind(&implicit, true), Method::Dopri5, 0.0, &[1.0, 0.0], 4.0, &opts, None).unwrap();
    let b = simulate(&mut bind(&explicit, true), Method::Dopri5, 0.0, &[1.0, 0.0], 4.0, &opts, None).unwrap();
    for k in 0..a.len() {
        for i in 0..2 {
            assert_abs_diff_eq!(a.state(k).unwrap()[i], b.state(k).unwrap()[i], epsilon = 1e-10);
        }
    }
    // The stiff solver on the mass form uses finite-difference Jacobians.
    let c = simulate(&mut bind(&implicit, true), Method::Rosenbrock23, 0.0, &[1.0, 0.0], 4.0, &opts, None)
        .unwrap();
    assert_abs_diff_eq!(c.state(16).unwrap()[0], b.state(16).unwrap()[0], epsilon = 1e-4);
}

#[test]
fn singular_mass_matrix_is_a_typed_error() {
    let (t, q, p) = (sym("t"), sym("q"), sym("p"));
    let mass = MassBlock::new(1, Matrix::diagonal(&[q]));
    let model = OdeModel::builder(t).state(q, p).state(p, -q).mass_block(mass).build().unwrap();
    let err = simulate(
        &mut bind(&model, false),
        Method::Dopri5,
        0.0,
        &[0.0, 1.0],
        1.0,
        &SolverOptions::default(),
        None,
    )
    .unwrap_err();
    // The solver reports where it stopped; the cause is the singular mass matrix.
    match &err {
        ModelError::RhsFailed { time, source, partial, .. } => {
            assert_eq!(*time, 0.0, "{err}");
            assert!(matches!(**source, ModelError::Singular { .. }), "{err}");
            assert_eq!(partial.len(), 1, "the initial point is kept");
        }
        other => panic!("expected RhsFailed, got {other}"),
    }
}

#[test]
fn progress_is_reported_up_to_the_end_time() {
    let mut sys = bind(&pendulum(), false);
    let mut seen = Vec::new();
    let mut cb = |t: f64| seen.push(t);
    simulate(&mut sys, Method::Dopri5, 0.0, &[0.5, 0.0], 3.0, &SolverOptions::default(), Some(&mut cb))
        .unwrap();
    assert!(seen.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(seen.last(), Some(&3.0));
}

#[test]
fn bad_options_and_sizes_are_errors() {
    let mut sys = bind(&pendulum(), false);
    // Tolerances outside 0 < rtol < 1, finite atol ≥ 0 (rtol = 10 would accept any step).
    for (rtol, atol) in
        [(0.0, 1e-9), (10.0, 1e-9), (1.0, 1e-9), (f64::NAN, 1e-9), (1e-6, -1.0), (1e-6, f64::INFINITY)]
    {
        let bad = SolverOptions { rtol, atol, ..SolverOptions::default() };
        let err = simulate(&mut sys, Method::Dopri5, 0.0, &[0.5, 0.0], 1.0, &bad, None).unwrap_err();
        assert!(matches!(err, ModelError::InvalidOption { name: "tolerance", .. }), "{rtol} {atol}: {err}");
    }
    let err = simulate(&mut sys, Method::Dopri5, 1.0, &[0.5, 0.0], 1.0, &SolverOptions::default(), None)
        .unwrap_err();
    assert!(matches!(err, ModelError::InvalidOption { .. }));
    let err =
        simulate(&mut sys, Method::Dopri5, 0.0, &[0.5], 1.0, &SolverOptions::default(), None).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 2, got: 1, .. }));
}

#[test]
fn trajectories_go_to_csv_json_or_a_device_and_nowhere_else() {
    let mut sys = bind(&pendulum(), false);
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[0.1, 0.0], 0.1, &tight(), None).unwrap();
    let dir = std::env::temp_dir().join(format!("poincare-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    tr.write(&dir.join("t.csv")).unwrap();
    assert!(std::fs::read_to_string(dir.join("t.csv")).unwrap().starts_with("t,"));
    tr.write(&dir.join("t.json")).unwrap();
    // A device takes CSV; a regular file without a known extension is refused, not written.
    tr.write(std::path::Path::new("/dev/null")).unwrap();
    let e = tr.write(&dir.join("t.txt")).unwrap_err();
    assert!(matches!(e, ModelError::OutputRefused { .. }), "{e}");
    assert!(!dir.join("t.txt").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
