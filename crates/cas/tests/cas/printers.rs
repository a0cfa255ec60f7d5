//! Printer tests: exact expected text for every printer on a fixed set of expressions, and
//! numeric agreement with `Expr::eval` of the C output (compiled with the system `cc`), of the
//! plain output read by SymPy, and of the MATLAB output run by Octave.

use crate::common;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use poincare_cas::{C_PRELUDE, CasError, Expr, to_c, to_latex, to_matlab};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

/// The point where numeric checks evaluate (away from the usual special values).
const POINT: [f64; 3] = [0.7, -1.3, 0.4];

fn sym(name: &str) -> Expr {
    Expr::symbol(name)
}

fn rat(n: i64, d: i64) -> Expr {
    Expr::rational(n, d).unwrap()
}

struct Golden {
    expr: Expr,
    c: &'static str,
    matlab: &'static str,
    latex: &'static str,
}

fn goldens() -> Vec<Golden> {
    let [x, y, _] = common::symbols();
    let t = sym("t");
    let g = |expr: Expr, c: &'static str, matlab: &'static str, latex: &'static str| Golden {
        expr,
        c,
        matlab,
        latex,
    };
    vec![
        g(
            x.powi(3) / 3 - x.abs(),
            "-fabs(x) + x*x*x/3.0",
            "-abs(x) + x^3/3",
            r"-\left|x\right| + \frac{x^{3}}{3}",
        ),
        g(
            x.powi(2) / 3 - Expr::pi() * x.sin(),
            "x*x/3.0 - 3.141592653589793*sin(x)",
            "x^2/3 - pi*sin(x)",
            r"\frac{x^{2}}{3} - \pi \sin\left(x\right)",
        ),
        g(
            sym("theta1").sin() / x.powi(2),
            "sin(theta1)/(x*x)",
            "sin(theta1)/x^2",
            r"\frac{\sin\left(\theta_{1}\right)}{x^{2}}",
        ),
        g(1 + 2 * x - 3 * y, "2.0*x - 3.0*y + 1.0", "2*x - 3*y + 1", "2 x - 3 y + 1"),
        g(-x - y, "-x - y", "-x - y", "-x - y"),
        g(x / y, "x/y", "x/y", r"\frac{x}{y}"),
        g(x.powi(-2), "1.0/(x*x)", "1/x^2", r"\frac{1}{x^{2}}"),
        g(2 * x.powi(-3) * y, "2.0*y/(x*x*x)", "2*y/x^3", r"\frac{2 y}{x^{3}}"),
        g(x / (3 * y.cos()), "x/(3.0*cos(y))", "x/(3*cos(y))", r"\frac{x}{3 \cos\left(y\right)}"),
        g(x.sqrt(), "sqrt(x)", "sqrt(x)", r"\sqrt{x}"),
        g(x.pow(rat(1, 2)), "sqrt(x)", "sqrt(x)", r"\sqrt{x}"),
        g(x.pow(rat(-1, 2)), "1.0/sqrt(x)", "1/sqrt(x)", r"\frac{1}{\sqrt{x}}"),
        g(x.pow(rat(2, 3)), "pow(x, (2.0/3.0))", "x^(2/3)", r"\left(\sqrt[3]{x}\right)^{2}"),
        g(x.pow(y), "pow(x, y)", "x^y", "x^{y}"),
        g((x + 1).powi(2), "(x + 1.0)*(x + 1.0)", "(x + 1)^2", r"\left(x + 1\right)^{2}"),
        g(
            (x + y).pow(rat(-3, 2)),
            "pow(x + y, (-3.0/2.0))",
            "1/(x + y)^(3/2)",
            r"\frac{1}{\left(\sqrt{x + y}\right)^{3}}",
        ),
        g(rat(1, 3), "(1.0/3.0)", "1/3", r"\frac{1}{3}"),
        g(rat(-5, 7) * x, "-5.0*x/7.0", "-5*x/7", r"-\frac{5 x}{7}"),
        g(-(x + y) / t.tan(), "(-x - y)/tan(t)", "(-x - y)/tan(t)", r"\frac{-x - y}{\tan\left(t\right)}"),
        g(
            x.sign() + y.atan2(x),
            "atan2(y, x) + poincare_sign(x)",
            "atan2(y, x) + sign(x)",
            r"\operatorname{atan2}\left(y, x\right) + \operatorname{sign}\left(x\right)",
        ),
        g(
            Expr::float(1.5e-7) * x + Expr::float(0.1),
            "1.5e-7*x + 0.1",
            "1.5e-7*x + 0.1",
            r"1.5 \cdot 10^{-7} x + 0.1",
        ),
        g(Expr::int(2).pow(x), "pow(2.0, x)", "2^x", "2^{x}"),
        g(Expr::int(-2).pow(x), "pow(-2.0, x)", "(-2)^x", r"\left(-2\right)^{x}"),
        g(Expr::e().pow(x) + Expr::e(), "2.718281828459045 + exp(x)", "exp(1) + exp(x)", "e + e^{x}"),
        g(
            sym("theta").cos() * sym("omega") + sym("x12") + sym("x_dot"),
            "x12 + x_dot + omega*cos(theta)",
            "x12 + x_dot + omega*cos(theta)",
            r"x_{12} + x_{\mathrm{dot}} + \omega \cos\left(\theta\right)",
        ),
        g(x.powi(2).pow(rat(1, 2)), "sqrt(x*x)", "sqrt(x^2)", r"\sqrt{x^{2}}"),
        g(x.powi(10), "x*x*x*x*x*x*x*x*x*x", "x^10", "x^{10}"),
        g(x.exp().powi(2), "exp(x)*exp(x)", "exp(x)^2", r"\exp\left(x\right)^{2}"),
        g(x.powi(100), "pow(x, 100.0)", "x^100", "x^{100}"),
        g(Expr::float(f64::NAN) * x, "NAN*x", "NaN*x", r"\mathrm{NaN} x"),
    ]
}

#[test]
fn golden_output() {
    for g in goldens() {
        assert_eq!(to_c(g.expr).as_deref(), Ok(g.c), "C of {}", g.expr);
        assert_eq!(to_matlab(g.expr).as_deref(), Ok(g.matlab), "MATLAB of {}", g.expr);
        assert_eq!(to_latex(g.expr), g.latex, "LaTeX of {}", g.expr);
    }
}

#[test]
fn unprintable_nodes_are_errors_naming_them() {
    let t = sym("t");
    let u = Expr::undefined_function("u", &[t]);
    let du = u.diff(t);
    for e in [u + 1, du * t] {
        let name = if e == u + 1 { "undefined function `u`" } else { "derivative of `u`" };
        assert_eq!(to_c(e), Err(CasError::Unprintable { target: "C", what: name.into() }));
        assert_eq!(to_matlab(e), Err(CasError::Unprintable { target: "MATLAB", what: name.into() }));
    }
    assert!(matches!(to_c(sym("θ")), Err(CasError::Unprintable { .. })));
    assert!(matches!(to_matlab(sym("_a1")), Err(CasError::Unprintable { .. })));
    assert_eq!(to_c(sym("_a1")).as_deref(), Ok("_a1"));
}

/// Random expressions (deterministic), with their value at [`POINT`]; only finite values.
fn sample(count: usize, floats: bool) -> Vec<(Expr, f64)> {
    let mut runner = TestRunner::deterministic();
    let strategy = if floats { common::expr_with_floats().boxed() } else { common::expr().boxed() };
    let mut out = Vec::new();
    while out.len() < count {
        let Ok(tree) = strategy.new_tree(&mut runner) else { continue };
        let e = tree.current();
        let v = common::eval_at(e, POINT);
        if v.is_finite() && v.abs() < 1e8 {
            out.push((e, v));
        }
    }
    out
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("poincare-printers-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compares the lines a program printed (`re` or `re im`) with the expected values.
fn compare(tool: &str, out: &str, cases: &[(Expr, f64)], printed: &[String]) {
    let lines: Vec<&str> = out.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        lines.len(),
        cases.len(),
        "{tool} printed {} values for {} cases:\n{out}",
        lines.len(),
        cases.len()
    );
    let mut bad = Vec::new();
    for ((line, (e, want)), text) in lines.iter().zip(cases).zip(printed) {
        let mut parts = line.split_whitespace().map(|w| w.parse::<f64>().unwrap_or(f64::NAN));
        let re = parts.next().unwrap_or(f64::NAN);
        let im = parts.next().unwrap_or(0.0);
        if !(common::close(re, *want, 1e-7) && im.abs() <= 1e-7 * (1.0 + want.abs())) {
            bad.push(format!("{e}\n  as {text}\n  {tool}: {line}, eval: {want:?}"));
        }
    }
    assert!(bad.is_empty(), "{} of {} disagree with eval:\n{}", bad.len(), cases.len(), bad.join("\n"));
    println!("{tool}: {} values agree with eval", cases.len());
}

#[test]
fn c_output_compiles_and_agrees_with_eval() {
    let cases = sample(1000, true);
    let printed: Vec<String> = cases.iter().map(|(e, _)| to_c(*e).unwrap()).collect();
    let mut src = String::from(C_PRELUDE);
    src.push_str("#include <stdio.h>\n\nint main(void) {\n");
    for (name, v) in common::SYMBOLS.iter().zip(POINT) {
        src.push_str(&format!("    const double {name} = {v:?};\n"));
    }
    for p in &printed {
        src.push_str(&format!("    printf(\"%.17g\\n\", (double)({p}));\n"));
    }
    src.push_str("    (void)x; (void)y; (void)z;\n    return 0;\n}\n");
    let dir = scratch_dir("c");
    let (c_file, exe) = (dir.join("check.c"), dir.join("check"));
    std::fs::write(&c_file, &src).unwrap();
    let cc = Command::new("cc")
        .args(["-std=c99", "-O1", "-Wall", "-Werror", "-o"])
        .arg(&exe)
        .arg(&c_file)
        .arg("-lm")
        .output();
    let Ok(cc) = cc else {
        poincare_testkit::missing("cc", "apt-get install gcc");
        return;
    };
    assert!(cc.status.success(), "cc failed:\n{}", String::from_utf8_lossy(&cc.stderr));
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    compare("C", &String::from_utf8_lossy(&run.stdout), &cases, &printed);
    let _ = std::fs::remove_dir_all(dir);
}

const SYMPY_SCRIPT: &str = r#"
import sys
from sympy import Symbol
from sympy.parsing.sympy_parser import parse_expr, standard_transformations, convert_xor
tr = standard_transformations + (convert_xor,)
x, y, z = Symbol('x'), Symbol('y'), Symbol('z')
point = {x: float(sys.argv[1]), y: float(sys.argv[2]), z: float(sys.argv[3])}
for line in sys.stdin:
    line = line.strip()
    if not line:
        continue
    v = complex(parse_expr(line, local_dict={'x': x, 'y': y, 'z': z}, transformations=tr).evalf(30, subs=point))
    print(repr(v.real), repr(v.imag))
"#;

#[test]
fn plain_output_agrees_with_sympy() {
    if !poincare_testkit::python_modules(&["sympy"], "pip install sympy") {
        return;
    }
    let cases = sample(400, true);
    let printed: Vec<String> = cases.iter().map(|(e, _)| e.to_string()).collect();
    let mut child = Command::new("python3")
        .arg("-c")
        .arg(SYMPY_SCRIPT)
        .args(POINT.map(|v| format!("{v:?}")))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let input = printed.join("\n") + "\n";
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "sympy failed:\n{}", String::from_utf8_lossy(&out.stderr));
    compare("SymPy", &String::from_utf8_lossy(&out.stdout), &cases, &printed);
}

#[test]
fn matlab_output_agrees_with_octave() {
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let cases = sample(400, true);
    let printed: Vec<String> = cases.iter().map(|(e, _)| to_matlab(*e).unwrap()).collect();
    let mut script = String::new();
    for (name, v) in common::SYMBOLS.iter().zip(POINT) {
        script.push_str(&format!("{name} = {v:?};\n"));
    }
    for p in &printed {
        script.push_str(&format!("v = {p}; printf(\"%.17g %.17g\\n\", real(v), imag(v));\n"));
    }
    let dir = scratch_dir("octave");
    let file = dir.join("check.m");
    std::fs::write(&file, script).unwrap();
    let out = Command::new("octave-cli").args(["--norc", "--quiet"]).arg(&file).output().unwrap();
    assert!(out.status.success(), "octave failed:\n{}", String::from_utf8_lossy(&out.stderr));
    compare("Octave", &String::from_utf8_lossy(&out.stdout), &cases, &printed);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn latex_of_derivatives_and_undefined_functions() {
    let (t, x) = (sym("t"), sym("x"));
    let cases = [
        (Expr::derivative_node("f", &[t], &[2]), r"\frac{\partial^{2}}{\partial t^{2}} f\left(t\right)"),
        (
            Expr::derivative_node("u", &[t, x], &[1, 2]),
            r"\frac{\partial^{3}}{\partial t \partial x^{2}} u\left(t, x\right)",
        ),
        (
            Expr::derivative_node("f", &[2 * t], &[1]),
            r"\left.\frac{\partial}{\partial \xi_{1}} f\left(\xi_{1}\right)\right|_{\xi_{1}=2 t}",
        ),
        (Expr::undefined_function("u", &[t]), r"u\left(t\right)"),
        (Expr::undefined_function("alpha", &[t]).powi(2), r"\alpha\left(t\right)^{2}"),
    ];
    for (e, want) in cases {
        assert_eq!(to_latex(e), want, "LaTeX of {e}");
    }
}

/// The LaTeX of a small model as a snapshot (`tests/snapshots/`), one line per expression: the
/// double pendulum's mass matrix, Coriolis and gravity terms, its energy and a derivative of it,
/// the small-angle frequency and a series, so a change in how sums, products, quotients, powers,
/// functions and names are typeset shows up as a reviewed diff.
#[test]
fn latex_of_a_double_pendulum() {
    let [th1, th2, w1, w2, m1, m2, l1, l2, g] =
        ["theta1", "theta2", "omega1", "omega2", "m1", "m2", "l1", "l2", "g"].map(sym);
    let c12 = (th1 - th2).cos();
    let s12 = (th1 - th2).sin();
    let m11 = (m1 + m2) * l1.powi(2);
    let m12 = m2 * l1 * l2 * c12;
    let m22 = m2 * l2.powi(2);
    let kinetic = rat(1, 2) * (m11 * w1.powi(2) + 2 * m12 * w1 * w2 + m22 * w2.powi(2));
    let potential = -(m1 + m2) * g * l1 * th1.cos() - m2 * g * l2 * th2.cos();
    let energy = kinetic + potential;
    let lines = [
        ("M11", m11),
        ("M12", m12),
        ("M22", m22),
        ("Cp1", m2 * l1 * l2 * s12 * w2.powi(2)),
        ("Cp2", -m2 * l1 * l2 * s12 * w1.powi(2)),
        ("F1", (m1 + m2) * g * l1 * th1.sin()),
        ("F2", m2 * g * l2 * th2.sin()),
        ("E", energy),
        ("dE/dtheta1", energy.diff(th1)),
        ("omega0", (g / l1).sqrt()),
        (
            "cos(theta1 - theta2) to order 4 at 0",
            c12.series(&[th1, th2], &[Expr::zero(), Expr::zero()], 4).unwrap(),
        ),
        ("atan2", (l2 * th2.sin()).atan2(l1 + l2 * th2.cos()) / (2 * Expr::pi())),
    ];
    let text: Vec<String> = lines.iter().map(|(name, e)| format!("{name}: {}", to_latex(*e))).collect();
    insta::assert_snapshot!(text.join("\n"));
}
