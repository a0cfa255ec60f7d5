//! Multivariate Taylor polynomials for local zero dynamics: a thin entry point to the CAS's
//! [`Expr::series`], which truncates in the total degree in the chosen variables only, keeping
//! every other symbol as a parameter, and expands the coefficients.

use poincare_cas::Expr;

/// The Taylor polynomial of `e` in the variables `w` at `w = 0`, through total degree `order`:
/// `Σ_{|α| ≤ order} ∂^α e(0) / α! · w^α`. Coefficients are expanded; symbols other than `w`
/// are parameters.
///
/// # Errors
/// [`poincare_cas::CasError::DivisionByZero`] when a derivative is singular at the origin.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// let [x, y, a] = ["x", "y", "a"].map(Expr::symbol);
/// // Total degree 2 in (x, y); `a` is a parameter, so a^3 x stays.
/// let t = poincare_nlcontrol::taylor((a * x).exp() * (1 + y) + a.powi(3) * x, &[x, y], 2).unwrap();
/// let want = 1 + y + a * x + a * x * y + a.powi(2) * x.powi(2) / 2 + a.powi(3) * x;
/// let pt = [(x, 0.3), (y, -0.2), (a, 1.7)];
/// assert!((t.eval(&pt).unwrap() - want.eval(&pt).unwrap()).abs() < 1e-12);
/// ```
pub fn taylor(e: Expr, w: &[Expr], order: usize) -> Result<Expr, poincare_cas::CasError> {
    e.series(w, &vec![Expr::zero(); w.len()], order)
}
