//! MJCF files from the command line, on Gymnasium's MuJoCo models (found through its Python
//! package): the hopper's generated C (cc) and FMU (FMPy's CVode) agree with `poincare
//! simulate` at every output time, `dynamics --at` evaluates the ant, `--strict` refuses the
//! hopper on one line listing what it reads past, and the swimmer's fluid is refused naming
//! its `<option>`.

use std::path::{Path, PathBuf};
use std::process::Command;

use poincare_cas::from_shared_json;
use serde::Deserialize;

use crate::common::{Scratch, compare, poincare, rows, run};

/// Largest deviation of generated code from `poincare simulate`, relative to the value where
/// it exceeds 1 (absolute below).
const TOL: f64 = 1e-7;

/// The folder of Gymnasium's MuJoCo models, or `None` (reported as missing) without it.
fn gymnasium() -> Option<PathBuf> {
    let probe = "import gymnasium, os; print(os.path.dirname(gymnasium.__file__))";
    let dir = Command::new("python3")
        .args(["-c", probe])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| Path::new(String::from_utf8_lossy(&o.stdout).trim()).join("envs/mujoco/assets"))
        .filter(|d| d.join("hopper.xml").is_file());
    if dir.is_none() {
        poincare_testkit::missing("Gymnasium", "pip install gymnasium mujoco");
    }
    dir
}

/// The hopper's run: end time, output intervals and tolerances.
const TF: f64 = 1.0;
const POINTS: usize = 20;
const RTOL: &str = "1e-11";
const ATOL: &str = "1e-13";

/// A start away from the file's configuration (qpos0, which all runs keep for the other
/// coordinates: the torso at rootz = 1.25) so that every joint moves.
const STATE: [(&str, f64); 5] = [
    ("q_thigh_joint", -0.5),
    ("q_leg_joint", -0.8),
    ("p_rooty", 0.5),
    ("p_thigh_joint", 0.3),
    ("p_foot_joint", 2.0),
];

/// Constant controls of the three motors (gear 200): parameters of the generated code.
const CONTROLS: [(&str, f64); 3] = [("u_actuator0", 0.05), ("u_actuator1", -0.03), ("u_actuator2", 0.02)];

/// `poincare simulate` of the hopper from [`STATE`] under [`CONTROLS`]: the header and rows.
fn simulate_hopper(hopper: &Path, dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let out = dir.join("simulate.csv");
    let (tf, points) = (TF.to_string(), POINTS.to_string());
    let mut args = vec![
        "simulate".to_string(),
        hopper.display().to_string(),
        "--tf".into(),
        tf,
        "--points".into(),
        points,
        "--rtol".into(),
        RTOL.into(),
        "--atol".into(),
        ATOL.into(),
        "--out".into(),
        out.display().to_string(),
    ];
    for (name, value) in STATE.iter().chain(&CONTROLS) {
        args.extend(["--set".to_string(), format!("{name}={value}")]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = poincare(&args);
    assert_eq!(code, 0, "simulate: {err}");
    let text = std::fs::read_to_string(out).unwrap();
    let header: Vec<String> = text.lines().next().unwrap().split(',').map(str::to_string).collect();
    assert_eq!(header[..3], ["t", "q_rootx", "q_rootz"]);
    assert_eq!(header.len(), 13, "{header:?}");
    let want = rows(&text, true);
    assert_eq!(want.len(), POINTS + 1);
    assert_eq!(want[0][2], 1.25, "the run does not start from qpos0");
    (header, want)
}

/// `poincare codegen TARGET hopper.xml -o dir/TARGET`.
fn codegen(target: &str, hopper: &Path, dir: &Path) -> PathBuf {
    let out = dir.join(target);
    let (code, stdout, err) =
        poincare(&["codegen", target, hopper.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "codegen {target}: {err}");
    assert!(stdout.starts_with("wrote "), "{stdout}");
    out
}

#[test]
fn the_hopper_in_c_agrees_with_simulate() {
    let Some(assets) = gymnasium() else { return };
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let hopper = assets.join("hopper.xml");
    let dir = Scratch::new("mjcf-c");
    let (header, want) = simulate_hopper(&hopper, &dir.0);
    let out = codegen("c", &hopper, &dir.0);
    run("cc", &["-O2", "-std=c99", "-Wall", "-Werror", "hopper.c", "-o", "hopper", "-lm"], &out);
    let mut args =
        vec![format!("tf={TF}"), format!("n={POINTS}"), format!("rtol={RTOL}"), format!("atol={ATOL}")];
    args.extend(STATE.iter().map(|(n, v)| format!("x.{n}={v}")));
    args.extend(CONTROLS.iter().map(|(n, v)| format!("p.{n}={v}")));
    args.push("out=c.csv".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run("./hopper", &args, &out);
    let text = std::fs::read_to_string(out.join("c.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), header.join(","));
    compare("C, Gymnasium hopper", &header, &rows(&text, true), &want, TOL);
}

#[test]
fn the_hopper_fmu_under_fmpy_agrees_with_simulate() {
    let Some(assets) = gymnasium() else { return };
    if !poincare_testkit::python_modules(&["fmpy"], "pip install fmpy") {
        return;
    }
    let hopper = assets.join("hopper.xml");
    let dir = Scratch::new("mjcf-fmu");
    let (header, want) = simulate_hopper(&hopper, &dir.0);
    let fmu = codegen("fmu", &hopper, &dir.0).join("hopper.fmu");
    let start: Vec<String> = STATE.iter().chain(&CONTROLS).map(|(n, v)| format!("{n:?}: {v:?}")).collect();
    let script = format!(
        r#"
import sys
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
problems = validate_fmu(r"{fmu}")
if problems:
    print("\n".join(problems), file=sys.stderr)
    sys.exit(1)
res = simulate_fmu(r"{fmu}", start_values={{{start}}}, stop_time={TF:?}, output_interval={dt:?},
                   relative_tolerance={RTOL}, output={names:?})
for row in res:
    print(",".join(repr(float(v)) for v in row))
"#,
        fmu = fmu.display(),
        start = start.join(", "),
        dt = TF / POINTS as f64,
        names = &header[1..],
    );
    let text = run("python3", &["-c", &script], &dir.0);
    compare("FMU (FMPy, CVode), Gymnasium hopper", &header, &rows(&text, false), &want, TOL);
}

/// `--at`'s numbers.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct AtPoint {
    M: Vec<Vec<f64>>,
    Cp: Vec<f64>,
    F: Vec<f64>,
    Q: Vec<f64>,
    pdot: Vec<f64>,
}

#[test]
fn dynamics_at_a_state_of_the_ant_is_finite() {
    let Some(assets) = gymnasium() else { return };
    let ant = assets.join("ant.xml");
    // The free joint's zyx angles and position, the legs' hinges; the body's angular and
    // linear velocity in its axes, the hinges' rates.
    let at = "q_root_yaw=0.1,q_root_pitch=-0.2,q_root_roll=0.3,q_root_x=0.5,q_root_y=-0.4,q_root_z=0.75,\
              q_hip_1=0.2,q_ankle_1=0.9,q_hip_2=-0.3,q_ankle_2=-0.8,q_hip_3=0.1,q_ankle_3=-0.7,\
              q_hip_4=-0.2,q_ankle_4=0.6,p_root_wz=0.3,p_root_wy=-0.5,p_root_wx=0.2,p_root_vx=1,\
              p_root_vy=0.1,p_root_vz=-0.4,p_hip_1=1,p_ankle_1=-2,p_hip_2=0.5,p_ankle_2=1.5,p_hip_3=-1,\
              p_ankle_3=0.3,p_hip_4=0.7,p_ankle_4=-0.6";
    let (code, out, err) =
        poincare(&["dynamics", ant.to_str().unwrap(), "--at", at, "--set", "u_actuator0=0.3"]);
    assert_eq!(code, 0, "{err}");
    let got: AtPoint = from_shared_json(&out).expect("JSON numbers");
    // 6 coordinates of the free joint, 8 hinges.
    let n = 14;
    let m = &got.M;
    assert_eq!(m.len(), n);
    for (i, row) in m.iter().enumerate() {
        assert_eq!(row.len(), n);
        assert!(row[i] > 0.0, "M[{i}][{i}] = {}", row[i]);
        for (k, v) in row.iter().enumerate() {
            assert!(v.is_finite() && (v - m[k][i]).abs() <= 1e-12 * v.abs().max(1.0), "M[{i}][{k}] = {v}");
        }
    }
    for (key, v) in [("Cp", &got.Cp), ("F", &got.F), ("Q", &got.Q), ("pdot", &got.pdot)] {
        assert_eq!(v.len(), n, "{key}");
        assert!(v.iter().all(|x| x.is_finite()), "{key}: {v:?}");
    }
    // The first motor drives hip_4 with gear 150 (the other inputs are zero), against the
    // default class's joint damping of 1 at p_hip_4 = 0.7: both are joint forces.
    let hip_4 = 12;
    let q = &got.Q;
    assert!((q[hip_4] - (150.0 * 0.3 - 0.7)).abs() < 1e-9, "Q of hip_4: {}", q[hip_4]);
}

#[test]
fn strict_refuses_the_hopper_on_one_line_listing_what_is_read_past() {
    let Some(assets) = gymnasium() else { return };
    let hopper = assets.join("hopper.xml");
    let (code, _, err) = poincare(&["simulate", hopper.to_str().unwrap(), "--strict"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("hopper.xml:6: <mujoco>: strict: these are read past: "), "{err}");
    for what in [
        "joint limits (3, first at hopper.xml:27)",
        "geom contacts (5",
        "control ranges",
        "cameras and lights",
    ] {
        assert!(err.contains(what), "`{err}` does not list `{what}`");
    }
    // Without --strict the same file simulates.
    let (code, _, err) = poincare(&["simulate", hopper.to_str().unwrap(), "--tf", "0.01", "--points", "1"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn the_swimmer_fluid_is_refused_naming_its_option() {
    let Some(assets) = gymnasium() else { return };
    let swimmer = assets.join("swimmer.xml");
    let text = std::fs::read_to_string(&swimmer).unwrap();
    let line = 1 + text.lines().position(|l| l.contains("<option")).expect("swimmer.xml has an <option>");
    assert!(text.lines().nth(line - 1).unwrap().contains("viscosity"), "swimmer's <option> changed");
    let (code, _, err) = poincare(&["simulate", swimmer.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(&format!("swimmer.xml:{line}: <option>: ")), "{err}");
    assert!(err.contains("fluid forces are not imported"), "{err}");
}
