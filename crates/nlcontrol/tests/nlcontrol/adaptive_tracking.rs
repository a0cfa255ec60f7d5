//! Adaptive tracking checked against a closed-form solution, an independent Lyapunov check, and
//! its error reports.

use crate::adaptive_support;

use adaptive_support::{Eval, rk4};
use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector};
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    ReturnObject, STORED_AS, TrackingOptions, TrackingOutput, adaptive_tracking, real_poles,
};
use poincare_nlcontrol::{Analysis, NlError, System, make_system};

const THETA: f64 = 1.5;
const GAMMA: f64 = 100.0;

/// `x1' = x2`, `x2' = x1² + θ + (2 + sin x1) u`, `y = x1`: the regressor is 1, so the closed
/// loop's error dynamics `(e, e', θ̃)` are linear and solvable in closed form.
fn plant() -> (System, [Expr; 4]) {
    let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
    let sys = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x2, x1.powi(2) + th + (2 + x1.sin()) * u])
        .h(&[x1])
        .build()
        .unwrap();
    (sys, [x1, x2, u, th])
}

#[test]
fn tracks_a_sine_as_the_closed_form_predicts() {
    let (sys, [x1, x2, u, th]) = plant();
    let poles = [-2.0, -3.0];
    let at =
        adaptive_tracking(&sys, &real_poles(&[poles.to_vec()]), GAMMA.into(), TrackingOptions::default())
            .unwrap()
            .into_results();
    assert_eq!(at.r, vec![2]);
    assert_eq!(at.theta, vec![th]);
    assert_eq!(at.gains, vec![vec![6.0, 5.0]]);
    let t = Expr::symbol("t");
    let law = at.with_reference(&[t.sin()], t).unwrap();
    let th_hat = law.estimates[0];
    // The plant with the true θ; the law in the estimate.
    let layout = [t, x1, x2, th_hat, u];
    let mut plant_rhs = Eval::new(
        &sys.rhs().iter().map(|e| e.subs(&[(th, Expr::float(THETA))])).collect::<Vec<_>>(),
        &layout,
    );
    let mut pieces =
        Eval::new(&[law.decoupling[(0, 0)], law.drift[0], law.reference[0], law.update[0]], &layout);
    let closed = |tt: f64, z: &[f64], dz: &mut [f64]| {
        let p = pieces.at(&[tt, z[0], z[1], z[2], 0.0]).to_vec();
        let uu = (p[2] - p[1]) / p[0];
        let upd = pieces.at(&[tt, z[0], z[1], z[2], uu])[3];
        let f = plant_rhs.at(&[tt, z[0], z[1], z[2], uu]);
        dz[0] = f[0];
        dz[1] = f[1];
        dz[2] = upd;
    };
    // e'' + 5 e' + 6 e = θ̃, θ̃' = −Γ (P₂₁ e + P₂₂ e'), with P solving AᵀP + PA = −I (closed form).
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -6.0, -5.0]);
    let (p21, p22) = (1.0 / 12.0, 7.0 / 60.0);
    let p = DMatrix::from_row_slice(2, 2, &[67.0 / 60.0, p21, p21, p22]);
    let res = a.transpose() * &p + &p * &a + DMatrix::identity(2, 2);
    assert!(res.abs().max() < 1e-12, "closed-form P is wrong: {res}");
    assert_relative_eq!(at.lyapunov[0][1][0], p21, max_relative = 1e-12);
    assert_relative_eq!(at.lyapunov[0][1][1], p22, max_relative = 1e-12);
    let m = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -6.0, -5.0, 1.0, -GAMMA * p21, -GAMMA * p22, 0.0]);
    let z0 = [0.4, -0.3, 0.0];
    let e0 = DVector::from_row_slice(&[z0[0] - 0.0, z0[1] - 1.0, THETA - z0[2]]);
    let mut worst = 0.0f64;
    rk4(closed, 0.0, &z0, 10.0, 1e-3, |tt, z| {
        if (tt * 1000.0).round() as i64 % 500 == 0 {
            let exact = (&m * tt).exp() * &e0;
            worst = worst.max((z[0] - tt.sin() - exact[0]).abs()).max((THETA - z[2] - exact[2]).abs());
        }
    });
    assert!(worst < 1e-8, "closed loop departs from the closed form by {worst}");
    // And it tracks: the closed form decays.
    let late = (&m * 10.0).exp() * &e0;
    assert!(late.norm() < 0.01 * e0.norm(), "{late}");
}

#[test]
fn update_law_is_gamma_regressor_times_the_lyapunov_row() {
    // y'' = θ1 x1 + θ2 x2² + u: W = (x1, x2²), update Γ_k W_k (P21 e + P22 e').
    let [x1, x2, u, a, b] = ["x1", "x2", "u", "a", "b"].map(Expr::symbol);
    let sys = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[a, b])
        .full_f(&[x2, a * x1 + b * x2.powi(2) + u])
        .h(&[x1])
        .build()
        .unwrap();
    let at = adaptive_tracking(
        &sys,
        &real_poles(&[vec![-2.0, -3.0]]),
        vec![2.0, 7.0].into(),
        TrackingOptions::default(),
    )
    .unwrap()
    .into_results();
    assert_eq!(at.theta, vec![a, b]);
    let yd = &at.y_desired[0];
    let pt = [
        (x1, 0.3),
        (x2, -0.7),
        (yd[0], 0.1),
        (yd[1], 0.25),
        (yd[2], -0.4),
        (at.estimates[0], 1.2),
        (at.estimates[1], -2.0),
        (u, 0.9),
    ];
    let (e, de) = (0.3 - 0.1, -0.7 - 0.25);
    let s = 1.0 / 12.0 * e + 7.0 / 60.0 * de;
    assert_relative_eq!(at.update[0].eval(&pt).unwrap(), 2.0 * 0.3 * s, max_relative = 1e-12);
    assert_relative_eq!(at.update[1].eval(&pt).unwrap(), 7.0 * 0.49 * s, max_relative = 1e-12);
    // v = y_d'' − 5 e' − 6 e; the symbolic law (1 × 1 D) is u = v − c(x, θ̂).
    let v = -0.4 - 5.0 * de - 6.0 * e;
    assert_relative_eq!(at.v[0].eval(&pt).unwrap(), v, max_relative = 1e-12);
    let c = 1.2 * 0.3 - 2.0 * 0.49;
    assert_relative_eq!(at.law.as_ref().unwrap()[0].eval(&pt).unwrap(), v - c, max_relative = 1e-12);
}

#[test]
fn parameters_in_lower_derivatives_and_products_become_unknowns() {
    // y' = x2 + p x1 (p enters a lower derivative), y'' = … + p² x1 + …: θ = (p, p²).
    let [x1, x2, u, p] = ["x1", "x2", "u", "p"].map(Expr::symbol);
    let sys = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[p])
        .full_f(&[x2 + p * x1, x1.sin() + u])
        .h(&[x1])
        .build()
        .unwrap();
    let at =
        adaptive_tracking(&sys, &real_poles(&[vec![-1.0, -1.0]]), 1.0.into(), TrackingOptions::default())
            .unwrap()
            .into_results();
    assert_eq!(at.theta, vec![p, p.powi(2)]);
    // c(x, θ) with θ̂ = (p, p²) must equal L_f² h computed by hand: p x2 + p² x1 + sin x1.
    let pt = [(x1, 0.7), (x2, -1.1), (at.estimates[0], 0.6), (at.estimates[1], 0.36)];
    let want = 0.6 * -1.1 + 0.36 * 0.7 + 0.7f64.sin();
    assert_relative_eq!(at.c[0].eval(&pt).unwrap(), want, max_relative = 1e-12);
    // BuildSubRules: y' in terms of x and θ̂.
    assert_relative_eq!(at.y_derivatives[0][1].eval(&pt).unwrap(), -1.1 + 0.6 * 0.7, max_relative = 1e-12);
}

#[test]
fn reports_what_does_not_apply() {
    let (sys, [x1, x2, u, th]) = plant();
    let poles = real_poles(&[vec![-1.0, -2.0]]);
    let err = |r: Result<TrackingOutput, NlError>| r.unwrap_err().to_string();
    assert!(
        err(adaptive_tracking(&sys, &real_poles(&[vec![-1.0, 0.5]]), 1.0.into(), TrackingOptions::default()))
            .contains("non-negative real part")
    );
    assert!(
        err(adaptive_tracking(&sys, &real_poles(&[vec![-1.0]]), 1.0.into(), TrackingOptions::default()))
            .contains("relative degree")
    );
    assert!(
        err(adaptive_tracking(&sys, &poles, vec![1.0, 2.0].into(), TrackingOptions::default()))
            .contains("expected 1")
    );
    assert!(
        err(adaptive_tracking(&sys, &poles, (-1.0).into(), TrackingOptions::default()))
            .contains("not positive")
    );
    let bad = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x2, (th * x1).sin() + u])
        .h(&[x1])
        .build()
        .unwrap();
    let msg = err(adaptive_tracking(&bad, &poles, 1.0.into(), TrackingOptions::default()));
    assert!(msg.contains("`th`") && msg.contains("sin(th*x1)"), "{msg}");
}

#[test]
fn returns_the_system_with_the_results_when_asked() {
    let (sys, _) = plant();
    let opts = TrackingOptions { return_object: ReturnObject::System, ..TrackingOptions::default() };
    let out = adaptive_tracking(&sys, &real_poles(&[vec![-1.0, -2.0]]), 1.0.into(), opts).unwrap();
    let TrackingOutput::System(s) = out else { panic!("asked for the system") };
    assert_eq!(s.results.r, vec![2]);
    // The paper's system "with the results appended": the plant, with the design stored by name.
    let Ok(Analysis::AdaptiveTracking(stored)) = s.system.get_results(STORED_AS) else {
        panic!("not stored: {:?}", s.system.analyses())
    };
    assert_eq!(**stored, s.results);
    let mut expected = sys.clone();
    expected.store(STORED_AS, Analysis::AdaptiveTracking(stored.clone()));
    assert_eq!(s.system, expected);
}
