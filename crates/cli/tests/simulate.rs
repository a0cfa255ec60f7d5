//! `poincare simulate`: model files in, trajectories out (through `simulate_cmd::run`).

#[allow(dead_code)]
#[path = "../src/error.rs"]
mod error;
#[path = "../src/simulate_cmd.rs"]
mod simulate_cmd;

use std::path::{Path, PathBuf};

use clap::Parser;
use simulate_cmd::{SimulateArgs, run};

#[derive(Parser)]
struct Wrapper {
    #[command(flatten)]
    args: SimulateArgs,
}

fn args(list: &[&str]) -> SimulateArgs {
    let mut v = vec!["simulate"];
    v.extend_from_slice(list);
    Wrapper::try_parse_from(v).unwrap().args
}

struct Dir(PathBuf);

impl Dir {
    fn new(tag: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("poincare-sim-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }
    fn file(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const PENDULUM: &str = r#"
name = "pendulum"

[[state]]
name = "theta"
initial = 0.001
rhs = "omega"

[[state]]
name = "omega"
initial = 0.0
rhs = "-(g/L)*sin(theta)"

[parameters]
g = 9.81
L = 1

[simulate]
tf = 2.0
points = 20
"#;

fn read_csv(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

#[test]
fn pendulum_file_prints_csv_matching_the_small_angle_solution() {
    let dir = Dir::new("pend");
    let model = dir.file("p.toml", PENDULUM);
    let out = run(args(&[model.to_str().unwrap(), "--rtol", "1e-10", "--atol", "1e-14"])).unwrap();
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,theta,omega"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 21);
    let w = 9.81f64.sqrt();
    for r in &rows {
        assert!((r[1] - 1e-3 * (w * r[0]).cos()).abs() < 1e-9, "{r:?}");
    }
    assert_eq!(rows[20][0], 2.0);
}

#[test]
fn overrides_outputs_and_plots() {
    let dir = Dir::new("over");
    let model = dir.file("p.toml", PENDULUM);
    let (csv, png, svg) = (dir.path("t.csv"), dir.path("t.png"), dir.path("t.svg"));
    let m = model.to_str().unwrap();
    let summary = run(args(&[
        m,
        "--tf",
        "1",
        "--set",
        "L=4",
        "--set",
        "theta=0.002",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--vars",
        "theta",
        "--method",
        "rosenbrock",
        "--rtol",
        "1e-8",
    ]))
    .unwrap();
    assert!(summary.starts_with("pendulum: Rosenbrock23 to t = 1"), "{summary}");
    assert!(summary.contains("wrote") && summary.contains("t.png"));
    let rows = read_csv(&csv);
    let w = (9.81f64 / 4.0).sqrt();
    let last = rows.last().unwrap();
    assert_eq!(last[0], 1.0);
    assert!((last[1] - 0.002 * w.cos()).abs() < 1e-7, "{last:?}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    run(args(&[m, "--out", dir.path("t.json").to_str().unwrap(), "--plot", svg.to_str().unwrap()])).unwrap();
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let json = std::fs::read_to_string(dir.path("t.json")).unwrap();
    assert!(json.contains("\"theta\""));
}

#[test]
fn model_mistakes_are_reported_by_name() {
    let dir = Dir::new("bad");
    let unknown = dir.file("u.toml", &PENDULUM.replace("-(g/L)", "-(g/Lx)"));
    let err = run(args(&[unknown.to_str().unwrap()])).unwrap_err().to_string();
    assert!(err.contains("`Lx`") && err.contains("rhs of omega"), "{err}");
    let unparsable = dir.file("p.toml", &PENDULUM.replace("rhs = \"omega\"", "rhs = \"omega +\""));
    let err = run(args(&[unparsable.to_str().unwrap()])).unwrap_err().to_string();
    assert!(err.contains("rhs of theta"), "{err}");
    let typo = dir.file("t.toml", &PENDULUM.replace("initial = 0.0", "inital = 0.0"));
    let err = run(args(&[typo.to_str().unwrap()])).unwrap_err().to_string();
    assert!(err.contains("inital"), "{err}");
    let m = dir.file("ok.toml", PENDULUM);
    let err = run(args(&[m.to_str().unwrap(), "--set", "q=1"])).unwrap_err().to_string();
    assert!(err.contains("`q`"), "{err}");
    let err = run(args(&[m.to_str().unwrap(), "--vars", "nope"])).unwrap_err().to_string();
    assert!(err.contains("nope"), "{err}");
    let err = run(args(&[dir.path("missing.toml").to_str().unwrap()])).unwrap_err().to_string();
    assert!(err.contains("missing.toml"), "{err}");
}

#[test]
fn a_blow_up_writes_the_partial_trajectory() {
    let dir = Dir::new("blow");
    let model =
        dir.file("b.toml", "[[state]]\nname = \"x\"\ninitial = 1.0\nrhs = \"x^2\"\n[simulate]\ntf = 3\n");
    let csv = dir.path("b.csv");
    let err = run(args(&[model.to_str().unwrap(), "--out", csv.to_str().unwrap()])).unwrap_err().to_string();
    assert!(err.contains("simulation failed") && err.contains("`x`") && err.contains("partial"), "{err}");
    let rows = read_csv(&csv);
    assert!(rows.len() > 5);
    let last = rows.last().unwrap();
    // The exact solution 1 / (1 − t) blows up at t = 1; the numerical one a little later.
    assert!((last[0] - 1.0).abs() < 1e-3 && last[1] > 1e12, "{last:?}");
}

#[test]
fn mass_matrix_files_are_accepted() {
    let dir = Dir::new("mass");
    let model = dir.file(
        "m.toml",
        r#"
[[state]]
name = "q"
initial = 1.0
rhs = "p"
[[state]]
name = "p"
initial = 0.0
rhs = "-k*q"
[parameters]
m = 4.0
k = 1.0
[mass]
first = "p"
matrix = [["m"]]
[simulate]
tf = 3.0
"#,
    );
    let out = run(args(&[model.to_str().unwrap(), "--rtol", "1e-10", "--atol", "1e-13"])).unwrap();
    let last: Vec<f64> = out.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // q = cos(t/2) for m = 4, k = 1.
    assert!((last[1] - 1.5f64.cos()).abs() < 1e-8, "{last:?}");
}

#[test]
fn the_binary_runs_simulate_end_to_end() {
    let dir = Dir::new("bin");
    let model = dir.file("p.toml", PENDULUM);
    let run_bin = |extra: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_poincare"))
            .arg("simulate")
            .arg(&model)
            .args(extra)
            .output()
            .expect("run poincare");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, stdout, _) = run_bin(&["--tf", "1", "--points", "4"]);
    assert_eq!(code, Some(0));
    assert_eq!(stdout.lines().count(), 6, "{stdout}");
    let (code, _, stderr) = run_bin(&["--set", "nope=1"]);
    assert_eq!(code, Some(2));
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("`nope`"), "{stderr}");
}
