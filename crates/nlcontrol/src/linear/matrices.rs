//! Controllability and observability matrices, numeric rank and eigenvalues.

use nalgebra::{Complex, DMatrix};

use crate::zero_test::numeric_rank;

/// `[B, AB, …, A^{n−1}B]`.
#[allow(non_snake_case)]
pub fn controllability_matrix(A: &DMatrix<f64>, B: &DMatrix<f64>) -> DMatrix<f64> {
    let n = A.nrows();
    let m = B.ncols();
    let mut out = DMatrix::zeros(n, n * m);
    let mut blk = B.clone();
    for k in 0..n {
        out.view_mut((0, k * m), (n, m)).copy_from(&blk);
        blk = A * &blk;
    }
    out
}

/// `[C; CA; …; CA^{n−1}]`.
#[allow(non_snake_case)]
pub fn observability_matrix(A: &DMatrix<f64>, C: &DMatrix<f64>) -> DMatrix<f64> {
    controllability_matrix(&A.transpose(), &C.transpose()).transpose()
}

/// Numeric rank (singular values above `1e-9` relative, rows scaled).
pub fn rank(m: &DMatrix<f64>) -> usize {
    numeric_rank(m, 1e-9)
}

/// Eigenvalues, sorted by real part then imaginary part.
///
/// # Example
/// ```
/// let a = nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
/// let ev = poincare_nlcontrol::eigenvalues(&a);
/// assert!((ev[0].re + 2.0).abs() < 1e-12 && (ev[1].re + 1.0).abs() < 1e-12);
/// ```
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut ev: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    ev
}
