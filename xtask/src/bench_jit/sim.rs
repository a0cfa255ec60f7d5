//! The whole-simulation table: JIT compile + DOPRI5 against the generated C (`cc -O2` and its
//! own Dormand–Prince driver, build included) and against SciPy `solve_ivp` (RK45) on a
//! SymPy-lambdified RHS of the same expressions (peer script `xtask/peers/jit_scipy.py`),
//! same tolerances, end time and output grid.

use std::time::Instant;

use poincare_jit::CompiledModel;
use poincare_model::{Method, OdeModel, OutputTimes, SolverOptions, Trajectory, simulate};
use serde_json::{Value, json};

use crate::c_timing::max_rel_diff;
use crate::peers::{peers_dir, run_python};
use crate::timing::{fmt_secs, median};

const SCIPY_HINT: &str = "peer not installed (pip install scipy sympy numpy)";
const RTOL: f64 = 1e-7;
const ATOL: f64 = 1e-7;
const N_OUTPUT: usize = 100;
/// Runs of each simulation; the median is reported.
const REPS: usize = 3;

/// One model's JIT result.
struct JitRun {
    compile_s: f64,
    run_s: f64,
    traj: Trajectory,
}

fn jit_run(m: &OdeModel, tf: f64) -> Result<JitRun, String> {
    let x0 = m.initial_state(&[]).map_err(|e| e.to_string())?;
    let p = m.parameter_values(&[]).map_err(|e| e.to_string())?;
    let t = Instant::now();
    let compiled = CompiledModel::new(m, false).map_err(|e| e.to_string())?;
    let compile_s = t.elapsed().as_secs_f64();
    let u = vec![0.0; m.n_inputs()];
    let opts = SolverOptions {
        rtol: RTOL,
        atol: ATOL,
        output: OutputTimes::linspace(0.0, tf, N_OUTPUT),
        ..SolverOptions::default()
    };
    let mut times = Vec::new();
    let mut traj = None;
    for _ in 0..REPS {
        let mut sys = compiled.bind(&u, &p).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let result = simulate(&mut sys, Method::Dopri5, 0.0, &x0, tf, &opts, None);
        times.push(t.elapsed().as_secs_f64());
        traj = Some(result.map_err(|e| e.to_string())?);
    }
    Ok(JitRun { compile_s, run_s: median(&mut times), traj: traj.ok_or("no run")? })
}

/// The model as the SciPy peer reads it: names, plain-syntax expressions, values.
fn peer_model(m: &OdeModel, tf: f64) -> Result<Value, String> {
    let names = |v: &[poincare_cas::Expr]| v.iter().map(|e| e.to_string()).collect::<Vec<_>>();
    let mass = m
        .mass()
        .map(|b| json!({"start": b.start(), "size": b.size(), "entries": names(b.matrix().as_slice())}));
    Ok(json!({
        "name": m.name(),
        "time": m.time().to_string(),
        "states": names(m.states()),
        "inputs": names(m.inputs()),
        "params": names(m.parameters()),
        "rhs": names(m.rhs()),
        "mass": mass,
        "x0": m.initial_state(&[]).map_err(|e| e.to_string())?,
        "input_values": vec![0.0; m.n_inputs()],
        "param_values": m.parameter_values(&[]).map_err(|e| e.to_string())?,
        "tf": tf,
        "rtol": RTOL,
        "atol": ATOL,
        "n_output": N_OUTPUT,
    }))
}

/// Final states' largest difference, relative to the largest magnitude of `jit`'s.
fn final_diff(other: &[f64], jit: &Trajectory) -> String {
    let last = jit.last().map(|l| l.1.to_vec()).unwrap_or_default();
    format!("{:.1e}", max_rel_diff(other, &last))
}

/// Prints the table for `cases` (model and end time).
///
/// # Errors
/// A message when a model cannot be handed to the peer.
pub fn sim_table(cases: &[(OdeModel, f64)]) -> Result<(), String> {
    let peer_models = cases.iter().map(|(m, tf)| peer_model(m, *tf)).collect::<Result<Vec<_>, _>>()?;
    let input = std::env::temp_dir().join(format!("poincare-bench-jit-scipy-{}.json", std::process::id()));
    std::fs::write(&input, json!({"models": peer_models, "reps": REPS}).to_string())
        .map_err(|e| e.to_string())?;
    let answer = run_python(&peers_dir().join("jit_scipy.py"), &input);
    let _ = std::fs::remove_file(&input);
    let versions = match &answer {
        Ok(v) if v.get("versions").is_some() => {
            let ver = |k: &str| v["versions"][k].as_str().unwrap_or("?").to_string();
            format!("SciPy {}, SymPy {}, NumPy {}", ver("scipy"), ver("sympy"), ver("numpy"))
        }
        _ => "peer not run".into(),
    };
    println!(
        "## Whole simulation: JIT (compile + DOPRI5) against generated C (cc -O2 + its solver) and SciPy solve_ivp RK45 on SymPy lambdify ({versions})\n"
    );
    println!("rtol = {RTOL:e}, atol = {ATOL:e}, {N_OUTPUT} output intervals; runs are medians of {REPS}.\n");
    println!(
        "| model | tf | JIT compile | JIT run | JIT steps | C build + run | C vs JIT | lambdify | solve_ivp | SciPy nfev | SciPy vs JIT | run: SciPy/JIT | total: SciPy/JIT |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (m, tf) in cases {
        let jit = match jit_run(m, *tf) {
            Ok(j) => j,
            Err(e) => {
                println!("| {} | {tf} | failed: {e} | - | - | - | - | - | - | - | - | - | - |", m.name());
                continue;
            }
        };
        let x0 = m.initial_state(&[]).map_err(|e| e.to_string())?;
        let p = m.parameter_values(&[]).map_err(|e| e.to_string())?;
        let copts = poincare_codegen_c::CodegenOptions::new()
            .rtol(RTOL)
            .atol(ATOL)
            .n_output(N_OUTPUT)
            .inputs(vec![0.0; m.n_inputs()]);
        let t = Instant::now();
        let c = poincare_codegen_c::simulate_c(m, &x0, &p, *tf, &copts);
        let c_time = t.elapsed().as_secs_f64();
        let (c_cell, c_diff) = match c {
            Ok(ct) => (fmt_secs(c_time), final_diff(ct.last().map(|l| l.1).unwrap_or_default(), &jit.traj)),
            Err(e) => (format!("C unavailable: {e}"), "-".into()),
        };
        let peer = scipy_cells(&answer, m.name(), &jit);
        println!(
            "| {} | {tf} | {} | {} | {} | {c_cell} | {c_diff} | {} |",
            m.name(),
            fmt_secs(jit.compile_s),
            fmt_secs(jit.run_s),
            jit.traj.stats.steps,
            peer.join(" | ")
        );
    }
    println!(
        "\nC vs JIT, SciPy vs JIT: largest difference of the final states relative to the largest final state. \
         Total: SciPy's lambdify + solve_ivp over the JIT's compile + run.\n"
    );
    Ok(())
}

/// The six SciPy cells of one row.
fn scipy_cells(answer: &Result<Value, String>, name: &str, jit: &JitRun) -> Vec<String> {
    let fill = |msg: String| {
        let mut v = vec![msg];
        v.extend(std::iter::repeat_n("-".to_string(), 5));
        v
    };
    let v = match answer {
        Ok(v) if v.get("missing").is_some() => return fill(SCIPY_HINT.into()),
        Ok(v) => &v["models"][name],
        Err(msg) => return fill(msg.clone()),
    };
    if let Some(e) = v.get("error").and_then(Value::as_str) {
        return fill(format!("peer failed: {e}"));
    }
    let (Some(lam), Some(run)) = (v["lambdify_s"].as_f64(), v["run_s"].as_f64()) else {
        return fill(format!("peer gave no result for {name}"));
    };
    let last: Vec<f64> =
        v["final"].as_array().map_or_else(Vec::new, |a| a.iter().filter_map(Value::as_f64).collect());
    vec![
        fmt_secs(lam),
        fmt_secs(run),
        v["nfev"].as_u64().map_or("-".into(), |n| n.to_string()),
        final_diff(&last, &jit.traj),
        format!("{:.1}", run / jit.run_s),
        format!("{:.1}", (lam + run) / (jit.compile_s + jit.run_s)),
    ]
}
