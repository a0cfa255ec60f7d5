//! The long-chain table of `cargo xtask bench-dynamics`: URDF chains of n = 50 … 1000 revolute
//! links and a 2000-joint star (every joint on the base), read as `poincare dynamics` reads a
//! URDF file, derived and written as its JSON document, each in a child process of its own so
//! that its peak memory (VmHWM of `/proc/self/status`) is its own. Per row: DAG nodes of the
//! document's expressions, JSON bytes, wall time (read, derive, write) and peak memory, for the
//! whole document and for `--only M,Cp,F,Q`; below, the exponent k of n^k fitted to the chains
//! (least squares in log–log).
//!
//! The chain: links 0.5 m apart along z, joint axes alternating x and y, float masses,
//! centres of mass and inertias (as robot descriptions are).

use std::fmt::Write as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use poincare_cas::Expr;
use poincare_multibody::{
    Emit, Equations, EquationsOptions, EquationsReport, Part, UrdfOptions, create_model_sim_with, parse_urdf,
};
use serde_json::Value;

use crate::timing::fmt_secs;

/// Chain lengths of the table.
pub(crate) const LONG_CHAINS: [usize; 5] = [50, 100, 200, 400, 1000];
/// Joints of the star.
pub(crate) const STAR: usize = 2000;
/// The whole document (C included) is written up to this length; beyond, it needs tens of GB.
const FULL_UP_TO: usize = 400;
/// Time limit of one child.
const CHILD_LIMIT: Duration = Duration::from_secs(600);
/// What a simulation needs (`poincare dynamics --emit json --only M,Cp,F,Q`).
const SIMULATION: [Part; 4] = [Part::M, Part::Cp, Part::F, Part::Q];

const INERTIAL: &str = r#"<inertial><origin xyz="0.01 0.02 0.25"/><mass value="1.3"/><inertia ixx="0.021" ixy="0.001" ixz="0.002" iyy="0.019" iyz="0.0015" izz="0.0011"/></inertial>"#;

/// A URDF chain of `n` revolute links (`star`: `n` links each on the base).
pub(crate) fn urdf(n: usize, star: bool) -> String {
    let mut s = format!(
        "<robot name=\"{}\">\n<link name=\"l0\">{INERTIAL}</link>\n",
        if star { "star" } else { "chain" }
    );
    for i in 1..=n {
        let parent = if star { 0 } else { i - 1 };
        let axis = if i % 2 == 1 { "1 0 0" } else { "0 1 0" };
        let _ = writeln!(
            s,
            "<link name=\"l{i}\">{INERTIAL}</link>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{parent}\"/><child link=\"l{i}\"/><origin xyz=\"0 0.01 0.5\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"5\"/></joint>"
        );
    }
    s.push_str("</robot>\n");
    s
}

/// DAG nodes of every expression of `parts` of `eq` (what the document writes).
pub(crate) fn document_nodes(eq: &Equations, parts: &[Part]) -> usize {
    let mut all: Vec<Expr> = Vec::new();
    for part in parts {
        match part {
            Part::V => all.extend(eq.v.as_slice()),
            Part::VBlocks => eq.v_blocks.iter().for_each(|m| all.extend(m.as_slice())),
            Part::X => eq.x.values().for_each(|m| all.extend(m.as_slice())),
            Part::H => eq.h.values().for_each(|m| all.extend(m.as_slice())),
            Part::M => all.extend(eq.m.as_slice()),
            Part::C => all.extend(eq.c.as_slice()),
            Part::Cp => all.extend(&eq.cp),
            Part::F => all.extend(&eq.f),
            Part::Q => all.extend(&eq.q_forces),
            Part::Coordinates | Part::Velocities => {}
        }
    }
    Expr::dag_size_all(&all)
}

/// Peak resident memory of this process in bytes (VmHWM), if `/proc` tells.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The child: `--child chain|star N all|sim` derives one model and prints one JSON line.
///
/// # Errors
/// A message for malformed arguments or a failed derivation.
pub(crate) fn child(args: &[String]) -> Result<(), String> {
    let [kind, n, mode] = args else { return Err("--child KIND N MODE".into()) };
    let n: usize = n.parse().map_err(|_| format!("--child: bad length {n}"))?;
    let parts: Vec<Part> = if mode == "all" { Part::ALL.to_vec() } else { SIMULATION.to_vec() };
    let text = urdf(n, kind == "star");
    let t = Instant::now();
    let (sys, params) = parse_urdf(&text, &UrdfOptions::default()).map_err(|e| e.to_string())?;
    let options = EquationsOptions { matrix_c: parts.contains(&Part::C) };
    let eq = create_model_sim_with(&sys, options).map_err(|e| e.to_string())?;
    let derived = t.elapsed().as_secs_f64();
    let json = EquationsReport::with_parts(&eq, &params, &parts).render(Emit::Json);
    let seconds = t.elapsed().as_secs_f64();
    let nodes = document_nodes(&eq, &parts);
    let out = serde_json::json!({
        "nodes": nodes,
        "bytes": json.len(),
        "derive": derived,
        "seconds": seconds,
        "peak": peak_memory(),
    });
    println!("{out}");
    Ok(())
}

/// One measured document.
#[derive(Clone, Copy)]
struct Cell {
    nodes: f64,
    bytes: f64,
    seconds: f64,
    peak: f64,
}

/// Runs one child under [`CHILD_LIMIT`].
fn measure(kind: &str, n: usize, mode: &str) -> Result<Cell, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut child = Command::new(exe)
        .args(["bench-dynamics", "--child", kind, &n.to_string(), mode])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    loop {
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            break;
        }
        if start.elapsed() > CHILD_LIMIT {
            // Only the child started here is stopped.
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("> {} s (stopped)", CHILD_LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!("failed: {}", err.lines().last().unwrap_or("no message")));
    }
    let v: Value = serde_json::from_slice(&out.stdout).map_err(|e| format!("unreadable: {e}"))?;
    let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    Ok(Cell { nodes: num("nodes"), bytes: num("bytes"), seconds: num("seconds"), peak: num("peak") })
}

/// Least-squares slope of `ln y` against `ln n`.
fn exponent(points: &[(usize, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(_, y)| y.is_finite() && *y > 0.0)
        .map(|(n, y)| ((*n as f64).ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let num: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = pts.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    (den > 0.0).then(|| num / den)
}

fn mb(b: f64) -> String {
    if b.is_finite() { format!("{:.1} MB", b / 1e6) } else { "-".into() }
}

fn cells(r: &Result<Cell, String>) -> String {
    match r {
        Ok(c) => format!("{:.0} | {} | {} | {}", c.nodes, mb(c.bytes), fmt_secs(c.seconds), mb(c.peak)),
        Err(msg) => format!("{msg} | - | - | -"),
    }
}

/// The table: chains of [`LONG_CHAINS`] and the [`STAR`]-joint star, whole document and
/// `--only M,Cp,F,Q`, with fitted exponents.
pub(crate) fn table() -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| URDF model | whole document: DAG nodes | JSON | time | peak memory | --only M,Cp,F,Q: DAG nodes | JSON | time | peak memory |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|");
    let mut full: Vec<(usize, Cell)> = Vec::new();
    let mut sim: Vec<(usize, Cell)> = Vec::new();
    let mut rows: Vec<(String, usize, &str)> =
        LONG_CHAINS.iter().map(|n| (format!("{n}-link chain"), *n, "chain")).collect();
    rows.push((format!("{STAR}-joint star"), STAR, "star"));
    for (name, n, kind) in rows {
        eprintln!("long chains: {name}");
        let a = if kind == "chain" && n > FULL_UP_TO {
            Err(format!("not run (n > {FULL_UP_TO})"))
        } else {
            measure(kind, n, "all")
        };
        let b = measure(kind, n, "sim");
        if kind == "chain" {
            if let Ok(c) = a {
                full.push((n, c));
            }
            if let Ok(c) = b {
                sim.push((n, c));
            }
        }
        let _ = writeln!(t, "| {name} | {} | {} |", cells(&a), cells(&b));
    }
    let fit = |rows: &[(usize, Cell)], f: fn(&Cell) -> f64| -> String {
        exponent(&rows.iter().map(|(n, c)| (*n, f(c))).collect::<Vec<_>>())
            .map_or("-".into(), |k| format!("n^{k:.2}"))
    };
    for (label, rows) in [("whole document", &full), ("--only M,Cp,F,Q", &sim)] {
        let _ = writeln!(
            t,
            "\nfitted on the chains, {label}: DAG nodes {}, JSON bytes {}, time {}, peak memory {}",
            fit(rows, |c| c.nodes),
            fit(rows, |c| c.bytes),
            fit(rows, |c| c.seconds),
            fit(rows, |c| c.peak)
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_exponent_of_a_power_law_is_its_power() {
        let pts: Vec<(usize, f64)> =
            [10, 20, 40, 80].iter().map(|n| (*n, 3.0 * (*n as f64).powf(2.5))).collect();
        assert!((exponent(&pts).unwrap() - 2.5).abs() < 1e-12);
        assert!(exponent(&pts[..1]).is_none());
    }

    #[test]
    fn the_star_hangs_every_link_on_the_base() {
        let (sys, _) = parse_urdf(&urdf(3, true), &UrdfOptions::default()).unwrap();
        let eq = create_model_sim_with(&sys, EquationsOptions { matrix_c: false }).unwrap();
        // Decoupled joints: M is diagonal.
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(eq.m[(i, j)].is_zero(), i != j);
            }
        }
    }
}
