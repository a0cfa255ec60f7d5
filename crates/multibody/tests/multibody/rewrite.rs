//! Rewritten equations: `Equations::simplified` keeps every value (checked at random points
//! against the derived equations on the steering vehicle, a rotated chain with float data and a
//! pendulum chain)
//! and does not grow the DAG; `Equations::substituted` equals evaluating with the substituted
//! values; the steering vehicle with m2 = 0, s = 0 simplified is the paper's M and V.

use poincare_cas::{Expr, free_symbols_all};
use poincare_multibody::{Equations, create_model_sim, models};
use rand::{Rng, SeedableRng};

/// Every expression of the equations, in one list.
fn all(eq: &Equations) -> Vec<Expr> {
    let mut v: Vec<Expr> = eq.v.as_slice().to_vec();
    v.extend(eq.m.as_slice().iter().chain(eq.c.as_slice()));
    v.extend(eq.cp.iter().chain(&eq.f).chain(&eq.q_forces));
    v.extend([eq.kinetic_energy, eq.potential_energy]);
    v
}

/// The largest difference of `a` and `b` at `points` random points, relative to the entry.
fn worst_difference(a: &[Expr], b: &[Expr], seed: u64) -> f64 {
    let symbols = free_symbols_all(a);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut worst = 0.0f64;
    for _ in 0..5 {
        let at: Vec<(Expr, f64)> = symbols.iter().map(|s| (*s, rng.random_range(0.3..1.7))).collect();
        for (x, y) in a.iter().zip(b) {
            let (x, y) = (x.eval(&at).unwrap(), y.eval(&at).unwrap());
            worst = worst.max((x - y).abs() / x.abs().max(1.0));
        }
    }
    worst
}

#[test]
fn simplified_equations_keep_their_values_and_do_not_grow() {
    for (name, sys) in [
        ("steering vehicle", models::steering_vehicle().unwrap()),
        ("rotated 4-link chain", models::rotated_chain(4, 1).unwrap()),
        ("5-link chain", models::pendulum_chain(5).unwrap()),
    ] {
        let eq = create_model_sim(&sys).unwrap();
        let simple = eq.simplified();
        let (before, after) = (all(&eq), all(&simple));
        let e = worst_difference(&before, &after, 7);
        assert!(e < 1e-11, "{name}: simplified differs by {e:e}");
        let (n0, n1) = (Expr::postorder(&before).len(), Expr::postorder(&after).len());
        eprintln!("{name}: {n0} DAG nodes, simplified {n1}");
        assert!(n1 <= n0, "{name}: the simplified DAG has {n1} nodes, the derived one {n0}");
    }
}

#[test]
fn the_steering_vehicle_simplifies_to_the_papers_matrices() {
    let eq = create_model_sim(&models::steering_vehicle().unwrap()).unwrap();
    let s = |n: &str| Expr::symbol(n);
    // With m2 and s kept, M[1][1] = m1 + m2 (before: a rational function of s and cos δ).
    assert_eq!(eq.simplified().m[(1, 1)], s("m1") + s("m2"));
    assert_ne!(eq.m[(1, 1)], s("m1") + s("m2"));
    let reduced = eq.substituted(&[(s("m2"), Expr::zero()), (s("s"), Expr::zero())]).simplified();
    let (izz, jzz, m1) = (s("Izz"), s("Jzz"), s("m1"));
    let z = Expr::zero();
    let m: Vec<Vec<Expr>> = (0..4).map(|i| (0..4).map(|j| reduced.m[(i, j)]).collect()).collect();
    assert_eq!(
        m,
        vec![vec![izz + jzz, z, z, izz], vec![z, m1, z, z], vec![z, z, m1, z], vec![izz, z, z, izz]]
    );
    let (c, sn) = (s("theta").cos(), s("theta").sin());
    let o = Expr::one();
    let v: Vec<Vec<Expr>> = (0..4).map(|i| (0..4).map(|j| reduced.v[(i, j)]).collect()).collect();
    assert_eq!(v, vec![vec![o, z, z, z], vec![z, c, -sn, z], vec![z, sn, c, z], vec![z, z, z, o]]);
    let (wth, vx, vy) = (s("wth"), s("vx"), s("vy"));
    assert_eq!(reduced.cp, vec![z, -(m1 * vy * wth), m1 * vx * wth, z]);
    // Substitution equals evaluation at the substituted values.
    let full = all(&eq);
    let subs = all(&eq.substituted(&[(s("m2"), Expr::float(0.25)), (s("a"), 2 * s("b"))]));
    let symbols = free_symbols_all(&full);
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let mut at: Vec<(Expr, f64)> = symbols.iter().map(|x| (*x, rng.random_range(0.3..1.7))).collect();
    let b = at.iter().find(|(x, _)| *x == s("b")).unwrap().1;
    for (x, v) in at.iter_mut() {
        if *x == s("m2") {
            *v = 0.25;
        } else if *x == s("a") {
            *v = 2.0 * b;
        }
    }
    for (x, y) in full.iter().zip(&subs) {
        let (x, y) = (x.eval(&at).unwrap(), y.eval(&at).unwrap());
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
    }
}
