//! Closed loops against Pinocchio: the mechanisms of `models/loops/urdf/` (a four-bar, a
//! slider-crank, a five-bar, a spatial RSSR linkage, two arms welded together, the same arms
//! hinged together, a delta robot, a leg with a four-bar knee), each a URDF file with a loops
//! file, have the constrained forward dynamics (`p'`) and the multipliers (`λ`) of Pinocchio's
//! `constraintDynamics` at 5 random assembled states with random joint torques, and M agrees
//! with `crba`.
//!
//! Our side: `close_loops`, `create_model_sim`, `multiplier_form`, the state assembled by
//! `equations_ode` (the independent coordinates and velocities given, the others solved) and
//! `at_point_constrained`. Pinocchio's side, `tests/peers/pinocchio_loops.py`, reads the same
//! URDF with `buildModelFromUrdf` and the same loops file with `tomllib`, one
//! `RigidConstraintModel` per loop (LOCAL; `point` and `planar` are CONTACT_3D, `weld` and
//! `revolute` are CONTACT_6D) with joint1 = the joint carrying frame a. Its rows are the
//! opposite of ours, `J = −A` (frame 1 relative to frame 2, ours b relative to a, both along
//! frame a's axes; a 6D constraint's rows are [linear; angular], which the peer checks against
//! the joints' WORLD Jacobians), and its `λ` is the force on frame a's body, ours the force on
//! frame b's body: `λ_pin = −λ`. For a `planar` loop Pinocchio's third row (along the plane's
//! normal) is zero and its multiplier is not determined: it is left out, and `Aᵀλ = Jᵀλ_pin`
//! is compared for every loop. Pinocchio has no revolute (hinge) constraint: for a `revolute`
//! loop the rows 0 … 4 of its CONTACT_6D (all but the rotation about frame a's z axis, the
//! hinge) are ours, and `constraintDynamics`, which would weld the frames, is not run.
//! Besides `constraintDynamics` the peer solves the KKT system
//! `[M −Jsᵀ; Js 0] [q̈; λs] = [τ − nle; −γs]` itself, from `crba`, `nle` and the rows `Js` we
//! have (every row but the planar normals and the revolute spins) with their drifts `γs`
//! (the acceleration drift `constraintDynamics` computes, `J q̈ + γ = 0`), and our `Ȧ p` is
//! compared with `−γ` (on the constraints both are the time derivative of the velocity rows
//! at q̈ = 0). The coordinates are matched by joint name (`q_<joint>`, `p_<joint>`,
//! `tau_<joint>`); both normalize the axes and turn positively about them.
//!
//! Compared, relative to max(1, |reference|∞): q̈ within 1e-9, λ and Aᵀλ within 1e-8 (against
//! both solutions), A against −J, Ȧ p against −γ and M against `crba` (at the first state)
//! within 1e-9; Pinocchio's planar normal rows must vanish. `--nocapture` prints every state's
//! errors and each mechanism's worst ones.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use poincare_cas::{Expr, Tape, TapeEvaluator};
use poincare_model::{NamedValue, ValueSource};
use poincare_multibody::{
    LoopKind, OdeSpec, UrdfJointKind, UrdfOptions, create_model_sim, equations_ode, load_urdf_model,
    multiplier_form,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::have_pinocchio;

const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/pinocchio_loops.py");

/// Relative tolerances: q̈ (and M, A), and the multipliers.
const TOL_QDD: f64 = 1e-9;
const TOL_LAMBDA: f64 = 1e-8;

fn model_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/loops/urdf").join(name)
}

/// Runs the peer on one request.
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
        panic!("Pinocchio loops peer: {e}");
    }
    v
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("a list").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(numbers).collect()
}

fn inf(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// `max |ours − reference| / max(1, |reference|∞)`.
fn rel_err(ours: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    inf(ours.iter().zip(reference).map(|(a, b)| a - b)) / inf(reference.iter().copied()).max(1.0)
}

/// One of the mechanisms: its loops file's stem and its URDF file's, the joints whose
/// coordinate and velocity are drawn at random (the others are assembled), and the half-widths
/// of the coordinates' and velocities' ranges.
struct Mechanism {
    name: &'static str,
    urdf: &'static str,
    independent: &'static [&'static str],
    q_range: f64,
    v_range: f64,
}

/// The worst errors over the states.
#[derive(Default)]
struct Worst {
    /// q̈, λ and Aᵀλ against constraintDynamics and against the KKT solve.
    cd: [f64; 3],
    kkt: [f64; 3],
    m: f64,
    a: f64,
    a_dot_p: f64,
    zero_row: f64,
    layout: f64,
    pin_residual: f64,
    kkt_residual: f64,
    pin_position: f64,
    ours_phi: f64,
    ours_ap: f64,
    iterations: u64,
}

fn check(mech: &Mechanism) {
    // The peer reads the loops file with tomllib (Python 3.11 and later).
    if !have_pinocchio() || !poincare_testkit::python_modules(&["tomllib"], "Python 3.11 or later") {
        return;
    }
    let start = Instant::now();
    let urdf = model_file(&format!("{}.urdf", mech.urdf));
    let loops_path = model_file(&format!("{}.loops.toml", mech.name));
    let options = UrdfOptions::default();
    let loops_text = std::fs::read_to_string(&loops_path).expect("read the loops file");
    let model = load_urdf_model(&urdf, &options)
        .and_then(|m| m.close_loops(&loops_text))
        .unwrap_or_else(|e| panic!("{}: {e}", mech.name));
    let sys = &model.system;
    let eq = create_model_sim(sys).expect("derive");
    let mult = multiplier_form(sys, &eq).expect("the multiplier form");
    assert!(mult.dropped.is_empty(), "{}: dropped rows {:?}", mech.name, mult.dropped);
    let (n, k) = (eq.p.len(), mult.names.len());
    let derived = start.elapsed().as_secs_f64();

    // Our rows A, residuals φ and Ȧ p at a state, for the comparison with Pinocchio's J and γ.
    let mut inputs: Vec<Expr> = eq.q.iter().chain(&eq.p).copied().collect();
    inputs.extend(&model.inputs);
    let mut roots: Vec<Expr> = mult.a.as_slice().to_vec();
    roots.extend(mult.phi.iter().map(|f| f.unwrap_or_else(Expr::zero)));
    roots.extend(&mult.a_dot_p);
    let mut rows_tape = TapeEvaluator::new(Tape::compile(&roots, &inputs).expect("compile A"));

    let joints: Vec<_> = model.joints.iter().filter(|j| j.kind != UrdfJointKind::Fixed).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(20_250_101);
    let mut ours = Vec::new();
    let mut requests = Vec::new();
    for s in 0..5 {
        // The independent coordinates and velocities at random, the rest assembled.
        let mut values = Vec::new();
        for name in mech.independent {
            let j = model.joint(name).unwrap_or_else(|| panic!("{}: no joint {name}", mech.name));
            let q = rng.random_range(-mech.q_range..mech.q_range);
            let p = rng.random_range(-mech.v_range..mech.v_range);
            values.push(NamedValue::new(j.q[0].to_string(), q, ValueSource::Initial));
            values.push(NamedValue::new(j.p[0].to_string(), p, ValueSource::Initial));
        }
        let spec = OdeSpec { name: mech.name.into(), declared: vec![], inputs: vec![], values };
        let ode = equations_ode(sys, &eq, &spec).unwrap_or_else(|e| panic!("{} state {s}: {e}", mech.name));
        assert!(ode.moved.is_empty(), "{} state {s}: the given values moved: {:?}", mech.name, ode.moved);
        // Random joint torques, each scaled by its diagonal entry of M (which does not depend on
        // them), so that no coordinate's acceleration dwarfs the others' (the RSSR coupler's
        // spin about its own axis has an inertia of 3e-5 kg m²).
        let mut point: Vec<(Expr, f64)> = ode.states.iter().copied().zip(ode.x0.iter().copied()).collect();
        point.extend(model.inputs.iter().map(|u| (*u, 0.0)));
        let m = eq
            .at_point_constrained(&mult, &point)
            .unwrap_or_else(|e| panic!("{} state {s}: {e}", mech.name))
            .M;
        for (u, value) in point[ode.states.len()..].iter_mut() {
            let j = joints.iter().find(|j| j.input == Some(*u)).expect("the input's joint");
            let i = eq.p.iter().position(|x| *x == j.p[0]).expect("the joint's velocity");
            *value = m[i][i] * rng.random_range(-10.0..10.0);
        }
        let at =
            eq.at_point_constrained(&mult, &point).unwrap_or_else(|e| panic!("{} state {s}: {e}", mech.name));
        let value = |sym: Expr| point.iter().find(|(x, _)| *x == sym).map(|v| v.1).expect("a value");
        let x: Vec<f64> = inputs.iter().map(|s| value(*s)).collect();
        let mut out = vec![0.0; roots.len()];
        rows_tape.eval(&x, &mut out).expect("evaluate A");
        let state: serde_json::Map<String, Value> = joints
            .iter()
            .map(|j| {
                let u = value(j.input.expect("an actuated joint"));
                (j.name.clone(), json!([value(j.q[0]), value(j.p[0]), u]))
            })
            .collect();
        requests.push(json!({ "joints": state }));
        ours.push((at, out, x));
    }
    let peer_start = Instant::now();
    let answer = peer(&json!({
        "urdf": urdf,
        "loops": loops_path,
        "gravity": options.gravity,
        "states": requests,
    }));
    let peer_s = peer_start.elapsed().as_secs_f64();

    // Our p index → Pinocchio's velocity index, by joint name.
    let mut perm = vec![usize::MAX; n];
    for row in answer["joints"].as_array().expect("joints") {
        let (name, iv, nv) =
            (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize, row[2].as_u64().unwrap());
        assert_eq!(nv, 1, "{name}");
        let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
        perm[eq.p.iter().position(|x| *x == j.p[0]).expect("a velocity of ours")] = iv;
    }
    assert!(perm.iter().all(|&i| i < n), "{}: every velocity matched by name: {perm:?}", mech.name);
    // Our row → Pinocchio's row: loop `<name>`, suffix x, y, z, rx, ry, rz → offset + 0 … 5.
    let mut offsets = HashMap::new();
    let mut pin_rows = 0;
    // Pinocchio's rows along the normals of planar loops (zero) and the rz rows of revolute
    // loops (not constrained).
    let (mut normals, mut free_spins) = (Vec::new(), Vec::new());
    for l in answer["loops"].as_array().expect("loops") {
        let name = l[0].as_str().unwrap();
        let kind = sys.loops().find(|x| x.name == name).unwrap_or_else(|| panic!("no loop {name}")).kind;
        assert_eq!(l[2].as_str(), Some(kind.name()), "{}: loop {name}", mech.name);
        match kind {
            LoopKind::Planar => normals.push(pin_rows + 2),
            LoopKind::Revolute => free_spins.push(pin_rows + 5),
            LoopKind::Point | LoopKind::Weld => {}
        }
        offsets.insert(name.to_string(), pin_rows);
        pin_rows += l[1].as_u64().unwrap() as usize;
    }
    let row_map: Vec<usize> = mult
        .names
        .iter()
        .map(|r| {
            let (name, suffix) = r.rsplit_once('_').expect("a loop row");
            let i =
                ["x", "y", "z", "rx", "ry", "rz"].iter().position(|s| *s == suffix).expect("a row suffix");
            offsets[name] + i
        })
        .collect();
    // Pinocchio's rows we have no row for are those.
    let extra: Vec<usize> = (0..pin_rows).filter(|r| !row_map.contains(r)).collect();
    let mut expected: Vec<usize> = normals.iter().chain(&free_spins).copied().collect();
    expected.sort_unstable();
    assert_eq!(extra, expected, "{}: Pinocchio's rows without a row of ours", mech.name);

    let mut w = Worst::default();
    for (s, ((at, out, x), r)) in ours.iter().zip(answer["results"].as_array().unwrap()).enumerate() {
        let label = format!("{} state {s}", mech.name);
        // Aᵀλ = M p' + C p + F − Q (ours), against Jᵀλ.
        let at_lambda: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| at.M[i][j] * at.pdot[j]).sum::<f64>() + at.Cp[i] + at.F[i] - at.Q[i])
            .collect();
        // One of Pinocchio's solutions: errors of q̈, λ (ours = −Pinocchio's, on the rows
        // Pinocchio determines) and Aᵀλ, and its magnitudes.
        let compare = |sol: &Value| -> ([f64; 3], [f64; 2]) {
            let ddq = numbers(&sol["ddq"]);
            let pin_qdd: Vec<f64> = perm.iter().map(|&i| ddq[i]).collect();
            let lam = numbers(&sol["lambda"]);
            let pin_lambda: Vec<f64> = row_map.iter().map(|&i| -lam[i]).collect();
            let jtl = numbers(&sol["Jt_lambda"]);
            let pin_at: Vec<f64> = perm.iter().map(|&i| jtl[i]).collect();
            (
                [rel_err(&at.pdot, &pin_qdd), rel_err(&at.lambda, &pin_lambda), rel_err(&at_lambda, &pin_at)],
                [inf(pin_qdd), inf(pin_lambda)],
            )
        };
        let kkt = compare(&r["kkt"]);
        let cd = (!r["cd"].is_null()).then(|| compare(&r["cd"]));
        // A = −J on our rows; Pinocchio's planar normal rows vanish.
        let jac = rows(&r["J"]);
        let a_ours: Vec<f64> = out[..k * n].to_vec();
        let a_pin: Vec<f64> = (0..k)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| -jac[row_map[i]][perm[j]])
            .collect();
        let e_a = rel_err(&a_ours, &a_pin);
        let zero_row = inf(normals.iter().flat_map(|&i| jac[i].iter().copied()));
        // Ȧ p = −γ on our rows (both derivatives of the velocity rows, which agree on the
        // constraints).
        let gamma = numbers(&r["gamma"]);
        let pin_adp: Vec<f64> = row_map.iter().map(|&i| -gamma[i]).collect();
        let a_dot_p = &out[k * n + k..];
        let e_adp = rel_err(a_dot_p, &pin_adp);
        // M against crba, once.
        if s == 0 {
            let m = rows(&r["M"]);
            let m_pin: Vec<f64> =
                (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| m[perm[i]][perm[j]]).collect();
            let m_ours: Vec<f64> = at.M.iter().flatten().copied().collect();
            w.m = rel_err(&m_ours, &m_pin);
            assert!(w.m < TOL_QDD, "{label}: M differs from crba by {:e}", w.m);
        }
        let ap = inf((0..k).map(|i| (0..n).map(|j| out[i * n + j] * x[eq.q.len() + j]).sum::<f64>()));
        w.ours_ap = w.ours_ap.max(ap);
        w.ours_phi = w.ours_phi.max(inf(out[k * n..k * n + k].iter().copied()));
        w.pin_position = w.pin_position.max(inf(numbers(&r["position_error"])));
        w.layout = w.layout.max(r["layout_error"].as_f64().unwrap());
        w.kkt_residual = w.kkt_residual.max(r["kkt"]["dynamics_residual"].as_f64().unwrap());
        let [e_qdd, e_lambda, e_at] = kkt.0;
        w.kkt = [w.kkt[0].max(e_qdd), w.kkt[1].max(e_lambda), w.kkt[2].max(e_at)];
        w.a = w.a.max(e_a);
        w.a_dot_p = w.a_dot_p.max(e_adp);
        w.zero_row = w.zero_row.max(zero_row);
        let mut line = format!(
            "  {label}: |q̈| {:.3e}, |λ| {:.3e}, |Ȧ p| {:.3e}; errors A {e_a:.2e}, Ȧ p {e_adp:.2e}; against the KKT \
             solve q̈ {e_qdd:.2e}, λ {e_lambda:.2e}, Aᵀλ {e_at:.2e}",
            kkt.1[0],
            kkt.1[1],
            inf(pin_adp.iter().copied())
        );
        if let Some(([c_qdd, c_lambda, c_at], _)) = cd {
            line += &format!("; against constraintDynamics q̈ {c_qdd:.2e}, λ {c_lambda:.2e}, Aᵀλ {c_at:.2e}");
            w.cd = [w.cd[0].max(c_qdd), w.cd[1].max(c_lambda), w.cd[2].max(c_at)];
            w.pin_residual = w.pin_residual.max(r["cd"]["dynamics_residual"].as_f64().unwrap());
            w.iterations = w.iterations.max(r["cd"]["iterations"].as_u64().unwrap());
        }
        eprintln!("{line}");
        let solutions =
            std::iter::once(("the KKT solve", kkt.0)).chain(cd.map(|c| ("constraintDynamics", c.0)));
        for (who, [e_qdd, e_lambda, e_at]) in solutions {
            assert!(e_qdd < TOL_QDD, "{label}: q̈ differs from {who}'s by {e_qdd:e}\nours {:?}", at.pdot);
            assert!(
                e_lambda < TOL_LAMBDA,
                "{label}: λ differs from {who}'s by {e_lambda:e}\nours {:?}",
                at.lambda
            );
            assert!(e_at < TOL_LAMBDA, "{label}: Aᵀλ differs from {who}'s Jᵀλ by {e_at:e}");
        }
        assert!(e_a < TOL_QDD, "{label}: A differs from −J by {e_a:e}");
        assert!(
            e_adp < TOL_QDD,
            "{label}: Ȧ p differs from −γ by {e_adp:e}\nours {a_dot_p:?}\npin  {pin_adp:?}"
        );
        assert!(zero_row < 1e-12, "{label}: Pinocchio's planar normal rows are not zero: {zero_row:e}");
    }
    assert!(w.layout < 1e-12, "{}: Pinocchio's 6D rows are not [linear; angular]: {:e}", mech.name, w.layout);
    let normals_note = if normals.is_empty() {
        String::new()
    } else {
        format!("{} planar normal rows ≤ {:.1e}, ", normals.len(), w.zero_row)
    };
    let cd_note = if free_spins.is_empty() {
        format!(
            "; constraintDynamics q̈ {:.2e}, λ {:.2e}, Aᵀλ {:.2e} (|M q̈ + nle − τ − Jᵀλ| {:.1e}, ≤ {} proximal \
             iterations)",
            w.cd[0], w.cd[1], w.cd[2], w.pin_residual, w.iterations
        )
    } else {
        format!("; {} revolute rz rows left out, no constraintDynamics", free_spins.len())
    };
    eprintln!(
        "{}: {n} coordinates, {k} loop rows; worst relative errors M {:.2e}, A {:.2e}, Ȧ p {:.2e}; the KKT solve \
         q̈ {:.2e}, λ {:.2e}, Aᵀλ {:.2e} (residual {:.1e}){cd_note}; Pinocchio: {normals_note}6D layout {:.1e}, \
         position error {:.1e}; ours |φ| {:.1e}, |A p| {:.1e}; derivation {derived:.2} s, peer {peer_s:.2} s, \
         total {:.2} s",
        mech.name,
        w.m,
        w.a,
        w.a_dot_p,
        w.kkt[0],
        w.kkt[1],
        w.kkt[2],
        w.kkt_residual,
        w.layout,
        w.pin_position,
        w.ours_phi,
        w.ours_ap,
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn a_four_bar_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "four_bar",
        urdf: "four_bar",
        independent: &["crank"],
        q_range: 0.6,
        v_range: 2.0,
    });
}

#[test]
fn a_slider_crank_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "slider_crank",
        urdf: "slider_crank",
        independent: &["crank"],
        q_range: 0.6,
        v_range: 2.0,
    });
}

#[test]
fn a_five_bar_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "five_bar",
        urdf: "five_bar",
        independent: &["left_crank", "right_crank"],
        q_range: 0.3,
        v_range: 1.5,
    });
}

#[test]
fn a_spatial_rssr_linkage_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "rssr",
        urdf: "rssr",
        independent: &["crank", "ball_z"],
        q_range: 0.5,
        v_range: 1.5,
    });
}

#[test]
fn two_arms_welded_together_agree_with_pinocchio() {
    check(&Mechanism {
        name: "weld_loop",
        urdf: "weld_loop",
        independent: &["k3"],
        q_range: 0.3,
        v_range: 1.0,
    });
}

#[test]
fn two_arms_hinged_together_agree_with_pinocchio() {
    check(&Mechanism {
        name: "hinge_loop",
        urdf: "weld_loop",
        independent: &["j1", "k3"],
        q_range: 0.3,
        v_range: 1.0,
    });
}

#[test]
fn a_delta_robot_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "delta",
        urdf: "delta",
        independent: &["platform_x", "platform_y", "platform_z"],
        q_range: 0.08,
        v_range: 0.5,
    });
}

#[test]
fn a_leg_with_a_four_bar_knee_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "knee_leg",
        urdf: "knee_leg",
        independent: &["hip", "front", "ankle"],
        q_range: 0.4,
        v_range: 2.0,
    });
}
