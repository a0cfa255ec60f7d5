//! Forward dynamics of the n-link pendulum chains against Pinocchio's `aba` (peer script
//! `xtask/peers/jit_pinocchio.py`): the accelerations agree at a random state before either
//! is timed, then the ratio of Pinocchio's time per call (a Python loop, its call overhead
//! stated) to poincare's JIT RHS with the mass-matrix solve.

use poincare_jit::CompiledModel;
use poincare_model::{OdeModel, OdeSystem};
use serde_json::{Value, json};

use super::models::link;
use super::rhs::JitRhs;
use crate::c_timing::max_rel_diff;
use crate::peers::{peers_dir, run_python};
use crate::timing::fmt_secs;

const PIN_HINT: &str = "peer not installed (pip install pin)";
/// Relative agreement of the accelerations required before timing.
const CHECK_TOL: f64 = 1e-9;

/// A fixed pseudo-random state in `[-1, 1]` (splitmix64), the same in every run.
pub(crate) fn random_state(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..len)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

/// The chain's input to the peer: link data, the random state and poincare's `q̈` there.
fn chain_case(model: &OdeModel, n: usize) -> Result<Value, String> {
    let compiled = CompiledModel::new(model, false).map_err(|e| e.to_string())?;
    let p = model.parameter_values(&[]).map_err(|e| e.to_string())?;
    let mut sys = compiled.bind(&[], &p).map_err(|e| e.to_string())?;
    let x = random_state(2 * n, 0x5EED + n as u64);
    let mut dx = vec![0.0; 2 * n];
    sys.rhs(0.0, &x, &mut dx).map_err(|e| e.to_string())?;
    // The peer is given v = q'; poincare's quasi-velocities of revolute joints are q'.
    if max_rel_diff(&dx[..n], &x[n..]) > 1e-15 {
        return Err(format!("pendulum_chain_{n}: q' differs from the quasi-velocities"));
    }
    let links: Vec<Value> = (1..=n)
        .map(|i| {
            let d = link(i);
            json!({"m": d.m, "l": d.l, "inertia": d.inertia, "axis": d.axis.to_string()})
        })
        .collect();
    Ok(json!({"n": n, "links": links, "g": 9.81, "q": &x[..n], "v": &x[n..], "ddq": &dx[n..]}))
}

/// Prints the table for the chains of `chains` (models and sizes), using the JIT times of
/// `jit` (by model name).
///
/// # Errors
/// A message when a chain fails to compile or evaluate.
pub fn pinocchio_table(chains: &[(usize, &OdeModel)], jit: &[JitRhs]) -> Result<(), String> {
    let cases = chains.iter().map(|(n, m)| chain_case(m, *n)).collect::<Result<Vec<_>, _>>()?;
    let input = std::env::temp_dir().join(format!("poincare-bench-jit-pin-{}.json", std::process::id()));
    std::fs::write(&input, json!({"chains": cases, "tol": CHECK_TOL}).to_string())
        .map_err(|e| e.to_string())?;
    let answer = run_python(&peers_dir().join("jit_pinocchio.py"), &input);
    let _ = std::fs::remove_file(&input);
    let version = match &answer {
        Ok(v) if v.get("missing").is_none() => format!(
            "Pinocchio {}, NumPy {}",
            v["version"].as_str().unwrap_or("?"),
            v["numpy"].as_str().unwrap_or("?")
        ),
        _ => "peer not run".into(),
    };
    println!(
        "## n-link chain forward dynamics: poincare JIT (RHS incl. M solve) against Pinocchio aba ({version})\n"
    );
    println!(
        "| chain | q̈ check (rel diff) | poincare JIT | pin.aba per call | Python call overhead | aba − overhead | pin/JIT | (aba − overhead)/JIT |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for ((n, m), case) in chains.iter().zip(&cases) {
        let ours = jit.iter().find(|r| r.name == m.name()).map(|r| r.ns * 1e-9).ok_or("no JIT figure")?;
        let cells = match &answer {
            Ok(v) if v.get("missing").is_some() => Err(PIN_HINT.to_string()),
            Ok(v) => peer_cells(&v["chains"][n.to_string()], case, ours),
            Err(_) => Err(PIN_HINT.to_string()),
        };
        match cells {
            Ok(c) => println!("| {n} links | {} |", c.join(" | ")),
            Err(msg) => println!("| {n} links | - | {} | {msg} | - | - | - | - |", fmt_secs(ours)),
        }
    }
    println!(
        "\nRatios above 1: poincare is faster. The overhead is the same Python loop around an empty function of \
         five arguments; it excludes the NumPy-to-Eigen conversion inside the binding.\n"
    );
    Ok(())
}

/// The cells after the chain's name, or why there are none.
fn peer_cells(r: &Value, case: &Value, ours: f64) -> Result<Vec<String>, String> {
    if let Some(e) = r.get("error").and_then(Value::as_str) {
        return Err(format!("peer failed: {e}"));
    }
    let num = |k: &str| r.get(k).and_then(Value::as_f64).ok_or(format!("peer gave no {k}"));
    let list = |v: &Value| v.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect::<Vec<f64>>());
    let theirs = list(&r["ddq"]).ok_or("peer gave no ddq")?;
    let want = list(&case["ddq"]).unwrap_or_default();
    let rel = max_rel_diff(&theirs, &want);
    if rel.is_nan() || rel > CHECK_TOL {
        return Err(format!("q̈ differs: {rel:.1e} relative (> {CHECK_TOL:e}); not timed"));
    }
    let (aba, empty) = (num("aba_s")?, num("empty_s")?);
    Ok(vec![
        format!("{rel:.1e}"),
        fmt_secs(ours),
        fmt_secs(aba),
        fmt_secs(empty),
        fmt_secs(aba - empty),
        format!("{:.2}", aba / ours),
        format!("{:.2}", (aba - empty) / ours),
    ])
}
