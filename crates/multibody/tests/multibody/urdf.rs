//! URDF import: every bad input is a typed error naming the link or joint and its line, and
//! the imported robots of example-robot-data (UR5, Panda, Solo12, ANYmal C, Talos) agree with
//! Pinocchio's crba, rnea, computeGeneralizedGravity and aba at random states.
//!
//! The Pinocchio checks run the peer of `pinocchio.rs`.

use std::path::Path;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, Tape, TapeEvaluator};
use poincare_multibody::{
    FLOATING_BASE_P, FLOATING_BASE_Q, MultibodyError, UrdfErrorKind, UrdfJointKind, UrdfModel, UrdfOptions,
    create_model_sim, load_urdf_model, parse_urdf, parse_urdf_model,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::{have_pinocchio, peer, robot_file};

// ---------------------------------------------------------------------------------------------
// Pinocchio

/// Our equations compiled into one tape: outputs M (row-major), C p, F, Q; inputs q, p, inputs.
struct Compiled {
    n: usize,
    q: Vec<Expr>,
    p: Vec<Expr>,
    inputs: Vec<Expr>,
    tape: TapeEvaluator,
}

impl Compiled {
    /// `(M, C p + F − Q)` at the values of q, p and the inputs.
    fn eval(&mut self, q: &[f64], p: &[f64], u: &[f64]) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let n = self.n;
        let x: Vec<f64> = q.iter().chain(p).chain(u).copied().collect();
        let mut out = vec![0.0; n * n + 3 * n];
        self.tape.eval(&x, &mut out).expect("evaluate the tape");
        let m = DMatrix::from_row_slice(n, n, &out[..n * n]);
        let cpf = DVector::from_fn(n, |i, _| out[n * n + i] + out[n * n + n + i]);
        let qf = DVector::from_fn(n, |i, _| out[n * n + 2 * n + i]);
        (m, cpf, qf)
    }
}

fn derive(model: &UrdfModel, label: &str) -> Compiled {
    let t0 = Instant::now();
    let eq = create_model_sim(&model.system).expect("derive");
    let derive_s = t0.elapsed().as_secs_f64();
    let mut outputs: Vec<Expr> = eq.m.as_slice().to_vec();
    outputs.extend(&eq.cp);
    outputs.extend(&eq.f);
    outputs.extend(&eq.q_forces);
    let dag = Expr::dag_size_all(&outputs);
    let dag_m = Expr::dag_size_all(eq.m.as_slice());
    let t1 = Instant::now();
    let inputs: Vec<Expr> = eq.q.iter().chain(&eq.p).chain(&model.inputs).copied().collect();
    let tape = Tape::compile(&outputs, &inputs).expect("compile the tape");
    println!(
        "{label}: {} coordinates, derivation {derive_s:.2} s, DAG nodes {dag} (M alone {dag_m}), \
         tape {} ops compiled in {:.2} s",
        eq.q.len(),
        tape.op_count(),
        t1.elapsed().as_secs_f64()
    );
    Compiled { n: eq.q.len(), q: eq.q, p: eq.p, inputs: model.inputs.clone(), tape: TapeEvaluator::new(tape) }
}

/// One random state in our coordinates, and the same state as the peer's request.
struct State {
    q: Vec<f64>,
    p: Vec<f64>,
    u: Vec<f64>,
    request: Value,
}

fn random_state(model: &UrdfModel, c: &Compiled, rng: &mut rand::rngs::StdRng) -> State {
    let mut q: Vec<f64> = (0..c.n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let p: Vec<f64> = (0..c.n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let u: Vec<f64> = (0..c.inputs.len()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let at = |v: &[f64], syms: &[Expr], s: Expr| syms.iter().position(|x| *x == s).map(|i| v[i]);
    let mut joints = serde_json::Map::new();
    let mut base = Value::Null;
    for j in &model.joints {
        match j.kind {
            UrdfJointKind::Fixed => {}
            UrdfJointKind::FloatingBase => {
                let qi = |k: usize| c.q.iter().position(|x| *x == Expr::symbol(FLOATING_BASE_Q[k])).unwrap();
                // Yaw anywhere, pitch and roll away from the Euler singularity.
                q[qi(0)] = rng.random_range(-3.0..3.0);
                let qb: Vec<f64> = (0..6).map(|k| q[qi(k)]).collect();
                let pb: Vec<f64> =
                    FLOATING_BASE_P.iter().map(|s| at(&p, &c.p, Expr::symbol(s)).unwrap()).collect();
                base = json!({
                    "yaw_pitch_roll": [qb[0], qb[1], qb[2]],
                    "xyz": [qb[3], qb[4], qb[5]],
                    "w_body": [pb[2], pb[1], pb[0]],
                    "v_body": [pb[3], pb[4], pb[5]],
                });
            }
            _ => {
                let input = j.input.expect("an actuated joint");
                let vals = [
                    at(&q, &c.q, j.q[0]).unwrap(),
                    at(&p, &c.p, j.p[0]).unwrap(),
                    at(&u, &c.inputs, input).unwrap(),
                ];
                joints.insert(j.name.clone(), json!(vals));
            }
        }
    }
    State { q, p, u, request: json!({"joints": joints, "base": base}) }
}

/// For each of our quasi-velocities, Pinocchio's velocity index.
fn permutation(model: &UrdfModel, c: &Compiled, pin_joints: &Value) -> Vec<usize> {
    let mut perm = vec![usize::MAX; c.n];
    for row in pin_joints.as_array().expect("joints") {
        let (name, iv, nv) =
            (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize, row[2].as_u64().unwrap());
        if nv == 6 {
            // Ours (ωz, ωy, ωx, vx, vy, vz); Pinocchio's (vx, vy, vz, ωx, ωy, ωz).
            for (k, s) in FLOATING_BASE_P.iter().enumerate() {
                let i = c.p.iter().position(|x| *x == Expr::symbol(s)).unwrap();
                perm[i] = iv + [5, 4, 3, 0, 1, 2][k];
            }
        } else {
            let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
            let i = c.p.iter().position(|x| *x == j.p[0]).unwrap();
            perm[i] = iv;
        }
    }
    assert!(perm.iter().all(|&k| k < c.n), "every coordinate is matched by name: {perm:?}");
    perm
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(f64::MIN_POSITIVE)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("a list").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// Loads the robot `relative` to example-robot-data's robots folder and compares it with
/// Pinocchio.
fn check_robot(relative: &str, floating: bool) {
    if let Some(path) = robot_file(relative) {
        check_against_pinocchio(&path, relative, floating);
    }
}

/// Loads `path`, derives, and compares with Pinocchio at 5 random states.
fn check_against_pinocchio(path: &Path, what: &str, floating: bool) {
    let options =
        UrdfOptions { floating_base: floating, mimic_as_independent: true, ..UrdfOptions::default() };
    let model = load_urdf_model(path, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
    let label = format!("{} ({what}{})", model.name, if floating { ", floating base" } else { "" });
    let mut c = derive(&model, &label);
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let states: Vec<State> = (0..5).map(|_| random_state(&model, &c, &mut rng)).collect();
    let answer = peer(&json!({
        "action": "dynamics",
        "urdf": path,
        "floating": floating,
        "states": states.iter().map(|s| s.request.clone()).collect::<Vec<_>>(),
    }));
    let perm = permutation(&model, &c, &answer["joints"]);
    let n = c.n;
    let mut worst = [0.0f64; 4];
    for (k, (s, r)) in states.iter().zip(answer["results"].as_array().unwrap()).enumerate() {
        let zero_u = vec![0.0; s.u.len()];
        let zero_p = vec![0.0; n];
        let (m, bias, _) = c.eval(&s.q, &s.p, &zero_u);
        let (_, grav, _) = c.eval(&s.q, &zero_p, &zero_u);
        let (_, cpf, qf) = c.eval(&s.q, &s.p, &s.u);
        let pd = m.clone().lu().solve(&(qf - cpf)).expect("M is invertible");
        let pin_m: Vec<Vec<f64>> = r["M"].as_array().unwrap().iter().map(numbers).collect();
        let (pin_bias, pin_grav, pin_aba) = (numbers(&r["bias"]), numbers(&r["gravity"]), numbers(&r["aba"]));
        let ours_m: Vec<f64> = m.transpose().as_slice().to_vec();
        let ref_m: Vec<f64> =
            (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| pin_m[perm[i]][perm[j]]).collect();
        let pick = |v: &[f64]| -> Vec<f64> { perm.iter().map(|&i| v[i]).collect() };
        let errs = [
            rel(&ours_m, &ref_m),
            rel(bias.as_slice(), &pick(&pin_bias)),
            rel(grav.as_slice(), &pick(&pin_grav)),
            rel(pd.as_slice(), &pick(&pin_aba)),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        for (what, e) in ["M", "C p + F - Q", "gravity", "forward dynamics"].iter().zip(errs) {
            assert!(e < 1e-9, "{label}, state {k}: {what} differs from Pinocchio by {e:e}");
        }
    }
    println!(
        "{label}: max relative errors against Pinocchio: M {:.1e}, bias {:.1e}, gravity {:.1e}, aba {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

#[test]
fn ur5_agrees_with_pinocchio() {
    check_robot("ur_description/urdf/ur5_robot.urdf", false);
}

#[test]
fn panda_agrees_with_pinocchio() {
    check_robot("panda_description/urdf/panda.urdf", false);
}

#[test]
fn solo12_agrees_with_pinocchio() {
    check_robot("solo_description/robots/solo12.urdf", true);
}

#[test]
fn anymal_c_agrees_with_pinocchio() {
    check_robot("anymal_c_simple_description/urdf/anymal.urdf", true);
}

/// iCub: its head link's inertia is zero but for a rounding residue (ixz = 2.4e-35), which the
/// inertia check, judged against the link's own scale, lets through as Pinocchio does.
#[test]
fn icub_agrees_with_pinocchio() {
    check_robot("icub_description/robots/icub.urdf", true);
}

#[test]
fn talos_full_agrees_with_pinocchio() {
    check_robot("talos_data/robots/talos_full_v2.urdf", true);
}

/// The test arm below with a prismatic slider on an unaligned axis: continuous joints (two
/// configuration entries in Pinocchio), rotated joint and inertial frames, off-diagonal
/// inertias and a fixed joint with a rotation; with a fixed and a floating base.
#[test]
fn test_arm_agrees_with_pinocchio() {
    if !have_pinocchio() {
        return;
    }
    let slider = r#"  <link name="slide">
    <inertial>
      <origin xyz="0.05 -0.02 0.01" rpy="-0.4 0.7 0.2"/>
      <mass value="0.3"/>
      <inertia ixx="0.003" ixy="-0.0002" ixz="0.0001" iyy="0.002" iyz="0.0003" izz="0.004"/>
    </inertial>
  </link>
  <joint name="slider" type="prismatic">
    <parent link="tool"/>
    <child link="slide"/>
    <origin xyz="0.02 0.01 0.05" rpy="0.5 -0.3 0.9"/>
    <axis xyz="0.3 0.4 1"/>
    <limit lower="-0.1" upper="0.1" effort="20" velocity="0.5"/>
  </joint>
  <transmission"#;
    let text = GOOD.replacen("  <transmission", slider, 1);
    let dir = std::env::temp_dir().join(format!("poincare-urdf-arm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("arm.urdf");
    std::fs::write(&file, &text).unwrap();
    check_against_pinocchio(&file, "test arm", false);
    // Floating, the root link needs mass (a massless free body makes M singular).
    let torso = r#"<link name="world">
    <inertial>
      <origin xyz="0.01 0.02 -0.03" rpy="0.2 0.1 -0.3"/>
      <mass value="4"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.06" iyz="-0.001" izz="0.04"/>
    </inertial>
  </link>"#;
    let file = dir.join("floating_arm.urdf");
    std::fs::write(&file, text.replacen(r#"<link name="world"/>"#, torso, 1)).unwrap();
    check_against_pinocchio(&file, "test arm", true);
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// Import semantics and bad input

/// A valid arm: a revolute shoulder with a limit, a continuous elbow, a fixed tool; the tests
/// break one thing at a time.
const GOOD: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="world"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/>
    </inertial>
    <visual><geometry><mesh filename="package://arm/upper.dae"/></geometry></visual>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.01 0 0.15" rpy="0.1 0.2 0.3"/>
      <mass value="0.8"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="40" velocity="2"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 0.4" rpy="0.3 0 0"/>
    <dynamics damping="0.1" friction="0.01"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="lower"/>
    <child link="tool"/>
    <origin xyz="0 0 0.3" rpy="0 0 1.2"/>
  </joint>
  <transmission name="t"><type>SimpleTransmission</type></transmission>
  <gazebo reference="upper"><material>Gazebo/Grey</material></gazebo>
</robot>
"#;

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in text"))
}

/// The error of `text`, which must be a URDF error of `kind` at the line containing
/// `line_needle` whose message names `named`.
fn expect_error(text: &str, options: &UrdfOptions, kind: UrdfErrorKind, line_needle: &str, named: &str) {
    let e = match parse_urdf(text, options) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    };
    let msg = e.to_string();
    let MultibodyError::Urdf { kind: k, line, .. } = e.innermost() else { panic!("not a URDF error: {msg}") };
    assert_eq!(*k, kind, "{msg}");
    assert_eq!(*line, line_of(text, line_needle), "{msg}");
    assert_eq!(e.line(), Some(*line));
    assert!(msg.contains(named), "`{msg}` does not name `{named}`");
    assert!(msg.starts_with(&format!("line {line}: ")), "{msg}");
}

fn bad(text: &str, kind: UrdfErrorKind, line_needle: &str, named: &str) {
    expect_error(text, &UrdfOptions::default(), kind, line_needle, named);
}

#[test]
fn the_arm_imports_with_named_coordinates_merged_tool_and_metadata() {
    let m = parse_urdf_model(GOOD, &UrdfOptions::default()).unwrap();
    assert_eq!(m.name, "arm");
    let sys = &m.system;
    assert_eq!(sys.q(), vec![Expr::symbol("q_shoulder"), Expr::symbol("q_elbow")]);
    assert_eq!(sys.p(), vec![Expr::symbol("p_shoulder"), Expr::symbol("p_elbow")]);
    assert_eq!(m.inputs, vec![Expr::symbol("tau_shoulder"), Expr::symbol("tau_elbow")]);
    assert_eq!(sys.body_order(), &[1, 2]);
    // The tool is merged into the lower arm's body: mass 0.8 + 0.2.
    assert_eq!(sys.body(2).unwrap().mass(), Expr::float(1.0));
    let tool = m.link("tool").unwrap();
    assert_eq!((tool.body, tool.node), (2, Some(3)));
    assert!((tool.position[2] - 0.3).abs() < 1e-15);
    assert_eq!(sys.terminal_nodes(), vec![3]);
    assert_eq!(m.link("world").unwrap().body, 0);
    let shoulder = m.joint("shoulder").unwrap();
    assert_eq!(shoulder.kind, UrdfJointKind::Revolute);
    assert_eq!(shoulder.number, Some(1));
    let lim = shoulder.limits.unwrap();
    assert_eq!(
        (lim.lower, lim.upper, lim.effort, lim.velocity),
        (Some(-1.5), Some(1.5), Some(40.0), Some(2.0))
    );
    let elbow = m.joint("elbow").unwrap();
    assert_eq!(
        (elbow.kind, elbow.damping, elbow.friction),
        (UrdfJointKind::Continuous, Some(0.1), Some(0.01))
    );
    assert_eq!(elbow.line, line_of(GOOD, r#"<joint name="elbow""#));
    let wrist = m.joint("wrist").unwrap();
    assert_eq!((wrist.kind, wrist.number, wrist.q.len()), (UrdfJointKind::Fixed, None, 0));
    // URDF's default axis is x: the elbow turns about the x axis of its frame.
    let h = sys.joint(2).unwrap().h();
    let axis: Vec<f64> = (0..3).map(|i| h[(i, 0)].as_number().map_or(f64::NAN, |n| n.to_f64())).collect();
    assert_eq!(axis, [1.0, 0.0, 0.0]);
    let eq = create_model_sim(sys).unwrap();
    assert_eq!(eq.q_forces, m.inputs);
    // The same through load_urdf from a file.
    let dir = std::env::temp_dir().join(format!("poincare-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("arm.urdf");
    std::fs::write(&file, GOOD).unwrap();
    let (sys2, params) = poincare_multibody::load_urdf(&file, &UrdfOptions::default()).unwrap();
    assert_eq!((&sys2, params.len()), (sys, 0));
    std::fs::remove_dir_all(&dir).ok();
    let e = poincare_multibody::load_urdf(Path::new("/nonexistent/robot.urdf"), &UrdfOptions::default());
    assert!(matches!(e, Err(MultibodyError::Io { .. })));
}

#[test]
fn floating_base_has_named_free_coordinates() {
    let options = UrdfOptions { floating_base: true, ..UrdfOptions::default() };
    let m = parse_urdf_model(GOOD, &options).unwrap();
    let q: Vec<String> = m.system.q().iter().map(|e| e.to_string()).collect();
    assert_eq!(&q[..6], FLOATING_BASE_Q);
    assert_eq!(&q[6..], ["q_shoulder", "q_elbow"]);
    let base = &m.joints[0];
    assert_eq!((base.kind, base.child.as_str(), base.input), (UrdfJointKind::FloatingBase, "world", None));
    assert_eq!(m.system.joint(1).unwrap().kind(), "free");
    // The world link is now a massless body carrying the shoulder.
    assert_eq!(m.link("world").unwrap().body, 1);
    assert_eq!(m.inputs.len(), 2);
}

/// A link split in two by a fixed joint (with a rotated, offset origin) has the dynamics of
/// the single link with the combined mass properties.
#[test]
fn fixed_joints_merge_mass_properties() {
    let split = r#"<robot name="two">
      <link name="base"/>
      <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
      <link name="b"><inertial><origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/><mass value="2"/>
        <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.06"/></inertial></link>
      <link name="c"/>
      <link name="d"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0.3 0.4 1"/></joint>
      <joint name="f1" type="fixed"><parent link="a"/><child link="c"/><origin xyz="0 0.1 0"/></joint>
      <joint name="f2" type="fixed"><parent link="c"/><child link="d"/><origin rpy="1.5707963267948966 0 0"/></joint>
      <joint name="f3" type="fixed"><parent link="d"/><child link="b"/></joint>
    </robot>"#;
    // b's com in a's frame: Rx(90°)·(0, 0, 0.5) + (0, 0.1, 0) = (0, -0.4, 0); the total com is
    // (0.2·1 + 0·2, −0.4·2, 0)/3.
    let two = parse_urdf_model(split, &UrdfOptions::default()).unwrap();
    let body = two.system.body(1).unwrap();
    let (com, inertia) = body.rigid_data().unwrap();
    let f = |e: Expr| e.as_number().map(|n| n.to_f64()).unwrap_or_else(|| panic!("{e} is not a number"));
    assert!((f(body.mass()) - 3.0).abs() < 1e-15);
    let c = [0.2 / 3.0, -0.8 / 3.0, 0.0];
    for k in 0..3 {
        assert!((f(com[k]) - c[k]).abs() < 1e-15, "com {com:?}");
    }
    // Parallel axis: parts at a = (0.2, 0, 0) and b = (0, -0.4, 0) about c.
    let (da, db) = ([0.2 - c[0], -c[1], 0.0], [-c[0], -0.4 - c[1], 0.0]);
    let pa = |d: [f64; 3], m: f64, i: usize, k: usize| {
        let n2: f64 = d.iter().map(|x| x * x).sum();
        m * (if i == k { n2 } else { 0.0 } - d[i] * d[k])
    };
    // b's moments (0.04, 0.05, 0.06) turn by Rz(90°) into b's axes as (0.05, 0.04, 0.06), then
    // by Rx(90°) into a's axes as (0.05, 0.06, 0.04).
    let ib = [[0.05, 0.0, 0.0], [0.0, 0.06, 0.0], [0.0, 0.0, 0.04]];
    let ia = [[0.01, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.03]];
    for i in 0..3 {
        for k in 0..3 {
            let want = ia[i][k] + ib[i][k] + pa(da, 1.0, i, k) + pa(db, 2.0, i, k);
            assert!(
                (f(inertia[i][k]) - want).abs() < 1e-14,
                "inertia ({i}, {k}): {} vs {want}",
                inertia[i][k]
            );
        }
    }
    // Three merged links, two of them massless, derive; so does the single link.
    assert_eq!(two.system.terminal_nodes().len(), 3);
    create_model_sim(&two.system).unwrap();
}

#[test]
fn massless_chains_derive() {
    let text = r#"<robot name="m">
      <link name="w"/><link name="a"/><link name="b"/><link name="c"/>
      <link name="d"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="w"/><child link="a"/><axis xyz="0 0 1"/></joint>
      <joint name="f1" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/></joint>
      <joint name="f2" type="fixed"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/></joint>
      <joint name="j2" type="prismatic"><parent link="c"/><child link="d"/></joint>
    </robot>"#;
    let (sys, _) = parse_urdf(text, &UrdfOptions::default()).unwrap();
    assert_eq!(sys.body(1).unwrap().mass().as_number().map(|n| n.to_f64()), Some(0.0));
    let eq = create_model_sim(&sys).unwrap();
    assert_eq!(eq.m.rows(), 2);
}

#[test]
fn joint_names_are_sanitized() {
    let text =
        GOOD.replace(r#""shoulder""#, r#""arm/shoulder-1""#).replace(r#""elbow""#, r#""arm.shoulder.1""#);
    let (sys, _) = parse_urdf(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(sys.q(), vec![Expr::symbol("q_arm_shoulder_1"), Expr::symbol("q_arm_shoulder_1_2")]);
}

#[test]
fn not_xml() {
    let text = GOOD.replace("<link name=\"tool\">", "<link name=\"tool\"");
    let e = parse_urdf(&text, &UrdfOptions::default()).unwrap_err();
    let MultibodyError::UrdfXml { source, .. } = &e else { panic!("not an XML error: {e}") };
    assert!(e.to_string().ends_with(&format!(": robot: not XML: {source}")), "{e}");
    assert!(std::error::Error::source(&e).is_some_and(|s| s.is::<roxmltree::Error>()));
    assert!(e.line().is_some_and(|l| l >= line_of(&text, "<link name=\"tool\"")), "{e}");
}

#[test]
fn not_a_robot() {
    let text = GOOD.replace("<robot name=\"arm\">", "<sdf name=\"arm\">").replace("</robot>", "</sdf>");
    bad(&text, UrdfErrorKind::Malformed, "<sdf", "<sdf>");
}

#[test]
fn no_root_link() {
    // The tool closes a loop back to the world: every link has a parent.
    let text = GOOD.replace(
        "  <transmission",
        "  <joint name=\"back\" type=\"fixed\"><parent link=\"tool\"/><child link=\"world\"/></joint>\n  <transmission",
    );
    bad(&text, UrdfErrorKind::NoRoot, "<joint name=\"back\"", "joint `back`");
    bad("<robot name=\"empty\"/>", UrdfErrorKind::NoRoot, "<robot", "robot");
}

#[test]
fn two_root_links() {
    let text = GOOD.replace("  <link name=\"world\"/>", "  <link name=\"world\"/>\n  <link name=\"spare\"/>");
    bad(&text, UrdfErrorKind::SeveralRoots, "<link name=\"spare\"", "link `spare`");
}

#[test]
fn a_cycle() {
    let text = GOOD.replace(
        "  <transmission",
        "  <link name=\"c1\"/><link name=\"c2\"/>\n  \
         <joint name=\"loop1\" type=\"fixed\"><parent link=\"c1\"/><child link=\"c2\"/></joint>\n  \
         <joint name=\"loop2\" type=\"fixed\"><parent link=\"c2\"/><child link=\"c1\"/></joint>\n  <transmission",
    );
    bad(&text, UrdfErrorKind::Cycle, "<joint name=\"loop2\"", "joint `loop2`");
}

#[test]
fn a_link_with_two_parents() {
    let text = GOOD.replace(
        "  <transmission",
        "  <joint name=\"second\" type=\"fixed\"><parent link=\"world\"/><child link=\"lower\"/></joint>\n  <transmission",
    );
    bad(&text, UrdfErrorKind::SeveralParents, "<joint name=\"second\"", "link `lower`");
}

#[test]
fn a_joint_naming_a_missing_link() {
    let text = GOOD.replace("<child link=\"tool\"/>", "<child link=\"gripper\"/>");
    bad(&text, UrdfErrorKind::MissingLink, "<joint name=\"wrist\"", "joint `wrist`");
    let text = GOOD.replace("<parent link=\"upper\"/>", "<parent link=\"uper\"/>");
    bad(&text, UrdfErrorKind::MissingLink, "<joint name=\"elbow\"", "`uper`");
}

#[test]
fn inertia_that_is_not_positive() {
    let text = GOOD.replace("ixx=\"0.01\" ixy=\"0.001\"", "ixx=\"-0.01\" ixy=\"0.001\"");
    bad(&text, UrdfErrorKind::Inertia, "ixx=\"-0.01\"", "link `lower`");
    // Positive diagonal, but the off-diagonal entry makes it indefinite.
    let text = GOOD.replace("ixx=\"0.01\" ixy=\"0.001\"", "ixx=\"0.01\" ixy=\"0.5\"");
    bad(&text, UrdfErrorKind::Inertia, "ixy=\"0.5\"", "link `lower`");
    let text = GOOD.replace("<mass value=\"0.8\"/>", "<mass value=\"-0.8\"/>");
    bad(&text, UrdfErrorKind::Inertia, "<mass value=\"-0.8\"/>", "link `lower`");
}

#[test]
fn nan_and_infinite_numbers() {
    let text = GOOD.replace("<mass value=\"1.5\"/>", "<mass value=\"NaN\"/>");
    bad(&text, UrdfErrorKind::Number, "<mass value=\"NaN\"/>", "link `upper`");
    let text = GOOD
        .replace("<origin xyz=\"0 0 0.4\" rpy=\"0.3 0 0\"/>", "<origin xyz=\"0 0 inf\" rpy=\"0.3 0 0\"/>");
    bad(&text, UrdfErrorKind::Number, "xyz=\"0 0 inf\"", "joint `elbow`");
    let text = GOOD.replace("<limit lower=\"-1.5\"", "<limit lower=\"-infinity\"");
    bad(&text, UrdfErrorKind::Number, "<limit", "joint `shoulder`");
    let text = GOOD.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 one 0\"/>");
    bad(&text, UrdfErrorKind::Number, "<axis", "joint `shoulder`");
    let text = GOOD.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 1\"/>");
    bad(&text, UrdfErrorKind::Number, "<axis", "joint `shoulder`");
}

#[test]
fn zero_axis() {
    let text = GOOD.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>");
    bad(&text, UrdfErrorKind::ZeroAxis, "<axis xyz=\"0 0 0\"/>", "joint `shoulder`");
}

#[test]
fn mimic_joints() {
    let text = GOOD.replace(
        "<dynamics damping",
        "<mimic joint=\"shoulder\" multiplier=\"-2\" offset=\"0.1\"/>\n    <dynamics damping",
    );
    bad(&text, UrdfErrorKind::Mimic, "<mimic", "joint `elbow`");
    let options = UrdfOptions { mimic_as_independent: true, ..UrdfOptions::default() };
    let m = parse_urdf_model(&text, &options).unwrap();
    let mimic = m.joint("elbow").unwrap().mimic.clone().unwrap();
    assert_eq!((mimic.joint.as_str(), mimic.multiplier, mimic.offset), ("shoulder", -2.0, 0.1));
    assert_eq!(m.system.q().len(), 2);
}

#[test]
fn unsupported_joint_types() {
    for ty in ["floating", "planar", "ball"] {
        let text = GOOD.replace("type=\"continuous\"", &format!("type=\"{ty}\""));
        bad(&text, UrdfErrorKind::UnsupportedJoint, "<joint name=\"elbow\"", "joint `elbow`");
        let msg = parse_urdf(&text, &UrdfOptions::default()).unwrap_err().to_string();
        assert!(msg.contains(ty), "{msg}");
    }
}

#[test]
fn a_name_used_twice() {
    let text = GOOD.replace("  <link name=\"tool\">", "  <link name=\"upper\">");
    let e = parse_urdf(&text, &UrdfOptions::default()).unwrap_err();
    assert!(matches!(e, MultibodyError::Urdf { kind: UrdfErrorKind::Malformed, .. }), "{e}");
    assert_eq!(e.line(), Some(line_of(GOOD, "<link name=\"tool\">")), "{e}");
    assert!(e.to_string().contains("link `upper`"), "{e}");
    let text = GOOD.replace("<joint name=\"wrist\"", "<joint name=\"elbow\"");
    let e = parse_urdf(&text, &UrdfOptions::default()).unwrap_err();
    assert_eq!(e.line(), Some(line_of(GOOD, "<joint name=\"wrist\"")), "{e}");
    assert!(e.to_string().contains("joint `elbow`"), "{e}");
}

#[test]
fn malformed_elements_name_the_joint() {
    let text = GOOD.replace("    <parent link=\"lower\"/>\n", "");
    bad(&text, UrdfErrorKind::Malformed, "<joint name=\"wrist\"", "joint `wrist`");
    let text = GOOD.replace("<mass value=\"0.8\"/>", "<mass/>");
    bad(&text, UrdfErrorKind::Malformed, "<mass/>", "link `lower`");
    let text = GOOD.replace("<joint name=\"wrist\" type=\"fixed\">", "<joint name=\"wrist\">");
    bad(&text, UrdfErrorKind::Malformed, "<joint name=\"wrist\"", "joint `wrist`");
}
