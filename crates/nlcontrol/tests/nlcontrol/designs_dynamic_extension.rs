//! Dynamic extension by the Descusse–Moog algorithm, checked numerically and independently of
//! the zero test: the extended system's decoupling matrix is rebuilt here from its right-hand
//! side by repeated total time derivatives of the outputs and evaluated at random points, and
//! trajectories of the extended system, mapped back through `input_map`, are integrated side by
//! side with the original system (fixed-step RK4 written here).

use nalgebra::DMatrix;
use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::{DynamicExtension, Exact, Generic, NlError, System, dynamic_extension, make_system};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// `u1` and `u2` reach the outputs only as `u1 + x3 u2` at first:
/// `x1' = u1 + x3 u2`, `x2' = x4 (u1 + x3 u2)`, `x3' = x1`, `x4' = u2`, `y = (x1, x2)`.
fn combined_inputs() -> System {
    let x = Expr::symbols("x", 4);
    let u = Expr::symbols("u", 2);
    let s = u[0] + x[2] * u[1];
    make_system().states(&x).inputs(&u).full_f(&[s, x[3] * s, x[0], u[1]]).h(&[x[0], x[1]]).build().unwrap()
}

/// The unicycle, outputs the position.
fn unicycle() -> System {
    let [px, py, th, v, om] = ["px", "py", "th", "v", "om"].map(Expr::symbol);
    make_system()
        .states(&[px, py, th])
        .inputs(&[v, om])
        .full_f(&[v * th.cos(), v * th.sin(), om])
        .h(&[px, py])
        .build()
        .unwrap()
}

/// `x1' = u1`, `x2' = u1 + x3`, `x3' = x4`, `x4' = u2`: two rounds are needed.
fn two_rounds() -> System {
    let x = Expr::symbols("x", 4);
    let u = Expr::symbols("u", 2);
    make_system()
        .states(&x)
        .inputs(&u)
        .full_f(&[u[0], u[0] + x[2], x[3], u[1]])
        .h(&[x[0], x[1]])
        .build()
        .unwrap()
}

/// The decoupling matrix of `sys` for relative degrees `r`, from total time derivatives of the
/// outputs along `sys.rhs()`, at a point; also checks that lower derivatives are input-free.
fn numeric_decoupling(sys: &System, r: &[usize], vals: &FxHashMap<Expr, f64>) -> DMatrix<f64> {
    let rhs = sys.rhs();
    let total_derivative =
        |phi: Expr| Expr::add_all(sys.x().iter().zip(&rhs).map(|(&s, &fs)| phi.diff(s) * fs));
    let mut rows = Vec::new();
    for (&h, &ri) in sys.h().iter().zip(r) {
        let mut phi = h;
        for k in 0..ri {
            phi = total_derivative(phi);
            let du: Vec<Expr> = sys.u().iter().map(|&u| phi.diff(u)).collect();
            let d = eval_all(&du, vals).unwrap();
            if k + 1 < ri {
                assert!(
                    d.iter().all(|v| v.abs() < 1e-12),
                    "an input reaches {h} after {} derivatives",
                    k + 1
                );
            } else {
                rows.push(d);
            }
        }
    }
    let m = sys.m();
    DMatrix::from_row_iterator(rows.len(), m, rows.into_iter().flatten())
}

fn random_point(sys: &System, rng: &mut StdRng) -> FxHashMap<Expr, f64> {
    sys.x().iter().chain(sys.u()).map(|&s| (s, rng.random_range(0.3..1.2))).collect()
}

fn check_regular(sys: &System, ext: &DynamicExtension) {
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..5 {
        let vals = random_point(&ext.extended, &mut rng);
        let d = numeric_decoupling(&ext.extended, &ext.r, &vals);
        assert_eq!(d.nrows(), d.ncols());
        let det = d.determinant();
        assert!(det.abs() > 1e-3, "singular extended decoupling matrix {d}");
        // The original decoupling matrix is singular at the same point.
        let r0 = sys.decoupling(&Generic::default()).unwrap().r;
        let d0 = numeric_decoupling(sys, &r0, &random_point(sys, &mut rng));
        assert!(d0.determinant().abs() < 1e-12);
    }
}

/// RK4 of the extended system under smooth inputs and of the original one under
/// `u = input_map(x_e, inputs)`, from the same initial state; returns the largest difference
/// of the original states.
fn trajectories_differ(sys: &System, ext: &DynamicExtension) -> f64 {
    let e = &ext.extended;
    let (n, ne) = (sys.n(), e.n());
    let (rhs_e, rhs_o) = (e.rhs(), sys.rhs());
    let field = |t: f64, y: &[f64]| -> Vec<f64> {
        let mut vals: FxHashMap<Expr, f64> = e.x().iter().copied().zip(y[..ne].iter().copied()).collect();
        for (k, &w) in e.u().iter().enumerate() {
            vals.insert(w, 0.5 * ((k + 1) as f64 * t).sin() + 0.2 * k as f64);
        }
        let u = eval_all(&ext.input_map, &vals).unwrap();
        let mut out = eval_all(&rhs_e, &vals).unwrap();
        let mut vo: FxHashMap<Expr, f64> = sys.x().iter().copied().zip(y[ne..].iter().copied()).collect();
        vo.extend(sys.u().iter().copied().zip(u));
        out.extend(eval_all(&rhs_o, &vo).unwrap());
        out
    };
    let mut rng = StdRng::seed_from_u64(5);
    let mut y: Vec<f64> = (0..ne).map(|_| rng.random_range(0.3..1.0)).collect();
    y.extend_from_within(..n);
    let (dt, steps) = (1e-3, 1000);
    let axpy =
        |y: &[f64], k: &[f64], h: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + h * b).collect() };
    for s in 0..steps {
        let t = s as f64 * dt;
        let k1 = field(t, &y);
        let k2 = field(t + dt / 2.0, &axpy(&y, &k1, dt / 2.0));
        let k3 = field(t + dt / 2.0, &axpy(&y, &k2, dt / 2.0));
        let k4 = field(t + dt, &axpy(&y, &k3, dt));
        for i in 0..y.len() {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    assert!(y.iter().all(|v| v.is_finite()));
    (0..n).map(|i| (y[i] - y[ne + i]).abs()).fold(0.0, f64::max)
}

#[test]
fn input_transformation_is_needed_and_found() {
    let sys = combined_inputs();
    let ext = dynamic_extension(&sys, &Generic::default()).unwrap();
    assert_eq!(ext.rounds.len(), 1);
    let round = &ext.rounds[0];
    // β is not a permutation: the transformed inputs are new symbols, u1 = ũ1 − x3 ũ2.
    assert!(round.transformed_inputs.iter().all(|t| !sys.u().contains(t)));
    assert_eq!(round.delayed, vec![round.transformed_inputs[0]]);
    assert_eq!(ext.added_states.len(), 1);
    assert_eq!(ext.r, vec![2, 2]);
    let x3 = Expr::symbol("x3");
    let zeta = ext.added_states[0];
    let u2 = round.transformed_inputs[1];
    assert_eq!(ext.input_map, vec![zeta - x3 * u2, u2]);
    check_regular(&sys, &ext);
    let diff = trajectories_differ(&sys, &ext);
    assert!(diff < 1e-9, "trajectories differ by {diff}");
    // The exact zero test takes the same decisions.
    let exact = dynamic_extension(&sys, &Exact).unwrap();
    assert_eq!((&exact.r, exact.input_map.len()), (&ext.r, 2));
    check_regular(&sys, &exact);
}

#[test]
fn integrators_on_the_original_channels_are_not_enough_here() {
    // Delaying u1, u2 or both keeps the rows of u1 + x3 u2 dependent: one round of the plain
    // search cannot succeed, which is why the transformation is needed.
    let sys = combined_inputs();
    let g = Generic::default();
    let x = sys.x().to_vec();
    let [z1, z2, w1, w2] = ["z1", "z2", "w1", "w2"].map(Expr::symbol);
    let u = sys.u().to_vec();
    for (states, inputs, rhs) in [
        (vec![z1], vec![w1, u[1]], vec![z1 + x[2] * u[1], x[3] * (z1 + x[2] * u[1]), x[0], u[1], w1]),
        (vec![z2], vec![u[0], w2], vec![u[0] + x[2] * z2, x[3] * (u[0] + x[2] * z2), x[0], z2, w2]),
        (vec![z1, z2], vec![w1, w2], vec![z1 + x[2] * z2, x[3] * (z1 + x[2] * z2), x[0], z2, w1, w2]),
    ] {
        let mut xs = x.clone();
        xs.extend(states);
        let e = make_system().states(&xs).inputs(&inputs).full_f(&rhs).h(&x[..2]).build().unwrap();
        assert_eq!(e.decoupling(&g).unwrap().rank, 1);
    }
}

#[test]
fn unicycle_delays_the_speed() {
    let sys = unicycle();
    let ext = dynamic_extension(&sys, &Generic::default()).unwrap();
    assert_eq!(ext.delayed_inputs, vec![Expr::symbol("v")]);
    assert_eq!(ext.r, vec![2, 2]);
    assert_eq!(ext.input_map[1], Expr::symbol("om"));
    check_regular(&sys, &ext);
    assert!(trajectories_differ(&sys, &ext) < 1e-9);
}

#[test]
fn two_rounds_when_the_first_delay_is_not_enough() {
    let sys = two_rounds();
    let ext = dynamic_extension(&sys, &Generic::default()).unwrap();
    assert_eq!(ext.rounds.len(), 2);
    assert_eq!(ext.rounds.iter().map(|r| r.rank).collect::<Vec<_>>(), vec![1, 1]);
    assert_eq!(ext.added_states.len(), 2);
    assert_eq!(ext.r, vec![3, 3]);
    check_regular(&sys, &ext);
    assert!(trajectories_differ(&sys, &ext) < 1e-9);
}

#[test]
fn refusals_name_the_reason() {
    let g = Generic::default();
    // Full rank already.
    let [x1, x2, u1, u2] = ["x1", "x2", "u1", "u2"].map(Expr::symbol);
    let regular =
        make_system().states(&[x1, x2]).inputs(&[u1, u2]).full_f(&[u1, u2]).h(&[x1, x2]).build().unwrap();
    let e = dynamic_extension(&regular, &g).unwrap_err();
    assert!(matches!(&e, NlError::NotApplicable { reason, .. } if reason.contains("already")), "{e}");
    // More outputs than inputs.
    let tall = make_system().states(&[x1, x2]).inputs(&[u1]).full_f(&[u1, x1]).h(&[x1, x2]).build().unwrap();
    let e = dynamic_extension(&tall, &g).unwrap_err();
    assert!(matches!(&e, NlError::NotApplicable { reason, .. } if reason.contains("2 outputs but 1 inputs")));
    // Not right-invertible: both outputs driven by the same input only.
    let x3 = Expr::symbol("x3");
    let dependent = make_system()
        .states(&[x1, x2, x3])
        .inputs(&[u1, u2])
        .full_f(&[u1, 2 * u1, u2])
        .h(&[x1, x2])
        .build()
        .unwrap();
    let e = dynamic_extension(&dependent, &g).unwrap_err();
    assert!(
        matches!(&e, NlError::NotApplicable { reason, .. } if reason.contains("may not be right-invertible")),
        "{e}"
    );
}
