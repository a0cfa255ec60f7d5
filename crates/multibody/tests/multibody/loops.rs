//! Closed loops simulated: the four-bar linkage against Freudenstein's equation, its
//! constraint residual and its energy over 10 s.

use std::path::{Path, PathBuf};

use poincare_cas::{Expr, Tape};
use poincare_model::{
    InterpretedModel, Method, NamedValue, SolverOptions, Trajectory, ValueSource, simulate, with_outputs,
};
use poincare_multibody::{MultibodyOde, OdeSpec, create_model_sim, load_model, multibody_ode};

pub fn model_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

/// The values of a model file's `[simulate.initial]` and `[simulate.parameters]` tables.
pub fn file_values(path: &Path) -> Vec<NamedValue> {
    let text = std::fs::read_to_string(path).unwrap();
    let top: toml::Table = text.parse().unwrap();
    let mut values = Vec::new();
    let sim = top.get("simulate").and_then(|v| v.as_table());
    for (table, source) in [("initial", ValueSource::Initial), ("parameters", ValueSource::Parameters)] {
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

/// Evaluates `exprs` at every recorded point of `tr` (states by name, then the parameters).
pub fn along(tr: &Trajectory, ode: &MultibodyOde, exprs: &[Expr]) -> Vec<Vec<f64>> {
    let mut inputs = ode.states.clone();
    inputs.extend(ode.parameters.iter().map(|p| p.0));
    let tape = Tape::compile(exprs, &inputs).unwrap();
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
    // theta1 and w1 are held, the guesses theta2 and theta3 moved onto the closure.
    assert_eq!(ode.moved, ["theta2", "theta3"]);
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
