//! The JIT backend against the interpreter backend of `poincare-model`: the same models and
//! closed loops give the same trajectories, step for step.

use poincare_cas::{Expr, Matrix};
use poincare_jit::{ClosedLoop, CompiledModel};
use poincare_model::{
    ClosedLoopSpec, InterpretedClosedLoop, InterpretedModel, MassBlock, Method, OdeModel, OdeSystem,
    SolverOptions, Trajectory, simulate,
};

fn run(sys: &mut dyn OdeSystem, method: Method, x0: &[f64]) -> Trajectory {
    let opts = SolverOptions { rtol: 1e-8, atol: 1e-10, ..SolverOptions::default() };
    simulate(sys, method, 0.0, x0, 2.0, &opts, None).unwrap()
}

fn assert_same(a: &Trajectory, b: &Trajectory) {
    assert_eq!(a.names(), b.names());
    assert_eq!(a.times(), b.times(), "step sequences differ");
    for k in 0..a.len() {
        assert_eq!(a.state(k), b.state(k), "states differ at step {k}");
    }
    assert!(a.len() > 10, "only {} steps recorded", a.len());
}

#[test]
fn models_with_mass_blocks_and_jacobians_match_the_interpreter() {
    let [t, q, w, k, m] = ["t", "q", "w", "k", "m"].map(Expr::symbol);
    let model = OdeModel::builder(t)
        .state(q, w)
        .state(w, -k * q.sin() - Expr::float(0.1) * w + t.cos())
        .parameter(k, Some(3.0))
        .parameter(m, Some(2.0))
        .mass_block(MassBlock::new(1, Matrix::from_rows(vec![vec![m + q.cos().powi(2)]]).unwrap()))
        .build()
        .unwrap();
    let p = model.parameter_values(&[]).unwrap();
    let mut jit = CompiledModel::new(&model, false).unwrap().bind(&[], &p).unwrap();
    let mut interp = InterpretedModel::new(&model, false).unwrap().bind(&[], &p).unwrap();
    assert_same(&run(&mut jit, Method::Dopri5, &[1.0, 0.0]), &run(&mut interp, Method::Dopri5, &[1.0, 0.0]));

    let stiff = OdeModel::builder(t).state(q, -Expr::float(1e4) * (q - t.sin())).build().unwrap();
    let mut jit = CompiledModel::new(&stiff, true).unwrap().bind(&[], &[]).unwrap();
    let mut interp = InterpretedModel::new(&stiff, true).unwrap().bind(&[], &[]).unwrap();
    assert_same(
        &run(&mut jit, Method::Rosenbrock23, &[1.0]),
        &run(&mut interp, Method::Rosenbrock23, &[1.0]),
    );
}

#[test]
fn closed_loops_match_the_interpreter() {
    // x' = a x + u1 + 2 u2, regulated by v = -x with the estimate of `a` adapting.
    let [t, x, ah, u1, u2, a] = ["t", "x", "ah", "u1", "u2", "a"].map(Expr::symbol);
    let spec = ClosedLoopSpec {
        time: t,
        states: vec![x],
        estimates: vec![ah],
        inputs: vec![u1, u2],
        parameters: vec![(a, 0.5)],
        plant: vec![a * x + u1 + Expr::float(2.0) * u2],
        decoupling: Matrix::row(&[Expr::one(), Expr::float(2.0)]),
        drift: vec![ah * x],
        reference: vec![-x],
        update: vec![x.powi(2)],
    };
    let mut jit = ClosedLoop::new(&spec).unwrap();
    let mut interp = InterpretedClosedLoop::new(&spec).unwrap();
    assert_same(&run(&mut jit, Method::Dopri5, &[1.0, 0.0]), &run(&mut interp, Method::Dopri5, &[1.0, 0.0]));
}
