//! The generated C file: compiled and run, checked against closed forms and the tape
//! interpreter.

use crate::common;

use std::path::Path;
use std::process::{Command, Stdio};

use approx::assert_relative_eq;
use poincare_cas::{Expr, Function, Matrix, Tape};
use poincare_codegen_c::{CodegenError, CodegenOptions, emit_c, simulate_c};
use poincare_model::{MassBlock, OdeModel};
use rand::{Rng, SeedableRng, rngs::StdRng};

/// Compiles `src` together with a harness that reads `t x... u... p...` lines on standard
/// input and prints `rhs` (and, through the Numerical Recipes wrapper, `derivs`) with %.17g.
fn compile_harness(model: &OdeModel, opts: &CodegenOptions, dir: &Path) -> std::path::PathBuf {
    let src = emit_c(model, opts).unwrap();
    src.write_to(dir).unwrap();
    let (nx, nu, np) = (model.n_states(), model.n_inputs(), model.n_parameters());
    let harness = format!(
        r#"#define POINCARE_NO_MAIN
#include "{file}"
int main(void)
{{
    double t, x[{ax}], u[{au}], p[{ap}], dx[{ax}], y[{ax1}], dy[{ax1}];
    int i;
    for (;;) {{
        if (scanf("%lf", &t) != 1) return 0;
        for (i = 0; i < {nx}; ++i) if (scanf("%lf", &x[i]) != 1) return 1;
        for (i = 0; i < {nu}; ++i) if (scanf("%lf", &u[i]) != 1) return 1;
        for (i = 0; i < {np}; ++i) if (scanf("%lf", &p[i]) != 1) return 1;
        rhs(t, x, u, p, dx);
        poincare_derivs_bind(u, p);
        for (i = 0; i < {nx}; ++i) y[i + 1] = x[i];
        derivs(t, y, dy);
        for (i = 0; i < {nx}; ++i) printf("%.17g %.17g\n", dx[i], dy[i + 1]);
    }}
}}
"#,
        file = src.file_name,
        ax = nx.max(1),
        ax1 = nx + 1,
        au = nu.max(1),
        ap = np.max(1),
    );
    std::fs::write(dir.join("harness.c"), harness).unwrap();
    let out = Command::new("cc")
        .args(["-O2", "-Wall", "-Werror", "-std=c99", "harness.c", "-o", "harness", "-lm"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir.join("harness")
}

/// Runs the harness on the given input vectors (`[t, x, u, p]` each) and returns, per vector,
/// the pairs (rhs, derivs).
fn run_harness(exe: &Path, points: &[Vec<f64>]) -> Vec<Vec<(f64, f64)>> {
    let mut input = String::new();
    for p in points {
        // {:e} prints the shortest digits that read back as the same double.
        input.push_str(&p.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join(" "));
        input.push('\n');
    }
    let mut child = Command::new(exe).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    use std::io::Write;
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let pairs: Vec<(f64, f64)> = text
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace().map(|v| v.parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect();
    let n = pairs.len() / points.len().max(1);
    assert_eq!(n * points.len(), pairs.len(), "harness printed a partial result");
    let per_point: Vec<Vec<(f64, f64)>> = pairs.chunks(n.max(1)).map(<[_]>::to_vec).collect();
    assert_eq!(per_point.len(), points.len());
    per_point
}

fn assert_close_bits(c: f64, r: f64) {
    // The C code performs the tape's operations in the tape's order; libm may differ from
    // Rust's by an ulp on some functions, hence a tolerance of a few ulps.
    if c.is_nan() || r.is_nan() {
        assert!(c.is_nan() && r.is_nan(), "C {c} vs tape {r}");
    } else {
        assert_relative_eq!(c, r, max_relative = 1e-14, epsilon = 1e-300);
    }
}

#[test]
fn pendulum_driver_matches_small_angle_closed_form() {
    let model = common::pendulum();
    let (g, l, q0) = (9.81, 0.7, 1e-3);
    let opts = CodegenOptions::new().rtol(1e-11).atol(1e-15).n_output(50);
    let tr = simulate_c(&model, &[q0, 0.0], &[g, l], 5.0, &opts).unwrap();
    assert_eq!(tr.names(), ["q", "p"]);
    assert_eq!(tr.len(), 51);
    let w = (g / l).sqrt();
    for (t, x) in tr.rows() {
        // The small-angle solution is exact up to O(q0^3) (about 1e-10 here).
        assert!((x[0] - q0 * (w * t).cos()).abs() < 2e-9, "t={t}: q={} vs {}", x[0], q0 * (w * t).cos());
        assert!((x[1] + q0 * w * (w * t).sin()).abs() < 2e-8, "t={t}: p={}", x[1]);
    }
    assert_relative_eq!(tr.times()[50], 5.0);
}

#[test]
fn generated_rhs_matches_the_tape_interpreter_on_random_inputs() {
    let model = common::kitchen_sink();
    let tape = Tape::compile(model.rhs(), &model.input_layout()).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let points: Vec<Vec<f64>> =
        (0..200).map(|_| (0..tape.n_inputs()).map(|_| rng.random_range(-2.0..2.0)).collect()).collect();
    let mut scratch = vec![0.0; tape.scratch_len()];
    let expected: Vec<Vec<f64>> = points
        .iter()
        .map(|p| {
            let mut out = vec![0.0; tape.n_outputs()];
            tape.eval(p, &mut scratch, &mut out).unwrap();
            out
        })
        .collect();
    // Once as one function, once cut into functions of three operations sharing a buffer.
    for max_ops in [usize::MAX, 3] {
        let dir = tempfile::tempdir().unwrap();
        let opts = CodegenOptions::new().max_ops_per_function(max_ops);
        let code = emit_c(&model, &opts).unwrap().code;
        assert_eq!(code.contains("_part1("), max_ops == 3);
        let exe = compile_harness(&model, &opts, dir.path());
        let got = run_harness(&exe, &points);
        assert!(got.iter().all(|g| g.len() == model.n_states()));
        for (g, e) in got.iter().zip(&expected) {
            for (&(c, nr), &r) in g.iter().zip(e) {
                assert_close_bits(c, r);
                assert_eq!(c.to_bits(), nr.to_bits(), "derivs differs from rhs");
            }
        }
    }
}

#[test]
fn integer_powers_are_products_and_lines_stay_short() {
    let [t, x] = ["t", "x"].map(Expr::symbol);
    let model = OdeModel::builder(t).state(x, x.powi(13) + x.powi(-3)).build().unwrap();
    let code = emit_c(&model, &CodegenOptions::new()).unwrap().code;
    let body = &code[code.find("poincare_model_eval(double").unwrap()..code.find("void rhs(").unwrap()];
    assert!(!body.contains("pow"), "{body}");
    assert!(body.contains(" * "));
    assert!(code.lines().all(|l| l.len() < 200));
}

#[test]
fn mass_block_is_solved_by_lu() {
    // q' = v;  [[m1 + m2, m2 cos q], [m2 cos q, m2]] [v'; w'] = [f1; f2]  (state dependent).
    let [t, q, v, w, m1, m2] = ["t", "q", "v", "w", "m1", "m2"].map(Expr::symbol);
    let f1 = -q.sin() + w * w;
    let f2 = -(q * v).cos();
    let mm = Matrix::from_rows(vec![vec![m1 + m2, m2 * q.cos()], vec![m2 * q.cos(), m2]]).unwrap();
    let model = OdeModel::builder(t)
        .states(&[q, v, w], &[v, f1, f2])
        .parameter(m1, Some(2.0))
        .parameter(m2, Some(0.5))
        .mass_block(MassBlock::new(1, mm))
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let exe = compile_harness(&model, &CodegenOptions::new(), dir.path());
    let mut rng = StdRng::seed_from_u64(11);
    let points: Vec<Vec<f64>> = (0..50)
        .map(|_| {
            let mut p: Vec<f64> = (0..4).map(|_| rng.random_range(-2.0..2.0)).collect();
            p.extend([rng.random_range(1.0..3.0), rng.random_range(0.2..1.0)]);
            p
        })
        .collect();
    let got = run_harness(&exe, &points);
    assert!(got.iter().all(|g| g.len() == 3));
    for (p, g) in points.iter().zip(&got) {
        let (q, v, w, m1, m2) = (p[1], p[2], p[3], p[4], p[5]);
        // Cramer's rule on the 2x2 system.
        let (a, b, c, d) = (m1 + m2, m2 * q.cos(), m2 * q.cos(), m2);
        let (r1, r2) = (-q.sin() + w * w, -(q * v).cos());
        let det = a * d - b * c;
        assert_relative_eq!(g[0].0, v, max_relative = 1e-14);
        assert_relative_eq!(g[1].0, (r1 * d - b * r2) / det, max_relative = 1e-12, epsilon = 1e-14);
        assert_relative_eq!(g[2].0, (a * r2 - c * r1) / det, max_relative = 1e-12, epsilon = 1e-14);
    }
}

fn mystery_deriv(_: &[Expr], _: usize) -> Expr {
    Expr::int(0)
}

poincare_cas::register_function!(
    Function::new("mystery", 1, |a| a[0], mystery_deriv).c_name("poincare_no_such_function")
);

#[test]
fn compiler_errors_are_surfaced_with_the_compilers_message() {
    let [t, x] = ["t", "x"].map(Expr::symbol);
    let model = OdeModel::builder(t).state(x, Expr::call("mystery", &[x]).unwrap()).build().unwrap();
    let err = simulate_c(&model, &[1.0], &[], 1.0, &CodegenOptions::new()).unwrap_err();
    match &err {
        CodegenError::CompileFailed { command, stderr } => {
            assert!(command.contains("-Werror"), "{command}");
            assert!(stderr.contains("poincare_no_such_function"), "{stderr}");
        }
        other => panic!("expected a compile failure, got {other}"),
    }
    assert!(err.to_string().contains("poincare_no_such_function"));
}

#[test]
fn integration_failures_are_surfaced_with_the_programs_message() {
    // x' = x^2 from x(0) = 1 blows up at t = 1.
    let [t, x] = ["t", "x"].map(Expr::symbol);
    let model = OdeModel::builder(t).state(x, x * x).build().unwrap();
    let err = simulate_c(&model, &[1.0], &[], 2.0, &CodegenOptions::new()).unwrap_err();
    let message = err.to_string();
    match err {
        CodegenError::RunFailed { status, stderr } => {
            assert!(stderr.contains("error:"), "{stderr}");
            // The driver's exit status for an integration failure, printed as the system does.
            assert_eq!(status.code(), Some(3));
            assert!(
                message.starts_with(&format!("the compiled program exited with {status}:\n")),
                "{message}"
            );
        }
        other => panic!("expected a run failure, got {other}"),
    }
}

#[test]
fn wrong_vector_lengths_are_errors() {
    let model = common::pendulum();
    let err = simulate_c(&model, &[0.1], &[9.81, 1.0], 1.0, &CodegenOptions::new()).unwrap_err();
    assert!(matches!(err, CodegenError::Dimension { what: "initial state", expected: 2, got: 1 }));
}

#[test]
fn driver_reads_the_command_line_and_input_files() {
    let model = common::pendulum();
    let dir = tempfile::tempdir().unwrap();
    let src = emit_c(&model, &CodegenOptions::new()).unwrap();
    src.write_to(dir.path()).unwrap();
    let cc = Command::new("cc")
        .args(["-O2", "-Wall", "-Werror", "-std=c99", "pendulum.c", "-o", "pendulum", "-lm"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    std::fs::write(dir.path().join("in.txt"), "# settings\ntf=2\nn=4\np.l=2.0\n").unwrap();
    let run =
        |args: &[&str]| Command::new(dir.path().join("pendulum")).args(args).current_dir(dir.path()).output();
    let out = run(&["file=in.txt", "x.q=0.002", "rtol=1e-10", "atol=1e-14"]).unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let tr = poincare_codegen_c::read_trajectory(&text).unwrap();
    assert_eq!(tr.times(), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    let w = (9.81f64 / 2.0).sqrt();
    assert!((tr.state(4).unwrap()[0] - 0.002 * (w * 2.0).cos()).abs() < 1e-8);
    // Unknown keys and missing values exit with status 2 and say why.
    let bad = run(&["x.nope=1"]).unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("x.nope"));
    let bad = run(&["x0=1,2,3"]).unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn driver_integrates_a_mass_matrix_model() {
    // m x'' = -k x written as x' = v, [m] v' = -k x: x(t) = x0 cos(sqrt(k/m) t).
    let [t, x, v, m, k] = ["t", "x", "v", "m", "k"].map(Expr::symbol);
    let model = OdeModel::builder(t)
        .states(&[x, v], &[v, -k * x])
        .parameter(m, Some(4.0))
        .parameter(k, Some(1.0))
        .mass_block(MassBlock::new(1, Matrix::diagonal(&[m])))
        .build()
        .unwrap();
    let opts = CodegenOptions::new().rtol(1e-11).atol(1e-14).n_output(10);
    let tr = simulate_c(&model, &[0.5, 0.0], &[4.0, 9.0], 3.0, &opts).unwrap();
    for (t, row) in tr.rows() {
        assert!((row[0] - 0.5 * (1.5 * t).cos()).abs() < 1e-9, "t={t}");
    }
}

#[test]
fn a_symmetric_mass_matrix_that_is_not_positive_definite_falls_back_to_lu() {
    // M [a'; b'] = [1; 0] with M = [[1, 2], [2, 1]] (symmetric, indefinite): a' = -1/3, b' = 2/3.
    let [t, a, b] = ["t", "a", "b"].map(Expr::symbol);
    let mm =
        Matrix::from_rows(vec![vec![Expr::one(), Expr::int(2)], vec![Expr::int(2), Expr::one()]]).unwrap();
    let model = OdeModel::builder(t)
        .states(&[a, b], &[Expr::one(), Expr::zero()])
        .mass_block(MassBlock::new(0, mm))
        .build()
        .unwrap();
    let src = emit_c(&model, &CodegenOptions::new()).unwrap();
    assert!(src.code.contains("poincare_ltl_solve"), "a symmetric block is tried by L^T L first");
    let opts = CodegenOptions::new().rtol(1e-11).atol(1e-14).n_output(4);
    let tr = simulate_c(&model, &[0.0, 0.0], &[], 1.0, &opts).unwrap();
    let last = tr.last().unwrap().1;
    assert!((last[0] + 1.0 / 3.0).abs() < 1e-12 && (last[1] - 2.0 / 3.0).abs() < 1e-12, "{last:?}");
}

#[test]
fn large_tapes_are_split_into_functions_that_agree_with_the_whole() {
    // A chain of 40 coupled nonlinear oscillators: a few thousand tape operations.
    let t = Expr::symbol("t");
    let n = 40;
    let q: Vec<Expr> = (0..n).map(|i| Expr::symbol(&format!("q{i}"))).collect();
    let p: Vec<Expr> = (0..n).map(|i| Expr::symbol(&format!("p{i}"))).collect();
    let mut b = OdeModel::builder(t).name("chain");
    for i in 0..n {
        let left = if i > 0 { (q[i] - q[i - 1]).sin() } else { q[i].sin() };
        let right = if i + 1 < n { (q[i + 1] - q[i]).sin() } else { Expr::int(0) };
        b = b.state(q[i], p[i]).state(p[i], right - left - (q[i] * p[i]).cos().powi(3) * 0.01);
    }
    let model = b.build().unwrap();
    let x0: Vec<f64> = (0..2 * n).map(|i| 0.01 * (i as f64).sin()).collect();
    let opts = CodegenOptions::new().n_output(5);
    let split = opts.clone().max_ops_per_function(50);
    let code = emit_c(&model, &split).unwrap().code;
    assert!(code.matches("static void poincare_model_eval_part").count() > 5);
    let whole = simulate_c(&model, &x0, &[], 2.0, &opts).unwrap();
    let parts = simulate_c(&model, &x0, &[], 2.0, &split).unwrap();
    // Splitting changes no operation, so the trajectories agree to the last bit.
    assert_eq!(whole, parts);
}
