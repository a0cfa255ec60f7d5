//! `poincare simulate` and `poincare codegen` under the adaptive laws: the estimate columns, the
//! run against loops built here from the design functions and the JIT, the bearing file against
//! the magbear demo's run, and the bearing's generated C, Fortran, MEX, MATLAB and FMU closed
//! loops against `simulate`.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{poincare, repo};
use poincare_cas::{Expr, subs_all};
use poincare_jit::{ClosedLoop, CompiledModel};
use poincare_model::{ClosedLoopSpec, Method, OdeModel, OutputTimes, SolverOptions, simulate};
use poincare_nlcontrol::adaptive::{
    ApproximateOptions, TrackingLaw, TrackingOptions, adaptive_backstepping, adaptive_tracking,
    approximate_adaptive_tracking, real_poles,
};
use poincare_nlcontrol::{System, make_system};

/// `y'' = th x1² + u`, `y = x1`: in the strict-feedback form too. Its `[design]` table holds
/// the options of all three laws.
const SCALAR: &str = r#"
states = ["x1", "x2"]
inputs = ["u"]
outputs = ["y"]
parameters = ["th"]
full_f = ["x2", "th*x1^2 + u"]
h = ["x1"]

[design]
poles = [-1, -2]
observer_poles = [-4, -5]
gain = 5
step_gains = [1, 2]

[simulate]
tf = 4.0
rtol = 1e-10
atol = 1e-12
points = 40

[simulate.initial]
x1 = 0.5

[simulate.parameters]
th = 0.5

[simulate.reference]
y = "0.2*sin(t)"
"#;

const TF: f64 = 4.0;
const POINTS: usize = 40;

/// A scratch directory removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("poincare-adaptive-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
    fn file(&self, name: &str, text: &str) -> String {
        let path = self.0.join(name);
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Header and rows of a CSV text.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let names = lines.next().unwrap().split(',').map(|s| s.trim().to_string()).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect()).collect();
    (names, rows)
}

/// `poincare simulate ARGS`, which must succeed, as CSV.
fn simulate_csv(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let (code, out, err) = poincare(&[&["simulate"], args].concat());
    assert_eq!(code, 0, "{args:?}: {err}");
    csv(&out)
}

fn scalar_system() -> System {
    let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
    make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .output_names(&["y"])
        .parameters(&[th])
        .full_f(&[x2, th * x1.powi(2) + u])
        .h(&[x1])
        .build()
        .unwrap()
}

fn reference(t: Expr) -> Expr {
    Expr::float(0.2) * t.sin()
}

fn solver(rtol: f64, atol: f64, tf: f64, points: usize) -> SolverOptions {
    SolverOptions { rtol, atol, output: OutputTimes::linspace(0.0, tf, points), ..SolverOptions::default() }
}

/// The loop of a tracking law, assembled here as the magbear demo assembles its own.
fn tracking_spec(sys: &System, law: &TrackingLaw, t: Expr, params: &[(Expr, f64)]) -> ClosedLoopSpec {
    ClosedLoopSpec {
        time: t,
        states: sys.x().to_vec(),
        estimates: law.estimates.clone(),
        inputs: sys.u().to_vec(),
        parameters: params.to_vec(),
        plant: sys.rhs(),
        decoupling: law.decoupling.clone(),
        drift: law.drift.clone(),
        reference: law.reference.clone(),
        update: law.update.clone(),
    }
}

/// The largest deviation of `got` from `want` over the common columns `cols`, each relative to
/// the largest magnitude of its column in `want` (at least `floor`).
fn deviation(want: &[Vec<f64>], got: &[Vec<f64>], cols: std::ops::Range<usize>, floor: f64) -> f64 {
    assert_eq!(want.len(), got.len(), "row counts");
    let mut worst = 0.0f64;
    for c in cols {
        let scale = want.iter().fold(floor, |m, r| m.max(r[c].abs()));
        for (w, g) in want.iter().zip(got) {
            assert!((w[0] - g[0]).abs() <= 1e-12 * w[0].abs().max(1.0), "times {} vs {}", w[0], g[0]);
            worst = worst.max((w[c] - g[c]).abs() / scale);
        }
    }
    worst
}

#[test]
fn every_adaptive_law_records_its_estimates_and_matches_the_loop_built_from_its_design() {
    let dir = Scratch::new("laws");
    let file = dir.file("scalar.toml", SCALAR);
    let sys = scalar_system();
    let (t, th) = (Expr::symbol("t"), Expr::symbol("th"));
    let params = [(th, 0.5)];
    let opts = solver(1e-10, 1e-12, TF, POINTS);
    let yd = reference(t);

    // adaptive_tracking: one estimate of th, started at 0.1.
    let (names, rows) = simulate_csv(&[&file, "--law", "adaptive_tracking", "--set", "thetabar1=0.1"]);
    assert_eq!(names, ["t", "x1", "x2", "thetabar1", "y", "y_ref", "u"]);
    let at =
        adaptive_tracking(&sys, &real_poles(&[vec![-1.0, -2.0]]), 5.0.into(), TrackingOptions::default())
            .unwrap()
            .into_results();
    let spec = tracking_spec(&sys, &at.with_reference(&[yd], t).unwrap(), t, &params);
    let mut cl = ClosedLoop::new(&spec).unwrap();
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &[0.5, 0.0, 0.1], TF, &opts, None).unwrap();
    let want: Vec<Vec<f64>> =
        (0..tr.len()).map(|k| [&[tr.times()[k]], tr.state(k).unwrap()].concat()).collect();
    let dev = deviation(&want, &rows, 1..4, 1e-3);
    println!("adaptive_tracking: simulate vs the JIT loop of adaptive_tracking(): {dev:.2e}");
    assert!(dev < 1e-12, "{dev}");
    // The recorded reference and output.
    for r in &rows {
        assert!((r[5] - 0.2 * r[0].sin()).abs() < 1e-15 && r[4] == r[1], "{r:?}");
    }

    // approximate_adaptive_tracking: the estimate, then the observer states.
    let (names, rows) =
        simulate_csv(&[&file, "--law", "approximate_adaptive_tracking", "--set", "thetabar1=0.1"]);
    assert_eq!(names, ["t", "x1", "x2", "thetabar1", "ehat1_0", "ehat1_1", "y", "y_ref", "u"]);
    let ap = approximate_adaptive_tracking(
        &sys,
        &real_poles(&[vec![-1.0, -2.0]]),
        &real_poles(&[vec![-4.0, -5.0]]),
        5.0.into(),
        ApproximateOptions::default(),
    )
    .unwrap();
    let spec = tracking_spec(&sys, &ap.with_reference(&[yd], t).unwrap(), t, &params);
    let mut cl = ClosedLoop::new(&spec).unwrap();
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &[0.5, 0.0, 0.1, 0.0, 0.0], TF, &opts, None).unwrap();
    let want: Vec<Vec<f64>> =
        (0..tr.len()).map(|k| [&[tr.times()[k]], tr.state(k).unwrap()].concat()).collect();
    let dev = deviation(&want, &rows, 1..6, 1e-3);
    println!(
        "approximate_adaptive_tracking: simulate vs the JIT loop of approximate_adaptive_tracking(): {dev:.2e}"
    );
    assert!(dev < 1e-12, "{dev}");

    // adaptive_backstepping: one estimate per step; checked against u = α₂/β substituted into
    // a plain ODE (no least-norm solve).
    let (names, rows) = simulate_csv(&[&file, "--law", "adaptive_backstepping", "--set", "vartheta2_1=0.1"]);
    assert_eq!(names, ["t", "x1", "x2", "vartheta1_1", "vartheta2_1", "y", "y_ref", "u"]);
    let bs = adaptive_backstepping(&sys, &[1.0, 2.0], 5.0.into()).unwrap();
    let mut rules = Vec::new();
    let mut d = yd;
    for &s in &bs.y_desired {
        rules.push((s, d));
        d = d.diff(t);
    }
    let u = subs_all(&[bs.control], &rules)[0];
    let mut states = sys.x().to_vec();
    states.extend_from_slice(bs.estimates.as_slice());
    let mut rhs: Vec<Expr> = sys.rhs().iter().map(|f| f.subs(&[(sys.u()[0], u)])).collect();
    rhs.extend(subs_all(bs.update.as_slice(), &rules));
    let model = OdeModel::builder(t).states(&states, &rhs).parameter(th, Some(0.5)).build().unwrap();
    let mut ode = CompiledModel::new(&model, false).unwrap().bind(&[], &[0.5]).unwrap();
    let tr = simulate(&mut ode, Method::Dopri5, 0.0, &[0.5, 0.0, 0.0, 0.1], TF, &opts, None).unwrap();
    let want: Vec<Vec<f64>> =
        (0..tr.len()).map(|k| [&[tr.times()[k]], tr.state(k).unwrap()].concat()).collect();
    let dev = deviation(&want, &rows, 1..5, 1e-3);
    println!("adaptive_backstepping: simulate vs u = alpha/beta in a plain ODE: {dev:.2e}");
    assert!(dev < 1e-8, "{dev}");
    // The backstepping law tracks: |y − y_d| small at the end.
    let last = rows.last().unwrap();
    assert!((last[1] - 0.2 * TF.sin()).abs() < 0.05, "{last:?}");
}

#[test]
fn adaptive_mistakes_exit_2_with_one_line_naming_the_culprit() {
    let dir = Scratch::new("mistakes");
    let file = dir.file("scalar.toml", SCALAR);
    let bare = dir.file(
        "bare.toml",
        &SCALAR.replace(
            "[design]\npoles = [-1, -2]\nobserver_poles = [-4, -5]\ngain = 5\nstep_gains = [1, 2]\n",
            "",
        ),
    );
    let typed = dir.file("typed.toml", &SCALAR.replace("gain = 5", "gain = \"fast\""));
    let err = |args: &[&str]| {
        let (code, _, err) = poincare(&[&["simulate"], args].concat());
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let e = err(&[&file, "--law", "adaptive_trackin"]);
    assert!(
        e.contains("unknown control law `adaptive_trackin`") && e.contains("adaptive_backstepping"),
        "{e}"
    );
    let e = err(&[&bare, "--law", "adaptive_tracking"]);
    assert!(e.contains("`--poles`") && e.contains("adaptive_tracking needs the option `poles`"), "{e}");
    let e = err(&[&bare, "--law", "adaptive_tracking", "--poles", "-1,-2"]);
    assert!(e.contains("`--gain`"), "{e}");
    let e = err(&[&bare, "--law", "approximate_adaptive_tracking", "--poles", "-1,-2", "--gain", "1"]);
    assert!(e.contains("`--observer-poles`"), "{e}");
    let e = err(&[&bare, "--law", "adaptive_backstepping", "--gain", "1"]);
    assert!(e.contains("`--step-gains`"), "{e}");
    let e = err(&[&typed, "--law", "adaptive_tracking"]);
    assert!(e.contains("gain"), "{e}");
    let e = err(&[&file, "--law", "adaptive_tracking", "--gain", "fast"]);
    assert!(e.contains("`--gain`") && e.contains("`fast`"), "{e}");
    let e = err(&[&file, "--law", "adaptive_tracking", "--gain", "-1"]);
    assert!(e.contains("adaptive_tracking") && e.contains("not positive"), "{e}");
    let e = err(&[&file, "--law", "adaptive_tracking", "--poles", "-1,-2,-3"]);
    assert!(e.contains("poles"), "{e}");
    let e = err(&[&file, "--law", "adaptive_backstepping", "--step-gains", "1"]);
    assert!(e.contains("one per state"), "{e}");
    let e = err(&[&file, "--law", "adaptive_tracking", "--set", "thetabar9=1"]);
    assert!(e.contains("`thetabar9`") && e.contains("estimates: thetabar1"), "{e}");
    let e = err(&[&file, "--gain", "1"]);
    assert!(e.contains("--gain") && e.contains("control law"), "{e}");
    let strict =
        dir.file("strict.toml", &SCALAR.replace("\"x2\", \"th*x1^2 + u\"", "\"x2 + th*x2^2\", \"u\""));
    let e = err(&[&strict, "--law", "adaptive_backstepping"]);
    assert!(e.contains("strict-feedback") && e.contains("x2^2"), "{e}");
    // The law's options need a control-system file.
    let ode = dir.file("decay.toml", "[[state]]\nname = \"x\"\ninitial = 1.0\nrhs = \"-x\"\n");
    let e = err(&[&ode, "--tf", "1", "--gain", "1"]);
    assert!(e.contains("control-system file"), "{e}");
    let out = dir.0.join("gen").display().to_string();
    let (code, _, e) = poincare(&["codegen", "c", &ode, "-o", &out, "--step-gains", "1"]);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("`--step-gains`") && e.contains("control-system files"), "{e}");
}

/// The magbear demo's run rebuilt from the library exactly as `examples/magbear` builds it
/// (`design`, `closed_loop_spec`, `initial_state`, `simulate_bearing` with its defaults).
fn demo_run(tf: f64, tol: f64, points: Option<usize>) -> (Vec<String>, Vec<Vec<f64>>) {
    use poincare_nlcontrol::Generic;
    use poincare_nlcontrol::models::magbear;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    let system = magbear::system().unwrap();
    let poles = real_poles(&vec![vec![-1000.0; 3]; 5]);
    let opts =
        TrackingOptions { zero_test: Some(Box::new(Generic::default())), ..TrackingOptions::default() };
    let tracking = adaptive_tracking(&system, &poles, 1.0e4.into(), opts).unwrap().into_results();
    let t = Expr::symbol("t");
    let law = tracking.with_reference(&[Expr::zero(); 5], t).unwrap();
    let spec = tracking_spec(&system, &law, t, &[(Expr::symbol("p"), 1.0e4)]);
    let mut rng = StdRng::seed_from_u64(1);
    let mut x: Vec<f64> = (0..5).map(|_| rng.random_range(-1.0e-4..=1.0e-4)).collect();
    x.extend([0.0; 5]);
    x.extend(magbear::FLUX_EQ);
    x.extend(tracking.theta_values(&[1.0e4]).unwrap().iter().map(|t| 1.1 * t));
    let mut cl = ClosedLoop::new(&spec).unwrap();
    let mut so = SolverOptions { rtol: tol, atol: tol, ..SolverOptions::default() };
    if let Some(n) = points {
        so.output = OutputTimes::linspace(0.0, tf, n);
    }
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &x, tf, &so, None).unwrap();
    let mut names = vec!["t".to_string()];
    names.extend(tr.names().iter().cloned());
    (names, (0..tr.len()).map(|k| [&[tr.times()[k]], tr.state(k).unwrap()].concat()).collect())
}

fn bearing_file() -> String {
    repo("examples/magbear/systems/magbear.toml").display().to_string()
}

#[test]
fn the_bearing_file_reproduces_the_magbear_demo_run() {
    let (names, rows) = simulate_csv(&[&bearing_file()]);
    let (want_names, want) = demo_run(1.0, 1e-7, None);
    assert_eq!(names[..21], want_names[..], "states, then the estimates of p and p^2");
    assert_eq!(&names[19..21], ["thetabar1", "thetabar2"]);
    assert_eq!(rows.len(), want.len(), "the same steps");
    let dev = deviation(&want, &rows, 1..21, 0.0);
    println!("bearing file vs the demo's run over [0, 1] ({} steps): {dev:.2e}", rows.len());
    assert!(dev == 0.0, "the same system, law and steps give the same numbers: {dev}");
    // The demo's verdict: the gaps converge below 1e-6 m after 0.05 s.
    let after = rows
        .iter()
        .filter(|r| r[0] >= 0.05)
        .fold(0.0f64, |m, r| r[1..6].iter().fold(m, |m, v| m.max(v.abs())));
    assert!(after < 1e-6, "{after}");
}

/// The bearing file with `[simulate]` settings tight enough for a comparison across solvers:
/// `tf`, 50 intervals, rtol = atol = `tol`.
fn bearing_copy(dir: &Scratch, tf: f64, tol: f64) -> String {
    let text = std::fs::read_to_string(bearing_file()).unwrap();
    let text = text.replace(
        "tf = 1.0\nrtol = 1e-7\natol = 1e-7\n",
        &format!("tf = {tf:?}\nrtol = {tol:e}\natol = {tol:e}\npoints = 50\n"),
    );
    assert!(text.contains("points = 50"), "the [simulate] table of the bearing file changed");
    dir.file("magbear.toml", &text)
}

const CMP_TF: f64 = 0.02;
const CMP_TOL: f64 = 1e-10;

/// `simulate` of the comparison copy: t, the 18 states and the 2 estimates per row.
fn bearing_reference(file: &str) -> Vec<Vec<f64>> {
    let (names, rows) = simulate_csv(&[file]);
    assert_eq!(names[19..21], ["thetabar1", "thetabar2"]);
    rows.into_iter().map(|r| r[..21].to_vec()).collect()
}

fn codegen(target: &str, file: &str, out: &Path) {
    let (code, said, err) = poincare(&["codegen", target, file, "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{target}: {err}");
    assert!(said.contains("wrote"), "{said}");
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Deviations relative to each column's largest magnitude (the gaps end near 1e-11 m; their
/// scale is the initial 1e-4 m).
fn report(target: &str, want: &[Vec<f64>], got: &[Vec<f64>]) -> f64 {
    let dev = deviation(want, got, 1..21, 0.0);
    println!(
        "bearing closed loop, {target} vs simulate (51 times over [0, {CMP_TF}], tol {CMP_TOL:e}): {dev:.2e}"
    );
    dev
}

#[test]
fn the_bearing_closed_loop_in_c_and_fortran_matches_simulate() {
    let dir = Scratch::new("bearing-native");
    let file = bearing_copy(&dir, CMP_TF, CMP_TOL);
    let want = bearing_reference(&file);
    let mut c_rows = None;
    if poincare_testkit::tool("cc", "apt-get install gcc") {
        let out = dir.0.join("c");
        codegen("c", &file, &out);
        run(Command::new("cc")
            .args(["-O2", "-std=c99", "closed_loop.c", "-o", "closed_loop", "-lm"])
            .current_dir(&out));
        let text = run(Command::new(out.join("closed_loop")).arg("file=closed_loop.args").current_dir(&out));
        let (names, rows) = csv(&text);
        assert_eq!(names[19..21], ["thetabar1", "thetabar2"]);
        assert!(report("C", &want, &rows) < 5e-8);
        c_rows = Some(rows);
    }
    if poincare_testkit::tool("gfortran", "apt-get install gfortran") {
        let out = dir.0.join("f90");
        codegen("fortran", &file, &out);
        run(Command::new("gfortran").args(["-O2", "closed_loop.f90", "-o", "closed_loop"]).current_dir(&out));
        run(Command::new(out.join("closed_loop"))
            .args(["closed_loop.input", "closed_loop.csv"])
            .current_dir(&out));
        let (names, rows) = csv(&std::fs::read_to_string(out.join("closed_loop.csv")).unwrap());
        assert_eq!(names[19..21], ["thetabar1", "thetabar2"]);
        assert!(report("Fortran", &want, &rows) < 5e-8);
        if let Some(c) = &c_rows {
            // The same tapes, solve and driver in both languages.
            let dev = deviation(c, &rows, 1..21, 0.0);
            println!("bearing closed loop, Fortran vs C: {dev:.2e}");
            assert!(dev < 1e-12, "{dev}");
        }
    }
}

#[test]
fn the_bearing_closed_loop_as_mex_and_matlab_under_octave_ode45_matches_simulate() {
    let dir = Scratch::new("bearing-octave");
    let file = bearing_copy(&dir, CMP_TF, CMP_TOL);
    let want = bearing_reference(&file);
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let octave = |script: &str, cwd: &Path| {
        run(Command::new("octave-cli")
            .args(["--no-gui", "--quiet", "--no-window-system", "--eval", script])
            .env("POINCARE_NO_PLOT", "1")
            .current_dir(cwd));
    };
    let out = dir.0.join("m");
    codegen("matlab", &file, &out);
    octave("magbear_run", &out);
    let (_, rows) =
        csv(&format!("header\n{}", std::fs::read_to_string(out.join("magbear_traj.csv")).unwrap()));
    assert!(report("MATLAB (Octave ode45)", &want, &rows) < 1e-6);
    if poincare_testkit::tool("mkoctfile", "apt-get install liboctave-dev") {
        let out = dir.0.join("mex");
        codegen("mex", &file, &out);
        run(Command::new("mkoctfile").args(["--mex", "closed_loop_mex.c"]).current_dir(&out));
        octave(
            "closed_loop_values; opts = odeset('RelTol', rtol, 'AbsTol', atol); \
             [tt, zz] = ode45(@(t, z) closed_loop_mex(t, z, p), linspace(t0, tf, 51), z0, opts); \
             [dz, u] = closed_loop_mex(t0, z0, p); assert(numel(u) == 8 && numel(dz) == 20); \
             dlmwrite('mex_traj.csv', [tt, zz], 'precision', '%.17g');",
            &out,
        );
        let (_, rows) =
            csv(&format!("header\n{}", std::fs::read_to_string(out.join("mex_traj.csv")).unwrap()));
        assert!(report("MEX (Octave ode45)", &want, &rows) < 1e-6);
    }
}

#[test]
fn the_bearing_closed_loop_fmu_under_fmpy_matches_simulate() {
    let dir = Scratch::new("bearing-fmu");
    let file = bearing_copy(&dir, CMP_TF, CMP_TOL);
    let want = bearing_reference(&file);
    let out = dir.0.join("fmu");
    codegen("fmu", &file, &out);
    if !poincare_testkit::python_modules(&["fmpy"], "pip install fmpy") {
        return;
    }
    let mut names: Vec<String> = (1..=18).map(|i| format!("'x{i}'")).collect();
    names.extend(["'thetabar1'".into(), "'thetabar2'".into()]);
    let script = format!(
        "import sys\nfrom fmpy import simulate_fmu\nfrom fmpy.validation import validate_fmu\n\
         p = validate_fmu('closed_loop.fmu')\nprint('\\n'.join(p), file=sys.stderr)\n\
         r = simulate_fmu('closed_loop.fmu', stop_time={CMP_TF:?}, output_interval={:?}, \
         relative_tolerance={CMP_TOL:e}, output=[{}])\n\
         print('t')\nfor row in r:\n    print(','.join(repr(float(v)) for v in row))\nsys.exit(1 if p else 0)",
        CMP_TF / 50.0,
        names.join(", ")
    );
    let text = run(Command::new("python3").args(["-c", &script]).current_dir(&out));
    let (_, rows) = csv(&text);
    // FMPy may repeat the last time; compare at the 51 output times.
    let rows: Vec<Vec<f64>> = want
        .iter()
        .map(|w| {
            rows.iter()
                .find(|r| (r[0] - w[0]).abs() < 1e-12)
                .unwrap_or_else(|| panic!("no row at t = {}", w[0]))
                .clone()
        })
        .collect();
    assert!(report("FMU (FMPy CVode)", &want, &rows) < 1e-5);
}

#[test]
fn generated_fortran_and_mex_closed_loops_stop_at_a_rank_loss_naming_it() {
    let dir = Scratch::new("rank");
    // y = x2 with x2' = x1 u: D = x1 vanishes at the start.
    let file = dir.file(
        "rank.toml",
        "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nf = [\"1\", \"0\"]\ng = [[\"0\"], [\"x1\"]]\nh = [\"x2\"]\n\
         [simulate]\nlaw = \"io_linearize\"\npoles = [-1]\ntf = 1.0\n[simulate.initial]\nx2 = 0.5\n",
    );
    if poincare_testkit::tool("gfortran", "apt-get install gfortran") {
        let out = dir.0.join("f90");
        codegen("fortran", &file, &out);
        run(Command::new("gfortran").args(["-O2", "closed_loop.f90", "-o", "closed_loop"]).current_dir(&out));
        let res = Command::new(out.join("closed_loop"))
            .args(["closed_loop.input", "closed_loop.csv"])
            .current_dir(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(3), "{err}");
        assert!(err.contains("rank loss") && err.contains("at t = 0.0"), "{err}");
        assert!(err.contains("5.00000000000000000E-001"), "the state is named: {err}");
    }
    if poincare_testkit::tool("octave-cli", "apt-get install octave")
        && poincare_testkit::tool("mkoctfile", "apt-get install liboctave-dev")
    {
        let out = dir.0.join("mex");
        codegen("mex", &file, &out);
        run(Command::new("mkoctfile").args(["--mex", "closed_loop_mex.c"]).current_dir(&out));
        let text = run(Command::new("octave-cli")
            .args([
                "--no-gui",
                "--quiet",
                "--no-window-system",
                "--eval",
                "closed_loop_values; try, closed_loop_mex(0, z0, p); disp('no error'); \
                 catch e, disp(e.identifier); disp(e.message); end; \
                 [dz, u] = closed_loop_mex(0, [1; 0.5], p); printf('%.17g %.17g %.17g\\n', dz(1), dz(2), u(1));",
            ])
            .current_dir(&out));
        assert!(
            text.contains("poincare:rank_loss") && text.contains("rank loss") && text.contains("t = 0"),
            "{text}"
        );
        // Away from x1 = 0: x2' = x1 u = -x2 (pole -1), u = -0.5.
        let last: Vec<f64> =
            text.lines().last().unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
        assert_eq!(last, [1.0, -0.5, -0.5], "{text}");
    }
}

#[test]
fn each_adaptive_law_goes_to_c_and_fortran_with_its_estimates() {
    let dir = Scratch::new("laws-native");
    let file = dir.file("scalar.toml", SCALAR);
    let cases = [
        ("adaptive_tracking", "thetabar1=0.1", 4),
        ("approximate_adaptive_tracking", "thetabar1=0.1", 6),
        ("adaptive_backstepping", "vartheta2_1=0.1", 5),
    ];
    for (law, set, columns) in cases {
        let (names, want) = simulate_csv(&[&file, "--law", law, "--set", set]);
        let want: Vec<Vec<f64>> = want.into_iter().map(|r| r[..columns].to_vec()).collect();
        let flags = ["--law", law, "--set", set];
        if poincare_testkit::tool("cc", "apt-get install gcc") {
            let out = dir.0.join(format!("c-{law}"));
            let (code, _, err) =
                poincare(&[&["codegen", "c", &file, "-o", out.to_str().unwrap()], &flags[..]].concat());
            assert_eq!(code, 0, "{err}");
            run(Command::new("cc")
                .args(["-O2", "-std=c99", "closed_loop.c", "-o", "closed_loop", "-lm"])
                .current_dir(&out));
            let text =
                run(Command::new(out.join("closed_loop")).arg("file=closed_loop.args").current_dir(&out));
            let (got_names, rows) = csv(&text);
            assert_eq!(got_names[..], names[..columns], "{law}");
            let dev = deviation(&want, &rows, 1..columns, 1e-3);
            println!("{law}: C vs simulate (41 times over [0, 4], rtol 1e-10): {dev:.2e}");
            assert!(dev < 1e-9, "{law}: {dev}");
        }
        if poincare_testkit::tool("gfortran", "apt-get install gfortran") {
            let out = dir.0.join(format!("f90-{law}"));
            let (code, _, err) =
                poincare(&[&["codegen", "fortran", &file, "-o", out.to_str().unwrap()], &flags[..]].concat());
            assert_eq!(code, 0, "{err}");
            run(Command::new("gfortran")
                .args(["-O2", "closed_loop.f90", "-o", "closed_loop"])
                .current_dir(&out));
            run(Command::new(out.join("closed_loop"))
                .args(["closed_loop.input", "out.csv"])
                .current_dir(&out));
            let (got_names, rows) = csv(&std::fs::read_to_string(out.join("out.csv")).unwrap());
            assert_eq!(got_names[..], names[..columns], "{law}");
            let dev = deviation(&want, &rows, 1..columns, 1e-3);
            println!("{law}: Fortran vs simulate (41 times over [0, 4], rtol 1e-10): {dev:.2e}");
            assert!(dev < 1e-9, "{law}: {dev}");
        }
    }
}
