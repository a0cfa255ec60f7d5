//! Closed loops in generated C: compiled and run, compared with poincare's JIT closed loop on
//! the same spec; a rank loss of `D` stops the driver with its message.

use crate::loops;

use std::process::Command;

use poincare_codegen_c::{CodegenError, CodegenOptions, emit_closed_loop_c, simulate_closed_loop_c};
use poincare_model::InterpretedClosedLoop;
use poincare_model::{Method, OdeSystem, SolverOptions, simulate};

fn cc_available() -> bool {
    poincare_testkit::tool("cc", "apt-get install gcc")
}

#[test]
fn wide_law_matches_the_jit_closed_loop() {
    if !cc_available() {
        return;
    }
    let spec = loops::wide();
    let z0 = [0.4, 0.0, 0.2];
    let opts = CodegenOptions::new().rtol(1e-10).atol(1e-12).n_output(20);
    let c = simulate_closed_loop_c(&spec, &z0, 4.0, &opts).unwrap();
    assert_eq!(c.names(), ["x", "w", "ah"]);
    assert_eq!(c.len(), 21);
    let jit = loops::jit_run(&spec, &z0, 4.0, 1e-10, 1e-12);
    let (tf, last) = jit.last().unwrap();
    assert_eq!(tf, 4.0);
    let worst = loops::worst_relative(c.last().unwrap().1, last, &[1e-3; 3]);
    println!("wide law, C vs JIT at t = 4: worst relative difference {worst:e}");
    // Two adaptive Dormand-Prince runs at rtol 1e-10 on the same equations (measured: ~1e-12).
    assert!(worst < 1e-9, "C {:?} vs JIT {last:?}: {worst:e}", c.last());
    // The loop tracks sin t (the error shrinks while â adapts), and w integrates u1 - u2 (nonzero: the inputs are not split evenly).
    let e: Vec<f64> = c.rows().map(|(t, x)| x[0] - t.sin()).collect();
    assert!(e.last().unwrap().abs() < 0.25 * e[0].abs(), "tracking errors {e:?}");
    assert!(c.last().unwrap().1[1].abs() > 1e-3);
}

#[test]
fn rank_loss_stops_the_driver_with_its_message() {
    if !cc_available() {
        return;
    }
    let spec = loops::losing_rank();
    let err = simulate_closed_loop_c(&spec, &[1.5, 1.0], 2.0, &CodegenOptions::new()).unwrap_err();
    let CodegenError::RunFailed { stderr, .. } = &err else { panic!("{err}") };
    assert!(stderr.contains("rank loss"), "{stderr}");
    let at: f64 = stderr.split("at t = ").nth(1).and_then(|s| s.split(',').next()).unwrap().parse().unwrap();
    assert!((1.0..2.0).contains(&at), "{stderr}");
    // poincare's runtime refuses the same spec.
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    let opts = SolverOptions::default();
    assert!(simulate(&mut cl, Method::Dopri5, 0.0, &[1.5, 1.0], 2.0, &opts, None).is_err());
}

#[test]
fn a_law_that_reads_its_own_input_is_refused() {
    let mut spec = loops::wide();
    spec.drift[0] = spec.drift[0] + spec.inputs[0];
    let err = emit_closed_loop_c(&spec, &CodegenOptions::new()).unwrap_err();
    assert!(matches!(err, CodegenError::Cas(_)), "{err}");
    assert!(err.to_string().contains("u1"), "{err}");
    let mut spec = loops::wide();
    spec.update.clear();
    let err = emit_closed_loop_c(&spec, &CodegenOptions::new()).unwrap_err();
    assert!(matches!(err, CodegenError::Dimension { expected: 1, got: 0, .. }), "{err}");
}

/// The library interface: `closed_loop_rhs` and `closed_loop_last_input` from a harness that
/// includes the file with `POINCARE_NO_MAIN`, against the JIT's `rhs` and `last_input`.
#[test]
fn library_rhs_and_last_input_match_the_jit() {
    if !cc_available() {
        return;
    }
    let spec = loops::wide();
    let src = emit_closed_loop_c(&spec, &CodegenOptions::new()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    src.write_to(dir.path()).unwrap();
    let z = [0.3, -0.2, 0.9];
    let harness = format!(
        "#define POINCARE_NO_MAIN\n#include \"closed_loop.c\"\n\
         int main(void) {{\n  double z[] = {{{}}}, p[] = {{0.7, 3.0, 2.0, 0.1}}, dz[3];\n  \
         int i, st = closed_loop_rhs(0.5, z, p, dz);\n  const double *u = closed_loop_last_input();\n  \
         if (st != CLOSED_LOOP_OK) return 1;\n  \
         for (i = 0; i < 3; ++i) printf(\"%.17g\\n\", dz[i]);\n  \
         for (i = 0; i < 2; ++i) printf(\"%.17g\\n\", u[i]);\n  return 0;\n}}\n",
        z.map(|v| format!("{v:e}")).join(", ")
    );
    std::fs::write(dir.path().join("harness.c"), harness).unwrap();
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Werror", "harness.c", "-o", "harness", "-lm"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(dir.path().join("harness")).output().unwrap();
    assert!(run.status.success());
    let got: Vec<f64> =
        String::from_utf8_lossy(&run.stdout).split_whitespace().map(|v| v.parse().unwrap()).collect();
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    let mut dz = [0.0; 3];
    cl.rhs(0.5, &z, &mut dz).unwrap();
    let want: Vec<f64> = dz.iter().chain(cl.last_input()).copied().collect();
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-13 * (1.0 + w.abs()), "C {got:?} vs JIT {want:?}");
    }
    assert_eq!(got.len(), 5);
}

#[test]
fn magnetic_bearing_closed_loop_matches_the_jit() {
    if !cc_available() {
        return;
    }
    let p = 1.0e4;
    let spec = loops::magbear(p);
    let z0 = loops::magbear_z0(p);
    let tf = 5e-3;
    let opts = CodegenOptions::new().rtol(1e-9).atol(1e-13).n_output(5);
    let c = simulate_closed_loop_c(&spec, &z0, tf, &opts).unwrap();
    let jit = loops::jit_run(&spec, &z0, tf, 1e-9, 1e-13);
    let (_, last) = jit.last().unwrap();
    let got = c.last().unwrap().1;
    // Scales: gaps 1e-4, rates 1e-1, fluxes and estimates by their own size.
    let mut scale = vec![1e-4; 5];
    scale.extend([1e-1; 5]);
    scale.extend(z0[10..].iter().map(|v| 1e-3 * v.abs()));
    let worst = loops::worst_relative(got, last, &scale);
    println!("magnetic bearing, C vs JIT at t = {tf}: worst relative difference {worst:e}");
    assert!(worst < 1e-8, "C {got:?}\nJIT {last:?}\nworst {worst:e}");
    // Triple poles at -1000: after 5 ms the gaps are below a fifth of the largest initial one.
    assert!(got[..5].iter().all(|g| g.abs() < 0.2 * 8e-5), "{got:?}");
}

/// More rows than inputs: the least-squares branch `u = (DᵀD)⁻¹Dᵀ(v − c)`, against the JIT's QR.
#[test]
fn tall_law_matches_the_jit_least_squares() {
    if !cc_available() {
        return;
    }
    let [t, x, u] = ["t", "x", "u"].map(poincare_cas::Expr::symbol);
    let spec = poincare_model::ClosedLoopSpec {
        time: t,
        states: vec![x],
        estimates: vec![],
        inputs: vec![u],
        parameters: vec![],
        plant: vec![u],
        decoupling: poincare_cas::Matrix::from_rows(vec![vec![1 + x * x], vec![x.cos()]]).unwrap(),
        drift: vec![poincare_cas::Expr::zero(), x],
        reference: vec![-x, t.sin()],
        update: vec![],
    };
    let opts = CodegenOptions::new().rtol(1e-10).atol(1e-12).n_output(4);
    let c = simulate_closed_loop_c(&spec, &[0.8], 2.0, &opts).unwrap();
    let jit = loops::jit_run(&spec, &[0.8], 2.0, 1e-10, 1e-12);
    let worst = loops::worst_relative(c.last().unwrap().1, jit.last().unwrap().1, &[1e-3]);
    assert!(worst < 1e-9, "C {:?} vs JIT {:?}: {worst:e}", c.last(), jit.last());
}

/// A row negligible against the others (1e-12 of the longest) is a rank loss for both the C
/// solve and the JIT's, although it is not parallel to any other row.
#[test]
fn a_negligible_row_is_a_rank_loss_for_both() {
    if !cc_available() {
        return;
    }
    let mut spec = loops::losing_rank();
    let one = poincare_cas::Expr::one;
    spec.decoupling = poincare_cas::Matrix::from_rows(vec![
        vec![one(), poincare_cas::Expr::zero()],
        vec![poincare_cas::Expr::zero(), poincare_cas::Expr::float(1e-12)],
    ])
    .unwrap();
    let err = simulate_closed_loop_c(&spec, &[1.5, 1.0], 1.0, &CodegenOptions::new()).unwrap_err();
    assert!(err.to_string().contains("rank loss"), "{err}");
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    assert!(cl.rhs(0.0, &[1.5, 1.0], &mut [0.0; 2]).is_err());
    // 1e-8 of the longest row is still full rank for both.
    spec.decoupling = poincare_cas::Matrix::from_rows(vec![
        vec![one(), poincare_cas::Expr::zero()],
        vec![poincare_cas::Expr::zero(), poincare_cas::Expr::float(1e-8)],
    ])
    .unwrap();
    simulate_closed_loop_c(&spec, &[1.5, 1.0], 1e-3, &CodegenOptions::new()).unwrap();
    InterpretedClosedLoop::new(&spec).unwrap().rhs(0.0, &[1.5, 1.0], &mut [0.0; 2]).unwrap();
}
