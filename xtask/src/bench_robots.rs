//! `cargo xtask bench-robots`: real robot descriptions end to end, in one table.
//!
//! Rows: the URDFs of UR5 and Panda (fixed base) and Solo12, ANYmal C and Talos full
//! (floating base) from example-robot-data, located by `crates/multibody/tests/peers/
//! pinocchio_urdf.py` as the URDF tests do, and the rotated 20- and 40-link chains
//! (`models::rotated_chain(n, 1)`). Mimic joints are independent joints, as Pinocchio reads
//! them by default.
//!
//! Columns: the derivation of the equations (`create_model_sim`, loading included; cold, and
//! warm median of [`REPEATS`]), DAG nodes of (M, C p, F, Q), bytes of the JSON report; the
//! derivation of the articulated-body forward dynamics (`forward_dynamics`, loading included,
//! cold and warm) and its DAG nodes; the forward-dynamics ODE in the states (q, p),
//! `q' = V p`, `p' = forward_dynamics` (plain expressions, no solve at run time; the actuator
//! torques `tau_*` parameters at random values): its JIT compile time, its JIT right-hand side
//! per call over random states, and the generated C's (`cc -O2`); for reference the JIT
//! right-hand side of the M-solve form `poincare simulate` builds from the equations
//! (`M p' = Q − C p − F`, sparse `LᵀL` at run time); Pinocchio's `aba`, `crba` and `rnea` per
//! call timed in C++ by `xtask/peers/pinocchio_bench.cpp`, built once per run against the pip
//! `pin` package with g++ (cached under `target/`); and the ratios of the JIT and C forward
//! dynamics to `aba`.
//!
//! A second table follows, "constrained forward dynamics" of closed-loop mechanisms against
//! Pinocchio's `constraintDynamics` ([`crate::bench_constrained`]); `--constrained-only` prints
//! that table alone. A third, "MJCF models against MuJoCo" (dm_control's humanoid, Gymnasium's
//! ant, walker2d and half_cheetah read by `load_mjcf`), times the forward dynamics against
//! MuJoCo's `mj_forward` and `mj_fwdAcceleration` ([`crate::bench_mjcf`]); `--mjcf-only` prints
//! that table alone. A fourth, "derivatives of the forward dynamics", times the JIT-compiled
//! `∂p'/∂(q, p, τ)` against Pinocchio's `computeABADerivatives` ([`crate::bench_derivatives`]);
//! `--derivatives-only` prints that table alone.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use poincare_cas::{Expr, free_symbols_all};
use poincare_jit::CompiledModel;
use poincare_model::{MassBlock, OdeModel, OdeSystem};
use poincare_multibody::{
    Emit, Equations, EquationsReport, FirstOrder, ForwardDynamics, MultibodyError, MultibodySystem,
    UrdfOptions, forward_dynamics, load_urdf, models,
};
use serde_json::{Value, json};

use crate::bench_dynamics::{REPEATS, derive};
use crate::bench_jit::ns_per_call;
use crate::bench_jit::pinocchio::random_state;
use crate::c_timing::{c_rhs_per_call, max_rel_diff};
use crate::timing::{fmt_secs, load_average, machine_line, median};

const PIN_HINT: &str = "peer not installed (apt-get install libeigen3-dev liburdfdom-headers-dev; pip install pin example-robot-data)";
/// The script the URDF tests locate example-robot-data's files with.
const LOCATE: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../crates/multibody/tests/peers/pinocchio_urdf.py");
/// Random states the forward dynamics cycle through.
const STATES: usize = 8;
/// C and JIT derivatives must agree to this (relative to the largest) at the checked state.
const C_TOL: f64 = 1e-9;

/// A row's model.
enum Source {
    /// A file under example-robot-data's robots folder, with a floating base or not.
    Urdf(&'static str, bool),
    /// `models::rotated_chain(n, 1)`.
    Chain(usize),
}

const CASES: [(&str, Source); 7] = [
    ("UR5", Source::Urdf("ur_description/urdf/ur5_robot.urdf", false)),
    ("Panda", Source::Urdf("panda_description/urdf/panda.urdf", false)),
    ("Solo12", Source::Urdf("solo_description/robots/solo12.urdf", true)),
    ("ANYmal C", Source::Urdf("anymal_c_simple_description/urdf/anymal.urdf", true)),
    ("Talos full", Source::Urdf("talos_data/robots/talos_full_v2.urdf", true)),
    ("rotated 20-link chain", Source::Chain(20)),
    ("rotated 40-link chain", Source::Chain(40)),
];

/// Pinocchio's figures for one robot.
struct Pin {
    nv: usize,
    aba_ns: f64,
    crba_ns: f64,
    rnea_ns: f64,
}

/// One measured row.
struct Row {
    name: String,
    dof: usize,
    cold_s: f64,
    warm_s: f64,
    nodes: usize,
    json: usize,
    aba_cold_s: f64,
    aba_warm_s: f64,
    aba_nodes: usize,
    compile_s: f64,
    jit_ns: f64,
    c_ns: Result<f64, String>,
    msolve_ns: f64,
    pin: Result<Pin, String>,
}

/// Runs the benchmark and prints the table, then the constrained one (alone with
/// `--constrained-only`) and the MJCF one (alone with `--mjcf-only`).
///
/// # Errors
/// A message when a model fails to load, derive, compile or evaluate.
pub fn run(args: &[String]) -> Result<(), String> {
    let load_before = load_average();
    let robots = locate_robots();
    if args.iter().any(|a| a == "--constrained-only") {
        return crate::bench_constrained::run(&robots);
    }
    if args.iter().any(|a| a == "--mjcf-only") {
        return crate::bench_mjcf::run();
    }
    if args.iter().any(|a| a == "--derivatives-only") {
        return crate::bench_derivatives::run(&robots);
    }
    let harness = build_harness();
    // Measured rows, or the name and why not (a robot file is missing).
    let mut rows: Vec<Result<Row, (&str, String)>> = Vec::new();
    let mut version = None;
    for (name, source) in &CASES {
        let row = match source {
            Source::Urdf(relative, floating) => {
                let path = match &robots {
                    Ok(dir) => dir.join(relative),
                    Err(msg) => {
                        rows.push(Err((name, msg.clone())));
                        continue;
                    }
                };
                if !path.is_file() {
                    rows.push(Err((name, format!("{} is missing: {PIN_HINT}", path.display()))));
                    continue;
                }
                let options = UrdfOptions {
                    floating_base: *floating,
                    mimic_as_independent: true,
                    ..UrdfOptions::default()
                };
                let pin = match &harness {
                    Ok(exe) => {
                        eprintln!("Pinocchio, {name}");
                        pinocchio(exe, &path, *floating)
                    }
                    Err(msg) => Err(msg.clone()),
                };
                if let Ok((_, v)) = &pin {
                    version = Some(v.clone());
                }
                let load = || load_urdf(&path, &options).map(|(sys, _)| sys);
                measure(name, load, pin.map(|p| p.0))?
            }
            Source::Chain(n) => {
                measure(name, || models::rotated_chain(*n, 1), Err("- (no URDF)".to_string()))?
            }
        };
        rows.push(Ok(row));
    }
    let machine = machine_line(&load_before);
    println!("# bench-robots\n");
    println!("{machine}\n");
    print!("{}", table(&rows, version.as_deref()));
    println!(
        "\nDerivation: `create_model_sim` with loading the URDF (or building the chain), the first run (cold) and \
         the median of {REPEATS} more (warm). DAG nodes: distinct nodes of M, C p, F and Q together. JSON: bytes of \
         `EquationsReport::render(Emit::Json)` (the shared document of `poincare dynamics --emit json`). ABA \
         derivation: `forward_dynamics` (the articulated-body algorithm traced over expressions) with loading, \
         cold / warm as above; ABA DAG nodes: distinct nodes of q' and p'. JIT compile: `CompiledModel::new` of the \
         forward-dynamics ODE (states q, p; q' = V p; p' from `forward_dynamics`, no solve at run time; the \
         actuator torques tau_* parameters at random values), median of 3. JIT and C: ns per call of its \
         right-hand side (JIT: `ModelSystem::rhs` cycling over {STATES} random states; C: `emit_c` compiled with \
         `cc -O2`, at one of them with ulp-sized steps; both medians of 5 batches of about 0.1 s). JIT M solve: \
         the same for the M-solve ODE (`M p' = Q − C p − F` with sparse LᵀL at run time), which must agree to \
         {C_TOL:.0e}. Pinocchio: `aba(q, v, tau)`, `crba(q)` and `rnea(q, v, a)` in C++ (the library's explicit \
         instantiations, harness built with g++ -O2), cycling over {STATES} random states, median of 5 batches. \
         Ratios below 1: poincare is faster than aba. nv: Pinocchio's velocity count, which must equal the DOF."
    );
    let measured: Vec<&Row> = rows.iter().filter_map(|r| r.as_ref().ok()).collect();
    println!("\n{}", targets(&measured));
    crate::bench_derivatives::run(&robots)?;
    crate::bench_constrained::run(&robots)?;
    crate::bench_mjcf::run()
}

/// Derives, sizes, compiles and times one model.
fn measure(
    name: &str,
    build: impl Fn() -> Result<MultibodySystem, MultibodyError>,
    pin: Result<Pin, String>,
) -> Result<Row, String> {
    eprintln!("deriving {name}");
    let (cold_s, warm_s, eq) = derive(&build).map_err(|e| format!("{name}: {e}"))?;
    let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
    all.extend(&eq.cp);
    all.extend(&eq.f);
    all.extend(&eq.q_forces);
    let nodes = Expr::dag_size_all(&all);
    let json = EquationsReport::new(&eq, &[]).render(Emit::Json).len();
    eprintln!("articulated-body forward dynamics, {name}");
    let (aba_cold_s, aba_warm_s, fd) = derive_aba(&build).map_err(|e| format!("{name}: {e}"))?;
    let aba_nodes = Expr::dag_size_all(&fd.rhs());
    let model = aba_model(name, &fd)?;
    let e = |x: poincare_jit::JitError| format!("{name}: {x}");
    let m = |x: poincare_model::ModelError| format!("{name}: {x}");
    eprintln!("JIT compile, {name}");
    let (mut compiled, mut times) = (None, Vec::new());
    for _ in 0..3 {
        drop(compiled.take());
        let t = Instant::now();
        compiled = Some(CompiledModel::new(&model, false).map_err(e)?);
        times.push(t.elapsed().as_secs_f64());
    }
    let compile_s = median(&mut times);
    let compiled = compiled.ok_or("no compile")?;
    let theta = model.parameter_values(&[]).map_err(m)?;
    let mut sys = compiled.bind(&[], &theta).map_err(m)?;
    let nx = model.n_states();
    let states: Vec<Vec<f64>> = (0..STATES).map(|k| random_state(nx, 0xB07 + k as u64)).collect();
    let mut dx = vec![0.0; nx];
    sys.rhs(0.0, &states[0], &mut dx).map_err(m)?;
    let dx0 = dx.clone();
    let jit_ns = time_rhs(&mut sys, &states, nx).ok_or(format!("{name}: JIT RHS failed"))?;
    // The M-solve form, for reference; it must give the same derivatives.
    let msolve = msolve_model(name, &eq, &model)?;
    let msolve_compiled = CompiledModel::new(&msolve, false).map_err(e)?;
    let mut msys = msolve_compiled.bind(&[], &theta).map_err(m)?;
    let mut dx_m = vec![0.0; nx];
    msys.rhs(0.0, &states[0], &mut dx_m).map_err(m)?;
    let d = max_rel_diff(&dx_m, &dx0);
    if d > C_TOL {
        return Err(format!(
            "{name}: the M solve differs from the articulated-body forward dynamics by {d:.1e}"
        ));
    }
    let msolve_ns = time_rhs(&mut msys, &states, nx).ok_or(format!("{name}: M-solve RHS failed"))?;
    eprintln!("C, {name}");
    let mut args = vec![0.0];
    args.extend(&states[0]);
    args.extend(&theta);
    let c_ns = c_rhs_per_call(&model, &args, 0).and_then(|c| {
        let d = max_rel_diff(&c.dx, &dx0);
        if d <= C_TOL { Ok(c.ns_per_call) } else { Err(format!("C differs from the JIT by {d:.1e}")) }
    });
    let dof = eq.p.len();
    let pin = pin.and_then(|p| {
        if p.nv == dof { Ok(p) } else { Err(format!("Pinocchio has nv = {}, not {dof}", p.nv)) }
    });
    Ok(Row {
        name: name.to_string(),
        dof,
        cold_s,
        warm_s,
        nodes,
        json,
        aba_cold_s,
        aba_warm_s,
        aba_nodes,
        compile_s,
        jit_ns,
        c_ns,
        msolve_ns,
        pin,
    })
}

/// ns per call of `sys`'s right-hand side cycling over `states`; `None` when a call fails.
pub(crate) fn time_rhs(sys: &mut impl OdeSystem, states: &[Vec<f64>], nx: usize) -> Option<f64> {
    let mut dx = vec![0.0; nx];
    let (mut k, mut ok) = (0usize, true);
    let ns = ns_per_call(|| {
        k = (k + 1) % states.len();
        ok &= sys.rhs(0.0, black_box(&states[k]), &mut dx).is_ok();
        black_box(&dx);
    });
    ok.then_some(ns)
}

/// Cold and warm (median of [`REPEATS`]) times of `forward_dynamics`, building the system
/// included.
pub(crate) fn derive_aba(
    build: impl Fn() -> Result<MultibodySystem, MultibodyError>,
) -> Result<(f64, f64, ForwardDynamics), String> {
    let e = |x: MultibodyError| x.to_string();
    let t = Instant::now();
    let fd = forward_dynamics(&build().map_err(e)?).map_err(e)?;
    let cold = t.elapsed().as_secs_f64();
    let mut warm = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        forward_dynamics(&build().map_err(e)?).map_err(e)?;
        warm.push(t.elapsed().as_secs_f64());
    }
    Ok((cold, median(&mut warm), fd))
}

/// The articulated-body forward-dynamics ODE: states `(q, p)`, `q' = V p`, `p'` explicit;
/// every other symbol (the actuator torques) a parameter with a random value in [-1, 1].
fn aba_model(name: &str, fd: &ForwardDynamics) -> Result<OdeModel, String> {
    let t = Expr::symbol("t");
    let mut states = fd.q.clone();
    states.extend_from_slice(&fd.p);
    let symbols: Vec<Expr> =
        free_symbols_all(&fd.rhs()).into_iter().filter(|s| !states.contains(s) && *s != t).collect();
    let values = random_state(symbols.len(), 0x7A0);
    let mut b = OdeModel::builder(t).name("robot").states(&fd.q, &fd.q_dot).states(&fd.p, &fd.p_dot);
    for (s, v) in symbols.iter().zip(values) {
        b = b.parameter(*s, Some(v));
    }
    b.build().map_err(|e| format!("{name}: {e}"))
}

/// The M-solve ODE of `eq` with the parameters of `like` (same order and values).
fn msolve_model(name: &str, eq: &Equations, like: &OdeModel) -> Result<OdeModel, String> {
    let fo = FirstOrder::new(eq);
    let t = Expr::symbol("t");
    let mut b = OdeModel::builder(t).name("robot").states(&fo.q, &fo.q_dot).states(&fo.p, &fo.rhs);
    b = b.mass_block(MassBlock::new(fo.q.len(), fo.m.clone()));
    let values = like.parameter_defaults();
    for (s, v) in like.parameters().iter().zip(values) {
        b = b.parameter(*s, *v);
    }
    b.build().map_err(|e| format!("{name}: {e}"))
}

/// example-robot-data's robots folder, found by the URDF tests' peer script.
fn locate_robots() -> Result<PathBuf, String> {
    let mut child = Command::new("python3")
        .arg(LOCATE)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|_| PIN_HINT.to_string())?;
    let request = json!({"action": "locate", "files": ["."]}).to_string();
    if let Some(mut stdin) = child.stdin.take() {
        std::io::Write::write_all(&mut stdin, request.as_bytes()).map_err(|e| e.to_string())?;
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let v: Value = serde_json::from_slice(&out.stdout).map_err(|_| PIN_HINT.to_string())?;
    if v.get("error").is_some() {
        return Err(PIN_HINT.into());
    }
    let dir = PathBuf::from(v["paths"][0].as_str().ok_or(PIN_HINT)?);
    if dir.is_dir() { Ok(dir) } else { Err(PIN_HINT.into()) }
}

/// The prefix of the pip `pin` package (with `include/pinocchio` and the CMake config).
fn pinocchio_prefix() -> Result<PathBuf, String> {
    let out = Command::new("python3")
        .args(["-c", "import os, pinocchio; print(os.path.dirname(pinocchio.__file__))"])
        .stderr(Stdio::null())
        .output()
        .map_err(|_| PIN_HINT.to_string())?;
    if !out.status.success() {
        return Err(PIN_HINT.into());
    }
    let module = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    // The module lives in PREFIX/lib/pythonX.Y/site-packages/pinocchio.
    module
        .ancestors()
        .find(|p| p.join("include/pinocchio").is_dir() && targets_file(p).is_file())
        .map(Path::to_path_buf)
        .ok_or(PIN_HINT.into())
}

fn targets_file(prefix: &Path) -> PathBuf {
    prefix.join("lib/cmake/pinocchio/pinocchioTargets.cmake")
}

/// The compile definitions a CMake consumer of `pinocchio::pinocchio_parsers` gets from
/// `pinocchio_headers` and `pinocchio_parsers` (generator expressions dropped; the harness
/// uses no collision, so `pinocchio_collision`'s definitions and coal's are left out).
fn compile_definitions(prefix: &Path) -> Result<Vec<String>, String> {
    let text = std::fs::read_to_string(targets_file(prefix)).map_err(|_| PIN_HINT.to_string())?;
    let mut defs = Vec::new();
    for target in ["pinocchio::pinocchio_headers", "pinocchio::pinocchio_parsers"] {
        let start = text
            .find(&format!("set_target_properties({target} PROPERTIES"))
            .ok_or(format!("no {target} in the Pinocchio CMake config"))?;
        let block = &text[start..];
        let block = &block[..block.find(')').unwrap_or(block.len())];
        let Some(line) = block.lines().find(|l| l.trim_start().starts_with("INTERFACE_COMPILE_DEFINITIONS"))
        else {
            continue;
        };
        let list = line.split('"').nth(1).unwrap_or("");
        for d in list.split(';').filter(|d| !d.is_empty() && !d.contains('$')) {
            if !defs.iter().any(|x| x == d) {
                defs.push(d.to_string());
            }
        }
    }
    Ok(defs)
}

/// Eigen's include folder: pkg-config's, or Debian's default.
fn eigen_include() -> String {
    Command::new("pkg-config")
        .args(["--cflags-only-I", "eigen3"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8_lossy(&o.stdout).split_whitespace().next().map(|s| s.to_string()))
        .and_then(|s| s.strip_prefix("-I").map(str::to_string))
        .unwrap_or_else(|| "/usr/include/eigen3".into())
}

/// Builds the C++ harness (once per run; reused while its source and command are unchanged)
/// and returns its path, or a table cell saying why not.
fn build_harness() -> Result<PathBuf, String> {
    build_peer("pinocchio_bench.cpp", "pinocchio_bench", &[], PIN_HINT)
}

/// Builds the C++ peer `xtask/peers/<source>` against the pip `pin` package with g++ -O2 (and
/// `extra` flags) into `target/xtask-peers/<exe>`, once: reused while its source and command
/// are unchanged. Returns its path, or a table cell saying why not (`hint` when Pinocchio, its
/// headers or g++ are missing).
pub(crate) fn build_peer(source: &str, exe: &str, extra: &[&str], hint: &str) -> Result<PathBuf, String> {
    build_peer_with_hint(source, exe, extra).map_err(|e| if e == PIN_HINT { hint.to_string() } else { e })
}

fn build_peer_with_hint(source: &str, exe_name: &str, extra: &[&str]) -> Result<PathBuf, String> {
    let prefix = pinocchio_prefix()?;
    let lib = prefix.join("lib");
    for l in ["libpinocchio_default.so", "libpinocchio_parsers.so"] {
        if !lib.join(l).is_file() {
            return Err(PIN_HINT.into());
        }
    }
    let src = crate::peers::peers_dir().join(source);
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or(Path::new("."));
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| workspace.join("target"), PathBuf::from);
    let dir = target.join("xtask-peers");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let exe = dir.join(exe_name);
    let mut args: Vec<String> = vec!["-std=c++17".into(), "-O2".into(), "-DNDEBUG".into()];
    args.extend(extra.iter().map(|f| f.to_string()));
    args.extend(compile_definitions(&prefix)?.iter().map(|d| format!("-D{d}")));
    args.push(format!("-I{}", prefix.join("include").display()));
    args.push(format!("-I{}", eigen_include()));
    args.push(src.display().to_string());
    args.extend(["-o".into(), exe.display().to_string()]);
    args.push(format!("-L{}", lib.display()));
    args.push(format!("-Wl,-rpath,{}", lib.display()));
    args.extend(["-lpinocchio_parsers".into(), "-lpinocchio_default".into()]);
    let command = format!("g++ {}", args.join(" "));
    let stamp = dir.join(format!("{exe_name}.cmd"));
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let fresh = std::fs::read_to_string(&stamp).is_ok_and(|s| s == command)
        && matches!((modified(&exe), modified(&src)), (Some(e), Some(s)) if e >= s);
    if fresh {
        return Ok(exe);
    }
    eprintln!("building {}", exe.display());
    let _ = std::fs::remove_file(&stamp);
    let out = Command::new("g++").args(&args).output().map_err(|_| PIN_HINT.to_string())?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        if err.contains("No such file or directory") || err.contains("cannot find -l") {
            return Err(PIN_HINT.into());
        }
        let line = err.lines().find(|l| l.contains("error")).or_else(|| err.lines().next());
        return Err(format!("peer build failed: {}", line.unwrap_or("")));
    }
    std::fs::write(&stamp, &command).map_err(|e| e.to_string())?;
    Ok(exe)
}

/// Runs the harness on one URDF: the figures and Pinocchio's version, or a table cell.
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
        crba_ns: num("crba_ns")?,
        rnea_ns: num("rnea_ns")?,
    };
    Ok((pin, v["version"].as_str().unwrap_or("?").to_string()))
}

fn table(rows: &[Result<Row, (&str, String)>], version: Option<&str>) -> String {
    let pin = version.map_or("Pinocchio".to_string(), |v| format!("Pinocchio {v}"));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| model | DOF | derivation (cold) | derivation (warm, median of {REPEATS}) | DAG nodes (M, Cp, F, Q) | JSON bytes | ABA derivation (cold / warm) | ABA DAG nodes | JIT compile | JIT fwd dynamics | C -O2 fwd dynamics | JIT M solve (reference) | {pin} aba | crba | rnea | nv | JIT / aba | C / aba |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let ns = |x: f64| fmt_secs(x * 1e-9);
    for r in rows {
        let r = match r {
            Ok(r) => r,
            Err((name, msg)) => {
                let _ = writeln!(
                    t,
                    "| {name} | - | not run: {msg} | - | - | - | - | - | - | - | - | - | - | - | - | - | - | - |"
                );
                continue;
            }
        };
        let c = r.c_ns.as_ref().map_or_else(|e| format!("C unavailable: {e}"), |&c| ns(c));
        let pin_cells = match &r.pin {
            Ok(p) => {
                let c_ratio = r.c_ns.as_ref().map_or("-".into(), |c| format!("{:.2}", c / p.aba_ns));
                format!(
                    "{} | {} | {} | {} | {:.2} | {c_ratio}",
                    ns(p.aba_ns),
                    ns(p.crba_ns),
                    ns(p.rnea_ns),
                    p.nv,
                    r.jit_ns / p.aba_ns
                )
            }
            Err(msg) => format!("{msg} | - | - | - | - | -"),
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} / {} | {} | {} | {} | {c} | {} | {pin_cells} |",
            r.name,
            r.dof,
            fmt_secs(r.cold_s),
            fmt_secs(r.warm_s),
            r.nodes,
            r.json,
            fmt_secs(r.aba_cold_s),
            fmt_secs(r.aba_warm_s),
            r.aba_nodes,
            fmt_secs(r.compile_s),
            ns(r.jit_ns),
            ns(r.msolve_ns),
        );
    }
    t
}

/// The targets: derivation (UR5 < 50 ms, Talos < 2 s, the equations and the ABA), Talos's JSON < 5 MB and JIT compile
/// < 1 s, forward dynamics ≤ aba (≤ 1.5x on Talos).
fn targets(rows: &[&Row]) -> String {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut t = String::from("Targets:\n");
    let find = |n: &str| rows.iter().find(|r| r.name == n);
    for (name, limit, label) in [("UR5", 0.05, "50 ms"), ("Talos full", 2.0, "2 s")] {
        if let Some(r) = find(name) {
            let _ = writeln!(
                t,
                "- {name} derivation < {label}: cold {} ({}), warm {} ({})",
                fmt_secs(r.cold_s),
                yes(r.cold_s < limit),
                fmt_secs(r.warm_s),
                yes(r.warm_s < limit)
            );
        }
    }
    if let Some(r) = find("Talos full") {
        let _ = writeln!(
            t,
            "- Talos full ABA derivation < 2 s: cold {} ({}), warm {} ({})",
            fmt_secs(r.aba_cold_s),
            yes(r.aba_cold_s < 2.0),
            fmt_secs(r.aba_warm_s),
            yes(r.aba_warm_s < 2.0)
        );
        let _ = writeln!(t, "- Talos full JSON < 5 MB: {} bytes ({})", r.json, yes(r.json < 5_000_000));
        let _ = writeln!(
            t,
            "- Talos full JIT compile < 1 s: {} ({})",
            fmt_secs(r.compile_s),
            yes(r.compile_s < 1.0)
        );
    }
    for r in rows {
        let Ok(p) = &r.pin else { continue };
        let limit = if r.name == "Talos full" { 1.5 } else { 1.0 };
        let c = r
            .c_ns
            .as_ref()
            .map_or("C -".to_string(), |c| format!("C {:.2} ({})", c / p.aba_ns, yes(c / p.aba_ns <= limit)));
        let jit = r.jit_ns / p.aba_ns;
        let _ = writeln!(
            t,
            "- {} forward dynamics ≤ {limit}x aba: JIT {jit:.2} ({}), {c}",
            r.name,
            yes(jit <= limit)
        );
    }
    t
}
