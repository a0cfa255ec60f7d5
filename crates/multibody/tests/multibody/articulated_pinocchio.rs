//! The articulated-body forward dynamics (`forward_dynamics`) of the robots of
//! example-robot-data (UR5, Panda, Solo12, ANYmal C, Talos full) agree with Pinocchio's `aba`
//! at random states, relative error below 1e-9.
//!
//! The comparisons run the Pinocchio peer (`pinocchio.rs`), as `urdf.rs` does.

use poincare_cas::{Expr, Tape};
use poincare_multibody::{
    FLOATING_BASE_P, FLOATING_BASE_Q, UrdfJointKind, UrdfModel, UrdfOptions, forward_dynamics,
    load_urdf_model,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::{peer, robot_file};

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(f64::MIN_POSITIVE)
}

/// Compares `forward_dynamics` with Pinocchio's `aba` at 5 random states.
fn check(relative: &str, floating: bool) {
    let Some(path) = robot_file(relative) else { return };
    let options =
        UrdfOptions { floating_base: floating, mimic_as_independent: true, ..UrdfOptions::default() };
    let model: UrdfModel = load_urdf_model(&path, &options).unwrap_or_else(|e| panic!("{relative}: {e}"));
    let fd = forward_dynamics(&model.system).unwrap();
    let (q, p, inputs) = (&fd.q, &fd.p, &model.inputs);
    let n = p.len();
    let layout: Vec<Expr> = q.iter().chain(p).chain(inputs).copied().collect();
    let tape = Tape::compile(&fd.p_dot, &layout).expect("p' depends on q, p and the inputs only");
    let pos = |syms: &[Expr], name: Expr| syms.iter().position(|x| *x == name).expect("a known symbol");
    let mut rng = rand::rngs::StdRng::seed_from_u64(17);
    let mut states = Vec::new();
    let mut requests = Vec::new();
    for _ in 0..5 {
        let mut qv: Vec<f64> = (0..q.len()).map(|_| rng.random_range(-1.0..1.0)).collect();
        let pv: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let uv: Vec<f64> = (0..inputs.len()).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut joints = serde_json::Map::new();
        let mut base = Value::Null;
        for j in &model.joints {
            match j.kind {
                UrdfJointKind::Fixed => {}
                UrdfJointKind::FloatingBase => {
                    let qi = |k: usize| pos(q, Expr::symbol(FLOATING_BASE_Q[k]));
                    qv[qi(0)] = rng.random_range(-3.0..3.0);
                    let qb: Vec<f64> = (0..6).map(|k| qv[qi(k)]).collect();
                    let pb: Vec<f64> = FLOATING_BASE_P.iter().map(|s| pv[pos(p, Expr::symbol(s))]).collect();
                    base = json!({
                        "yaw_pitch_roll": [qb[0], qb[1], qb[2]],
                        "xyz": [qb[3], qb[4], qb[5]],
                        "w_body": [pb[2], pb[1], pb[0]],
                        "v_body": [pb[3], pb[4], pb[5]],
                    });
                }
                _ => {
                    let input = j.input.expect("an actuated joint");
                    let vals = [qv[pos(q, j.q[0])], pv[pos(p, j.p[0])], uv[pos(inputs, input)]];
                    joints.insert(j.name.clone(), json!(vals));
                }
            }
        }
        requests.push(json!({"joints": joints, "base": base}));
        states.push((qv, pv, uv));
    }
    let answer = peer(&json!({"action": "dynamics", "urdf": path, "floating": floating, "states": requests}));
    // For each of our quasi-velocities, Pinocchio's velocity index.
    let mut perm = vec![usize::MAX; n];
    for row in answer["joints"].as_array().expect("joints") {
        let (name, iv, nv) =
            (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize, row[2].as_u64().unwrap());
        if nv == 6 {
            // Ours (ωz, ωy, ωx, vx, vy, vz); Pinocchio's (vx, vy, vz, ωx, ωy, ωz).
            for (k, s) in FLOATING_BASE_P.iter().enumerate() {
                perm[pos(p, Expr::symbol(s))] = iv + [5, 4, 3, 0, 1, 2][k];
            }
        } else {
            let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
            perm[pos(p, j.p[0])] = iv;
        }
    }
    assert!(perm.iter().all(|&k| k < n), "every coordinate is matched by name");
    let mut worst = 0.0f64;
    for (k, ((qv, pv, uv), r)) in states.iter().zip(answer["results"].as_array().unwrap()).enumerate() {
        let x: Vec<f64> = qv.iter().chain(pv).chain(uv).copied().collect();
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut ours = vec![0.0; n];
        tape.eval(&x, &mut scratch, &mut ours).unwrap();
        let aba: Vec<f64> = r["aba"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let theirs: Vec<f64> = perm.iter().map(|&i| aba[i]).collect();
        let e = rel(&ours, &theirs);
        worst = worst.max(e);
        assert!(e < 1e-9, "{relative}, state {k}: forward_dynamics differs from Pinocchio's aba by {e:e}");
    }
    println!(
        "{relative}: forward_dynamics vs Pinocchio aba, max relative error {worst:.1e} ({} tape ops)",
        tape.op_count()
    );
}

#[test]
fn ur5_agrees_with_pinocchio_aba() {
    check("ur_description/urdf/ur5_robot.urdf", false);
}

#[test]
fn panda_agrees_with_pinocchio_aba() {
    check("panda_description/urdf/panda.urdf", false);
}

#[test]
fn solo12_agrees_with_pinocchio_aba() {
    check("solo_description/robots/solo12.urdf", true);
}

#[test]
fn anymal_c_agrees_with_pinocchio_aba() {
    check("anymal_c_simple_description/urdf/anymal.urdf", true);
}

#[test]
fn talos_full_agrees_with_pinocchio_aba() {
    check("talos_data/robots/talos_full_v2.urdf", true);
}
