//! Validation of `OdeModel`.

use poincare_cas::{Expr, Matrix};
use poincare_jit::{JitError, MassBlock, OdeModel};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

#[test]
fn unknown_symbols_are_named_with_their_place() {
    let (t, x, y, z) = (sym("t"), sym("x"), sym("y"), sym("zeta"));
    let err = OdeModel::builder(t).state(x, y).state(y, x * z).build().unwrap_err();
    assert_eq!(err, JitError::UnknownSymbol { name: "zeta".into(), context: "rhs of y".into() });
    let mass = MassBlock::new(0, Matrix::diagonal(&[z]));
    let err = OdeModel::builder(t).state(x, x).mass_block(mass).build().unwrap_err();
    assert!(
        matches!(err, JitError::UnknownSymbol { ref name, ref context } if name == "zeta" && context.contains("mass"))
    );
}

#[test]
fn duplicates_and_non_symbols_are_rejected() {
    let (t, x, k) = (sym("t"), sym("x"), sym("k"));
    let err = OdeModel::builder(t).state(x, x).parameter(x, None).build().unwrap_err();
    assert_eq!(err, JitError::DuplicateSymbol { name: "x".into(), first: "state", second: "parameter" });
    let err = OdeModel::builder(t).state(x, x).state(t, x).build().unwrap_err();
    assert!(matches!(err, JitError::DuplicateSymbol { first: "time", .. }));
    let err = OdeModel::builder(t).state(x.sin(), x).build().unwrap_err();
    assert!(matches!(err, JitError::NotASymbol { role: "state", .. }));
    let err = OdeModel::builder(t).state(x, k).input(k + 1).build().unwrap_err();
    assert!(matches!(err, JitError::NotASymbol { role: "input", .. }));
}

#[test]
fn dimensions_are_checked() {
    let (t, x, y) = (sym("t"), sym("x"), sym("y"));
    let err = OdeModel::builder(t).states(&[x, y], &[y]).build().unwrap_err();
    assert_eq!(err, JitError::Dimension { what: "right-hand sides per state".into(), expected: 2, got: 1 });
    let rect = Matrix::new(1, 2, vec![x, y]).unwrap();
    let err = OdeModel::builder(t)
        .states(&[x, y], &[y, x])
        .mass_block(MassBlock::new(0, rect))
        .build()
        .unwrap_err();
    assert!(matches!(err, JitError::Dimension { expected: 1, got: 2, .. }));
    let err = OdeModel::builder(t)
        .states(&[x, y], &[y, x])
        .mass_block(MassBlock::new(1, Matrix::identity(2)))
        .build()
        .unwrap_err();
    assert!(matches!(err, JitError::Dimension { expected: 2, got: 3, .. }));
}

#[test]
fn undefined_functions_are_rejected() {
    let (t, x) = (sym("t"), sym("x"));
    let f = Expr::undefined_function("f", &[t]);
    let err = OdeModel::builder(t).state(x, f).build().unwrap_err();
    assert!(matches!(err, JitError::UndefinedFunction { ref name, .. } if name == "f"));
}

#[test]
fn values_resolve_with_overrides() {
    let (t, x, y, a, b) = (sym("t"), sym("x"), sym("y"), sym("a"), sym("b"));
    let m = OdeModel::builder(t)
        .states(&[x, y], &[a * y, -b * x])
        .initial(y, 2.0)
        .parameter(a, Some(1.5))
        .parameter(b, None)
        .build()
        .unwrap();
    assert_eq!(m.initial_state(&[("x", 1.0)]).unwrap(), vec![1.0, 2.0]);
    assert_eq!(
        m.initial_state(&[]).unwrap_err(),
        JitError::MissingValue { name: "x".into(), role: "initial state" }
    );
    assert_eq!(m.parameter_values(&[("b", 3.0)]).unwrap(), vec![1.5, 3.0]);
    assert!(matches!(m.parameter_values(&[("c", 3.0)]), Err(JitError::NotDeclared { .. })));
    assert_eq!(m.input_layout(), vec![t, x, y, a, b]);
    assert_eq!(m.state_index("y"), Some(1));
    let err = OdeModel::builder(t).state(x, x).initial(y, 1.0).build().unwrap_err();
    assert!(matches!(err, JitError::NotDeclared { role: "state", .. }));
}
