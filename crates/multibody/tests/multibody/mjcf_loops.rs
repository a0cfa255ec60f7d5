//! MJCF closed loops against Pinocchio: the mechanisms of `models/mjcf/` closed by
//! `<equality>` (a planar four-bar and a planar five-bar closed by a `connect`, two spatial arms
//! welded together by a `weld`), read by `load_mjcf` on our side and by Pinocchio's own MJCF
//! reader, `buildModelAndLegacyConstraintsFromMJCF`, on the other, have the constrained forward
//! dynamics (`p'`) and the multipliers (`λ`) of Pinocchio's `constraintDynamics` at 5 random
//! assembled states with random actuator inputs, and A, Ȧ p and M agree with Pinocchio's
//! constraint Jacobian, drift and `crba`.
//!
//! Our side: `load_mjcf`, `create_model_sim`, `multiplier_form` (the rows that depend on the
//! others are dropped: the row across the plane of a planar mechanism's `connect`), the state
//! assembled by `equations_ode` (the independent coordinates and velocities given, the others
//! solved from the file's `qpos0` as the starting guess) and `at_point_constrained`.
//! Pinocchio's side, `tests/peers/pinocchio_mjcf.py`: one `RigidConstraintModel` per equality
//! (LOCAL; `connect` is CONTACT_3D, `weld` CONTACT_6D), its joint1 the joint of `body1`, joint2
//! that of `body2`, the frames placed where they coincide in `qpos0`; the gravity and the
//! motors (τ = gear · u on the motor's joint) are read from the same file by the peer. A
//! `connect`'s loop end a is the anchor on `body1` along `body1`'s axes, b the point of `body2`
//! that meets it in `qpos0`; a `weld`'s a is the frame of `body1` that coincides in `qpos0`
//! with b, the anchor on `body2` along `body2`'s axes. So our loop's frame a is Pinocchio's c1:
//! its rows are the opposite of ours, `J = −A` (c1 relative to c2, ours b relative to a, both
//! along a's axes; a 6D constraint's rows are [linear; angular], as ours are [x, y, z; rx, ry,
//! rz]), and its `λ` is the force on body1 at c1, ours the force on body2: `λ_pin = −λ`. The
//! constraints are matched to our loops by the names of their two joints, the rows within a
//! loop by position (`<loop>_x` … `<loop>_rz` → 0 … 5).
//!
//! Pinocchio keeps every row; the rows we drop must be zero rows of its J (the row across the
//! plane): they are checked to vanish, and then λ is compared on our rows (Pinocchio's
//! multiplier of a zero row stays 0) besides `Aᵀλ = Jᵀλ_pin`. Besides `constraintDynamics` the
//! peer solves the KKT system `[M −Jᵀ; J 0] [q̈; λ] = [τ − nle; −γ]` by a minimum-norm least
//! squares solve (which also gives a zero row λ = 0), and our `Ȧ p` is compared with `−γ`. The
//! coordinates are matched by joint name: `q_<joint>` and `p_<joint>` are MuJoCo's `qpos`
//! (with `ref`) and `qvel`, which are Pinocchio's q and v for a hinge (its MJCF reader places
//! the joints so); both normalize the axes and turn positively about them.
//!
//! Compared, relative to max(1, |reference|∞): q̈ within 1e-9, λ and Aᵀλ within 1e-8 (against
//! both solutions), A against −J, Ȧ p against −γ and M against `crba` within 1e-9; Pinocchio's
//! own position error of each constraint (it checks the anchors independently of the
//! Jacobians) within 1e-9 at our assembled states. `--nocapture` prints every state's errors and
//! each mechanism's worst ones.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use poincare_cas::{Expr, Tape, TapeEvaluator};
use poincare_model::{NamedValue, ValueSource};
use poincare_multibody::{
    Equations, LoopKind, MultiplierEquations, OdeSpec, PointValues, UrdfJointKind, UrdfModel, UrdfOptions,
    create_model_sim, equations_ode, load_mjcf, multiplier_form,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::have_pinocchio;

const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/pinocchio_mjcf.py");

/// Relative tolerances: q̈ (and M, A, Ȧ p, the position errors), and the multipliers.
const TOL_QDD: f64 = 1e-9;
const TOL_LAMBDA: f64 = 1e-8;

fn model_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/mjcf").join(format!("{name}.xml"))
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
        panic!("Pinocchio MJCF peer: {e}");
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

/// One of the mechanisms: its file's stem, the joints whose coordinate and velocity are drawn
/// at random (about their `qpos0`; the others are assembled), the half-widths of the
/// coordinates' and velocities' ranges, and the rows `multiplier_form` drops.
struct Mechanism {
    name: &'static str,
    independent: &'static [&'static str],
    q_range: f64,
    v_range: f64,
    dropped: &'static [&'static str],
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
    pin_position: f64,
    cd_dynamics: f64,
    cd_constraint: f64,
    cd_step: f64,
    kkt_dynamics: f64,
    ours_phi: f64,
    ours_ap: f64,
    iterations: u64,
}

/// One assembled state: our values there, our A, φ and Ȧ p (in that order, A by rows), the
/// values of the tape's inputs (q, p, u), and the state for the peers.
struct Sample {
    at: PointValues,
    out: Vec<f64>,
    x: Vec<f64>,
    request: Value,
}

/// A mechanism read and derived, with its 5 random assembled states.
struct Prepared {
    file: PathBuf,
    model: UrdfModel,
    eq: Equations,
    mult: MultiplierEquations,
    samples: Vec<Sample>,
    start: Instant,
    derived: f64,
}

fn prepare(mech: &Mechanism) -> Prepared {
    let start = Instant::now();
    let file = model_file(mech.name);
    let model = load_mjcf(&file, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", mech.name));
    let sys = &model.system;
    let eq = create_model_sim(sys).expect("derive");
    let mult = multiplier_form(sys, &eq).expect("the multiplier form");
    assert_eq!(mult.dropped, mech.dropped, "{}: the dropped rows", mech.name);
    let derived = start.elapsed().as_secs_f64();

    // Our rows A, residuals φ and Ȧ p at a state, for the comparison with Pinocchio's J and γ.
    let mut inputs: Vec<Expr> = eq.q.iter().chain(&eq.p).copied().collect();
    inputs.extend(&model.inputs);
    let mut roots: Vec<Expr> = mult.a.as_slice().to_vec();
    roots.extend(mult.phi.iter().map(|f| f.unwrap_or_else(Expr::zero)));
    roots.extend(&mult.a_dot_p);
    let mut rows_tape = TapeEvaluator::new(Tape::compile(&roots, &inputs).expect("compile A"));

    let joints = &model.joints;
    assert!(
        joints.iter().all(|j| matches!(j.kind, UrdfJointKind::Continuous | UrdfJointKind::Revolute)),
        "{}: hinges only",
        mech.name
    );
    let qpos0 = |q: Expr| model.initial.iter().find(|(x, _)| *x == q).map_or(0.0, |v| v.1);
    let mut rng = rand::rngs::StdRng::seed_from_u64(20_250_102);
    let mut samples = Vec::new();
    for s in 0..5 {
        // The independent coordinates and velocities at random, the rest assembled from qpos0.
        let mut values = Vec::new();
        for name in mech.independent {
            let j = model.joint(name).unwrap_or_else(|| panic!("{}: no joint {name}", mech.name));
            let q = qpos0(j.q[0]) + rng.random_range(-mech.q_range..mech.q_range);
            let p = rng.random_range(-mech.v_range..mech.v_range);
            values.push(NamedValue::new(j.q[0].to_string(), q, ValueSource::Initial));
            values.push(NamedValue::new(j.p[0].to_string(), p, ValueSource::Initial));
        }
        for (x, v) in &model.initial {
            if !mech.independent.iter().any(|name| model.joint(name).is_some_and(|j| j.q[0] == *x)) {
                values.push(NamedValue::new(x.to_string(), *v, ValueSource::Guess));
            }
        }
        let spec = OdeSpec { name: mech.name.into(), declared: vec![], inputs: vec![], values };
        let ode = equations_ode(sys, &eq, &spec).unwrap_or_else(|e| panic!("{} state {s}: {e}", mech.name));
        assert!(ode.moved.is_empty(), "{} state {s}: the given values moved: {:?}", mech.name, ode.moved);
        // Random actuator inputs, each scaled by its joint's diagonal entry of M (which does not
        // depend on them), so that no coordinate's acceleration dwarfs the others'.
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
        let state: serde_json::Map<String, Value> =
            joints.iter().map(|j| (j.name.clone(), json!([value(j.q[0]), value(j.p[0])]))).collect();
        let ctrl: serde_json::Map<String, Value> = model
            .inputs
            .iter()
            .map(|u| {
                let name = u.to_string();
                let actuator = name.strip_prefix("u_").expect("an input u_<actuator>").to_string();
                (actuator, json!(value(*u)))
            })
            .collect();
        samples.push(Sample { at, out, x, request: json!({ "joints": state, "ctrl": ctrl }) });
    }
    Prepared { file, model, eq, mult, samples, start, derived }
}

fn check(mech: &Mechanism) {
    if !have_pinocchio() {
        return;
    }
    let Prepared { file, model, eq, mult, samples, start, derived } = prepare(mech);
    let sys = &model.system;
    let (n, k) = (eq.p.len(), mult.names.len());
    let joints = &model.joints;
    let requests: Vec<&Value> = samples.iter().map(|s| &s.request).collect();
    let peer_start = Instant::now();
    let answer = peer(&json!({ "mjcf": file, "states": requests }));
    let peer_s = peer_start.elapsed().as_secs_f64();
    let gravity: Vec<f64> = sys.gravity().iter().map(|g| g.eval(&[]).expect("a number")).collect();
    assert_eq!(numbers(&answer["gravity"]), gravity, "{}: the gravity", mech.name);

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
    // Our loops → Pinocchio's constraints, by the names of the two ends' joints ("universe" for
    // the base), and our row → Pinocchio's row: suffix x, y, z, rx, ry, rz → offset + 0 … 5.
    let joint_of = |body: u32| -> String {
        if body == 0 {
            return "universe".into();
        }
        let on: Vec<_> = joints.iter().filter(|j| j.number == Some(body)).collect();
        assert_eq!(on.len(), 1, "{}: one joint on body {body}", mech.name);
        on[0].name.clone()
    };
    let mut pin_offsets = Vec::new();
    let mut pin_rows = 0;
    for c in answer["constraints"].as_array().expect("constraints") {
        let size = if c[0].as_str() == Some("3D") { 3 } else { 6 };
        pin_offsets.push((
            c[1].as_str().unwrap().to_string(),
            c[2].as_str().unwrap().to_string(),
            size,
            pin_rows,
        ));
        pin_rows += size;
    }
    assert_eq!(pin_offsets.len(), sys.loops().count(), "{}: one constraint per loop", mech.name);
    let mut offsets = HashMap::new();
    for l in sys.loops() {
        let ends = (joint_of(l.a.body), joint_of(l.b.body));
        let size = match l.kind {
            LoopKind::Point => 3,
            LoopKind::Weld => 6,
            other => panic!("{}: loop {} of kind {}", mech.name, l.name, other.name()),
        };
        let found: Vec<_> = pin_offsets.iter().filter(|c| (c.0.clone(), c.1.clone()) == ends).collect();
        assert_eq!(
            found.len(),
            1,
            "{}: loop {} between {ends:?}: Pinocchio's {pin_offsets:?}",
            mech.name,
            l.name
        );
        assert_eq!(found[0].2, size, "{}: loop {}: the number of rows", mech.name, l.name);
        offsets.insert(l.name.clone(), found[0].3);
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
    // Pinocchio's rows we have none for: the dropped ones.
    let extra: Vec<usize> = (0..pin_rows).filter(|r| !row_map.contains(r)).collect();
    assert_eq!(extra.len(), mech.dropped.len(), "{}: Pinocchio's rows without a row of ours", mech.name);

    let mut w = Worst::default();
    for (s, (Sample { at, out, x, .. }, r)) in
        samples.iter().zip(answer["results"].as_array().unwrap()).enumerate()
    {
        let label = format!("{} state {s}", mech.name);
        // Q against Pinocchio's τ (the motors).
        let tau = numbers(&r["tau"]);
        let pin_tau: Vec<f64> = perm.iter().map(|&i| tau[i]).collect();
        let e_tau = rel_err(&at.Q, &pin_tau);
        assert!(e_tau < 1e-12, "{label}: Q differs from the peer's gear · u by {e_tau:e}");
        // Aᵀλ = M p' + C p + F − Q (ours), against Jᵀλ.
        let at_lambda: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| at.M[i][j] * at.pdot[j]).sum::<f64>() + at.Cp[i] + at.F[i] - at.Q[i])
            .collect();
        // One of Pinocchio's solutions: errors of q̈, λ (ours = −Pinocchio's, on our rows) and
        // Aᵀλ, and its magnitudes.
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
        let cd = compare(&r["cd"]);
        // A = −J on our rows; Pinocchio's rows we dropped vanish.
        let jac = rows(&r["J"]);
        let a_ours: Vec<f64> = out[..k * n].to_vec();
        let a_pin: Vec<f64> = (0..k)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| -jac[row_map[i]][perm[j]])
            .collect();
        let e_a = rel_err(&a_ours, &a_pin);
        let zero_row = inf(extra.iter().flat_map(|&i| jac[i].iter().copied()));
        // Ȧ p = −γ on our rows (both derivatives of the velocity rows, which agree on the
        // constraints).
        let gamma = numbers(&r["gamma"]);
        let pin_adp: Vec<f64> = row_map.iter().map(|&i| -gamma[i]).collect();
        let a_dot_p = &out[k * n + k..];
        let e_adp = rel_err(a_dot_p, &pin_adp);
        // M against crba.
        let m = rows(&r["M"]);
        let m_pin: Vec<f64> =
            (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| m[perm[i]][perm[j]]).collect();
        let m_ours: Vec<f64> = at.M.iter().flatten().copied().collect();
        let e_m = rel_err(&m_ours, &m_pin);
        let pin_position = inf(numbers(&r["position_error"]));
        let ap = inf((0..k).map(|i| (0..n).map(|j| out[i * n + j] * x[eq.q.len() + j]).sum::<f64>()));
        w.m = w.m.max(e_m);
        w.ours_ap = w.ours_ap.max(ap);
        w.ours_phi = w.ours_phi.max(inf(out[k * n..k * n + k].iter().copied()));
        w.pin_position = w.pin_position.max(pin_position);
        w.kkt_dynamics = w.kkt_dynamics.max(r["kkt"]["dynamics_residual"].as_f64().unwrap());
        w.cd_dynamics = w.cd_dynamics.max(r["cd"]["dynamics_residual"].as_f64().unwrap());
        w.cd_constraint = w.cd_constraint.max(r["cd"]["constraint_residual"].as_f64().unwrap());
        w.cd_step = w.cd_step.max(r["cd"]["relative_residual"].as_f64().unwrap());
        w.iterations = w.iterations.max(r["cd"]["iterations"].as_u64().unwrap());
        w.kkt = [w.kkt[0].max(kkt.0[0]), w.kkt[1].max(kkt.0[1]), w.kkt[2].max(kkt.0[2])];
        w.cd = [w.cd[0].max(cd.0[0]), w.cd[1].max(cd.0[1]), w.cd[2].max(cd.0[2])];
        w.a = w.a.max(e_a);
        w.a_dot_p = w.a_dot_p.max(e_adp);
        w.zero_row = w.zero_row.max(zero_row);
        eprintln!(
            "  {label}: |q̈| {:.3e}, |λ| {:.3e}, |Ȧ p| {:.3e}; errors M {e_m:.2e}, A {e_a:.2e}, Ȧ p {e_adp:.2e}, \
             Pinocchio's position error {pin_position:.1e}; against constraintDynamics q̈ {:.2e}, λ {:.2e}, Aᵀλ \
             {:.2e} ({} iterations); against the KKT solve q̈ {:.2e}, λ {:.2e}, Aᵀλ {:.2e}",
            cd.1[0],
            cd.1[1],
            inf(pin_adp.iter().copied()),
            cd.0[0],
            cd.0[1],
            cd.0[2],
            r["cd"]["iterations"],
            kkt.0[0],
            kkt.0[1],
            kkt.0[2],
        );
        for (who, [e_qdd, e_lambda, e_at]) in [("constraintDynamics", cd.0), ("the KKT solve", kkt.0)] {
            assert!(e_qdd < TOL_QDD, "{label}: q̈ differs from {who}'s by {e_qdd:e}\nours {:?}", at.pdot);
            assert!(
                e_lambda < TOL_LAMBDA,
                "{label}: λ differs from {who}'s by {e_lambda:e}\nours {:?}",
                at.lambda
            );
            assert!(e_at < TOL_LAMBDA, "{label}: Aᵀλ differs from {who}'s Jᵀλ by {e_at:e}");
        }
        assert!(e_m < TOL_QDD, "{label}: M differs from crba by {e_m:e}");
        assert!(e_a < TOL_QDD, "{label}: A differs from −J by {e_a:e}");
        assert!(
            e_adp < TOL_QDD,
            "{label}: Ȧ p differs from −γ by {e_adp:e}\nours {a_dot_p:?}\npin  {pin_adp:?}"
        );
        assert!(zero_row < 1e-12, "{label}: Pinocchio's rows we dropped are not zero: {zero_row:e}");
        assert!(
            pin_position < TOL_QDD,
            "{label}: our assembled state violates Pinocchio's constraints by {pin_position:e}"
        );
    }
    let dropped_note = if extra.is_empty() {
        String::new()
    } else {
        format!("{} dropped rows, zero in J (≤ {:.1e}); ", extra.len(), w.zero_row)
    };
    eprintln!(
        "{}: {n} coordinates, {k} loop rows ({pin_rows} of Pinocchio's); worst relative errors M {:.2e}, A {:.2e}, \
         Ȧ p {:.2e}; constraintDynamics q̈ {:.2e}, λ {:.2e}, Aᵀλ {:.2e} (≤ {} proximal iterations, last step of λ \
         ≤ {:.1e}, |M q̈ + nle − τ − Jᵀλ| ≤ {:.1e}, |J q̈ + γ| ≤ {:.1e}); the KKT solve q̈ {:.2e}, λ {:.2e}, Aᵀλ \
         {:.2e} (residual {:.1e}); Pinocchio: {dropped_note}position error {:.1e}; ours |φ| {:.1e}, |A p| {:.1e}; \
         derivation {derived:.2} s, peer {peer_s:.2} s, total {:.2} s",
        mech.name,
        w.m,
        w.a,
        w.a_dot_p,
        w.cd[0],
        w.cd[1],
        w.cd[2],
        w.iterations,
        w.cd_step,
        w.cd_dynamics,
        w.cd_constraint,
        w.kkt[0],
        w.kkt[1],
        w.kkt[2],
        w.kkt_dynamics,
        w.pin_position,
        w.ours_phi,
        w.ours_ap,
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn an_mjcf_four_bar_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "four_bar",
        independent: &["crank"],
        q_range: 0.6,
        v_range: 2.0,
        dropped: &["pivot_y"],
    });
}

#[test]
fn an_mjcf_five_bar_agrees_with_pinocchio() {
    check(&Mechanism {
        name: "five_bar",
        independent: &["left_crank", "right_crank"],
        q_range: 0.3,
        v_range: 1.5,
        dropped: &["end_y"],
    });
}

#[test]
fn two_mjcf_arms_welded_together_agree_with_pinocchio() {
    check(&Mechanism { name: "weld_arms", independent: &["k3"], q_range: 0.3, v_range: 1.0, dropped: &[] });
}
