//! Joint and system kinematics: the convention's X, H, V in closed form, and positions
//! against finite differences of velocities.

use poincare_cas::{Expr, eval_all};
use poincare_multibody::{
    Joint, JointParams, SystemKinematics, joint_kind, joint_kinematics, models, simplify,
};
use rustc_hash::FxHashMap;

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

fn point(vals: &[(&str, f64)]) -> FxHashMap<Expr, f64> {
    vals.iter().map(|(n, v)| (sym(n), *v)).collect()
}

#[test]
fn universal_joint_h_follows_the_compound_formula() {
    let j =
        joint_kind("universal", 1).unwrap().build(&JointParams::new(1, &["a", "b"], &["wa", "wb"])).unwrap();
    let k = joint_kinematics(&j).unwrap();
    let h = k.h();
    let b = sym("b");
    // First column: e_x seen through Ry(b): (cos b, 0, sin b).
    assert_eq!((h[(0, 0)], h[(1, 0)], h[(2, 0)]), (b.cos(), Expr::zero(), b.sin()));
    assert_eq!((h[(0, 1)], h[(1, 1)], h[(2, 1)]), (Expr::zero(), Expr::one(), Expr::zero()));
    // Lagrange's case: V is the identity.
    assert_eq!(k.v(), poincare_cas::Matrix::identity(2));
}

#[test]
fn spherical_v_is_the_inverse_euler_rate_matrix() {
    let j = Joint::spherical(1, "xyz", ["a", "b", "c"], ["w1", "w2", "w3"]).unwrap();
    let k = joint_kinematics(&j).unwrap();
    let v = k.v();
    let pt = point(&[("a", 0.3), ("b", -0.7), ("c", 1.1)]);
    let (b, c) = (-0.7f64, 1.1f64);
    // Body-fixed xyz: ω = Rz(c)ᵀRy(b)ᵀ e_x a' + Rz(c)ᵀ e_y b' + e_z c'; its inverse has
    // first row (cos c / cos b, −sin c / cos b, 0).
    let got = eval_all(v.as_slice(), &pt).unwrap();
    approx::assert_relative_eq!(got[0], c.cos() / b.cos(), max_relative = 1e-12);
    approx::assert_relative_eq!(got[1], -c.sin() / b.cos(), max_relative = 1e-12);
    approx::assert_relative_eq!(got[2], 0.0, epsilon = 1e-14);
    approx::assert_relative_eq!(got[8], 1.0, max_relative = 1e-12);
    // X is Rx(a) Ry(b) Rz(c).
    let x = k.x();
    let r02 = simplify(x[(0, 2)]);
    assert_eq!(r02, sym("b").sin());
}

#[test]
fn planar_joint_reproduces_the_vehicle_v() {
    let j = joint_kind("planar", 1)
        .unwrap()
        .build(&JointParams::new(1, &["theta", "x", "y"], &["wth", "vx", "vy"]))
        .unwrap();
    let v = joint_kinematics(&j).unwrap().v();
    let (z, o, th) = (Expr::zero(), Expr::one(), sym("theta"));
    assert_eq!(
        v,
        poincare_cas::Matrix::from_rows(vec![
            vec![o, z, z],
            vec![z, th.cos(), -th.sin()],
            vec![z, th.sin(), th.cos()]
        ])
        .unwrap()
    );
}

#[test]
fn tip_velocity_is_the_derivative_of_the_tip_position() {
    let sys = models::pendulum_chain(3).unwrap();
    let kin = SystemKinematics::new(&sys).unwrap();
    let tip = kin.node_position(&sys, 4).unwrap();
    let l3 = sym("l3");
    let vel = kin.point_velocity(3, [Expr::zero(), Expr::zero(), -l3]).unwrap();
    let mut pt = point(&[("l1", 0.5), ("l2", 0.7), ("l3", 0.4), ("q1", 0.3), ("q2", -0.4), ("q3", 0.9)]);
    let rates = [0.2, -0.5, 0.8];
    for (i, r) in rates.iter().enumerate() {
        pt.insert(sym(&format!("w{}", i + 1)), *r);
    }
    let v = eval_all(&vel, &pt).unwrap();
    // The point Jacobian times p is the same velocity.
    let jac = kin.point_jacobian(3, [Expr::zero(), Expr::zero(), -l3]).unwrap();
    let jv = eval_all(jac.as_slice(), &pt).unwrap();
    for k in 0..3 {
        let s: f64 = (0..3).map(|c| jv[3 * k + c] * rates[c]).sum();
        approx::assert_relative_eq!(s, v[k], max_relative = 1e-12, epsilon = 1e-14);
    }
    let h = 1e-6;
    let shifted = |sign: f64| {
        let mut p2 = pt.clone();
        for (i, r) in rates.iter().enumerate() {
            *p2.get_mut(&sym(&format!("q{}", i + 1))).unwrap() += sign * h * r;
        }
        eval_all(&tip, &p2).unwrap()
    };
    let (a, b) = (shifted(1.0), shifted(-1.0));
    for k in 0..3 {
        approx::assert_relative_eq!(v[k], (a[k] - b[k]) / (2.0 * h), max_relative = 1e-7, epsilon = 1e-9);
    }
}

#[test]
fn node_twist_of_the_vehicle_rear_contact() {
    let sys = models::steering_vehicle().unwrap();
    let kin = SystemKinematics::new(&sys).unwrap();
    let tw = kin.node_twist(&sys, 3).unwrap();
    let (b, wth) = (sym("b"), sym("wth"));
    assert_eq!(tw[3], sym("vx"));
    assert_eq!(tw[4], sym("vy") - b * wth);
    assert!(kin.node_twist(&sys, 99).is_err());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    /// A revolute joint about any (unnormalized) axis is a rotation that fixes the axis.
    #[test]
    fn revolute_about_any_axis_is_a_rotation_fixing_it(a in -3i64..4, b in -3i64..4, c in 1i64..4, q in -3.0f64..3.0) {
        let j = Joint::revolute(1, [Expr::int(a), Expr::int(b), Expr::int(c)], "t", "w").unwrap();
        let k = joint_kinematics(&j).unwrap();
        let pt = point(&[("t", q)]);
        let x = eval_all(k.x().as_slice(), &pt).unwrap();
        let r = nalgebra::Matrix3::from_fn(|i, j| x[4 * i + j]);
        let n = nalgebra::Vector3::new(a as f64, b as f64, c as f64);
        proptest::prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-12);
        proptest::prop_assert!((r * n - n).norm() < 1e-12 * n.norm());
        proptest::prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        // The turning angle is q·|axis| / |axis| = q about the unit axis.
        let trace = r.trace();
        proptest::prop_assert!(((trace - 1.0) / 2.0 - q.cos()).abs() < 1e-9);
        proptest::prop_assert_eq!(k.v(), poincare_cas::Matrix::identity(1));
    }
}
