//! `poincare codegen`: generated files compile, run and agree with closed forms.

use std::path::Path;
use std::process::{Command, Output};

const PENDULUM: &str = r#"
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

[simulate]
tf = 3.0
rtol = 1e-11
atol = 1e-15
points = 6
"#;

fn poincare(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_poincare")).args(args).current_dir(dir).output().unwrap()
}

/// A fresh directory holding the pendulum model file, removed when dropped.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn setup(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("poincare-cli-codegen-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pendulum.toml"), PENDULUM).unwrap();
    Scratch(dir)
}

#[test]
fn codegen_c_writes_a_driver_that_compiles_and_matches_the_small_angle_solution() {
    let dir = setup("c");
    let out = poincare(&["codegen", "c", "pendulum.toml", "-o", "gen"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("pendulum.c"));
    let gen_dir = dir.path().join("gen");
    let cc = Command::new("cc")
        .args(["-O2", "-Wall", "-Werror", "-std=c99", "pendulum.c", "-o", "pendulum", "-lm"])
        .current_dir(&gen_dir)
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    // The file's [simulate] table gave tf = 3 and 6 intervals.
    let run = Command::new(gen_dir.join("pendulum")).current_dir(&gen_dir).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8(run.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,theta,omega"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 7);
    let w = (9.81f64 / 2.0).sqrt();
    for r in &rows {
        assert!((r[1] - 0.001 * (w * r[0]).cos()).abs() < 1e-9, "t={}: {}", r[0], r[1]);
    }
    assert!((rows[6][0] - 3.0).abs() < 1e-15);
}

#[test]
fn codegen_set_gives_an_ode_files_defaults_and_keeps_its_input_an_input() {
    // With g = 0 the pendulum is θ'' = u: from θ(0) = 0.5 under u = 0.2, θ(t) = 0.5 + 0.1 t².
    let dir = setup("set");
    let set = ["--set", "g=0", "--set", "u=0.2", "--set", "theta=0.5"];
    let mut args = vec!["codegen", "c", "pendulum.toml", "-o", "gen"];
    args.extend(set);
    let out = poincare(&args, dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let gen_dir = dir.path().join("gen");
    let c = std::fs::read_to_string(gen_dir.join("pendulum.c")).unwrap();
    assert!(c.contains("#define POINCARE_NU 1") && c.contains("#define POINCARE_NP 2"), "{c}");
    let cc = Command::new("cc")
        .args(["-O2", "-std=c99", "pendulum.c", "-o", "pendulum", "-lm"])
        .current_dir(&gen_dir)
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    let run = Command::new(gen_dir.join("pendulum")).current_dir(&gen_dir).output().unwrap();
    let text = String::from_utf8(run.stdout).unwrap();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((last[0] - 3.0).abs() < 1e-15 && (last[1] - (0.5 + 0.1 * 9.0)).abs() < 1e-9, "{text}");
    // A name the model does not have is refused, naming it.
    let out = poincare(&["codegen", "c", "pendulum.toml", "-o", "gen", "--set", "k=1"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--set k=1") && err.contains("neither a parameter, an input nor a state"), "{err}");
}

#[test]
fn codegen_fmu_writes_a_zip_archive() {
    let dir = setup("fmu");
    let out = poincare(&["codegen", "fmu", "pendulum.toml", "-o", "gen"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fmu = std::fs::read(dir.path().join("gen/pendulum.fmu")).unwrap();
    assert_eq!(&fmu[..2], b"PK");
    if !poincare_testkit::python_modules(&["fmpy"], "pip install fmpy") {
        return;
    }
    let script = "import sys\nfrom fmpy.validation import validate_fmu\nfrom fmpy import simulate_fmu\n\
                  p = validate_fmu('gen/pendulum.fmu')\nprint('\\n'.join(p), file=sys.stderr)\n\
                  r = simulate_fmu('gen/pendulum.fmu', stop_time=3.0, output=['theta'], relative_tolerance=1e-10)\n\
                  print(repr(float(r[-1][1])))\nsys.exit(1 if p else 0)";
    let py = Command::new("python3").args(["-c", script]).current_dir(dir.path()).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let last: f64 = String::from_utf8(py.stdout).unwrap().trim().parse().unwrap();
    let w = (9.81f64 / 2.0).sqrt();
    assert!((last - 0.001 * (w * 3.0).cos()).abs() < 1e-7, "{last}");
}

#[test]
fn codegen_reports_bad_model_files_and_targets() {
    let dir = setup("bad");
    std::fs::write(dir.path().join("bad.toml"), PENDULUM.replace("-(g/L)", "-(g/Lx)")).unwrap();
    let out = poincare(&["codegen", "c", "bad.toml", "-o", "gen"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Lx"));
    let out = poincare(&["codegen", "java", "pendulum.toml", "-o", "gen"], dir.path());
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn codegen_matlab_writes_functions_that_octave_runs() {
    let dir = setup("matlab");
    let out = poincare(&["codegen", "matlab", "pendulum.toml", "-o", "m", "--simulink"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["pendulum.m", "pendulum_run.m", "pendulum_sfun.c", "pendulum_build_model.m", "pendulum.c"] {
        assert!(dir.path().join("m").join(f).exists(), "{f} written");
    }
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let run = Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval", "pendulum_run"])
        .current_dir(dir.path().join("m"))
        .env("POINCARE_NO_PLOT", "1")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let csv = std::fs::read_to_string(dir.path().join("m/pendulum_traj.csv")).unwrap();
    // `points = 6` intervals: 7 rows, as `simulate` and the C driver write.
    assert_eq!(csv.lines().count(), 7);
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // Small-angle closed form: theta(t) = 0.001 cos(sqrt(g/L) t).
    let exact = 0.001 * ((9.81f64 / 2.0).sqrt() * last[0]).cos();
    assert!((last[1] - exact).abs() < 1e-8, "theta({}) = {} vs {exact}", last[0], last[1]);
}

/// Names that break generated code when pasted as they are: a comment terminator, a quote,
/// names of functions the generated code calls, a name that is no identifier.
const HOSTILE_NAMES: &[&str] = &["a */ b", "Bob's pendulum", "sin", "exp", "1abc", "ode45"];

#[test]
fn hostile_model_names_give_code_that_compiles_and_runs() {
    let dir = setup("names");
    for (i, name) in HOSTILE_NAMES.iter().enumerate() {
        let text =
            PENDULUM.replace("name = \"pendulum\"", &format!("name = \"{}\"", name.replace('\\', "\\\\")));
        let sub = dir.path().join(format!("case{i}"));
        std::fs::create_dir_all(&sub).unwrap();
        std::fs::write(sub.join("m.toml"), text).unwrap();
        for target in ["c", "matlab"] {
            let out = poincare(&["codegen", target, "m.toml", "-o", target], &sub);
            assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        }
        let c = std::fs::read_dir(sub.join("c")).unwrap().next().unwrap().unwrap().path();
        let cc = Command::new("cc")
            .args(["-O2", "-Wall", "-Werror", "-std=c99", "-o", "model"])
            .arg(&c)
            .arg("-lm")
            .current_dir(sub.join("c"))
            .output()
            .unwrap();
        assert!(cc.status.success(), "{name}: {}", String::from_utf8_lossy(&cc.stderr));
        let run = Command::new(sub.join("c/model")).output().unwrap();
        assert!(run.status.success(), "{name}");
        if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
            continue;
        }
        let script = std::fs::read_dir(sub.join("matlab"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .find(|f| f.ends_with("_run.m"))
            .unwrap();
        let run = Command::new("octave-cli")
            .args(["--no-gui", "--quiet", "--no-window-system", "--eval", script.trim_end_matches(".m")])
            .current_dir(sub.join("matlab"))
            .env("POINCARE_NO_PLOT", "1")
            .output()
            .unwrap();
        assert!(run.status.success(), "{name}: {}", String::from_utf8_lossy(&run.stderr));
        // The function did not shadow what it calls: theta follows the small-angle solution.
        let csv = std::fs::read_dir(sub.join("matlab"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.to_string_lossy().ends_with("_traj.csv"))
            .unwrap();
        let csv = std::fs::read_to_string(csv).unwrap();
        let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        let exact = 0.001 * ((9.81f64 / 2.0).sqrt() * last[0]).cos();
        assert!((last[1] - exact).abs() < 1e-8, "{name}: theta({}) = {} vs {exact}", last[0], last[1]);
    }
}

// ------------------------------------------------------------------- closed loops

/// A file of the repository, from the crate's directory.
fn repo_file(parts: &[&str]) -> std::path::PathBuf {
    let mut p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for part in parts {
        p = p.join(part);
    }
    p
}

/// The tracking example: y = x1 follows sin(t) with poles -2, -3 from x(0) = (1, 0), tf = 10.
fn tracking_example() -> String {
    repo_file(&["docs", "examples", "vanderpol_tracking.toml"]).display().to_string()
}

/// A CSV text as its header and rows of numbers.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Runs `poincare simulate` and returns the final row's time and `x1, x2`.
fn simulated_final_state(dir: &Path, args: &[&str]) -> [f64; 3] {
    let out = poincare(&[&["simulate"], args].concat(), dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (names, rows) = csv(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(names[..3], ["t", "x1", "x2"]);
    let last = rows.last().unwrap();
    [last[0], last[1], last[2]]
}

fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs().max(1e-3), "{what}: {got} vs {want}");
}

/// Compiles `closed_loop.c` in `dir` with warnings as errors and runs it with `args`.
fn run_closed_loop_c(dir: &Path, args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let cc = Command::new("cc")
        .args(["-O2", "-Wall", "-Werror", "-std=c99", "closed_loop.c", "-o", "closed_loop", "-lm"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    let run = Command::new(dir.join("closed_loop")).args(args).current_dir(dir).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    csv(&String::from_utf8(run.stdout).unwrap())
}

#[test]
fn closed_loop_c_matches_poincare_simulate_of_the_same_loop_at_tf() {
    let dir = setup("cl-c");
    let example = tracking_example();
    let out = poincare(&["codegen", "c", &example, "--law", "io_linearize", "-o", "gen"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("closed_loop.c") && said.contains("file=closed_loop.args"), "{said}");
    // The file's [simulate] table gives tf = 10, rtol = 1e-8, 200 intervals and x(0) = (1, 0).
    let (names, rows) = run_closed_loop_c(&dir.path().join("gen"), &["file=closed_loop.args"]);
    assert_eq!(names, ["t", "x1", "x2"]);
    assert_eq!(rows.len(), 201);
    assert_eq!(rows[0][1..], [1.0, 0.0]);
    let [tf, x1, x2] = simulated_final_state(dir.path(), &[&example]);
    let last = rows.last().unwrap();
    assert_eq!((last[0], tf), (10.0, 10.0));
    assert_close(last[1], x1, 1e-6, "x1(10)");
    assert_close(last[2], x2, 1e-6, "x2(10)");
    // And both follow sin(t): e(0) = 1, e'(0) = -1 give e = 2 e^{-2t} - e^{-3t}.
    let e = 2.0 * (-20.0f64).exp() - (-30.0f64).exp();
    assert!((last[1] - 10f64.sin() - e).abs() < 1e-6, "{last:?}");
}

#[test]
fn closed_loop_c_takes_the_law_poles_reference_and_values_from_the_command_line() {
    let dir = setup("cl-flags");
    let vdp = repo_file(&["crates", "nlcontrol", "examples", "systems", "vanderpol.toml"]);
    let mut args = vec!["codegen", "c", vdp.to_str().unwrap(), "-o", "gen", "--law", "io_linearize"];
    args.extend(["--poles=-1,-4", "--reference", "y=sin(t)"]);
    args.extend(["--set", "omega=2", "--set", "xi=0.3", "--set", "mu=1.5", "--set", "x1=0.2"]);
    let out = poincare(&args, dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let gen_dir = dir.path().join("gen");
    let run_args = ["file=closed_loop.args", "tf=5", "n=25", "rtol=1e-11", "atol=1e-13"];
    let (_, rows) = run_closed_loop_c(&gen_dir, &run_args);
    assert_eq!(rows.len(), 26);
    // e = y - sin t: e'' + 5 e' + 4 e = 0, e(0) = 0.2, e'(0) = -1.
    let (e0, de0) = (0.2, -1.0);
    let (c1, c4) = ((4.0 * e0 + de0) / 3.0, -(e0 + de0) / 3.0);
    for r in &rows {
        let e = c1 * (-r[0]).exp() + c4 * (-4.0 * r[0]).exp();
        assert!((r[1] - r[0].sin() - e).abs() < 1e-8, "{r:?} vs e = {e}");
    }
}

#[test]
fn closed_loop_fmu_is_written_and_simulates_to_the_same_final_state() {
    let dir = setup("cl-fmu");
    let example = tracking_example();
    let out = poincare(&["codegen", "fmu", &example, "-o", "gen"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fmu = std::fs::read(dir.path().join("gen/closed_loop.fmu")).unwrap();
    assert_eq!(&fmu[..2], b"PK");
    if !poincare_testkit::python_modules(&["fmpy"], "pip install fmpy") {
        return;
    }
    let script = "import sys\nfrom fmpy.validation import validate_fmu\nfrom fmpy import simulate_fmu\n\
                  p = validate_fmu('gen/closed_loop.fmu')\nprint('\\n'.join(p), file=sys.stderr)\n\
                  r = simulate_fmu('gen/closed_loop.fmu', stop_time=10.0, output=['x1', 'x2'], \
                  relative_tolerance=1e-10)\n\
                  print(repr(float(r[-1][0])), repr(float(r[-1][1])), repr(float(r[-1][2])))\n\
                  sys.exit(1 if p else 0)";
    let py = Command::new("python3").args(["-c", script]).current_dir(dir.path()).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let last: Vec<f64> =
        String::from_utf8(py.stdout).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
    let [tf, x1, x2] = simulated_final_state(dir.path(), &[&example, "--rtol", "1e-11", "--atol", "1e-13"]);
    assert_eq!((last[0], tf), (10.0, 10.0));
    assert_close(last[1], x1, 1e-6, "x1(10)");
    assert_close(last[2], x2, 1e-6, "x2(10)");
}

#[test]
fn closed_loop_matlab_files_are_written_and_octave_runs_the_driver() {
    let dir = setup("cl-matlab");
    let example = tracking_example();
    let out = poincare(&["codegen", "matlab", &example, "-o", "m", "--simulink"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let files = [
        "vanderpol_tracking.m",
        "vanderpol_tracking_run.m",
        "closed_loop_sfun.c",
        "closed_loop_build_model.m",
        "closed_loop.c",
    ];
    for f in files {
        assert!(dir.path().join("m").join(f).exists(), "{f} written");
    }
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let run = Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval", "vanderpol_tracking_run"])
        .current_dir(dir.path().join("m"))
        .env("POINCARE_NO_PLOT", "1")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = std::fs::read_to_string(dir.path().join("m/vanderpol_tracking_traj.csv")).unwrap();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    let [tf, x1, x2] = simulated_final_state(dir.path(), &[&example]);
    assert_eq!((last[0], tf), (10.0, 10.0));
    assert_close(last[1], x1, 1e-6, "x1(10)");
    assert_close(last[2], x2, 1e-6, "x2(10)");
}

#[test]
fn closed_loop_mistakes_exit_2_with_one_line() {
    let dir = setup("cl-bad");
    let example = tracking_example();
    let vdp = repo_file(&["crates", "nlcontrol", "examples", "systems", "vanderpol.toml"]);
    let vdp = vdp.to_str().unwrap();
    let values = ["--set", "omega=1", "--set", "xi=0.5", "--set", "mu=1"];
    let err = |args: &[&str]| {
        let out = poincare(&[&["codegen"], args, &["-o", "gen"]].concat(), dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let text = String::from_utf8(out.stderr).unwrap();
        assert_eq!(text.lines().count(), 1, "{text}");
        text
    };
    let e = err(&[&["c", vdp], &values[..]].concat());
    assert!(
        e.contains("give a control law (io_linearize, adaptive_tracking, approximate_adaptive_tracking"),
        "{e}"
    );
    let e = err(&["fortran", &example, "--law", "adaptive_tracking"]);
    assert!(e.contains("--gain") || e.contains("uncertain parameters"), "{e}");
    let e = err(&["c", &example, "--law", "lqr"]);
    assert!(e.contains("unknown control law `lqr`"), "{e}");
    let e = err(&["c", &example, "--poles", "-2,3"]);
    assert!(e.contains("pole `3`"), "{e}");
    let e = err(&["c", &example, "--poles", "-2"]);
    assert!(e.contains("poles of output y") && e.contains("1 entries, expected 2"), "{e}");
    // Poles beyond an output's relative degree are an error, not left out.
    let e = err(&["c", &example, "--poles", "-2,-3,-4"]);
    assert!(e.contains("poles of output y") && e.contains("3 entries, expected 2"), "{e}");
    let e = err(&["c", &example, "--poles", "-2;-3"]);
    assert!(e.contains("one per output") && e.contains("2 entries, expected 1"), "{e}");
    let e = err(&["c", &example, "--reference", "z=1"]);
    assert!(e.contains("`z` is not an output"), "{e}");
    let e = err(&["c", &example, "--set", "q=1"]);
    assert!(e.contains("`q`"), "{e}");
    let e = err(&["c", vdp, "--law", "io_linearize", "--poles", "-2,-3"]);
    assert!(e.contains("no value for parameter `omega`"), "{e}");
    let e = err(&["c", "pendulum.toml", "--law", "io_linearize"]);
    assert!(e.contains("--law") && e.contains("control-system files"), "{e}");
    assert!(!dir.path().join("gen").exists(), "nothing written for a refused request");
}
