//! SDF import: a planar four-bar written with a loop joint closes where its poses put it and
//! its residual is the geometric one elsewhere; the structures the reader does not implement
//! are typed errors at their line; Cassie (example-robot-data's `cassie_v2.sdf`, 22 revolute
//! tree joints and 4 ball joints closing its rods) is closed at q = 0, and its M(q), C p + F
//! and loop rows agree with a Pinocchio model built from the same file by
//! `tests/peers/pinocchio_sdf.py` (this pip Pinocchio cannot read SDF), and so do its
//! constrained dynamics (p' and the constraint forces `Aᵀλ`) at assembled states, against
//! `constraintDynamics` and a KKT solve of Pinocchio's terms.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use nalgebra::DMatrix;
use poincare_cas::{Expr, Tape, TapeEvaluator};
use poincare_multibody::{
    DependentRows, LoopKind, MultibodyError, UrdfErrorKind, UrdfModel, UrdfOptions, create_model_sim,
    load_sdf_model, multiplier_form, parse_sdf_model,
};
use rand::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::pinocchio::robot_file;

const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/pinocchio_sdf.py");

/// Runs the SDF peer on one request.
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
        panic!("Pinocchio SDF peer: {e}");
    }
    v
}

/// Values of `exprs` at `values` of `inputs`.
fn eval(exprs: &[Expr], inputs: &[Expr], values: &[f64]) -> Vec<f64> {
    let mut t = TapeEvaluator::new(Tape::compile(exprs, inputs).expect("compile"));
    let mut out = vec![0.0; exprs.len()];
    t.eval(values, &mut out).expect("evaluate");
    out
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in text"))
}

// ---------------------------------------------------------------------------------------------
// A four-bar

/// Crank, coupler and rocker lengths, ground pivot distance, and the crank angle of the file.
const A: f64 = 0.3;
const B: f64 = 1.0;
const C: f64 = 0.8;
const D: f64 = 1.0;
const THETA: f64 = 0.9;

/// The assembled angles (crank, coupler, rocker) at crank angle `THETA`.
fn assembly() -> (f64, f64, f64) {
    let (ax, ay) = (A * THETA.cos(), A * THETA.sin());
    // B on the circle of radius B about A and of radius C about (D, 0), the upper solution.
    let (dx, dy) = (D - ax, -ay);
    let l = (dx * dx + dy * dy).sqrt();
    let along = (B * B - C * C + l * l) / (2.0 * l);
    let h = (B * B - along * along).sqrt();
    let (ux, uy) = (dx / l, dy / l);
    let (bx, by) = (ax + along * ux - h * uy, ay + along * uy + h * ux);
    (THETA, (by - ay).atan2(bx - ax), by.atan2(bx - D))
}

/// The four-bar in SDF: the coupler's link frame at its middle (so its joint has a pose in
/// it), the loop joint `rocker-tip` of type `loop_type` at the rocker's tip (its pose in the
/// rocker's frame) closing on the coupler.
fn four_bar(loop_type: &str) -> String {
    let (th, phi, psi) = assembly();
    let (ax, ay) = (A * th.cos(), A * th.sin());
    let (mx, my) = (ax + B / 2.0 * phi.cos(), ay + B / 2.0 * phi.sin());
    let inertial = |m: f64, l: f64| {
        format!(
            "<inertial><pose>{} 0 0 0 0 0</pose><mass>{m}</mass><inertia><ixx>0.001</ixx><ixy>0</ixy>\
             <ixz>0</ixz><iyy>{i}</iyy><iyz>0</iyz><izz>{i}</izz></inertia></inertial>",
            l / 2.0,
            i = m * l * l / 12.0
        )
    };
    format!(
        r#"<?xml version="1.0"?>
<sdf version="1.6">
  <model name="four_bar">
    <link name="ground"><pose>0 0 0 0 0 0</pose></link>
    <link name="crank"><pose>0 0 0 0 0 {th}</pose>{crank}
      <visual name="v"><geometry><box><size>1 1 1</size></box></geometry></visual></link>
    <link name="coupler"><pose>{mx} {my} 0 0 0 {phi}</pose>{coupler}</link>
    <link name="rocker"><pose>{D} 0 0 0 0 {psi}</pose>{rocker}</link>
    <joint name="crank_joint" type="revolute"><parent>ground</parent><child>crank</child>
      <axis><xyz>0 0 1</xyz><dynamics><damping>0.5</damping></dynamics></axis></joint>
    <joint name="coupler_joint" type="revolute"><parent>crank</parent><child>coupler</child>
      <pose>{mb} 0 0 0 0 0</pose><axis><xyz>0 0 1</xyz></axis></joint>
    <joint name="rocker_joint" type="revolute"><parent>ground</parent><child>rocker</child>
      <axis><xyz>0 0 1</xyz><limit><lower>-1</lower><upper>2</upper></limit></axis></joint>
    <joint name="rocker-tip" type="{loop_type}"><parent>coupler</parent><child>rocker</child>
      <pose>{C} 0 0 0 0 0</pose><axis><xyz>0 0 1</xyz></axis></joint>
    <self_collide>0</self_collide>
    <plugin name="p" filename="libp.so"/>
  </model>
</sdf>
"#,
        crank = inertial(1.0, A),
        coupler = inertial(2.0, B),
        rocker = inertial(1.5, C),
        mb = -B / 2.0,
    )
}

/// The loop residual the geometry gives at the tree coordinates `q`: the rocker tip minus the
/// coupler tip along the joint frame fixed on the coupler (x and y rows).
fn four_bar_residual(q: [f64; 3]) -> [f64; 2] {
    let (th, phi, psi) = assembly();
    let crank = th + q[0];
    let coupler = phi + q[0] + q[1];
    let (tx, ty) = (A * crank.cos() + B * coupler.cos(), A * crank.sin() + B * coupler.sin());
    let rocker = psi + q[2];
    let (rx, ry) = (D + C * rocker.cos(), C * rocker.sin());
    // Frame a turns with the coupler, from the rocker's orientation at q = 0.
    let alpha = psi + q[0] + q[1];
    let (dx, dy) = (rx - tx, ry - ty);
    [alpha.cos() * dx + alpha.sin() * dy, -alpha.sin() * dx + alpha.cos() * dy]
}

#[test]
fn a_four_bar_with_a_loop_joint_closes_where_its_poses_put_it() {
    for (loop_type, kind, kept, dropped) in [
        (
            "revolute",
            LoopKind::Revolute,
            vec!["rocker_tip_x", "rocker_tip_y"],
            vec!["rocker_tip_z", "rocker_tip_rx", "rocker_tip_ry"],
        ),
        ("ball", LoopKind::Point, vec!["rocker_tip_x", "rocker_tip_y"], vec!["rocker_tip_z"]),
    ] {
        let text = four_bar(loop_type);
        let m =
            parse_sdf_model(&text, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{loop_type}: {e}"));
        let sys = &m.system;
        let q = ["q_crank_joint", "q_coupler_joint", "q_rocker_joint"].map(Expr::symbol);
        assert_eq!(sys.q(), q);
        assert_eq!(m.joints.len(), 3, "loop joints are not tree joints");
        assert_eq!(m.joint("crank_joint").unwrap().damping, Some(0.5));
        assert_eq!(m.joint("rocker_joint").unwrap().limits.unwrap().upper, Some(2.0));
        assert_eq!(sys.dependent_rows(), DependentRows::Drop);
        let loops: Vec<_> = sys.loops().collect();
        assert_eq!(loops.len(), 1);
        assert_eq!((loops[0].name.as_str(), loops[0].kind), ("rocker_tip", kind));
        // The coupler's body frame is its joint frame, half a coupler behind the link frame.
        let coupler = m.link("coupler").unwrap();
        assert!((coupler.position[0] - B / 2.0).abs() < 1e-15 && coupler.position[1].abs() < 1e-15);
        assert!((0..3).all(|i| (0..3).all(|k| (coupler.rotation[i][k] - f64::from(u8::from(i == k))).abs() < 1e-15)));

        let eq = create_model_sim(sys).unwrap();
        let me = multiplier_form(sys, &eq).unwrap();
        assert_eq!(me.names, kept, "{loop_type}");
        assert_eq!(me.dropped, dropped, "{loop_type}");
        let phi: Vec<Expr> = me.phi.iter().map(|p| p.expect("a loop residual")).collect();
        let closed = eval(&phi, &q, &[0.0; 3]);
        assert!(closed.iter().all(|x| x.abs() < 1e-14), "{loop_type}: φ(0) = {closed:?}");
        for at in [[0.2, -0.3, 0.4], [-1.0, 0.7, 2.5]] {
            let ours = eval(&phi, &q, &at);
            let expect = four_bar_residual(at);
            for (o, e) in ours.iter().zip(expect) {
                assert!((o - e).abs() < 1e-13, "{loop_type} at {at:?}: φ = {ours:?}, geometry {expect:?}");
            }
        }
    }
}

/// The error of `text`, which must be an SDF error of `kind` at the line containing `needle`
/// whose message contains `says`.
fn bad(text: &str, kind: UrdfErrorKind, needle: &str, says: &str) {
    let e = match parse_sdf_model(text, &UrdfOptions::default()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    };
    let msg = e.to_string();
    let MultibodyError::Urdf { kind: k, line, .. } = e.innermost() else {
        panic!("not an import error: {msg}")
    };
    assert_eq!(*k, kind, "{msg}");
    assert_eq!(*line, line_of(text, needle), "{msg}");
    assert!(msg.contains(says), "`{says}` not in: {msg}");
}

#[test]
fn sdf_structures_that_are_not_read_are_refused_at_their_line() {
    use UrdfErrorKind as K;
    let good = four_bar("ball");
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        good.replacen(from, to, 1)
    };
    bad(&edit("<sdf version=\"1.6\">", "<sdf version=\"1.7\">"), K::Malformed, "<sdf", "1.7");
    bad(
        &edit("<sdf version=\"1.6\">", "<robot name=\"x\">").replace("</sdf>", "</robot>"),
        K::Malformed,
        "<robot",
        "<robot>",
    );
    bad(
        &edit("  <model name=\"four_bar\">", "  <world name=\"w\"/>\n  <model name=\"four_bar\">"),
        K::Malformed,
        "<world",
        "<world>",
    );
    bad(
        &edit("<self_collide>", "<model name=\"inner\"/><self_collide>"),
        K::Malformed,
        "<model name=\"inner\"",
        "nested",
    );
    bad(
        &edit("<self_collide>", "<include><uri>model://x</uri></include><self_collide>"),
        K::Malformed,
        "<include",
        "<include>",
    );
    bad(
        &edit("<pose>0 0 0 0 0 0</pose>", "<pose relative_to=\"crank\">0 0 0 0 0 0</pose>"),
        K::Malformed,
        "ground",
        "relative_to",
    );
    bad(
        &edit("<pose>0 0 0 0 0 0</pose>", "<pose frame=\"crank\">0 0 0 0 0 0</pose>"),
        K::Malformed,
        "ground",
        "frame",
    );
    bad(
        &edit("<xyz>0 0 1</xyz><dynamics>", "<xyz expressed_in=\"__model__\">0 0 1</xyz><dynamics>"),
        K::Malformed,
        "<xyz expressed_in",
        "expressed_in",
    );
    bad(
        &edit(
            "<xyz>0 0 1</xyz><dynamics>",
            "<xyz>0 0 1</xyz><use_parent_model_frame>1</use_parent_model_frame><dynamics>",
        ),
        K::Malformed,
        "use_parent_model_frame",
        "use_parent_model_frame",
    );
    bad(
        &edit(
            "type=\"revolute\"><parent>ground</parent><child>crank",
            "type=\"universal\"><parent>ground</parent><child>crank",
        ),
        K::UnsupportedJoint,
        "crank_joint",
        "universal",
    );
    bad(&four_bar("prismatic"), K::UnsupportedJoint, "rocker-tip", "`prismatic` joint closes a loop");
    // The rocker reached through the ball joint first: a ball joint in the tree.
    let ball_first = four_bar("ball").replace(
        "<parent>ground</parent><child>rocker</child>",
        "<parent>coupler</parent><child>rocker</child>",
    );
    let ball_first = ball_first.replace(
        "<joint name=\"rocker-tip\"",
        "<joint name=\"early\" type=\"ball\"><parent>crank</parent><child>rocker</child></joint>\n    <joint name=\"rocker-tip\"",
    );
    bad(&ball_first, K::UnsupportedJoint, "name=\"early\"", "ball");
    bad(&edit("<child>crank</child>", "<child>crank2</child>"), K::MissingLink, "crank_joint", "crank2");
}

#[test]
fn sdf_joints_from_the_world_hang_from_a_world_link() {
    let text = four_bar("ball").replace(
        "<joint name=\"crank_joint\"",
        "<joint name=\"anchor\" type=\"fixed\"><parent>world</parent><child>ground</child></joint>\n    <joint name=\"crank_joint\"",
    );
    let m = parse_sdf_model(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(m.links[0].name, "world");
    assert_eq!(m.link("ground").unwrap().body, 0);
    assert_eq!(m.system.q().len(), 3);
    let floating = UrdfOptions { floating_base: true, ..UrdfOptions::default() };
    assert!(parse_sdf_model(&text, &floating).is_err());
}

// ---------------------------------------------------------------------------------------------
// Cassie

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(f64::MIN_POSITIVE)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("a list").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows.first().map_or(0, Vec::len), |i, j| rows[i][j])
}

/// The identifier a loop gets from an SDF joint name.
fn sanitized(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

#[test]
fn cassie_sdf_closes_at_zero_and_agrees_with_pinocchio() {
    let Some(path) = robot_file("cassie_description/robots/cassie_v2.sdf") else { return };
    let t0 = Instant::now();
    let model: UrdfModel = load_sdf_model(&path, &UrdfOptions::default()).expect("load Cassie");
    let load_s = t0.elapsed().as_secs_f64();
    let sys = &model.system;
    assert_eq!(sys.q().len(), 22);
    let loops: Vec<_> = sys.loops().collect();
    assert_eq!(loops.len(), 4);
    assert!(loops.iter().all(|l| l.kind == LoopKind::Point));
    let t1 = Instant::now();
    let eq = create_model_sim(sys).expect("derive");
    let derive_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let me = multiplier_form(sys, &eq).expect("constraint rows");
    let rows_s = t2.elapsed().as_secs_f64();
    println!(
        "Cassie: {} coordinates, {} loops, constraint rows kept {} ({}), dropped {} ({}); load {load_s:.3} s, \
         create_model_sim {derive_s:.3} s, multiplier_form {rows_s:.3} s",
        eq.q.len(),
        loops.len(),
        me.names.len(),
        me.names.join(" "),
        me.dropped.len(),
        me.dropped.join(" "),
    );
    // The plantar loops are planar four-bars closed by ball joints: one row each depends.
    assert_eq!(me.names.len() + me.dropped.len(), 12);

    // Closed at q = 0.
    let n = eq.q.len();
    let phi: Vec<Expr> = me.phi.iter().map(|p| p.expect("a loop residual")).collect();
    let at_zero = eval(&phi, &eq.q, &vec![0.0; n]);
    let worst_phi = at_zero.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!("Cassie: max |φ(0)| = {worst_phi:.1e}");
    assert!(worst_phi < 1e-12, "φ(0) = {at_zero:?}");

    // One tape: M (row-major), C p, F, A (row-major); inputs q, p.
    let rows = me.names.len();
    let mut outputs: Vec<Expr> = eq.m.as_slice().to_vec();
    outputs.extend(&eq.cp);
    outputs.extend(&eq.f);
    outputs.extend(me.a.as_slice());
    let inputs: Vec<Expr> = eq.q.iter().chain(&eq.p).copied().collect();
    let t3 = Instant::now();
    let mut tape = TapeEvaluator::new(Tape::compile(&outputs, &inputs).expect("compile"));
    println!("Cassie: tape compiled in {:.3} s", t3.elapsed().as_secs_f64());
    assert!(eq.q_forces.iter().all(|f| f.as_symbol().is_some()), "Q is the actuator inputs alone");

    // Random states, mapped to Pinocchio by joint name.
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut states: Vec<(Vec<f64>, Vec<f64>)> =
        vec![(vec![0.0; n], (0..n).map(|_| rng.random_range(-1.0..1.0)).collect())];
    for _ in 0..4 {
        let q = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let p = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        states.push((q, p));
    }
    let index = |syms: &[Expr], s: Expr| syms.iter().position(|x| *x == s).expect("a coordinate");
    let request: Vec<Value> = states
        .iter()
        .map(|(q, p)| {
            let joints: serde_json::Map<String, Value> = model
                .joints
                .iter()
                .map(|j| (j.name.clone(), json!([q[index(&eq.q, j.q[0])], p[index(&eq.p, j.p[0])]])))
                .collect();
            json!({ "joints": joints })
        })
        .collect();
    let answer = peer(&json!({"action": "dynamics", "sdf": path, "states": request}));
    // For each of our quasi-velocities, Pinocchio's velocity index.
    let mut perm = vec![usize::MAX; n];
    for row in answer["joints"].as_array().expect("joints") {
        let (name, iv) = (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize);
        let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
        perm[index(&eq.p, j.p[0])] = iv;
    }
    assert!(perm.iter().all(|&k| k < n), "every coordinate matched by name: {perm:?}");
    // For each of our kept rows, Pinocchio's constraint row.
    let pin_loops: Vec<String> =
        answer["loops"].as_array().expect("loops").iter().map(|l| sanitized(l.as_str().unwrap())).collect();
    let row_of: Vec<usize> = me
        .names
        .iter()
        .map(|name| {
            let (stem, axis) = name.rsplit_once('_').expect("<loop>_<axis>");
            let k = pin_loops
                .iter()
                .position(|l| l == stem)
                .unwrap_or_else(|| panic!("no Pinocchio loop {stem}"));
            3 * k + ["x", "y", "z"].iter().position(|a| *a == axis).expect("a point row")
        })
        .collect();

    let (mut worst_m, mut worst_bias, mut worst_a) = (0.0f64, 0.0f64, 0.0f64);
    for (k, ((q, p), r)) in states.iter().zip(answer["results"].as_array().unwrap()).enumerate() {
        let x: Vec<f64> = q.iter().chain(p).copied().collect();
        let mut out = vec![0.0; outputs.len()];
        tape.eval(&x, &mut out).expect("evaluate");
        let (pin_m, pin_bias, pin_j) = (matrix(&r["M"]), numbers(&r["bias"]), matrix(&r["J"]));
        let ours_m = &out[..n * n];
        let ref_m: Vec<f64> = (0..n * n).map(|e| pin_m[(perm[e / n], perm[e % n])]).collect();
        let bias: Vec<f64> = (0..n).map(|i| out[n * n + i] + out[n * n + n + i]).collect();
        let ref_bias: Vec<f64> = perm.iter().map(|&i| pin_bias[i]).collect();
        let ours_a = &out[n * n + 2 * n..];
        // A = −J on the kept rows (frame a is placement1 on joint1, the parent side).
        let ref_a: Vec<f64> = (0..rows * n).map(|e| -pin_j[(row_of[e / n], perm[e % n])]).collect();
        let errs = [rel(ours_m, &ref_m), rel(&bias, &ref_bias), rel(ours_a, &ref_a)];
        if k == 0 {
            // On the closure each plantar loop (a planar four-bar closed by a ball joint) has a
            // dependent row; the random point at which rows are tested lies off the closure.
            let mut sv = DMatrix::from_row_slice(rows, n, ours_a).singular_values().as_slice().to_vec();
            sv.sort_by(|x, y| y.total_cmp(x));
            let tiny = sv.iter().filter(|s| **s < 1e-9 * sv[0]).count();
            println!(
                "Cassie: singular values of A at q = 0: largest {:.3e}, smallest {:.1e}, {:.1e}, {:.1e}",
                sv[0],
                sv[rows - 3],
                sv[rows - 2],
                sv[rows - 1]
            );
            assert_eq!(
                tiny + me.dropped.len(),
                2,
                "dependent rows at q = 0: {sv:?}, dropped {:?}",
                me.dropped
            );
        }
        worst_m = worst_m.max(errs[0]);
        worst_bias = worst_bias.max(errs[1]);
        worst_a = worst_a.max(errs[2]);
        for (what, e) in ["M", "C p + F", "A"].iter().zip(errs) {
            assert!(e < 1e-9, "Cassie, state {k}: {what} differs from Pinocchio by {e:e}");
        }
    }
    println!(
        "Cassie: max relative errors against Pinocchio over {} states: M {worst_m:.1e}, C p + F {worst_bias:.1e}, \
         A {worst_a:.1e}",
        states.len()
    );
}

/// `max |x|`.
fn inf(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Cassie's constrained forward dynamics against Pinocchio's `constraintDynamics` at 5 random
/// consistent states: the motor joints (`*-op`) at random angles within 0.3 rad of the file's
/// pose (the feet's limits do not contain it) with random rates, but for the right foot's,
/// which stays at the file's pose (see below); the other 12 coordinates and rates assembled by
/// `equations_ode` (the held values do not move), random joint torques.
///
/// At the closed configurations each plantar loop (a planar four-bar closed by a ball joint)
/// has a row that depends on the others: `equations_ode` drops the two, and our p' and λ
/// solve the KKT system of the 10 kept rows (`at_point_constrained` with the multiplier form
/// without them); the ODE's own right-hand side (the mass block solved at run time, its
/// Baumgarte terms vanishing on the constraints) gives the same p'. Pinocchio keeps all 12
/// rows. The left plantar loop of the file is planar to rounding (its out-of-plane row is
/// 7e-15 long), and harmless to the proximal iterations; the right one is not quite: its
/// crank-rod and foot joints' axes are 7.4e-8 rad off the tarsus-crank joint's. Its
/// out-of-plane row is 2e-10 long and not in the span of the others, and its drift up to 1e-10.
/// The iterations enforce it in part: with ProximalSettings(1e-14, 1e-12, 20) q̈ moves by
/// about 1e-7 relative (1e-6 with 200 iterations, 1e-9 with mu = 1e-10, 1e-11 with
/// mu = 1e-8). Away from the file's pose of the right foot the row's residual grows (8e-10 at
/// 0.3 rad), beyond what the assembly (which closes every row before the dependent ones are
/// dropped) accepts, and the proximal solution moves by 5 to 20 %: the right foot stays at its
/// pose, its rate random.
///
/// Compared, within 1e-9 relative (2-norm): q̈ with a KKT solve of Pinocchio's crba, nle, rows
/// J and drifts γ (J q̈ + γ = 0) on the 10 rows we keep, and with `constraintDynamics` at
/// mu = 1e-8; with mu = 1e-12 within 1e-6 (printed). The constraint forces as generalized
/// forces, `Aᵀλ = M p' + C p + F − Q` (ours) against `Jᵀλ`, with the same tolerances (λ itself
/// is not determined on the dependent rows).
#[test]
fn cassie_constrained_dynamics_agree_with_pinocchio() {
    use poincare_model::{InterpretedModel, NamedValue, OdeSystem, ValueSource};
    use poincare_multibody::{MultiplierEquations, OdeSpec, equations_ode};

    let Some(path) = robot_file("cassie_description/robots/cassie_v2.sdf") else { return };
    let start = Instant::now();
    let model: UrdfModel = load_sdf_model(&path, &UrdfOptions::default()).expect("load Cassie");
    let sys = &model.system;
    let eq = create_model_sim(sys).expect("derive");
    let me = multiplier_form(sys, &eq).expect("constraint rows");
    assert!(me.dropped.is_empty(), "generically independent rows: {:?}", me.dropped);
    let n = eq.p.len();
    let motors: Vec<_> = model.joints.iter().filter(|j| j.name.ends_with("-op")).collect();
    assert_eq!(motors.len(), 10, "five motors a leg");
    let index = |syms: &[Expr], s: Expr| syms.iter().position(|x| *x == s).expect("a coordinate");

    let mut rng = rand::rngs::StdRng::seed_from_u64(20_250_301);
    // Per state: our values at the state, Aᵀλ, the ODE's p' and the dropped rows.
    let mut ours = Vec::new();
    let mut requests = Vec::new();
    for s in 0..5 {
        let mut values = Vec::new();
        for j in &motors {
            let angle = rng.random_range(-0.3..0.3);
            let angle = if j.name == "right-foot-op" { 0.0 } else { angle };
            values.push(NamedValue::new(j.q[0].to_string(), angle, ValueSource::Initial));
            values.push(NamedValue::new(
                j.p[0].to_string(),
                rng.random_range(-1.0..1.0),
                ValueSource::Initial,
            ));
        }
        let spec = OdeSpec { name: "cassie".into(), declared: vec![], inputs: vec![], values };
        let ode = equations_ode(sys, &eq, &spec).unwrap_or_else(|e| panic!("Cassie state {s}: {e}"));
        assert!(ode.moved.is_empty(), "Cassie state {s}: the given values moved: {:?}", ode.moved);
        let mut dropped = ode.dropped.clone();
        dropped.sort();
        assert_eq!(
            dropped,
            ["left_plantar_foot_joint_z", "right_plantar_foot_joint_z"],
            "Cassie state {s}: the out-of-plane row of each plantar loop"
        );
        // The kept rows, as `equations_ode` keeps them.
        let keep: Vec<usize> = (0..me.names.len()).filter(|&i| !ode.dropped.contains(&me.names[i])).collect();
        let cols: Vec<usize> = (0..n).collect();
        let kept = MultiplierEquations {
            a: me.a.select(&keep, &cols).expect("the kept rows"),
            a_dot_p: keep.iter().map(|&i| me.a_dot_p[i]).collect(),
            names: keep.iter().map(|&i| me.names[i].clone()).collect(),
            lambda: keep.iter().map(|&i| me.lambda[i]).collect(),
            phi: keep.iter().map(|&i| me.phi[i]).collect(),
            dropped: ode.dropped.clone(),
        };
        // Random torques on every joint.
        let torques: Vec<(Expr, f64)> =
            model.inputs.iter().map(|u| (*u, rng.random_range(-5.0..5.0))).collect();
        let mut point: Vec<(Expr, f64)> = ode.states.iter().copied().zip(ode.x0.iter().copied()).collect();
        point.extend(&torques);
        let at = eq.at_point_constrained(&kept, &point).unwrap_or_else(|e| panic!("Cassie state {s}: {e}"));
        let at_lambda: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| at.M[i][j] * at.pdot[j]).sum::<f64>() + at.Cp[i] + at.F[i] - at.Q[i])
            .collect();
        // The ODE's right-hand side with the same torques (parameters of the ODE).
        let theta: Vec<f64> = ode
            .parameters
            .iter()
            .map(|(sym, v)| torques.iter().find(|(u, _)| u == sym).map_or(*v, |t| t.1))
            .collect();
        let mut bound = InterpretedModel::new(&ode.model, false)
            .expect("compile the ODE")
            .bind(&[], &theta)
            .expect("bind the parameters");
        let mut dx = vec![0.0; ode.states.len()];
        bound.rhs(0.0, &ode.x0, &mut dx).expect("the ODE's right-hand side");
        let value = |sym: Expr| point.iter().find(|(x, _)| *x == sym).map(|v| v.1).expect("a value");
        let joints: serde_json::Map<String, Value> = model
            .joints
            .iter()
            .map(|j| {
                let u = value(j.input.expect("an actuated joint"));
                (j.name.clone(), json!([value(j.q[0]), value(j.p[0]), u]))
            })
            .collect();
        let dropped_rows: Vec<Value> = ode
            .dropped
            .iter()
            .map(|r| {
                let (stem, axis) = r.rsplit_once('_').expect("<loop>_<axis>");
                let axis = ["x", "y", "z"].iter().position(|a| *a == axis).expect("a point row");
                json!([stem, axis])
            })
            .collect();
        requests.push(json!({ "joints": joints, "dropped": dropped_rows }));
        ours.push((at, at_lambda, dx[n..].to_vec(), ode.dropped.clone()));
    }
    let ours_s = start.elapsed().as_secs_f64();
    let answer = peer(&json!({"action": "constrained", "sdf": path, "states": requests}));
    let mut perm = vec![usize::MAX; n];
    for row in answer["joints"].as_array().expect("joints") {
        let (name, iv) = (row[0].as_str().unwrap(), row[1].as_u64().unwrap() as usize);
        let j = model.joint(name).unwrap_or_else(|| panic!("Pinocchio's joint {name} is not ours"));
        perm[index(&eq.p, j.p[0])] = iv;
    }
    assert!(perm.iter().all(|&k| k < n), "every coordinate matched by name: {perm:?}");

    // Pinocchio's solutions and the tolerance each is held to.
    let solutions = [("kkt", 1e-9), ("prox(1e-8)", 1e-9), ("prox(1e-12)", 1e-6)];
    let mut worst = [[0.0f64; 2]; 3];
    let (mut worst_ode, mut worst_residual, mut worst_position, mut worst_velocity) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut iterations = 0;
    for (s, ((at, at_lambda, ode_pdot, dropped), r)) in
        ours.iter().zip(answer["results"].as_array().unwrap()).enumerate()
    {
        let e_ode = rel(ode_pdot, &at.pdot);
        let (position, velocity) = (inf(numbers(&r["position_error"])), inf(numbers(&r["velocity_error"])));
        let mut line = format!(
            "Cassie state {s}: dropped {}; the ODE's p' against ours {e_ode:.1e}; Pinocchio |φ| {position:.1e}, \
             |J v| {velocity:.1e}",
            dropped.join(" ")
        );
        assert!(position < 1e-12 && velocity < 1e-10, "Cassie state {s}: off Pinocchio's loops: {line}");
        assert!(
            e_ode < 1e-9,
            "Cassie state {s}: the ODE's p' differs from at_point_constrained's by {e_ode:e}"
        );
        worst_ode = worst_ode.max(e_ode);
        worst_position = worst_position.max(position);
        worst_velocity = worst_velocity.max(velocity);
        for (k, (name, tol)) in solutions.iter().enumerate() {
            let sol = &r["solutions"][name];
            let ddq = numbers(&sol["ddq"]);
            let pin_qdd: Vec<f64> = perm.iter().map(|&i| ddq[i]).collect();
            let jtl = numbers(&sol["Jt_lambda"]);
            let pin_force: Vec<f64> = perm.iter().map(|&i| jtl[i]).collect();
            let (e_qdd, e_force) = (rel(&at.pdot, &pin_qdd), rel(at_lambda, &pin_force));
            let residual = sol["dynamics_residual"].as_f64().unwrap();
            if k == 0 {
                line += &format!(
                    "; |q̈| {:.3e}, |Aᵀλ| {:.3e}",
                    inf(pin_qdd.iter().copied()),
                    inf(pin_force.iter().copied())
                );
            }
            line += &format!("; {name}: q̈ {e_qdd:.2e}, Aᵀλ {e_force:.2e} (residual {residual:.0e})");
            if name.starts_with("prox") {
                iterations = iterations.max(sol["iterations"].as_u64().unwrap());
            }
            assert!(
                e_qdd < *tol,
                "Cassie state {s}: q̈ differs from Pinocchio's {name} by {e_qdd:e}\nours {:?}\npin  {pin_qdd:?}",
                at.pdot
            );
            assert!(
                e_force < *tol,
                "Cassie state {s}: Aᵀλ differs from Pinocchio's {name} Jᵀλ by {e_force:e}\nours {at_lambda:?}\n\
                 pin  {pin_force:?}"
            );
            worst[k] = [worst[k][0].max(e_qdd), worst[k][1].max(e_force)];
            worst_residual = worst_residual.max(residual);
        }
        println!("{line}");
    }
    let summary: Vec<String> = solutions
        .iter()
        .zip(&worst)
        .map(|((name, _), [q, f])| format!("{name} q̈ {q:.2e}, Aᵀλ {f:.2e}"))
        .collect();
    println!(
        "Cassie constrained: worst relative errors over {} states: {}; the ODE's p' against ours {worst_ode:.1e}; \
         Pinocchio |φ| ≤ {worst_position:.1e}, |J v| ≤ {worst_velocity:.1e}, |M q̈ + nle − τ − Jᵀλ| ≤ \
         {worst_residual:.1e}, ≤ {iterations} proximal iterations; ours {ours_s:.2} s, total {:.2} s",
        ours.len(),
        summary.join("; "),
        start.elapsed().as_secs_f64()
    );
}
