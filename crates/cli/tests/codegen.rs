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
fn codegen_fmu_writes_a_zip_archive() {
    let dir = setup("fmu");
    let out = poincare(&["codegen", "fmu", "pendulum.toml", "-o", "gen"], dir.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fmu = std::fs::read(dir.path().join("gen/pendulum.fmu")).unwrap();
    assert_eq!(&fmu[..2], b"PK");
    let ok = Command::new("python3").args(["-c", "import fmpy"]).output().is_ok_and(|o| o.status.success());
    if !ok {
        println!("SKIPPED: FMPy is not importable; the archive was not validated");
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
    if Command::new("octave-cli").arg("--version").output().is_err() {
        eprintln!("octave-cli not installed: skipping the Octave run (apt-get install octave)");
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
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // Small-angle closed form: theta(t) = 0.001 cos(sqrt(g/L) t).
    let exact = 0.001 * ((9.81f64 / 2.0).sqrt() * last[0]).cos();
    assert!((last[1] - exact).abs() < 1e-8, "theta({}) = {} vs {exact}", last[0], last[1]);
}
