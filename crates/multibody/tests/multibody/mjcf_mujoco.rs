//! MJCF import against MuJoCo itself: Gymnasium's and dm_control's models, read by
//! `load_mjcf`, have at random states the inertia matrix of `mj_fullM`, the forces of
//! `qfrc_passive + qfrc_actuator − qfrc_bias` and the accelerations of `mj_forward`, with
//! everything that is not smooth dynamics switched off on MuJoCo's side (contacts, limits,
//! friction loss, equality constraints; `tests/peers/mujoco_dynamics.py`).
//!
//! The coordinates are matched by joint name (`q_<joint>`, `p_<joint>`; unnamed joints are
//! `joint<id>`), the inputs by actuator order. MuJoCo's velocities v map to ours by p = T v:
//! hinge and slide one to one; a ball joint's body angular velocity (x, y, z) to
//! (`_wz`, `_wy`, `_wx`); a free joint's (v_world, ω_body) to (ω in the order z, y, x; Rᵀ v_world).
//! Rotations are MuJoCo's quaternions turned into zyx Euler angles. So M = T⁻ᵀ M_mj T⁻¹, the
//! right-hand side M p' = Q − C p − F is T⁻ᵀ rhs_mj + M Ṫ v, and p' = T qacc + Ṫ v, where Ṫ v is
//! −ω × v_body in a free joint's linear rows (the body axes turn) and zero elsewhere. Each is
//! compared relative to max(1, |reference|∞) within 1e-9.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};
use poincare_cas::{Expr, Tape, TapeEvaluator};
use poincare_multibody::{UrdfModel, UrdfOptions, create_model_sim, load_mjcf};
use serde_json::{Value, json};

const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/mujoco_dynamics.py");
const TOL: f64 = 1e-9;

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
        panic!("MuJoCo peer: {e}");
    }
    v
}

/// The folders of Gymnasium's and dm_control's models, or `None` (after saying so) when
/// MuJoCo, Gymnasium or dm_control is missing.
pub(crate) fn asset_dirs() -> Option<(PathBuf, PathBuf)> {
    let have = Command::new("python3")
        .args(["-c", "import mujoco, gymnasium, dm_control"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !poincare_testkit::available(
        have,
        "MuJoCo with Gymnasium and dm_control",
        "pip install mujoco gymnasium dm_control",
    ) {
        return None;
    }
    let v = peer(&json!({"action": "locate"}));
    let dir = |k: &str| PathBuf::from(v[k].as_str().expect("a folder"));
    Some((dir("gymnasium"), dir("dm_control")))
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows.len(), |i, k| rows[i][k])
}

fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

/// zyx Euler angles (yaw, pitch, roll) of R = Rz·Ry·Rx.
fn yaw_pitch_roll(r: &Matrix3<f64>) -> [f64; 3] {
    [r[(1, 0)].atan2(r[(0, 0)]), (-r[(2, 0)]).clamp(-1.0, 1.0).asin(), r[(2, 1)].atan2(r[(2, 2)])]
}

/// The model compiled to a tape of M, C p + F and Q over (q, p, inputs).
struct Compiled {
    n: usize,
    q: Vec<Expr>,
    p: Vec<Expr>,
    tape: TapeEvaluator,
}

impl Compiled {
    fn new(model: &UrdfModel, label: &str) -> Compiled {
        let t0 = Instant::now();
        let eq = create_model_sim(&model.system).expect("derive");
        let mut outputs: Vec<Expr> = eq.m.as_slice().to_vec();
        outputs.extend(&eq.cp);
        outputs.extend(&eq.f);
        outputs.extend(&eq.q_forces);
        let inputs: Vec<Expr> = eq.q.iter().chain(&eq.p).chain(&model.inputs).copied().collect();
        let tape = Tape::compile(&outputs, &inputs).expect("compile the tape");
        println!(
            "{label}: {} coordinates, {} inputs, derived and compiled in {:.2} s, DAG nodes {}",
            eq.q.len(),
            model.inputs.len(),
            t0.elapsed().as_secs_f64(),
            Expr::dag_size_all(&outputs)
        );
        Compiled { n: eq.q.len(), q: eq.q, p: eq.p, tape: TapeEvaluator::new(tape) }
    }

    /// (M, Q − C p − F).
    fn eval(&mut self, q: &[f64], p: &[f64], u: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.n;
        let x: Vec<f64> = q.iter().chain(p).chain(u).copied().collect();
        let mut out = vec![0.0; n * n + 3 * n];
        self.tape.eval(&x, &mut out).expect("evaluate");
        let m = DMatrix::from_row_slice(n, n, &out[..n * n]);
        let r = DVector::from_fn(n, |i, _| out[n * n + 2 * n + i] - out[n * n + i] - out[n * n + n + i]);
        (m, r)
    }
}

/// Checks one model at `states` random states; returns the worst errors (M, rhs, p').
fn check(path: &Path, states: usize) -> [f64; 3] {
    let label = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let model = load_mjcf(path, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{label}: {e}"));
    let mut c = Compiled::new(&model, &label);
    let reference = peer(&json!({"action": "dynamics", "model": path, "states": states, "seed": 7}));
    let joints = reference["joints"].as_array().expect("joints");
    assert_eq!(joints.len(), model.joints.len(), "{label}: joint count");
    assert_eq!(
        reference["actuators"].as_array().map(Vec::len),
        Some(model.inputs.len()),
        "{label}: actuators"
    );
    let index =
        |list: &[Expr], s: &Expr| list.iter().position(|x| x == s).expect("a coordinate of the system");
    let n = c.n;
    let mut worst = [0.0f64; 3];
    for s in reference["samples"].as_array().expect("samples") {
        let (qpos, qvel, ctrl) = (numbers(&s["qpos"]), numbers(&s["qvel"]), numbers(&s["ctrl"]));
        let mut q = vec![0.0; n];
        let mut p = vec![0.0; n];
        let mut t = DMatrix::<f64>::zeros(n, n);
        let mut tdot_v = DVector::<f64>::zeros(n);
        for (info, j) in model.joints.iter().zip(joints) {
            let name = j["name"].as_str().expect("a name");
            assert!(name.is_empty() || name == info.name, "{label}: joint {name} is {}", info.name);
            let (a, d) =
                (j["qposadr"].as_u64().expect("adr") as usize, j["dofadr"].as_u64().expect("adr") as usize);
            let qi: Vec<usize> = info.q.iter().map(|s| index(&c.q, s)).collect();
            let pi: Vec<usize> = info.p.iter().map(|s| index(&c.p, s)).collect();
            let rotation = |k: usize| {
                let uq = UnitQuaternion::from_quaternion(Quaternion::new(
                    qpos[k],
                    qpos[k + 1],
                    qpos[k + 2],
                    qpos[k + 3],
                ));
                uq.to_rotation_matrix().into_inner()
            };
            match j["type"].as_str().expect("a type") {
                "hinge" | "slide" => {
                    q[qi[0]] = qpos[a];
                    t[(pi[0], d)] = 1.0;
                }
                "ball" => {
                    let ypr = yaw_pitch_roll(&rotation(a));
                    for k in 0..3 {
                        q[qi[k]] = ypr[k];
                        t[(pi[k], d + 2 - k)] = 1.0;
                    }
                }
                "free" => {
                    let r = rotation(a + 3);
                    let ypr = yaw_pitch_roll(&r);
                    for k in 0..3 {
                        q[qi[k]] = ypr[k];
                        q[qi[3 + k]] = qpos[a + k];
                        t[(pi[k], d + 5 - k)] = 1.0;
                        for l in 0..3 {
                            t[(pi[3 + k], d + l)] = r[(l, k)];
                        }
                    }
                    let w = Vector3::new(qvel[d + 3], qvel[d + 4], qvel[d + 5]);
                    let v = r.transpose() * Vector3::new(qvel[d], qvel[d + 1], qvel[d + 2]);
                    let turn = -w.cross(&v);
                    for k in 0..3 {
                        tdot_v[pi[3 + k]] = turn[k];
                    }
                }
                other => panic!("joint type {other}"),
            }
        }
        let v = DVector::from_vec(qvel.clone());
        for (i, x) in (&t * &v).iter().enumerate() {
            p[i] = *x;
        }
        let (m, r) = c.eval(&q, &p, &ctrl);
        let t_inv = t.clone().try_inverse().expect("T is invertible");
        let m_ref = t_inv.transpose() * matrix(&s["M"]) * &t_inv;
        let pdot_ref = &t * DVector::from_vec(numbers(&s["qacc"])) + &tdot_v;
        let r_ref = t_inv.transpose() * DVector::from_vec(numbers(&s["rhs"])) + &m * &tdot_v;
        let pdot = m.clone().lu().solve(&r).expect("M is invertible");
        let e_m = (&m - &m_ref).amax() / m_ref.amax().max(1.0);
        let errors = [e_m, rel(&r, &r_ref), rel(&pdot, &pdot_ref)];
        if std::env::var("DEBUG_MJCF").is_ok() {
            println!("q {q:?} p {p:?}\nM {m} Mref {m_ref} r {r} rref {r_ref}");
        }
        for (w, e) in worst.iter_mut().zip(errors) {
            // A NaN is the worst error, not one that `max` skips.
            *w = if e.is_nan() { f64::INFINITY } else { w.max(e) };
        }
    }
    println!("{label}: worst relative errors: M {:.1e}, rhs {:.1e}, p' {:.1e}", worst[0], worst[1], worst[2]);
    assert!(worst.iter().all(|e| *e < TOL), "{label}: {worst:?}");
    worst
}

fn check_all(dir: &Path, files: &[&str]) {
    for f in files {
        check(&dir.join(f), 4);
    }
}

#[test]
fn gymnasium_models_agree_with_mujoco() {
    let Some((gym, _)) = asset_dirs() else { return };
    check_all(
        &gym,
        &[
            "inverted_pendulum.xml",
            "inverted_double_pendulum.xml",
            "reacher.xml",
            "hopper.xml",
            "walker2d.xml",
            "walker2d_v5.xml",
            "half_cheetah.xml",
            "ant.xml",
            "humanoid.xml",
            "humanoidstandup.xml",
            "pusher.xml",
            "pusher_v5.xml",
            "point.xml",
        ],
    );
}

#[test]
fn dm_control_models_agree_with_mujoco() {
    let Some((_, dm)) = asset_dirs() else { return };
    check_all(
        &dm,
        &[
            "acrobot.xml",
            "cartpole.xml",
            "pendulum.xml",
            "reacher.xml",
            "hopper.xml",
            "walker.xml",
            "cheetah.xml",
            "finger.xml",
            "humanoid.xml",
            "humanoid_CMU.xml",
        ],
    );
}

#[test]
fn every_imported_feature_agrees_with_mujoco() {
    if asset_dirs().is_none() {
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/mjcf");
    check(&dir.join("features.xml"), 8);
}
