//! The one-line messages of the bad-input cases of the other test files, all in one snapshot
//! (`tests/snapshots/error_messages__bad_input_messages.snap`): a change in the wording of an
//! error, or in the culprit it names, shows up as a reviewed diff. Every case runs in a scratch
//! folder with relative file names, so the messages hold on every machine.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A model file of the dynamics kind: a pendulum with the length `l` left without a value.
const DYNAMICS_PENDULUM: &str = include_str!("../models/pendulum.toml");

/// A model file of the ODE kind.
const ODE_PENDULUM: &str = r#"
name = "pendulum"

[[state]]
name = "theta"
initial = 0.001
rhs = "omega"

[[state]]
name = "omega"
initial = 0.0
rhs = "-(g/L)*sin(theta) + u"

[parameters]
g = 9.81
L = 2.0

[inputs]
u = 0.0
"#;

/// Two outputs with relative degrees (2, 1) and unknown parameters `a`, `b`.
const TWO_OUTPUTS: &str = r#"
states = ["x1", "x2", "x3"]
inputs = ["u1", "u2"]
outputs = ["p", "q"]
parameters = ["a", "b"]
full_f = ["x2", "a*x1^2 + b*sin(x3) + (2 + cos(x1))*u1 + x3*u2", "a*x2 + (3 + b*x1^2)*u2"]
h = ["x1", "x3"]
"#;

/// A loop on a flexible body, which loops do not support.
const LOOP_ON_A_FLEXIBLE_BODY: &str = r#"
[[joints]]
number = 1
kind = "revolute"
q = ["a"]
p = ["w"]
[[bodies]]
number = 1
type = "flexible"
mass = "m"
x = ["e"]
v = ["ed"]
Ccom = [[0, 0], [0, 0], [0, 0]]
M = [["m", 0, 0, 0, 0, 0, 0], [0, "m", 0, 0, 0, 0, 0], [0, 0, "m", 0, 0, 0, 0], [0, 0, 0, "m", 0, 0, 0],
     [0, 0, 0, 0, "m", 0, 0], [0, 0, 0, 0, 0, "m", 0], [0, 0, 0, 0, 0, 0, "m"]]
B = [[0]]
K = [["k"]]
[tree]
chains = [[[1, 1]]]
[[loops]]
name = "tip"
kind = "point"
a = { body = 0, location = [1, 0, 0] }
b = { body = 1, location = [1, 0, 0] }
"#;

/// An MJCF two-link arm (it imports) that the MJCF cases break one way each.
const MJCF_ARM: &str = r#"<mujoco model="arm">
  <compiler angle="radian"/>
  <default>
    <joint damping="0.1"/>
    <default class="light"><geom density="500"/></default>
  </default>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="upper" pos="0 0 1">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.05"/>
      <body name="lower" pos="0 0 -0.5">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <geom class="light" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="10"/>
  </actuator>
</mujoco>
"#;

/// The MJCF files of the cases: the arm broken one way each, and files that are not XML or
/// whose `<include>`s fail.
fn mjcf_files() -> Vec<(&'static str, String)> {
    let edit = |old: &str, new: &str| {
        assert!(MJCF_ARM.contains(old), "{old}");
        MJCF_ARM.replace(old, new)
    };
    let actuator = "  <actuator>\n";
    let end_actuator = "  </actuator>\n";
    let coupling = "  <tendon>\n    <fixed name=\"coupling\"{}>\n      <joint joint=\"shoulder\" coef=\"1\"/>\n      \
                    <joint joint=\"elbow\" coef=\"-1\"/>\n    </fixed>\n  </tendon>\n";
    let tendon = |attrs: &str| coupling.replace("{}", attrs);
    vec![
        ("mjcf/arm.xml", MJCF_ARM.into()),
        ("mjcf/malformed.xml", edit("      </body>\n    </body>\n", "      </body>\n")),
        (
            "mjcf/dtd.xml",
            format!(
                "<?xml version=\"1.0\"?>\n<!DOCTYPE mujoco [\n  <!ENTITY radius \"0.05\">\n]>\n{}",
                edit("size=\"0.05\"", "size=\"&radius;\"")
            ),
        ),
        ("mjcf/entity.xml", edit("size=\"0.05\"", "size=\"&radius;\"")),
        ("mjcf/loop_a.xml", "<mujoco model=\"a\">\n  <include file=\"loop_b.xml\"/>\n</mujoco>\n".into()),
        (
            "mjcf/loop_b.xml",
            "<mujoco model=\"b\">\n  <option gravity=\"0 0 -9.81\"/>\n  <include file=\"loop_a.xml\"/>\n</mujoco>\n"
                .into(),
        ),
        ("mjcf/include_missing.xml", edit("  <worldbody>\n", "  <include file=\"parts/base.xml\"/>\n  <worldbody>\n")),
        ("mjcf/joint_type.xml", edit("name=\"elbow\" type=\"hinge\"", "name=\"elbow\" type=\"universal\"")),
        (
            "mjcf/equality_joint.xml",
            edit(
                end_actuator,
                "  </actuator>\n  <equality>\n    <joint joint1=\"shoulder\" joint2=\"elbow\" polycoef=\"0 1 0 0 0\"/>\n  \
                 </equality>\n",
            ),
        ),
        ("mjcf/tendon_stiffness.xml", edit(actuator, &format!("{}{actuator}", tendon(" stiffness=\"50\"")))),
        (
            "mjcf/tendon_actuator.xml",
            edit(actuator, &format!("{}{actuator}    <motor name=\"coupling_motor\" tendon=\"coupling\"/>\n", tendon(""))),
        ),
        ("mjcf/unknown_class.xml", edit("class=\"light\" type", "class=\"heavy\" type")),
        ("mjcf/actuator_missing_joint.xml", edit("joint=\"shoulder\" gear", "joint=\"wrist\" gear")),
        ("mjcf/free_nested.xml", edit("<joint name=\"elbow\" type=\"hinge\" axis=\"0 1 0\"/>", "<freejoint name=\"loose\"/>")),
        ("mjcf/global.xml", edit("<compiler angle=\"radian\"/>", "<compiler angle=\"radian\" coordinate=\"global\"/>")),
        ("mjcf/density.xml", edit("<option gravity=\"0 0 -9.81\"/>", "<option gravity=\"0 0 -9.81\" density=\"1.2\"/>")),
        (
            "mjcf/mesh.xml",
            edit(
                "<geom class=\"light\" type=\"capsule\" fromto=\"0 0 0 0 0 -0.4\" size=\"0.04\"/>",
                "<geom type=\"mesh\" mesh=\"forearm\"/>",
            )
            .replace("  <worldbody>\n", "  <asset>\n    <mesh name=\"forearm\" file=\"forearm.stl\"/>\n  </asset>\n  <worldbody>\n"),
        ),
        (
            "mjcf/connect_unknown.xml",
            edit(
                end_actuator,
                "  </actuator>\n  <equality>\n    <connect body1=\"lower\" body2=\"hand\" anchor=\"0 0 -0.4\"/>\n  </equality>\n",
            ),
        ),
    ]
}

/// The files of the cases: copies of the repository's examples and small bad files.
fn files() -> Vec<(&'static str, String)> {
    let repo = |relative: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(relative);
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    let systems = "crates/nlcontrol/examples/systems";
    let four_bar = repo("crates/multibody/models/loops/four_bar.toml");
    let slider_crank = repo("crates/multibody/models/loops/slider_crank.toml");
    let edit = |text: &str, old: &str, new: &str| {
        assert!(text.contains(old), "{old}");
        text.replace(old, new)
    };
    vec![
        ("four_bar.toml", four_bar.clone()),
        ("loop_missing_body.toml", edit(&four_bar, "b = { body = 2, location", "b = { body = 9, location")),
        ("loop_no_closure.toml", edit(&four_bar, "\nd = 1.0\n", "\nd = 3.0\n")),
        ("loop_redundant.toml", edit(&four_bar, "kind = \"planar\"", "kind = \"point\"")),
        ("loop_unknown_kind.toml", edit(&four_bar, "kind = \"planar\"", "kind = \"ball\"")),
        (
            "loop_not_rotation.toml",
            edit(
                &four_bar,
                "a = { body = 3, location = [\"c\", 0, 0] }",
                "a = { body = 3, location = [\"c\", 0, 0], orientation = [[2, 0, 0], [0, 1, 0], [0, 0, 1]] }",
            ),
        ),
        (
            "loop_dead_start.toml",
            edit(
                &edit(&slider_crank, "\nl = 1.0\n", "\nl = 0.3\n"),
                "theta = 0.3\n",
                "theta = 1.5707963267948966\n",
            ),
        ),
        ("loop_flexible.toml", LOOP_ON_A_FLEXIBLE_BODY.into()),
        ("four_bar.urdf", repo("crates/multibody/models/loops/urdf/four_bar.urdf")),
        (
            "bad.loops.toml",
            edit(
                &repo("crates/multibody/models/loops/urdf/four_bar.loops.toml"),
                "link = \"rocker\"",
                "link = \"nope\"",
            ),
        ),
        ("singular.toml", repo(&format!("{systems}/singular.toml"))),
        ("vanderpol.toml", repo(&format!("{systems}/vanderpol.toml"))),
        ("vehicle.toml", repo(&format!("{systems}/vehicle.toml"))),
        ("vanishing_decoupling.toml", repo(&format!("{systems}/vanishing_decoupling.toml"))),
        ("double_pendulum.toml", repo("docs/examples/double_pendulum.toml")),
        ("unknown.toml", "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"-k*x + u\"]\nh = [\"x\"]\n".into()),
        ("affine.toml", "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"x*u^2\"]\nh = [\"x\"]\n".into()),
        (
            "scalar.toml",
            "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
             full_f = [\"x2\", \"th*x1^2 + u\"]\nh = [\"x1\"]\n"
                .into(),
        ),
        (
            "nonpoly.toml",
            "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
             full_f = [\"x2\", \"sin(th*x1) + u\"]\nh = [\"x1\"]\n"
                .into(),
        ),
        (
            "design_typo.toml",
            format!("{TWO_OUTPUTS}\n[design]\nmethod = \"adaptive_tracking\"\npolse = [-1, -2, -3]\n"),
        ),
        ("design_none.toml", TWO_OUTPUTS.into()),
        (
            "design_twice.toml",
            format!("{TWO_OUTPUTS}\n[point]\nx1 = \"1\"\n[design]\n[design.point]\nx2 = \"0\"\n"),
        ),
        ("design_stranger.toml", format!("{TWO_OUTPUTS}\n[design]\neta = [\"z\"]\n")),
        ("design_bad_pole.toml", format!("{TWO_OUTPUTS}\n[design]\npoles = \"-1,fast\"\n")),
        ("hinge.toml", "[[joints]]\nnumber = 1\nkind = \"hinge\"\nq = [\"a\"]\np = [\"w\"]\n".into()),
        ("pendulum.toml", DYNAMICS_PENDULUM.into()),
        (
            "driven.toml",
            DYNAMICS_PENDULUM.replace("[tree]", "[[forces]]\njoint = 1\nvalues = [\"T\"]\n\n[tree]"),
        ),
        ("bad_kind.toml", DYNAMICS_PENDULUM.replace("kind = \"revolute\"", "kind = \"hinge\"")),
        ("typo.toml", DYNAMICS_PENDULUM.replace("points = 60", "pionts = 60")),
        ("ode.toml", ODE_PENDULUM.into()),
        ("ode_bad.toml", ODE_PENDULUM.replace("-(g/L)", "-(g/Lx)")),
    ]
}

/// The bad-input command lines, each expected to end with exit code 2.
const CASES: &[&[&str]] = &[
    // control: system files and designs
    &["control", "design", "singular.toml", "--method", "io_linearize"],
    &["control", "design", "vanderpol.toml", "--method", "nope"],
    &["control", "analyze", "unknown.toml"],
    &["control", "analyze", "affine.toml"],
    &["control", "analyze", "missing/system.toml"],
    &[
        "control",
        "design",
        "vanderpol.toml",
        "--method",
        "adaptive_tracking",
        "--poles",
        "-1,-2",
        "--gain",
        "1",
    ],
    &[
        "control",
        "design",
        "nonpoly.toml",
        "--method",
        "adaptive_tracking",
        "--poles",
        "-1,-2",
        "--gain",
        "1",
    ],
    &["control", "design", "scalar.toml", "--method", "adaptive_tracking", "--gain", "1"],
    &["control", "design", "scalar.toml", "--method", "adaptive_tracking", "--poles", "-1,-2"],
    &[
        "control",
        "design",
        "scalar.toml",
        "--method",
        "adaptive_tracking",
        "--poles",
        "-1,0.5",
        "--gain",
        "1",
    ],
    &["control", "design", "scalar.toml", "--method", "adaptive_tracking", "--poles", "-1", "--gain", "1"],
    &[
        "control",
        "design",
        "scalar.toml",
        "--method",
        "adaptive_tracking",
        "--poles",
        "-1,fast",
        "--gain",
        "1",
    ],
    &["control", "design", "design_typo.toml"],
    &["control", "design", "design_none.toml", "--gain", "1"],
    &["control", "design", "design_twice.toml", "--method", "normal_coordinates"],
    &["control", "design", "design_stranger.toml", "--method", "normal_coordinates"],
    &["control", "design", "design_bad_pole.toml", "--method", "adaptive_tracking"],
    &["control", "design", "vanishing_decoupling.toml", "--method", "zero_dynamics"],
    &["control", "design", "vanishing_decoupling.toml", "--method", "local_zero_dynamics"],
    &["control", "design", "vehicle.toml", "--method", "local_zero_dynamics", "--order", "1000"],
    // dynamics: model files and evaluation points
    &["dynamics", "hinge.toml"],
    &["dynamics", "missing/model.toml"],
    &["dynamics", "double_pendulum.toml", "--at", "theta1=0.1,w1=0"],
    &["dynamics", "double_pendulum.toml", "--at", "theta1=0.7,theta2=-1.1,w1=0.4,w2=-1.3,omega=1"],
    &["dynamics", "double_pendulum.toml", "--at", "theta1=0.1,theta2=abc,w1=0,w2=0"],
    &["dynamics", "double_pendulum.toml", "--at", "theta1=0.7,theta2=-1.1,w1=0.4,w2=-1.3", "--set", "mu=2"],
    &[
        "dynamics",
        "double_pendulum.toml",
        "--at",
        "theta1=0.7,theta2=-1.1,w1=0.4,w2=-1.3",
        "--set",
        "theta1=2",
    ],
    &["dynamics", "double_pendulum.toml", "--set", "m1=1"],
    // expr
    &["expr", "series", "1/x", "--at", "x=0.0", "--order", "2"],
    &["expr", "series", "abs(x)", "--at", "x=0", "--order", "2"],
    &["expr", "series", "tan(x)", "--at", "x=pi/2", "--order", "2"],
    &["expr", "series", "atan2(y, x)", "--at", "x=0,y=0", "--order", "2"],
    &["expr", "series", "sin(x)", "--at", "x=nan", "--order", "2"],
    &["expr", "series", "sin(x)", "--at", "x=0", "--order", "100000"],
    &["expr", "expand", "(x+y+z+w+1)^100"],
    &["expr", "expand", "(x+y+1)^20", "--max-terms", "10"],
    &["expr", "simplify", "sin(x"],
    &["expr", "series", "x", "--at", "x=0", "--order", "-3"],
    // options the design or the law does not read
    &["control", "design", "vanderpol.toml", "--method", "io_linearize", "--poles", "-1,-2"],
    &["control", "design", "vanderpol.toml", "--method", "singh", "--order", "3"],
    &[
        "simulate",
        "vanderpol.toml",
        "--set",
        "omega=1",
        "--set",
        "xi=-0.5",
        "--set",
        "mu=1",
        "--law",
        "io_linearize",
        "--poles",
        "-1,-2",
        "--gain",
        "1",
    ],
    &["expr", "frobnicate"],
    // codegen
    &["codegen", "c"],
    &["codegen", "c", "ode_bad.toml", "-o", "gen"],
    &["codegen", "java", "ode.toml", "-o", "gen"],
    &["codegen", "c", "missing/model.toml", "-o", "gen"],
    &["codegen", "c", "ode.toml", "-o", "ode.toml/gen"],
    &["codegen", "matlab", "ode.toml", "-o", "ode.toml/gen"],
    // simulate
    &["simulate", "pendulum.toml"],
    &["simulate", "pendulum.toml", "--set", "l=1", "--set", "z=2"],
    &["simulate", "pendulum.toml", "--set", "l=1", "--law", "io_linearize"],
    &["simulate", "bad_kind.toml"],
    &["simulate", "typo.toml", "--set", "l=1"],
    &["simulate", "driven.toml", "--set", "l=1", "--input", "T=-k*w"],
    &["simulate", "driven.toml", "--set", "l=1", "--input", "S=1"],
    &["simulate", "double_pendulum.toml", "--points", "100000000000000"],
    &["simulate", "double_pendulum.toml", "--rtol", "abc"],
    &["simulate", "missing/model.toml"],
    &["simulate", "ode.toml", "--tf", "1", "--out", "ode.toml/traj.csv"],
    // closed loops
    &["simulate", "loop_missing_body.toml"],
    &["simulate", "loop_no_closure.toml"],
    &["simulate", "loop_redundant.toml"],
    &["simulate", "loop_unknown_kind.toml"],
    &["simulate", "loop_not_rotation.toml"],
    &["simulate", "loop_dead_start.toml", "--tf", "1"],
    &["simulate", "loop_flexible.toml"],
    &["simulate", "four_bar.toml", "--loops", "bad.loops.toml"],
    &["simulate", "four_bar.urdf", "--loops", "bad.loops.toml", "--tf", "1"],
    &["dynamics", "four_bar.urdf", "--loops", "missing.loops.toml"],
    &[
        "dynamics",
        "four_bar.toml",
        "--at",
        "theta1=0.5,theta2=0.1,theta3=1.5,w1=0,w2=0,w3=0",
        "--set",
        "a=0.3",
        "--set",
        "b=1",
        "--set",
        "c=0.8",
        "--set",
        "d=1",
        "--set",
        "m1=1",
        "--set",
        "m2=2",
        "--set",
        "m3=1.5",
        "--set",
        "g=9.81",
    ],
    // MJCF: malformed files, includes, and what would change the dynamics
    &["simulate", "mjcf/malformed.xml"],
    &["simulate", "mjcf/dtd.xml"],
    &["simulate", "mjcf/entity.xml"],
    &["simulate", "mjcf/loop_a.xml"],
    &["simulate", "mjcf/include_missing.xml"],
    &["simulate", "mjcf/joint_type.xml"],
    &["simulate", "mjcf/equality_joint.xml"],
    &["dynamics", "mjcf/tendon_stiffness.xml"],
    &["simulate", "mjcf/tendon_actuator.xml"],
    &["simulate", "mjcf/unknown_class.xml"],
    &["simulate", "mjcf/actuator_missing_joint.xml"],
    &["simulate", "mjcf/free_nested.xml"],
    &["simulate", "mjcf/global.xml"],
    &["simulate", "mjcf/density.xml"],
    &["codegen", "c", "mjcf/mesh.xml", "-o", "gen"],
    &["simulate", "mjcf/connect_unknown.xml"],
    &["simulate", "mjcf/arm.xml", "--strict"],
];

/// A scratch folder of this test process with the case files in it.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("poincare-error-messages-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(dir.join("mjcf")).unwrap();
    for (name, text) in files().into_iter().chain(mjcf_files()) {
        std::fs::write(dir.join(name), text).unwrap();
    }
    dir
}

#[test]
fn bad_input_messages() {
    let dir = scratch();
    let mut report = String::new();
    for args in CASES {
        let out = Command::new(env!("CARGO_BIN_EXE_poincare"))
            .args(*args)
            .current_dir(&dir)
            .output()
            .expect("run poincare");
        let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        report.push_str(&format!("$ poincare {}\n{err}\n\n", args.join(" ")));
    }
    let _ = std::fs::remove_dir_all(&dir);
    insta::assert_snapshot!(report.trim_end());
}
