//! Constraints: a Chaplygin sled (nonholonomic) against its textbook equations, and a
//! holonomic lock of a two-link chain against the equivalent rigid rod.

use poincare_cas::{Expr, Matrix, eval_all};
use poincare_multibody::{
    Body, Constraint, Joint, MultibodySystem, create_model_sim, models, multiplier_form, reduce_constraints,
    simplify,
};
use rustc_hash::FxHashMap;

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

#[test]
fn chaplygin_sled() {
    let (z, o) = (Expr::zero(), Expr::one());
    let h = Matrix::from_rows(vec![
        vec![z, z, z],
        vec![z, z, z],
        vec![o, z, z],
        vec![z, o, z],
        vec![z, z, o],
        vec![z, z, z],
    ])
    .unwrap();
    let j =
        Joint::new(1, vec![3], h, vec![sym("th"), sym("x"), sym("y")], vec![sym("w"), sym("u"), sym("v")])
            .unwrap();
    let (m, c, i) = (sym("m"), sym("c"), sym("J"));
    let body = Body::rigid(1).mass(m).com([c, z, z]).inertia_diag([sym("Jx"), sym("Jy"), i]).build().unwrap();
    // No lateral slip at the body origin: v = 0.
    let sys = MultibodySystem::builder()
        .joint(j)
        .body(body)
        .chain(&[(1, 1)])
        .constraint(Constraint::Pfaffian(Matrix::row(&[z, z, o])))
        .build()
        .unwrap();
    let eq = create_model_sim(&sys).unwrap();
    let red = reduce_constraints(&sys, &eq).unwrap();
    assert_eq!(red.p_independent, vec![sym("w"), sym("u")]);
    assert_eq!(red.p_dependent, vec![sym("v")]);
    let (w, u) = (sym("w"), sym("u"));
    // (J + m c²) w' + m c u w = 0,  m u' − m c w² = 0.
    let mr: Vec<Expr> = red.m.as_slice().iter().map(|e| simplify(*e)).collect();
    assert_eq!(mr, vec![i + m * c.powi(2), z, z, m]);
    let f: Vec<Expr> = red.f.iter().map(|e| simplify(*e)).collect();
    assert_eq!(f, vec![m * c * u * w, -(m * c * w.powi(2))]);
    let mult = multiplier_form(&sys, &eq).unwrap();
    assert_eq!(mult.lambda.len(), 1);
    assert_eq!(mult.a.as_slice(), &[z, z, o]);
}

#[test]
fn a_locked_joint_gives_the_rigid_rod() {
    let sys0 = models::pendulum_chain(2).unwrap();
    let mut b = MultibodySystem::builder().gravity(sys0.gravity());
    for &k in sys0.body_order() {
        b = b.joint(sys0.joint(k).unwrap().clone()).body(sys0.body(k).unwrap().clone());
    }
    let sys = b.chain(&[(1, 1), (2, 2)]).constraint(Constraint::Holonomic(vec![sym("q2")])).build().unwrap();
    let eq = create_model_sim(&sys).unwrap();
    let red = reduce_constraints(&sys, &eq).unwrap();
    assert_eq!(red.p_independent, vec![sym("w1")]);
    let vals = [
        ("q1", 0.7),
        ("q2", 0.0),
        ("w1", 0.4),
        ("w2", 0.0),
        ("m1", 1.3),
        ("m2", 0.8),
        ("l1", 0.9),
        ("l2", 0.6),
        ("Iy1", 0.2),
        ("Iy2", 0.15),
        ("Ix1", 0.3),
        ("Ix2", 0.1),
        ("Iz1", 0.05),
        ("Iz2", 0.02),
        ("g", 9.81),
    ];
    let pt: FxHashMap<Expr, f64> = vals.iter().map(|(n, v)| (sym(n), *v)).collect();
    let v = |n: &str| pt[&sym(n)];
    let m = eval_all(red.m.as_slice(), &pt).unwrap()[0];
    let rod =
        v("Iy1") + v("m1") * v("l1").powi(2) / 4.0 + v("Iy2") + v("m2") * (v("l1") + v("l2") / 2.0).powi(2);
    approx::assert_relative_eq!(m, rod, max_relative = 1e-12);
    let f = eval_all(&red.f, &pt).unwrap()[0];
    let torque = v("g") * v("q1").sin() * (v("m1") * v("l1") / 2.0 + v("m2") * (v("l1") + v("l2") / 2.0));
    approx::assert_relative_eq!(f, torque, max_relative = 1e-12);
    let mult = multiplier_form(&sys, &eq).unwrap();
    assert_eq!(mult.a.as_slice(), &[Expr::zero(), Expr::one()]);
    assert!(mult.a_dot_p.iter().all(|e| e.is_zero()));
}

#[test]
fn no_or_dependent_constraints_are_errors() {
    let sys = models::pendulum_chain(2).unwrap();
    let eq = create_model_sim(&sys).unwrap();
    assert!(reduce_constraints(&sys, &eq).is_err());
}
