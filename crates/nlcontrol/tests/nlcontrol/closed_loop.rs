//! `closed_loop`: the spec of each law, its estimates and what they estimate, and the errors
//! naming what is wrong.

use nalgebra::Complex;
use poincare_cas::Expr;
use poincare_model::InterpretedClosedLoop;
use poincare_model::{Method, OdeSystem, SolverOptions, simulate};
use poincare_nlcontrol::adaptive::AdaptiveOptions;
use poincare_nlcontrol::{ControlLaw, DesignOptions, NlError, System, closed_loop, make_system};

/// `y'' = th x1² + u`, `y = x1`.
fn scalar() -> System {
    let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
    make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x2, th * x1.powi(2) + u])
        .h(&[x1])
        .build()
        .unwrap()
}

fn real(p: &[f64]) -> Vec<Vec<Complex<f64>>> {
    vec![p.iter().map(|&x| Complex::new(x, 0.0)).collect()]
}

fn options() -> DesignOptions {
    let adaptive = AdaptiveOptions {
        poles: real(&[-1.0, -2.0]),
        observer_poles: real(&[-4.0, -5.0]),
        gain: vec![5.0],
        step_gains: vec![1.0, 2.0],
    };
    DesignOptions { adaptive, ..DesignOptions::default() }
}

#[test]
fn every_law_gives_a_loop_whose_output_tracks_the_reference() {
    let sys = scalar();
    let [t, th] = ["t", "th"].map(Expr::symbol);
    let yd = Expr::float(0.2) * t.sin();
    let expect: [(ControlLaw, &[&str], usize); 4] = [
        (ControlLaw::IoLinearize, &[], 0),
        (ControlLaw::AdaptiveTracking, &["thetabar1"], 1),
        (ControlLaw::ApproximateAdaptiveTracking, &["thetabar1", "ehat1_0", "ehat1_1"], 1),
        (ControlLaw::AdaptiveBackstepping, &["vartheta1_1", "vartheta2_1"], 2),
    ];
    for (law, estimates, unknowns) in expect {
        let d = closed_loop(&sys, law, &options(), &[yd], t, &[(th, 0.5)]).unwrap();
        assert_eq!(d.law, law);
        let names: Vec<String> = d.spec.estimates.iter().map(Expr::to_string).collect();
        assert_eq!(names, estimates, "{law}");
        assert_eq!(d.estimated.iter().filter(|e| **e == Some(th)).count(), unknowns, "{law}");
        assert_eq!(d.spec.parameters, vec![(th, 0.5)]);
        let mut cl = InterpretedClosedLoop::new(&d.spec).unwrap();
        let z0 = d.initial_state(&[0.3, 0.0], &[]).unwrap();
        let opts = SolverOptions { rtol: 1e-9, atol: 1e-11, ..SolverOptions::default() };
        let tr = simulate(&mut cl, Method::Dopri5, 0.0, &z0, 20.0, &opts, None).unwrap();
        let (tf, z) = tr.last().unwrap();
        assert!((z[0] - 0.2 * tf.sin()).abs() < 0.02, "{law}: y(20) = {} vs {}", z[0], 0.2 * tf.sin());
        assert_eq!(cl.dim(), 2 + estimates.len());
    }
}

#[test]
fn mistakes_are_named() {
    let sys = scalar();
    let [t, th] = ["t", "th"].map(Expr::symbol);
    let p = [(th, 0.5)];
    let none = DesignOptions::default();
    for (law, option) in [
        (ControlLaw::IoLinearize, "poles"),
        (ControlLaw::AdaptiveTracking, "poles"),
        (ControlLaw::ApproximateAdaptiveTracking, "poles"),
        (ControlLaw::AdaptiveBackstepping, "step_gains"),
    ] {
        let e = closed_loop(&sys, law, &none, &[], t, &p).unwrap_err();
        assert!(matches!(&e, NlError::MissingOption { option: o, .. } if o == option), "{law}: {e}");
    }
    let mut o = options();
    o.adaptive.poles = vec![vec![Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)]];
    let e = closed_loop(&sys, ControlLaw::IoLinearize, &o, &[], t, &p).unwrap_err();
    assert!(matches!(&e, NlError::InvalidOption { value, .. } if value == "-1+2i"), "{e}");
    o.adaptive.poles = real(&[-1.0]);
    let e = closed_loop(&sys, ControlLaw::IoLinearize, &o, &[], t, &p).unwrap_err().to_string();
    assert!(e.contains("poles of output y1") && e.contains("1 entries, expected 2"), "{e}");
    let e = closed_loop(&sys, ControlLaw::AdaptiveTracking, &options(), &[t, t], t, &p).unwrap_err();
    assert!(matches!(e, NlError::Dimension { expected: 1, got: 2, .. }), "{e}");
    let d = closed_loop(&sys, ControlLaw::AdaptiveTracking, &options(), &[], t, &p).unwrap();
    assert!(d.initial_state(&[0.0], &[]).is_err());
    let e = d.initial_state(&[0.0, 0.0], &[(Expr::symbol("ah"), 1.0)]).unwrap_err().to_string();
    assert!(e.contains("ah") && e.contains("thetabar1"), "{e}");
    assert_eq!(d.initial_state(&[0.1, 0.2], &[(Expr::symbol("thetabar1"), 0.4)]).unwrap(), [0.1, 0.2, 0.4]);
}

/// Two outputs of relative degrees 1 and 2: `x1' = u1`, `x2' = x3`, `x3' = u2`.
fn two_outputs() -> System {
    let [x1, x2, x3, u1, u2] = ["x1", "x2", "x3", "u1", "u2"].map(Expr::symbol);
    make_system().states(&[x1, x2, x3]).inputs(&[u1, u2]).full_f(&[u1, x3, u2]).h(&[x1, x2]).build().unwrap()
}

/// The io_linearize reference `v` at `x = (1, 1, 1)` with zero references: `v_1 = −k (x1)`,
/// `v_2 = −k0 x2 − k1 x3`.
fn io_reference(poles: Vec<Vec<Complex<f64>>>) -> Result<Vec<f64>, NlError> {
    let opts =
        DesignOptions { adaptive: AdaptiveOptions { poles, ..Default::default() }, ..Default::default() };
    let d = closed_loop(&two_outputs(), ControlLaw::IoLinearize, &opts, &[], Expr::symbol("t"), &[])?;
    let at: Vec<(Expr, f64)> = ["x1", "x2", "x3"].map(|s| (Expr::symbol(s), 1.0)).to_vec();
    Ok(d.spec.reference.iter().map(|v| v.eval(&at).unwrap()).collect())
}

#[test]
fn io_linearize_takes_pole_groups_per_output() {
    let c = |p: &[f64]| p.iter().map(|&x| Complex::new(x, 0.0)).collect::<Vec<_>>();
    // Groups: output 1 at −5; output 2 at −1, −2 (s² + 3s + 2).
    assert_eq!(io_reference(vec![c(&[-5.0]), c(&[-1.0, -2.0])]).unwrap(), [-5.0, -5.0]);
    // All Σ r = 3 poles in one list, split in order: the same law.
    assert_eq!(io_reference(vec![c(&[-5.0, -1.0, -2.0])]).unwrap(), [-5.0, -5.0]);
    // One list of max r = 2 poles shared: output 1 takes −1, output 2 both.
    assert_eq!(io_reference(vec![c(&[-1.0, -2.0])]).unwrap(), [-1.0, -5.0]);
    // Other counts leave no pole out silently.
    for poles in [vec![c(&[-1.0, -2.0, -3.0, -4.0])], vec![c(&[-1.0, -2.0]), c(&[-3.0])], vec![c(&[-1.0]); 3]]
    {
        let e = io_reference(poles.clone()).unwrap_err();
        assert!(matches!(e, NlError::Dimension { .. }), "{poles:?}: {e}");
    }
}
