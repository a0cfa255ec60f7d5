//! The second table of `cargo xtask bench-robots`: constrained forward dynamics of closed-loop
//! mechanisms in the multiplier form, against Pinocchio's `constraintDynamics`.
//!
//! Rows: the four-bar and the delta robot as URDF + loops files (`crates/multibody/models/loops/
//! urdf/`), Cassie from example-robot-data's `cassie_v2.sdf` (fixed pelvis, the legs hanging,
//! 22 coordinates, 4 ball-joint loops), and the leg with a four-bar knee twice: the TOML model
//! `models/loops/knee_leg.toml` (symbolic parameters at its `[simulate]` values; no Pinocchio
//! counterpart), and the same mechanism as `urdf/knee_leg.urdf` + `knee_leg.loops.toml`
//! (numbers) against Pinocchio, which is the "Cassie-like leg" and named so in the goal
//! lines under the table.
//!
//! Ours: the constrained ODE of `multibody_ode` (states q then p; the mass block carries the
//! constraint rows `A p' = b` with their multipliers), derived with loading the files (cold,
//! and warm median of [`REPEATS`]); its DAG nodes (right-hand side, M, A and b together);
//! `CompiledModel::new` (JIT compile, median of 3); the JIT right-hand side per call (the full
//! `rhs`: q' and p' with the Schur-complement multiplier solve), cycling over [`STATES`]
//! random consistent states (random guesses assembled by `ModelSystem::assemble`), split into its two compiled tapes (`f`: q' and Q − C p − F; the
//! mass tape: M, A, b) timed alone and the rest (the solve); the generated C (`emit_c`, KKT
//! matrix by LU) at `cc -O2` at one of them. The torques (the symbols of Q) are parameters at
//! random values in [-1, 1], the same on both sides.
//!
//! Pinocchio: the same mechanism built as the closed-loop tests build it
//! (`xtask/peers/pinocchio_constraint_model.py`, which imports the tests' peer scripts:
//! `buildModelFromUrdf` with one `RigidConstraintModel` per loop for the URDFs, the tree and
//! the CONTACT_3D closures built by hand from the SDF for Cassie), rebuilt and timed in C++ by
//! `xtask/peers/pinocchio_constraint_bench.cpp` (built once per run against the pip `pin`
//! package with g++ -O2, cached under `target/`): `constraintDynamics` with
//! `ProximalSettings(1e-14, 1e-12, 20)` over the same states and torques, mapped by joint name.
//! Before the timing both sides' q̈ at the first state must agree to [`QDD_TOL`] (relative to
//! the largest); a line under the table says when they do not.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use poincare_cas::{Expr, Matrix, Tape, free_symbols_all};
use poincare_jit::{CompiledModel, Jit, ModelSystem};
use poincare_model::{Backend, Evaluate, Lu, NamedValue, OdeModel, OdeSystem, SparseLtl, ValueSource};
use poincare_multibody::{
    Equations, MultibodyOde, MultibodySystem, OdeSpec, UrdfModel, UrdfOptions, create_model_sim,
    equations_ode, load_model, load_robot, multibody_ode,
};
use serde_json::{Value, json};

use crate::bench_dynamics::REPEATS;
use crate::bench_jit::ns_per_call;
use crate::bench_jit::pinocchio::random_state;
use crate::bench_robots::build_peer;
use crate::c_timing::{TempDir, c_rhs_per_call, max_rel_diff};
use crate::timing::{fmt_secs, load_average, machine_line, median};

/// What a missing Pinocchio needs.
const PIN_HINT: &str =
    "peer not installed (apt-get install g++ libeigen3-dev; pip install pin example-robot-data)";
/// The model script (Python, imports the closed-loop tests' peer scripts).
const MODEL_SCRIPT: &str = "pinocchio_constraint_model.py";
/// The C++ timing harness.
const HARNESS: &str = "pinocchio_constraint_bench.cpp";
/// Random consistent states the right-hand sides cycle through.
const STATES: usize = 8;
/// Our q̈ and Pinocchio's must agree to this, relative to the largest, at the first state.
const QDD_TOL: f64 = 1e-8;
/// The generated C and the JIT must agree to this (KKT by LU against the Schur complement).
const C_TOL: f64 = 1e-8;
/// The goal of the issue: per call at most this times `constraintDynamics`.
const GOAL_RATIO: f64 = 0.5;
/// The goal of the issue: derivation and JIT compile within this many seconds.
const GOAL_SETUP_S: f64 = 1.0;

fn loops_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/multibody/models/loops")
}

/// A row's mechanism.
enum Source {
    /// `urdf/<stem>.urdf` with `urdf/<stem>.loops.toml`.
    UrdfLoops(&'static str),
    /// A file under example-robot-data's robots folder (SDF).
    Sdf(&'static str),
    /// A model file of `models/loops` with its `[simulate]` values.
    Toml(&'static str),
}

/// One mechanism: its name, files, and how its random states are drawn: the spread of the
/// random values (coordinates around the assembled state of `multibody_ode`, velocities around
/// zero), and which joints are held ([`Motors`]; without, every state is free).
struct Case {
    name: &'static str,
    /// The name of the goal lines, when not `name` (the name of the mechanism).
    goal_name: Option<&'static str>,
    source: Source,
    q_spread: f64,
    v_spread: f64,
    motors: Option<Motors>,
}

/// Joints held at random values while the others are assembled (by `equations_ode`, which closes
/// every row before it drops the dependent ones): those whose name ends in `suffix`, but
/// `pinned`, whose coordinate stays at its assembled value (its rate random).
///
/// Cassie needs it: its right plantar loop is not quite planar (its crank-rod and foot joints'
/// axes are 7.4e-8 rad off the tarsus-crank joint's), so the out-of-plane row `equations_ode`
/// drops as dependent at the file's pose is not exactly dependent, and away from that pose of
/// the right foot its residual grows beyond what the assembly accepts and moves Pinocchio's
/// proximal solution (which keeps all 12 rows) by 5 to 20 % (see
/// `cassie_constrained_dynamics_agree_with_pinocchio` in `crates/multibody/tests/multibody/sdf.rs`).
struct Motors {
    suffix: &'static str,
    pinned: &'static str,
}

const CASES: [Case; 5] = [
    Case {
        name: "four-bar",
        goal_name: None,
        source: Source::UrdfLoops("four_bar"),
        q_spread: 0.5,
        v_spread: 2.0,
        motors: None,
    },
    Case {
        name: "delta robot",
        goal_name: None,
        source: Source::UrdfLoops("delta"),
        q_spread: 0.05,
        v_spread: 0.5,
        motors: None,
    },
    Case {
        name: "Cassie (fixed pelvis)",
        goal_name: None,
        source: Source::Sdf("cassie_description/robots/cassie_v2.sdf"),
        q_spread: 0.3,
        v_spread: 1.0,
        motors: Some(Motors { suffix: "-op", pinned: "right-foot-op" }),
    },
    Case {
        name: "knee leg (TOML model)",
        goal_name: None,
        source: Source::Toml("knee_leg.toml"),
        q_spread: 0.1,
        v_spread: 1.0,
        motors: None,
    },
    Case {
        name: "knee leg (URDF + loops)",
        goal_name: Some("Cassie-like leg (knee leg, URDF + loops)"),
        source: Source::UrdfLoops("knee_leg"),
        q_spread: 0.3,
        v_spread: 1.0,
        motors: None,
    },
];

/// Pinocchio's figures for one mechanism.
struct Pin {
    cd_ns: f64,
    aba_ns: f64,
    rows: usize,
    iterations: u64,
    residual: f64,
    /// The loops' largest position error and `|J v|∞` at our states (Pinocchio's measure).
    position_error: f64,
    velocity_error: f64,
    /// Relative difference of our q̈ and Pinocchio's at the first state.
    qdd_diff: f64,
    /// The same with Pinocchio's proximal parameter mu = 1e-8 instead of 1e-12.
    qdd_diff_mu8: f64,
}

/// One measured row.
struct Row {
    name: String,
    /// The name in the goal lines.
    goal_name: String,
    n: usize,
    rows: usize,
    dropped: usize,
    cold_s: f64,
    warm_s: f64,
    /// `create_model_sim` alone (warm, median of [`REPEATS`]).
    equations_s: f64,
    nodes: usize,
    /// Tape operations of the right-hand side and of the mass block.
    ops: (usize, usize),
    /// Tape operations of M, A and b, each compiled alone.
    ops_parts: (usize, usize, usize),
    compile_s: f64,
    /// JIT compile of the right-hand side, the mass block, and the invariants (∂φ/∂x included),
    /// each alone, one run.
    compile_split: (f64, f64, f64),
    jit_ns: f64,
    f_ns: f64,
    mass_ns: f64,
    solve_ns: f64,
    c_ns: Result<f64, String>,
    pin: Result<Pin, String>,
}

/// A loaded mechanism: the system, its declared parameters, the robot's joints (for the
/// names Pinocchio knows), and the values of a model file's `[simulate]` tables.
struct Loaded {
    sys: MultibodySystem,
    declared: Vec<Expr>,
    robot: Option<UrdfModel>,
    values: Vec<NamedValue>,
}

/// Runs the constrained benchmark and prints its table; `robots` is example-robot-data's
/// robots folder (or why not).
///
/// # Errors
/// A message when a model fails to derive, compile or evaluate.
pub(crate) fn run(robots: &Result<PathBuf, String>) -> Result<(), String> {
    let load_before = load_average();
    eprintln!("constrained: the Pinocchio harness");
    let harness =
        build_peer(HARNESS, "pinocchio_constraint_bench", &["-Wno-deprecated-declarations"], PIN_HINT);
    let mut rows: Vec<Result<Row, (&str, String)>> = Vec::new();
    let mut version = None;
    for case in &CASES {
        let files: Result<(PathBuf, Option<PathBuf>), String> = match case.source {
            Source::UrdfLoops(stem) => {
                let dir = loops_dir().join("urdf");
                Ok((dir.join(format!("{stem}.urdf")), Some(dir.join(format!("{stem}.loops.toml")))))
            }
            Source::Sdf(relative) => match robots {
                Ok(dir) if dir.join(relative).is_file() => Ok((dir.join(relative), None)),
                Ok(dir) => Err(format!("{} is missing: {PIN_HINT}", dir.join(relative).display())),
                Err(_) => Err(PIN_HINT.to_string()),
            },
            Source::Toml(file) => Ok((loops_dir().join(file), None)),
        };
        let (path, loops) = match files {
            Ok(f) => f,
            Err(msg) => {
                rows.push(Err((case.name, msg)));
                continue;
            }
        };
        let load = || -> Result<Loaded, String> {
            match case.source {
                Source::Toml(_) => {
                    let (sys, declared) = load_model(&path).map_err(|e| e.to_string())?;
                    Ok(Loaded { sys, declared, robot: None, values: simulate_values(&path)? })
                }
                _ => {
                    let robot = load_robot(&path, &UrdfOptions::default(), loops.as_deref())
                        .map_err(|e| e.to_string())?;
                    let sys = robot.system.clone();
                    Ok(Loaded { sys, declared: robot.parameters.clone(), robot: Some(robot), values: vec![] })
                }
            }
        };
        let peer = match (&case.source, &harness) {
            (Source::Toml(_), _) => Err("- (a TOML model; no Pinocchio counterpart)".to_string()),
            (_, Err(msg)) => Err(msg.clone()),
            (Source::UrdfLoops(_), Ok(exe)) => Ok((
                exe.clone(),
                json!({"urdf": path, "loops": loops, "gravity": UrdfOptions::default().gravity}),
            )),
            (Source::Sdf(_), Ok(exe)) => Ok((exe.clone(), json!({"sdf": path}))),
        };
        let row = measure(case, &load, peer, &mut version).map_err(|e| format!("{}: {e}", case.name))?;
        rows.push(Ok(row));
    }
    let machine = machine_line(&load_before);
    println!("\n## constrained forward dynamics\n");
    println!("{machine}\n");
    print!("{}", table(&rows, version.as_deref()));
    for r in rows.iter().filter_map(|r| r.as_ref().ok()) {
        if let Ok(p) = &r.pin
            && (p.qdd_diff > QDD_TOL || p.qdd_diff.is_nan())
        {
            println!(
                "\n**{}: our q̈ and Pinocchio's differ by {:.1e} (relative to the largest) at the first state, more \
                 than {QDD_TOL:.0e}; with Pinocchio's mu = 1e-8 by {:.1e}.**",
                r.name, p.qdd_diff, p.qdd_diff_mu8
            );
        }
    }
    println!(
        "\nDerivation: `multibody_ode` (create_model_sim, the multiplier form, the assembly of the initial state and \
         the check of dependent rows at it) with loading the files (URDF + loops file, SDF, or TOML model), the \
         first run (cold) and the median of {REPEATS} more (warm); of which create_model_sim: that call alone, \
         without loading (warm, median of {REPEATS}). n: coordinates; rows: constraint rows kept (and dropped as \
         dependent at the assembled state). DAG nodes: distinct nodes of the ODE's right-hand side (q' = V p, \
         Q − C p − F) and its mass block (M, A, b) together; tape ops: operations of the two compiled tapes (and of M, A and b each compiled \
         alone, shared nodes counted in each). JIT \
         compile: `CompiledModel::new` (the right-hand side, the mass block with its rows, the invariants φ with \
         ∂φ/∂x, which it differentiates), median of 3; then each of the three compiled alone, one run. JIT rhs: ns \
         per call of `ModelSystem::rhs` (both tapes and the multiplier solve: sparse LᵀL of M, the Schur complement \
         A M⁻¹ Aᵀ by LU) cycling over {STATES} random consistent states: random guesses around the assembled \
         initial state moved onto the kept rows by `ModelSystem::assemble` (all coordinates and velocities free), \
         for Cassie its 10 motors held at random angles within 0.3 rad (the right foot's at its pose) and random \
         rates and the rest assembled by `equations_ode` (its right plantar loop is planar only to 7.4e-8 rad, so \
         the out-of-plane row we drop is not quite dependent away from that pose; see \
         `cassie_constrained_dynamics_agree_with_pinocchio`). rhs tape / mass tape / solve / rest: the two tapes \
         JIT-compiled alone and timed the same way, the multiplier solve alone (a replica with the library's \
         `SparseLtl` and `Lu` over the tapes' outputs at the states), and what the call takes beyond their sum \
         (running both tapes in one call: their code no longer stays in the caches; negative: noise); the four \
         timings taken in turn three times, medians. C: \
         `emit_c` (KKT matrix [M Aᵀ; A 0] by LU) compiled with `cc -O2`, at one of the states with ulp-sized \
         steps, which must agree with the JIT to {C_TOL:.0e}. Pinocchio: `constraintDynamics(q, v, tau)` with \
         ProximalSettings(1e-14, 1e-12, 20) after initConstraintDynamics, in C++ (the library's explicit \
         instantiation, harness built with g++ -O2), over the same states and torques, mapped by joint name; its \
         rows (CONTACT_3D: 3 per point or planar loop) include those we drop; iterations: the most proximal \
         iterations at any state (20 is the limit: it ran out where rows depend on each other); residual: max \
         |M q̈ + nle − τ − Jᵀλ|; loop errors: its largest loop position error and |J v| at our states (they must be \
         on the loops); aba: its `aba` on the same tree without the loops, for reference. q̈ check: relative \
         difference (to the largest) of both q̈ at the first state, which should be ≤ {QDD_TOL:.0e}, and the same \
         with Pinocchio's mu = 1e-8 (which enforces a nearly dependent row less). All per-call times are medians \
         of 5 batches of about 0.1 s. Ratios below 1: poincare is faster."
    );
    let measured: Vec<&Row> = rows.iter().filter_map(|r| r.as_ref().ok()).collect();
    println!("\n{}", goals(&measured));
    Ok(())
}

/// Derives, sizes, compiles and times one mechanism, and runs Pinocchio on it.
fn measure(
    case: &Case,
    load: &dyn Fn() -> Result<Loaded, String>,
    peer: Result<(PathBuf, Value), String>,
    version: &mut Option<String>,
) -> Result<Row, String> {
    eprintln!("constrained: deriving {}", case.name);
    let derive = || -> Result<(Loaded, MultibodyOde), String> {
        let l = load()?;
        let spec = OdeSpec {
            name: "mechanism".into(),
            declared: l.declared.clone(),
            inputs: vec![],
            values: l.values.clone(),
        };
        let ode = multibody_ode(&l.sys, &spec).map_err(|e| e.to_string())?;
        Ok((l, ode))
    };
    let t = Instant::now();
    let (loaded, ode) = derive()?;
    let cold_s = t.elapsed().as_secs_f64();
    let mut warm = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        derive()?;
        warm.push(t.elapsed().as_secs_f64());
    }
    let warm_s = median(&mut warm);
    let mut times = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        create_model_sim(&loaded.sys).map_err(|e| e.to_string())?;
        times.push(t.elapsed().as_secs_f64());
    }
    let equations_s = median(&mut times);
    let model = &ode.model;
    let block = model.mass().ok_or("no mass block")?;
    let constraints = block.constraints().ok_or("no constraint rows")?;
    let mass_out = mass_outputs(model);
    let mut all = model.rhs().to_vec();
    all.extend_from_slice(&mass_out);
    let nodes = Expr::dag_size_all(&all);
    let layout = model.input_layout();
    let count = |out: &[Expr]| Tape::compile(out, &layout).map(|t| t.op_count()).map_err(|e| e.to_string());
    let ops = (count(model.rhs())?, count(&mass_out)?);
    // The mass tape's parts, each compiled alone (shared nodes count in each).
    let n = block.range().len();
    let k = constraints.len();
    let ops_parts = (
        count(&mass_out[..n * n])?,
        count(&mass_out[n * n..n * n + k * n])?,
        count(&mass_out[n * n + k * n..])?,
    );

    // Random torques: every symbol of Q is a parameter (zero by default).
    let eq = create_model_sim(&loaded.sys).map_err(|e| e.to_string())?;
    let forces = free_symbols_all(&eq.q_forces);
    let mut theta: Vec<f64> = ode.parameters.iter().map(|p| p.1).collect();
    let values = random_state(model.n_parameters(), 0x7A0);
    for (i, p) in model.parameters().iter().enumerate() {
        if forces.contains(p) && !ode.states.contains(p) {
            theta[i] = values[i];
        }
    }

    eprintln!("constrained: JIT compile, {}", case.name);
    let e = |x: poincare_jit::JitError| x.to_string();
    let m = |x: poincare_model::ModelError| x.to_string();
    let (mut compiled, mut times) = (None, Vec::new());
    for _ in 0..3 {
        drop(compiled.take());
        let t = Instant::now();
        compiled = Some(CompiledModel::new(model, false).map_err(e)?);
        times.push(t.elapsed().as_secs_f64());
    }
    let compile_s = median(&mut times);
    let compiled = compiled.ok_or("no compile")?;
    let secs = |f: &dyn Fn() -> Result<(), String>| -> Result<f64, String> {
        let t = Instant::now();
        f()?;
        Ok(t.elapsed().as_secs_f64())
    };
    let phi: Vec<Expr> = model.invariants().iter().map(|i| i.expr).collect();
    let compile_split = (
        secs(&|| Jit::compile(model.rhs(), &layout).map(drop).map_err(e))?,
        secs(&|| Jit::compile(&mass_out, &layout).map(drop).map_err(e))?,
        secs(&|| {
            let mut out = phi.clone();
            out.extend(Matrix::jacobian(&phi, model.states()).into_vec());
            Jit::compile(&out, &layout).map(drop).map_err(e)
        })?,
    );
    let mut sys = compiled.bind(&[], &theta).map_err(m)?;
    eprintln!("constrained: random consistent states, {}", case.name);
    let states = consistent_states(case, &loaded, &eq, &ode, &mut sys)?;
    let nx = model.n_states();
    let mut dx0 = vec![0.0; nx];
    sys.rhs(0.0, &states[0], &mut dx0).map_err(m)?;
    // The whole call and each tape alone over the same states, taken in turn three times (the
    // medians of each), so that the solve, by difference, sees the same load.
    let mut f_tape = Jit::compile(model.rhs(), &layout).map_err(e)?;
    let mut mass_tape = Jit::compile(&mass_out, &layout).map_err(e)?;
    let (mut whole, mut f, mut mass, mut solve) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..3 {
        whole.push(time_rhs(&mut sys, &states).ok_or("JIT right-hand side failed")?);
        let (ns, f_out) = time_tape(&mut f_tape, &states, &theta, model.rhs().len())?;
        f.push(ns);
        let (ns, mass_out) = time_tape(&mut mass_tape, &states, &theta, mass_out.len())?;
        mass.push(ns);
        solve.push(time_solve(model, &f_out, &mass_out)?);
    }
    let (jit_ns, f_ns, mass_ns, solve_ns) =
        (median(&mut whole), median(&mut f), median(&mut mass), median(&mut solve));

    eprintln!("constrained: C, {}", case.name);
    let mut args = vec![0.0];
    args.extend(&states[0]);
    args.extend(&theta);
    let c_ns = c_rhs_per_call(model, &args, 0).and_then(|c| {
        let d = max_rel_diff(&c.dx, &dx0);
        if d <= C_TOL { Ok(c.ns_per_call) } else { Err(format!("C differs from the JIT by {d:.1e}")) }
    });

    let pin = peer.and_then(|(exe, request)| {
        eprintln!("constrained: Pinocchio, {}", case.name);
        let robot = loaded.robot.as_ref().ok_or("no robot joints")?;
        pinocchio(&exe, &request, robot, &ode, model, &theta, &states, &dx0, version)
    });
    Ok(Row {
        name: case.name.to_string(),
        goal_name: case.goal_name.unwrap_or(case.name).to_string(),
        n: block.range().len(),
        rows: constraints.len(),
        dropped: ode.dropped.len(),
        cold_s,
        warm_s,
        equations_s,
        nodes,
        ops,
        ops_parts,
        compile_s,
        compile_split,
        jit_ns,
        f_ns,
        mass_ns,
        solve_ns,
        c_ns,
        pin,
    })
}

/// The mass block's outputs as the model compiles them: M (row-major), A (row-major), b.
fn mass_outputs(model: &OdeModel) -> Vec<Expr> {
    let Some(b) = model.mass() else { return vec![] };
    let mut out = b.matrix().as_slice().to_vec();
    if let Some(c) = b.constraints() {
        out.extend_from_slice(c.a().as_slice());
        out.extend_from_slice(c.b());
    }
    out
}

/// [`STATES`] random consistent states. Without [`Motors`]: guesses `x0 + spread · U(-1, 1)`
/// (coordinates and velocities, `x0` the assembled state of `multibody_ode`), none held,
/// assembled onto the model's constraints by `ModelSystem::assemble` (Newton steps of least
/// norm on the kept rows' invariants, then the least-norm velocity correction). With: the
/// motors' coordinates and velocities held at such values and the others assembled by
/// `equations_ode` (every row closed, the dependent ones judged at the result; the state is
/// used when it drops the rows the timed model drops). Seeds whose state does not assemble are
/// skipped.
fn consistent_states(
    case: &Case,
    loaded: &Loaded,
    eq: &Equations,
    ode: &MultibodyOde,
    sys: &mut ModelSystem,
) -> Result<Vec<Vec<f64>>, String> {
    let nq = ode.model.mass().map_or(0, |b| b.range().start);
    let given = vec![false; ode.states.len()];
    let mut states = Vec::new();
    let mut last_error = String::new();
    for seed in 0..4 * STATES as u64 {
        if states.len() == STATES {
            break;
        }
        let r = random_state(ode.states.len(), 0xC0DE + seed);
        let mut x: Vec<f64> = (0..ode.states.len())
            .map(|i| ode.x0[i] + if i < nq { case.q_spread } else { case.v_spread } * r[i])
            .collect();
        let (Some(motors), Some(robot)) = (&case.motors, &loaded.robot) else {
            match sys.assemble(0.0, &mut x, &given) {
                Ok(_) => states.push(x),
                Err(e) => last_error = e.to_string(),
            }
            continue;
        };
        let mut values: Vec<NamedValue> =
            loaded.values.iter().filter(|v| v.source == ValueSource::Parameters).cloned().collect();
        for j in robot.joints.iter().filter(|j| j.name.ends_with(motors.suffix)) {
            let (Some(q), Some(p)) = (j.q.first(), j.p.first()) else { continue };
            let (Some(iq), Some(ip)) =
                (ode.states.iter().position(|s| s == q), ode.states.iter().position(|s| s == p))
            else {
                continue;
            };
            let angle = if j.name == motors.pinned { ode.x0[iq] } else { x[iq] };
            values.push(NamedValue::new(q.to_string(), angle, ValueSource::Initial));
            values.push(NamedValue::new(p.to_string(), x[ip], ValueSource::Initial));
        }
        let spec =
            OdeSpec { name: "state".into(), declared: loaded.declared.clone(), inputs: vec![], values };
        match equations_ode(&loaded.sys, eq, &spec) {
            Ok(o) if o.dropped == ode.dropped => states.push(o.x0),
            Ok(o) => last_error = format!("dropped rows {:?}, not {:?}", o.dropped, ode.dropped),
            Err(e) => last_error = e.to_string(),
        }
    }
    if states.len() < STATES {
        return Err(format!("only {} of {STATES} random states assembled: {last_error}", states.len()));
    }
    Ok(states)
}

/// ns per call of `sys`'s right-hand side cycling over `states`; `None` when a call fails.
fn time_rhs(sys: &mut impl OdeSystem, states: &[Vec<f64>]) -> Option<f64> {
    let mut dx = vec![0.0; states[0].len()];
    let (mut k, mut ok) = (0usize, true);
    let ns = ns_per_call(|| {
        k = (k + 1) % states.len();
        ok &= sys.rhs(0.0, black_box(&states[k]), &mut dx).is_ok();
        black_box(&dx);
    });
    ok.then_some(ns)
}

/// ns per call of a compiled tape over the input layout `[t, x, θ]` cycling over `states`,
/// and its outputs at each state.
fn time_tape(
    tape: &mut impl Evaluate,
    states: &[Vec<f64>],
    theta: &[f64],
    n_out: usize,
) -> Result<(f64, Vec<Vec<f64>>), String> {
    let inputs: Vec<Vec<f64>> = states
        .iter()
        .map(|x| {
            let mut a = vec![0.0];
            a.extend(x);
            a.extend(theta);
            a
        })
        .collect();
    let mut outputs = Vec::new();
    for x in &inputs {
        let mut out = vec![0.0; n_out];
        tape.eval(x, &mut out).map_err(|e| e.to_string())?;
        outputs.push(out);
    }
    let mut out = vec![0.0; n_out];
    let (mut k, mut ok) = (0usize, true);
    let ns = ns_per_call(|| {
        k = (k + 1) % inputs.len();
        ok &= tape.eval(black_box(&inputs[k]), &mut out).is_ok();
        black_box(&out);
    });
    if ok { Ok((ns, outputs)) } else { Err("tape evaluation failed".into()) }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// ns per call of the multiplier solve alone, cycling over the tapes' outputs at the states
/// (`f`: the right-hand side, whose block part is `Q − C p − F`; `mass`: M, A, b): a replica
/// of `ModelSystem::rhs`'s solve with the library's public pieces, the sparse `LᵀL` of M over
/// its structural pattern, `y = M⁻¹ f`, one solve per row for `M⁻¹ aᵢ`, `S = A M⁻¹ Aᵀ`, `S λ =
/// b − A y` (by LU here, by `L D Lᵀ` in the library), `y += M⁻¹ Aᵀ λ`.
fn time_solve(model: &OdeModel, f: &[Vec<f64>], mass: &[Vec<f64>]) -> Result<f64, String> {
    let block = model.mass().ok_or("no mass block")?;
    let range = block.range();
    let n = range.len();
    let k = block.constraints().map_or(0, |c| c.len());
    let matrix = block.matrix();
    let mut ltl = SparseLtl::new(n, |i, j| !matrix.get(i, j).unwrap_or_default().is_zero());
    let mut lu = Lu::new(k);
    let (mut y, mut cols, mut s, mut rhs) = (vec![0.0; n], vec![0.0; k * n], vec![0.0; k * k], vec![0.0; k]);
    let (mut idx, mut ok) = (0usize, true);
    let ns = ns_per_call(|| {
        idx = (idx + 1) % mass.len();
        let buf = black_box(&mass[idx]);
        let (m, rest) = buf.split_at(n * n);
        let (a, b) = rest.split_at(k * n);
        y.copy_from_slice(&f[idx][range.clone()]);
        ok &= ltl.factor(m);
        ltl.solve(&mut y);
        for i in 0..k {
            rhs[i] = b[i] - dot(&a[i * n..(i + 1) * n], &y);
            let col = &mut cols[i * n..(i + 1) * n];
            col.copy_from_slice(&a[i * n..(i + 1) * n]);
            ltl.solve(col);
        }
        for i in 0..k {
            for j in 0..k {
                s[i * k + j] = dot(&a[i * n..(i + 1) * n], &cols[j * n..(j + 1) * n]);
            }
        }
        ok &= lu.factor(&s, "constraint", 0.0).is_ok();
        lu.solve(&mut rhs);
        for (j, l) in rhs.iter().enumerate() {
            for (yi, ci) in y.iter_mut().zip(&cols[j * n..(j + 1) * n]) {
                *yi += l * ci;
            }
        }
        black_box(&y);
    });
    if ok { Ok(ns) } else { Err("the replica solve failed".into()) }
}

/// Runs the model script on `request`, writes the harness input with our states mapped by
/// joint name, runs the harness and checks its q̈ against ours (`dx0`, at `states[0]`).
#[allow(clippy::too_many_arguments)]
fn pinocchio(
    exe: &Path,
    request: &Value,
    robot: &UrdfModel,
    ode: &MultibodyOde,
    model: &OdeModel,
    theta: &[f64],
    states: &[Vec<f64>],
    dx0: &[f64],
    version: &mut Option<String>,
) -> Result<Pin, String> {
    let script = crate::peers::peers_dir().join(MODEL_SCRIPT);
    let mut child = Command::new("python3")
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|_| PIN_HINT.to_string())?;
    if let Some(mut stdin) = child.stdin.take() {
        std::io::Write::write_all(&mut stdin, request.to_string().as_bytes()).map_err(|e| e.to_string())?;
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let desc: Value = serde_json::from_slice(&out.stdout)
        .map_err(|_| format!("peer failed: {}", String::from_utf8_lossy(&out.stderr).trim()))?;
    if desc.get("missing").is_some() {
        return Err(PIN_HINT.into());
    }
    if let Some(e) = desc.get("error").and_then(Value::as_str) {
        return Err(format!("peer failed: {e}"));
    }
    let nums = |v: &Value| -> Vec<f64> {
        v.as_array().map_or_else(Vec::new, |a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
    };
    let int = |v: &Value, k: &str| v[k].as_u64().map(|x| x as usize).ok_or(format!("peer gave no {k}"));
    let (nq, nv) = (int(&desc, "nq")?, int(&desc, "nv")?);
    let joints = desc["joints"].as_array().ok_or("peer gave no joints")?;
    let index = |s: Expr| ode.states.iter().position(|x| *x == s);
    // Per Pinocchio joint: our coordinate, velocity and torque.
    let mut map = Vec::new();
    for j in joints {
        let name = j["name"].as_str().unwrap_or("?");
        let ours = robot.joint(name).ok_or(format!("Pinocchio's joint {name} is not ours"))?;
        let (iq, ip) = match (ours.q.first(), ours.p.first()) {
            (Some(q), Some(p)) => (index(*q), index(*p)),
            _ => (None, None),
        };
        let (Some(iq), Some(ip)) = (iq, ip) else { return Err(format!("joint {name}: no state of ours")) };
        let tau = ours
            .input
            .and_then(|u| model.parameters().iter().position(|p| *p == u))
            .map_or(0.0, |i| theta[i]);
        if int(j, "nv")? != 1 {
            return Err(format!("joint {name}: {} velocities", int(j, "nv")?));
        }
        map.push((int(j, "idx_q")?, int(j, "nq")?, int(j, "idx_v")?, iq, ip, tau));
    }
    if map.len() != nv || ode.states.len() != 2 * nv {
        return Err(format!("Pinocchio has nv = {nv}, we have {} states", ode.states.len()));
    }
    let mut text = String::new();
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(" ");
    let _ = writeln!(text, "gravity {}", list(&nums(&desc["gravity"])));
    let _ = writeln!(text, "joints {}", joints.len());
    for j in joints {
        let _ = writeln!(
            text,
            "{} {} {} {} {}",
            j["type"].as_str().unwrap_or("?"),
            int(j, "parent")?,
            list(&nums(&j["axis"])),
            list(&nums(&j["placement"])),
            list(&nums(&j["inertia"]))
        );
    }
    let _ = writeln!(text, "armature {}", list(&nums(&desc["armature"])));
    let constraints = desc["constraints"].as_array().ok_or("peer gave no constraints")?;
    let _ = writeln!(text, "constraints {}", constraints.len());
    for c in constraints {
        let _ = writeln!(
            text,
            "{} {} {} {} {}",
            int(c, "type")?,
            int(c, "joint1")?,
            list(&nums(&c["placement1"])),
            int(c, "joint2")?,
            list(&nums(&c["placement2"]))
        );
    }
    let _ = writeln!(text, "states {}", states.len());
    for x in states {
        let (mut q, mut v, mut tau) = (vec![0.0; nq], vec![0.0; nv], vec![0.0; nv]);
        for &(idx_q, nq_j, idx_v, iq, ip, t) in &map {
            if nq_j == 2 {
                q[idx_q] = x[iq].cos();
                q[idx_q + 1] = x[iq].sin();
            } else {
                q[idx_q] = x[iq];
            }
            v[idx_v] = x[ip];
            tau[idx_v] = t;
        }
        let _ = writeln!(text, "{} {} {}", list(&q), list(&v), list(&tau));
    }
    let dir = TempDir::new("poincare_constrained_pin")?;
    let input = dir.0.join("input.txt");
    std::fs::write(&input, text).map_err(|e| e.to_string())?;
    if let Some(keep) = std::env::var_os("POINCARE_KEEP_PEER_INPUT") {
        let _ = std::fs::copy(&input, Path::new(&keep).join(format!("{}.txt", robot.name)));
    }
    let out = Command::new(exe).arg(&input).output().map_err(|e| format!("peer failed: {e}"))?;
    let v: Value = serde_json::from_slice(&out.stdout)
        .map_err(|_| format!("peer failed: {}", String::from_utf8_lossy(&out.stderr).trim()))?;
    if let Some(e) = v.get("error").and_then(Value::as_str) {
        return Err(format!("peer failed: {e}"));
    }
    *version = v["version"].as_str().map(str::to_string).or(version.take());
    let ddq = nums(&v["ddq"]);
    if ddq.len() != nv {
        return Err(format!("peer gave {} accelerations for nv = {nv}", ddq.len()));
    }
    let ours: Vec<f64> = map.iter().map(|m| dx0[m.4]).collect();
    let theirs: Vec<f64> = map.iter().map(|m| ddq[m.2]).collect();
    let ddq8 = nums(&v["ddq_mu_1e-8"]);
    let theirs8: Vec<f64> = map.iter().map(|m| ddq8.get(m.2).copied().unwrap_or(f64::NAN)).collect();
    let num = |k: &str| v[k].as_f64().ok_or(format!("peer gave no {k}"));
    Ok(Pin {
        cd_ns: num("cd_ns")?,
        aba_ns: num("aba_ns")?,
        rows: int(&v, "rows")?,
        iterations: v["iterations"].as_u64().unwrap_or(0),
        residual: num("residual")?,
        position_error: num("position_error")?,
        velocity_error: num("velocity_error")?,
        qdd_diff: max_rel_diff(&ours, &theirs),
        qdd_diff_mu8: max_rel_diff(&ours, &theirs8),
    })
}

/// The `name = number` lines of a model file's `[simulate.initial]`, `[simulate.guess]` and
/// `[simulate.parameters]` tables (the only form the loop models use there).
fn simulate_values(path: &Path) -> Result<Vec<NamedValue>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut source = None;
    let mut values = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            source = match line {
                "[simulate.initial]" => Some(ValueSource::Initial),
                "[simulate.guess]" => Some(ValueSource::Guess),
                "[simulate.parameters]" => Some(ValueSource::Parameters),
                _ => None,
            };
            continue;
        }
        let (Some(source), Some((name, value))) = (source, line.split_once('=')) else { continue };
        let value: f64 =
            value.trim().parse().map_err(|_| format!("{}: `{line}` is not name = number", path.display()))?;
        values.push(NamedValue::new(name.trim(), value, source));
    }
    Ok(values)
}

/// `x` ns as [`fmt_secs`] writes it, with a minus sign when negative.
fn signed_ns(x: f64) -> String {
    if x < 0.0 { format!("−{}", fmt_secs(-x * 1e-9)) } else { fmt_secs(x * 1e-9) }
}

fn table(rows: &[Result<Row, (&str, String)>], version: Option<&str>) -> String {
    let pin = version.map_or("Pinocchio".to_string(), |v| format!("Pinocchio {v}"));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| model | n | rows (dropped) | derivation (cold) | derivation (warm, median of {REPEATS}) | of which create_model_sim (warm) | DAG nodes (rhs, M, A, b) | tape ops: rhs + mass (M, A, b alone) | JIT compile | compile rhs / mass / invariants | JIT rhs | rhs tape / mass tape / solve (each alone) / rest | C -O2 rhs | {pin} constraintDynamics | rows, iterations, residual | loop errors (position, J v) | aba (no loops) | q̈ check (mu 1e-12; 1e-8) | JIT / Pinocchio | C / Pinocchio |"
    );
    let _ = writeln!(t, "|{}", "---|".repeat(20));
    let ns = |x: f64| fmt_secs(x * 1e-9);
    for r in rows {
        let r = match r {
            Ok(r) => r,
            Err((name, msg)) => {
                let _ = writeln!(t, "| {name} | - | - | not run: {msg} |{}", " - |".repeat(16));
                continue;
            }
        };
        let c = r.c_ns.as_ref().map_or_else(|e| format!("C unavailable: {e}"), |&c| ns(c));
        let split = format!(
            "{} / {} / {} / {}",
            ns(r.f_ns),
            ns(r.mass_ns),
            ns(r.solve_ns),
            signed_ns(r.jit_ns - r.f_ns - r.mass_ns - r.solve_ns)
        );
        let (cf, cm, ci) = r.compile_split;
        let compile_split = format!("{} / {} / {}", fmt_secs(cf), fmt_secs(cm), fmt_secs(ci));
        let pin_cells = match &r.pin {
            Ok(p) => {
                let c_ratio = r.c_ns.as_ref().map_or("-".into(), |c| format!("{:.2}", c / p.cd_ns));
                let check = if p.qdd_diff <= QDD_TOL {
                    format!("{:.1e}; {:.1e}", p.qdd_diff, p.qdd_diff_mu8)
                } else {
                    format!("**{:.1e} (differs)**; {:.1e}", p.qdd_diff, p.qdd_diff_mu8)
                };
                format!(
                    "{} | {}, {}, {:.0e} | {:.0e}, {:.0e} | {} | {check} | {:.2} | {c_ratio}",
                    ns(p.cd_ns),
                    p.rows,
                    p.iterations,
                    p.residual,
                    p.position_error,
                    p.velocity_error,
                    ns(p.aba_ns),
                    r.jit_ns / p.cd_ns
                )
            }
            Err(msg) => format!("{msg} | - | - | - | - | - | -"),
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} ({}) | {} | {} | {} | {} | {} + {} ({}, {}, {}) | {} | {compile_split} | {} | {split} | {c} | {pin_cells} |",
            r.name,
            r.n,
            r.rows,
            r.dropped,
            fmt_secs(r.cold_s),
            fmt_secs(r.warm_s),
            fmt_secs(r.equations_s),
            r.nodes,
            r.ops.0,
            r.ops.1,
            r.ops_parts.0,
            r.ops_parts.1,
            r.ops_parts.2,
            fmt_secs(r.compile_s),
            ns(r.jit_ns),
        );
    }
    t
}

/// The goals of the issue: per call ≤ 0.5x `constraintDynamics`, derivation + JIT compile < 1 s
/// (the issue states them for a Cassie-like leg: the URDF knee leg, named so; every row is shown).
fn goals(rows: &[&Row]) -> String {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut t = String::from("Goals (constrained):\n");
    for r in rows {
        let (cold, warm) = (r.cold_s + r.compile_s, r.warm_s + r.compile_s);
        let _ = writeln!(
            t,
            "- {} derivation + JIT compile < {GOAL_SETUP_S} s: cold {} ({}), warm {} ({})",
            r.goal_name,
            fmt_secs(cold),
            yes(cold < GOAL_SETUP_S),
            fmt_secs(warm),
            yes(warm < GOAL_SETUP_S)
        );
        let Ok(p) = &r.pin else { continue };
        let jit = r.jit_ns / p.cd_ns;
        let c = r.c_ns.as_ref().map_or("C -".to_string(), |c| {
            format!("C {:.2} ({})", c / p.cd_ns, yes(c / p.cd_ns <= GOAL_RATIO))
        });
        let _ = writeln!(
            t,
            "- {} rhs ≤ {GOAL_RATIO}x constraintDynamics: JIT {jit:.2} ({}), {c}",
            r.goal_name,
            yes(jit <= GOAL_RATIO)
        );
    }
    t
}
