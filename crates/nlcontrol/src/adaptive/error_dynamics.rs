//! The linear error dynamics every adaptive design here is built on: the gains of
//! `e^(r) + k_{r−1} e^(r−1) + … + k_0 e = 0` from requested poles, its companion matrix, and the
//! solution `P` of the Lyapunov equation `AᵀP + PA = −I`.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::NlError;

/// Relative size of the imaginary part of a characteristic coefficient above which the pole
/// set is not closed under conjugation.
const CONJUGATE_TOL: f64 = 1e-9;

/// The companion data of one output's error dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorDynamics {
    /// `[k_0, …, k_{r−1}]`: `e^(r) = −Σ k_j e^(j)` has the requested poles.
    pub gains: Vec<f64>,
    /// Companion matrix `A` (`r × r`, row-major), last row `−k`.
    pub a: DMatrix<f64>,
    /// The symmetric positive definite solution of `AᵀP + PA = −I`.
    pub p: DMatrix<f64>,
}

/// Gains, companion matrix and Lyapunov matrix for the poles of one output.
///
/// # Errors
/// [`NlError::NotApplicable`] when a pole has non-negative real part, is not finite, or the
/// set is not closed under conjugation; [`NlError::Numeric`] if the Lyapunov solve fails.
///
/// # Example
/// ```
/// use nalgebra::Complex;
/// use poincare_nlcontrol::adaptive::error_dynamics;
/// let ed = error_dynamics(&[Complex::from(-1.0), Complex::from(-2.0)], "output y1").unwrap();
/// assert_eq!(ed.gains, vec![2.0, 3.0]);
/// ```
pub fn error_dynamics(poles: &[Complex<f64>], what: &str) -> Result<ErrorDynamics, NlError> {
    let reject = |reason: String| NlError::NotApplicable { method: "adaptive tracking".into(), reason };
    if poles.is_empty() {
        return Err(reject(format!("no poles given for {what}")));
    }
    for p in poles {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(reject(format!("pole {p} of {what} is not finite")));
        }
        if p.re >= 0.0 {
            return Err(reject(format!("pole {p} of {what} has non-negative real part")));
        }
    }
    let gains = monic_coefficients(poles)
        .map_err(|c| reject(format!("poles of {what} are not closed under conjugation (coefficient {c})")))?;
    let r = gains.len();
    let a = DMatrix::from_fn(r, r, |i, j| {
        if i + 1 == r {
            -gains[j]
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let p = lyapunov(&a, poles)?;
    Ok(ErrorDynamics { gains, a, p })
}

/// `[c_0, …, c_{n−1}]` of the monic `Π (s − λ_i)`; `Err(c)` names a coefficient with a
/// significant imaginary part.
fn monic_coefficients(poles: &[Complex<f64>]) -> Result<Vec<f64>, Complex<f64>> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for &p in poles {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            next[i + 1] += ci;
            next[i] -= ci * p;
        }
        c = next;
    }
    c.pop();
    c.iter()
        .map(|z| if z.im.abs() <= CONJUGATE_TOL * z.norm().max(1.0) { Ok(z.re) } else { Err(*z) })
        .collect()
}

/// Solves `AᵀP + PA = −I` for the companion matrix `a`.
///
/// The poles of a fast error dynamics (−1000 for the magnetic bearing) make the entries of `A`
/// span many decades, so the solve is done in the time scale `τ = ω t` (`ω` the geometric mean
/// of the pole magnitudes), where `Ã` has poles of order one: with `S = diag(1, ω⁻¹, …)`,
/// `A = ω S⁻¹ Ã S` and `P = S P̃ S` where `ÃᵀP̃ + P̃Ã = −S⁻² / ω`. The Kronecker form of the
/// scaled equation is well conditioned; one step of iterative refinement on the original
/// equation follows.
fn lyapunov(a: &DMatrix<f64>, poles: &[Complex<f64>]) -> Result<DMatrix<f64>, NlError> {
    let r = a.nrows();
    let omega = (poles.iter().map(|p| p.norm().ln()).sum::<f64>() / r as f64).exp();
    let s: Vec<f64> = (0..r).map(|j| omega.powi(-(j as i32))).collect();
    let at = DMatrix::from_fn(r, r, |i, j| a[(i, j)] * s[i] / (s[j] * omega));
    let rhs = DMatrix::from_fn(r, r, |i, j| if i == j { -1.0 / (s[i] * s[i] * omega) } else { 0.0 });
    let pt = solve_kron(&at, &rhs)?;
    let mut p = DMatrix::from_fn(r, r, |i, j| s[i] * pt[(i, j)] * s[j]);
    // Refinement: P += δ with AᵀΔ + ΔA = −I − (AᵀP + PA), solved in the same scaled form.
    let res = -DMatrix::<f64>::identity(r, r) - (a.transpose() * &p + &p * a);
    let rhs2 = DMatrix::from_fn(r, r, |i, j| res[(i, j)] / (s[i] * s[j] * omega));
    let dt = solve_kron(&at, &rhs2)?;
    p += DMatrix::from_fn(r, r, |i, j| s[i] * dt[(i, j)] * s[j]);
    let p = (&p + p.transpose()) * 0.5;
    if p.iter().any(|v| !v.is_finite()) {
        return Err(NlError::Numeric {
            op: "Lyapunov equation".into(),
            detail: "non-finite solution".into(),
        });
    }
    Ok(p)
}

/// Solves `AᵀX + XA = Q` through `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = vec Q` (column-major `vec`).
fn solve_kron(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, NlError> {
    let r = a.nrows();
    let at = a.transpose();
    let eye = DMatrix::<f64>::identity(r, r);
    let k = eye.kronecker(&at) + at.kronecker(&eye);
    let b = DVector::from_iterator(r * r, q.iter().copied());
    let x = k.full_piv_lu().solve(&b).ok_or_else(|| NlError::Numeric {
        op: "Lyapunov equation".into(),
        detail: "A and −Aᵀ share an eigenvalue".into(),
    })?;
    Ok(DMatrix::from_column_slice(r, r, x.as_slice()))
}

/// Real poles as complex numbers, one list per output.
///
/// # Example
/// ```
/// let p = poincare_nlcontrol::adaptive::real_poles(&[vec![-1.0, -2.0]]);
/// assert_eq!(p[0][1].re, -2.0);
/// ```
pub fn real_poles(poles: &[Vec<f64>]) -> Vec<Vec<Complex<f64>>> {
    poles.iter().map(|row| row.iter().map(|&p| Complex::new(p, 0.0)).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lyapunov_residual_is_small_for_fast_poles() {
        let poles = [Complex::from(-1000.0); 3];
        let ed = error_dynamics(&poles, "y").unwrap();
        assert_eq!(ed.gains, vec![1.0e9, 3.0e6, 3.0e3]);
        let res = ed.a.transpose() * &ed.p + &ed.p * &ed.a + DMatrix::<f64>::identity(3, 3);
        // Backward error relative to the size of the terms AᵀP and PA.
        let scale = ed.a.abs().max() * ed.p.abs().max();
        assert!(res.abs().max() < 1e-14 * scale, "residual {res} against {scale}");
        assert!(ed.p.clone().cholesky().is_some());
    }

    #[test]
    fn rejects_unstable_and_unpaired_poles() {
        assert!(error_dynamics(&[Complex::from(0.0)], "y").is_err());
        assert!(error_dynamics(&[Complex::new(-1.0, 1.0)], "y").is_err());
        assert!(error_dynamics(&[Complex::new(-1.0, 1.0), Complex::new(-1.0, -1.0)], "y").is_ok());
    }
}
