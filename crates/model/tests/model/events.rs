//! Stopping at the zero crossing of an expression: event times against closed forms for every
//! method, directions, grid output up to the event, and the errors that name the culprit.

use poincare_cas::{Expr, parse};
use poincare_model::{Crossing, InterpretedModel, Interpreter, ModelError, ModelSystem, StopNames, StopWhen};
use poincare_model::{Method, OdeModel, OutputTimes, SolverOptions, simulate};

const METHODS: [Method; 4] = [Method::Dopri5, Method::Rosenbrock23, Method::Bdf, Method::Sdirk];

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

fn bind(model: &OdeModel) -> ModelSystem<Interpreter> {
    InterpretedModel::new(model, true).unwrap().bind(&[], &model.parameter_values(&[]).unwrap()).unwrap()
}

/// A ball dropped from rest: `h' = v, v' = −g`.
fn ball() -> OdeModel {
    let (t, h, v) = (sym("t"), sym("h"), sym("v"));
    OdeModel::builder(t).state(h, v).state(v, Expr::float(-9.81)).build().unwrap()
}

/// The small-angle pendulum `θ'' = −ω² θ` with ω = 3.
fn oscillator() -> OdeModel {
    let (t, th, w) = (sym("t"), sym("theta"), sym("omega"));
    OdeModel::builder(t).state(th, w).state(w, Expr::float(-9.0) * th).build().unwrap()
}

fn opts(stop: StopWhen) -> SolverOptions {
    SolverOptions { rtol: 1e-10, atol: 1e-12, stop_when: Some(stop), ..SolverOptions::default() }
}

#[test]
fn the_ball_hits_the_ground_at_the_closed_form_time_with_every_method() {
    let model = ball();
    let exact = (2.0 * 10.0 / 9.81f64).sqrt();
    for method in METHODS {
        let o = opts(StopWhen::new(sym("h"), Crossing::Falling));
        let tr = simulate(&mut bind(&model), method, 0.0, &[10.0, 0.0], 5.0, &o, None).unwrap();
        let ev = tr.event.as_ref().unwrap_or_else(|| panic!("{method:?}: no event"));
        // The motion is quadratic in t: every method's dense output is exact up to rounding
        // and the tolerance of the location.
        assert!((ev.time - exact).abs() < 1e-9, "{method:?}: {} vs {exact}", ev.time);
        assert!(ev.state[0].abs() < 1e-8, "{method:?}: h = {}", ev.state[0]);
        assert!((ev.state[1] + 9.81 * exact).abs() < 1e-7, "{method:?}: v = {}", ev.state[1]);
        assert_eq!(tr.last().unwrap().0, ev.time, "{method:?}: the run ends at the event");
    }
}

#[test]
fn the_oscillator_crosses_zero_at_a_quarter_period() {
    let model = oscillator();
    let exact = std::f64::consts::PI / 6.0;
    for method in METHODS {
        let o = opts(StopWhen::new(sym("theta"), Crossing::Either));
        let tr = simulate(&mut bind(&model), method, 0.0, &[0.1, 0.0], 10.0, &o, None).unwrap();
        let ev = tr.event.unwrap();
        // Bounded by the dense output's accuracy at rtol = 1e-10 (order 2 for Rosenbrock).
        let tol = if method == Method::Rosenbrock23 { 1e-6 } else { 1e-7 };
        assert!((ev.time - exact).abs() < tol, "{method:?}: {} vs {exact}", ev.time);
    }
}

#[test]
fn a_direction_that_never_happens_runs_to_the_end_and_rising_waits_for_the_way_back() {
    let model = oscillator();
    for method in METHODS {
        // θ = 0.1 cos 3t: θ − 0.2 never crosses.
        let o = opts(StopWhen::new(parse("theta - 0.2").unwrap(), Crossing::Either));
        let tr = simulate(&mut bind(&model), method, 0.0, &[0.1, 0.0], 3.0, &o, None).unwrap();
        assert!(tr.event.is_none(), "{method:?}");
        assert_eq!(tr.last().unwrap().0, 3.0);
        // θ rises through zero at 3π/6 (the first crossing, at π/6, falls).
        let o = opts(StopWhen::new(sym("theta"), Crossing::Rising));
        let tr = simulate(&mut bind(&model), method, 0.0, &[0.1, 0.0], 3.0, &o, None).unwrap();
        let t = tr.event.unwrap().time;
        assert!((t - std::f64::consts::PI / 2.0).abs() < 1e-6, "{method:?}: {t}");
    }
}

#[test]
fn time_can_appear_in_the_condition_and_a_grid_is_recorded_up_to_the_event() {
    let model = oscillator();
    for method in METHODS {
        let o = SolverOptions {
            output: OutputTimes::linspace(0.0, 2.0, 20),
            ..opts(StopWhen::new(parse("t - 0.95").unwrap(), Crossing::Rising))
        };
        let tr = simulate(&mut bind(&model), method, 0.0, &[0.1, 0.0], 2.0, &o, None).unwrap();
        let times = tr.times();
        // Grid points 0, 0.1, …, 0.9, then the event.
        assert_eq!(times.len(), 11, "{method:?}: {times:?}");
        assert!((times[10] - 0.95).abs() < 1e-11, "{method:?}: {}", times[10]);
        assert!((times[9] - 0.9).abs() < 1e-15);
        let expected = 0.1 * (3.0 * 0.95f64).cos();
        assert!((tr.state(10).unwrap()[0] - expected).abs() < 1e-7, "{method:?}");
    }
}

#[test]
fn an_unknown_symbol_in_the_condition_is_named() {
    let model = ball();
    for method in METHODS {
        let o = opts(StopWhen::new(parse("h - height").unwrap(), Crossing::Falling));
        let err = simulate(&mut bind(&model), method, 0.0, &[10.0, 0.0], 5.0, &o, None).unwrap_err();
        match &err {
            ModelError::UnknownSymbol { name, context } => {
                assert_eq!(name, "height");
                assert!(context.contains("h - height"), "{context}");
            }
            other => panic!("{method:?}: {other}"),
        }
        assert!(err.to_string().contains("`height`"));
    }
    let bad = SolverOptions {
        stop_when: Some(StopWhen { tol: 0.0, ..StopWhen::new(sym("h"), Crossing::Either) }),
        ..SolverOptions::default()
    };
    let err = simulate(&mut bind(&model), Method::Dopri5, 0.0, &[10.0, 0.0], 5.0, &bad, None).unwrap_err();
    assert!(matches!(err, ModelError::InvalidOption { name: "stop_when tolerance", .. }), "{err}");
}

/// A ball falling under the parameter `g`: `h' = v, v' = −g`.
fn ball_with_parameters() -> OdeModel {
    let [t, h, v, g] = ["t", "h", "v", "g"].map(sym);
    OdeModel::builder(t).state(h, v).state(v, -g).parameter(g, None).build().unwrap()
}

#[test]
fn a_condition_naming_parameters_and_outputs_stops_at_the_closed_form_time() {
    let model = ball_with_parameters();
    let [h, v, g, k, floor, y] = ["h", "v", "g", "k", "floor", "y"].map(sym);
    let parameters = [(g, 4.0), (k, 2.0), (floor, 3.0)];
    let outputs = [(y, k * h)];
    let names = StopNames { states: &[h, v], parameters: &parameters, outputs: &outputs };
    // y = 2 h falls to 2·floor = 6 when h = 3: from 11 m under g = 4, t = sqrt(2 · 8 / 4) = 2.
    let stop = StopWhen { tol: 1e-13, ..StopWhen::new(parse("y - 2*floor").unwrap(), Crossing::Falling) };
    let resolved = stop.resolve(&names).unwrap();
    assert_eq!((resolved.direction, resolved.tol, resolved.time), (Crossing::Falling, 1e-13, sym("t")));
    assert!(resolved.expr.free_symbols().iter().all(|s| *s == h), "{}", resolved.expr);
    for method in METHODS {
        let mut sys = InterpretedModel::new(&model, true).unwrap().bind(&[], &[4.0]).unwrap();
        let tr = simulate(&mut sys, method, 0.0, &[11.0, 0.0], 5.0, &opts(resolved.clone()), None).unwrap();
        let ev = tr.event.unwrap_or_else(|| panic!("{method:?}: no event"));
        assert!((ev.time - 2.0).abs() < 1e-9, "{method:?}: {}", ev.time);
        assert!((ev.state[0] - 3.0).abs() < 1e-8, "{method:?}: h = {}", ev.state[0]);
    }
}

#[test]
fn resolving_names_the_unknown_symbol_and_lists_what_is_allowed() {
    let [h, v, g, y, tau] = ["h", "v", "g", "y", "tau"].map(sym);
    let stop = |text: &str| StopWhen::new(parse(text).unwrap(), Crossing::Either);
    let parameters = [(g, 9.81)];
    let outputs = [(y, Expr::float(2.0) * h)];
    let names = StopNames { states: &[h, v], parameters: &parameters, outputs: &outputs };
    let err = stop("height - y").resolve(&names).unwrap_err();
    assert_eq!((err.symbol, err.condition), (sym("height"), parse("height - y").unwrap()));
    assert_eq!(
        (err.time, &err.states[..], &err.parameters[..], &err.outputs[..]),
        (sym("t"), &[h, v][..], &[g][..], &[y][..])
    );
    assert_eq!(
        err.to_string(),
        "unknown symbol `height` in the stop condition `height - y` \
         (allowed: the time t and the states h, v, the parameters g, or the outputs y)"
    );
    assert_eq!(
        err.allowed("recorded outputs"),
        "the time t and the states h, v, the parameters g, or the recorded outputs y"
    );
    // Only the parts that have names are listed.
    let bare = StopNames { states: &[h, v], ..StopNames::default() };
    assert_eq!(
        stop("h - g").resolve(&bare).unwrap_err().allowed("outputs"),
        "the time t and the states h, v"
    );
    let no_outputs = StopNames { outputs: &[], ..names };
    assert_eq!(
        stop("q").resolve(&no_outputs).unwrap_err().allowed("outputs"),
        "the time t and the states h, v, or the parameters g"
    );
    // An output whose expression holds a stranger is named by that stranger.
    let odd = [(y, h * sym("w"))];
    let err = stop("y").resolve(&StopNames { outputs: &odd, ..names }).unwrap_err();
    assert_eq!(err.symbol, sym("w"));
    // The time symbol is the condition's own: `t` is unknown where the time is `tau`.
    let renamed = StopWhen { time: tau, ..stop("tau - 1") };
    assert!(renamed.resolve(&names).is_ok());
    assert_eq!(StopWhen { time: tau, ..stop("t - 1") }.resolve(&names).unwrap_err().symbol, sym("t"));
    // As a model error, for callers that collect those.
    let err: ModelError = stop("h - height").resolve(&names).unwrap_err().into();
    assert!(matches!(&err, ModelError::UnknownSymbol { name, .. } if name == "height"), "{err}");
}

/// `x' = −1` from `x(0) = 2`: x = 2 − t, zero at t = 2, negative after.
fn falling_line() -> OdeModel {
    let (t, x) = (sym("t"), sym("x"));
    OdeModel::builder(t).state(x, Expr::int(-1)).build().unwrap()
}

#[test]
fn a_condition_that_is_nan_at_a_step_end_is_still_located_before_it() {
    // DOPRI5 takes one long step from well before t = 1 to past t = 2, where log(x) and
    // sqrt(x) are NaN: the crossing at x = 1 (t = 1) must be found on the finite part.
    for text in ["log(x)", "sqrt(x) - 1"] {
        for method in METHODS {
            let stop = StopWhen::new(parse(text).unwrap(), Crossing::Either);
            let o = SolverOptions { stop_when: Some(stop), ..SolverOptions::default() };
            let tr = simulate(&mut bind(&falling_line()), method, 0.0, &[2.0], 3.0, &o, None).unwrap();
            let e = tr.event.as_ref().unwrap_or_else(|| panic!("{text}, {method:?}: no event"));
            assert!((e.time - 1.0).abs() < 1e-8, "{text}, {method:?}: event at {}", e.time);
        }
    }
}

#[test]
fn a_condition_that_stops_being_finite_without_crossing_or_is_not_finite_at_the_start_is_an_error() {
    let o = |text: &str| SolverOptions {
        stop_when: Some(StopWhen::new(parse(text).unwrap(), Crossing::Either)),
        ..SolverOptions::default()
    };
    // sqrt(x) + 1 never crosses zero and is NaN from t = 2 on.
    let err = simulate(&mut bind(&falling_line()), Method::Dopri5, 0.0, &[2.0], 3.0, &o("sqrt(x) + 1"), None)
        .unwrap_err();
    let ModelError::RhsFailed { source, partial, .. } = &err else { panic!("{err}") };
    let ModelError::StopNotFinite { condition, time, .. } = source.as_ref() else { panic!("{source}") };
    assert_eq!(condition, "sqrt(x) + 1");
    assert!((time - 2.0).abs() < 1e-6, "not finite from {time}");
    assert!(!partial.is_empty());
    // log(x − 5) is NaN at the start.
    let err = simulate(&mut bind(&falling_line()), Method::Dopri5, 0.0, &[2.0], 3.0, &o("log(x - 5)"), None)
        .unwrap_err();
    assert!(matches!(&err, ModelError::StopNotFinite { time, .. } if *time == 0.0), "{err}");
}
