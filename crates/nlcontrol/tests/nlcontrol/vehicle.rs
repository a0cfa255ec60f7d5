//! The steering vehicle of the paper: vector relative degree (1, 1), three-dimensional zero
//! dynamics, the paper's linearized zero-dynamics matrix (axis slope s = 0) and, for a = b, the
//! eigenvalues −2κ/(m1 Vd) and ±√(aκ/Izz).
//!
//! The model is written from the paper's reduced equations (`models::vehicle`) and checked
//! against the multibody crate's derivation in `vehicle_multibody.rs`.

use approx::assert_relative_eq;
use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::models::vehicle;
use poincare_nlcontrol::{Generic, eigenvalues, local_zero_dynamics};
use rustc_hash::FxHashMap;

use crate::vehicle_support;
use vehicle_support::{options, params};

#[test]
fn vector_relative_degree_is_one_one() {
    let g = Generic::default();
    assert_eq!(vehicle::system(true).unwrap().vector_relative_degree(&g).degrees, vec![Some(1), Some(1)]);
    assert_eq!(vehicle::system(false).unwrap().vector_relative_degree(&g).degrees, vec![Some(1), Some(1)]);
    assert_eq!(vehicle::full_system().unwrap().vector_relative_degree(&g).degrees, vec![Some(1), Some(1)]);
}

#[test]
fn linearized_zero_dynamics_match_the_seed() {
    let sys = vehicle::system(true).unwrap();
    let lz = local_zero_dynamics(&sys, &options(1), &Generic::default()).unwrap();
    assert_eq!(lz.w.len(), 3);
    for (a, b) in [(1.2, 1.5), (1.4, 1.1)] {
        let lin = lz.linear.eval_nalgebra(&params(a, b)).unwrap();
        let (k, m1, izz, vd) = (4.0e4, 1200.0, 0.8, 20.0);
        let paper = [
            [0.0, 1.0, 0.0],
            [k * a / izz, 0.0, k * (b - a) / (izz * vd)],
            [k / m1, 0.0, -2.0 * k / (m1 * vd)],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert_relative_eq!(lin[(i, j)], paper[i][j], epsilon = 1e-9, max_relative = 1e-9);
            }
        }
    }
}

#[test]
fn eigenvalues_for_equal_axle_distances() {
    let sys = vehicle::system(true).unwrap();
    let lz = local_zero_dynamics(&sys, &options(1), &Generic::default()).unwrap();
    let a = 1.3;
    let lin = lz.linear.eval_nalgebra(&params(a, a)).unwrap();
    let ev = eigenvalues(&lin);
    let (k, m1, izz, vd) = (4.0e4, 1200.0, 0.8, 20.0);
    let mut expected = [-(a * k / izz).sqrt(), -2.0 * k / (m1 * vd), (a * k / izz).sqrt()];
    expected.sort_by(f64::total_cmp);
    for (e, x) in ev.iter().zip(expected) {
        assert_relative_eq!(e.re, x, max_relative = 1e-9);
        assert!(e.im.abs() < 1e-9);
    }
}

/// The exact zero dynamics at a manifold point given by `w = (delta, wdel, vy)`: `wth = 0`,
/// `vx = sqrt(Vd² − vy²)`, `T` and `F` holding the outputs, written out independently.
fn exact_w_dot(w: [f64; 3], a: f64, b: f64) -> [f64; 3] {
    let (k, m1, izz, jzz, vd) = (4.0e4, 1200.0, 0.8, 1500.0, 20.0);
    let _ = jzz;
    let [delta, wdel, vy] = w;
    let vx = (vd * vd - vy * vy).sqrt();
    let (cd, sd) = (delta.cos(), delta.sin());
    let v4x = cd * vx + sd * vy;
    let v4y = -sd * vx + cd * vy;
    let ff = -k * (v4y / v4x).atan();
    let fr = -k * (vy / vx).atan();
    let q_th = a * cd * ff - b * fr;
    // wth' = 0 forces T = Q_th, so wdel' = T / Izz.
    let t = q_th;
    [wdel, t / izz, (cd * ff + fr) / m1]
}

#[test]
fn local_zero_dynamics_series_converges_at_the_right_order() {
    let sys = vehicle::system(true).unwrap();
    let order = 3;
    let lz = local_zero_dynamics(&sys, &options(order), &Generic::default()).unwrap();
    let (a, b) = (1.2, 1.5);
    let err = |eps: f64| -> f64 {
        let w = [0.7 * eps, -0.4 * eps, 2.0 * eps];
        let mut vals: FxHashMap<Expr, f64> = params(a, b).into_iter().collect();
        for (s, v) in lz.w.iter().zip(w) {
            vals.insert(*s, v);
        }
        let series = eval_all(&lz.w_dot, &vals).unwrap();
        let exact = exact_w_dot(w, a, b);
        series.iter().zip(exact).map(|(s, e)| (s - e).abs() / (1.0 + e.abs())).fold(0.0, f64::max)
    };
    let (e1, e2) = (err(0.02), err(0.01));
    // Error O(eps^(order+1)): halving eps divides it by about 2^4 = 16.
    assert!(e2 < 1e-6, "error {e2}");
    assert!(e1 / e2 > 10.0, "ratio {}", e1 / e2);
}

/// The paper's third-order zero dynamics with s = 0 (its w1 = delta, w2 = wdel, w3 = vy).
fn paper_series(w: [f64; 3], a: f64, b: f64) -> [f64; 3] {
    let (k, m1, izz, vd) = (4.0e4, 1200.0, 0.8, 20.0);
    let [w1, w2, w3] = w;
    let w2dot = k * 2.0 * a * w1 / (2.0 * izz) - k * a * w1.powi(3) / (2.0 * izz)
        + k * (-2.0 * a + 2.0 * b) * w3 / (2.0 * izz * vd)
        + k * (-2.0 * a + 2.0 * b) * w3.powi(3) / (12.0 * izz * vd.powi(3))
        + w1 * w1 * k * a * w3 / (2.0 * izz * vd);
    let w3dot = k * w1 / m1
        - k * w1.powi(3) / (2.0 * m1)
        - 2.0 * k * w3 / (m1 * vd)
        - k * w3.powi(3) / (3.0 * m1 * vd.powi(3))
        + w1 * w1 * k * w3 / (2.0 * m1 * vd);
    [w2, w2dot, w3dot]
}

#[test]
fn third_order_zero_dynamics_equal_the_paper_polynomial() {
    let sys = vehicle::system(true).unwrap();
    let lz = local_zero_dynamics(&sys, &options(3), &Generic::default()).unwrap();
    let (a, b) = (1.2, 1.5);
    for w in [[0.1, -0.3, 0.7], [-0.5, 0.2, 2.0], [0.05, 1.0, -1.5]] {
        let mut vals: FxHashMap<Expr, f64> = params(a, b).into_iter().collect();
        for (s, v) in lz.w.iter().zip(w) {
            vals.insert(*s, v);
        }
        let ours = eval_all(&lz.w_dot, &vals).unwrap();
        for (o, s) in ours.iter().zip(paper_series(w, a, b)) {
            assert_relative_eq!(*o, s, epsilon = 1e-8, max_relative = 1e-10);
        }
    }
}
