//! The adaptive designs as `Design` plugins: found by name, parameters from `DesignOptions::adaptive`,
//! results equal to the plain functions', stored on the system, readable back from JSON, and
//! typed errors for what is missing.

use nalgebra::Complex;
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    AdaptiveOptions, ApproximateOptions, TrackingOptions, adaptive_backstepping, adaptive_tracking,
    approximate_adaptive_tracking, real_poles,
};
use poincare_nlcontrol::{
    Analysis, DesignOptions, Generic, NlError, System, apply_design, design_by_name, design_names,
    make_system,
};

/// Two outputs with relative degrees (2, 1): `y1'' = a x1² + u1 + x3 u2`, `y2' = b x2 + u2`.
fn two_outputs() -> (System, [Expr; 5]) {
    let [x1, x2, x3, u1, u2] = ["x1", "x2", "x3", "u1", "u2"].map(Expr::symbol);
    let [a, b] = ["a", "b"].map(Expr::symbol);
    let sys = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u1, u2])
        .parameters(&[a, b])
        .full_f(&[x2, a * x1.powi(2) + u1 + x3 * u2, b * x2 + u2])
        .h(&[x1, x3])
        .build()
        .unwrap();
    (sys, [x1, x2, x3, a, b])
}

/// Design options carrying only the adaptive parameters.
fn with(adaptive: AdaptiveOptions) -> DesignOptions {
    DesignOptions { adaptive, ..DesignOptions::default() }
}

fn poles(p: &[&[f64]]) -> Vec<Vec<Complex<f64>>> {
    real_poles(&p.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
}

#[test]
fn the_three_designs_are_registered_with_descriptions() {
    let names = design_names();
    for m in ["adaptive_tracking", "approximate_adaptive_tracking", "adaptive_backstepping"] {
        assert!(names.contains(&m), "{m} missing from {names:?}");
        let d = design_by_name(m).unwrap();
        assert_eq!(d.name(), m);
        assert!(!d.description().is_empty());
    }
}

#[test]
fn plugin_equals_the_function_and_splits_a_flat_pole_list() {
    let (sys, _) = two_outputs();
    let grouped = poles(&[&[-1.0, -2.0], &[-3.0]]);
    let direct = adaptive_tracking(&sys, &grouped, vec![2.0, 3.0].into(), TrackingOptions::default())
        .unwrap()
        .into_results();
    let adaptive = AdaptiveOptions {
        poles: poles(&[&[-1.0, -2.0, -3.0]]),
        gain: vec![2.0, 3.0],
        ..AdaptiveOptions::default()
    };
    let mut stored = sys.clone();
    let result = apply_design(&mut stored, "adaptive_tracking", &with(adaptive)).unwrap();
    let Analysis::AdaptiveTracking(at) = &result else { panic!("{result:?}") };
    assert_eq!(**at, direct);
    assert_eq!(at.gains, vec![vec![2.0, 3.0], vec![3.0]]);
    assert_eq!(stored.get_results("adaptive_tracking").unwrap(), &result);
    // Read back from what `poincare control design` prints.
    let (method, back) =
        Analysis::from_design_json(&result.to_design_json("adaptive_tracking").unwrap()).unwrap();
    assert_eq!(method, "adaptive_tracking");
    assert_eq!(back, result);
    // The same options read from JSON, the adaptive ones nested under `adaptive`.
    let opts: DesignOptions =
        serde_json::from_str(r#"{"adaptive": {"poles": [-1, -2, -3], "gain": [2, 3]}}"#).unwrap();
    assert_eq!((opts.order, opts.point.len()), (None, 0));
    let from_json = design_by_name("adaptive_tracking").unwrap().run(&sys, &opts, &Generic::default());
    assert_eq!(from_json.unwrap(), result);
}

#[test]
fn approximate_and_backstepping_plugins_equal_their_functions() {
    let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
    let sys = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x2 + (x1 - 1) * x2 * u, th * x1 + u])
        .h(&[x1])
        .build()
        .unwrap();
    let (p, o) = (poles(&[&[-1.0, -2.0]]), poles(&[&[-4.0, -5.0]]));
    // At x1 = 1 the coefficient (x1 − 1) x2 of u in y' vanishes and is neglected.
    let point = vec![(x1, 1.0)];
    let opts = ApproximateOptions { point: point.clone(), ..ApproximateOptions::default() };
    let direct = approximate_adaptive_tracking(&sys, &p, &o, 1.5.into(), opts).unwrap();
    assert_eq!(direct.neglected.len(), 1);
    let adaptive =
        AdaptiveOptions { poles: p, observer_poles: o, gain: vec![1.5], ..AdaptiveOptions::default() };
    let design_opts = DesignOptions { point: vec![(x1, Expr::one())], adaptive, ..DesignOptions::default() };
    let d = design_by_name("approximate_adaptive_tracking").unwrap();
    let got = d.run(&sys, &design_opts, &Generic::default()).unwrap();
    assert_eq!(got, Analysis::ApproximateAdaptiveTracking(Box::new(direct)));
    // A symbolic operating point cannot be compared numerically.
    let symbolic = DesignOptions { point: vec![(x1, Expr::symbol("k"))], ..design_opts };
    let err = d.run(&sys, &symbolic, &Generic::default()).unwrap_err();
    let NlError::NonNumericPoint { method, symbol, value, source } = &err else { panic!("{err:?}") };
    assert_eq!((method.as_str(), *symbol, *value), ("approximate_adaptive_tracking", x1, Expr::symbol("k")));
    let chained = std::error::Error::source(&err).and_then(|s| s.downcast_ref::<poincare_cas::CasError>());
    assert_eq!(chained, Some(source));
    assert_eq!(
        err.to_string(),
        format!(
            "option `point.x1`: cannot read `k`: approximate_adaptive_tracking needs a numeric operating point ({source})"
        )
    );

    let sf = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x2 + th * x1.powi(2), u])
        .h(&[x1])
        .build()
        .unwrap();
    let direct = adaptive_backstepping(&sf, &[1.0, 2.0], 3.0.into()).unwrap();
    let adaptive =
        AdaptiveOptions { step_gains: vec![1.0, 2.0], gain: vec![3.0], ..AdaptiveOptions::default() };
    let got = design_by_name("adaptive_backstepping")
        .unwrap()
        .run(&sf, &with(adaptive), &Generic::default())
        .unwrap();
    assert_eq!(got, Analysis::AdaptiveBackstepping(Box::new(direct)));
}

#[test]
fn missing_parameters_are_named() {
    let (mut sys, _) = two_outputs();
    let missing = |r: Result<Analysis, NlError>| match r {
        Err(NlError::MissingOption { option, method, .. }) => (method, option),
        other => panic!("expected a missing option, got {other:?}"),
    };
    // Without adaptive parameters at all (the plain `Design::run`).
    let (m, o) = missing(apply_design(&mut sys, "adaptive_tracking", &DesignOptions::default()));
    assert_eq!((m.as_str(), o.as_str()), ("adaptive_tracking", "poles"));
    let only_poles =
        AdaptiveOptions { poles: poles(&[&[-1.0, -2.0], &[-3.0]]), ..AdaptiveOptions::default() };
    let (_, o) = missing(apply_design(&mut sys, "adaptive_tracking", &with(only_poles.clone())));
    assert_eq!(o, "gain");
    let no_observer = AdaptiveOptions { gain: vec![1.0], ..only_poles.clone() };
    let (m, o) = missing(apply_design(&mut sys, "approximate_adaptive_tracking", &with(no_observer.clone())));
    assert_eq!((m.as_str(), o.as_str()), ("approximate_adaptive_tracking", "observer_poles"));
    let (_, o) = missing(apply_design(&mut sys, "adaptive_backstepping", &with(no_observer.clone())));
    assert_eq!(o, "step_gains");
    assert!(sys.analyses().is_empty(), "a failed design stored {:?}", sys.analyses());
    // A positive pole is refused by the design, naming it.
    let unstable = AdaptiveOptions { poles: poles(&[&[-1.0, 2.0], &[-3.0]]), ..no_observer };
    let err = apply_design(&mut sys, "adaptive_tracking", &with(unstable)).unwrap_err();
    assert!(err.to_string().contains("pole 2") && err.to_string().contains("non-negative"), "{err}");
}
