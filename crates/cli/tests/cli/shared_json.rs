//! The shared JSON of `poincare dynamics MODEL --emit json` (docs/shared-format.md) read by
//! the documented Python reader, docs/examples/read_shared.py: the expressions rebuilt in
//! SymPy, and evaluated name by name, agree with `poincare dynamics MODEL --at … --set …` at
//! random states, for the steering vehicle, the double pendulum and the UR5 URDF of
//! example-robot-data.
//!
//! Without SymPy (or, for the UR5, without example-robot-data) a test prints that it skips,
//! unless `POINCARE_REQUIRE_PEERS=1`.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::common;

use common::{Resolved, Rng, poincare, repo};
use poincare_cas::{Expr, free_symbols_all, from_shared_json};
use serde::Deserialize;

/// Largest relative error accepted between the reader's numbers and `--at`'s.
const TOL: f64 = 1e-9;

/// Runs `python3 -c script args…` with `stdin`; standard output on success.
fn python(script: &str, args: &[&str], stdin: &str) -> Result<String, String> {
    let mut child = Command::new("python3")
        .arg("-c")
        .arg(script)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    child.stdin.take().expect("stdin").write_all(stdin.as_bytes()).expect("write to python3");
    let out = child.wait_with_output().expect("wait for python3");
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

fn have_sympy() -> bool {
    let have = python("import sympy", &[], "").is_ok();
    if !have {
        poincare_testkit::missing("SymPy", "pip install sympy");
    }
    have
}

/// example-robot-data's UR5 URDF, found through the package (its Python module where the
/// version has one, else the files the installed distribution lists).
const LOCATE_UR5: &str = r#"
import os
rel = os.path.join("ur_description", "urdf", "ur5_robot.urdf")
try:
    import example_robot_data
    print(os.path.join(example_robot_data.getModelPath(rel), rel))
except Exception:
    from importlib import metadata
    dist = metadata.distribution("example-robot-data")
    hits = [f for f in dist.files or [] if str(f).replace(os.sep, "/").endswith("robots/ur_description/urdf/ur5_robot.urdf")]
    print(dist.locate_file(hits[0]))
"#;

fn ur5() -> Option<PathBuf> {
    let path = python(LOCATE_UR5, &[], "").ok().map(|s| PathBuf::from(s.trim())).filter(|p| p.is_file());
    if path.is_none() {
        poincare_testkit::missing("example-robot-data", "pip install example-robot-data");
    }
    path
}

/// The document's strings as written (read with the intermediates under another key, so
/// that `from_shared_json` leaves them alone).
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct Raw {
    raw_intermediates: Vec<(String, String)>,
    V: Vec<Vec<String>>,
    V_blocks: Vec<Vec<Vec<String>>>,
    X: BTreeMap<String, Vec<Vec<String>>>,
    H: BTreeMap<String, Vec<Vec<String>>>,
    M: Vec<Vec<String>>,
    C: Vec<Vec<String>>,
    Cp: Vec<String>,
    F: Vec<String>,
    Q: Vec<String>,
}

impl Raw {
    fn read(doc: &str) -> Raw {
        assert!(doc.starts_with(r#"{"intermediates":["#), "{}", &doc[..doc.len().min(200)]);
        from_shared_json(&doc.replacen("\"intermediates\"", "\"raw_intermediates\"", 1))
            .expect("raw document")
    }

    /// Every output string, in document order.
    fn outputs(&self) -> Vec<&str> {
        let matrices = std::iter::once(&self.V)
            .chain(&self.V_blocks)
            .chain(self.X.values())
            .chain(self.H.values())
            .chain([&self.M, &self.C]);
        let entries = matrices.flat_map(|m| m.iter().flatten());
        entries.chain(&self.Cp).chain(&self.F).chain(&self.Q).map(String::as_str).collect()
    }
}

/// The names a plain-syntax string mentions (symbols and function names).
fn names(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
}

/// The intermediates are `_1, _2, …, _a, …` (one prefix of underscores, a base-36 serial),
/// each definition refers to earlier names only, and every name is used by a later definition
/// or an output. Returns the count.
fn check_intermediates(raw: &Raw) -> usize {
    let list = &raw.raw_intermediates;
    let Some((first, _)) = list.first() else { return 0 };
    let prefix = &first[..first.len() - first.trim_start_matches('_').len()];
    assert!(!prefix.is_empty(), "{first}");
    let index = |name: &str| -> Option<usize> {
        name.strip_prefix(prefix)
            .filter(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit() || b.is_ascii_lowercase()))
            .and_then(|k| usize::from_str_radix(k, 36).ok())
    };
    let mut used = vec![0usize; list.len() + 1];
    for (i, (name, def)) in list.iter().enumerate() {
        assert_eq!(index(name), Some(i + 1), "intermediate {i}: {name}");
        for n in names(def).filter_map(index) {
            assert!(n <= i, "{name} = {def} refers to a later name");
            used[n] += 1;
        }
    }
    for s in raw.outputs() {
        for n in names(s).filter_map(index) {
            assert!(n <= list.len(), "`{s}` refers to an undefined name");
            used[n] += 1;
        }
    }
    for (i, (name, _)) in list.iter().enumerate() {
        assert!(used[i + 1] > 0, "{name} is never used");
    }
    list.len()
}

/// The request to the reader: the document itself and the states, `[{name: value}, …]`.
const CHECK: &str = r#"
import json, sys
sys.path.insert(0, sys.argv[1])
import sympy
import read_shared

req = json.load(sys.stdin)
doc = req["doc"]
eqs = read_shared.load(doc)
symbols = set()
for key in ("M", "Cp", "F", "Q"):
    symbols |= {str(s) for s in eqs[key].free_symbols}
results = []
for values in req["states"]:
    by_name = read_shared.evaluate(doc, values)
    subs = {sympy.Symbol(k): sympy.Float(v) for k, v in values.items()}
    rebuilt = {}
    for key in ("M", "Cp", "F", "Q"):
        m = eqs[key].subs(subs).evalf()
        rebuilt[key] = [[float(x) for x in m.row(i)] for i in range(m.rows)]
    for key in ("Cp", "F", "Q"):
        rebuilt[key] = [r[0] for r in rebuilt[key]]
    M = sympy.Matrix(by_name["M"])
    rhs = sympy.Matrix(by_name["Q"]) - sympy.Matrix(by_name["Cp"]) - sympy.Matrix(by_name["F"])
    by_name["pdot"] = [float(x) for x in M.LUsolve(rhs)]
    results.append({"evaluate": {k: by_name[k] for k in ("M", "Cp", "F", "Q", "pdot")}, "rebuilt": rebuilt})
print(json.dumps({"symbols": sorted(symbols), "results": results}))
"#;

/// Numbers of one state.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct Numbers {
    M: Vec<Vec<f64>>,
    Cp: Vec<f64>,
    F: Vec<f64>,
    Q: Vec<f64>,
    pdot: Option<Vec<f64>>,
}

#[derive(Deserialize)]
struct ReaderResult {
    evaluate: Numbers,
    rebuilt: Numbers,
}

#[derive(Deserialize)]
struct ReaderAnswer {
    symbols: Vec<String>,
    results: Vec<ReaderResult>,
}

/// Largest |a − b| over the largest |b| of one output (a matrix's entries compared at the
/// scale of that matrix, so that entries that cancel to rounding noise do not count as
/// large relative errors); absolute for an output that is rounding noise as a whole (the
/// steering vehicle's F, zero up to 1e-16 since gravity does no work on the plane).
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale <= 1e-12 { diff } else { diff / scale }
}

/// The errors of `got` against `want`, per output.
fn compare(what: &str, got: &Numbers, want: &Numbers) -> f64 {
    let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
    let mut worst = 0.0f64;
    let mut pairs = vec![
        ("M", flat(&got.M), flat(&want.M)),
        ("Cp", got.Cp.clone(), want.Cp.clone()),
        ("F", got.F.clone(), want.F.clone()),
        ("Q", got.Q.clone(), want.Q.clone()),
    ];
    if let (Some(a), Some(b)) = (&got.pdot, &want.pdot) {
        pairs.push(("pdot", a.clone(), b.clone()));
    }
    for (name, a, b) in pairs {
        let e = rel_err(&a, &b);
        assert!(e < TOL, "{what}: {name} differs by {e:e}\n  reader {a:?}\n  --at   {b:?}");
        worst = worst.max(e);
    }
    worst
}

/// What one model's check measured.
struct Measured {
    doc: String,
    intermediates: usize,
    worst: f64,
}

/// Emits the model's JSON, checks its intermediates, and compares the reader's numbers at
/// three random states with `--at`.
fn check_model(model: &Path, extra: &[&str], seed: u64) -> Measured {
    let model = model.to_str().expect("a UTF-8 path");
    let mut args = vec!["dynamics", model];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--emit", "json"]);
    let (code, doc, err) = poincare(&args);
    assert_eq!(code, 0, "{err}");
    let resolved: Resolved = from_shared_json(&doc).unwrap_or_else(|e| panic!("{model}: {e}"));
    let raw = Raw::read(&doc);
    let intermediates = check_intermediates(&raw);
    let shapes = |r: &Resolved| {
        (
            r.V.len(),
            r.V_blocks.len(),
            r.X.len(),
            r.H.len(),
            r.M.len(),
            r.C.len(),
            r.Cp.len(),
            r.F.len(),
            r.Q.len(),
        )
    };
    let n = resolved.p.len();
    assert_eq!(
        shapes(&resolved),
        (resolved.q.len(), resolved.V_blocks.len(), raw.X.len(), raw.H.len(), n, n, n, n, n)
    );

    // The symbols to give values: q, p, the declared parameters and whatever else the
    // equations use (the inputs of Q).
    let outputs: Vec<Expr> = resolved
        .M
        .iter()
        .flatten()
        .chain(&resolved.Cp)
        .chain(&resolved.F)
        .chain(&resolved.Q)
        .copied()
        .collect();
    let states: Vec<Expr> = resolved.q.iter().chain(&resolved.p).copied().collect();
    let mut others: Vec<Expr> = resolved.parameters.clone();
    for s in free_symbols_all(&outputs) {
        if !states.contains(&s) && !others.contains(&s) {
            others.push(s);
        }
    }
    let name = |e: &Expr| e.as_symbol().expect("a symbol").to_string();
    let mut rng = Rng(seed);
    let mut requests = Vec::new();
    let mut at_outputs = Vec::new();
    for _ in 0..3 {
        let mut values: Vec<(String, f64)> = Vec::new();
        values.extend(resolved.q.iter().map(|s| (name(s), rng.uniform(-1.5, 1.5))));
        values.extend(resolved.p.iter().map(|s| (name(s), rng.uniform(-1.5, 1.5))));
        values.extend(others.iter().map(|s| (name(s), rng.uniform(0.5, 2.0))));
        let at: Vec<String> = values[..states.len()].iter().map(|(k, v)| format!("{k}={v:?}")).collect();
        let at = at.join(",");
        let sets: Vec<String> = values[states.len()..].iter().map(|(k, v)| format!("{k}={v:?}")).collect();
        let mut args = vec!["dynamics", model];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--at", &at]);
        for s in &sets {
            args.extend_from_slice(&["--set", s]);
        }
        let (code, out, err) = poincare(&args);
        assert_eq!(code, 0, "{err}");
        at_outputs.push(from_shared_json::<Numbers>(&out).expect("numbers from --at"));
        let fields: Vec<String> = values.iter().map(|(k, v)| format!("\"{k}\": {v:?}")).collect();
        requests.push(format!("{{{}}}", fields.join(", ")));
    }
    let request = format!("{{\"doc\": {doc}, \"states\": [{}]}}", requests.join(", "));
    let dir = repo("docs/examples");
    let answer = python(CHECK, &[dir.to_str().expect("a UTF-8 path")], &request)
        .unwrap_or_else(|e| panic!("read_shared.py on {model}:\n{e}"));
    let answer: ReaderAnswer = from_shared_json(&answer).expect("the reader's JSON");

    // The reader sees the symbols the CAS sees.
    let mut ours: Vec<String> = free_symbols_all(&outputs).iter().map(name).collect();
    ours.sort();
    let mut theirs = answer.symbols.clone();
    theirs.sort();
    assert_eq!(theirs, ours, "{model}: free symbols of M, Cp, F, Q");

    let mut worst = 0.0f64;
    for (k, (r, at)) in answer.results.iter().zip(&at_outputs).enumerate() {
        worst = worst.max(compare(&format!("{model} state {k}, evaluated by name"), &r.evaluate, at));
        worst = worst.max(compare(&format!("{model} state {k}, rebuilt in SymPy"), &r.rebuilt, at));
    }
    assert_eq!(answer.results.len(), 3);
    println!("{model}: {} bytes, {intermediates} intermediates, worst relative error {worst:.1e}", doc.len());
    Measured { doc, intermediates, worst }
}

/// The length of the document's expressions printed as trees (names replaced).
fn tree_print_len(doc: &str) -> usize {
    let r: Resolved = from_shared_json(doc).expect("document");
    let rows = |m: &[Vec<Expr>]| m.iter().flatten().map(|e| e.to_string().len()).sum::<usize>();
    rows(&r.V)
        + r.V_blocks.iter().map(|m| rows(m)).sum::<usize>()
        + r.X.values().chain(r.H.values()).map(|m| rows(m)).sum::<usize>()
        + rows(&r.M)
        + rows(&r.C)
        + r.Cp.iter().chain(&r.F).chain(&r.Q).map(|e| e.to_string().len()).sum::<usize>()
}

#[test]
fn steering_vehicle_read_back_in_sympy() {
    let model = repo("crates/multibody/models/steering_vehicle.toml");
    let (code, doc, err) = poincare(&["dynamics", model.to_str().unwrap(), "--emit", "json"]);
    assert_eq!(code, 0, "{err}");
    // Shared, the vehicle's document is smaller than its expressions printed as trees.
    let tree = tree_print_len(&doc);
    println!("steering vehicle: {} bytes shared, {tree} bytes of expressions printed as trees", doc.len());
    assert!(doc.len() < tree, "{} >= {tree}", doc.len());
    if !have_sympy() {
        return;
    }
    let m = check_model(&model, &[], 0x9e37_79b9_7f4a_7c15);
    assert!(m.intermediates > 10, "{} intermediates", m.intermediates);
    assert!(m.worst < TOL && m.doc == doc);
}

#[test]
fn double_pendulum_read_back_in_sympy() {
    if !have_sympy() {
        return;
    }
    let m = check_model(&repo("docs/examples/double_pendulum.toml"), &[], 0x2545_f491_4f6c_dd1d);
    assert!(m.intermediates > 0);
}

#[test]
fn ur5_urdf_read_back_in_sympy() {
    if !have_sympy() {
        return;
    }
    let Some(urdf) = ur5() else { return };
    let m = check_model(&urdf, &[], 0x1234_5678_9abc_def1);
    assert!(m.intermediates > 100, "{} intermediates", m.intermediates);
    // Printed as trees, the UR5's equations are two orders of magnitude longer.
    let tree = tree_print_len(&m.doc);
    println!("UR5: {} bytes shared, {tree} bytes of expressions printed as trees", m.doc.len());
    assert!(m.doc.len() * 50 < tree, "{} vs {tree}", m.doc.len());
}
