//! Least-norm solves against nalgebra's pseudoinverse, LU against nalgebra's solve, the
//! closed loop against a hand-written law, and output files.

use approx::assert_abs_diff_eq;
use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, Matrix};
use poincare_model::{ClosedLoopSpec, LeastNorm, Lu, Method, OdeSystem, SolverOptions, simulate};
use poincare_model::{InterpretedClosedLoop, ModelError};
use proptest::prelude::*;

fn matrix(m: usize, p: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-3.0f64..3.0, m * p)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn least_norm_equals_the_pseudoinverse(
        (m, p, d, b) in (1usize..6, 1usize..9).prop_flat_map(|(m, p)| (Just(m), Just(p), matrix(m, p), prop::collection::vec(-3.0f64..3.0, m)))
    ) {
        let dm = DMatrix::from_row_slice(m, p, &d);
        let sv = dm.clone().svd(false, false).singular_values;
        let cond = sv.max() / sv.min();
        prop_assume!(cond < 1e6);
        let expected = dm.clone().pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(&b);
        let mut ln = LeastNorm::new(m, p);
        let mut u = vec![0.0; p];
        ln.solve(&d, &b, &mut u).unwrap();
        for i in 0..p {
            prop_assert!((u[i] - expected[i]).abs() < 1e-9 * cond, "{} vs {}", u[i], expected[i]);
        }
    }

    #[test]
    fn lu_solves_like_nalgebra(n in 1usize..7, seed in prop::collection::vec(-3.0f64..3.0, 49 + 7)) {
        let a: Vec<f64> = (0..n * n).map(|k| seed[k] + if k % (n + 1) == 0 { 4.0 } else { 0.0 }).collect();
        let b: Vec<f64> = seed[49..49 + n].to_vec();
        let am = DMatrix::from_row_slice(n, n, &a);
        // Both solvers are backward stable: their answers agree to about cond(A)·ε·|x|.
        let sv = am.clone().svd(false, false).singular_values;
        let cond = sv.max() / sv.min();
        prop_assume!(cond < 1e8);
        let expected = am.lu().solve(&DVector::from_column_slice(&b)).unwrap();
        let mut lu = Lu::new(n);
        lu.factor(&a, "test", 0.0).unwrap();
        let mut x = b.clone();
        lu.solve(&mut x);
        let scale = expected.amax().max(1.0);
        for i in 0..n {
            prop_assert!((x[i] - expected[i]).abs() < 1e-13 * cond * scale, "{} vs {}", x[i], expected[i]);
        }
    }
}

#[test]
fn rank_loss_reports_the_singular_values() {
    // Rows 1 and 2 are equal: rank 1 of 2 required.
    let d = [1.0, 2.0, 3.0, 1.0, 2.0, 3.0];
    let mut ln = LeastNorm::new(2, 3);
    let mut u = [0.0; 3];
    let err = ln.solve(&d, &[1.0, 1.0], &mut u).unwrap_err();
    let ModelError::RankDeficient { rank, required, singular_values, .. } = err else { panic!("{err}") };
    assert_eq!((rank, required), (1, 2));
    assert_abs_diff_eq!(singular_values[0], 2f64.sqrt() * 14f64.sqrt(), epsilon = 1e-12);
    assert!(singular_values[1] < 1e-12);
    let err = ln.solve(&d, &[1.0], &mut u).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 2, got: 1, .. }));
}

#[test]
fn a_column_that_qr_finds_small_but_svd_does_not_is_solved() {
    // D = [[0, 1], [0, 0], [1, 0]] as a tall 3 × 2 matrix: QR without pivoting is fine here;
    // the wide transpose exercises a zero leading column.
    let d = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0];
    let mut ln = LeastNorm::new(2, 3);
    let mut u = [0.0; 3];
    ln.solve(&d, &[2.0, 5.0], &mut u).unwrap();
    assert_eq!(u, [5.0, 0.0, 2.0]);
}

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

#[test]
fn adaptive_closed_loop_matches_a_hand_written_law() {
    // Plant x1' = x2, x2' = a·x1² + u1 + 2 u2 with unknown a; estimate â.
    // Law: D = [1, 2], c = â x1², v = −k1 x1 − k2 x2; update â' = γ x1² (x2 + x1).
    let (t, x1, x2, ah, u1, u2, a, k1, k2, g) = (
        sym("t"),
        sym("x1"),
        sym("x2"),
        sym("ah"),
        sym("u1"),
        sym("u2"),
        sym("a"),
        sym("k1"),
        sym("k2"),
        sym("gamma"),
    );
    let spec = ClosedLoopSpec {
        time: t,
        states: vec![x1, x2],
        estimates: vec![ah],
        inputs: vec![u1, u2],
        parameters: vec![(a, 0.7), (k1, 4.0), (k2, 3.0), (g, 2.0)],
        plant: vec![x2, a * x1 * x1 + u1 + 2 * u2],
        decoupling: Matrix::row(&[Expr::one(), Expr::int(2)]),
        drift: vec![ah * x1 * x1],
        reference: vec![-k1 * x1 - k2 * x2],
        update: vec![g * x1 * x1 * (x2 + x1)],
    };
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    // Hand-written: least-norm of u1 + 2 u2 = w is u = (w/5, 2w/5).
    let hand = |z: &[f64]| {
        let w = -4.0 * z[0] - 3.0 * z[1] - z[2] * z[0] * z[0];
        let (u1, u2) = (w / 5.0, 2.0 * w / 5.0);
        [z[1], 0.7 * z[0] * z[0] + u1 + 2.0 * u2, 2.0 * z[0] * z[0] * (z[1] + z[0])]
    };
    for z in [[0.3, -0.2, 0.1], [1.5, 0.4, -0.6], [-2.0, 1.0, 0.0]] {
        let mut dz = [0.0; 3];
        cl.rhs(0.0, &z, &mut dz).unwrap();
        let e = hand(&z);
        for i in 0..3 {
            assert_abs_diff_eq!(dz[i], e[i], epsilon = 1e-12);
        }
    }
    let opts = SolverOptions { rtol: 1e-8, atol: 1e-10, ..SolverOptions::default() };
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &[1.0, 0.0, 0.0], 10.0, &opts, None).unwrap();
    let (_, z) = tr.last().unwrap();
    assert!(z[0].abs() < 1e-2 && z[1].abs() < 1e-2, "{z:?}");
    assert_eq!(tr.names(), &["x1", "x2", "ah"]);
}

#[test]
fn closed_loop_pieces_of_the_wrong_size_are_errors() {
    let (t, x, u) = (sym("t"), sym("x"), sym("u"));
    let spec = ClosedLoopSpec {
        time: t,
        states: vec![x],
        estimates: vec![],
        inputs: vec![u],
        parameters: vec![],
        plant: vec![u],
        decoupling: Matrix::row(&[Expr::one()]),
        drift: vec![],
        reference: vec![-x],
        update: vec![],
    };
    let err = InterpretedClosedLoop::new(&spec).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 1, got: 0, .. }), "{err}");
}

#[test]
fn trajectories_write_csv_json_png_and_svg() {
    let mut tr = poincare_model::Trajectory::new(vec!["a".into(), "b".into()]);
    for k in 0..50 {
        let t = k as f64 * 0.1;
        tr.push(t, &[t.sin(), t.cos()]);
    }
    let csv = tr.to_csv();
    assert!(csv.starts_with("t,a,b\n0.0,0.0,1.0\n"));
    assert_eq!(csv.lines().count(), 51);
    let json: serde_json::Value = serde_json::from_str(&tr.to_json()).unwrap();
    assert_eq!(json["states"]["b"][0], 1.0);
    assert_eq!(json["t"].as_array().unwrap().len(), 50);
    let dir = std::env::temp_dir().join(format!("poincare-jit-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["png", "svg"] {
        let path = dir.join(format!("plot.{ext}"));
        tr.plot(&["a", "b"], &path, (320, 200)).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 100);
    }
    let png = std::fs::read(dir.join("plot.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(std::fs::read_to_string(dir.join("plot.svg")).unwrap().contains("<polyline"));
    assert!(matches!(tr.plot(&["zz"], &dir.join("x.png"), (10, 10)), Err(ModelError::NotDeclared { .. })));
    tr.write(&dir.join("t.csv")).unwrap();
    let e = tr.write(&dir.join("t.txt")).unwrap_err();
    assert!(matches!(e, ModelError::OutputRefused { .. }), "{e:?}");
    assert!(std::error::Error::source(&e).is_none(), "{e:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_trajectory_or_plot_in_a_missing_directory_keeps_the_cause_as_its_source() {
    use std::error::Error;
    let mut tr = poincare_model::Trajectory::new(vec!["a".into()]);
    tr.push(0.0, &[1.0]);
    tr.push(1.0, &[2.0]);
    let dir = std::env::temp_dir().join(format!("poincare-model-missing-{}", std::process::id()));
    for file in ["t.csv", "t.json"] {
        let path = dir.join(file);
        let e = tr.write(&path).unwrap_err();
        let ModelError::Output { what, source } = &e else { panic!("{e:?}") };
        assert_eq!(*what, path.display().to_string());
        assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        let io = e.source().and_then(|s| s.downcast_ref::<poincare_model::IoError>()).unwrap();
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert_eq!(e.to_string(), format!("cannot write {}: {}", path.display(), io.get()));
    }
    for file in ["p.png", "p.svg"] {
        let path = dir.join(file);
        let e = tr.plot(&["a"], &path, (64, 48)).unwrap_err();
        let ModelError::Plot { what, source } = &e else { panic!("{e:?}") };
        assert_eq!(*what, path.display().to_string());
        let plot = e.source().and_then(|s| s.downcast_ref::<poincare_model::ExternalError>()).unwrap();
        assert_eq!(plot, source);
        assert_eq!(e.to_string(), format!("cannot write {}: {}", path.display(), plot.get()));
    }
    let e = poincare_model::Trajectory::new(vec!["a".into()]).plot(&["a"], &dir.join("p.svg"), (64, 48));
    assert!(matches!(e, Err(ModelError::OutputRefused { reason: "the trajectory is empty", .. })), "{e:?}");
}
