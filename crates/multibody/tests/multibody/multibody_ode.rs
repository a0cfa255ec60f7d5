//! The ODE of `multibody_ode` against the equations evaluated on their own: at random states,
//! its `q'` is `V p` and its `p'` (the mass block solved by the model's runtime) is
//! `M⁻¹ (Q − C p − F)` of `Equations::at_point`, with an input replaced by an expression, an
//! undeclared force at zero and values from the initial table, the parameter table and
//! overrides.

use poincare_cas::Expr;
use poincare_model::{InterpretedModel, NamedValue, OdeSystem, ValueError, ValueSource};
use poincare_multibody::{OdeError, OdeSpec, create_model_sim, multibody_ode, parse_model};
use rand::{Rng, SeedableRng};

/// A planar double pendulum with a torque `T` on the upper joint and an undeclared torque `S`
/// on the lower one; `unused` is declared and appears nowhere.
const DRIVEN: &str = r#"
parameters = ["m1", "m2", "l1", "l2", "g", "unused"]
gravity = [0, "-g", 0]

[[joints]]
number = 1
kind = "revolute"
q = ["theta1"]
p = ["w1"]

[[joints]]
number = 2
kind = "revolute"
q = ["theta2"]
p = ["w2"]

[[bodies]]
number = 1
mass = "m1"
com = [0, "-l1", 0]
outboard = [{ joint = 2, location = [0, "-l1", 0] }]

[[bodies]]
number = 2
mass = "m2"
com = [0, "-l2", 0]

[[forces]]
joint = 1
values = ["T"]

[[forces]]
joint = 2
values = ["S"]

[tree]
chains = [[[1, 1], [2, 2]]]
"#;

const VALUES: [(&str, f64); 5] = [("m1", 1.3), ("m2", 0.6), ("l1", 0.9), ("l2", 0.7), ("g", 9.81)];

fn spec(declared: Vec<Expr>) -> OdeSpec {
    let mut values: Vec<NamedValue> =
        VALUES.iter().map(|(n, v)| NamedValue::new(*n, *v, ValueSource::Parameters)).collect();
    values.push(NamedValue::new("theta1", 0.3, ValueSource::Initial));
    values.push(NamedValue::new("m2", 0.5, ValueSource::Override));
    values.push(NamedValue::new("unused", 7.0, ValueSource::Override));
    let damping = poincare_cas::parse("-m1*w1 + sin(t)").unwrap();
    OdeSpec { name: "driven".into(), declared, inputs: vec![("T".into(), damping)], values }
}

#[test]
fn the_ode_is_the_equations_solved_for_p_dot_with_the_input_substituted() {
    let (sys, declared) = parse_model(DRIVEN).unwrap();
    let ode = multibody_ode(&sys, &spec(declared)).unwrap();
    let s = Expr::symbol;
    assert_eq!(ode.states, ["theta1", "theta2", "w1", "w2"].map(s));
    assert_eq!(ode.x0, [0.3, 0.0, 0.0, 0.0]);
    let value = |n: &str| ode.parameters.iter().find(|(p, _)| *p == s(n)).map(|p| p.1);
    assert_eq!((value("m2"), value("S"), value("T"), value("unused")), (Some(0.5), Some(0.0), None, None));

    let eq = create_model_sim(&sys).unwrap();
    let theta: Vec<f64> = ode.parameters.iter().map(|p| p.1).collect();
    let mut rhs = InterpretedModel::new(&ode.model, false).unwrap().bind(&[], &theta).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(14);
    for _ in 0..20 {
        let t: f64 = rng.random_range(0.0..5.0);
        let x: Vec<f64> = (0..4).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut dx = [0.0; 4];
        rhs.rhs(t, &x, &mut dx).unwrap();

        // The equations at the same point, T = -m1 w1 + sin t evaluated here.
        let mut point: Vec<(Expr, f64)> = ode.states.iter().copied().zip(x.iter().copied()).collect();
        point.extend(ode.parameters.iter().copied());
        point.push((s("T"), -1.3 * x[2] + t.sin()));
        let at = eq.at_point(&point).unwrap();
        for (i, (got, want)) in dx[2..].iter().zip(&at.pdot).enumerate() {
            assert!((got - want).abs() <= 1e-10 * (1.0 + want.abs()), "p'[{i}] = {got}, expected {want}");
        }
        // q' = V p with V evaluated on its own.
        for (r, got) in dx[..2].iter().enumerate() {
            let want: f64 = (0..2).map(|c| eq.v[(r, c)].eval(&point).unwrap() * x[2 + c]).sum();
            assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "q'[{r}] = {got}, expected {want}");
        }
    }
}

#[test]
fn wrong_values_and_inputs_are_refused_naming_them() {
    let (sys, declared) = parse_model(DRIVEN).unwrap();
    let with = |f: &dyn Fn(&mut OdeSpec)| {
        let mut spec = spec(declared.clone());
        f(&mut spec);
        multibody_ode(&sys, &spec).unwrap_err()
    };
    let e = with(&|s| s.values.retain(|v| v.name != "l2"));
    assert_eq!(e, OdeError::Values(ValueError::Missing { names: vec!["l2".into()] }));
    let e = with(&|s| s.values.push(NamedValue::new("m1", 1.0, ValueSource::Initial)));
    assert_eq!(e, OdeError::Values(ValueError::NotAState { name: "m1".into() }));
    let e = with(&|s| s.values.push(NamedValue::new("zeta", 1.0, ValueSource::Override)));
    assert_eq!(e, OdeError::Values(ValueError::Unknown { name: "zeta".into(), value: 1.0 }));
    let e = with(&|s| s.inputs.push(("m1".into(), Expr::one())));
    assert_eq!(e, OdeError::NotAForce { name: "m1".into(), known: vec!["S".into(), "T".into()] });
    let e = with(&|s| s.inputs[0].1 = Expr::symbol("c") * Expr::symbol("w1"));
    assert_eq!(e, OdeError::InputSymbol { name: "T".into(), symbol: "c".into() });
    assert!(e.to_string().contains("`c`"), "{e}");
}
