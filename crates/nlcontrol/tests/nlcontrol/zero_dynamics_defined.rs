//! Zero dynamics are refused where they are not defined: the decoupling matrix vanishing or
//! singular on the whole zero-output manifold, or at the operating point of a local expansion;
//! and the series order is bounded. Where they are defined, the series is checked against a
//! closed form.

use std::time::Instant;

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::{
    DesignOptions, Generic, MAX_ZERO_DYNAMICS_ORDER, NlError, System, SystemFile, local_zero_dynamics,
    make_system, zero_dynamics,
};
use rustc_hash::FxHashMap;

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

fn file(name: &str) -> System {
    let p = format!("{}/examples/systems/{name}", env!("CARGO_MANIFEST_DIR"));
    SystemFile::load(std::path::Path::new(&p)).unwrap().system().unwrap()
}

fn opts(point: &[(&str, f64)], order: usize) -> DesignOptions {
    DesignOptions {
        order: Some(order),
        point: point.iter().map(|&(s, v)| (sym(s), Expr::float(v))).collect(),
        ..Default::default()
    }
}

#[test]
fn vanishing_decoupling_on_the_manifold_is_refused() {
    // x1' = x2 + x1 u, x2' = u, y = x1: D = x1 is zero on {x1 = 0}, where u* = -x2/x1.
    let sys = file("vanishing_decoupling.toml");
    assert_eq!(sys.vector_relative_degree(&Generic::default()).degrees, vec![Some(1)]);
    let e = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap_err();
    let NlError::SingularOnManifold { manifold, rank, outputs, involved, point } = &e else {
        panic!("wrong error: {e}")
    };
    assert_eq!((manifold.as_str(), *rank, *outputs), ("x1 = 0", 0, 1));
    assert_eq!(involved, &vec!["y1".to_string()]);
    assert!(point.starts_with("x1 = 0.000000") || point.starts_with("x1 = -0.000000"), "{point}");
    let text = e.to_string();
    assert!(text.contains("not defined") && text.contains("{x1 = 0}") && !text.contains('\n'), "{text}");
    // The local expansion inherits the refusal: no `nan*w1`.
    let e = local_zero_dynamics(&sys, &opts(&[], 2), &Generic::default()).unwrap_err();
    assert!(matches!(e, NlError::SingularOnManifold { .. }), "{e}");
}

#[test]
fn a_decoupling_coefficient_vanishing_on_a_two_dimensional_constraint_set_is_refused() {
    // Relative degree 2 (D = sin(x1) is not identically zero), but the manifold is
    // {x1 = 0, x2 = 0}, where sin(x1) = 0.
    let [x1, x2, x3, u] = ["x1", "x2", "x3", "u"].map(sym);
    let sys = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u])
        .full_f(&[x2, x3 + x1.sin() * u, -x3 + u])
        .h(&[x1])
        .build()
        .unwrap();
    assert_eq!(sys.vector_relative_degree(&Generic::default()).degrees, vec![Some(2)]);
    let e = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap_err();
    assert!(matches!(&e, NlError::SingularOnManifold { rank: 0, .. }), "{e}");
    // With the coefficient cos(x1) instead, D = 1 on the manifold and the zero dynamics exist:
    // u* = -x3, x3' = -2 x3.
    let sys = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u])
        .full_f(&[x2, x3 + x1.cos() * u, -x3 + u])
        .h(&[x1])
        .build()
        .unwrap();
    let zd = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap();
    assert_eq!(zd.eta, vec![x3]);
    let on = [(x1, 0.0), (x2, 0.0), (x3, 0.7)];
    assert!((zd.eta_dot[0].eval(&on).unwrap() + 1.4).abs() < 1e-12);
}

#[test]
fn dependent_decoupling_rows_on_the_manifold_are_refused_naming_both_outputs() {
    // D = [[1, x2], [1, x1]] has det x1 - x2, not identically zero, but zero on {x1 = x2 = 0}.
    let [x1, x2, x3, u1, u2, c] = ["x1", "x2", "x3", "u1", "u2", "c"].map(sym);
    let sys = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u1, u2])
        .constants(&[c])
        .full_f(&[u1 + x2 * u2, c + u1 + x1 * u2, -x3 + u2])
        .h(&[x1, x2])
        .build()
        .unwrap();
    assert_eq!(sys.decoupling(&Generic::default()).unwrap().rank, 2);
    let e = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap_err();
    let NlError::SingularOnManifold { rank, outputs, involved, .. } = &e else { panic!("wrong error: {e}") };
    assert_eq!((*rank, *outputs), (1, 2));
    assert_eq!(involved, &vec!["y1".to_string(), "y2".to_string()]);
}

/// x1' = x1 + 1 + x2 u, x2' = -x2 + u, y = x1: on {x1 = 0}, u* = -1/x2 and x2' = -x2 - 1/x2.
fn singular_at_zero() -> System {
    let [x1, x2, u] = ["x1", "x2", "u"].map(sym);
    make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x1 + 1 + x2 * u, -x2 + u]).h(&[x1]).build().unwrap()
}

#[test]
fn a_local_expansion_where_the_decoupling_matrix_vanishes_is_refused() {
    let sys = singular_at_zero();
    // Defined on the manifold away from x2 = 0 …
    let zd = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap();
    let on = [(sym("x1"), 0.0), (sym("x2"), 2.0)];
    assert!((zd.eta_dot[0].eval(&on).unwrap() + 2.5).abs() < 1e-12);
    // … but not at the operating point x2 = 0.
    let e = local_zero_dynamics(&sys, &opts(&[], 3), &Generic::default()).unwrap_err();
    assert_eq!(
        e,
        NlError::SingularAtPoint {
            point: "x1 = 0, x2 = 0".into(),
            rank: 0,
            outputs: 1,
            involved: vec!["y1".into()]
        }
    );
    assert!(e.to_string().contains("operating point x1 = 0, x2 = 0"), "{e}");
}

#[test]
fn away_from_the_singular_point_the_series_has_the_truncation_order() {
    let sys = singular_at_zero();
    for order in [2, 4] {
        let lz = local_zero_dynamics(&sys, &opts(&[("x2", 1.0)], order), &Generic::default()).unwrap();
        let err = |w: f64| {
            let vals: FxHashMap<Expr, f64> = [(lz.w[0], w)].into_iter().collect();
            let s = eval_all(&lz.w_dot, &vals).unwrap()[0];
            let x2 = 1.0 + w;
            (s - (-x2 - 1.0 / x2)).abs()
        };
        let ratio = err(0.04) / err(0.02);
        let expected = 2f64.powi(order as i32 + 1);
        assert!(ratio > 0.8 * expected && ratio < 1.25 * expected, "order {order}: ratio {ratio}");
        assert!(lz.linear[(0, 0)].eval(&[]).unwrap().is_finite());
        // -1 + 1/x2^2 at x2 = 1.
        assert!(lz.linear[(0, 0)].eval(&[]).unwrap().abs() < 1e-12);
    }
}

#[test]
fn the_series_order_is_bounded() {
    let sys = singular_at_zero();
    let started = Instant::now();
    let e = local_zero_dynamics(&sys, &opts(&[("x2", 1.0)], 1000), &Generic::default()).unwrap_err();
    assert!(started.elapsed().as_secs_f64() < 1.0);
    let NlError::InvalidOption { option, value, reason } = &e else { panic!("wrong error: {e}") };
    assert_eq!((option.as_str(), value.as_str()), ("order", "1000"));
    assert!(reason.contains(&format!("at most {MAX_ZERO_DYNAMICS_ORDER}")), "{reason}");
    let e =
        local_zero_dynamics(&sys, &opts(&[("x2", 1.0)], MAX_ZERO_DYNAMICS_ORDER + 1), &Generic::default());
    assert!(matches!(e, Err(NlError::InvalidOption { .. })));
    // The limit itself is accepted and accurate: the error at w = 0.1 is below 0.1^(limit+1).
    let lz = local_zero_dynamics(&sys, &opts(&[("x2", 1.0)], MAX_ZERO_DYNAMICS_ORDER), &Generic::default())
        .unwrap();
    let vals: FxHashMap<Expr, f64> = [(lz.w[0], 0.1)].into_iter().collect();
    let s = eval_all(&lz.w_dot, &vals).unwrap()[0];
    assert!((s - (-1.1 - 1.0 / 1.1)).abs() < 0.1f64.powi(MAX_ZERO_DYNAMICS_ORDER as i32 + 1) * 2.0);
}

#[test]
fn a_series_with_a_non_finite_coefficient_is_refused() {
    // A NaN in the model reaches the w^2 coefficient; it is reported, not printed.
    let [x1, x2, u] = ["x1", "x2", "u"].map(sym);
    let sys = make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .full_f(&[u, -x2 + Expr::float(f64::NAN) * x2.powi(2)])
        .h(&[x1])
        .build()
        .unwrap();
    match local_zero_dynamics(&sys, &opts(&[], 2), &Generic::default()) {
        Err(NlError::Numeric { op, detail }) => {
            assert_eq!(op, "local_zero_dynamics");
            assert!(detail.contains("nan"), "{detail}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(lz) => panic!("accepted: {:?}", lz.w_dot),
    }
    // Order 1 does not reach the NaN.
    assert!(local_zero_dynamics(&sys, &opts(&[], 1), &Generic::default()).is_ok());
}
