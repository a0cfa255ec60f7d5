//! Adaptive backstepping: the Lyapunov identity `V' = −Σ c_i z_i²` checked at random points
//! with a derivative computed here, tracking in simulation, and the strict-feedback check.

use crate::adaptive_support;

use adaptive_support::{Eval, rk4};
use approx::assert_relative_eq;
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{AdaptiveBackstepping, adaptive_backstepping};
use poincare_nlcontrol::{System, make_system};
use proptest::prelude::*;

/// `x1' = x2 + θ x1²`, `x2' = x3 + θ x2 sin x1`, `x3' = (2 + cos x1) u`.
fn chain3() -> (System, Vec<Expr>, Expr) {
    let x = Expr::symbols("x", 3);
    let (u, th) = (Expr::symbol("u"), Expr::symbol("th"));
    let sys = make_system()
        .states(&x)
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x[1] + th * x[0].powi(2), x[2] + th * x[1] * x[0].sin(), (2 + x[0].cos()) * u])
        .h(&[x[0]])
        .build()
        .unwrap();
    (sys, x, th)
}

const C: [f64; 3] = [1.0, 2.0, 3.0];
const GAMMA: f64 = 2.0;

/// `V` and its derivative along the closed loop, built here from the plant, the control and
/// the update laws (the reference symbols advance as `y_r^(k)' = y_r^(k+1)`).
fn v_and_rate(sys: &System, bs: &AdaptiveBackstepping, th: Expr) -> (Expr, Expr) {
    let q = bs.theta.len();
    assert_eq!(q, 1);
    let mut v = Expr::add_all(bs.z.iter().map(|&z| z.powi(2) / 2));
    // One unknown: the estimates and update laws are n x 1.
    for &est in bs.estimates.as_slice() {
        v = v + (th - est).powi(2) / (2.0 * GAMMA);
    }
    let u = sys.u()[0];
    let closed: Vec<Expr> = sys.rhs().iter().map(|f| f.subs(&[(u, bs.control)])).collect();
    let mut rate = Vec::new();
    for (&xi, &fi) in sys.x().iter().zip(&closed) {
        rate.push(v.diff(xi) * fi);
    }
    for (&est, &upd) in bs.estimates.as_slice().iter().zip(bs.update.as_slice()) {
        rate.push(v.diff(est) * upd);
    }
    for k in 0..bs.y_desired.len() - 1 {
        rate.push(v.diff(bs.y_desired[k]) * bs.y_desired[k + 1]);
    }
    (v, Expr::add_all(rate))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn lyapunov_rate_is_minus_sum_c_z_squared(vals in prop::collection::vec(-1.5f64..1.5, 11)) {
        let (sys, x, th) = chain3();
        let bs = adaptive_backstepping(&sys, &C, GAMMA.into()).unwrap();
        let (_, rate) = v_and_rate(&sys, &bs, th);
        let mut pt: Vec<(Expr, f64)> = x.iter().copied().zip(vals[..3].iter().copied()).collect();
        pt.extend(bs.estimates.as_slice().iter().copied().zip(vals[3..6].iter().copied()));
        pt.extend(bs.y_desired.iter().copied().zip(vals[6..10].iter().copied()));
        pt.push((th, vals[10]));
        let want: f64 = bs.z.iter().zip(C).map(|(z, c)| -c * z.eval(&pt).unwrap().powi(2)).sum();
        let got = rate.eval(&pt).unwrap();
        prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()), "V' = {got}, −Σ c z² = {want}");
    }
}

#[test]
fn tracks_a_sine_with_unknown_theta() {
    let (sys, x, th) = chain3();
    let bs = adaptive_backstepping(&sys, &[4.0, 4.0, 4.0], 5.0.into()).unwrap();
    let t = Expr::symbol("t");
    let yr = t.sin() / 2;
    let mut rules = Vec::new();
    let mut d = yr;
    for &s in &bs.y_desired {
        rules.push((s, d));
        d = d.diff(t);
    }
    let u = sys.u()[0];
    let theta = 0.8;
    let mut exprs: Vec<Expr> =
        sys.rhs().iter().map(|f| f.subs(&[(u, bs.control), (th, Expr::float(theta))])).collect();
    exprs.extend_from_slice(bs.update.as_slice());
    let exprs = poincare_cas::subs_all(&exprs, &rules);
    let mut layout = vec![t];
    layout.extend_from_slice(&x);
    layout.extend_from_slice(bs.estimates.as_slice());
    let mut f = Eval::new(&exprs, &layout);
    let mut zs = Eval::new(&poincare_cas::subs_all(&bs.z, &rules), &layout);
    let mut last_v = f64::INFINITY;
    let mut worst_late = 0.0f64;
    let mut biggest_estimate = 0.0f64;
    let z0 = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    rk4(
        |tt, z, dz| {
            let mut a = vec![tt];
            a.extend_from_slice(z);
            dz.copy_from_slice(f.at(&a));
        },
        0.0,
        &z0,
        30.0,
        1e-3,
        |tt, z| {
            biggest_estimate = biggest_estimate.max(z[3].abs()).max(z[4].abs()).max(z[5].abs());
            if tt > 20.0 {
                worst_late = worst_late.max((z[0] - tt.sin() / 2.0).abs());
            }
            let mut a = vec![tt];
            a.extend_from_slice(z);
            let v = zs.at(&a).iter().map(|z| z * z / 2.0).sum::<f64>()
                + z[3..].iter().map(|e| (theta - e).powi(2) / (2.0 * 5.0)).sum::<f64>();
            assert!(v <= last_v + 1e-10, "V rose from {last_v} to {v} at t = {tt}");
            last_v = v;
        },
    );
    // The overparametrized scheme converges slowly where the regressor x1² is small; the
    // error has fallen tenfold by then and V never rose.
    assert!(worst_late < 0.03, "tracking error {worst_late} after 20 s");
    assert!(biggest_estimate < 10.0, "estimates grew to {biggest_estimate}");
}

#[test]
fn names_the_term_that_breaks_strict_feedback() {
    let x = Expr::symbols("x", 3);
    let (u, th) = (Expr::symbol("u"), Expr::symbol("th"));
    let sys = make_system()
        .states(&x)
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x[1] + th * x[0], x[2] + th * x[2] * x[0], u])
        .h(&[x[0]])
        .build()
        .unwrap();
    let msg = adaptive_backstepping(&sys, &C, GAMMA.into()).unwrap_err().to_string();
    assert!(msg.contains("`x2`") && msg.contains("th*x1*x3") && msg.contains("`x3`"), "{msg}");
    let in_middle = make_system()
        .states(&x)
        .inputs(&[u])
        .parameters(&[th])
        .full_f(&[x[1], x[2] + u, th * u])
        .h(&[x[0]])
        .build()
        .unwrap();
    let msg = adaptive_backstepping(&in_middle, &C, GAMMA.into()).unwrap_err().to_string();
    assert!(msg.contains("input enters the equation of `x2`"), "{msg}");
    assert!(adaptive_backstepping(&chain3().0, &[1.0, -1.0, 1.0], GAMMA.into()).is_err());
}

#[test]
fn first_step_matches_the_hand_derivation() {
    // α₁ = −c₁ z₁ − θ̂₁ x1² + y_r', z₁ = x1 − y_r.
    let (sys, x, _) = chain3();
    let bs = adaptive_backstepping(&sys, &C, GAMMA.into()).unwrap();
    let pt = [(x[0], 0.4), (bs.estimates[(0, 0)], 1.3), (bs.y_desired[0], 0.1), (bs.y_desired[1], -0.2)];
    assert_relative_eq!(bs.alpha[0].eval(&pt).unwrap(), -C[0] * 0.3 - 1.3 * 0.16 - 0.2, max_relative = 1e-12);
    assert_relative_eq!(bs.update[(0, 0)].eval(&pt).unwrap(), GAMMA * 0.16 * 0.3, max_relative = 1e-12);
}
