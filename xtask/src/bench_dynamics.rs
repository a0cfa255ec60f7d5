//! `cargo xtask bench-dynamics`: symbolic multibody derivation in one table — derivation time,
//! DAG nodes and printed bytes of the tracked vehicle of `docs/benchmarks/tracked-vehicle.md`
//! and of n-link pendulum chains, the 4 s tracked-vehicle simulation, and SymPy mechanics
//! (Kane's method) deriving the same chains (peer script `xtask/peers/dynamics_sympy.py`).
//! Printed bytes are those of the plain printing of every expression as a tree, counted over
//! the DAG (`printed_len_all`): the recursive forms of long chains print far too large to write
//! out. Size growth compares each chain with the previous one (n doubles), with the exponent
//! k of n^k it implies.
//!
//! A second table derives chains with random rotated joint placements and float data
//! (`models::rotated_chain`, as real robot descriptions are) and reports the JSON document
//! `poincare dynamics --emit json` writes: its bytes, with the DAG kept shared.
//!
//! A third table (`long_chains`) reads URDF chains of 50 to 1000 links and a 2000-joint star
//! as `poincare dynamics` does, each in a child process: DAG nodes, JSON bytes, time and peak
//! memory of the whole document and of `--only M,Cp,F,Q`, and the exponents fitted to them.
//!
//! `cargo xtask bench-dynamics --derive-only` prints the two derivation tables alone, without
//! SymPy, the long chains and the simulation: a quick check of derivation times and DAG sizes
//! after a change; `--long-chains` prints the long-chain table alone.
//! Every derivation of a table runs in the one process, so the warm figures are repeats in an
//! expression store that already holds the models derived before. Wall times grow with the
//! machine's load (printed below the tables); to compare two versions of the code, compare
//! instruction counts (`valgrind --tool=callgrind`) or run them alternately.

use std::fmt::Write as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use poincare_cas::Expr;
use poincare_model::{Method, SolverOptions, simulate};
use poincare_multibody::{
    Emit, Equations, EquationsReport, MultibodyError, MultibodySystem, create_model_sim, models,
    printed_len_all,
};
use serde_json::Value;

use crate::peers::peers_dir;
use crate::timing::{fmt_secs, load_average, machine_line, median};

#[path = "long_chains.rs"]
mod long_chains;

#[path = "../../crates/multibody/examples/tracked_vehicle_run.rs"]
#[allow(dead_code, missing_docs)]
pub(crate) mod tracked_run;

/// One-line description for the usage text.
pub const ABOUT: &str = "[--derive-only | --long-chains] multibody derivations against SymPy, long URDF chains (nodes, JSON bytes, time, peak memory, fitted exponents) and the tracked vehicle's 4 s run; --derive-only: the derivation tables alone; --long-chains: the long-chain table alone";
const SYMPY_HINT: &str = "peer not installed (pip install sympy)";
/// Time limit of one SymPy derivation.
const PEER_LIMIT: Duration = Duration::from_secs(120);
const CHAINS: [usize; 4] = [5, 10, 20, 40];
const PEER_CHAINS: [usize; 3] = [5, 10, 20];
/// Warm repeats of every derivation.
pub(crate) const REPEATS: usize = 3;

struct Row {
    name: String,
    cold_s: f64,
    warm_s: f64,
    n: Option<usize>,
    nodes: usize,
    bytes: u128,
    /// Bytes of the shared JSON document `poincare dynamics --emit json` writes.
    json: usize,
    peer: Option<String>,
    ratio: Option<String>,
}

/// The size of (V, M, C p, F, Q): DAG nodes and printed bytes.
fn size(eq: &Equations) -> (usize, u128) {
    let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
    all.extend(&eq.cp);
    all.extend(&eq.f);
    all.extend(&eq.q_forces);
    all.extend(eq.v.as_slice());
    (Expr::dag_size_all(&all), printed_len_all(&all))
}

/// DAG nodes of every expression the JSON document holds (V, its blocks, X, H, M, C, C p, F, Q).
fn document_nodes(eq: &Equations) -> usize {
    let mut all: Vec<Expr> = eq.v.as_slice().to_vec();
    eq.v_blocks.iter().chain(eq.x.values()).chain(eq.h.values()).for_each(|m| all.extend(m.as_slice()));
    all.extend(eq.m.as_slice());
    all.extend(eq.c.as_slice());
    all.extend(eq.cp.iter().chain(&eq.f).chain(&eq.q_forces));
    Expr::dag_size_all(&all)
}

/// Bytes of the equations' shared JSON document.
fn json_len(eq: &Equations) -> usize {
    EquationsReport::new(eq, &[]).render(Emit::Json).len()
}

/// Cold (first, fresh store entries) and warm (median of [`REPEATS`] repeats, hash-consed
/// nodes already present) derivation times including building the system.
pub(crate) fn derive(
    build: impl Fn() -> Result<MultibodySystem, MultibodyError>,
) -> Result<(f64, f64, Equations), String> {
    let e = |x: MultibodyError| x.to_string();
    let t = Instant::now();
    let eq = create_model_sim(&build().map_err(e)?).map_err(e)?;
    let cold = t.elapsed().as_secs_f64();
    let mut warm = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        create_model_sim(&build().map_err(e)?).map_err(e)?;
        warm.push(t.elapsed().as_secs_f64());
    }
    Ok((cold, median(&mut warm), eq))
}

/// Runs the SymPy peer for an n-link chain under [`PEER_LIMIT`]: seconds or a table cell.
fn sympy_chain(n: usize) -> Result<(f64, String), String> {
    let script = peers_dir().join("dynamics_sympy.py");
    let mut child = Command::new("python3")
        .arg(&script)
        .arg(n.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|_| SYMPY_HINT.to_string())?;
    let start = Instant::now();
    loop {
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        if start.elapsed() > PEER_LIMIT {
            // Only the child started here is stopped.
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("> {} s (timed out)", PEER_LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!("peer failed: {}", err.lines().last().unwrap_or("no message")));
    }
    let v: Value = serde_json::from_slice(&out.stdout).map_err(|e| format!("peer output unreadable: {e}"))?;
    if v.get("missing").is_some() {
        return Err(SYMPY_HINT.into());
    }
    let secs = v["seconds"].as_f64().ok_or("peer gave no time")?;
    Ok((secs, v["version"].as_str().unwrap_or("?").to_string()))
}

/// Runs the benchmark and prints the table.
///
/// # Errors
/// A message when an option is unknown (the only one is `--derive-only`) or a derivation, the
/// equilibrium or the simulation fails.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut derive_only = false;
    if args.first().is_some_and(|a| a == "--child") {
        return long_chains::child(&args[1..]);
    }
    for a in args {
        match a.as_str() {
            "--derive-only" => derive_only = true,
            "--long-chains" => {
                let load_before = load_average();
                print!("{}", long_chains::table());
                println!("\n{}", machine_line(&load_before));
                return Ok(());
            }
            other => {
                return Err(format!(
                    "bench-dynamics: unknown option {other} (known: --derive-only, --long-chains)"
                ));
            }
        }
    }
    let load_before = load_average();
    let s = |x: Box<dyn std::error::Error>| x.to_string();
    let mut rows = Vec::new();
    let (cold, warm, eq) = derive(models::tracked_vehicle)?;
    let (nodes, bytes) = size(&eq);
    rows.push(Row {
        name: "tracked vehicle (13 DOF)".into(),
        cold_s: cold,
        warm_s: warm,
        n: None,
        nodes,
        bytes,
        json: json_len(&eq),
        peer: None,
        ratio: None,
    });
    let mut version = None;
    for n in CHAINS {
        eprintln!("deriving the {n}-link chain");
        let (cold, warm, eq) = derive(|| models::pendulum_chain(n))?;
        eprintln!("sizing the {n}-link chain");
        let (nodes, bytes) = size(&eq);
        let (peer, ratio) = if derive_only {
            (Some("not run (--derive-only)".into()), None)
        } else if PEER_CHAINS.contains(&n) {
            eprintln!("SymPy, {n}-link chain");
            match sympy_chain(n) {
                Ok((secs, v)) => {
                    version = Some(v);
                    (Some(fmt_secs(secs)), Some(format!("{:.0}×", secs / cold)))
                }
                // A timed-out peer took at least the limit: the ratio is a lower bound.
                Err(msg) if msg.contains("timed out") => {
                    (Some(msg), Some(format!("> {:.0}×", PEER_LIMIT.as_secs_f64() / cold)))
                }
                Err(msg) => (Some(msg), None),
            }
        } else {
            (Some("not run (n > 20)".into()), None)
        };
        rows.push(Row {
            name: format!("{n}-link chain"),
            cold_s: cold,
            warm_s: warm,
            n: Some(n),
            nodes,
            bytes,
            json: json_len(&eq),
            peer,
            ratio,
        });
    }
    // The 4 s crossing: compile and equilibrium outside the timing, DOPRI5 at rtol 1e-6.
    let crossing = if derive_only {
        None
    } else {
        let v = tracked_run::vehicle().map_err(s)?;
        let (sys, x0) = tracked_run::bump_setup(&v).map_err(s)?;
        let opts = SolverOptions { rtol: 1e-6, atol: 1e-9, ..SolverOptions::default() };
        let mut times = Vec::new();
        let mut steps = 0;
        for _ in 0..3 {
            let mut run = sys.clone();
            let t = Instant::now();
            let tr =
                simulate(&mut run, Method::Dopri5, 0.0, &x0, 4.0, &opts, None).map_err(|e| e.to_string())?;
            times.push(t.elapsed().as_secs_f64());
            steps = tr.len();
        }
        Some((median(&mut times), steps))
    };
    let rotated = rotated_table()?;
    let long = if derive_only { None } else { Some(long_chains::table()) };
    print!("{}", table(&rows, version.as_deref()));
    print!("\n{rotated}");
    if let Some(long) = long {
        print!("\n{long}");
    }
    if let Some((sim, steps)) = crossing {
        println!(
            "\ntracked vehicle 4 s bump crossing (DOPRI5, rtol 1e-6, atol 1e-9): {} (median of 3, {steps} outputs; compile and equilibrium excluded)",
            fmt_secs(sim)
        );
    }
    println!("\n{}", machine_line(&load_before));
    Ok(())
}

/// Rotated chains (seed 1): derivation, DAG nodes of (V, M, C p, F, Q), and the shared JSON
/// document (every matrix of the report, C and X/H included).
fn rotated_table() -> Result<String, String> {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| rotated chain | derivation (cold) | derivation (warm, median of {REPEATS}) | DAG nodes (V, M, Cp, F, Q) | DAG nodes (all of the JSON, C included) | JSON bytes | JSON bytes / node | growth |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    let mut prev: Option<(usize, usize, usize)> = None;
    for n in CHAINS {
        eprintln!("deriving the rotated {n}-link chain");
        let (cold, warm, eq) = derive(|| models::rotated_chain(n, 1))?;
        let (nodes, _) = size(&eq);
        let json = json_len(&eq);
        let all_nodes = document_nodes(&eq);
        let growth = match prev {
            Some((n0, d0, j0)) => {
                let step = (n as f64 / n0 as f64).ln();
                let (gd, gj) = (nodes as f64 / d0 as f64, json as f64 / j0 as f64);
                format!("DAG n^{:.2}, JSON n^{:.2}", gd.ln() / step, gj.ln() / step)
            }
            None => "-".into(),
        };
        prev = Some((n, nodes, json));
        let _ = writeln!(
            t,
            "| {n} links | {} | {} | {nodes} | {all_nodes} | {json} | {:.0} | {growth} |",
            fmt_secs(cold),
            fmt_secs(warm),
            json as f64 / all_nodes as f64
        );
    }
    Ok(t)
}

/// Bytes exactly below 10⁹, in scientific notation above.
fn fmt_bytes(b: u128) -> String {
    if b < 1_000_000_000 { b.to_string() } else { format!("{:.3e}", b as f64) }
}

fn table(rows: &[Row], version: Option<&str>) -> String {
    let mut t = String::new();
    let peer = version.map_or("SymPy Kane".to_string(), |v| format!("SymPy {v} Kane"));
    let _ = writeln!(
        t,
        "| model | derivation (cold) | derivation (warm, median of {REPEATS}) | DAG nodes | printed bytes (trees) | JSON bytes (shared) | size growth | {peer} | SymPy / poincare (cold) |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|");
    let mut prev: Option<(usize, usize, u128)> = None;
    for r in rows {
        let growth = match (r.n, prev) {
            (Some(n), Some((n0, d0, b0))) => {
                let step = (n as f64 / n0 as f64).ln();
                let (gd, gb) = (r.nodes as f64 / d0 as f64, r.bytes as f64 / b0 as f64);
                format!("DAG ×{gd:.2} (n^{:.2}), bytes ×{gb:.3e} (n^{:.1})", gd.ln() / step, gb.ln() / step)
            }
            _ => "-".into(),
        };
        if let Some(n) = r.n {
            prev = Some((n, r.nodes, r.bytes));
        }
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.name,
            fmt_secs(r.cold_s),
            fmt_secs(r.warm_s),
            r.nodes,
            fmt_bytes(r.bytes),
            r.json,
            growth,
            r.peer.as_deref().unwrap_or("-"),
            r.ratio.as_deref().unwrap_or("-"),
        );
    }
    t
}
