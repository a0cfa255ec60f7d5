//! The "derivatives of the forward dynamics" table of `cargo xtask bench-robots` (alone with
//! `--derivatives-only`): for UR5, Panda, Solo12, ANYmal C and Talos full (example-robot-data),
//! the derivation of `p'` with `∂p'/∂q`, `∂p'/∂p` and `∂p'/∂τ = M⁻¹`
//! (`forward_dynamics_derivatives`, loading the URDF included), its DAG nodes, the JIT compile
//! of all four (`CompiledDerivatives::<Jit>::new`, tangent space as Pinocchio's) and the JIT
//! per call cycling over random states, against Pinocchio's `computeABADerivatives`; the
//! inverse dynamics with `∂τ/∂q`, `∂τ/∂p` and `M` (`CompiledInverseDerivatives`) against
//! `computeRNEADerivatives`; and `aba` for reference. Pinocchio is timed in C++ by
//! `xtask/peers/pinocchio_derivatives_bench.cpp` in the same run, robot by robot.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use poincare_cas::Expr;
use poincare_jit::Jit;
use poincare_multibody::{
    CompiledDerivatives, CompiledInverseDerivatives, UrdfOptions, derivative_factors,
    forward_dynamics_derivatives, inverse_dynamics_derivatives, load_urdf,
};
use serde_json::Value;

use crate::bench_jit::ns_per_call;
use crate::bench_jit::pinocchio::random_state;
use crate::timing::{fmt_secs, load_average, machine_line};

const HINT: &str = "peer not installed (pip install pin example-robot-data; g++)";
/// Random states the derivatives cycle through.
const STATES: usize = 8;

const CASES: [(&str, &str, bool); 5] = [
    ("UR5", "ur_description/urdf/ur5_robot.urdf", false),
    ("Panda", "panda_description/urdf/panda.urdf", false),
    ("Solo12", "solo_description/robots/solo12.urdf", true),
    ("ANYmal C", "anymal_c_simple_description/urdf/anymal.urdf", true),
    ("Talos full", "talos_data/robots/talos_full_v2.urdf", true),
];

/// Pinocchio's figures for one robot.
struct Pin {
    nv: usize,
    aba_ns: f64,
    aba_d_ns: f64,
    rnea_d_ns: f64,
}

/// One measured row.
struct Row {
    name: &'static str,
    dof: usize,
    derive_s: f64,
    nodes: usize,
    fd_nodes: usize,
    compile_s: f64,
    jit_ns: f64,
    id_compile_s: f64,
    id_ns: f64,
    factors_s: f64,
    factors_ns: f64,
    pin: Result<Pin, String>,
}

/// Runs the harness on one URDF.
fn pinocchio(exe: &Path, urdf: &Path, floating: bool) -> Result<(Pin, String), String> {
    let out = Command::new(exe)
        .arg(urdf)
        .arg(if floating { "1" } else { "0" })
        .output()
        .map_err(|e| format!("peer failed: {e}"))?;
    let v: Value = serde_json::from_slice(&out.stdout)
        .map_err(|_| format!("peer failed: {}", String::from_utf8_lossy(&out.stderr).trim()))?;
    if let Some(e) = v.get("error").and_then(Value::as_str) {
        return Err(format!("peer failed: {e}"));
    }
    let num = |k: &str| v[k].as_f64().ok_or(format!("peer gave no {k}"));
    let pin = Pin {
        nv: num("nv")? as usize,
        aba_ns: num("aba_ns")?,
        aba_d_ns: num("aba_derivatives_ns")?,
        rnea_d_ns: num("rnea_derivatives_ns")?,
    };
    Ok((pin, v["version"].as_str().unwrap_or("?").to_string()))
}

/// Derives, compiles and times one robot.
fn measure(name: &'static str, path: &Path, floating: bool, pin: Result<Pin, String>) -> Result<Row, String> {
    let options =
        UrdfOptions { floating_base: floating, mimic_as_independent: true, ..UrdfOptions::default() };
    let err = |e: &dyn std::fmt::Display| format!("{name}: {e}");
    let t = Instant::now();
    let (sys, _) = load_urdf(path, &options).map_err(|e| err(&e))?;
    let d = forward_dynamics_derivatives(&sys).map_err(|e| err(&e))?;
    let derive_s = t.elapsed().as_secs_f64();
    let mut all: Vec<Expr> = d.p_dot.clone();
    for m in [&d.dpdot_dq, &d.dpdot_dp, &d.dpdot_dtau] {
        all.extend_from_slice(m.as_slice());
    }
    let nodes = Expr::dag_size_all(&all);
    let fd_nodes = Expr::dag_size_all(&d.p_dot);
    let t = Instant::now();
    let mut f = CompiledDerivatives::<Jit>::new(&d, true).map_err(|e| err(&e))?;
    let compile_s = t.elapsed().as_secs_f64();
    let (n, nq, np) = (d.p.len(), d.q.len(), f.parameters().len());
    let states: Vec<Vec<f64>> = (0..STATES).map(|k| random_state(nq + 2 * n, 11 + k as u64)).collect();
    let theta = vec![0.0; np];
    let mut out = f.values();
    let mut k = 0usize;
    let mut ok = true;
    let jit_ns = ns_per_call(|| {
        k = (k + 1) % STATES;
        let x = black_box(&states[k]);
        ok &= f.eval(&x[..nq], &x[nq..nq + n], &x[nq + n..], &theta, &mut out).is_ok();
        black_box(&out);
    });
    let idd = inverse_dynamics_derivatives(&sys).map_err(|e| err(&e))?;
    let t = Instant::now();
    let mut g = CompiledInverseDerivatives::<Jit>::new(&idd, true).map_err(|e| err(&e))?;
    let id_compile_s = t.elapsed().as_secs_f64();
    let theta = vec![0.0; g.parameters().len()];
    let mut id_out = g.values();
    let id_ns = ns_per_call(|| {
        k = (k + 1) % STATES;
        let x = black_box(&states[k]);
        ok &= g.eval(&x[..nq], &x[nq..nq + n], &x[nq + n..], &theta, &mut id_out).is_ok();
        black_box(&id_out);
    });
    let t = Instant::now();
    let factors = derivative_factors(&sys).map_err(|e| err(&e))?;
    let mut h = CompiledDerivatives::<Jit>::from_factors(&factors, true).map_err(|e| err(&e))?;
    let factors_s = t.elapsed().as_secs_f64();
    let theta = vec![0.0; h.parameters().len()];
    let factors_ns = ns_per_call(|| {
        k = (k + 1) % STATES;
        let x = black_box(&states[k]);
        ok &= h.eval(&x[..nq], &x[nq..nq + n], &x[nq + n..], &theta, &mut out).is_ok();
        black_box(&out);
    });
    if !ok {
        return Err(format!("{name}: the compiled derivatives failed at a random state"));
    }
    Ok(Row {
        name,
        dof: n,
        derive_s,
        nodes,
        fd_nodes,
        compile_s,
        jit_ns,
        id_compile_s,
        id_ns,
        factors_s,
        factors_ns,
        pin,
    })
}

fn ns(x: f64) -> String {
    fmt_secs(x * 1e-9)
}

/// Prints the table.
///
/// # Errors
/// A message when a robot fails to load, derive, compile or evaluate.
pub fn run(robots: &Result<PathBuf, String>) -> Result<(), String> {
    let load_before = load_average();
    let harness = crate::bench_robots::build_peer(
        "pinocchio_derivatives_bench.cpp",
        "pinocchio_derivatives_bench",
        &[],
        HINT,
    );
    let mut rows: Vec<Result<Row, (&str, String)>> = Vec::new();
    let mut version = None;
    for (name, relative, floating) in CASES {
        let path = match robots {
            Ok(dir) => dir.join(relative),
            Err(msg) => {
                rows.push(Err((name, msg.clone())));
                continue;
            }
        };
        if !path.is_file() {
            rows.push(Err((name, format!("{} is missing: {HINT}", path.display()))));
            continue;
        }
        let pin = match &harness {
            Ok(exe) => {
                eprintln!("Pinocchio derivatives, {name}");
                pinocchio(exe, &path, floating)
            }
            Err(msg) => Err(msg.clone()),
        };
        if let Ok((_, v)) = &pin {
            version = Some(v.clone());
        }
        eprintln!("poincare derivatives, {name}");
        rows.push(Ok(measure(name, &path, floating, pin.map(|p| p.0))?));
    }
    let pin = format!("Pinocchio {}", version.as_deref().unwrap_or(""));
    let mut s = String::new();
    let _ = writeln!(s, "\n## Derivatives of the forward dynamics\n");
    let _ = writeln!(s, "{}\n", machine_line(&load_before));
    let _ = writeln!(
        s,
        "| model | DOF | derivation | DAG nodes (p' and ∂p'/∂(q, p, τ)) | p' alone | JIT compile | JIT ∇FD | {} \
         computeABADerivatives | JIT ∇FD / computeABADerivatives | factors: derivation and JIT compile | \
         factors: JIT ∇FD | factors: JIT ∇FD / computeABADerivatives | JIT compile ∇ID | JIT ∇ID | \
         computeRNEADerivatives | JIT ∇ID / computeRNEADerivatives | aba | nv |",
        pin.trim()
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        match r {
            Ok(r) => {
                let (pa, pr, pb, nv, ratio, id_ratio, f_ratio) = match &r.pin {
                    Ok(p) => (
                        ns(p.aba_d_ns),
                        ns(p.rnea_d_ns),
                        ns(p.aba_ns),
                        p.nv.to_string(),
                        format!("{:.2}", r.jit_ns / p.aba_d_ns),
                        format!("{:.2}", r.id_ns / p.rnea_d_ns),
                        format!("{:.2}", r.factors_ns / p.aba_d_ns),
                    ),
                    Err(e) => {
                        (e.clone(), "-".into(), "-".into(), "-".into(), "-".into(), "-".into(), "-".into())
                    }
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {pa} | {ratio} | {} | {} | {f_ratio} | {} | {} | {pr} | {id_ratio} | {pb} | {nv} |",
                    r.name,
                    r.dof,
                    fmt_secs(r.derive_s),
                    r.nodes,
                    r.fd_nodes,
                    fmt_secs(r.compile_s),
                    ns(r.jit_ns),
                    fmt_secs(r.factors_s),
                    ns(r.factors_ns),
                    fmt_secs(r.id_compile_s),
                    ns(r.id_ns),
                );
            }
            Err((name, why)) => {
                let _ = writeln!(s, "| {name} | - | {why} | | | | | | | | | | | | | | | |");
            }
        }
    }
    let _ = writeln!(
        s,
        "\nDerivation: loading the URDF and `forward_dynamics_derivatives` (plain differentiation of the \
         articulated-body DAG, one memoized differentiator per variable), once. JIT compile: \
         `CompiledDerivatives::<Jit>::new` of p', ∂p'/∂q·V (Pinocchio's tangent space), ∂p'/∂p and M⁻¹. JIT ∇FD: \
         ns per call of its `eval` (all four, column-major, inputs checked and outputs checked finite) cycling \
         over {STATES} random states, median of 5 batches of about 0.1 s. Factors: `derivative_factors` (p', M⁻¹ and the inverse \
         dynamics' ∂τ/∂q·V, ∂τ/∂p at a = p') and `CompiledDerivatives::<Jit>::from_factors`, the products \
         −M⁻¹ ∂τ/∂x formed in numbers at each call; the same four results. JIT ∇ID: the same for \
         `CompiledInverseDerivatives` (τ, ∂τ/∂q·V, ∂τ/∂p and M of the recursive Newton–Euler inverse dynamics, \
         its derivation not included in the derivation column). Pinocchio: `computeABADerivatives(q, v, \
         tau)` (∂q̈/∂q, ∂q̈/∂v, M⁻¹), `computeRNEADerivatives` and `aba` in C++ (harness built with g++ -O2), \
         cycling over {STATES} random states, median of 5 batches, run just before poincare's row. Ratios below 1: \
         poincare is faster."
    );
    print!("{s}");
    Ok(())
}
