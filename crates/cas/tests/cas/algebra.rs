//! Expansion, coefficients, series and simplification: exact examples and value-preservation
//! properties on random expressions.

use crate::common;

use common::{close, eval_at, expr, point, symbols};
use poincare_cas::{CasError, Expr, Node};
use proptest::prelude::*;

fn sym(name: &str) -> Expr {
    Expr::symbol(name)
}

/// Asserts that `a` and `b` agree at `p`; a point where `a` or one of its subexpressions is
/// not finite, or `a` is huge, is rejected ([`common::finite_throughout`]; `prop_assume!`:
/// proptest draws another, and fails when too many are rejected).
macro_rules! assert_same_value {
    ($a:expr, $b:expr, $p:expr) => {{
        let (a, b, p) = ($a, $b, $p);
        let va = eval_at(a, p);
        prop_assume!(common::finite_throughout(a, p) && va.abs() <= 1e6);
        prop_assert!(close(va, eval_at(b, p), 1e-6), "{a} vs {b} at {p:?}");
    }};
}

#[test]
fn expand_multinomial_has_all_terms() {
    let v = Expr::symbols("v", 4);
    let e = (Expr::add_all(v.iter().copied()) + 1).powi(15).expand();
    let Node::Add(c, terms) = e.node() else { panic!("not a sum: {e}") };
    assert!(c.is_one());
    assert_eq!(terms.len() + 1, 3876);
    // The sum of the coefficients is 5^15.
    let ones: Vec<(Expr, f64)> = v.iter().map(|s| (*s, 1.0)).collect();
    assert_eq!(e.eval(&ones).unwrap(), 5f64.powi(15));
}

#[test]
fn expand_distributes_and_keeps_negative_powers() {
    let (x, y) = (sym("x"), sym("y"));
    assert_eq!(((x + 1) * (x - 1)).expand(), x.powi(2) - 1);
    assert_eq!((2 * (x + y)).powi(2).expand(), 4 * x.powi(2) + 8 * x * y + 4 * y.powi(2));
    assert_eq!(((x + y).powi(2) + 1).powi(-1).expand(), (x.powi(2) + 2 * x * y + y.powi(2) + 1).powi(-1));
}

#[test]
fn coefficients_degree_and_collect() {
    let (x, a, b) = (sym("x"), sym("a"), sym("b"));
    let e = (a * x + b).powi(3);
    assert_eq!(e.coefficient(x, 3), a.powi(3));
    assert_eq!(e.coefficient(x, 1), 3 * a * b.powi(2));
    assert_eq!(e.coefficient(x, 0), b.powi(3));
    assert_eq!(e.degree(x), Some(3));
    assert_eq!(x.sqrt().degree(x), None);
    assert!(e.is_polynomial_in(&[x, a, b]));
    assert_eq!((a * x + b * x + a).collect(x), (a + b) * x + a);
}

#[test]
fn linear_coefficients_split_control_affine_systems() {
    let (x, u1, u2) = (sym("x"), sym("u1"), sym("u2"));
    let f = x.sin() + x.cos() * u1 + (x + 1).powi(-1) * u2;
    let (g, f0) = f.linear_coefficients(&[u1, u2]).unwrap();
    assert_eq!(g, vec![x.cos(), (x + 1).powi(-1)]);
    assert_eq!(f0, x.sin());
    let err = (x + u1.sin()).linear_coefficients(&[u1]).unwrap_err();
    assert_eq!(err, CasError::NotAffine { var: "u1".into(), term: "sin(u1)".into() });
}

#[test]
fn trig_identities() {
    let [t, a, b, p, q] = ["t", "a", "b", "p", "q"].map(sym);
    assert_eq!((t.sin().powi(2) + t.cos().powi(2)).simplify(), Expr::one());
    assert_eq!((a * t.sin().powi(2) + a * t.cos().powi(2) + b).simplify(), a + b);
    assert!((q.sin().powi(2) * p.cos() + q.cos().powi(2) * p.cos() - p.cos()).simplify().is_zero());
    assert_eq!((a.sin() * b.cos() + a.cos() * b.sin()).simplify(), (a + b).sin());
    assert_eq!((a.cos() * b.cos() - a.sin() * b.sin()).simplify(), (a + b).cos());
    assert_eq!((a.cos() * b.cos() + a.sin() * b.sin()).simplify(), (a - b).cos());
    assert_eq!((a.sin() * b.cos() - a.cos() * b.sin()).simplify(), (a - b).sin());
    assert_eq!((t * a.sin() * b.cos() + t * a.cos() * b.sin()).trigsimp(), t * (a + b).sin());
    // Zero inside a function argument.
    assert_eq!((t.sin().powi(2) + t.cos().powi(2) - 1 + a).exp().simplify(), a.exp());
}

#[test]
fn rational_cancellation() {
    let [x, a, b, c, d, t, m, n] = ["x", "a", "b", "c", "d", "t", "m", "n"].map(sym);
    assert_eq!(((x.powi(2) - 1) / (x - 1)).simplify(), x + 1);
    assert_eq!(((a * b + a * c) / (a * d)).simplify(), (b + c) / d);
    assert_eq!((x / x).simplify(), Expr::one());
    assert_eq!(((t.sin() * m + t.sin() * n) / t.sin()).simplify(), m + n);
    assert_eq!((x.powi(-1) + a.powi(-1)).together(), (a + x) / (a * x));
    assert_eq!(((x.powi(3) - 1) / (x - 1)).cancel(), x.powi(2) + x + 1);
    // Univariate GCD of two expanded polynomials.
    assert_eq!(((x.powi(2) - 1) / (x.powi(2) + 2 * x + 1)).simplify(), (x - 1) / (x + 1));
}

#[test]
fn series_examples() {
    let (x, y) = (sym("x"), sym("y"));
    let s = x.sin().series(&[x], &[Expr::zero()], 5).unwrap();
    assert_eq!(s, x - x.powi(3) / 6 + x.powi(5) / 120);
    let s2 = (x * y).cos().series(&[x, y], &[Expr::zero(), Expr::zero()], 4).unwrap();
    assert_eq!(s2, 1 - x.powi(2) * y.powi(2) / 2);
    assert!(matches!(x.series(&[x, y], &[Expr::zero()], 1), Err(CasError::Dimension { .. })));
}

#[test]
fn series_refuses_points_where_the_expression_is_not_smooth() {
    let cases = [
        ("1/x", "x", "0.0"),
        ("abs(x)", "x", "0"),
        ("sign(x - 1)", "x", "1"),
        ("tan(x)", "x", "pi/2"),
        ("tan(2*x)", "x", "pi/4"),
        ("sqrt(x)", "x", "0"),
        ("x^(1/3)", "x", "0"),
        ("log(x)", "x", "0"),
        ("asin(x)", "x", "1"),
        ("sin(x)", "x", "nan"),
        ("exp(x)", "x", "inf"),
    ];
    for (e, x, a) in cases {
        let [e, x, a] = [e, x, a].map(|t| poincare_cas::parse(t).unwrap());
        let r = e.series(&[x], &[a], 3);
        assert!(matches!(r, Err(CasError::NotSmooth { .. })), "series of {e} at {x} = {a}: {r:?}");
        assert!(matches!(e.taylor_coefficients(x, a, 2), Err(CasError::NotSmooth { .. })), "{e}");
    }
    let (x, y) = (sym("x"), sym("y"));
    let origin = [Expr::zero(), Expr::zero()];
    for e in [y.atan2(x), (y * y + x).sqrt()] {
        assert!(matches!(e.series(&[x, y], &origin, 2), Err(CasError::NotSmooth { .. })), "{e}");
    }
    // The branch cut of atan2 on the negative x axis.
    assert!(matches!(
        y.atan2(x).series(&[x, y], &[Expr::int(-1), Expr::zero()], 1),
        Err(CasError::NotSmooth { .. })
    ));
    // Smooth points, and singular functions of other symbols only, are expanded.
    assert_eq!(y.atan2(x).series(&[x, y], &[Expr::one(), Expr::zero()], 1).unwrap(), y);
    assert_eq!((x.sin() * y.abs()).series(&[x], &[Expr::zero()], 1).unwrap(), x * y.abs());
    assert!(poincare_cas::parse("sqrt(1 + x)").unwrap().series(&[x], &[Expr::zero()], 2).is_ok());
}

#[test]
fn series_order_is_limited() {
    let x = sym("x");
    let r = x.sin().series(&[x], &[Expr::zero()], 100_000);
    assert!(matches!(r, Err(CasError::TooLarge { op: "series", .. })), "{r:?}");
    assert!(x.sin().series(&[x], &[Expr::zero()], poincare_cas::MAX_SERIES_ORDER).is_ok());
}

#[test]
fn large_binomial_powers_expand_exactly() {
    use num_bigint::BigInt;
    let x = sym("x");
    let e = (x + 1).powi(1500).try_expand(10_000).unwrap();
    // C(1500, k) by the product formula, independently of the expansion.
    let binomial = |k: u32| -> BigInt {
        (1..=k).fold(BigInt::from(1), |c, i| c * BigInt::from(1500 - k + i) / BigInt::from(i))
    };
    for k in [0, 1, 2, 749, 750, 1499, 1500] {
        assert_eq!(
            e.coefficient(x, i64::from(k)),
            Expr::num(poincare_cas::Number::from_bigint(binomial(k))),
            "k = {k}"
        );
    }
    let (y, z) = (sym("y"), sym("z"));
    let r = (x + y + z + 1).powi(200).try_expand(100_000);
    assert!(matches!(r, Err(CasError::TooLarge { op: "expand", .. })), "{r:?}");
}

/// Expressions over `x, y, z` whose size keeps the polynomial passes quick.
fn small_expr() -> impl Strategy<Value = Expr> {
    expr().prop_filter("small", |e| e.dag_size() <= 40)
}

/// Whether every number in `e` is exact (the generator can fold `1/0` into NaN).
fn is_exact(e: Expr) -> bool {
    Expr::postorder(&[e]).iter().all(|n| match n.node() {
        Node::Num(k) | Node::Mul(k, _) => k.is_exact(),
        Node::Add(c, terms) => c.is_exact() && terms.iter().all(|(k, _)| k.is_exact()),
        _ => true,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn expand_preserves_value(e in small_expr(), p in point()) {
        assert_same_value!(e, e.expand(), p);
    }

    #[test]
    fn simplify_preserves_value(e in small_expr(), p in point()) {
        let s = e.simplify();
        assert_same_value!(e, s, p);
        prop_assert!(s.dag_size() <= e.dag_size());
    }

    #[test]
    fn trigsimp_and_cancel_preserve_value(e in small_expr(), p in point()) {
        assert_same_value!(e, e.trigsimp(), p);
        assert_same_value!(e, e.cancel(), p);
        assert_same_value!(e, e.together(), p);
    }

    #[test]
    fn collect_preserves_value(e in small_expr(), p in point()) {
        let [x, _, _] = symbols();
        assert_same_value!(e, e.collect(x), p);
    }

    #[test]
    fn trig_polynomial_zero_is_decided(e in small_expr(), k in 1i64..3) {
        // e·(sin² + cos²)^k − e is identically zero.
        let [x, y, _] = symbols();
        let u = x + y;
        let z = e.expand() * (u.sin().powi(2) + u.cos().powi(2)).powi(k) - e.expand();
        let poly_like = !e.expand().depends_on(u.sin()) && !e.expand().depends_on(u.cos());
        prop_assume!(poly_like && is_exact(e));
        prop_assert!(z.expand().dag_size() > 2000 || z.simplify().is_zero(), "{z}");
    }

    #[test]
    fn coefficients_reassemble_polynomials(cs in prop::collection::vec(-5i64..5, 1..5), q in -3i64..3) {
        let [x, y, _] = symbols();
        // A polynomial in x with coefficients polynomial in y, multiplied out.
        let poly = Expr::add_all(cs.iter().enumerate().map(|(i, c)| (y + *c).powi(2) * x.powi(i as i64 + 1)))
            * (x + q);
        let deg = poly.degree(x).unwrap_or(0);
        let back = Expr::add_all((0..=deg).map(|k| poly.coefficient(x, k) * x.powi(k)));
        prop_assert_eq!(back.expand(), poly.expand());
    }

    #[test]
    fn series_error_is_of_the_right_order(
        e in small_expr(),
        a in [-0.8f64..0.8, -0.8f64..0.8],
        dir in [-1.0f64..1.0, -1.0f64..1.0],
        order in 1usize..3,
    ) {
        let [x, y, z] = symbols();
        // Expand about a point with exact coordinates (a dyadic rational near `a`).
        let ax = Expr::rational((a[0] * 8.0).round() as i64, 8).unwrap_or_default();
        let ay = Expr::rational((a[1] * 8.0).round() as i64, 8).unwrap_or_default();
        let e = e.subs(&[(z, Expr::rational(1, 3).unwrap_or_default())]);
        // abs and sign are not smooth where their argument vanishes.
        prop_assume!(!e.functions().iter().any(|f| f == "abs" || f == "sign"));
        let Ok(s) = e.series(&[x, y], &[ax, ay], order) else { return Ok(()) };
        let (px, py) = (ax.eval(&[]).unwrap_or(0.0), ay.eval(&[]).unwrap_or(0.0));
        let err = |h: f64| {
            let p = [px + h * dir[0], py + h * dir[1], 0.0];
            (eval_at(e, p) - eval_at(s, p)).abs()
        };
        let (h, f0) = (0.02, eval_at(e, [px, py, 0.0]));
        prop_assume!(f0.is_finite() && f0.abs() < 1e3);
        let (e1, e2) = (err(h), err(h / 2.0));
        // Points where the function is not smooth (or barely) say nothing about the order.
        prop_assume!(e1.is_finite() && e2.is_finite() && e1 < 1e-3);
        // Error O(h^(order+1)): halving h divides it by about 2^(order+1) (or it is at rounding level).
        let ratio_ok = e2 <= e1 / 2f64.powi(order as i32 + 1) * 1.6 + 1e-9;
        prop_assert!(ratio_ok, "{e}: series {s}, errors {e1} {e2}");
    }
}

#[test]
fn series_coefficients_match_finite_differences() {
    let x = sym("x");
    let f = (x.sin() + 2).log() * x.exp();
    let a = 0.25;
    let c = f.taylor_coefficients(x, Expr::rational(1, 4).unwrap(), 2).unwrap();
    let fv = |t: f64| f.eval(&[(x, t)]).unwrap();
    let h = 1e-3;
    let d1 = (fv(a + h) - fv(a - h)) / (2.0 * h);
    let d2 = (fv(a + h) - 2.0 * fv(a) + fv(a - h)) / (h * h);
    assert!((c[0].eval(&[]).unwrap() - fv(a)).abs() < 1e-12);
    approx::assert_abs_diff_eq!(c[1].eval(&[]).unwrap(), d1, epsilon = 1e-5);
    approx::assert_abs_diff_eq!(c[2].eval(&[]).unwrap(), d2 / 2.0, epsilon = 1e-4);
    let s = f.series(&[x], &[Expr::rational(1, 4).unwrap()], 2).unwrap();
    let t = 0.3;
    let direct = c[0].eval(&[]).unwrap()
        + c[1].eval(&[]).unwrap() * (t - a)
        + c[2].eval(&[]).unwrap() * (t - a).powi(2);
    approx::assert_abs_diff_eq!(s.eval(&[(x, t)]).unwrap(), direct, epsilon = 1e-12);
}
