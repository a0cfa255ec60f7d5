//! The sliding-mode law in closed loop, integrated here with a fixed-step Runge–Kutta method:
//! the sliding variable enters the boundary layer and stays within the bound the theory gives
//! against a matched disturbance, and the output decays with the surface's pole.

use poincare_cas::Expr;
use poincare_nlcontrol::{Analysis, DesignOptions, NlError, System, apply_design, make_system};
use sliding_mode_design::SlidingMode;

fn options(lambda: f64, switching_gain: f64, boundary_layer: f64) -> DesignOptions {
    let mut opts = DesignOptions::default();
    opts.own.insert("lambda".into(), lambda.into());
    opts.own.insert("switching_gain".into(), switching_gain.into());
    opts.own.insert("boundary_layer".into(), boundary_layer.into());
    opts
}

fn design(sys: &mut System, opts: &DesignOptions) -> SlidingMode {
    let Analysis::Plugin(result) = apply_design(sys, "sliding_mode", opts).unwrap() else {
        panic!("expected a plugin result")
    };
    assert_eq!(result.design(), "sliding_mode");
    result.downcast_ref::<SlidingMode>().unwrap().clone()
}

/// Integrates `x' = f(x) + g(x) u(x) + e_last d(t)` from `x0` up to `t_end` with step `dt`
/// (classical RK4) and returns `(t, x)` at every step.
fn simulate(
    sys: &System,
    law: Expr,
    d: impl Fn(f64) -> f64,
    x0: &[f64],
    t_end: f64,
    dt: f64,
) -> Vec<(f64, Vec<f64>)> {
    let n = sys.x().len();
    let g = sys.g().col_vec(0).unwrap_or_default();
    let rhs: Vec<Expr> = (0..n).map(|i| sys.f()[i] + g[i] * law).collect();
    let field = |t: f64, x: &[f64]| -> Vec<f64> {
        let at: Vec<(Expr, f64)> = sys.x().iter().copied().zip(x.iter().copied()).collect();
        let mut dx: Vec<f64> = rhs.iter().map(|e| e.eval(&at).unwrap()).collect();
        dx[n - 1] += d(t);
        dx
    };
    let axpy =
        |x: &[f64], k: &[f64], h: f64| -> Vec<f64> { x.iter().zip(k).map(|(a, b)| a + h * b).collect() };
    let mut out = vec![(0.0, x0.to_vec())];
    let (mut t, mut x) = (0.0, x0.to_vec());
    while t < t_end - 1e-12 {
        let k1 = field(t, &x);
        let k2 = field(t + dt / 2.0, &axpy(&x, &k1, dt / 2.0));
        let k3 = field(t + dt / 2.0, &axpy(&x, &k2, dt / 2.0));
        let k4 = field(t + dt, &axpy(&x, &k3, dt));
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += dt;
        out.push((t, x.clone()));
    }
    out
}

fn value(e: Expr, sys: &System, x: &[f64]) -> f64 {
    let at: Vec<(Expr, f64)> = sys.x().iter().copied().zip(x.iter().copied()).collect();
    e.eval(&at).unwrap()
}

fn pendulum() -> System {
    let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
    make_system()
        .states(&[x1, x2])
        .inputs(&[u])
        .full_f(&[x2, -x1.sin() - x2 / 10 + u])
        .h(&[x1])
        .build()
        .unwrap()
}

#[test]
fn the_pendulum_stays_in_the_boundary_layer_against_a_matched_disturbance() {
    let mut sys = pendulum();
    let sm = design(&mut sys, &options(2.0, 1.5, 0.05));
    assert_eq!(sm.relative_degree, 2);
    // |d| ≤ 0.8 < k = 1.5.
    let disturbance = |t: f64| 0.3 + 0.5 * (2.0 * t).sin();
    let bound = sm.surface_bound(0.8).unwrap();
    let run = simulate(&sys, sm.law, disturbance, &[1.0, 0.0], 10.0, 1e-3);
    let late: Vec<&(f64, Vec<f64>)> = run.iter().filter(|(t, _)| *t >= 8.0).collect();
    let s_max = late.iter().map(|(_, x)| value(sm.surface, &sys, x).abs()).fold(0.0, f64::max);
    let y_max = late.iter().map(|(_, x)| x[0].abs()).fold(0.0, f64::max);
    assert!(s_max <= bound * 1.01, "|s| = {s_max} above the bound {bound}");
    // e' + λ e = s: the output ends within sup|s| / λ.
    assert!(y_max <= bound / sm.lambda * 1.05, "|y| = {y_max}, bound {}", bound / sm.lambda);
    // The disturbance is felt: the layer is not left empty (the test would pass a law that
    // ignored it only if the bound were loose).
    assert!(s_max > bound * 0.5, "|s| = {s_max} far below the bound {bound}");
}

#[test]
fn a_third_order_chain_is_regulated_to_zero() {
    let [x1, x2, x3, u] = ["x1", "x2", "x3", "u"].map(Expr::symbol);
    let mut sys = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u])
        .full_f(&[x2, x3, x1.powi(2) - x2 + (1 + x1.powi(2) / 2) * u])
        .h(&[x1])
        .build()
        .unwrap();
    let sm = design(&mut sys, &options(1.5, 2.0, 0.1));
    assert_eq!(sm.relative_degree, 3);
    // s = y'' + 2λ y' + λ² y.
    let at = [(x1, 1.0), (x2, 2.0), (x3, 3.0)];
    assert!((sm.surface.eval(&at).unwrap() - (3.0 + 3.0 * 2.0 + 2.25)).abs() < 1e-12);
    let run = simulate(&sys, sm.law, |_| 0.0, &[0.5, 0.0, 0.0], 15.0, 1e-3);
    let (_, end) = run.last().unwrap();
    assert!(end.iter().all(|v| v.abs() < 1e-3), "{end:?}");
}

#[test]
fn bad_systems_and_options_are_named() {
    let [x1, x2, u1, u2] = ["x1", "x2", "u1", "u2"].map(Expr::symbol);
    let mut two =
        make_system().states(&[x1, x2]).inputs(&[u1, u2]).full_f(&[u1, u2]).h(&[x1, x2]).build().unwrap();
    let e = apply_design(&mut two, "sliding_mode", &options(1.0, 1.0, 0.1)).unwrap_err();
    assert!(matches!(&e, NlError::NotApplicable { method, .. } if method == "sliding_mode"), "{e}");
    let mut sys = pendulum();
    let e = apply_design(&mut sys, "sliding_mode", &options(-1.0, 1.0, 0.1)).unwrap_err();
    assert!(matches!(&e, NlError::InvalidOption { option, .. } if option == "lambda"), "{e}");
    let mut typo = options(1.0, 1.0, 0.1);
    typo.own.insert("lamda".into(), 1.0.into());
    let e = apply_design(&mut sys, "sliding_mode", &typo).unwrap_err();
    assert!(e.to_string().contains("unknown field `lamda`"), "{e}");
    let mut missing = DesignOptions::default();
    missing.own.insert("lambda".into(), 1.0.into());
    let e = apply_design(&mut sys, "sliding_mode", &missing).unwrap_err();
    assert!(e.to_string().contains("switching_gain"), "{e}");
    // A built-in design refuses the plugin's keys.
    let e = apply_design(&mut sys, "io_linearize", &options(1.0, 1.0, 0.1)).unwrap_err();
    assert!(e.to_string().contains("unknown field `lambda` in [design] for io_linearize"), "{e}");
}

#[test]
fn the_result_is_written_and_read_back_with_shared_intermediates() {
    let mut sys = pendulum();
    let result = apply_design(&mut sys, "sliding_mode", &options(2.0, 1.5, 0.05)).unwrap();
    let text = result.to_design_json("sliding_mode").unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["result"]["kind"], "plugin");
    assert_eq!(doc["result"]["design"], "sliding_mode");
    assert_eq!(doc["result"]["value"]["relative_degree"], 2);
    let (method, back) = Analysis::from_design_json(&text).unwrap();
    assert_eq!((method.as_str(), &back), ("sliding_mode", &result));
    let Analysis::Plugin(p) = &back else { panic!() };
    assert!(p.to_string().starts_with("sliding mode (relative degree 2"), "{p}");
    assert_eq!(sys.get_results("sliding_mode").unwrap(), &result);
}
