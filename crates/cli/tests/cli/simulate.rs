//! `poincare simulate` end to end: ODE model files, dynamics model files and control-system
//! files (open and closed loop), checked against closed forms and an independent integration.

use crate::common::poincare;
use std::path::{Path, PathBuf};

/// Runs `poincare simulate FILE ARGS…`, expecting success; returns standard output.
fn simulate_ok(file: &Path, args: &[&str]) -> String {
    let mut all = vec!["simulate", file.to_str().unwrap()];
    all.extend_from_slice(args);
    let (code, out, err) = poincare(&all);
    assert_eq!(code, 0, "{err}");
    out
}

/// Runs `poincare simulate FILE ARGS…`, expecting exit code 2 and one line on stderr.
fn simulate_err(file: &Path, args: &[&str]) -> String {
    let mut all = vec!["simulate", file.to_str().unwrap()];
    all.extend_from_slice(args);
    let (code, _, err) = poincare(&all);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    err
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

/// A CSV trajectory: the header names and the rows.
struct Csv {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let names = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        Csv { names, rows }
    }
    fn read(path: &Path) -> Csv {
        Csv::parse(&std::fs::read_to_string(path).unwrap())
    }
    fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"))
    }
}

fn repo_file(parts: &[&str]) -> PathBuf {
    let mut p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("..");
    p.extend(parts);
    p
}

// ---------------------------------------------------------------- ODE model files

const ODE_PENDULUM: &str = r#"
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

#[test]
fn ode_file_prints_csv_matching_the_small_angle_solution() {
    let dir = Dir::new("ode");
    let model = dir.file("p.toml", ODE_PENDULUM);
    let csv = Csv::parse(&simulate_ok(&model, &["--rtol", "1e-10", "--atol", "1e-14"]));
    assert_eq!(csv.names, ["t", "theta", "omega"]);
    assert_eq!(csv.rows.len(), 21);
    let w = 9.81f64.sqrt();
    for r in &csv.rows {
        assert!((r[1] - 1e-3 * (w * r[0]).cos()).abs() < 1e-9, "{r:?}");
    }
    assert_eq!(csv.rows[20][0], 2.0);
}

#[test]
fn ode_file_overrides_outputs_and_plots() {
    let dir = Dir::new("ode-over");
    let model = dir.file("p.toml", ODE_PENDULUM);
    let (csv, png, svg, json) = (dir.path("t.csv"), dir.path("t.png"), dir.path("t.svg"), dir.path("t.json"));
    let summary = simulate_ok(
        &model,
        &[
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
        ],
    );
    assert!(summary.starts_with("pendulum: Rosenbrock23 to t = 1"), "{summary}");
    assert!(summary.contains("wrote") && summary.contains("t.png"));
    let last = Csv::read(&csv).rows.pop().unwrap();
    let w = (9.81f64 / 4.0).sqrt();
    assert_eq!(last[0], 1.0);
    assert!((last[1] - 0.002 * w.cos()).abs() < 1e-7, "{last:?}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    simulate_ok(&model, &["--out", json.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    assert!(std::fs::read_to_string(&json).unwrap().contains("\"theta\""));
}

#[test]
fn ode_file_mistakes_are_reported_by_name() {
    let dir = Dir::new("ode-bad");
    let unknown = dir.file("u.toml", &ODE_PENDULUM.replace("-(g/L)", "-(g/Lx)"));
    let err = simulate_err(&unknown, &[]);
    assert!(err.contains("`Lx`") && err.contains("rhs of omega"), "{err}");
    let unparsable = dir.file("p.toml", &ODE_PENDULUM.replace("rhs = \"omega\"", "rhs = \"omega +\""));
    assert!(simulate_err(&unparsable, &[]).contains("rhs of theta"));
    let typo = dir.file("t.toml", &ODE_PENDULUM.replace("initial = 0.0", "inital = 0.0"));
    assert!(simulate_err(&typo, &[]).contains("inital"));
    let m = dir.file("ok.toml", ODE_PENDULUM);
    assert!(simulate_err(&m, &["--set", "q=1"]).contains("`q`"));
    assert!(simulate_err(&m, &["--vars", "nope"]).contains("nope"));
    assert!(simulate_err(&m, &["--law", "io_linearize"]).contains("control-system file"));
    assert!(simulate_err(&dir.path("missing.toml"), &[]).contains("missing.toml"));
    let neither = dir.file("n.toml", "name = \"x\"\n");
    assert!(simulate_err(&neither, &[]).contains("not a model file"));
}

/// A ball under gravity and a constant input force: `h'' = u - g`.
const ODE_BALL: &str = r#"
name = "ball"

[[state]]
name = "h"
initial = 10.0
rhs = "v"

[[state]]
name = "v"
initial = 0.0
rhs = "u - g"

[parameters]
g = 9.81

[inputs]
u = 1.0

[simulate]
tf = 1.0
rtol = 1e-12
atol = 1e-14
"#;

#[test]
fn ode_file_inputs_are_held_at_their_values_which_set_overrides_and_stop_when_names() {
    let dir = Dir::new("ode-inputs");
    let model = dir.file("ball.toml", ODE_BALL);
    let last = |args: &[&str]| Csv::parse(&simulate_ok(&model, args)).rows.last().unwrap().clone();
    // h(1) = 10 + (u - g)/2, v(1) = u - g.
    let held = last(&[]);
    assert!((held[1] - (10.0 + (1.0 - 9.81) / 2.0)).abs() < 1e-9, "{held:?}");
    assert!((held[2] - (1.0 - 9.81)).abs() < 1e-9, "{held:?}");
    let set = last(&["--set", "u=2"]);
    assert!((set[1] - (10.0 + (2.0 - 9.81) / 2.0)).abs() < 1e-9, "{set:?}");
    assert!((set[2] - (2.0 - 9.81)).abs() < 1e-9, "{set:?}");
    // The condition takes the input's value after --set: h = u at t = sqrt(2 (10 - u) / (g - u)).
    let event = last(&["--set", "u=2", "--tf", "5", "--stop-when", "h - u"]);
    let t = (2.0f64 * 8.0 / 7.81).sqrt();
    assert!((event[0] - t).abs() < 1e-9, "{event:?} against {t}");
    assert!((event[1] - 2.0).abs() < 1e-9, "{event:?}");
    let err = simulate_err(&model, &["--set", "w=2"]);
    assert!(err.contains("`w` is neither a parameter, an input nor a state"), "{err}");
}

#[test]
fn a_blow_up_writes_the_partial_trajectory() {
    let dir = Dir::new("blow");
    let model =
        dir.file("b.toml", "[[state]]\nname = \"x\"\ninitial = 1.0\nrhs = \"x^2\"\n[simulate]\ntf = 3\n");
    let csv = dir.path("b.csv");
    let err = simulate_err(&model, &["--out", csv.to_str().unwrap()]);
    assert!(err.contains("simulation failed") && err.contains("`x`") && err.contains("partial"), "{err}");
    let rows = Csv::read(&csv).rows;
    assert!(rows.len() > 5);
    let last = rows.last().unwrap();
    // The exact solution 1 / (1 − t) blows up at t = 1; the numerical one a little later.
    assert!((last[0] - 1.0).abs() < 1e-3 && last[1] > 1e12, "{last:?}");
}

#[test]
fn mass_matrix_ode_files_are_accepted() {
    let dir = Dir::new("mass");
    let model = dir.file(
        "m.toml",
        "[[state]]\nname = \"q\"\ninitial = 1.0\nrhs = \"p\"\n[[state]]\nname = \"p\"\ninitial = 0.0\n\
         rhs = \"-k*q\"\n[parameters]\nm = 4.0\nk = 1.0\n[mass]\nfirst = \"p\"\nmatrix = [[\"m\"]]\n\
         [simulate]\ntf = 3.0\n",
    );
    let csv = Csv::parse(&simulate_ok(&model, &["--rtol", "1e-10", "--atol", "1e-13"]));
    // q = cos(t/2) for m = 4, k = 1.
    let last = csv.rows.last().unwrap();
    assert!((last[1] - 1.5f64.cos()).abs() < 1e-8, "{last:?}");
}

// ---------------------------------------------------------------- dynamics model files

/// A point mass `m` on a massless rod of length `l`, hanging along −y under gravity `g`.
const PENDULUM: &str = include_str!("../models/pendulum.toml");

/// θ'' = −(g/l) sin θ by classical RK4 with step `h`, from (θ0, 0) to `tf`.
fn rk4_pendulum(g_over_l: f64, theta0: f64, tf: f64, h: f64) -> (f64, f64) {
    let f = |th: f64, w: f64| (w, -g_over_l * th.sin());
    let (mut th, mut w) = (theta0, 0.0);
    let n = (tf / h).round() as usize;
    for _ in 0..n {
        let k1 = f(th, w);
        let k2 = f(th + h / 2.0 * k1.0, w + h / 2.0 * k1.1);
        let k3 = f(th + h / 2.0 * k2.0, w + h / 2.0 * k2.1);
        let k4 = f(th + h * k3.0, w + h * k3.1);
        th += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        w += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    (th, w)
}

#[test]
fn dynamics_pendulum_agrees_with_an_independent_integration_and_conserves_energy() {
    let dir = Dir::new("dyn");
    let model = dir.file("pendulum.toml", PENDULUM);
    let csv = Csv::parse(&simulate_ok(&model, &["--set", "l=0.5", "--rtol", "1e-11", "--atol", "1e-12"]));
    assert_eq!(csv.names, ["t", "theta", "w"]);
    assert_eq!(csv.rows.len(), 61);
    let (m, g, l) = (0.7, 9.81, 0.5);
    let (th, w) = rk4_pendulum(g / l, 1.2, 3.0, 1e-4);
    let last = csv.rows.last().unwrap();
    assert_eq!(last[0], 3.0);
    assert!((last[1] - th).abs() < 1e-8 && (last[2] - w).abs() < 1e-7, "{last:?} vs ({th}, {w})");
    let energy = |r: &[f64]| 0.5 * m * l * l * r[2] * r[2] - m * g * l * r[1].cos();
    let e0 = energy(&csv.rows[0]);
    for r in &csv.rows {
        assert!((energy(r) - e0).abs() < 1e-9 * e0.abs(), "{r:?}");
    }
}

#[test]
fn dynamics_inputs_are_held_or_given_as_expressions() {
    let dir = Dir::new("dyn-in");
    // A torque T on the joint, not a listed parameter: an input, zero unless given.
    let text = PENDULUM.replace("[tree]", "[[forces]]\njoint = 1\nvalues = [\"T\"]\n\n[tree]");
    let model = dir.file("driven.toml", &text);
    let free = Csv::parse(&simulate_ok(&model, &["--set", "l=1", "--tf", "1"]));
    let (th, _) = rk4_pendulum(9.81, 1.2, 1.0, 1e-4);
    assert!((free.rows.last().unwrap()[1] - th).abs() < 1e-5);
    // A constant torque balancing gravity at θ = 1.2 keeps the pendulum there.
    let hold = format!("T={}", 0.7 * 9.81 * 1.2f64.sin());
    let held = Csv::parse(&simulate_ok(&model, &["--set", "l=1", "--set", &hold, "--tf", "1"]));
    assert!(held.rows.iter().all(|r| (r[1] - 1.2).abs() < 1e-9), "{:?}", held.rows.last());
    // Damping as an input expression: T = −c w with c = m l² (so θ'' = −g sin θ − θ').
    let damped = Csv::parse(&simulate_ok(&model, &["--set", "l=1", "--input", "T=-0.7*w", "--tf", "20"]));
    let i = damped.col("T");
    let last = damped.rows.last().unwrap();
    assert!(last[1].abs() < 1e-3, "{last:?}");
    for r in &damped.rows {
        assert!((r[i] + 0.7 * r[2]).abs() < 1e-12, "{r:?}");
    }
    let err = simulate_err(&model, &["--set", "l=1", "--input", "T=-k*w"]);
    assert!(err.contains("`k`") && err.contains("--input T=-k*w"), "{err}");
    let err = simulate_err(&model, &["--set", "l=1", "--input", "S=1"]);
    assert!(err.contains("`S`") && err.contains("generalized forces"), "{err}");
}

#[test]
fn dynamics_files_report_missing_values_and_plot() {
    let dir = Dir::new("dyn-bad");
    let model = dir.file("pendulum.toml", PENDULUM);
    // l has no value in the file.
    let err = simulate_err(&model, &[]);
    assert!(err.contains("no value for parameter `l`") && err.contains("pendulum.toml"), "{err}");
    let err = simulate_err(&model, &["--set", "l=1", "--set", "z=2"]);
    assert!(err.contains("`z`"), "{err}");
    let err = simulate_err(&model, &["--set", "l=1", "--law", "io_linearize"]);
    assert!(err.contains("control-system file"), "{err}");
    let bad = dir.file("bad.toml", &PENDULUM.replace("kind = \"revolute\"", "kind = \"hinge\""));
    let err = simulate_err(&bad, &[]);
    assert!(err.contains("hinge") && err.contains("bad.toml"), "{err}");
    let typo = dir.file("typo.toml", &PENDULUM.replace("points = 60", "pionts = 60"));
    assert!(simulate_err(&typo, &["--set", "l=1"]).contains("pionts"));
    let png = dir.path("p.png");
    let out = simulate_ok(
        &model,
        &["--set", "l=1", "--plot", png.to_str().unwrap(), "--out", dir.path("p.csv").to_str().unwrap()],
    );
    assert!(out.contains("p.png"), "{out}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}

#[test]
fn the_double_pendulum_example_conserves_energy() {
    let dir = Dir::new("dp");
    let csv_path = dir.path("dp.csv");
    let example = repo_file(&["docs", "examples", "double_pendulum.toml"]);
    simulate_ok(
        &example,
        &["--tf", "5", "--rtol", "1e-10", "--atol", "1e-12", "--out", csv_path.to_str().unwrap()],
    );
    let csv = Csv::read(&csv_path);
    assert_eq!(csv.names, ["t", "theta1", "theta2", "w1", "w2"]);
    let (m1, m2, l1, l2, g) = (1.0, 0.5, 1.0, 0.8, 9.81);
    // Point masses: the lower one at l1 (sin a, −cos a) + l2 (sin b, −cos b), b = θ1 + θ2.
    let energy = |r: &[f64]| {
        let (a, b, wa, wb) = (r[1], r[1] + r[2], r[3], r[3] + r[4]);
        let (vx, vy) = (l1 * wa * a.cos() + l2 * wb * b.cos(), l1 * wa * a.sin() + l2 * wb * b.sin());
        0.5 * m1 * (l1 * wa).powi(2) + 0.5 * m2 * (vx * vx + vy * vy)
            - m1 * g * l1 * a.cos()
            - m2 * g * (l1 * a.cos() + l2 * b.cos())
    };
    let e0 = energy(&csv.rows[0]);
    assert_eq!(&csv.rows[0][1..], [1.5, 0.5, 0.0, 0.0]);
    for r in &csv.rows {
        assert!((energy(r) - e0).abs() < 1e-7 * e0.abs(), "{r:?}");
    }
}

// ---------------------------------------------------------------- control-system files

fn vanderpol() -> PathBuf {
    repo_file(&["crates", "nlcontrol", "examples", "systems", "vanderpol.toml"])
}

const VDP_VALUES: [&str; 6] = ["--set", "omega=2", "--set", "xi=0.3", "--set", "mu=1.5"];

/// The Van der Pol drift term c = L_f² h = 2 ω ξ (1 − μ x1²) x2 − ω² x1 at the values above.
fn vdp_drift(x1: f64, x2: f64) -> f64 {
    let (omega, xi, mu) = (2.0, 0.3, 1.5);
    2.0 * omega * xi * (1.0 - mu * x1 * x1) * x2 - omega * omega * x1
}

#[test]
fn io_linearize_drives_the_van_der_pol_output_along_the_linear_error_dynamics() {
    let (a, b) = (0.8, -0.4);
    let mut args: Vec<&str> = VDP_VALUES.to_vec();
    let (sa, sb) = (format!("x1={a}"), format!("x2={b}"));
    args.extend(["--set", &sa, "--set", &sb, "--law", "io_linearize", "--poles", "-2,-3"]);
    args.extend(["--tf", "4", "--points", "40", "--rtol", "1e-11", "--atol", "1e-13"]);
    let csv = Csv::parse(&simulate_ok(&vanderpol(), &args));
    assert_eq!(csv.names, ["t", "x1", "x2", "y", "u"]);
    // e'' + 5 e' + 6 e = 0, e(0) = a, e'(0) = b: e = (3a + b) e^{−2t} − (2a + b) e^{−3t}.
    for r in &csv.rows {
        let t = r[0];
        let e = (3.0 * a + b) * (-2.0 * t).exp() - (2.0 * a + b) * (-3.0 * t).exp();
        assert!((r[1] - e).abs() < 1e-8, "{r:?} vs {e}");
        assert_eq!(r[3], r[1]);
        // u = v − c with v = −5 y' − 6 y.
        let u = -5.0 * r[2] - 6.0 * r[1] - vdp_drift(r[1], r[2]);
        assert!((r[4] - u).abs() < 1e-9 * (1.0 + u.abs()), "{r:?} vs u = {u}");
    }
    assert!(csv.rows.last().unwrap()[1].abs() < 1e-3);
}

#[test]
fn io_linearize_tracks_a_reference() {
    let (a, b) = (0.2, 0.0);
    let mut args: Vec<&str> = VDP_VALUES.to_vec();
    let sa = format!("x1={a}");
    args.extend(["--set", &sa, "--law", "io_linearize", "--poles=-1,-4", "--reference", "y=sin(t)"]);
    args.extend(["--tf", "5", "--points", "25", "--rtol", "1e-11", "--atol", "1e-13"]);
    let csv = Csv::parse(&simulate_ok(&vanderpol(), &args));
    assert_eq!(csv.names, ["t", "x1", "x2", "y", "y_ref", "u"]);
    // e = y − sin t: e'' + 5 e' + 4 e = 0, e(0) = a, e'(0) = b − 1.
    let (e0, de0) = (a, b - 1.0);
    let (c1, c4) = ((4.0 * e0 + de0) / 3.0, -(e0 + de0) / 3.0);
    for r in &csv.rows {
        let t = r[0];
        let e = c1 * (-t).exp() + c4 * (-4.0 * t).exp();
        assert!((r[1] - t.sin() - e).abs() < 1e-8, "{r:?} vs {e}");
        assert!((r[4] - t.sin()).abs() < 1e-15);
    }
}

#[test]
fn the_tracking_example_reads_law_poles_and_reference_from_its_table() {
    let example = repo_file(&["docs", "examples", "vanderpol_tracking.toml"]);
    let csv = Csv::parse(&simulate_ok(&example, &["--tf", "8", "--rtol", "1e-10", "--atol", "1e-12"]));
    let (iy, iref) = (csv.col("y"), csv.col("y_ref"));
    // e(0) = 1, e'(0) = −1: e = 2 e^{−2t} − e^{−3t}.
    for r in &csv.rows {
        let e = 2.0 * (-2.0 * r[0]).exp() - (-3.0 * r[0]).exp();
        assert!((r[iy] - r[iref] - e).abs() < 1e-7, "{r:?}");
    }
}

#[test]
fn open_loop_inputs_are_expressions_of_time_and_state() {
    let dir = Dir::new("open");
    let sys = dir.file(
        "lag.toml",
        "states = [\"x\"]\ninputs = [\"u\"]\noutputs = [\"y\"]\nconstants = [\"k\"]\n\
         full_f = [\"-k*x + u\"]\nh = [\"2*x\"]\n[simulate]\ntf = 3\npoints = 30\n\
         [simulate.parameters]\nk = 2\n[simulate.initial]\nx = 1\n",
    );
    let csv = Csv::parse(&simulate_ok(&sys, &["--input", "u=sin(t)", "--rtol", "1e-11", "--atol", "1e-13"]));
    assert_eq!(csv.names, ["t", "x", "y", "u"]);
    // x' = −2x + sin t, x(0) = 1: x = (6/5) e^{−2t} + (2 sin t − cos t)/5.
    for r in &csv.rows {
        let t = r[0];
        let x = 1.2 * (-2.0 * t).exp() + (2.0 * t.sin() - t.cos()) / 5.0;
        assert!((r[1] - x).abs() < 1e-9, "{r:?} vs {x}");
        assert!((r[2] - 2.0 * r[1]).abs() < 1e-14 && (r[3] - t.sin()).abs() < 1e-14);
    }
    // State feedback and a constant input; an input not given is zero.
    let fb = Csv::parse(&simulate_ok(&sys, &["--input", "u=-x", "--set", "k=1"]));
    let last = fb.rows.last().unwrap();
    assert!((last[1] - (-6.0f64).exp()).abs() < 1e-6, "{last:?}");
    let held = Csv::parse(&simulate_ok(&sys, &["--set", "u=2", "--set", "x=1"]));
    assert!(held.rows.iter().all(|r| (r[1] - 1.0).abs() < 1e-9 && r[3] == 2.0));
    let zero = Csv::parse(&simulate_ok(&sys, &[]));
    assert!((zero.rows.last().unwrap()[1] - (-6.0f64).exp()).abs() < 1e-6);
}

#[test]
fn control_mistakes_exit_2_with_one_line_naming_them() {
    let vdp = vanderpol();
    let with = |extra: &[&str]| {
        let mut v: Vec<&str> = VDP_VALUES.to_vec();
        v.extend_from_slice(&["--tf", "1"]);
        v.extend_from_slice(extra);
        simulate_err(&vdp, &v)
    };
    let err = with(&["--law", "lqr"]);
    assert!(err.contains("unknown control law `lqr` (known: io_linearize, adaptive_tracking, approximate_adaptive_tracking, adaptive_backstepping, approximate_adaptive_regulation)"), "{err}");
    let err = with(&["--law", "io_linearize", "--poles", "-2,3"]);
    assert!(err.contains("pole `3`"), "{err}");
    let err = with(&["--law", "io_linearize", "--poles", "-2"]);
    assert!(err.contains("poles of output y") && err.contains("1 entries, expected 2"), "{err}");
    let err = with(&["--law", "io_linearize", "--poles", "-2,-3", "--reference", "z=1"]);
    assert!(err.contains("`z` is not an output"), "{err}");
    let err = with(&["--law", "io_linearize", "--poles", "-2,-3", "--reference", "y=sin(w*t)"]);
    assert!(err.contains("`w`"), "{err}");
    let err = with(&["--input", "u=-x1-q"]);
    assert!(err.contains("unknown symbol `q`") && err.contains("--input u=-x1-q"), "{err}");
    let err = with(&["--input", "v=1"]);
    assert!(err.contains("`v` is not an input"), "{err}");
    let err = with(&["--poles", "-1,-2"]);
    assert!(err.contains("control law"), "{err}");
    let err = simulate_err(&vdp, &["--tf", "1", "--set", "omega=1", "--set", "xi=1"]);
    assert!(err.contains("no value for parameter `mu`"), "{err}");
}

#[test]
fn a_rank_loss_of_the_decoupling_matrix_stops_the_run_where_it_happens() {
    let dir = Dir::new("rank");
    // y = x2 with x2' = x1 u: D = x1 vanishes at the start.
    let sys = dir.file(
        "rank.toml",
        "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nf = [\"1\", \"0\"]\ng = [[\"0\"], [\"x1\"]]\nh = [\"x2\"]\n",
    );
    let err = simulate_err(&sys, &["--tf", "1", "--law", "io_linearize", "--poles", "-1", "--set", "x2=0.5"]);
    assert!(err.contains("simulation failed") && err.contains("rank 0"), "{err}");
    assert!(err.contains("t = 0") && err.contains("x1 = 0e0, x2 = 5e-1"), "{err}");
    // Away from x1 = 0 the law works: y = x2 decays as e^{−t}.
    let csv = Csv::parse(&simulate_ok(
        &sys,
        &["--tf", "0.5", "--law", "io_linearize", "--poles", "-1", "--set", "x1=1", "--set", "x2=0.5"],
    ));
    let last = csv.rows.last().unwrap();
    assert!((last[2] - 0.5 * (-0.5f64).exp()).abs() < 1e-6, "{last:?}");
}

#[test]
fn a_system_file_over_a_dynamics_model_closes_the_loop_through_the_torque() {
    let dir = Dir::new("sys-dyn");
    let text = PENDULUM.replace("[tree]", "[[forces]]\njoint = 1\nvalues = [\"T\"]\n\n[tree]");
    dir.file("driven.toml", &text);
    let sys = dir.file(
        "angle.toml",
        "dynamics = \"driven.toml\"\ninputs = [\"T\"]\noutputs = [\"angle\"]\nh = [\"theta\"]\n",
    );
    let values = ["--set", "m=0.7", "--set", "l=0.5", "--set", "g=9.81", "--set", "theta=1"];
    let mut args: Vec<&str> = values.to_vec();
    args.extend(["--law", "io_linearize", "--poles", "-2,-3", "--tf", "3", "--points", "30"]);
    args.extend(["--rtol", "1e-11", "--atol", "1e-13"]);
    let csv = Csv::parse(&simulate_ok(&sys, &args));
    assert_eq!(csv.names, ["t", "theta", "w", "angle", "T"]);
    let (m, l, g) = (0.7, 0.5, 9.81);
    for r in &csv.rows {
        let t = r[0];
        // e(0) = 1, e'(0) = 0: e = 3 e^{−2t} − 2 e^{−3t}.
        let e = 3.0 * (-2.0 * t).exp() - 2.0 * (-3.0 * t).exp();
        assert!((r[1] - e).abs() < 1e-8, "{r:?} vs {e}");
        // m l² θ'' = T − m g l sin θ with θ'' = v = −5 w − 6 θ.
        let torque = m * l * l * (-5.0 * r[2] - 6.0 * r[1]) + m * g * l * r[1].sin();
        assert!((r[4] - torque).abs() < 1e-9, "{r:?} vs T = {torque}");
    }
    // Open loop with the torque given as an expression of the state.
    let mut args: Vec<&str> = values.to_vec();
    args.extend(["--input", "T=-0.7*0.25*w", "--tf", "1"]);
    let csv = Csv::parse(&simulate_ok(&sys, &args));
    let i = csv.col("T");
    assert!(csv.rows.iter().all(|r| (r[i] + 0.175 * r[2]).abs() < 1e-12));
}

#[test]
fn negative_times_are_values_and_huge_grids_are_refused() {
    let file = repo_file(&["docs", "examples", "double_pendulum.toml"]);
    let out = simulate_ok(&file, &["--t0", "-1", "--tf", "-0.5", "--points", "2"]);
    let times: Vec<f64> =
        out.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(times, [-1.0, -0.75, -0.5]);
    let err = simulate_err(&file, &["--points", "100000000000000"]);
    assert!(err.contains("--points") && err.contains("10000000"), "{err}");
    let err = simulate_err(&file, &["--rtol", "abc"]);
    assert!(err.contains("--rtol"), "{err}");
}
