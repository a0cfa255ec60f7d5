//! A law whose decoupling matrix loses rank mid-run stops the simulation with the time, the
//! state and the trajectory so far.

use poincare_cas::{Expr, Matrix};
use poincare_model::{ClosedLoopSpec, Method, SolverOptions, simulate};
use poincare_model::{InterpretedClosedLoop, ModelError};

#[test]
fn rank_loss_during_a_run_reports_time_state_and_partial_trajectory() {
    // x' = u1 (u2 is unused) with D = diag(1, x), c = 0, v = (−x, 0): u = (−x, 0), x(t) = e^(−t), and D's
    // second singular value falls below 1e-10 of the first near t = 23 (later for the numerical solution, whose error is atol-sized).
    let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
    let spec = ClosedLoopSpec {
        time: t,
        states: vec![x],
        estimates: vec![],
        inputs: vec![u1, u2],
        parameters: vec![],
        plant: vec![u1],
        decoupling: Matrix::diagonal(&[Expr::one(), x]),
        drift: vec![Expr::zero(), Expr::zero()],
        reference: vec![-x, Expr::zero()],
        update: vec![],
    };
    for method in [Method::Dopri5, Method::Rosenbrock23] {
        let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
        let err = simulate(&mut cl, method, 0.0, &[1.0], 40.0, &SolverOptions::default(), None).unwrap_err();
        match err {
            ModelError::RhsFailed { time, state, source, partial } => {
                assert!(time > 20.0 && time < 30.0, "{method:?}: stopped at t = {time}");
                assert!(state[0] > 0.0 && state[0] < 1e-8, "{method:?}: x = {}", state[0]);
                assert!(matches!(*source, ModelError::RankDeficient { .. }), "{method:?}: {source}");
                let (t_last, x_last) = partial.last().unwrap();
                assert_eq!((t_last, x_last[0]), (time, state[0]));
            }
            other => panic!("{method:?}: expected RhsFailed, got {other}"),
        }
    }
}
