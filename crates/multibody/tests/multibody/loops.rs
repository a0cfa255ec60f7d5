//! Closed loops and rolling simulated from the model files of `models/loops`, each against a
//! closed form: the four-bar linkage against Freudenstein's equation, the slider-crank against
//! its piston position, the rolling disk's steady circle and side force, the Chaplygin sled's
//! known motion, the no-slip steering vehicle's kinematic-bicycle turn rate; and for all of
//! them, the five-bar arm, the delta robot and the four-bar knee, the constraint residuals and
//! (where nothing drives them) the energy over the whole run.

use std::path::{Path, PathBuf};

use poincare_cas::{Expr, Tape};
use poincare_model::{
    InterpretedModel, Method, NamedValue, SolverOptions, Trajectory, ValueSource, simulate, with_outputs,
};
use poincare_multibody::{MultibodyOde, OdeSpec, create_model_sim, load_model, multibody_ode};

pub fn model_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

/// The values of a model file's `[simulate.initial]`, `[simulate.guess]` and
/// `[simulate.parameters]` tables.
pub fn file_values(path: &Path) -> Vec<NamedValue> {
    let text = std::fs::read_to_string(path).unwrap();
    let top: toml::Table = text.parse().unwrap();
    let mut values = Vec::new();
    let sim = top.get("simulate").and_then(|v| v.as_table());
    let tables = [
        ("initial", ValueSource::Initial),
        ("guess", ValueSource::Guess),
        ("parameters", ValueSource::Parameters),
    ];
    for (table, source) in tables {
        for (name, v) in sim.and_then(|s| s.get(table)).and_then(|v| v.as_table()).into_iter().flatten() {
            let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap();
            values.push(NamedValue::new(name, x, source));
        }
    }
    values
}

/// The ODE of a model file with its `[simulate]` values.
pub fn file_ode(name: &str) -> (poincare_multibody::MultibodySystem, Vec<Expr>, MultibodyOde) {
    let path = model_path(name);
    let (sys, declared) = load_model(&path).unwrap();
    let spec =
        OdeSpec { name: name.into(), declared: declared.clone(), inputs: vec![], values: file_values(&path) };
    let ode = multibody_ode(&sys, &spec).unwrap();
    (sys, declared, ode)
}

/// Integrates an ODE from its assembled initial state, recording every step, with the
/// constraint outputs appended.
pub fn run(ode: &MultibodyOde, tf: f64, rtol: f64) -> Trajectory {
    let theta: Vec<f64> = ode.parameters.iter().map(|p| p.1).collect();
    let mut sys = InterpretedModel::new(&ode.model, false).unwrap().bind(&[], &theta).unwrap();
    let opts = SolverOptions { rtol, atol: rtol * 1e-2, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &ode.x0, tf, &opts, None).unwrap();
    with_outputs(&mut sys, &tr).unwrap()
}

/// Evaluates `exprs` at every recorded point of `tr` (states by name, then the parameters;
/// a symbol the equations do not use, as the gravity of a model that moves in the horizontal
/// plane, is zero in the energy: there is no such term).
pub fn along(tr: &Trajectory, ode: &MultibodyOde, exprs: &[Expr]) -> Vec<Vec<f64>> {
    let mut inputs = ode.states.clone();
    inputs.extend(ode.parameters.iter().map(|p| p.0));
    let unused: Vec<(Expr, Expr)> = poincare_cas::free_symbols_all(exprs)
        .into_iter()
        .filter(|s| !inputs.contains(s))
        .map(|s| (s, Expr::zero()))
        .collect();
    let exprs = poincare_cas::subs_all(exprs, &unused);
    let tape = Tape::compile(&exprs, &inputs).unwrap();
    let mut scratch = vec![0.0; tape.scratch_len()];
    (0..tr.len())
        .map(|k| {
            let mut x = tr.state(k).unwrap()[..ode.states.len()].to_vec();
            x.extend(ode.parameters.iter().map(|p| p.1));
            let mut out = vec![0.0; exprs.len()];
            tape.eval(&x, &mut scratch, &mut out).unwrap();
            out
        })
        .collect()
}

/// The column `name` of `tr`.
pub fn column(tr: &Trajectory, name: &str) -> Vec<f64> {
    let i = tr.names().iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
    (0..tr.len()).map(|k| tr.state(k).unwrap()[i]).collect()
}

#[test]
fn the_four_bar_keeps_freudenstein_its_closure_and_its_energy_for_ten_seconds() {
    let (sys, _, ode) = file_ode("loops/four_bar.toml");
    // theta1 and w1 are held; theta2 and theta3 are guesses.
    assert!(ode.moved.is_empty());
    assert_eq!(ode.x0[0], 0.5);
    let tr = run(&ode, 10.0, 1e-11);
    let extra: Vec<&str> = tr.names()[ode.states.len()..].iter().map(String::as_str).collect();
    assert_eq!(extra, ["lambda_coupler_x", "lambda_coupler_y", "phi_norm", "Ap_norm"]);

    let [a, b, c, d, th, psi] = ["a", "b", "c", "d", "theta1", "theta3"].map(Expr::symbol);
    let k1 = d / a;
    let k2 = d / c;
    let k3 = (a.powi(2) - b.powi(2) + c.powi(2) + d.powi(2)) / (2 * a * c);
    let freudenstein = k1 * psi.cos() - k2 * th.cos() + k3 - (th - psi).cos();
    let eq = create_model_sim(&sys).unwrap();
    let energy = eq.kinetic_energy + eq.potential_energy;
    let values = along(&tr, &ode, &[freudenstein, energy]);
    let e0 = values[0][1];
    let worst_f = values.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
    let worst_e = values.iter().map(|v| ((v[1] - e0) / e0).abs()).fold(0.0, f64::max);
    let worst_phi = column(&tr, "phi_norm").into_iter().fold(0.0, f64::max);
    let worst_ap = column(&tr, "Ap_norm").into_iter().fold(0.0, f64::max);
    eprintln!(
        "four-bar: Freudenstein {worst_f:e}, |phi| {worst_phi:e}, |Ap| {worst_ap:e}, energy {worst_e:e}, steps {}",
        tr.stats.steps
    );
    assert!(worst_f < 1e-10, "Freudenstein residual {worst_f}");
    assert!(worst_phi < 1e-9, "|phi| {worst_phi}");
    assert!(worst_ap < 1e-9, "|A p| {worst_ap}");
    assert!(worst_e < 1e-8, "energy drift {worst_e}");
    // The crank turns over: a crank-rocker, not a pendulum swinging in a well.
    let theta1 = column(&tr, "theta1");
    assert!(theta1.iter().cloned().fold(f64::NEG_INFINITY, f64::max) > 0.5 + 2.0 * std::f64::consts::PI);
}

/// The largest relative drift of the energy `T + V` along `tr`.
fn energy_drift(sys: &poincare_multibody::MultibodySystem, ode: &MultibodyOde, tr: &Trajectory) -> f64 {
    let eq = create_model_sim(sys).unwrap();
    let e = along(tr, ode, &[eq.kinetic_energy + eq.potential_energy]);
    let e0 = e[0][0];
    e.iter().map(|v| ((v[0] - e0) / e0.abs().max(1e-300)).abs()).fold(0.0, f64::max)
}

/// The largest residuals `|φ|` (where the model has position constraints) and `|A p|` along `tr`.
fn residuals(tr: &Trajectory) -> (f64, f64) {
    let worst = |name: &str| {
        if tr.names().iter().any(|n| n == name) {
            column(tr, name).into_iter().fold(0.0, f64::max)
        } else {
            0.0
        }
    };

    (worst("phi_norm"), worst("Ap_norm"))
}

/// The largest absolute value of `f` along `tr`.
fn worst(tr: &Trajectory, ode: &MultibodyOde, f: Expr) -> f64 {
    along(tr, ode, &[f]).iter().map(|v| v[0].abs()).fold(0.0, f64::max)
}

fn sym(name: &str) -> Expr {
    Expr::symbol(name)
}

#[test]
fn the_slider_crank_piston_follows_its_closed_form() {
    let (sys, _, ode) = file_ode("loops/slider_crank.toml");
    let tr = run(&ode, 10.0, 1e-11);
    let [r, l, th, s] = ["r", "l", "theta", "s"].map(sym);
    let piston = s - (r * th.cos() + (l.powi(2) - r.powi(2) * th.sin().powi(2)).sqrt());
    let (phi, ap) = residuals(&tr);
    let (p, e) = (worst(&tr, &ode, piston), energy_drift(&sys, &ode, &tr));
    eprintln!("slider-crank: piston {p:e}, |phi| {phi:e}, |A p| {ap:e}, energy {e:e}");
    assert!(p < 1e-10 && phi < 1e-9 && ap < 1e-9 && e < 1e-8);
}

#[test]
fn the_rolling_disk_rolls_on_its_circle_pushed_sideways_by_m_u_wpsi() {
    let (sys, _, ode) = file_ode("loops/rolling_disk.toml");
    let tr = run(&ode, 10.0, 1e-11);
    let value = |n: &str| ode.parameters.iter().find(|p| p.0 == sym(n)).map(|p| p.1).unwrap();
    let (m, radius) = (value("m"), value("R"));
    let (wphi, wpsi) = (4.0, 0.5);
    let u = radius * wphi;
    let rho = u / wpsi;
    // From (x, y, psi) = 0: x = rho sin(psi), y = rho (1 − cos(psi)), psi = wpsi t.
    let mut worst_pos = 0.0f64;
    let (x, y, lat) = (column(&tr, "x"), column(&tr, "y"), column(&tr, "lambda_c1_2"));
    for (k, t) in tr.times().iter().enumerate() {
        let psi = wpsi * t;
        worst_pos = worst_pos.max((x[k] - rho * psi.sin()).abs()).max((y[k] - rho * (1.0 - psi.cos())).abs());
        assert!((lat[k] - m * u * wpsi).abs() < 1e-9, "side force {} at t = {t}", lat[k]);
    }
    let (_, ap) = residuals(&tr);
    let e = energy_drift(&sys, &ode, &tr);
    eprintln!("rolling disk: circle {worst_pos:e}, |A p| {ap:e}, energy {e:e}");
    assert!(worst_pos < 1e-8 && ap < 1e-9 && e < 1e-8);
}

#[test]
fn the_chaplygin_sled_straightens_as_its_closed_form_says() {
    let (sys, _, ode) = file_ode("loops/chaplygin_sled.toml");
    let tr = run(&ode, 10.0, 1e-11);
    let value = |n: &str| ode.parameters.iter().find(|p| p.0 == sym(n)).map(|p| p.1).unwrap();
    let (m, c, j) = (value("m"), value("c"), value("J"));
    let (u0, w0) = (0.1, 2.0);
    let energy = 0.5 * (m * u0 * u0 + (j + m * c * c) * w0 * w0);
    let big_u = (2.0 * energy / m).sqrt();
    let k = m * c / (j + m * c * c);
    let a = (u0 / big_u).atanh();
    let (u, w) = (column(&tr, "u"), column(&tr, "w"));
    let mut worst = 0.0f64;
    for (i, t) in tr.times().iter().enumerate() {
        let s = k * big_u * t + a;
        worst = worst.max((u[i] - big_u * s.tanh()).abs()).max((w[i] - w0 * a.cosh() / s.cosh()).abs());
    }
    let (_, ap) = residuals(&tr);
    let e = energy_drift(&sys, &ode, &tr);
    eprintln!("Chaplygin sled: closed form {worst:e}, |A p| {ap:e}, energy {e:e}");
    assert!(worst < 1e-8 && ap < 1e-9 && e < 1e-8);
}

#[test]
fn the_no_slip_steering_vehicle_turns_as_the_kinematic_bicycle() {
    let (sys, _, ode) = file_ode("loops/steering_vehicle_no_slip.toml");
    let tr = run(&ode, 10.0, 1e-11);
    let [a, b, wth, vx, delta] = ["a", "b", "wth", "vx", "delta"].map(sym);
    let bicycle = wth * (a + b) - vx * delta.tan();
    let (_, ap) = residuals(&tr);
    let (k, e) = (worst(&tr, &ode, bicycle), energy_drift(&sys, &ode, &tr));
    eprintln!("no-slip steering vehicle: bicycle {k:e}, |A p| {ap:e}, energy {e:e}");
    assert!(k < 1e-9 && ap < 1e-9 && e < 1e-8);
}

#[test]
fn the_five_bar_the_delta_robot_and_the_knee_keep_their_loops_closed_and_their_energy() {
    for name in ["five_bar", "delta_robot", "knee_leg"] {
        let (sys, _, ode) = file_ode(&format!("loops/{name}.toml"));
        let tr = run(&ode, 5.0, 1e-11);
        let (phi, ap) = residuals(&tr);
        let e = energy_drift(&sys, &ode, &tr);
        eprintln!("{name}: |phi| {phi:e}, |A p| {ap:e}, energy {e:e}, {} steps", tr.stats.steps);
        assert!(phi < 1e-9 && ap < 1e-9 && e < 1e-8, "{name}");
    }
}
