//! `poincare control …` end to end on the system files of `crates/nlcontrol/examples/systems`
//! and on small systems with uncertain parameters written here (the adaptive designs).
//!
//! These tests need the `control` subcommand wired into `main.rs`.

use std::path::PathBuf;

use poincare_cas::Expr;
use poincare_nlcontrol::adaptive::{
    AdaptiveBackstepping, AdaptiveTracking, TrackingOptions, adaptive_backstepping, adaptive_tracking,
    real_poles,
};
use poincare_nlcontrol::{Analysis, System, SystemFile};

use crate::common;

use crate::common::poincare;
use common::Rng;

fn system_file(name: &str) -> String {
    let p: PathBuf =
        [env!("CARGO_MANIFEST_DIR"), "..", "nlcontrol", "examples", "systems", name].iter().collect();
    p.display().to_string()
}

fn temp_file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("poincare-control-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn analyze_van_der_pol() {
    let (code, out, err) = poincare(&["control", "analyze", &system_file("vanderpol.toml")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("relative degrees: y = 2 (zero test: generic)"), "{out}");
    assert!(out.contains("decoupling matrix: rank 1 for 1 outputs"), "{out}");
    assert!(out.contains("controllable: yes"), "{out}");
    assert!(out.contains("feedback linearizable: yes"), "{out}");
    assert!(out.contains("zero dynamics: 0 states"), "{out}");
}

#[test]
fn analyze_vehicle_has_three_dimensional_zero_dynamics() {
    let (code, out, err) = poincare(&["control", "analyze", &system_file("vehicle.toml"), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"degrees\": [\n      1,\n      1\n    ]"), "{out}");
    let (code, out, _) = poincare(&["control", "analyze", &system_file("vehicle.toml")]);
    assert_eq!(code, 0);
    assert!(out.contains("zero dynamics: 3 states (eta = delta, wdel, vy)"), "{out}");
}

#[test]
fn design_writes_json_with_plain_expressions() {
    let (code, out, err) =
        poincare(&["control", "design", &system_file("vanderpol.toml"), "--method", "io_linearize"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"method\": \"io_linearize\""), "{out}");
    assert!(out.contains("\"kind\": \"io_linearization\""), "{out}");
    assert!(out.contains("\"v\": [\n      \"v1\"\n    ]"), "{out}");
    let (code, out, err) = poincare(&[
        "control",
        "design",
        &system_file("vehicle.toml"),
        "--method",
        "local_zero_dynamics",
        "--order",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"order\": 2"), "{out}");
    let (code, out, err) =
        poincare(&["control", "design", &system_file("singular.toml"), "--method", "singh"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"y2_d2 - y1_d2\"") || out.contains("\"-y1_d2 + y2_d2\""), "{out}");
}

#[test]
fn methods_lists_the_design_plugins() {
    let (code, out, _) = poincare(&["control", "methods"]);
    assert_eq!(code, 0);
    for m in
        ["io_linearize", "singh", "hirschorn", "local_zero_dynamics", "state_linearize", "dynamic_extension"]
    {
        assert!(out.lines().any(|l| l.starts_with(m)), "{m} missing:\n{out}");
    }
}

#[test]
fn bad_input_is_one_line_with_exit_code_2() {
    let (code, _, err) =
        poincare(&["control", "design", &system_file("singular.toml"), "--method", "io_linearize"]);
    assert_eq!(code, 2);
    assert!(err.contains("decoupling matrix is singular") && err.contains("singh"), "{err}");
    assert_eq!(err.lines().count(), 1);
    let (code, _, err) = poincare(&["control", "design", &system_file("vanderpol.toml"), "--method", "nope"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown design method `nope` (known: adaptive_backstepping, adaptive_tracking, "),
        "{err}"
    );
    let f = temp_file(
        "unknown.toml",
        "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"-k*x + u\"]\nh = [\"x\"]\n",
    );
    let (code, _, err) = poincare(&["control", "analyze", &f]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown symbol `k` in full_f[0]") || err.contains("unknown symbol `k` in f[0]"),
        "{err}"
    );
    let f =
        temp_file("affine.toml", "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"x*u^2\"]\nh = [\"x\"]\n");
    let (code, _, err) = poincare(&["control", "analyze", &f]);
    assert_eq!(code, 2);
    assert!(err.contains("not affine in input `u`"), "{err}");
    let (code, _, err) = poincare(&["control", "analyze", "/nonexistent/system.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/system.toml"), "{err}");
}

// ---- Adaptive designs ------------------------------------------------------------------------

/// Two outputs, relative degrees (2, 1), unknowns `a`, `b` entering only the highest
/// derivatives (exact matching), `D` depending on `b`.
const TWO_OUTPUTS: &str = r#"
states = ["x1", "x2", "x3"]
inputs = ["u1", "u2"]
outputs = ["p", "q"]
parameters = ["a", "b"]
full_f = ["x2", "a*x1^2 + b*sin(x3) + (2 + cos(x1))*u1 + x3*u2", "a*x2 + (3 + b*x1^2)*u2"]
h = ["x1", "x3"]
"#;

fn system_of(text: &str) -> System {
    SystemFile::from_toml(text).unwrap().system().unwrap()
}

fn design_json(file: &str, args: &[&str]) -> Analysis {
    let mut all = vec!["control", "design", file];
    all.extend_from_slice(args);
    let (code, out, err) = poincare(&all);
    assert_eq!(code, 0, "{err}");
    let (method, result) = Analysis::from_design_json(&out).unwrap();
    assert_eq!(method, args[1]);
    result
}

fn tracking_of(a: Analysis) -> AdaptiveTracking {
    match a {
        Analysis::AdaptiveTracking(at) => *at,
        other => panic!("not adaptive tracking: {other:?}"),
    }
}

/// A random point over the symbols of the design: states, estimates, references, inputs.
fn random_point(rng: &mut Rng, at: &AdaptiveTracking, sys: &System) -> Vec<(Expr, f64)> {
    let mut syms: Vec<Expr> = sys.x().to_vec();
    syms.extend_from_slice(&at.estimates);
    syms.extend(at.y_desired.iter().flatten());
    syms.iter().map(|&s| (s, rng.uniform(-1.0, 1.0))).collect()
}

#[test]
fn adaptive_tracking_from_the_command_line_equals_the_library() {
    let file = temp_file("two_outputs.toml", TWO_OUTPUTS);
    let at = tracking_of(design_json(
        &file,
        &["--method", "adaptive_tracking", "--poles", "-1,-2;-3", "--gain", "100,50"],
    ));
    let sys = system_of(TWO_OUTPUTS);
    let direct = adaptive_tracking(
        &sys,
        &real_poles(&[vec![-1.0, -2.0], vec![-3.0]]),
        vec![100.0, 50.0].into(),
        TrackingOptions::default(),
    )
    .unwrap()
    .into_results();
    let (law, want) = (at.law.as_ref().unwrap(), direct.law.as_ref().unwrap());
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..20 {
        let mut pt = random_point(&mut rng, &direct, &sys);
        for (got, exp) in law.iter().zip(want) {
            let (g, e) = (got.eval(&pt).unwrap(), exp.eval(&pt).unwrap());
            assert!((g - e).abs() <= 1e-12 * e.abs().max(1.0), "law {g} vs {e}");
        }
        pt.extend(sys.u().iter().map(|&u| (u, rng.uniform(-1.0, 1.0))));
        for (got, exp) in at.update.iter().zip(&direct.update) {
            let (g, e) = (got.eval(&pt).unwrap(), exp.eval(&pt).unwrap());
            assert!((g - e).abs() <= 1e-12 * e.abs().max(1.0), "update {g} vs {e}");
        }
    }
    // The same poles as one list, split over the outputs by their relative degrees.
    let flat = tracking_of(design_json(
        &file,
        &["--method", "adaptive_tracking", "--poles", "-1,-2,-3", "--gain", "100,50"],
    ));
    assert_eq!(flat, at);
}

/// `V = ½ Σ E_iᵀ P_i E_i + ½ θ̃ᵀ Γ⁻¹ θ̃` along the true closed loop, with `E'` computed here from
/// the plant: `V' = −½ Σ |E_i|² ≤ 0` when the parameters enter only the highest derivatives.
#[test]
fn adaptive_tracking_update_law_makes_the_lyapunov_function_decrease() {
    let file = temp_file("two_outputs_v.toml", TWO_OUTPUTS);
    let gamma = [100.0, 50.0];
    let at = tracking_of(design_json(
        &file,
        &["--method", "adaptive_tracking", "--poles", "-1+1i,-1-1i;-3", "--gain", "100,50"],
    ));
    let sys = system_of(TWO_OUTPUTS);
    let [a, b] = ["a", "b"].map(Expr::symbol);
    assert_eq!(at.theta, vec![a, b]);
    // P_i solves AᵀP + PA = −I for the companion matrix of (s + 1 ∓ i) = s² + 2s + 2 and s + 3.
    let companions = [vec![vec![0.0, 1.0], vec![-2.0, -2.0]], vec![vec![-3.0]]];
    for (p, a_mat) in at.lyapunov.iter().zip(&companions) {
        let r = p.len();
        for i in 0..r {
            for j in 0..r {
                let s: f64 = (0..r).map(|k| a_mat[k][i] * p[k][j] + p[i][k] * a_mat[k][j]).sum();
                let want = if i == j { -1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-12, "Lyapunov residual at ({i}, {j}): {s}");
            }
        }
    }
    // Output derivatives of the plant, by differentiation along f (no input below r_i).
    let f = sys.f();
    let lie = |e: Expr| Expr::add_all(sys.x().iter().zip(f).map(|(&xi, &fi)| e.diff(xi) * fi));
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let law = at.law.as_ref().unwrap();
    for _ in 0..25 {
        let truth = [(a, rng.uniform(-2.0, 2.0)), (b, rng.uniform(-2.0, 2.0))];
        let mut pt = random_point(&mut rng, &at, &sys);
        let u: Vec<f64> = law.iter().map(|l| l.eval(&pt).unwrap()).collect();
        pt.extend(sys.u().iter().copied().zip(u.iter().copied()));
        let mut with_truth = pt.clone();
        with_truth.extend_from_slice(&truth);
        let rhs: Vec<f64> = sys.rhs().iter().map(|e| e.eval(&with_truth).unwrap()).collect();
        let (mut v_dot, mut e_norm2) = (0.0, 0.0);
        for (i, (&h, yd)) in sys.h().iter().zip(&at.y_desired).enumerate() {
            let r = at.r[i];
            let mut y = vec![h];
            for j in 1..r {
                y.push(lie(y[j - 1]));
            }
            let val = |e: Expr| e.eval(&pt).unwrap();
            let e: Vec<f64> = (0..r).map(|j| val(y[j]) - val(yd[j])).collect();
            let e_dot: Vec<f64> = (0..r)
                .map(|j| {
                    let grad: f64 = sys.x().iter().zip(&rhs).map(|(&xk, &fk)| val(y[j].diff(xk)) * fk).sum();
                    grad - val(yd[j + 1])
                })
                .collect();
            let p = &at.lyapunov[i];
            for j in 0..r {
                for k in 0..r {
                    v_dot += e[j] * p[j][k] * e_dot[k];
                }
            }
            e_norm2 += e.iter().map(|v| v * v).sum::<f64>();
        }
        for (k, (&est, upd)) in at.estimates.iter().zip(&at.update).enumerate() {
            let est_val = pt.iter().find(|(s, _)| *s == est).unwrap().1;
            v_dot -= (truth[k].1 - est_val) * upd.eval(&pt).unwrap() / gamma[k];
        }
        assert!(v_dot <= 1e-9, "V' = {v_dot} > 0");
        assert!(
            (v_dot + 0.5 * e_norm2).abs() < 1e-9 * e_norm2.max(1.0),
            "V' = {v_dot}, −½|E|² = {}",
            -0.5 * e_norm2
        );
    }
}

#[test]
fn approximate_tracking_and_backstepping_from_the_command_line() {
    let text = "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
                full_f = [\"x2 + x1*x2*u\", \"th*x1 + u\"]\nh = [\"x1\"]\n";
    let file = temp_file("approx.toml", text);
    let a = design_json(
        &file,
        &[
            "--method",
            "approximate_adaptive_tracking",
            "--poles",
            "-1,-2",
            "--observer-poles",
            "-4,-5",
            "--gain",
            "2",
        ],
    );
    let Analysis::ApproximateAdaptiveTracking(d) = a else { panic!("{a:?}") };
    assert_eq!(d.tracking.r, vec![2]);
    assert_eq!(d.neglected.len(), 1);
    assert_eq!(d.observer_gains, vec![vec![20.0, 9.0]]);
    let (code, _, err) = poincare(&[
        "control",
        "design",
        &file,
        "--method",
        "approximate_adaptive_tracking",
        "--poles",
        "-1,-2",
        "--gain",
        "2",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--observer-poles") && err.contains("observer_poles"), "{err}");

    let text = "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
                full_f = [\"x2 + th*x1^2\", \"u\"]\nh = [\"x1\"]\n";
    let file = temp_file("strict.toml", text);
    let a = design_json(&file, &["--method", "adaptive_backstepping", "--step-gains", "1,2", "--gain", "3"]);
    let Analysis::AdaptiveBackstepping(bs) = a else { panic!("{a:?}") };
    let direct: AdaptiveBackstepping =
        adaptive_backstepping(&system_of(text), &[1.0, 2.0], 3.0.into()).unwrap();
    let mut rng = Rng(7);
    let mut syms: Vec<Expr> = vec![Expr::symbol("x1"), Expr::symbol("x2")];
    syms.extend_from_slice(direct.estimates.as_slice());
    syms.extend_from_slice(&direct.y_desired);
    for _ in 0..10 {
        let pt: Vec<(Expr, f64)> = syms.iter().map(|&s| (s, rng.uniform(-1.0, 1.0))).collect();
        let (g, e) = (bs.control.eval(&pt).unwrap(), direct.control.eval(&pt).unwrap());
        assert!((g - e).abs() <= 1e-12 * e.abs().max(1.0), "{g} vs {e}");
    }
}

#[test]
fn methods_lists_the_adaptive_designs() {
    let (code, out, _) = poincare(&["control", "methods"]);
    assert_eq!(code, 0);
    for m in ["adaptive_tracking", "approximate_adaptive_tracking", "adaptive_backstepping"] {
        let line = out.lines().find(|l| l.split_whitespace().next() == Some(m));
        assert!(line.is_some_and(|l| l.len() > m.len() + 10), "{m} missing or undescribed:\n{out}");
    }
}

#[test]
fn adaptive_bad_input_is_one_line_with_exit_code_2() {
    let tracking = ["--method", "adaptive_tracking"];
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec!["control", "design", file];
        args.extend_from_slice(&tracking);
        args.extend_from_slice(extra);
        let (code, _, err) = poincare(&args);
        assert_eq!(code, 2, "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let scalar = temp_file(
        "scalar.toml",
        "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
         full_f = [\"x2\", \"th*x1^2 + u\"]\nh = [\"x1\"]\n",
    );
    let err = run(&system_file("vanderpol.toml"), &["--poles", "-1,-2", "--gain", "1"]);
    assert!(err.contains("declares no uncertain parameters"), "{err}");
    let nonpoly = temp_file(
        "nonpoly.toml",
        "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
         full_f = [\"x2\", \"sin(th*x1) + u\"]\nh = [\"x1\"]\n",
    );
    let err = run(&nonpoly, &["--poles", "-1,-2", "--gain", "1"]);
    assert!(err.contains("`th`") && err.contains("sin(th*x1)") && err.contains("polynomially"), "{err}");
    let err = run(&scalar, &["--gain", "1"]);
    assert!(err.contains("--poles") && err.contains("needs the option `poles`"), "{err}");
    let err = run(&scalar, &["--poles", "-1,-2"]);
    assert!(err.contains("--gain"), "{err}");
    let err = run(&scalar, &["--poles", "-1,0.5", "--gain", "1"]);
    assert!(err.contains("pole 0.5") && err.contains("non-negative real part"), "{err}");
    let err = run(&scalar, &["--poles", "-1", "--gain", "1"]);
    assert!(err.contains("relative degree") && err.contains("expected 2"), "{err}");
    let err = run(&scalar, &["--poles", "-1,fast", "--gain", "1"]);
    assert!(err.contains("--poles") && err.contains("`fast`"), "{err}");
}

/// The conical magnetic bearing of `docs/benchmarks/magbear.md` written as a system file
/// (`full_f` printed from the model), designed as in the paper: 15 poles at −1000, gain 1e4.
#[test]
fn magnetic_bearing_adaptive_tracking_from_a_system_file() {
    let model = poincare_nlcontrol::models::magbear::system().unwrap();
    let list = |v: &[Expr]| v.iter().map(|e| format!("\"{e}\"")).collect::<Vec<_>>().join(", ");
    let text = format!(
        "states = [{}]\ninputs = [{}]\nparameters = [\"p\"]\nfull_f = [{}]\nh = [{}]\n",
        list(model.x()),
        list(model.u()),
        list(&model.rhs()),
        list(model.h())
    );
    let file = temp_file("magbear.toml", &text);
    let poles = vec!["-1000"; 15].join(",");
    let at = tracking_of(design_json(
        &file,
        &["--method", "adaptive_tracking", "--poles", &poles, "--gain", "1e4"],
    ));
    let p = Expr::symbol("p");
    assert_eq!(at.r, vec![3; 5]);
    assert_eq!(at.theta, vec![p, p.powi(2)]);
    assert_eq!((at.D.rows(), at.D.cols()), (5, 8));
    assert!(at.law.is_none(), "a 5x8 pseudoinverse must be left to run time");
    let sys = system_of(&text);
    let direct =
        adaptive_tracking(&sys, &real_poles(&[vec![-1000.0; 15]]), 1.0e4.into(), TrackingOptions::default())
            .unwrap()
            .into_results();
    // Near the equilibrium: small gaps and rates, fluxes at their equilibrium values.
    let eq = poincare_nlcontrol::models::magbear::equilibrium(1.0e4);
    let mut rng = Rng(0x5eed);
    for _ in 0..5 {
        let mut pt: Vec<(Expr, f64)> = eq
            .iter()
            .filter(|(s, _)| *s != p)
            .map(|&(s, v)| (s, v + 1e-5 * rng.uniform(-1.0, 1.0)))
            .collect();
        pt.extend(at.estimates.iter().map(|&e| (e, rng.uniform(0.5, 2.0) * 1e4)));
        pt.extend(at.y_desired.iter().flatten().map(|&s| (s, 1e-6 * rng.uniform(-1.0, 1.0))));
        pt.extend(sys.u().iter().map(|&u| (u, rng.uniform(-1.0, 1.0))));
        for (got, want) in
            at.c.iter()
                .chain(at.D.as_slice())
                .chain(&at.update)
                .zip(direct.c.iter().chain(direct.D.as_slice()).chain(&direct.update))
        {
            let (g, e) = (got.eval(&pt).unwrap(), want.eval(&pt).unwrap());
            assert!((g - e).abs() <= 1e-9 * e.abs().max(1e-300), "{g} vs {e}");
        }
    }
}

// ---- `[design]` and `[simulate]` tables -------------------------------------------------------

fn stdout_of(args: &[&str]) -> String {
    let (code, out, err) = poincare(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

#[test]
fn a_design_table_gives_the_same_json_as_the_flags() {
    let flags = temp_file("flags.toml", TWO_OUTPUTS);
    let want = stdout_of(&[
        "control",
        "design",
        &flags,
        "--method",
        "adaptive_tracking",
        "--poles",
        "-1,-2;-3",
        "--gain",
        "100,50",
    ]);
    let table = format!(
        "{TWO_OUTPUTS}\n[design]\nmethod = \"adaptive_tracking\"\npoles = [[-1, -2], [-3]]\ngain = [100, 50]\n"
    );
    let file = temp_file("design_table.toml", &table);
    assert_eq!(stdout_of(&["control", "design", &file]), want);
    // Flags override the table, one option at a time.
    let other = table.replace("gain = [100, 50]", "gain = 7").replace("[[-1, -2], [-3]]", "\"-4,-5;-6\"");
    let other = temp_file("design_table_other.toml", &other);
    let (code, out, _) = poincare(&["control", "design", &other]);
    assert_eq!(code, 0);
    assert_ne!(out, want);
    let overridden = ["control", "design", &other, "--poles", "-1,-2,-3", "--gain", "100,50"];
    assert_eq!(stdout_of(&overridden), want);
    let method = table.replace("\"adaptive_tracking\"", "\"adaptive_backstepping\"");
    let method = temp_file("design_table_method.toml", &method);
    assert_eq!(stdout_of(&["control", "design", &method, "--method", "adaptive_tracking"]), want);

    // The operating point in the table is the one `approximate_adaptive_tracking` neglects at.
    let approx = "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
                  full_f = [\"x2 + (x1 - 1)*x2*u\", \"th*x1 + u\"]\nh = [\"x1\"]\n";
    let args = ["--poles", "-1,-2", "--observer-poles", "-4,-5", "--gain", "2"];
    let top = temp_file("approx_top.toml", &format!("{approx}[point]\nx1 = \"1\"\n"));
    let mut flag_args = vec!["control", "design", &top, "--method", "approximate_adaptive_tracking"];
    flag_args.extend_from_slice(&args);
    let want = stdout_of(&flag_args);
    assert!(want.contains("\"neglected\": [\n"), "{want}");
    let table = temp_file(
        "approx_table.toml",
        &format!(
            "{approx}[design]\nmethod = \"approximate_adaptive_tracking\"\npoles = [-1, -2]\n\
             observer_poles = [-4, -5]\ngain = 2\n[design.point]\nx1 = \"1\"\n"
        ),
    );
    assert_eq!(stdout_of(&["control", "design", &table]), want);
}

#[test]
fn design_table_errors_are_one_line_with_exit_code_2() {
    let run = |name: &str, text: &str, extra: &[&str]| {
        let file = temp_file(name, text);
        let mut args = vec!["control", "design", file.as_str()];
        args.extend_from_slice(extra);
        let (code, out, err) = poincare(&args);
        assert_eq!(code, 2, "{out}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let typo = format!("{TWO_OUTPUTS}\n[design]\nmethod = \"adaptive_tracking\"\npolse = [-1, -2, -3]\n");
    let err = run("design_typo.toml", &typo, &[]);
    assert!(err.contains("unknown field `polse`"), "{err}");
    let err = run("design_none.toml", TWO_OUTPUTS, &["--gain", "1"]);
    assert!(err.contains("--method") && err.contains("[design]"), "{err}");
    let twice = format!("{TWO_OUTPUTS}\n[point]\nx1 = \"1\"\n[design]\n[design.point]\nx2 = \"0\"\n");
    let err = run("design_twice.toml", &twice, &["--method", "normal_coordinates"]);
    assert!(err.contains("`point` is given both"), "{err}");
    let stranger = format!("{TWO_OUTPUTS}\n[design]\neta = [\"z\"]\n");
    let err = run("design_stranger.toml", &stranger, &["--method", "normal_coordinates"]);
    assert!(err.contains("`z`") && err.contains("design.eta"), "{err}");
    let bad_pole = format!("{TWO_OUTPUTS}\n[design]\npoles = \"-1,fast\"\n");
    let err = run("design_bad_pole.toml", &bad_pole, &["--method", "adaptive_tracking"]);
    assert!(err.contains("`fast`"), "{err}");
}

#[test]
fn control_analyze_accepts_a_simulate_table() {
    let plain = std::fs::read_to_string(system_file("vanderpol.toml")).unwrap();
    let want = stdout_of(&["control", "analyze", &system_file("vanderpol.toml")]);
    let text = format!(
        "{plain}\n[simulate]\ntf = 10.0\nlaw = \"io_linearize\"\npoles = [-2, -3]\n\
         [simulate.initial]\nx1 = 1.0\n[simulate.parameters]\nomega = 1.0\nxi = 0.5\nmu = 1.0\n"
    );
    let file = temp_file("vanderpol_simulate.toml", &text);
    assert_eq!(stdout_of(&["control", "analyze", &file]), want);
    let sf = SystemFile::from_toml(&text).unwrap();
    let table = sf.simulate.as_ref().and_then(|v| v.as_table()).unwrap();
    assert_eq!(table["tf"].as_float(), Some(10.0));
}

#[test]
fn zero_dynamics_where_they_are_not_defined_are_refused_in_one_line() {
    // D = x1 vanishes on the zero-output manifold {x1 = 0}.
    let f = system_file("vanishing_decoupling.toml");
    for method in ["zero_dynamics", "local_zero_dynamics"] {
        let (code, out, err) = poincare(&["control", "design", &f, "--method", method]);
        assert_eq!(code, 2, "{method}: {out}");
        assert!(out.is_empty() && !out.contains("nan"), "{out}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("zero dynamics are not defined") && err.contains("{x1 = 0}"), "{err}");
    }
    // The report says so instead of printing x2' = -x2/x1.
    let (code, out, err) = poincare(&["control", "analyze", &f]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("x2' ="), "{out}");
    assert!(out.contains("zero dynamics: not computed (zero dynamics are not defined"), "{out}");
    // An unbounded series order is refused.
    let (code, _, err) = poincare(&[
        "control",
        "design",
        &system_file("vehicle.toml"),
        "--method",
        "local_zero_dynamics",
        "--order",
        "1000",
    ]);
    assert_eq!(code, 2);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("order") && err.contains("at most 12"), "{err}");
}

#[test]
fn approximate_regulation_from_the_command_line_accepts_a_nonpolynomial_parameter() {
    use poincare_nlcontrol::adaptive::approximate_adaptive_regulation;
    let text = "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nparameters = [\"th\"]\n\
                full_f = [\"x2\", \"u/(1 + th) + sin(th)*x1\"]\nh = [\"x1\"]\n";
    let file = temp_file("regulation.toml", text);
    let args = ["--poles", "-1,-2", "--observer-poles", "-4,-5", "--gain", "2"];
    let mut with_method = vec!["--method", "approximate_adaptive_regulation"];
    with_method.extend_from_slice(&args);
    let a = design_json(&file, &with_method);
    let Analysis::ApproximateAdaptiveRegulation(d) = a else { panic!("{a:?}") };
    let direct = approximate_adaptive_regulation(
        &system_of(text),
        &real_poles(&[vec![-1.0, -2.0]]),
        &real_poles(&[vec![-4.0, -5.0]]),
        2.0.into(),
        &[],
    )
    .unwrap();
    assert_eq!(d.r, vec![2]);
    let mut rng = Rng(3);
    let syms = ["x1", "x2", "u", "thetabar1", "ehat1_0", "ehat1_1"].map(Expr::symbol);
    for _ in 0..10 {
        let pt: Vec<(Expr, f64)> = syms.iter().map(|&s| (s, rng.uniform(-0.5, 0.5))).collect();
        for (g, e) in d.update.iter().zip(&direct.update).chain(d.v.iter().zip(&direct.v)) {
            let (g, e) = (g.eval(&pt).unwrap(), e.eval(&pt).unwrap());
            assert!((g - e).abs() <= 1e-12 * e.abs().max(1.0), "{g} vs {e}");
        }
    }
    // The tracking design refuses the same file in one line.
    let mut cmd = vec!["control", "design", &file, "--method", "approximate_adaptive_tracking"];
    cmd.extend_from_slice(&args);
    let (code, _, err) = poincare(&cmd);
    assert_eq!(code, 2);
    assert!(err.contains("polynomially") && err.lines().count() == 1, "{err}");
}

#[test]
fn analyze_the_bearing_file() {
    // 18 states and 5 inputs: the distribution tests stop at the level that reaches full rank
    // (forming all nine levels of brackets exhausted memory).
    let file = common::repo("examples/magbear/systems/magbear.toml");
    let (code, out, err) = poincare(&["control", "analyze", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "relative degrees: y1 = 3, y2 = 3, y3 = 3, y4 = 3, y5 = 3",
        "decoupling matrix: rank 5 for 5 outputs",
        "controllable: yes (distribution rank 18)",
        "observable: yes (codistribution rank 18)",
        "zero dynamics: 3 states (eta = x11, x13, x15)",
        "(ustar1, ustar2, ustar3, ustar4, ustar5, ustar6, ustar7, ustar8) = u*: the least-norm solution of D(x) u* = -c(x)",
        "x11' = 0.005*ustar1 - 0.005*x11*(",
    ] {
        assert!(out.contains(line), "`{line}` missing from\n{out}");
    }
    // The origin (zero fluxes) is singular for ξ, whose magnetic forces are quadratic in the
    // fluxes: the complementary coordinates are completed at a generic state.
    let (code, out, err) =
        poincare(&["control", "design", file.to_str().unwrap(), "--method", "normal_coordinates"]);
    assert_eq!(code, 0, "{err}");
    let compact: String = out.split_whitespace().collect();
    for field in [r#""eta":["x11","x13","x15"]"#, r#""jacobian_rank":18"#, r#""local_diffeomorphism":true"#] {
        assert!(compact.contains(field), "`{field}` missing from\n{out}");
    }
}

#[test]
fn analyze_notes_a_forgotten_input_and_a_misspelled_output() {
    // The double pendulum as a system without `inputs`, its output a name that is no state.
    let model = std::fs::read_to_string(common::repo("docs/examples/double_pendulum.toml")).unwrap();
    temp_file("notes_pendulum.toml", &model);
    let file = temp_file("notes_system.toml", "dynamics = \"notes_pendulum.toml\"\nh = [\"thta\"]\n");
    let (code, out, err) = poincare(&["control", "analyze", &file]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("note: the system has no inputs (`inputs` names none)"), "{out}");
    assert!(out.contains("note: output y1 (h[0] = thta) depends on no state"), "{out}");
    // A well-formed system has no notes.
    let (code, out, err) = poincare(&["control", "analyze", &system_file("vanderpol.toml")]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("note:"), "{out}");
}
