//! `poincare codegen` on multibody model files: the double pendulum, the tracked vehicle and
//! the four-bar linkage (a closed loop: the KKT system solved in the generated code) to C (cc),
//! Fortran (gfortran), an FMU (FMPy), MATLAB (GNU Octave's ode45) and a MEX gateway (built by
//! Octave's `mkoctfile --mex`, called from ode45), each run with the file's own `[simulate]`
//! settings and compared with `poincare simulate` at every output time; a URDF robot to C; and
//! the mistakes that are refused.

use crate::common;

use std::path::{Path, PathBuf};

use common::{Scratch, poincare, repo, rows, run};

/// Largest deviation allowed, relative to the value where it exceeds 1 (absolute below).
const TOL: f64 = 1e-6;

/// [`common::compare`] at [`TOL`].
fn compare(what: &str, header: &[String], got: &[Vec<f64>], want: &[Vec<f64>]) -> f64 {
    common::compare(what, header, got, want, TOL)
}

/// A model to generate: its file name, its text and its state names.
struct Case {
    /// The model's `name` (and its file's stem).
    id: &'static str,
    text: String,
    /// End time and number of output intervals of its `[simulate]` table.
    tf: f64,
    points: usize,
    /// For a name MATLAB or C does not take: the generated MATLAB and C identifiers.
    renamed: Option<(&'static str, &'static str)>,
}

impl Case {
    /// The stem of the MATLAB files (the MEX gateway's is `<stem>_mex`).
    fn matlab_stem(&self) -> &str {
        self.renamed.map_or(self.id, |r| r.0)
    }

    /// The stem of the C files and the FMU's model identifier.
    fn c_stem(&self) -> &str {
        self.renamed.map_or(self.id, |r| r.1)
    }
}

/// The double pendulum with tight tolerances over 3 s.
fn pendulum() -> Case {
    let text = std::fs::read_to_string(repo("docs/examples/double_pendulum.toml")).unwrap();
    let old = "tf = 10.0\nrtol = 1e-8\natol = 1e-10\npoints = 500";
    assert!(text.contains(old));
    let text = text.replace(old, "tf = 3.0\nrtol = 1e-11\natol = 1e-13\npoints = 30");
    Case { id: "double_pendulum", text, tf: 3.0, points: 30, renamed: None }
}

/// The tracked vehicle as shipped: a 1 s bump crossing at rtol 1e-10.
fn vehicle() -> Case {
    let text = std::fs::read_to_string(repo("crates/multibody/models/tracked_vehicle.toml")).unwrap();
    assert!(text.contains("tf = 1.0\nrtol = 1e-10\natol = 1e-12\npoints = 100"));
    Case { id: "tracked_vehicle", text, tf: 1.0, points: 100, renamed: None }
}

/// The tracked vehicle for the interpreted MATLAB function (a 5000-line tape per call in
/// Octave): 0.1 s with the front wheels 0.1 m onto the bump at the start.
fn vehicle_short() -> Case {
    let Case { text, .. } = vehicle();
    let x0 = text.lines().find_map(|l| l.strip_prefix("X0 = ")).unwrap().parse::<f64>().unwrap();
    let text = text
        .replace(
            "tf = 1.0\nrtol = 1e-10\natol = 1e-12\npoints = 100",
            "tf = 0.1\nrtol = 1e-9\natol = 1e-11\npoints = 10",
        )
        .replace(&format!("X0 = {x0:?}"), &format!("X0 = {:?}", x0 + 0.6));
    Case { id: "tracked_vehicle", text, tf: 0.1, points: 10, renamed: None }
}

/// The four-bar linkage over 2 s: generated code holds its closure by Baumgarte's terms, the
/// simulation also by projection.
fn four_bar() -> Case {
    let text = std::fs::read_to_string(repo("crates/multibody/models/loops/four_bar.toml")).unwrap();
    let old = "tf = 10.0\nrtol = 1e-10\natol = 1e-12\npoints = 500";
    assert!(text.contains(old));
    let text = text.replace(old, "tf = 2.0\nrtol = 1e-11\natol = 1e-13\npoints = 20");
    Case { id: "four_bar", text, tf: 2.0, points: 20, renamed: None }
}

/// Columns of `poincare simulate` that generated drivers do not write: a constrained model's
/// multipliers and residuals.
fn constraint_column(name: &str) -> bool {
    name.starts_with("lambda_") || name == "phi_norm" || name == "Ap_norm"
}

/// Writes the case into `dir` and runs `poincare simulate` on it: the header and the rows
/// (the state columns).
fn simulate(case: &Case, dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let model = dir.join(format!("{}.toml", case.id));
    std::fs::write(&model, &case.text).unwrap();
    let out = dir.join("simulate.csv");
    let (code, _, err) = poincare(&["simulate", model.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "simulate: {err}");
    let text = std::fs::read_to_string(out).unwrap();
    let all: Vec<String> = text.lines().next().unwrap().split(',').map(str::to_string).collect();
    let keep: Vec<usize> = (0..all.len()).filter(|&i| !constraint_column(&all[i])).collect();
    let header = keep.iter().map(|&i| all[i].clone()).collect();
    let rows: Vec<Vec<f64>> =
        rows(&text, true).into_iter().map(|r| keep.iter().map(|&i| r[i]).collect()).collect();
    assert_eq!(rows.len(), case.points + 1);
    (header, rows)
}

/// `poincare codegen TARGET` on the case's file (written by [`simulate`]) into `dir/TARGET`.
fn codegen(target: &str, case: &Case, dir: &Path) -> PathBuf {
    let model = dir.join(format!("{}.toml", case.id));
    let out = dir.join(target);
    let (code, stdout, err) =
        poincare(&["codegen", target, model.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "codegen {target}: {err}");
    assert!(stdout.starts_with("wrote "), "{stdout}");
    out
}

fn c(case: &Case) {
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let dir = Scratch::new(&format!("c-{}", case.id));
    let (header, want) = simulate(case, &dir.0);
    let out = codegen("c", case, &dir.0);
    let id = case.id;
    run("cc", &["-O2", "-std=c99", "-Wall", "-Werror", &format!("{id}.c"), "-o", id, "-lm"], &out);
    run(&format!("./{id}"), &["out=c.csv"], &out);
    let text = std::fs::read_to_string(out.join("c.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), header.join(","));
    compare(&format!("C, {id}"), &header, &rows(&text, true), &want);
}

fn fortran(case: &Case) {
    if !poincare_testkit::tool("gfortran", "apt-get install gfortran") {
        return;
    }
    let dir = Scratch::new(&format!("fortran-{}", case.id));
    let (header, want) = simulate(case, &dir.0);
    let out = codegen("fortran", case, &dir.0);
    let id = case.id;
    run("gfortran", &["-O2", &format!("{id}.f90"), "-o", id], &out);
    run(&format!("./{id}"), &[&format!("{id}_input.txt"), "f.csv"], &out);
    let text = std::fs::read_to_string(out.join("f.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), header.join(","));
    compare(&format!("Fortran, {id}"), &header, &rows(&text, true), &want);
}

fn fmu(case: &Case) {
    if !poincare_testkit::python_modules(&["fmpy"], "pip install fmpy") {
        return;
    }
    let dir = Scratch::new(&format!("fmu-{}", case.id));
    let (header, want) = simulate(case, &dir.0);
    let out = codegen("fmu", case, &dir.0);
    let fmu = out.join(format!("{}.fmu", case.c_stem()));
    let script = format!(
        r#"
import sys
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
problems = validate_fmu(r"{fmu}")
if problems:
    print("\n".join(problems), file=sys.stderr)
    sys.exit(1)
res = simulate_fmu(r"{fmu}", output_interval={dt:?}, relative_tolerance=1e-11, output={names:?})
for row in res:
    print(",".join(repr(float(v)) for v in row))
"#,
        fmu = fmu.display(),
        dt = case.tf / case.points as f64,
        names = &header[1..],
    );
    let text = run("python3", &["-c", &script], &out);
    compare(&format!("FMU (FMPy, CVode), {}", case.id), &header, &rows(&text, false), &want);
}

fn matlab(case: &Case) {
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let dir = Scratch::new(&format!("matlab-{}", case.id));
    let (header, want) = simulate(case, &dir.0);
    let out = codegen("matlab", case, &dir.0);
    let id = case.id;
    run("octave-cli", &["-q", "--no-gui", "--norc", "--eval", &format!("{id}_run")], &out);
    let text = std::fs::read_to_string(out.join(format!("{id}_traj.csv"))).unwrap();
    compare(&format!("MATLAB function in Octave ode45, {id}"), &header, &rows(&text, false), &want);
}

fn mex(case: &Case) {
    if !poincare_testkit::tool("octave-cli", "apt-get install octave")
        || !poincare_testkit::tool("mkoctfile", "apt-get install liboctave-dev")
    {
        return;
    }
    let dir = Scratch::new(&format!("mex-{}", case.id));
    let (header, want) = simulate(case, &dir.0);
    let out = codegen("mex", case, &dir.0);
    let gateway = format!("{}_mex", case.matlab_stem());
    run("mkoctfile", &["--mex", &format!("{gateway}.c")], &out);
    run("octave-cli", &["-q", "--no-gui", "--norc", "--eval", &format!("{gateway}_run")], &out);
    let text = std::fs::read_to_string(out.join(format!("{gateway}_traj.csv"))).unwrap();
    compare(&format!("MEX gateway in Octave ode45, {}", case.id), &header, &rows(&text, false), &want);
}

/// The double pendulum under a `name` that MATLAB or C does not take as it is.
fn renamed_pendulum(name: &'static str, matlab: &'static str, c: &'static str) -> Case {
    let Case { text, tf, points, .. } = pendulum();
    let text = text.replace("name = \"double_pendulum\"", &format!("name = \"{name}\""));
    Case { id: name, text, tf, points, renamed: Some((matlab, c)) }
}

/// Names starting with a digit, holding a `-`, naming a builtin: the MEX gateway (built by
/// mkoctfile, run by its driver in Octave's ode45) and the FMU (validated and simulated by
/// FMPy) are written under valid names and agree with `poincare simulate`.
#[test]
fn mex_and_fmu_of_names_matlab_and_c_do_not_take() {
    for case in [
        renamed_pendulum("1abc", "v_1abc", "v_1abc"),
        renamed_pendulum("my-robot", "my_robot", "my_robot"),
        renamed_pendulum("ode45", "v_ode45", "ode45"),
    ] {
        mex(&case);
        fmu(&case);
    }
}

/// A URDF robot named `2link`: every target writes files its tool accepts, and the MEX
/// gateway's driver runs in Octave from the initial state given by `--set`.
#[test]
fn a_urdf_robot_named_2link_gets_valid_file_names() {
    let dir = Scratch::new("urdf-2link");
    let urdf = dir.0.join("2link.urdf");
    std::fs::write(&urdf, ARM.replace("<robot name=\"arm\">", "<robot name=\"2link\">")).unwrap();
    let generate = |target: &str, extra: &[&str]| {
        let out = dir.0.join(target);
        let mut args = vec!["codegen", target, urdf.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--set", "q_shoulder=0.8"]);
        let (code, stdout, err) = poincare(&args);
        assert_eq!(code, 0, "codegen {target}: {err}");
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        (out, names, stdout)
    };
    let (mex_dir, names, _) = generate("mex", &[]);
    assert_eq!(names, ["v_2link_mex.c", "v_2link_mex_run.m"]);
    let (_, names, _) = generate("fmu", &[]);
    assert_eq!(names, ["v_2link.fmu"]);
    let (_, names, _) = generate("c", &[]);
    assert_eq!(names, ["v_2link.c"]);
    let (_, names, _) = generate("matlab", &["--simulink"]);
    assert_eq!(names, ["v_2link.c", "v_2link.m", "v_2link_build_model.m", "v_2link_run.m", "v_2link_sfun.c"]);
    if !poincare_testkit::tool("octave-cli", "apt-get install octave")
        || !poincare_testkit::tool("mkoctfile", "apt-get install liboctave-dev")
    {
        return;
    }
    run("mkoctfile", &["--mex", "v_2link_mex.c"], &mex_dir);
    run("octave-cli", &["-q", "--no-gui", "--norc", "--eval", "v_2link_mex_run"], &mex_dir);
    let text = std::fs::read_to_string(mex_dir.join("v_2link_mex_traj.csv")).unwrap();
    let rows = rows(&text, false);
    assert_eq!(rows[0], [0.0, 0.8, 0.0, 0.0, 0.0]);
    // The arm swings from 0.8 rad: the shoulder angle moves, and stays finite.
    assert!(rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
    assert!(rows.iter().any(|r| (r[1] - 0.8).abs() > 0.1), "the shoulder never moved");
}

#[test]
fn c_double_pendulum() {
    c(&pendulum());
}

#[test]
fn c_tracked_vehicle() {
    c(&vehicle());
}

#[test]
fn fortran_double_pendulum() {
    fortran(&pendulum());
}

#[test]
fn fortran_tracked_vehicle() {
    fortran(&vehicle());
}

#[test]
fn fmu_double_pendulum() {
    fmu(&pendulum());
}

#[test]
fn fmu_tracked_vehicle() {
    fmu(&vehicle());
}

#[test]
fn matlab_double_pendulum() {
    matlab(&pendulum());
}

#[test]
fn matlab_tracked_vehicle() {
    matlab(&vehicle_short());
}

#[test]
fn mex_double_pendulum() {
    mex(&pendulum());
}

#[test]
fn mex_tracked_vehicle() {
    mex(&vehicle());
}

#[test]
fn c_four_bar() {
    c(&four_bar());
}

#[test]
fn fortran_four_bar() {
    fortran(&four_bar());
}

#[test]
fn fmu_four_bar() {
    fmu(&four_bar());
}

#[test]
fn matlab_four_bar() {
    matlab(&four_bar());
}

#[test]
fn mex_four_bar() {
    mex(&four_bar());
}

#[test]
fn simulink_files_come_with_the_matlab_target() {
    let case = pendulum();
    let dir = Scratch::new("simulink");
    simulate(&case, &dir.0);
    let model = dir.0.join("double_pendulum.toml");
    let out = dir.0.join("sl");
    let (code, stdout, err) =
        poincare(&["codegen", "matlab", model.to_str().unwrap(), "-o", out.to_str().unwrap(), "--simulink"]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "double_pendulum.m",
        "double_pendulum_run.m",
        "double_pendulum_sfun.c",
        "double_pendulum_build_model.m",
    ] {
        assert!(out.join(f).exists(), "{f} missing: {stdout}");
    }
    // The S-function's C solves the mass block like the C target.
    let c = std::fs::read_to_string(out.join("double_pendulum.c")).unwrap();
    assert!(c.contains("M x'[2..4]"), "no mass block in the S-function's C");
}

/// A two-link arm in URDF.
const ARM: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
    <inertia ixx="0.2" iyy="0.2" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0 0 -0.4"/><mass value="1"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 -1"/><axis xyz="0 1 0"/></joint>
</robot>
"#;

#[test]
fn a_urdf_robot_to_c_agrees_with_simulate() {
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let dir = Scratch::new("urdf");
    let urdf = dir.0.join("arm.urdf");
    std::fs::write(&urdf, ARM).unwrap();
    let out = dir.0.join("c");
    let (code, _, err) = poincare(&["codegen", "c", urdf.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let sim = dir.0.join("sim.csv");
    let (code, _, err) = poincare(&[
        "simulate",
        urdf.to_str().unwrap(),
        "--tf",
        "2",
        "--rtol",
        "1e-11",
        "--atol",
        "1e-13",
        "--points",
        "20",
        "--set",
        "q_shoulder=0.8",
        "--set",
        "p_elbow=-1",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let want_text = std::fs::read_to_string(&sim).unwrap();
    let header: Vec<String> = want_text.lines().next().unwrap().split(',').map(str::to_string).collect();
    assert_eq!(header, ["t", "q_shoulder", "q_elbow", "p_shoulder", "p_elbow"]);
    run("cc", &["-O2", "-std=c99", "arm.c", "-o", "arm", "-lm"], &out);
    let args = ["tf=2", "rtol=1e-11", "atol=1e-13", "n=20", "x.q_shoulder=0.8", "x.p_elbow=-1", "out=c.csv"];
    run("./arm", &args, &out);
    let text = std::fs::read_to_string(out.join("c.csv")).unwrap();
    compare("C, URDF arm", &header, &rows(&text, true), &rows(&want_text, true));
}

#[test]
fn mistakes_are_one_line_and_exit_code_2() {
    let case = pendulum();
    let dir = Scratch::new("mistakes");
    simulate(&case, &dir.0);
    let model = dir.0.join("double_pendulum.toml");
    let m = model.to_str().unwrap();
    let out = dir.0.join("gen");
    let o = out.to_str().unwrap();
    let refused = |args: &[&str], needle: &str| {
        let (code, _, err) = poincare(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{args:?}: `{err}` does not name `{needle}`");
    };
    refused(&["codegen", "c", m, "-o", o, "--law", "io_linearize"], "--law");
    refused(&["codegen", "fortran", m, "-o", o, "--poles", "-1,-2"], "--poles");
    refused(&["codegen", "c", m, "-o", o, "--simulink"], "--simulink");
    refused(&["codegen", "c", m, "-o", o, "--set", "nothing=1"], "nothing");
    // A parameter without a value is named.
    let text = case.text.replace("g = 9.81", "");
    let bad = dir.0.join("no_g.toml");
    std::fs::write(&bad, &text).unwrap();
    refused(&["codegen", "fmu", bad.to_str().unwrap(), "-o", o], "`g`");
    // The drivers start at t = 0.
    let text = case.text.replace("tf = 3.0", "t0 = 1.0\ntf = 3.0");
    let bad = dir.0.join("late.toml");
    std::fs::write(&bad, &text).unwrap();
    refused(&["codegen", "matlab", bad.to_str().unwrap(), "-o", o], "t0 = 1");
    // A model the reader refuses names its line.
    let text = case.text.replace("mass = \"m1\"", "mas = \"m1\"");
    let bad = dir.0.join("typo.toml");
    std::fs::write(&bad, &text).unwrap();
    refused(&["codegen", "mex", bad.to_str().unwrap(), "-o", o], "mas");
    // A URDF file that does not read.
    let bad = dir.0.join("broken.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"></robot>").unwrap();
    refused(&["codegen", "c", bad.to_str().unwrap(), "-o", o], "broken.urdf");
    assert!(!out.join("double_pendulum.c").exists(), "a refused run wrote code");
}
