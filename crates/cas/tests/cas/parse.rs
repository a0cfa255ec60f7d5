//! Parser tests: precedence, numbers, errors with their columns, and the round trip
//! `parse(print(e)) == e` on random expressions.

use crate::common;

use poincare_cas::{CasError, Expr, Node, Number, ParseOptions, parse, parse_with};
use proptest::prelude::*;

fn x() -> Expr {
    Expr::symbol("x")
}
fn y() -> Expr {
    Expr::symbol("y")
}

fn p(s: &str) -> Expr {
    match parse(s) {
        Ok(e) => e,
        Err(err) => panic!("parse({s:?}) failed: {err}"),
    }
}

fn parse_error_column(s: &str) -> usize {
    match parse(s) {
        Err(CasError::Parse { column, .. }) => column,
        other => panic!("parse({s:?}) = {other:?}, expected a parse error"),
    }
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(p("1 + 2*x"), 1 + 2 * x());
    assert_eq!(p("(1 + 2)*x"), 3 * x());
    assert_eq!(p("x - y - 1"), x() - y() - 1);
    assert_eq!(p("x/y/2"), x() / y() / 2);
    assert_eq!(p("2^3^2"), Expr::int(512));
    assert_eq!(p("x^y^2"), x().pow(y().powi(2)));
    assert_eq!(p("x**2"), x().powi(2));
    assert_eq!(p("x**y**2"), p("x^(y^2)"));
    assert_eq!(p("2*x^2"), 2 * x().powi(2));
    assert_eq!(p("x*y^-1"), x() / y());
}

#[test]
fn unary_minus_binds_looser_than_power() {
    assert_eq!(p("-x^2"), -(x().powi(2)));
    assert_eq!(p("-2^2"), Expr::int(-4));
    assert_eq!(p("(-2)^2"), Expr::int(4));
    assert_eq!(p("2^-1"), Expr::rational(1, 2).unwrap());
    assert_eq!(p("2^-x"), Expr::int(2).pow(-x()));
    assert_eq!(p("--x"), x());
    assert_eq!(p("+x"), x());
    assert_eq!(p("x*-y"), -(x() * y()));
    assert_eq!(p("1 - -x"), 1 + x());
}

#[test]
fn numbers() {
    assert_eq!(p("123456789012345678901234567890"), {
        let n: num_bigint::BigInt = "123456789012345678901234567890".parse().unwrap();
        Expr::num(Number::from_bigint(n))
    });
    assert_eq!(p("1.5e-7"), Expr::float(1.5e-7));
    assert_eq!(p("2.5"), Expr::float(2.5));
    assert_eq!(p(".5"), Expr::float(0.5));
    assert_eq!(p("3E2"), Expr::float(300.0));
    assert_eq!(p("1e+3"), Expr::float(1000.0));
    assert_eq!(p("2*E"), 2 * Expr::e());
    assert_eq!(p("-0.0").as_number().map(|n| n.to_f64().to_bits()), Some((-0.0f64).to_bits()));
    assert!(p("nan").as_number().is_some_and(|n| n.to_f64().is_nan()));
    assert_eq!(p("-inf"), Expr::float(f64::NEG_INFINITY));
    assert_eq!(p("pi"), Expr::pi());
    assert_eq!(p("2/6"), Expr::rational(1, 3).unwrap());
    for v in [0.1, 1.0 / 3.0, 6.02214076e23, -1.7976931348623157e308, 5e-324] {
        assert_eq!(p(&Expr::float(v).to_string()), Expr::float(v));
    }
}

#[test]
fn symbols_and_calls() {
    assert_eq!(p("x_1 + _a2"), Expr::symbol("x_1") + Expr::symbol("_a2"));
    assert_eq!(p("θ"), Expr::symbol("θ"));
    assert_eq!(p("sin(x)*cos(y)"), x().sin() * y().cos());
    assert_eq!(p("atan2(y, x)"), y().atan2(x()));
    assert_eq!(p("sin"), Expr::symbol("sin"));
    assert_eq!(p(" exp( x )\t"), x().exp());
}

#[test]
fn unknown_and_undefined_functions() {
    assert!(matches!(parse("f(x)"), Err(CasError::UnknownFunction { name, .. }) if name == "f"));
    let opts = ParseOptions { allow_undefined_functions: true };
    let t = Expr::symbol("t");
    assert_eq!(parse_with("f(t, x) + 1", &opts), Ok(Expr::undefined_function("f", &[t, x()]) + 1));
    assert_eq!(parse_with("g()", &opts), Ok(Expr::undefined_function("g", &[])));
    // Registered names stay registered functions.
    assert_eq!(parse_with("sin(t)", &opts), Ok(t.sin()));
}

#[test]
fn derivatives_in_printed_form() {
    let opts = ParseOptions { allow_undefined_functions: true };
    let (t, s) = (Expr::symbol("t"), Expr::symbol("s"));
    let d = Expr::derivative_node("f", &[t], &[2]);
    assert_eq!(d.to_string(), "Derivative(f(t), t, t)");
    assert_eq!(parse(&d.to_string()), Ok(d));
    let d2 = Expr::derivative_node("u", &[t, s], &[1, 2]);
    assert_eq!(parse(&d2.to_string()), Ok(d2));
    let at = Expr::derivative_node("f", &[2 * t, t], &[1, 0]);
    assert_eq!(at.to_string(), "Subs(Derivative(f(_a1, _a2), _a1), (_a1, _a2,), (2*t, t,))");
    assert_eq!(parse(&at.to_string()), Ok(at));
    let via_undef = Expr::undefined_function("f", &[t]).diff(t);
    assert_eq!(parse_with(&via_undef.to_string(), &opts), Ok(via_undef));
    assert!(matches!(parse("Derivative(f(t), s)"), Err(CasError::Parse { column: 18, .. })));
    assert!(matches!(parse("Derivative(f(t, t), t)"), Err(CasError::Parse { column: 13, .. })));
    assert!(matches!(parse("Subs(sin(x), (x,), (1,))"), Err(CasError::Parse { column: 6, .. })));
}

#[test]
fn error_columns() {
    assert_eq!(parse_error_column(""), 1);
    assert_eq!(parse_error_column("x +"), 4);
    assert_eq!(parse_error_column("x + * y"), 5);
    assert_eq!(parse_error_column("(x + 1"), 7);
    assert_eq!(parse_error_column("x + 1)"), 6);
    assert_eq!(parse_error_column("2 x"), 3);
    assert_eq!(parse_error_column("x # y"), 3);
    assert_eq!(parse_error_column("sin(x,"), 7);
    assert_eq!(parse_error_column("1 + ."), 5);
    assert_eq!(parse_error_column("2ex"), 2);
    // Columns count characters, not bytes.
    assert_eq!(parse_error_column("θ + )"), 5);
    let msg = parse("x + )").unwrap_err().to_string();
    assert_eq!(msg, "parse error at column 5: unexpected `)`");
}

#[test]
fn arity_errors() {
    assert_eq!(parse("sin(x, y)"), Err(CasError::Arity { name: "sin".into(), expected: 1, got: 2 }));
    assert_eq!(parse("atan2(x)"), Err(CasError::Arity { name: "atan2".into(), expected: 2, got: 1 }));
    assert_eq!(parse("cos()"), Err(CasError::Arity { name: "cos".into(), expected: 1, got: 0 }));
}

#[test]
fn exact_division_by_zero() {
    assert_eq!(parse("1/0"), Err(CasError::DivisionByZero { column: Some(2) }));
    assert_eq!(parse("x + 0^-1"), Err(CasError::DivisionByZero { column: Some(6) }));
    assert_eq!(parse("x/(y - y)"), Err(CasError::DivisionByZero { column: Some(2) }));
    assert_eq!(parse("1/0.0"), Ok(Expr::float(f64::INFINITY)));
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
    assert!(matches!(parse(&deep), Err(CasError::Parse { .. })));
    // Leading signs of a term are read in a loop, signs after an operator recursively.
    assert_eq!(parse(&format!("{}x", "-".repeat(100_000))), Ok(x()));
    let minus = format!("y*{}x", "-".repeat(100_000));
    assert!(matches!(parse(&minus), Err(CasError::Parse { .. })));
    let tower = vec!["x"; 100_000].join("^");
    assert!(matches!(parse(&tower), Err(CasError::Parse { .. })));
    let ok = format!("{}x{}", "(".repeat(150), ")".repeat(150));
    assert_eq!(p(&ok), x());
    let calls = format!("{}x{}", "exp(-".repeat(95), ")".repeat(95));
    assert!(parse(&calls).is_ok());
}

#[test]
fn huge_exact_powers_are_refused() {
    let too_large = |s: &str| matches!(parse(s), Err(CasError::TooLarge { .. }));
    assert!(too_large("2^99999999999"));
    assert!(too_large("(3*x)^1000000000"));
    assert!(too_large("(2^(1/2))^100000000"));
    assert!(too_large("sqrt(6*x)^100000000"));
    assert!(too_large("(2/3)^-100000000000000000000000"));
    assert_eq!(parse("x^1000000000"), Ok(x().powi(1_000_000_000)));
    assert_eq!(parse("1^99999999999999999999"), Ok(Expr::one()));
    assert_eq!(parse("(-1)^99999999999"), Ok(Expr::int(-1)));
    assert!(parse("2^1000").is_ok_and(|e| e.is_number()));
}

#[test]
fn from_str_and_serde() {
    let e: Expr = "x^2 + sin(y)".parse().unwrap();
    assert_eq!(e, x().powi(2) + y().sin());
    let json = serde_json::to_string(&e).unwrap();
    assert_eq!(json, format!("\"{e}\""));
    assert_eq!(serde_json::from_str::<Expr>(&json).unwrap(), e);
    let u: Expr = serde_json::from_str("\"u(t)\"").unwrap();
    assert_eq!(u, Expr::undefined_function("u", &[Expr::symbol("t")]));
    let err = serde_json::from_str::<Expr>("\"x +\"").unwrap_err().to_string();
    assert!(err.contains("parse error at column 4"), "{err}");
    assert!(serde_json::from_str::<Expr>("3").is_err());
}

fn has_noncanonical_nan(e: Expr) -> bool {
    Expr::postorder(&[e]).into_iter().any(|n| {
        let floats: Vec<f64> = match n.node() {
            Node::Num(Number::Float(v)) => vec![*v],
            Node::Add(c, terms) => {
                std::iter::once(c).chain(terms.iter().map(|(k, _)| k)).map(Number::to_f64).collect()
            }
            Node::Mul(c, _) => vec![c.to_f64()],
            _ => vec![],
        };
        floats.iter().any(|v| v.is_nan() && v.to_bits() != f64::NAN.to_bits())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn parse_inverts_print(e in common::expr_with_floats()) {
        // Every NaN prints as `nan`, which reads back as the one canonical NaN.
        prop_assume!(!has_noncanonical_nan(e));
        let s = e.to_string();
        prop_assert_eq!(parse(&s), Ok(e), "printed as {}", s);
    }

    #[test]
    fn parse_inverts_print_of_undefined_functions_and_derivatives(e in common::expr(), k in 1u32..3) {
        let [x, _, z] = common::symbols();
        let opts = ParseOptions { allow_undefined_functions: true };
        let d = Expr::derivative_node("f", &[e, x], &[k, 1]);
        let u = Expr::undefined_function("u", &[e, z]);
        let mixed = d * u + Expr::derivative_node("g", &[x, z], &[0, k]);
        for item in [d, u, mixed] {
            let s = item.to_string();
            prop_assert_eq!(parse_with(&s, &opts), Ok(item), "printed as {}", s);
        }
    }

    #[test]
    fn whatever_parses_prints_back_to_itself(s in "[-+*/^(),.0-9xyzEeinpst_ ]{0,40}") {
        if let Ok(e) = parse(&s) {
            prop_assume!(!has_noncanonical_nan(e));
            let printed = e.to_string();
            prop_assert_eq!(parse(&printed), Ok(e), "{:?} printed as {}", s, printed);
        }
    }
}
