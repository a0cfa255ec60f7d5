//! Exact state linearization where the linearizing output is neither a state nor an output.
//!
//! Each system is made from a chain of integrators `z1' = z2, …, zn' = α(z) + β(z) u` by a
//! known triangular change of coordinates `z = T(x)` (polynomial, with polynomial inverse), so
//! the linearizing output is `T_1(x)` up to scaling. The law is checked numerically: with
//! `u = (v − a)/b`, the derivative of the found `z = T(x)` along the closed loop (central
//! differences of `T` along `x'`) must be `(z2, …, zn, v)`.

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::{
    Analysis, DesignOptions, Exact, Generic, NlError, StateLinearization, System, ZeroTest, design_by_name,
    make_system, state_linearize,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// The system `x' = (∂T⁻¹/∂z)(z') at z = T(x)`, with `z' = (z2, …, zn, α + β u)`.
fn from_chain(t: &[Expr], t_inv: &[Expr], z: &[Expr], alpha: Expr, beta: Expr, consts: &[Expr]) -> System {
    let n = z.len();
    let x = Expr::symbols("x", n);
    let u = Expr::symbol("u");
    let mut z_dot: Vec<Expr> = z[1..].to_vec();
    z_dot.push(alpha + beta * u);
    let back: Vec<(Expr, Expr)> = z.iter().copied().zip(t.iter().copied()).collect();
    let rhs: Vec<Expr> = t_inv
        .iter()
        .map(|xi| Expr::add_all(z.iter().zip(&z_dot).map(|(&zj, &dj)| xi.diff(zj) * dj)).subs(&back).expand())
        .collect();
    make_system().states(&x).inputs(&[u]).constants(consts).full_f(&rhs).h(&[x[n - 1]]).build().unwrap()
}

/// `T(x + s)` evaluated, for the finite differences.
fn eval_at(exprs: &[Expr], vals: &FxHashMap<Expr, f64>) -> Vec<f64> {
    eval_all(exprs, vals).unwrap()
}

/// At random states and inputs `v`, `d/dt T(x)` under the law equals `(z2, …, zn, v)`, and
/// `λ / T_1` is one constant.
fn check_chain(sys: &System, sl: &StateLinearization, t1: Expr, consts: &[(Expr, f64)]) {
    let n = sys.n();
    let mut rng = StdRng::seed_from_u64(7);
    let mut ratio: Option<f64> = None;
    for _ in 0..6 {
        let mut vals: FxHashMap<Expr, f64> = consts.iter().copied().collect();
        for &s in sys.x() {
            vals.insert(s, rng.random_range(-0.8..0.8));
        }
        vals.insert(sl.v, rng.random_range(-2.0..2.0));
        let u = eval_at(&[sl.law], &vals)[0];
        vals.insert(sys.u()[0], u);
        let xdot = eval_at(&sys.rhs(), &vals);
        let h = 1e-6;
        let shifted = |sign: f64| {
            let mut v = vals.clone();
            for (s, d) in sys.x().iter().zip(&xdot) {
                *v.get_mut(s).unwrap() += sign * h * d;
            }
            eval_at(&sl.transform, &v)
        };
        let (zp, zm) = (shifted(1.0), shifted(-1.0));
        let z = eval_at(&sl.transform, &vals);
        for i in 0..n {
            let zdot = (zp[i] - zm[i]) / (2.0 * h);
            let want = if i + 1 < n { z[i + 1] } else { vals[&sl.v] };
            assert!((zdot - want).abs() < 1e-5 * (1.0 + want.abs()), "z{}' = {zdot}, expected {want}", i + 1);
        }
        let r = z[0] / eval_at(&[t1], &vals)[0];
        if let Some(r0) = ratio {
            assert!((r - r0).abs() < 1e-9 * r0.abs(), "lambda is not a multiple of T1: {r} vs {r0}");
        }
        ratio = Some(r);
    }
}

/// `z = (x1 + x2², x2 + x3², x3)`, `z3' = u`.
fn cubic_example() -> (System, Expr) {
    let x = Expr::symbols("x", 3);
    let z = Expr::symbols("z", 3);
    let t = vec![x[0] + x[1].powi(2), x[1] + x[2].powi(2), x[2]];
    let x2 = z[1] - z[2].powi(2);
    let t_inv = vec![z[0] - x2.powi(2), x2, z[2]];
    (from_chain(&t, &t_inv, &z, Expr::zero(), Expr::one(), &[]), t[0])
}

#[test]
fn quadratic_output_of_a_three_state_system() {
    let (sys, t1) = cubic_example();
    let sl = state_linearize(&sys, &Generic::default()).unwrap();
    assert!(!sys.x().contains(&sl.output) && !sys.h().contains(&sl.output));
    assert!(sl.found_by.starts_with("polynomial ansatz of degree 2"), "{}", sl.found_by);
    // The solution space at degree 2 is spanned by T_1 itself (normalized on its first monomial).
    assert_eq!(sl.output, t1);
    check_chain(&sys, &sl, t1, &[]);
    // The exact zero test finds the same output.
    assert_eq!(state_linearize(&sys, &Exact).unwrap().output, t1);
}

#[test]
fn four_states_with_a_parameter_and_a_nonlinear_drift() {
    // z = (x1 + k x2 x3, x2 + x4², x3 + x4³, x4), z4' = −z1 − z2 z3 + (2 + z1²) u.
    let x = Expr::symbols("x", 4);
    let z = Expr::symbols("z", 4);
    let k = Expr::symbol("k");
    let t = vec![x[0] + k * x[1] * x[2], x[1] + x[3].powi(2), x[2] + x[3].powi(3), x[3]];
    let (x2, x3) = (z[1] - z[3].powi(2), z[2] - z[3].powi(3));
    let t_inv = vec![z[0] - k * x2 * x3, x2, x3, z[3]];
    let alpha = -z[0] - z[1] * z[2];
    let beta = 2 + z[0].powi(2);
    let sys = from_chain(&t, &t_inv, &z, alpha, beta, &[k]);
    let sl = state_linearize(&sys, &Generic::default()).unwrap();
    assert!(sl.found_by.starts_with("polynomial ansatz of degree 2"), "{}", sl.found_by);
    assert!(Generic::default().is_zero(sl.output - t[0]), "lambda = {}", sl.output);
    check_chain(&sys, &sl, t[0], &[(k, 0.7)]);
}

#[test]
fn trigonometric_drift_with_a_polynomial_output() {
    // z = (x1 + x3², x2 + x3², x3), z3' = sin(z1) + (1 + z2²) u: sin and cos of polynomials of
    // the states appear in f, g and the brackets.
    let x = Expr::symbols("x", 3);
    let z = Expr::symbols("z", 3);
    let t = vec![x[0] + x[2].powi(2), x[1] + x[2].powi(2), x[2]];
    let t_inv = vec![z[0] - z[2].powi(2), z[1] - z[2].powi(2), z[2]];
    let sys = from_chain(&t, &t_inv, &z, z[0].sin(), 1 + z[1].powi(2), &[]);
    let sl = state_linearize(&sys, &Generic::default()).unwrap();
    assert!(sl.found_by.starts_with("polynomial ansatz"), "{}", sl.found_by);
    check_chain(&sys, &sl, t[0], &[]);
}

#[test]
fn degree_bound_comes_from_the_options() {
    let (sys, t1) = cubic_example();
    let d = design_by_name("state_linearize").unwrap();
    let low = DesignOptions { order: Some(1), ..Default::default() };
    let e = d.run(&sys, &low, &Generic::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("total degree <= 1"), "{text}");
    let ok = DesignOptions { order: Some(2), ..Default::default() };
    let Analysis::StateLinearization(sl) = d.run(&sys, &ok, &Generic::default()).unwrap() else {
        panic!("wrong analysis kind")
    };
    assert_eq!(sl.output, t1);
}

#[test]
fn output_with_a_function_term() {
    // z = (x1 + sin x2, x2), z2' = u: λ = x1 + sin(x2), found with the function terms of g.
    let z = Expr::symbols("z", 2);
    let x = Expr::symbols("x", 2);
    let t = vec![x[0] + x[1].sin(), x[1]];
    let t_inv = vec![z[0] - z[1].sin(), z[1]];
    let sys = from_chain(&t, &t_inv, &z, Expr::zero(), Expr::one(), &[]);
    let sl = state_linearize(&sys, &Generic::default()).unwrap();
    assert!(sl.found_by.starts_with("ansatz of degree 1 with"), "{}", sl.found_by);
    assert_eq!(sl.output, t[0]);
    check_chain(&sys, &sl, t[0], &[]);
}

#[test]
fn a_non_polynomial_output_is_reported_with_the_search_done() {
    // z = (x1 + x2 sin x2, x2): feedback linearizable, but every λ is a function of
    // x1 + x2 sin x2, outside the ansatz.
    let z = Expr::symbols("z", 2);
    let x = Expr::symbols("x", 2);
    let t = vec![x[0] + x[1] * x[1].sin(), x[1]];
    let t_inv = vec![z[0] - z[1] * z[1].sin(), z[1]];
    let sys = from_chain(&t, &t_inv, &z, Expr::zero(), Expr::one(), &[]);
    let e = state_linearize(&sys, &Generic::default()).unwrap_err();
    assert!(
        matches!(&e, NlError::NotApplicable { reason, .. }
            if reason.contains("neither an output, a state coordinate nor a polynomial")
                && reason.contains("total degree <= 4 plus a combination of")),
        "{e}"
    );
}
