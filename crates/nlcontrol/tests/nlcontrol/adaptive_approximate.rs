//! Approximate adaptive tracking on the ball and beam of Hauser, Sastry and Kokotović, where
//! exact input–output linearization is ill-conditioned (the input's coefficient in `y'''`
//! vanishes at rest), with an unknown beam friction.

use crate::adaptive_support;

use adaptive_support::{Eval, rk4};
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{ApproximateOptions, approximate_adaptive_tracking, real_poles};
use poincare_nlcontrol::{Generic, System, make_system};

const B: f64 = 0.7143;
const G: f64 = 9.81;
const FRICTION: f64 = 0.5;

/// `r' = ṙ`, `ṙ' = B (r φ̇² − G sin φ)`, `φ' = φ̇`, `φ̇' = u − θ φ̇`, `y = r`.
fn ball_and_beam() -> (System, Vec<Expr>, Expr) {
    let x = Expr::symbols("x", 4);
    let (u, th) = (Expr::symbol("u"), Expr::symbol("th"));
    let f = [x[1], Expr::float(B) * (x[0] * x[3].powi(2) - Expr::float(G) * x[2].sin()), x[3], u - th * x[3]];
    let sys = make_system().states(&x).inputs(&[u]).parameters(&[th]).full_f(&f).h(&[x[0]]).build().unwrap();
    (sys, x, th)
}

#[test]
fn exact_linearization_is_ill_conditioned_at_rest() {
    let (sys, x, _) = ball_and_beam();
    let dec = sys.decoupling(&Generic::default()).unwrap();
    assert_eq!(dec.r, vec![3]);
    let at_rest: Vec<(Expr, f64)> = x.iter().map(|&s| (s, 0.0)).collect();
    assert_eq!(dec.D[(0, 0)].eval(&at_rest).unwrap(), 0.0);
}

#[test]
fn tracks_a_slow_sine_with_unknown_friction() {
    let (sys, x, th) = ball_and_beam();
    let poles = real_poles(&[vec![-2.0; 4]]);
    let observer = real_poles(&[vec![-6.0; 4]]);
    let d = approximate_adaptive_tracking(&sys, &poles, &observer, 2.0.into(), ApproximateOptions::default())
        .unwrap();
    assert_eq!(d.tracking.r, vec![4]);
    assert_eq!(d.neglected.len(), 1);
    assert_eq!(d.neglected[0].derivative, 3);
    assert_eq!(d.tracking.theta, vec![th, th.powi(2)]);
    let t = Expr::symbol("t");
    let (amp, w) = (0.3, 0.5);
    let law = d.with_reference(&[amp * (w * t).sin()], t).unwrap();
    assert_eq!(law.estimates.len(), 2 + 4);
    let u = sys.u()[0];
    let mut layout = vec![t];
    layout.extend_from_slice(&x);
    layout.extend_from_slice(&law.estimates);
    layout.push(u);
    let plant: Vec<Expr> = sys.rhs().iter().map(|f| f.subs(&[(th, Expr::float(FRICTION))])).collect();
    let mut pieces = vec![law.decoupling[(0, 0)], law.drift[0], law.reference[0]];
    pieces.extend_from_slice(&plant);
    pieces.extend_from_slice(&law.update);
    let mut f = Eval::new(&pieces, &layout);
    let n = 4 + law.estimates.len();
    let mut worst_late = 0.0f64;
    let mut biggest_estimate = 0.0f64;
    let z0 = vec![0.0; n];
    rk4(
        |tt, z, dz| {
            let mut a = vec![tt];
            a.extend_from_slice(z);
            a.push(0.0);
            let p = f.at(&a).to_vec();
            let uu = (p[2] - p[1]) / p[0];
            *a.last_mut().unwrap() = uu;
            dz.copy_from_slice(&f.at(&a)[3..]);
        },
        0.0,
        &z0,
        40.0,
        1e-3,
        |tt, z| {
            biggest_estimate =
                biggest_estimate.max((z[4] - FRICTION).abs()).max((z[5] - FRICTION * FRICTION).abs());
            if tt > 25.0 {
                worst_late = worst_late.max((z[0] - amp * (w * tt).sin()).abs());
            }
        },
    );
    assert!(worst_late < 5e-3, "tracking error {worst_late} (reference amplitude {amp})");
    assert!(biggest_estimate < 10.0, "friction estimate grew to {biggest_estimate}");
}
