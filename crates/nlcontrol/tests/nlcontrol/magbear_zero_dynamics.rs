//! The bearing's zero dynamics (n − Σr = 18 − 15 = 3) against the motion on the zero-output
//! manifold: the closed loop under input–output linearization (its own least-norm solve of
//! `D u = v − c`) started on the manifold keeps the gaps at zero, and the rates of the
//! complementary coordinates along it, by fourth-order central differences of the trajectory, equal the
//! printed `η'` with `u*` from an SVD pseudoinverse of `D` at each state.

use nalgebra::{Complex, DMatrix, DVector};
use poincare_cas::Expr;
use poincare_model::{InterpretedClosedLoop, Method, OutputTimes, SolverOptions, simulate};
use poincare_nlcontrol::adaptive::AdaptiveOptions;
use poincare_nlcontrol::models::magbear;
use poincare_nlcontrol::{ControlLaw, DesignOptions, Generic, closed_loop, io_linearize, zero_dynamics};

/// A state on the zero-output manifold off the equilibrium: gaps and rates zero, the fluxes of
/// each opposing pair raised together so that the net forces, and so the accelerations, stay
/// zero (`F ∝ flux²` at zero gap: `x12² − x11²` kept, the axial pairs equal).
fn on_manifold(p: f64) -> Vec<(Expr, f64)> {
    let mut point = magbear::equilibrium(p);
    let value =
        |point: &[(Expr, f64)], name: &str| point.iter().find(|(s, _)| s.to_string() == name).unwrap().1;
    let gap = value(&point, "x12").powi(2) - value(&point, "x11").powi(2);
    let (a, b) = (0.0023, 0.0019);
    for (name, v) in [
        ("x11", a),
        ("x12", (a * a + gap).sqrt()),
        ("x13", a),
        ("x14", (a * a + gap).sqrt()),
        ("x15", b),
        ("x16", b),
        ("x17", b),
        ("x18", b),
    ] {
        point.iter_mut().find(|(s, _)| s.to_string() == name).unwrap().1 = v;
    }
    point
}

#[test]
fn the_bearing_moves_on_its_zero_output_manifold_as_its_zero_dynamics_say() {
    let sys = magbear::system().unwrap();
    let zt = Generic::default();
    let zd = zero_dynamics(&sys, &DesignOptions::default(), &zt).unwrap();
    assert!(zd.u_star_numeric);
    assert_eq!(zd.eta.iter().map(Expr::to_string).collect::<Vec<_>>(), ["x11", "x13", "x15"]);
    assert_eq!(zd.constraints.len(), 15);
    let io = io_linearize(&sys, &zt).unwrap();
    let p = 1.0e4;
    let start = on_manifold(p);
    // The manifold's constraints hold at the start (gaps, rates and accelerations zero).
    for (i, c) in zd.constraints.iter().enumerate() {
        let v = c.eval(&start).unwrap();
        assert!(v.abs() < 1e-6, "ξ[{i}] = {v} at the start");
    }

    let poles = vec![vec![Complex::new(-200.0, 0.0); 3]; 5];
    let opts =
        DesignOptions { adaptive: AdaptiveOptions { poles, ..Default::default() }, ..Default::default() };
    let psym = Expr::symbol("p");
    let design =
        closed_loop(&sys, ControlLaw::IoLinearize, &opts, &[], Expr::symbol("t"), &[(psym, p)]).unwrap();
    let mut cl = InterpretedClosedLoop::new(&design.spec).unwrap();
    let x0: Vec<f64> = sys.x().iter().map(|s| start.iter().find(|(k, _)| k == s).unwrap().1).collect();
    let (tf, n) = (0.03, 300);
    let h = tf / n as f64;
    let solver = SolverOptions {
        rtol: 1e-12,
        atol: 1e-15,
        output: OutputTimes::linspace(0.0, tf, n),
        ..SolverOptions::default()
    };
    let tr = simulate(&mut cl, Method::Dopri5, 0.0, &x0, tf, &solver, None).unwrap();
    assert_eq!(tr.len(), n + 1);

    let index = |name: &str| sys.x().iter().position(|s| s.to_string() == name).unwrap();
    let eta = [index("x11"), index("x13"), index("x15")];
    let (mut worst, mut largest, mut gaps) = (0.0f64, 0.0f64, 0.0f64);
    for k in 2..n - 1 {
        let x = tr.state(k).unwrap();
        gaps = gaps.max(x[..5].iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let mut at: Vec<(Expr, f64)> = sys.x().iter().copied().zip(x.iter().copied()).collect();
        at.push((psym, p));
        // u* = D⁺ (−c) by an SVD, independently of the loop's own solve.
        let d: DMatrix<f64> = io.D.eval_nalgebra(&at).unwrap();
        let c = DVector::from_iterator(5, io.c.iter().map(|e| e.eval(&at).unwrap()));
        let u_star = d.pseudo_inverse(1e-14).unwrap() * (-c);
        let mut with_u = at.clone();
        with_u.extend(zd.u_star.iter().copied().zip(u_star.iter().copied()));
        for (j, &i) in eta.iter().enumerate() {
            let predicted = zd.eta_dot[j].eval(&with_u).unwrap();
            let at_k = |d: isize| tr.state((k as isize + d) as usize).unwrap()[i];
            let measured = (8.0 * (at_k(1) - at_k(-1)) - (at_k(2) - at_k(-2))) / (12.0 * h);
            worst = worst.max((predicted - measured).abs());
            largest = largest.max(measured.abs());
        }
    }
    // The fluxes relax at about 100/s: η' of order 0.03 Wb/s at first; the fourth-order central
    // differences are good to O(h⁴ η⁽⁵⁾) ≈ 1e-10 of it (second-order ones only to 2e-5).
    eprintln!("zero dynamics: |η'| ≤ {largest:.3e}, largest deviation {worst:.3e}; gaps ≤ {gaps:.1e} m");
    assert!(largest > 1e-3, "the fluxes do not move: {largest:e}");
    assert!(worst < 1e-7 * largest, "η' off the motion by {worst:e} (largest {largest:e})");
    assert!(gaps < 1e-9, "the gaps leave zero: {gaps:e}");
}
