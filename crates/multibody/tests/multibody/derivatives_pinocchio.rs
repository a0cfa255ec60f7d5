//! The derivatives of the forward dynamics (`forward_dynamics_derivatives`) and the inverse
//! dynamics with their derivatives (`inverse_dynamics_derivatives`), all compiled by the JIT, of
//! the robots of example-robot-data (UR5, Panda, Solo12, ANYmal C, Talos full) agree with
//! Pinocchio's `computeABADerivatives`, `aba`, `computeRNEADerivatives` and `rnea` at random
//! states, and `∂p'/∂q`, `∂p'/∂p`, `∂p'/∂τ` with fourth-order finite differences of `p'`;
//! relative error (Frobenius norm) below 1e-8.
//!
//! Pinocchio differentiates in the tangent space: its free flyer is displaced by
//! `integrate(q, δ)`, a twist `δ` in the root link's own frame, which moves our coordinates
//! (zyx Euler angles and position) by `V(q) δ`; ours are compared as `∂/∂q · V(q)`
//! (`dpdot_dq_tangent`), rows and columns in Pinocchio's velocity order.

use std::io::Write;
use std::process::{Command, Stdio};

use poincare_cas::{Expr, Tape};
use poincare_jit::Jit;
use poincare_multibody::{
    CompiledDerivatives, CompiledInverseDerivatives, CompiledInverseDynamics, FLOATING_BASE_P,
    FLOATING_BASE_Q, UrdfJointKind, UrdfModel, UrdfOptions, derivative_factors, forward_dynamics_derivatives,
    inverse_dynamics_derivatives, load_urdf_model,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::robot_file;

const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/pinocchio_derivatives.py");

fn peer(request: &Value) -> Value {
    let mut child = Command::new("python3")
        .arg(PEER)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run python3");
    child.stdin.take().expect("stdin").write_all(request.to_string().as_bytes()).expect("write request");
    let out = child.wait_with_output().expect("wait for python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON from the peer");
    if let Some(e) = v.get("error") {
        panic!("Pinocchio peer: {e}");
    }
    v
}

/// `|a − b| / |b|` over all entries.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(f64::MIN_POSITIVE)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// Pinocchio's `rows` (row-major, its velocity order) in our order, column-major: entry
/// `(r, c)` of ours is Pinocchio's `(perm[r], perm[c])`.
fn ours_from_rows(rows: &Value, perm: &[usize]) -> Vec<f64> {
    let m: Vec<Vec<f64>> = rows.as_array().expect("rows").iter().map(floats).collect();
    let n = perm.len();
    (0..n * n).map(|i| m[perm[i % n]][perm[i / n]]).collect()
}

/// `V(q)` at a point, `n_q × n` row-major.
fn v_at(v: &poincare_cas::Matrix, layout: &[Expr], x: &[f64]) -> Vec<f64> {
    let tape = Tape::compile(v.as_slice(), layout).expect("V depends on q");
    let mut out = vec![0.0; v.as_slice().len()];
    tape.eval(x, &mut vec![0.0; tape.scratch_len()], &mut out).expect("V evaluates");
    out
}

fn check(relative: &str, floating: bool, states: usize) {
    let Some(path) = robot_file(relative) else { return };
    let options =
        UrdfOptions { floating_base: floating, mimic_as_independent: true, ..UrdfOptions::default() };
    let model: UrdfModel = load_urdf_model(&path, &options).unwrap_or_else(|e| panic!("{relative}: {e}"));
    let t0 = std::time::Instant::now();
    let d = forward_dynamics_derivatives(&model.system).unwrap();
    let idd = inverse_dynamics_derivatives(&model.system).unwrap();
    let derive = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let mut jit = CompiledDerivatives::<Jit>::new(&d, true).unwrap();
    let compile = t0.elapsed().as_secs_f64();
    let mut jit_coords = CompiledDerivatives::<Jit>::new(&d, false).unwrap();
    let t0 = std::time::Instant::now();
    let factors = derivative_factors(&model.system).unwrap();
    let mut jit_factors = CompiledDerivatives::<Jit>::from_factors(&factors, true).unwrap();
    let factors_s = t0.elapsed().as_secs_f64();
    let mut id = CompiledInverseDynamics::<Jit>::new(&idd.id).unwrap();
    let mut id_jit = CompiledInverseDerivatives::<Jit>::new(&idd, true).unwrap();
    let fd_layout: Vec<Expr> = d.q.iter().chain(&d.p).chain(&d.tau).chain(&model.inputs).copied().collect();
    let pdot_tape = Tape::compile(&d.p_dot, &fd_layout).expect("p' depends on q, p, τ and the inputs");
    assert!(jit.parameters().iter().all(|s| model.inputs.contains(s)), "only the inputs remain");
    let (q, p) = (&d.q, &d.p);
    let (n, nq) = (p.len(), q.len());
    let pos = |syms: &[Expr], name: Expr| syms.iter().position(|x| *x == name).expect("a known symbol");
    let mut rng = rand::rngs::StdRng::seed_from_u64(29);
    let mut points = Vec::new();
    let mut requests = Vec::new();
    for _ in 0..states {
        let mut qv: Vec<f64> = (0..nq).map(|_| rng.random_range(-1.0..1.0)).collect();
        let pv: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let tv: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let av: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut joints = serde_json::Map::new();
        let mut base = Value::Null;
        for j in &model.joints {
            match j.kind {
                UrdfJointKind::Fixed => {}
                UrdfJointKind::FloatingBase => {
                    let qi = |k: usize| pos(q, Expr::symbol(FLOATING_BASE_Q[k]));
                    qv[qi(0)] = rng.random_range(-3.0..3.0);
                    let qb: Vec<f64> = (0..6).map(|k| qv[qi(k)]).collect();
                    let at = |x: &[f64]| -> Vec<f64> {
                        FLOATING_BASE_P.iter().map(|s| x[pos(p, Expr::symbol(s))]).collect()
                    };
                    let (pb, tb, ab) = (at(&pv), at(&tv), at(&av));
                    // Ours (ωz, ωy, ωx, vx, vy, vz); Pinocchio's (vx, vy, vz, ωx, ωy, ωz).
                    base = json!({
                        "yaw_pitch_roll": [qb[0], qb[1], qb[2]],
                        "xyz": [qb[3], qb[4], qb[5]],
                        "w_body": [pb[2], pb[1], pb[0]],
                        "v_body": [pb[3], pb[4], pb[5]],
                        "t_body": [tb[2], tb[1], tb[0]],
                        "f_body": [tb[3], tb[4], tb[5]],
                        "a_ang": [ab[2], ab[1], ab[0]],
                        "a_lin": [ab[3], ab[4], ab[5]],
                    });
                }
                _ => {
                    let k = pos(p, j.p[0]);
                    joints.insert(j.name.clone(), json!([qv[pos(q, j.q[0])], pv[k], tv[k], av[k]]));
                }
            }
        }
        requests.push(json!({"joints": joints, "base": base}));
        points.push((qv, pv, tv, av));
    }
    let answer = peer(&json!({"urdf": path, "floating": floating, "states": requests}));
    let mut perm = vec![usize::MAX; n];
    for row in answer["joints"].as_array().expect("joints") {
        let (name, iv, nv) =
            (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize, row[2].as_u64().unwrap());
        if nv == 6 {
            for (k, s) in FLOATING_BASE_P.iter().enumerate() {
                perm[pos(p, Expr::symbol(s))] = iv + [5, 4, 3, 0, 1, 2][k];
            }
        } else {
            let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
            perm[pos(p, j.p[0])] = iv;
        }
    }
    assert!(perm.iter().all(|&k| k < n), "every coordinate is matched by name");
    let zeros = vec![0.0; model.inputs.len()];
    let mut worst = [0.0f64; 8];
    let mut worst_fd = 0.0f64;
    let mut worst_factors = 0.0f64;
    for (k, ((qv, pv, tv, av), r)) in points.iter().zip(answer["results"].as_array().unwrap()).enumerate() {
        let mut out = jit.values();
        jit.eval(qv, pv, tv, &zeros, &mut out).unwrap();
        let vector = |key: &str| -> Vec<f64> {
            let x = floats(&r[key]);
            perm.iter().map(|&i| x[i]).collect()
        };
        let mut tau = vec![0.0; n];
        id.eval(qv, pv, av, &zeros, &mut tau).unwrap();
        let mut idv = id_jit.values();
        id_jit.eval(qv, pv, av, &zeros, &mut idv).unwrap();
        assert_eq!(idv.tau, tau, "both compiled inverse dynamics give the same τ");
        let nn = n * n;
        // The factors' construction gives the same numbers up to rounding.
        let mut viaf = jit_factors.values();
        jit_factors.eval(qv, pv, tv, &zeros, &mut viaf).unwrap();
        for (what, a, b) in [
            ("p'", &viaf.p_dot, &out.p_dot),
            ("∂p'/∂q", &viaf.dpdot_dq, &out.dpdot_dq),
            ("∂p'/∂p", &viaf.dpdot_dp, &out.dpdot_dp),
            ("M⁻¹", &viaf.dpdot_dtau, &out.dpdot_dtau),
        ] {
            let e = rel(a, b);
            worst_factors = worst_factors.max(e);
            assert!(e < 1e-10, "{relative}, state {k}: {what} from the factors differs by {e:e}");
        }
        let pairs: [(&str, &[f64], Vec<f64>); 8] = [
            ("aba", &out.p_dot, vector("aba")),
            ("ddq_dq", &out.dpdot_dq, ours_from_rows(&r["ddq_dq"], &perm)),
            ("ddq_dv", &out.dpdot_dp, ours_from_rows(&r["ddq_dv"], &perm)),
            ("ddq_dtau", &out.dpdot_dtau, ours_from_rows(&r["ddq_dtau"], &perm)),
            ("rnea", &tau, vector("rnea")),
            ("dtau_dq", &idv.dtau_dq, ours_from_rows(&r["dtau_dq"], &perm)),
            ("dtau_dv", &idv.dtau_dp, ours_from_rows(&r["dtau_dv"], &perm)),
            ("dtau_da", &idv.dtau_da, ours_from_rows(&r["dtau_da"], &perm)),
        ];
        for (i, (what, ours, theirs)) in pairs.iter().enumerate() {
            let e = rel(ours, theirs);
            worst[i] = worst[i].max(e);
            assert!(e < 1e-8, "{relative}, state {k}: {what} differs from Pinocchio's by {e:e}");
        }
        // Fourth-order central differences of p' in q (coordinates), p and τ.
        let mut coords = jit_coords.values();
        jit_coords.eval(qv, pv, tv, &zeros, &mut coords).unwrap();
        let base: Vec<f64> = qv.iter().chain(pv).chain(tv).chain(&zeros).copied().collect();
        let mut scratch = vec![0.0; pdot_tape.scratch_len()];
        let mut f = |x: &[f64]| {
            let mut y = vec![0.0; n];
            pdot_tape.eval(x, &mut scratch, &mut y).unwrap();
            y
        };
        let h = 1e-3;
        let mut numeric = Vec::with_capacity(n * (nq + 2 * n));
        for c in 0..nq + 2 * n {
            let at = |s: f64| {
                let mut x = base.clone();
                x[c] += s * h;
                x
            };
            let (p2, p1, m1, m2) = (f(&at(2.0)), f(&at(1.0)), f(&at(-1.0)), f(&at(-2.0)));
            numeric.extend((0..n).map(|r| (-p2[r] + 8.0 * p1[r] - 8.0 * m1[r] + m2[r]) / (12.0 * h)));
        }
        for (what, ours, theirs) in [
            ("∂p'/∂q", &coords.dpdot_dq[..], &numeric[..n * nq]),
            ("∂p'/∂p", &coords.dpdot_dp[..], &numeric[n * nq..n * (nq + n)]),
            ("∂p'/∂τ", &coords.dpdot_dtau[..], &numeric[n * (nq + n)..]),
        ] {
            let e = rel(ours, theirs);
            worst_fd = worst_fd.max(e);
            assert!(e < 1e-8, "{relative}, state {k}: {what} differs from finite differences by {e:e}");
        }
        // The tangent form is ∂p'/∂q · V(q).
        let layout: Vec<Expr> = q.to_vec();
        let vq = v_at(&d.v, &layout, qv);
        let product: Vec<f64> = (0..nn)
            .map(|i| (0..nq).map(|m| coords.dpdot_dq[i % n + n * m] * vq[m * n + i / n]).sum())
            .collect();
        assert!(rel(&product, &out.dpdot_dq) < 1e-12, "{relative}: the tangent form is ∂p'/∂q·V");
    }
    println!(
        "{relative}: n = {n}; derivation {derive:.2} s, JIT compile {compile:.2} s; DAG nodes: p' {}, with \
         ∂/∂(q, p, τ) {}; max relative error vs Pinocchio: aba {:.1e}, ddq_dq {:.1e}, ddq_dv {:.1e}, \
         ddq_dtau {:.1e}, rnea {:.1e}, dtau_dq {:.1e}, dtau_dv {:.1e}, dtau_da {:.1e}; vs finite differences {:.1e}; \
         the factors' construction ({factors_s:.2} s to derive and compile) within {worst_factors:.1e}",
        Expr::dag_size_all(&d.p_dot),
        Expr::dag_size_all(
            &d.p_dot
                .iter()
                .chain(d.dpdot_dq.as_slice())
                .chain(d.dpdot_dp.as_slice())
                .chain(d.dpdot_dtau.as_slice())
                .copied()
                .collect::<Vec<_>>()
        ),
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4],
        worst[5],
        worst[6],
        worst[7],
        worst_fd,
    );
}

#[test]
fn ur5_derivatives_agree_with_pinocchio() {
    check("ur_description/urdf/ur5_robot.urdf", false, 3);
}

#[test]
fn panda_derivatives_agree_with_pinocchio() {
    check("panda_description/urdf/panda.urdf", false, 3);
}

#[test]
fn solo12_derivatives_agree_with_pinocchio() {
    check("solo_description/robots/solo12.urdf", true, 3);
}

#[test]
fn anymal_c_derivatives_agree_with_pinocchio() {
    check("anymal_c_simple_description/urdf/anymal.urdf", true, 3);
}

#[test]
fn talos_full_derivatives_agree_with_pinocchio() {
    check("talos_data/robots/talos_full_v2.urdf", true, 2);
}
