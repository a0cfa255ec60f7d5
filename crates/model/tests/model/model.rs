//! Validation of `OdeModel`.

use poincare_cas::{Expr, Matrix};
use poincare_model::ModelError;
use poincare_model::{MassBlock, OdeModel};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

#[test]
fn unknown_symbols_are_named_with_their_place() {
    let (t, x, y, z) = (sym("t"), sym("x"), sym("y"), sym("zeta"));
    let err = OdeModel::builder(t).state(x, y).state(y, x * z).build().unwrap_err();
    assert_eq!(err, ModelError::UnknownSymbol { name: "zeta".into(), context: "rhs of y".into() });
    let mass = MassBlock::new(0, Matrix::diagonal(&[z]));
    let err = OdeModel::builder(t).state(x, x).mass_block(mass).build().unwrap_err();
    assert!(
        matches!(err, ModelError::UnknownSymbol { ref name, ref context } if name == "zeta" && context.contains("mass"))
    );
}

#[test]
fn duplicates_and_non_symbols_are_rejected() {
    let (t, x, k) = (sym("t"), sym("x"), sym("k"));
    let err = OdeModel::builder(t).state(x, x).parameter(x, None).build().unwrap_err();
    assert_eq!(err, ModelError::DuplicateSymbol { name: "x".into(), first: "state", second: "parameter" });
    let err = OdeModel::builder(t).state(x, x).state(t, x).build().unwrap_err();
    assert!(matches!(err, ModelError::DuplicateSymbol { first: "time", .. }));
    let err = OdeModel::builder(t).state(x.sin(), x).build().unwrap_err();
    assert!(matches!(err, ModelError::NotASymbol { role: "state", .. }));
    let err = OdeModel::builder(t).state(x, k).input(k + 1).build().unwrap_err();
    assert!(matches!(err, ModelError::NotASymbol { role: "input", .. }));
}

#[test]
fn dimensions_are_checked() {
    let (t, x, y) = (sym("t"), sym("x"), sym("y"));
    let err = OdeModel::builder(t).states(&[x, y], &[y]).build().unwrap_err();
    assert_eq!(err, ModelError::Dimension { what: "right-hand sides per state".into(), expected: 2, got: 1 });
    let rect = Matrix::new(1, 2, vec![x, y]).unwrap();
    let err = OdeModel::builder(t)
        .states(&[x, y], &[y, x])
        .mass_block(MassBlock::new(0, rect))
        .build()
        .unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 1, got: 2, .. }));
    let err = OdeModel::builder(t)
        .states(&[x, y], &[y, x])
        .mass_block(MassBlock::new(1, Matrix::identity(2)))
        .build()
        .unwrap_err();
    assert!(matches!(err, ModelError::Dimension { expected: 2, got: 3, .. }));
}

#[test]
fn undefined_functions_are_rejected() {
    let (t, x) = (sym("t"), sym("x"));
    let f = Expr::undefined_function("f", &[t]);
    let err = OdeModel::builder(t).state(x, f).build().unwrap_err();
    assert!(matches!(err, ModelError::UndefinedFunction { ref name, .. } if name == "f"));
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
        ModelError::MissingValue { name: "x".into(), role: "initial state" }
    );
    assert_eq!(m.parameter_values(&[("b", 3.0)]).unwrap(), vec![1.5, 3.0]);
    assert!(matches!(m.parameter_values(&[("c", 3.0)]), Err(ModelError::NotDeclared { .. })));
    assert_eq!(m.input_layout(), vec![t, x, y, a, b]);
    assert_eq!(m.state_index("y"), Some(1));
    let err = OdeModel::builder(t).state(x, x).initial(y, 1.0).build().unwrap_err();
    assert!(matches!(err, ModelError::NotDeclared { role: "state", .. }));
}

#[test]
fn symmetric_mass_blocks_are_solved_whether_or_not_positive_definite() {
    use poincare_model::InterpretedModel;
    use poincare_model::OdeSystem;
    // M [a'; b'] = [1; 0]: with M = [[2, 1], [1, 2]] (positive definite, sparse L^T L) a' = 2/3,
    // b' = -1/3; with M = [[1, 2], [2, 1]] (indefinite, LU) a' = -1/3, b' = 2/3.
    let [t, a, b] = ["t", "a", "b"].map(sym);
    for (d, o, want) in [(2, 1, [2.0 / 3.0, -1.0 / 3.0]), (1, 2, [-1.0 / 3.0, 2.0 / 3.0])] {
        let mm = Matrix::from_rows(vec![vec![Expr::int(d), Expr::int(o)], vec![Expr::int(o), Expr::int(d)]])
            .unwrap();
        let model = OdeModel::builder(t)
            .states(&[a, b], &[Expr::one(), Expr::zero()])
            .mass_block(MassBlock::new(0, mm))
            .build()
            .unwrap();
        let mut sys = InterpretedModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
        let mut dx = [0.0; 2];
        sys.rhs(0.0, &[0.0, 0.0], &mut dx).unwrap();
        assert!((dx[0] - want[0]).abs() < 1e-15 && (dx[1] - want[1]).abs() < 1e-15, "{dx:?}");
    }
}
