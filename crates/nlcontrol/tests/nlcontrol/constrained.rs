//! Control systems from constrained models (closed loops, rolling), reduced to independent
//! quasi-velocities: the five-bar parallel arm's end point input–output linearized and
//! tracking a circle with its loop closed, and the rolling disk (the unicycle), whose
//! decoupling matrix for the contact point is singular (no static feedback linearizes it)
//! tracked after dynamic extension.

use std::path::PathBuf;

use poincare_cas::{Expr, Tape, parse};

use poincare_model::{
    InterpretedClosedLoop, Method, NamedValue, OdeSystem, SolverOptions, ValueSource, simulate,
};
use poincare_nlcontrol::{
    ControlLaw, DesignOptions, DynamicsSpec, Generic, LawOptions, LoopRequest, SystemFile, SystemLoop,
    closed_loop, dynamic_extension, loop_from_file, system_from_model_file,
};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../multibody/models/loops")
}

fn real(p: &[f64]) -> Vec<Vec<nalgebra::Complex<f64>>> {
    p.chunks(2).map(|c| c.iter().map(|&x| nalgebra::Complex::new(x, 0.0)).collect()).collect()
}

/// Evaluates `exprs` over `names` at `values`.
fn eval(exprs: &[Expr], names: &[Expr], values: &[f64]) -> Vec<f64> {
    let tape = Tape::compile(exprs, names).unwrap();
    let (mut scratch, mut out) = (vec![0.0; tape.scratch_len()], vec![0.0; exprs.len()]);
    tape.eval(values, &mut scratch, &mut out).unwrap();
    out
}

#[test]
fn the_five_bar_end_point_tracks_a_circle_with_its_loop_closed() {
    let text = format!(
        r#"dynamics = "{}"
inputs = ["T1", "T3"]
h = ["-d/2 + l1*cos(theta1) + l2*cos(theta1 + theta2)", "l1*sin(theta1) + l2*sin(theta1 + theta2)"]
"#,
        models().join("five_bar.toml").display()
    );
    let file = SystemFile::from_toml(&text).unwrap();
    let sys = file.system().unwrap();
    // States: the four angles and the two independent rates (w1, w2).
    assert_eq!(sys.n(), 6);
    let d = sys.decoupling(&Generic::default()).unwrap();
    assert_eq!((d.r.as_slice(), d.rank), ([2, 2].as_slice(), 2));
    let refs = [parse("0.1*cos(2*t)").unwrap(), parse("0.45 + 0.1*sin(2*t)").unwrap()];
    let values = [("d", 0.4), ("l1", 0.3), ("l2", 0.4), ("m1", 0.5), ("m2", 0.4), ("g", 9.81)];
    let mut given: Vec<NamedValue> =
        values.iter().map(|(n, v)| NamedValue::new(*n, *v, ValueSource::Parameters)).collect();
    // The cranks are held, the distal angles are guesses: the loop closes from them.
    given.push(NamedValue::new("theta1", 2.0, ValueSource::Initial));
    given.push(NamedValue::new("theta3", 1.1, ValueSource::Initial));
    given.push(NamedValue::new("theta2", -1.2, ValueSource::Guess));
    given.push(NamedValue::new("theta4", 1.2, ValueSource::Guess));
    let request = LoopRequest {
        law: Some(ControlLaw::IoLinearize),
        options: LawOptions { poles: Some(real(&[-10.0, -10.0, -10.0, -10.0])), ..LawOptions::default() },
        values: given,
        references: vec![("y1".into(), refs[0]), ("y2".into(), refs[1])],
        ..LoopRequest::default()
    };
    let SystemLoop::Closed(run) = loop_from_file(&file, &request).unwrap().run else { panic!("open loop") };
    let [th1, th2, th3, th4, d, l1, l2] =
        ["theta1", "theta2", "theta3", "theta4", "d", "l1", "l2"].map(Expr::symbol);
    // The distance between the two distal tips: zero on the closed loop.
    let gap = [
        (-d / 2 + l1 * th1.cos() + l2 * (th1 + th2).cos())
            - (d / 2 + l1 * th3.cos() + l2 * (th3 + th4).cos()),
        (l1 * th1.sin() + l2 * (th1 + th2).sin()) - (l1 * th3.sin() + l2 * (th3 + th4).sin()),
    ];
    let names = [th1, th2, th3, th4, d, l1, l2];
    let at = |z: &[f64]| {
        let mut v = z[..4].to_vec();
        v.extend([0.4, 0.3, 0.4]);
        eval(&gap, &names, &v).iter().fold(0.0f64, |m, x| m.max(x.abs()))
    };
    assert!(at(&run.z0) < 1e-12, "the initial state does not close the loop: {}", at(&run.z0));
    assert_eq!(run.z0[0], 2.0);
    let mut cl = InterpretedClosedLoop::new(&run.design.spec).unwrap();
    let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &run.z0, 4.0, &opts, None).unwrap();
    let h: Vec<Expr> = sys.h().to_vec();
    let mut worst_gap = 0.0f64;
    let mut worst_track = 0.0f64;
    for (k, tk) in tr.times().iter().enumerate() {
        let z = tr.state(k).unwrap();
        worst_gap = worst_gap.max(at(z));
        if *tk > 2.0 {
            let mut v = z[..6].to_vec();
            v.extend([0.4, 0.3, 0.4]);
            let mut names: Vec<Expr> = sys.x().to_vec();
            names.extend([d, l1, l2]);
            let y = eval(&h, &names, &v);
            let yd = [0.1 * (2.0 * tk).cos(), 0.45 + 0.1 * (2.0 * tk).sin()];
            worst_track = worst_track.max((y[0] - yd[0]).abs()).max((y[1] - yd[1]).abs());
        }
    }
    eprintln!("five-bar: loop gap {worst_gap:e}, tracking error after 2 s {worst_track:e}");
    assert!(worst_gap < 1e-8, "the loop opened: {worst_gap}");
    assert!(worst_track < 1e-6, "tracking error {worst_track}");
}

#[test]
fn the_rolling_disk_is_not_static_feedback_linearizable_but_tracks_after_dynamic_extension() {
    let spec = DynamicsSpec {
        outputs: vec![Expr::symbol("x"), Expr::symbol("y")],
        inputs: vec![Expr::symbol("T"), Expr::symbol("Ts")],
        ignore: vec![Expr::symbol("phi")],
        ..DynamicsSpec::default()
    };
    let sys = system_from_model_file(&models().join("rolling_disk.toml"), &spec).unwrap();
    let names: Vec<String> = sys.x().iter().map(Expr::to_string).collect();
    // The independent quasi-velocities are the heading rate and the speed u (= R wphi).
    assert_eq!(names, ["psi", "x", "y", "wpsi", "u"]);
    // Both outputs have relative degree 2, but their decoupling matrix has rank 1: the
    // contact point cannot be driven sideways by a static feedback.
    let zt = Generic::default();
    let d = sys.decoupling(&zt).unwrap();
    assert_eq!((d.r.as_slice(), d.rank), ([2, 2].as_slice(), 1));
    let mut static_options = DesignOptions::default();
    static_options.adaptive.poles = real(&[-1.0, -2.0, -1.0, -2.0]);
    let err =
        closed_loop(&sys, ControlLaw::IoLinearize, &static_options, &[], Expr::symbol("t"), &[]).unwrap_err();
    assert!(err.to_string().contains("generic rank 1 for 2 outputs"), "{err}");
    // One integrator on the drive torque makes it full rank.
    let ext = dynamic_extension(&sys, &zt).unwrap();
    assert_eq!(ext.added_states.len(), 1);
    assert_eq!(ext.r, [3, 3]);
    let t = Expr::symbol("t");
    let refs = [parse("2*cos(0.5*t)").unwrap(), parse("2*sin(0.5*t)").unwrap()];
    let mut options = DesignOptions::default();
    options.adaptive.poles = [[-2.0, -3.0, -4.0]; 2]
        .iter()
        .map(|p| p.iter().map(|&x| nalgebra::Complex::new(x, 0.0)).collect())
        .collect();
    let params = [
        (Expr::symbol("m"), 2.0),
        (Expr::symbol("R"), 0.3),
        (Expr::symbol("I1"), 0.045),
        (Expr::symbol("I2"), 0.09),
    ];
    let used: Vec<(Expr, f64)> = params
        .iter()
        .copied()
        .filter(|(s, _)| ext.extended.constants().contains(s) || ext.extended.theta().contains(s))
        .collect();
    let design = closed_loop(&ext.extended, ControlLaw::IoLinearize, &options, &refs, t, &used).unwrap();
    let mut cl = InterpretedClosedLoop::new(&design.spec).unwrap();
    // Start off the circle, rolling (the extended decoupling matrix is singular at rest):
    // (psi, x, y, wpsi, u, zeta) with the drive torque's integrator at 0.
    let z0 = design.initial_state(&[0.3, 1.5, -0.5, 0.0, 1.2, 0.0], &[]).unwrap();
    let opts = SolverOptions { rtol: 1e-9, atol: 1e-11, ..SolverOptions::default() };
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &z0, 20.0, &opts, None).unwrap();
    let (tf, z) = tr.last().unwrap();
    let err = ((z[1] - 2.0 * (0.5 * tf).cos()).powi(2) + (z[2] - 2.0 * (0.5 * tf).sin()).powi(2)).sqrt();
    eprintln!("rolling disk after dynamic extension: tracking error at t = {tf}: {err:e}");
    assert!(err < 1e-6, "tracking error {err}");
    assert_eq!(cl.dim(), 6);
}
