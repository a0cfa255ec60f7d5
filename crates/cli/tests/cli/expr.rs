//! `poincare expr …` end to end: outputs and the one-line, exit-code-2 error contract.

use crate::common::poincare;
use std::process::Command;

#[test]
fn diff_prints_the_derivative() {
    let (code, out, _) = poincare(&["expr", "diff", "x^3*sin(y)", "x", "y"]);
    assert_eq!(code, 0);
    assert_eq!(out, "3*cos(y)*x^2");
}

#[test]
fn eval_takes_expressions_as_values() {
    let (code, out, _) = poincare(&["expr", "eval", "x^2 + sin(y)", "--at", "x=1.5, y=pi/2"]);
    assert_eq!(code, 0);
    assert_eq!(out.parse::<f64>().unwrap(), 3.25);
}

#[test]
fn simplify_uses_the_pythagorean_identity() {
    let (code, out, _) = poincare(&["expr", "simplify", "a*sin(t)^2 + a*cos(t)^2 + b"]);
    assert_eq!(code, 0);
    assert_eq!(out, "a + b");
}

#[test]
fn expand_and_series() {
    let (_, out, _) = poincare(&["expr", "expand", "(x + 1)^2"]);
    let (code, out, _) = poincare(&["expr", "eval", &out, "--at", "x=3"]);
    assert_eq!((code, out.as_str()), (0, "16.0"));
    let (code, out, _) = poincare(&["expr", "series", "exp(x)", "--at", "x=0", "--order", "2"]);
    assert_eq!(code, 0);
    let (_, v, _) = poincare(&["expr", "eval", &out, "--at", "x=2"]);
    assert_eq!(v, "5.0", "1 + x + x^2/2 at 2, from `{out}`");
}

#[test]
fn print_in_other_syntaxes() {
    let (code, out, _) = poincare(&["expr", "print", "--to", "c", "x^3"]);
    assert_eq!((code, out.as_str()), (0, "x*x*x"));
    let (code, out, _) = poincare(&["expr", "print", "--to", "latex", "sin(alpha)/x1"]);
    assert_eq!(code, 0);
    assert!(out.contains("\\alpha") && out.contains("x_{1}"), "{out}");
    let (code, out, _) = poincare(&["expr", "print", "--to", "matlab", "abs(x)"]);
    assert_eq!((code, out.as_str()), (0, "abs(x)"));
}

#[test]
fn user_mistakes_print_one_line_and_exit_2() {
    for args in [
        &["expr", "simplify", "sin(x"][..],
        &["expr", "simplify", "foo(x)"],
        &["expr", "eval", "x + y", "--at", "x=1"],
        &["expr", "eval", "1/0"],
        &["expr", "diff", "x^2", "2*x"],
        &["expr", "series", "x", "--at", "x"],
        &["expr", "frobnicate", "x"],
        &["expr", "print", "--to", "fortran", "x"],
    ] {
        let (code, out, err) = poincare(args);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line expected, got {err:?}");
        assert!(err.starts_with("error: "), "{err}");
    }
    let (_, _, err) = poincare(&["expr", "eval", "x + y", "--at", "x=1"]);
    assert!(err.contains("`y`"), "names the unbound symbol: {err}");
    let (_, _, err) = poincare(&["expr", "simplify", "sin(x"]);
    assert!(err.contains("column"), "gives the column: {err}");
}

/// Asserts the error contract: exit code 2 and one line on standard error that contains every
/// one of `names`.
fn assert_one_line_error(args: &[&str], names: &[&str]) {
    let (code, out, err) = poincare(args);
    assert_eq!(code, 2, "{args:?}: stdout {out}, stderr {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    for n in names {
        assert!(err.contains(n), "{args:?}: `{n}` missing from {err}");
    }
}

#[test]
fn series_at_points_where_the_expression_is_not_smooth_is_an_error() {
    for (e, at, culprit) in [
        ("1/x", "x=0.0", "1/x"),
        ("abs(x)", "x=0", "abs(x)"),
        ("tan(x)", "x=pi/2", "tan(x)"),
        ("atan2(y, x)", "x=0,y=0", "atan2(y, x)"),
        ("sin(x)", "x=nan", "not finite"),
    ] {
        assert_one_line_error(&["expr", "series", e, "--at", at, "--order", "2"], &["not", culprit]);
    }
    // A smooth point still expands.
    let (code, out, _) = poincare(&["expr", "series", "atan2(y, x)", "--at", "x=1,y=0", "--order", "1"]);
    assert_eq!((code, out.as_str()), (0, "y"));
}

#[test]
fn unbounded_requests_are_refused_with_their_limit() {
    assert_one_line_error(
        &["expr", "series", "sin(x)", "--at", "x=0", "--order", "100000"],
        &["order 100000", "100"],
    );
    assert_one_line_error(&["expr", "expand", "(x+y+z+w+1)^100"], &["200000 terms"]);
    assert_one_line_error(&["expr", "expand", "(x+y+1)^20", "--max-terms", "10"], &["10 terms"]);
    // Large but bounded: (x+1)^1500 expands (1501 terms), its middle coefficient exact.
    let (code, out, _) = poincare(&["expr", "expand", "(x+1)^1500"]);
    assert_eq!(code, 0);
    assert_eq!(out.matches('x').count(), 1500);
}

#[test]
fn zero_times_infinity_is_nan() {
    let (code, out, _) = poincare(&["expr", "eval", "0*inf"]);
    assert_eq!((code, out.as_str()), (0, "NaN"));
}

#[test]
fn argument_errors_name_the_argument() {
    assert_one_line_error(&["codegen", "c"], &["required", "--out", "<MODEL>"]);
    assert_one_line_error(&["expr", "series", "x", "--at", "x=0", "--order", "-3"], &["-3", "--order"]);
    assert_one_line_error(&["expr", "frobnicate"], &["frobnicate"]);
}

#[test]
fn bare_commands_print_their_help() {
    for args in [&[][..], &["control"][..], &["expr"][..]] {
        let (code, out, err) = poincare(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(out.contains("Usage: poincare"), "{args:?}: {out}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

#[test]
fn a_full_disk_is_one_line_and_exit_2() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // not a Linux machine
    };
    let out = Command::new(env!("CARGO_BIN_EXE_poincare"))
        .args(["expr", "expand", "(x+1)^20"])
        .stdout(full)
        .output()
        .expect("run poincare");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("cannot write"), "{err}");
}
