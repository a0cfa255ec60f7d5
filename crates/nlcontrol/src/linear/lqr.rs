//! Continuous-time LQR: the stabilizing solution of `AᵀP + PA − PBR⁻¹BᵀP + Q = 0` from the
//! stable invariant subspace of the Hamiltonian `[[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]]`, computed with the
//! matrix sign function (scaled Newton iteration), then checked by the Riccati residual.

use nalgebra::DMatrix;

use crate::error::NlError;

/// The LQR solution: `u = −K x`.
#[derive(Clone, Debug, PartialEq)]
#[allow(non_snake_case)]
pub struct Lqr {
    /// The gain `K = R⁻¹BᵀP`.
    pub K: DMatrix<f64>,
    /// The stabilizing Riccati solution.
    pub P: DMatrix<f64>,
    /// `‖AᵀP + PA − PBR⁻¹BᵀP + Q‖_F / (1 + ‖P‖_F)`.
    pub residual: f64,
}

/// The Frobenius norm of the Riccati residual, relative to `1 + ‖P‖`.
#[allow(non_snake_case)]
pub fn care_residual(
    A: &DMatrix<f64>,
    B: &DMatrix<f64>,
    Q: &DMatrix<f64>,
    R: &DMatrix<f64>,
    P: &DMatrix<f64>,
) -> f64 {
    let rinv =
        R.clone().try_inverse().unwrap_or_else(|| DMatrix::from_element(R.nrows(), R.ncols(), f64::NAN));
    let res = A.transpose() * P + P * A - P * B * rinv * B.transpose() * P + Q;
    res.norm() / (1.0 + P.norm())
}

/// Solves the continuous-time LQR problem.
///
/// # Errors
/// [`NlError::Dimension`] for inconsistent sizes; [`NlError::Numeric`] when `R` is singular,
/// the sign iteration does not converge (eigenvalues on the imaginary axis: `(A, B)` not
/// stabilizable or `(Q, A)` not detectable), or the residual check fails.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_row_slice(1, 1, &[1.0]);
/// let b = DMatrix::from_row_slice(1, 1, &[1.0]);
/// let one = DMatrix::identity(1, 1);
/// let s = poincare_nlcontrol::lqr(&a, &b, &one, &one).unwrap();
/// assert!((s.P[(0, 0)] - (1.0 + 2f64.sqrt())).abs() < 1e-9);
/// ```
#[allow(non_snake_case)]
pub fn lqr(A: &DMatrix<f64>, B: &DMatrix<f64>, Q: &DMatrix<f64>, R: &DMatrix<f64>) -> Result<Lqr, NlError> {
    let n = A.nrows();
    let m = B.ncols();
    for (what, got, expected) in [
        ("columns of A", A.ncols(), n),
        ("rows of B", B.nrows(), n),
        ("rows of Q", Q.nrows(), n),
        ("columns of Q", Q.ncols(), n),
        ("rows of R", R.nrows(), m),
        ("columns of R", R.ncols(), m),
    ] {
        if got != expected {
            return Err(NlError::Dimension { what: what.into(), expected, got });
        }
    }
    let num = |detail: &str| NlError::Numeric { op: "lqr".into(), detail: detail.into() };
    let rinv = R.clone().try_inverse().ok_or_else(|| num("R is singular"))?;
    let G = B * rinv.clone() * B.transpose();
    let mut H = DMatrix::zeros(2 * n, 2 * n);
    H.view_mut((0, 0), (n, n)).copy_from(A);
    H.view_mut((0, n), (n, n)).copy_from(&(-&G));
    H.view_mut((n, 0), (n, n)).copy_from(&(-Q));
    H.view_mut((n, n), (n, n)).copy_from(&(-A.transpose()));
    let mut Z = H;
    let mut converged = false;
    for _ in 0..100 {
        let Zi = Z
            .clone()
            .try_inverse()
            .ok_or_else(|| num("Hamiltonian has eigenvalues on the imaginary axis"))?;
        // Determinant scaling speeds up the early iterations.
        let det = Z.determinant().abs();
        let c = if det.is_finite() && det > 0.0 { det.powf(-1.0 / (2.0 * n as f64)) } else { 1.0 };
        let next = (&Z * c + Zi / c) * 0.5;
        let delta = (&next - &Z).norm();
        Z = next;
        if delta <= 1e-13 * Z.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(num("the sign iteration did not converge"));
    }
    // Stable subspace span [I; P] = kernel of (sign(H) + I): [W12; W22 + I] P = −[W11 + I; W21].
    let I = DMatrix::<f64>::identity(n, n);
    let w11 = Z.view((0, 0), (n, n)).into_owned();
    let w12 = Z.view((0, n), (n, n)).into_owned();
    let w21 = Z.view((n, 0), (n, n)).into_owned();
    let w22 = Z.view((n, n), (n, n)).into_owned();
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w12);
    lhs.view_mut((n, 0), (n, n)).copy_from(&(w22 + &I));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(w11 + &I)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w21));
    let svd = lhs.svd(true, true);
    let P = svd.solve(&rhs, 1e-14).map_err(|_| num("least-squares solve for P failed"))?;
    let P = (&P + P.transpose()) * 0.5;
    let residual = care_residual(A, B, Q, R, &P);
    if !residual.is_finite() || residual > 1e-8 {
        return Err(num(&format!("Riccati residual {residual:e} too large")));
    }
    let K = rinv * B.transpose() * &P;
    Ok(Lqr { K, P, residual })
}
