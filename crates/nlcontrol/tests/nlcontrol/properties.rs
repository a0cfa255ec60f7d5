//! Property tests of the geometric tools on random polynomial/trigonometric fields: the bracket
//! is antisymmetric, and `L_[f,g] h = L_f L_g h − L_g L_f h` holds at random points.

use poincare_cas::{Expr, Matrix, eval_all};
use poincare_nlcontrol::{Generic, ZeroTest, lie_bracket, lie_derivative};
use proptest::prelude::*;
use rustc_hash::FxHashMap;

fn fields(c: &[i64]) -> (Vec<Expr>, Vec<Expr>, Expr, Vec<Expr>) {
    let x = Expr::symbols("x", 2);
    let k = |i: usize| Expr::int(c[i]);
    let f = vec![x[1] + k(0) * x[0].powi(2), k(1) * x[0] + k(2) * x[1].sin()];
    let g = vec![k(3) * x[0].cos(), 1 + k(4) * x[0].powi(2) * x[1]];
    let h = x[0] * x[1] + k(5) * x[1].powi(3);
    (f, g, h, x)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn bracket_identities(c in prop::collection::vec(-4i64..=4, 6), p in prop::collection::vec(-1.5f64..1.5, 2)) {
        let (f, g, h, x) = fields(&c);
        let fg = lie_bracket(&f, &g, &x).unwrap();
        let gf = lie_bracket(&g, &f, &x).unwrap();
        let zt = Generic::default();
        for (a, b) in fg.iter().zip(&gf) {
            prop_assert!(zt.is_zero(*a + *b));
        }
        let lhs = lie_derivative(&fg, h, &x, 1);
        let rhs = lie_derivative(&f, lie_derivative(&g, h, &x, 1), &x, 1)
            - lie_derivative(&g, lie_derivative(&f, h, &x, 1), &x, 1);
        let vals: FxHashMap<Expr, f64> = x.iter().copied().zip(p).collect();
        let v = eval_all(&[lhs, rhs], &vals).unwrap();
        prop_assert!((v[0] - v[1]).abs() <= 1e-9 * (1.0 + v[0].abs()), "{} vs {}", v[0], v[1]);
    }
}

/// A random single-input field pair on three states whose distribution ranks vary with `c`
/// (zero coefficients remove couplings).
fn fields3(c: &[i64]) -> (Vec<Expr>, Matrix, Vec<Expr>, Vec<Expr>) {
    let x = Expr::symbols("x", 3);
    let k = |i: usize| Expr::int(c[i]);
    let f = vec![k(0) * x[1] + k(1) * x[2].sin(), k(2) * x[2] + k(3) * x[0].powi(2), k(4) * x[0] * x[1]];
    let g = Matrix::column(&[k(5), 1 + k(6) * x[0].powi(2), k(7) * x[1]]);
    let h = vec![x[0] + k(8) * x[2].powi(2)];
    (f, g, h, x)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The early-stopping ranks equal the ranks of the whole distribution and codistribution.
    #[test]
    fn early_stopping_ranks_equal_the_full_ranks(c in prop::collection::vec(-2i64..=2, 9)) {
        let (f, g, h, x) = fields3(&c);
        let zt = Generic::default();
        let full = zt.rank(&poincare_nlcontrol::controllability_distribution(&f, &g, &x).unwrap());
        prop_assert_eq!(poincare_nlcontrol::controllability_rank(&f, &g, &x, &zt).unwrap().0, full);
        let full = zt.rank(&poincare_nlcontrol::observability_codistribution(&f, &h, &x));
        prop_assert_eq!(poincare_nlcontrol::observability_rank(&f, &h, &x, &zt), full);
    }
}
