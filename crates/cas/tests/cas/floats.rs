//! Float literals in canonical forms: 0.0, 1.0 and -1.0 act as exact numbers in construction,
//! values are preserved (checked against plain `f64` arithmetic on the same recipe), and NaN and
//! the infinities are never folded away.

use poincare_cas::{Expr, parse};
use proptest::prelude::*;

fn x() -> Expr {
    Expr::symbol("x")
}

#[test]
fn unit_floats_act_as_exact_numbers() {
    let (x, y) = (x(), Expr::symbol("y"));
    assert_eq!(Expr::float(0.0) * x, Expr::zero());
    assert_eq!(Expr::float(-0.0) * x, Expr::zero());
    assert_eq!(Expr::float(1.0) * x, x);
    assert_eq!(Expr::float(-1.0) * x, -x);
    assert_eq!(x + Expr::float(0.0), x);
    assert_eq!(x.pow(Expr::float(1.0)), x);
    assert_eq!(x.pow(Expr::float(0.0)), Expr::one());
    assert_eq!(x.pow(Expr::float(-1.0)), 1 / x);
    assert_eq!(Expr::float(1.0).pow(x), Expr::one());
    assert_eq!(parse("0.0*x + 1.0*y").unwrap(), y);
    assert_eq!(parse("-0.0*sin(q2) + 0.3*cos(q2)").unwrap(), parse("0.3*cos(q2)").unwrap());
    // Coefficients that become ±1 or 0 by float arithmetic fold the same way.
    assert_eq!(Expr::float(2.0) * x * Expr::float(0.5), x);
    assert_eq!(Expr::float(0.25) * x - Expr::float(0.25) * x, Expr::zero());
    assert_eq!(parse("1.0*x*y - x*y").unwrap(), Expr::zero());
}

#[test]
fn numeric_arithmetic_folds_to_floats() {
    assert_eq!(Expr::float(0.5) + Expr::rational(1, 4).unwrap(), Expr::float(0.75));
    assert_eq!(Expr::float(1.5) * Expr::float(2.0), Expr::float(3.0));
    assert_eq!(Expr::float(0.5).sin(), Expr::float(0.5f64.sin()));
    assert_eq!(Expr::float(0.5).cos(), Expr::float(0.5f64.cos()));
    assert_eq!(Expr::float(2.0).sqrt(), Expr::float(2.0f64.sqrt()));
    // A float standing alone stays a float: its function values and divisions are IEEE's.
    assert_eq!(Expr::float(1.0).sin(), Expr::float(1.0f64.sin()));
    assert_eq!(parse("1/0.0").unwrap(), Expr::float(f64::INFINITY));
    assert_eq!(parse("-0.0").unwrap().as_number().map(|n| n.to_f64().to_bits()), Some((-0.0f64).to_bits()));
}

#[test]
fn float_sums_that_cancel_to_rounding_noise_are_zero() {
    let x = x();
    assert_eq!(Expr::float(0.1) + Expr::float(0.2) - Expr::float(0.3), Expr::float(0.0));
    assert_eq!((Expr::float(0.1) + Expr::float(0.2)) * x - Expr::float(0.3) * x, Expr::zero());
    // A rotation orthogonal only to rounding: c² + s² − 1 leaves no 1e-17 term behind.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let y = Expr::symbol("y");
    assert_eq!(Expr::float(c * c) * y + Expr::float(s * s) * y - y, Expr::zero());
    // A genuine small difference is kept.
    assert_eq!(Expr::float(1.0 + 1e-12) * x - x, Expr::float(1.0 + 1e-12 - 1.0) * x);
}

#[test]
fn float_scaled_sums_stay_whole_and_expand_flat() {
    let [a, b, c, d] = ["a", "b", "c", "d"].map(Expr::symbol);
    let sum = a + b * c + c.sin() + d;
    let scaled = Expr::float(2.5) * sum;
    // Kept as one product (the sum is shared, not copied)…
    assert!(matches!(scaled.node(), poincare_cas::Node::Mul(_, fs) if fs[..] == [sum]));
    // …and as one term of a larger sum, printed with parentheses and read back.
    let e = scaled + Expr::float(0.5) * sum + a;
    assert_eq!(e, Expr::float(3.0) * sum + a);
    assert_eq!(parse(&e.to_string()).unwrap(), e);
    // Expansion returns the flat sum of monomials.
    let flat = parse("3.0*a + 3.0*b*c + 3.0*sin(c) + 3.0*d + a").unwrap().expand();
    assert_eq!(e.expand(), flat);
    assert!(matches!(e.expand().node(), poincare_cas::Node::Add(_, ts) if ts.len() == 4));
    // Exact and unit coefficients distribute as before; short sums always do.
    assert_eq!(2 * sum, 2 * a + 2 * b * c + 2 * c.sin() + 2 * d);
    assert_eq!(Expr::float(2.5) * sum - Expr::float(2.5) * sum, Expr::zero());
    // Mixing a kept-whole sum with its spread-out terms is correct but not merged (the price of
    // sharing): `2.0*(S) - S` stays two parts until expanded.
    let mixed = Expr::float(2.0) * sum - sum;
    assert_eq!(mixed.expand(), sum.expand());
    assert_eq!(Expr::float(2.5) * (a + b), Expr::float(2.5) * a + Expr::float(2.5) * b);
    let at = [(a, 0.3), (b, -1.2), (c, 0.7), (d, 2.0)];
    let direct = 3.0 * (0.3 - 1.2 * 0.7 + 0.7f64.sin() + 2.0) + 0.3;
    assert!((e.eval(&at).unwrap() - direct).abs() < 1e-12);
}

#[test]
fn nan_and_infinity_are_never_folded_away() {
    let is_nan = |e: Expr| e.as_number().is_some_and(|n| n.to_f64().is_nan());
    assert!(is_nan(Expr::float(0.0) * Expr::nan()));
    assert!(is_nan(Expr::zero() * Expr::float(f64::INFINITY)));
    assert!(is_nan(Expr::zero() * Expr::nan()));
    assert!(is_nan(parse("0*inf").unwrap()));
    assert!(is_nan(parse("0.0*nan*x").unwrap().subs(&[(x(), Expr::one())])));
    let inf_x = Expr::float(f64::INFINITY) * x();
    assert_ne!(inf_x, x());
    assert!(inf_x.eval(&[(x(), 2.0)]).unwrap().is_infinite());
    assert_ne!(x() + Expr::nan(), x());
}

/// A recipe evaluated twice: by plain `f64` arithmetic, and as an `Expr` built through the
/// canonical constructors and then evaluated.
#[derive(Clone, Debug)]
enum Recipe {
    Float(f64),
    X,
    Add(Box<Recipe>, Box<Recipe>),
    Mul(Box<Recipe>, Box<Recipe>),
    Pow(Box<Recipe>, f64),
    Sin(Box<Recipe>),
}

impl Recipe {
    fn value(&self, x: f64) -> f64 {
        match self {
            Recipe::Float(v) => *v,
            Recipe::X => x,
            Recipe::Add(a, b) => a.value(x) + b.value(x),
            Recipe::Mul(a, b) => a.value(x) * b.value(x),
            Recipe::Pow(a, k) => a.value(x).powf(*k),
            Recipe::Sin(a) => a.value(x).sin(),
        }
    }

    /// Whether every intermediate value is finite. With an infinity inside (`1/0`), the
    /// algebraically equal forms the constructors choose need not agree in IEEE arithmetic
    /// (`1/(inf + x)` is 0, a rewritten form may give `inf - inf`), so such recipes say nothing
    /// about value preservation.
    fn finite_throughout(&self, x: f64) -> bool {
        let inner = match self {
            Recipe::Float(_) | Recipe::X => true,
            Recipe::Add(a, b) | Recipe::Mul(a, b) => a.finite_throughout(x) && b.finite_throughout(x),
            Recipe::Pow(a, _) | Recipe::Sin(a) => a.finite_throughout(x),
        };
        inner && self.value(x).is_finite()
    }

    fn expr(&self) -> Expr {
        match self {
            Recipe::Float(v) => Expr::float(*v),
            Recipe::X => x(),
            Recipe::Add(a, b) => a.expr() + b.expr(),
            Recipe::Mul(a, b) => a.expr() * b.expr(),
            Recipe::Pow(a, k) => a.expr().pow(Expr::float(*k)),
            Recipe::Sin(a) => a.expr().sin(),
        }
    }
}

fn recipe() -> impl Strategy<Value = Recipe> {
    let leaf = prop_oneof![
        2 => Just(Recipe::X),
        3 => prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 0.5, -2.25, 3.0]).prop_map(Recipe::Float),
        1 => (-10.0f64..10.0).prop_map(Recipe::Float),
    ];
    leaf.prop_recursive(4, 32, 2, |inner| {
        prop_oneof![
            3 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Recipe::Add(Box::new(a), Box::new(b))),
            3 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Recipe::Mul(Box::new(a), Box::new(b))),
            1 => (inner.clone(), prop::sample::select(vec![0.0, 1.0, -1.0, 2.0])).prop_map(|(a, k)| Recipe::Pow(Box::new(a), k)),
            1 => inner.prop_map(|a| Recipe::Sin(Box::new(a))),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn construction_preserves_values(r in recipe(), xv in 0.1f64..3.0) {
        let direct = r.value(xv);
        prop_assume!(r.finite_throughout(xv) && direct.abs() < 1e6);
        let got = r.expr().eval(&[(x(), xv)]).unwrap();
        prop_assert!((got - direct).abs() <= 1e-9 * (1.0 + direct.abs()), "{:?}: {} vs {}", r, got, direct);
    }

    #[test]
    fn unit_float_coefficients_equal_exact_ones(r in recipe()) {
        // A unit float as a coefficient or a sum's constant gives the very same node.
        let e = r.expr();
        prop_assume!(!e.is_number());
        let k = Expr::float(1.0) * e;
        prop_assert_eq!(k, e);
        prop_assert_eq!(Expr::float(-1.0) * e, -e);
        prop_assert_eq!(e + Expr::float(0.0), e);
    }
}
