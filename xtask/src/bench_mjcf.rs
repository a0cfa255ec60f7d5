//! The third table of `cargo xtask bench-robots`: MuJoCo models read by `load_mjcf`, forward
//! dynamics against MuJoCo's `mj_forward` and `mj_fwdAcceleration`.
//!
//! Rows: dm_control's humanoid (`suite/humanoid.xml`) and Gymnasium's ant, walker2d and
//! half_cheetah (`envs/mujoco/assets/`), located by the MJCF tests' peer script
//! (`crates/multibody/tests/peers/mujoco_dynamics.py`).
//!
//! Ours, as in the first table: the derivation of the equations (`create_model_sim`, loading
//! included; cold, and warm median of [`REPEATS`]) and of the articulated-body forward
//! dynamics (`forward_dynamics`, loading included), their DAG nodes, and the forward-dynamics
//! ODE in the states (q, p), `q' = V p`, `p' = forward_dynamics`: its JIT compile time, its JIT
//! right-hand side per call cycling over [`STATES`] random states, and the generated C's
//! (`cc -O2`). The actuator inputs `u_*` (MuJoCo's `ctrl`) are parameters at random values in
//! [-1, 1].
//!
//! MuJoCo: `xtask/peers/mujoco_bench.c`, built once per run with `cc -O2` against the pip
//! `mujoco` wheel's headers and library (cached under `target/`), times `mj_forward` with
//! contacts off (`mjDSBL_CONTACT`: joint limits stay, so states beyond a joint's range have
//! constraint rows) and with constraints off (`mjDSBL_CONSTRAINT`: no rows at all), over the
//! same states and controls, and `mj_fwdAcceleration` after one `mj_forward`; everything else
//! that is not smooth dynamics is off as in the MJCF tests' peer (fluid forces, gravity
//! compensation, control clamping; sensors too). Our states become MuJoCo's by joint (free
//! joints: zyx Euler angles to a quaternion, body-frame linear velocity to world axes, the
//! angular velocity's (z, y, x) to (x, y, z)), and before the timing our p' and MuJoCo's qacc
//! at the first state (constraints off) must agree to [`QDD_TOL`] (free joints' linear rows:
//! p' = Rᵀ qacc − ω × v, the body axes turning).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use poincare_cas::{Expr, free_symbols_all};
use poincare_jit::CompiledModel;
use poincare_model::{OdeModel, OdeSystem};
use poincare_multibody::{ForwardDynamics, UrdfJointKind, UrdfModel, UrdfOptions, load_mjcf};
use serde_json::{Value, json};

use crate::bench_dynamics::{REPEATS, derive};
use crate::bench_jit::pinocchio::random_state;
use crate::bench_robots::{derive_aba, time_rhs};
use crate::c_timing::{TempDir, c_rhs_per_call, max_rel_diff};
use crate::timing::{fmt_secs, load_average, machine_line, median};

/// What a missing MuJoCo needs.
const MJ_HINT: &str = "peer not installed (pip install mujoco gymnasium dm_control)";
/// The MJCF tests' peer script, which locates Gymnasium's and dm_control's model folders.
const LOCATE: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../crates/multibody/tests/peers/mujoco_dynamics.py");
/// The C timing harness.
const HARNESS: &str = "mujoco_bench.c";
/// Random states the forward dynamics cycle through.
const STATES: usize = 8;
/// Our p' and MuJoCo's qacc (constraints off) must agree to this, relative to the largest.
const QDD_TOL: f64 = 1e-9;
/// C and JIT derivatives must agree to this (relative to the largest) at the checked state.
const C_TOL: f64 = 1e-9;
/// The goal of the issue: per call at most this times MuJoCo's.
const GOAL_RATIO: f64 = 0.5;

/// Which package a model comes from.
#[derive(Clone, Copy)]
enum Package {
    Gymnasium,
    DmControl,
}

const CASES: [(&str, Package, &str); 4] = [
    ("humanoid (dm_control)", Package::DmControl, "humanoid.xml"),
    ("ant", Package::Gymnasium, "ant.xml"),
    ("walker2d", Package::Gymnasium, "walker2d.xml"),
    ("half_cheetah", Package::Gymnasium, "half_cheetah.xml"),
];

/// MuJoCo's figures for one model.
struct Mj {
    nq: usize,
    nv: usize,
    forward_contact_ns: f64,
    forward_constraint_ns: f64,
    fwdacc_ns: f64,
    /// The most constraint rows at any state with contacts off (joint limits).
    nefc_max: usize,
    /// Relative difference of our p' and MuJoCo's qacc at the first state, constraints off.
    qdd_diff: f64,
    /// The same against mj_forward's qacc with contacts off (limits acting).
    qdd_diff_contact: f64,
}

/// One measured row.
struct Row {
    name: String,
    n: usize,
    inputs: usize,
    cold_s: f64,
    warm_s: f64,
    nodes: usize,
    aba_cold_s: f64,
    aba_warm_s: f64,
    aba_nodes: usize,
    compile_s: f64,
    jit_ns: f64,
    c_ns: Result<f64, String>,
    mj: Result<Mj, String>,
}

/// Runs the MJCF benchmark and prints its table.
///
/// # Errors
/// A message when a model fails to load, derive, compile or evaluate.
pub(crate) fn run() -> Result<(), String> {
    let load_before = load_average();
    let dirs = locate_assets();
    eprintln!("mjcf: the MuJoCo harness");
    let harness = if dirs.is_ok() { build_harness() } else { Err(MJ_HINT.to_string()) };
    let mut rows: Vec<Result<Row, (&str, String)>> = Vec::new();
    let mut version = None;
    for (name, package, file) in CASES {
        let path = match (&dirs, package) {
            (Ok((gym, _)), Package::Gymnasium) => gym.join(file),
            (Ok((_, dm)), Package::DmControl) => dm.join(file),
            (Err(msg), _) => {
                rows.push(Err((name, msg.clone())));
                continue;
            }
        };
        if !path.is_file() {
            rows.push(Err((name, format!("{} is missing: {MJ_HINT}", path.display()))));
            continue;
        }
        let row = measure(name, &path, &harness, &mut version)?;
        rows.push(Ok(row));
    }
    let machine = machine_line(&load_before);
    println!("\n## MJCF models against MuJoCo\n");
    println!("{machine}\n");
    print!("{}", table(&rows, version.as_deref()));
    for r in rows.iter().filter_map(|r| r.as_ref().ok()) {
        if let Ok(mj) = &r.mj
            && (mj.qdd_diff > QDD_TOL || mj.qdd_diff.is_nan())
        {
            println!(
                "\n**{}: our p' and MuJoCo's qacc (constraints off) differ by {:.1e} (relative to the largest) at the \
                 first state, more than {QDD_TOL:.0e}.**",
                r.name, mj.qdd_diff
            );
        }
    }
    println!(
        "\nDerivation: `create_model_sim` with loading the MJCF file (`load_mjcf`, default options), the first run \
         (cold) and the median of {REPEATS} more (warm); DAG nodes: distinct nodes of M, C p, F and Q together. ABA \
         derivation: `forward_dynamics` with loading, cold / warm as above; ABA DAG nodes: distinct nodes of q' and \
         p'. n: our coordinates (= velocities; a free joint has 6 of each, MuJoCo 7 qpos and 6 qvel); inputs: the \
         actuator inputs u_* (MuJoCo's ctrl). JIT compile: `CompiledModel::new` of the forward-dynamics ODE \
         (states q, p; q' = V p; p' from `forward_dynamics`, no solve at run time; the inputs parameters at random \
         values in [-1, 1]), median of 3. JIT and C: ns per call of its right-hand side (JIT: `ModelSystem::rhs` \
         cycling over {STATES} random states, every coordinate and velocity uniform in [-1, 1]; C: `emit_c` \
         compiled with `cc -O2`, at one of them with ulp-sized steps, which must agree with the JIT to \
         {C_TOL:.0e}). MuJoCo (`xtask/peers/mujoco_bench.c`, cc -O2 against the wheel's libmujoco): the same \
         states (free joints: the quaternion of the zyx angles, the world linear velocity R v_body, the angular \
         velocity in body axes) and controls, with density, viscosity, wind and gravity compensation 0, controls \
         not clamped (mjDSBL_CLAMPCTRL) and sensors off (mjDSBL_SENSOR; they do not change the accelerations). \
         mj_forward, contacts off: mjDSBL_CONTACT, joint limits on, so the constraint solver runs where a state \
         is beyond a joint's range (rows: the most constraint rows at any of the states; its qacc then differs \
         from the smooth dynamics, shown in the q̈ check as \"limits\"); constraints off: mjDSBL_CONSTRAINT, no \
         constraint rows at all, the same smooth dynamics as ours. Each mj_forward call first copies the next \
         state's qpos and qvel into the mjData. mj_fwdAcceleration: repeated at the first state after one \
         mj_forward there (constraints off): it only sums qfrc_smooth = passive − bias + actuator forces and \
         solves M qacc_smooth = qfrc_smooth with the factorization of M that mj_forward left (positions, \
         velocities, M and its factorization, bias and passive forces all come from mj_forward), so it is a \
         lower bound, not a forward dynamics. q̈ check: relative difference (to the largest) of our p' and \
         MuJoCo's qacc at the first state, constraints off, mapped by joint (free joints' linear rows \
         p' = Rᵀ qacc − ω × v), which must be ≤ {QDD_TOL:.0e}. All per-call times are medians of 5 batches of \
         about 0.1 s. Ratios below 1: poincare is faster."
    );
    let measured: Vec<&Row> = rows.iter().filter_map(|r| r.as_ref().ok()).collect();
    println!("\n{}", goals(&measured));
    Ok(())
}

/// Derives, sizes, compiles and times one model, and runs MuJoCo on it.
fn measure(
    name: &str,
    path: &Path,
    harness: &Result<PathBuf, String>,
    version: &mut Option<String>,
) -> Result<Row, String> {
    let options = UrdfOptions::default();
    let load = || load_mjcf(path, &options).map(|r| r.system);
    eprintln!("mjcf: deriving {name}");
    let (cold_s, warm_s, eq) = derive(load).map_err(|e| format!("{name}: {e}"))?;
    let mut all: Vec<Expr> = eq.m.as_slice().to_vec();
    all.extend(&eq.cp);
    all.extend(&eq.f);
    all.extend(&eq.q_forces);
    let nodes = Expr::dag_size_all(&all);
    eprintln!("mjcf: articulated-body forward dynamics, {name}");
    let (aba_cold_s, aba_warm_s, fd) = derive_aba(load).map_err(|e| format!("{name}: {e}"))?;
    let aba_nodes = Expr::dag_size_all(&fd.rhs());
    let robot = load_mjcf(path, &options).map_err(|e| format!("{name}: {e}"))?;
    let model = aba_model(name, &fd, &robot.inputs)?;
    let e = |x: poincare_jit::JitError| format!("{name}: {x}");
    let m = |x: poincare_model::ModelError| format!("{name}: {x}");
    eprintln!("mjcf: JIT compile, {name}");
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
    let mut dx0 = vec![0.0; nx];
    sys.rhs(0.0, &states[0], &mut dx0).map_err(m)?;
    let jit_ns = time_rhs(&mut sys, &states, nx).ok_or(format!("{name}: JIT RHS failed"))?;
    eprintln!("mjcf: C, {name}");
    let mut args = vec![0.0];
    args.extend(&states[0]);
    args.extend(&theta);
    let c_ns = c_rhs_per_call(&model, &args, 0).and_then(|c| {
        let d = max_rel_diff(&c.dx, &dx0);
        if d <= C_TOL { Ok(c.ns_per_call) } else { Err(format!("C differs from the JIT by {d:.1e}")) }
    });
    let mj = harness.clone().and_then(|exe| {
        eprintln!("mjcf: MuJoCo, {name}");
        mujoco(&exe, path, &robot, &fd, &theta, &states, &dx0, version)
    });
    Ok(Row {
        name: name.to_string(),
        n: fd.p.len(),
        inputs: robot.inputs.len(),
        cold_s,
        warm_s,
        nodes,
        aba_cold_s,
        aba_warm_s,
        aba_nodes,
        compile_s,
        jit_ns,
        c_ns,
        mj,
    })
}

/// The articulated-body forward-dynamics ODE with the actuator inputs as parameters (in
/// MuJoCo's actuator order) at random values in [-1, 1].
fn aba_model(name: &str, fd: &ForwardDynamics, inputs: &[Expr]) -> Result<OdeModel, String> {
    let t = Expr::symbol("t");
    let mut states = fd.q.clone();
    states.extend_from_slice(&fd.p);
    if let Some(s) = free_symbols_all(&fd.rhs())
        .into_iter()
        .find(|s| !states.contains(s) && !inputs.contains(s) && *s != t)
    {
        return Err(format!("{name}: the forward dynamics have the symbol {s}, not a state or an input"));
    }
    let values = random_state(inputs.len(), 0x7A0);
    let mut b = OdeModel::builder(t).name("robot").states(&fd.q, &fd.q_dot).states(&fd.p, &fd.p_dot);
    for (s, v) in inputs.iter().zip(values) {
        b = b.parameter(*s, Some(v));
    }
    b.build().map_err(|e| format!("{name}: {e}"))
}

/// Gymnasium's and dm_control's model folders, found by the MJCF tests' peer script.
fn locate_assets() -> Result<(PathBuf, PathBuf), String> {
    let mut child = Command::new("python3")
        .arg(LOCATE)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|_| MJ_HINT.to_string())?;
    if let Some(mut stdin) = child.stdin.take() {
        std::io::Write::write_all(&mut stdin, json!({"action": "locate"}).to_string().as_bytes())
            .map_err(|e| e.to_string())?;
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let v: Value = serde_json::from_slice(&out.stdout).map_err(|_| MJ_HINT.to_string())?;
    let dir = |k: &str| v[k].as_str().map(PathBuf::from).filter(|d| d.is_dir()).ok_or(MJ_HINT.to_string());
    Ok((dir("gymnasium")?, dir("dm_control")?))
}

/// The folder of the pip `mujoco` package (with `include/mujoco` and `libmujoco.so.<version>`)
/// and its library.
fn mujoco_library() -> Result<(PathBuf, PathBuf), String> {
    let out = Command::new("python3")
        .args(["-c", "import os, mujoco; print(os.path.dirname(mujoco.__file__))"])
        .stderr(Stdio::null())
        .output()
        .map_err(|_| MJ_HINT.to_string())?;
    if !out.status.success() {
        return Err(MJ_HINT.into());
    }
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if !dir.join("include/mujoco/mujoco.h").is_file() {
        return Err(format!("{MJ_HINT}: no include/mujoco/mujoco.h in {}", dir.display()));
    }
    let mut libs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("libmujoco.so")))
        .collect();
    libs.sort();
    let lib = libs.pop().ok_or(format!("{MJ_HINT}: no libmujoco.so in {}", dir.display()))?;
    Ok((dir, lib))
}

/// Builds the C harness (once per run; reused while its source and command are unchanged)
/// into `target/xtask-peers/mujoco_bench` and returns its path, or a table cell saying why not.
fn build_harness() -> Result<PathBuf, String> {
    let (dir, lib) = mujoco_library()?;
    let src = crate::peers::peers_dir().join(HARNESS);
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or(Path::new("."));
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| workspace.join("target"), PathBuf::from);
    let out_dir = target.join("xtask-peers");
    std::fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
    let exe = out_dir.join("mujoco_bench");
    let args: Vec<String> = vec![
        "-O2".into(),
        "-std=c11".into(),
        format!("-I{}", dir.join("include").display()),
        src.display().to_string(),
        "-o".into(),
        exe.display().to_string(),
        lib.display().to_string(),
        format!("-Wl,-rpath,{}", dir.display()),
        "-lm".into(),
    ];
    let command = format!("cc {}", args.join(" "));
    let stamp = out_dir.join("mujoco_bench.cmd");
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let fresh = std::fs::read_to_string(&stamp).is_ok_and(|s| s == command)
        && matches!((modified(&exe), modified(&src)), (Some(e), Some(s)) if e >= s);
    if fresh {
        return Ok(exe);
    }
    eprintln!("building {}", exe.display());
    let _ = std::fs::remove_file(&stamp);
    let out = Command::new("cc").args(&args).output().map_err(|_| "no cc".to_string())?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let line = err.lines().find(|l| l.contains("error")).or_else(|| err.lines().next());
        return Err(format!("peer build failed: {}", line.unwrap_or("")));
    }
    std::fs::write(&stamp, &command).map_err(|e| e.to_string())?;
    Ok(exe)
}

/// Runs the harness and parses its JSON answer.
fn run_harness(exe: &Path, args: &[&Path]) -> Result<Value, String> {
    let out = Command::new(exe).args(args).output().map_err(|e| format!("peer failed: {e}"))?;
    let v: Value = serde_json::from_slice(&out.stdout)
        .map_err(|_| format!("peer failed: {}", String::from_utf8_lossy(&out.stderr).trim()))?;
    if let Some(e) = v.get("error").and_then(Value::as_str) {
        return Err(format!("peer failed: {e}"));
    }
    Ok(v)
}

/// One joint's place in our states (`q`, `p`: indices into the state vector) and MuJoCo's
/// (`qposadr`, `dofadr`).
struct JointMap {
    kind: &'static str,
    q: Vec<usize>,
    p: Vec<usize>,
    qposadr: usize,
    dofadr: usize,
}

/// MuJoCo's (qpos, qvel) of our state `x`.
fn mujoco_state(map: &[JointMap], x: &[f64], nq: usize, nv: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut qpos, mut qvel) = (vec![0.0; nq], vec![0.0; nv]);
    for j in map {
        let (a, d) = (j.qposadr, j.dofadr);
        match j.kind {
            "free" | "ball" => {
                // q: yaw, pitch, roll (R = Rz Ry Rx)[, x, y, z]; p: wz, wy, wx[, vx, vy, vz].
                let (yaw, pitch, roll) = (x[j.q[0]], x[j.q[1]], x[j.q[2]]);
                let uq = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
                let w = [x[j.p[2]], x[j.p[1]], x[j.p[0]]];
                let (qa, da) = if j.kind == "free" {
                    let r = Rotation3::from_euler_angles(roll, pitch, yaw);
                    let v = r * Vector3::new(x[j.p[3]], x[j.p[4]], x[j.p[5]]);
                    for k in 0..3 {
                        qpos[a + k] = x[j.q[3 + k]];
                        qvel[d + k] = v[k];
                    }
                    (a + 3, d + 3)
                } else {
                    (a, d)
                };
                qpos[qa..qa + 4].copy_from_slice(&[uq.w, uq.i, uq.j, uq.k]);
                qvel[da..da + 3].copy_from_slice(&w);
            }
            _ => {
                qpos[a] = x[j.q[0]];
                qvel[d] = x[j.p[0]];
            }
        }
    }
    (qpos, qvel)
}

/// MuJoCo's qacc at our state `x` as our p' (indexed like the states; the coordinates' rows
/// left at zero): p = T v with a free joint's linear rows Rᵀ v_world, so p' = T qacc + Ṫ v,
/// Ṫ v = −ω × v_body there.
fn our_pdot(map: &[JointMap], x: &[f64], qacc: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    for j in map {
        let d = j.dofadr;
        match j.kind {
            "free" | "ball" => {
                let da = if j.kind == "free" {
                    let (yaw, pitch, roll) = (x[j.q[0]], x[j.q[1]], x[j.q[2]]);
                    let r = Rotation3::from_euler_angles(roll, pitch, yaw);
                    let w = Vector3::new(x[j.p[2]], x[j.p[1]], x[j.p[0]]);
                    let v = Vector3::new(x[j.p[3]], x[j.p[4]], x[j.p[5]]);
                    let a = r.transpose() * Vector3::new(qacc[d], qacc[d + 1], qacc[d + 2]) - w.cross(&v);
                    for k in 0..3 {
                        out[j.p[3 + k]] = a[k];
                    }
                    d + 3
                } else {
                    d
                };
                for k in 0..3 {
                    out[j.p[k]] = qacc[da + 2 - k];
                }
            }
            _ => out[j.p[0]] = qacc[d],
        }
    }
    out
}

/// Runs the harness on one model at our states and controls `theta` (the inputs in actuator
/// order) and checks MuJoCo's qacc against our `dx0` at `states[0]`.
#[allow(clippy::too_many_arguments)]
fn mujoco(
    exe: &Path,
    path: &Path,
    robot: &UrdfModel,
    fd: &ForwardDynamics,
    theta: &[f64],
    states: &[Vec<f64>],
    dx0: &[f64],
    version: &mut Option<String>,
) -> Result<Mj, String> {
    let layout = run_harness(exe, &[path])?;
    let int = |v: &Value, k: &str| v[k].as_u64().map(|x| x as usize).ok_or(format!("peer gave no {k}"));
    let (nq, nv, nu) = (int(&layout, "nq")?, int(&layout, "nv")?, int(&layout, "nu")?);
    if nu != theta.len() {
        return Err(format!("MuJoCo has {nu} actuators, we have {} inputs", theta.len()));
    }
    let joints = layout["joints"].as_array().ok_or("peer gave no joints")?;
    if joints.len() != robot.joints.len() {
        return Err(format!("MuJoCo has {} joints, we have {}", joints.len(), robot.joints.len()));
    }
    let index = |s: &Expr| fd.q.iter().chain(&fd.p).position(|x| x == s);
    let mut map = Vec::new();
    for (j, ours) in joints.iter().zip(&robot.joints) {
        let name = j["name"].as_str().unwrap_or("?");
        if !name.is_empty() && name != ours.name {
            return Err(format!("MuJoCo's joint {name} is our {}", ours.name));
        }
        let kind = match (j["type"].as_str().unwrap_or("?"), ours.kind, ours.q.len()) {
            ("free", UrdfJointKind::Free, 6) => "free",
            ("ball", UrdfJointKind::Ball, 3) => "ball",
            ("hinge" | "slide", _, 1) => "simple",
            (t, k, n) => {
                return Err(format!("joint {}: MuJoCo's {t} is our {k:?} with {n} coordinates", ours.name));
            }
        };
        let q = ours.q.iter().map(index).collect::<Option<Vec<_>>>();
        let p = ours.p.iter().map(index).collect::<Option<Vec<_>>>();
        let (Some(q), Some(p)) = (q, p) else { return Err(format!("joint {}: no state of ours", ours.name)) };
        map.push(JointMap { kind, q, p, qposadr: int(j, "qposadr")?, dofadr: int(j, "dofadr")? });
    }
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(" ");
    let mut text = format!("states {}\n", states.len());
    for x in states {
        let (qpos, qvel) = mujoco_state(&map, x, nq, nv);
        let _ = writeln!(text, "{} {}", list(&qpos), list(&qvel));
    }
    let _ = writeln!(text, "ctrl {}", list(theta));
    let dir = TempDir::new("poincare_mjcf_mujoco")?;
    let input = dir.0.join("states.txt");
    std::fs::write(&input, text).map_err(|e| e.to_string())?;
    let v = run_harness(exe, &[path, &input])?;
    *version = v["version"].as_str().map(str::to_string).or(version.take());
    let nums = |k: &str| -> Vec<f64> {
        v[k].as_array().map_or_else(Vec::new, |a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
    };
    let (qacc, qacc_contact) = (nums("qacc"), nums("qacc_contact"));
    if qacc.len() != nv || qacc_contact.len() != nv {
        return Err(format!("peer gave {} accelerations for nv = {nv}", qacc.len()));
    }
    let n = fd.q.len();
    let ours = &dx0[n..];
    let diff = |qacc: &[f64]| max_rel_diff(ours, &our_pdot(&map, &states[0], qacc)[n..]);
    let num = |k: &str| v[k].as_f64().ok_or(format!("peer gave no {k}"));
    Ok(Mj {
        nq,
        nv,
        forward_contact_ns: num("forward_contact_ns")?,
        forward_constraint_ns: num("forward_constraint_ns")?,
        fwdacc_ns: num("fwdacc_ns")?,
        nefc_max: int(&v, "nefc_contact_max")?,
        qdd_diff: diff(&qacc),
        qdd_diff_contact: diff(&qacc_contact),
    })
}

fn table(rows: &[Result<Row, (&str, String)>], version: Option<&str>) -> String {
    let mj = version.map_or("MuJoCo".to_string(), |v| format!("MuJoCo {v}"));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| model | n (MuJoCo nq, nv) | inputs | derivation (cold) | derivation (warm, median of {REPEATS}) | DAG nodes (M, Cp, F, Q) | ABA derivation (cold / warm) | ABA DAG nodes | JIT compile | JIT fwd dynamics | C -O2 fwd dynamics | {mj} mj_forward, contacts off (rows) | mj_forward, constraints off | mj_fwdAcceleration | q̈ check (constraints off; limits) | JIT / mj_forward (contacts off; constraints off) | C / mj_forward (contacts off; constraints off) | JIT / mj_fwdAcceleration | C / mj_fwdAcceleration |"
    );
    let _ = writeln!(t, "|{}", "---|".repeat(19));
    let ns = |x: f64| fmt_secs(x * 1e-9);
    for r in rows {
        let r = match r {
            Ok(r) => r,
            Err((name, msg)) => {
                let _ = writeln!(t, "| {name} | - | - | not run: {msg} |{}", " - |".repeat(15));
                continue;
            }
        };
        let c = r.c_ns.as_ref().map_or_else(|e| format!("C unavailable: {e}"), |&c| ns(c));
        let (n_cell, mj_cells) = match &r.mj {
            Ok(m) => {
                let ratios =
                    |x: f64| format!("{:.2}; {:.2}", x / m.forward_contact_ns, x / m.forward_constraint_ns);
                let c_fwd = r.c_ns.as_ref().map_or("-".into(), |&c| ratios(c));
                let c_acc = r.c_ns.as_ref().map_or("-".into(), |c| format!("{:.2}", c / m.fwdacc_ns));
                let check = if m.qdd_diff <= QDD_TOL {
                    format!("{:.1e}; {:.1e}", m.qdd_diff, m.qdd_diff_contact)
                } else {
                    format!("**{:.1e} (differs)**; {:.1e}", m.qdd_diff, m.qdd_diff_contact)
                };
                (
                    format!("{} ({}, {})", r.n, m.nq, m.nv),
                    format!(
                        "{} ({}) | {} | {} | {check} | {} | {c_fwd} | {:.2} | {c_acc}",
                        ns(m.forward_contact_ns),
                        m.nefc_max,
                        ns(m.forward_constraint_ns),
                        ns(m.fwdacc_ns),
                        ratios(r.jit_ns),
                        r.jit_ns / m.fwdacc_ns
                    ),
                )
            }
            Err(msg) => (r.n.to_string(), format!("{msg} | - | - | - | - | - | - | -")),
        };
        let _ = writeln!(
            t,
            "| {} | {n_cell} | {} | {} | {} | {} | {} / {} | {} | {} | {} | {c} | {mj_cells} |",
            r.name,
            r.inputs,
            fmt_secs(r.cold_s),
            fmt_secs(r.warm_s),
            r.nodes,
            fmt_secs(r.aba_cold_s),
            fmt_secs(r.aba_warm_s),
            r.aba_nodes,
            fmt_secs(r.compile_s),
            ns(r.jit_ns),
        );
    }
    t
}

/// The goal of the issue: forward dynamics per call ≤ 0.5x MuJoCo's, on each model; shown
/// against `mj_forward` in both settings and against `mj_fwdAcceleration`.
fn goals(rows: &[&Row]) -> String {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut t = String::from("Goals (MJCF):\n");
    for r in rows {
        let Ok(m) = &r.mj else { continue };
        let line = |what: &str, reference: f64| {
            let jit = r.jit_ns / reference;
            let c = r.c_ns.as_ref().map_or("C -".to_string(), |c| {
                format!("C {:.2} ({})", c / reference, yes(c / reference <= GOAL_RATIO))
            });
            format!(
                "- {} forward dynamics ≤ {GOAL_RATIO}x {what}: JIT {jit:.2} ({}), {c}\n",
                r.name,
                yes(jit <= GOAL_RATIO)
            )
        };
        t.push_str(&line("mj_forward (contacts off)", m.forward_contact_ns));
        t.push_str(&line("mj_forward (constraints off)", m.forward_constraint_ns));
        t.push_str(&line("mj_fwdAcceleration", m.fwdacc_ns));
    }
    t
}
