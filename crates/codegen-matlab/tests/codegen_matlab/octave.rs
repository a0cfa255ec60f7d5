//! The generated MATLAB code run in GNU Octave (`octave-cli`) and compared with poincare's own
//! simulation. Each test skips, saying so, when `octave-cli` is not on the PATH (a failure under
//! `POINCARE_REQUIRE_PEERS=1`).

use std::path::{Path, PathBuf};
use std::process::Command;

use poincare_cas::{Expr, Matrix};
use poincare_codegen_matlab::{
    MatlabOptions, ParameterMode, closed_loop_driver, closed_loop_function, driver_script, ode_function,
};
use poincare_model::{
    ClosedLoopSpec, MassBlock, Method, OdeModel, OdeSystem, OutputTimes, SolverOptions, simulate,
};
use poincare_model::{InterpretedClosedLoop, InterpretedModel};

fn octave_available() -> bool {
    poincare_testkit::tool("octave-cli", "apt-get install octave")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("poincare-octave-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `script` in `dir` with Octave and reads back `csv` (rows of `t, states…`).
fn run_octave(dir: &Path, script: &str, csv: &str) -> Vec<Vec<f64>> {
    let out = Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval"])
        .arg(format!("cd('{}'); {script}", dir.display()))
        .env("POINCARE_NO_PLOT", "1")
        .output()
        .expect("run octave-cli");
    assert!(
        out.status.success(),
        "octave failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join(csv)).expect("trajectory written");
    text.lines().map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect()).collect()
}

fn tight(n: usize, tf: f64) -> SolverOptions {
    SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::linspace(0.0, tf, n - 1),
        ..Default::default()
    }
}

fn compare(octave: &[Vec<f64>], ours: &poincare_model::Trajectory, tol: f64) {
    assert_eq!(octave.len(), ours.len(), "same output times");
    for (k, row) in octave.iter().enumerate() {
        approx::assert_relative_eq!(row[0], ours.times()[k], epsilon = 1e-12);
        let state = ours.state(k).unwrap();
        for (i, v) in row[1..].iter().enumerate() {
            assert!(
                (v - state[i]).abs() <= tol * (1.0 + state[i].abs()),
                "t = {}, state {i}: octave {v}, poincare {}",
                row[0],
                state[i]
            );
        }
    }
}

fn van_der_pol() -> OdeModel {
    let s = Expr::symbol;
    let (t, x1, x2, u) = (s("t"), s("x1"), s("x2"), s("u"));
    let (omega, xi, mu) = (s("omega"), s("xi"), s("mu"));
    OdeModel::builder(t)
        .name("vanderpol")
        .state(x1, x2)
        .state(x2, 2 * omega * xi * (1 - mu * x1.powi(2)) * x2 - omega.powi(2) * x1 + u)
        .input(u)
        .parameter(omega, Some(1.5))
        .parameter(xi, Some(0.4))
        .parameter(mu, Some(1.0))
        .initial(x1, 1.0)
        .initial(x2, 0.0)
        .build()
        .unwrap()
}

#[test]
fn van_der_pol_in_octave_matches_poincare() {
    if !octave_available() {
        return;
    }
    let model = van_der_pol();
    let dir = temp_dir("vdp");
    ode_function(&model, &MatlabOptions::default()).unwrap().write_to(&dir).unwrap();
    std::fs::write(dir.join("vanderpol_run.m"), driver_script(&model, 5.0, 1e-9, 51).unwrap()).unwrap();
    let octave = run_octave(&dir, "vanderpol_run", "vanderpol_traj.csv");

    let compiled = InterpretedModel::new(&model, false).unwrap();
    let mut sys = compiled.bind(&[0.0], &model.parameter_values(&[]).unwrap()).unwrap();
    let x0 = model.initial_state(&[]).unwrap();
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &x0, 5.0, &tight(51, 5.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
}

#[test]
fn mass_matrix_pendulum_with_fixed_parameters() {
    if !octave_available() {
        return;
    }
    // m l² θ'' = −m g l sin θ, written as q' = w, (m l²) w' = −m g l sin q.
    let s = Expr::symbol;
    let (t, q, w, m, l, g) = (s("t"), s("q"), s("w"), s("m"), s("l"), s("g"));
    let model = OdeModel::builder(t)
        .name("pendulum")
        .state(q, w)
        .state(w, -m * g * l * q.sin())
        .mass_block(MassBlock::new(1, Matrix::diagonal(&[m * l.powi(2)])))
        .parameter(m, Some(2.0))
        .parameter(l, Some(0.5))
        .parameter(g, Some(9.81))
        .build()
        .unwrap();
    let opts = MatlabOptions { parameters: ParameterMode::Fixed(vec![("l".into(), 0.7)]) };
    let files = ode_function(&model, &opts).unwrap();
    let text = &files.files()[0].contents;
    assert!(text.contains("function xdot = pendulum(t, x)"), "{text}");
    assert!(text.contains("M \\ xdot(2:2)"), "{text}");
    let dir = temp_dir("pendulum");
    files.write_to(&dir).unwrap();
    let script = "[tt, xx] = ode45(@pendulum, linspace(0, 2, 21), [0.3; 0], odeset('RelTol', 1e-9, 'AbsTol', 1e-11)); \
                  dlmwrite('p.csv', [tt, xx], 'precision', '%.17g');";
    let octave = run_octave(&dir, script, "p.csv");

    let compiled = InterpretedModel::new(&model, false).unwrap();
    let mut sys = compiled.bind(&[], &model.parameter_values(&[("l", 0.7)]).unwrap()).unwrap();
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &[0.3, 0.0], 2.0, &tight(21, 2.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
}

/// x' = θ x + u with θ unknown: u = pinv(1)·(v − θ̂ x), v = −k x, θ̂' = γ x².
fn adaptive_scalar() -> ClosedLoopSpec {
    let s = Expr::symbol;
    let (t, x, th_hat, u, theta, k, gamma) =
        (s("t"), s("x"), s("th_hat"), s("u"), s("theta"), s("k"), s("gamma"));
    ClosedLoopSpec {
        time: t,
        states: vec![x],
        estimates: vec![th_hat],
        inputs: vec![u],
        parameters: vec![(theta, 2.0), (k, 3.0), (gamma, 5.0)],
        plant: vec![theta * x + u],
        decoupling: Matrix::diagonal(&[Expr::one()]),
        drift: vec![th_hat * x],
        reference: vec![-k * x],
        update: vec![gamma * x.powi(2)],
    }
}

#[test]
fn runtime_pinv_closed_loop_in_octave_matches_poincare() {
    if !octave_available() {
        return;
    }
    let spec = adaptive_scalar();
    let dir = temp_dir("adaptive");
    closed_loop_function(&spec, "adaptive").unwrap().write_to(&dir).unwrap();
    std::fs::write(
        dir.join("adaptive_run.m"),
        closed_loop_driver(&spec, "adaptive", &[1.0, 0.0], 4.0, 1e-9, 41).unwrap(),
    )
    .unwrap();
    let octave = run_octave(&dir, "adaptive_run", "adaptive_traj.csv");

    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    let ours = simulate(&mut cl, Method::Dopri5, 0.0, &[1.0, 0.0], 4.0, &tight(41, 4.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
    // The loop really regulates: x decays while the estimate stays bounded.
    let last = octave.last().unwrap();
    assert!(last[1].abs() < 1e-3 && last[2].is_finite());
    assert_eq!(cl.dim(), 2);
}

#[test]
fn invalid_identifiers_are_mangled_and_large_models_split() {
    let t = Expr::symbol("t");
    let xs: Vec<Expr> = (0..3).map(|i| Expr::symbol(&format!("x.{i}"))).collect();
    let end = Expr::symbol("end");
    // Enough distinct terms that the tape exceeds several sub-functions.
    let cs: Vec<Expr> = (0..3000).map(|k| (xs[0] * (k + 1)).sin()).collect();
    let big = Expr::add_all(cs) * end;
    let model = OdeModel::builder(t)
        .name("big model")
        .state(xs[0], big)
        .state(xs[1], -xs[1])
        .state(xs[2], xs[1])
        .parameter(end, Some(1e-4))
        .initial(xs[0], 0.1)
        .initial(xs[1], 1.0)
        .initial(xs[2], 0.0)
        .build()
        .unwrap();
    let files = ode_function(&model, &MatlabOptions::default()).unwrap();
    let main = &files.files()[0];
    assert_eq!(main.name, "big_model.m");
    assert!(main.contents.contains("%   end -> v_end"), "mapping written as a comment");
    assert!(main.contents.contains("params.v_end"));
    assert!(main.contents.contains("function s = big_model_part2(s, in)"), "split into sub-functions");
    assert!(main.contents.lines().all(|l| l.len() < 200), "no giant line");
    if !octave_available() {
        return;
    }
    let dir = temp_dir("big");
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("big_model_run.m"), driver_script(&model, 1.0, 1e-8, 11).unwrap()).unwrap();
    let octave = run_octave(&dir, "big_model_run", "big_model_traj.csv");
    let compiled = InterpretedModel::new(&model, false).unwrap();
    let mut sys = compiled.bind(&[], &[1e-4]).unwrap();
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &[0.1, 1.0, 0.0], 1.0, &tight(11, 1.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
}

/// The paper's controlled Van der Pol oscillator under its linearizing law from
/// `poincare-nlcontrol` (`u = D⁻¹(v − c)`, `v = −k₁ y − k₂ y'`), in the runtime-`pinv` form.
#[test]
fn controlled_van_der_pol_in_octave_matches_poincare() {
    if !octave_available() {
        return;
    }
    let sys = poincare_nlcontrol::models::vanderpol::system().unwrap();
    let dec = sys.decoupling(&poincare_nlcontrol::Exact).unwrap();
    assert_eq!(dec.r, vec![2]);
    let s = Expr::symbol;
    let (x1, x2) = (sys.x()[0], sys.x()[1]);
    let y_dot = sys.lie_derivative(sys.h()[0], 1);
    let values = [(s("omega"), 1.5), (s("xi"), 0.4), (s("mu"), 1.0), (s("k1"), 4.0), (s("k2"), 4.0)];
    let spec = ClosedLoopSpec {
        time: s("t"),
        states: vec![x1, x2],
        estimates: vec![],
        inputs: sys.u().to_vec(),
        parameters: values.to_vec(),
        plant: sys.rhs(),
        decoupling: dec.D.clone(),
        drift: dec.c.clone(),
        reference: vec![-s("k1") * sys.h()[0] - s("k2") * y_dot],
        update: vec![],
    };
    let dir = temp_dir("vdp-controlled");
    closed_loop_function(&spec, "vdp_loop").unwrap().write_to(&dir).unwrap();
    std::fs::write(
        dir.join("vdp_loop_run.m"),
        closed_loop_driver(&spec, "vdp_loop", &[1.0, 0.5], 3.0, 1e-9, 31).unwrap(),
    )
    .unwrap();
    let octave = run_octave(&dir, "vdp_loop_run", "vdp_loop_traj.csv");
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    let ours = simulate(&mut cl, Method::Dopri5, 0.0, &[1.0, 0.5], 3.0, &tight(31, 3.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
    // The linearized loop is y'' + 4y' + 4y = 0: y(t) = (1 + 2.5 t) e^{-2t} from y(0) = 1, y'(0) = 0.5.
    for row in &octave {
        let t = row[0];
        assert!((row[1] - (1.0 + 2.5 * t) * (-2.0 * t).exp()).abs() < 1e-6, "t = {t}");
    }
}

/// The paper's steering vehicle from `poincare-multibody` (q' = V p, M p' = Q − C p − F with the
/// mass matrix solved at run time), in Octave against poincare.
#[test]
fn steering_vehicle_from_the_dynamics_crate_in_octave_matches_poincare() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../multibody/models/steering_vehicle.toml");
    let (system, parameters) = poincare_multibody::load_model(path.as_ref()).unwrap();
    let eqs = poincare_multibody::create_model_sim(&system).unwrap();
    let (nq, v) = (eqs.q.len(), eqs.v.mul_vec(&eqs.p).unwrap());
    let dyn_rhs: Vec<Expr> =
        eqs.q_forces.iter().zip(eqs.cp.iter().zip(&eqs.f)).map(|(q, (cp, f))| *q - *cp - *f).collect();
    let values = poincare_multibody::models::STEERING_VEHICLE_VALUES;
    let mut b = OdeModel::builder(Expr::symbol("t")).name("steering_vehicle");
    for (i, q) in eqs.q.iter().enumerate() {
        b = b.state(*q, v[i]);
    }
    for (i, p) in eqs.p.iter().enumerate() {
        b = b.state(*p, dyn_rhs[i]);
    }
    for p in &parameters {
        let value = values.iter().find(|(n, _)| p.as_symbol() == Some(*n)).map(|(_, v)| *v);
        b = b.parameter(*p, value);
    }
    // Straight ahead at 10 m/s (the tire law needs v_x ≠ 0).
    let x0: Vec<f64> = (0..2 * nq).map(|i| if i == nq + 1 { 10.0 } else { 0.0 }).collect();
    for (x, v) in eqs.q.iter().chain(&eqs.p).zip(&x0) {
        b = b.initial(*x, *v);
    }
    let model = b.mass_block(MassBlock::new(nq, eqs.m.clone())).build().unwrap();
    let opts = MatlabOptions::default();
    let files = ode_function(&model, &opts).unwrap();
    if !octave_available() {
        return;
    }
    let dir = temp_dir("vehicle");
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("steering_vehicle_run.m"), driver_script(&model, 2.0, 1e-9, 21).unwrap())
        .unwrap();
    let octave = run_octave(&dir, "steering_vehicle_run", "steering_vehicle_traj.csv");
    let compiled = InterpretedModel::new(&model, false).unwrap();
    let mut sys = compiled.bind(&[], &model.parameter_values(&[]).unwrap()).unwrap();
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &x0, 2.0, &tight(21, 2.0), None).unwrap();
    compare(&octave, &ours, 1e-6);
    // The drive force accelerates it and the steering torque turns it.
    let last = octave.last().unwrap();
    assert!(last[1 + nq + 1] > 10.0 && last[1].abs() > 1e-4, "{last:?}");
}
