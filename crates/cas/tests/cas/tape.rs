//! The numeric tape against direct evaluation, its errors, and its size.
//!
//! Agreement is checked two ways: bit for bit on expressions whose lowering keeps the operation
//! order of `Expr::eval` (no coefficient other than ±1 on a product of several factors, no
//! negative numeric power inside a product), and within 1e-12 relative on all expressions at
//! points where the expression is well conditioned (the tape's divisions and shared
//! coefficient products round differently from `eval`'s `y * x^-1` and `(c*a)*b`).

use crate::common;

use common::{close, eval_at, expr, point, symbols};
use poincare_cas::{CasError, Expr, Instr, Node, Tape, TapeEvaluator, eval_all, pow_f64, powi_f64};
use proptest::prelude::*;
use rustc_hash::FxHashMap;

fn tape_at(tape: &Tape, p: &[f64]) -> Vec<f64> {
    let mut ev = TapeEvaluator::new(tape.clone());
    let mut out = vec![0.0; tape.n_outputs()];
    ev.eval(p, &mut out).unwrap();
    out
}

/// Whether the tape evaluates `e` in the same operation order as `Expr::eval`: no negative
/// numeric powers (the tape divides) and no coefficient other than ±1 on a product of several
/// factors (the tape multiplies the coefficient last).
fn same_order(e: Expr) -> bool {
    Expr::postorder(&[e]).into_iter().all(|n| match n.node() {
        Node::Mul(c, fs) => fs.len() == 1 || c.is_one() || c.is_minus_one(),
        Node::Pow(_, p) => !p.as_number().is_some_and(|k| k.is_negative()),
        _ => true,
    })
}

/// Whether `e` is well conditioned at `p`: relative input changes of 1e-14 move the value by
/// less than 1e-13 relative.
fn well_conditioned(e: Expr, p: [f64; 3]) -> bool {
    let v = eval_at(e, p);
    if !v.is_finite() {
        return false;
    }
    (0..3).all(|i| {
        [1.0 + 1e-14, 1.0 - 1e-14].iter().all(|s| {
            let mut q = p;
            q[i] *= s;
            let w = eval_at(e, q);
            w.is_finite() && (w - v).abs() <= 1e-13 * v.abs().max(1e-300)
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn bit_for_bit_where_the_order_is_the_same(e in expr(), p in point()) {
        prop_assume!(same_order(e));
        let tape = Tape::compile(&[e], &symbols()).unwrap();
        let (want, got) = (eval_at(e, p), tape_at(&tape, &p)[0]);
        prop_assert!(want == got || (want.is_nan() && got.is_nan()), "{e} at {p:?}: eval {want}, tape {got}");
    }

    #[test]
    fn within_1e_12_where_well_conditioned(e in expr(), p in point()) {
        prop_assume!(well_conditioned(e, p));
        let tape = Tape::compile(&[e], &symbols()).unwrap();
        let (want, got) = (eval_at(e, p), tape_at(&tape, &p)[0]);
        prop_assert!((want - got).abs() <= 1e-12 * want.abs(), "{e} at {p:?}: eval {want}, tape {got}");
    }

    #[test]
    fn several_outputs_share_one_tape(a in expr(), b in expr(), c in expr(), p in point()) {
        let outs = [a, b, c, a * b + c, Expr::int(3), symbols()[1]];
        let tape = Tape::compile(&outs, &symbols()).unwrap();
        let values: FxHashMap<Expr, f64> = symbols().into_iter().zip(p).collect();
        let want = eval_all(&outs, &values).unwrap();
        let got = tape_at(&tape, &p);
        for (w, g) in want.iter().zip(&got) {
            prop_assert!(!w.is_finite() || close(*w, *g, 1e-9) || !g.is_finite(), "eval {w}, tape {g}");
        }
        prop_assert_eq!(got[4], 3.0);
        prop_assert_eq!(got[5], p[1]);
    }
}

#[test]
fn powi_agrees_with_pow_f64_bit_for_bit() {
    let xs = [0.0, -0.0, 1.1, -1.7, 3.0e-3, 123.456, 1e10, f64::NAN, f64::INFINITY, -f64::INFINITY];
    for x in xs {
        for n in -64..=64 {
            let (a, b) = (powi_f64(x, n), pow_f64(x, f64::from(n)));
            assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{x}^{n}: {a} vs {b}");
        }
    }
}

#[test]
fn unbound_symbols_and_undefined_functions_are_named() {
    let [x, y, _] = symbols();
    let err = Tape::compile(&[x + y.sin()], &[x]).unwrap_err();
    assert_eq!(err, CasError::UnboundSymbol { name: "y".into() });
    let f = Expr::undefined_function("f", &[x]);
    let err = Tape::compile(&[x + f], &[x]).unwrap_err();
    assert_eq!(err, CasError::UndefinedFunction { name: "f".into() });
    let d = f.diff(x);
    assert!(matches!(Tape::compile(&[d], &[x]), Err(CasError::UndefinedFunction { name }) if name == "f"));
}

#[test]
fn any_subexpression_can_be_an_input() {
    let t = Expr::symbol("t");
    let q = Expr::undefined_function("q", &[t]);
    let e = q.powi(2) + q.sin();
    let tape = Tape::compile(&[e], &[q]).unwrap();
    let mut out = [0.0];
    TapeEvaluator::new(tape).eval(&[0.5], &mut out).unwrap();
    assert_eq!(out[0], 0.25 + 0.5f64.sin());
}

#[test]
fn wrong_lengths_are_dimension_errors() {
    let [x, y, _] = symbols();
    let tape = Tape::compile(&[x * y, x + y], &[x, y]).unwrap();
    let mut scratch = vec![0.0; tape.scratch_len()];
    let mut out = [0.0; 2];
    let dim = |r: Result<(), CasError>| matches!(r, Err(CasError::Dimension { .. }));
    assert!(dim(tape.eval(&[1.0], &mut scratch, &mut out)));
    assert!(dim(tape.eval(&[1.0, 2.0, 3.0], &mut scratch, &mut out)));
    assert!(dim(tape.eval(&[1.0, 2.0], &mut [], &mut out)));
    assert!(dim(tape.eval(&[1.0, 2.0], &mut scratch, &mut [0.0; 3])));
    assert!(tape.eval(&[1.0, 2.0], &mut scratch, &mut out).is_ok());
    assert_eq!(out, [2.0, 3.0]);
}

#[test]
fn nan_and_infinity_propagate() {
    let [x, y, _] = symbols();
    let outs = [x / y, (x - 2).sqrt(), x.log() * y, y.powi(-2), x + y];
    let tape = Tape::compile(&outs, &[x, y]).unwrap();
    let mut ev = TapeEvaluator::new(tape);
    let mut out = [0.0; 5];
    ev.eval(&[1.0, 0.0], &mut out).unwrap();
    assert_eq!(out[0], f64::INFINITY);
    assert!(out[1].is_nan());
    assert_eq!(out[2], 0.0);
    assert_eq!(out[3], f64::INFINITY);
    ev.eval(&[f64::NAN, 1.0], &mut out).unwrap();
    assert!(out.iter().enumerate().all(|(i, v)| v.is_nan() || i == 3), "{out:?}");
    ev.eval(&[-1.0, f64::INFINITY], &mut out).unwrap();
    assert!(out[2].is_nan());
    assert_eq!(out[4], f64::INFINITY);
}

#[test]
fn long_chains_reuse_few_slots() {
    let x = Expr::symbol("x");
    let mut e = x;
    for i in 0..20_000 {
        e = (e + i).sin() * x + 1;
    }
    let tape = Tape::compile(&[e], &[x]).unwrap();
    assert!(tape.instrs().len() > 60_000, "{}", tape.instrs().len());
    // Depth-first order needs 4 slots; reordering for dispatch adds at most a window (1024).
    assert!(tape.scratch_len() <= 4 + 1024, "scratch {}", tape.scratch_len());
    assert!(tape.scratch_len() * 50 < tape.instrs().len());
    let mut out = [0.0];
    TapeEvaluator::new(tape).eval(&[0.3], &mut out).unwrap();
    let mut v = 0.3f64;
    for i in 0..20_000 {
        v = (v + f64::from(i)).sin() * 0.3 + 1.0;
    }
    assert_eq!(out[0], v);
}

#[test]
fn common_subexpressions_and_coefficient_products_are_shared() {
    let [x, y, _] = symbols();
    let s = x + y;
    let tape = Tape::compile(&[s.powi(2) + s.sin()], &[x, y]).unwrap();
    // x + y, its square, sin, the sum.
    assert_eq!(tape.op_count(), 4, "{:?}", tape.instrs());
    let tape = Tape::compile(&[(3 * x * y).sin(), (-5 * x * y).cos()], &[x, y]).unwrap();
    // x*y, 3*(x*y), sin, 5*(x*y), cos (of -5xy folded to cos(5xy) on construction).
    assert_eq!(tape.op_count(), 5, "{:?}", tape.instrs());
    assert_eq!(tape.instrs().iter().filter(|i| matches!(i, Instr::Mul { .. })).count(), 3);
}

#[test]
fn quotients_are_divisions_and_signs_are_free() {
    let [x, y, z] = symbols();
    let tape = Tape::compile(&[y / x, x - y - z, 2 / (x * y)], &[x, y, z]).unwrap();
    let kinds: Vec<&Instr> = tape.instrs().iter().filter(|i| i.is_op()).collect();
    assert!(kinds.iter().all(|i| matches!(i, Instr::Div { .. } | Instr::Sub { .. } | Instr::Mul { .. })));
    assert_eq!(tape.op_count(), 5, "{:?}", tape.instrs());
    assert_eq!(tape_at(&tape, &[4.0, 2.0, 1.0]), vec![0.5, 1.0, 0.25]);
}

#[test]
fn powers_use_square_powi_and_sqrt() {
    let x = Expr::symbol("x");
    let outs =
        [x.powi(2), x.powi(5), x.powi(-3), x.sqrt(), x.pow(Expr::rational(1, 3).unwrap()), x.powi(100)];
    let tape = Tape::compile(&outs, &[x]).unwrap();
    // The instruction defining each output: the last one writing its slot.
    let ops: Vec<Instr> = tape
        .output_slots()
        .iter()
        .map(|s| *tape.instrs().iter().rev().find(|i| i.dst() == *s).unwrap())
        .collect();
    assert!(matches!(ops[0], Instr::Square { .. }));
    assert!(matches!(ops[1], Instr::Powi { n: 5, .. }));
    assert!(matches!(ops[2], Instr::Powi { n: -3, .. }));
    assert!(matches!(ops[3], Instr::Sqrt { .. }));
    assert!(matches!(ops[4], Instr::Pow { .. }));
    assert!(matches!(ops[5], Instr::Pow { .. }));
    let got = tape_at(&tape, &[1.5]);
    let want: Vec<f64> = outs.iter().map(|e| e.eval(&[(x, 1.5)]).unwrap()).collect();
    assert_eq!(got, want);
}

#[test]
fn constants_fold_and_tapes_are_self_contained() {
    let x = Expr::symbol("x");
    let tape = Tape::compile(&[Expr::pi() * 2, Expr::e().sin() + x], &[x]).unwrap();
    assert_eq!(tape.op_count(), 1);
    assert_eq!(tape.instrs().iter().filter(|i| matches!(i, Instr::Input { .. })).count(), 1);
    assert_eq!(tape_at(&tape, &[1.0]), vec![2.0 * std::f64::consts::PI, std::f64::consts::E.sin() + 1.0]);
    assert!(tape.instrs().iter().all(|i| i.dst() < tape.scratch_len() as u32));
}

#[test]
fn empty_and_unused_inputs() {
    let [x, y, _] = symbols();
    let tape = Tape::compile(&[], &[x]).unwrap();
    assert_eq!((tape.n_outputs(), tape.n_inputs()), (0, 1));
    let tape = Tape::compile(&[x.cos()], &[y, x]).unwrap();
    assert_eq!(tape.n_inputs(), 2);
    let mut out = [0.0];
    TapeEvaluator::new(tape).eval(&[f64::NAN, 0.0], &mut out).unwrap();
    assert_eq!(out[0], 1.0);
}
