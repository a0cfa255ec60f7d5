//! The function registry with a name registered twice in this test binary: the name is refused
//! naming both registrants, every other function stays usable.

use poincare_cas::{CasError, Expr, FuncId, Function, known_functions, parse, register_function};

fn one(_: &[Expr], _: usize) -> Expr {
    Expr::one()
}

register_function!(Function::new("twice", 1, |a| a[0], one));
register_function!(Function::new("twice", 1, |a| 2.0 * a[0], one));
// A plugin that redefines a builtin.
register_function!(Function::new("cos", 1, |a| a[0], one));

#[test]
fn a_duplicate_names_both_registrants() {
    let Err(CasError::DuplicateFunction { name, registrants }) = FuncId::lookup("twice") else {
        panic!("expected a duplicate error");
    };
    let [first, second] = *registrants;
    assert_eq!(name, "twice");
    assert_eq!((first.module, second.module), ("registry", "registry"));
    assert!(first.file.ends_with("registry.rs") && first.line != second.line, "{first} {second}");
    let text = parse("twice(x)").unwrap_err().to_string();
    assert!(text.contains(&format!("registry.rs:{}", first.line)), "{text}");
    assert!(text.contains(&format!("registry.rs:{}", second.line)), "{text}");
}

#[test]
fn other_functions_stay_usable() {
    let x = Expr::symbol("x");
    assert_eq!(parse("sin(x)^2").unwrap(), x.sin().powi(2));
    // The builtin method keeps this crate's cosine; the parser refuses the ambiguous name.
    assert_eq!(x.cos().diff(x), -x.sin());
    assert!(matches!(parse("cos(x)"), Err(CasError::DuplicateFunction { .. })));
}

#[test]
fn an_unknown_name_lists_the_known_ones() {
    let Err(CasError::UnknownFunction { known, .. }) = FuncId::lookup("nope") else { panic!() };
    let listed: Vec<&str> = known.split(", ").collect();
    assert_eq!(listed, known_functions());
    assert!(listed.contains(&"twice") && listed.contains(&"atan2"), "{known}");
    assert!(listed.windows(2).all(|w| w[0] < w[1]), "{known}");
}
