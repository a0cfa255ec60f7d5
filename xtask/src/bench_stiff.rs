//! `cargo xtask bench-stiff`: stiff integration in one run — Robertson (to t = 40) and HIRES
//! (to t = 321.8122) against the test-set reference values, and the 4 s bump crossing of the
//! tracked vehicle of `docs/benchmarks/tracked-vehicle.md` (contact stiffness 1.5e6 N/m)
//! against a tight-tolerance DOPRI5 reference.
//!
//! Ours: diffsol's BDF and ESDIRK3(4), the Rosenbrock 2(3) pair and DOPRI5, on the Cranelift
//! JIT's right-hand side; the JIT's symbolic Jacobian for Robertson and HIRES, finite
//! differences for the vehicle (a mass-matrix model: its Jacobian is not formed symbolically).
//! Peers (`xtask/peers/stiff_scipy_fmpy.py`): SciPy `solve_ivp` BDF and Radau — on numpy
//! right-hand sides with analytic Jacobians for Robertson and HIRES, on the derivatives of the
//! vehicle's FMU for the vehicle — and FMPy's CVode on FMUs of all three built by
//! `poincare_codegen_c::build_fmu` (what `poincare codegen fmu` writes). Wall times are
//! medians of three runs (compilation, equilibrium and FMU build excluded); the error is the
//! largest relative error of a component at the end time (Robertson, HIRES) or
//! `‖x − x_ref‖∞ / ‖x_ref‖∞` of the final state (vehicle).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use poincare_cas::Expr;
use poincare_codegen_c::{CodegenOptions, build_fmu};
use poincare_jit::CompiledModel;
use poincare_model::{MassBlock, Method, OdeModel, OdeSystem, SolverOptions, SolverStats, simulate};
use serde_json::{Value, json};

use crate::bench_dynamics::tracked_run;
use crate::peers::{peers_dir, run_python};
use crate::timing::{fmt_secs, load_average, machine_line, median};

/// The first line of `cargo xtask` help.
pub const ABOUT: &str =
    "stiff solvers (diffsol BDF/ESDIRK, Rosenbrock, DOPRI5) against SciPy BDF/Radau and FMPy CVode";

const REPS: usize = 3;
/// The vehicle's largest step: without one the stiff methods step over the bump from rest.
const H_MAX_VEHICLE: f64 = 0.01;
const METHODS: [Method; 4] = [Method::Bdf, Method::Sdirk, Method::Rosenbrock23, Method::Dopri5];

fn c(v: f64) -> Expr {
    Expr::float(v)
}

fn robertson() -> Result<OdeModel, String> {
    let (y1, y2, y3) = (Expr::symbol("y1"), Expr::symbol("y2"), Expr::symbol("y3"));
    OdeModel::builder(Expr::symbol("t"))
        .name("robertson")
        .state(y1, c(-0.04) * y1 + c(1e4) * y2 * y3)
        .state(y2, c(0.04) * y1 - c(1e4) * y2 * y3 - c(3e7) * y2 * y2)
        .state(y3, c(3e7) * y2 * y2)
        .initial(y1, 1.0)
        .initial(y2, 0.0)
        .initial(y3, 0.0)
        .build()
        .map_err(|e| e.to_string())
}

fn hires() -> Result<OdeModel, String> {
    let y: Vec<Expr> = (1..=8).map(|i| Expr::symbol(&format!("y{i}"))).collect();
    let rhs = [
        c(-1.71) * y[0] + c(0.43) * y[1] + c(8.32) * y[2] + c(0.0007),
        c(1.71) * y[0] - c(8.75) * y[1],
        c(-10.03) * y[2] + c(0.43) * y[3] + c(0.035) * y[4],
        c(8.32) * y[1] + c(1.71) * y[2] - c(1.12) * y[3],
        c(-1.745) * y[4] + c(0.43) * y[5] + c(0.43) * y[6],
        c(-280.0) * y[5] * y[7] + c(0.69) * y[3] + c(1.71) * y[4] - c(0.43) * y[5] + c(0.69) * y[6],
        c(280.0) * y[5] * y[7] - c(1.81) * y[6],
        c(-280.0) * y[5] * y[7] + c(1.81) * y[6],
    ];
    let mut b = OdeModel::builder(Expr::symbol("t")).name("hires").states(&y, &rhs);
    for (s, v) in y.iter().zip([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057]) {
        b = b.initial(*s, v);
    }
    b.build().map_err(|e| e.to_string())
}

/// Hairer & Wanner's values of Robertson at t = 40.
const ROBERTSON_40: [f64; 3] = [0.7158270687, 9.185534764e-6, 0.2841637457];
/// The test set's HIRES reference at t = 321.8122.
const HIRES_REF: [f64; 8] = [
    0.7371312573325668e-3,
    0.1442485726316185e-3,
    0.5888729740967575e-4,
    0.1175651343283149e-2,
    0.2386356198831331e-2,
    0.6238968252742796e-2,
    0.2849998395185769e-2,
    0.2850001604814231e-2,
];

/// How the error of a final state is measured.
#[derive(Clone, Copy)]
enum Norm {
    /// Largest relative error of a component.
    Componentwise,
    /// `‖x − x_ref‖∞ / ‖x_ref‖∞`.
    Infinity,
}

impl Norm {
    fn error(self, x: &[f64], reference: &[f64]) -> f64 {
        match self {
            Norm::Componentwise => {
                x.iter().zip(reference).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max)
            }
            Norm::Infinity => {
                let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                x.iter().zip(reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
            }
        }
    }
}

/// One problem: the compiled system, its settings, its reference, and its FMU.
struct Problem {
    name: &'static str,
    title: String,
    sys: Box<dyn Fn() -> Result<Box<dyn OdeSystem>, String>>,
    x0: Vec<f64>,
    tf: f64,
    rtol: f64,
    atol: f64,
    /// Largest step for every solver (the vehicle's bump lasts 0.3 s after 1 s at rest).
    h_max: Option<f64>,
    /// FMPy's output interval (CVODE's step budget of 500 counts per interval).
    output_interval: f64,
    reference: Vec<f64>,
    norm: Norm,
    jacobian: &'static str,
    fmu: PathBuf,
    states: Vec<String>,
    peer_rhs: &'static str,
}

/// One cell row of the table.
struct Row {
    solver: String,
    jacobian: String,
    wall: Option<f64>,
    steps: Option<u64>,
    nfev: Option<u64>,
    njev: Option<u64>,
    error: Option<f64>,
    note: Option<String>,
}

fn ours(p: &Problem, method: Method) -> Row {
    let opts = SolverOptions {
        rtol: p.rtol,
        atol: p.atol,
        h_max: p.h_max.unwrap_or(f64::INFINITY),
        ..SolverOptions::default()
    };
    let mut times = Vec::new();
    let mut last: Result<(SolverStats, Vec<f64>), String> = Err("not run".into());
    for _ in 0..REPS {
        let mut sys = match (p.sys)() {
            Ok(s) => s,
            Err(e) => {
                last = Err(e);
                break;
            }
        };
        let t = Instant::now();
        let r = simulate(sys.as_mut(), method, 0.0, &p.x0, p.tf, &opts, None);
        times.push(t.elapsed().as_secs_f64());
        last = r
            .map_err(|e| e.to_string())
            .and_then(|tr| tr.last().map(|(_, x)| (tr.stats.clone(), x.to_vec())).ok_or("empty".into()));
        if last.is_err() {
            break;
        }
    }
    let jac = if method == Method::Dopri5 { "-" } else { p.jacobian };
    match last {
        Ok((s, x)) => Row {
            solver: format!("poincare {}", method.name()),
            jacobian: jac.into(),
            wall: Some(median(&mut times)),
            steps: Some(s.steps as u64),
            nfev: Some(s.rhs_evals as u64),
            njev: Some(s.jacobian_evals as u64),
            error: Some(p.norm.error(&x, &p.reference)),
            note: None,
        },
        Err(e) => Row {
            solver: format!("poincare {}", method.name()),
            jacobian: jac.into(),
            wall: None,
            steps: None,
            nfev: None,
            njev: None,
            error: None,
            note: Some(e),
        },
    }
}

fn peer_row(p: &Problem, solver: &str, label: &str, v: &Value) -> Row {
    let u = |k: &str| v.get(k).and_then(Value::as_u64);
    let note = v.get("error").and_then(Value::as_str).map(str::to_string);
    let error = v.get("x").and_then(Value::as_array).map(|a| {
        let x: Vec<f64> = a.iter().map(|e| e.as_f64().unwrap_or(f64::NAN)).collect();
        p.norm.error(&x, &p.reference)
    });
    Row {
        solver: format!("{label} {solver}"),
        jacobian: v.get("jacobian").and_then(Value::as_str).unwrap_or("-").to_string(),
        wall: v.get("wall_s").and_then(Value::as_f64),
        steps: u("steps"),
        nfev: u("nfev"),
        njev: u("njev"),
        error,
        note,
    }
}

/// The model with its initial state and parameter defaults replaced (an FMU takes both as
/// start values).
fn with_values(m: &OdeModel, x0: &[f64], params: &[f64]) -> Result<OdeModel, String> {
    let mut b = OdeModel::builder(m.time()).name(m.name()).states(m.states(), m.rhs());
    if let Some(block) = m.mass() {
        b = b.mass_block(MassBlock::new(block.start(), block.matrix().clone()));
    }
    for (s, v) in m.states().iter().zip(x0) {
        b = b.initial(*s, *v);
    }
    for (s, v) in m.parameters().iter().zip(params) {
        b = b.parameter(*s, Some(*v));
    }
    b.build().map_err(|e| e.to_string())
}

fn fmu_of(m: &OdeModel, dir: &Path) -> Result<PathBuf, String> {
    build_fmu(m, &CodegenOptions::default(), dir).map_err(|e| format!("FMU of {}: {e}", m.name()))
}

fn jit_problem(
    name: &'static str,
    title: &str,
    m: OdeModel,
    tf: f64,
    (rtol, atol): (f64, f64),
    reference: &[f64],
    dir: &Path,
) -> Result<Problem, String> {
    let compiled = CompiledModel::new(&m, true).map_err(|e| e.to_string())?;
    let x0 = m.initial_state(&[]).map_err(|e| e.to_string())?;
    Ok(Problem {
        name,
        title: title.into(),
        sys: Box::new(move || {
            Ok(Box::new(compiled.bind(&[], &[]).map_err(|e| e.to_string())?) as Box<dyn OdeSystem>)
        }),
        x0,
        tf,
        rtol,
        atol,
        h_max: None,
        output_interval: tf / 100.0,
        reference: reference.to_vec(),
        norm: Norm::Componentwise,
        jacobian: "symbolic (JIT)",
        fmu: fmu_of(&m, dir)?,
        states: m.states().iter().map(|s| s.to_string()).collect(),
        peer_rhs: "numpy",
    })
}

fn vehicle_problem(dir: &Path) -> Result<Problem, String> {
    let s = |e: Box<dyn std::error::Error>| e.to_string();
    eprintln!("deriving the tracked vehicle");
    let v = tracked_run::vehicle().map_err(s)?;
    let (sys, x0) = tracked_run::bump_setup(&v).map_err(s)?;
    // The parameters bump_setup bound (the bump placed 5 m ahead of the front wheel).
    let mut probe = sys.clone();
    let (tf, rtol, atol) = (4.0, 1e-6, 1e-9);
    eprintln!("tracked vehicle: reference (DOPRI5, rtol 1e-11)");
    let ref_opts =
        SolverOptions { rtol: 1e-11, atol: 1e-14, h_max: H_MAX_VEHICLE, ..SolverOptions::default() };
    let tr =
        simulate(&mut probe, Method::Dopri5, 0.0, &x0, tf, &ref_opts, None).map_err(|e| e.to_string())?;
    let reference = tr.last().ok_or("empty reference")?.1.to_vec();
    let params = bump_parameters(&v)?;
    let fmu_model = with_values(&v.ode, &x0, &params)?;
    eprintln!("tracked vehicle: building the FMU");
    let fmu = fmu_of(&fmu_model, dir)?;
    Ok(Problem {
        name: "tracked_vehicle",
        title: format!(
            "tracked vehicle, 4 s bump crossing ({} states, k_c = 1.5e6 N/m; rtol {rtol:e}, atol {atol:e}, largest step {H_MAX_VEHICLE} s for every solver; reference DOPRI5 at rtol 1e-11)",
            x0.len()
        ),
        sys: Box::new(move || Ok(Box::new(sys.clone()) as Box<dyn OdeSystem>)),
        x0,
        tf,
        rtol,
        atol,
        h_max: Some(H_MAX_VEHICLE),
        output_interval: H_MAX_VEHICLE,
        reference,
        norm: Norm::Infinity,
        jacobian: "finite differences (JIT rhs)",
        fmu,
        states: v.ode.states().iter().map(|s| s.to_string()).collect(),
        peer_rhs: "fmu",
    })
}

/// The parameter values of the bump run: the defaults with `X0` placing the bump 5 m ahead of
/// the front wheel, as `bump_setup` computes it.
fn bump_parameters(v: &tracked_run::Vehicle) -> Result<Vec<f64>, String> {
    let s = |e: Box<dyn std::error::Error>| e.to_string();
    let n = v.eq.q.len();
    let compiled = CompiledModel::new(&v.ode, false).map_err(|e| e.to_string())?;
    let mut flat =
        compiled.bind(&[], &tracked_run::parameters(v, &[]).map_err(s)?).map_err(|e| e.to_string())?;
    let x0 = tracked_run::equilibrium(&mut flat, n).map_err(s)?;
    let mut at: Vec<(Expr, f64)> = v.eq.q.iter().zip(&x0).map(|(s, x)| (*s, *x)).collect();
    at.extend(poincare_multibody::models::TRACKED_VEHICLE_VALUES.iter().map(|(s, x)| (Expr::symbol(s), *x)));
    let front = v.front_x.eval(&at).map_err(|e| e.to_string())?;
    tracked_run::parameters(v, &[("X0", 10.0 - 5.0 - front)]).map_err(s)
}

fn cell<T>(v: Option<T>, f: impl Fn(T) -> String) -> String {
    v.map_or("-".into(), f)
}

fn table(p: &Problem, rows: &[Row]) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "### {}\n", p.title);
    let _ =
        writeln!(t, "| solver | Jacobian | wall time | steps | rhs evaluations | Jacobians | error | note |");
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.solver,
            r.jacobian,
            cell(r.wall, fmt_secs),
            cell(r.steps, |v| v.to_string()),
            cell(r.nfev, |v| v.to_string()),
            cell(r.njev, |v| v.to_string()),
            cell(r.error, |e| format!("{e:.2e}")),
            r.note.as_deref().unwrap_or("")
        );
    }
    t
}

/// Runs the benchmark and prints the tables.
///
/// # Errors
/// A message when a model, its compilation, the vehicle's equilibrium or reference, or an
/// FMU build fails.
pub fn run() -> Result<(), String> {
    let load_before = load_average();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-stiff");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let problems = vec![
        jit_problem(
            "robertson",
            "Robertson to t = 40 (rtol 1e-6, atol 1e-10; reference: Hairer & Wanner's values)",
            robertson()?,
            40.0,
            (1e-6, 1e-10),
            &ROBERTSON_40,
            &dir,
        )?,
        jit_problem(
            "hires",
            "HIRES to t = 321.8122 (rtol 1e-6, atol 1e-10; reference: the test set's)",
            hires()?,
            321.8122,
            (1e-6, 1e-10),
            &HIRES_REF,
            &dir,
        )?,
        vehicle_problem(&dir)?,
    ];
    let mut results: Vec<Vec<Row>> = Vec::new();
    for p in &problems {
        eprintln!("{}: our methods", p.name);
        results.push(METHODS.iter().map(|m| ours(p, *m)).collect());
    }
    let input: Vec<Value> = problems
        .iter()
        .map(|p| {
            json!({
                "name": p.name, "fmu": p.fmu, "x0": p.x0, "tf": p.tf, "rtol": p.rtol, "atol": p.atol,
                "reps": REPS, "rhs": p.peer_rhs, "states": p.states,
                "max_step": p.h_max, "output_interval": p.output_interval,
            })
        })
        .collect();
    let input_path = dir.join("peers.json");
    std::fs::write(&input_path, Value::Array(input).to_string()).map_err(|e| e.to_string())?;
    eprintln!("SciPy and FMPy");
    let answer = run_python(&peers_dir().join("stiff_scipy_fmpy.py"), &input_path);
    let versions = match &answer {
        Ok(v) if v.get("missing").is_some() => format!("peers missing: {}", v["missing"]),
        Ok(v) => format!(
            "SciPy {}, FMPy {}, numpy {}",
            v["versions"]["scipy"].as_str().unwrap_or("?"),
            v["versions"]["fmpy"].as_str().unwrap_or("?"),
            v["versions"]["numpy"].as_str().unwrap_or("?")
        ),
        Err(e) => format!("peers failed: {e}"),
    };
    for (p, rows) in problems.iter().zip(&mut results) {
        for (solver, label) in [("BDF", "SciPy"), ("Radau", "SciPy"), ("CVode", "FMPy")] {
            let v =
                answer.as_ref().ok().map(|a| &a["problems"][p.name][solver]).cloned().unwrap_or(Value::Null);
            let v = if v.is_null() { json!({"error": versions}) } else { v };
            rows.push(peer_row(p, solver, label, &v));
        }
        println!("{}", table(p, rows));
    }
    println!(
        "Peers: {versions}. SciPy runs on numpy right-hand sides (Robertson, HIRES) and on the vehicle FMU's \
         fmi2GetDerivatives; FMPy's CVode on the FMUs (BDF, absolute tolerance = rtol × nominal 1 and largest step tf/50 as simulate_fmu sets them, 0.01 s for the vehicle).\n\
         {}",
        machine_line(&load_before)
    );
    Ok(())
}
