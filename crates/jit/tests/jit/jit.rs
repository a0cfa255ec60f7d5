//! The JIT against the tape interpreter.

use crate::common;

use common::{random_dag, same};
use poincare_cas::{Expr, Function, Tape};
use poincare_jit::{JitEvaluator, JitFunction, JitOptions};
use poincare_model::ModelError;
use proptest::prelude::*;

fn interpret(tape: &Tape, inputs: &[f64]) -> Vec<f64> {
    let mut scratch = vec![0.0; tape.scratch_len()];
    let mut out = vec![0.0; tape.n_outputs()];
    tape.eval(inputs, &mut scratch, &mut out).unwrap();
    out
}

fn jit(f: &JitFunction, inputs: &[f64]) -> Vec<f64> {
    let mut scratch = vec![0.0; f.scratch_len()];
    let mut out = vec![0.0; f.n_outputs()];
    f.call(inputs, &mut out, &mut scratch).unwrap();
    out
}

fn assert_same(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(same(*x, *y), "output {i}: interpreter {x:e}, JIT {y:e}");
    }
}

fn leaf() -> impl Strategy<Value = Expr> {
    prop_oneof![
        Just(Expr::symbol("x")),
        Just(Expr::symbol("y")),
        Just(Expr::symbol("z")),
        (-5i64..6).prop_map(Expr::int),
        (-3.0f64..3.0).prop_map(Expr::float),
    ]
}

fn expr() -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(6, 64, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a + b),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a - b),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a * b),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a / (b * b + 1)),
            (inner.clone(), -6i64..7).prop_map(|(a, n)| a.powi(n)),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a.abs().pow(b)),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a.atan2(b)),
            inner.clone().prop_map(|a| a.sin()),
            inner.clone().prop_map(|a| a.cos()),
            inner.clone().prop_map(|a| a.tan()),
            inner.clone().prop_map(|a| a.exp()),
            inner.clone().prop_map(|a| a.abs().log()),
            inner.clone().prop_map(|a| a.abs().sqrt()),
            inner.clone().prop_map(|a| a.sign()),
            inner.clone().prop_map(|a| a.tanh().asin() + a.sinh() - a.cosh().atan()),
            inner.clone().prop_map(|a| a.tanh().acos()),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn jit_equals_interpreter_bit_for_bit(
        es in prop::collection::vec(expr(), 1..4),
        x in -4.0f64..4.0, y in -4.0f64..4.0, z in -4.0f64..4.0,
    ) {
        let vars = [Expr::symbol("x"), Expr::symbol("y"), Expr::symbol("z")];
        let tape = Tape::compile(&es, &vars).unwrap();
        let inputs = [x, y, z];
        let a = interpret(&tape, &inputs);
        for optimize in [true, false] {
            let f = JitFunction::compile_with(&tape, &JitOptions { optimize, ..JitOptions::default() }).unwrap();
            let b = jit(&f, &inputs);
            for (i, (p, q)) in a.iter().zip(&b).enumerate() {
                prop_assert!(
                    same(*p, *q),
                    "output {} of {:?} (optimize: {}): interpreter {:e}, JIT {:e}",
                    i, es[i].to_string(), optimize, p, q
                );
            }
        }
    }
}

#[test]
fn chunked_code_equals_interpreter() {
    let vars = Expr::symbols("v", 5);
    let outputs = random_dag(&vars, 3000, 37, 7);
    let tape = Tape::compile(&outputs, &vars).unwrap();
    let inputs = [0.3, -1.2, 0.7, 2.0, -0.4];
    let expected = interpret(&tape, &inputs);
    for chunk_size in [1, 7, 64, 1000, 100_000] {
        for (parallel, optimize) in [(false, true), (true, true), (false, false), (true, false)] {
            let opts = JitOptions { chunk_size, parallel, optimize };
            let f = JitFunction::compile_with(&tape, &opts).unwrap();
            assert_eq!(f.n_chunks(), tape.instrs().len().div_ceil(chunk_size));
            assert_same(&expected, &jit(&f, &inputs));
        }
    }
}

#[test]
fn tape_of_a_hundred_thousand_instructions() {
    let vars = Expr::symbols("w", 8);
    let outputs = random_dag(&vars, 110_000, 101, 11);
    let tape = Tape::compile(&outputs, &vars).unwrap();
    assert!(tape.instrs().len() >= 100_000, "only {} instructions", tape.instrs().len());
    let fs = [true, false].map(|optimize| {
        JitFunction::compile_with(&tape, &JitOptions { optimize, ..JitOptions::default() }).unwrap()
    });
    let chunks = tape.instrs().len().div_ceil(JitOptions::default().chunk_size);
    for f in &fs {
        assert!(chunks >= 6);
        assert_eq!(f.n_chunks(), chunks);
        for seed in 0..3 {
            let inputs: Vec<f64> = (0..8).map(|i| ((i * 7 + seed * 3) as f64 * 0.37).sin()).collect();
            assert_same(&interpret(&tape, &inputs), &jit(f, &inputs));
        }
    }
}

#[test]
fn large_tapes_trade_code_quality_for_compile_time() {
    let vars = Expr::symbols("w", 3);
    let small = Tape::compile(&random_dag(&vars, 200, 17, 3), &vars).unwrap();
    assert_eq!(JitOptions::for_tape(&small), JitOptions::default());
    assert!(JitOptions::default().optimize);
    let large = Tape::compile(&random_dag(&vars, 80_000, 997, 5), &vars).unwrap();
    assert!(large.instrs().len() > JitOptions::LARGE_TAPE, "only {} instructions", large.instrs().len());
    let options = JitOptions::for_tape(&large);
    assert!(!options.optimize);
    assert_eq!(options.chunk_size, JitOptions::default().chunk_size);
    let inputs = [0.2, -0.9, 1.3];
    let f = JitFunction::compile(&large).unwrap();
    assert_same(&interpret(&large, &inputs), &jit(&f, &inputs));
}

#[test]
fn outputs_that_are_inputs_constants_or_repeated() {
    let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    let outputs = [x, Expr::int(3), x * y, x * y, y];
    let tape = Tape::compile(&outputs, &[x, y]).unwrap();
    for chunk_size in [1, 2, 4096] {
        let opts = JitOptions { chunk_size, ..JitOptions::default() };
        let f = JitFunction::compile_with(&tape, &opts).unwrap();
        assert_eq!(jit(&f, &[2.0, 5.0]), vec![2.0, 3.0, 10.0, 10.0, 5.0]);
    }
}

#[test]
fn no_outputs_and_no_inputs() {
    let tape = Tape::compile(&[], &[]).unwrap();
    let f = JitFunction::compile(&tape).unwrap();
    f.call(&[], &mut [], &mut []).unwrap();
    let tape = Tape::compile(&[Expr::pi()], &[]).unwrap();
    let f = JitFunction::compile(&tape).unwrap();
    assert_eq!(jit(&f, &[]), vec![std::f64::consts::PI]);
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    let tape = Tape::compile(&[x + y; 1], &[x, y]).unwrap();
    let f = JitFunction::compile_with(&tape, &JitOptions { chunk_size: 1, ..JitOptions::default() }).unwrap();
    assert!(f.scratch_len() > 0);
    let mut out = [0.0];
    let mut scratch = vec![0.0; f.scratch_len()];
    let err = f.call(&[1.0], &mut out, &mut scratch).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 2, got: 1, .. }), "{err}");
    let err = f.call(&[1.0, 2.0], &mut [], &mut scratch).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 1, got: 0, .. }), "{err}");
    let err = f.call(&[1.0, 2.0], &mut out, &mut []).unwrap_err();
    assert!(matches!(err, ModelError::Dimension { got: 0, .. }), "{err}");
    f.call(&[1.0, 2.0], &mut out, &mut scratch).unwrap();
    assert_eq!(out[0], 3.0);
}

#[test]
fn unbound_symbols_are_reported_by_name() {
    let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    let err = JitFunction::from_exprs(&[x + y], &[x]).unwrap_err();
    assert!(err.to_string().contains('y'), "{err}");
}

fn cube_deriv(args: &[Expr], _i: usize) -> Expr {
    3 * args[0] * args[0]
}

fn hypot_deriv(args: &[Expr], i: usize) -> Expr {
    args[i] / Expr::call("jit_test_hypot", args).unwrap()
}

poincare_cas::register_function!(Function::new("jit_test_cube", 1, |a| a[0] * a[0] * a[0] + 0.5, cube_deriv));
poincare_cas::register_function!(Function::new("jit_test_hypot", 2, |a| a[0].hypot(a[1]), hypot_deriv));

#[test]
fn plugin_functions_are_called_through_their_eval() {
    let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    let e = [Expr::call("jit_test_cube", &[x]).unwrap() + Expr::call("jit_test_hypot", &[x, y]).unwrap()];
    let tape = Tape::compile(&e, &[x, y]).unwrap();
    let f = JitFunction::compile(&tape).unwrap();
    let got = jit(&f, &[2.0, 1.5]);
    assert_eq!(got[0], 8.5 + 2f64.hypot(1.5));
}

#[test]
fn functions_are_shared_between_threads() {
    let x = Expr::symbol("x");
    let mut ev = JitEvaluator::new(JitFunction::from_exprs(&[x.sin() * x], &[x]).unwrap());
    let f = ev.function().clone();
    let handles: Vec<_> = (0..2)
        .map(|k| {
            let f = f.clone();
            std::thread::spawn(move || {
                let mut out = [0.0];
                f.call(&[k as f64], &mut out, &mut []).unwrap();
                out[0]
            })
        })
        .collect();
    let results: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(results, vec![0.0, 1f64.sin()]);
    drop(f);
    let mut out = [0.0];
    ev.eval(&[2.0], &mut out).unwrap();
    assert_eq!(out[0], 2f64.sin() * 2.0);
}
