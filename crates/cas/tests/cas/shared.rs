//! Shared output: intermediates rebuild the very expressions they came from, documents stay
//! linear in the DAG, and JSON documents read back to the same expressions.

use crate::common;

use common::{expr_with_floats, symbols};
use poincare_cas::{Expr, Shared, from_shared_json, to_shared_json};
use proptest::prelude::*;

/// `n` nested rotations: each entry uses the previous ones twice, so the printed tree doubles
/// per level while the DAG grows by a constant.
fn doubling(n: usize) -> Vec<Expr> {
    let [x, y, _] = symbols();
    let (mut a, mut b) = (x, y);
    for _ in 0..n {
        let c = x.cos() * a - x.sin() * b;
        let d = x.sin() * a + x.cos() * b;
        (a, b) = (c, d);
    }
    vec![a, b]
}

#[test]
fn documents_grow_with_the_dag_not_the_tree() {
    let exprs = doubling(40);
    let dag = Expr::dag_size_all(&exprs);
    let doc = to_shared_json(&exprs).unwrap();
    assert!(doc.len() <= 50 * dag, "{} bytes for {dag} nodes", doc.len());
    let back: Vec<Expr> = from_shared_json(&doc).unwrap();
    assert_eq!(back, exprs);
}

#[test]
fn plain_documents_and_bad_intermediates() {
    let x = symbols()[0];
    assert_eq!(from_shared_json::<Vec<Expr>>(r#"["x + 1"]"#).unwrap(), vec![x + 1]);
    let err = from_shared_json::<Vec<Expr>>(r#"{"intermediates":[["1a","x"]],"value":["x"]}"#).unwrap_err();
    assert!(err.to_string().contains("'1a'"), "{err}");
    let err =
        from_shared_json::<Vec<Expr>>(r#"{"intermediates":[["_s1","x +"]],"value":["_s1"]}"#).unwrap_err();
    assert!(err.to_string().contains("_s1"), "{err}");
}

#[test]
fn names_avoid_the_symbols_in_use() {
    let s = Expr::symbol("_s1");
    let e = (s * Expr::symbol("x") + 1).sin();
    let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    let roots = [e * 2, e * 3, e * x, e * y];
    let shared = Shared::new(&roots);
    assert_eq!(shared.intermediates[0].0, Expr::symbol("__1"));
    assert_eq!(shared.expand_all().unwrap(), roots.to_vec());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Exactly one of `a` and `-a` reads as negated, so `sin(-a)` and `-sin(a)` are one node
    /// and substituting names for subexpressions (as shared output does) and back rebuilds
    /// the same odd and even function nodes.
    #[test]
    fn odd_and_even_functions_have_one_form(a in expr_with_floats()) {
        // A NaN coefficient has no sign.
        let printed = a.to_string();
        prop_assume!(a.as_number().is_none_or(|n| !n.is_zero()));
        prop_assume!(!printed.contains("nan") && !printed.contains("inf"));
        prop_assert_ne!(a.has_negative_sign(), (-a).has_negative_sign());
        prop_assert_eq!((-a).sin(), -a.sin());
        prop_assert_eq!((-a).cos(), a.cos());
    }

    #[test]
    fn intermediates_rebuild_the_inputs(a in expr_with_floats(), b in expr_with_floats()) {
        let roots = [a * b, a + b, a, b.sin()];
        let shared = Shared::new(&roots);
        prop_assert_eq!(shared.expand_all().unwrap(), roots.to_vec());
        let doc = to_shared_json(&roots.to_vec()).unwrap();
        prop_assert_eq!(from_shared_json::<Vec<Expr>>(&doc).unwrap(), roots.to_vec());
    }
}
