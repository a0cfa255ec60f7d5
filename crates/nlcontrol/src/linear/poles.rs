//! Characteristic polynomials and pole placement.
//!
//! Single input: Ackermann's formula `K = e_nᵀ 𝒞⁻¹ p(A)`. Several inputs: the cyclic design
//! (Heymann's lemma): with a random `K0` the matrix `A − B K0` is cyclic and, for a random `q`,
//! `(A − B K0, B q)` is controllable; Ackermann on that single-input pair gives `k` and
//! `K = K0 + q k`. The closed-loop eigenvalues are checked numerically and the draw repeated
//! (seeded) if the check fails, so a returned gain always places the poles to tolerance.

use nalgebra::{Complex, DMatrix, DVector};
use poincare_cas::{Expr, Matrix, Number};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::error::NlError;
use crate::linear::matrices::{controllability_matrix, eigenvalues, rank};

/// `det(s I − A)` by the Faddeev–LeVerrier recursion (exact for exact entries), as a polynomial
/// in `s`. Symbolic entries are fine for small matrices.
///
/// # Errors
/// [`NlError::Dimension`] for a non-square matrix.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, Matrix};
/// let (k, s) = (Expr::symbol("k"), Expr::symbol("s"));
/// let a = Matrix::from_rows(vec![vec![Expr::zero(), Expr::one()], vec![-k, Expr::zero()]]).unwrap();
/// let p = poincare_nlcontrol::characteristic_polynomial(&a, s).unwrap();
/// assert_eq!(p, s.powi(2) + k);
/// assert!(poincare_nlcontrol::characteristic_polynomial(&Matrix::zeros(2, 3), s).is_err());
/// ```
pub fn characteristic_polynomial(a: &Matrix, s: Expr) -> Result<Expr, NlError> {
    let n = a.rows();
    if !a.is_square() {
        return Err(NlError::Dimension {
            what: "columns of a square matrix".into(),
            expected: n,
            got: a.cols(),
        });
    }
    let mut coeffs = vec![Expr::zero(); n + 1];
    coeffs[n] = Expr::one();
    let mut mk = Matrix::zeros(n, n);
    for k in 1..=n {
        // M_k = A M_{k−1} + c_{n−k+1} I; c_{n−k} = −tr(A M_k) / k.
        let mut next = a.mul(&mk)?;
        for i in 0..n {
            next[(i, i)] = next[(i, i)] + coeffs[n - k + 1];
        }
        mk = next;
        let am = a.mul(&mk)?;
        let tr = Expr::add_all((0..n).map(|i| am[(i, i)]));
        coeffs[n - k] = (-tr).scale(&Number::rational(1, k as i64).unwrap_or(Number::ONE)).expand();
    }
    Ok(Expr::add_all(coeffs.iter().enumerate().map(|(k, &c)| c * s.powi(k as i64))))
}

/// Real coefficients `[p_0, …, p_{n−1}]` of the monic `Π (s − λ_i)`.
fn poly_from_roots(poles: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for &p in poles {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            next[i + 1] += ci;
            next[i] -= ci * p;
        }
        c = next;
    }
    c.iter().take(poles.len()).map(|z| z.re).collect()
}

/// Whether the closed-loop eigenvalues match the requested poles (greedy nearest matching).
pub(crate) fn poles_match(ev: &[Complex<f64>], poles: &[Complex<f64>], tol: f64) -> bool {
    let mut left: Vec<Complex<f64>> = ev.to_vec();
    poles.iter().all(|p| {
        let Some((i, d)) =
            left.iter().enumerate().map(|(i, e)| (i, (e - p).norm())).min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return false;
        };
        left.remove(i);
        d <= tol * (1.0 + p.norm())
    })
}

fn check_poles(a: &DMatrix<f64>, poles: &[Complex<f64>]) -> Result<(), NlError> {
    if poles.len() != a.nrows() {
        return Err(NlError::Dimension { what: "poles".into(), expected: a.nrows(), got: poles.len() });
    }
    for p in poles {
        if p.im != 0.0 && !poles.iter().any(|q| (q - p.conj()).norm() <= 1e-12 * (1.0 + p.norm())) {
            return Err(NlError::Numeric {
                op: "pole placement".into(),
                detail: format!("pole {p} has no conjugate"),
            });
        }
    }
    Ok(())
}

/// Ackermann's formula: the `1 × n` gain with `eig(A − b K) = poles`.
///
/// # Errors
/// [`NlError::Numeric`] when `(A, b)` is not controllable or poles are not in conjugate pairs.
///
/// # Example
/// ```
/// use nalgebra::{Complex, DMatrix};
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// let k = poincare_nlcontrol::ackermann(&a, &b, &[Complex::new(-1.0, 0.0), Complex::new(-2.0, 0.0)]).unwrap();
/// assert!((k[(0, 0)] - 2.0).abs() < 1e-12 && (k[(0, 1)] - 3.0).abs() < 1e-12);
/// ```
#[allow(non_snake_case)]
pub fn ackermann(
    A: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
) -> Result<DMatrix<f64>, NlError> {
    check_poles(A, poles)?;
    let n = A.nrows();
    let ctrb = controllability_matrix(A, b);
    if rank(&ctrb) < n {
        return Err(NlError::Numeric { op: "ackermann".into(), detail: "(A, b) is not controllable".into() });
    }
    let coeffs = poly_from_roots(poles);
    // p(A) by Horner.
    let mut pa = DMatrix::identity(n, n);
    for k in (0..n).rev() {
        pa = A * pa + DMatrix::identity(n, n) * coeffs[k];
    }
    let mut en = DVector::zeros(n);
    en[n - 1] = 1.0;
    // Row e_nᵀ 𝒞⁻¹ from the transposed solve 𝒞ᵀ z = e_n.
    let z = ctrb.transpose().lu().solve(&en).ok_or_else(|| NlError::Numeric {
        op: "ackermann".into(),
        detail: "singular controllability matrix".into(),
    })?;
    let k = z.transpose() * pa;
    Ok(DMatrix::from_row_slice(1, n, k.as_slice()))
}

/// Pole placement: `K` with `eig(A − B K) = poles`, Ackermann for one input, the checked cyclic
/// design for several.
///
/// # Errors
/// [`NlError::Numeric`] when `(A, B)` is not controllable or no draw passes the check.
#[allow(non_snake_case)]
pub fn place(A: &DMatrix<f64>, B: &DMatrix<f64>, poles: &[Complex<f64>]) -> Result<DMatrix<f64>, NlError> {
    check_poles(A, poles)?;
    let (n, m) = (A.nrows(), B.ncols());
    if m == 1 {
        return ackermann(A, B, poles);
    }
    if rank(&controllability_matrix(A, B)) < n {
        return Err(NlError::Numeric { op: "place".into(), detail: "(A, B) is not controllable".into() });
    }
    let scale = A.amax().max(1.0) / B.amax().max(f64::MIN_POSITIVE);
    let mut rng = StdRng::seed_from_u64(0x9013);
    for _ in 0..50 {
        let k0 = DMatrix::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0) * scale);
        let q = DMatrix::from_fn(m, 1, |_, _| rng.random_range(-1.0..1.0));
        let a1 = A - B * &k0;
        let Ok(k) = ackermann(&a1, &(B * &q), poles) else { continue };
        let gain = k0 + q * k;
        if poles_match(&eigenvalues(&(A - B * &gain)), poles, 1e-6) {
            return Ok(gain);
        }
    }
    Err(NlError::Numeric {
        op: "place".into(),
        detail: "no draw of the cyclic design placed the poles to 1e-6".into(),
    })
}
