//! The runs `loop_from_file` builds from system files, checked against the system evaluated by
//! hand: at random points the open loop's right-hand side is `f + g u` with the given input
//! expressions and held inputs, the `io_linearize` loop makes the tracking error obey the
//! error dynamics of its poles, and the adaptive loop's control is the certainty-equivalence
//! law at the estimates while the plant runs with the true parameter. Values by name land where
//! they belong, and what does not fit is refused naming it.

use poincare_cas::{Expr, parse};
use poincare_model::{
    InterpretedClosedLoop, InterpretedModel, NamedValue, OdeSystem, ValueError, ValueSource,
};
use poincare_nlcontrol::{
    ClosedLoopRun, ControlLaw, LawOptions, LoopError, LoopRequest, OpenLoopRun, SystemFile, SystemLoop,
    loop_from_file,
};
use rand::{Rng, SeedableRng};

/// Two inputs, two constants: `x1' = x2 + u1`, `x2' = -a sin(x1) + x1 u1 + b u2`.
const TWO_INPUTS: &str = r#"
states = ["x1", "x2"]
inputs = ["u1", "u2"]
constants = ["a", "b"]
f = ["x2", "-a*sin(x1)"]
g = [["1", "0"], ["x1", "b"]]
h = ["x1"]
"#;

/// `x1' = x2`, `x2' = -a sin(x1) + (2 + cos(x1)) u`, `y = x1` (relative degree 2).
const PENDULUM: &str = r#"
states = ["x1", "x2"]
inputs = ["u"]
outputs = ["y"]
constants = ["a"]
full_f = ["x2", "-a*sin(x1) + (2 + cos(x1))*u"]
h = ["x1"]

[design]
poles = [-1, -2]
"#;

/// `x2' = th x1² + u` with `th` unknown.
const SCALAR: &str = r#"
states = ["x1", "x2"]
inputs = ["u"]
parameters = ["th"]
full_f = ["x2", "th*x1^2 + u"]
h = ["x1"]

[design]
poles = [-1, -2]
gain = 5
"#;

fn value(name: &str, v: f64, source: ValueSource) -> NamedValue {
    NamedValue::new(name, v, source)
}

fn open(text: &str, request: &LoopRequest) -> OpenLoopRun {
    match loop_from_file(&SystemFile::from_toml(text).unwrap(), request).unwrap().run {
        SystemLoop::Open(run) => run,
        SystemLoop::Closed(_) => panic!("expected the open loop"),
    }
}

fn closed(text: &str, request: &LoopRequest) -> ClosedLoopRun {
    match loop_from_file(&SystemFile::from_toml(text).unwrap(), request).unwrap().run {
        SystemLoop::Closed(run) => run,
        SystemLoop::Open(_) => panic!("expected a closed loop"),
    }
}

fn error(text: &str, request: &LoopRequest) -> LoopError {
    loop_from_file(&SystemFile::from_toml(text).unwrap(), request).unwrap_err()
}

fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() <= 1e-10 * (1.0 + want.abs()), "{what}: {got}, expected {want}");
}

#[test]
fn the_open_loop_is_f_plus_g_u_with_the_given_and_held_inputs() {
    let request = LoopRequest {
        values: vec![
            value("a", 1.7, ValueSource::Parameters),
            value("b", 0.6, ValueSource::Parameters),
            value("x2", 0.25, ValueSource::Initial),
            value("u2", 0.8, ValueSource::Override),
        ],
        inputs: vec![("u1".into(), parse("-x1 + sin(t)*b").unwrap())],
        ..LoopRequest::default()
    };
    let run = open(TWO_INPUTS, &request);
    assert_eq!(run.x0, [0.0, 0.25]);
    let [a, b, u2] = ["a", "b", "u2"].map(Expr::symbol);
    assert_eq!(run.parameters, [(a, 1.7), (b, 0.6), (u2, 0.8)]);
    let theta: Vec<f64> = run.parameters.iter().map(|p| p.1).collect();
    let mut rhs = InterpretedModel::new(&run.model, false).unwrap().bind(&[], &theta).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    for _ in 0..20 {
        let t: f64 = rng.random_range(0.0..10.0);
        let x = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let mut dx = [0.0; 2];
        rhs.rhs(t, &x, &mut dx).unwrap();
        let u1 = -x[0] + t.sin() * 0.6;
        close(dx[0], x[1] + u1, "x1'");
        close(dx[1], -1.7 * x[0].sin() + x[0] * u1 + 0.6 * 0.8, "x2'");
    }
}

#[test]
fn io_linearization_gives_the_error_dynamics_of_its_poles() {
    // Poles -1, -2: e'' + 3 e' + 2 e = 0 for e = y - sin(t).
    let request = LoopRequest {
        law: Some(ControlLaw::IoLinearize),
        values: vec![value("a", 2.5, ValueSource::Parameters), value("x1", 0.4, ValueSource::Initial)],
        references: vec![("y".into(), parse("sin(t)").unwrap())],
        ..LoopRequest::default()
    };
    let run = closed(PENDULUM, &request);
    assert_eq!(run.z0, [0.4, 0.0]);
    assert!(run.design.spec.estimates.is_empty());
    let mut cl = InterpretedClosedLoop::new(&run.design.spec).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for _ in 0..20 {
        let t: f64 = rng.random_range(0.0..10.0);
        let x = [rng.random_range(-1.5..1.5), rng.random_range(-2.0..2.0)];
        let (mut dx, mut u) = ([0.0; 2], [0.0]);
        cl.rhs(t, &x, &mut dx).unwrap();
        cl.control(t, &x, &mut u).unwrap();
        let (e, de) = (x[0] - t.sin(), x[1] - t.cos());
        close(dx[0], x[1], "x1'");
        close(dx[1], -t.sin() - 3.0 * de - 2.0 * e, "x2' = y_d'' - 3 e' - 2 e");
        close(u[0], (dx[1] + 2.5 * x[0].sin()) / (2.0 + x[0].cos()), "u");
    }
    // The law's options replace the [design] table's: poles -3, -3 give e'' + 6 e' + 9 e = 0.
    let faster =
        LawOptions { poles: Some(vec![vec![(-3.0).into(), (-3.0).into()]]), ..LawOptions::default() };
    let run = closed(PENDULUM, &LoopRequest { options: faster, ..request });
    let mut cl = InterpretedClosedLoop::new(&run.design.spec).unwrap();
    let (t, x) = (0.7, [0.3, -0.2]);
    let mut dx = [0.0; 2];
    cl.rhs(t, &x, &mut dx).unwrap();
    close(dx[1], -t.sin() - 6.0 * (x[1] - t.cos()) - 9.0 * (x[0] - t.sin()), "x2' with the law's poles");
}

#[test]
fn the_adaptive_loop_runs_the_plant_at_the_true_parameter_and_the_law_at_the_estimate() {
    let request = LoopRequest {
        law: Some(ControlLaw::AdaptiveTracking),
        values: vec![
            value("th", 0.5, ValueSource::Parameters),
            value("x1", 0.2, ValueSource::Initial),
            value("thetabar1", 0.9, ValueSource::Override),
        ],
        estimates: vec![("thetabar1".into(), 0.1)],
        ..LoopRequest::default()
    };
    let run = closed(SCALAR, &request);
    // The override among the values wins over `estimates`.
    assert_eq!(run.z0, [0.2, 0.0, 0.9]);
    assert_eq!(run.design.estimated, [Some(Expr::symbol("th"))]);
    let mut cl = InterpretedClosedLoop::new(&run.design.spec).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    for _ in 0..20 {
        let z = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let (mut dz, mut u) = ([0.0; 3], [0.0]);
        cl.rhs(0.3, &z, &mut dz).unwrap();
        cl.control(0.3, &z, &mut u).unwrap();
        // y_d = 0, poles -1, -2: u = -3 x2 - 2 x1 - θ̂ x1².
        close(u[0], -3.0 * z[1] - 2.0 * z[0] - z[2] * z[0] * z[0], "u");
        close(dz[0], z[1], "x1'");
        close(dz[1], 0.5 * z[0] * z[0] + u[0], "x2' at th = 0.5");
    }
}

#[test]
fn values_that_fit_nothing_are_refused_naming_them() {
    let law = Some(ControlLaw::AdaptiveTracking);
    let th = value("th", 0.5, ValueSource::Parameters);
    let e = error(SCALAR, &LoopRequest { law, ..LoopRequest::default() });
    assert_eq!(e, LoopError::Values(ValueError::Missing { names: vec!["th".into()] }));
    let stranger = value("thetabar9", 1.0, ValueSource::Initial);
    let e = error(SCALAR, &LoopRequest { law, values: vec![th.clone(), stranger], ..LoopRequest::default() });
    let LoopError::NotAnEstimate { name, origin, estimates, .. } = &e else { panic!("{e}") };
    assert_eq!(
        (name.as_str(), *origin, estimates.clone()),
        ("thetabar9", Some(ValueSource::Initial), vec!["thetabar1".into()])
    );
    assert!(e.to_string().contains("`thetabar9`") && e.to_string().contains("thetabar1"), "{e}");
    // Without a law the estimate is no name of the system.
    let e = error(
        SCALAR,
        &LoopRequest {
            values: vec![th.clone(), value("thetabar1", 1.0, ValueSource::Override)],
            ..LoopRequest::default()
        },
    );
    assert_eq!(e, LoopError::Values(ValueError::Unknown { name: "thetabar1".into(), value: 1.0 }));
    let e = error(
        SCALAR,
        &LoopRequest {
            values: vec![th.clone(), value("th", 1.0, ValueSource::Initial)],
            ..LoopRequest::default()
        },
    );
    assert_eq!(e, LoopError::Values(ValueError::NotAState { name: "th".into() }));
    let e = error(
        SCALAR,
        &LoopRequest { values: vec![value("x1", 1.0, ValueSource::Parameters)], ..LoopRequest::default() },
    );
    assert!(
        matches!(e, LoopError::Values(ValueError::NotAParameter { ref name, .. }) if name == "x1"),
        "{e}"
    );
}

#[test]
fn inputs_references_and_options_out_of_place_are_refused_naming_them() {
    let th = vec![value("th", 0.5, ValueSource::Parameters)];
    let request = |f: &dyn Fn(&mut LoopRequest)| {
        let mut r = LoopRequest { values: th.clone(), ..LoopRequest::default() };
        f(&mut r);
        error(SCALAR, &r)
    };
    let e = request(&|r| r.inputs.push(("v".into(), Expr::one())));
    assert_eq!(e, LoopError::NotAnInput { name: "v".into(), inputs: vec!["u".into()] });
    let e = request(&|r| r.inputs.push(("u".into(), parse("-x1 - q").unwrap())));
    assert_eq!(e, LoopError::InputSymbol { name: "u".into(), symbol: "q".into() });
    let e = request(&|r| r.options.gain = Some(vec![1.0]));
    assert_eq!(e, LoopError::OptionWithoutLaw { option: "gain" });
    let e = request(&|r| r.references.push(("y1".into(), parse("t").unwrap())));
    assert_eq!(e, LoopError::ReferenceWithoutLaw { output: "y1".into() });
    let e = request(&|r| {
        r.law = Some(ControlLaw::AdaptiveTracking);
        r.values.push(value("u", 1.0, ValueSource::Override));
    });
    assert_eq!(e, LoopError::InputWithLaw { name: "u".into() });
    let e = request(&|r| {
        r.law = Some(ControlLaw::AdaptiveTracking);
        r.references.push(("z".into(), parse("t").unwrap()));
    });
    assert_eq!(e, LoopError::NotAnOutput { label: "z".into(), outputs: vec!["y1".into()] });
    let e = request(&|r| {
        r.law = Some(ControlLaw::AdaptiveTracking);
        r.references.push(("y1".into(), parse("sin(w*t)").unwrap()));
    });
    assert_eq!(e, LoopError::ReferenceSymbol { output: "y1".into(), symbol: "w".into() });
    let e = request(&|r| {
        r.law = Some(ControlLaw::AdaptiveBackstepping);
    });
    let LoopError::Design { law, source } = &e else { panic!("{e}") };
    assert_eq!(*law, ControlLaw::AdaptiveBackstepping);
    assert!(source.to_string().contains("step_gains"), "{source}");
}
