//! The steering vehicle's linearized zero dynamics with the steering axis slope `s` symbolic,
//! derived from the multibody equations, against the matrix the paper prints (to first order in
//! `s`): entry by entry at random parameter values, the remainder of the exact linearization
//! shrinking like `s²`, and the printed result as small as the paper's.

use poincare_cas::Expr;
use poincare_nlcontrol::models::vehicle;
use poincare_nlcontrol::{DesignOptions, Generic, local_zero_dynamics};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// The paper's printed matrix at parameter values.
fn paper(v: &dyn Fn(&str) -> f64) -> [[f64; 3]; 3] {
    let (k, a, b, r, s, izz, m1, vd) =
        (v("kappa"), v("a"), v("b"), v("R"), v("s"), v("Izz"), v("m1"), v("Vd"));
    [
        [0.0, 1.0, 0.0],
        [
            k * (2.0 * a + r * s) / (2.0 * izz),
            a * k * r * s / (2.0 * izz * vd),
            (2.0 * k * (b - a) - k * r * s) / (2.0 * izz * vd),
        ],
        [k / m1, k * r * s / (2.0 * m1 * vd), -2.0 * k / (m1 * vd)],
    ]
}

fn random_values(rng: &mut StdRng, s: f64) -> Vec<(Expr, f64)> {
    let mut v: Vec<(Expr, f64)> =
        ["a", "b", "R", "Izz", "Jzz", "Ixx", "Iyy", "Jxx", "Jyy", "m1", "kappa", "Vd", "g"]
            .iter()
            .map(|&n| (sym(n), rng.random_range(0.5..2.0)))
            .collect();
    v.push((sym("s"), s));
    v
}

fn value(v: &[(Expr, f64)]) -> impl Fn(&str) -> f64 + '_ {
    move |n: &str| v.iter().find(|(k, _)| *k == sym(n)).map_or(0.0, |p| p.1)
}

#[test]
fn first_order_in_the_slope_equals_the_paper_matrix() {
    let lin = vehicle::linearized_zero_dynamics_in_slope().unwrap();
    assert_eq!((lin.rows(), lin.cols()), (3, 3));
    let mut rng = StdRng::seed_from_u64(2024);
    for _ in 0..8 {
        // The first-order matrix is affine in s, so it must equal the paper's at any s.
        let s = rng.random_range(-1.0..1.0);
        let vals = random_values(&mut rng, s);
        let v = value(&vals);
        let want = paper(&v);
        for (i, row) in want.iter().enumerate() {
            for (j, &w) in row.iter().enumerate() {
                let got = lin[(i, j)].eval(&vals).unwrap();
                assert!(
                    (got - w).abs() <= 1e-10 * (1.0 + w.abs()),
                    "({i}, {j}): {} = {got} vs the paper's {w}",
                    lin[(i, j)],
                );
            }
        }
    }
}

#[test]
fn the_printed_matrix_is_simplified() {
    let lin = vehicle::linearized_zero_dynamics_in_slope().unwrap();
    // The paper prints each entry with a handful of operations; every entry here stays small,
    // against hundreds of terms in the exact linearization.
    for i in 0..3 {
        for j in 0..3 {
            let e = lin[(i, j)];
            assert!(e.dag_size() <= 16, "({i}, {j}) has {} nodes: {e}", e.dag_size());
            assert!(!e.to_string().contains("sqrt") && !e.depends_on(sym("Ixx")), "{e}");
        }
    }
    let total = Expr::dag_size_all(lin.as_slice());
    assert!(total <= 50, "{total} nodes");
    let [kappa, m1, vd, a, r, s, izz] = ["kappa", "m1", "Vd", "a", "R", "s", "Izz"].map(sym);
    assert_eq!(lin[(0, 1)], Expr::one());
    assert_eq!(lin[(2, 0)], kappa / m1);
    assert_eq!(lin[(2, 2)], -2 * kappa / (m1 * vd));
    assert!((lin[(1, 1)] - a * kappa * r * s / (2 * izz * vd)).simplify().is_zero(), "{}", lin[(1, 1)]);
}

#[test]
fn the_exact_linearization_differs_from_the_paper_by_order_s_squared() {
    let sys = vehicle::from_dynamics_with_slope(true).unwrap();
    let opts = DesignOptions {
        order: Some(1),
        point: vec![(sym("vx"), sym("Vd"))],
        eta: vec![sym("delta"), sym("wdel"), sym("vy")],
        ..Default::default()
    };
    let lz = local_zero_dynamics(&sys, &opts, &Generic::default()).unwrap();
    let mut rng = StdRng::seed_from_u64(99);
    for _ in 0..4 {
        let base = random_values(&mut rng, 0.0);
        let gap = |s: f64| {
            let mut vals = base.clone();
            vals.last_mut().unwrap().1 = s;
            let want = paper(&value(&vals));
            let mut worst = 0.0f64;
            for (i, row) in want.iter().enumerate() {
                for (j, &w) in row.iter().enumerate() {
                    let got = lz.linear[(i, j)].eval(&vals).unwrap();
                    worst = worst.max((got - w).abs() / (1.0 + w.abs()));
                }
            }
            worst
        };
        let (g1, g2) = (gap(0.02), gap(0.01));
        assert!(gap(0.0) < 1e-12, "at s = 0: {}", gap(0.0));
        let ratio = g1 / g2;
        assert!(ratio > 3.5 && ratio < 4.5, "gap {g1} at s = 0.02, {g2} at 0.01: ratio {ratio}");
    }
}
