//! Linear tools: linearization, controllability/observability, characteristic polynomial, pole
//! placement (Ackermann, MIMO), LQR, all checked numerically.

use approx::assert_relative_eq;
use nalgebra::{Complex, DMatrix};
use poincare_cas::{Expr, Matrix};
use poincare_nlcontrol::models::vanderpol;
use poincare_nlcontrol::{
    ackermann, care_residual, characteristic_polynomial, controllability_matrix, eigenvalues, linearize, lqr,
    observability_matrix, place, rank,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn random(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

#[test]
fn van_der_pol_linearization() {
    let sys = vanderpol::system().unwrap();
    let lin = linearize(&sys, &[]);
    let vals = [(Expr::symbol("omega"), 1.5), (Expr::symbol("xi"), 0.2), (Expr::symbol("mu"), 1.0)];
    let num = lin.numeric(&vals).unwrap();
    let expected = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.25, 2.0 * 1.5 * 0.2]);
    assert_relative_eq!(num.A, expected, epsilon = 1e-12);
    assert_relative_eq!(num.B, DMatrix::from_row_slice(2, 1, &[0.0, 1.0]), epsilon = 1e-12);
    assert_eq!(rank(&controllability_matrix(&num.A, &num.B)), 2);
    assert_eq!(rank(&observability_matrix(&num.A, &num.C)), 2);
    // Observing only the rate of a double integrator is not enough.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    assert_eq!(rank(&observability_matrix(&a, &DMatrix::from_row_slice(1, 2, &[0.0, 1.0]))), 1);
}

#[test]
fn characteristic_polynomial_vanishes_at_the_eigenvalues() {
    let mut rng = StdRng::seed_from_u64(3);
    let s = Expr::symbol("s");
    for n in 2..6 {
        let a = random(&mut rng, n, n);
        let p = characteristic_polynomial(&Matrix::from_nalgebra(&a), s).unwrap();
        for ev in eigenvalues(&a) {
            // Evaluate p at a complex point by Horner on the coefficients p(s) = Σ c_k s^k.
            let coeffs: Vec<f64> = (0..=n)
                .map(|k| {
                    let d = p.diff_n(s, k).subs(&[(s, Expr::zero())]);
                    d.eval(&[]).unwrap() / (1..=k).product::<usize>().max(1) as f64
                })
                .collect();
            let val = coeffs.iter().rev().fold(Complex::new(0.0, 0.0), |acc, &c| acc * ev + c);
            assert!(val.norm() < 1e-9, "n = {n}: p({ev}) = {val}");
        }
    }
}

#[test]
fn ackermann_and_mimo_placement_place_the_poles() {
    let mut rng = StdRng::seed_from_u64(7);
    let poles: Vec<Complex<f64>> = vec![
        Complex::new(-1.0, 0.0),
        Complex::new(-2.0, 1.0),
        Complex::new(-2.0, -1.0),
        Complex::new(-3.0, 0.0),
        Complex::new(-4.0, 0.0),
    ];
    for m in 1..=3 {
        let a = random(&mut rng, 5, 5);
        let b = random(&mut rng, 5, m);
        let k = if m == 1 { ackermann(&a, &b, &poles).unwrap() } else { place(&a, &b, &poles).unwrap() };
        assert_eq!(k.shape(), (m, 5));
        let ev = eigenvalues(&(&a - &b * &k));
        let mut want = poles.clone();
        want.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        for (e, w) in ev.iter().zip(&want) {
            assert!((e - w).norm() < 1e-6, "m = {m}: {ev:?}");
        }
    }
    // Uncontrollable pair.
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
    let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
    assert!(ackermann(&a, &b, &poles[..2]).is_err());
}

#[test]
fn lqr_solves_the_riccati_equation_and_stabilizes() {
    let mut rng = StdRng::seed_from_u64(11);
    for (n, m) in [(2, 1), (4, 2), (6, 3)] {
        let a = random(&mut rng, n, n) * 2.0;
        let b = random(&mut rng, n, m);
        let cq = random(&mut rng, n, n);
        let q = cq.transpose() * &cq + DMatrix::identity(n, n) * 0.1;
        let r = DMatrix::identity(m, m) * 0.5;
        let sol = lqr(&a, &b, &q, &r).unwrap();
        assert!(care_residual(&a, &b, &q, &r, &sol.P) < 1e-9);
        assert!(sol.P.clone().symmetric_eigenvalues().iter().all(|&l| l > 0.0));
        assert!(eigenvalues(&(&a - &b * &sol.K)).iter().all(|e| e.re < 0.0));
    }
    // Scalar closed form: a p + p a − p² b²/r + q = 0.
    let (a, b, q, r) = (0.7, 2.0, 3.0, 0.25);
    let sol = lqr(
        &DMatrix::from_element(1, 1, a),
        &DMatrix::from_element(1, 1, b),
        &DMatrix::from_element(1, 1, q),
        &DMatrix::from_element(1, 1, r),
    )
    .unwrap();
    let p = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
    assert_relative_eq!(sol.P[(0, 0)], p, max_relative = 1e-10);
}
