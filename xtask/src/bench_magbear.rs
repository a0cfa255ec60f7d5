//! `cargo xtask bench-magbear`: the conical magnetic bearing of `docs/benchmarks/magbear.md`
//! in one table: symbolic derivation, size of the law, JIT compile time, closed-loop RHS per
//! call (interpreted tape, JIT, generated C), the 1 s run and the sweep of `p`, against SymPy +
//! SciPy and CasADi (peer scripts in `xtask/peers/`).

use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

use magbear::{
    Design, RunOptions, SWEEP, closed_loop, closed_loop_spec, design, initial_state, law_outputs, sweep,
};
use poincare_cas::{Expr, Tape};
use poincare_codegen_c::{CodegenOptions, emit_closed_loop_c};
use poincare_jit::JitFunction;
use poincare_model::{LeastNorm, Method, OdeSystem, SolverOptions, simulate};
use serde_json::Value;

use crate::c_timing::{TempDir, build_and_run};
use crate::peers::{peers_dir, run_python};
use crate::timing::{fmt_secs, median, median_secs};

const SYMPY_HINT: &str = "peer not installed (pip install sympy scipy numpy)";
const CASADI_HINT: &str = "peer not installed (pip install casadi numpy)";

/// Runs the benchmark and prints the table.
///
/// # Errors
/// A message when the design, compilation or simulation fails.
pub fn run() -> Result<(), String> {
    let e = |x: magbear::MagbearError| x.to_string();
    let d = design().map_err(e)?;
    let cold_derivation = d.derivation.as_secs_f64();
    let warm = median(
        &mut (0..5)
            .map(|_| design().map(|d| d.derivation.as_secs_f64()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(e)?,
    );
    let (out, _) = law_outputs(&d);
    let nodes = Expr::dag_size_all(&out);
    let bytes: usize = out.iter().map(|x| x.to_string().len()).sum();
    let pinv_bytes = pinv_estimate(&d);
    let o = RunOptions::default();
    let jit_compile = median_secs(3, || drop(closed_loop(&d, o.p)));
    let mut cl = closed_loop(&d, o.p).map_err(e)?;
    let z0 = initial_state(&d, &o).map_err(e)?;
    let mut dz = vec![0.0; z0.len()];
    let n_jit = 200_000;
    let rhs_jit = median_secs(3, || {
        for _ in 0..n_jit {
            let _ = cl.rhs(0.0, &z0, &mut dz);
        }
    }) / n_jit as f64;
    let rhs_tape = tape_rhs_per_call(&d, &z0, o.p)?;
    let rhs_c = c_rhs_per_call(&d, &z0, o.p);
    let cd_jit = cd_per_call(&d, &z0)?;
    let opts = SolverOptions { rtol: o.tol, atol: o.tol, ..SolverOptions::default() };
    simulate(&mut cl.clone(), Method::Dopri5, 0.0, &z0, o.tf, &opts, None).map_err(|x| x.to_string())?;
    let sim = median_secs(5, || {
        let mut c2 = cl.clone();
        let _ = simulate(&mut c2, Method::Dopri5, 0.0, &z0, o.tf, &opts, None);
    });
    let t = Instant::now();
    let verdicts = sweep(&d, &SWEEP, &o);
    let sweep_wall = t.elapsed().as_secs_f64();
    let passed = verdicts.iter().filter(|v| v.as_ref().is_ok_and(|v| v.passed())).count();
    let dummy = peers_dir().join("magbear_sympy.py");
    let sympy = run_python(&peers_dir().join("magbear_sympy.py"), &dummy);
    let casadi = run_python(&peers_dir().join("magbear_casadi.py"), &dummy);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "bench-magbear: conical magnetic bearing (18 states, 8 inputs, 5 outputs, θ = (p, p²)), poles −1000, Γ = 1e4"
    );
    let _ = writeln!(
        s,
        "{:<44} {:>14} {:>16} {:>14} {:>12}",
        "quantity", "poincare", "SymPy+SciPy", "CasADi", "target"
    );
    let peer = |a: &Result<Value, String>, key: &str, hint: &str| -> (String, Option<f64>) {
        match a {
            Ok(v) if v.get("missing").is_some() => (hint.into(), None),
            Ok(v) if v.get("error").is_some() => (format!("peer failed: {}", v["error"]), None),
            Ok(v) => {
                v.get(key).and_then(Value::as_f64).map_or(("-".into(), None), |x| (fmt_secs(x), Some(x)))
            }
            Err(_) => (hint.into(), None),
        }
    };
    let row = |s: &mut String, q: &str, ours: String, sp: String, cs: String, target: &str| {
        let _ = writeln!(s, "{q:<44} {ours:>14} {sp:>16} {cs:>14} {target:>12}");
    };
    let (sp_der, sp_der_v) = peer(&sympy, "derive_s", SYMPY_HINT);
    let (cs_graph, _) = peer(&casadi, "graph_s", CASADI_HINT);
    row(
        &mut s,
        "derivation of the design (cold / warm)",
        format!("{} / {}", fmt_secs(cold_derivation), fmt_secs(warm)),
        sp_der,
        cs_graph + " (c, D)",
        "< 100 ms",
    );
    row(
        &mut s,
        "law DAG nodes / printed bytes",
        format!("{nodes} / {bytes}"),
        "-".into(),
        peer_nodes(&casadi),
        "",
    );
    row(
        &mut s,
        "symbolic pseudoinverse law, printed (est.)",
        format!("{:.1} MB", pinv_bytes / 1e6),
        "-".into(),
        "-".into(),
        "seed 16 MB",
    );
    let (sp_lam, sp_lam_v) = peer(&sympy, "lambdify_s", SYMPY_HINT);
    let (cs_cc, _) = peer(&casadi, "cc_s", CASADI_HINT);
    row(
        &mut s,
        "compile (JIT of closed loop / lambdify / cc)",
        fmt_secs(jit_compile),
        sp_lam,
        cs_cc,
        "< 200 ms",
    );
    let (cs_cd, cs_cd_v) = peer(&casadi, "cD_call_s", CASADI_HINT);
    row(&mut s, "c and D evaluation per call (JIT / C)", fmt_secs(cd_jit), "-".into(), cs_cd, "≤ CasADi");
    let (sp_rhs, sp_rhs_v) = peer(&sympy, "rhs_s", SYMPY_HINT);
    row(&mut s, "closed-loop RHS per call: interpreted tape", fmt_secs(rhs_tape), sp_rhs, "-".into(), "");
    row(&mut s, "closed-loop RHS per call: JIT", fmt_secs(rhs_jit), "-".into(), "-".into(), "< 1 µs");
    row(
        &mut s,
        "closed-loop RHS per call: generated C -O2",
        rhs_c.as_ref().map_or_else(|m| m.clone(), |v| fmt_secs(*v)),
        "-".into(),
        "-".into(),
        "",
    );
    let (sp_sim, sp_sim_v) = peer(&sympy, "sim_s", SYMPY_HINT);
    row(&mut s, "1 s closed-loop run (RK45, tol 1e-7)", fmt_secs(sim), sp_sim, "-".into(), "< 200 ms");
    row(
        &mut s,
        &format!("sweep of p, {} values, parallel", SWEEP.len()),
        format!("{} ({passed}/{} ok)", fmt_secs(sweep_wall), SWEEP.len()),
        "-".into(),
        "-".into(),
        "",
    );
    let ours_e2e = cold_derivation + jit_compile + sim;
    let sp_e2e = match (sp_der_v, sp_lam_v, sp_sim_v) {
        (Some(a), Some(b), Some(c)) => Some(a + b + c),
        _ => None,
    };
    row(
        &mut s,
        "end to end (derive + compile + run)",
        fmt_secs(ours_e2e),
        sp_e2e.map_or("-".into(), fmt_secs),
        "-".into(),
        "≥ 50x SymPy",
    );
    let _ = writeln!(s, "ratios:");
    if let Some(x) = sp_e2e {
        let _ = writeln!(s, "  end to end: {:.0}x faster than SymPy+SciPy", x / ours_e2e);
    }
    if let Some(x) = sp_der_v {
        let _ = writeln!(s, "  derivation: {:.0}x faster than SymPy", x / cold_derivation);
    }
    if let Some(x) = sp_rhs_v {
        let _ = writeln!(s, "  closed-loop RHS: {:.0}x faster than lambdify+pinv (JIT)", x / rhs_jit);
    }
    if let Some(x) = sp_sim_v {
        let _ = writeln!(s, "  1 s run: {:.0}x faster than solve_ivp", x / sim);
    }
    if let Some(x) = cs_cd_v {
        let _ = writeln!(s, "  c and D evaluation: CasADi C / poincare JIT = {:.2}", x / cd_jit);
    }
    for (name, a) in [("SymPy+SciPy", &sympy), ("CasADi", &casadi)] {
        if let Ok(v) = a
            && let Some(ver) = v.get("version").and_then(Value::as_str)
        {
            let _ = writeln!(s, "  {name}: {ver}");
        }
    }
    print!("{s}");
    Ok(())
}

fn peer_nodes(a: &Result<Value, String>) -> String {
    a.as_ref()
        .ok()
        .and_then(|v| v.get("nodes"))
        .and_then(Value::as_u64)
        .map_or("-".into(), |n| format!("{n} (c, D)"))
}

/// Printed size of `u = Dᵀ(DDᵀ)⁻¹(v − c)` formed symbolically, estimated from the printed
/// sizes of the entries of `D` and `DDᵀ` (formed here) and the adjugate formula: each entry of
/// `(DDᵀ)⁻¹` is a 4×4 cofactor (24 products of 4 entries) over the 5×5 determinant (120
/// products of 5), each entry of the pseudoinverse a sum of 5 such products with `D`, and each
/// input a sum of 5 of those with `v − c`.
fn pinv_estimate(d: &Design) -> f64 {
    let dm = &d.law.decoupling;
    let (p, m) = (dm.rows(), dm.cols());
    let entries: Vec<Expr> = dm.as_slice().to_vec();
    let d_avg = entries.iter().map(|e| e.to_string().len()).sum::<usize>() as f64 / entries.len() as f64;
    let mut ddt = Vec::new();
    for i in 0..p {
        for k in 0..p {
            ddt.push(Expr::add_all((0..m).map(|j| dm[(i, j)] * dm[(k, j)])));
        }
    }
    let s_avg = ddt.iter().map(|e| e.to_string().len()).sum::<usize>() as f64 / ddt.len() as f64;
    let vc_avg =
        d.law.reference.iter().zip(&d.law.drift).map(|(v, c)| (*v - *c).to_string().len()).sum::<usize>()
            as f64
            / p as f64;
    let cof = 24.0 * (4.0 * s_avg + 6.0);
    let det = 120.0 * (5.0 * s_avg + 7.0);
    let inv_entry = cof + det + 6.0;
    let pinv_entry = p as f64 * (d_avg + inv_entry + 6.0);
    m as f64 * p as f64 * (pinv_entry + vc_avg + 6.0)
}

/// The closed-loop RHS by the tape interpreter: law, least-norm solve, plant and update.
fn tape_rhs_per_call(d: &Design, z0: &[f64], p: f64) -> Result<f64, String> {
    let spec = closed_loop_spec(d, p);
    let mut layout = vec![spec.time];
    layout.extend_from_slice(&spec.states);
    layout.extend_from_slice(&spec.estimates);
    layout.extend_from_slice(&spec.inputs);
    layout.push(spec.parameters[0].0);
    let mut law = spec.decoupling.as_slice().to_vec();
    law.extend_from_slice(&spec.drift);
    law.extend_from_slice(&spec.reference);
    let mut rest = spec.plant.clone();
    rest.extend_from_slice(&spec.update);
    let law_t = Tape::compile(&law, &layout).map_err(|e| e.to_string())?;
    let rest_t = Tape::compile(&rest, &layout).map_err(|e| e.to_string())?;
    let (m, nu) = (spec.decoupling.rows(), spec.decoupling.cols());
    let mut ln = LeastNorm::new(m, nu);
    let mut args = vec![0.0; layout.len()];
    args[1..1 + z0.len()].copy_from_slice(z0);
    args[layout.len() - 1] = p;
    let (mut s1, mut s2) = (vec![0.0; law_t.scratch_len()], vec![0.0; rest_t.scratch_len()]);
    let (mut lo, mut ro, mut b, mut u) =
        (vec![0.0; law.len()], vec![0.0; rest.len()], vec![0.0; m], vec![0.0; nu]);
    let n = 20_000;
    let per = median_secs(3, || {
        for _ in 0..n {
            let _ = law_t.eval(&args, &mut s1, &mut lo);
            for i in 0..m {
                b[i] = lo[m * nu + m + i] - lo[m * nu + i];
            }
            let _ = ln.solve(&lo[..m * nu], &b, &mut u);
            args[1 + z0.len()..1 + z0.len() + nu].copy_from_slice(&u);
            let _ = rest_t.eval(&args, &mut s2, &mut ro);
        }
    }) / n as f64;
    Ok(per)
}

/// `c` and `D` only (with the estimates), by the JIT.
fn cd_per_call(d: &Design, z0: &[f64]) -> Result<f64, String> {
    let mut out = d.law.drift.clone();
    out.extend_from_slice(d.law.decoupling.as_slice());
    let mut layout = d.system.x().to_vec();
    layout.extend_from_slice(&d.law.estimates);
    let f = JitFunction::from_exprs(&out, &layout).map_err(|e| e.to_string())?;
    let mut o = vec![0.0; out.len()];
    let mut scratch = vec![0.0; f.scratch_len()];
    let mut a = z0.to_vec();
    let n = 2_000_000;
    Ok(median_secs(3, || {
        for i in 0..n {
            a[0] = 1e-5 + 1e-12 * (i & 7) as f64;
            let _ = f.call(&a, &mut o, &mut scratch);
        }
    }) / n as f64)
}

/// The closed-loop RHS in generated C: the library's `closed_loop_rhs` (law tape, Cholesky
/// least-norm solve, plant and update tape) of `poincare_codegen_c::emit_closed_loop_c`,
/// timed by a loop harness compiled with `cc -O2`.
fn c_rhs_per_call(d: &Design, z0: &[f64], p: f64) -> Result<f64, String> {
    if Command::new("cc").arg("--version").output().is_err() {
        return Err("no cc".into());
    }
    let spec = closed_loop_spec(d, p);
    let src = emit_closed_loop_c(&spec, &CodegenOptions::new()).map_err(|e| e.to_string())?;
    let dir = TempDir::new("bench_magbear")?;
    let c_path = src.write_to(&dir.0).map_err(|e| e.to_string())?;
    let list =
        |v: &mut dyn Iterator<Item = &f64>| v.map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(", ");
    let params: Vec<f64> = spec.parameters.iter().map(|q| q.1).collect();
    let harness = format!(
        r#"#define _POSIX_C_SOURCE 199309L
#define POINCARE_NO_MAIN
#include "{src}"
#include <time.h>
int main(void) {{
  double z[POINCARE_NX] = {{{z}}}, par[POINCARE_NP_ALLOC] = {{{params}}}, dz[POINCARE_NX], acc = 0;
  long i, n = 200000; int status = 0; struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (i = 0; i < n; i++) {{ z[0] += 1e-15; status |= closed_loop_rhs(0.0, z, par, dz); acc += dz[5]; }}
  clock_gettime(CLOCK_MONOTONIC, &b);
  if (status != CLOSED_LOOP_OK) {{ fprintf(stderr, "%s\n", closed_loop_status_message(status)); return 1; }}
  printf("%.9e %.17e\n", ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / n, acc);
  return 0;
}}
"#,
        src = c_path.display(),
        z = list(&mut z0.iter()),
        params = list(&mut params.iter()),
    );
    let text = build_and_run(&dir, &harness)?;
    text.split_whitespace().next().and_then(|v| v.parse().ok()).ok_or_else(|| "harness gave no timing".into())
}
