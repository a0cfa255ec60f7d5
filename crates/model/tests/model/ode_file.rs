//! ODE model files read by `OdeFile`: a falling ball against its closed form, a mass block, the
//! inputs held as parameters, and one test for each way a file is refused.

use poincare_cas::Expr;
use poincare_model::{InterpretedModel, Method, ModelError, OdeFile, OdeFileError, SolverOptions, simulate};

const BALL: &str = r#"
name = "ball"
time = "tau"
[[state]]
name = "h"
initial = 10.0
rhs = "v"
[[state]]
name = "v"
initial = 0.0
rhs = "-g + u"
[parameters]
g = 9.81
[inputs]
u = 1
[simulate]
tf = 1.0
stop_when = "h"
"#;

fn err(text: &str) -> OdeFileError {
    OdeFile::parse(text).unwrap_err()
}

/// A state `x` with the right-hand side `rhs`, and `rest` appended.
fn one_state(rhs: &str, rest: &str) -> String {
    format!("[[state]]\nname = \"x\"\ninitial = 1.0\nrhs = \"{rhs}\"\n{rest}")
}

#[test]
fn the_ball_falls_as_its_closed_form() {
    let file = OdeFile::parse(BALL).unwrap();
    let model = file.model();
    assert_eq!(model.name(), "ball");
    assert_eq!(model.time(), Expr::symbol("tau"));
    assert_eq!(model.states(), &[Expr::symbol("h"), Expr::symbol("v")]);
    assert_eq!(model.inputs(), &[Expr::symbol("u")]);
    assert_eq!(file.inputs(), &[1.0]);
    assert_eq!(file.simulate()["stop_when"].as_str(), Some("h"));
    let theta = model.parameter_values(&[]).unwrap();
    let x0 = model.initial_state(&[]).unwrap();
    let mut sys = InterpretedModel::new(model, false).unwrap().bind(file.inputs(), &theta).unwrap();
    let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &x0, 1.0, &opts, None).unwrap();
    let (_, x) = tr.last().unwrap();
    // h = 10 − (g − u) t²/2 at t = 1.
    assert!((x[0] - (10.0 - (9.81 - 1.0) / 2.0)).abs() < 1e-9, "{x:?}");
    assert!((x[1] + (9.81 - 1.0)).abs() < 1e-9, "{x:?}");
}

#[test]
fn constant_inputs_become_parameters_after_the_file_s() {
    let file = OdeFile::parse(BALL).unwrap();
    let m = file.with_constant_inputs(&[]).unwrap();
    assert!(m.inputs().is_empty());
    assert_eq!(m.parameters(), &[Expr::symbol("g"), Expr::symbol("u")]);
    assert_eq!(m.parameter_defaults(), &[Some(9.81), Some(1.0)]);
    assert_eq!(m.initial_values(), file.model().initial_values());
    assert_eq!(m.rhs(), file.model().rhs());
    let m = file.with_constant_inputs(&[("u", 2.0), ("g", 10.0)]).unwrap();
    assert_eq!(m.parameter_defaults(), &[Some(10.0), Some(2.0)]);
    let e = file.with_constant_inputs(&[("h", 1.0)]).unwrap_err();
    assert_eq!(e, ModelError::NotDeclared { name: "h".into(), role: "parameter or input" });
}

#[test]
fn a_mass_block_starts_at_its_state() {
    let text = "[[state]]\nname = \"a\"\ninitial = 0\nrhs = \"1\"\n[[state]]\nname = \"b\"\ninitial = 0\n\
                rhs = \"2\"\n[mass]\nfirst = \"b\"\nmatrix = [[\"m\"]]\n[parameters]\nm = 4\n";
    let file = OdeFile::parse(text).unwrap();
    let mass = file.model().mass().unwrap();
    assert_eq!(mass.range(), 1..2);
    assert_eq!(mass.matrix()[(0, 0)], Expr::symbol("m"));
    assert!(file.simulate().is_empty());
}

#[test]
fn a_file_that_cannot_be_read_is_named() {
    let path = std::path::Path::new("/nonexistent/ball.toml");
    let e = OdeFile::read(path).unwrap_err();
    assert!(matches!(&e, OdeFileError::Io { path: p, .. } if p == path), "{e:?}");
    assert!(e.to_string().starts_with("/nonexistent/ball.toml: "), "{e}");
}

#[test]
fn text_that_is_no_toml_gives_line_and_column() {
    let e = err("name = \"x\"\n[[state]\n");
    let OdeFileError::Toml { line, column, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*line, *column), (Some(2), Some(9)), "{e}");
    assert!(e.to_string().starts_with("line 2, column 9: "), "{e}");
}

#[test]
fn an_unknown_key_is_named_with_its_line() {
    let e = err(&one_state("1", "[simulate]\ntf = 1\n[solver]\nrtol = 1\n"));
    let OdeFileError::Toml { line, source, .. } = &e else { panic!("{e:?}") };
    assert_eq!(*line, Some(7), "{e}");
    assert!(source.message().contains("unknown field `solver`"), "{e}");
    let e = err("[[state]]\nname = \"x\"\ninitial = 1.0\nrhs = \"1\"\nrhss = \"2\"\n");
    assert!(e.to_string().starts_with("line 5, column 1: unknown field `rhss`"), "{e}");
}

#[test]
fn a_file_without_states_is_refused() {
    assert!(matches!(err("name = \"empty\"\n[parameters]\ng = 1\n"), OdeFileError::NoStates));
}

#[test]
fn names_must_be_plain_names() {
    let e = err(&one_state("1", "").replace("name = \"x\"", "name = \"2*x\""));
    assert!(matches!(&e, OdeFileError::NotAName { role: "state name", name } if name == "2*x"), "{e:?}");
    assert_eq!(e.to_string(), "`2*x`: state name must be a plain name");
    let e = err(&format!("time = \"sin(s)\"\n{}", one_state("1", "")));
    assert!(matches!(&e, OdeFileError::NotAName { role: "time", .. }), "{e:?}");
    let e = err(&one_state("1", "[parameters]\n\"k+1\" = 2\n"));
    assert!(matches!(&e, OdeFileError::NotAName { role: "parameter name", name } if name == "k+1"), "{e:?}");
    let e = err(&one_state("1", "[inputs]\n\"u*2\" = 2\n"));
    assert!(matches!(&e, OdeFileError::NotAName { role: "input name", .. }), "{e:?}");
    let e = err(&one_state("1", "[inputs]\n\"u(\" = 2\n"));
    assert!(matches!(&e, OdeFileError::NameSyntax { role: "input name", name, .. } if name == "u("), "{e:?}");
    assert!(e.to_string().starts_with("input name: "), "{e}");
}

#[test]
fn a_rhs_that_does_not_parse_names_its_state() {
    let e = err(&one_state("x +* 2", ""));
    assert!(matches!(&e, OdeFileError::Rhs { state, .. } if state == "x"), "{e:?}");
    assert!(e.to_string().starts_with("rhs of x: "), "{e}");
}

#[test]
fn mass_errors_name_the_entry_or_the_state() {
    let e = err(&one_state("1", "[mass]\nfirst = \"x\"\nmatrix = [[\"1 +\"]]\n"));
    assert!(matches!(&e, OdeFileError::MassEntry { row: 1, column: 1, .. }), "{e:?}");
    assert!(e.to_string().starts_with("mass matrix entry (row 1, column 1): "), "{e}");
    let e = err(&one_state("1", "[mass]\nfirst = \"y\"\nmatrix = [[\"1\"]]\n"));
    assert!(matches!(&e, OdeFileError::MassFirst { name } if name == "y"), "{e:?}");
    assert_eq!(e.to_string(), "mass.first = y: not a state");
    let e = err(&one_state("1", "[mass]\nfirst = \"x\"\nmatrix = [[\"1\", \"2\"], [\"3\"]]\n"));
    assert!(matches!(&e, OdeFileError::MassMatrix { .. }), "{e:?}");
    // A block that runs past the last state is the model's error.
    let e = err(&one_state("1", "[mass]\nfirst = \"x\"\nmatrix = [[\"1\", \"0\"], [\"0\", \"1\"]]\n"));
    assert!(matches!(&e, OdeFileError::Model(ModelError::Dimension { .. })), "{e:?}");
}

#[test]
fn values_must_be_numbers() {
    let e = err(&one_state("-k*x", "[parameters]\nk = \"fast\"\n"));
    assert!(
        matches!(&e, OdeFileError::NotANumber { role: "parameter", name, found } if name == "k" && found == "\"fast\""),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "parameter k: expected a number, found `\"fast\"`");
    let e = err(&one_state("u", "[inputs]\nu = [1, 2]\n"));
    assert!(matches!(&e, OdeFileError::NotANumber { role: "input", name, .. } if name == "u"), "{e:?}");
}

#[test]
fn a_symbol_of_no_role_is_the_model_s_error() {
    let e = err(&one_state("-k*x", ""));
    assert!(
        matches!(&e, OdeFileError::Model(ModelError::UnknownSymbol { name, context }) if name == "k" && context == "rhs of x"),
        "{e:?}"
    );
}

/// A front end's reading of `[simulate]`.
#[derive(serde::Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
struct Settings {
    tf: Option<f64>,
    stop_when: Option<String>,
}

#[test]
fn simulate_read_as_the_front_end_s_type_errs_at_its_line() {
    let file = OdeFile::<Settings>::parse_with(&BALL.replace("u = 1", "u = 1.0")).unwrap();
    assert_eq!((file.simulate().tf, file.simulate().stop_when.as_deref()), (Some(1.0), Some("h")));
    assert_eq!(file.inputs(), &[1.0]);
    let e = OdeFile::<Settings>::parse_with(&BALL.replace("tf = 1.0", "tf = \"long\"")).unwrap_err();
    let OdeFileError::Toml { line, column, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*line, *column), (Some(17), Some(6)), "{e}");
    // The same text read with the table as written.
    assert!(OdeFile::parse(&BALL.replace("tf = 1.0", "tf = \"long\"")).is_ok());
    // The file's other tables are checked in the same pass.
    let e =
        OdeFile::<Settings>::parse_with(&BALL.replace("initial = 10.0", "initial = \"high\"")).unwrap_err();
    assert!(e.to_string().starts_with("line 6, column 11: invalid type: string \"high\""), "{e}");
}
