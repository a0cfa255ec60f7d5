//! `models/tracked_vehicle.toml` is the Rust model `models::tracked_vehicle` (with the
//! benchmark's bump for the terrain): the same right-hand side `(q', p')` at random states and
//! times, and its `[simulate]` table starts at the flat-ground equilibrium with the front wheels
//! 0.5 m before the bump.

use crate::run;

use poincare_cas::Expr;
use poincare_jit::CompiledModel;
use poincare_model::{MassBlock, OdeModel, OdeSystem};
use poincare_multibody::models::TRACKED_VEHICLE_VALUES;
use poincare_multibody::{FirstOrder, create_model_sim, load_model};

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/tracked_vehicle.toml");

/// The file's ODE in the Rust model's state and parameter order.
fn toml_ode(order: &OdeModel) -> OdeModel {
    let (sys, declared) = load_model(FILE.as_ref()).unwrap();
    let eq = create_model_sim(&sys).unwrap();
    let fo = FirstOrder::new(&eq);
    assert_eq!(fo.q, order.states()[..13].to_vec());
    assert_eq!(fo.p, order.states()[13..].to_vec());
    let mut b = OdeModel::builder(Expr::symbol("t")).name("tracked_vehicle_toml");
    b = b.states(&fo.q, &fo.q_dot).states(&fo.p, &fo.rhs).mass_block(MassBlock::new(13, fo.m.clone()));
    for p in order.parameters() {
        assert!(declared.contains(p), "{p} is not declared");
        b = b.parameter(*p, None);
    }
    b.build().unwrap()
}

/// Values by name.
type Named = Vec<(String, f64)>;

/// The `[simulate]` values of the file: initial state (q then zero p) and parameters by name.
fn simulate_values() -> (Named, Named) {
    let top: toml::Table = toml::from_str(&std::fs::read_to_string(FILE).unwrap()).unwrap();
    let sim = top["simulate"].as_table().unwrap();
    let read = |key: &str| -> Named {
        sim[key]
            .as_table()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap()))
            .collect()
    };
    (read("initial"), read("parameters"))
}

#[test]
fn the_toml_model_has_the_rust_models_right_hand_side() {
    let v = run::vehicle().unwrap();
    let file = toml_ode(&v.ode);
    let rust = CompiledModel::new(&v.ode, false).unwrap();
    let toml = CompiledModel::new(&file, false).unwrap();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut worst = 0.0f64;
    for k in 0..40 {
        // Half the states put the wheels on the bump (X0 moves it under them).
        let x0 = if k % 2 == 0 { uniform(-1.0e3, -5.0e2) } else { uniform(8.5, 10.5) };
        let mut params: Vec<(&str, f64)> = TRACKED_VEHICLE_VALUES.to_vec();
        params.push(("X0", x0));
        let theta = v.ode.parameter_values(&params).unwrap();
        let mut a = rust.bind(&[], &theta).unwrap();
        let mut b = toml.bind(&[], &theta).unwrap();
        let mut x = vec![0.0; 26];
        x[0] = uniform(0.7, 0.95);
        x[1] = uniform(-0.1, 0.1);
        x[2] = uniform(-0.1, 0.1);
        for xi in &mut x[3..13] {
            *xi = uniform(0.3, 1.2);
        }
        for xi in &mut x[13..] {
            *xi = uniform(-1.0, 1.0);
        }
        let t = uniform(0.0, 1.0);
        let (mut da, mut db) = (vec![0.0; 26], vec![0.0; 26]);
        a.rhs(t, &x, &mut da).unwrap();
        b.rhs(t, &x, &mut db).unwrap();
        for i in 0..26 {
            let err = (da[i] - db[i]).abs() / (1.0 + da[i].abs());
            assert!(err < 1e-9, "state {k}, component {i}: Rust {} vs file {}", da[i], db[i]);
            worst = worst.max(err);
        }
    }
    eprintln!("largest relative difference of (q', p') over 40 states: {worst:.2e}");
}

#[test]
fn the_simulate_table_starts_at_equilibrium_before_the_bump() {
    let v = run::vehicle().unwrap();
    let (initial, parameters) = simulate_values();
    let given: Vec<(&str, f64)> = parameters.iter().map(|(n, x)| (n.as_str(), *x)).collect();
    for (name, value) in TRACKED_VEHICLE_VALUES {
        let (_, x) = parameters.iter().find(|(n, _)| n == name).unwrap();
        assert_eq!(x, value, "{name}");
    }
    // The equilibrium on flat ground, as the benchmark run finds it.
    let flat = v.ode.parameter_values(&[("X0", -1.0e3)]).unwrap();
    let mut sys = CompiledModel::new(&v.ode, false).unwrap().bind(&[], &flat).unwrap();
    let eq = run::equilibrium(&mut sys, 13).unwrap();
    let names = v.ode.states();
    let listed: Vec<String> = eq[..13].iter().map(|x| format!("{x:?}")).collect();
    for (k, s) in names[..13].iter().enumerate() {
        let (_, x) = initial.iter().find(|(n, _)| *n == s.to_string()).unwrap();
        assert!(
            (x - eq[k]).abs() < 1e-9,
            "{s}: file {x}, equilibrium {} (all: {})",
            eq[k],
            listed.join(", ")
        );
    }
    assert!(initial.iter().all(|(n, _)| names[..13].iter().any(|s| s.to_string() == *n)));
    // The front wheels' terrain argument at t = 0 is 0.5 m before the bump (which starts at 10).
    let mut at: Vec<(Expr, f64)> = names[..13].iter().zip(&eq).map(|(s, x)| (*s, *x)).collect();
    at.extend(TRACKED_VEHICLE_VALUES.iter().map(|(s, x)| (Expr::symbol(s), *x)));
    let front = v.front_x.eval(&at).unwrap();
    let x0 = given.iter().find(|(n, _)| *n == "X0").unwrap().1;
    assert!((front + x0 - 9.5).abs() < 1e-9, "X0 = {x0}, front wheel at x = {front}: X0 = {:?}", 9.5 - front);
}
