//! The recursive Newton–Euler inverse dynamics (`inverse_dynamics`) equal `M a + C p + F − Q`
//! of `create_model_sim`, and `∂τ/∂a` equals `M`, at random states of models with what the
//! robot checks against Pinocchio do not have: contact wrenches at nodes that depend on the
//! velocities, a terrain function and a torsion-bar potential (the tracked vehicle), a custom
//! planar joint with a symbolic axis (the steering vehicle) and a rotated chain with
//! rotor inertias (armature). The derivatives of the forward dynamics agree with finite
//! differences on the steering vehicle and the chain, and the compiled derivatives refuse bad
//! input naming it.

use nalgebra::DMatrix;
use poincare_cas::{Expr, Tape, free_symbols_all};
use poincare_model::Interpreter;
use poincare_multibody::models::{TRACKED_VEHICLE_VALUES, rotated_chain, steering_vehicle, tracked_vehicle};
use poincare_multibody::{
    Body, CompiledDerivatives, Joint, MultibodyError, MultibodySystem, create_model_sim,
    forward_dynamics_derivatives, inverse_dynamics_derivatives, replace_function_all,
};
use rand::{Rng, SeedableRng};

/// Checks τ against the equations and ∂p'/∂(q, p, τ) against finite differences at `states`
/// random states (`values` fixes some symbols, the rest are drawn in [-1, 1]); returns the
/// largest relative differences (τ, ∂τ/∂a, derivatives).
fn check(sys: &MultibodySystem, values: &[(&str, f64)], states: usize, derivatives: bool) -> (f64, f64, f64) {
    let eq = create_model_sim(sys).unwrap();
    let idd = inverse_dynamics_derivatives(sys).unwrap();
    let d = forward_dynamics_derivatives(sys).unwrap();
    let id = &idd.id;
    let n = id.p.len();
    assert_eq!((&id.q, &id.p), (&eq.q, &eq.p));
    // M a + C p + F − Q, τ, ∂τ/∂a and M, then p' and its derivatives.
    let mut roots: Vec<Expr> = (0..n)
        .map(|r| Expr::add_all((0..n).map(|c| eq.m[(r, c)] * id.a[c])) + eq.cp[r] + eq.f[r] - eq.q_forces[r])
        .collect();
    roots.extend(&id.tau);
    roots.extend(idd.dtau_da.as_slice());
    roots.extend(eq.m.as_slice());
    let k0 = roots.len();
    roots.extend(&d.p_dot);
    if derivatives {
        roots.extend(d.dpdot_dq.as_slice());
        roots.extend(d.dpdot_dp.as_slice());
        roots.extend(d.dpdot_dtau.as_slice());
    }
    let roots = replace_function_all(&roots, "zeta", |a| 0.05 * a.sin(), |a| 0.05 * a.cos()).unwrap();
    let symbols = free_symbols_all(&roots);
    let tape = Tape::compile(&roots, &symbols).unwrap();
    let pdot = Tape::compile(&roots[k0..k0 + n], &symbols).unwrap();
    let vars: Vec<Option<usize>> =
        d.q.iter().chain(&d.p).chain(&d.tau).map(|s| symbols.iter().position(|x| x == s)).collect();
    let rel = |a: &[f64], b: &[f64]| {
        let e: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
        e / b.iter().map(|y| y * y).sum::<f64>().sqrt().max(f64::MIN_POSITIVE)
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(23);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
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
        let mut out = vec![0.0; roots.len()];
        tape.eval(&x, &mut vec![0.0; tape.scratch_len()], &mut out).unwrap();
        let nn = n * n;
        worst.0 = worst.0.max(rel(&out[n..2 * n], &out[..n]));
        worst.1 = worst.1.max(rel(&out[2 * n..2 * n + nn], &out[2 * n + nn..2 * n + 2 * nn]));
        let m = DMatrix::from_row_slice(n, n, &out[2 * n + nn..2 * n + 2 * nn]);
        assert!(m.clone().lu().solve(&DMatrix::identity(n, n)).is_some(), "M is invertible");
        // Fourth-order central differences of p' in every variable.
        let h = 1e-3;
        let mut scratch = vec![0.0; pdot.scratch_len()];
        let mut f = |dx: usize, s: f64| {
            let mut y = x.clone();
            y[dx] += s * h;
            let mut o = vec![0.0; n];
            pdot.eval(&y, &mut scratch, &mut o).unwrap();
            o
        };
        let (nq, derivs) = (d.q.len(), &out[k0 + n..]);
        for (c, &v) in vars.iter().enumerate().filter(|_| derivatives) {
            // A variable p' does not depend on has a zero derivative.
            let numeric: Vec<f64> = match v {
                Some(v) => {
                    let (p2, p1, m1, m2) = (f(v, 2.0), f(v, 1.0), f(v, -1.0), f(v, -2.0));
                    (0..n).map(|r| (-p2[r] + 8.0 * p1[r] - 8.0 * m1[r] + m2[r]) / (12.0 * h)).collect()
                }
                None => vec![0.0; n],
            };
            // Row-major blocks: ∂p'/∂q (n × nq), ∂p'/∂p (n × n), ∂p'/∂τ (n × n).
            let ours: Vec<f64> = (0..n)
                .map(|r| match c {
                    c if c < nq => derivs[r * nq + c],
                    c if c < nq + n => derivs[n * nq + r * n + c - nq],
                    c => derivs[n * nq + nn + r * n + c - nq - n],
                })
                .collect();
            let scale = derivs.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let e = ours.iter().zip(&numeric).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / scale;
            worst.2 = worst.2.max(e);
        }
    }
    worst
}

#[test]
fn the_tracked_vehicle_inverse_dynamics_and_derivatives_agree() {
    let (t, m, d) = check(&tracked_vehicle().unwrap(), TRACKED_VEHICLE_VALUES, 4, false);
    // Its terrain function's second derivative has no value: the derivatives are checked on
    // the other models.
    println!("tracked vehicle: τ {t:.1e}, ∂τ/∂a vs M {m:.1e}");
    assert!(t < 1e-10 && m < 1e-12 && d == 0.0, "tracked vehicle: {t:e} {m:e}");
}

#[test]
fn the_steering_vehicle_inverse_dynamics_and_derivatives_agree() {
    let (t, m, d) = check(&steering_vehicle().unwrap(), &[], 4, true);
    println!("steering vehicle: τ {t:.1e}, ∂τ/∂a vs M {m:.1e}, derivatives vs finite differences {d:.1e}");
    assert!(t < 1e-10 && m < 1e-12 && d < 1e-7, "steering vehicle: {t:e} {m:e} {d:e}");
}

#[test]
fn a_rotated_chain_with_armature_inverse_dynamics_and_derivatives_agree() {
    let base = rotated_chain(4, 2).unwrap();
    let mut b = MultibodySystem::builder().gravity(base.gravity());
    for (&k, a) in base.body_order().iter().zip([0.02, 0.5, 0.003, 0.1]) {
        let j = base.joint(k).unwrap().clone().with_armature(vec![Expr::float(a)]).unwrap();
        b = b.joint(j).body(base.body(k).unwrap().clone());
    }
    let chain: Vec<(u32, u32)> = base.body_order().iter().map(|&k| (k, k)).collect();
    let (t, m, d) = check(&b.chain(&chain).build().unwrap(), &[], 4, true);
    println!("rotated chain with armature: τ {t:.1e}, ∂τ/∂a vs M {m:.1e}, derivatives {d:.1e}");
    assert!(t < 1e-10 && m < 1e-12 && d < 1e-8, "rotated chain with armature: {t:e} {m:e} {d:e}");
}

#[test]
fn compiled_derivatives_refuse_bad_input_naming_it() {
    // A massless body at the end of a revolute joint: M is singular.
    let j = |n: u32, q: &str, p: &str| Joint::revolute(n, [0, 0, 1].map(Expr::int), q, p).unwrap();
    let arm = Body::rigid(1)
        .mass(Expr::int(1))
        .com([Expr::int(1), 0.into(), 0.into()])
        .outboard(2, [Expr::int(2), 0.into(), 0.into()])
        .build()
        .unwrap();
    let hand = Body::rigid(2).mass(Expr::int(0)).build().unwrap();
    let sys = MultibodySystem::builder()
        .joint(j(1, "a", "w"))
        .joint(j(2, "b", "v"))
        .body(arm)
        .body(hand)
        .chain(&[(1, 1), (2, 2)])
        .build()
        .unwrap();
    let d = forward_dynamics_derivatives(&sys).unwrap();
    let mut f = CompiledDerivatives::<Interpreter>::new(&d, false).unwrap();
    let mut out = f.values();
    let e = f.eval(&[0.0], &[0.0, 0.0], &[0.0, 0.0], &[], &mut out).unwrap_err();
    assert!(matches!(&e, MultibodyError::ValueLength { what, expected: 2, got: 1 } if what == "q"), "{e}");
    let e = f.eval(&[0.0, 0.0], &[0.0, f64::NAN], &[0.0, 0.0], &[], &mut out).unwrap_err();
    assert!(matches!(&e, MultibodyError::NonFiniteValue { what, index: 1, .. } if what == "p"), "{e}");
    assert_eq!(e.to_string(), "p[1] is NaN: the values must be finite");
    let e = f.eval(&[0.1, 0.2], &[0.3, 0.4], &[0.0, 0.0], &[], &mut out).unwrap_err();
    assert!(matches!(e, MultibodyError::SingularMass), "{e}");
    assert!(out.p_dot.iter().all(|v| *v == 0.0), "nothing is written on an error");
}
