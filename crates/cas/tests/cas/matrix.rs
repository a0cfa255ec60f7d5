//! Matrices of expressions, checked numerically: products and transposes against `nalgebra`
//! products of the evaluated factors, Jacobians against central differences, determinants and
//! inverses against `nalgebra`, generic ranks of matrices of known rank.

use crate::common;

use common::{close, expr, point, symbols};
use nalgebra::DMatrix;
use poincare_cas::{CasError, Expr, Matrix, RankMethod};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn at(p: [f64; 3]) -> Vec<(Expr, f64)> {
    let [x, y, z] = symbols();
    vec![(x, p[0]), (y, p[1]), (z, p[2])]
}

fn matrix(rows: usize, cols: usize) -> impl Strategy<Value = Matrix> {
    prop::collection::vec(expr(), rows * cols).prop_map(move |d| Matrix::new(rows, cols, d).unwrap())
}

/// `m` with every entry that is not finite at `p`, or huge (at or next to a pole, where its
/// value is rounding noise such as `1/tan(π)`), replaced by one, so that random cases are not
/// wasted on poles and domain errors.
fn tame(m: &Matrix, p: [f64; 3]) -> Matrix {
    m.map(|e| if e.eval(&at(p)).is_ok_and(|v| v.abs() < 1e6) { e } else { Expr::one() })
}

fn finite(m: &DMatrix<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
}

fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
    assert_eq!(a.shape(), b.shape());
    for (x, y) in a.iter().zip(b.iter()) {
        assert!(close(*x, *y, tol), "{a} vs {b}");
    }
}

/// The scale of the entries of a product (for a relative tolerance where terms cancel).
fn product_scale(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a.abs() * b.abs()).max()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn products_and_transposes_match_numeric(a in matrix(2, 3), b in matrix(3, 2), c in matrix(2, 3), p in point()) {
        let (a, b, c) = (tame(&a, p), tame(&b, p), tame(&c, p));
        let (na, nb, nc) = (a.eval_nalgebra(&at(p)).unwrap(), b.eval_nalgebra(&at(p)).unwrap(), c.eval_nalgebra(&at(p)).unwrap());
        prop_assume!(finite(&na) && finite(&nb) && finite(&nc));
        let scale = 1.0 + product_scale(&na, &nb);
        let ab = a.mul(&b).unwrap().eval_nalgebra(&at(p)).unwrap();
        let diff = (&ab - &na * &nb).amax();
        prop_assert!(diff <= 1e-9 * scale, "{diff} at scale {scale}");
        let bt_at = b.transpose().mul(&a.transpose()).unwrap().eval_nalgebra(&at(p)).unwrap();
        prop_assert!((&bt_at - ab.transpose()).amax() <= 1e-9 * scale);
        assert_close(&a.add(&c).unwrap().eval_nalgebra(&at(p)).unwrap(), &(&na + &nc), 1e-9);
        assert_close(&a.sub(&c).unwrap().eval_nalgebra(&at(p)).unwrap(), &(&na - &nc), 1e-9);
        assert_close(&(-&a).eval_nalgebra(&at(p)).unwrap(), &(-&na), 0.0);
        let v = b.col_vec(0).unwrap();
        let av = Matrix::column(&a.mul_vec(&v).unwrap()).eval_nalgebra(&at(p)).unwrap();
        prop_assert!((&av - &na * nb.column(0)).amax() <= 1e-9 * scale);
        let k = b.get(1, 1).unwrap();
        let ka = a.scale(k).eval_nalgebra(&at(p)).unwrap();
        assert_close(&ka, &(&na * nb[(1, 1)]), 1e-9);
        let faer = a.eval_faer(&at(p)).unwrap();
        for i in 0..2 {
            for j in 0..3 {
                prop_assert_eq!(faer[(i, j)].to_bits(), na[(i, j)].to_bits());
            }
        }
    }

    #[test]
    fn jacobian_matches_central_differences(fs in prop::collection::vec(expr(), 3), p in point()) {
        let fs = tame(&Matrix::column(&fs), p).into_vec();
        let xs = symbols();
        let j = Matrix::jacobian(&fs, &xs).eval_nalgebra(&at(p)).unwrap();
        let f = Matrix::column(&fs);
        let value = |q: [f64; 3]| f.eval_nalgebra(&at(q)).unwrap();
        let f0 = value(p);
        prop_assume!(finite(&f0) && finite(&j));
        for (col, _) in xs.iter().enumerate() {
            let fd = |h: f64| {
                let (mut lo, mut hi) = (p, p);
                lo[col] -= h;
                hi[col] += h;
                (value(hi) - value(lo)) / (2.0 * h)
            };
            let (coarse, fine) = (fd(1e-4), fd(1e-5));
            for row in 0..fs.len() {
                let (c, d) = (coarse[row], fine[row]);
                // Rounding in f(p ± h), amplified by 1/h.
                let noise = 1e-15 * (1.0 + f0[row].abs()) / 1e-5;
                // Only where the difference quotient has converged (no pole or kink nearby) and
                // is not swamped by rounding.
                let converged = (c - d).abs() <= 1e-6 * (1.0 + d.abs()) && noise <= 1e-7 * (1.0 + d.abs());
                if c.is_finite() && d.is_finite() && converged {
                    prop_assert!(close(j[(row, col)], d, 1e-5), "d{}/d{}: {} vs {}", fs[row], xs[col], j[(row, col)], d);
                }
            }
        }
    }

    #[test]
    fn determinant_matches_numeric(a in matrix(3, 3), b in matrix(4, 4), p in point()) {
        for m in [tame(&a, p), tame(&b, p)] {
            let n = m.eval_nalgebra(&at(p)).unwrap();
            // Hadamard's bound |det| ≤ Π‖rowᵢ‖ sets the scale of the rounding error.
            let scale: f64 = n.row_iter().map(|r| 1.0 + r.norm()).product();
            let d = m.det().unwrap().eval(&at(p)).unwrap();
            prop_assert!((d - n.determinant()).abs() <= 1e-9 * scale, "{} vs {}", d, n.determinant());
        }
    }

    #[test]
    fn inverse_times_matrix_is_identity(a in matrix(3, 3), p in point()) {
        let a = tame(&a, p);
        let n = a.eval_nalgebra(&at(p)).unwrap();
        let scale: f64 = n.row_iter().map(|r| r.norm()).product();
        // Well-conditioned points only: the check is about the formula, not about rounding.
        prop_assume!(n.determinant().abs() > 1e-3 * scale && scale > 1e-6);
        match a.inverse() {
            Ok(inv) => {
                let ni = inv.eval_nalgebra(&at(p)).unwrap();
                let err = (&ni * &n - DMatrix::<f64>::identity(3, 3)).amax();
                prop_assert!(err <= 1e-6, "error {}", err);
            }
            Err(e) => prop_assert!(false, "{} at a point with nonzero determinant", e),
        }
    }
}

/// Matrices in the exact class (polynomials, rational functions, trig of linear combinations).
fn exact_entries() -> Vec<Expr> {
    let [x, y, z] = symbols();
    vec![
        x + y.powi(2),
        x.sin(),
        (y - z).cos() * z,
        1 / (x + 3),
        x * y * z - 1,
        (2 * x + y).sin().powi(2),
        z.powi(3),
        (x / 2).tan(),
        y - x,
        Expr::int(7),
    ]
}

fn rng() -> StdRng {
    StdRng::seed_from_u64(2026)
}

#[test]
fn products_of_thin_matrices_have_the_inner_rank() {
    let e = exact_entries();
    let u = Matrix::new(4, 2, e[..8].to_vec()).unwrap();
    let v = Matrix::new(2, 5, [&e[2..], &e[..2]].concat()).unwrap();
    let m = u.mul(&v).unwrap();
    let r = m.rank_generic_with(&mut rng()).unwrap();
    assert_eq!((r.rank, r.method), (2, RankMethod::Exact));
    assert_eq!(r.points, 2);
    let r = m.transpose().rank_generic_with(&mut rng()).unwrap();
    assert_eq!(r.rank, 2);
    // Adding an independent rank-one term raises the rank by one.
    let w = Matrix::column(&e[..4]).mul(&Matrix::row(&e[5..])).unwrap();
    assert_eq!(m.add(&w).unwrap().rank_generic_with(&mut rng()).unwrap().rank, 3);
    // Full rank stops at the first point.
    let r = Matrix::new(3, 3, e[..9].to_vec()).unwrap().rank_generic_with(&mut rng()).unwrap();
    assert_eq!((r.rank, r.points), (3, 1));
}

#[test]
fn trig_identities_give_exact_rank_deficiency() {
    let [x, y, _] = symbols();
    let one = x.sin().powi(2) + x.cos().powi(2);
    let m = Matrix::from_rows(vec![vec![one, Expr::one()], vec![Expr::int(2), Expr::int(2)]]).unwrap();
    let r = m.rank_generic_with(&mut rng()).unwrap();
    assert_eq!((r.rank, r.method), (1, RankMethod::Exact));

    let expanded = x.sin() * y.cos() + x.cos() * y.sin();
    let m = Matrix::from_rows(vec![vec![(x + y).sin(), expanded], vec![x * y, x * y]]).unwrap();
    assert_eq!(m.rank_generic_with(&mut rng()).unwrap().rank, 1);
    // Changing one sign makes the rows independent.
    let wrong = x.sin() * y.cos() - x.cos() * y.sin();
    let m = Matrix::from_rows(vec![vec![(x + y).sin(), wrong], vec![x * y, x * y]]).unwrap();
    assert_eq!(m.rank_generic_with(&mut rng()).unwrap().rank, 2);

    // A rotation has full rank; two spellings of the double-angle row are dependent.
    let rot = Matrix::from_rows(vec![vec![x.cos(), -x.sin()], vec![x.sin(), x.cos()]]).unwrap();
    assert_eq!(rot.rank_generic_with(&mut rng()).unwrap().rank, 2);
    let m = Matrix::from_rows(vec![
        vec![(2 * x).cos(), (2 * x).sin()],
        vec![x.cos().powi(2) - x.sin().powi(2), 2 * x.sin() * x.cos()],
    ])
    .unwrap();
    assert_eq!(m.rank_generic_with(&mut rng()).unwrap().rank, 1);
}

#[test]
fn numeric_route_ranks() {
    let [x, y, z] = symbols();
    let u = Matrix::column(&[x.exp(), y.log(), z.sqrt(), x.sinh()]);
    let v = Matrix::row(&[y.atan(), (x * z).exp(), Expr::float(0.25)]);
    let m = u.mul(&v).unwrap();
    let r = m.rank_generic_with(&mut rng()).unwrap();
    assert_eq!(r.rank, 1);
    assert!(matches!(r.method, RankMethod::Numeric { .. }));
    let m =
        m.add(&Matrix::column(&[x, y, z, Expr::one()]).mul(&Matrix::row(&[y, z.exp(), x])).unwrap()).unwrap();
    assert_eq!(m.rank_generic_with(&mut rng()).unwrap().rank, 2);
}

#[test]
fn zero_matrix_and_empty_shapes_have_rank_zero() {
    assert_eq!(Matrix::zeros(3, 2).rank_generic().unwrap().rank, 0);
    assert_eq!(Matrix::zeros(0, 4).rank_generic().unwrap().rank, 0);
    assert!(Matrix::zeros(2, 2).is_zero_generic());
    let x = Expr::symbol("x");
    assert!(!Matrix::row(&[Expr::zero(), x]).is_zero_generic());
}

#[test]
fn solve_satisfies_the_system() {
    let e = exact_entries();
    let a = Matrix::new(3, 3, e[..9].to_vec()).unwrap();
    let b = Matrix::new(3, 2, e[4..10].to_vec()).unwrap();
    let sol = a.solve(&b).unwrap();
    let p = at([0.3, -0.7, 1.1]);
    let (na, nb, ns) =
        (a.eval_nalgebra(&p).unwrap(), b.eval_nalgebra(&p).unwrap(), sol.eval_nalgebra(&p).unwrap());
    assert!((&na * &ns - &nb).amax() < 1e-10);
    let expected = na.lu().solve(&nb).unwrap();
    assert!((ns - expected).amax() < 1e-10);
}

#[test]
fn inverse_is_exact_as_checked_by_the_generic_zero_test() {
    let e = exact_entries();
    let a = Matrix::new(3, 3, e[1..10].to_vec()).unwrap();
    let residual = a.inverse().unwrap().mul(&a).unwrap().sub(&Matrix::identity(3)).unwrap();
    assert!(residual.is_zero_generic_with(&mut rng()));
    // The check is not vacuous: a perturbed inverse fails it.
    let wrong = a.inverse().unwrap().add(&Matrix::diagonal(&[Expr::zero(), Expr::zero(), e[0]])).unwrap();
    assert!(!wrong.mul(&a).unwrap().sub(&Matrix::identity(3)).unwrap().is_zero_generic_with(&mut rng()));
}

#[test]
fn inverse_with_takes_the_callers_zero_test() {
    let e = exact_entries();
    let a = Matrix::new(3, 3, e[1..10].to_vec()).unwrap();
    // Any test that keeps a nonzero determinant gives the inverse of `inverse`.
    assert_eq!(a.inverse_with(|d| d.simplify().is_zero()).unwrap(), a.inverse().unwrap());
    // A determinant zero only through sin² + cos² = 1: the canonical form misses it, the
    // simplifying test sees it and the matrix is refused as singular.
    let x = Expr::symbol("x");
    let one = x.sin().powi(2) + x.cos().powi(2);
    let s = Matrix::from_rows(vec![vec![one, x], vec![Expr::one(), x]]).unwrap();
    assert!(s.inverse_with(Expr::is_zero).is_ok());
    assert_eq!(
        s.inverse_with(|d| d.simplify().is_zero()),
        Err(CasError::Singular { op: "Matrix::inverse_with" })
    );
    assert!(matches!(Matrix::zeros(2, 3).inverse_with(|_| false), Err(CasError::Dimension { .. })));
    assert!(matches!(Matrix::identity(9).inverse_with(|_| false), Err(CasError::TooLarge { .. })));
    assert_eq!(Matrix::zeros(0, 0).inverse_with(|_| false).unwrap(), Matrix::zeros(0, 0));
}

#[test]
fn row_and_column_exchanges_are_shape_checked() {
    let e = exact_entries();
    let m = Matrix::new(2, 3, e[..6].to_vec()).unwrap();
    let mut r = m.clone();
    r.swap_rows(0, 1).unwrap();
    assert_eq!(r, m.select(&[1, 0], &[0, 1, 2]).unwrap());
    let mut c = m.clone();
    c.swap_columns(2, 0).unwrap();
    assert_eq!(c, m.select(&[0, 1], &[2, 1, 0]).unwrap());
    assert!(matches!(r.swap_rows(0, 2), Err(CasError::Dimension { .. })));
    assert!(matches!(c.swap_columns(3, 0), Err(CasError::Dimension { .. })));
    assert_eq!(m.without_row(0), m.select(&[1], &[0, 1, 2]).unwrap());
    assert_eq!(m.without_row(2), m);
    assert_eq!(Matrix::zeros(1, 0).without_row(0).shape(), (0, 0));
}

#[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
struct ByRows {
    #[serde(with = "poincare_cas::matrix_rows")]
    m: Matrix,
}

#[test]
fn the_list_of_rows_form_round_trips_plain_and_shared() {
    let e = exact_entries();
    let v = ByRows { m: Matrix::new(2, 3, e[..6].to_vec()).unwrap() };
    let plain = serde_json::to_value(&v).unwrap();
    let rows = plain["m"].as_array().unwrap();
    assert_eq!((rows.len(), rows[0].as_array().unwrap().len()), (2, 3));
    assert_eq!(serde_json::from_value::<ByRows>(plain).unwrap(), v);
    let shared = poincare_cas::to_shared_json(&v).unwrap();
    assert_eq!(poincare_cas::from_shared_json::<ByRows>(&shared).unwrap(), v);
    let columns = ByRows { m: Matrix::zeros(3, 0) };
    assert_eq!(serde_json::from_value::<ByRows>(serde_json::to_value(&columns).unwrap()).unwrap(), columns);
    assert!(serde_json::from_str::<ByRows>(r#"{"m": [["1", "2"], ["3"]]}"#).is_err());
}

#[test]
fn dimension_errors_are_values() {
    let (a, b) = (Matrix::zeros(2, 3), Matrix::zeros(3, 3));
    assert!(matches!(a.add(&b), Err(CasError::Dimension { .. })));
    assert!(matches!(a.sub(&b), Err(CasError::Dimension { .. })));
    assert!(matches!(b.mul(&a), Err(CasError::Dimension { .. })));
    assert!(a.mul(&b).is_ok());
    assert!(matches!(a.hstack(&b), Err(CasError::Dimension { .. })));
    assert!(matches!(a.vstack(&Matrix::zeros(1, 2)), Err(CasError::Dimension { .. })));
    assert!(matches!(a.det(), Err(CasError::Dimension { .. })));
    assert!(matches!(a.inverse(), Err(CasError::Dimension { .. })));
    assert!(matches!(Matrix::from_rows(vec![vec![Expr::one()], vec![]]), Err(CasError::Dimension { .. })));
    assert!(matches!(Matrix::new(2, 2, vec![Expr::one(); 3]), Err(CasError::Dimension { .. })));
    assert!(matches!(Matrix::identity(9).det(), Err(CasError::TooLarge { .. })));
    let y = Expr::symbol("unbound");
    assert_eq!(
        Matrix::column(&[y]).eval_faer(&[]).unwrap_err(),
        CasError::UnboundSymbol { name: "unbound".into() }
    );
}

/// The magnetic-bearing right-hand side of `benchmarks/magbear.md`, with its values.
fn magbear() -> (Vec<Expr>, Vec<Expr>) {
    let x = Expr::symbols("x", 18);
    let u = Expr::symbols("u", 8);
    let p = Expr::symbol("p");
    let pi = std::f64::consts::PI;
    let (mu0, area, turns, d0, h, sigma) = (4e-7 * pi, 1e-3, 200.0, 5e-4, 0.01, pi / 12.0);
    let k = 1.0 / (mu0 * area);
    let (cs, sn) = (sigma.cos(), sigma.sin());
    let m = 2.0 * cs * k * (1.0 + 2.0 * d0 / (pi * h)) * (0.002105f64.powi(2) - 0.002061f64.powi(2)) / 9.81;
    let r = 43.284433 / (d0 * 0.002061) * mu0 * area * turns / 2.0;
    let (l, jx, jy, alpha, beta, gamma, g) = (0.2, 0.037, 0.635, 1e3, 1e4, 10.0, -9.81);
    let mg = m * g / 2.0;
    let (h1, h2) = ((l * l / jy + 1.0 / m) * cs, (l * l / jy - 1.0 / m) * cs);
    let ran = 2.0 * r / (mu0 * area * turns);
    let v0 = [43.284433, 44.208506, 43.284433, 44.208506, 44.208506, 44.208506, 44.208506, 44.208506];
    let gap = |i: usize| {
        let (j, s) = (i / 2, if i.is_multiple_of(2) { 1.0 } else { -1.0 });
        d0 + s * x[j]
    };
    let force: Vec<Expr> = (0..8).map(|i| k * x[10 + i].powi(2) * (1.0 + 2.0 * gap(i) / (pi * h))).collect();
    let f = |i: usize| force[i - 1];
    let gyro = p * (jx / (2.0 * jy));
    let mut rhs: Vec<Expr> = (5..10).map(|i| x[i]).collect();
    rhs.push(
        alpha / (2.0 * m) * (x[0] + x[1]) - gyro * (x[7] - x[8]) - h1 * ((f(1) - f(2)) * cs - mg)
            + h2 * ((f(3) - f(4)) * cs - mg),
    );
    rhs.push(
        alpha / (2.0 * m) * (x[0] + x[1]) + gyro * (x[7] - x[8]) - h1 * ((f(3) - f(4)) * cs - mg)
            + h2 * ((f(1) - f(2)) * cs - mg),
    );
    rhs.push(
        alpha / (2.0 * m) * (x[2] + x[3]) + gyro * (x[5] - x[6]) - h1 * (f(5) - f(6)) * cs
            + h2 * (f(7) - f(8)) * cs,
    );
    rhs.push(
        alpha / (2.0 * m) * (x[2] + x[3]) - gyro * (x[5] - x[6]) - h1 * (f(7) - f(8)) * cs
            + h2 * (f(5) - f(6)) * cs,
    );
    rhs.push(
        -beta / m * x[4] - 2.0 * gamma / m * x[9]
            + sn / m * ((f(1) + f(2) + f(5) + f(6)) - (f(3) + f(4) + f(7) + f(8))),
    );
    for i in 0..8 {
        rhs.push((v0[i] + u[i] - ran * gap(i) * x[10 + i]) / turns);
    }
    (rhs, x)
}

#[test]
fn magbear_jacobian_matches_central_differences() {
    let (f, x) = magbear();
    let j = Matrix::jacobian(&f, &x);
    assert_eq!(j.shape(), (18, 18));
    let mut point: Vec<(Expr, f64)> = x
        .iter()
        .enumerate()
        .map(|(i, s)| (*s, if i < 10 { 1e-5 * (i as f64 - 4.5) } else { 0.0021 }))
        .collect();
    point.extend(Expr::symbols("u", 8).into_iter().map(|s| (s, 0.1)));
    point.push((Expr::symbol("p"), 1e4));
    let nj = j.eval_nalgebra(&point).unwrap();
    let fvec = Matrix::column(&f);
    for (col, _) in x.iter().enumerate() {
        let h = if col < 10 { 1e-8 } else { 1e-7 };
        let (mut lo, mut hi) = (point.clone(), point.clone());
        lo[col].1 -= h;
        hi[col].1 += h;
        let fd = (fvec.eval_nalgebra(&hi).unwrap() - fvec.eval_nalgebra(&lo).unwrap()) / (2.0 * h);
        for row in 0..18 {
            assert!(
                close(nj[(row, col)], fd[row], 1e-6),
                "({row}, {col}): {} vs {}",
                nj[(row, col)],
                fd[row]
            );
        }
    }
    // The flux columns of the input matrix ∂f/∂u are 1/N on the diagonal: rank 8.
    let b = Matrix::jacobian(&f, &Expr::symbols("u", 8));
    assert_eq!(b.rank_generic_with(&mut rng()).unwrap().rank, 8);
}
