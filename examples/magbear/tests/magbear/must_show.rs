//! The benchmark's "must show" list on the closed-loop run, and agreement of the law evaluated
//! by the JIT, the interpreted tape and generated C.

use std::process::Command;

use magbear::{CONVERGED_AFTER, OUTPUT_BOUND, RunOptions, assess, design, law_outputs, simulate_bearing};
use poincare_cas::{Expr, Tape};
use poincare_codegen_c::{CodegenOptions, emit_c};
use poincare_jit::JitFunction;
use poincare_model::OdeModel;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[test]
fn closed_loop_meets_the_must_show_list() {
    let d = design().unwrap();
    let o = RunOptions::default();
    let tr = simulate_bearing(&d, &o).unwrap();
    assert_eq!(tr.last().unwrap().0, 1.0);
    let v = assess(&d, &tr, o.p).unwrap();
    assert!(v.max_output_initial > 1e-5, "the run must start away from the equilibrium");
    assert!(v.max_output_after < OUTPUT_BOUND, "max |y| after {CONVERGED_AFTER} s: {}", v.max_output_after);
    assert!(v.min_flux > 0.0, "a flux became {}", v.min_flux);
    assert!(v.max_estimate_error < 1.0, "estimates left the bounded region: {}", v.max_estimate_error);
    // The update law is bounded along the run: the estimates neither diverge nor go NaN.
    let est = tr.column("thetabar1").unwrap();
    assert!(est.iter().all(|e| e.is_finite() && (e / 1.1e4 - 1.0).abs() < 0.5));
    assert!(v.passed());
}

/// A random point `[t, x, θ̂, u]` near the equilibrium.
fn random_point(rng: &mut StdRng, n: usize) -> Vec<f64> {
    let mut a = vec![rng.random_range(0.0..1.0)];
    a.extend((0..5).map(|_| rng.random_range(-1e-4..1e-4)));
    a.extend((0..5).map(|_| rng.random_range(-1e-2..1e-2)));
    a.extend(magbear_flux().iter().map(|f| f * rng.random_range(0.9..1.1)));
    a.extend([1.0e4 * rng.random_range(0.9..1.1), 1.0e8 * rng.random_range(0.9..1.1)]);
    a.extend((0..8).map(|_| rng.random_range(-5.0..5.0)));
    assert_eq!(a.len(), n);
    a
}

fn magbear_flux() -> [f64; 8] {
    poincare_nlcontrol::models::magbear::FLUX_EQ
}

#[test]
fn jit_tape_and_generated_c_agree_on_the_law() {
    let d = design().unwrap();
    let (out, layout) = law_outputs(&d);
    let tape = Tape::compile(&out, &layout).unwrap();
    let jit = JitFunction::compile(&tape).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let points: Vec<Vec<f64>> = (0..4).map(|_| random_point(&mut rng, layout.len())).collect();
    let mut tape_vals = Vec::new();
    for a in &points {
        let (mut o1, mut o2) = (vec![0.0; out.len()], vec![0.0; out.len()]);
        tape.eval(a, &mut vec![0.0; tape.scratch_len()], &mut o1).unwrap();
        jit.call(a, &mut o2, &mut vec![0.0; jit.scratch_len()]).unwrap();
        assert_eq!(o1, o2, "JIT and tape differ");
        // And the tape agrees with direct evaluation of the expressions.
        let pt: Vec<(Expr, f64)> = layout.iter().copied().zip(a.iter().copied()).collect();
        for (k, e) in out.iter().enumerate() {
            let direct = e.eval(&pt).unwrap();
            assert!(
                (direct - o1[k]).abs() <= 1e-9 * (1.0 + direct.abs()),
                "output {k}: {direct} vs {}",
                o1[k]
            );
        }
        tape_vals.push(o1);
    }
    // Generated C: the law as the right-hand side of a model whose parameters are [x, θ̂].
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let t = layout[0];
    let n_x = d.system.n() + d.law.estimates.len();
    let mut b = OdeModel::builder(t).name("maglaw");
    let outs = Expr::symbols("law_out", out.len());
    for (s, e) in outs.iter().zip(&out) {
        b = b.state(*s, *e);
    }
    for s in &layout[1..1 + n_x] {
        b = b.parameter(*s, None);
    }
    for s in &layout[1 + n_x..] {
        b = b.input(*s);
    }
    let model = b.build().unwrap();
    let src = emit_c(&model, &CodegenOptions::new()).unwrap();
    let dir = std::env::temp_dir().join(format!("magbear_law_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c_path = src.write_to(&dir).unwrap();
    let mut harness = format!(
        "#define POINCARE_NO_MAIN\n#include \"{}\"\n#include <stdio.h>\nint main(void) {{\n",
        c_path.display()
    );
    harness.push_str(&format!("  double x[{0}] = {{0}}, dx[{0}];\n", out.len()));
    for a in &points {
        let list = |v: &[f64]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(", ");
        harness.push_str(&format!(
            "  {{ double u[] = {{{}}}; double p[] = {{{}}}; rhs({:.17e}, x, u, p, dx);\n    for (int i = 0; i < {}; i++) printf(\"%.17e\\n\", dx[i]); }}\n",
            list(&a[1 + n_x..]),
            list(&a[1..1 + n_x]),
            a[0],
            out.len()
        ));
    }
    harness.push_str("  return 0;\n}\n");
    let h_path = dir.join("harness.c");
    std::fs::write(&h_path, harness).unwrap();
    let exe = dir.join("harness");
    let status = Command::new("cc").args(["-O2", "-o"]).arg(&exe).arg(&h_path).arg("-lm").status().unwrap();
    assert!(status.success(), "cc failed");
    let stdout = String::from_utf8(Command::new(&exe).output().unwrap().stdout).unwrap();
    let c_vals: Vec<f64> = stdout.lines().map(|l| l.trim().parse().unwrap()).collect();
    assert_eq!(c_vals.len(), points.len() * out.len());
    for (k, (c, r)) in c_vals.iter().zip(tape_vals.iter().flatten()).enumerate() {
        assert!((c - r).abs() <= 1e-12 * (1.0 + r.abs()), "entry {k}: C {c} vs tape {r}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
