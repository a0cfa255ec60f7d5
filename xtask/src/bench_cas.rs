//! `cargo xtask bench-cas`: the CAS workloads W1–W4 (see `cas_workloads`) timed in poincare,
//! SymPy and SymEngine, printed as one table.

use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use poincare_cas::{Expr, TapeEvaluator, eval_all, to_plain};
use rustc_hash::FxHashMap;
use serde_json::json;

use crate::cas_workloads::{expand_input, expand_workload, jacobian, lie_tape, lie_workload, tape_inputs};
use crate::magbear::{self, Model};
use crate::peers::{self, PeerOutcome};
use crate::timing::{fmt_secs, median, median_secs};

/// The hidden subcommand that times one workload in a fresh process.
pub const COLD_COMMAND: &str = "bench-cas-cold";
/// One-line description for the usage text.
pub const ABOUT: &str = "CAS workloads W1-W4 against SymPy and SymEngine (one table)";

/// Repetitions of each poincare workload (median reported).
const REPS: usize = 11;
/// Repetitions of each peer workload.
const PEER_REPS: usize = 5;
/// Tape calls per W4 timing repetition.
const W4_CALLS: usize = 200_000;
/// Peer calls per W4 timing repetition (Python calls are slow).
const W4_PEER_CALLS: usize = 2_000;

/// The check point of W1/W2/W4: states near the equilibrium, nominal parameters, small inputs,
/// in the order states, parameters, inputs.
fn check_point(m: &Model) -> (Vec<Expr>, Vec<f64>) {
    let mut x = magbear::equilibrium();
    let offsets = [1e-5, -2e-5, 3e-5, -1e-5, 2e-5, 1e-3, -1e-3, 2e-3, 5e-4, -2e-3];
    x[..10].copy_from_slice(&offsets);
    for (i, flux) in x[10..].iter_mut().enumerate() {
        *flux *= 1.0 + 0.01 * (i as f64 - 3.5) / 8.0;
    }
    let mut values = x;
    values.extend(magbear::nominal_values());
    values.extend((1..=8).map(|i| 0.1 * f64::from(i)));
    let names = [m.states.clone(), m.params.clone(), m.inputs.clone()].concat();
    (names, values)
}

/// W3's check point.
fn w3_point() -> (Vec<Expr>, Vec<f64>) {
    (["x", "y", "z", "w"].iter().map(|n| Expr::symbol(n)).collect(), vec![0.1, 0.2, 0.3, 0.4])
}

fn values_at(exprs: &[Expr], names: &[Expr], values: &[f64]) -> Result<Vec<f64>, String> {
    let map: FxHashMap<Expr, f64> = names.iter().copied().zip(values.iter().copied()).collect();
    eval_all(exprs, &map).map_err(|e| e.to_string())
}

fn size(exprs: &[Expr]) -> String {
    let bytes: usize = exprs.iter().map(|e| to_plain(*e).len()).sum();
    format!("{} nodes / {} B", Expr::dag_size_all(exprs), bytes)
}

/// One table row.
struct Row {
    name: &'static str,
    median: f64,
    first: String,
    size: String,
    values: Vec<f64>,
}

/// Times one workload once in this (fresh) process and prints the seconds.
pub fn run_cold(which: Option<&str>) -> Result<(), String> {
    let m = magbear::model();
    let (base, power, x) = expand_input();
    let t = Instant::now();
    match which {
        Some("W1") => drop(black_box(jacobian(&m))),
        Some("W2") => drop(black_box(lie_workload(&m))),
        Some("W3") => drop(black_box(expand_workload(base, power, x))),
        other => return Err(format!("{COLD_COMMAND}: unknown workload {other:?}")),
    }
    println!("{}", t.elapsed().as_secs_f64());
    Ok(())
}

fn cold(which: &str) -> String {
    let run = || -> Option<f64> {
        let exe = std::env::current_exe().ok()?;
        let out = Command::new(exe).args([COLD_COMMAND, which]).output().ok()?;
        String::from_utf8_lossy(&out.stdout).trim().parse().ok()
    };
    run().map_or_else(|| "-".into(), fmt_secs)
}

/// Runs the benchmark and prints the table.
pub fn run() -> Result<(), String> {
    let m = magbear::model();
    let (names, point) = check_point(&m);
    let (w3_names, w3_vals) = w3_point();
    let mut rows = Vec::new();

    let w1 = jacobian(&m);
    let t_med = median_secs(REPS, || drop(black_box(jacobian(&m))));
    rows.push(Row {
        name: "W1 Jacobian 18x18",
        median: t_med,
        first: cold("W1"),
        size: size(&w1),
        values: values_at(&w1, &names, &point)?,
    });

    let w2 = lie_workload(&m);
    let t_med = median_secs(REPS, || drop(black_box(lie_workload(&m))));
    rows.push(Row {
        name: "W2 Lf^k h, Lg Lf^2 h",
        median: t_med,
        first: cold("W2"),
        size: size(&w2),
        values: values_at(&w2, &names, &point)?,
    });

    let (base, power, x) = expand_input();
    let w3 = expand_workload(base, power, x);
    let t_med = median_secs(REPS, || drop(black_box(expand_workload(base, power, x))));
    rows.push(Row {
        name: "W3 expand (x+y+z+w+1)^15, d/dx",
        median: t_med,
        first: cold("W3"),
        size: size(&w3),
        values: values_at(&w3, &w3_names, &w3_vals)?,
    });

    let t = Instant::now();
    let tape = lie_tape(&m, &w2).map_err(|e| e.to_string())?;
    let compile = t.elapsed().as_secs_f64();
    let (ops, slots) = (tape.op_count(), tape.scratch_len());
    let n_in = tape.n_inputs();
    let mut ev = TapeEvaluator::new(tape);
    let mut out = vec![0.0; w2.len()];
    let inputs = &point[..n_in];
    let mut per_call: Vec<f64> = (0..REPS)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..W4_CALLS {
                let _ = ev.eval(black_box(inputs), black_box(&mut out));
            }
            t.elapsed().as_secs_f64() / W4_CALLS as f64
        })
        .collect();
    let w4_median = median(&mut per_call);
    ev.eval(inputs, &mut out).map_err(|e| e.to_string())?;
    rows.push(Row {
        name: "W4 eval W2 tape (per call)",
        median: w4_median,
        first: format!("compile {}", fmt_secs(compile)),
        size: format!("{ops} ops, {slots} slots, {:.2} ops/ns", ops as f64 / (w4_median * 1e9)),
        values: out.clone(),
    });

    let answer = run_peers(&m, &w2, &names, &point, n_in);
    print_table(&rows, &answer);
    Ok(())
}

fn run_peers(
    m: &Model,
    w2: &[Expr],
    names: &[Expr],
    point: &[f64],
    n_in: usize,
) -> Result<serde_json::Value, String> {
    let (base, power, x) = expand_input();
    let (w3_names, w3_vals) = w3_point();
    let name_of = |e: &Expr| to_plain(*e);
    let mut symbols: Vec<String> = poincare_cas::free_symbols_all(&m.rhs).iter().map(name_of).collect();
    symbols.extend(w3_names.iter().map(name_of));
    symbols.sort();
    symbols.dedup();
    let cfg = json!({
        "reps": PEER_REPS,
        "symbols": symbols,
        "rhs": m.rhs.iter().map(name_of).collect::<Vec<_>>(),
        "states": m.states.iter().map(name_of).collect::<Vec<_>>(),
        "inputs": m.inputs.iter().map(name_of).collect::<Vec<_>>(),
        "outputs": m.outputs.iter().map(name_of).collect::<Vec<_>>(),
        "point_names": names.iter().map(name_of).collect::<Vec<_>>(),
        "point_values": point,
        "w3_base": name_of(&base),
        "w3_power": power,
        "w3_var": name_of(&x),
        "w3_point_names": w3_names.iter().map(name_of).collect::<Vec<_>>(),
        "w3_point_values": w3_vals,
        "tape_inputs": tape_inputs(m).iter().map(name_of).collect::<Vec<_>>(),
        "tape_values": &point[..n_in],
        "w4_calls": W4_PEER_CALLS,
        "w2_count": w2.len(),
    });
    let path: PathBuf = std::env::temp_dir().join(format!("poincare-bench-cas-{}.json", std::process::id()));
    std::fs::write(&path, cfg.to_string()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let answer = peers::run_python(&peers::peers_dir().join("cas_peers.py"), &path);
    let _ = std::fs::remove_file(&path);
    answer
}

/// Whether two result vectors agree: entrywise within 1e-8 relative, or 1e-12 of the largest
/// magnitude (entries that cancel).
fn agree(a: &[f64], b: &[f64]) -> bool {
    let scale = a.iter().chain(b).filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-8 * x.abs().max(y.abs()) + 1e-12 * scale)
}

fn print_table(rows: &[Row], answer: &Result<serde_json::Value, String>) {
    let keys = ["W1", "W2", "W3", "W4"];
    let header = [
        "workload",
        "poincare (median)",
        "1st run (new process)",
        "result size",
        "SymPy (median)",
        "SymEngine (median)",
        "SymPy/poincare",
        "SymEngine/poincare",
        "values vs peers",
    ];
    let mut table: Vec<Vec<String>> = vec![header.iter().map(|s| s.to_string()).collect()];
    let mut ratios: Vec<[Option<f64>; 2]> = Vec::new();
    for (row, key) in rows.iter().zip(keys) {
        let sympy = peers::outcome(answer, "sympy", key);
        let symengine = peers::outcome(answer, "symengine", key);
        let cell = |o: &PeerOutcome| match o {
            PeerOutcome::Measured { median_s, .. } => fmt_secs(*median_s),
            PeerOutcome::Unavailable(msg) => msg.clone(),
        };
        let ratio = |o: &PeerOutcome| o.median().map(|p| p / row.median);
        let (r1, r2) = (ratio(&sympy), ratio(&symengine));
        ratios.push([r1, r2]);
        let fmt_ratio = |r: Option<f64>| r.map_or_else(|| "-".into(), |r| format!("{r:.1}x"));
        let check: Vec<String> = [("sympy", &sympy), ("symengine", &symengine)]
            .iter()
            .filter_map(|(name, o)| match o {
                PeerOutcome::Measured { values, .. } => Some(if agree(&row.values, values) {
                    format!("{name} ok")
                } else {
                    format!("{name} MISMATCH")
                }),
                PeerOutcome::Unavailable(_) => None,
            })
            .collect();
        table.push(vec![
            row.name.into(),
            fmt_secs(row.median),
            row.first.clone(),
            row.size.clone(),
            cell(&sympy),
            cell(&symengine),
            fmt_ratio(r1),
            fmt_ratio(r2),
            if check.is_empty() { "-".into() } else { check.join(", ") },
        ]);
    }
    let widths: Vec<usize> =
        (0..header.len()).map(|c| table.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!("poincare-cas benchmarks on the magnetic bearing (all parameters symbolic); {cores} cores");
    println!(
        "poincare: median of {REPS} runs in one process (W4: {W4_CALLS} calls per run); 1st run: one run in a fresh \
         process"
    );
    let versions: Vec<String> = ["sympy", "symengine"]
        .iter()
        .filter_map(|p| peers::version(answer, p).map(|v| format!("{p} {v}")))
        .collect();
    let backend = match peers::outcome(answer, "symengine", "W4") {
        PeerOutcome::Measured { note: Some(n), .. } => format!("; W4 SymEngine: {n}"),
        _ => String::new(),
    };
    println!(
        "peers: median of {PEER_REPS} runs, parsing excluded, SymPy cache cleared before each run; W4 SymPy: \
         lambdify(cse=True){backend}; {}",
        if versions.is_empty() { "no peer ran".to_string() } else { versions.join(", ") }
    );
    for (i, r) in table.iter().enumerate() {
        let line: Vec<String> = r
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell}{}", " ".repeat(w - cell.chars().count())))
            .collect();
        println!("| {} |", line.join(" | "));
        if i == 0 {
            println!("|{}|", widths.iter().map(|w| "-".repeat(w + 2)).collect::<Vec<_>>().join("|"));
        }
    }
    let target = |ok: Option<bool>| match ok {
        Some(true) => "hit",
        Some(false) => "MISS",
        None => "not measured",
    };
    for (i, name) in ["W1", "W2"].iter().enumerate() {
        let [sympy, symengine] = ratios[i];
        println!(
            "target {name}: >= 20x faster than SymPy: {}; no slower than SymEngine: {}",
            target(sympy.map(|r| r >= 20.0)),
            target(symengine.map(|r| r >= 1.0))
        );
    }
    println!(
        "target W4: under 2 µs per call: {} ({})",
        target(Some(rows[3].median < 2e-6)),
        fmt_secs(rows[3].median)
    );
}
