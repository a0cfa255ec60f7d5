//! `build_sub_rules` (the paper's `BuildSubRules`): the rules are the output derivatives along
//! trajectories (finite differences of a simulated output, with the parameters' true values
//! substituted by the rules), they are what the adaptive designs use for their tracking errors,
//! and their misuse is reported.

use crate::adaptive_support;

use adaptive_support::{Eval, rk4};
use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    ApproximateOptions, TrackingOptions, adaptive_tracking, approximate_adaptive_tracking, build_sub_rules,
    real_poles,
};
use poincare_nlcontrol::{NlError, System, make_system};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// x1' = x2 + p sin(x1), x2' = x3 + p² x1 x2, x3' = −x1 + q x3 + (1 + x1²) u, y = x1
/// (relative degree 3, the parameters in the lower derivatives).
fn chain3() -> System {
    let [x1, x2, x3, u, p, q] = ["x1", "x2", "x3", "u", "p", "q"].map(sym);
    make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u])
        .parameters(&[p, q])
        .full_f(&[x2 + p * x1.sin(), x3 + p.powi(2) * x1 * x2, -x1 + q * x3 + (1 + x1.powi(2)) * u])
        .h(&[x1])
        .build()
        .unwrap()
}

#[test]
fn rules_are_the_derivatives_of_a_simulated_output() {
    let sys = chain3();
    let (p, q) = (0.7, -0.4);
    let rules =
        build_sub_rules(&sys, &[3], &[(sym("p"), Expr::float(p)), (sym("q"), Expr::float(q))]).unwrap();
    assert_eq!(rules.iter().map(|(s, _)| s.to_string()).collect::<Vec<_>>(), ["y1_d0", "y1_d1", "y1_d2"]);
    let values: Vec<Expr> = rules.iter().map(|(_, v)| *v).collect();
    // With the parameters' values substituted only the states remain.
    for v in &values {
        assert!(v.free_symbols().iter().all(|s| sys.x().contains(s)), "{v}");
    }
    let mut rule_at = Eval::new(&values, sys.x());
    // The plant, written out here, under the input u = sin(3t).
    let plant = |t: f64, x: &[f64], dx: &mut [f64]| {
        let u = (3.0 * t).sin();
        dx[0] = x[1] + p * x[0].sin();
        dx[1] = x[2] + p * p * x[0] * x[1];
        dx[2] = -x[0] + q * x[2] + (1.0 + x[0] * x[0]) * u;
    };
    let dt = 1e-3;
    let mut traj: Vec<Vec<f64>> = Vec::new();
    rk4(plant, 0.0, &[0.3, -0.2, 0.5], 1.0, dt, |_, x| traj.push(x.to_vec()));
    let h = 10; // steps, 0.01 s
    for k in [200, 500, 800] {
        let y = |i: usize| traj[i][0];
        let d1 = (y(k + h) - y(k - h)) / (2.0 * h as f64 * dt);
        let d2 = (y(k + h) - 2.0 * y(k) + y(k - h)) / (h as f64 * dt).powi(2);
        let r = rule_at.at(&traj[k]).to_vec();
        assert!((r[0] - y(k)).abs() < 1e-14);
        assert!((r[1] - d1).abs() < 1e-4 * (1.0 + d1.abs()), "y' {} vs {d1}", r[1]);
        assert!((r[2] - d2).abs() < 1e-3 * (1.0 + d2.abs()), "y'' {} vs {d2}", r[2]);
    }
}

#[test]
fn a_monomial_rule_wins_over_the_product_of_single_rules() {
    let sys = chain3();
    let [x1, x2, p, q, t1, t2, t3] = ["x1", "x2", "p", "q", "t1", "t2", "t3"].map(sym);
    // y'' = x3 + p² x1 x2 + p cos(x1) x2 + p² cos(x1) sin(x1).
    let with_square = build_sub_rules(&sys, &[3], &[(p, t1), (p.powi(2), t2), (q, t3)]).unwrap();
    let only_p = build_sub_rules(&sys, &[3], &[(p, t1)]).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..5 {
        let pt: Vec<(Expr, f64)> = ["x1", "x2", "x3", "t1", "t2", "t3", "p", "q"]
            .iter()
            .map(|&s| (sym(s), rng.random_range(-1.5..1.5)))
            .collect();
        let v = |s: &str| pt.iter().find(|(k, _)| *k == sym(s)).unwrap().1;
        let (c, sn) = (v("x1").cos(), v("x1").sin());
        let want2 = v("x3") + v("t2") * v("x1") * v("x2") + v("t1") * c * v("x2") + v("t2") * c * sn;
        assert!((with_square[2].1.eval(&pt).unwrap() - want2).abs() < 1e-12);
        let want1 = v("x3") + v("t1").powi(2) * (v("x1") * v("x2") + c * sn) + v("t1") * c * v("x2");
        assert!((only_p[2].1.eval(&pt).unwrap() - want1).abs() < 1e-12);
    }
    assert_eq!(with_square[1].1, x2 + t1 * x1.sin());
    // Without rules the parameters stay.
    let plain = build_sub_rules(&sys, &[3], &[]).unwrap();
    assert_eq!(plain[1].1, x2 + p * x1.sin());
}

#[test]
fn the_adaptive_designs_use_the_same_rules() {
    let sys = chain3();
    let at = adaptive_tracking(
        &sys,
        &real_poles(&[vec![-1.0, -2.0, -3.0]]),
        1.0.into(),
        TrackingOptions::default(),
    )
    .unwrap()
    .into_results();
    let rules = build_sub_rules(&sys, &at.r, &at.theta_rule()).unwrap();
    let ours: Vec<Expr> = rules.iter().map(|(_, v)| *v).collect();
    let design: Vec<Expr> = at.y_derivatives.concat();
    assert_eq!(ours.len(), design.len());
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..5 {
        let mut pt: Vec<(Expr, f64)> = sys.x().iter().map(|&s| (s, rng.random_range(-1.0..1.0))).collect();
        pt.extend(at.estimates.iter().map(|&s| (s, rng.random_range(-1.0..1.0))));
        for (a, b) in ours.iter().zip(&design) {
            assert!((a.eval(&pt).unwrap() - b.eval(&pt).unwrap()).abs() < 1e-12, "{a} vs {b}");
        }
    }
    // The ball and beam's robust relative degree 4 exceeds its exact one (3): the rules are the
    // derivatives along the drift, as the approximate design's errors.
    let x = Expr::symbols("x", 4);
    let (u, th) = (sym("u"), sym("th"));
    let f = [x[1], 0.7 * (x[0] * x[3].powi(2) - 9.81 * x[2].sin()), x[3], u - th * x[3]];
    let bb = make_system().states(&x).inputs(&[u]).parameters(&[th]).full_f(&f).h(&[x[0]]).build().unwrap();
    let d = approximate_adaptive_tracking(
        &bb,
        &real_poles(&[vec![-2.0; 4]]),
        &real_poles(&[vec![-6.0; 4]]),
        2.0.into(),
        ApproximateOptions::default(),
    )
    .unwrap();
    let rules = build_sub_rules(&bb, &d.tracking.r, &d.tracking.theta_rule()).unwrap();
    assert_eq!(rules.len(), 4);
    for ((_, a), b) in rules.iter().zip(d.tracking.y_derivatives.concat()) {
        let mut pt: Vec<(Expr, f64)> = x.iter().map(|&s| (s, rng.random_range(-1.0..1.0))).collect();
        pt.extend(d.tracking.estimates.iter().map(|&s| (s, rng.random_range(-1.0..1.0))));
        assert!((a.eval(&pt).unwrap() - b.eval(&pt).unwrap()).abs() < 1e-12, "{a} vs {b}");
    }
}

#[test]
fn misuse_is_reported() {
    let sys = chain3();
    let p = sym("p");
    let e = build_sub_rules(&sys, &[3, 1], &[]).unwrap_err();
    assert!(matches!(e, NlError::Dimension { expected: 1, got: 2, .. }), "{e}");
    let e = build_sub_rules(&sys, &[0], &[]).unwrap_err();
    assert!(e.to_string().contains("relative degree 0 of output y1"), "{e}");
    let e = build_sub_rules(&sys, &[3], &[(p + 1, sym("t"))]).unwrap_err();
    assert!(e.to_string().contains("is not a monomial of the parameters"), "{e}");
    // A parameter inside a sine cannot be named by monomials; without rules that is fine.
    let [x1, x2, u] = ["x1", "x2", "u"].map(sym);
    let s = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .parameters(&[p])
        .full_f(&[x2 + (p * x1).sin(), u])
        .h(&[x1])
        .build()
        .unwrap();
    let e = build_sub_rules(&s, &[2], &[(p, sym("t"))]).unwrap_err();
    assert!(
        e.to_string().contains("parameter `p` does not enter derivative 1 of output y1 polynomially"),
        "{e}"
    );
    assert_eq!(build_sub_rules(&s, &[2], &[]).unwrap()[1].1, x2 + (p * x1).sin());
    // A clash with a system symbol renames the rule's symbol.
    let c = sym("y1_d0");
    let s = make_system()
        .states(&[x1])
        .inputs(&[u])
        .constants(&[c])
        .full_f(&[c * x1 + u])
        .h(&[x1])
        .build()
        .unwrap();
    assert_eq!(build_sub_rules(&s, &[1], &[]).unwrap()[0].0, sym("y1__d0"));
}
