//! The articulated-body forward dynamics (`forward_dynamics`) equal the solution of
//! `M p' = Q − C p − F` from `create_model_sim` at random states: the rotated chains, the
//! tracked vehicle (contact wrenches at nodes, a terrain function, torsion-bar potential), the
//! steering vehicle (a custom planar joint, a symbolic axis) and a chain of every built-in
//! multi-degree-of-freedom joint kind (free, universal, spherical, cylindrical, planar; motion
//! subspaces that depend on q). Flexible bodies and constraints are refused.

use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, Matrix, Tape, free_symbols_all};
use poincare_multibody::models::{TRACKED_VEHICLE_VALUES, rotated_chain, steering_vehicle, tracked_vehicle};
use poincare_multibody::{
    Body, Constraint, FirstOrder, Force, JointParams, MultibodyError, MultibodySystem, ParamValue,
    create_model_sim, forward_dynamics, joint_kind, models, replace_function_all,
};
use rand::{Rng, SeedableRng};

/// Largest relative difference (2-norm) between the two forward dynamics over `states`
/// random states; `values` fixes some symbols, the rest (q, p, inputs) are drawn in [-1, 1];
/// the terrain function `zeta` of the tracked vehicle becomes `0.05 sin`.
fn compare(sys: &MultibodySystem, values: &[(&str, f64)], states: usize) -> f64 {
    let eq = create_model_sim(sys).unwrap();
    let fo = FirstOrder::new(&eq);
    let fd = forward_dynamics(sys).unwrap();
    assert_eq!(fd.q, fo.q);
    assert_eq!(fd.p, fo.p);
    let n = fo.p.len();
    let mut roots: Vec<Expr> = fo.m.as_slice().to_vec();
    roots.extend(&fo.rhs);
    roots.extend(&fd.p_dot);
    roots.extend(&fd.q_dot);
    roots.extend(&fo.q_dot);
    let roots = replace_function_all(&roots, "zeta", |a| 0.05 * a.sin(), |a| 0.05 * a.cos()).unwrap();
    let symbols = free_symbols_all(&roots);
    let tape = Tape::compile(&roots, &symbols).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut worst = 0.0f64;
    for _ in 0..states {
        let x: Vec<f64> = symbols
            .iter()
            .map(|s| {
                values
                    .iter()
                    .find(|(name, _)| Expr::symbol(name) == *s)
                    .map_or_else(|| rng.random_range(-1.0..1.0), |v| v.1)
            })
            .collect();
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = vec![0.0; roots.len()];
        tape.eval(&x, &mut scratch, &mut out).unwrap();
        let m = DMatrix::from_row_slice(n, n, &out[..n * n]);
        let rhs = DVector::from_row_slice(&out[n * n..n * n + n]);
        let solved = m.lu().solve(&rhs).expect("M is invertible");
        let aba = &out[n * n + n..n * n + 2 * n];
        let d: f64 = solved.iter().zip(aba).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        worst = worst.max(d / solved.norm().max(f64::MIN_POSITIVE));
        let nq = fd.q.len();
        let (qa, qb) = out[n * n + 2 * n..].split_at(nq);
        assert_eq!(qa, qb, "q' = V p is the same");
    }
    worst
}

#[test]
fn rotated_chains_agree_with_the_mass_matrix_solve() {
    for (n, seed) in [(1, 1), (5, 3), (20, 1), (40, 1)] {
        let e = compare(&rotated_chain(n, seed).unwrap(), &[], 5);
        println!("rotated {n}-link chain: max relative difference {e:.1e}");
        assert!(e < 1e-9, "rotated {n}-link chain (seed {seed}): {e:e}");
    }
}

#[test]
fn the_tracked_vehicle_agrees_with_the_mass_matrix_solve() {
    let sys = tracked_vehicle().unwrap();
    // Near the static height, so that some wheels touch the ground; q and p random.
    let e = compare(&sys, TRACKED_VEHICLE_VALUES, 8);
    println!("tracked vehicle: max relative difference {e:.1e}");
    assert!(e < 1e-9, "tracked vehicle: {e:e}");
}

#[test]
fn the_steering_vehicle_agrees_with_the_mass_matrix_solve() {
    let sys = steering_vehicle().unwrap();
    let e = compare(&sys, &[], 8);
    println!("steering vehicle: max relative difference {e:.1e}");
    assert!(e < 1e-9, "steering vehicle: {e:e}");
}

#[test]
fn the_pendulum_chain_agrees_with_the_mass_matrix_solve() {
    let sys = models::pendulum_chain(4).unwrap();
    // Positive masses, inertias and lengths.
    let mut values: Vec<(String, f64)> = Vec::new();
    for i in 1..=4 {
        for (s, v) in [
            ("m", 1.0 + 0.1 * i as f64),
            ("l", 0.5 + 0.1 * i as f64),
            ("Ix", 0.1),
            ("Iy", 0.12),
            ("Iz", 0.09),
        ] {
            values.push((format!("{s}{i}"), v));
        }
    }
    values.push(("g".into(), 9.81));
    let values: Vec<(&str, f64)> = values.iter().map(|(s, v)| (s.as_str(), *v)).collect();
    let e = compare(&sys, &values, 8);
    println!("pendulum chain: max relative difference {e:.1e}");
    assert!(e < 1e-9, "pendulum chain: {e:e}");
}

/// A joint of a registered kind with numeric parameters.
fn joint(kind: &str, number: u32, dof: usize, vectors: &[(&str, [f64; 3])]) -> poincare_multibody::Joint {
    let q: Vec<String> = (0..dof).map(|i| format!("q{number}_{i}")).collect();
    let p: Vec<String> = (0..dof).map(|i| format!("p{number}_{i}")).collect();
    let q: Vec<&str> = q.iter().map(String::as_str).collect();
    let p: Vec<&str> = p.iter().map(String::as_str).collect();
    let mut params = JointParams::new(number, &q, &p);
    for (name, v) in vectors {
        params.values.insert((*name).into(), ParamValue::Vector(v.map(Expr::float).to_vec()));
    }
    joint_kind(kind, number).unwrap().build(&params).unwrap()
}

/// A rigid body with float data and outboard entry `next` at a rotated location.
fn body(number: u32, next: Option<u32>, rng: &mut rand::rngs::StdRng) -> Body {
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let com = [u(-0.1, 0.1), u(-0.1, 0.1), u(0.0, 0.2)].map(Expr::float);
    let (a, b, c) = (u(0.05, 0.1), u(0.05, 0.1), u(0.05, 0.1));
    let off = u(-0.01, 0.01);
    let inertia = [[a, off, 0.0], [off, b, 0.0], [0.0, 0.0, c]].map(|r| r.map(Expr::float));
    let location = [u(-0.3, 0.3), u(-0.3, 0.3), u(0.1, 0.4)].map(Expr::float);
    let s = u(-1.0, 1.0).sin();
    let cs = (1.0 - s * s).sqrt();
    // A rotation about x by asin(s).
    let orientation = [[1.0, 0.0, 0.0], [0.0, cs, -s], [0.0, s, cs]].map(|r| r.map(Expr::float));
    let mut builder = Body::rigid(number).mass(Expr::float(u(0.5, 3.0))).com(com).inertia(inertia);
    if let Some(j) = next {
        builder = builder.outboard_oriented(j, location, Some(orientation));
    }
    builder.build().unwrap()
}

#[test]
fn a_chain_of_every_multi_dof_joint_kind_agrees_with_the_mass_matrix_solve() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let joints = [
        joint("free", 1, 6, &[]),
        joint("universal", 2, 2, &[("axis1", [0.3, 0.4, 1.0]), ("axis2", [1.0, 0.0, 0.0])]),
        joint("spherical", 3, 3, &[]),
        joint("cylindrical", 4, 2, &[("axis", [0.0, 0.6, 0.8])]),
        joint("planar", 5, 3, &[]),
        joint("revolute", 6, 1, &[("axis", [0.0, 1.0, 0.0])]),
        joint("prismatic", 7, 1, &[("axis", [0.6, 0.0, 0.8])]),
    ];
    let mut b = MultibodySystem::builder().gravity([0.0, -1.0, -9.81].map(Expr::float));
    let mut chain = Vec::new();
    for (k, j) in joints.into_iter().enumerate() {
        let n = k as u32 + 1;
        let next = (n < 7).then_some(n + 1);
        b = b.joint(j).body(body(n, next, &mut rng));
        chain.push((n, n));
    }
    let sys = b
        .chain(&chain)
        .force(Force::Joint { joint: 6, values: vec![Expr::symbol("T6")] })
        .potential(Expr::float(3.0) * Expr::symbol("q6_0").powi(2))
        .build()
        .unwrap();
    // Keep the Euler angles of the free and spherical joints away from their singularity.
    let values = [("q1_1", 0.2), ("q3_1", -0.4)];
    let e = compare(&sys, &values, 8);
    println!("multi-dof chain: max relative difference {e:.1e}");
    assert!(e < 1e-9, "multi-dof chain: {e:e}");
}

#[test]
fn flexible_bodies_and_constraints_are_refused() {
    let beam = models::flexible_beam().unwrap();
    assert!(matches!(forward_dynamics(&beam), Err(MultibodyError::BodyData { .. })));
    let j = poincare_multibody::Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    let b = Body::rigid(1).mass(Expr::one()).com([Expr::one(), 0.into(), 0.into()]).build().unwrap();
    let sys = MultibodySystem::builder()
        .joint(j)
        .body(b)
        .chain(&[(1, 1)])
        .constraint(Constraint::Pfaffian(Matrix::row(&[Expr::one()])))
        .build()
        .unwrap();
    assert!(matches!(forward_dynamics(&sys), Err(MultibodyError::Constraint { .. })));
}

#[test]
fn armature_adds_to_the_diagonal_of_m_and_to_the_articulated_inertias() {
    // The rotated 3-link chain with rotor inertias on its joints.
    let base = rotated_chain(3, 1).unwrap();
    let armature = [0.02, 0.5, 0.003];
    let mut b = MultibodySystem::builder().gravity(base.gravity());
    for (&k, a) in base.body_order().iter().zip(armature) {
        let j = base.joint(k).unwrap().clone().with_armature(vec![Expr::float(a)]).unwrap();
        b = b.joint(j).body(base.body(k).unwrap().clone());
    }
    let chain: Vec<(u32, u32)> = base.body_order().iter().map(|&k| (k, k)).collect();
    let sys = b.chain(&chain).build().unwrap();
    // M gains exactly diag(a).
    let (m0, m1) = (create_model_sim(&base).unwrap().m, create_model_sim(&sys).unwrap().m);
    for i in 0..3 {
        for j in 0..3 {
            let d = m1[(i, j)] - m0[(i, j)];
            let at: Vec<(Expr, f64)> = free_symbols_all(&[d]).into_iter().map(|s| (s, 0.37)).collect();
            let want = if i == j { armature[i] } else { 0.0 };
            let got = d.eval(&at).unwrap();
            assert!((got - want).abs() < 1e-12, "M[{i}][{j}] changed by {got}");
        }
    }
    // The articulated-body algorithm takes them too: it equals the M solve.
    let worst = compare(&sys, &[], 5);
    assert!(worst < 1e-12, "ABA vs M solve with armature: {worst}");
    // A wrong count is refused naming the joint.
    let j = base.joint(base.body_order()[0]).unwrap().clone();
    assert!(matches!(j.with_armature(vec![]), Err(MultibodyError::JointDimensions { .. })));
}
