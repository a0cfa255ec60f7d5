//! Bad input gives typed errors naming the culprit.

use std::error::Error;

use poincare_cas::{CasError, Expr, Matrix};
use poincare_nlcontrol::{
    Analysis, DesignOptions, Generic, JsonError, NlError, System, SystemFile, analyze, make_system,
};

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
    // The parser's error is the source, not a copy of its text.
    let NlError::Expression { key, source } = &e else { panic!("{e:?}") };
    assert_eq!(key, "full_f[0]");
    let cause = e.source().and_then(|s| s.downcast_ref::<CasError>()).expect("the parser's error");
    assert_eq!(cause, source);
    assert!(matches!(cause, CasError::Parse { .. }), "{cause:?}");
}

/// The `serde_json` error at the end of the chain of `e`.
fn json_cause(e: &NlError) -> &serde_json::Error {
    e.source().and_then(|s| s.downcast_ref::<JsonError>()).map(JsonError::get).expect("a JSON source")
}

#[test]
fn malformed_json_keeps_the_parser_error_as_its_source() {
    let e = Analysis::from_json("{\"VectorRelativeDegree\": ").unwrap_err();
    assert!(matches!(&e, NlError::Json { what, .. } if what == "the analysis"), "{e:?}");
    assert!(json_cause(&e).is_eof(), "{e}");
    assert!(e.to_string().starts_with("JSON of the analysis: EOF while parsing"), "{e}");

    let e = Analysis::from_design_json("[1, 2]").unwrap_err();
    assert!(matches!(&e, NlError::Json { what, .. } if what == "the design report"), "{e:?}");
    assert!(json_cause(&e).is_data(), "{e}");

    let e = System::from_json("{ nope").unwrap_err();
    assert!(matches!(&e, NlError::Json { what, .. } if what == "the system"), "{e:?}");
    let cause = json_cause(&e);
    assert!(cause.is_syntax() && (cause.line(), cause.column()) == (1, 3), "{cause}");
    // The error stays comparable and cloneable with its source inside.
    assert_eq!(e.clone(), e);
}

#[test]
fn the_analysis_report_keeps_why_the_zero_dynamics_are_absent() {
    let text = std::fs::read_to_string(format!(
        "{}/examples/systems/vanishing_decoupling.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let mut sys = SystemFile::from_toml(&text).unwrap().system().unwrap();
    let report = analyze(&mut sys, &DesignOptions::default(), &Generic::default());
    let why = report.zero_dynamics_error.as_ref().expect("no zero dynamics");
    assert!(matches!(why, NlError::SingularOnManifold { rank: 0, outputs: 1, .. }), "{why:?}");
    // The JSON report and the summary carry its message.
    let json: serde_json::Value = serde_json::from_str(&report.to_json().unwrap()).unwrap();
    assert_eq!(json["zero_dynamics_error"], serde_json::Value::String(why.to_string()));
    assert!(
        report.summary().contains(&format!("zero dynamics: not computed ({why})")),
        "{}",
        report.summary()
    );
}
