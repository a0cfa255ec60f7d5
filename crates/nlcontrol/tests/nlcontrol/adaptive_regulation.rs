//! Approximate adaptive regulation on the ball and beam of Hauser, Sastry and Kokotović with an
//! unknown added beam inertia `θ` entering as `1/(1 + θ)` (so not polynomially: the tracking
//! design refuses it). The closed loop, simulated by a fixed-step RK4 against a plant written
//! out here, drives the ball to rest at the centre.

use crate::adaptive_support;

use adaptive_support::{Eval, rk4};
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    AdaptiveOptions, ApproximateOptions, approximate_adaptive_regulation, approximate_adaptive_tracking,
    real_poles,
};
use poincare_nlcontrol::{Analysis, DesignOptions, Generic, NlError, System, design_by_name, make_system};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const B: f64 = 0.7143;
const G: f64 = 9.81;
const DAMPING: f64 = 1.0;
const INERTIA: f64 = 0.5;

/// `r' = ṙ`, `ṙ' = B (r φ̇² − G sin φ)`, `φ' = φ̇`, `φ̇' = (u − b φ̇)/(1 + θ)`, `y = r`.
fn ball_and_beam() -> (System, Vec<Expr>, Expr) {
    let x = Expr::symbols("x", 4);
    let (u, th) = (Expr::symbol("u"), Expr::symbol("th"));
    let f = [
        x[1],
        Expr::float(B) * (x[0] * x[3].powi(2) - Expr::float(G) * x[2].sin()),
        x[3],
        (u - Expr::float(DAMPING) * x[3]) / (1 + th),
    ];
    let sys = make_system().states(&x).inputs(&[u]).parameters(&[th]).full_f(&f).h(&[x[0]]).build().unwrap();
    (sys, x, th)
}

/// The plant with the true inertia, written out independently of the CAS.
fn plant(x: &[f64], u: f64, dx: &mut [f64]) {
    dx[0] = x[1];
    dx[1] = B * (x[0] * x[3] * x[3] - G * x[2].sin());
    dx[2] = x[3];
    dx[3] = (u - DAMPING * x[3]) / (1.0 + INERTIA);
}

fn design() -> poincare_nlcontrol::adaptive::ApproximateAdaptiveRegulation {
    let (sys, _, _) = ball_and_beam();
    approximate_adaptive_regulation(
        &sys,
        &real_poles(&[vec![-2.0; 4]]),
        &real_poles(&[vec![-6.0; 4]]),
        2.0.into(),
        &[],
    )
    .unwrap()
}

#[test]
fn tracking_refuses_the_nonpolynomial_parameter_and_regulation_accepts_it() {
    let (sys, _, _) = ball_and_beam();
    let e = approximate_adaptive_tracking(
        &sys,
        &real_poles(&[vec![-2.0; 4]]),
        &real_poles(&[vec![-6.0; 4]]),
        2.0.into(),
        ApproximateOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("polynomially"), "{e}");
    let d = design();
    assert_eq!(d.r, vec![4]);
    assert_eq!(d.neglected.len(), 1);
    assert_eq!(d.neglected[0].derivative, 3);
    assert_eq!(d.estimates.len(), 1);
    assert!(d.law.is_some());
}

#[test]
fn the_regressor_is_the_parameter_sensitivity_of_the_highest_derivative() {
    // Φ against central differences of c(x, θ̂) + D(x, θ̂) u in θ̂.
    let d = design();
    let (sys, x, _) = ball_and_beam();
    let u = sys.u()[0];
    let th = d.estimates[0];
    let y_r = d.c[0] + d.D[(0, 0)] * u;
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..5 {
        let mut pt: Vec<(Expr, f64)> = x.iter().map(|&s| (s, rng.random_range(-0.5..0.5))).collect();
        pt.push((u, rng.random_range(-1.0..1.0)));
        let t0 = rng.random_range(0.0..1.0);
        let at = |t: f64| {
            let mut p = pt.clone();
            p.push((th, t));
            y_r.eval(&p).unwrap()
        };
        let h = 1e-5;
        let fd = (at(t0 + h) - at(t0 - h)) / (2.0 * h);
        let mut p = pt.clone();
        p.push((th, t0));
        let phi = d.regressor[(0, 0)].eval(&p).unwrap();
        assert!((phi - fd).abs() < 1e-6 * (1.0 + fd.abs()), "{phi} vs {fd}");
    }
}

#[test]
fn regulates_the_ball_to_the_centre_with_an_unknown_inertia() {
    let d = design();
    let (sys, x, _) = ball_and_beam();
    let law = d.closed_loop_law();
    assert_eq!(law.estimates.len(), 1 + 4);
    let u = sys.u()[0];
    let mut layout = x.clone();
    layout.extend_from_slice(&law.estimates);
    layout.push(u);
    let mut pieces = vec![law.decoupling[(0, 0)], law.drift[0], law.reference[0]];
    pieces.extend_from_slice(&law.update);
    let mut f = Eval::new(&pieces, &layout);
    let n = 4 + law.estimates.len();
    let mut z0 = vec![0.0; n];
    z0[0] = 0.25; // the ball 25 cm off centre, at rest; estimate θ̂ = 0 (true 0.5)
    let (mut late, mut biggest_estimate) = (0.0f64, 0.0f64);
    let biggest_u = std::cell::Cell::new(0.0f64);
    let zf = rk4(
        |_, z, dz| {
            let mut a = z.to_vec();
            a.push(0.0);
            let p = f.at(&a).to_vec();
            let uu = (p[2] - p[1]) / p[0];
            *a.last_mut().unwrap() = uu;
            biggest_u.set(biggest_u.get().max(uu.abs()));
            let upd = f.at(&a)[3..].to_vec();
            plant(&z[..4], uu, &mut dz[..4]);
            dz[4..].copy_from_slice(&upd);
        },
        0.0,
        &z0,
        40.0,
        1e-3,
        |t, z| {
            biggest_estimate = biggest_estimate.max(z[4].abs());
            if t > 30.0 {
                late = late.max(z[..4].iter().fold(0.0f64, |m, v| m.max(v.abs())));
            }
        },
    );
    assert!(zf.iter().all(|v| v.is_finite()));
    // Measured: below 1e-11 after 30 s.
    assert!(late < 1e-6, "state after 30 s up to {late} (start 0.25)");
    assert!(biggest_estimate < 10.0, "the estimate grew to {biggest_estimate}");
    let biggest_u = biggest_u.get();
    assert!(biggest_u.is_finite() && biggest_u < 100.0, "input up to {biggest_u}");
}

#[test]
fn the_registered_design_equals_the_function() {
    let (sys, _, _) = ball_and_beam();
    let direct = design();
    let adaptive = AdaptiveOptions {
        poles: real_poles(&[vec![-2.0; 4]]),
        observer_poles: real_poles(&[vec![-6.0; 4]]),
        gain: vec![2.0],
        ..AdaptiveOptions::default()
    };
    let opts = DesignOptions { adaptive, ..DesignOptions::default() };
    let got = design_by_name("approximate_adaptive_regulation")
        .unwrap()
        .run(&sys, &opts, &Generic::default())
        .unwrap();
    assert_eq!(got, Analysis::ApproximateAdaptiveRegulation(Box::new(direct)));
    let json = got.to_json().unwrap();
    assert!(json.contains("\"kind\": \"approximate_adaptive_regulation\""), "{json}");
    let Analysis::ApproximateAdaptiveRegulation(back) = Analysis::from_json(&json).unwrap() else {
        panic!("kind")
    };
    let Analysis::ApproximateAdaptiveRegulation(d) = &got else { panic!("kind") };
    assert_eq!((&back.update, &back.law, &back.regressor), (&d.update, &d.law, &d.regressor));
    // Missing options are named.
    let e = design_by_name("approximate_adaptive_regulation")
        .unwrap()
        .run(&sys, &DesignOptions::default(), &Generic::default())
        .unwrap_err();
    assert!(
        matches!(&e, NlError::MissingOption { method, option, .. }
        if method == "approximate_adaptive_regulation" && option == "poles"),
        "{e}"
    );
}

#[test]
fn the_closed_loop_law_simulated_by_the_jit_regulates_as_the_rk4_run() {
    use poincare_model::InterpretedClosedLoop;
    use poincare_model::{Method, SolverOptions, simulate};
    use poincare_nlcontrol::{ControlLaw, closed_loop};
    let (sys, _, th) = ball_and_beam();
    let adaptive = AdaptiveOptions {
        poles: real_poles(&[vec![-2.0; 4]]),
        observer_poles: real_poles(&[vec![-6.0; 4]]),
        gain: vec![2.0],
        ..Default::default()
    };
    let opts = DesignOptions { adaptive, ..Default::default() };
    let t = Expr::symbol("t");
    let d = closed_loop(&sys, ControlLaw::ApproximateAdaptiveRegulation, &opts, &[], t, &[(th, INERTIA)])
        .unwrap();
    assert_eq!(d.estimated.len(), 5);
    assert_eq!(d.estimated[0], Some(th));
    let mut cl = InterpretedClosedLoop::new(&d.spec).unwrap();
    let z0 = d.initial_state(&[0.25, 0.0, 0.0, 0.0], &[]).unwrap();
    let so = SolverOptions { rtol: 1e-9, atol: 1e-12, ..Default::default() };
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &z0, 40.0, &so, None).unwrap();
    let (_, zf) = tr.last().unwrap();
    // The plant in the spec is the system with θ = 0.5: the ball settles at the centre.
    assert!(zf[..4].iter().all(|v| v.abs() < 1e-6), "{zf:?}");
    // A reference is refused: regulation drives the outputs to zero.
    let e =
        closed_loop(&sys, ControlLaw::ApproximateAdaptiveRegulation, &opts, &[t.sin()], t, &[(th, INERTIA)]);
    assert!(matches!(e, Err(NlError::NotApplicable { .. })), "{e:?}");
}
