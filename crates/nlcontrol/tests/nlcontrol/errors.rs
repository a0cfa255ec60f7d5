//! Bad input gives typed errors naming the culprit.

use poincare_cas::{Expr, Matrix};
use poincare_nlcontrol::{Generic, NlError, SystemFile, make_system};

#[test]
fn non_affine_input_names_input_and_term() {
    let [x, u, v] = ["x", "u", "v"].map(Expr::symbol);
    let e = make_system()
        .states(&[x])
        .inputs(&[u, v])
        .full_f(&[x.sin() + v + x * u.powi(2)])
        .h(&[x])
        .build()
        .unwrap_err();
    assert_eq!(e, NlError::NotAffine { input: "u".into(), row: 0, term: (x * u.powi(2)).to_string() });
    assert!(e.to_string().contains("not affine in input `u`"));
}

#[test]
fn unknown_symbol_is_named_with_its_place() {
    let [x1, x2, u, k] = ["x1", "x2", "u", "k"].map(Expr::symbol);
    let e =
        make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2, -k * x1 + u]).h(&[x1]).build().unwrap_err();
    assert_eq!(e, NlError::UnknownSymbol { symbol: "k".into(), location: "f[1]".into() });
    let ok = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .constants(&[k])
        .full_f(&[x2, -k * x1 + u])
        .h(&[x1])
        .build();
    assert!(ok.is_ok());
    // An input in h is not allowed either (y = h(x)).
    let e = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2, u]).h(&[x1 + u]).build().unwrap_err();
    assert_eq!(e, NlError::UnknownSymbol { symbol: "u".into(), location: "h[0]".into() });
}

#[test]
fn dimension_mismatches_are_named() {
    let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
    let e = make_system().states(&[x1, x2]).inputs(&[u]).f(&[x2]).h(&[x1]).build().unwrap_err();
    assert_eq!(e, NlError::Dimension { what: "f".into(), expected: 2, got: 1 });
    let e = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .f(&[x2, x1])
        .g(Matrix::column(&[Expr::one()]))
        .h(&[x1])
        .build()
        .unwrap_err();
    assert_eq!(e, NlError::Dimension { what: "rows of g".into(), expected: 2, got: 1 });
    let e = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .full_f(&[x2, u])
        .h(&[x1])
        .output_names(&["a", "b"])
        .build()
        .unwrap_err();
    assert_eq!(e, NlError::Dimension { what: "output names".into(), expected: 1, got: 2 });
}

#[test]
fn duplicate_and_non_symbol_declarations() {
    let [x, u] = ["x", "u"].map(Expr::symbol);
    let e = make_system().states(&[x]).inputs(&[x]).f(&[u]).h(&[x]).build().unwrap_err();
    assert_eq!(
        e,
        NlError::DuplicateSymbol { symbol: "x".into(), first: "state".into(), second: "input".into() }
    );
    let e = make_system().states(&[x + 1]).build().unwrap_err();
    assert!(matches!(e, NlError::NotASymbol { .. }));
}

#[test]
fn output_without_finite_relative_degree_is_reported() {
    // x2 is not reached by u: x1' = x1, x2' = -x2, x3' = u, y = x2.
    let x = Expr::symbols("x", 3);
    let u = Expr::symbol("u");
    let sys =
        make_system().states(&x).inputs(&[u]).full_f(&[x[0], -x[1], u]).h(&[x[1], x[2]]).build().unwrap();
    let rd = sys.vector_relative_degree(&Generic::default());
    assert_eq!(rd.degrees, vec![None, Some(1)]);
    let e = sys.decoupling(&Generic::default()).unwrap_err();
    assert_eq!(e, NlError::NoRelativeDegree { output: "y1".into(), bound: 3 });
}

#[test]
fn model_file_errors_name_the_key() {
    let e = SystemFile::from_toml("states = [\"x\"]\nh = [\"x\"]\nbogus = 1").unwrap_err();
    assert!(e.to_string().contains("bogus"), "{e}");
    let file =
        SystemFile::from_toml("states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"x +* u\"]\nh = [\"x\"]")
            .unwrap();
    let e = file.system().unwrap_err();
    assert!(e.to_string().starts_with("model file: full_f[0]: parse error"), "{e}");
}
