//! The derived M(q) against a numeric composite-rigid-body computation, and the full
//! dynamics M p' + C p + F against a numeric recursive Newton–Euler, at random states. The
//! numeric side (tests/common) reads only the input data and shares no derivation code.

use crate::common;

use common::{NumSystem, ev_m, ev_v, random_state};
use nalgebra::DVector;
use poincare_cas::Expr;
use poincare_multibody::{
    Body, Equations, Joint, JointParams, MultibodySystem, create_model_sim, joint_kind, models,
};

/// Every expression whose symbols need values: the equations and the raw body and joint data.
fn all_exprs(sys: &MultibodySystem, eq: &Equations) -> Vec<Expr> {
    let mut v: Vec<Expr> = eq.m.as_slice().to_vec();
    v.extend(&eq.cp);
    v.extend(&eq.f);
    v.extend(sys.gravity());
    for &b in sys.body_order() {
        let body = sys.body(b).unwrap();
        v.push(body.mass());
        if let Some((c, i)) = body.rigid_data() {
            v.extend(c);
            v.extend(i.iter().flatten());
        }
        for o in body.outboard() {
            v.extend(o.location().as_slice());
            v.extend(o.orientation().iter().flatten().flatten());
        }
        let (j, _) = sys.parent(b).unwrap();
        v.extend(sys.joint(j).unwrap().h().as_slice());
    }
    v
}

fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / (1.0 + b.norm())
}

fn check(sys: &MultibodySystem, seeds: u64) {
    let eq = create_model_sim(sys).unwrap();
    for seed in 0..seeds {
        let (pt, q, p, pd) = random_state(sys, &all_exprs(sys, &eq), seed);
        let num = NumSystem::new(sys, &pt);
        // The user potential (torsion bars) is not part of Newton–Euler: its force is
        // Vᵀ ∇U with V from the numeric side (q' = V p is linear in p).
        let n = q.len();
        let grad =
            DVector::from_iterator(n, sys.q().iter().map(|qi| common::ev(sys.potential().diff(*qi), &pt)));
        let v_num = nalgebra::DMatrix::from_fn(n, n, |i, k| {
            num.qdot(&q, &DVector::from_fn(n, |r, _| if r == k { 1.0 } else { 0.0 }))[i]
        });
        let f_user = v_num.transpose() * grad;
        let m = ev_m(&eq.m, &pt);
        let m_ref = num.crba(&q);
        let err = (&m - &m_ref).norm() / (1.0 + m_ref.norm());
        assert!(err < 1e-9, "seed {seed}: M differs from CRBA by {err:e}\n{m}\n{m_ref}");
        let lhs = &m * &pd + ev_v(&eq.cp, &pt) + ev_v(&eq.f, &pt) - f_user;
        let tau = num.rnea(&q, &p, &pd);
        let err = rel_err(&lhs, &tau);
        assert!(err < 1e-6, "seed {seed}: M p' + C p + F differs from RNEA by {err:e}\n{lhs}\n{tau}");
        // C p = C(q, p) p for the separated matrix.
        let c = ev_m(&eq.c, &pt);
        assert!(rel_err(&(&c * &p), &ev_v(&eq.cp, &pt)) < 1e-10);
    }
}

#[test]
fn pendulum_chain_matches_crba_and_rnea() {
    check(&models::pendulum_chain(4).unwrap(), 3);
}

/// A long chain: the recursive derivation keeps its shared forms unexpanded, so this checks the
/// forms the scaling path actually produces.
#[test]
fn twelve_link_chain_matches_crba_and_rnea() {
    check(&models::pendulum_chain(12).unwrap(), 2);
}

#[test]
fn steering_vehicle_matches_crba_and_rnea() {
    check(&models::steering_vehicle().unwrap(), 3);
}

#[test]
fn tracked_vehicle_matches_crba_and_rnea() {
    let sys = models::tracked_vehicle().unwrap();
    assert_eq!(sys.q().len(), 13);
    check(&sys, 1);
}

fn e(s: &str) -> Expr {
    poincare_cas::parse(s).unwrap()
}

/// A tree exercising every built-in kind with offsets, orientations and full inertias.
fn zoo() -> MultibodySystem {
    let build = |kind: &str, p: JointParams| joint_kind(kind, p.number).unwrap().build(&p).unwrap();
    let free = build(
        "free",
        JointParams::new(1, &["a1", "a2", "a3", "x", "y", "z"], &["w1", "w2", "w3", "u1", "u2", "u3"])
            .with_word("sequence", "zyx"),
    );
    let sph = build("spherical", JointParams::new(2, &["b1", "b2", "b3"], &["o1", "o2", "o3"]));
    let cyl = build(
        "cylindrical",
        JointParams::new(3, &["c1", "c2"], &["r1", "r2"])
            .with_vector("axis", &[e("1/sqrt(2)"), e("1/sqrt(2)"), e("0")]),
    );
    let screw = Joint::new(
        4,
        vec![1],
        poincare_cas::Matrix::column(&[e("0"), e("0"), e("1"), e("0"), e("0"), e("h")]),
        vec![e("d1")],
        vec![e("s1")],
    )
    .unwrap();
    let uni = build(
        "universal",
        JointParams::new(5, &["e1", "e2"], &["t1", "t2"]).with_vector("axis1", &[e("0"), e("0"), e("1")]),
    );
    let inertia = |k: u32| -> [[Expr; 3]; 3] {
        let s = |n: &str| Expr::symbol(&format!("{n}{k}"));
        [[s("A"), s("D"), Expr::zero()], [s("D"), s("B"), s("F")], [Expr::zero(), s("F"), s("C")]]
    };
    let com = |k: u32| [e(&format!("cx{k}")), e(&format!("cy{k}")), e(&format!("cz{k}"))];
    let rx90 = [[e("1"), e("0"), e("0")], [e("0"), e("0"), e("-1")], [e("0"), e("1"), e("0")]];
    let b1 = Body::rigid(1)
        .mass(e("m1"))
        .com(com(1))
        .inertia(inertia(1))
        .outboard_oriented(2, [e("0.3"), e("-0.2"), e("l1")], Some(rx90))
        .outboard(3, [e("-0.4"), e("0.1"), e("0.2")])
        .build()
        .unwrap();
    let b2 = Body::rigid(2)
        .mass(e("m2"))
        .com(com(2))
        .inertia(inertia(2))
        .outboard(5, [e("0"), e("0"), e("-l2")])
        .build()
        .unwrap();
    let b3 = Body::rigid(3)
        .mass(e("m3"))
        .com(com(3))
        .inertia(inertia(3))
        .outboard(4, [e("0.2"), e("0"), e("0")])
        .build()
        .unwrap();
    let b4 = Body::rigid(4).mass(e("m4")).com(com(4)).inertia(inertia(4)).build().unwrap();
    let b5 = Body::rigid(5).mass(e("m5")).com(com(5)).inertia(inertia(5)).build().unwrap();
    MultibodySystem::builder()
        .joint(free)
        .joint(sph)
        .joint(cyl)
        .joint(screw)
        .joint(uni)
        .body(b1)
        .body(b2)
        .body(b3)
        .body(b4)
        .body(b5)
        .chain(&[(1, 1), (2, 2), (5, 5)])
        .chain(&[(1, 1), (3, 3), (4, 4)])
        .gravity([e("0.1"), e("-0.2"), e("-g")])
        .build()
        .unwrap()
}

#[test]
fn every_builtin_kind_matches_crba_and_rnea() {
    check(&zoo(), 2);
}
